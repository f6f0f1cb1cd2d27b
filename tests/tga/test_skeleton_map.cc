#include <catch2/catch.hpp>

#include "test_util.h"
#include "tga/error.h"
#include "tga/skeleton_map.h"

using namespace tga;

namespace {
std::string full_map(const std::string& override_line = "") {
  std::string s = "name: mine\njoints:\n";
  for (int j = 0; j < kTga20JointCount; ++j) {
    const std::string n(tga20_name(j));
    if (!override_line.empty() && override_line.rfind("  " + n + ":", 0) == 0)
      s += override_line + "\n";
    else
      s += "  " + n + ": src_" + n + "\n";
  }
  return s;
}

std::string map_error(const std::string& text) {
  return test_util::error_of([&] { parse_skeleton_map(text, "map.yaml"); });
}

std::vector<std::string> names_of(const SkeletonMap& m, const std::string& prefix = "") {
  std::vector<std::string> out;
  for (const auto& e : m.joints)
    for (const auto& s : e.sources) out.push_back(prefix + s);
  return out;
}
}  // namespace

TEST_CASE("Skeleton map YAML: names and means and offsets", "[map]") {
  const auto m = parse_skeleton_map(full_map("  head: {joint: Skull, offset: [0, 10, 0]}")
                                        .replace(full_map().find("  root: src_root"), 16, "  root: [LHip, RHip]"),
                                    "map.yaml");
  CHECK(m.name == "mine");
  CHECK(m.joints[kRoot].sources == std::vector<std::string>{"LHip", "RHip"});
  CHECK(m.joints[kHead].has_offset);
  CHECK(m.joints[kHead].offset.isApprox(Vec3(0, 10, 0)));
  CHECK(m.joints[kRightFinger].sources == std::vector<std::string>{"src_right_finger"});
}

TEST_CASE("Mapping means several source joints", "[map]") {
  Recording src;
  src.joint_names = {"a", "b"};
  src.positions = {Vec3(0, 0, 0), Vec3(2, 4, 6)};
  SkeletonMap m;
  m.name = "t";
  for (auto& e : m.joints) e.sources = {"a"};
  m.joints[kHead].sources = {"a", "b", "b"};
  const Recording t = apply_skeleton_map(src, m, "x");
  REQUIRE(t.frames() == 1);
  CHECK(t.at(0, kHead).isApprox(Vec3(4.0 / 3, 8.0 / 3, 4)));
  CHECK(t.joint_names[kHead] == "head");
}

TEST_CASE("Bad skeleton maps are clear errors with the line", "[map]") {
  CHECK_THAT(map_error("joints: [1, 2"), Catch::Contains("map.yaml:") && Catch::Contains("invalid YAML"));
  CHECK_THAT(map_error("name: x\n"), Catch::Contains("'joints'"));
  std::string unknown = full_map() + "  tail: Tail\n";
  CHECK_THAT(map_error(unknown), Catch::Contains("map.yaml:23:") && Catch::Contains("'tail' is not a TGA-20 joint"));
  std::string missing = full_map();
  missing.erase(missing.find("  neck: src_neck\n"), 17);
  CHECK_THAT(map_error(missing), Catch::Contains("lacks TGA-20 joint 'neck'"));
  CHECK_THAT(map_error(full_map("  head: {joint: Skull, offset: [0, 10]}")),
             Catch::Contains("map.yaml:14:") && Catch::Contains("offset"));
  CHECK_THAT(map_error(full_map("  head: []")), Catch::Contains("empty list"));
}

TEST_CASE("Unknown keys in a skeleton map are errors with the closest valid key", "[map]") {
  std::string top = full_map();
  top.replace(top.find("joints:"), 7, "joint:");
  CHECK_THAT(map_error(top), Catch::Contains("map.yaml:2:") && Catch::Contains("unknown field 'joint'") &&
                                 Catch::Contains("did you mean 'joints'"));
  CHECK_THAT(map_error("nmae: x\n" + full_map().substr(full_map().find("joints:"))),
             Catch::Contains("map.yaml:1:") && Catch::Contains("did you mean 'name'"));
  CHECK_THAT(map_error(full_map("  head: {joint: Skull, ofset: [0, 10, 0]}")),
             Catch::Contains("map.yaml:14:") && Catch::Contains("'joints.head.ofset'") &&
                 Catch::Contains("did you mean 'joints.head.offset'"));
  CHECK_THAT(map_error(full_map() + "  left_hipp: X\n"),
             Catch::Contains("'left_hipp' is not a TGA-20 joint name (did you mean 'left_hip'?)"));
}

TEST_CASE("A skeleton map written as YAML reads back the same", "[map]") {
  auto same = [](const SkeletonMap& a, const SkeletonMap& b) {
    CHECK(a.name == b.name);
    for (int j = 0; j < kTga20JointCount; ++j) {
      INFO(tga20_name(j));
      const auto &x = a.joints[static_cast<size_t>(j)], &y = b.joints[static_cast<size_t>(j)];
      CHECK(x.sources == y.sources);
      CHECK(x.has_offset == y.has_offset);
      CHECK(x.offset == y.offset);  // to the last digit
    }
  };
  for (const auto& m : builtin_skeleton_maps()) {
    INFO(m.name);
    same(parse_skeleton_map(format_skeleton_map(m), "again.yaml"), m);
  }
  SkeletonMap odd = builtin_skeleton_map("bandai-namco");
  odd.name = "odd: \"quoted\"";
  odd.joints[kRoot].sources = {"mixamorig:Hips", "a b\\c"};
  odd.joints[kHead].offset = Vec3(0.1, -1.0 / 3, 1e-300);
  same(parse_skeleton_map(format_skeleton_map(odd), "again.yaml"), odd);
}

TEST_CASE("Built-in maps are detected from joint names", "[map]") {
  for (const auto& m : builtin_skeleton_maps()) {
    INFO(m.name);
    CHECK(detect_skeleton_map(names_of(m), "x").name == m.name);
  }
  // Mixamo exports prefix every joint.
  CHECK(detect_skeleton_map(names_of(builtin_skeleton_map("mixamo"), "mixamorig:"), "x").name == "mixamo");
}

TEST_CASE("An unmappable skeleton lists what is missing and what was found", "[map]") {
  auto names = names_of(builtin_skeleton_map("cmu"));
  names.erase(std::remove(names.begin(), names.end(), "LeftToe"), names.end());
  for (int k = 0; k < 50; ++k) names.push_back("Finger" + std::to_string(k));  // a rig with many joints
  try {
    detect_skeleton_map(names, "odd.bvh");
    FAIL("expected an error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("odd.bvh") && Catch::Contains("closest: 'cmu'") &&
                             Catch::Contains("missing LeftToe") && Catch::Contains("joints found: Hips"));
    // Every joint found, none cut off.
    CHECK_THAT(e.what(), Catch::Contains(names.back()) && !Catch::Contains("..."));
  }
}
