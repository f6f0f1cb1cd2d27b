#include "sim/lowest_point.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "retarget/floor.h"

namespace sim {

namespace {

// A subtree is left unplaced only when its ball clears the lowest point by
// this much: far more than the rounding of any position (1e-15 m).
constexpr double kSlackM = 1e-6;

// How far from its body's origin any point of geom g can be (its support
// point, whatever the direction, geom_support_point's cases).
double geom_reach_m(const mjModel* m, int g) {
  const double* s = m->geom_size + 3 * g;
  double extent = m->geom_rbound[g];
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: extent = s[0]; break;
    case mjGEOM_CAPSULE: extent = s[0] + s[1]; break;
    case mjGEOM_CYLINDER: extent = std::hypot(s[0], s[1]); break;
    case mjGEOM_BOX: extent = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]); break;
    case mjGEOM_ELLIPSOID: extent = std::max({s[0], s[1], s[2]}); break;
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      extent = 0;
      for (int v = m->mesh_vertadr[mesh]; v < m->mesh_vertadr[mesh] + m->mesh_vertnum[mesh]; ++v) {
        const float* p = m->mesh_vert + 3 * v;
        extent = std::max(extent, std::sqrt(double{p[0]} * p[0] + double{p[1]} * p[1] + double{p[2]} * p[2]));
      }
      break;
    }
    default: break;
  }
  const double offset = std::max(mju_norm3(m->geom_pos + 3 * g), mju_norm3(m->body_ipos + 3 * m->geom_bodyid[g]));
  return (offset + extent) * (1 + 1e-9);
}

// Per body: the radius about its origin of a ball that holds every
// floor-colliding geom of its subtree in any pose, and the same about its
// parent's origin (infinite where a joint's reach is not bounded: slides,
// free joints below the root, mocap bodies).
void subtree_reach_m(const mjModel* m, const std::vector<std::vector<int>>& floor_geoms, std::vector<double>& reach,
                     std::vector<double>& from_parent) {
  const size_t nb = static_cast<size_t>(m->nbody);
  reach.assign(nb, 0.0);
  from_parent.assign(nb, 0.0);
  std::vector<char> holds(nb, 0);           // the subtree has a floor-colliding geom
  for (int b = m->nbody - 1; b > 0; --b) {  // children come after their parents: bottom up
    const size_t i = static_cast<size_t>(b);
    for (int g : floor_geoms[i]) reach[i] = std::max(reach[i], geom_reach_m(m, g)), holds[i] = 1;
    if (!holds[i]) continue;
    // The body's origin from its parent's: the fixed offset, and each joint's
    // anchor swinging it by at most twice the anchor's offset.
    double hop = mju_norm3(m->body_pos + 3 * b);
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j)
      hop +=
          m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_BALL ? 2 * mju_norm3(m->jnt_pos + 3 * j) : INFINITY;
    if (m->body_mocapid[b] >= 0) hop = INFINITY;
    from_parent[i] = (hop + reach[i]) * (1 + 1e-9);
    const size_t p = static_cast<size_t>(m->body_parentid[b]);
    if (p > 0) reach[p] = std::max(reach[p], from_parent[i]), holds[p] = 1;
  }
}

}  // namespace

LowestPoint::LowestPoint(const mjModel* m, const std::vector<int>& feet)
    : m_(m),
      d_(retarget::make_data(m)),
      floor_geoms_(static_cast<size_t>(m->nbody)),
      skipped_(static_cast<size_t>(m->nbody), 0) {
  for (int g = 0; g < m->ngeom; ++g)
    if (retarget::collides_with_floor(m, g)) floor_geoms_[static_cast<size_t>(m->geom_bodyid[g])].push_back(g);
  subtree_reach_m(m, floor_geoms_, reach_m_, reach_from_parent_m_);
  geom_reach_m_.assign(static_cast<size_t>(m->nbody), 0.0);
  for (int b = 1; b < m->nbody; ++b)
    for (int g : floor_geoms_[static_cast<size_t>(b)])
      geom_reach_m_[static_cast<size_t>(b)] = std::max(geom_reach_m_[static_cast<size_t>(b)], geom_reach_m(m, g));
  std::vector<char> first(static_cast<size_t>(m->nbody), 0);
  is_foot_.assign(static_cast<size_t>(m->nbody), 0);
  for (int f : feet) {
    if (f <= 0 || f >= m->nbody) continue;
    if (!is_foot_[static_cast<size_t>(f)]) feet_.push_back(f);
    is_foot_[static_cast<size_t>(f)] = 1;
    for (int b = f; b > 0; b = m->body_parentid[b]) first[static_cast<size_t>(b)] = 1;
  }
  for (int b = 1; b < m->nbody; ++b) (first[static_cast<size_t>(b)] ? first_ : rest_).push_back(b);
  mj_kinematics(m, d_.get());  // the world body's frame, as mj_kinematics leaves it
  partial_ = matches_kinematics();
}

// What mj_kinematics does for body i, in MuJoCo 2.2.2's order of
// operations (read off its machine code: every step a call to the same
// exported function, or the same arithmetic); d->qpos already had its
// quaternions normalised by mj_normalizeQuat, as mj_kinematics does first.
void LowestPoint::place_body(int i) {
  const mjModel* m = m_;
  mjData* d = d_.get();
  mjtNum pos[3], quat[4], qloc[4], vec[3], dif[3], product[4];
  const int first_joint = m->body_jntadr[i];
  if (m->body_jntnum[i] == 1 && m->jnt_type[first_joint] == mjJNT_FREE) {
    const int qadr = m->jnt_qposadr[first_joint];
    mju_copy3(pos, d->qpos + qadr);
    mju_copy4(quat, d->qpos + qadr + 3);
    mju_copy3(d->xanchor + 3 * first_joint, pos);
    const mjtNum z[3] = {0, 0, 1};
    mju_copy3(d->xaxis + 3 * first_joint, z);
  } else {
    const int pid = m->body_parentid[i];
    if (pid) {
      mju_rotVecMat(pos, m->body_pos + 3 * i, d->xmat + 9 * pid);
      mju_add3(pos, pos, d->xpos + 3 * pid);
      mju_mulQuat(quat, d->xquat + 4 * pid, m->body_quat + 4 * i);
    } else {
      mju_copy3(pos, m->body_pos + 3 * i);
      mju_copy4(quat, m->body_quat + 4 * i);
    }
    for (int jid = first_joint; jid < first_joint + m->body_jntnum[i]; ++jid) {
      const int qadr = m->jnt_qposadr[jid];
      mju_rotVecQuat(d->xaxis + 3 * jid, m->jnt_axis + 3 * jid, quat);
      mju_rotVecQuat(d->xanchor + 3 * jid, m->jnt_pos + 3 * jid, quat);
      mju_addTo3(d->xanchor + 3 * jid, pos);
      if (m->jnt_type[jid] == mjJNT_SLIDE) {
        mju_addToScl3(pos, d->xaxis + 3 * jid, d->qpos[qadr] - m->qpos0[qadr]);
        continue;
      }
      if (m->jnt_type[jid] == mjJNT_BALL)
        mju_copy4(qloc, d->qpos + qadr);
      else
        mju_axisAngle2Quat(qloc, m->jnt_axis + 3 * jid, d->qpos[qadr] - m->qpos0[qadr]);
      mju_mulQuat(product, quat, qloc);
      mju_copy4(quat, product);
      // The rotation about the anchor, not the origin.
      mju_sub3(dif, d->xanchor + 3 * jid, pos);
      mju_rotVecQuat(vec, m->jnt_pos + 3 * jid, quat);
      for (int k = 0; k < 3; ++k) pos[k] = (dif[k] - vec[k]) + pos[k];
    }
  }
  mju_normalize4(quat);
  mju_copy4(d->xquat + 4 * i, quat);
  mju_copy3(d->xpos + 3 * i, pos);
  mju_quat2Mat(d->xmat + 9 * i, quat);
  mj_local2Global(d, d->xipos + 3 * i, d->ximat + 9 * i, m->body_ipos + 3 * i, m->body_iquat + 4 * i, i,
                  m->body_sameframe[i]);
}

bool LowestPoint::clears(int origin, const std::vector<double>& reach_m, double lowest, int of) const {
  return origin > 0 && d_->xpos[3 * origin + 2] - reach_m[static_cast<size_t>(of < 0 ? origin : of)] > lowest + kSlackM;
}

double LowestPoint::lowest_of(int b, double lowest) const {
  const mjModel* m = m_;
  mjData* d = d_.get();
  for (int g : floor_geoms_[static_cast<size_t>(b)]) {
    mj_local2Global(d, d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_pos + 3 * g, m->geom_quat + 4 * g, b,
                    m->geom_sameframe[g]);
    lowest = std::min(lowest, retarget::geom_bottom_z(m, d, g));
  }
  return lowest;
}

// Every body and geom placed here against mj_kinematics, bit for bit, on
// the rest pose and on seeded random poses (every joint moved).
bool LowestPoint::matches_kinematics() {
  const mjModel* m = m_;
  for (int b = 0; b < m->nbody; ++b)
    if (m->body_mocapid[b] >= 0) return false;
  retarget::DataPtr ref = retarget::make_data(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int pose = 0; pose < 20; ++pose) {
    std::vector<double> q(m->qpos0, m->qpos0 + m->nq);
    for (int j = 0; j < m->njnt && pose > 0; ++j) {
      double* x = q.data() + m->jnt_qposadr[j];
      const int type = m->jnt_type[j];
      if (type == mjJNT_FREE) x[0] += u(rng), x[1] += u(rng), x[2] += u(rng), x += 3;
      if (type == mjJNT_FREE || type == mjJNT_BALL) {
        for (int k = 0; k < 4; ++k) x[k] = u(rng);  // not normalised: mj_kinematics normalises it
      } else {
        x[0] += 2 * u(rng);
      }
    }
    mju_copy(ref->qpos, q.data(), m->nq);
    mj_kinematics(m, ref.get());
    mju_copy(d_->qpos, q.data(), m->nq);
    mj_normalizeQuat(m, d_->qpos);
    for (int b = 1; b < m->nbody; ++b) place_body(b);
    for (int b = 1; b < m->nbody; ++b) lowest_of(b, INFINITY);
    auto same = [&](const double* a, const double* b, int n) { return std::memcmp(a, b, sizeof(double) * n) == 0; };
    const int nb = m->nbody;
    if (!same(d_->xpos, ref->xpos, 3 * nb) || !same(d_->xquat, ref->xquat, 4 * nb) ||
        !same(d_->xmat, ref->xmat, 9 * nb) || !same(d_->xipos, ref->xipos, 3 * nb) ||
        !same(d_->ximat, ref->ximat, 9 * nb))
      return false;
    for (const auto& geoms : floor_geoms_)
      for (int g : geoms)
        if (!same(d_->geom_xpos + 3 * g, ref->geom_xpos + 3 * g, 3) ||
            !same(d_->geom_xmat + 9 * g, ref->geom_xmat + 9 * g, 9))
          return false;
  }
  return true;
}

double LowestPoint::operator()(const double* qpos) {
  const mjModel* m = m_;
  mjData* d = d_.get();
  mju_copy(d->qpos, qpos, m->nq);
  double lowest = INFINITY;
  if (partial_) mj_normalizeQuat(m, d->qpos);  // as mj_kinematics does first
  if (!partial_) {
    mj_kinematics(m, d);
    placed_ = m->nbody - 1;
    for (int b = 1; b < m->nbody; ++b)
      for (int g : floor_geoms_[static_cast<size_t>(b)]) lowest = std::min(lowest, retarget::geom_bottom_z(m, d, g));
    return lowest;
  }
  placed_ = 0;
  for (int b : first_) place_body(b), ++placed_;
  // The feet first: then most other geoms are seen to lie higher up.
  for (int b : feet_) lowest = lowest_of(b, lowest);
  for (int b : first_)
    if (!is_foot_[static_cast<size_t>(b)] && !clears(b, geom_reach_m_, lowest)) lowest = lowest_of(b, lowest);
  for (int b : rest_) {
    char& skip = skipped_[static_cast<size_t>(b)];
    skip = skipped_[static_cast<size_t>(m->body_parentid[b])];
    if (skip) continue;
    // Nothing in this subtree can come below the lowest point so far: seen
    // from its parent's origin (the body not even placed), then from its own.
    skip = clears(m->body_parentid[b], reach_from_parent_m_, lowest, b);
    if (skip) continue;
    place_body(b), ++placed_;
    skip = clears(b, reach_m_, lowest);
    if (!skip && !clears(b, geom_reach_m_, lowest)) lowest = lowest_of(b, lowest);
  }
  return lowest;
}

}  // namespace sim
