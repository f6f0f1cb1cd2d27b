// The choreography model file (YAML; docs/formats.md). Numbers carry 17
// significant digits, so a model reads back bit for bit.
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tga/choreography.h"
#include "tga/error.h"
#include "tga/limits.h"
#include "tga/yaml_util.h"

namespace tga {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(17) << v;  // as %.17g: enough digits to read back the same double
  return o.str();
}

std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

// A JSON string is a YAML double-quoted scalar, escapes and all.
std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

// One class per line: [x, y, z, radius, points, kept].
void emit_classes(std::string& out, const JointTopology& t, const std::string& indent) {
  for (const ClassSphere& c : t.classes)
    out += indent + "- [" + num(c.centroid.x()) + ", " + num(c.centroid.y()) + ", " + num(c.centroid.z()) + ", " + num(c.radius) + ", " +
           std::to_string(c.points) + ", " + std::to_string(c.kept) + "]\n";
}

void emit_unit(std::string& out, const MovementUnit& u) {
  out += "  - occurrences: " + std::to_string(u.occurrences) + "\n    turn_rad: " + num(u.turn_rad) + "\n    travel_m: " + vec(u.travel) +
         "\n    successors: [";
  for (size_t i = 0; i < u.successors.size(); ++i) out += (i ? ", " : "") + std::to_string(u.successors[i]);
  out += "]\n    joints:\n";
  for (int j = 0; j < kTga20JointCount; ++j) {
    out += "      " + std::string(tga20_name(j)) + ":\n";
    emit_classes(out, u.joints[static_cast<size_t>(j)], "        ");
  }
  out += "    centroid_track:\n";
  emit_classes(out, u.centroid_track, "      ");
}

struct Reader {
  const std::string& src;
  YAML::Node require(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    if (const YAML::Node n = parent[key]) return n;
    throw InputError(src, yaml_line(parent), "missing field '" + field + "'");
  }
  template <typename T>
  static const char* kind() {
    return std::is_same_v<T, int> ? "an integer" : std::is_same_v<T, double> ? "a number" : "a string";
  }
  template <typename T>
  T as(const YAML::Node& n, const std::string& field) const {
    T v{};
    if (!n.IsScalar() || !YAML::convert<T>::decode(n, v)) throw InputError(src, yaml_line(n), "field '" + field + "': expected " + kind<T>());
    if constexpr (std::is_same_v<T, double>)
      if (!std::isfinite(v)) throw InputError(src, yaml_line(n), "field '" + field + "': not a finite number");
    return v;
  }
  template <typename T>
  T value(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    return as<T>(require(parent, key, field), field);
  }
  // A value that must pass `ok`, else "field 'F': expected ...".
  template <typename T, typename Ok>
  T checked(const YAML::Node& parent, const std::string& key, const std::string& field, Ok ok, const std::string& expected) const {
    const T v = value<T>(parent, key, field);
    if (!ok(v)) throw InputError(src, yaml_line(parent[key]), "field '" + field + "': expected " + expected);
    return v;
  }
  YAML::Node list(const YAML::Node& n, size_t size, const std::string& field) const {
    if (!n.IsSequence() || (size > 0 && n.size() != size))
      throw InputError(src, yaml_line(n), "field '" + field + "': expected a list" + (size > 0 ? " of " + std::to_string(size) : ""));
    return n;
  }
  Vec3 vec3(const YAML::Node& n, const std::string& field) const {
    list(n, 3, field);
    return Vec3(as<double>(n[0], field), as<double>(n[1], field), as<double>(n[2], field));
  }
  int index(const YAML::Node& n, int count, const std::string& field) const {
    const int i = as<int>(n, field);
    if (i < 0 || i >= count) throw InputError(src, yaml_line(n), "field '" + field + "': expected a unit index 0.." + std::to_string(count - 1));
    return i;
  }
  JointTopology spheres(const YAML::Node& n, int count, const std::string& field) const {
    list(n, static_cast<size_t>(count), field);
    JointTopology t;
    for (int m = 0; m < count; ++m) {
      const std::string f = field + "[" + std::to_string(m) + "]";
      const YAML::Node e = list(n[static_cast<size_t>(m)], 6, f);
      ClassSphere c;
      c.centroid = Vec3(as<double>(e[0], f), as<double>(e[1], f), as<double>(e[2], f));
      c.radius = as<double>(e[3], f);
      c.points = as<int>(e[4], f), c.kept = as<int>(e[5], f);
      if (c.radius < 0 || c.points < 1 || c.kept < 1 || c.kept > c.points)
        throw InputError(src, yaml_line(e), "field '" + f + "': expected radius >= 0 and 1 <= kept <= points");
      t.classes.push_back(c);
    }
    return t;
  }
  MovementUnit unit(const YAML::Node& n, int classes, int units, const std::string& field) const {
    MovementUnit u;
    u.occurrences = value<int>(n, "occurrences", field + ".occurrences");
    if (u.occurrences < 1) throw InputError(src, yaml_line(n["occurrences"]), "field '" + field + ".occurrences': expected >= 1");
    u.turn_rad = value<double>(n, "turn_rad", field + ".turn_rad");
    u.travel = vec3(require(n, "travel_m", field + ".travel_m"), field + ".travel_m");
    for (const auto& s : list(require(n, "successors", field + ".successors"), 0, field + ".successors"))
      u.successors.push_back(index(s, units, field + ".successors"));
    const YAML::Node joints = require(n, "joints", field + ".joints");
    for (int j = 0; j < kTga20JointCount; ++j) {
      const std::string name(tga20_name(j)), f = field + ".joints." + name;
      u.joints[static_cast<size_t>(j)] = spheres(require(joints, name, f), classes, f);
    }
    u.centroid_track = spheres(require(n, "centroid_track", field + ".centroid_track"), classes, field + ".centroid_track");
    return u;
  }
  Dance dance(const YAML::Node& n, int units, const std::string& field) const {
    Dance d;
    d.source = value<std::string>(n, "source", field + ".source");
    const YAML::Node bars = list(require(n, "bars", field + ".bars"), 0, field + ".bars");
    for (size_t i = 0; i < bars.size(); ++i) {
      const std::string f = field + ".bars[" + std::to_string(i) + "]";
      const YAML::Node b = list(bars[i], 5, f);
      d.bars.push_back({index(b[0], units, f), as<double>(b[1], f), Vec3(as<double>(b[2], f), as<double>(b[3], f), as<double>(b[4], f))});
    }
    if (d.bars.empty()) throw InputError(src, yaml_line(n), "field '" + field + ".bars': a dance needs at least one bar");
    return d;
  }
};

}  // namespace

std::string format_choreography_model(const ChoreographyModel& m) {
  std::string out = "# ginga choreography model: movement units (TGA class spheres over W + 1 key-poses, the last the\n"
                    "# closing downbeat; per class [x, y, z, radius, points, kept], m, centroid-relative, in the bar's heading\n"
                    "# frame, z up) and the dances as bars [unit, heading_rad, centroid x, y, z].\n";
  out += std::string("format: ") + kChoreographyFormat + "\nversion: " + std::to_string(ChoreographyModel::kSchemaVersion) + "\n";
  out += "style: " + quoted(m.style) + "\nbeats_per_bar: " + std::to_string(m.beats_per_bar) + "\nresolution: " + std::to_string(m.resolution) +
         "\nclasses: " + std::to_string(m.classes()) + "\nsource_bpm: " + num(m.source_bpm) + "\ncentroid_height_m: " + num(m.centroid_height) +
         "\njoin_distance_m: " + num(m.join_distance_m) + "\nsegment_lengths_m:\n";
  for (int j = 1; j < kTga20JointCount; ++j) out += "  " + std::string(tga20_name(j)) + ": " + num(m.segment_lengths[static_cast<size_t>(j)]) + "\n";
  out += "units:\n";
  for (const MovementUnit& u : m.units) emit_unit(out, u);
  out += "dances:\n";
  for (const Dance& d : m.dances) {
    out += "  - source: " + quoted(d.source) + "\n    bars:\n";
    for (const DanceBar& b : d.bars)
      out += "      - [" + std::to_string(b.unit) + ", " + num(b.heading_rad) + ", " + num(b.mean_centroid.x()) + ", " + num(b.mean_centroid.y()) +
             ", " + num(b.mean_centroid.z()) + "]\n";
  }
  return out;
}

std::string model_file_format(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap() || !root["format"]) throw InputError(src, 0, "not a ginga model (no 'format' field)");
  return Reader{src}.as<std::string>(root["format"], "format");
}

ChoreographyModel parse_choreography_model(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap()) throw InputError(src, 0, "not a ginga choreography model (expected a YAML map)");
  const Reader r{src};
  r.checked<std::string>(root, "format", "format", [](const std::string& f) { return f == kChoreographyFormat; },
                         std::string("'") + kChoreographyFormat + "'");
  const int version = r.value<int>(root, "version", "version");
  if (version != ChoreographyModel::kSchemaVersion)
    throw InputError(src, yaml_line(root["version"]), "choreography model version " + std::to_string(version) +
                                                        " is not supported (this ginga reads version " + std::to_string(ChoreographyModel::kSchemaVersion) + ")");
  ChoreographyModel m;
  m.style = r.value<std::string>(root, "style", "style");
  // Bounded before beats_per_bar x resolution is formed (no int overflow).
  m.beats_per_bar = r.checked<int>(root, "beats_per_bar", "beats_per_bar", [](int b) { return b >= 1 && b <= limits::kMaxBeatsPerBar; },
                                   "1 .. " + std::to_string(limits::kMaxBeatsPerBar));
  m.resolution = r.checked<int>(root, "resolution", "resolution", [](int x) { return x == 1 || x == 2 || x == 4 || x == 8; }, "1, 2, 4 or 8");
  r.checked<int>(root, "classes", "classes", [&](int c) { return c == m.classes(); }, "beats_per_bar * resolution = " + std::to_string(m.classes()));
  // The same bounds as the cycle model's (a tempo of 1e300 made a grid of -nan).
  m.source_bpm = r.value<double>(root, "source_bpm", "source_bpm");
  limits::require_bpm(m.source_bpm, src, yaml_line(root["source_bpm"]), "field 'source_bpm'");
  m.centroid_height = r.value<double>(root, "centroid_height_m", "centroid_height_m");
  limits::require_length_m(m.centroid_height, src, yaml_line(root["centroid_height_m"]), "field 'centroid_height_m'");
  m.join_distance_m = r.value<double>(root, "join_distance_m", "join_distance_m");
  limits::require_length_m(m.join_distance_m, src, yaml_line(root["join_distance_m"]), "field 'join_distance_m'");
  const YAML::Node seg = r.require(root, "segment_lengths_m", "segment_lengths_m");
  for (int j = 1; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.segment_lengths[static_cast<size_t>(j)] = r.checked<double>(seg, name, "segment_lengths_m." + name, [](double l) { return l >= 0; }, ">= 0");
  }
  const YAML::Node units = r.list(r.require(root, "units", "units"), 0, "units");
  if (units.size() == 0) throw InputError(src, yaml_line(units), "field 'units': a model needs at least one unit");
  for (size_t u = 0; u < units.size(); ++u)
    m.units.push_back(r.unit(units[u], m.classes() + 1, static_cast<int>(units.size()), "units[" + std::to_string(u) + "]"));
  const YAML::Node dances = r.list(r.require(root, "dances", "dances"), 0, "dances");
  for (size_t d = 0; d < dances.size(); ++d) m.dances.push_back(r.dance(dances[d], static_cast<int>(units.size()), "dances[" + std::to_string(d) + "]"));
  if (m.dances.empty()) throw InputError(src, yaml_line(dances), "field 'dances': a model needs at least one dance");
  return m;
}

ChoreographyModel load_choreography_model(const std::string& path) { return parse_choreography_model(read_file(path), path); }

}  // namespace tga
