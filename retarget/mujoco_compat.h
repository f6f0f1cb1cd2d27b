// The one place where ginga meets API differences between MuJoCo 2.2.2
// (Debian's) and current 3.x releases.
#pragma once
#include <mujoco/mujoco.h>

namespace retarget {

// A connector geom (capsule, line, arrow) from a to b. mjv_connector came
// in MuJoCo 2.3.7; mjv_makeConnector (2.2.2's) was removed in 3.2.5.
inline void make_connector(mjvGeom* geom, int type, double width, const double a[3], const double b[3]) {
#if mjVERSION_HEADER >= 237
  mjv_connector(geom, type, width, a, b);
#else
  mjv_makeConnector(geom, type, width, a[0], a[1], a[2], b[0], b[1], b[2]);
#endif
}

// Whether the model puts a passive force on a body by gravity compensation
// (body_gravcomp came in MuJoCo 2.3.2; 2.2.2 has none).
inline bool has_gravity_compensation(const mjModel* m) {
#if mjVERSION_HEADER >= 232
  for (int b = 0; b < m->nbody; ++b)
    if (m->body_gravcomp[b] != 0) return true;
#else
  (void)m;
#endif
  return false;
}

}  // namespace retarget
