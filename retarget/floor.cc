#include "retarget/floor.h"

#include <algorithm>
#include <cmath>

#include "retarget/robot.h"

namespace retarget {

namespace {

bool filters_allow(const mjModel* m, int a, int b) {
  return (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
}

// World z of a mesh vertex (mesh frame = geom frame in a compiled model).
double vertex_z(const mjModel* m, const mjData* d, int g, int v) {
  const float* p = m->mesh_vert + 3 * v;
  const double* x = d->geom_xpos + 3 * g;
  const double* r = d->geom_xmat + 9 * g;
  return x[2] + r[6] * p[0] + r[7] * p[1] + r[8] * p[2];
}

}  // namespace

bool collides_with_floor(const mjModel* m, int g) {
  if (m->geom_bodyid[g] == 0) return false;
  bool world_geoms = false;
  for (int w = 0; w < m->ngeom; ++w) {
    if (m->geom_bodyid[w] != 0) continue;
    world_geoms = true;
    if (filters_allow(m, g, w)) return true;
  }
  // A robot file without a floor: the floor it will be put on is MuJoCo's
  // default plane (contype = conaffinity = 1).
  if (!world_geoms && ((m->geom_contype[g] & 1) || (m->geom_conaffinity[g] & 1))) return true;
  for (int p = 0; p < m->npair; ++p) {
    const int a = m->pair_geom1[p], b = m->pair_geom2[p];
    if ((a == g && m->geom_bodyid[b] == 0) || (b == g && m->geom_bodyid[a] == 0)) return true;
  }
  return false;
}

Eigen::Vector3d geom_support_point(const mjModel* m, const mjData* d, int g, const Eigen::Vector3d& dir) {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->geom_xmat + 9 * g);
  const Eigen::Vector3d x(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  const Eigen::Vector3d u = (r.transpose() * dir).normalized();
  const double* s = m->geom_size + 3 * g;
  auto sign = [](double v) { return v > 1e-12 ? 1.0 : v < -1e-12 ? -1.0 : 0.0; };
  Eigen::Vector3d local = Eigen::Vector3d::Zero();
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: local = s[0] * u; break;
    case mjGEOM_CAPSULE: local = Eigen::Vector3d(0, 0, sign(u.z()) * s[1]) + s[0] * u; break;
    case mjGEOM_CYLINDER: {
      const double radial = std::hypot(u.x(), u.y());
      local = Eigen::Vector3d(radial > 1e-12 ? s[0] * u.x() / radial : 0, radial > 1e-12 ? s[0] * u.y() / radial : 0,
                              sign(u.z()) * s[1]);
      break;
    }
    case mjGEOM_BOX: local = Eigen::Vector3d(sign(u.x()) * s[0], sign(u.y()) * s[1], sign(u.z()) * s[2]); break;
    case mjGEOM_ELLIPSOID: {
      const Eigen::Vector3d e(s[0], s[1], s[2]);
      local = e.cwiseProduct(e).cwiseProduct(u) / e.cwiseProduct(u).norm();
      break;
    }
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      double best = -INFINITY;
      for (int v = m->mesh_vertadr[mesh]; v < m->mesh_vertadr[mesh] + m->mesh_vertnum[mesh]; ++v) {
        const Eigen::Vector3d p(m->mesh_vert[3 * v], m->mesh_vert[3 * v + 1], m->mesh_vert[3 * v + 2]);
        if (p.dot(u) > best) best = p.dot(u), local = p;
      }
      break;
    }
    default: local = m->geom_rbound[g] * u; break;
  }
  return x + r * local;
}

double geom_bottom_z(const mjModel* m, const mjData* d, int g) {
  return geom_support_point(m, d, g, -Eigen::Vector3d::UnitZ()).z();
}

double lowest_geom_z(const mjModel* m, mjData* d, const double* qpos) {
  mju_copy(d->qpos, qpos, m->nq);
  mj_kinematics(m, d);
  double lowest = INFINITY;
  for (int g = 0; g < m->ngeom; ++g)
    if (collides_with_floor(m, g)) lowest = std::min(lowest, geom_bottom_z(m, d, g));
  return lowest;
}

double put_on_floor(const mjModel* m, mjData* d, const double* qpos) {
  const int fj = free_joint_of(m);
  const double lowest = lowest_geom_z(m, d, qpos);
  const double lift = fj >= 0 && std::isfinite(lowest) ? -lowest : 0;
  if (lift != 0) {
    d->qpos[m->jnt_qposadr[fj] + 2] += lift;
    mj_kinematics(m, d);
  }
  return lift;
}

void geom_footprint(const mjModel* m, const mjData* d, int g, std::vector<Eigen::Vector2d>& out) {
  const double* x = d->geom_xpos + 3 * g;
  const double* r = d->geom_xmat + 9 * g;
  const double* sz = m->geom_size + 3 * g;
  auto add = [&](double a, double b, double c) {
    out.emplace_back(x[0] + r[0] * a + r[1] * b + r[2] * c, x[1] + r[3] * a + r[4] * b + r[5] * c);
  };
  if (m->geom_type[g] == mjGEOM_BOX) {
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) add(sx * sz[0], sy * sz[1], -sz[2]);
  } else if (m->geom_type[g] == mjGEOM_CAPSULE) {
    add(0, 0, -sz[1]), add(0, 0, sz[1]);
  } else if (m->geom_type[g] == mjGEOM_MESH) {
    const int mesh = m->geom_dataid[g], first = m->mesh_vertadr[mesh], last = first + m->mesh_vertnum[mesh];
    const double bottom = geom_bottom_z(m, d, g);
    for (int v = first; v < last; ++v)
      if (vertex_z(m, d, g, v) < bottom + 0.002) {
        const float* p = m->mesh_vert + 3 * v;
        add(p[0], p[1], p[2]);
      }
  } else {
    add(0, 0, 0);
  }
}

}  // namespace retarget
