#include "tga/rig_proposal.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>

#include "tga/error.h"

namespace tga {

namespace {

// Words of a joint name, lower case: split at separators, at lower->upper
// and letter<->digit changes, and before the last capital of a capital run
// followed by a lower-case letter ("LHipJoint" -> l, hip, joint).
std::vector<std::string> name_tokens(std::string_view name) {
  if (const size_t p = name.find_last_of(":|"); p != std::string_view::npos) name = name.substr(p + 1);
  std::vector<std::string> out(1);
  auto cut = [&] {
    if (!out.back().empty()) out.emplace_back();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      cut();
      continue;
    }
    if (i > 0 && !out.back().empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if ((std::islower(prev) && std::isupper(c)) || (std::isdigit(prev) != 0) != (std::isdigit(c) != 0) ||
          (std::isupper(prev) && std::isupper(c) && next_lower))
        cut();
    }
    out.back() += static_cast<char>(std::tolower(c));
  }
  if (out.back().empty()) out.pop_back();
  return out;
}

bool is_body_part(std::string_view w) {
  static const char* const parts[] = {
      "hip",     "thigh",    "shin",        "knee",     "upleg", "foot",  "ankle",   "toe",      "toes",     "heel",
      "buttock", "collar",   "clavicle",    "shoulder", "shldr", "uparm", "forearm", "loarm",    "elbow",    "wrist",
      "hand",    "finger",   "fingers",     "thumb",    "index", "mid",   "middle",  "ring",     "pinky",    "eye",
      "ear",     "pectoral", "metatarsals", "bigtoe",   "arm",   "leg",   "calf",    "lowerarm", "lowerleg", "bicep"};
  return std::any_of(std::begin(parts), std::end(parts), [&](const char* p) { return w == p; });
}

// The length of a side prefix on a body part ("l"/"r" of lThigh or
// rcollar, "lf"/"rt" of lfThigh or rtbicep), 0 if none; `side` gets it.
size_t side_prefix(const std::string& t, int& side) {
  for (const auto& [p, s] : {std::pair{"lf", 1}, std::pair{"rt", -1}, std::pair{"l", 1}, std::pair{"r", -1}}) {
    const size_t n = std::char_traits<char>::length(p);
    if (t.size() > n + 1 && t.compare(0, n, p) == 0 && is_body_part(std::string_view(t).substr(n))) return side = s, n;
  }
  return 0;
}

int token_side(const std::string& t) {
  if (t == "left" || t == "l" || t == "lf" || t == "lft") return 1;
  if (t == "right" || t == "r" || t == "rt" || t == "rgt") return -1;
  if (t.size() > 4 && t.rfind("left", 0) == 0) return 1;
  if (t.size() > 5 && t.rfind("right", 0) == 0) return -1;
  int side = 0;
  side_prefix(t, side);
  return side;
}

// A token without its side prefix ("rshin" -> "shin").
std::string part_word(const std::string& t) {
  int side = 0;
  return t.substr(side_prefix(t, side));
}

// An elbow or a knee by its name: Elbow, Knee, Shin, Calf, ForeArm,
// LowerArm, LowerLeg, or Mixamo's Leg below an UpLeg.
bool names_middle_joint(std::string_view name) {
  const auto tokens = name_tokens(name);
  for (size_t i = 0; i < tokens.size(); ++i) {
    const std::string w = part_word(tokens[i]), prev = i ? tokens[i - 1] : "";
    for (const char* m : {"elbow", "knee", "shin", "calf", "forearm", "loarm", "lowerarm", "lowerleg"})
      if (w == m) return true;
    const bool lower = prev == "fore" || prev == "lower" || prev == "lo" || prev == "low";
    if ((w == "arm" && lower) || (w == "leg" && prev != "up" && prev != "upper" && prev != "hi" && prev != "u"))
      return true;
  }
  return false;
}

bool has_token(std::string_view name, std::initializer_list<const char*> words) {
  for (const auto& t : name_tokens(name))
    for (const char* w : words)
      if (part_word(t) == w) return true;
  return false;
}

// World positions and rotations of one pose of the skeleton.
struct WorldPose {
  std::vector<Vec3> x;
  std::vector<Eigen::Quaterniond> r;
};

// The pose of the OFFSETs (all rotations zero), or of frame `f` (for files
// whose OFFSETs are no standing body, as Bandai's are).
WorldPose world_pose(const BvhClip& clip, int f) {
  const BvhSkeleton& s = clip.skeleton;
  BvhPose local;
  if (f >= 0) {
    bvh_local_pose(s, clip.frame(f), local);
  } else {
    local.rotation.assign(s.joints.size(), Eigen::Quaterniond::Identity());
    for (const auto& j : s.joints) local.translation.push_back(j.offset);
  }
  WorldPose w;
  w.r.resize(s.joints.size());
  bvh_world_positions(s, local, w.x);
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const int p = s.joints[j].parent;
    w.r[j] = p < 0 ? local.rotation[j] : w.r[static_cast<size_t>(p)] * local.rotation[j];
  }
  return w;
}

// One pose and what each joint's subtree reaches in it.
struct RestTree {
  const BvhSkeleton& skel;
  WorldPose pose;
  Vec3 up;
  std::vector<std::vector<int>> children;
  std::vector<double> reach, top, bottom;  // longest path below; highest, lowest point of the subtree
  std::vector<int> subtree_size;
  double size = 0;  // largest extent of the body along an axis

  RestTree(const BvhSkeleton& s, WorldPose w, const Vec3& up_axis) : skel(s), pose(std::move(w)), up(up_axis) {
    const size_t n = s.joints.size();
    children.resize(n);
    for (size_t j = 0; j < n; ++j)
      if (s.joints[j].parent >= 0) children[static_cast<size_t>(s.joints[j].parent)].push_back(static_cast<int>(j));
    reach.assign(n, 0), subtree_size.assign(n, 1), top.resize(n), bottom.resize(n);
    for (size_t j = 0; j < n; ++j) top[j] = bottom[j] = height(static_cast<int>(j));
    for (size_t k = n; k-- > 0;) {  // parents come first: children are done before their parent
      const int p = s.joints[k].parent;
      if (p < 0) continue;
      const auto q = static_cast<size_t>(p);
      reach[q] = std::max(reach[q], branch(static_cast<int>(k)));
      top[q] = std::max(top[q], top[k]), bottom[q] = std::min(bottom[q], bottom[k]);
      subtree_size[q] += subtree_size[k];
    }
    for (int a = 0; a < 3; ++a) {
      double lo = INFINITY, hi = -INFINITY;
      for (const Vec3& p : pose.x) lo = std::min(lo, p[a]), hi = std::max(hi, p[a]);
      size = std::max(size, n ? hi - lo : 0.0);
    }
  }
  const BvhJoint& joint(int j) const { return skel.joints[static_cast<size_t>(j)]; }
  const std::string& name(int j) const { return joint(j).name; }
  const Vec3& at(int j) const { return pose.x[static_cast<size_t>(j)]; }
  double height(int j) const { return up.dot(at(j)); }
  double bone(int c) const { return joint(c).parent < 0 ? 0 : (at(c) - at(joint(c).parent)).norm(); }
  double branch(int c) const { return bone(c) + reach[static_cast<size_t>(c)]; }
  // Limbs and the torso are long; toes, fingers and the head are not.
  std::vector<int> long_children(int j) const {
    std::vector<int> out;
    for (int c : children[static_cast<size_t>(j)])
      if (branch(c) >= 0.2 * size) out.push_back(c);
    return out;
  }
  bool same_place(int a, int b) const { return (at(a) - at(b)).norm() <= 1e-6 * size; }
  Vec3 horizontal(const Vec3& v) const { return v - up * up.dot(v); }
};

// Down from `j` along its one long branch, the first joint where two long
// branches part (pelvis, chest), or -1 where the long branches end.
int first_parting(const RestTree& t, int j) {
  while (j >= 0) {
    const auto lc = t.long_children(j);
    if (lc.size() >= 2) return j;
    j = lc.empty() ? -1 : lc[0];
  }
  return -1;
}

// Where a branch that looks like one limb parts into two (Daz's pelvis
// carrying both thighs), its long branches; else the branch itself.
std::vector<int> limb_starts(const RestTree& t, int c) {
  const int j = first_parting(t, c);
  return j < 0 ? std::vector<int>{c} : t.long_children(j);
}

// From `a` down, always into the child that reaches furthest (or highest).
std::vector<int> main_path(const RestTree& t, int a, bool highest) {
  std::vector<int> path{a};
  for (int j = a; !t.children[static_cast<size_t>(j)].empty();) {
    const auto& ch = t.children[static_cast<size_t>(j)];
    j = *std::max_element(ch.begin(), ch.end(), [&](int p, int q) {
      return highest ? t.top[static_cast<size_t>(p)] < t.top[static_cast<size_t>(q)] : t.branch(p) < t.branch(q);
    });
    path.push_back(j);
  }
  return path;
}

// A limb's points: its hub, then the path without twist/roll joints and
// without joints at the place of the one before (kept: the first).
struct LimbPoints {
  std::vector<int> pts;  // pts[0] is the hub
  int at_hub = -1;       // last joint of the path at the hub's place, if any
  int side_vote = 0;
};

LimbPoints limb_points(const RestTree& t, int hub, int a, bool highest) {
  LimbPoints l;
  l.pts.push_back(hub);
  const auto path = main_path(t, a, highest);
  for (size_t i = 0; i < path.size(); ++i) {
    const int j = path[i];
    l.side_vote += name_side(t.name(j));
    if (i + 1 < path.size() && has_token(t.name(j), {"twist", "roll", "bicep"})) continue;
    if (t.same_place(j, l.pts.back())) {
      if (l.pts.size() == 1) l.at_hub = j;
      continue;
    }
    l.pts.push_back(j);
  }
  return l;
}

// The two longest consecutive bones: of the pairs within 10% of the
// longest, the most distal (a long clavicle or pelvis bone loses to the
// upper arm or thigh). Index k into pts: upper joint pts[k].
std::optional<size_t> long_bone_pair(const RestTree& t, const LimbPoints& l) {
  const auto& p = l.pts;
  if (p.size() < 4) return std::nullopt;
  auto len = [&](size_t k) { return (t.at(p[k + 1]) - t.at(p[k])).norm(); };
  std::vector<double> pair(p.size() - 2);
  for (size_t k = 0; k + 2 < p.size(); ++k) pair[k] = len(k) + len(k + 1);
  const size_t first = l.at_hub >= 0 ? 0 : 1;  // the hub itself is no limb joint
  if (first >= pair.size()) return std::nullopt;
  const double best = *std::max_element(pair.begin() + static_cast<long>(first), pair.end());
  for (size_t k = pair.size(); k-- > first;)
    if (pair[k] >= 0.9 * best) return k;
  return std::nullopt;
}

struct Limb {
  LimbPoints points;
  std::array<int, 3> joints{};  // hip, knee, ankle or shoulder, elbow, wrist
  int next = -1, last = -1;     // beyond the ankle or wrist: the next point (toe) and the last (hand tip)
};

// The elbow or knee as named, when the names say (index into pts).
std::optional<size_t> named_middle(const RestTree& t, const LimbPoints& l) {
  for (size_t m = 1; m + 1 < l.pts.size(); ++m)
    if (names_middle_joint(t.name(l.pts[m])) && (m >= 2 || l.at_hub >= 0)) return m;
  return std::nullopt;
}

std::optional<Limb> read_limb(const RestTree& t, int hub, int start) {
  Limb limb;
  limb.points = limb_points(t, hub, start, false);
  auto k = long_bone_pair(t, limb.points);
  if (const auto m = named_middle(t, limb.points)) k = *m - 1;
  if (!k) return std::nullopt;
  const auto& p = limb.points.pts;
  limb.joints = {*k == 0 ? limb.points.at_hub : p[*k], p[*k + 1], p[*k + 2]};
  if (*k + 3 < p.size()) limb.next = p[*k + 3], limb.last = p.back();
  return limb;
}

class Proposer {
 public:
  Proposer(const BvhClip& clip, int frame, UpAxis up, const std::string& file)
      : t_(clip.skeleton, world_pose(clip, frame), up == UpAxis::y ? Vec3::UnitY() : Vec3::UnitZ()), file_(file) {}

  RigProposal run() {
    out_.map.name = "proposed";
    out_.map.origin = "proposed from the hierarchy of " + file_;
    const int pelvis = find_pelvis();
    if (pelvis >= 0) {
      set(kRoot, {t_.name(pelvis)});
      const auto long_ch = t_.long_children(pelvis);
      const int torso =
          *std::max_element(long_ch.begin(), long_ch.end(), [&](int a, int b) { return top(a) < top(b); });
      legs(pelvis, torso, long_ch);
      if (top(torso) - t_.height(pelvis) < 0.2 * t_.size)
        problems_.push_back("no branch of pelvis '" + t_.name(pelvis) + "' rises to a torso");
      else
        torso_and_arms(pelvis, torso);
    }
    finish();
    return out_;
  }

 private:
  RestTree t_;
  std::string file_;
  RigProposal out_;
  std::array<bool, kTga20JointCount> placed_{};
  std::vector<std::string> problems_;
  Vec3 left_dir_ = Vec3::UnitX();

  double top(int j) const { return t_.top[static_cast<size_t>(j)]; }
  double bottom(int j) const { return t_.bottom[static_cast<size_t>(j)]; }

  void set(int tga, std::vector<std::string> sources) {
    auto& e = out_.map.joints[static_cast<size_t>(tga)];
    e.sources = std::move(sources);
    placed_[static_cast<size_t>(tga)] = true;
  }
  void set_point(int tga, int joint, const Vec3& offset) {
    set(tga, {t_.name(joint)});
    auto& e = out_.map.joints[static_cast<size_t>(tga)];
    e.has_offset = true, e.offset = offset;
  }

  int find_pelvis() {
    int root = -1;
    for (size_t j = 0; j < t_.skel.joints.size(); ++j)
      if (t_.skel.joints[j].parent < 0 && (root < 0 || t_.subtree_size[j] > t_.subtree_size[static_cast<size_t>(root)]))
        root = static_cast<int>(j);
    const int pelvis = first_parting(t_, root);
    if (pelvis < 0) problems_.push_back("no joint where two long branches (legs, torso) part");
    return pelvis;
  }

  // Which of two limbs is the left one: by names, else by `left` (a
  // direction), else +x; says how in a note.
  bool first_is_left(const Limb& a, const Limb& b, const std::optional<Vec3>& left, const char* what) {
    if (a.points.side_vote != b.points.side_vote) return a.points.side_vote > b.points.side_vote;
    const Vec3 dir = left.value_or(Vec3::UnitX());
    out_.notes.push_back(std::string(what) + ": left and right told " +
                         (left ? "by the feet's direction (left = up x forward)" : "by assuming +x is left") +
                         ", as the names say no side");
    return dir.dot(t_.at(a.joints[0])) >= dir.dot(t_.at(b.joints[0]));
  }

  std::optional<Vec3> left_from_feet(const Limb& a, const Limb& b) const {
    if (a.next < 0 || b.next < 0) return std::nullopt;
    const Vec3 fwd = t_.horizontal(t_.at(a.next) - t_.at(a.joints[2]) + t_.at(b.next) - t_.at(b.joints[2]));
    if (fwd.norm() < 1e-9 * t_.size) return std::nullopt;
    return t_.up.cross(fwd.normalized());
  }

  void legs(int pelvis, int torso, const std::vector<int>& long_ch) {
    std::vector<int> starts;
    for (int c : long_ch)
      if (c != torso)
        for (int s : limb_starts(t_, c)) starts.push_back(s);
    std::sort(starts.begin(), starts.end(), [&](int a, int b) { return bottom(a) < bottom(b); });
    std::vector<Limb> found;
    for (int s : starts)
      if (found.size() < 2 && bottom(s) < t_.height(pelvis) - 0.25 * t_.size)
        if (auto l = read_limb(t_, t_.joint(s).parent, s)) found.push_back(*l);
    if (found.size() < 2) {
      problems_.push_back("found " + std::to_string(found.size()) + " leg(s) reaching down from pelvis '" +
                          t_.name(pelvis) + "', need 2");
      return;
    }
    const bool first_left = first_is_left(found[0], found[1], left_from_feet(found[0], found[1]), "legs");
    const Limb& left = found[first_left ? 0 : 1];
    const Limb& right = found[first_left ? 1 : 0];
    const Vec3 across = t_.horizontal(t_.at(left.joints[0]) - t_.at(right.joints[0]));
    if (across.norm() > 1e-9 * t_.size) left_dir_ = across.normalized();
    place_leg(left, kLeftHip, "left");
    place_leg(right, kRightHip, "right");
  }

  // A point `along` beyond `end`, in the frame of `end` (or of its joint,
  // when `end` is an End Site): a toe or a hand tip the file lacks.
  void add_tip(int tga, int end, const Vec3& along_local, const std::string& what) {
    const int joint = t_.joint(end).end_site ? t_.joint(end).parent : end;
    const Eigen::Quaterniond to_local = t_.pose.r[static_cast<size_t>(joint)].inverse();
    set_point(tga, joint, to_local * (t_.at(end) - t_.at(joint)) + along_local);
    out_.notes.push_back(what + " added " + format_length(along_local.norm()) + " file units beyond '" + t_.name(end) +
                         "'");
  }
  static std::string format_length(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }

  void place_leg(const Limb& l, int hip, const std::string& side) {
    for (int k = 0; k < 3; ++k) set(hip + k, {t_.name(l.joints[static_cast<size_t>(k)])});
    if (l.next >= 0) return set(hip + 3, {t_.name(l.next)});
    const double shin = (t_.at(l.joints[2]) - t_.at(l.joints[1])).norm();
    const int ankle = l.joints[2], joint = t_.joint(ankle).end_site ? t_.joint(ankle).parent : ankle;
    const Vec3 forward = t_.pose.r[static_cast<size_t>(joint)].inverse() * left_dir_.cross(t_.up);
    add_tip(hip + 3, ankle, forward * 0.35 * shin, side + " toe (the foot has no toe or End Site)");
  }

  void place_arm(const Limb& l, int shoulder, const std::string& side) {
    for (int k = 0; k < 3; ++k) set(shoulder + k, {t_.name(l.joints[static_cast<size_t>(k)])});
    if (l.last >= 0) return set(shoulder + 3, {t_.name(l.last)});
    // On along the forearm as the wrist's own OFFSET points (the same in any pose).
    add_tip(shoulder + 3, l.joints[2], 0.7 * t_.joint(l.joints[2]).offset,
            side + " hand tip (the hand has no finger or End Site)");
  }

  void torso_and_arms(int pelvis, int torso) {
    const int chest = first_parting(t_, torso);
    if (chest < 0) {
      problems_.push_back("the torso from '" + t_.name(torso) + "' parts into no two arms");
      return;
    }
    spine(pelvis, chest);
    std::vector<int> cands;
    for (int c : t_.children[static_cast<size_t>(chest)]) {
      const auto starts = t_.branch(c) >= 0.2 * t_.size ? limb_starts(t_, c) : std::vector<int>{c};
      cands.insert(cands.end(), starts.begin(), starts.end());
    }
    const auto head_it = std::max_element(cands.begin(), cands.end(), [&](int a, int b) { return top(a) < top(b); });
    const int head_start = *head_it;
    cands.erase(head_it);
    neck_and_head(t_.joint(head_start).parent, head_start);
    auto lateral = [&](int c) {
      double m = 0;
      for (int j : main_path(t_, c, false)) m = std::max(m, t_.horizontal(t_.at(j) - t_.at(chest)).norm());
      return m;
    };
    std::vector<int> arm_starts;
    for (int c : cands)
      if (t_.branch(c) >= 0.2 * t_.size) arm_starts.push_back(c);
    std::sort(arm_starts.begin(), arm_starts.end(), [&](int a, int b) { return lateral(a) > lateral(b); });
    std::vector<Limb> arms;
    for (int s : arm_starts)
      if (arms.size() < 2)
        if (auto l = read_limb(t_, t_.joint(s).parent, s)) arms.push_back(*l);
    if (arms.size() < 2) {
      problems_.push_back("found " + std::to_string(arms.size()) + " arm(s) at chest '" + t_.name(chest) + "', need 2");
      return;
    }
    const bool first_left = first_is_left(arms[0], arms[1], left_dir_, "arms");
    place_arm(arms[first_left ? 0 : 1], kLeftShoulder, "left");
    place_arm(arms[first_left ? 1 : 0], kRightShoulder, "right");
  }

  // mid_torso: the spine joint nearest half-way along the spine (joints at
  // the place of the one below passed over), else the mean of pelvis and chest.
  void spine(int pelvis, int chest) {
    std::vector<int> chain;
    for (int j = chest; j != pelvis; j = t_.joint(j).parent) chain.push_back(j);
    std::vector<int> path{pelvis};
    for (auto it = chain.rbegin(); it != chain.rend(); ++it)
      if (!t_.same_place(*it, path.back())) path.push_back(*it);
    std::vector<double> arc{0};
    for (size_t i = 1; i < path.size(); ++i) arc.push_back(arc.back() + (t_.at(path[i]) - t_.at(path[i - 1])).norm());
    const double half = arc.back() / 2;
    size_t best = 0;
    for (size_t i = 1; i + 1 < path.size(); ++i)
      if (best == 0 || std::abs(arc[i] - half) < std::abs(arc[best] - half)) best = i;
    if (best > 0)
      set(kMidTorso, {t_.name(path[best])});
    else
      set(kMidTorso, {t_.name(pelvis), t_.name(chest)});
  }

  // The head branch from the joint it hangs from (the chest, or the joint
  // below it where its long branch parts).
  void neck_and_head(int hub, int head_start) {
    const LimbPoints b = limb_points(t_, hub, head_start, true);
    if (b.pts.size() < 2) {
      problems_.push_back("no neck or head above '" + t_.name(hub) + "'");
      return;
    }
    int head = -1;
    for (size_t i = 1; i < b.pts.size() && head < 0; ++i)
      if (!t_.joint(b.pts[i]).end_site && has_token(t_.name(b.pts[i]), {"head"}) &&
          !has_token(t_.name(b.pts[i]), {"top", "end", "nub", "tip"}))
        head = b.pts[i];
    if (head < 0) head = t_.joint(b.pts.back()).end_site && b.pts.size() > 2 ? b.pts[b.pts.size() - 2] : b.pts.back();
    set(kNeck, {t_.name(head == b.pts[1] ? hub : b.pts[1])});
    const auto& ch = t_.children[static_cast<size_t>(head)];
    if (ch.size() == 1 && !t_.same_place(ch[0], head))
      set(kHead, {t_.name(head), t_.name(ch[0])});
    else
      set(kHead, {t_.name(head)});
  }

  void finish() {
    std::string missing;
    for (int j = 0; j < kTga20JointCount; ++j)
      if (!placed_[static_cast<size_t>(j)]) missing += (missing.empty() ? "" : ", ") + std::string(tga20_name(j));
    if (missing.empty()) return;
    std::string why;
    for (const auto& p : problems_) why += (why.empty() ? "" : "; ") + p;
    throw InputError(
        file_, 0,
        "no skeleton map can be proposed from the hierarchy: " + why + "; TGA-20 joints not placed: " + missing);
  }
};

}  // namespace

int name_side(std::string_view joint_name) {
  for (const auto& t : name_tokens(joint_name))
    if (const int s = token_side(t)) return s;
  return 0;
}

RigProposal propose_skeleton_map(const BvhClip& clip, UpAxis up, const std::string& file) {
  if (clip.skeleton.joints.empty()) throw InputError(file, 0, "no joints: no skeleton map can be proposed");
  try {
    return Proposer(clip, -1, up, file).run();
  } catch (const InputError&) {
    if (clip.frames == 0) throw;
    try {
      RigProposal p = Proposer(clip, 0, up, file).run();
      p.notes.insert(p.notes.begin(), "the OFFSETs show no standing body: chains read from frame 0's pose");
      return p;
    } catch (const InputError&) {
    }
    throw;
  }
}

}  // namespace tga
