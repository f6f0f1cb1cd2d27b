// Robot files read by ginga alone: actuator kinds, collision feet, the
// proposed TGA-20 map, what a legs-only robot lacks, degenerate maps.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "retarget/robot_inspect.h"
#include "test_util.h"

using namespace retarget;

namespace {

const std::string kModels = std::string(GINGA_SOURCE_DIR) + "/models/";
const std::string kG1 = std::string(GINGA_SHARED_DATA) + "/../robots/unitree_g1/g1.xml";

std::string write(const std::string& dir_name, const std::string& file, const std::string& text) {
  const auto path = test_util::temp_dir(dir_name) / file;
  std::ofstream(path) << text;
  return path.string();
}

// Pelvis and two 6-dof legs with box feet; no trunk, no arms.
const char* kLegsOnly = R"(<mujoco model="legs_only"><compiler angle="degree" autolimits="true"/>
<default><joint range="-90 90"/><geom contype="1" conaffinity="1"/></default>
<worldbody><body name="pelvis" pos="0 0 0.5"><freejoint/><geom type="box" size="0.05 0.1 0.03"/>
 <body name="l_hip" pos="0 0.06 -0.03"><joint name="l_hip_yaw" axis="0 0 1"/><joint name="l_hip_roll" axis="1 0 0"/><joint name="l_hip_pitch" axis="0 1 0"/>
  <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
  <body name="l_shin" pos="0 0 -0.2"><joint name="l_knee" axis="0 1 0" range="0 130"/><geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
   <body name="l_foot" pos="0 0 -0.2"><joint name="l_ankle_pitch" axis="0 1 0"/><joint name="l_ankle_roll" axis="1 0 0"/>
    <geom type="box" pos="0.02 0 -0.04" size="0.06 0.03 0.01"/></body></body></body>
 <body name="r_hip" pos="0 -0.06 -0.03"><joint name="r_hip_yaw" axis="0 0 1"/><joint name="r_hip_roll" axis="1 0 0"/><joint name="r_hip_pitch" axis="0 1 0"/>
  <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
  <body name="r_shin" pos="0 0 -0.2"><joint name="r_knee" axis="0 1 0" range="0 130"/><geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
   <body name="r_foot" pos="0 0 -0.2"><joint name="r_ankle_pitch" axis="0 1 0"/><joint name="r_ankle_roll" axis="1 0 0"/>
    <geom type="box" pos="0.02 0 -0.04" size="0.06 0.03 0.01"/></body></body></body>
</body></worldbody></mujoco>)";

const std::vector<int> kNoTrunkNoArms = {tga::kMidTorso,   tga::kNeck,       tga::kHead,       tga::kLeftShoulder,
                                         tga::kLeftElbow,  tga::kLeftWrist,  tga::kLeftFinger, tga::kRightShoulder,
                                         tga::kRightElbow, tga::kRightWrist, tga::kRightFinger};

const char* kLegsMap = R"(robot: legs_only
landmarks:
  root: {body: pelvis, offset: [0, 0, -0.03]}
  left_hip: {body: l_hip}
  left_knee: {body: l_shin}
  left_ankle: {body: l_foot}
  left_toe: {body: l_foot, offset: [0.08, 0, -0.045]}
  right_hip: {body: r_hip}
  right_knee: {body: r_shin}
  right_ankle: {body: r_foot}
  right_toe: {body: r_foot, offset: [0.08, 0, -0.045]}
)";

// Third-party files: tests skip with a message when they are absent.
bool present(const std::string& path, const char* where) {
  if (std::filesystem::exists(path)) return true;
  WARN("skipped: " << path << " is absent (" << where << ")");
  return false;
}

Vec3 world(const mjModel* m, const Landmark& l) {
  DataPtr d = make_data(m);
  const std::vector<double> q = stand_qpos(m);
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m, d.get());
  return landmark_position(m, d.get(), l);
}

}  // namespace

TEST_CASE("Actuator kinds from their gain and bias, with gear and limits", "[robot]") {
  const std::string path = write("robot-actuators", "a.xml", R"(<mujoco><worldbody><body><freejoint/><geom size=".1"/>
    <body><joint name="j1" axis="0 1 0" range="-1 1" limited="true"/><geom size=".05"/></body>
    <body><joint name="j2" axis="0 1 0" range="-1 1" limited="true"/><geom size=".05"/></body></body></worldbody>
    <actuator>
      <motor name="m" joint="j1" gear="50" ctrlrange="-2 2" ctrllimited="true"/>
      <position name="p" joint="j1" kp="120"/>
      <velocity name="v" joint="j2" kv="3"/>
      <general name="g1style" joint="j2" gainprm="500" biastype="affine" biasprm="0 -500 -43" forcerange="-88 88" forcelimited="true"/>
      <general name="spring" joint="j2" gainprm="1" biastype="affine" biasprm="0.5 -10 0"/>
    </actuator></mujoco>)");
  const ModelPtr m = load_model(path);
  const ActuatorModel motor = actuator_model(m.get(), 0), pos = actuator_model(m.get(), 1),
                      vel = actuator_model(m.get(), 2);
  const ActuatorModel g1 = actuator_model(m.get(), 3), spring = actuator_model(m.get(), 4);
  CHECK(motor.kind == ActuatorKind::motor);
  CHECK(motor.gear == 50);
  CHECK((motor.ctrl_limited && motor.ctrl_min == -2 && motor.ctrl_max == 2));
  CHECK(motor.target == "j1");
  CHECK(pos.kind == ActuatorKind::position_servo);
  CHECK(pos.kp == 120);
  CHECK(pos.kv == 0);
  CHECK(vel.kind == ActuatorKind::velocity_servo);
  CHECK(vel.kv == 3);
  // Menagerie's G1 writes its position servos as <general> with an affine bias.
  CHECK(g1.kind == ActuatorKind::position_servo);
  CHECK(g1.kp == 500);
  CHECK(g1.kv == 43);
  CHECK((g1.force_limited && g1.force_min == -88 && g1.force_max == 88));
  CHECK(spring.kind == ActuatorKind::general_affine);
}

TEST_CASE("Support points are exact, and only floor-colliding geoms make feet", "[robot]") {
  // Sphere feet 2 cm below the ankles; a visual (contype 0) box hangs lower
  // than either and must not count; a tilted mesh tetrahedron on the head.
  const std::string path = write("robot-feet", "f.xml", R"(<mujoco><asset>
      <mesh name="tet" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/></asset>
    <worldbody><geom name="floor" type="plane" size="5 5 .1"/>
    <body name="base" pos="0 0 0.6"><freejoint/><geom type="box" size=".05 .1 .05"/>
      <geom name="visual" type="box" size=".02 .02 .02" pos="0.2 0 -0.65" contype="0" conaffinity="0"/>
      <body name="head" pos="0 0 0.1" euler="0 30 0"><geom name="tet" type="mesh" mesh="tet"/></body>
      <body name="lf" pos="0 0.1 -0.5"><joint axis="0 1 0" range="-1 1" limited="true"/><geom size=".01" pos="0 0 -0.02"/><geom size=".01" pos="0.1 0 -0.02"/></body>
      <body name="rf" pos="0 -0.1 -0.5"><joint axis="0 1 0" range="-1 1" limited="true"/><geom size=".01" pos="0 0 -0.02"/></body>
    </body></worldbody></mujoco>)");
  const ModelPtr m = load_model(path);
  DataPtr d = make_data(m.get());
  mj_kinematics(m.get(), d.get());
  const CollisionFeet feet = find_collision_feet(m.get(), d.get());
  REQUIRE(feet.found());
  CHECK(body_name(m.get(), feet.body[0]) == "lf");
  CHECK(body_name(m.get(), feet.body[1]) == "rf");
  CHECK(feet.geoms[0].size() == 2);
  CHECK(feet.sole_z == Approx(0.6 - 0.5 - 0.03).margin(1e-12));
  // The tetrahedron's top vertex: (0, 0, 0.1) or (0.1, 0, 0) turned 30 deg about y.
  const double s = std::sin(M_PI / 6), c = std::cos(M_PI / 6);
  const double top = 0.7 + std::max({0.0, -0.1 * s, 0.1 * c});
  CHECK(geom_support_point(m.get(), d.get(), mj_name2id(m.get(), mjOBJ_GEOM, "tet"), Vec3::UnitZ()).z() ==
        Approx(top).margin(1e-6));
  CHECK(standing_height(m.get(), d.get(), feet) == Approx(top - feet.sole_z).margin(1e-6));
  CHECK_FALSE(collides_with_floor(m.get(), mj_name2id(m.get(), mjOBJ_GEOM, "visual")));
  CHECK(collides_with_floor(m.get(), mj_name2id(m.get(), mjOBJ_GEOM, "tet")));
}

TEST_CASE("The proposed map of the shipped robots puts every landmark on the shipped map's body", "[robot]") {
  for (const char* name : {"ginga_mini", "ginga_h"}) {
    INFO(name);
    const std::string path = kModels + name + "/" + name + ".xml";
    const ModelPtr m = load_model(path);
    const LandmarkMap shipped = load_landmark_map(kModels + name + "/tga_map.yaml", m.get());
    const ProposedMap p = propose_landmark_map(m.get());
    CHECK(p.notes.empty());
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      INFO(tga::tga20_name(j));
      const Landmark& a = p.map.landmarks[static_cast<size_t>(j)];
      const Landmark& b = shipped.landmarks[static_cast<size_t>(j)];
      REQUIRE(a.mapped());
      CHECK(body_name(m.get(), landmark_body(m.get(), a)) == body_name(m.get(), landmark_body(m.get(), b)));
      // Joint centres, the head and the limb ends where the sites are.
      if (j != tga::kRoot && j != tga::kMidTorso) CHECK((world(m.get(), a) - world(m.get(), b)).norm() < 0.015);
    }
    // Written out, it reads back as the same map and describe_robot takes it.
    const LandmarkMap again =
        parse_landmark_map(format_landmark_map(m.get(), p.map, {"test"}), "proposed.yaml", m.get());
    for (int j = 0; j < tga::kTga20JointCount; ++j)
      CHECK((world(m.get(), again.landmarks[static_cast<size_t>(j)]) -
             world(m.get(), p.map.landmarks[static_cast<size_t>(j)]))
                .norm() < 1e-4);
    CHECK_NOTHROW(describe_robot(m.get(), again, path));
  }
}

TEST_CASE("MuJoCo's humanoid: the proposed map's bodies are those of its shipped map", "[robot]") {
  const std::string path = "/usr/share/mujoco/model/humanoid/humanoid.xml";
  if (!present(path, "Debian package libmujoco-samples")) return;
  const ModelPtr m = load_model(path);
  const LandmarkMap shipped = load_landmark_map(kModels + "mujoco_humanoid/tga_map.yaml", m.get());
  const ProposedMap p = propose_landmark_map(m.get());
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    INFO(tga::tga20_name(j));
    REQUIRE(p.map.landmarks[static_cast<size_t>(j)].mapped());
    CHECK(body_name(m.get(), p.map.landmarks[static_cast<size_t>(j)].body) ==
          body_name(m.get(), shipped.landmarks[static_cast<size_t>(j)].body));
  }
}

TEST_CASE("Unitree G1: proposed and shipped maps load and describe it", "[robot][g1]") {
  if (!present(kG1, "../shared/robots is not on this machine")) return;
  const ModelPtr m = load_model(kG1);
  const ProposedMap p = propose_landmark_map(m.get());
  const LandmarkMap proposed = parse_landmark_map(format_landmark_map(m.get(), p.map, {}), "proposed.yaml", m.get());
  const LandmarkMap shipped = load_landmark_map(kModels + "unitree_g1/tga_map.yaml", m.get());
  for (const LandmarkMap* map : {&proposed, &shipped}) {
    const Morphology mo = describe_robot(m.get(), *map, kG1);
    CHECK(test_util::named(mo.chains, "left leg").dofs == 6);
    CHECK(test_util::named(mo.chains, "right arm").dofs == 7);
    CHECK(test_util::named(mo.chains, "spine").dofs == 3);
    CHECK(test_util::named(mo.chains, "head").dofs == 0);  // the G1's head is fixed to its torso
  }
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    INFO(tga::tga20_name(j));
    CHECK((world(m.get(), proposed.landmarks[static_cast<size_t>(j)]) -
           world(m.get(), shipped.landmarks[static_cast<size_t>(j)]))
              .norm() < 0.06);
  }
  DataPtr d = make_data(m.get());
  const std::vector<double> q = stand_qpos(m.get());
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m.get(), d.get());
  const CollisionFeet feet = find_collision_feet(m.get(), d.get());
  CHECK(body_name(m.get(), feet.body[0]) == "left_ankle_roll_link");
  CHECK(body_name(m.get(), feet.body[1]) == "right_ankle_roll_link");
  CHECK(feet.geoms[0].size() == 4);                      // the four sole spheres, not the visual mesh
  CHECK(standing_height(m.get(), d.get(), feet) > 1.2);  // "1.3 m" (shared README)
  CHECK(standing_height(m.get(), d.get(), feet) < 1.4);
  for (int a = 0; a < m->nu; ++a) CHECK(actuator_model(m.get(), a).kind == ActuatorKind::position_servo);
}

TEST_CASE("A legs-only robot: described, and refused for what it lacks", "[robot]") {
  const std::string path = write("robot-legs", "legs.xml", kLegsOnly);
  const ModelPtr m = load_model(path);
  const ProposedMap p = propose_landmark_map(m.get());
  CHECK(unmapped_landmarks(p.map) == kNoTrunkNoArms);
  REQUIRE_FALSE(p.notes.empty());
  CHECK_THAT(p.notes.front(), Catch::Contains("no arms"));
  CHECK(body_name(m.get(), p.map.landmarks[tga::kLeftKnee].body) == "l_shin");
  CHECK(body_name(m.get(), p.map.landmarks[tga::kRightToe].body) == "r_foot");
  CHECK(world(m.get(), p.map.landmarks[tga::kRightHip]).isApprox(Vec3(0, -0.06, 0.47), 1e-6));
  // Its map names what it lacks, all of it, and nothing incidental.
  const std::string err = test_util::error_of([&] { parse_landmark_map(kLegsMap, "legs_map.yaml", m.get()); });
  CHECK_THAT(err, Catch::Contains("legs_map.yaml:") && Catch::Contains("11 TGA-20 landmarks") &&
                      Catch::Contains(landmark_names(kNoTrunkNoArms)));
  const LandmarkMap partial = parse_landmark_map(kLegsMap, "legs_map.yaml", m.get(), MapCoverage::partial);
  CHECK(unmapped_landmarks(partial) == kNoTrunkNoArms);
  CHECK_THAT(test_util::error_of([&] { describe_robot(m.get(), partial, path); }),
             Catch::Contains("no site or body for the TGA-20 landmarks mid_torso, neck"));
  // The trunk and arms parked on the pelvis: rejected, naming them.
  std::string parked = kLegsMap;
  for (int j : kNoTrunkNoArms)
    parked += "  " + std::string(tga::tga20_name(j)) + ": {body: pelvis, offset: [0, " + std::to_string(0.01 * j) +
              ", 0.1]}\n";
  const std::string e =
      test_util::error_of([&] { describe_robot(m.get(), parse_landmark_map(parked, "parked.yaml", m.get()), path); });
  CHECK_THAT(e, Catch::Contains("degenerate landmark map") &&
                    Catch::Contains("left arm: no joint of its own moves left_elbow, left_wrist, left_finger") &&
                    Catch::Contains("right arm: no joint of its own moves right_elbow, right_wrist, right_finger"));
}

TEST_CASE("Degenerate landmark maps are refused, naming the landmarks", "[robot]") {
  const std::string path = kModels + "ginga_mini/ginga_mini.xml";
  const ModelPtr m = load_model(path);
  const std::string good = tga::read_file(kModels + "ginga_mini/tga_map.yaml");
  auto replace = [](std::string s, const std::string& a, const std::string& b) {
    return s.replace(s.find(a), a.size(), b);
  };
  auto err = [&](const std::string& text) {
    return test_util::error_of([&] { describe_robot(m.get(), parse_landmark_map(text, "map.yaml", m.get()), path); });
  };
  CHECK(err(good) == "no error");
  // The left arm on the pelvis, at distinct points: no chain of joints.
  std::string parked = good;
  int k = 0;
  for (const std::string s : {"tga_l_shoulder", "tga_l_elbow", "tga_l_wrist", "tga_l_finger"})
    parked = replace(parked, "{site: " + s + "}", "{body: pelvis, offset: [0, 0.0" + std::to_string(++k) + ", 0]}");
  CHECK_THAT(err(parked),
             Catch::Contains("map.yaml") &&
                 Catch::Contains(
                     "left arm: no joint of its own moves left_elbow, left_wrist, left_finger (on body 'pelvis')"));
  // Several landmarks at one point.
  const std::string same =
      replace(replace(good, "{site: tga_l_elbow}", "{body: pelvis}"), "{site: tga_l_shoulder}", "{body: pelvis}");
  CHECK_THAT(err(same), Catch::Contains("'left_elbow' and 'left_shoulder' are at the same point (0.0 mm apart)"));
  // One arm mapped twice.
  CHECK_THAT(err(replace(good, "{site: tga_r_elbow}", "{site: tga_l_elbow}")),
             Catch::Contains("'left_elbow' and 'right_elbow' are both on body 'l_forearm'"));
  // Not a point.
  CHECK_THAT(test_util::error_of([&] {
               parse_landmark_map(replace(good, "{site: tga_l_knee}", "{body: l_shin, offset: [0, .nan, 0]}"),
                                  "map.yaml", m.get());
             }),
             Catch::Contains("map.yaml:") && Catch::Contains("landmarks.left_knee.offset: not a finite number"));
  CHECK_THAT(test_util::error_of([&] {
               parse_landmark_map(replace(good, "{site: tga_l_knee}", "{body: l_shin, offset: [.inf, 0, 0]}"),
                                  "map.yaml", m.get());
             }),
             Catch::Contains("not a finite number"));
}
