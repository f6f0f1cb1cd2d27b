#include "tools/app/job.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

#include "retarget/pipeline.h"
#include "tga/error.h"
#include "tga/yaml_util.h"

namespace ginga_app {

namespace fs = std::filesystem;

namespace {

// Reads the fields of one job file: each value typed, finite and in range,
// or an InputError naming the field and its line.
struct FieldReader {
  const std::string& path;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& what) const {
    throw tga::InputError(path, tga::yaml_line(n), "field '" + field + "': " + what);
  }
  template <class T>
  bool get(const YAML::Node& map, const char* key, T& out, const std::string& field) const {
    if (!map[key]) return false;
    try {
      out = map[key].as<T>();
    } catch (const YAML::Exception&) {
      fail(map[key], field, "wrong type");
    }
    return true;
  }
  template <class T>
  void number(const YAML::Node& map, const char* key, T& out, const std::string& field, double lo, double hi) const {
    if (get(map, key, out, field) && !(static_cast<double>(out) >= lo && static_cast<double>(out) <= hi))
      fail(map[key], field, "expected a number in [" + tga_number(lo) + ", " + tga_number(hi) + "]");
  }
  void choice(const YAML::Node& map, const char* key, std::string& out, const std::string& field,
              std::initializer_list<const char*> allowed) const {
    if (!get(map, key, out, field) || (out.empty() && field.rfind("physics.", 0) == 0)) return;
    std::string list;
    for (const char* a : allowed) {
      if (out == a) return;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    fail(map[key], field, "expected one of " + list);
  }
  // An enum by its name in the table, or the field named with the names
  // allowed (an empty physics.* name: the scene's, out left as it is).
  template <class Out, class E, size_t N>
  void named(const YAML::Node& map, const char* key, Out& out, const std::string& field,
             const tga::EnumNames<E, N>& names) const {
    std::string name;
    if (!get(map, key, name, field) || (name.empty() && field.rfind("physics.", 0) == 0)) return;
    const std::optional<E> value = names.parse(name);
    if (!value) fail(map[key], field, "expected one of " + names.list());
    out = *value;
  }
  static std::string tga_number(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
};

void read_dance(const FieldReader& r, const YAML::Node& dance, Job& j) {
  tga::require_known_keys(
      dance,
      {"reference", "model", "recording", "beats", "bpm", "downbeat", "audio_offset", "estimate_beats", "sync_clock",
       "beats_per_bar", "seconds", "resolution", "variability", "seed", "amplitude"},
      r.path, "dance.");
  r.get(dance, "reference", j.reference, "dance.reference");
  r.get(dance, "model", j.model, "dance.model");
  r.get(dance, "recording", j.recording, "dance.recording");
  r.get(dance, "beats", j.beats, "dance.beats");
  r.number(dance, "bpm", j.bpm, "dance.bpm", 10, 400);
  r.number(dance, "downbeat", j.downbeat_s, "dance.downbeat", -1e6, 1e6);
  r.number(dance, "audio_offset", j.audio_offset_s, "dance.audio_offset", -1e6, 1e6);
  r.get(dance, "estimate_beats", j.estimate_beats, "dance.estimate_beats");
  r.get(dance, "sync_clock", j.sync_clock, "dance.sync_clock");
  r.number(dance, "beats_per_bar", j.beats_per_bar, "dance.beats_per_bar", 1, 32);
  r.number(dance, "seconds", j.seconds, "dance.seconds", 0.5, 3600);
  r.number(dance, "resolution", j.resolution, "dance.resolution", 1, 8);
  if (j.resolution != 1 && j.resolution != 2 && j.resolution != 4 && j.resolution != 8)
    r.fail(dance["resolution"], "dance.resolution", "expected 1, 2, 4 or 8");
  r.get(dance, "variability", j.variability, "dance.variability");
  r.get(dance, "seed", j.seed, "dance.seed");
  r.number(dance, "amplitude", j.amplitude, "dance.amplitude", 0.01, 10);
  r.choice(dance, "reference", j.reference, "dance.reference", {"", "samba", "charleston"});
  if (!j.reference.empty() + !j.model.empty() + !j.recording.empty() != 1)
    r.fail(dance, "dance", "give exactly one of reference, model, recording");
  if (!j.beats.empty() && j.estimate_beats) r.fail(dance, "dance", "give beats or estimate_beats, not both");
}

void read_physics(const FieldReader& r, const YAML::Node& physics, Job& j) {
  if (!physics.IsMap()) r.fail(physics, "physics", "expected a map (timestep, integrator, solver, iterations)");
  tga::require_known_keys(physics, {"timestep", "integrator", "solver", "iterations"}, r.path, "physics.");
  r.number(physics, "timestep", j.timestep_s, "physics.timestep", 1e-5, 0.01);
  r.named(physics, "integrator", j.integrator, "physics.integrator", kIntegratorNames);
  r.named(physics, "solver", j.solver, "physics.solver", kSolverNames);
  r.number(physics, "iterations", j.solver_iterations, "physics.iterations", 1, 10000);
}

void read_gains(const FieldReader& r, const YAML::Node& gains, Job& j) {
  if (!gains.IsMap()) r.fail(gains, "gains", "expected a map of joint -> [kp, kd]");
  for (const auto& kv : gains) {
    const std::string name = kv.first.as<std::string>();
    std::vector<double> v;
    try {
      v = kv.second.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
    }
    if (v.size() != 2 || !(v[0] >= 0 && v[0] <= 1e6) || !(v[1] >= 0 && v[1] <= 1e5))
      r.fail(kv.second, "gains." + name, "expected [kp, kd], finite, kp in [0, 1e6] and kd in [0, 1e5]");
    j.gains[name] = {v[0], v[1]};
  }
}

void read_robot(const FieldReader& r, const YAML::Node& root, Job& j) {
  r.get(root, "robot", j.robot, "robot");
  if (j.robot.empty()) throw tga::InputError(r.path, tga::yaml_line(root), "missing field 'robot' (an MJCF file)");
  r.get(root, "scene", j.scene, "scene");
  r.get(root, "map", j.map, "map");
  r.named(root, "mode", j.mode, "mode", retarget::kFootModeNames);
  r.named(root, "balance", j.balance, "balance", kBalanceSettingNames);
  r.number(root, "control_rate_hz", j.control_rate_hz, "control_rate_hz", 50, 5000);
  r.number(root, "velocity_limit_rad_s", j.velocity_limit_rad_s, "velocity_limit_rad_s", 0.1, 100);
}

// The job file, every field read and checked.
Job read_job(const std::string& path) {
  const YAML::Node root = tga::load_yaml(tga::read_file(path), path);
  if (!root.IsMap()) throw tga::InputError(path, 0, "expected a job: a map with 'dance' and 'robot'");
  if (root["jobs"])
    throw tga::InputError(path, tga::yaml_line(root["jobs"]), "a list of jobs, not a job: give it to ginga sweep");
  tga::require_known_keys(root,
                          {"dance", "robot", "scene", "map", "mode", "balance", "control_rate_hz",
                           "velocity_limit_rad_s", "physics", "gains"},
                          path);
  const FieldReader r{path};
  Job j;
  j.path = path;
  const YAML::Node dance = root["dance"];
  if (!dance || !dance.IsMap())
    throw tga::InputError(path, tga::yaml_line(root), "missing map 'dance' (reference, model or recording)");
  read_dance(r, dance, j);
  read_robot(r, root, j);
  if (const YAML::Node physics = root["physics"]) read_physics(r, physics, j);
  if (const YAML::Node gains = root["gains"]) read_gains(r, gains, j);
  const fs::path dir = fs::path(path).parent_path();
  for (std::string* f : {&j.model, &j.recording, &j.beats, &j.robot, &j.scene, &j.map}) {
    if (!f->empty() && !fs::path(*f).is_absolute()) *f = (dir / *f).lexically_normal().string();
    std::error_code ec;  // a name too long for the file system is a missing file, not an exception
    if (!f->empty() && !fs::exists(*f, ec)) throw tga::InputError(path, 0, "names a file that does not exist: " + *f);
  }
  return j;
}

}  // namespace

Job load_job(const std::string& path) {
  try {
    return read_job(path);
  } catch (const YAML::Exception& e) {  // a node of an unexpected kind anywhere: one line, named
    throw tga::InputError(path, e.mark.line + 1, "unexpected value: " + e.msg);
  }
}

namespace {

std::string relative_to(const std::string& file, const fs::path& dir) {
  if (file.empty()) return file;
  const fs::path abs = fs::absolute(file).lexically_normal();
  const fs::path rel = abs.lexically_relative(fs::absolute(dir).lexically_normal());
  return rel.empty() || *rel.begin() == ".." ? abs.string() : rel.string();
}

// The shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// The physics over the scene's and the gains, when the job sets any.
void format_simulation(const Job& j, YAML::Emitter& e) {
  if (j.timestep_s > 0 || j.integrator || j.solver || j.solver_iterations > 0) {
    e << YAML::Key << "physics" << YAML::Value << YAML::BeginMap;
    if (j.timestep_s > 0) e << YAML::Key << "timestep" << YAML::Value << exact(j.timestep_s);
    if (j.integrator) e << YAML::Key << "integrator" << YAML::Value << kIntegratorNames.name(*j.integrator);
    if (j.solver) e << YAML::Key << "solver" << YAML::Value << kSolverNames.name(*j.solver);
    if (j.solver_iterations > 0) e << YAML::Key << "iterations" << YAML::Value << j.solver_iterations;
    e << YAML::EndMap;
  }
  if (j.gains.empty()) return;
  e << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, g] : j.gains)
    e << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq << exact(g.first) << exact(g.second)
      << YAML::EndSeq;
  e << YAML::EndMap;
}

}  // namespace

std::string format_job(const Job& j, const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "dance" << YAML::Value << YAML::BeginMap;
  auto text = [&](const char* key, const std::string& v, bool file) {
    if (!v.empty()) e << YAML::Key << key << YAML::Value << (file ? relative_to(v, dir) : v);
  };
  text("reference", j.reference, false);
  text("model", j.model, true);
  text("recording", j.recording, true);
  text("beats", j.beats, true);
  if (j.bpm > 0) e << YAML::Key << "bpm" << YAML::Value << exact(j.bpm);
  if (std::isfinite(j.downbeat_s)) e << YAML::Key << "downbeat" << YAML::Value << exact(j.downbeat_s);
  if (std::isfinite(j.audio_offset_s)) e << YAML::Key << "audio_offset" << YAML::Value << exact(j.audio_offset_s);
  if (j.estimate_beats) e << YAML::Key << "estimate_beats" << YAML::Value << true;
  if (!j.sync_clock) e << YAML::Key << "sync_clock" << YAML::Value << false;
  e << YAML::Key << "beats_per_bar" << YAML::Value << j.beats_per_bar << YAML::Key << "seconds" << YAML::Value
    << exact(j.seconds);
  e << YAML::Key << "resolution" << YAML::Value << j.resolution << YAML::Key << "variability" << YAML::Value
    << j.variability;
  e << YAML::Key << "seed" << YAML::Value << j.seed << YAML::Key << "amplitude" << YAML::Value << exact(j.amplitude)
    << YAML::EndMap;
  text("robot", j.robot, true);
  text("scene", j.scene, true);
  text("map", j.map, true);
  e << YAML::Key << "mode" << YAML::Value << retarget::kFootModeNames.name(j.mode) << YAML::Key << "balance"
    << YAML::Value << kBalanceSettingNames.name(j.balance);
  e << YAML::Key << "control_rate_hz" << YAML::Value << exact(j.control_rate_hz) << YAML::Key << "velocity_limit_rad_s"
    << YAML::Value << exact(j.velocity_limit_rad_s);
  format_simulation(j, e);
  e << YAML::EndMap;
  return std::string(
             "# ginga job (replay: ginga dance --job FILE, or ginga check FILE). Paths are relative to this file.\n") +
         e.c_str() + "\n";
}

std::optional<tga::BeatSource> beat_source_of_job(const Job& j) {
  tga::BeatSource s;
  if (!j.beats.empty())
    s = tga::beat_source_of_path(j.beats);
  else if (j.estimate_beats)
    s.origin = tga::BeatOrigin::motion;
  else if (j.bpm > 0)
    s.origin = tga::BeatOrigin::tempo, s.bpm = j.bpm;
  else
    return std::nullopt;
  s.downbeat_s = j.downbeat_s, s.audio_offset_s = j.audio_offset_s, s.sync_clock = j.sync_clock;
  return s;
}

std::vector<std::string> expand_job_lists(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const auto& in : paths) {
    const YAML::Node root = tga::load_yaml(tga::read_file(in), in);
    if (!root.IsMap() || !root["jobs"]) {
      out.push_back(in);
      continue;
    }
    if (!root["jobs"].IsSequence())
      throw tga::InputError(in, tga::yaml_line(root["jobs"]), "field 'jobs': expected a list of job files");
    if (root["jobs"].size() == 0)
      throw tga::InputError(in, tga::yaml_line(root["jobs"]), "field 'jobs': the list is empty");
    for (const auto& j : root["jobs"]) {
      std::string name;
      try {
        name = j.as<std::string>();
      } catch (const YAML::Exception&) {
        throw tga::InputError(in, tga::yaml_line(j), "field 'jobs': expected file names");
      }
      const fs::path p = name;
      out.push_back(p.is_absolute() ? p.string() : (fs::path(in).parent_path() / p).lexically_normal().string());
    }
  }
  return out;
}

}  // namespace ginga_app
