#include <catch2/catch.hpp>

#include <cmath>

#include "retarget/contact_wrench.h"
#include "retarget/retarget.h"

using namespace retarget;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Polygon = std::vector<Vector2d>;

namespace {

// An axis-aligned rectangle, counter-clockwise.
Polygon rectangle(Vector2d centre, double length_x, double width_y) {
  const double a = length_x / 2, b = width_y / 2;
  return {centre + Vector2d(-a, -b), centre + Vector2d(a, -b), centre + Vector2d(a, b), centre + Vector2d(-a, b)};
}

Polygon rotated(const Polygon& p, double angle, const Vector2d& about) {
  const Eigen::Rotation2Dd r(angle);
  Polygon out;
  for (const auto& v : p) out.push_back(about + r * (v - about));
  return out;
}

GroundWrench vertical_at(const Vector2d& zmp, double weight) {
  GroundWrench w;
  w.force = Vector3d(0, 0, weight);
  w.zmp = zmp;
  return w;
}

void check_inside(const ContactWrenchSplit& s, const std::vector<Polygon>& soles, double margin_share,
                  double tolerance_m = 1e-9) {
  for (size_t i = 0; i < soles.size(); ++i)
    CHECK(polygon_margin(soles[i], s.soles[i].cop) >= margin_share * polygon_inner_radius(soles[i]) - tolerance_m);
}

}  // namespace

TEST_CASE("The ZMP midway between two soles: an even split at the sole centres", "[retarget][contact_wrench]") {
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.1, 0.1), rectangle({0, -0.1}, 0.1, 0.1)};
  const auto s = split_ground_wrench(vertical_at({0, 0}, 100), soles);
  REQUIRE(s.status == WrenchSplitStatus::split);
  REQUIRE(s.soles.size() == 2);
  CHECK(s.soles[0].share == Approx(0.5));
  CHECK(s.soles[1].force.z() == Approx(50));
  CHECK((s.soles[0].cop - Vector2d(0, 0.1)).norm() < 1e-12);
  CHECK((s.soles[1].cop - Vector2d(0, -0.1)).norm() < 1e-12);
  CHECK(s.cop_margin_share == Approx(ContactWrenchOptions{}.cop_margin_share));
}

TEST_CASE("The ZMP at one sole's centre: that sole carries everything", "[retarget][contact_wrench]") {
  // Kajita et al. 4.4: the share by where the ZMP lies between the centres,
  // no minimum load on the other sole (the floor gives it none either).
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.2, 0.16), rectangle({0, -0.1}, 0.2, 0.16)};
  const auto s = split_ground_wrench(vertical_at({0, 0.1}, 100), soles);
  REQUIRE(s.status == WrenchSplitStatus::split);
  CHECK(s.soles[0].share == Approx(1));
  CHECK(s.soles[1].share == Approx(0).margin(1e-12));
  CHECK((s.soles[0].cop - Vector2d(0, 0.1)).norm() < 1e-9);
  check_inside(s, soles, ContactWrenchOptions{}.cop_margin_share);
}

TEST_CASE("The ZMP off the line between the centres: the share where it lies, both CoPs moved by one offset",
          "[retarget][contact_wrench]") {
  // Squares 0.1 wide, centres 0.2 apart; the ZMP at (0.02, 0.05): share
  // (0.05 + 0.1) / 0.2 = 0.75, both CoPs moved by (0.02, 0) from their
  // centres, inside the 0.25 * 0.05 margin.
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.1, 0.1), rectangle({0, -0.1}, 0.1, 0.1)};
  const auto s = split_ground_wrench(vertical_at({0.02, 0.05}, 100), soles);
  REQUIRE(s.status == WrenchSplitStatus::split);
  CHECK(s.soles[0].share == Approx(0.75));
  CHECK((s.soles[0].cop - Vector2d(0.02, 0.1)).norm() < 1e-9);
  CHECK((s.soles[1].cop - Vector2d(0.02, -0.1)).norm() < 1e-9);
  check_inside(s, soles, ContactWrenchOptions{}.cop_margin_share);
}

TEST_CASE("The soles' loads add up to the whole wrench, moment included", "[retarget][contact_wrench]") {
  const std::vector<Polygon> soles{rotated(rectangle({0.03, 0.09}, 0.2, 0.08), 0.3, {0, 0.09}),
                                   rectangle({-0.02, -0.09}, 0.2, 0.08)};
  const Vector3d force(12, -7, 300), moment(4, -9, 2.5), point(0.05, 0.02, 0.8);
  const double floor_z = 0.01;
  const GroundWrench w = ground_wrench(force, moment, point, floor_z);
  REQUIRE(w.zmp_defined());
  const auto s = split_ground_wrench(w, soles);
  REQUIRE(s.status == WrenchSplitStatus::split);
  Vector3d f_sum = Vector3d::Zero(), n_sum = Vector3d::Zero();
  for (const auto& l : s.soles) {
    f_sum += l.force;
    n_sum += (Vector3d(l.cop.x(), l.cop.y(), floor_z) - point).cross(l.force) + Vector3d(0, 0, l.yaw_moment);
  }
  CHECK((f_sum - force).norm() < 1e-9);
  CHECK((n_sum - moment).norm() < 1e-9);
  check_inside(s, soles, 0);
  // Tangential force by normal share: each sole's force parallel to the whole.
  for (const auto& l : s.soles) CHECK(l.force.cross(force).norm() < 1e-9);
}

TEST_CASE("A ZMP outside the soles' hull is reported, not split", "[retarget][contact_wrench]") {
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.1, 0.1), rectangle({0, -0.1}, 0.1, 0.1)};
  CHECK(split_ground_wrench(vertical_at({0.06, 0}, 100), soles).status == WrenchSplitStatus::zmp_outside);
  CHECK(split_ground_wrench(vertical_at({0, 0.16}, 100), soles).status == WrenchSplitStatus::zmp_outside);
  // Between the soles (in the hull, on neither sole) is reachable.
  CHECK(split_ground_wrench(vertical_at({0.04, 0.0}, 100), soles).status == WrenchSplitStatus::split);
  // Near the hull's edge: the margin is given up only as far as needed.
  const auto edge = split_ground_wrench(vertical_at({0.049, 0.0}, 100), soles);
  REQUIRE(edge.status == WrenchSplitStatus::split);
  CHECK(edge.cop_margin_share < ContactWrenchOptions{}.cop_margin_share);
  CHECK(edge.cop_margin_share == Approx(0.25 * 0.001 / 0.0125).margin(1e-6));
}

TEST_CASE("No vertical force: no ZMP and no split", "[retarget][contact_wrench]") {
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.1, 0.1), rectangle({0, -0.1}, 0.1, 0.1)};
  const GroundWrench w = ground_wrench({1, 0, -5}, {0, 0, 0}, {0, 0, 1}, 0);
  CHECK_FALSE(w.zmp_defined());
  const auto s = split_ground_wrench(w, soles);
  CHECK(s.status == WrenchSplitStatus::zmp_undefined);
  CHECK(s.soles.empty());
  CHECK(split_ground_wrench(vertical_at({0, 0}, 100), {}).status == WrenchSplitStatus::no_sole);
}

TEST_CASE("One sole on the floor carries everything", "[retarget][contact_wrench]") {
  const std::vector<Polygon> sole{rectangle({0, 0.1}, 0.1, 0.1)};
  GroundWrench w = vertical_at({0.02, 0.11}, 100);
  w.yaw_moment = 3;
  const auto s = split_ground_wrench(w, sole);
  REQUIRE(s.status == WrenchSplitStatus::split);
  REQUIRE(s.soles.size() == 1);
  CHECK(s.soles[0].share == 1);
  CHECK(s.soles[0].yaw_moment == 3);
  CHECK((s.soles[0].cop - Vector2d(0.02, 0.11)).norm() < 1e-12);
  CHECK(split_ground_wrench(vertical_at({0.06, 0.1}, 100), sole).status == WrenchSplitStatus::zmp_outside);
}

TEST_CASE("Rotated soles, given clockwise: the same split, rotated", "[retarget][contact_wrench]") {
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.2, 0.16), rectangle({0, -0.1}, 0.2, 0.16)};
  const double angle = 0.7;
  const Vector2d about(0.3, -0.2);
  std::vector<Polygon> turned;
  for (const auto& s : soles) {
    Polygon t = rotated(s, angle, about);
    std::reverse(t.begin(), t.end());
    turned.push_back(t);
  }
  const Eigen::Rotation2Dd r(angle);
  const Vector2d zmp(0.01, 0.05);
  const auto flat = split_ground_wrench(vertical_at(zmp, 100), soles);
  const auto turn = split_ground_wrench(vertical_at(about + r * (zmp - about), 100), turned);
  REQUIRE(turn.status == WrenchSplitStatus::split);
  CHECK(turn.soles[0].share == Approx(flat.soles[0].share));
  CHECK(turn.soles[0].share == Approx(0.75));
  for (size_t i = 0; i < 2; ++i) CHECK((turn.soles[i].cop - (about + r * (flat.soles[i].cop - about))).norm() < 1e-9);
}

TEST_CASE("A ZMP moved onto the soles' hull keeps the vertical moment about the ZMP asked",
          "[retarget][contact_wrench]") {
  // The ZMP 0.1 beyond the soles' front edge, a horizontal force: moved onto
  // the hull at (0.05, y), the loads' moments about the old ZMP must still
  // give its n_z; keeping n_z about the new point loses (p - q) x f.
  const std::vector<Polygon> soles{rectangle({0, 0.1}, 0.1, 0.1), rectangle({0, -0.1}, 0.1, 0.1)};
  GroundWrench w = vertical_at({0.15, 0.03}, 300);
  w.force = Vector3d(20, -40, 300);
  w.yaw_moment = 1.5;
  CHECK(split_ground_wrench(w, soles).status == WrenchSplitStatus::zmp_outside);
  ContactWrenchOptions o;
  o.outside = OutsideZmp::nearest;
  const auto s = split_ground_wrench(w, soles, o);
  REQUIRE(s.status == WrenchSplitStatus::split);
  CHECK(s.zmp_moved_m == Approx(0.1));
  double about_old = 0;
  Vector2d weighted = Vector2d::Zero();
  for (const auto& l : s.soles) {
    const Vector2d r = l.cop - w.zmp;
    about_old += r.x() * l.force.y() - r.y() * l.force.x() + l.yaw_moment;
    weighted += l.share * l.cop;
  }
  CHECK((weighted - Vector2d(0.05, 0.03)).norm() < 1e-9);
  // (q - p) x f = (-0.1, 0) x (20, -40) = 4: the loads' own moments carry 1.5 - 4.
  CHECK(about_old == Approx(1.5).margin(1e-9));
  CHECK(s.soles[0].yaw_moment + s.soles[1].yaw_moment == Approx(1.5 - 4).margin(1e-9));
  check_inside(s, soles, 0, 1e-8);  // on the hull: the margin bisected to rounding
}

TEST_CASE("A ZMP on the soles' hull edge: both CoPs inside their soles", "[retarget][contact_wrench]") {
  // There the share that reaches the ZMP is one value, the cut of the first
  // sole by the second's image a single point rounding can lose; the CoPs
  // must still each lie in their own sole (the sum giving the ZMP). Taken
  // from the first sole alone, 19 of these 720 put the second's CoP up to
  // 2.6 mm outside it; rounding (c_1 = (p - s c_0) / (1 - s) divides by a
  // small share) leaves under a micrometre.
  const std::vector<Polygon> soles{rotated(rectangle({0.02, 0.11}, 0.17, 0.05), 0.25, {0.02, 0.11}),
                                   rotated(rectangle({-0.01, -0.1}, 0.17, 0.06), -0.1, {-0.01, -0.1})};
  Polygon all = soles[0];
  all.insert(all.end(), soles[1].begin(), soles[1].end());
  const Polygon hull = convex_hull(all);
  ContactWrenchOptions o;
  o.outside = OutsideZmp::nearest;
  double worst = INFINITY;
  int splits = 0;
  for (int k = 0; k < 720; ++k) {  // ZMPs all round the soles, 0.3 m out, moved onto the hull
    const double angle = k * 2 * M_PI / 720;
    const auto s = split_ground_wrench(vertical_at(0.3 * Vector2d(std::cos(angle), std::sin(angle)), 300), soles, o);
    REQUIRE(s.status == WrenchSplitStatus::split);
    ++splits;
    Vector2d weighted = Vector2d::Zero();
    for (size_t i = 0; i < 2; ++i) {
      weighted += s.soles[i].share * s.soles[i].cop;
      if (s.soles[i].share > 1e-9) worst = std::min(worst, polygon_margin(convex_hull(soles[i]), s.soles[i].cop));
    }
    CHECK(polygon_margin(hull, weighted) == Approx(0).margin(1e-9));
  }
  INFO("worst CoP margin " << worst << " m over " << splits << " ZMPs on the hull");
  CHECK(worst >= -1e-6);
}
