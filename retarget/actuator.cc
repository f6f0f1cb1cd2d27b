#include "retarget/actuator.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace retarget {

namespace {

double clamp_ctrl(const ActuatorModel& a, double u) {
  return a.ctrl_limited ? std::clamp(u, a.ctrl_min, a.ctrl_max) : u;
}

double max_abs(double lo, double hi) { return std::max(std::abs(lo), std::abs(hi)); }

}  // namespace

double ActuatorModel::joint_torque_limit_nm() const { return std::abs(gear) * force_limit; }

namespace {

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

std::string object_name(const mjModel* m, mjtObj type, int id, const char* what) {
  const char* n = id >= 0 ? mj_id2name(m, type, id) : nullptr;
  return n ? n : std::string(what) + " " + std::to_string(id);
}

// force = gain ctrl + b0 + b1 length + b2 velocity: a position servo has
// b = (0, -kp, -kv) with gain kp; a velocity servo b = (0, 0, -kv), gain kv.
void classify(const mjModel* m, int a, ActuatorModel& am) {
  const double g = am.gain, *b = am.bias;
  if (m->actuator_dyntype[a] != mjDYN_NONE || m->actuator_gaintype[a] != mjGAIN_FIXED) {
    am.kind = m->actuator_gaintype[a] == mjGAIN_AFFINE ? ActuatorKind::general_affine : ActuatorKind::unsupported;
  } else if (m->actuator_biastype[a] == mjBIAS_NONE) {
    am.kind = g != 0 ? ActuatorKind::motor : ActuatorKind::unsupported;
  } else if (m->actuator_biastype[a] == mjBIAS_AFFINE) {
    if (g > 0 && b[0] == 0 && same(b[1], -g) && b[2] <= 0)
      am.kind = ActuatorKind::position_servo, am.kp = g, am.kv = -b[2];
    else if (g > 0 && b[0] == 0 && b[1] == 0 && same(b[2], -g))
      am.kind = ActuatorKind::velocity_servo, am.kv = g;
    else
      am.kind = ActuatorKind::general_affine;
  }
}

}  // namespace

ActuatorModel actuator_model(const mjModel* m, int a) {
  ActuatorModel am;
  am.name = object_name(m, mjOBJ_ACTUATOR, a, "actuator");
  const int id = m->actuator_trnid[2 * a], trn = m->actuator_trntype[a];
  am.target = trn == mjTRN_TENDON ? object_name(m, mjOBJ_TENDON, id, "tendon")
              : trn == mjTRN_SITE ? object_name(m, mjOBJ_SITE, id, "site")
                                  : object_name(m, mjOBJ_JOINT, id, "joint");
  am.joint = trn == mjTRN_JOINT ? id : -1;
  am.gear = m->actuator_gear[6 * a];
  am.gain = m->actuator_gainprm[mjNGAIN * a];
  for (int i = 0; i < 3; ++i) am.bias[i] = m->actuator_biasprm[mjNBIAS * a + i];
  am.ctrl_limited = m->actuator_ctrllimited[a], am.force_limited = m->actuator_forcelimited[a];
  am.ctrl_min = m->actuator_ctrlrange[2 * a], am.ctrl_max = m->actuator_ctrlrange[2 * a + 1];
  am.force_min = m->actuator_forcerange[2 * a], am.force_max = m->actuator_forcerange[2 * a + 1];
  classify(m, a, am);
  am.force_limit = am.force_limited ? max_abs(am.force_min, am.force_max) : INFINITY;
  if (am.kind == ActuatorKind::motor && am.ctrl_limited)
    am.force_limit = std::min(am.force_limit, std::abs(am.gain) * max_abs(am.ctrl_min, am.ctrl_max));
  return am;
}

std::string actuator_name(const mjModel* m, int a) { return object_name(m, mjOBJ_ACTUATOR, a, "actuator"); }

const char* actuator_kind_name(ActuatorKind kind) {
  switch (kind) {
    case ActuatorKind::motor: return "motor";
    case ActuatorKind::position_servo: return "position servo";
    case ActuatorKind::velocity_servo: return "velocity servo";
    case ActuatorKind::general_affine: return "general (affine)";
    case ActuatorKind::unsupported: break;
  }
  return "unsupported";
}

double motor_ctrl(const ActuatorModel& a, double joint_torque_nm) {
  return clamp_ctrl(a, joint_torque_nm / (a.gear * a.gain));
}

double servo_ctrl(const ActuatorModel& a, double q_target, double extra_force) {
  // force = gain ctrl + bias0 + bias1 gear q (at rest on the target) = extra_force
  return clamp_ctrl(a, (extra_force - a.bias[0] - a.bias[1] * a.gear * q_target) / a.gain);
}

double joint_torque_limit_nm(const mjModel* m, int actuator, double hardware_torque_limit_nm) {
  const double own = actuator_model(m, actuator).joint_torque_limit_nm();
  return hardware_torque_limit_nm > 0 ? std::min(own, hardware_torque_limit_nm) : own;
}

}  // namespace retarget
