#include "retarget/robot_inspect.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace retarget {

namespace {

using Mat3 = Eigen::Matrix3d;

Mat3 rotation(const double* r) {
  Mat3 m;
  m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  return m;
}

std::string object_name(const mjModel* m, mjtObj type, int id, const char* what) {
  const char* n = id >= 0 ? mj_id2name(m, type, id) : nullptr;
  return n ? n : std::string(what) + " " + std::to_string(id);
}

}  // namespace

int base_body(const mjModel* m) {
  const int j = free_joint_of(m);
  return j >= 0 ? m->jnt_bodyid[j] : std::min(1, m->nbody - 1);
}

CollisionFeet find_collision_feet(const mjModel* m, const mjData* d) {
  CollisionFeet f;
  const int base = base_body(m);
  const Vec3 lateral = rotation(d->xmat + 9 * base).col(1),
             origin(d->xpos[3 * base], d->xpos[3 * base + 1], d->xpos[3 * base + 2]);
  std::vector<std::pair<int, Vec3>> low;
  f.sole_z = INFINITY;
  for (int g = 0; g < m->ngeom; ++g)
    if (collides_with_floor(m, g)) {
      low.emplace_back(g, geom_support_point(m, d, g, -Vec3::UnitZ()));
      f.sole_z = std::min(f.sole_z, low.back().second.z());
    }
  for (const auto& [g, p] : low)
    if (p.z() <= f.sole_z + 0.01) {
      const size_t side = lateral.dot(p - origin) >= 0 ? 0 : 1;
      f.geoms[side].push_back(g);
      const int b = m->geom_bodyid[g];
      f.body[side] = f.body[side] < 0 ? b : common_ancestor(m, f.body[side], b);
    }
  if (low.empty()) f.sole_z = 0;
  return f;
}

double standing_height(const mjModel* m, const mjData* d, const CollisionFeet& feet) {
  double top = -INFINITY, bottom = INFINITY;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] > 0) {
      top = std::max(top, geom_support_point(m, d, g, Vec3::UnitZ()).z());
      bottom = std::min(bottom, geom_support_point(m, d, g, -Vec3::UnitZ()).z());
    }
  if (!std::isfinite(top)) return 0;
  return top - (feet.found() ? feet.sole_z : bottom);
}

namespace {

// The robot in its stand pose, and what the proposal asks of its tree.
struct Tree {
  const mjModel* m;
  const mjData* d;
  Vec3 lateral, forward;

  int parent(int b) const { return m->body_parentid[b]; }
  Vec3 origin(int b) const { return Vec3(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]); }
  bool in_subtree(int b, int top) const {
    for (; b > 0; b = parent(b))
      if (b == top) return true;
    return top == 0;
  }
  // Bodies from `upper` (exclusive) down to `lower` (inclusive), top first.
  std::vector<int> path_down(int upper, int lower) const {
    std::vector<int> p;
    for (int b = lower; b > 0 && b != upper; b = parent(b)) p.push_back(b);
    std::reverse(p.begin(), p.end());
    return p;
  }
  Landmark at(int body, const Vec3& world) const {
    Landmark l;
    l.body = body;
    l.offset = rotation(d->xmat + 9 * body).transpose() * (world - origin(body));
    return l;
  }
  // The point nearest every hinge axis (and ball centre) of these bodies'
  // joints, pulled weakly towards `fallback` (parallel or single axes).
  Vec3 joint_centre(const std::vector<int>& bodies, const Vec3& fallback) const {
    Mat3 a = 1e-3 * Mat3::Identity();
    Vec3 rhs = 1e-3 * fallback;
    for (int b : bodies)
      for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
        const Vec3 anchor(d->xanchor[3 * j], d->xanchor[3 * j + 1], d->xanchor[3 * j + 2]);
        const Vec3 u(d->xaxis[3 * j], d->xaxis[3 * j + 1], d->xaxis[3 * j + 2]);
        const Mat3 p = m->jnt_type[j] == mjJNT_HINGE  ? Mat3(Mat3::Identity() - u * u.transpose())
                       : m->jnt_type[j] == mjJNT_BALL ? Mat3(Mat3::Identity())
                                                      : Mat3(Mat3::Zero());
        a += p;
        rhs += p * anchor;
      }
    return a.ldlt().solve(rhs);
  }
  bool has_joint(const std::vector<int>& bodies) const {
    for (int b : bodies)
      if (m->body_jntnum[b] > 0 && m->jnt_type[m->body_jntadr[b]] != mjJNT_FREE) return true;
    return false;
  }
  // The body of a limb's middle joint (knee, elbow): the jointed body that
  // splits top -> end nearest the human share (`share` of the way: knee 0.5,
  // elbow 0.4 of shoulder -> fingertip); -1 if none is away from both ends.
  int middle(const std::vector<int>& path, const Vec3& top, const Vec3& end, double share) const {
    int best = -1;
    double best_miss = INFINITY;
    for (size_t i = 1; i < path.size(); ++i) {
      const double a = (origin(path[i]) - top).norm(), b = (origin(path[i]) - end).norm();
      const double miss = std::abs(a / (a + b) - share);
      if (std::min(a, b) > 1e-3 && has_joint({path[i]}) && miss < best_miss - 1e-9)
        best_miss = miss, best = static_cast<int>(i);
    }
    return best;
  }
};

struct Legs {
  int branch = -1;
  std::array<int, 2> hip_body{-1, -1};
  bool ok = false;
  Vec3 root = Vec3::Zero();
};

// The toe: the front of the foot's lowest geoms, on their midline, 5 mm
// above the sole (where the shipped models put it).
Vec3 toe_point(const Tree& t, const std::vector<int>& geoms, double sole_z) {
  Vec3 mid = Vec3::Zero();
  double front = -INFINITY;
  for (int g : geoms) {
    mid += Vec3(t.d->geom_xpos[3 * g], t.d->geom_xpos[3 * g + 1], t.d->geom_xpos[3 * g + 2]) /
           static_cast<double>(geoms.size());
    front = std::max(front, t.forward.dot(geom_support_point(t.m, t.d, g, t.forward)));
  }
  Vec3 p = mid + (front - t.forward.dot(mid)) * t.forward;
  p.z() = sole_z + 0.005;
  return p;
}

Legs propose_legs(const Tree& t, const CollisionFeet& feet, ProposedMap& out) {
  Legs legs;
  legs.branch = common_ancestor(t.m, feet.body[0], feet.body[1]);
  std::array<Vec3, 2> hip;
  int placed = 0;
  for (int side = 0; side < 2; ++side) {
    const std::vector<int> path = t.path_down(legs.branch, feet.body[static_cast<size_t>(side)]);
    const Vec3 foot = t.origin(path.back());
    const int k = t.middle(path, t.origin(path.front()), foot, 0.5);
    const char* name = side ? "right leg" : "left leg";
    if (k < 0 || !t.has_joint(path)) {
      out.notes.push_back(std::string(name) + ": no knee found between '" + body_name(t.m, path.front()) +
                          "' and the foot '" + body_name(t.m, path.back()) + "'");
      continue;
    }
    size_t a = path.size() - 1;  // the ankle: the first body past the knee near the foot
    for (size_t i = static_cast<size_t>(k) + 1; i < path.size(); ++i)
      if ((t.origin(path[i]) - foot).norm() <= 0.25 * (t.origin(path[static_cast<size_t>(k)]) - foot).norm()) {
        a = i;
        break;
      }
    const size_t j = side ? tga::kRightHip : tga::kLeftHip;
    hip[static_cast<size_t>(side)] = t.joint_centre({path.begin(), path.begin() + k}, t.origin(path.front()));
    const int knee = path[static_cast<size_t>(k)];
    out.map.landmarks[j] = t.at(path.front(), hip[static_cast<size_t>(side)]);
    out.map.landmarks[j + 1] = t.at(knee, t.joint_centre({knee}, t.origin(knee)));
    out.map.landmarks[j + 2] =
        t.at(path[a], t.joint_centre({path.begin() + static_cast<long>(a), path.end()}, t.origin(path[a])));
    out.map.landmarks[j + 3] = t.at(path.back(), toe_point(t, feet.geoms[static_cast<size_t>(side)], feet.sole_z));
    legs.hip_body[static_cast<size_t>(side)] = path.front();
    ++placed;
  }
  legs.ok = placed == 2;
  if (legs.ok) {
    legs.root = 0.5 * (hip[0] + hip[1]);
    out.map.landmarks[tga::kRoot] = t.at(legs.branch, legs.root);
  }
  return legs;
}

// The end of an arm: the point of the end body's geoms farthest from the
// shoulder, along the shoulder -> geoms direction.
Vec3 arm_tip(const Tree& t, int end, const Vec3& shoulder) {
  std::vector<int> geoms;
  Vec3 centre = Vec3::Zero();
  for (int g = 0; g < t.m->ngeom; ++g)
    if (t.m->geom_bodyid[g] == end)
      geoms.push_back(g), centre += Vec3(t.d->geom_xpos[3 * g], t.d->geom_xpos[3 * g + 1], t.d->geom_xpos[3 * g + 2]);
  if (geoms.empty()) return t.origin(end);
  const Vec3 u = (centre / static_cast<double>(geoms.size()) - shoulder).normalized();
  Vec3 tip = t.origin(end);
  for (int g : geoms) {
    const Vec3 p = geom_support_point(t.m, t.d, g, u);
    if (u.dot(p - tip) > 0) tip = p;
  }
  return tip;
}

struct Arms {
  int branch = -1;
  std::array<int, 2> shoulder_body{-1, -1};
  std::array<Vec3, 2> shoulder;
  bool ok = false;
};

// The leaf bodies outside the legs that reach farthest (along the tree) on
// each side of the base.
std::array<int, 2> arm_leaves(const Tree& t, const Legs& legs, double side_margin) {
  const int base = base_body(t.m);
  std::vector<bool> has_child(static_cast<size_t>(t.m->nbody), false);
  for (int b = 1; b < t.m->nbody; ++b) has_child[static_cast<size_t>(t.parent(b))] = true;
  std::array<int, 2> leaf{-1, -1};
  std::array<double, 2> reach{0, 0};
  for (int b = 1; b < t.m->nbody; ++b) {
    if (has_child[static_cast<size_t>(b)] || t.in_subtree(b, legs.hip_body[0]) || t.in_subtree(b, legs.hip_body[1]))
      continue;
    double r = 0;
    for (int x = b; x > 0 && x != base; x = t.parent(x)) r += (t.origin(x) - t.origin(t.parent(x))).norm();
    const double y = t.lateral.dot(t.origin(b) - t.origin(base));
    const size_t side = y > side_margin ? 0 : y < -side_margin ? 1 : 2;
    if (side < 2 && r > reach[side]) reach[side] = r, leaf[side] = b;
  }
  return leaf;
}

Arms propose_arms(const Tree& t, const Legs& legs, ProposedMap& out) {
  Arms arms;
  const double half_hips = 0.5 * (t.origin(legs.hip_body[0]) - t.origin(legs.hip_body[1])).norm();
  const std::array<int, 2> leaf = arm_leaves(t, legs, 0.5 * half_hips);
  if (leaf[0] < 0 || leaf[1] < 0) {
    out.notes.push_back(
        leaf[0] < 0 && leaf[1] < 0
            ? "no arms: besides the legs the kinematic tree has no chain ending left or right of the base"
            : std::string("no ") + (leaf[0] < 0 ? "left" : "right") +
                  " arm: no chain besides the legs ends on that side of the base");
    return arms;
  }
  arms.branch = common_ancestor(t.m, leaf[0], leaf[1]);
  int placed = 0;
  for (size_t side = 0; side < 2; ++side) {
    const std::vector<int> path = t.path_down(arms.branch, leaf[side]);
    const int end = path.back();
    const Vec3 tip = arm_tip(t, end, t.origin(path.front()));
    const int k = t.middle(path, t.origin(path.front()), tip, 0.4);
    if (k < 0 || !t.has_joint(path)) {
      out.notes.push_back(std::string(side ? "right" : "left") + " arm: no elbow found between '" +
                          body_name(t.m, path.front()) + "' and '" + body_name(t.m, end) + "'");
      continue;
    }
    const int elbow_body = path[static_cast<size_t>(k)];
    const std::vector<int> shoulder_bodies(path.begin(), path.begin() + k), hand(path.begin() + k + 1, path.end());
    arms.shoulder[side] = t.joint_centre(shoulder_bodies, t.origin(path.front()));
    const Vec3 elbow = t.joint_centre({elbow_body}, t.origin(elbow_body));
    // The wrist: where the hand's joints meet, else 3/4 of the way to the tip.
    const Vec3 wrist = t.has_joint(hand) ? t.joint_centre(hand, t.origin(end)) : elbow + 0.75 * (tip - elbow);
    const size_t j = side ? tga::kRightShoulder : tga::kLeftShoulder;
    out.map.landmarks[j] = t.at(path.front(), arms.shoulder[side]);
    out.map.landmarks[j + 1] = t.at(elbow_body, elbow);
    out.map.landmarks[j + 2] = t.at(end, wrist);
    out.map.landmarks[j + 3] = t.at(end, tip);
    arms.shoulder_body[side] = path.front();
    ++placed;
  }
  arms.ok = placed == 2;
  return arms;
}

// The highest body above the arms' branch that is neither arm, leg nor
// spine (-1: none, the head is part of the branch body, as on the G1).
int head_body(const Tree& t, const Legs& legs, const Arms& arms) {
  int best = -1;
  double top = -INFINITY;
  for (int g = 0; g < t.m->ngeom; ++g) {
    const int b = t.m->geom_bodyid[g];
    if (b == arms.branch || !t.in_subtree(b, arms.branch) || t.in_subtree(legs.branch, b)) continue;
    bool limb = false;
    for (int x : {arms.shoulder_body[0], arms.shoulder_body[1], legs.hip_body[0], legs.hip_body[1]})
      limb = limb || t.in_subtree(b, x);
    const double z = geom_support_point(t.m, t.d, g, Vec3::UnitZ()).z();
    if (!limb && z > top) top = z, best = b;
  }
  return best;
}

// Centre of the body's geom that reaches highest (its bounding box centre).
bool top_geom_centre(const Tree& t, int body, Vec3& centre) {
  int best = -1;
  double top = -INFINITY;
  for (int g = 0; g < t.m->ngeom; ++g)
    if (t.m->geom_bodyid[g] == body && geom_support_point(t.m, t.d, g, Vec3::UnitZ()).z() > top)
      top = geom_support_point(t.m, t.d, g, Vec3::UnitZ()).z(), best = g;
  if (best < 0) return false;
  for (int k = 0; k < 3; ++k)
    centre[k] = 0.5 * (geom_support_point(t.m, t.d, best, Vec3::Unit(k))[k] +
                       geom_support_point(t.m, t.d, best, -Vec3::Unit(k))[k]);
  return true;
}

void propose_trunk(const Tree& t, const Legs& legs, const Arms& arms, ProposedMap& out) {
  const int hb = head_body(t, legs, arms);
  // The neck: the first neck joint's anchor, else between the shoulders.
  Vec3 neck = 0.5 * (arms.shoulder[0] + arms.shoulder[1]);
  if (hb > 0)
    for (int b : t.path_down(arms.branch, hb))
      if (t.has_joint({b})) {
        const int j = t.m->body_jntadr[b];
        neck = Vec3(t.d->xanchor[3 * j], t.d->xanchor[3 * j + 1], t.d->xanchor[3 * j + 2]);
        break;
      }
  out.map.landmarks[tga::kNeck] = t.at(arms.branch, neck);
  Vec3 head;
  const int head_on = hb > 0 ? hb : arms.branch;
  if (top_geom_centre(t, head_on, head) && head.z() > neck.z() + 0.02)
    out.map.landmarks[tga::kHead] = t.at(head_on, head);
  else
    out.notes.push_back("no head: no geom reaches above the neck on '" + body_name(t.m, head_on) + "'");
  // Mid-torso: halfway from the root to the neck, on the spine body that
  // carries that height.
  const Vec3 mid = 0.5 * (legs.root + neck);
  const int top = common_ancestor(t.m, legs.branch, arms.branch);
  std::vector<int> spine = t.path_down(top, legs.branch);
  const std::vector<int> up = t.path_down(top, arms.branch);
  spine.insert(spine.end(), up.begin(), up.end());
  spine.push_back(top);
  int carrier = legs.branch;
  for (int b : spine)
    if (t.origin(b).z() <= mid.z() + 1e-9 && t.origin(b).z() >= t.origin(carrier).z())
      carrier = b;  // ties: the deeper body
  out.map.landmarks[tga::kMidTorso] = t.at(carrier, mid);
}

}  // namespace

ProposedMap propose_landmark_map(const mjModel* m) {
  ProposedMap out;
  out.map.robot = m->names;  // the model's name comes first in MuJoCo's names
  out.map.source = "proposed";
  DataPtr d = make_data(m);
  const std::vector<double> q = stand_qpos(m);
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m, d.get());
  const int base = base_body(m);
  const Mat3 r = rotation(d->xmat + 9 * base);
  Vec3 forward = r.col(0);
  forward.z() = 0;
  const Tree t{m, d.get(), r.col(1), forward.normalized()};
  const CollisionFeet feet = find_collision_feet(m, d.get());
  if (!feet.found()) {
    out.notes.push_back(
        "no collision feet: no floor-colliding geoms lowest on both sides of the base in the stand pose, so no legs");
    return out;
  }
  const Legs legs = propose_legs(t, feet, out);
  if (!legs.ok) return out;
  const Arms arms = propose_arms(t, legs, out);
  if (!arms.ok) {
    out.notes.push_back("no mid_torso, neck or head: they are placed from the arms' branch body");
    return out;
  }
  propose_trunk(t, legs, arms, out);
  return out;
}

std::string format_landmark_map(const mjModel* m, const LandmarkMap& map, const std::vector<std::string>& comment) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", std::abs(v) < 5e-5 ? 0.0 : v);
    std::string s = buf;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
  };
  std::string out;
  for (const auto& c : comment) out += "# " + c + "\n";
  out += "robot: " + map.robot + "\nlandmarks:\n";
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const Landmark& l = map.landmarks[static_cast<size_t>(j)];
    const std::string key = "  " + std::string(tga::tga20_name(j)) + ": ";
    if (!l.mapped())
      out += "#" + key.substr(1) + "not found\n";
    else if (l.site >= 0)
      out += key + "{site: " + object_name(m, mjOBJ_SITE, l.site, "site") + "}\n";
    else if (l.offset.isZero())
      out += key + "{body: " + body_name(m, l.body) + "}\n";
    else
      out += key + "{body: " + body_name(m, l.body) + ", offset: [" + num(l.offset.x()) + ", " + num(l.offset.y()) +
             ", " + num(l.offset.z()) + "]}\n";
  }
  return out;
}

}  // namespace retarget
