#include "tga/reference_dancer.h"

#include <algorithm>
#include <cmath>

#include "tga/random.h"

namespace tga {

namespace {

constexpr double kDeg = M_PI / 180.0;
using Mat3 = Eigen::Matrix3d;

Mat3 rx(double deg) { return Eigen::AngleAxisd(deg * kDeg, Vec3::UnitX()).toRotationMatrix(); }
Mat3 ry(double deg) { return Eigen::AngleAxisd(deg * kDeg, Vec3::UnitY()).toRotationMatrix(); }
Mat3 rz(double deg) { return Eigen::AngleAxisd(deg * kDeg, Vec3::UnitZ()).toRotationMatrix(); }

// Body proportions of a 1.66 m dancer, centimetres, BVH axes (x left, y up,
// z forward), each offset from the TGA-20 parent.
constexpr double kThigh = 43, kShin = 41, kAnkleHeight = 6;
const Vec3 kHipOffset(9, -4, 0);
const Vec3 kToeOffset(0, -kAnkleHeight, 13);
constexpr double kStandingRootHeight = kAnkleHeight + kShin + kThigh + 4;

BvhSkeleton dancer_skeleton() {
  std::array<Vec3, kTga20JointCount> o, e;  // Eigen leaves vectors uninitialised
  o.fill(Vec3::Zero());
  e.fill(Vec3::Zero());
  o[kLeftHip] = kHipOffset;
  o[kRightHip] = Vec3(-kHipOffset.x(), kHipOffset.y(), 0);
  o[kLeftKnee] = o[kRightKnee] = Vec3(0, -kThigh, 0);
  o[kLeftAnkle] = o[kRightAnkle] = Vec3(0, -kShin, 0);
  o[kLeftToe] = o[kRightToe] = kToeOffset;
  o[kMidTorso] = Vec3(0, 22, 0);
  o[kNeck] = Vec3(0, 25, 0);
  o[kHead] = Vec3(0, 14, 0);
  o[kLeftShoulder] = Vec3(17, -3, 0);
  o[kRightShoulder] = Vec3(-17, -3, 0);
  o[kLeftElbow] = o[kRightElbow] = Vec3(0, -28, 0);
  o[kLeftWrist] = o[kRightWrist] = Vec3(0, -25, 0);
  o[kLeftFinger] = o[kRightFinger] = Vec3(0, -17, 0);
  e[kLeftToe] = e[kRightToe] = Vec3(0, 0, 4);
  e[kHead] = Vec3(0, 11, 0);
  e[kLeftFinger] = e[kRightFinger] = Vec3(0, -1, 0);
  return tga20_bvh_skeleton(o, e);
}

// 0 -> 1 -> 0 over [start, start + len) of a bar phase measured in beats,
// wrapping at the bar length; smooth (sin^2) so velocities stay continuous.
double bump(double u, double start, double len, double bar) {
  double x = std::fmod(u - start, bar);
  if (x < 0) x += bar;
  if (x >= len) return 0;
  const double s = std::sin(M_PI * x / len);
  return s * s;
}

// Everything that varies from cycle to cycle: multipliers near 1 on each
// movement's amplitude and small offsets (cm, degrees).
struct CycleStyle {
  std::array<double, 12> gain;
  std::array<double, 6> offset;
};

// Spread per style, set so that the mean variance across cycles lands near
// the paper's captured dancers (samba ~650 mm^2, Charleston ~3800 mm^2).
CycleStyle draw_cycle(Rng& rng, DanceStyle style, double variation) {
  const double gain_sd = style == DanceStyle::charleston ? 0.65 : 0.45;  // the waltz as steady as the samba
  const double offset_sd = style == DanceStyle::charleston ? 8.0 : 4.5;
  CycleStyle c;
  for (double& g : c.gain) g = std::clamp(1.0 + gain_sd * variation * rng.normal(), 0.2, 2.0);
  for (double& o : c.offset) o = offset_sd * variation * rng.normal();
  return c;
}

CycleStyle blend(const CycleStyle& a, const CycleStyle& b, double w) {
  CycleStyle c;
  for (size_t i = 0; i < a.gain.size(); ++i) c.gain[i] = (1 - w) * a.gain[i] + w * b.gain[i];
  for (size_t i = 0; i < a.offset.size(); ++i) c.offset[i] = (1 - w) * a.offset[i] + w * b.offset[i];
  return c;
}

// A pose as the dancer thinks it: pelvis, feet on the floor, and the joint
// angles of the upper body (degrees).
struct DancePose {
  Vec3 pelvis = Vec3(0, kStandingRootHeight, 0);
  double pelvis_yaw = 0, pelvis_pitch = 0, pelvis_roll = 0;
  Vec3 foot[2] = {Vec3(10, kAnkleHeight, 0), Vec3(-10, kAnkleHeight, 0)};  // ankle targets: left, right
  double foot_yaw[2] = {0, 0};
  Vec3 torso = Vec3::Zero(), neck = Vec3::Zero(), head = Vec3::Zero();  // (pitch x, yaw y, roll z)
  double arm_flex[2] = {0, 0}, arm_abduct[2] = {10, 10}, elbow_flex[2] = {20, 20};
};

// Every movement turns (velocity zero) on the beats, where steps land, so
// the body's speed dips on the beat as in captured dance.

// Samba no pe, 2 beats to the bar: weight changes from foot to foot, a step
// back on each beat, down-bounce on every half beat, hip sway and twist,
// arms in opposition.
DancePose samba_pose(double u, const CycleStyle& s) {
  constexpr double bar = 2;
  const auto& g = s.gain;
  DancePose p;
  const double w = std::cos(M_PI * u);  // weight: + over the left foot on beat 1
  p.pelvis.x() += 4.0 * g[0] * w + 0.5 * s.offset[0];
  p.pelvis.y() += -5.0 - 2.5 * g[1] * (0.5 + 0.5 * std::cos(4 * M_PI * u));
  p.pelvis.z() += 1.5 * std::cos(2 * M_PI * u) + 0.5 * s.offset[1];
  p.pelvis_roll = -7.0 * g[2] * w;
  p.pelvis_yaw = 10.0 * g[3] * w + s.offset[2];
  p.pelvis_pitch = 6.0 + 3.0 * std::cos(4 * M_PI * u);
  // The free foot steps back and returns between two beats.
  const double rstep = bump(u, 0.0, 1.0, bar), lstep = bump(u, 1.0, 1.0, bar);
  p.foot[0] += Vec3(0.3 * s.offset[3], 5.0 * g[4] * lstep, -9.0 * g[4] * lstep);
  p.foot[1] += Vec3(0.3 * s.offset[4], 5.0 * g[5] * rstep, -9.0 * g[5] * rstep);
  p.foot_yaw[0] = 12 + 8 * lstep;
  p.foot_yaw[1] = -12 - 8 * rstep;
  p.torso = Vec3(-4.0 + 3.0 * g[7] * std::cos(4 * M_PI * u), -9.0 * g[8] * w, 4.0 * w);
  p.neck = Vec3(-2, 4.0 * w, -3.0 * w);
  p.head = Vec3(3.0 * std::cos(4 * M_PI * u), 0, 0);
  p.arm_flex[0] = -25.0 * g[9] * w - 15 + s.offset[5];
  p.arm_flex[1] = 25.0 * g[10] * w - 15 - s.offset[5];
  p.arm_abduct[0] = p.arm_abduct[1] = 25.0 + 8.0 * g[11] * std::cos(2 * M_PI * u);
  p.elbow_flex[0] = 75.0 + 20.0 * g[11] * w;
  p.elbow_flex[1] = 75.0 - 20.0 * g[11] * w;
  return p;
}

// Charleston, 4 beats to the bar: right foot kicks forward (out on beat 2),
// left foot kicks back (out on beat 4), feet swivel on every beat, knees
// bounce down on the beat, torso counter-leans, arms swing in parallel.
DancePose charleston_pose(double u, const CycleStyle& s) {
  constexpr double bar = 4;
  const auto& g = s.gain;
  DancePose p;
  const double kick_fwd = bump(u, 0.0, 2.0, bar), kick_back = bump(u, 2.0, 2.0, bar);
  const double support = std::cos(M_PI * u / 2);  // + over the left foot around beat 1
  const double beat = std::cos(M_PI * u);         // +1 on odd beats, -1 on even ones
  p.pelvis.x() += 6.0 * g[0] * support + 0.5 * s.offset[0];
  p.pelvis.y() += -7.0 - 3.5 * g[1] * (0.5 - 0.5 * std::cos(2 * M_PI * u));
  p.pelvis.z() += -3.0 * kick_fwd + 3.0 * kick_back + 0.5 * s.offset[1];
  p.pelvis_roll = -6.0 * g[2] * support;
  p.pelvis_yaw = 14.0 * g[3] * beat + s.offset[2];
  p.pelvis_pitch = 8.0 + 6.0 * kick_back;
  p.foot[1] += Vec3(0.3 * s.offset[3], 16.0 * g[4] * kick_fwd, 28.0 * g[4] * kick_fwd);
  p.foot[0] += Vec3(0.3 * s.offset[4], 20.0 * g[5] * kick_back, -26.0 * g[5] * kick_back);
  // Swivel: toes in, toes out, on every beat.
  const double swivel = 28.0 * g[6] * beat;
  p.foot_yaw[0] = swivel;
  p.foot_yaw[1] = -swivel;
  p.torso = Vec3(8.0 * g[7] * kick_fwd - 12.0 * g[7] * kick_back - 2, -12.0 * g[8] * beat, 5.0 * support);
  p.neck = Vec3(-3.0 * kick_fwd + 6.0 * kick_back, 6.0 * beat, 0);
  p.head = Vec3(4.0 * std::cos(2 * M_PI * u), 0, 0);
  p.arm_flex[0] = -45.0 * g[9] * beat - 20 + s.offset[5];
  p.arm_flex[1] = -45.0 * g[10] * beat - 20 - s.offset[5];
  p.arm_abduct[0] = p.arm_abduct[1] = 30.0 + 10.0 * g[11] * std::cos(2 * M_PI * u);
  p.elbow_flex[0] = p.elbow_flex[1] = 40.0 + 30.0 * g[11] * (0.5 + 0.5 * beat);
  return p;
}

// One foot's steps in the waltz's box (6 beats, two bars): where it lands
// (x left, z forward, cm) and on which beat; it travels during the beat
// before, lifted a little, and stands still otherwise.
struct BoxStep {
  double land;
  double x, z;
};

Vec3 box_foot(double u, const std::array<BoxStep, 3>& steps) {
  constexpr double box = 6;
  double b = std::fmod(u, box);
  if (b < 0) b += box;
  for (size_t i = 0; i < steps.size(); ++i) {
    const BoxStep& to = steps[i];
    const BoxStep& from = steps[(i + steps.size() - 1) % steps.size()];
    double s = std::fmod(b - (to.land - 1), box);  // in (0, 1] while travelling to `to`
    if (s <= 0) s += box;
    if (s > 0 && s <= 1) {
      const double e = 0.5 - 0.5 * std::cos(M_PI * s);  // lands with zero velocity
      const double lift = std::sin(M_PI * s);
      return Vec3((1 - e) * from.x + e * to.x, kAnkleHeight + 4.0 * lift * lift, (1 - e) * from.z + e * to.z);
    }
  }
  // Standing: on the last landing at or before b.
  const BoxStep* at = &steps.back();
  for (const BoxStep& st : steps)
    if (st.land <= b) at = &st;
  return Vec3(at->x, kAnkleHeight, at->z);
}

// A value given on each beat k by `at`, eased in between (zero velocity on
// the beats, as every movement of the reference dancers).
template <class At>
double on_the_beats(double u, At at) {
  const double k = std::floor(u), e = 0.5 - 0.5 * std::cos(M_PI * (u - k));
  return (1 - e) * at(static_cast<long>(k)) + e * at(static_cast<long>(k) + 1);
}

// Slow waltz, 3 beats to the bar: the box step (left forward, right side,
// left close; right back, left side, right close), a step landing on every
// beat; rise and fall: lowest on 1, rising through 2 to the top on 3,
// lowering at the end of 3; sway with the box, the arms in a closed hold.
DancePose waltz_pose(double u, const CycleStyle& s) {
  const auto& g = s.gain;
  DancePose p;
  const double step = 35.0 * g[4], side = 30.0 * g[5];
  p.foot[0] = box_foot(u, {BoxStep{0, 8, step}, BoxStep{2, 8 - side, step}, BoxStep{4, 8, 0}});
  p.foot[1] = box_foot(u, {BoxStep{1, -8 - side, step}, BoxStep{3, -8 - side, 0}, BoxStep{5, -8, 0}});
  // Rise: 0 on 1, half on 2, the top on 3, down again by the next 1.
  const double rise = on_the_beats(u, [](long k) {
    return std::array<double, 3>{0, 0.5, 1}[static_cast<size_t>(((k % 3) + 3) % 3)];
  });
  const Vec3 mid = 0.5 * (p.foot[0] + p.foot[1]);
  p.pelvis =
      Vec3(mid.x() + 0.5 * s.offset[0], kStandingRootHeight - 10.0 + 5.0 * g[1] * rise, mid.z() + 0.5 * s.offset[1]);
  const double sway =
      on_the_beats(u, [](long k) { return std::sin(M_PI * static_cast<double>(k) / 3); });  // with the box
  p.pelvis_roll = 3.0 * g[2] * sway;
  p.pelvis_yaw = 4.0 * g[3] * sway + 0.5 * s.offset[2];
  p.pelvis_pitch = 2.0;
  p.foot_yaw[0] = 5, p.foot_yaw[1] = -5;
  p.torso = Vec3(-5.0 - 2.0 * g[7] * rise, 3.0 * g[8] * sway, -4.0 * sway);
  p.neck = Vec3(-4, 20.0 + s.offset[3], 0);  // head turned to the left, as in the hold
  p.head = Vec3(-8.0 * (0.5 + 0.5 * rise), 0, 0);
  p.arm_flex[0] = -40.0 + 0.5 * s.offset[4], p.arm_flex[1] = -55.0 - 0.5 * s.offset[5];
  p.arm_abduct[0] = 75.0 * g[9], p.arm_abduct[1] = 60.0 * g[10];
  p.elbow_flex[0] = 100.0 + 10.0 * g[11] * rise, p.elbow_flex[1] = 80.0;
  return p;
}

// Two-bone leg: hip rotation and knee flexion (degrees) that put the ankle
// at `v` (pelvis frame, from the hip), knee pointing forward.
void leg_ik(const Vec3& v, Mat3& hip, double& knee_deg) {
  const double d = std::clamp(v.norm(), std::abs(kThigh - kShin) + 0.01, kThigh + kShin - 0.01);
  const double inner =
      std::acos(std::clamp((kThigh * kThigh + kShin * kShin - d * d) / (2 * kThigh * kShin), -1.0, 1.0));
  knee_deg = (M_PI - inner) / kDeg;
  const Vec3 ankle_rest = Vec3(0, -kThigh, 0) + rx(knee_deg) * Vec3(0, -kShin, 0);
  hip = Eigen::Quaterniond::FromTwoVectors(ankle_rest, v).toRotationMatrix();
}

void set_rotation(const BvhSkeleton& skel, int tga_joint, const Mat3& r, double* values) {
  const BvhJoint& j = skel.joints[static_cast<size_t>(skel.index(tga20_name(tga_joint)))];
  const Vec3 e = zxy_deg_from_rotation(r);
  const int c = j.first_channel + (tga_joint == kRoot ? 3 : 0);
  values[c] = e[0], values[c + 1] = e[1], values[c + 2] = e[2];
}

void write_pose(const BvhSkeleton& skel, const DancePose& p, double* values) {
  const Mat3 pelvis = ry(p.pelvis_yaw) * rx(p.pelvis_pitch) * rz(p.pelvis_roll);
  const int root_ch = skel.joints[static_cast<size_t>(skel.index(tga20_name(kRoot)))].first_channel;
  values[root_ch] = p.pelvis.x(), values[root_ch + 1] = p.pelvis.y(), values[root_ch + 2] = p.pelvis.z();
  set_rotation(skel, kRoot, pelvis, values);
  const int hips[2] = {kLeftHip, kRightHip}, knees[2] = {kLeftKnee, kRightKnee}, ankles[2] = {kLeftAnkle, kRightAnkle};
  for (int side = 0; side < 2; ++side) {
    const Vec3 hip_offset(side == 0 ? kHipOffset.x() : -kHipOffset.x(), kHipOffset.y(), 0);
    const Vec3 hip_world = p.pelvis + pelvis * hip_offset;
    Mat3 hip;
    double knee;
    leg_ik(pelvis.transpose() * (p.foot[side] - hip_world), hip, knee);
    set_rotation(skel, hips[side], hip, values);
    set_rotation(skel, knees[side], rx(knee), values);
    // Foot flat on the floor, turned by its own yaw.
    const Mat3 shin_world = pelvis * hip * rx(knee);
    set_rotation(skel, ankles[side], shin_world.transpose() * ry(p.foot_yaw[side]), values);
  }
  auto euler = [](const Vec3& pyr) -> Mat3 { return ry(pyr.y()) * rx(pyr.x()) * rz(pyr.z()); };
  set_rotation(skel, kMidTorso, euler(p.torso), values);
  set_rotation(skel, kNeck, euler(p.neck), values);
  set_rotation(skel, kHead, euler(p.head), values);
  const int shoulders[2] = {kLeftShoulder, kRightShoulder}, elbows[2] = {kLeftElbow, kRightElbow};
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1 : -1;  // abduction lifts the left arm towards +x
    set_rotation(skel, shoulders[side], rz(sign * p.arm_abduct[side]) * rx(p.arm_flex[side]), values);
    set_rotation(skel, elbows[side], rx(-p.elbow_flex[side]), values);
  }
}

}  // namespace

std::optional<DanceStyle> parse_dance_style(std::string_view name) {
  if (name == "samba") return DanceStyle::samba;
  if (name == "charleston") return DanceStyle::charleston;
  if (name == "waltz") return DanceStyle::waltz;
  return std::nullopt;
}

std::string_view dance_style_name(DanceStyle s) {
  return s == DanceStyle::samba ? "samba" : s == DanceStyle::charleston ? "charleston" : "waltz";
}
int default_beats_per_bar(DanceStyle s) { return s == DanceStyle::samba ? 2 : s == DanceStyle::charleston ? 4 : 3; }
// A slow waltz at 29 bars a minute.
double default_bpm(DanceStyle s) { return s == DanceStyle::samba ? 80.0 : s == DanceStyle::charleston ? 111.0 : 87.0; }

ReferenceDance make_reference_dance(const ReferenceDanceSpec& spec) {
  ReferenceDance out;
  out.beats_per_bar = default_beats_per_bar(spec.style);
  out.bpm = spec.bpm > 0 ? spec.bpm : default_bpm(spec.style);
  out.seed = spec.seed;
  const double period = 60.0 / out.bpm;
  const int bar = out.beats_per_bar;
  out.beats = constant_tempo_beats(out.bpm, spec.first_downbeat_s, spec.seconds);
  out.beats.source = "reference " + std::string(dance_style_name(spec.style));
  out.beats.clock = BeatClock::motion;

  // The dancer's own timing: each beat is hit a little early or late
  // (micro-timing, sd 10 ms at variation 1), linearly in between.
  Rng rng(spec.seed);
  const int n_beats = static_cast<int>(std::ceil((spec.seconds - spec.first_downbeat_s) / period)) + 3;
  std::vector<double> hit(static_cast<size_t>(n_beats + 1));
  for (int k = 0; k <= n_beats; ++k)
    hit[static_cast<size_t>(k)] = spec.first_downbeat_s + (k - 1) * period + 0.010 * spec.variation * rng.normal();
  std::vector<CycleStyle> cycles;
  for (int c = 0; c <= n_beats / bar + 2; ++c) cycles.push_back(draw_cycle(rng, spec.style, spec.variation));

  BvhClip& clip = out.clip;
  clip.skeleton = dancer_skeleton();
  clip.frame_time = 1.0 / spec.frame_rate_hz;
  clip.frames = static_cast<int>(std::floor(spec.seconds * spec.frame_rate_hz + 1e-9)) + 1;
  clip.values.assign(static_cast<size_t>(clip.frames) * static_cast<size_t>(clip.skeleton.channel_count), 0.0);
  size_t k = 0;  // hit interval holding t; t only grows
  for (int f = 0; f < clip.frames; ++f) {
    const double t = f * clip.frame_time;
    // Dance phase u in beats since the first downbeat (hit[1]).
    while (k + 2 < hit.size() && hit[k + 1] <= t) ++k;
    const double u = (static_cast<double>(k) - 1.0) + (t - hit[k]) / (hit[k + 1] - hit[k]);
    const double bars = std::floor(u / bar);
    const double in_bar = u / bar - bars;
    const size_t c = static_cast<size_t>(std::max(0.0, bars + 1));  // cycles[0] covers the lead-in
    const double w = in_bar * in_bar * (3 - 2 * in_bar);            // smoothstep to the next cycle's style
    const CycleStyle style = blend(cycles[c], cycles[std::min(c + 1, cycles.size() - 1)], w);
    const DancePose pose = spec.style == DanceStyle::samba        ? samba_pose(u, style)
                           : spec.style == DanceStyle::charleston ? charleston_pose(u, style)
                                                                  : waltz_pose(u, style);
    write_pose(clip.skeleton, pose,
               clip.values.data() + static_cast<size_t>(f) * static_cast<size_t>(clip.skeleton.channel_count));
  }
  return out;
}

}  // namespace tga
