// robot inspect, robot map: what an MJCF robot offers ginga, and a proposed
// TGA-20 landmark map for it (the logic is in retarget/robot_inspect).
#include <cmath>
#include <cstdio>

#include "retarget/robot_inspect.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace {

using retarget::ActuatorKind;

const char* joint_type_name(int type) {
  switch (type) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    default: return "hinge";
  }
}

void print_joints(const mjModel* m) {
  std::vector<std::string> actuator_of(static_cast<size_t>(m->njnt), "-");
  for (int a = m->nu - 1; a >= 0; --a)
    if (m->actuator_trntype[a] == mjTRN_JOINT)
      actuator_of[static_cast<size_t>(m->actuator_trnid[2 * a])] = retarget::actuator_name(m, a);
  std::printf("joints: %d (%d dof)\n  %-28s %-6s %-24s %s\n", m->njnt, m->nv, "joint", "type", "range", "actuator");
  for (int j = 0; j < m->njnt; ++j) {
    const char* n = mj_id2name(m, mjOBJ_JOINT, j);
    char range[64] = "unlimited";
    const char* unit = m->jnt_type[j] == mjJNT_SLIDE ? "m" : "rad";
    if (m->jnt_limited[j])
      std::snprintf(range, sizeof range, "%.3f .. %.3f %s", m->jnt_range[2 * j], m->jnt_range[2 * j + 1], unit);
    if (m->jnt_type[j] == mjJNT_FREE) std::snprintf(range, sizeof range, "floating base");
    std::printf("  %-28s %-6s %-24s %s\n", n ? n : ("joint " + std::to_string(j)).c_str(),
                joint_type_name(m->jnt_type[j]), range, actuator_of[static_cast<size_t>(j)].c_str());
  }
}

void print_actuators(const mjModel* m) {
  std::printf("actuators: %d\n  %-28s %-17s %6s %-20s %-18s %8s %8s\n", m->nu, "name", "kind", "gear", "ctrlrange",
              "forcerange", "kp", "kv");
  for (int a = 0; a < m->nu; ++a) {
    const retarget::ActuatorModel x = retarget::actuator_model(m, a);
    char ctrl[40] = "-", force[40] = "-", kp[16] = "-", kv[16] = "-";
    if (x.ctrl_limited) std::snprintf(ctrl, sizeof ctrl, "%.4g .. %.4g", x.ctrl_min, x.ctrl_max);
    if (x.force_limited)
      std::snprintf(force, sizeof force, "%.4g .. %.4g", x.force_min, x.force_max);
    else if (std::isfinite(x.force_limit))
      std::snprintf(force, sizeof force, "+-%.4g N m joint", x.joint_torque_limit_nm());
    if (x.kind == ActuatorKind::position_servo) std::snprintf(kp, sizeof kp, "%.4g", x.kp);
    if (x.kind == ActuatorKind::position_servo || x.kind == ActuatorKind::velocity_servo)
      std::snprintf(kv, sizeof kv, "%.4g", x.kv);
    std::printf("  %-28s %-17s %6.4g %-20s %-18s %8s %8s%s\n", x.name.c_str(), retarget::actuator_kind_name(x.kind),
                x.gear, ctrl, force, kp, kv, x.target == x.name ? "" : ("  -> " + x.target).c_str());
  }
}

void print_body(const mjModel* m, const mjData* d, const std::string& path) {
  const retarget::CollisionFeet feet = retarget::find_collision_feet(m, d);
  const bool keyed = mj_name2id(m, mjOBJ_KEY, "stand") >= 0;
  std::printf(
      "robot:  %s (%s)\nmass:   %.2f kg; standing height %.3f m (%s); floating base '%s'\n", m->names, path.c_str(),
      mj_getTotalmass(m), retarget::standing_height(m, d, feet),
      keyed ? "keyframe 'stand'" : "qpos0: no 'stand' keyframe",
      retarget::free_joint_of(m) >= 0 ? retarget::body_name(m, retarget::base_body(m)).c_str() : "none (fixed base)");
  if (!feet.found()) {
    std::printf("collision feet: not found (no floor-colliding geoms lowest on both sides of the base)\n");
    return;
  }
  std::printf("collision feet: left '%s' (%zu geoms), right '%s' (%zu geoms); their lowest point at z %.4f m\n",
              retarget::body_name(m, feet.body[0]).c_str(), feet.geoms[0].size(),
              retarget::body_name(m, feet.body[1]).c_str(), feet.geoms[1].size(), feet.sole_z);
}

// The TGA-20 verdict: a given map (partial allowed) or the proposal.
int print_tga20(const mjModel* m, const std::string& path, const std::string& map_path) {
  retarget::LandmarkMap map;
  std::vector<std::string> notes;
  if (!map_path.empty()) {
    map = retarget::load_landmark_map(map_path, m, retarget::MapCoverage::partial);
  } else {
    retarget::ProposedMap p = retarget::propose_landmark_map(m);
    map = std::move(p.map), notes = std::move(p.notes);
  }
  const std::string from = map_path.empty() ? "proposed from the kinematic tree" : "map " + map_path;
  if (const std::vector<int> missing = retarget::unmapped_landmarks(map); !missing.empty()) {
    std::printf("TGA-20 (%s): %zu of 20 landmarks have no body: %s\n", from.c_str(), missing.size(),
                retarget::landmark_names(missing).c_str());
    for (const auto& n : notes) std::printf("  %s\n", n.c_str());
    return kExitCheckFailed;
  }
  try {
    const retarget::Morphology mo = retarget::describe_robot(m, map, path);
    std::printf("TGA-20 (%s): all 20 landmarks placed\n", from.c_str());
    for (const auto& c : mo.chains) std::printf("  %-10s %d dof\n", c.name.c_str(), c.dofs);
  } catch (const tga::InputError& e) {
    std::printf("TGA-20 (%s): not usable: %s\n", from.c_str(), e.what());
    return kExitCheckFailed;
  }
  if (map_path.empty()) std::printf("  review it: ginga robot map %s -o tga_map.yaml\n", path.c_str());
  return kExitOk;
}

int run_inspect(const std::string& path, const std::string& map_path) {
  const retarget::ModelPtr m = retarget::load_model(path);
  const retarget::DataPtr d = retarget::make_data(m.get());
  const std::vector<double> q = retarget::stand_qpos(m.get());
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m.get(), d.get());
  print_body(m.get(), d.get(), path);
  print_joints(m.get());
  print_actuators(m.get());
  return print_tga20(m.get(), path, map_path);
}

int run_map(const std::string& path, const std::string& output, bool overwrite) {
  tga::require_writable_output(output, overwrite);  // before any work
  const retarget::ModelPtr m = retarget::load_model(path);
  const retarget::ProposedMap p = retarget::propose_landmark_map(m.get());
  if (const std::vector<int> missing = retarget::unmapped_landmarks(p.map); !missing.empty()) {
    std::string why;
    for (const auto& n : p.notes) why += "; " + n;
    throw tga::InputError(path, 0,
                          "no complete TGA-20 map: no body found for " + retarget::landmark_names(missing) + why);
  }
  const retarget::Morphology mo =
      retarget::describe_robot(m.get(), p.map, path);  // a proposal it would refuse is not written
  std::vector<std::string> comment = {
      "TGA-20 landmarks on " + std::string(m->names) + " (" + path +
          "), proposed by `ginga robot map`: REVIEW BEFORE USE.",
      "Bodies with offsets in their frames (m), stand pose. Joint centres are where the joint axes meet; the toe is "
      "the",
      "front of the collision feet 5 mm above the sole; the finger the farthest point of the hand's geoms."};
  for (const auto& n : p.notes) comment.push_back("note: " + n);
  tga::write_file_atomic(output, retarget::format_landmark_map(m.get(), p.map, comment));
  std::printf("robot map: %s, 20 landmarks (chains:", std::string(m->names).c_str());
  for (const auto& c : mo.chains) std::printf(" %s %d dof,", c.name.c_str(), c.dofs);
  std::printf(")\n-> %s (review it, then: ginga retarget MODEL --robot %s --map %s)\n", output.c_str(), path.c_str(),
              output.c_str());
  return kExitOk;
}

}  // namespace

void add_robot_commands(CLI::App& app, Action& action) {
  auto* robot =
      app.add_subcommand("robot", "What an MJCF robot offers ginga: inspect it, propose its TGA-20 landmark map");
  robot->require_subcommand(1);
  auto file = std::make_shared<std::string>(), map = std::make_shared<std::string>();
  auto* inspect = robot->add_subcommand("inspect",
                                        "Joints, actuators (kind, gear, limits), collision feet, mass, standing "
                                        "height, what is missing for TGA-20 (exit 1 if anything is)");
  inspect->add_option("FILE", *file, "Robot MJCF (.xml)")->required()->check(CLI::ExistingFile);
  inspect->add_option("--map", *map, "TGA-20 landmark map to check (default: the map proposed from the kinematic tree)")
      ->check(CLI::ExistingFile);
  inspect->callback([=, &action] { action = [=] { return run_inspect(*file, *map); }; });
  auto* propose = robot->add_subcommand("map", "Propose a TGA-20 landmark map from the kinematic tree, for review");
  auto output = std::make_shared<std::string>();
  auto overwrite = std::make_shared<bool>(false);
  propose->add_option("FILE", *file, "Robot MJCF (.xml)")->required()->check(CLI::ExistingFile);
  propose->add_option("-o,--output", *output, "Landmark map to write (.yaml)")->required();
  propose->add_flag("--overwrite", *overwrite, "Replace an existing output");
  propose->callback([=, &action] { action = [=] { return run_map(*file, *output, *overwrite); }; });
}

}  // namespace ginga_cli
