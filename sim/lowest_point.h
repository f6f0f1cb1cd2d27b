// The lowest point of a robot's floor-colliding geoms, pose after pose (the
// reference's floor check, one value per frame): the same number, bit for
// bit, as mj_kinematics followed by geom_bottom_z over every such geom, for
// less work. The bodies that carry the feet are placed first; any other
// subtree is placed only while the ball that holds all its geoms, whatever
// its joints do, reaches below the lowest point found so far: an arm held
// high is never placed. The bodies placed get the operations mj_kinematics
// applies (MuJoCo's own functions, in its order), checked bit for bit
// against mj_kinematics on test poses when built; if they ever differ, every
// pose runs the whole mj_kinematics instead.
#pragma once
#include <mujoco/mujoco.h>

#include <vector>

#include "retarget/robot.h"

namespace sim {

class LowestPoint {
 public:
  // `feet`: the bodies the robot stands on (their ancestors are placed first).
  LowestPoint(const mjModel* m, const std::vector<int>& feet);
  // min over the floor-colliding geoms of geom_bottom_z in the pose qpos
  // (m->nq values); +inf without such geoms.
  double operator()(const double* qpos);
  // The partial placement matched mj_kinematics on the test poses (else
  // every pose runs mj_kinematics).
  bool partial() const { return partial_; }
  // Bodies placed by the last call (all of them without the partial placement).
  int placed_bodies() const { return placed_; }

 private:
  void place_body(int b);
  bool matches_kinematics();
  double lowest_of(int b, double lowest) const;
  // The ball of radius reach_m[of] about body `origin`'s origin lies above the lowest point.
  bool clears(int origin, const std::vector<double>& reach_m, double lowest, int of = -1) const;
  const mjModel* m_;
  retarget::DataPtr d_;
  std::vector<std::vector<int>> floor_geoms_;  // per body
  std::vector<double> reach_m_;                // per body: its subtree's geoms within this of its origin
  std::vector<double> reach_from_parent_m_;    // ... and of its parent's
  std::vector<double> geom_reach_m_;           // per body: its own geoms within this of its origin
  std::vector<int> first_, rest_;              // the feet's chains, the other bodies (each in index order)
  std::vector<int> feet_;
  std::vector<char> is_foot_;  // per body
  std::vector<char> skipped_;  // per body, this pose
  bool partial_ = false;
  int placed_ = 0;
};

}  // namespace sim
