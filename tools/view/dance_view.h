// What ginga view and ginga render show: a dance on its robot (kinematic
// replay or PD tracking in MuJoCo), drawn with mjv/mjr and ginga's
// overlays (support polygon, centre of pressure, self-collision, TGA
// spheres and centroid paths, stick figures of the captured and the
// synthesized dance). Needs a current OpenGL context for DanceRenderer only.
#pragma once
#include <array>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "retarget/pipeline.h"
#include "sim/tracker.h"
#include "tga/analysis.h"
#include "tools/app/job.h"
#include "tools/app/robot_choice.h"

namespace ginga_view {

// The dance to show, immutable once built.
struct DanceShow {
  std::string title;  // the input file
  std::string scene_path;
  std::shared_ptr<const mjModel> scene;
  retarget::TrajectoryFile trajectory;
  sim::SimOptions sim_options;  // the job's physics and gains, as ginga check
  // Synthesis only (empty otherwise): the TGA model on the robot's
  // segments, and TGA-20 stick figures of the synthesized dance (on the
  // trajectory's clock) and of the capture it was analysed from (on its own
  // beats, `captured_beats`).
  std::optional<tga::TgaModel> robot_model;
  tga::Recording synthesized, captured;  // the capture centred and scaled to the robot's size
  std::vector<double> captured_beats;
  bool choreography =
      false;  // robot_model is a choreography's unit 0 (tga::cycle_view): its spheres are not the dance's
  // The song (empty: none) and the song time of the beats' clock zero (0
  // when the beats came from the song): dance time t is heard at song time
  // song_offset_s + trajectory.start_s + t.
  std::string song;
  double song_offset_s = 0;
  double duration_s() const { return (trajectory.trajectory.frames - 1) / trajectory.trajectory.rate_hz; }
  double song_time(double t) const { return song_offset_s + trajectory.trajectory.start_s + t; }
  // A recording shown as it is: a floor, no robot (nq 0), the TGA-20 stick
  // figure in `captured` on the trajectory's clock.
  bool recording_only() const { return trajectory.nq == 0; }
};

// The robots offered: ginga_app::available_robots (models/ with a map).
using ginga_app::RobotChoice;

// The viewer's live dance controls, applied to a job: the job's own dance
// or a built-in reference dancer, resolution (1/2/4/8), variability and
// its seed, tempo (0: the dance's own), robot, feet planted or following.
struct DanceSettings {
  enum class Dance { job, samba, charleston } dance = Dance::job;
  int resolution = 4;
  bool variability = false;
  uint64_t seed = 1;
  double bpm = 0;
  std::optional<RobotChoice> robot;  // none: the job's
  bool follow = false;
};
DanceSettings settings_of_job(const ginga_app::Job& job);
// A robot typed into the dance panel (a name, a folder or an MJCF file),
// resolved as ginga dance --robot resolves it (ginga_app::resolve_robot):
// the choice, or why not (a robot without a landmark map is refused,
// naming how to make one).
struct TypedRobot {
  std::optional<RobotChoice> choice;
  std::string error;
};
TypedRobot robot_typed_in(const std::string& name_or_path, const std::string& models_dir,
                          const std::string& scenes_dir);
ginga_app::Job apply_settings(const ginga_app::Job& job, const DanceSettings& settings);

// A job, retargeted here (seconds of work), with its scene; a job whose
// beats are a song keeps it as its song. A trajectory file with the scene
// holding its robot.
DanceShow show_of_job(const ginga_app::Job& job);
DanceShow show_of_trajectory(const std::string& trajectory_path, const std::string& scene_path);
// A trajectory's beat and the time since it (s), at dance time t; beat -1
// before the first.
struct BeatAt {
  int beat = -1;
  double since_s = INFINITY;
  bool downbeat = false;
  bool flash() const { return since_s < 0.12; }  // the indicator lights this long after a beat
};
BeatAt beat_at(const retarget::TrajectoryFile& trajectory, double t);

enum class PlaybackMode { kinematic, simulation };

// A sample appended to a plot's history, the oldest dropped past `samples`
// (a non-finite value as 0).
void push_sample(std::deque<float>& history, double value, size_t samples);

// Live readouts (simulation), one sample per displayed frame.
struct Readouts {
  static constexpr size_t kSamples = 300;
  std::deque<float> cop_margin_mm, torque_share, tracking_error_deg;
  void add(const sim::ControlStep& s);
};

// The state of the show at a dance time: the reference pose (kinematic) or
// the PD-tracked robot (simulation, stepped forward from the start; seeking
// back restarts it).
class Playback {
 public:
  Playback(const DanceShow& show, PlaybackMode mode);
  // Simulation stops after budget_s of wall time (the window stays live):
  // false when t is not reached yet, time_s() then says how far it got.
  bool seek(double t, double budget_s = INFINITY);
  double time_s() const { return t_; }
  PlaybackMode mode() const { return mode_; }
  const mjData* data() const { return mode_ == PlaybackMode::simulation ? tracker_->data() : d_.get(); }
  // Simulation: the last control period (nullptr before the first).
  const sim::ControlStep* control_step() const {
    return tracker_ && tracker_->time_s() > 0 ? &tracker_->step_state() : nullptr;
  }
  bool fell() const { return fell_at_s_ >= 0; }
  double fell_at_s() const { return fell_at_s_; }
  const std::vector<sim::SelfCollision::Contact>& self_contacts() const { return self_contacts_; }
  // The support polygon: the soles in contact (simulation), or the feet's
  // soles within 2 mm of the floor (kinematic).
  const std::vector<Eigen::Vector2d>& support() const { return support_; }
  const Readouts& readouts() const { return readouts_; }
  int root_body() const { return root_body_; }
  // Simulation: a mouse perturbation (mjv_applyPerturbForce on the selected
  // body before every control period) until pert.active is 0.
  void perturb(const mjvPerturb& pert) { pert_ = pert; }
  // Simulation, paused (as simulate moves a floating body while paused): the
  // robot moved rigidly through its free joint so that the selected body
  // takes the perturbation's reference pose (pert.refpos, refquat: a push
  // moves it, a twist turns it about its centre of mass); the physics stays
  // frozen until the dance plays on from there. False when nothing moved
  // (kinematic mode, no free joint, no active perturbation).
  bool move_paused(const mjvPerturb& pert);

 private:
  void apply_perturbation();
  const DanceShow& show_;
  PlaybackMode mode_;
  retarget::DataPtr d_;
  std::unique_ptr<sim::Tracker> tracker_;
  std::unique_ptr<sim::SelfCollision> self_;
  std::vector<sim::SelfCollision::Contact> self_contacts_;
  std::vector<Eigen::Vector2d> support_;
  std::vector<char> standing_;  // kinematic: the geoms the robot stands on
  Readouts readouts_;
  double t_ = -1, lift_ = 0, fell_at_s_ = -1;
  int root_q_ = -1, root_body_ = -1;
  mjvPerturb pert_{};
  bool perturbed_ = false;  // forces were applied: cleared once after release
};

struct Overlays {
  bool com = true, support = true, cop = true, contact_forces = false, self_collision = true;
  bool stick_figures = true, spheres = true, centroid_paths = true;
  std::array<bool, tga::kTga20JointCount> sphere_joints{};  // whose TGA spheres and paths
  Overlays();                                               // wrists and ankles
};

struct Decor;  // ginga's geoms added to an mjvScene

// mjv scene + mjr context for one model (make a new one when the robot
// changes); a GL context must be current.
class DanceRenderer {
 public:
  explicit DanceRenderer(const mjModel* m, int max_geoms = 6000);
  ~DanceRenderer();
  DanceRenderer(const DanceRenderer&) = delete;
  DanceRenderer& operator=(const DanceRenderer&) = delete;
  // Frames the camera on the robot (tracking its root), four COM heights
  // away; a recording's on its figure (following its centroid).
  void frame_camera(const DanceShow& show, const Playback& playback);
  // pert: the selected body (tinted) and a perturbation in progress (drawn).
  void render(const DanceShow& show, Playback& playback, const Overlays& overlays, const mjrRect& viewport,
              const std::string& status, const mjvPerturb* pert = nullptr);
  // RGB, rows top-down.
  std::vector<unsigned char> read_rgb(const mjrRect& viewport);
  mjvCamera camera;
  mjvOption option;
  mjvScene scene;
  mjrContext context;
  // The dancer's centroid (a recording's figure; a robot's centre of mass),
  // which a tracking camera keeps in the middle.
  double dancer[3] = {0, 0, 0};
  int spheres_drawn = 0;  // TGA spheres in the last frame: one per chosen joint (the class of now)

 private:
  void follow_dancer(const DanceShow& show, const Playback& playback);
  void balance_marks(Decor& decor, const Playback& playback, const Overlays& overlays) const;
  // The TGA spheres drawn.
  int figures(Decor& decor, const DanceShow& show, const Playback& playback, const Overlays& overlays) const;
  const mjModel* m_;
};

// The status line burnt into frames: beat indicator, time, mode.
std::string status_line(const DanceShow& show, const Playback& playback);

// PNG from top-down RGB rows (cairo), written atomically.
void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height);

}  // namespace ginga_view
