// One simulated run, a control period at a time: the PD tracker the
// hardware runs, stepping the scene along a trajectory, and what each
// period leaves (support polygon, centre of pressure, contacts, torque,
// tracking). ginga check folds the periods into its checks; the viewer
// draws them live. The scene (mjModel) is shared; the tracker owns its mjData.
#pragma once
#include <Eigen/Core>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "retarget/actuator.h"
#include "retarget/robot.h"
#include "sim/sim.h"

namespace sim {

// Self-collision seen even where the scene switches it off: a detection
// copy of the model with every robot geom colliding (excludes and the
// parent-child filter kept, the floor off), used only when the scene's own
// contacts would miss a robot pair. Pairs touching in the rest and stand
// poses are designed overlaps: listed, never reported.
class SelfCollision {
 public:
  struct Contact {
    int body1 = 0, body2 = 0;  // body1 < body2
    double depth_m = 0;
  };
  explicit SelfCollision(const mjModel* scene);
  bool uses_detection_copy() const { return detect_ != nullptr; }
  // Contacts between robot bodies in the state d (positions computed on the
  // scene: after mj_step or mj_fwdPosition), designed overlaps left out.
  void contacts(const mjData* d, std::vector<Contact>& out);
  std::string designed_list() const;

 private:
  std::pair<int, int> pair_of(const mjContact& con) const;
  const mjModel* m_;
  retarget::ModelPtr detect_;
  retarget::DataPtr data_;
  std::set<std::pair<int, int>> designed_;
};

// qpos and qvel finite.
bool finite_state(const mjModel* m, const mjData* d);

// The floor-colliding geoms of the bodies whose lowest point is within 5 mm
// of the lowest one in the state d: what the robot stands on (its feet),
// whatever their names.
std::vector<char> standing_geoms(const mjModel* m, mjData* d);

// What one control period left (the state after its physics steps).
struct ControlStep {
  double t = 0;          // control time, the settling hold included
  bool dancing = false;  // past the settling hold
  bool healthy = true;   // finite state, no MuJoCo bad-qpos/qvel/qacc/ctrl warning
  double root_height_share = 1, torso_tilt_rad = 0;
  std::vector<Eigen::Vector2d> support;  // convex hull of the soles in contact
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), cop = Eigen::Vector2d::Zero();
  double normal_force = 0;                                    // the CoP is defined when > 0
  double com_margin_m = -INFINITY, cop_margin_m = -INFINITY;  // inside the support: positive
  std::map<int, int> foot_contacts;                           // foot body -> floor contacts
  std::vector<int> floor_bodies;                              // other robot bodies touching the floor
  double max_penetration_m = 0;
  std::vector<SelfCollision::Contact> self_contacts;
  // Per actuator: the reference and the joint before the step, and
  // |actuator force| / its torque limit after it.
  std::vector<double> q_ref, q, torque_share;
  std::vector<double> joint_torque_nm, joint_speed;                  // per actuator, at the joint, after the step
  double base_position_error_m = 0, base_orientation_error_rad = 0;  // against the reference's base
  double peak_torque_share = 0, max_tracking_error_rad = 0;
};

class Tracker {
 public:
  // Starts on the trajectory's first pose, the lowest robot geom on the
  // floor, at rest. Throws tga::InputError if the scene's robot differs.
  // The scene and the trajectory must outlive the tracker.
  Tracker(const mjModel* scene, const retarget::TrajectoryFile& trajectory, const SimOptions& options);
  // One control period: PD (+ feed-forward) control from the current state,
  // then the physics steps, then the measurements.
  const ControlStep& step();
  bool finished() const { return t_ > total_s_ + 1e-9 || !last_.healthy; }
  double time_s() const { return t_; }  // of the next period
  double total_s() const { return total_s_; }
  double control_dt() const { return control_dt_; }
  int root_body() const { return root_; }
  const mjData* data() const { return d_.get(); }
  const std::vector<PdGain>& gains() const { return gains_; }
  const std::vector<char>& standing() const { return foot_; }
  const SelfCollision& self_collision() const { return self_; }
  bool feedforward() const { return feedforward_; }
  double floor_lift() const { return lift_; }  // added to the reference's base height
  const std::vector<double>& torque_limits_nm() const { return torque_limit_; }
  // Where a foot's sole is on the floor now: a point fixed in the foot, on
  // its sole plane under its floor-colliding geoms (from the start pose).
  // A foot rocking on its edge moves it only to second order, unlike the
  // ankle-high body origin; a sliding foot moves it as much.
  Eigen::Vector2d sole_point(int body) const;
  const ControlStep& step_state() const { return last_; }  // the last period's

 private:
  void place_soles();
  void measure_base(const double* qref, ControlStep& s) const;
  void command(int frame, ControlStep& s, double* ctrl);
  void command_with_latency(int frame, ControlStep& s);
  void push(double t);
  const mjModel* m_;
  const retarget::TrajectoryFile& tf_;
  SimOptions opt_;
  retarget::DataPtr d_;
  int root_ = -1, root_q_ = -1, steps_per_control_ = 1;
  double control_dt_ = 0, total_s_ = 0, start_height_ = 0, t_ = 0, lift_ = 0;
  bool feedforward_ = false;
  std::vector<char> foot_;
  SelfCollision self_;
  std::vector<PdGain> gains_;
  std::vector<retarget::ActuatorModel> actuators_;
  int latency_ = 0;
  std::vector<double> in_flight_;  // latency + 1 commands (nu each), a ring
  long period_ = 0;                // control periods commanded so far
  std::mt19937_64 rng_;            // sensor noise, seeded by the disturbance
  std::normal_distribution<double> noise_;
  std::vector<double> torque_limit_;  // per actuator, at the joint (N m)
  std::vector<Eigen::Vector2d> corners_;
  std::vector<char> footprinted_;        // per geom: its footprint is in corners_ this period
  std::map<int, Eigen::Vector3d> sole_;  // foot body -> its sole point in the body's frame
  ControlStep last_;
};

}  // namespace sim
