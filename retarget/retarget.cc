#include "retarget/retarget.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "retarget/configuration.h"
#include "retarget/hardware.h"
#include "retarget/pelvis_turn.h"
#include "retarget/velocity_limit.h"
#include "tga/error.h"
#include "tga/spline.h"

namespace retarget {

namespace {

using Mat3 = Eigen::Matrix3d;

// TGA canonical axes (left, -forward, up) -> robot axes (forward, left, up).
Vec3 to_robot_axes(const Vec3& v) { return Vec3(-v.y(), v.x(), v.z()); }

// The yaw that turns the dancer's mean facing onto the canonical one:
// facing from the hips, averaged over the key-poses.
Mat3 dance_frame(const tga::KeyPoses& k) {
  Vec3 left = Vec3::Zero();
  for (const auto& p : k.poses) left += p[tga::kLeftHip] - p[tga::kRightHip];
  left.z() = 0;
  left.normalize();
  const Vec3 up = Vec3::UnitZ();
  Mat3 f;
  f.col(0) = left;
  f.col(1) = up.cross(left);
  f.col(2) = up;
  return f;  // world = f * canonical
}

// The dancer's landmark j at key-pose i where the dance puts it (the
// centroid track's travel included), in the robot's axes.
Vec3 dancer_at(const tga::KeyPoses& k, const Mat3& dance, size_t i, int j) {
  return to_robot_axes(dance.transpose() * (k.poses[i][static_cast<size_t>(j)] + k.centroid[i]));
}

// Limbs that may be pushed out of a self-contact, and the landmarks that
// move them: 0 left arm, 1 right arm, 2 left leg, 3 right leg.
const std::vector<int>& limb_landmarks(int limb) {
  using namespace tga;
  static const std::vector<int> l[4] = {{kLeftElbow, kLeftWrist, kLeftFinger},
                                        {kRightElbow, kRightWrist, kRightFinger},
                                        {kLeftKnee, kLeftAnkle, kLeftToe},
                                        {kRightKnee, kRightAnkle, kRightToe}};
  return l[limb];
}

// The limb a body belongs to: at or below the body of the limb's shoulder or
// hip landmark; -1 for the trunk.
int limb_of(const mjModel* m, const LandmarkMap& map, int body) {
  using namespace tga;
  const int roots[4] = {kLeftShoulder, kRightShoulder, kLeftHip, kRightHip};
  for (int limb = 0; limb < 4; ++limb) {
    const int top = landmark_body(m, map.landmarks[static_cast<size_t>(roots[limb])]);
    for (int b = body; b > 0; b = m->body_parentid[b])
      if (b == top) return limb;
  }
  return -1;
}

}  // namespace

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;  // counter-clockwise
}

tga::TgaModel rescale_model(const tga::TgaModel& in, const Morphology& robot) {
  tga::TgaModel out = in;
  for (size_t m = 0; m < static_cast<size_t>(in.classes()); ++m)
    for (int j = 1; j < tga::kTga20JointCount; ++j) {  // parents come first
      const int p = tga::tga20_parent(j);
      const double src = in.segment_lengths[static_cast<size_t>(j)];
      const double s = src > 0 ? robot.segment_lengths[static_cast<size_t>(j)] / src : 1.0;
      const auto& a = in.joints[static_cast<size_t>(j)].classes[m];
      auto& b = out.joints[static_cast<size_t>(j)].classes[m];
      b.centroid = out.joints[static_cast<size_t>(p)].classes[m].centroid +
                   s * (a.centroid - in.joints[static_cast<size_t>(p)].classes[m].centroid);
      b.radius = s * a.radius;
    }
  // The centroid track scales with the legs, which carry it.
  const double legs = in.segment_lengths[tga::kLeftKnee] + in.segment_lengths[tga::kLeftAnkle];
  const double s =
      legs > 0 ? (robot.segment_lengths[tga::kLeftKnee] + robot.segment_lengths[tga::kLeftAnkle]) / legs : 1.0;
  for (auto& c : out.centroid_track.classes) c.centroid *= s, c.radius *= s;
  out.centroid_height *= s;
  for (int j = 1; j < tga::kTga20JointCount; ++j)
    out.segment_lengths[static_cast<size_t>(j)] = robot.segment_lengths[static_cast<size_t>(j)];
  return out;
}

tga::KeyPoses key_poses_of_recording(const tga::Recording& rec_in, const Morphology& robot, double rate_hz) {
  const tga::Recording rec = std::abs(rec_in.frame_rate_hz - rate_hz) < 1e-9 ? rec_in : tga::resample(rec_in, rate_hz);
  const auto lengths = tga::tga20_segment_lengths(rec);
  const auto norm = tga::normalize_to_centroid(rec);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& c : norm.centroid_path) mean += c / static_cast<double>(norm.centroid_path.size());
  tga::KeyPoses k;
  const int n = rec.frames();
  k.times.resize(static_cast<size_t>(n));
  k.poses.resize(static_cast<size_t>(n));
  k.centroid.resize(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    k.times[static_cast<size_t>(f)] = tga::frame_time(rec, f);
    auto& pose = k.poses[static_cast<size_t>(f)];
    pose[tga::kRoot] = norm.relative.at(f, tga::kRoot);
    for (int j = 1; j < tga::kTga20JointCount; ++j) {  // parents first
      const int p = tga::tga20_parent(j);
      const double src = lengths[static_cast<size_t>(j)].mean;
      const double s = src > 0 ? robot.segment_lengths[static_cast<size_t>(j)] / src : 1.0;
      pose[static_cast<size_t>(j)] =
          pose[static_cast<size_t>(p)] + s * (norm.relative.at(f, j) - norm.relative.at(f, p));
    }
    k.centroid[static_cast<size_t>(f)] = norm.centroid_path[static_cast<size_t>(f)] - mean;
  }
  return k;
}

std::array<FootSole, 2> foot_soles(const RobotModel& robot) {
  const mjModel* m = robot.m;
  const Configuration stand(robot);
  std::array<FootSole, 2> soles;
  const int foot_landmarks[2][2] = {{tga::kLeftAnkle, tga::kLeftToe}, {tga::kRightAnkle, tga::kRightToe}};
  for (int side = 0; side < 2; ++side) {
    FootSole& sole = soles[static_cast<size_t>(side)];
    for (int j : foot_landmarks[side]) {
      const int b = landmark_body(m, robot.landmark(j));
      if (std::find(sole.bodies.begin(), sole.bodies.end(), b) == sole.bodies.end()) sole.bodies.push_back(b);
    }
    std::vector<Eigen::Vector2d> pts;
    // The foot's own geoms first: collides_with_floor scans every geom.
    for (int g = 0; g < m->ngeom; ++g)
      if (std::find(sole.bodies.begin(), sole.bodies.end(), m->geom_bodyid[g]) != sole.bodies.end() &&
          collides_with_floor(m, g))
        geom_footprint(m, stand.data(), g, pts);
    sole.hull = convex_hull(pts);
    if (sole.hull.size() < 3)
      throw tga::InputError(robot.morphology.path, 0,
                            std::string("the ") + (side ? "right" : "left") +
                                " foot has no floor-colliding geoms to stand on (on the ankle and toe bodies)");
    sole.centre = polygon_centre(sole.hull);
  }
  return soles;
}

std::vector<Eigen::Vector2d> stand_support_polygon(const RobotModel& robot) {
  const auto soles = foot_soles(robot);
  std::vector<Eigen::Vector2d> pts = soles[0].hull;
  pts.insert(pts.end(), soles[1].hull.begin(), soles[1].hull.end());
  return convex_hull(pts);
}

double polygon_margin(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& p) {
  double margin = INFINITY;
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d a = h[i], b = h[(i + 1) % h.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    const double inside = e.x() * (p - a).y() - e.y() * (p - a).x();  // left of a counter-clockwise edge
    margin = std::min(margin, inside);
  }
  return margin;
}

double polygon_inner_radius(const std::vector<Eigen::Vector2d>& hull) {
  return polygon_margin(hull, polygon_centre(hull));
}

Eigen::Vector2d polygon_centre(const std::vector<Eigen::Vector2d>& corners) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : corners) centre += p / static_cast<double>(corners.size());
  return centre;
}

std::vector<RobotKeyPose> retarget_key_poses(const RobotModel& model, const tga::KeyPoses& k,
                                             const RetargetOptions& opt, const ContactSchedule* steps) {
  using namespace tga;
  const bool stepping = opt.mode == FootMode::stepping;
  if (stepping && !steps) throw std::invalid_argument("retarget_key_poses: stepping needs the dance's steps");
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  Configuration config(model);
  mjData* d = config.data();
  const Mat3 dance = dance_frame(k);
  const Vec3 l_ankle = robot.stand_landmarks[kLeftAnkle], r_ankle = robot.stand_landmarks[kRightAnkle];
  const Vec3 feet_mid = 0.5 * (l_ankle + r_ankle);
  const auto hull = stand_support_polygon(model);
  const Vec3 stand_root = robot.stand_landmarks[kRoot];
  const double leg = robot.segment_lengths[kLeftKnee] + robot.segment_lengths[kLeftAnkle];
  Eigen::Vector2d hull_centre = Eigen::Vector2d::Zero();
  for (const auto& p : hull) hull_centre += p / static_cast<double>(hull.size());
  const double com_margin = opt.com_margin_share * polygon_inner_radius(hull);
  const std::vector<PointTarget> feet = planted_feet(model);
  std::vector<RobotKeyPose> out;
  std::vector<double> q = robot.stand_qpos;
  IkOptions ik = opt.ik;
  ik.move_root = robot.free_joint >= 0;
  for (size_t i = 0; i < k.poses.size(); ++i) {
    // The key-pose in the robot's axes, relative to its root.
    std::array<Vec3, kTga20JointCount> rel;
    for (int j = 0; j < kTga20JointCount; ++j)
      rel[static_cast<size_t>(j)] =
          to_robot_axes(dance.transpose() * (k.poses[i][static_cast<size_t>(j)] - k.poses[i][kRoot]));
    // The root where the dance puts it above the feet (both modes), plus
    // the centroid track's horizontal sway.
    const Vec3 dance_feet = 0.5 * (rel[kLeftAnkle] + rel[kRightAnkle]);
    const Vec3 sway = to_robot_axes(dance.transpose() * k.centroid[i]);
    Vec3 root = feet_mid - dance_feet + Vec3(sway.x(), sway.y(), 0);
    std::array<FootPose, 2> step_feet;
    if (stepping) {  // above the robot's feet as the dancer's pelvis is above the dancer's: the travel follows the
                     // steps
      for (size_t side = 0; side < 2; ++side)
        step_feet[side] = foot_pose(steps->feet[side], k.times[i], step_lift_m(robot));
      const Vec3 over = dancer_at(k, dance, i, kRoot) -
                        0.5 * (dancer_at(k, dance, i, kLeftAnkle) + dancer_at(k, dance, i, kRightAnkle));
      root.head<2>() = 0.5 * (step_feet[0].footprint.at + step_feet[1].footprint.at) + over.head<2>();
    }
    // Pelvis height bounded: never so high that the knees must lock straight
    // (the IK would flip at the singularity), never a deep squat.
    root.z() =
        std::clamp(root.z(), stand_root.z() - opt.max_pelvis_drop * leg, stand_root.z() - opt.min_pelvis_drop * leg);
    IkTargets t;
    Eigen::Vector2d shift = Eigen::Vector2d::Zero();
    RobotKeyPose kp;
    kp.time = k.times[i];
    for (int it = 0; it < std::max(1, opt.balance_iterations); ++it) {
      const Vec3 base = root + Vec3(shift.x(), shift.y(), 0);
      for (int j = 0; j < kTga20JointCount; ++j) {
        t.position[static_cast<size_t>(j)] = base + rel[static_cast<size_t>(j)];
        t.weight[static_cast<size_t>(j)] = 1.0;
      }
      if (opt.mode != FootMode::follow) {
        // Feet flat: where they stand (or step), heavily weighted.
        for (int j : {kLeftAnkle, kLeftToe, kRightAnkle, kRightToe}) t.weight[static_cast<size_t>(j)] = 0;
        t.points = stepping ? feet_at(model, feet, step_feet) : feet;
      }
      // Regularised towards the previous pose: continuity, no jumps between IK branches.
      const IkResult r = solve_ik(config, t, q, q, ik);  // leaves config at r.qpos
      kp.qpos = r.qpos;
      kp.residual_m = r.residual_m;
      mj_comPos(m, d);
      const double* com = d->subtree_com + 3 * robot.root_body;
      const Eigen::Vector2d c(com[0], com[1]);
      // Measured against the stand's polygon: planted mode's only (where the
      // feet move, the ZMP against each frame's support is the measure).
      if (opt.mode != FootMode::planted) break;
      kp.com_margin_m = polygon_margin(hull, c);
      if (kp.com_margin_m >= com_margin) break;
      // Move the body (not the feet) so the COM heads for the polygon's centre.
      const Eigen::Vector2d to_centre = hull_centre - c;
      shift += to_centre.normalized() * std::min(to_centre.norm(), com_margin - kp.com_margin_m + 1e-3);
    }
    // Pelvis orientation bounded: a tilt past the bound is rotated back to it
    // about the horizontal axis it tilts around, and held there.
    if (robot.free_joint >= 0) {  // config is at kp.qpos: the last solve left it there
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->xmat + 9 * robot.root_body);
      const Vec3 up = rot.col(2);
      const double tilt = std::acos(std::clamp(up.z(), -1.0, 1.0));
      if (tilt > opt.max_pelvis_tilt_rad) {
        const Vec3 axis = up.cross(Vec3::UnitZ()).normalized();
        const Mat3 held = Eigen::AngleAxisd(tilt - opt.max_pelvis_tilt_rad, axis).toRotationMatrix() * Mat3(rot);
        const Vec3 origin = body_point(d, robot.root_body, Vec3::Zero());
        for (const Vec3& o : {Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0, 0, 0.1)}) {
          PointTarget pt;
          pt.body = robot.root_body;
          pt.offset = o;
          pt.position = origin + held * o;
          pt.weight = 10;
          t.points.push_back(pt);
        }
        const IkResult r = solve_ik(config, t, kp.qpos, kp.qpos, ik);
        kp.qpos = r.qpos;
        kp.residual_m = r.residual_m;
        t.points.resize(t.points.size() - 3);
      }
      kp.pelvis_tilt_rad = std::acos(std::clamp(d->xmat[9 * robot.root_body + 8], -1.0, 1.0));
    }
    // Self-intersection (hands and forearms vs torso and head, legs vs each
    // other): MuJoCo's collision detection on the solved pose; every contact
    // pushes the landmarks of the limb involved out along the contact normal.
    for (int pass = 0; pass <= opt.avoidance_passes; ++pass) {
      // config is at kp.qpos (the last solve left it there): its kinematics
      // are what mj_fwdPosition would compute again, and the contacts need
      // nothing else of it.
      mj_collision(m, d);
      kp.self_contacts = 0;
      bool moved = false;
      for (int c = 0; c < d->ncon; ++c) {
        const mjContact& con = d->contact[c];
        const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
        if (b1 == 0 || b2 == 0) continue;  // the floor
        ++kp.self_contacts;
        if (pass == opt.avoidance_passes) continue;
        for (auto [body, sign] : {std::pair{b2, 1.0}, std::pair{b1, -1.0}}) {
          const int limb = limb_of(m, model.map, body);
          if (limb < 0) continue;
          const Vec3 n(con.frame[0], con.frame[1], con.frame[2]);
          for (int j : limb_landmarks(limb))
            t.position[static_cast<size_t>(j)] += sign * (opt.clearance_m - con.dist) * n;
          moved = true;
          break;
        }
      }
      if (!moved) break;
      const IkResult r = solve_ik(config, t, kp.qpos, kp.qpos, ik);
      kp.qpos = r.qpos;
      kp.residual_m = r.residual_m;
    }
    q = kp.qpos;  // warm start the next key-pose
    out.push_back(kp);
  }
  return out;
}

ContactSchedule dance_steps(const RobotModel& model, const tga::KeyPoses& k, double beat_s) {
  const Mat3 dance = dance_frame(k);
  std::array<std::vector<FootSample>, 2> feet;
  const int ends[2][2] = {{tga::kLeftAnkle, tga::kLeftToe}, {tga::kRightAnkle, tga::kRightToe}};
  for (size_t i = 0; i < k.poses.size(); ++i)
    for (size_t side = 0; side < 2; ++side)
      feet[side].push_back({dancer_at(k, dance, i, ends[side][0]), dancer_at(k, dance, i, ends[side][1])});
  return contact_schedule(k.times, feet, step_options(model, beat_s));
}

StepOptions step_options(const RobotModel& model, double beat_s) {
  const Morphology& robot = model.morphology;
  const double leg = robot.segment_lengths[tga::kLeftKnee] + robot.segment_lengths[tga::kLeftAnkle];
  StepOptions o;
  o.low_on_m *= leg, o.low_off_m *= leg, o.still_radius_m *= leg;
  o.max_stride_m *= leg;
  // Half a beat, less the tracked beats' jitter (two intervals of key-poses
  // at quarter beats span 0.49 to 0.51 beat on DANCE_C_2).
  o.min_stance_s = 0.45 * beat_s;
  o.min_swing_s = std::max(o.min_swing_s, 0.5 * beat_s);
  // A swing of 1.5 beats (six quarter-beat intervals) is within the cap
  // whatever the tracked beats' jitter.
  o.max_swing_s = 1.6 * beat_s;
  for (size_t side = 0; side < 2; ++side)
    o.stand[side].at = robot.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
  // Beside the other foot by most of the stand's width: no crossing, no touching.
  o.min_lateral_m = 0.8 * std::abs(o.stand[0].at.y() - o.stand[1].at.y());
  // Turned from each other by at most half the room the hips leave the
  // pelvis between them: the other half for the dancer's own twist
  // (keep_turn_within_legs; docs/method.md s.8.4, Footprints).
  o.max_splay_rad = std::min(o.max_splay_rad, 0.5 * hips_yaw_room(model));
  return o;
}

double step_lift_m(const Morphology& robot) {
  return 0.08 * (robot.segment_lengths[tga::kLeftKnee] + robot.segment_lengths[tga::kLeftAnkle]);
}

namespace {

// fade_in_out's weights over a trajectory: the quintic smooth step over
// `fade` frames from the end it fades from, 1 between (and everywhere when
// fade < 2: no fade).
struct FadeWeights {
  int frames = 0, fade = 0;
  double start_s = 0, rate_hz = 1;
  double of(int from_end) const { return fade < 2 ? 1.0 : smooth_step(from_end / static_cast<double>(fade)); }
  int frame(double t) const { return static_cast<int>(std::lround((t - start_s) * rate_hz)); }
  double at_start(double t) const { return of(frame(t)); }
  double at_end(double t) const { return of(frames - 1 - frame(t)); }
};

// The schedule faded as the motion is (docs/method.md s.8.4, Foot targets):
// a stance's footprint moved towards the foot's first by the fade in's
// weight at its landing, towards its last by the fade out's at its lift-off,
// so a foot on the floor stays put. The first and last stances, where the
// dance starts and ends, stay where they are.
ContactSchedule faded_schedule(const ContactSchedule& steps, const FadeWeights& w) {
  ContactSchedule out = steps;
  for (auto& stances : out.feet) {
    if (stances.size() < 3) continue;  // only a first and a last stance
    const Footprint first = stances.front().footprint, last = stances.back().footprint;
    // Exact at 1; the yaw the short way round (the schedule's yaws are
    // about within half a turn of the first's: the last's may be a whole
    // turn from one beside it).
    const auto towards = [](const Footprint& end, double weight, Footprint& p) {
      p.at += (1 - weight) * (end.at - p.at);
      p.yaw_rad += (1 - weight) * std::remainder(end.yaw_rad - p.yaw_rad, 2 * M_PI);
    };
    for (size_t k = 1; k + 1 < stances.size(); ++k) {
      towards(first, w.at_start(stances[k].start_s), stances[k].footprint);
      towards(last, w.at_end(stances[k].end_s), stances[k].footprint);
    }
  }
  return out;
}

}  // namespace

FootTrack foot_track(const ContactSchedule& steps, const JointTrajectory& tr, double lift_m, double fade_s) {
  const int n = tr.frames;
  const FadeWeights w{n, std::min(n / 2, static_cast<int>(std::lround(fade_s * tr.rate_hz))), tr.start_s, tr.rate_hz};
  const ContactSchedule faded = faded_schedule(steps, w);
  FootTrack track(static_cast<size_t>(n));
  for (size_t side = 0; side < 2; ++side) {
    const auto& stances = faded.feet[side];
    size_t next = 0;  // the first stance after t
    for (int f = 0; f < n; ++f) {
      const double t = tr.start_s + f / tr.rate_hz;
      while (next < stances.size() && stances[next].start_s <= t) ++next;
      FootPose p = foot_pose(stances, t, lift_m);
      // A swing lifts as far as the body's weight shift is faded, by the
      // weight at its middle: a full lift where the body barely shifts
      // falls (and a lift by the step's faded share of its stride fell at
      // 3.2 s on ginga_mini's C_2, against 7.8 s: docs/measurements.md).
      if (!p.stance && next > 0 && next < stances.size()) {
        const double middle = 0.5 * (stances[next - 1].end_s + stances[next].start_s);
        p.lift_m *= w.at_start(middle) * w.at_end(middle);
      }
      track[static_cast<size_t>(f)][side] = p;
    }
  }
  return track;
}

std::vector<PointTarget> feet_at(const RobotModel& model, const std::vector<PointTarget>& planted,
                                 const std::array<FootPose, 2>& poses) {
  std::vector<PointTarget> out = planted;
  const size_t per_foot = planted.size() / 2;  // planted_feet: the left foot's points, then the right's
  for (size_t i = 0; i < out.size(); ++i) {
    const size_t side = i / per_foot;
    const FootPose& p = poses[side];
    const Eigen::Vector2d ankle = model.morphology.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
    const Eigen::Vector2d xy = Eigen::Rotation2Dd(p.footprint.yaw_rad) * (planted[i].position.head<2>() - ankle);
    out[i].position =
        Vec3(p.footprint.at.x() + xy.x(), p.footprint.at.y() + xy.y(), planted[i].position.z() + p.lift_m);
  }
  return out;
}

Eigen::MatrixXd spline_qpos(const mjModel* m, const std::vector<double>& knots, Eigen::MatrixXd v,
                            const std::vector<double>& times) {
  const std::vector<int> quats = quaternion_qpos(m);
  // Keep each next quaternion on the same hemisphere as the last.
  for (int a : quats)
    for (int i = 1; i < v.rows(); ++i)
      if (v.row(i).segment(a, 4).dot(v.row(i - 1).segment(a, 4)) < 0) v.row(i).segment(a, 4) *= -1;
  Eigen::MatrixXd s = tga::NaturalCubicSpline(knots, v).sample(times);
  for (int a : quats)
    for (int f = 0; f < s.rows(); ++f) s.row(f).segment(a, 4).normalize();
  return s;
}

void scale_about_mean(const mjModel* m, Eigen::MatrixXd& rows, const Eigen::VectorXd& gain,
                      const std::vector<int>& held) {
  if (rows.rows() == 0) return;
  Eigen::RowVectorXd mean = rows.colwise().mean();
  const std::vector<int> quats = quaternion_qpos(m);
  for (int a : quats) mean.segment(a, 4).normalize();
  std::vector<double> danced(held.size());
  for (Eigen::Index f = 0; f < rows.rows(); ++f) {
    for (size_t i = 0; i < held.size(); ++i) danced[i] = rows(f, held[i]);
    rows.row(f) = mean + gain(f) * (rows.row(f) - mean);
    for (int a : quats) rows.row(f).segment(a, 4).normalize();  // nlerp towards the mean
    for (size_t i = 0; i < held.size(); ++i) rows(f, held[i]) = danced[i];
  }
}

std::vector<int> arm_and_head_qpos(const Morphology& robot) {
  std::vector<int> out;
  for (const Chain& c : robot.chains) {
    const int end = c.landmarks.back();
    if (end != tga::kHead && end != tga::kLeftFinger && end != tga::kRightFinger) continue;
    for (int k : c.joints) {
      const JointInfo& j = robot.joints[static_cast<size_t>(k)];
      if (j.type == mjJNT_HINGE || j.type == mjJNT_SLIDE) out.push_back(j.qpos);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

JointTrajectory joint_trajectory(const mjModel* m, const Morphology& robot, const std::vector<RobotKeyPose>& keys,
                                 double rate_hz, double vlimit, double amplitude) {
  JointTrajectory tr;
  tr.rate_hz = rate_hz;
  const int nq = m->nq, n = static_cast<int>(keys.size());
  std::vector<double> t(static_cast<size_t>(n));
  Eigen::MatrixXd v(n, nq);
  for (int i = 0; i < n; ++i) {
    t[static_cast<size_t>(i)] = keys[static_cast<size_t>(i)].time;
    for (int c = 0; c < nq; ++c) v(i, c) = keys[static_cast<size_t>(i)].qpos[static_cast<size_t>(c)];
  }
  tr.start_s = t.front();
  tr.frames = static_cast<int>(std::floor((t.back() - t.front()) * rate_hz + 1e-9)) + 1;
  std::vector<double> ts(static_cast<size_t>(tr.frames));
  for (int f = 0; f < tr.frames; ++f) ts[static_cast<size_t>(f)] = t.front() + f / rate_hz;
  Eigen::MatrixXd s = spline_qpos(m, t, v, ts);
  // The spline may overshoot a key-pose that sits at a joint's limit: scaled
  // back into the range there (limit_range; a pointwise easing turned a joint
  // leaving its end at speed v at v^2 / band, hundreds of rad/s^2). The
  // amplitude is applied before the velocity limits, so they hold for the
  // motion danced (and a scaled-down joint is not slowed twice).
  for (const auto& jt : robot.joints)
    if ((jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE) && jt.upper > jt.lower)
      limit_range(s.col(jt.qpos), jt.lower, jt.upper, rate_hz);
  if (amplitude != 1) scale_about_mean(m, s, Eigen::VectorXd::Constant(s.rows(), amplitude));
  // Velocity limits: a hinge too fast is scaled about its mean where it is
  // too fast, keeping its timing (the beat cannot move), to 97 % of the
  // limit: the feet re-planted afterwards and the check's derivatives move a
  // peak by up to about 1 %.
  constexpr double kVelocityShare = 0.97;
  for (const auto& jt : robot.joints) {
    if (jt.type != mjJNT_HINGE) continue;
    const VelocityLimitResult v = limit_velocity(s.col(jt.qpos), rate_hz, kVelocityShare * vlimit);
    if (v.peak_before <= kVelocityShare * vlimit) continue;
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "%s: peak %.2f rad/s, %.1f %% of the %.2f rad/s it is kept under (%.0f %% of its %.2f rad/s "
                  "limit), amplitude x %.2f at the least, %.0f %% of the dance scaled",
                  jt.name.c_str(), v.peak_before, share_rounded_up(v.peak_before, kVelocityShare * vlimit),
                  kVelocityShare * vlimit, 100 * kVelocityShare, vlimit, v.min_gain, 100 * v.scaled_share);
    tr.scaled.emplace_back(buf);
  }
  tr.qpos.resize(static_cast<size_t>(tr.frames * nq));
  for (int f = 0; f < tr.frames; ++f)
    for (int c = 0; c < nq; ++c) tr.qpos[static_cast<size_t>(f * nq + c)] = s(f, c);
  fill_derivatives(m, tr);
  return tr;
}

SpeedExcess speed_excess(const Morphology& robot, const JointTrajectory& tr, double limit_rad_s) {
  SpeedExcess out;
  out.limit_rad_s = limit_rad_s;
  if (tr.frames <= 0) return out;
  if (tr.qvel.size() % static_cast<size_t>(tr.frames) != 0)
    throw tga::InternalError("speed_excess: qvel is not frames rows");
  const size_t nv = tr.qvel.size() / static_cast<size_t>(tr.frames);
  for (const auto& jt : robot.joints) {
    if (jt.type != mjJNT_HINGE) continue;
    int over = 0;
    for (int f = 0; f < tr.frames; ++f) {
      const double v = std::abs(tr.qvel[static_cast<size_t>(f) * nv + static_cast<size_t>(jt.dof)]);
      if (v > limit_rad_s) ++over;
      if (v > out.peak_rad_s)
        out.peak_rad_s = v, out.peak_at_s = tr.start_s + f / tr.rate_hz, out.fastest_joint = jt.name;
    }
    out.joints_over += over > 0;
    out.joint_seconds_over += over / tr.rate_hz;
  }
  return out;
}

namespace {

// Planting is solved on this grid and splined between (docs/method.md s.8):
// the legs' correction is smooth, so the cost follows the dance's length,
// not the control rate. Between two solved frames a foot may drift this much
// beyond the solved frames' own residual before the interval is halved.
constexpr double kPlantRateHz = 50, kPlantToleranceM = 2e-4;

double foot_error(Configuration& config, const std::vector<PointTarget>& feet, const double* qpos) {
  config.update(qpos);
  double e = 0;
  for (const auto& p : feet) e = std::max(e, (body_point(config.data(), p.body, p.offset) - p.position).norm());
  return e;
}

// Between the solved frames the splined legs are brought back to what a
// joint can be: hinges inside their range, ball joints unit quaternions.
void keep_legs_valid(const Morphology& robot, const std::vector<int>& legs, int nq, JointTrajectory& tr) {
  for (int f = 0; f < tr.frames; ++f)
    for (int j : legs) {
      const auto& jt = robot.joints[static_cast<size_t>(j)];
      double* q = &tr.qpos[static_cast<size_t>(f * nq + jt.qpos)];
      if (jt.type == mjJNT_BALL) mju_normalize4(q);
      if ((jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE) && jt.upper > jt.lower)
        *q = std::clamp(*q, jt.lower, jt.upper);
    }
}

// The legs' correction (solved minus given qpos) splined through the solved
// frames onto every other frame.
void spline_correction(const std::vector<int>& knots, const Eigen::MatrixXd& correction,
                       const std::vector<int>& legs_qpos, const std::vector<double>& given, int nq,
                       JointTrajectory& tr) {
  std::vector<double> kt(knots.size()), times(static_cast<size_t>(tr.frames));
  Eigen::MatrixXd values(static_cast<Eigen::Index>(knots.size()), correction.cols());
  for (size_t i = 0; i < knots.size(); ++i)
    kt[i] = knots[i], values.row(static_cast<Eigen::Index>(i)) = correction.row(knots[i]);
  for (int f = 0; f < tr.frames; ++f) times[static_cast<size_t>(f)] = f;
  const Eigen::MatrixXd c = knots.size() > 1 ? tga::NaturalCubicSpline(kt, values).sample(times) : correction;
  for (int f = 0; f < tr.frames; ++f)
    for (size_t j = 0; j < legs_qpos.size(); ++j) {
      const size_t i = static_cast<size_t>(f * nq + legs_qpos[j]);
      tr.qpos[i] = given[i] + c(f, static_cast<Eigen::Index>(j));
    }
}

// Stepping: the knee bend the legs keep at least (docs/method.md (21h)).
// Near straight a knee's angle follows the hip-to-ankle distance d as
// 2 acos(d / L) (thigh and shin alike): a millimetre closer to L moves it
// by tenths of a radian.
constexpr double kReachKneeBendRad = 0.4;

// Stepping (docs/method.md (21h)): the pelvis lowered where a leg would
// reach its foot's target (the track's ankle, from the hip landmark) with
// the knee bent less than kReachKneeBendRad, by the least that gives that
// bend, at most to the key-poses' lowest pelvis (RetargetOptions'
// max_pelvis_drop); the drop is a smooth envelope of what each frame
// needs (smooth_gain over the cart-table's time constant at the stand's
// pelvis height), so it is never less than a frame needs and its
// acceleration stays bounded.
void lower_pelvis_to_reach(const RobotModel& model, JointTrajectory& tr, const FootTrack& track) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  if (robot.free_joint < 0 || tr.frames < 2) return;
  const int nq = m->nq, qz = m->jnt_qposadr[robot.free_joint] + 2, n = tr.frames;
  const double stand_z = robot.stand_qpos[static_cast<size_t>(qz)];
  const double legs = robot.segment_lengths[tga::kLeftKnee] + robot.segment_lengths[tga::kLeftAnkle];
  const double lowest = stand_z - RetargetOptions{}.max_pelvis_drop * legs;
  Configuration config(model);
  Eigen::VectorXd need = Eigen::VectorXd::Zero(n);
  for (int f = 0; f < n; ++f) {
    config.update(&tr.qpos[static_cast<size_t>(f * nq)]);
    for (size_t side = 0; side < 2; ++side) {
      const int hip = side ? tga::kRightHip : tga::kLeftHip, knee = side ? tga::kRightKnee : tga::kLeftKnee,
                ankle = side ? tga::kRightAnkle : tga::kLeftAnkle;
      const double a = robot.segment_lengths[static_cast<size_t>(knee)],
                   b = robot.segment_lengths[static_cast<size_t>(ankle)];
      const double reach = std::sqrt(a * a + b * b + 2 * a * b * std::cos(kReachKneeBendRad));
      const FootPose& p = track[static_cast<size_t>(f)][side];
      const Vec3 from = config.landmark(hip), to(p.footprint.at.x(), p.footprint.at.y(),
                                                 robot.stand_landmarks[static_cast<size_t>(ankle)].z() + p.lift_m);
      const double across = (from - to).head<2>().norm();
      const double height = std::sqrt(std::max(0.0, reach * reach - across * across));
      need(f) = std::max(need(f), from.z() - to.z() - height);
    }
    need(f) = std::clamp(need(f), 0.0, std::max(0.0, tr.qpos[static_cast<size_t>(f * nq + qz)] - lowest));
  }
  if (need.maxCoeff() <= 0) return;
  const int half = std::max(1, static_cast<int>(std::lround(std::sqrt(stand_z / 9.81) * tr.rate_hz)));
  const Eigen::VectorXd drop = -smooth_gain(-need, half);
  // Where the envelope of a neighbour's need would take the pelvis under
  // the lowest, as much of the drop given back, by an envelope of its own:
  // a pointwise clamp there held the pelvis flat at the lowest and let it
  // go with a jump in its speed (ginga_h on C_2: 0 -> 0.57 m/s in a frame).
  // Never what a frame's own reach needs: at most a smooth lower envelope
  // of drop - need; where that and the lowest both bind, the pelvis passes
  // the lowest a little rather than turn at a kink or leave the reach.
  Eigen::VectorXd under(n);
  for (int f = 0; f < n; ++f)
    under(f) = std::clamp(lowest - (tr.qpos[static_cast<size_t>(f * nq + qz)] - drop(f)), 0.0, drop(f));
  const Eigen::VectorXd back =
      under.maxCoeff() > 0 ? Eigen::VectorXd((-smooth_gain(-under, half)).cwiseMin(smooth_gain(drop - need, half)))
                           : Eigen::VectorXd::Zero(n);
  for (int f = 0; f < n; ++f) tr.qpos[static_cast<size_t>(f * nq + qz)] += back(f) - drop(f);
}

}  // namespace

void plant_feet(const RobotModel& model, JointTrajectory& tr, const FootTrack* track) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  if (track) lower_pelvis_to_reach(model, tr, *track);
  const std::vector<PointTarget> planted = planted_feet(model);
  std::vector<PointTarget> moved;
  // The feet's targets at frame f: where they stand, or the track's.
  const auto feet = [&](int f) -> const std::vector<PointTarget>& {
    if (!track) return planted;
    moved = feet_at(model, planted, (*track)[static_cast<size_t>(f)]);
    return moved;
  };
  IkTargets t;
  IkOptions opt;
  opt.restarts = 0;
  opt.max_iterations = 30;
  opt.posture_weight = 1e-6;
  opt.only_joints = limb_joints(model, Limbs::legs);
  std::vector<int> legs_qpos;  // every coordinate of the leg joints (a ball joint's four)
  for (int j : opt.only_joints) {
    const auto& jt = robot.joints[static_cast<size_t>(j)];
    for (int c = 0; c < (jt.type == mjJNT_BALL ? 4 : 1); ++c) legs_qpos.push_back(jt.qpos + c);
  }
  Configuration config(model);
  const int nq = m->nq, n = tr.frames, stride = std::max(1, static_cast<int>(std::lround(tr.rate_hz / kPlantRateHz)));
  const std::vector<double> given = tr.qpos;
  Eigen::MatrixXd correction = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(legs_qpos.size()));
  std::vector<double> residual(static_cast<size_t>(n), -1);  // >= 0: solved
  std::vector<int> todo;
  for (int f = 0; f < n; f += stride) todo.push_back(f);
  if (n > 0 && todo.back() != n - 1) todo.push_back(n - 1);
  std::vector<double> q(static_cast<size_t>(nq));
  while (!todo.empty()) {
    for (int f : todo) {
      std::copy(given.begin() + f * nq, given.begin() + (f + 1) * nq, q.begin());
      t.points = feet(f);
      const IkResult r = solve_ik(config, t, q, q, opt);
      for (size_t j = 0; j < legs_qpos.size(); ++j)
        correction(f, static_cast<Eigen::Index>(j)) =
            r.qpos[static_cast<size_t>(legs_qpos[j])] - q[static_cast<size_t>(legs_qpos[j])];
      residual[static_cast<size_t>(f)] = foot_error(config, t.points, r.qpos.data());
    }
    std::vector<int> knots;
    for (int f = 0; f < n; ++f)
      if (residual[static_cast<size_t>(f)] >= 0) knots.push_back(f);
    spline_correction(knots, correction, legs_qpos, given, nq, tr);
    keep_legs_valid(robot, opt.only_joints, nq, tr);
    // An interval whose splined frames let a foot drift is halved.
    todo.clear();
    for (size_t i = 0; i + 1 < knots.size(); ++i) {
      const int a = knots[i], b = knots[i + 1];
      const double allowed =
          kPlantToleranceM + std::max(residual[static_cast<size_t>(a)], residual[static_cast<size_t>(b)]);
      for (int f = a + 1; f < b; ++f)
        if (foot_error(config, feet(f), &tr.qpos[static_cast<size_t>(f * nq)]) > allowed) {
          todo.push_back((a + b) / 2);
          break;
        }
    }
  }
  fill_derivatives(m, tr);
}

FeetOffTarget feet_off_target(const RobotModel& model, const JointTrajectory& tr, const FootTrack* track,
                              double tolerance_m) {
  FeetOffTarget out;
  out.tolerance_m = tolerance_m;
  const std::vector<PointTarget> planted = planted_feet(model);
  const size_t per_foot = planted.size() / 2;  // planted_feet: the left foot's points, then the right's
  Configuration config(model);
  const size_t nq = static_cast<size_t>(model.m->nq);
  std::vector<PointTarget> moved, stance;
  for (int f = 0; f < tr.frames; ++f) {
    if (track) moved = feet_at(model, planted, (*track)[static_cast<size_t>(f)]);
    const std::vector<PointTarget>& all = track ? moved : planted;
    stance.clear();
    for (size_t i = 0; i < all.size(); ++i)
      if (!track || (*track)[static_cast<size_t>(f)][i / per_foot].stance) stance.push_back(all[i]);
    const double e = foot_error(config, stance, &tr.qpos[static_cast<size_t>(f) * nq]);
    if (e > out.worst_m) out.worst_m = e, out.worst_at_s = tr.start_s + f / tr.rate_hz;
    if (e > tolerance_m) out.seconds_over += 1 / tr.rate_hz;
  }
  return out;
}

std::vector<int> limb_joints(const RobotModel& robot, Limbs limbs) {
  const mjModel* m = robot.m;
  using Ends = std::array<std::array<int, 2>, 2>;  // per side, left first: the limb's end landmarks
  const Ends ends = limbs == Limbs::legs
                        ? Ends{{{tga::kLeftAnkle, tga::kLeftToe}, {tga::kRightAnkle, tga::kRightToe}}}
                        : Ends{{{tga::kLeftWrist, tga::kLeftFinger}, {tga::kRightWrist, tga::kRightFinger}}};
  const auto body = [&](int landmark) { return landmark_body(m, robot.landmark(landmark)); };
  int trunk = body(ends[0][0]);  // the deepest body holding all four ends
  for (const auto& side : ends)
    for (int e : side) trunk = common_ancestor(m, trunk, body(e));
  std::vector<int> out;
  for (const auto& side : ends) {
    std::vector<int> limb;
    const auto& joints = robot.morphology.joints;
    for (size_t k = 0; k < joints.size(); ++k)
      for (int e : side)
        for (int b = body(e); b != trunk && b > 0; b = m->body_parentid[b])
          if (m->jnt_bodyid[joints[k].id] == b) limb.push_back(static_cast<int>(k));
    std::sort(limb.begin(), limb.end());
    limb.erase(std::unique(limb.begin(), limb.end()), limb.end());
    out.insert(out.end(), limb.begin(), limb.end());
  }
  return out;
}

std::vector<PointTarget> planted_feet(const RobotModel& robot) {
  const Configuration stand(robot);
  const mjData* d = stand.data();
  std::vector<PointTarget> out;
  for (auto [ankle, toe] : {std::pair{tga::kLeftAnkle, tga::kLeftToe}, std::pair{tga::kRightAnkle, tga::kRightToe}}) {
    for (int j : {ankle, toe}) {
      PointTarget p;
      p.body = landmark_body(robot.m, robot.landmark(j));
      // The landmark as a point in its body's frame.
      const Vec3 w = stand.landmark(j);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->xmat + 9 * p.body);
      p.offset = r.transpose() * (w - Vec3(d->xpos[3 * p.body], d->xpos[3 * p.body + 1], d->xpos[3 * p.body + 2]));
      p.position = w;
      p.weight = 100;
      out.push_back(p);
    }
    // A point beside the toe fixes the foot's roll too.
    PointTarget side = out.back();
    side.offset += Vec3(0, 0.02, 0);
    side.position = body_point(d, side.body, side.offset);
    out.push_back(side);
  }
  return out;
}

void fade_in_out(const mjModel* m, JointTrajectory& tr, double seconds) {
  const int nq = m->nq, n = tr.frames;
  const int k = std::min(n / 2, static_cast<int>(std::lround(seconds * tr.rate_hz)));
  if (k < 2) return;
  const std::vector<double> first(tr.qpos.begin(), tr.qpos.begin() + nq), last(tr.qpos.end() - nq, tr.qpos.end());
  for (int i = 0; i < k; ++i) {
    const double w = smooth_step(static_cast<double>(i) / k);
    for (int c = 0; c < nq; ++c) {
      double& head = tr.qpos[static_cast<size_t>(i * nq + c)];
      double& tail = tr.qpos[static_cast<size_t>((n - 1 - i) * nq + c)];
      head = first[static_cast<size_t>(c)] + w * (head - first[static_cast<size_t>(c)]);
      tail = last[static_cast<size_t>(c)] + w * (tail - last[static_cast<size_t>(c)]);
    }
  }
  for (int a : quaternion_qpos(m))  // blended quaternions back to unit length
    for (int i = 0; i < n; ++i) mju_normalize4(&tr.qpos[static_cast<size_t>(i * nq + a)]);
  fill_derivatives(m, tr);
}

void fill_derivatives(const mjModel* m, JointTrajectory& tr) {
  const int nq = m->nq, nv = m->nv;
  tr.qvel.assign(static_cast<size_t>(tr.frames * nv), 0.0);
  tr.qacc.assign(static_cast<size_t>(tr.frames * nv), 0.0);
  const double dt = 1 / tr.rate_hz;
  for (int f = 0; f < tr.frames; ++f) {
    const int a = std::max(0, f - 1), b = std::min(tr.frames - 1, f + 1);
    if (b > a)
      mj_differentiatePos(m, &tr.qvel[static_cast<size_t>(f * nv)], (b - a) * dt, &tr.qpos[static_cast<size_t>(a * nq)],
                          &tr.qpos[static_cast<size_t>(b * nq)]);
  }
  for (int f = 0; f < tr.frames; ++f) {
    const int a = std::max(0, f - 1), b = std::min(tr.frames - 1, f + 1);
    for (int c = 0; c < nv && b > a; ++c)
      tr.qacc[static_cast<size_t>(f * nv + c)] =
          (tr.qvel[static_cast<size_t>(b * nv + c)] - tr.qvel[static_cast<size_t>(a * nv + c)]) / ((b - a) * dt);
  }
}

std::string sha256_file(const std::string& path) { return sha256_hex(tga::read_file(path)); }

std::string sha256_hex(const std::string& data) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), md, &len, EVP_sha256(), nullptr);
  std::string hex;
  char buf[3];
  for (unsigned int i = 0; i < len; ++i) std::snprintf(buf, sizeof buf, "%02x", md[i]), hex += buf;
  return hex;
}

}  // namespace retarget
