// The application layer: which robot a user means, and the plan of a dance run.
#include <catch2/catch.hpp>
#include <fstream>

#include "test_util.h"
#include "tga/error.h"
#include "tools/app/dance.h"
#include "tools/app/input_kind.h"
#include "tools/app/job.h"
#include "tools/app/robot_choice.h"

namespace fs = std::filesystem;
using ginga_app::resolve_robot;

namespace {
const std::string kModels = std::string(GINGA_SOURCE_DIR) + "/models",
                  kScenes = std::string(GINGA_SOURCE_DIR) + "/scenes";
bool same(const std::string& a, const std::string& b) { return fs::equivalent(a, b); }
}  // namespace

TEST_CASE("Robots by name, folder or file resolve to the same robot, scene and map", "[app]") {
  const auto by_name = resolve_robot("ginga_h", kModels, kScenes);
  CHECK(by_name.name == "ginga_h");
  CHECK(same(by_name.robot, kModels + "/ginga_h/ginga_h.xml"));
  CHECK(same(by_name.scene, kScenes + "/ginga_h_floor.xml"));
  CHECK(same(by_name.map, kModels + "/ginga_h/tga_map.yaml"));
  for (const std::string& spec : {kModels + "/ginga_h", kModels + "/ginga_h/ginga_h.xml"}) {
    const auto c = resolve_robot(spec, kModels, kScenes);
    CHECK(same(c.robot, by_name.robot));
    CHECK(same(c.scene, by_name.scene));
    CHECK(same(c.map, by_name.map));
  }
  CHECK_THAT(test_util::error_of([] { resolve_robot("ginga_xl", kModels, kScenes); }),
             Catch::Contains("no such robot") && Catch::Contains("ginga_mini"));
}

TEST_CASE("A third-party MJCF: its robot.yaml, a scene.xml beside it, or its own floor", "[app]") {
  if (fs::exists(test_util::shared_data("../robots/unitree_g1/g1.xml"))) {
    const auto g1 = resolve_robot("unitree_g1", kModels, kScenes);
    CHECK(fs::path(g1.robot).filename() == "g1.xml");
    CHECK(fs::path(g1.scene).filename() == "scene.xml");
    CHECK(same(g1.map, kModels + "/unitree_g1/tga_map.yaml"));
    // The MJCF named directly finds the map through the folder naming it.
    CHECK(same(resolve_robot(g1.robot, kModels, kScenes).map, g1.map));
  } else {
    WARN("../shared/robots/unitree_g1 absent: the G1 case is skipped");
  }
  const auto dir = test_util::temp_dir("robot_choice");
  const std::string body =
      "<worldbody><body name='b'><freejoint/><geom type='box' size='.1 .1 .1'/></body></worldbody>";
  std::ofstream(dir / "bare.xml") << "<mujoco>" << body << "</mujoco>";
  CHECK_THAT(test_util::error_of([&] { resolve_robot((dir / "bare.xml").string(), kModels, kScenes); }),
             Catch::Contains("no scene with a floor"));
  std::ofstream(dir / "scene.xml")
      << "<mujoco><include file='bare.xml'/><worldbody><geom type='plane' size='5 5 .1'/></worldbody></mujoco>";
  const auto bare = resolve_robot((dir / "bare.xml").string(), kModels, kScenes);
  CHECK(same(bare.scene, (dir / "scene.xml").string()));
  CHECK(bare.map.empty());  // none: ginga dance proposes one
  std::ofstream(dir / "floored.xml") << "<mujoco><worldbody><geom type=\"plane\" size='5 5 .1'/>" << body.substr(11)
                                     << "</mujoco>";
  CHECK(same(resolve_robot((dir / "floored.xml").string(), kModels, kScenes).scene, (dir / "floored.xml").string()));
}

TEST_CASE("A dance plan: the song beside the recording, or the motion's own beats", "[app]") {
  const auto dir = test_util::temp_dir("dance_plan");
  fs::create_directories(dir / "take");
  std::ofstream(dir / "take" / "skeletons.json") << "{}";
  std::ofstream(dir / "take" / "audio.mp3") << "";
  std::ofstream(dir / "solo.bvh") << "";
  CHECK(ginga_app::song_of_recording((dir / "take").string()) == (dir / "take" / "audio.mp3").string());
  CHECK(ginga_app::song_of_recording((dir / "solo.bvh").string()).empty());
  std::ofstream(dir / "solo.wav") << "";
  CHECK(ginga_app::song_of_recording((dir / "solo.bvh").string()) == (dir / "solo.wav").string());

  ginga_app::DanceRequest q;
  q.recording = (dir / "take").string();
  q.output_dir = (dir / "out").string();
  q.seconds = 12;
  const auto plan = ginga_app::plan_dance(q, kModels, kScenes);
  CHECK(plan.job.beats == (dir / "take" / "audio.mp3").string());
  CHECK_FALSE(plan.job.estimate_beats);
  CHECK(fs::path(plan.job_path).filename() == "take.ginga_mini.job.yaml");
  CHECK(ginga_app::dance_files(plan.job_path).report == (dir / "out" / "take.ginga_mini.check.json").string());
  q.recording = (dir / "solo.bvh").string();
  fs::remove(dir / "solo.wav");
  q.robot = "ginga_h";
  const auto solo = ginga_app::plan_dance(q, kModels, kScenes);
  CHECK(solo.job.estimate_beats);
  CHECK(solo.job.beats.empty());
}

TEST_CASE("The robots offered: models/ folders with a map, sorted, each with its floor scene", "[app]") {
  const auto robots = ginga_app::available_robots(kModels, kScenes);
  REQUIRE(robots.size() >= 2);  // the shared robots (mujoco_humanoid, unitree_g1) too when ../shared is there
  CHECK(robots[0].name == "ginga_h");
  CHECK(robots[1].name == "ginga_mini");
  CHECK(same(robots[1].scene, kScenes + "/ginga_mini_floor.xml"));
  for (size_t i = 0; i < robots.size(); ++i) {
    CHECK((fs::exists(robots[i].robot) && fs::exists(robots[i].scene) && fs::exists(robots[i].map)));
    if (i > 0) CHECK(robots[i - 1].name < robots[i].name);
  }
}

TEST_CASE("Input kinds from the parsed file, not its name", "[app]") {
  using ginga_app::InputKind;
  const fs::path dir = test_util::temp_dir("view-kinds");
  auto write = [&](const std::string& name, const std::string& text) {
    tga::write_file_atomic((dir / name).string(), text);
    return (dir / name).string();
  };
  CHECK(ginga_app::kind_of_input(kScenes + "/samba_mini.yaml") == InputKind::job);
  CHECK(ginga_app::kind_of_input(write(
            "m.yaml", "# format: ginga-tga-model in a comment\nformat: ginga-tga-model\n")) == InputKind::tga_model);
  // The words in a comment do not make a model.
  CHECK(ginga_app::kind_of_input(write("j.yaml", "# not a format: ginga-tga-model\ndance: {reference: samba}\n")) ==
        InputKind::job);
  CHECK(ginga_app::kind_of_input(write("t.json", "{\"format\": \"ginga-trajectory\", \"version\": 1}")) ==
        InputKind::trajectory);
  CHECK(ginga_app::kind_of_input(write("r.json", "{\"length\": 2, \"skeletons\": []}")) == InputKind::recording);
  CHECK(ginga_app::kind_of_input(write("d.bvh", "HIERARCHY\n")) == InputKind::recording);
  CHECK_THAT(
      test_util::error_of([&] { ginga_app::kind_of_input(write("c.json", "{\"format\": \"ginga-check-report\"}")); }),
      Catch::Contains("ginga-check-report"));
  CHECK_THAT(test_util::error_of([&] { ginga_app::kind_of_input(write("x.yaml", "format: other\n")); }),
             Catch::Contains("x.yaml:1"));
  CHECK_THAT(test_util::error_of([&] { ginga_app::kind_of_input(write("x.txt", "")); }), Catch::Contains("x.txt"));
  // JSON is read only as far as its top-level "format": a nested one is not it, a later one is.
  CHECK(ginga_app::kind_of_input(write("n.json", "{\"meta\": {\"format\": \"ginga-trajectory\"}}")) ==
        InputKind::recording);
  CHECK(ginga_app::kind_of_input(write("a.json", "[{\"format\": \"ginga-trajectory\"}]")) == InputKind::recording);
  CHECK(ginga_app::kind_of_input(write("l.json", "{\"a\": [1, [2, {\"b\": 3}]], \"format\": \"ginga-trajectory\"}")) ==
        InputKind::trajectory);
  for (const char* value : {"{}", "[]", "null", "1"})
    CHECK_THAT(test_util::error_of(
                   [&] { ginga_app::kind_of_input(write("f.json", std::string("{\"format\": ") + value + "}")); }),
               Catch::Contains("must be a string"));
  CHECK_THAT(test_util::error_of([&] { ginga_app::kind_of_input(write("s.json", "{\"a\": [1,, \"format\": 2}")); }),
             Catch::Contains("s.json") && Catch::Contains("syntax error"));
  CHECK_THAT(test_util::error_of([&] { ginga_app::kind_of_input(write("o.json", "{\"a\": 1e999, \"format\": 2}")); }),
             Catch::Contains("o.json") && Catch::Contains("out of range"));
}
