#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "test_util.h"
#include "tga/bvh.h"
#include "tga/error.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;

namespace {

// Rotation matrices written out by hand, independent of the library's
// quaternion code.
Eigen::Matrix3d hand_rot(char axis, double deg) {
  const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  if (axis == 'X')
    m << 1, 0, 0, 0, c, -s, 0, s, c;
  else if (axis == 'Y')
    m << c, 0, s, 0, 1, 0, -s, 0, c;
  else
    m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

std::string two_joint_bvh(const std::string& order, const std::string& frame) {
  std::string ch;
  for (char c : order) ch += std::string(" ") + c + "rotation";
  return "HIERARCHY\nROOT Base\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition" + ch +
         "\n  JOINT Arm\n  {\n    OFFSET 0 10 0\n    CHANNELS 3" + ch +
         "\n    End Site\n    {\n      OFFSET 5 0 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n" + frame +
         "\n";
}

std::vector<Vec3> world(const BvhClip& clip, int frame) {
  BvhPose pose;
  std::vector<Vec3> out;
  bvh_local_pose(clip.skeleton, clip.frame(frame), pose);
  bvh_world_positions(clip.skeleton, pose, out);
  return out;
}

std::string expect_error(const std::string& text) {
  return test_util::error_of([&] { parse_bvh(text, "bad.bvh"); });
}

}  // namespace

TEST_CASE("BVH forward kinematics: a hand-computed pose", "[bvh]") {
  // Root at (1, 2, 3) turned 90 degrees about z: the child offset (0, 10, 0)
  // points along -x, so the arm sits at (-9, 2, 3); the arm's own 90 degrees
  // about z turns the end offset (5, 0, 0) twice: to (-5, 0, 0).
  const auto clip = parse_bvh(two_joint_bvh("ZXY", "1 2 3 90 0 0 90 0 0"), "hand.bvh");
  const auto p = world(clip, 0);
  REQUIRE(p.size() == 3);
  CHECK(p[0].isApprox(Vec3(1, 2, 3)));
  CHECK((p[1] - Vec3(-9, 2, 3)).norm() < 1e-12);
  CHECK((p[2] - Vec3(-14, 2, 3)).norm() < 1e-12);
  CHECK(clip.skeleton.joints[2].name == "Arm_End");
}

TEST_CASE("BVH forward kinematics for every rotation order", "[bvh]") {
  const double ax = 30, ay = -45, az = 60, bx = 10, by = 20, bz = -70;
  for (std::string order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    auto value = [&](char c, bool child) {
      return c == 'X' ? (child ? bx : ax) : c == 'Y' ? (child ? by : ay) : (child ? bz : az);
    };
    std::string frame = "0.5 -1 2";
    for (char c : order) frame += " " + std::to_string(value(c, false));
    for (char c : order) frame += " " + std::to_string(value(c, true));
    const auto clip = parse_bvh(two_joint_bvh(order, frame), "order.bvh");
    Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity(), r1 = Eigen::Matrix3d::Identity();
    for (char c : order) r0 = r0 * hand_rot(c, value(c, false)), r1 = r1 * hand_rot(c, value(c, true));
    const Vec3 arm = Vec3(0.5, -1, 2) + r0 * Vec3(0, 10, 0);
    const Vec3 tip = arm + r0 * r1 * Vec3(5, 0, 0);
    const auto p = world(clip, 0);
    INFO("order " << order);
    CHECK((p[1] - arm).norm() < 1e-9);
    CHECK((p[2] - tip).norm() < 1e-9);
  }
}

TEST_CASE("BVH position channels replace the OFFSET on any joint", "[bvh]") {
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 100 100 100\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
      "Yrotation\n"
      "JOINT C\n{\nOFFSET 3 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 3 0 0 0 0 0\n";
  const auto p = world(parse_bvh(text, "six.bvh"), 0);
  CHECK((p[0] - Vec3(0, 0, 0)).norm() < 1e-12);
  CHECK((p[1] - Vec3(3, 0, 0)).norm() < 1e-12);  // not 6: the channel replaces the offset
}

TEST_CASE("BVH grammar: any line ending and whitespace, names with spaces, several roots", "[bvh]") {
  std::string text =
      "HIERARCHY\r\nROOT Left Hip Joint\r{\n\t OFFSET\t0 0 0\r\n CHANNELS 3 Xposition Yposition Zposition\n"
      "End Site {\r\n OFFSET 1 0 0 }\r}\nROOT Other\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\n"
      "MOTION\r\nFrames:\t2\r\nFrame Time: .5\r\n1 2 3 0 0 0\r\n\r\n4 5 6 90 0 0\r";
  const auto clip = parse_bvh(text, "mixed.bvh");
  CHECK(clip.skeleton.joints.size() == 3);
  CHECK(clip.skeleton.joints[0].name == "Left Hip Joint");
  CHECK(clip.skeleton.joints[2].name == "Other");
  CHECK(clip.skeleton.joints[2].parent == -1);
  CHECK(clip.frames == 2);
  CHECK(clip.frame_time == 0.5);
  CHECK(clip.values.size() == 12);
  CHECK(clip.frame(1)[3] == 90);
}

TEST_CASE("Malformed BVH gives the line and what was expected", "[bvh]") {
  const std::string good = two_joint_bvh("ZXY", "1 2 3 90 0 0 90 0 0");
  SECTION("truncated hierarchy") {
    CHECK_THAT(expect_error(good.substr(0, good.find("End Site"))),
               Catch::Contains("bad.bvh:9:") && Catch::Contains("end of file"));
  }
  SECTION("channel count larger than the names given") {
    std::string t = good;
    t.replace(t.find("CHANNELS 3"), 10, "CHANNELS 4");
    CHECK_THAT(expect_error(t), Catch::Contains("bad.bvh:10:") && Catch::Contains("expected a channel name") &&
                                    Catch::Contains("'End'"));
  }
  SECTION("non-number in OFFSET") {
    std::string t = good;
    t.replace(t.find("OFFSET 0 10 0"), 13, "OFFSET 0 ten 0");
    CHECK_THAT(expect_error(t), Catch::Contains("bad.bvh:8:") && Catch::Contains("expected a number for OFFSET"));
  }
  SECTION("NaN in the motion") {
    std::string t = good;
    t.replace(t.find("1 2 3 90"), 8, "1 nan 3 90");
    CHECK_THAT(expect_error(t),
               Catch::Contains("bad.bvh:19:") && Catch::Contains("finite number") && Catch::Contains("'nan'"));
  }
  SECTION("too few values in a frame") {
    std::string t = good;
    t.replace(t.find("1 2 3 90 0 0 90 0 0"), 19, "1 2 3 90 0 0 90 0");
    CHECK_THAT(expect_error(t), Catch::Contains("bad.bvh:19:") && Catch::Contains("has 8 values, expected 9"));
  }
  SECTION("fewer frames than declared") {
    std::string t = good;
    t.replace(t.find("Frames: 1"), 9, "Frames: 3");
    CHECK_THAT(expect_error(t), Catch::Contains("'Frames: 3' but the file holds 1 frames"));
  }
  SECTION("more frames than declared") {
    CHECK_THAT(expect_error(good + "1 2 3 4 5 6 7 8 9\n"),
               Catch::Contains("bad.bvh:20:") && Catch::Contains("more motion data"));
  }
  SECTION("unknown keyword and missing header") {
    std::string t = good;
    t.replace(t.find("OFFSET 5 0 0"), 6, "OFFSTE");
    CHECK_THAT(expect_error(t), Catch::Contains("expected 'OFFSET'"));
    CHECK_THAT(expect_error("ROOT x"), Catch::Contains("bad.bvh:1:") && Catch::Contains("expected 'HIERARCHY'"));
    CHECK_THAT(expect_error(""), Catch::Contains("end of file"));
  }
}

TEST_CASE("BVH write -> read round trip", "[bvh]") {
  ReferenceDanceSpec spec;
  spec.style = DanceStyle::charleston;
  spec.seconds = 3;
  const BvhClip a = make_reference_dance(spec).clip;
  const BvhClip b = parse_bvh(format_bvh(a), "roundtrip.bvh");
  REQUIRE(b.frames == a.frames);
  REQUIRE(b.skeleton.joints.size() == a.skeleton.joints.size());
  CHECK(b.frame_time == Approx(a.frame_time).epsilon(1e-8));
  double worst = 0;
  for (size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  CHECK(worst <= 5e-7);  // six decimals are written
  for (size_t j = 0; j < a.skeleton.joints.size(); ++j) {
    CHECK(a.skeleton.joints[j].name == b.skeleton.joints[j].name);
    CHECK(a.skeleton.joints[j].parent == b.skeleton.joints[j].parent);
  }
}

TEST_CASE("Resampling a BVH interpolates rotations as quaternions", "[bvh]") {
  // 179 degrees then -179 degrees about z: halfway is 180, not 0, and the
  // bone keeps its length at every resampled instant.
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT C\n{\nOFFSET 0 0 0\n"
      "CHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 1 0 0\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 1\n"
      "179 0 0 0 0 0\n-179 0 0 0 0 0\n";
  const auto rec = bvh_to_recording(parse_bvh(text, "wrap.bvh"), 1.0, UpAxis::z, 2.0);
  REQUIRE(rec.frames() == 3);
  const Vec3 mid = rec.at(1, 2);
  CHECK((mid - Vec3(-1, 0, 0)).norm() < 1e-9);
  for (int f = 0; f < rec.frames(); ++f) CHECK((rec.at(f, 2) - rec.at(f, 1)).norm() == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("y-up files become z-up and stay right-handed", "[bvh]") {
  const auto clip = parse_bvh(two_joint_bvh("ZXY", "0 0 0 0 0 0 0 0 0"), "axes.bvh");
  const auto rec = bvh_to_recording(clip, 0.01, UpAxis::y, 0);
  // BVH up (+y) -> +z; BVH forward (+z) -> -y; x stays.
  CHECK((rec.at(0, 1) - Vec3(0, 0, 0.1)).norm() < 1e-12);
  CHECK((rec.at(0, 2) - Vec3(0.05, 0, 0.1)).norm() < 1e-12);
}

TEST_CASE("TGA-20 positions encode into BVH rotations and decode back", "[bvh]") {
  ReferenceDanceSpec spec;
  spec.seconds = 4;
  const auto dance = make_reference_dance(spec);
  const Recording all = bvh_to_recording(dance.clip, 0.01, UpAxis::y, 0);
  const Recording tga20 = apply_skeleton_map(all, builtin_skeleton_map("tga20"), "ref");
  const auto enc = encode_tga20_bvh(tga20);
  // The dancer's bones are rigid, so the encoding is exact up to rounding.
  CHECK(enc.max_position_error < 1e-9);
  const Recording back =
      apply_skeleton_map(bvh_to_recording(parse_bvh(format_bvh(enc.clip), "enc.bvh"), 0.01, UpAxis::y, 0),
                         builtin_skeleton_map("tga20"), "enc");
  double worst = 0;
  for (size_t i = 0; i < back.positions.size(); ++i)
    worst = std::max(worst, (back.positions[i] - tga20.positions[i]).norm());
  CHECK(worst < 1e-6);  // metres, after six-decimal text
}
