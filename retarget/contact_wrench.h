// The ground wrench a motion needs, shared between the soles on the floor
// (docs/method.md s.8a): per sole a normal-force share and a centre of
// pressure (CoP) such that the soles' forces add up to the wrench, every
// CoP inside its own sole. Plain data (no MuJoCo): soles are convex
// polygons in world x, y at floor height.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace retarget {

// The wrench the floor must give, reduced to the floor plane: the force, the
// ZMP (where its horizontal moment vanishes) and the vertical moment about
// the ZMP. zmp is NaN when the floor would carry no weight (force.z <= 0).
struct GroundWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();
  double yaw_moment = 0;
  bool zmp_defined() const { return zmp.allFinite(); }
};
// From a force and a moment about `point` (world), onto the plane z = floor_z.
GroundWrench ground_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& moment, const Eigen::Vector3d& point,
                           double floor_z);

// The wrench with its ZMP put at `to` (a point the soles reach), the same
// force, and the vertical moment about `to` that keeps its vertical moment
// about the old ZMP.
GroundWrench moved_zmp(const GroundWrench& wrench, const Eigen::Vector2d& to);

struct SoleLoad {
  double share = 0;                                 // of the normal force (and of the whole force)
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // share * the wrench's force
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();    // where it acts, on the floor (the sole's centre when unloaded)
  double yaw_moment = 0;                            // share * the wrench's yaw moment, about cop
};

enum class WrenchSplitStatus {
  split,          // the loads add up to the wrench, every CoP inside its sole
  zmp_undefined,  // the floor carries nothing (no ZMP): no loads
  zmp_outside,    // the ZMP lies outside the soles' convex hull: no split can give the wrench
  no_sole,        // no sole on the floor
};

// What a ZMP outside the soles' hull gets.
enum class OutsideZmp {
  report,   // zmp_outside: no split can give the wrench
  nearest,  // moved to the hull's nearest point (the floor gives no more), the vertical moment kept about the ZMP asked
};

struct ContactWrenchOptions {
  // Each CoP at least this share of its sole's inner radius inside the sole,
  // reduced (the same share for both soles) only as far as needed for the
  // ZMP to be reachable.
  double cop_margin_share = 0.25;
  OutsideZmp outside = OutsideZmp::report;
};

struct ContactWrenchSplit {
  WrenchSplitStatus status = WrenchSplitStatus::no_sole;
  std::vector<SoleLoad> soles;  // one per sole given, in order (empty unless split)
  double cop_margin_share = 0;  // the margin share kept (<= the option's)
  double zmp_moved_m = 0;       // OutsideZmp::nearest: how far the ZMP was moved onto the soles' hull
};

// The split of `wrench` between one or two soles (convex polygons, at least
// 3 corners, either orientation). Two soles: the share s of the first is the
// one nearest to where the ZMP lies between the soles' centres
// (polygon_centre) among the shares for which the ZMP lies in s S0 (+)
// (1 - s) S1 (the Minkowski sum of the soles shrunk by the margin); then the
// CoPs nearest to the sole centres moved by one common offset.
ContactWrenchSplit split_ground_wrench(const GroundWrench& wrench,
                                       const std::vector<std::vector<Eigen::Vector2d>>& soles,
                                       const ContactWrenchOptions& options = {});

// The point of the convex polygon (counter-clockwise) nearest to p.
Eigen::Vector2d nearest_in_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace retarget
