// Bounded inputs (tga/limits.h): hostile values are refused before any
// work, with an InputError naming the file and the field. Every input here
// is built by the test; each would hang, exhaust memory or produce garbage
// if it were accepted.
#include <catch2/catch.hpp>

#include <string>

#include "test_util.h"
#include "tga/analysis.h"
#include "tga/bvh.h"
#include "tga/limits.h"
#include "tga/meter.h"
#include "tga/output.h"
#include "tga/position_io.h"
#include "tga/recording.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;
using test_util::error_of;

namespace {

// A root and one child, 3 rotation channels each, `frames` frames.
std::string small_bvh(const std::string& frame_time, int frames = 3) {
  std::string s =
      "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n JOINT knee\n {\n  OFFSET 0 "
      "-40 0\n"
      "  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: " +
      std::to_string(frames) + "\nFrame Time: " + frame_time + "\n";
  for (int f = 0; f < frames; ++f) s += "0 " + std::to_string(f) + " 0 0 0 0\n";
  return s;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// `key: value` -> `key: to`, the value ending at ',', '}' or the line's end.
std::string replace_value(const std::string& s, const std::string& key, const std::string& to) {
  const size_t at = s.find(key + ": ");
  REQUIRE(at != std::string::npos);
  const size_t from = at + key.size() + 2, end = s.find_first_of(",}\n", from);
  return s.substr(0, from) + to + s.substr(end);
}

}  // namespace

TEST_CASE("BVH Frame Time outside 1e-4 .. 1 s is refused, named, before resampling", "[limits]") {
  CHECK(error_of([] { parse_bvh(small_bvh("0.01"), "ok.bvh"); }) == "no error");
  for (const char* t : {"20000", "1e300", "1e-7", "2"}) {
    INFO(t);
    CHECK_THAT(error_of([&] { parse_bvh(small_bvh(t), "hostile.bvh"); }),
               Catch::Contains("hostile.bvh:") && Catch::Contains("Frame Time") && Catch::Contains("limit"));
  }
  // Frames x Frame Time beyond the duration limit, with no motion data needed to refuse it.
  CHECK_THAT(error_of([] { parse_bvh(replace(small_bvh("1", 0), "Frames: 0", "Frames: 9999999"), "long.bvh"); }),
             Catch::Contains("long.bvh:") && Catch::Contains("duration limit"));
}

TEST_CASE("Resampling a BVH clip is bounded by the work it implies", "[limits]") {
  const BvhClip clip = parse_bvh(small_bvh("0.01", 100), "clip.bvh");
  CHECK(bvh_to_recording(clip, 0.01, UpAxis::y, 120).frames() == 119);  // 0.99 s at 120 Hz
  CHECK_THAT(error_of([&] { bvh_to_recording(clip, 0.01, UpAxis::y, 1e-9); }),
             Catch::Contains("resampling rate") && Catch::Contains("Hz"));
  CHECK_THAT(error_of([&] { bvh_to_recording(clip, 0.01, UpAxis::y, 1e12); }), Catch::Contains("resampling rate"));
  // A clip built in code skips the parser's bounds: the work estimate still refuses it.
  BvhClip forged = clip;
  forged.frames = 2;
  forged.frame_time = 1e6;
  CHECK_THAT(error_of([&] { bvh_to_recording(forged, 0.01, UpAxis::y, 100); }), Catch::Contains("more than the limit"));
}

TEST_CASE("100k sibling BVH joints are refused at the joint limit, not parsed quadratically", "[limits]") {
  std::string s = "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n";
  for (int j = 0; j < 100000; ++j) s += " JOINT j" + std::to_string(j) + "\n {\n  OFFSET 0 1 0\n }\n";
  s += "}\nMOTION\nFrames: 0\nFrame Time: 0.01\n";
  CHECK_THAT(error_of([&] { parse_bvh(s, "wide.bvh"); }),
             Catch::Contains("wide.bvh:") && Catch::Contains("joint limit"));
}

TEST_CASE("Resampling a recording at rate 0, 1e-300 or from rate 1e-300 is refused", "[limits]") {
  Recording rec;
  rec.joint_names = {"a"};
  rec.positions = {Vec3::Zero(), Vec3::Ones(), Vec3::Zero()};
  rec.source.path = "rec.csv";
  CHECK(resample(rec, 50).frames() == 2);  // 0.02 s at 50 Hz
  for (double rate : {0.0, 1e-300, -5.0, 1e300}) {
    INFO(rate);
    CHECK_THAT(error_of([&] { resample(rec, rate); }),
               Catch::Contains("rec.csv") && Catch::Contains("resampling rate"));
  }
  rec.frame_rate_hz = 1e-300;
  CHECK_THAT(error_of([&] { resample(rec, 100); }), Catch::Contains("frame rate"));
}

TEST_CASE("A position CSV whose time column implies a rate beyond the limit is refused", "[limits]") {
  const std::string head = "# units: m\ntime,a.x,a.y,a.z\n";
  CHECK(error_of([&] { parse_position_csv(head + "0,0,0,0\n0.01,0,0,1\n", "ok.csv", {}, {}); }) == "no error");
  CHECK_THAT(error_of([&] { parse_position_csv(head + "0,0,0,0\n1e-300,0,0,1\n", "fast.csv", {}, {}); }),
             Catch::Contains("fast.csv:4:") && Catch::Contains("frame rate"));
  CHECK_THAT(error_of([&] { parse_position_csv(head + "0,0,0,0\n100,0,0,1\n", "slow.csv", {}, {}); }),
             Catch::Contains("frame rate"));
}

TEST_CASE("Beat files: beats 1e-12 s apart, far-off times and a hostile --downbeat are refused", "[limits]") {
  CHECK(error_of([] { parse_beat_file("0.5\n1.0\n1.5\n", "ok.txt", std::nullopt); }) == "no error");
  CHECK_THAT(error_of([] { parse_beat_file("0.5\n0.500000000001\n", "close.txt", std::nullopt); }),
             Catch::Contains("close.txt:2:") && Catch::Contains("tempo limit"));
  CHECK_THAT(error_of([] { parse_beat_file("1e300\n", "far.txt", std::nullopt); }),
             Catch::Contains("far.txt:1:") && Catch::Contains("beat time"));
  CHECK_THAT(error_of([] { parse_beat_file("0.5\n1.0\n", "db.txt", -1e300); }),
             Catch::Contains("db.txt") && Catch::Contains("--downbeat"));
  // A constant tempo from a downbeat of -1e300 would never reach the motion's end.
  CHECK_THAT(error_of([] { constant_tempo_beats(120, -1e300, 10); }), Catch::Contains("--downbeat"));
  CHECK_THAT(error_of([] { constant_tempo_beats(120, -80000, 80000); }), Catch::Contains("beat"));
  CHECK(constant_tempo_beats(120, 0.5, 2.0).times.size() == 4);
}

TEST_CASE("Model files: bpm 1e300 or NaN, bars that overflow, far-off lengths are refused, named", "[limits]") {
  ReferenceDanceSpec spec;
  spec.seconds = 6;
  const ReferenceDance d = make_reference_dance(spec);
  const Recording rec =
      apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
  const std::string good = format_tga_model(analyse_tga(rec, make_metric_grid(d.beats, 2, 1), "samba"));
  auto err = [&](const std::string& text) { return error_of([&] { parse_tga_model(text, "model.yaml"); }); };
  REQUIRE(err(good) == "no error");
  CHECK_THAT(err(replace_value(good, "bpm", "1e300")),
             Catch::Contains("model.yaml:") && Catch::Contains("source.bpm") && Catch::Contains("tempo limit"));
  CHECK_THAT(err(replace_value(good, "bpm", ".nan")), Catch::Contains("source.bpm"));
  CHECK_THAT(err(replace(good, "beats_per_bar: 2", "beats_per_bar: 1073741824")),
             Catch::Contains("field 'beats_per_bar'"));
  CHECK_THAT(err(replace(good, "beats_per_bar: 2", "beats_per_bar: 99999999999")), Catch::Contains("beats_per_bar"));
  CHECK_THAT(err(replace_value(good, "centroid_height_m", "1e9")),
             Catch::Contains("centroid_height_m") && Catch::Contains("length limit"));
  // yaml-cpp's own exceptions (a subscript into a scalar) become one line naming the file.
  const std::string msg = err(replace(good, "source: {", "source: 3\nx: {"));
  CHECK_THAT(msg, Catch::Contains("model.yaml"));
  CHECK(msg.find('\n') == std::string::npos);
}

TEST_CASE(
    "Output policy: an existing output is refused unless overwrite, files that belong together are written together",
    "[limits][output]") {
  const auto dir = test_util::temp_dir("output-policy");
  const std::string data = (dir / "x.csv").string(), meta = data + ".meta.json";
  CHECK(error_of([&] { require_writable_output(data, false); }) == "no error");
  CHECK_THAT(error_of([&] { require_writable_output((dir / "no" / "x.csv").string(), false); }),
             Catch::Contains("does not exist"));
  write_files_atomic({{meta, "{}\n"}, {data, "1,2\n"}});
  CHECK(read_file(data) == "1,2\n");
  CHECK(read_file(meta) == "{}\n");
  CHECK_THAT(error_of([&] { require_writable_output(data, false); }),
             Catch::Contains("x.csv") && Catch::Contains("--overwrite"));
  CHECK(error_of([&] { require_writable_output(data, true); }) == "no error");
  CHECK_THAT(error_of([&] { require_writable_output(dir.string(), true); }), Catch::Contains("not a regular file"));
  // A pair whose second file cannot be created leaves neither (nor any temporary).
  CHECK_THAT(error_of([&] {
               write_files_atomic({{(dir / "y.meta.json").string(), "{}"}, {(dir / "no" / "y.csv").string(), "1"}});
             }),
             Catch::Contains("cannot create output"));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  CHECK(files == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("JSON numbers too large for a double are an InputError, not nlohmann's out_of_range", "[limits]") {
  // Found by fuzz_music_to_dance: the parser throws out_of_range.406, not parse_error.
  const std::string msg =
      error_of([] { parse_music_to_dance_json("{\"skeletons\": [1e999]}", "big/skeletons.json", std::nullopt); });
  CHECK_THAT(msg, Catch::Contains("big/skeletons.json") && Catch::Contains("invalid JSON"));
}
