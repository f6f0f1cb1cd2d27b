#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "retarget/robot.h"
#include "test_util.h"

using namespace retarget;

namespace {
const std::string kMini = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
const std::string kMiniMap = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml";
const std::string kH = std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/ginga_h.xml";
const std::string kHMap = std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/tga_map.yaml";

double deg(double d) { return d * M_PI / 180; }

const Chain& chain(const Morphology& m, const std::string& name) { return test_util::named(m.chains, name); }
}  // namespace

TEST_CASE("Morphology of the small humanoid: lengths, chains, limits, actuators", "[robot]") {
  const ModelPtr m = load_model(kMini);
  const LandmarkMap map = load_landmark_map(kMiniMap, m.get());
  const Morphology mo = describe_robot(m.get(), map, kMini);
  CHECK(mo.name == "ginga_mini");
  CHECK(mo.joints.size() == 20);
  CHECK(mo.actuator_joints.size() == 20);
  CHECK(mj_getTotalmass(m.get()) == Approx(3.81).margin(0.05));
  // Lengths from the MJCF: thigh and shin 0.11 m, hip offset (0, 0.035, -0.025).
  CHECK(mo.segment_lengths[tga::kLeftKnee] == Approx(0.11).margin(1e-9));
  CHECK(mo.segment_lengths[tga::kLeftAnkle] == Approx(0.11).margin(1e-9));
  CHECK(mo.segment_lengths[tga::kLeftHip] == Approx(std::hypot(0.035, 0.025)).margin(1e-9));
  CHECK(mo.segment_lengths[tga::kHead] == Approx(0.014 + 0.042).margin(1e-9));
  CHECK(mo.stand_landmarks[tga::kRoot].z() == Approx(0.275));
  CHECK(chain(mo, "left leg").dofs == 6);
  CHECK(chain(mo, "right arm").dofs == 3);
  CHECK(chain(mo, "head").dofs == 2);
  CHECK(chain(mo, "spine").dofs == 0);
  for (const auto& j : mo.joints)
    if (j.name == "l_knee") {
      CHECK(j.lower == Approx(0));
      CHECK(j.upper == Approx(deg(130)));
      CHECK(j.actuator >= 0);
    }
}

TEST_CASE("Morphology of the full-size humanoid", "[robot]") {
  const ModelPtr m = load_model(kH);
  const Morphology mo = describe_robot(m.get(), load_landmark_map(kHMap, m.get()), kH);
  CHECK(mo.joints.size() == 25);
  CHECK(mj_getTotalmass(m.get()) > 45);
  CHECK(mj_getTotalmass(m.get()) < 70);
  CHECK(chain(mo, "left arm").dofs == 5);  // 3-axis shoulder, elbow, wrist
  CHECK(chain(mo, "spine").dofs == 1);     // the waist
  CHECK(mo.segment_lengths[tga::kLeftKnee] == Approx(0.42).margin(1e-9));
  const double height = mo.stand_landmarks[tga::kHead].z() + 0.095;
  CHECK(height > 1.6);
  CHECK(height < 1.8);
}

TEST_CASE("MuJoCo's own humanoid maps onto TGA-20", "[robot]") {
  const std::string path = "/usr/share/mujoco/model/humanoid/humanoid.xml";
  if (!std::filesystem::exists(path)) {
    WARN("skipped: " << path << " is absent (Debian package libmujoco-samples)");
    return;
  }
  const ModelPtr m = load_model(path);
  const Morphology mo = describe_robot(
      m.get(), load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/mujoco_humanoid/tga_map.yaml", m.get()),
      path);
  CHECK(mo.free_joint >= 0);
  CHECK(chain(mo, "left leg").dofs == 6);
  CHECK(chain(mo, "spine").dofs == 3);
  CHECK(mo.segment_lengths[tga::kLeftKnee] > 0.3);
}

TEST_CASE("Bad landmark maps and models are clear errors", "[robot]") {
  const ModelPtr m = load_model(kMini);
  std::string good = tga::read_file(kMiniMap);
  auto err = [&](const std::string& text) {
    return test_util::error_of([&] { parse_landmark_map(text, "map.yaml", m.get()); });
  };
  auto replace = [](std::string s, const std::string& a, const std::string& b) {
    return s.replace(s.find(a), a.size(), b);
  };
  CHECK(err(good) == "no error");
  CHECK_THAT(err(replace(good, "{site: tga_l_knee}", "{site: nowhere}")),
             Catch::Contains("map.yaml:") && Catch::Contains("no site 'nowhere'"));
  CHECK_THAT(err(replace(good, "{site: tga_l_knee}", "{body: ghost}")), Catch::Contains("no body 'ghost'"));
  CHECK_THAT(err(replace(good, "  left_knee:", "  left_kne:")), Catch::Contains("'left_kne' is not a TGA-20 joint"));
  CHECK_THAT(err(replace(good, "  left_knee: {site: tga_l_knee}\n", "")), Catch::Contains("'left_knee' is not mapped"));
  CHECK_THAT(err(replace(good, "{site: tga_l_knee}", "{site: tga_l_knee, offset: [0, 0, 1]}")),
             Catch::Contains("offset goes with a body"));
  CHECK_THAT(err("landmarks: [\n"), Catch::Contains("invalid YAML"));
  // A model with an unlimited hinge, and one MuJoCo rejects.
  const auto dir = test_util::temp_dir("robot-bad");
  const std::string unlimited = (dir / "unlimited.xml").string(), broken = (dir / "broken.xml").string();
  std::ofstream(unlimited) << "<mujoco><worldbody><body name='b'><freejoint/><geom size='.1'/><body name='c'><joint "
                              "name='spin' type='hinge'/>"
                              "<geom size='.1'/></body></body></worldbody></mujoco>";
  std::ofstream(broken) << "<mujoco><worldbody><body><geom type='box'/></worldbody>";
  const ModelPtr u = load_model(unlimited);
  LandmarkMap lm;
  for (auto& l : lm.landmarks) l.body = 1;
  CHECK_THAT(test_util::error_of([&] { describe_robot(u.get(), lm, unlimited); }),
             Catch::Contains("joint 'spin' has no range"));
  CHECK_THAT(test_util::error_of([&] { load_model(broken); }),
             Catch::Contains("broken.xml") && Catch::Contains("MuJoCo cannot load it"));
}
