// The floor and what stands on it: which robot geoms can touch the floor,
// their exact lowest points and footprints, and a pose put on the floor.
// Visual geoms (contype = conaffinity = 0, as Menagerie writes them) never
// count: only what MuJoCo would collide with the floor holds the robot up.
#pragma once
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

namespace retarget {

// A robot geom MuJoCo can collide with some world geom (the floor): by
// contype/conaffinity, or named in an explicit <pair>. In a model without
// world geoms (a robot file alone), against a default floor (contype =
// conaffinity = 1).
bool collides_with_floor(const mjModel* m, int geom);

// The point of a geom farthest along `direction` (world, after
// mj_kinematics): exact for primitives and for meshes (their vertices:
// MuJoCo collides with their convex hull); planes and height fields by
// their bounding sphere.
Eigen::Vector3d geom_support_point(const mjModel* m, const mjData* d, int geom, const Eigen::Vector3d& direction);

// Lowest point (z) of one geom in the state d: its support point downwards.
double geom_bottom_z(const mjModel* m, const mjData* d, int geom);

// Lowest point (z) of the robot's floor-colliding geoms at qpos (d's qpos
// and kinematics are set to it); +inf when no robot geom collides.
double lowest_geom_z(const mjModel* m, mjData* d, const double* qpos);

// Puts the pose qpos on the floor (z = 0): d->qpos = qpos with the floating
// base raised by the returned lift so the lowest floor-colliding geom
// touches it; kinematics done. Fixed-base robots are left where they are
// (lift 0).
double put_on_floor(const mjModel* m, mjData* d, const double* qpos);

// Where a geom bears on the floor, in the plane (after mj_kinematics): a
// box's bottom corners, a capsule's ends, a mesh's vertices within 2 mm of
// its lowest one, else its centre.
void geom_footprint(const mjModel* m, const mjData* d, int geom, std::vector<Eigen::Vector2d>& out);

}  // namespace retarget
