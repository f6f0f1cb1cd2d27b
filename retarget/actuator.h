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
  position_servo,  // gain kp, bias (0, -kp, -kv): the servo's own PD on the joint
  velocity_servo,  // gain kv, bias (0, 0, -kv)
  general_affine,  // another affine gain or bias (a spring, a biased servo)
  unsupported,     // dynamics (filters, muscles) or other gains
};

struct ActuatorModel {
  std::string name, target;  // target: the joint (or tendon, site) driven
  ActuatorKind kind = ActuatorKind::unsupported;
  int joint = -1;              // a joint transmission's joint, else -1
  double gear = 1, gain = 1;   // gainprm[0]
  double bias[3] = {0, 0, 0};  // biasprm: force += bias0 + bias1 (gear q) + bias2 (gear dq)
  double kp = 0, kv = 0;       // servos' gains (actuator units); 0 where the kind has none
  bool ctrl_limited = false, force_limited = false;
  double ctrl_min = 0, ctrl_max = 0, force_min = 0, force_max = 0;
  double force_limit = 0;  // bound on |actuator force|: forcerange, or a motor's gain x ctrlrange; +inf
  // What the tracker drives: a motor or a position servo on a joint.
  bool drivable() const { return joint >= 0 && (kind == ActuatorKind::motor || kind == ActuatorKind::position_servo); }
  // The bound on the joint torque, N m.
  double joint_torque_limit_nm() const;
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
