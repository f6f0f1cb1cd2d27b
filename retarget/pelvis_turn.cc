#include "retarget/pelvis_turn.h"

#include <algorithm>
#include <cstdio>

#include "retarget/configuration.h"
#include "retarget/velocity_limit.h"

namespace retarget {

namespace {

double yaw_of(const Eigen::Quaterniond& q) {
  return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

PelvisYaw pelvis_yaw(const mjModel* m, const JointTrajectory& tr) {
  const int nq = m->nq, qa = m->jnt_qposadr[free_joint_of(m)] + 3;
  PelvisYaw out{Eigen::VectorXd(tr.frames), std::vector<Eigen::Quaterniond>(static_cast<size_t>(tr.frames))};
  for (int f = 0; f < tr.frames; ++f) {
    const double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    const Eigen::Quaterniond q(w[0], w[1], w[2], w[3]);
    double psi = yaw_of(q);
    if (f > 0) psi += 2 * M_PI * std::round((out.yaw(f - 1) - psi) / (2 * M_PI));
    out.yaw(f) = psi;
    out.rest[static_cast<size_t>(f)] = Eigen::Quaterniond(Eigen::AngleAxisd(-psi, Vec3::UnitZ())) * q;
  }
  return out;
}

bool set_pelvis_yaw(const mjModel* m, const PelvisYaw& given, const Eigen::VectorXd& yaw, JointTrajectory& tr) {
  if (yaw == given.yaw) return false;
  const int nq = m->nq, qa = m->jnt_qposadr[free_joint_of(m)] + 3;
  for (int f = 0; f < tr.frames; ++f) {
    if (yaw(f) == given.yaw(f)) continue;
    Eigen::Quaterniond q =
        Eigen::Quaterniond(Eigen::AngleAxisd(yaw(f), Vec3::UnitZ())) * given.rest[static_cast<size_t>(f)];
    double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    // A yaw whole turns off the given one is its rotation with the sign
    // flipped: kept on the given quaternion's hemisphere.
    if (q.w() * w[0] + q.x() * w[1] + q.y() * w[2] + q.z() * w[3] < 0) q.coeffs() *= -1;
    w[0] = q.w(), w[1] = q.x(), w[2] = q.y(), w[3] = q.z();
  }
  return true;
}

namespace {

// The pelvis's yaw no faster than `limit` rad/s (limit_slew), noted when
// it was faster than what `follower` follows.
void slew_turn(Eigen::VectorXd& yaw, double limit, const char* follower, JointTrajectory& tr) {
  const VelocityLimitResult v = limit_slew(yaw, tr.rate_hz, limit);
  if (v.peak_before <= limit) return;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "pelvis turn: peak %.2f rad/s over the %.2f rad/s %s follow, slowed over %.0f %% of the dance",
                v.peak_before, limit, follower, 100 * v.scaled_share);
  tr.scaled.emplace_back(buf);
}

// Whether body b is `ancestor` or hangs from it.
bool hangs_from(const mjModel* m, int b, int ancestor) {
  for (; b > 0; b = m->body_parentid[b])
    if (b == ancestor) return true;
  return false;
}

}  // namespace

void limit_pelvis_turn(const mjModel* m, const Morphology& robot, JointTrajectory& tr, double limit,
                       double acceleration_limit) {
  if (robot.free_joint < 0 || tr.frames < 3) return;
  const PelvisYaw given = pelvis_yaw(m, tr);
  Eigen::VectorXd yaw = given.yaw;
  slew_turn(yaw, limit, "the planted hips", tr);
  char buf[200];
  // The soles' friction carries the whole body's yaw acceleration up to a
  // bound (docs/method.md (21y)): a twist beyond it is danced smaller there,
  // about the heading (21w), so a turn is kept.
  const VelocityLimitResult a = limit_acceleration(yaw, tr.rate_hz, acceleration_limit);
  if (a.peak_before > acceleration_limit) {
    std::snprintf(buf, sizeof buf,
                  "pelvis turn: peak %.0f rad/s^2 over the %.0f rad/s^2 the soles' friction carries, twist x %.2f "
                  "at the least, %.0f %% of the dance scaled",
                  a.peak_before, acceleration_limit, a.min_gain, 100 * a.scaled_share);
    tr.scaled.emplace_back(buf);
  }
  if (set_pelvis_yaw(m, given, yaw, tr)) fill_derivatives(m, tr);
}

std::array<Eigen::Vector2d, 2> leg_yaw_ranges(const RobotModel& model) {
  const mjModel* m = model.m;
  const Configuration stand(model);
  const mjData* d = stand.data();
  const int feet[2] = {landmark_body(m, model.landmark(tga::kLeftAnkle)),
                       landmark_body(m, model.landmark(tga::kRightAnkle))};
  std::array<Eigen::Vector2d, 2> out{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (int k : limb_joints(model, Limbs::legs)) {
    const JointInfo& j = model.morphology.joints[static_cast<size_t>(k)];
    const double up = d->xaxis[3 * j.id + 2];
    if (j.type != mjJNT_HINGE || std::abs(up) < std::cos(M_PI / 6)) continue;
    const double at = model.morphology.stand_qpos[static_cast<size_t>(j.qpos)];
    const Eigen::Vector2d range =
        up > 0 ? Eigen::Vector2d(j.lower - at, j.upper - at) : Eigen::Vector2d(at - j.upper, at - j.lower);
    for (size_t side = 0; side < 2; ++side)
      if (hangs_from(m, feet[side], m->jnt_bodyid[j.id])) out[side] += range;
  }
  return out;
}

namespace {

// Each leg's margin inside its yaw range: a narrow range keeps some room
// whatever the margin asked.
std::array<double, 2> leg_yaw_margins(const std::array<Eigen::Vector2d, 2>& ranges, double margin_rad) {
  std::array<double, 2> margin{};
  for (size_t side = 0; side < 2; ++side)
    margin[side] = std::min(margin_rad, 0.35 * (ranges[side].y() - ranges[side].x()));
  return margin;
}

}  // namespace

double hips_yaw_room(const RobotModel& model, double margin_rad) {
  const auto ranges = leg_yaw_ranges(model);
  const auto margin = leg_yaw_margins(ranges, margin_rad);
  double room = INFINITY;
  for (size_t side = 0; side < 2; ++side) room = std::min(room, ranges[side].y() - ranges[side].x() - 2 * margin[side]);
  return room;
}

void keep_turn_within_legs(const RobotModel& model, JointTrajectory& tr, const FootTrack& track, double max_rate_rad_s,
                           double margin_rad) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  if (robot.free_joint < 0 || tr.frames < 3 || track.size() < static_cast<size_t>(tr.frames)) return;
  const auto ranges = leg_yaw_ranges(model);
  const auto margin = leg_yaw_margins(ranges, margin_rad);
  const double* w = &robot.stand_qpos[static_cast<size_t>(m->jnt_qposadr[robot.free_joint] + 3)];
  const double stand_yaw = yaw_of(Eigen::Quaterniond(w[0], w[1], w[2], w[3]));
  const PelvisYaw given = pelvis_yaw(m, tr);
  Eigen::VectorXd yaw = given.yaw;
  double worst = 0, last = given.yaw(0) - stand_yaw;  // the kept yaw, from the stand's
  for (int f = 0; f < tr.frames; ++f) {
    // Foot yaw - pelvis yaw within each leg's range: the pelvis's bounds,
    // taken on the turn nearest the last frame's kept yaw.
    double lo = -INFINITY, hi = INFINITY;
    for (size_t side = 0; side < 2; ++side) {
      const double foot = yaw_near(track[static_cast<size_t>(f)][side].footprint.yaw_rad, last);
      lo = std::max(lo, foot - ranges[side].y() + margin[side]);
      hi = std::min(hi, foot - ranges[side].x() - margin[side]);
    }
    if (lo > hi) lo = hi = 0.5 * (lo + hi);  // the feet splayed wider than the hips turn: between them
    const double danced = yaw_near(given.yaw(f) - stand_yaw, last), kept = std::clamp(danced, lo, hi);
    worst = std::max(worst, std::abs(kept - danced));
    // The output follows the kept yaw's own path, whole turns apart from
    // the dancer's: a spin past a bound by half a turn comes in from the
    // other bound through the range the hips reach, not round the back.
    const double out = given.yaw(f) + (kept - danced);
    yaw(f) = f == 0 ? out : out + 2 * M_PI * std::round((yaw(f - 1) + (kept - last) - out) / (2 * M_PI));
    last = kept;
  }
  char buf[200];
  if (worst > 0) {
    std::snprintf(buf, sizeof buf,
                  "pelvis turn: kept where the hips reach the feet's yaw (%.2f rad inside their range), up to %.2f "
                  "rad from the dancer's facing",
                  std::min(margin[0], margin[1]), worst);
    tr.scaled.emplace_back(buf);
  }
  slew_turn(yaw, max_rate_rad_s, "the hips", tr);  // the stance hip carries the turn
  if (set_pelvis_yaw(m, given, yaw, tr)) fill_derivatives(m, tr);
}

}  // namespace retarget
