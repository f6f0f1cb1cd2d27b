#include "retarget/actuator.h"

#include <algorithm>
#include <cmath>

namespace retarget {

namespace {

double clamp_ctrl(const ActuatorModel& a, double u) { return a.ctrl_limited ? std::clamp(u, a.ctrl_min, a.ctrl_max) : u; }

double max_abs(double lo, double hi) { return std::max(std::abs(lo), std::abs(hi)); }

}  // namespace

double ActuatorModel::joint_torque_limit_nm() const { return std::abs(gear) * force_limit; }

ActuatorModel actuator_model(const mjModel* m, int a) {
  ActuatorModel am;
  am.gear = m->actuator_gear[6 * a];
  am.gain = m->actuator_gainprm[mjNGAIN * a];
  for (int i = 0; i < 3; ++i) am.bias[i] = m->actuator_biasprm[mjNBIAS * a + i];
  am.ctrl_limited = m->actuator_ctrllimited[a];
  am.ctrl_min = m->actuator_ctrlrange[2 * a], am.ctrl_max = m->actuator_ctrlrange[2 * a + 1];
  const bool joint = m->actuator_trntype[a] == mjTRN_JOINT;
  am.joint = joint ? m->actuator_trnid[2 * a] : -1;
  const bool fixed_gain = m->actuator_gaintype[a] == mjGAIN_FIXED && m->actuator_dyntype[a] == mjDYN_NONE && am.gain != 0;
  if (joint && fixed_gain && m->actuator_biastype[a] == mjBIAS_NONE) am.kind = ActuatorKind::motor;
  if (joint && fixed_gain && m->actuator_biastype[a] == mjBIAS_AFFINE && am.bias[1] < 0) am.kind = ActuatorKind::position_servo;
  am.force_limit = INFINITY;
  if (m->actuator_forcelimited[a]) am.force_limit = max_abs(m->actuator_forcerange[2 * a], m->actuator_forcerange[2 * a + 1]);
  if (am.kind == ActuatorKind::motor && am.ctrl_limited) am.force_limit = std::min(am.force_limit, std::abs(am.gain) * max_abs(am.ctrl_min, am.ctrl_max));
  return am;
}

std::string actuator_name(const mjModel* m, int a) {
  const char* name = mj_id2name(m, mjOBJ_ACTUATOR, a);
  return name ? name : "actuator " + std::to_string(a);
}

const char* actuator_kind_name(ActuatorKind kind) {
  switch (kind) {
    case ActuatorKind::motor: return "motor";
    case ActuatorKind::position_servo: return "position servo";
    case ActuatorKind::unsupported: break;
  }
  return "unsupported";
}

double motor_ctrl(const ActuatorModel& a, double joint_torque_nm) { return clamp_ctrl(a, joint_torque_nm / (a.gear * a.gain)); }

double servo_ctrl(const ActuatorModel& a, double q_target, double extra_force) {
  // force = gain ctrl + bias0 + bias1 gear q (at rest on the target) = extra_force
  return clamp_ctrl(a, (extra_force - a.bias[0] - a.bias[1] * a.gear * q_target) / a.gain);
}

double joint_torque_limit_nm(const mjModel* m, int actuator, double hardware_torque_limit_nm) {
  const double own = actuator_model(m, actuator).joint_torque_limit_nm();
  return hardware_torque_limit_nm > 0 ? std::min(own, hardware_torque_limit_nm) : own;
}

}  // namespace retarget
