// The dance model file (YAML). Numbers carry 17 significant digits, so a
// model reads back bit for bit.
#include <cmath>
#include <cstdio>

#include "tga/analysis.h"
#include "tga/error.h"
#include "tga/limits.h"
#include "tga/yaml_util.h"

namespace tga {

namespace {

constexpr const char* kFormat = "ginga-tga-model";

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void emit_topology(std::string& out, const JointTopology& t, const std::string& indent) {
  for (size_t m = 0; m < t.classes.size(); ++m) {
    const ClassSphere& c = t.classes[m];
    out += indent + "- {class: " + std::to_string(m) + ", points: " + std::to_string(c.points) + ", kept: " + std::to_string(c.kept);
    if (c.present())
      out += ", radius: " + num(c.radius) + ", centroid: [" + num(c.centroid.x()) + ", " + num(c.centroid.y()) + ", " +
             num(c.centroid.z()) + "]";
    out += "}\n";
  }
}

struct Reader {
  const std::string& src;
  YAML::Node require(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    const YAML::Node n = parent[key];
    if (!n) throw InputError(src, yaml_line(parent), "missing field '" + field + "'");
    return n;
  }
  template <typename T>
  T value(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    const YAML::Node n = require(parent, key, field);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw InputError(src, yaml_line(n), "field '" + field + "': expected " + (std::is_same_v<T, int> ? "an integer" : std::is_same_v<T, double> ? "a number" : "a string"));
    }
  }
  double finite(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    const double v = value<double>(parent, key, field);
    if (!std::isfinite(v)) throw InputError(src, yaml_line(parent[key]), "field '" + field + "': not a finite number");
    return v;
  }
  // A length in metres within the length limit.
  double length(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    const double v = finite(parent, key, field);
    limits::require_length_m(v, src, yaml_line(parent[key]), "field '" + field + "'");
    return v;
  }

  JointTopology topology(const YAML::Node& list, const std::string& field, int classes) const {
    if (!list.IsSequence() || static_cast<int>(list.size()) != classes)
      throw InputError(src, yaml_line(list), "field '" + field + "': expected a list of " + std::to_string(classes) + " classes");
    JointTopology t;
    t.classes.resize(static_cast<size_t>(classes));
    for (int m = 0; m < classes; ++m) {
      const YAML::Node e = list[static_cast<size_t>(m)];
      const std::string f = field + "[" + std::to_string(m) + "]";
      if (value<int>(e, "class", f + ".class") != m) throw InputError(src, yaml_line(e), "field '" + f + ".class': expected " + std::to_string(m));
      ClassSphere& c = t.classes[static_cast<size_t>(m)];
      c.points = value<int>(e, "points", f + ".points");
      c.kept = value<int>(e, "kept", f + ".kept");
      if (c.points < 0 || c.kept < 0 || c.kept > c.points)
        throw InputError(src, yaml_line(e), "field '" + f + "': expected 0 <= kept <= points");
      if (!c.present()) continue;
      c.radius = length(e, "radius", f + ".radius");
      if (c.radius < 0) throw InputError(src, yaml_line(e), "field '" + f + ".radius': negative");
      const YAML::Node cn = require(e, "centroid", f + ".centroid");
      if (!cn.IsSequence() || cn.size() != 3) throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': expected [x, y, z]");
      for (int k = 0; k < 3; ++k) {
        try {
          c.centroid[k] = cn[static_cast<size_t>(k)].as<double>();
        } catch (const YAML::Exception&) {
          throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': expected numbers");
        }
        if (!std::isfinite(c.centroid[k])) throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': not finite");
        limits::require_length_m(c.centroid[k], src, yaml_line(cn), "field '" + f + ".centroid'");
      }
    }
    return t;
  }
};

}  // namespace

std::string format_tga_model(const TgaModel& m) {
  std::string out = "# ginga TGA dance model (Oliveira et al. 2012): per joint and metric class,\n"
                    "# centroid (m, relative to the body centroid, z up) and radius (m).\n";
  out += std::string("format: ") + kFormat + "\nversion: " + std::to_string(TgaModel::kSchemaVersion) + "\n";
  out += "style: " + quoted(m.style) + "\n";
  out += "beats_per_bar: " + std::to_string(m.beats_per_bar) + "\nresolution: " + std::to_string(m.resolution) +
         "\nclasses: " + std::to_string(m.classes()) + "\n";
  out += "source: {file: " + quoted(m.source) + ", bpm: " + num(m.source_bpm) + ", cycles: " + std::to_string(m.cycles) +
         ", centroid_height_m: " + num(m.centroid_height) + "}\n";
  out += "segment_lengths_m:\n";
  for (int j = 1; j < kTga20JointCount; ++j)
    out += "  " + std::string(tga20_name(j)) + ": " + num(m.segment_lengths[static_cast<size_t>(j)]) + "\n";
  out += "joints:\n";
  for (int j = 0; j < kTga20JointCount; ++j) {
    out += "  " + std::string(tga20_name(j)) + ":\n";
    emit_topology(out, m.joints[static_cast<size_t>(j)], "    ");
  }
  out += "centroid_track:\n";
  emit_topology(out, m.centroid_track, "  ");
  return out;
}

namespace {

TgaModel parse_model_fields(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap()) throw InputError(src, 0, "not a ginga TGA model (expected a YAML map)");
  const Reader r{src};
  if (r.value<std::string>(root, "format", "format") != kFormat)
    throw InputError(src, yaml_line(root["format"]), std::string("field 'format': expected '") + kFormat + "'");
  const int version = r.value<int>(root, "version", "version");
  if (version != TgaModel::kSchemaVersion)
    throw InputError(src, yaml_line(root["version"]), "model version " + std::to_string(version) + " is not supported (this ginga reads version " +
                                                        std::to_string(TgaModel::kSchemaVersion) + ")");
  TgaModel m;
  m.style = r.value<std::string>(root, "style", "style");
  m.beats_per_bar = r.value<int>(root, "beats_per_bar", "beats_per_bar");
  m.resolution = r.value<int>(root, "resolution", "resolution");
  // Bounded before beats_per_bar x resolution is formed (no int overflow).
  if (m.beats_per_bar < 1 || m.beats_per_bar > limits::kMaxBeatsPerBar)
    throw InputError(src, yaml_line(root["beats_per_bar"]), "field 'beats_per_bar': expected 1 .. " + std::to_string(limits::kMaxBeatsPerBar) +
                                                                " (bar limit, docs/formats.md Limits)");
  if (m.resolution != 1 && m.resolution != 2 && m.resolution != 4 && m.resolution != 8)
    throw InputError(src, yaml_line(root["resolution"]), "field 'resolution': expected 1, 2, 4 or 8");
  if (r.value<int>(root, "classes", "classes") != m.classes())
    throw InputError(src, yaml_line(root["classes"]), "field 'classes': expected beats_per_bar * resolution = " + std::to_string(m.classes()));
  const YAML::Node source = r.require(root, "source", "source");
  m.source = r.value<std::string>(source, "file", "source.file");
  m.source_bpm = r.finite(source, "bpm", "source.bpm");
  limits::require_bpm(m.source_bpm, src, yaml_line(source["bpm"]), "field 'source.bpm'");
  m.cycles = r.value<int>(source, "cycles", "source.cycles");
  limits::require_count(m.cycles, limits::kMaxCycles, src, yaml_line(source["cycles"]), "field 'source.cycles'", "cycles");
  m.centroid_height = r.length(source, "centroid_height_m", "source.centroid_height_m");
  const YAML::Node seg = r.require(root, "segment_lengths_m", "segment_lengths_m");
  for (int j = 1; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.segment_lengths[static_cast<size_t>(j)] = r.length(seg, name, "segment_lengths_m." + name);
    if (m.segment_lengths[static_cast<size_t>(j)] < 0) throw InputError(src, yaml_line(seg[name]), "field 'segment_lengths_m." + name + "': negative");
  }
  const YAML::Node joints = r.require(root, "joints", "joints");
  for (int j = 0; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.joints[static_cast<size_t>(j)] = r.topology(r.require(joints, name, "joints." + name), "joints." + name, m.classes());
  }
  m.centroid_track = r.topology(r.require(root, "centroid_track", "centroid_track"), "centroid_track", m.classes());
  return m;
}

}  // namespace

TgaModel parse_tga_model(const std::string& text, const std::string& src) {
  return with_yaml_errors(src, [&] { return parse_model_fields(text, src); });
}

TgaModel load_tga_model(const std::string& path) { return parse_tga_model(read_file(path), path); }

}  // namespace tga
