#include <catch2/catch.hpp>

#include <algorithm>

#include "retarget/balance.h"
#include "retarget/pelvis_turn.h"
#include "retarget/pipeline.h"
#include "retarget/retarget.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace retarget;

namespace {
struct Robot {
  std::string path;
  ModelPtr m;
  LandmarkMap map;
  Morphology mo;
  explicit Robot(const std::string& name)
      : path(std::string(GINGA_SOURCE_DIR) + "/models/" + name + "/" + name + ".xml"),
        m(load_model(path)),
        map(load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/" + name + "/tga_map.yaml", m.get())),
        mo(describe_robot(m.get(), map, path)) {}
  RobotModel model() const { return {m.get(), mo, map}; }
};

tga::TgaModel reference_model(tga::DanceStyle style, int resolution) {
  tga::ReferenceDanceSpec spec;
  spec.style = style;
  spec.seconds = 20;
  const auto d = tga::make_reference_dance(spec);
  const auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(d.clip, 0.01, tga::UpAxis::y, 100),
                                           tga::builtin_skeleton_map("tga20"), "ref");
  return tga::analyse_tga(rec, tga::make_metric_grid(d.beats, d.beats_per_bar, resolution), "ref");
}

JointTrajectory retarget_reference(const Robot& r, tga::DanceStyle style, FootMode mode,
                                   std::vector<RobotKeyPose>* keys_out = nullptr) {
  const tga::TgaModel model = rescale_model(reference_model(style, 4), r.mo);
  const tga::MetricGrid grid =
      tga::make_metric_grid(tga::beats_for_cycles(model.source_bpm, model.beats_per_bar, 3), model.beats_per_bar, 4);
  const tga::KeyPoses k = tga::synthesize_key_poses(model, grid, tga::SynthesisOptions{});
  RetargetOptions opt;
  opt.mode = mode;
  const auto keys = retarget_key_poses(r.model(), k, opt);
  if (keys_out) *keys_out = keys;
  JointTrajectory tr = joint_trajectory(r.m.get(), r.mo, keys, 500, 6.0);
  if (mode == FootMode::planted) plant_feet(r.model(), tr);
  return tr;
}
}  // namespace

TEST_CASE("Rescaling walks the chains: offsets and radii scale with the segment lengths", "[retarget]") {
  const Robot r("ginga_mini");
  const tga::TgaModel src = reference_model(tga::DanceStyle::samba, 2);
  const tga::TgaModel dst = rescale_model(src, r.mo);
  for (int j = 1; j < tga::kTga20JointCount; ++j) {
    const int p = tga::tga20_parent(j);
    const double s = r.mo.segment_lengths[static_cast<size_t>(j)] / src.segment_lengths[static_cast<size_t>(j)];
    for (size_t m = 0; m < dst.joints[0].classes.size(); ++m) {
      const Vec3 a = src.joints[static_cast<size_t>(j)].classes[m].centroid -
                     src.joints[static_cast<size_t>(p)].classes[m].centroid;
      const Vec3 b = dst.joints[static_cast<size_t>(j)].classes[m].centroid -
                     dst.joints[static_cast<size_t>(p)].classes[m].centroid;
      CHECK((b - s * a).norm() < 1e-12);
      CHECK(dst.joints[static_cast<size_t>(j)].classes[m].radius ==
            Approx(s * src.joints[static_cast<size_t>(j)].classes[m].radius));
    }
    CHECK(dst.segment_lengths[static_cast<size_t>(j)] == r.mo.segment_lengths[static_cast<size_t>(j)]);
  }
}

TEST_CASE("Planted mode: feet flat and fixed and the COM over the feet at every sample", "[retarget]") {
  for (const char* name : {"ginga_mini", "ginga_h"})
    for (tga::DanceStyle style : {tga::DanceStyle::samba, tga::DanceStyle::charleston}) {
      INFO(name << " " << tga::dance_style_name(style));
      const Robot r(name);
      std::vector<RobotKeyPose> keys;
      const JointTrajectory tr = retarget_reference(r, style, FootMode::planted, &keys);
      const auto feet = planted_feet(r.model());
      const auto hull = stand_support_polygon(r.model());
      DataPtr d = make_data(r.m.get());
      mju_copy(d->qpos, r.mo.stand_qpos.data(), r.m->nq);
      mj_kinematics(r.m.get(), d.get());
      std::vector<Eigen::Matrix3d> stand_rot;
      for (const auto& p : feet)
        stand_rot.push_back(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * p.body));
      double worst_mm = 0, worst_deg = 0, min_margin = 1e9;
      for (int f = 0; f < tr.frames; ++f) {
        mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * r.m->nq)], r.m->nq);
        mj_kinematics(r.m.get(), d.get());
        mj_comPos(r.m.get(), d.get());
        for (size_t i = 0; i < feet.size(); ++i) {
          const auto& p = feet[i];
          const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->xmat + 9 * p.body);
          const Vec3 w = Vec3(d->xpos[3 * p.body], d->xpos[3 * p.body + 1], d->xpos[3 * p.body + 2]) + rot * p.offset;
          worst_mm = std::max(worst_mm, 1000 * (w - p.position).norm());
          if (p.body != landmark_body(r.m.get(), r.map.landmarks[tga::kLeftToe]) &&
              p.body != landmark_body(r.m.get(), r.map.landmarks[tga::kRightToe]))
            continue;  // the ankle point may sit on a link between the ankle's two joints; the foot is the toe's body
          const Eigen::AngleAxisd turn(Eigen::Matrix3d(rot * stand_rot[i].transpose()));
          worst_deg = std::max(worst_deg, turn.angle() * 180 / M_PI);
        }
        const double* com = d->subtree_com + 3 * r.mo.root_body;
        min_margin = std::min(min_margin, polygon_margin(hull, Eigen::Vector2d(com[0], com[1])));
      }
      CHECK(worst_mm < 1.0);
      CHECK(worst_deg < 1.0);
      CHECK(min_margin > 0);
      CHECK(std::all_of(keys.begin(), keys.end(), [](const RobotKeyPose& k) { return k.com_margin_m > 0; }));
      // Pelvis tilt within the bound at every sample (0.35 rad plus the spline's overshoot).
      double tilt = 0;
      for (int f = 0; f < tr.frames; ++f) {
        mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * r.m->nq)], r.m->nq);
        mj_kinematics(r.m.get(), d.get());
        tilt = std::max(tilt, std::acos(std::clamp(d->xmat[9 * r.mo.root_body + 8], -1.0, 1.0)));
      }
      CHECK(tilt < 0.4);
      for (const auto& j : r.mo.joints)
        for (int f = 0; f < tr.frames; ++f) {
          const double q = tr.qpos[static_cast<size_t>(f * r.m->nq + j.qpos)];
          if (j.type == mjJNT_HINGE && (q < j.lower - 1e-9 || q > j.upper + 1e-9))
            FAIL(j.name << " leaves its range at frame " << f);
        }
    }
}

TEST_CASE("Follow mode lets the feet dance, the trajectory is on the music grid", "[retarget]") {
  const Robot r("ginga_mini");
  std::vector<RobotKeyPose> keys;
  const JointTrajectory tr = retarget_reference(r, tga::DanceStyle::charleston, FootMode::follow, &keys);
  CHECK(tr.frames == static_cast<int>(std::floor((keys.back().time - keys.front().time) * 500 + 1e-9)) + 1);
  // The trajectory passes through the key-poses at the key-pose times, but
  // for the joints slowed to their velocity limit (listed as scaled) and
  // those whose spline passes a range end (scaled back there, limit_range).
  std::vector<double> knots, times;
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(keys.size()), r.m->nq);
  for (size_t i = 0; i < keys.size(); ++i) {
    knots.push_back(keys[i].time);
    for (int c = 0; c < r.m->nq; ++c) rows(static_cast<Eigen::Index>(i), c) = keys[i].qpos[static_cast<size_t>(c)];
  }
  for (int f = 0; f < tr.frames; ++f) times.push_back(tr.start_s + f / 500.0);
  const Eigen::MatrixXd spline = spline_qpos(r.m.get(), knots, rows, times);
  auto slowed = [&](const std::string& joint) {
    const auto& j =
        *std::find_if(r.mo.joints.begin(), r.mo.joints.end(), [&](const auto& x) { return x.name == joint; });
    if (spline.col(j.qpos).maxCoeff() > j.upper || spline.col(j.qpos).minCoeff() < j.lower) return true;
    return std::any_of(tr.scaled.begin(), tr.scaled.end(),
                       [&](const std::string& s) { return s.rfind(joint + ":", 0) == 0; });
  };
  int checked = 0;
  for (const auto& k : keys) {
    const int f = static_cast<int>(std::lround((k.time - tr.start_s) * 500));
    if (std::abs(tr.start_s + f / 500.0 - k.time) > 1e-9) continue;  // between samples
    for (const auto& j : r.mo.joints) {
      const double q = k.qpos[static_cast<size_t>(j.qpos)];
      if (slowed(j.name) || q > j.upper - 0.1 || q < j.lower + 0.1) continue;
      ++checked;
      CHECK(tr.qpos[static_cast<size_t>(f * r.m->nq + j.qpos)] ==
            Approx(k.qpos[static_cast<size_t>(j.qpos)]).margin(1e-9));
    }
  }
  CHECK(checked >= static_cast<int>(r.mo.joints.size()));  // at least a whole key-pose
  // A velocity note's peak is above the speed it names (the slowing acts
  // from 97 % of the limit: a peak under the limit is slowed too).
  int velocity_notes = 0;
  for (const auto& note : tr.scaled) {
    double peak = 0, share = 0, kept_under = 0;
    if (std::sscanf(note.c_str(), "%*[^:]: peak %lf rad/s, %lf %% of the %lf rad/s it is kept under", &peak, &share,
                    &kept_under) != 3)
      continue;
    ++velocity_notes;
    CHECK(share > 100);               // rounded up: over, however close
    CHECK(peak > kept_under - 0.01);  // the printed peak is over the speed, but for rounding
  }
  CHECK(velocity_notes > 0);
  // The COM margin is the stand polygon's, planted mode's only: unmeasured here.
  CHECK(std::all_of(keys.begin(), keys.end(), [](const RobotKeyPose& k) { return std::isnan(k.com_margin_m); }));
  // The kicks lift a foot: the feet are not held.
  double lift = 0;
  DataPtr d = make_data(r.m.get());
  for (int f = 0; f < tr.frames; f += 10) {
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * r.m->nq)], r.m->nq);
    mj_kinematics(r.m.get(), d.get());
    lift = std::max(lift, landmark_position(r.m.get(), d.get(), r.map.landmarks[tga::kRightAnkle]).z() -
                              r.mo.stand_landmarks[tga::kRightAnkle].z());
  }
  CHECK(lift > 0.005);
}

TEST_CASE("A hand driven into the torso is pushed out of it", "[retarget]") {
  const Robot r("ginga_h");  // its 3-axis shoulders can reach the chest (ginga_mini's arms cannot)
  // The robot's own stand landmarks as a two-frame recording, but with the
  // left forearm aimed at the middle of the torso.
  tga::Recording rec;
  for (int j = 0; j < tga::kTga20JointCount; ++j) rec.joint_names.emplace_back(tga::tga20_name(j));
  rec.frame_rate_hz = 10;
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      Vec3 p = r.mo.stand_landmarks[static_cast<size_t>(j)];
      const Vec3 into = r.mo.stand_landmarks[tga::kMidTorso] + Vec3(0.05, 0.02, 0.1);
      if (j == tga::kLeftWrist) p = into;
      if (j == tga::kLeftFinger) p = into + Vec3(0, -0.1, 0);
      rec.positions.push_back(p);
    }
  const tga::KeyPoses keys = key_poses_of_recording(rec, r.mo, 10);
  RetargetOptions opt;
  opt.avoidance_passes = 0;
  const auto touching = retarget_key_poses(r.model(), keys, opt);
  REQUIRE(touching.front().self_contacts > 0);  // the case is real
  opt.avoidance_passes = 3;
  const auto clear = retarget_key_poses(r.model(), keys, opt);
  CHECK(clear.front().self_contacts == 0);
  CHECK(clear.back().self_contacts == 0);
}

TEST_CASE("Planted feet cannot follow a spin: the pelvis turns no faster than the limit, its tilt kept", "[retarget]") {
  const Robot r("ginga_mini");
  const int nq = r.m->nq, qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  JointTrajectory tr;
  tr.rate_hz = 500;
  tr.frames = 2000;  // 4 s; a 3 rad turn in 0.2 s at 2 s (15 rad/s), over a steady 0.1 rad lean forward
  const Eigen::Quaterniond lean(Eigen::AngleAxisd(0.1, Vec3::UnitY()));
  auto yaw_at = [](double t) { return t < 2 ? 0.0 : t > 2.2 ? 3.0 : 3.0 * (t - 2) / 0.2; };
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.mo.stand_qpos;
    const Eigen::Quaterniond o = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_at(f / 500.0), Vec3::UnitZ())) * lean;
    q[static_cast<size_t>(qa)] = o.w(), q[static_cast<size_t>(qa + 1)] = o.x(), q[static_cast<size_t>(qa + 2)] = o.y(),
    q[static_cast<size_t>(qa + 3)] = o.z();
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  const std::vector<double> given = tr.qpos;
  limit_pelvis_turn(r.m.get(), r.mo, tr, 3.0);
  REQUIRE(tr.scaled.size() == 1);
  double previous = 0, peak = 0;
  for (int f = 0; f < tr.frames; ++f) {
    const double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    const Eigen::Quaterniond o(w[0], w[1], w[2], w[3]);
    CHECK(o.norm() == Approx(1).margin(1e-12));
    // Tilt kept: the body's up axis leans 0.1 rad whatever the yaw.
    CHECK(std::acos(o.toRotationMatrix()(2, 2)) == Approx(0.1).margin(1e-9));
    const Vec3 forward = o.toRotationMatrix().col(0);
    const double yaw = std::atan2(forward.y(), forward.x());
    if (f > 0) peak = std::max(peak, std::abs(std::remainder(yaw - previous, 2 * M_PI)) * 500);
    previous = yaw;
    // Far from the turn (before it, by more than the eased window) nothing moved.
    if (f < 500) CHECK(std::equal(given.begin() + f * nq, given.begin() + (f + 1) * nq, tr.qpos.begin() + f * nq));
  }
  CHECK(peak <= 3.0 * 1.001);
  CHECK(peak > 2.5);  // slowed, not frozen
  // Stretched, not shrunk: the whole turn is made, centred where it was
  // (the mean of the ramps slewed forwards, 2.0-3.0 s, and backwards,
  // 1.2-2.2 s).
  auto yaw_of = [&](int f) {
    const double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    const Vec3 forward = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix().col(0);
    return std::atan2(forward.y(), forward.x());
  };
  CHECK(yaw_of(tr.frames - 1) == Approx(3.0).margin(1e-9));
  CHECK(yaw_of(static_cast<int>(2.1 * 500)) == Approx(1.5).margin(0.05));
  CHECK(yaw_of(static_cast<int>(1.6 * 500)) == Approx(0.6).margin(0.05));
  CHECK(yaw_of(static_cast<int>(1.05 * 500)) == Approx(0).margin(0.02));
  CHECK(yaw_of(static_cast<int>(3.15 * 500)) == Approx(3.0).margin(0.02));
}

TEST_CASE("A planted half turn keeps its heading: the soles' bound scales only the twist about it", "[retarget]") {
  const Robot r("ginga_mini");
  const int nq = r.m->nq, qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  // 6 s: a half turn (quintic, 1.5 to 3 s: 3.9 rad/s, 8.1 rad/s^2 at the
  // most) with a twist of up to 0.2 rad at 3 Hz from 1 to 4 s (75 rad/s^2),
  // over a steady 0.1 rad lean forward; the bound 30 rad/s^2.
  const auto heading = [](double t) {
    const double s = std::clamp((t - 1.5) / 1.5, 0.0, 1.0);
    return M_PI * s * s * s * (10 - 15 * s + 6 * s * s);
  };
  const auto twist = [](double t) {
    return t > 1 && t < 4 ? 0.2 * std::pow(std::sin(M_PI * (t - 1) / 3), 2) * std::sin(2 * M_PI * 3 * (t - 1)) : 0.0;
  };
  JointTrajectory tr;
  tr.rate_hz = 500;
  tr.frames = 3001;
  const Eigen::Quaterniond lean(Eigen::AngleAxisd(0.1, Vec3::UnitY()));
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.mo.stand_qpos;
    const double t = f / 500.0;
    const Eigen::Quaterniond o = Eigen::Quaterniond(Eigen::AngleAxisd(heading(t) + twist(t), Vec3::UnitZ())) * lean;
    q[static_cast<size_t>(qa)] = o.w(), q[static_cast<size_t>(qa + 1)] = o.x(), q[static_cast<size_t>(qa + 2)] = o.y(),
    q[static_cast<size_t>(qa + 3)] = o.z();
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  limit_pelvis_turn(r.m.get(), r.mo, tr, 10, 30);  // the slew over the 7.7 rad/s danced
  REQUIRE(tr.scaled.size() == 1);                  // the acceleration bound acted, the slew did not
  std::vector<double> yaw(static_cast<size_t>(tr.frames));
  double off = 0, peak = 0;
  for (int f = 0; f < tr.frames; ++f) {
    const double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    const Eigen::Matrix3d o = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
    CHECK(std::acos(o(2, 2)) == Approx(0.1).margin(1e-9));  // the tilt kept
    const double psi = std::atan2(o(1, 0), o(0, 0));
    yaw[static_cast<size_t>(f)] =
        f == 0 ? psi : psi + 2 * M_PI * std::round((yaw[static_cast<size_t>(f - 1)] - psi) / (2 * M_PI));
    off = std::max(off, std::abs(yaw[static_cast<size_t>(f)] - heading(f / 500.0)));
    if (f >= 2)
      peak = std::max(peak, std::abs(yaw[static_cast<size_t>(f)] - 2 * yaw[static_cast<size_t>(f - 1)] +
                                     yaw[static_cast<size_t>(f - 2)]) *
                                500 * 500);
  }
  CHECK(peak <= 30 * (1 + 1e-6));
  // At every frame within the twist's own 0.2 rad of the heading (scaled
  // about the dance's mean yaw the heading was pulled 0.88 rad towards it).
  CHECK(off <= 0.2);
  CHECK(yaw.back() == Approx(M_PI).margin(1e-9));
}

TEST_CASE("Without the ZMP filter the pelvis twists as danced: the soles' bound is a balance measure", "[retarget]") {
  const Robot r("ginga_h");
  // CMU 05_20 retargeted frame by frame: its pelvis twists harder than
  // ginga_h's soles carry (629 rad/s^2 at the most over the whole take).
  RetargetRequest q;
  q.model_path = std::string(GINGA_SHARED_DATA) + "/mocap/cmu/05_20-mb.bvh";
  q.robot = r.path;
  q.seconds = 4;
  q.zmp_filter = false;
  const JointTrajectory tr = retarget_dance(q).file.trajectory;
  const int nq = r.m->nq, qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  std::vector<double> yaw(static_cast<size_t>(tr.frames));
  double peak = 0;
  for (int f = 0; f < tr.frames; ++f) {
    const double* w = &tr.qpos[static_cast<size_t>(f * nq + qa)];
    const Eigen::Matrix3d o = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
    const double psi = std::atan2(o(1, 0), o(0, 0));
    yaw[static_cast<size_t>(f)] =
        f == 0 ? psi : psi + 2 * M_PI * std::round((yaw[static_cast<size_t>(f - 1)] - psi) / (2 * M_PI));
    if (f >= 2)
      peak = std::max(peak, std::abs(yaw[static_cast<size_t>(f)] - 2 * yaw[static_cast<size_t>(f - 1)] +
                                     yaw[static_cast<size_t>(f - 2)]) *
                                tr.rate_hz * tr.rate_hz);
  }
  const double bound = turn_acceleration_limit(r.model(), BalanceFilterOptions{}.friction_share);
  CAPTURE(peak, bound);
  CHECK(peak > 2 * bound);  // the dance's own twist, not the bound's
  for (const auto& note : tr.scaled) CHECK(note.find("the soles' friction carries") == std::string::npos);
}

TEST_CASE("A spline overshooting a joint's range is eased into it: inside the range, no acceleration spike",
          "[retarget]") {
  const Robot r("ginga_mini");
  const auto& jt = *std::find_if(r.mo.joints.begin(), r.mo.joints.end(),
                                 [](const auto& j) { return j.type == mjJNT_HINGE && j.upper > j.lower; });
  // Rest, the joint at its upper end twice (the spline bulges past it
  // between them), rest: 0.25 s apart.
  std::vector<RobotKeyPose> keys(4);
  for (int i = 0; i < 4; ++i) {
    keys[static_cast<size_t>(i)].time = 0.25 * i;
    keys[static_cast<size_t>(i)].qpos = r.mo.stand_qpos;
    if (i == 1 || i == 2) keys[static_cast<size_t>(i)].qpos[static_cast<size_t>(jt.qpos)] = jt.upper;
  }
  const JointTrajectory tr = joint_trajectory(r.m.get(), r.mo, keys, 500, 1e3);
  double peak_q = -INFINITY, peak_acc = 0;
  const int dof = jt.dof;
  for (int f = 0; f < tr.frames; ++f) {
    peak_q = std::max(peak_q, tr.qpos[static_cast<size_t>(f * r.m->nq + jt.qpos)]);
    peak_acc = std::max(peak_acc, std::abs(tr.qacc[static_cast<size_t>(f * r.m->nv + dof)]));
  }
  CHECK(peak_q <= jt.upper);
  CHECK(peak_q > jt.upper - 0.05);  // eased, not pulled far in
  // The spline's own acceleration between the knots is about 6 x range /
  // 0.25^2; a cut would add the velocity jump over one 2 ms sample (~1e3).
  const double range = jt.upper - r.mo.stand_qpos[static_cast<size_t>(jt.qpos)];
  CHECK(peak_acc < 2 * 6 * std::abs(range) / (0.25 * 0.25) + 50);
}

TEST_CASE("A joint leaving its range end at speed is kept in range without a turn at v^2 / band", "[retarget]") {
  const Robot r("ginga_mini");
  const auto& jt = *std::find_if(r.mo.joints.begin(), r.mo.joints.end(),
                                 [](const auto& j) { return j.type == mjJNT_HINGE && j.upper - j.lower > 1.5; });
  // Rest, the joint at its upper end twice (the spline bulges past it), at
  // its lower end a quarter second later (it leaves the upper end at
  // several rad/s), rest.
  const std::vector<double> at{r.mo.stand_qpos[static_cast<size_t>(jt.qpos)], jt.upper, jt.upper, jt.lower,
                               r.mo.stand_qpos[static_cast<size_t>(jt.qpos)]};
  std::vector<RobotKeyPose> keys(at.size());
  std::vector<double> knots;
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(at.size()), r.m->nq);
  for (size_t i = 0; i < at.size(); ++i) {
    keys[i].time = 0.25 * static_cast<double>(i);
    keys[i].qpos = r.mo.stand_qpos;
    keys[i].qpos[static_cast<size_t>(jt.qpos)] = at[i];
    knots.push_back(keys[i].time);
    for (int c = 0; c < r.m->nq; ++c) rows(static_cast<Eigen::Index>(i), c) = keys[i].qpos[static_cast<size_t>(c)];
  }
  const JointTrajectory tr = joint_trajectory(r.m.get(), r.mo, keys, 500, 1e3);
  // The spline through the key-poses as it is (past the range): its own acceleration.
  std::vector<double> times;
  for (int f = 0; f < tr.frames; ++f) times.push_back(f / 500.0);
  const Eigen::VectorXd spline = spline_qpos(r.m.get(), knots, rows, times).col(jt.qpos);
  REQUIRE(spline.maxCoeff() > jt.upper + 0.01);  // the case is real: the spline passes both ends
  REQUIRE(spline.minCoeff() < jt.lower - 0.01);
  double own = 0, peak_acc = 0, lowest = INFINITY, highest = -INFINITY;
  for (int f = 1; f + 1 < tr.frames; ++f) {
    own = std::max(own, std::abs(spline(f + 1) - 2 * spline(f) + spline(f - 1)) * 500 * 500);
    peak_acc = std::max(peak_acc, std::abs(tr.qacc[static_cast<size_t>(f * r.m->nv + jt.dof)]));
  }
  for (int f = 0; f < tr.frames; ++f) {
    lowest = std::min(lowest, tr.qpos[static_cast<size_t>(f * r.m->nq + jt.qpos)]);
    highest = std::max(highest, tr.qpos[static_cast<size_t>(f * r.m->nq + jt.qpos)]);
  }
  CHECK(highest <= jt.upper);
  CHECK(lowest >= jt.lower);
  // Scaled back where it passes, not eased pointwise: its acceleration is
  // the spline's own, give or take the gain's rate (a 0.1 rad band would
  // turn it at its speed^2 / 0.1, several times that).
  CHECK(peak_acc < 1.25 * own);
}

TEST_CASE(
    "The amplitude kept is the least and mean over the frames of the asked x the ZMP gain x the torque gain, or the "
    "arms' own",
    "[retarget]") {
  TrajectoryFile f;
  f.amplitude_asked = 0.8, f.trajectory.frames = 3;
  BalanceFilterResult zmp;
  zmp.gain = {1, 0.5, 0.9}, zmp.amplitude = 0.5;
  // Per frame 0.8 x {0.6, 0.5, 0.9}: the least 0.4 (not 0.8 x 0.5 x 0.6,
  // the product of the leasts), the mean 0.8 x 2 / 3.
  note_amplitude_kept(zmp, {0.6, 1, 1}, {}, f);
  CHECK(f.amplitude_kept == Approx(0.4));
  CHECK(f.amplitude_kept_mean == Approx(0.8 * 2.0 / 3));
  // One share for the whole dance (no gain per frame), no torque limit.
  zmp.gain.clear(), zmp.amplitude = 0.64;
  note_amplitude_kept(zmp, {}, {}, f);
  CHECK(f.amplitude_kept == Approx(0.8 * 0.64));
  CHECK(f.amplitude_kept_mean == Approx(0.8 * 0.64));
  // Stepping, the arms' own torque gain where it is under the body's share.
  note_amplitude_kept(zmp, {1, 1, 1}, {1, 0.25, 0.9}, f);
  CHECK(f.amplitude_kept == Approx(0.8 * 0.25));
  CHECK(f.amplitude_kept_mean == Approx(0.8 * (0.64 + 0.25 + 0.64) / 3));
  // Nothing scaled over many frames: exactly the asked (a sum of the asked
  // per frame drifts above it in the last bits; the file's reader refuses a
  // mean over the asked).
  f.amplitude_asked = 0.6, f.trajectory.frames = 10501;
  zmp.amplitude = 1;
  note_amplitude_kept(zmp, {}, {}, f);
  CHECK(f.amplitude_kept == 0.6);
  CHECK(f.amplitude_kept_mean == 0.6);
}

TEST_CASE("The arms and the head are their chains' hinges: no leg joint, no spine joint, no root", "[retarget]") {
  const auto arms_and_head_of = [](const std::string& robot, const std::vector<std::string>& names) {
    const std::string path = std::string(GINGA_SOURCE_DIR) + "/models/" + robot + "/" + robot + ".xml";
    const ModelPtr m = load_model(path);
    const LandmarkMap map =
        load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/" + robot + "/tga_map.yaml", m.get());
    std::vector<int> named;
    for (const auto& n : names) named.push_back(m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, n.c_str())]);
    std::sort(named.begin(), named.end());
    CHECK(arm_and_head_qpos(describe_robot(m.get(), map, path)) == named);
  };
  arms_and_head_of("ginga_mini", {"neck_yaw", "neck_pitch", "l_shoulder_pitch", "l_shoulder_roll", "l_elbow",
                                  "r_shoulder_pitch", "r_shoulder_roll", "r_elbow"});
  // ginga_h's waist_yaw is on the spine, between the pelvis and the neck: the body's.
  arms_and_head_of(
      "ginga_h", {"neck_yaw", "neck_pitch", "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                  "l_wrist_roll", "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow", "r_wrist_roll"});
}

TEST_CASE("The written trajectory's joint speed: the fastest hinge and the time hinges spend over the limit",
          "[retarget]") {
  const std::string path = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  const ModelPtr m = load_model(path);
  const Morphology robot = describe_robot(
      m.get(), load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml", m.get()), path);
  JointTrajectory tr;
  tr.rate_hz = 100, tr.frames = 200, tr.start_s = 0.5;
  tr.qvel.assign(static_cast<size_t>(tr.frames * m->nv), 3.0);  // every hinge at 3 rad/s
  for (int f = 0; f < tr.frames; ++f)                           // the root's dofs at 9 (m/s, rad/s): no hinge's
    for (int v = 0; v < 6; ++v) tr.qvel[static_cast<size_t>(f * m->nv + v)] = 9;
  const auto dof = [&](const char* joint) { return m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, joint)]; };
  // l_knee at -5 rad/s over frames 50-79 (0.3 s), 6 at frame 60; r_elbow at 4.5 over 10 frames.
  for (int f = 50; f < 80; ++f) tr.qvel[static_cast<size_t>(f * m->nv + dof("l_knee"))] = f == 60 ? 6 : -5;
  for (int f = 100; f < 110; ++f) tr.qvel[static_cast<size_t>(f * m->nv + dof("r_elbow"))] = 4.5;
  const SpeedExcess e = speed_excess(robot, tr, 4.0);
  CHECK(e.joints_over == 2);
  CHECK(e.joint_seconds_over == Approx(0.3 + 0.1));
  CHECK(e.fastest_joint == "l_knee");
  CHECK(e.peak_rad_s == 6);
  CHECK(e.peak_at_s == Approx(0.5 + 0.6));
  // Within the limit: nothing over.
  const SpeedExcess none = speed_excess(robot, tr, 6.0);
  CHECK(none.joints_over == 0);
  CHECK(none.joint_seconds_over == 0);
}

TEST_CASE("The targets a retargeting missed, in words: the ZMP's only with the filter on and the feet not followed",
          "[retarget]") {
  RetargetRun run;
  run.mode = FootMode::planted, run.file.zmp.reached = true;
  CHECK(run.targets_missed(true).empty());
  run.file.zmp.reached = false;
  CHECK(run.targets_missed(true) == "ZMP");
  CHECK(run.targets_missed(false).empty());
  run.file.speed = SpeedExcess{}, run.file.feet = FeetOffTarget{};
  CHECK(run.targets_missed(true) == "ZMP");
  run.file.speed->joints_over = 2, run.file.feet->seconds_over = 0.1;
  CHECK(run.targets_missed(true) == "ZMP, joint speed, feet");
  run.mode = FootMode::follow;
  CHECK(run.targets_missed(true) == "joint speed, feet");
}
