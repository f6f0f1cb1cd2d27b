// Skeleton maps proposed from BVH hierarchies: hand-built rigs in the
// common namings (BVH text generated here), and the shared recordings.
#include <array>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <optional>

#include "test_util.h"
#include "tga/error.h"
#include "tga/import.h"
#include "tga/rig_proposal.h"

using namespace tga;

namespace {

// A hierarchy built joint by joint; text() is its BVH with two frames of
// zero channels (the rest pose).
struct RigBuilder {
  BvhSkeleton skel;
  void add(const std::string& name, const std::string& parent, const Vec3& offset) {
    BvhJoint j;
    j.name = name;
    j.parent = parent.empty() ? -1 : skel.index(parent);
    REQUIRE((parent.empty() || j.parent >= 0));
    j.offset = offset;
    j.first_channel = skel.channel_count;
    using C = BvhChannel;
    j.channels = parent.empty() ? std::vector<C>{C::Xposition, C::Yposition, C::Zposition,
                                                 C::Zrotation, C::Xrotation, C::Yrotation}
                                : std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation};
    skel.channel_count += static_cast<int>(j.channels.size());
    skel.joints.push_back(j);
  }
  void end(const std::string& parent, const Vec3& offset) {
    skel.add_site(skel.index(parent), parent + "_End", offset);
  }
  std::string text() const {
    BvhClip c;
    c.skeleton = skel;
    c.frames = 2;
    c.frame_time = 0.01;
    c.values.assign(static_cast<size_t>(2 * skel.channel_count), 0.0);
    return format_bvh(c);
  }
};

// One naming of a humanoid (y up, facing +z, left at +x, cm). "{S}" in a
// pattern is the side word; an empty name is a joint the rig lacks.
struct Naming {
  std::string label;
  std::string left, right;         // side words
  std::vector<std::string> spine;  // root first, chest (where arms and neck part) last
  std::string neck, head;
  bool head_end = true;
  std::string hip_joint;  // a joint at the root's place carrying the leg (CMU's LHipJoint)
  std::string pelvis;     // one joint carrying both thighs (Daz)
  std::string thigh, shin, foot, toe;
  bool foot_end = true;  // End Site after the last foot joint
  std::string collar, upper_arm, upper_twist, forearm, forearm_twist, hand, finger;
  bool hand_end = true;
  // Expected where the rule is a judgement: mid_torso, neck, head.
  std::vector<std::string> mid_torso, expect_neck, expect_head;
};

Naming naming(std::string label, std::string left, std::string right, std::vector<std::string> spine, std::string neck,
              std::string head) {
  Naming n;
  n.label = std::move(label), n.left = std::move(left), n.right = std::move(right);
  n.spine = std::move(spine), n.neck = std::move(neck), n.head = std::move(head);
  return n;
}

std::string sided(const std::string& pattern, const std::string& side) {
  std::string s = pattern;
  if (const size_t p = s.find("{S}"); p != std::string::npos) s.replace(p, 3, side);
  return s;
}

// Legs: thigh top 9 cm out and 5 down, thigh 43, shin 42, foot to the ball
// 13 forward and 5 down; arms: collar 3 out and 4 up, upper arm 28,
// forearm 25, hand 10 to the knuckle.
std::string build(const Naming& n) {
  RigBuilder b;
  b.add(n.spine[0], "", Vec3(0, 95, 0));
  const double first = 10, rest = n.spine.size() > 2 ? 35.0 / static_cast<double>(n.spine.size() - 2) : 35;
  for (size_t i = 1; i < n.spine.size(); ++i) b.add(n.spine[i], n.spine[i - 1], Vec3(0, i == 1 ? first : rest, 0));
  const std::string& chest = n.spine.back();
  if (!n.neck.empty()) b.add(n.neck, chest, Vec3(0, 8, 0));
  b.add(n.head, n.neck.empty() ? chest : n.neck, Vec3(0, 12, 0));
  if (n.head_end) b.end(n.head, Vec3(0, 15, 0));
  if (!n.pelvis.empty()) b.add(n.pelvis, n.spine[0], Vec3(0, -3, 0));
  for (const auto& [side, sx] : {std::pair{n.left, 1.0}, std::pair{n.right, -1.0}}) {
    std::string at = n.pelvis.empty() ? n.spine[0] : n.pelvis;
    auto chain = [&](const std::string& name, const Vec3& off) {
      if (name.empty()) return;
      b.add(sided(name, side), at, off);
      at = sided(name, side);
    };
    chain(n.hip_joint, Vec3::Zero());
    chain(n.thigh, Vec3(9 * sx, n.pelvis.empty() ? -5 : -2, 0));
    chain(n.shin, Vec3(0, -43, 0));
    chain(n.foot, Vec3(0, -42, 0));
    chain(n.toe, Vec3(0, -5, 13));
    if (n.foot_end) b.end(at, n.toe.empty() ? Vec3(0, -5, 18) : Vec3(0, 0, 5));
    at = chest;
    chain(n.collar, Vec3(3 * sx, 4, 0));
    chain(n.upper_arm, Vec3((n.collar.empty() ? 16 : 13) * sx, n.collar.empty() ? 4 : 0, 0));
    chain(n.upper_twist, Vec3(14 * sx, 0, 0));
    chain(n.forearm, Vec3((n.upper_twist.empty() ? 28 : 14) * sx, 0, 0));
    chain(n.forearm_twist, Vec3(12 * sx, 0, 0));
    chain(n.hand, Vec3((n.forearm_twist.empty() ? 25 : 13) * sx, 0, 0));
    chain(n.finger, Vec3(10 * sx, 0, 0));
    if (n.hand_end) b.end(at, Vec3((n.finger.empty() ? 18 : 8) * sx, 0, 0));
  }
  return b.text();
}

std::vector<std::string> one(const std::string& s) { return {s}; }

// The TGA-20 assignment a person reads off the naming.
std::map<int, std::vector<std::string>> expected(const Naming& n) {
  std::map<int, std::vector<std::string>> e;
  e[kRoot] = one(n.spine[0]);
  e[kMidTorso] = n.mid_torso;
  e[kNeck] = n.expect_neck;
  e[kHead] = n.expect_head;
  for (const auto& [side, hip, shoulder] :
       {std::tuple{n.left, kLeftHip, kLeftShoulder}, std::tuple{n.right, kRightHip, kRightShoulder}}) {
    e[hip] = one(sided(n.thigh, side));
    e[hip + 1] = one(sided(n.shin, side));
    e[hip + 2] = one(sided(n.foot, side));
    if (!n.toe.empty())
      e[hip + 3] = one(sided(n.toe, side));
    else if (n.foot_end)
      e[hip + 3] = one(sided(n.foot, side) + "_End");
    e[shoulder] = one(sided(n.upper_arm, side));
    e[shoulder + 1] = one(sided(n.forearm, side));
    e[shoulder + 2] = one(sided(n.hand, side));
    const std::string last = n.finger.empty() ? n.hand : n.finger;
    e[shoulder + 3] = one(n.hand_end ? sided(last, side) + "_End" : sided(last, side));
  }
  return e;
}

RigProposal propose_text(const std::string& text, const std::string& file = "rig.bvh") {
  return propose_skeleton_map(parse_bvh(text, file), UpAxis::y, file);
}

void check_naming(const Naming& n) {
  INFO(n.label);
  const std::string text = build(n);
  const RigProposal p = propose_text(text);
  for (const auto& [j, sources] : expected(n)) {
    INFO("TGA-20 joint " << tga20_name(j));
    CHECK(p.map.joints[static_cast<size_t>(j)].sources == sources);
    CHECK_FALSE(p.map.joints[static_cast<size_t>(j)].has_offset);
  }
}

// Legs: thigh, shin, foot, toe; arms: collar, upper arm, forearm, hand;
// expected: mid_torso, neck, head (a mean of two when two are given).
Naming with(Naming n, std::array<std::string, 4> leg, std::array<std::string, 4> arm,
            std::array<std::string, 4> expect) {
  n.thigh = leg[0], n.shin = leg[1], n.foot = leg[2], n.toe = leg[3];
  n.collar = arm[0], n.upper_arm = arm[1], n.forearm = arm[2], n.hand = arm[3];
  n.mid_torso = one(expect[0]), n.expect_neck = one(expect[1]), n.expect_head = one(expect[2]);
  if (!expect[3].empty()) n.expect_head.push_back(expect[3]);
  return n;
}

const std::vector<Naming>& namings() {
  static const std::vector<Naming> all = [] {
    std::vector<Naming> v;
    v.push_back(with(naming("CMU (3dsMax naming, cgspeed)", "Left", "Right", {"Hips", "lowerback", "Chest", "Chest2"},
                            "Neck", "Head"),
                     {"{S}Hip", "{S}Knee", "{S}Ankle", "{S}Toe"}, {"{S}Collar", "{S}Shoulder", "{S}Elbow", "{S}Wrist"},
                     {"Chest", "Neck", "Head", "Head_End"}));
    v.back().hip_joint = "{S}HipJoint";
    const std::string mx = "mixamorig:";
    v.push_back(with(naming("Mixamo without fingers", "Left", "Right",
                            {mx + "Hips", mx + "Spine", mx + "Spine1", mx + "Spine2"}, mx + "Neck", mx + "Head"),
                     {mx + "{S}UpLeg", mx + "{S}Leg", mx + "{S}Foot", mx + "{S}ToeBase"},
                     {mx + "{S}Shoulder", mx + "{S}Arm", mx + "{S}ForeArm", mx + "{S}Hand"},
                     {mx + "Spine1", mx + "Neck", mx + "Head", mx + "Head_End"}));
    const std::string c1 = "Character1_";
    v.push_back(with(naming("MotionBuilder/HumanIK without toes", "Left", "Right",
                            {c1 + "Hips", c1 + "Spine", c1 + "Spine1"}, c1 + "Neck", c1 + "Head"),
                     {c1 + "{S}UpLeg", c1 + "{S}Leg", c1 + "{S}Foot", ""},
                     {c1 + "{S}Shoulder", c1 + "{S}Arm", c1 + "{S}ForeArm", c1 + "{S}Hand"},
                     {c1 + "Spine", c1 + "Neck", c1 + "Head", c1 + "Head_End"}));
    v.back().finger = c1 + "{S}HandIndex1";
    v.push_back(with(naming("Daz/Poser (pelvis carrying the thighs, twist joints)", "l", "r",
                            {"hip", "abdomen", "chest"}, "neck", "head"),
                     {"{S}Thigh", "{S}Shin", "{S}Foot", "{S}Toe"},
                     {"{S}Collar", "{S}ShldrBend", "{S}ForearmBend", "{S}Hand"},
                     {"abdomen", "neck", "head", "head_End"}));
    v.back().pelvis = "pelvis", v.back().upper_twist = "{S}ShldrTwist", v.back().forearm_twist = "{S}ForearmTwist";
    v.push_back(with(naming("Kinect/Brekel (no End Sites)", "Left", "Right", {"SpineBase", "SpineMid", "SpineShoulder"},
                            "Neck", "Head"),
                     {"Hip{S}", "Knee{S}", "Ankle{S}", "Foot{S}"}, {"", "Shoulder{S}", "Elbow{S}", "Wrist{S}"},
                     {"SpineMid", "Neck", "Head", ""}));
    v.back().finger = "Hand{S}";
    v.push_back(with(naming("Perfume (Chest2..Chest4)", "Left", "Right",
                            {"Hips", "Chest", "Chest2", "Chest3", "Chest4"}, "Neck", "Head"),
                     {"{S}Hip", "{S}Knee", "{S}Ankle", "{S}Toe"}, {"{S}Collar", "{S}Shoulder", "{S}Elbow", "{S}Wrist"},
                     {"Chest2", "Neck", "Head", "Head_End"}));
    v.push_back(with(naming("three.js sample (CMU MotionBuilder naming, no fingers)", "Left", "Right",
                            {"Hips", "LowerBack", "Spine", "Spine1"}, "Neck", "Head"),
                     {"{S}UpLeg", "{S}Leg", "{S}Foot", "{S}ToeBase"},
                     {"{S}Shoulder", "{S}Arm", "{S}ForeArm", "{S}Hand"}, {"Spine", "Neck", "Head", "Head_End"}));
    v.back().hip_joint = "{S}HipJoint";
    v.push_back(with(naming("Bandai Namco", "L", "R", {"Hips", "Spine", "Chest"}, "Neck", "Head"),
                     {"UpperLeg_{S}", "LowerLeg_{S}", "Foot_{S}", "Toes_{S}"},
                     {"Shoulder_{S}", "UpperArm_{S}", "LowerArm_{S}", "Hand_{S}"},
                     {"Spine", "Neck", "Head", "Head_End"}));
    v.push_back(with(naming("SMPL (no End Sites)", "L", "R", {"Pelvis", "Spine1", "Spine2", "Spine3"}, "Neck", "Head"),
                     {"{S}_Hip", "{S}_Knee", "{S}_Ankle", "{S}_Foot"},
                     {"{S}_Collar", "{S}_Shoulder", "{S}_Elbow", "{S}_Wrist"}, {"Spine2", "Neck", "Head", ""}));
    v.back().finger = "{S}_Hand";
    v.push_back(with(naming("IMVU-style lf/rt prefixes (a bicep joint in the upper arm)", "lf", "rt",
                            {"PelvisNode", "Spine01", "Spine02", "Spine03", "Spine04"}, "Neck01", "Head"),
                     {"{S}Thigh", "{S}Calf", "{S}Foot", "{S}Toes"},
                     {"{S}Clavicle", "{S}Shoulder", "{S}Elbow", "{S}Wrist"},
                     {"Spine02", "Neck01", "Head", "Head_End"}));
    v.back().hip_joint = "{S}Hip", v.back().upper_twist = "{S}bicep";
    for (size_t i : {4u, 8u}) v[i].head_end = v[i].foot_end = v[i].hand_end = false;
    return v;
  }();
  return all;
}

}  // namespace

TEST_CASE("Side words in the common namings", "[rig]") {
  for (const char* l :
       {"LeftUpLeg", "mixamorig:LeftHand", "HipLeft", "L_Hip", "Hand_L", "LHipJoint", "lThigh", "lhand", "lShldrBend",
        "Character1_LeftArm", "Bip01_L_Thigh", "lefteye", "LFingers", "lfThigh", "lfbicep", "mHipLeft"})
    CHECK(name_side(l) == 1);
  for (const char* r :
       {"RightToeBase", "ShoulderRight", "R_Knee", "Toes_R", "rShin", "rcollar", "RThumb", "rthumb1", "rtCalf"})
    CHECK(name_side(r) == -1);
  for (const char* n : {"Hips", "lowerback", "LowerLeg", "Spine1", "Head", "ring", "Chest2", "leg"})
    CHECK(name_side(n) == 0);
}

TEST_CASE("A map is proposed from the hierarchy in each common naming", "[rig]") {
  for (const Naming& n : namings()) check_naming(n);
}

TEST_CASE("The tree, not the names, decides legs and arms, sides from the feet", "[rig]") {
  // Names say nothing: the chains and the feet decide.
  const Naming n = with(naming("names that say nothing", "A", "B", {"J0", "J1", "J2"}, "J3", "Jhead"),
                        {"Limb{S}1", "Limb{S}2", "Limb{S}3", "Limb{S}4"},
                        {"Branch{S}1", "Branch{S}2", "Branch{S}3", "Branch{S}4"}, {"J1", "J3", "Jhead", "Jhead_End"});
  // No side words: A is built at +x and the toes point +z, so A is left
  // (left = up x forward).
  check_naming(n);
  const RigProposal p = propose_text(build(n));
  CHECK(std::any_of(p.notes.begin(), p.notes.end(),
                    [](const std::string& s) { return s.find("feet's direction") != std::string::npos; }));
}

TEST_CASE("A missing toe or hand tip is a point in the foot's or hand's frame", "[rig]") {
  Naming n = namings()[1];  // Mixamo
  n.label = "Mixamo, no toes, no End Sites on feet and hands";
  n.toe.clear(), n.foot_end = false, n.hand_end = false;
  const RigProposal p = propose_text(build(n));
  for (const auto& [tga, joint, along] : {std::tuple{kLeftToe, "mixamorig:LeftFoot", Vec3(0, 0, 0.35 * 42)},
                                          std::tuple{kRightToe, "mixamorig:RightFoot", Vec3(0, 0, 0.35 * 42)},
                                          std::tuple{kLeftFinger, "mixamorig:LeftHand", Vec3(0.7 * 25, 0, 0)},
                                          std::tuple{kRightFinger, "mixamorig:RightHand", Vec3(-0.7 * 25, 0, 0)}}) {
    INFO(tga20_name(tga));
    const auto& e = p.map.joints[static_cast<size_t>(tga)];
    CHECK(e.sources == one(joint));
    REQUIRE(e.has_offset);
    CHECK((e.offset - along).norm() < 1e-9);
  }
  CHECK(std::count_if(p.notes.begin(), p.notes.end(),
                      [](const std::string& s) { return s.find("added") != std::string::npos; }) == 4);
}

TEST_CASE("A hierarchy without two legs is refused with every TGA-20 joint it lacks", "[rig]") {
  RigBuilder b;
  b.add("Hips", "", Vec3(0, 95, 0));
  b.add("LeftUpLeg", "Hips", Vec3(9, -5, 0));
  b.add("LeftLeg", "LeftUpLeg", Vec3(0, -43, 0));
  b.add("LeftFoot", "LeftLeg", Vec3(0, -42, 0));
  b.end("LeftFoot", Vec3(0, -5, 15));
  b.add("Spine", "Hips", Vec3(0, 20, 0));
  b.add("Chest", "Spine", Vec3(0, 25, 0));
  b.add("Head", "Chest", Vec3(0, 20, 0));
  b.end("Head", Vec3(0, 15, 0));
  for (const auto& [s, x] : {std::pair{"Left", 1.0}, std::pair{"Right", -1.0}}) {
    const std::string S = s;
    b.add(S + "Arm", "Chest", Vec3(16 * x, 0, 0));
    b.add(S + "ForeArm", S + "Arm", Vec3(28 * x, 0, 0));
    b.add(S + "Hand", S + "ForeArm", Vec3(25 * x, 0, 0));
    b.end(S + "Hand", Vec3(18 * x, 0, 0));
  }
  const std::string err = test_util::error_of([&] { propose_text(b.text(), "oneleg.bvh"); });
  CHECK_THAT(err, Catch::Contains("oneleg.bvh") && Catch::Contains("found 1 leg(s)") &&
                      Catch::Contains("TGA-20 joints not placed: left_hip, left_knee, left_ankle, left_toe, right_hip, "
                                      "right_knee, right_ankle, right_toe"));
  CHECK_THAT(err, !Catch::Contains("left_shoulder"));

  // Import: the closest built-in map's missing joints and every joint found, not cut off.
  const auto dir = test_util::temp_dir("rig-refused");
  const std::string path = (dir / "oneleg.bvh").string();
  write_file_atomic(path, b.text());
  const std::string imp = test_util::error_of([&] { import_motion(path, ImportOptions{}); });
  CHECK_THAT(imp, Catch::Contains("no built-in skeleton map fits") && Catch::Contains("found 1 leg(s)") &&
                      Catch::Contains("right_toe") && Catch::Contains("joints found: Hips, LeftUpLeg") &&
                      Catch::Contains("RightHand_End"));
  CHECK_THAT(imp, !Catch::Contains("..."));
  std::filesystem::remove_all(dir);
}

TEST_CASE("Import uses a proposed map when no built-in one fits, and it round-trips through --map", "[rig]") {
  const Naming& n = namings()[1];  // Mixamo without fingers: the built-in mixamo map needs LeftHandIndex1
  const auto dir = test_util::temp_dir("rig-import");
  const std::string path = (dir / "mixamo.bvh").string();
  write_file_atomic(path, build(n));
  const ImportedMotion m = import_motion(path, ImportOptions{});
  CHECK(m.map.name == "proposed");
  const auto& notes = m.source.source.notes;
  CHECK(std::count_if(notes.begin(), notes.end(), [](const std::string& s) {
          return s.find("proposed from the hierarchy") != std::string::npos;
        }) == 1);
  // Left hand tip: the hand's End Site, 18 cm on from the wrist (+x in the file is +x in ginga).
  CHECK((m.tga20.at(0, kLeftFinger) - m.tga20.at(0, kLeftWrist)).isApprox(Vec3(0.18, 0, 0), 1e-6));

  const std::string map_path = (dir / "map.yaml").string();
  write_file_atomic(map_path, format_skeleton_map(m.map));
  ImportOptions with_map;
  with_map.map_path = map_path;
  const ImportedMotion again = import_motion(path, with_map);
  REQUIRE(again.tga20.positions.size() == m.tga20.positions.size());
  for (size_t i = 0; i < m.tga20.positions.size(); ++i) CHECK(again.tga20.positions[i] == m.tga20.positions[i]);
  std::filesystem::remove_all(dir);
}

TEST_CASE("Every shared recording imports, the maps proposed for the shared BVHs agree with the built-in ones",
          "[rig][data]") {
  const std::string root = test_util::shared_data("mocap");
  if (!std::filesystem::exists(root)) {
    WARN("skipped: " << root << " is absent (the shared mocap data is not on this machine)");
    return;
  }
  int bvh = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string path = entry.path().string();
    const bool is_bvh = entry.path().extension() == ".bvh";
    const bool is_dance = entry.is_directory() && std::filesystem::exists(entry.path() / "skeletons.json");
    if (!is_bvh && !is_dance) continue;
    INFO(path);
    const ImportedMotion builtin = import_motion(path, ImportOptions{});
    CHECK(builtin.map.origin == "built-in");
    if (!is_bvh) continue;
    ++bvh;
    const RigProposal p = propose_skeleton_map(read_bvh(path), UpAxis::y, path);
    const auto dir = test_util::temp_dir("rig-shared");
    ImportOptions opt;
    opt.map_path = (dir / "proposed.yaml").string();
    write_file_atomic(opt.map_path, format_skeleton_map(p.map));
    const ImportedMotion proposed = import_motion(path, opt);
    std::filesystem::remove_all(dir);
    // Same joints where the built-in map names a joint of the file; the
    // head and hand tips (points the built-in map adds) within 10 cm.
    for (int j = 0; j < kTga20JointCount; ++j) {
      INFO(tga20_name(j));
      const auto& want = builtin.map.joints[static_cast<size_t>(j)];
      double worst = 0;
      for (int f = 0; f < builtin.tga20.frames(); ++f)
        worst = std::max(worst, (proposed.tga20.at(f, j) - builtin.tga20.at(f, j)).norm());
      if (!want.has_offset) CHECK(p.map.joints[static_cast<size_t>(j)].sources == want.sources);
      CHECK(worst < (want.has_offset ? 0.12 : 1e-9));
    }
  }
  CHECK(bvh == 3);
}

TEST_CASE("A z-up hierarchy gives the same map with up = z", "[rig]") {
  const Naming& n = namings()[0];  // CMU
  const std::string text = build(n);
  BvhClip y_up = parse_bvh(text, "y.bvh");
  BvhClip z_up = y_up;
  for (auto& j : z_up.skeleton.joints) j.offset = to_z_up(j.offset, UpAxis::y);
  const RigProposal a = propose_skeleton_map(y_up, UpAxis::y, "y.bvh"),
                    b = propose_skeleton_map(z_up, UpAxis::z, "z.bvh");
  for (int j = 0; j < kTga20JointCount; ++j)
    CHECK(a.map.joints[static_cast<size_t>(j)].sources == b.map.joints[static_cast<size_t>(j)].sources);
  // Read as y-up, the same file is a body lying down: no legs reach down.
  CHECK_THAT(test_util::error_of([&] { propose_skeleton_map(z_up, UpAxis::y, "z.bvh"); }),
             Catch::Contains("TGA-20 joints not placed"));
}

TEST_CASE("OFFSETs in turned frames (as Bandai's): the chains are read from frame 0's pose", "[rig]") {
  Naming n = namings()[1];  // Mixamo, here without toes and End Sites
  n.toe.clear(), n.foot_end = false, n.hand_end = false;
  BvhClip clip = parse_bvh(build(n), "turned.bvh");
  // Every OFFSET turned by -90 degrees about z; frame 0 turns the root back,
  // so frame 0 stands upright while the rest pose lies on its side.
  const Eigen::Matrix3d q = rotation_zxy_deg(Vec3(90, 0, 0));
  for (auto& j : clip.skeleton.joints) j.offset = q.transpose() * j.offset;
  for (int f = 0; f < clip.frames; ++f)
    clip.values[static_cast<size_t>(f * clip.skeleton.channel_count + 3)] = 90;  // root Zrotation
  const auto dir = test_util::temp_dir("rig-turned");
  const std::string path = (dir / "turned.bvh").string();
  write_file_atomic(path, format_bvh(clip));
  const ImportedMotion m = import_motion(path, ImportOptions{});
  std::filesystem::remove_all(dir);
  CHECK(m.map.name == "proposed");
  const auto& notes = m.source.source.notes;
  CHECK(std::any_of(notes.begin(), notes.end(),
                    [](const std::string& s) { return s.find("frame 0's pose") != std::string::npos; }));
  CHECK(m.map.joints[kLeftHip].sources == one("mixamorig:LeftUpLeg"));
  // The added hand tip goes on along the forearm by 0.7 of it, the toe
  // forward (horizontal) by 0.35 of the shin, in the upright frame.
  const Vec3 forearm = m.tga20.at(0, kLeftWrist) - m.tga20.at(0, kLeftElbow);
  CHECK((m.tga20.at(0, kLeftFinger) - m.tga20.at(0, kLeftWrist) - 0.7 * forearm).norm() < 1e-9);
  const Vec3 toe = m.tga20.at(0, kLeftToe) - m.tga20.at(0, kLeftAnkle);
  const double shin = (m.tga20.at(0, kLeftAnkle) - m.tga20.at(0, kLeftKnee)).norm();
  CHECK(toe.norm() == Approx(0.35 * shin));
  CHECK(std::abs(toe.z()) < 1e-9);  // horizontal (ginga is z up)
  CHECK(toe.dot(m.tga20.at(0, kLeftShoulder) - m.tga20.at(0, kRightShoulder)) ==
        Approx(0).margin(1e-9));  // not sideways
}
