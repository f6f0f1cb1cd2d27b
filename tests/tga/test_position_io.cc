#include <sys/stat.h>
#include <catch2/catch.hpp>

#include <fstream>

#include "test_util.h"
#include "tga/error.h"
#include "tga/import.h"

using namespace tga;

namespace {
Recording line_motion(int frames, double rate) {
  Recording r;
  r.joint_names = {"a", "b"};
  r.frame_rate_hz = rate;
  for (int f = 0; f < frames; ++f) {
    const double t = f / rate;
    r.positions.emplace_back(0.1 + 0.5 * t, -0.2 * t, 1.0);
    r.positions.emplace_back(0.3, 0.25 * t, 1.5 - 0.1 * t);
  }
  return r;
}

std::string csv_error(const std::string& text) {
  return test_util::error_of([&] { parse_position_csv(text, "bad.csv", std::nullopt, std::nullopt); });
}
}  // namespace

TEST_CASE("CSV write -> read round trip", "[csv]") {
  const Recording a = line_motion(50, 100);
  const Recording b = parse_position_csv(format_position_csv(a), "rt.csv", std::nullopt, std::nullopt);
  REQUIRE(b.joint_names == a.joint_names);
  REQUIRE(b.frames() == a.frames());
  CHECK(b.frame_rate_hz == Approx(100).epsilon(1e-9));
  CHECK(b.source.units == "m");
  CHECK_FALSE(b.source.units_guessed);
  for (size_t i = 0; i < a.positions.size(); ++i) CHECK((a.positions[i] - b.positions[i]).norm() < 1e-6);
}

TEST_CASE("CSV units and up axis come from the header or arguments or a guess", "[csv]") {
  const std::string body = "time,p.x,p.y,p.z,q.x,q.y,q.z\n0,0,0,0,0,170,0\n0.5,1,0,0,0,170,0\n";
  const Recording cm_y = parse_position_csv("# units: cm\n# up: y\n" + body, "u.csv", std::nullopt, std::nullopt);
  CHECK(cm_y.at(0, 1).isApprox(Vec3(0, 0, 1.7)));  // y up -> z up, cm -> m
  CHECK(cm_y.frame_rate_hz == Approx(2));
  const Recording guessed = parse_position_csv(body, "g.csv", std::nullopt, UpAxis::y);
  CHECK(guessed.source.units == "cm");  // a 170-unit body is a human in cm
  CHECK(guessed.source.units_guessed);
  const Recording forced = parse_position_csv(body, "f.csv", LengthUnit::mm, UpAxis::y);
  CHECK(forced.at(0, 1).z() == Approx(0.17));
}

TEST_CASE("Malformed CSV names the line and column", "[csv]") {
  CHECK_THAT(csv_error(""), Catch::Contains("no header"));
  CHECK_THAT(csv_error("frame,a.x,a.y,a.z\n"), Catch::Contains("bad.csv:1:") && Catch::Contains("'time'"));
  CHECK_THAT(csv_error("time,a.x,a.y\n"), Catch::Contains("three columns"));
  CHECK_THAT(csv_error("time,a.x,a.z,a.y\n"), Catch::Contains("expected 'a.y'"));
  CHECK_THAT(csv_error("time,a.x,a.y,a.z\n0,1,2,3\n0.1,1,2\n"),
             Catch::Contains("bad.csv:3:") && Catch::Contains("expected 4 values"));
  CHECK_THAT(csv_error("time,a.x,a.y,a.z\n0,1,2,3\n0.1,1,x,3\n"),
             Catch::Contains("bad.csv:3:") && Catch::Contains("'a.y'"));
  CHECK_THAT(csv_error("time,a.x,a.y,a.z\n0,1,2,3\n0.1,1,nan,3\n"),
             Catch::Contains("bad.csv:3:") && Catch::Contains("finite"));
  CHECK_THAT(csv_error("time,a.x,a.y,a.z\n0,1,2,3\n0.1,1,2,3\n0.3,1,2,3\n"),
             Catch::Contains("bad.csv:4:") && Catch::Contains("uniform"));
  CHECK_THAT(csv_error("# units: furlong\ntime,a.x,a.y,a.z\n"),
             Catch::Contains("bad.csv:1:") && Catch::Contains("units"));
  CHECK_THAT(csv_error("time,a.x,a.y,a.z\n0,1,2,3\n"), Catch::Contains("two frames"));
}

TEST_CASE("music-to-dance JSON: sides from the facing direction", "[json]") {
  // A hand-built body facing +x in the file's (y-up) axes. Its left side is
  // then -z in the file (left = up x facing). Side A (points 3-11) is put
  // at -z, so it must come out as the left side.
  auto body = [](double dz_a) {
    std::string pts = "[";
    auto pt = [&](double x, double y, double z) {
      pts += (pts.size() > 1 ? "," : "") + std::string("[") + std::to_string(x) + "," + std::to_string(y) + "," +
             std::to_string(z) + "]";
    };
    pt(0, 165, 0), pt(0, 160, 0), pt(0, 105, 0);
    for (double side : {dz_a, -dz_a}) {
      pt(0, 145, 18 * side), pt(0, 118, 20 * side), pt(0, 92, 20 * side), pt(0, 85, 20 * side);                // arm
      pt(0, 95, 9 * side), pt(2, 50, 9 * side), pt(0, 8, 9 * side), pt(-5, 3, 9 * side), pt(15, 2, 9 * side);  // leg
    }
    pt(0, 85, -25 * dz_a), pt(0, 85, 25 * dz_a);
    return pts + "]";
  };
  const auto dir = test_util::temp_dir("m2d");
  {
    std::ofstream f(dir / "skeletons.json");
    f << "{\"length\": 3, \"center\": [[0,0,0],[1,0,0],[2,0,0]], \"skeletons\": [" << body(-1) << "," << body(-1) << ","
      << body(-1) << "]}";
    std::ofstream c(dir / "config.json");
    c << "{\"start_position\": 50, \"end_position\": 53}";
  }
  const Recording r = read_music_to_dance_json(dir.string(), std::nullopt);
  REQUIRE(r.frames() == 3);
  CHECK(r.frame_rate_hz == 25);
  CHECK(r.source.start_time_s == Approx(2.0));
  const int lh = r.joint_index("left_hip"), rh = r.joint_index("right_hip");
  REQUIRE(lh == 7);  // point 7 is side A's hip
  CHECK(rh == 16);
  // In ginga's axes (z up) the file's -z is +y: the left hip sits at +y.
  CHECK(r.at(0, lh).y() == Approx(0.09));
  CHECK(r.at(1, 0).x() == Approx(0.01));  // center + point, cm -> m
  const auto m = import_motion((dir / "skeletons.json").string(), ImportOptions{});
  CHECK(m.map.name == "music-to-dance");
  CHECK(m.tga20.frames() == 9);  // 3 frames at 25 Hz span 0.08 s -> 9 frames at 100 Hz
}

TEST_CASE("Malformed music-to-dance JSON is a clear error", "[json]") {
  const auto dir = test_util::temp_dir("m2d-bad");
  auto err = [&](const std::string& text) {
    std::ofstream(dir / "skeletons.json") << text;
    return test_util::error_of([&] { read_music_to_dance_json((dir / "skeletons.json").string(), std::nullopt); });
  };
  CHECK_THAT(err("{\"skeletons\": [1, 2"), Catch::Contains("invalid JSON"));
  CHECK_THAT(err("{\"frames\": []}"), Catch::Contains("'skeletons'"));
  CHECK_THAT(err("{\"length\": 5, \"skeletons\": [[], []]}"), Catch::Contains("'length'"));
  CHECK_THAT(err("{\"skeletons\": [[[0,0,0]], [[0,0,0]]]}"), Catch::Contains("skeletons[0]: expected 23 points"));
}

TEST_CASE("Resampling linear motion is exact", "[recording]") {
  const Recording a = line_motion(31, 30);  // 1 s at 30 Hz
  const Recording b = resample(a, 100);
  REQUIRE(b.frames() == 101);
  for (int f = 0; f < b.frames(); ++f) {
    const double t = f / 100.0;
    CHECK((b.at(f, 0) - Vec3(0.1 + 0.5 * t, -0.2 * t, 1.0)).norm() < 1e-12);
    CHECK((b.at(f, 1) - Vec3(0.3, 0.25 * t, 1.5 - 0.1 * t)).norm() < 1e-12);
  }
}

TEST_CASE("Devices, pipes and folders are refused as input files, at once", "[csv][io]") {
  // Read as files, /dev/zero would fill memory and a FIFO would block.
  CHECK_THAT(test_util::error_of([] { read_file("/dev/zero"); }),
             Catch::Contains("/dev/zero") && Catch::Contains("not a regular file"));
  const auto dir = test_util::temp_dir("not-a-file");
  CHECK_THAT(test_util::error_of([&] { read_file(dir.string()); }), Catch::Contains("not a regular file"));
  const std::string fifo = (dir / "pipe.csv").string();
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THAT(test_util::error_of([&] { import_motion(fifo, ImportOptions{}); }), Catch::Contains("not a regular file"));
  // A regular file still reads.
  std::ofstream(dir / "ok.txt") << "fine";
  CHECK(read_file((dir / "ok.txt").string()) == "fine");
}
