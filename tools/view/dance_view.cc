#include "tools/view/dance_view.h"

#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "retarget/balance.h"
#include "retarget/mujoco_compat.h"
#include "tga/output.h"
#include "tga/tga.h"
#include "tools/app/job_run.h"

namespace ginga_view {

using tga::Vec3;

// ginga's own geoms, added to the scene while room is left.
struct Decor {
  mjvScene& scn;
  bool room() const { return scn.ngeom < scn.maxgeom; }
  void geom(int type, const double size[3], const double pos[3], const float rgba[4]) {
    if (!room()) return;
    mjv_initGeom(&scn.geoms[scn.ngeom++], type, size, pos, nullptr, rgba);
  }
  void sphere(const Vec3& p, double r, const float rgba[4]) {
    const double size[3] = {r, r, r};
    geom(mjGEOM_SPHERE, size, p.data(), rgba);
  }
  void disc(double x, double y, double r, const float rgba[4]) {
    const double size[3] = {r, r, 0.0015}, pos[3] = {x, y, 0.002};
    geom(mjGEOM_CYLINDER, size, pos, rgba);
  }
  void segment(const Vec3& a, const Vec3& b, double r, const float rgba[4]) {
    if (!room() || (a - b).norm() < 1e-6) return;
    mjvGeom* g = &scn.geoms[scn.ngeom++];
    const double size[3] = {r, r, r}, zero[3] = {0, 0, 0};
    mjv_initGeom(g, mjGEOM_CAPSULE, size, zero, nullptr, rgba);
    retarget::make_connector(g, mjGEOM_CAPSULE, r, a.data(), b.data());
  }
  // A polyline, closed or open (support polygon, a centroid path round the bar).
  void polyline(const std::vector<Vec3>& points, bool closed, double r, const float rgba[4]) {
    const size_t n = points.size() < 2 ? 0 : closed ? points.size() : points.size() - 1;
    for (size_t i = 0; i < n; ++i) segment(points[i], points[(i + 1) % points.size()], r, rgba);
  }
};

namespace {

// A closed Catmull-Rom curve through the points, `per` pieces between two:
// through every centroid, without the corners of a polygon.
std::vector<Vec3> smooth_loop(const std::vector<Vec3>& p, int per) {
  const size_t n = p.size();
  if (n < 3) return p;
  std::vector<Vec3> out;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 &p0 = p[(i + n - 1) % n], &p1 = p[i], &p2 = p[(i + 1) % n], &p3 = p[(i + 2) % n];
    for (int k = 0; k < per; ++k) {
      const double t = static_cast<double>(k) / per;
      out.push_back(0.5 * (2 * p1 + (p2 - p0) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                           (3 * p1 - p0 - 3 * p2 + p3) * t * t * t));
    }
  }
  return out;
}

std::shared_ptr<const mjModel> shared_model(retarget::ModelPtr m) {
  return {m.release(), [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); }};
}

double segment_sum(const std::array<double, tga::kTga20JointCount>& lengths) {
  double s = 0;
  for (double l : lengths) s += l;
  return s;
}

// The capture centred on the floor under its mean centroid and scaled
// (about that point) to the robot's size, so it stands beside the robot.
void fit_capture(tga::Recording& rec, double scale) {
  Vec3 mean = Vec3::Zero();
  double lowest = INFINITY;
  for (const Vec3& p : rec.positions)
    mean += p / static_cast<double>(rec.positions.size()), lowest = std::min(lowest, p.z());
  const Vec3 origin(mean.x(), mean.y(), lowest);
  for (Vec3& p : rec.positions) p = scale * (p - origin);
}

// A TGA-20 stick figure: bones as capsules, joints as spheres.
void stick_figure(Decor& decor, const std::vector<Vec3>& joints, const Vec3& offset, double bone_r,
                  const float rgba[4]) {
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const int p = tga::tga20_parent(j);
    if (p >= 0)
      decor.segment(joints[static_cast<size_t>(p)] + offset, joints[static_cast<size_t>(j)] + offset, bone_r, rgba);
    decor.sphere(joints[static_cast<size_t>(j)] + offset, 1.6 * bone_r, rgba);
  }
}

void class_colour(int c, int classes, float alpha, float rgba[4]) {
  // Hue round the bar: class 0 (the downbeat) red.
  const double h = 6.0 * c / std::max(1, classes);
  const int i = static_cast<int>(h) % 6;
  const float f = static_cast<float>(h - std::floor(h));
  const float v[6][3] = {{1, f, 0}, {1 - f, 1, 0}, {0, 1, f}, {0, 1 - f, 1}, {f, 0, 1}, {1, 0, 1 - f}};
  rgba[0] = 0.15f + 0.85f * v[i][0], rgba[1] = 0.15f + 0.85f * v[i][1], rgba[2] = 0.15f + 0.85f * v[i][2],
  rgba[3] = alpha;
}

Vec3 centroid_of(const std::vector<Vec3>& joints) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : joints) c += p / static_cast<double>(joints.size());
  return c;
}

// Where the TGA spheres and paths are drawn: round the synthesized
// figure's centroid, at the class of now (-1: before the first key-pose).
struct SphereFrame {
  Vec3 centroid;
  int now = -1;
  double clock = 0, bone = 0;
};

// The chosen joints of a cycle model: the sphere of the class of now only
// (the others would hide the figure on a real dance), and a smooth closed
// path through all the classes' centroids (the cycle closes on the downbeat).
int cycle_spheres(Decor& decor, const tga::TgaModel& model, const Overlays& ov, const SphereFrame& f) {
  const float cream[4] = {1, 0.95f, 0.6f, 0.8f};
  int drawn = 0;
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    if (!ov.sphere_joints[static_cast<size_t>(j)]) continue;
    std::vector<Vec3> path;
    const auto& cls = model.joints[static_cast<size_t>(j)].classes;
    for (int c = 0; c < static_cast<int>(cls.size()); ++c) {
      const tga::ClassSphere& sphere = cls[static_cast<size_t>(c)];
      if (!sphere.present()) continue;
      path.push_back(f.centroid + sphere.centroid);
      if (c != f.now || !ov.spheres) continue;
      float rgba[4];
      class_colour(c, model.classes(), 0.6f, rgba);
      decor.sphere(path.back(), std::max(sphere.radius, 0.5 * f.bone), rgba), ++drawn;
    }
    if (ov.centroid_paths) decor.polyline(smooth_loop(path, 6), true, 0.3 * f.bone, cream);
  }
  return drawn;
}

// The chosen joints of a choreography (its units are not in the show): the
// joint at the key-pose of now, and its path over the bar about it, both
// about the figure's centroid.
int choreography_spheres(Decor& decor, const DanceShow& show, const Overlays& ov, const SphereFrame& f) {
  const float cream[4] = {1, 0.95f, 0.6f, 0.8f};
  const auto& keys = show.trajectory.key_times;
  const int bar = std::max(1, show.trajectory.beats_per_bar) * std::max(1, show.robot_model->resolution);
  const int k = std::max(0, static_cast<int>(std::upper_bound(keys.begin(), keys.end(), f.clock) - keys.begin()) - 1);
  if (keys.empty()) return 0;
  const size_t first = static_cast<size_t>(k - k % bar),
               last = std::min(keys.size() - 1, first + static_cast<size_t>(bar));
  std::vector<Vec3> pose;
  std::array<std::vector<Vec3>, tga::kTga20JointCount> paths;
  for (double t = keys[first]; t <= keys[last] + 1e-9; t += 0.02) {
    tga::positions_at(show.synthesized, t, pose);
    const Vec3 c = centroid_of(pose);
    for (int j = 0; j < tga::kTga20JointCount; ++j)
      paths[static_cast<size_t>(j)].push_back(f.centroid + pose[static_cast<size_t>(j)] - c);
  }
  tga::positions_at(show.synthesized, keys[static_cast<size_t>(k)], pose);
  const Vec3 c = centroid_of(pose);
  int drawn = 0;
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    if (!ov.sphere_joints[static_cast<size_t>(j)]) continue;
    if (ov.centroid_paths) decor.polyline(paths[static_cast<size_t>(j)], false, 0.3 * f.bone, cream);
    if (!ov.spheres || f.now < 0) continue;
    float rgba[4];
    class_colour(f.now, show.robot_model->classes(), 0.6f, rgba);
    decor.sphere(f.centroid + pose[static_cast<size_t>(j)] - c, 2.5 * f.bone, rgba), ++drawn;
  }
  return drawn;
}

}  // namespace

Overlays::Overlays() {
  for (int j : {tga::kLeftWrist, tga::kRightWrist, tga::kLeftAnkle, tga::kRightAnkle})
    sphere_joints[static_cast<size_t>(j)] = true;
}

DanceSettings settings_of_job(const ginga_app::Job& job) {
  DanceSettings s;
  s.resolution = job.resolution;
  s.variability = job.variability;
  s.seed = job.seed;
  s.bpm = job.bpm;
  s.follow = job.mode == retarget::FootMode::follow;
  return s;
}

TypedRobot robot_typed_in(const std::string& name_or_path, const std::string& models_dir,
                          const std::string& scenes_dir) {
  TypedRobot t;
  try {
    t.choice = ginga_app::resolve_robot(name_or_path, models_dir, scenes_dir);
  } catch (const std::exception& e) {
    t.error = e.what();
    return t;
  }
  if (t.choice->map.empty()) {
    t.error = t.choice->robot + ": no TGA-20 landmark map found (ginga robot map " + t.choice->robot +
              " -o tga_map.yaml proposes one, beside the robot)";
    t.choice.reset();
  }
  return t;
}

ginga_app::Job apply_settings(const ginga_app::Job& job, const DanceSettings& s) {
  ginga_app::Job j = job;
  if (s.dance != DanceSettings::Dance::job) {
    j.reference = s.dance == DanceSettings::Dance::samba ? "samba" : "charleston";
    // A recording's beats go with it; music given for the dance stays.
    if (!j.recording.empty()) j.beats.clear();
    j.model.clear(), j.recording.clear();
  }
  j.resolution = s.resolution;
  j.variability = s.variability;
  j.seed = s.seed;
  j.bpm = s.bpm;
  j.mode = s.follow ? retarget::FootMode::follow : retarget::FootMode::planted;
  if (s.robot)
    j.robot = s.robot->robot, j.scene = s.robot->scene, j.map = s.robot->map;  // empty: the map beside the robot
  return j;
}

DanceShow show_of_job(const ginga_app::Job& job) {
  DanceShow s;
  s.title = job.path;
  s.scene_path = job.scene;
  s.scene = shared_model(ginga_app::load_scene(job));
  s.sim_options = ginga_app::options_of_job(job);
  const retarget::RetargetRequest q = ginga_app::request_of_job(job);
  retarget::RetargetRun run = retarget::retarget_dance(q);
  s.trajectory = std::move(run.file);
  if (s.scene->nq != s.trajectory.nq)
    throw tga::InputError(s.scene_path, 0, "the scene's robot is not the job's robot (nq differs)");
  if (run.robot_model) {
    s.robot_model = run.robot_model;
    s.choreography = run.choreography;
    s.synthesized = tga::interpolate_key_poses(run.keys, *run.robot_model, 100);
    // The capture's own bones: the model's it was analysed into (a cycle or a choreography).
    const double captured_size = q.model_data          ? segment_sum(q.model_data->segment_lengths)
                                 : q.choreography_data ? segment_sum(q.choreography_data->segment_lengths)
                                                       : 0;
    if (q.captured && captured_size > 0 && q.captured_beat_times.size() >= 2) {
      s.captured = *q.captured;
      fit_capture(s.captured, segment_sum(run.robot_model->segment_lengths) / captured_size);
      s.captured_beats = q.captured_beat_times;
    }
  }
  // A song's beats put the trajectory on the song's clock.
  if (!job.beats.empty() && job.recording.empty() && tga::is_audio_file(job.beats)) s.song = job.beats;
  return s;
}

DanceShow show_of_trajectory(const std::string& path, const std::string& scene_path) {
  DanceShow s;
  s.title = path;
  s.scene_path = scene_path;
  s.trajectory = sim::read_trajectory_json(path);
  s.scene = shared_model(retarget::load_model(scene_path));
  if (s.scene->nq != s.trajectory.nq)
    throw tga::InputError(scene_path, 0,
                          "the scene's robot has nq " + std::to_string(s.scene->nq) + ", the trajectory " +
                              std::to_string(s.trajectory.nq));
  s.sim_options.hardware = retarget::hardware_limits_beside(s.trajectory.robot_path, s.trajectory.map_path);
  return s;
}

BeatAt beat_at(const retarget::TrajectoryFile& tf, double t) {
  BeatAt b;
  const double clock = tf.trajectory.start_s + t;
  const auto it = std::upper_bound(tf.beat_times.begin(), tf.beat_times.end(), clock);
  b.beat = static_cast<int>(it - tf.beat_times.begin()) - 1;
  if (b.beat >= 0) {
    b.since_s = clock - tf.beat_times[static_cast<size_t>(b.beat)];
    b.downbeat = tf.beats_per_bar > 0 && b.beat % tf.beats_per_bar == 0;
  }
  return b;
}

void push_sample(std::deque<float>& q, double v, size_t samples) {
  q.push_back(static_cast<float>(std::isfinite(v) ? v : 0));
  while (q.size() > samples) q.pop_front();
}

void Readouts::add(const sim::ControlStep& s) {
  push_sample(cop_margin_mm, 1000 * s.cop_margin_m, kSamples);
  push_sample(torque_share, s.peak_torque_share, kSamples);
  push_sample(tracking_error_deg, s.max_tracking_error_rad * 180 / M_PI, kSamples);
}

Playback::Playback(const DanceShow& show, PlaybackMode mode)
    : show_(show), mode_(mode), d_(retarget::make_data(show.scene.get())) {
  const mjModel* m = show.scene.get();
  const int fj = retarget::free_joint_of(m);
  root_q_ = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  root_body_ = fj >= 0 ? m->jnt_bodyid[fj] : -1;
  if (show.recording_only() && mode == PlaybackMode::simulation)
    throw tga::InputError(show.title, 0, "a recording plays kinematically (no robot to simulate)");
  if (!show.recording_only()) lift_ = retarget::put_on_floor(m, d_.get(), show.trajectory.trajectory.qpos.data());
  if (mode == PlaybackMode::kinematic) {
    self_ = std::make_unique<sim::SelfCollision>(m);
    mju_copy(d_->qpos, show.trajectory.trajectory.qpos.data(), m->nq);
    standing_ = sim::standing_geoms(m, d_.get());
  }
  seek(0);
}

bool Playback::seek(double t, double budget_s) {
  const mjModel* m = show_.scene.get();
  const auto& tr = show_.trajectory.trajectory;
  t = std::clamp(t, 0.0, show_.duration_s());
  if (mode_ == PlaybackMode::kinematic) {
    const int f = std::clamp(static_cast<int>(std::lround(t * tr.rate_hz)), 0, tr.frames - 1);
    if (m->nq > 0) mju_copy(d_->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    if (m->nv > 0) mju_copy(d_->qvel, &tr.qvel[static_cast<size_t>(f * m->nv)], m->nv);
    if (root_q_ >= 0) d_->qpos[root_q_ + 2] += lift_;
    mj_forward(m, d_.get());
    self_->contacts(d_.get(), self_contacts_);
    std::vector<Eigen::Vector2d> corners;
    for (int g = 0; g < m->ngeom; ++g)
      if (standing_[static_cast<size_t>(g)] && retarget::geom_bottom_z(m, d_.get(), g) < 0.002)
        retarget::geom_footprint(m, d_.get(), g, corners);
    support_ = retarget::convex_hull(std::move(corners));
    t_ = t;
    return true;
  }
  // Simulation: the dance starts after the tracker's settling hold.
  if (!tracker_ || t < t_ - 1e-9) {
    tracker_ = std::make_unique<sim::Tracker>(m, show_.trajectory, show_.sim_options);
    fell_at_s_ = -1;
    readouts_ = Readouts{};
    perturbed_ = false;
  }
  const double settle = show_.sim_options.settle_s;
  const auto& th = show_.sim_options.thresholds;
  const auto start = std::chrono::steady_clock::now();
  bool reached = true, stepped_now = false;
  for (int n = 1; !tracker_->finished() && tracker_->time_s() <= t + settle; ++n) {
    if (n % 50 == 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > budget_s) {
      reached = false;
      break;
    }
    apply_perturbation();
    const sim::ControlStep& s = tracker_->step();
    stepped_now = true;
    const bool down = !s.healthy || s.root_height_share < th.min_root_height_share ||
                      s.torso_tilt_rad > th.max_torso_tilt_rad || !s.floor_bodies.empty();
    if (down && fell_at_s_ < 0) fell_at_s_ = std::max(0.0, s.t - settle);
  }
  if (stepped_now) {  // paused: no new sample
    readouts_.add(tracker_->step_state());
    self_contacts_ = tracker_->step_state().self_contacts;
    support_ = tracker_->step_state().support;
  }
  t_ = reached ? t : std::max(0.0, tracker_->time_s() - settle);
  return reached;
}

void Playback::apply_perturbation() {
  if (!pert_.active && !perturbed_) return;
  // xfrc_applied is an input mj_step reads; the tracker writes it only for
  // a scheduled push, which the viewer never sets.
  mjData* d = const_cast<mjData*>(tracker_->data());
  mju_zero(d->xfrc_applied, 6 * show_.scene->nbody);
  if (pert_.active) mjv_applyPerturbForce(show_.scene.get(), d, &pert_);
  perturbed_ = pert_.active != 0;
}

bool Playback::move_paused(const mjvPerturb& pert) {
  const mjModel* m = show_.scene.get();
  const int b = pert.select;
  if (mode_ != PlaybackMode::simulation || !pert.active || root_q_ < 0 || b <= 0 || b >= m->nbody) return false;
  // The reference of the body's inertial frame, as its body frame (as mjv_applyPerturbPose).
  mjtNum inv_pos[3], inv_quat[4], ref_pos[3], ref_quat[4];
  mju_negPose(inv_pos, inv_quat, m->body_ipos + 3 * b, m->body_iquat + 4 * b);
  mju_mulPose(ref_pos, ref_quat, pert.refpos, pert.refquat, inv_pos, inv_quat);
  // root' = ref * body^-1 * root: the whole robot carried with the body.
  mjData* d = const_cast<mjData*>(tracker_->data());  // the state the next control period starts from
  mjtNum body_pos[3], body_quat[4], rel_pos[3], rel_quat[4];
  mju_negPose(body_pos, body_quat, d->xpos + 3 * b, d->xquat + 4 * b);
  mjtNum* root = d->qpos + root_q_;
  mju_mulPose(rel_pos, rel_quat, body_pos, body_quat, root, root + 3);
  mju_mulPose(root, root + 3, ref_pos, ref_quat, rel_pos, rel_quat);
  mju_normalize4(root + 3);
  mj_forward(m, d);
  return true;
}

DanceRenderer::DanceRenderer(const mjModel* m, int max_geoms) : m_(m) {
  mjv_defaultCamera(&camera);
  mjv_defaultOption(&option);
  mjv_defaultScene(&scene);
  mjr_defaultContext(&context);
  mjv_makeScene(m, &scene, max_geoms);
  mjr_makeContext(m, &context, mjFONTSCALE_100);
}

DanceRenderer::~DanceRenderer() {
  mjv_freeScene(&scene);
  mjr_freeContext(&context);
}

void DanceRenderer::frame_camera(const DanceShow& show, const Playback& playback) {
  if (show.recording_only()) {
    // The whole of the recording's floor space in view, about its middle.
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (const Vec3& p : show.captured.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    // Tracking: the camera follows the dancer's centroid (render()), at a
    // distance that shows the figure, not the whole floor it travels over.
    camera.type = mjCAMERA_TRACKING;
    for (int i = 0; i < 3; ++i) camera.lookat[i] = 0.5 * (lo[i] + hi[i]);
    camera.distance = 3.0 * (hi.z() - lo.z());
    camera.elevation = -15;
    camera.azimuth = 150;
    return;
  }
  const int root = playback.root_body();
  camera.type = mjCAMERA_TRACKING;
  camera.trackbodyid = std::max(root, 0);
  const mjData* d = playback.data();
  camera.distance = root >= 0 ? 4.0 * d->subtree_com[3 * root + 2] : 2.0 * m_->stat.extent;
  // Looking at the robot from the first frame (tracking only eases towards it).
  if (root >= 0) mju_copy3(camera.lookat, d->subtree_com + 3 * root);
  // The stick figures stand beside the robot: step back to see all three.
  // (2x: the nearer figure also fits the window's scene, narrower than 16:9.)
  if (show.robot_model) camera.distance *= 2.0;
  camera.elevation = -15;
  camera.azimuth = 150;
}

namespace {

// Geoms of the given bodies tinted (self-collision red, the selection cyan).
void tint_bodies(const mjModel* m, mjvScene& scene, const std::set<int>& bodies, const float rgb[3], float emission) {
  for (int i = 0; i < scene.ngeom; ++i) {
    mjvGeom& g = scene.geoms[i];
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && bodies.count(m->geom_bodyid[g.objid]))
      g.rgba[0] = rgb[0], g.rgba[1] = rgb[1], g.rgba[2] = rgb[2], g.emission = emission;
  }
}

// The beat indicator: a border round the frame, yellow on a beat, red on a
// downbeat, for BeatAt::flash() after it.
void beat_border(const BeatAt& b, const mjrRect& v) {
  if (!b.flash()) return;
  const int w = std::max(4, v.height / 90);
  const float g = b.downbeat ? 0.15f : 0.9f, bl = b.downbeat ? 0.15f : 0.1f;
  for (const mjrRect r : {mjrRect{v.left, v.bottom, v.width, w}, mjrRect{v.left, v.bottom + v.height - w, v.width, w},
                          mjrRect{v.left, v.bottom, w, v.height}, mjrRect{v.left + v.width - w, v.bottom, w, v.height}})
    mjr_rectangle(r, 1, g, bl, 1);
}

}  // namespace

int DanceRenderer::figures(Decor& decor, const DanceShow& show, const Playback& playback, const Overlays& ov) const {
  const double clock = show.trajectory.trajectory.start_s + playback.time_s();
  std::vector<Vec3> joints;
  if (show.recording_only()) {  // the recording itself, on its own clock
    const float orange[4] = {0.95f, 0.55f, 0.15f, 1};
    tga::positions_at(show.captured, clock, joints);
    stick_figure(decor, joints, Vec3::Zero(), 0.012, orange);
    return 0;
  }
  if (!show.robot_model || show.synthesized.positions.empty()) return 0;
  // Beside the robot's start: the synthesis (with its TGA spheres) at +y,
  // the capture at -y.
  const double spacing = 2.2 * show.robot_model->centroid_height;
  const auto& q0 = show.trajectory.trajectory.qpos;
  const int fj = retarget::free_joint_of(m_);
  const Vec3 base =
      fj >= 0 ? Vec3(q0[static_cast<size_t>(m_->jnt_qposadr[fj])], q0[static_cast<size_t>(m_->jnt_qposadr[fj]) + 1], 0)
              : Vec3::Zero();
  tga::positions_at(show.synthesized, clock, joints);
  const Vec3 synth_at = base + Vec3(0, spacing, 0);
  const double bone = 0.01 * show.robot_model->centroid_height;
  if (ov.stick_figures) {
    const float blue[4] = {0.25f, 0.45f, 0.95f, 1};
    stick_figure(decor, joints, synth_at, bone, blue);
  }
  int drawn = 0;
  if (ov.spheres || ov.centroid_paths) {
    // The class of now: the last grid point (key-pose) passed.
    const int W = show.robot_model->classes();
    const auto& keys = show.trajectory.key_times;
    const int k = static_cast<int>(std::upper_bound(keys.begin(), keys.end(), clock) - keys.begin()) - 1;
    const SphereFrame f{synth_at + centroid_of(joints), W > 0 && k >= 0 ? k % W : -1, clock, bone};
    drawn =
        show.choreography ? choreography_spheres(decor, show, ov, f) : cycle_spheres(decor, *show.robot_model, ov, f);
  }
  if (ov.stick_figures && !show.captured.positions.empty()) {
    const double captured_clock = tga::same_metrical_position(clock, show.trajectory.beat_times, show.captured_beats,
                                                              std::max(1, show.trajectory.beats_per_bar));
    tga::positions_at(show.captured, captured_clock, joints);
    const float orange[4] = {0.95f, 0.55f, 0.15f, 1};
    stick_figure(decor, joints, base - Vec3(0, spacing, 0), bone, orange);
  }
  return drawn;
}

void DanceRenderer::follow_dancer(const DanceShow& show, const Playback& playback) {
  const mjData* d = playback.data();
  const int root = playback.root_body();
  if (show.recording_only()) {
    std::vector<Vec3> joints;
    tga::positions_at(show.captured, show.trajectory.trajectory.start_s + playback.time_s(), joints);
    const Vec3 c = centroid_of(joints);
    std::copy_n(c.data(), 3, dancer);
    if (camera.type == mjCAMERA_TRACKING) std::copy_n(c.data(), 3, camera.lookat);
  } else if (root >= 0) {
    mju_copy3(dancer, d->subtree_com + 3 * root);
  }
}

void DanceRenderer::balance_marks(Decor& decor, const Playback& playback, const Overlays& ov) const {
  const mjData* d = playback.data();
  const int root = playback.root_body();
  const double height = root >= 0 ? d->subtree_com[3 * root + 2] : 0.5;
  if (ov.com && root >= 0) {
    const float red[4] = {0.9f, 0.1f, 0.1f, 1};
    decor.disc(d->subtree_com[3 * root], d->subtree_com[3 * root + 1], 0.04 * height, red);
  }
  if (ov.support) {
    const float green[4] = {0.1f, 0.8f, 0.2f, 1};
    std::vector<Vec3> polygon;
    for (const auto& p : playback.support()) polygon.emplace_back(p.x(), p.y(), 0.002);
    decor.polyline(polygon, true, 0.003, green);
  }
  const sim::ControlStep* s = playback.control_step();
  if (s && ov.cop && s->normal_force > 0) {
    const float yellow[4] = {1, 0.85f, 0.1f, 1};
    decor.disc(s->cop.x(), s->cop.y(), 0.025 * height, yellow);
  }
}

void DanceRenderer::render(const DanceShow& show, Playback& playback, const Overlays& ov, const mjrRect& viewport,
                           const std::string& status, const mjvPerturb* pert) {
  mjData* dm = const_cast<mjData*>(playback.data());  // mjv_updateScene reads it only
  option.flags[mjVIS_CONTACTPOINT] = ov.contact_forces;
  option.flags[mjVIS_CONTACTFORCE] = ov.contact_forces;
  follow_dancer(show, playback);
  // A recording has no body to track: its camera follows the figure (above), drawn free.
  mjvCamera free = camera;
  free.type = mjCAMERA_FREE;
  mjv_updateScene(m_, dm, &option, pert, show.recording_only() ? &free : &camera, mjCAT_ALL, &scene);
  if (ov.self_collision && !playback.self_contacts().empty()) {
    std::set<int> bodies;
    for (const auto& c : playback.self_contacts()) bodies.insert(c.body1), bodies.insert(c.body2);
    const float red[3] = {1, 0.1f, 0.1f};
    tint_bodies(m_, scene, bodies, red, 0.4f);
  }
  if (pert && pert->select > 0) {
    const float cyan[3] = {0.1f, 0.9f, 0.9f};
    tint_bodies(m_, scene, {pert->select}, cyan, 0.5f);
  }
  Decor decor{scene};
  balance_marks(decor, playback, ov);
  spheres_drawn = figures(decor, show, playback, ov);
  mjr_render(viewport, &scene, &context);
  beat_border(beat_at(show.trajectory, playback.time_s()), viewport);
  mjr_overlay(mjFONT_BIG, mjGRID_TOPLEFT, viewport, status.c_str(), nullptr, &context);
  if (const sim::ControlStep* s = playback.control_step()) {
    char readout[200];
    std::snprintf(readout, sizeof readout, "CoP margin %.1f mm   peak torque %.0f %%   tracking %.1f deg%s",
                  1000 * s->cop_margin_m, 100 * s->peak_torque_share, s->max_tracking_error_rad * 180 / M_PI,
                  playback.fell() ? "   FELL" : "");
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, readout, nullptr, &context);
  }
}

std::vector<unsigned char> DanceRenderer::read_rgb(const mjrRect& v) {
  std::vector<unsigned char> up(static_cast<size_t>(v.width * v.height * 3)), out(up.size());
  mjr_readPixels(up.data(), nullptr, v, &context);
  const size_t row = static_cast<size_t>(v.width * 3);
  for (int y = 0; y < v.height; ++y)
    std::copy_n(&up[static_cast<size_t>(v.height - 1 - y) * row], row, &out[static_cast<size_t>(y) * row]);
  return out;
}

std::string status_line(const DanceShow& show, const Playback& playback) {
  const BeatAt b = beat_at(show.trajectory, playback.time_s());
  char status[200];
  std::snprintf(status, sizeof status, "%s  t %.2f / %.2f s  beat %d  %s",
                b.flash() ? (b.downbeat ? "[ DOWNBEAT ]" : "[ BEAT ]") : "            ", playback.time_s(),
                show.duration_s(), b.beat + 1,
                playback.mode() == PlaybackMode::simulation ? "simulation" : "kinematic");
  return status;
}

void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int w, int h) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  unsigned char* px = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  cairo_surface_flush(s);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* src = &rgb[static_cast<size_t>((y * w + x) * 3)];
      uint32_t* dst = reinterpret_cast<uint32_t*>(px + y * stride) + x;
      *dst = (uint32_t{src[0]} << 16) | (uint32_t{src[1]} << 8) | src[2];
    }
  cairo_surface_mark_dirty(s);
  // The output policy's temporary: held while written, cleaned after a kill.
  tga::TemporaryOutput tmp(path, ".png");
  const cairo_status_t st = cairo_surface_write_to_png(s, tmp.name().c_str());
  cairo_surface_destroy(s);
  if (st != CAIRO_STATUS_SUCCESS)
    throw tga::InputError(path, 0, std::string("cannot write the PNG: ") + cairo_status_to_string(st));
  tmp.commit();
}

}  // namespace ginga_view
