// Retargeting a TGA dance model onto a robot (docs/method.md s.7, paper 4.5):
// the model rescaled to the robot's segment lengths, every key-pose solved
// for the robot's joints (balance-aware), and a joint-space trajectory on
// the music grid.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "retarget/floor.h"
#include "retarget/ik.h"
#include "retarget/steps.h"
#include "tga/enum_names.h"
#include "tga/synthesis.h"

namespace retarget {

// Walks every chain from the anchors and rescales each centroid offset (from
// the parent's centroid) and each radius by robot / source segment length.
tga::TgaModel rescale_model(const tga::TgaModel& model, const Morphology& robot);

// planted: feet flat and fixed, balance kept; follow: the feet follow the
// dance; stepping: the dancer's steps (steps.h) danced, feet flat on the
// floor in each stance, balance kept.
enum class FootMode { planted, follow, stepping };
// Its names in job files, options and trajectories.
inline constexpr tga::EnumNames<FootMode, 3> kFootModeNames{
    {{{FootMode::planted, "planted"}, {FootMode::follow, "follow"}, {FootMode::stepping, "stepping"}}}};

struct RetargetOptions {
  FootMode mode = FootMode::planted;
  // COM ground projection at least this share of the support polygon's
  // inner radius (its centre's distance to the nearest edge) inside.
  double com_margin_share = 0.5;
  int balance_iterations = 6;
  // Self-intersection: passes that push a touching limb's landmarks apart
  // (by this clearance) and solve again.
  int avoidance_passes = 3;
  double clearance_m = 0.01;
  // Pelvis tilt (from upright) at most this; beyond it the pelvis is held
  // at the bound by two points on it and the pose solved again.
  double max_pelvis_tilt_rad = 0.35;
  // Pelvis height below the stand pose, in leg lengths (thigh + shin).
  double min_pelvis_drop = 0.03, max_pelvis_drop = 0.35;
  IkOptions ik = [] {
    IkOptions o;
    o.restarts = 0;      // each pose starts from the last: restarts would jump between IK branches
    o.tolerance = 1e-5;  // rad; micrometres at the hands
    o.cost_tolerance = 1e-5;
    return o;
  }();
};

struct RobotKeyPose {
  double time = 0;
  std::vector<double> qpos;
  std::array<double, tga::kTga20JointCount> residual_m{};
  double com_margin_m = NAN;  // signed distance of the COM projection to the stand polygon's edge (planted only)
  int self_contacts = 0;      // robot geoms still touching each other after the avoidance passes
  double pelvis_tilt_rad = 0;
};

// One foot's sole in the stand pose: the bodies of its ankle and toe
// landmarks and the convex hull (x, y) of the bottom of their geoms.
struct FootSole {
  std::vector<int> bodies;
  std::vector<Eigen::Vector2d> hull;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // mean of the hull's corners
};
std::array<FootSole, 2> foot_soles(const RobotModel& robot);  // left, right
// Support polygon of both feet in the stand pose: the hull of both soles.
std::vector<Eigen::Vector2d> stand_support_polygon(const RobotModel& robot);
// Convex hull of points in the plane, counter-clockwise (fewer than 3
// points come back as they are).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);
// Signed distance of p to the polygon's boundary: positive inside.
double polygon_margin(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);
// The margin of the mean of the hull's corners: how far inside a point
// can be (the inner radius, for the rectangles feet make).
double polygon_inner_radius(const std::vector<Eigen::Vector2d>& hull);
// A polygon's centre: the mean of its corners (a sole's, FootSole::centre).
Eigen::Vector2d polygon_centre(const std::vector<Eigen::Vector2d>& corners);

// Every frame of a TGA-20 recording as a key-pose (frame-by-frame
// retargeting, to compare with the TGA model's): centroid-relative, each
// bone rescaled to the robot's segment length along the chains, the
// centroid's sway relative to the recording's mean. Frames at rate_hz.
tga::KeyPoses key_poses_of_recording(const tga::Recording& tga20, const Morphology& robot, double rate_hz);

// Key-poses of a model already rescaled to the robot. Stepping mode needs
// the dance's steps (dance_steps): the feet where they put them, the
// pelvis carried by the dance's travel.
std::vector<RobotKeyPose> retarget_key_poses(const RobotModel& robot, const tga::KeyPoses& keys,
                                             const RetargetOptions& options, const ContactSchedule* steps = nullptr);

// The dance's steps onto the robot: the scaled dancer's ankles and toes
// over the key-poses (in the robot's axes, as the IK targets are), the
// robot's feet where it stands first; thresholds scaled to the robot's leg,
// the minimum stance half a beat of beat_s, the longest swing 1.6 beats.
ContactSchedule dance_steps(const RobotModel& robot, const tga::KeyPoses& keys, double beat_s);
// Those thresholds (dance_steps' StepOptions): the robot's stand, its leg's
// scale, the beat's, and the feet turned from each other by at most half
// the room the hips leave the pelvis (hips_yaw_room).
StepOptions step_options(const RobotModel& robot, double beat_s);
// How high a swing lifts the foot: a few cm for a human-sized leg.
double step_lift_m(const Morphology& robot);
// Each foot's pose at every frame of a trajectory (left, right): the
// schedule's, faded over fade_s with fade_in_out's weights step by step (a
// stance's footprint by the weight at its landing or lift-off, a swing's
// lift by the weight at its middle): a foot on the floor never slides.
using FootTrack = std::vector<std::array<FootPose, 2>>;
struct JointTrajectory;
FootTrack foot_track(const ContactSchedule& steps, const JointTrajectory& trajectory, double lift_m, double fade_s);
// planted_feet's targets carried onto the feet's poses: each foot's points
// turned by its yaw about its stand ankle, moved to its footprint, lifted.
std::vector<PointTarget> feet_at(const RobotModel& robot, const std::vector<PointTarget>& planted,
                                 const std::array<FootPose, 2>& poses);

// Joint trajectory at rate_hz through the key-poses: natural cubic splines
// per qpos coordinate (quaternions sign-aligned and renormalised), qvel and
// qacc by finite differences in MuJoCo's velocity space.
struct JointTrajectory {
  double rate_hz = 500;
  double start_s = 0;
  int frames = 0;
  std::vector<double> qpos, qvel, qacc;  // frames * nq, frames * nv, frames * nv
  std::vector<double> tau_ff;            // frames * nu, actuator order (feedforward_torques); empty if not computed
  std::vector<std::string> scaled;       // joints whose amplitude was scaled to meet velocity limits
};
// qpos rows (one per knot) splined per coordinate (natural cubic) and
// sampled at increasing times: quaternions sign-aligned along the knots
// first and renormalised after. One row per time.
Eigen::MatrixXd spline_qpos(const mjModel* m, const std::vector<double>& knots, Eigen::MatrixXd rows,
                            const std::vector<double>& times);

// qpos rows scaled about their mean pose by a gain per row (hinge and slide
// offsets, the root's position; quaternions nlerped towards their mean).
// `held`: qpos addresses left as they are.
void scale_about_mean(const mjModel* m, Eigen::MatrixXd& rows, const Eigen::VectorXd& gain,
                      const std::vector<int>& held = {});

// qpos addresses of the hinges and slides on the head's and the arms'
// chains (ascending; a ball joint there is the body's): light ends, and
// most of what a dance looks like. Stepping, the balance ladder leaves
// them at the amplitude asked and the torque limit gives them their own
// gain (arms_and_head_apart, docs/method.md s.7).
std::vector<int> arm_and_head_qpos(const Morphology& robot);

// The key-poses splined at rate_hz, eased into the joint ranges, scaled by
// `amplitude` about the mean pose, then each hinge too fast slowed where it
// is too fast (limit_velocity), timing kept.
JointTrajectory joint_trajectory(const mjModel* m, const Morphology& robot, const std::vector<RobotKeyPose>& keys,
                                 double rate_hz, double velocity_limit_rad_s, double amplitude = 1);

// The written trajectory's hinges against the speed joint_trajectory keeps
// the dance under: the legs' re-solve onto the feet (plant_feet) and the
// balance filter move them after it, stepping most (docs/method.md s.7,
// Joint speed). The fastest hinge (empty: none moved) and how long the
// hinges spend over; times on the trajectory's clock (start_s at its first
// frame).
struct SpeedExcess {
  double limit_rad_s = 0;
  std::string fastest_joint;
  double peak_rad_s = 0, peak_at_s = 0;
  double joint_seconds_over = 0;  // summed over the hinges
  int joints_over = 0;
  bool reached() const { return joints_over == 0; }  // the target: no hinge over the limit
};
SpeedExcess speed_excess(const Morphology& robot, const JointTrajectory& trajectory, double limit_rad_s);

// The motion faded in from rest at the first pose and out to rest at the
// last over `seconds` each (quintic smooth step on the offset from that
// pose: position, velocity and acceleration continuous, zero velocity and
// acceleration at both ends), timing kept; then qvel and qacc recomputed.
// A robot cannot go from standing still to full speed in one control tick.
void fade_in_out(const mjModel* m, JointTrajectory& trajectory, double seconds);

// qvel and qacc of a trajectory from its qpos (central differences).
void fill_derivatives(const mjModel* m, JointTrajectory& trajectory);

// Planted mode between the key-poses: the legs re-solved so both feet stay
// where they stand (ankle, toe and a point on the foot's side: position and
// orientation), then qvel and qacc recomputed. Solved at 50 Hz and splined
// between; an interval where a foot drifts over 0.2 mm is halved until it
// does not, so the cost follows the dance's length, not the control rate.
// With a foot track (stepping) the feet are solved onto its poses per frame,
// the pelvis first lowered where a leg would reach its foot's target with
// the knee straighter than 0.4 rad (docs/method.md (21h)): near straight
// the knee's solve jumps with every millimetre and stops at its range end.
void plant_feet(const RobotModel& robot, JointTrajectory& trajectory, const FootTrack* track = nullptr);

// How far the trajectory's stance feet (planted: both, always) are from
// plant_feet's targets (their points: position and orientation), every
// frame: where a leg meets a joint's range end or its full reach the solve
// leaves its foot off, tilted or sliding on the floor. Times on the
// trajectory's clock.
struct FeetOffTarget {
  double tolerance_m = 0;
  double worst_m = 0, worst_at_s = 0;
  double seconds_over = 0;                            // frames with a stance foot off by more than the tolerance
  bool reached() const { return seconds_over == 0; }  // the target: no frame over
};
FeetOffTarget feet_off_target(const RobotModel& robot, const JointTrajectory& trajectory, const FootTrack* track,
                              double tolerance_m);

// The limbs' joints found from the kinematic tree, not from names: those on
// the tree's path from the body both limbs hang from (the deepest body that
// holds both feet, or both hands) to each foot's (hand's) bodies, the
// landmark map's ankle and toe (wrist and finger). Indices into
// robot.joints, the left limb's then the right's, each in model order.
enum class Limbs { legs, arms };
std::vector<int> limb_joints(const RobotModel& robot, Limbs limbs);

// The stand-pose targets that hold both feet flat and fixed.
std::vector<PointTarget> planted_feet(const RobotModel& robot);

// SHA-256 of a file / of bytes, hex.
std::string sha256_file(const std::string& path);
std::string sha256_hex(const std::string& data);

}  // namespace retarget
