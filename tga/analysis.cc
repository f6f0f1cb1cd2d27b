#include "tga/analysis.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/model_text.h"
#include "tga/yaml_util.h"

namespace tga {

int JointTopology::kept_classes() const {
  return static_cast<int>(
      std::count_if(classes.begin(), classes.end(), [](const ClassSphere& c) { return c.present(); }));
}

int model_dimensionality(int joints, int values_per_class, int classes) { return joints * values_per_class * classes; }

namespace {

// lda_predict into `out` (a buffer kept by the caller: no allocation per analysis).
void lda_predict_into(const std::vector<Vec3>& x, const std::vector<int>& label, int classes, std::vector<int>& out) {
  const size_t n = x.size();
  std::vector<Vec3> mean(static_cast<size_t>(classes), Vec3::Zero());
  std::vector<int> count(static_cast<size_t>(classes), 0);
  for (size_t i = 0; i < n; ++i) mean[static_cast<size_t>(label[i])] += x[i], ++count[static_cast<size_t>(label[i])];
  std::vector<int> present;
  Vec3 overall = Vec3::Zero();
  for (int m = 0; m < classes; ++m)
    if (count[static_cast<size_t>(m)] > 0) {
      overall += mean[static_cast<size_t>(m)];
      mean[static_cast<size_t>(m)] /= count[static_cast<size_t>(m)];
      present.push_back(m);
    }
  if (present.size() < 2) {
    out = label;
    return;
  }
  overall /= static_cast<double>(n);
  Eigen::Matrix3d sw = Eigen::Matrix3d::Zero(), sb = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 d = x[i] - mean[static_cast<size_t>(label[i])];
    sw += d * d.transpose();
  }
  for (int m : present) {
    const Vec3 d = mean[static_cast<size_t>(m)] - overall;
    sb += count[static_cast<size_t>(m)] * d * d.transpose();
  }
  sw /= std::max<double>(1.0, static_cast<double>(n - present.size()));
  sb /= static_cast<double>(n);
  // A cloud flat in some axis (or points repeated) leaves Sw singular.
  sw += (1e-9 * sw.trace() / 3 + 1e-18) * Eigen::Matrix3d::Identity();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> ges(sb, sw);
  // At most K - 1 discriminant directions; eigenvalues ascend.
  const int dims = std::min(3, static_cast<int>(present.size()) - 1);
  // Sw-normalised: projected space is whitened. The unused directions are
  // zero columns, so projections stay fixed-size (no allocation per point).
  Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
  w.rightCols(dims) = ges.eigenvectors().rightCols(dims);
  const Eigen::Matrix3d wt = w.transpose();
  std::vector<Vec3> pm;
  pm.reserve(present.size());
  for (int m : present) pm.push_back(wt * mean[static_cast<size_t>(m)]);
  out.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 y = wt * x[i];
    double best = INFINITY;
    for (size_t k = 0; k < present.size(); ++k) {
      const double d = (y - pm[k]).squaredNorm();
      if (d < best) best = d, out[i] = present[k];
    }
  }
}

}  // namespace

std::vector<int> lda_predict(const std::vector<Vec3>& x, const std::vector<int>& label, int classes) {
  std::vector<int> out;
  lda_predict_into(x, label, classes, out);
  return out;
}

JointTopology summarise_classes(const std::vector<Vec3>& x, const std::vector<int>& label, int classes) {
  JointTopology t;
  t.classes.resize(static_cast<size_t>(classes));
  // Kept between calls (21 per analysis): fresh pages cost more than the LDA (docs/measurements.md).
  thread_local std::vector<int> pred;
  lda_predict_into(x, label, classes, pred);
  for (size_t i = 0; i < x.size(); ++i) {
    ClassSphere& c = t.classes[static_cast<size_t>(label[i])];
    ++c.points;
    if (pred[i] == label[i]) c.centroid += x[i], ++c.kept;
  }
  for (auto& c : t.classes)
    if (c.kept > 0) c.centroid /= c.kept;
  for (size_t i = 0; i < x.size(); ++i)
    if (pred[i] == label[i]) {
      ClassSphere& c = t.classes[static_cast<size_t>(label[i])];
      c.radius += (x[i] - c.centroid).norm() / c.kept;
    }
  return t;
}

namespace {

void project_into(const Recording& rec, const MetricGrid& grid, GridProjection& out) {
  const size_t q = grid.times.size();
  const int W = grid.classes();
  for (auto& c : out.joints) c.resize(q);
  out.centroid.assign(q, Vec3::Zero());  // points past the last cycle stay zero, in a reused buffer too
  out.centroid_absolute.resize(q);
  std::vector<Vec3> pose;
  for (size_t i = 0; i < q; ++i) {
    positions_at(rec, grid.times[i], pose);
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : pose) c += p;
    c /= kTga20JointCount;
    out.centroid_absolute[i] = c;
    for (int j = 0; j < kTga20JointCount; ++j) out.joints[static_cast<size_t>(j)][i] = pose[static_cast<size_t>(j)] - c;
  }
  // The centroid track relative to each cycle's own mean, so travel across
  // the floor does not smear the classes.
  for (int c = 0; c < grid.cycles; ++c) {
    Vec3 m = Vec3::Zero();
    for (int k = 0; k < W; ++k) m += out.centroid_absolute[static_cast<size_t>(c * W + k)];
    m /= W;
    for (int k = 0; k < W; ++k)
      out.centroid[static_cast<size_t>(c * W + k)] = out.centroid_absolute[static_cast<size_t>(c * W + k)] - m;
  }
}

}  // namespace

GridProjection project_on_grid(const Recording& rec, const MetricGrid& grid) {
  GridProjection out;
  project_into(rec, grid, out);
  return out;
}

void check_grid_inside(const Recording& rec, const MetricGrid& grid, double last_s, const std::string& analysis) {
  if (rec.joints() != kTga20JointCount) throw InputError(rec.source.path, 0, analysis + " needs a TGA-20 recording");
  if (grid.cycles == 0) throw InputError(rec.source.path, 0, "the beats give no complete cycle");
  const double t0 = frame_time(rec, 0), t1 = frame_time(rec, rec.frames() - 1);
  if (grid.times.front() < t0 - 1e-9 || last_s > t1 + 1e-9)
    throw InputError(rec.source.path, 0, "the metric grid reaches outside the recording");
}

TgaModel analyse_tga(const Recording& rec, const MetricGrid& grid, const std::string& style) {
  check_grid_inside(rec, grid, grid.times.empty() ? 0 : grid.times.back(), "analysis");
  return analyse_tga(rec, grid, style, tga20_segment_lengths(rec));
}

TgaModel analyse_tga(const Recording& rec, const MetricGrid& grid, const std::string& style,
                     const std::vector<SegmentLength>& lengths) {
  check_grid_inside(rec, grid, grid.times.empty() ? 0 : grid.times.back(), "analysis");
  TgaModel model;
  model.style = style;
  model.beats_per_bar = grid.beats_per_bar;
  model.resolution = grid.resolution;
  model.source_bpm = grid.mean_bpm();
  model.cycles = grid.cycles;
  model.source = rec.source.path;
  for (int j = 1; j < kTga20JointCount; ++j)
    model.segment_lengths[static_cast<size_t>(j)] = lengths[static_cast<size_t>(j)].mean;

  // Kept between analyses on a thread (for an hour at r = 8, 20 MB): on
  // this machine the page faults of fresh buffers cost 7x the
  // interpolation itself (docs/measurements.md, bench analysis).
  thread_local GridProjection p;
  project_into(rec, grid, p);
  for (const Vec3& c : p.centroid_absolute)
    model.centroid_height += c.z() / static_cast<double>(p.centroid_absolute.size());
  const int W = grid.classes();
  for (int j = 0; j < kTga20JointCount; ++j)
    model.joints[static_cast<size_t>(j)] = summarise_classes(p.joints[static_cast<size_t>(j)], grid.metric_class, W);
  model.centroid_track = summarise_classes(p.centroid, grid.metric_class, W);
  return model;
}

// The dance model file (YAML). Numbers carry 17 significant digits, so a
// model reads back bit for bit.

namespace {

constexpr const char* kFormat = "ginga-tga-model";

void emit_topology(std::string& out, const JointTopology& t, const std::string& indent) {
  for (size_t m = 0; m < t.classes.size(); ++m) {
    const ClassSphere& c = t.classes[m];
    out += indent + "- {class: " + std::to_string(m) + ", points: " + std::to_string(c.points) +
           ", kept: " + std::to_string(c.kept);
    if (c.present())
      out += ", radius: " + exact_number(c.radius) + ", centroid: [" + exact_number(c.centroid.x()) + ", " +
             exact_number(c.centroid.y()) + ", " + exact_number(c.centroid.z()) + "]";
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
      throw InputError(src, yaml_line(n),
                       "field '" + field + "': expected " +
                           (std::is_same_v<T, int>      ? "an integer"
                            : std::is_same_v<T, double> ? "a number"
                                                        : "a string"));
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
      throw InputError(src, yaml_line(list),
                       "field '" + field + "': expected a list of " + std::to_string(classes) + " classes");
    JointTopology t;
    t.classes.resize(static_cast<size_t>(classes));
    for (int m = 0; m < classes; ++m) {
      const YAML::Node e = list[static_cast<size_t>(m)];
      const std::string f = field + "[" + std::to_string(m) + "]";
      if (value<int>(e, "class", f + ".class") != m)
        throw InputError(src, yaml_line(e), "field '" + f + ".class': expected " + std::to_string(m));
      ClassSphere& c = t.classes[static_cast<size_t>(m)];
      c.points = value<int>(e, "points", f + ".points");
      c.kept = value<int>(e, "kept", f + ".kept");
      if (c.points < 0 || c.kept < 0 || c.kept > c.points)
        throw InputError(src, yaml_line(e), "field '" + f + "': expected 0 <= kept <= points");
      if (!c.present()) continue;
      c.radius = length(e, "radius", f + ".radius");
      if (c.radius < 0) throw InputError(src, yaml_line(e), "field '" + f + ".radius': negative");
      const YAML::Node cn = require(e, "centroid", f + ".centroid");
      if (!cn.IsSequence() || cn.size() != 3)
        throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': expected [x, y, z]");
      for (int k = 0; k < 3; ++k) {
        try {
          c.centroid[k] = cn[static_cast<size_t>(k)].as<double>();
        } catch (const YAML::Exception&) {
          throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': expected numbers");
        }
        if (!std::isfinite(c.centroid[k]))
          throw InputError(src, yaml_line(cn), "field '" + f + ".centroid': not finite");
        limits::require_length_m(c.centroid[k], src, yaml_line(cn), "field '" + f + ".centroid'");
      }
    }
    return t;
  }
};

}  // namespace

std::string format_tga_model(const TgaModel& m) {
  std::string out =
      "# ginga TGA dance model (Oliveira et al. 2012): per joint and metric class,\n"
      "# centroid (m, relative to the body centroid, z up) and radius (m).\n";
  out += std::string("format: ") + kFormat + "\nversion: " + std::to_string(TgaModel::kSchemaVersion) + "\n";
  out += "style: " + yaml_quoted(m.style) + "\n";
  out += "beats_per_bar: " + std::to_string(m.beats_per_bar) + "\nresolution: " + std::to_string(m.resolution) +
         "\nclasses: " + std::to_string(m.classes()) + "\n";
  out += "source: {file: " + yaml_quoted(m.source) + ", bpm: " + exact_number(m.source_bpm) +
         ", cycles: " + std::to_string(m.cycles) + ", centroid_height_m: " + exact_number(m.centroid_height) + "}\n";
  out += format_segment_lengths(m.segment_lengths) + "joints:\n";
  emit_per_joint(out, "  ", [&](int j) { emit_topology(out, m.joints[static_cast<size_t>(j)], "    "); });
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
    throw InputError(src, yaml_line(root["version"]),
                     "model version " + std::to_string(version) + " is not supported (this ginga reads version " +
                         std::to_string(TgaModel::kSchemaVersion) + ")");
  TgaModel m;
  m.style = r.value<std::string>(root, "style", "style");
  m.beats_per_bar = r.value<int>(root, "beats_per_bar", "beats_per_bar");
  m.resolution = r.value<int>(root, "resolution", "resolution");
  // Bounded before beats_per_bar x resolution is formed (no int overflow).
  if (m.beats_per_bar < 1 || m.beats_per_bar > limits::kMaxBeatsPerBar)
    throw InputError(src, yaml_line(root["beats_per_bar"]),
                     "field 'beats_per_bar': expected 1 .. " + std::to_string(limits::kMaxBeatsPerBar) +
                         " (bar limit, docs/formats.md Limits)");
  if (m.resolution != 1 && m.resolution != 2 && m.resolution != 4 && m.resolution != 8)
    throw InputError(src, yaml_line(root["resolution"]), "field 'resolution': expected 1, 2, 4 or 8");
  if (r.value<int>(root, "classes", "classes") != m.classes())
    throw InputError(src, yaml_line(root["classes"]),
                     "field 'classes': expected beats_per_bar * resolution = " + std::to_string(m.classes()));
  const YAML::Node source = r.require(root, "source", "source");
  m.source = r.value<std::string>(source, "file", "source.file");
  m.source_bpm = r.finite(source, "bpm", "source.bpm");
  limits::require_bpm(m.source_bpm, src, yaml_line(source["bpm"]), "field 'source.bpm'");
  m.cycles = r.value<int>(source, "cycles", "source.cycles");
  limits::require_count(m.cycles, limits::kMaxCycles, src, yaml_line(source["cycles"]), "field 'source.cycles'",
                        "cycles");
  m.centroid_height = r.length(source, "centroid_height_m", "source.centroid_height_m");
  const YAML::Node seg = r.require(root, "segment_lengths_m", "segment_lengths_m");
  for (int j = 1; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.segment_lengths[static_cast<size_t>(j)] = r.length(seg, name, "segment_lengths_m." + name);
    if (m.segment_lengths[static_cast<size_t>(j)] < 0)
      throw InputError(src, yaml_line(seg[name]), "field 'segment_lengths_m." + name + "': negative");
  }
  const YAML::Node joints = r.require(root, "joints", "joints");
  for (int j = 0; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.joints[static_cast<size_t>(j)] =
        r.topology(r.require(joints, name, "joints." + name), "joints." + name, m.classes());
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
