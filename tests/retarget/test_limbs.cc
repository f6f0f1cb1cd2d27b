// Legs and arms found from the kinematic tree and the landmark map, not
// from names: a hand-built robot whose bodies and joints are named "a",
// "j1", ..., and the Unitree G1.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "retarget/retarget.h"
#include "retarget/robot.h"
#include "test_util.h"

using namespace retarget;

namespace {

// A floating torso `a` with a waist joint j0 to the pelvis `w` the legs
// hang from (as MuJoCo's humanoid), a neck c with the head and both arms.
// Joints: j0 waist, j1 chest, j2 neck, j3 head; arms j4-j6 and j7-j9; legs
// j10-j13 and j14-j17 (yaw, roll, knee, ankle).
constexpr const char* kOpaqueRobot = R"(<mujoco>
  <default><joint limited="true" range="-1 1"/><geom type="sphere" size="0.03"/></default>
  <worldbody>
    <body name="a" pos="0 0 1"><freejoint/><geom/>
      <body name="w" pos="0 0 -0.1"><joint name="j0" axis="0 0 1"/><geom/>
        <body name="l" pos="0 0.1 -0.05"><joint name="j10" axis="0 0 1"/><geom/>
          <body name="m" pos="0 0 -0.05"><joint name="j11" axis="1 0 0"/><geom/>
            <body name="o" pos="0 0 -0.4"><joint name="j12" axis="0 1 0"/><geom/>
              <body name="p" pos="0 0 -0.4"><joint name="j13" axis="0 1 0"/><geom/></body></body></body></body>
        <body name="q" pos="0 -0.1 -0.05"><joint name="j14" axis="0 0 1"/><geom/>
          <body name="r" pos="0 0 -0.05"><joint name="j15" axis="1 0 0"/><geom/>
            <body name="s" pos="0 0 -0.4"><joint name="j16" axis="0 1 0"/><geom/>
              <body name="t" pos="0 0 -0.4"><joint name="j17" axis="0 1 0"/><geom/></body></body></body></body>
      </body>
      <body name="b" pos="0 0 0.15"><joint name="j1" axis="0 1 0"/><geom/>
        <body name="c" pos="0 0 0.15"><joint name="j2" axis="0 0 1"/><geom/>
          <body name="d" pos="0 0 0.05"><joint name="j3" axis="0 1 0"/><geom/></body>
          <body name="e" pos="0 0.15 0"><joint name="j4" axis="0 1 0"/><geom/>
            <body name="f" pos="0 0 -0.2"><joint name="j5" axis="0 1 0"/><geom/>
              <body name="g" pos="0 0 -0.2"><joint name="j6" axis="1 0 0"/><geom/></body></body></body>
          <body name="h" pos="0 -0.15 0"><joint name="j7" axis="0 1 0"/><geom/>
            <body name="i" pos="0 0 -0.2"><joint name="j8" axis="0 1 0"/><geom/>
              <body name="k" pos="0 0 -0.2"><joint name="j9" axis="1 0 0"/><geom/></body></body></body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
)";

constexpr const char* kOpaqueMap = R"(robot: opaque
landmarks:
  root: {body: w}
  left_hip: {body: l}
  left_knee: {body: o}
  left_ankle: {body: p}
  left_toe: {body: p, offset: [0.1, 0, -0.05]}
  right_hip: {body: q}
  right_knee: {body: s}
  right_ankle: {body: t}
  right_toe: {body: t, offset: [0.1, 0, -0.05]}
  mid_torso: {body: b}
  neck: {body: c}
  head: {body: d, offset: [0, 0, 0.1]}
  left_shoulder: {body: e}
  left_elbow: {body: f}
  left_wrist: {body: g}
  left_finger: {body: g, offset: [0, 0, -0.08]}
  right_shoulder: {body: h}
  right_elbow: {body: i}
  right_wrist: {body: k}
  right_finger: {body: k, offset: [0, 0, -0.08]}
)";

std::vector<std::string> joint_names(const Morphology& robot, const std::vector<int>& joints) {
  std::vector<std::string> out;
  for (int j : joints) out.push_back(robot.joints[static_cast<size_t>(j)].name);
  return out;
}

using Names = std::vector<std::string>;

}  // namespace

TEST_CASE("Legs and arms from the tree: a robot whose names say nothing", "[limbs]") {
  const auto dir = test_util::temp_dir("limbs");
  std::ofstream(dir / "opaque.xml") << kOpaqueRobot;
  const std::string path = (dir / "opaque.xml").string();
  const ModelPtr m = load_model(path);
  const LandmarkMap map = parse_landmark_map(kOpaqueMap, "opaque map", m.get());
  const Morphology robot = describe_robot(m.get(), map, path);
  // The legs below the pelvis both hang from (not the waist j0 above it),
  // left then right; the arms below the neck (not the neck's own j2).
  CHECK(joint_names(robot, limb_joints({m.get(), robot, map}, Limbs::legs)) ==
        Names{"j10", "j11", "j12", "j13", "j14", "j15", "j16", "j17"});
  CHECK(joint_names(robot, limb_joints({m.get(), robot, map}, Limbs::arms)) ==
        Names{"j4", "j5", "j6", "j7", "j8", "j9"});
}

TEST_CASE("Legs and arms from the tree: the shipped robots and the Unitree G1", "[limbs]") {
  const std::string models = std::string(GINGA_SOURCE_DIR) + "/models/";
  const Names mini_legs = {"l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll",
                           "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll"};
  for (const char* name : {"ginga_mini", "ginga_h"}) {
    const std::string path = models + name + "/" + name + ".xml";
    const ModelPtr m = load_model(path);
    const LandmarkMap map = load_landmark_map(models + name + "/tga_map.yaml", m.get());
    const Morphology robot = describe_robot(m.get(), map, path);
    const std::vector<int> legs = limb_joints({m.get(), robot, map}, Limbs::legs);
    CHECK(joint_names(robot, legs) == mini_legs);
    // The joints the TGA-20 leg chains (root to toe) hold, in the same order.
    std::vector<int> chains = test_util::named(robot.chains, "left leg").joints;
    for (int j : test_util::named(robot.chains, "right leg").joints) chains.push_back(j);
    CHECK(legs == chains);
  }
  const std::string g1 = test_util::shared_data("../robots/unitree_g1/g1.xml");
  if (!std::filesystem::exists(g1)) {
    WARN("../shared/robots/unitree_g1 absent: the G1 case is skipped");
    return;
  }
  const ModelPtr m = load_model(g1);
  const LandmarkMap map = load_landmark_map(models + "unitree_g1/tga_map.yaml", m.get());
  const Morphology robot = describe_robot(m.get(), map, g1);
  Names legs, arms;
  for (const char* side : {"left", "right"}) {
    for (const char* j : {"hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll"})
      legs.push_back(std::string(side) + "_" + j + "_joint");
    for (const char* j :
         {"shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw"})
      arms.push_back(std::string(side) + "_" + j + "_joint");
  }
  CHECK(joint_names(robot, limb_joints({m.get(), robot, map}, Limbs::legs)) == legs);
  CHECK(joint_names(robot, limb_joints({m.get(), robot, map}, Limbs::arms)) == arms);
}
