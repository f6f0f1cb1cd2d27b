#include "retarget/job.h"

#include <filesystem>
#include <vector>

#include "tga/error.h"
#include "tga/yaml_util.h"

namespace retarget {

Job load_job(const std::string& path) {
  namespace fs = std::filesystem;
  const YAML::Node root = tga::load_yaml(tga::read_file(path), path);
  if (!root.IsMap()) throw tga::InputError(path, 0, "expected a job: a map with 'dance' and 'robot'");
  Job j;
  j.path = path;
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) { return p.empty() || fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string(); };
  auto get = [&](const YAML::Node& n, const char* key, auto& out, const std::string& field) {
    if (!n[key]) return;
    try {
      out = n[key].as<std::remove_reference_t<decltype(out)>>();
    } catch (const YAML::Exception&) {
      throw tga::InputError(path, tga::yaml_line(n[key]), "field '" + field + "': wrong type");
    }
  };
  const YAML::Node dance = root["dance"];
  if (!dance || !dance.IsMap()) throw tga::InputError(path, tga::yaml_line(root), "missing map 'dance' (reference, model or recording)");
  get(dance, "reference", j.reference, "dance.reference");
  get(dance, "model", j.model, "dance.model");
  get(dance, "recording", j.recording, "dance.recording");
  get(dance, "beats", j.beats, "dance.beats");
  get(dance, "bpm", j.bpm, "dance.bpm");
  get(dance, "beats_per_bar", j.beats_per_bar, "dance.beats_per_bar");
  if (j.beats_per_bar < 1 || j.beats_per_bar > 32) throw tga::InputError(path, tga::yaml_line(dance["beats_per_bar"]), "field 'dance.beats_per_bar': expected 1-32");
  get(dance, "seconds", j.seconds, "dance.seconds");
  get(dance, "resolution", j.resolution, "dance.resolution");
  get(dance, "variability", j.variability, "dance.variability");
  get(dance, "seed", j.seed, "dance.seed");
  get(dance, "amplitude", j.amplitude, "dance.amplitude");
  if (!(j.amplitude > 0 && j.amplitude <= 10))
    throw tga::InputError(path, tga::yaml_line(dance["amplitude"]), "field 'dance.amplitude': expected a share in (0, 10]");
  const int sources = !j.reference.empty() + !j.model.empty() + !j.recording.empty();
  if (sources != 1) throw tga::InputError(path, tga::yaml_line(dance), "field 'dance': give exactly one of reference, model, recording");
  if (!j.reference.empty() && j.reference != "samba" && j.reference != "charleston")
    throw tga::InputError(path, tga::yaml_line(dance["reference"]), "field 'dance.reference': expected samba or charleston");
  if (j.resolution != 1 && j.resolution != 2 && j.resolution != 4 && j.resolution != 8)
    throw tga::InputError(path, tga::yaml_line(dance["resolution"]), "field 'dance.resolution': expected 1, 2, 4 or 8");
  if (!(j.seconds > 0)) throw tga::InputError(path, tga::yaml_line(dance["seconds"]), "field 'dance.seconds': expected a positive number");
  get(root, "robot", j.robot, "robot");
  if (j.robot.empty()) throw tga::InputError(path, tga::yaml_line(root), "missing field 'robot' (an MJCF file)");
  get(root, "scene", j.scene, "scene");
  get(root, "map", j.map, "map");
  get(root, "mode", j.mode, "mode");
  if (j.mode != "planted" && j.mode != "follow") throw tga::InputError(path, tga::yaml_line(root["mode"]), "field 'mode': expected planted or follow");
  get(root, "balance", j.balance, "balance");
  if (j.balance != "zmp" && j.balance != "off") throw tga::InputError(path, tga::yaml_line(root["balance"]), "field 'balance': expected zmp or off");
  get(root, "control_rate_hz", j.control_rate_hz, "control_rate_hz");
  get(root, "velocity_limit_rad_s", j.velocity_limit_rad_s, "velocity_limit_rad_s");
  if (const YAML::Node physics = root["physics"]) {
    if (!physics.IsMap()) throw tga::InputError(path, tga::yaml_line(physics), "field 'physics': expected a map (timestep, integrator, solver, iterations)");
    get(physics, "timestep", j.timestep_s, "physics.timestep");
    get(physics, "integrator", j.integrator, "physics.integrator");
    get(physics, "solver", j.solver, "physics.solver");
    get(physics, "iterations", j.solver_iterations, "physics.iterations");
    if (physics["timestep"] && !(j.timestep_s > 0 && j.timestep_s <= 0.01))
      throw tga::InputError(path, tga::yaml_line(physics["timestep"]), "field 'physics.timestep': expected seconds in (0, 0.01]");
    if (!j.integrator.empty() && j.integrator != "Euler" && j.integrator != "RK4" && j.integrator != "implicit")
      throw tga::InputError(path, tga::yaml_line(physics["integrator"]), "field 'physics.integrator': expected Euler, RK4 or implicit");
    if (!j.solver.empty() && j.solver != "PGS" && j.solver != "CG" && j.solver != "Newton")
      throw tga::InputError(path, tga::yaml_line(physics["solver"]), "field 'physics.solver': expected PGS, CG or Newton");
  }
  if (const YAML::Node gains = root["gains"]) {
    if (!gains.IsMap()) throw tga::InputError(path, tga::yaml_line(gains), "field 'gains': expected a map of joint -> [kp, kd]");
    for (const auto& kv : gains) {
      const std::string name = kv.first.as<std::string>();
      std::vector<double> v;
      try {
        v = kv.second.as<std::vector<double>>();
      } catch (const YAML::Exception&) {
      }
      if (v.size() != 2 || !(v[0] >= 0) || !(v[1] >= 0))
        throw tga::InputError(path, tga::yaml_line(kv.second), "field 'gains." + name + "': expected [kp, kd], both >= 0");
      j.gains[name] = {v[0], v[1]};
    }
  }
  j.model = resolve(j.model), j.recording = resolve(j.recording), j.beats = resolve(j.beats);
  j.robot = resolve(j.robot), j.scene = resolve(j.scene), j.map = resolve(j.map);
  for (const std::string* f : {&j.model, &j.recording, &j.beats, &j.robot, &j.scene, &j.map})
    if (!f->empty() && !fs::exists(*f)) throw tga::InputError(path, 0, "names a file that does not exist: " + *f);
  return j;
}

std::vector<std::string> expand_job_lists(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& in : paths) {
    const YAML::Node root = tga::load_yaml(tga::read_file(in), in);
    if (!root.IsMap() || !root["jobs"]) {
      out.push_back(in);
      continue;
    }
    if (!root["jobs"].IsSequence()) throw tga::InputError(in, tga::yaml_line(root["jobs"]), "field 'jobs': expected a list of job files");
    for (const auto& j : root["jobs"]) {
      const fs::path p = j.as<std::string>();
      out.push_back(p.is_absolute() ? p.string() : (fs::path(in).parent_path() / p).lexically_normal().string());
    }
  }
  return out;
}

}  // namespace retarget
