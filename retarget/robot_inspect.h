// What a robot file offers ginga, read from its mjModel alone (ginga robot
// inspect / robot map): its joints and actuators, the feet it stands on, its
// size, and a TGA-20 landmark map proposed from the kinematic tree.
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "retarget/actuator.h"
#include "retarget/floor.h"
#include "retarget/robot.h"

namespace retarget {

// The feet the robot stands on in the stand pose: the bodies whose
// floor-colliding geoms are lowest (within 1 cm), split left/right by the
// floating base's lateral axis (y).
struct CollisionFeet {
  std::array<int, 2> body{-1, -1};  // left, right: the common ancestor of that side's lowest geoms' bodies
  std::array<std::vector<int>, 2> geoms;
  double sole_z = 0;  // their lowest point (world)
  bool found() const { return body[0] > 0 && body[1] > 0; }
};
CollisionFeet find_collision_feet(const mjModel* m, const mjData* stand);

// The floating base's body (the free joint's), else body 1.
int base_body(const mjModel* m);
// Highest point of any geom minus the soles' lowest point, stand pose (m).
double standing_height(const mjModel* m, const mjData* stand, const CollisionFeet& feet);

// A landmark map proposed from the kinematic tree, for review: legs are the
// chains from the legs' branch body to the collision feet; arms the longest
// other chains on each side; the head the highest body above the arms'
// branch (or the top of that body); joint centres where joint axes meet.
// Landmarks it cannot place stay unmapped, with the reason in `notes`.
struct ProposedMap {
  LandmarkMap map;
  std::vector<std::string> notes;
};
ProposedMap propose_landmark_map(const mjModel* m);

// The map as YAML (bodies with offsets), `comment` lines first (# added).
std::string format_landmark_map(const mjModel* m, const LandmarkMap& map, const std::vector<std::string>& comment);

}  // namespace retarget
