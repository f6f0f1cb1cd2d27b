#include "retarget/contact_wrench.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "retarget/retarget.h"

namespace retarget {

using Polygon = std::vector<Eigen::Vector2d>;

GroundWrench ground_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& moment, const Eigen::Vector3d& point,
                           double floor_z) {
  GroundWrench w;
  w.force = force;
  if (!(force.z() > 0)) {
    w.zmp = Eigen::Vector2d::Constant(NAN);
    return w;
  }
  // The moment about a floor point q is n + (point - q) x f; its x and y vanish at the ZMP.
  const double h = point.z() - floor_z;
  w.zmp = {point.x() - (moment.y() + h * force.x()) / force.z(), point.y() + (moment.x() - h * force.y()) / force.z()};
  const Eigen::Vector3d zmp(w.zmp.x(), w.zmp.y(), floor_z);
  w.yaw_moment = (moment + (point - zmp).cross(force)).z();
  return w;
}

GroundWrench moved_zmp(const GroundWrench& w, const Eigen::Vector2d& to) {
  // The vertical moment about `to`: n_z + ((p - to) x f).z, so the loads at
  // `to` still give n_z about p (only the horizontal moment, which the
  // floor cannot give there, is dropped).
  GroundWrench out = w;
  const Eigen::Vector2d r = w.zmp - to;
  out.zmp = to;
  out.yaw_moment = w.yaw_moment + r.x() * w.force.y() - r.y() * w.force.x();
  return out;
}

namespace {

constexpr double kTolerance = 1e-12;

Polygon counter_clockwise(Polygon p) {
  double area2 = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto &a = p[i], &b = p[(i + 1) % p.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  if (area2 < 0) std::reverse(p.begin(), p.end());
  return p;
}

// Outward unit normal of the edge from p[i] (counter-clockwise); zero for a degenerate edge.
Eigen::Vector2d outward_normal(const Polygon& p, size_t i) {
  const Eigen::Vector2d e = p[(i + 1) % p.size()] - p[i];
  const double len = e.norm();
  return len > kTolerance ? Eigen::Vector2d(e.y() / len, -e.x() / len) : Eigen::Vector2d::Zero();
}

// The convex polygon cut to the half-plane n . q <= c (Sutherland-Hodgman, one edge).
Polygon clip(const Polygon& p, const Eigen::Vector2d& n, double c) {
  Polygon out;
  const auto keep = [&](const Eigen::Vector2d& q) {
    if (out.empty() || (out.back() - q).norm() > kTolerance) out.push_back(q);
  };
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d &a = p[i], &b = p[(i + 1) % p.size()];
    const double da = n.dot(a) - c, db = n.dot(b) - c;
    if (da <= 0) keep(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) keep(a + (b - a) * (da / (da - db)));
  }
  if (out.size() > 1 && (out.front() - out.back()).norm() <= kTolerance) out.pop_back();
  return out;
}

// The polygon's points at least `margin` inside it (empty if none).
Polygon shrink(const Polygon& p, double margin) {
  Polygon out = p;
  for (size_t i = 0; i < p.size() && !out.empty(); ++i) {
    const Eigen::Vector2d n = outward_normal(p, i);
    if (n.squaredNorm() > 0) out = clip(out, n, n.dot(p[i]) - margin);
  }
  return out;
}

double support(const Polygon& p, const Eigen::Vector2d& u) {
  double h = -INFINITY;
  for (const auto& v : p) h = std::max(h, u.dot(v));
  return h;
}

// The shares s in [0, 1] with p in s A (+) (1 - s) B. The Minkowski sum's
// edge normals are among A's and B's, so it is the set u . p <= s h_A(u) +
// (1 - s) h_B(u) over those normals u (h: support function): linear in s.
std::optional<std::pair<double, double>> share_interval(const Polygon& a, const Polygon& b, const Eigen::Vector2d& p) {
  double lo = 0, hi = 1;
  for (const Polygon* poly : {&a, &b})
    for (size_t i = 0; i < poly->size(); ++i) {
      const Eigen::Vector2d u = outward_normal(*poly, i);
      if (u.squaredNorm() == 0) continue;
      const double hb = support(b, u), k = support(a, u) - hb, r = u.dot(p) - hb;  // r <= s k
      if (k > kTolerance)
        lo = std::max(lo, r / k);
      else if (k < -kTolerance)
        hi = std::min(hi, r / k);
      else if (r > 1e-9)
        return std::nullopt;
    }
  if (lo > hi + 1e-9) return std::nullopt;
  return std::make_pair(lo, std::max(lo, hi));
}

struct Shrunk {
  Polygon a, b;
  std::pair<double, double> shares;
};
// The soles shrunk by t times their margins, and the shares that reach p then.
std::optional<Shrunk> shrunk_split(const Polygon& a, const Polygon& b, const Eigen::Vector2d& margins,
                                   const Eigen::Vector2d& p, double t) {
  Shrunk s{shrink(a, t * margins[0]), shrink(b, t * margins[1]), {}};
  if (s.a.empty() || s.b.empty()) return std::nullopt;
  const auto shares = share_interval(s.a, s.b, p);
  if (!shares) return std::nullopt;
  s.shares = *shares;
  return s;
}

// Given the share s of sole a: the CoPs nearest (weighted by the shares) to
// the centres moved by one common offset, with s c_a + (1 - s) c_b = p.
// c_a ranges over a cut to (p - (1 - s) b) / s, where c_b lies in b.
std::pair<Eigen::Vector2d, Eigen::Vector2d> cops(const Shrunk& s, double share, const Eigen::Vector2d& centre_a,
                                                 const Eigen::Vector2d& centre_b, const Eigen::Vector2d& p) {
  if (share >= 1 - kTolerance) return {p, centre_b};
  if (share <= kTolerance) return {centre_a, p};
  Polygon b_image;  // a point reflection and a scaling: still counter-clockwise
  for (const auto& v : s.b) b_image.push_back((p - (1 - share) * v) / share);
  Polygon reach = s.a;
  for (size_t i = 0; i < b_image.size() && !reach.empty(); ++i) {
    const Eigen::Vector2d n = outward_normal(b_image, i);
    if (n.squaredNorm() > 0) reach = clip(reach, n, n.dot(b_image[i]) + 1e-9);
  }
  const Eigen::Vector2d offset = p - (share * centre_a + (1 - share) * centre_b);
  Eigen::Vector2d ca = nearest_in_polygon(reach.empty() ? s.a : reach, centre_a + offset);
  // The share at an end of its interval (a ZMP on the hull's edge) leaves
  // the cut a point that rounding can lose: then the point of a nearest to
  // b's image (alternating projections between the two convex sets), so c_b
  // stays in b but for that rounding, where a itself would put it anywhere.
  for (int i = 0; reach.empty() && i < 200; ++i) {
    const Eigen::Vector2d next = nearest_in_polygon(s.a, nearest_in_polygon(b_image, ca));
    const bool settled = (next - ca).squaredNorm() < 1e-24;  // moved under a picometre: converged
    ca = next;
    if (settled) break;
  }
  return {ca, (p - share * ca) / (1 - share)};
}

SoleLoad load(const GroundWrench& w, double share, const Eigen::Vector2d& cop) {
  return {share, share * w.force, cop, share * w.yaw_moment};
}

ContactWrenchSplit split_one(const GroundWrench& w, const Polygon& sole, const ContactWrenchOptions& o) {
  ContactWrenchSplit out;
  const double depth = polygon_margin(sole, w.zmp), margin = o.cop_margin_share * polygon_inner_radius(sole);
  if (depth < -1e-9) {
    out.status = WrenchSplitStatus::zmp_outside;
    return out;
  }
  out.status = WrenchSplitStatus::split;
  out.cop_margin_share = margin > 0 ? o.cop_margin_share * std::clamp(depth / margin, 0.0, 1.0) : 0;
  out.soles = {load(w, 1, w.zmp)};
  return out;
}

ContactWrenchSplit split_two(const GroundWrench& w, const Polygon& a, const Polygon& b, const ContactWrenchOptions& o) {
  ContactWrenchSplit out;
  const Eigen::Vector2d p = w.zmp;
  const Eigen::Vector2d margins(o.cop_margin_share * polygon_inner_radius(a),
                                o.cop_margin_share * polygon_inner_radius(b));
  // The largest margin (a share t of the option's) that still reaches p: feasibility shrinks with t.
  double t = 1;
  std::optional<Shrunk> s = shrunk_split(a, b, margins, p, 1);
  if (!s) {
    s = shrunk_split(a, b, margins, p, 0);
    if (!s) {
      out.status = WrenchSplitStatus::zmp_outside;
      return out;
    }
    double lo = 0, hi = 1;
    for (int i = 0; i < 40; ++i) {
      const double mid = (lo + hi) / 2;
      if (auto m = shrunk_split(a, b, margins, p, mid))
        lo = mid, s = m;
      else
        hi = mid;
    }
    t = lo;
  }
  const Eigen::Vector2d ca = polygon_centre(a), cb = polygon_centre(b);
  // Where the ZMP lies between the centres (Kajita et al. 4.4): both CoPs at
  // their centres when that share is kept.
  const double between = std::clamp((p - cb).dot(ca - cb) / std::max((ca - cb).squaredNorm(), kTolerance), 0.0, 1.0);
  const double share = std::clamp(between, s->shares.first, s->shares.second);
  const auto [cop_a, cop_b] = cops(*s, share, ca, cb, p);
  out.status = WrenchSplitStatus::split;
  out.cop_margin_share = t * o.cop_margin_share;
  out.soles = {load(w, share, cop_a), load(w, 1 - share, cop_b)};
  return out;
}

}  // namespace

Eigen::Vector2d nearest_in_polygon(const Polygon& poly, const Eigen::Vector2d& p) {
  if (poly.empty()) throw std::invalid_argument("nearest_in_polygon: empty polygon");
  if (poly.size() >= 3 && polygon_margin(poly, p) >= 0) return p;
  Eigen::Vector2d best = poly.front();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % poly.size()] - a;
    const double along = e.squaredNorm() > 0 ? std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + along * e;
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  }
  return best;
}

ContactWrenchSplit split_ground_wrench(const GroundWrench& wrench, const std::vector<Polygon>& soles_in,
                                       const ContactWrenchOptions& options) {
  if (soles_in.size() > 2) throw std::invalid_argument("split_ground_wrench: at most two soles");
  std::vector<Polygon> soles;
  for (const auto& s : soles_in) {
    if (s.size() < 3) throw std::invalid_argument("split_ground_wrench: a sole needs at least 3 corners");
    soles.push_back(counter_clockwise(s));
  }
  ContactWrenchSplit out;
  if (soles.empty()) return out;  // no_sole
  if (!wrench.zmp_defined()) {
    out.status = WrenchSplitStatus::zmp_undefined;
    return out;
  }
  const auto split = [&](const GroundWrench& w) {
    return soles.size() == 1 ? split_one(w, soles[0], options) : split_two(w, soles[0], soles[1], options);
  };
  out = split(wrench);
  if (out.status != WrenchSplitStatus::zmp_outside || options.outside != OutsideZmp::nearest) return out;
  Polygon all;
  for (const auto& s : soles) all.insert(all.end(), s.begin(), s.end());
  const GroundWrench moved = moved_zmp(wrench, nearest_in_polygon(convex_hull(all), wrench.zmp));
  out = split(moved);
  out.zmp_moved_m = (moved.zmp - wrench.zmp).norm();
  return out;
}

}  // namespace retarget
