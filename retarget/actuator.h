// How each MuJoCo actuator turns ctrl into joint torque, so a controller
// that thinks in joint targets and joint torques drives every kind alike:
// a motor with a gear (tau = gear gain ctrl), a position servo (MuJoCo's
// `position`, or Menagerie's `general` with an affine bias: force = kp ctrl
// - kp gear q - kv gear dq), and their force and ctrl ranges. MuJoCo's
// actuator force is before the gear: the joint torque is gear x force.
#pragma once
#include <mujoco/mujoco.h>

#include <string>

namespace retarget {

enum class ActuatorKind {
  motor,           // gain fixed, no bias: the controller's torque, scaled by the gear
  position_servo,  // gain fixed, affine bias: the servo's own PD on the joint
  unsupported,     // other gains, dynamics (filters, muscles) or transmissions
};

struct ActuatorModel {
  ActuatorKind kind = ActuatorKind::unsupported;
  int joint = -1;
  double gear = 1, gain = 1;  // gainprm[0]
  double bias[3] = {0, 0, 0};  // biasprm: force += bias0 + bias1 (gear q) + bias2 (gear dq)
  bool ctrl_limited = false;
  double ctrl_min = 0, ctrl_max = 0;
  double force_limit = 0;  // bound on |actuator force|: forcerange, or a motor's gain x ctrlrange; +inf
  // The bound on the joint torque, N m.
  double joint_torque_limit_nm() const;
  // A servo's stiffness and damping at the joint (N m/rad, N m s/rad).
  double joint_kp() const { return -bias[1] * gear * gear; }
  double joint_kv() const { return -bias[2] * gear * gear; }
};

ActuatorModel actuator_model(const mjModel* m, int actuator);
// The actuator's name, "actuator N" when it has none.
std::string actuator_name(const mjModel* m, int actuator);
const char* actuator_kind_name(ActuatorKind kind);

// A motor's ctrl for a joint torque (N m), clamped to its ctrlrange.
double motor_ctrl(const ActuatorModel& a, double joint_torque_nm);
// A servo's ctrl that holds the joint at q_target with `extra_force` more
// actuator force there (the feed-forward, in actuator units), clamped.
double servo_ctrl(const ActuatorModel& a, double q_target, double extra_force);

// The joint torque limit of an actuator (N m): its own, or hardware.yaml's
// (torque_limit_nm > 0) when lower.
double joint_torque_limit_nm(const mjModel* m, int actuator, double hardware_torque_limit_nm);

}  // namespace retarget
