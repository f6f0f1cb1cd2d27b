#include "tga/position_io.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/text_util.h"

namespace tga {

namespace {

using text::parse_number;
using text::split;
using text::trim;

void apply_units(Recording& rec, std::optional<LengthUnit> units, const std::string& what) {
  // positions hold source units here
  LengthUnit u;
  if (units) {
    u = *units;
  } else {
    const double h = standing_height(rec);
    u = guess_length_unit(h);
    rec.source.units_guessed = true;
    char buf[160];
    std::snprintf(buf, sizeof buf, "units guessed from body extent %.4g%s: %s", h, what.c_str(),
                  std::string(length_unit_name(u)).c_str());
    rec.source.notes.emplace_back(buf);
  }
  rec.source.units = std::string(length_unit_name(u));
  rec.source.metres_per_unit = metres_per_unit(u);
  for (auto& p : rec.positions) p *= rec.source.metres_per_unit;
}

}  // namespace

Recording parse_position_csv(const std::string& text, const std::string& src, std::optional<LengthUnit> units,
                             std::optional<UpAxis> up) {
  Recording rec;
  rec.source.path = src;
  rec.source.format = "csv";
  std::vector<std::string_view> lines;
  {
    size_t start = 0;
    for (size_t i = 0; i <= text.size(); ++i)
      if (i == text.size() || text[i] == '\n') {
        lines.push_back(std::string_view(text).substr(start, i - start));
        start = i + 1;
      }
  }
  size_t li = 0;
  std::vector<std::string_view> header;
  for (; li < lines.size(); ++li) {
    std::string_view l = trim(lines[li]);
    if (l.empty()) continue;
    if (l.front() == '#') {
      l = trim(l.substr(1));
      const size_t colon = l.find(':');
      if (colon == std::string_view::npos) continue;
      const std::string_view key = trim(l.substr(0, colon)), val = trim(l.substr(colon + 1));
      if (key == "units" && !units) {
        units = parse_length_unit(val);
        if (!units)
          throw InputError(src, static_cast<int>(li + 1),
                           "units: expected m, cm, mm, in or cmu, found '" + std::string(val) + "'");
      } else if (key == "up" && !up) {
        if (val == "y")
          up = UpAxis::y;
        else if (val == "z")
          up = UpAxis::z;
        else
          throw InputError(src, static_cast<int>(li + 1), "up: expected y or z, found '" + std::string(val) + "'");
      }
      continue;
    }
    header = split(l, ',');
    ++li;
    break;
  }
  if (header.empty()) throw InputError(src, 0, "no header line (expected 'time,<joint>.x,<joint>.y,<joint>.z,...')");
  const int header_line = static_cast<int>(li);
  if (header[0] != "time" && header[0] != "time_s" && header[0] != "t")
    throw InputError(src, header_line, "first column must be 'time', found '" + std::string(header[0]) + "'");
  if ((header.size() - 1) % 3 != 0 || header.size() < 4)
    throw InputError(
        src, header_line,
        "expected 'time' then three columns (x, y, z) per joint, found " + std::to_string(header.size()) + " columns");
  for (size_t c = 1; c < header.size(); c += 3) {
    const std::string_view h = header[c];
    if (h.size() < 3 || (h[h.size() - 2] != '.' && h[h.size() - 2] != '_'))
      throw InputError(src, header_line,
                       "column " + std::to_string(c + 1) + " '" + std::string(h) + "': expected '<joint>.x'");
    const std::string_view name = h.substr(0, h.size() - 2);
    const char* axes = "xyz";
    for (int k = 0; k < 3; ++k) {
      const std::string_view hk = header[c + static_cast<size_t>(k)];
      if (hk.size() != h.size() || hk.substr(0, name.size()) != name || std::tolower(hk.back()) != axes[k])
        throw InputError(src, header_line,
                         "column " + std::to_string(c + 1 + static_cast<size_t>(k)) + " '" + std::string(hk) +
                             "': expected '" + std::string(name) + "." + axes[k] + "'");
    }
    rec.joint_names.emplace_back(name);
  }
  limits::require_count(static_cast<double>(rec.joint_names.size()), limits::kMaxJoints, src, header_line,
                        "joints (header columns)", "joints");
  const int J = rec.joints();
  std::vector<double> times;
  std::vector<int> line_of;
  for (; li < lines.size(); ++li) {
    std::string_view l = trim(lines[li]);
    if (l.empty() || l.front() == '#') continue;
    const int ln = static_cast<int>(li + 1);
    auto cells = split(l, ',');
    if (cells.size() != header.size())
      throw InputError(src, ln,
                       "expected " + std::to_string(header.size()) + " values, found " + std::to_string(cells.size()));
    double v;
    for (size_t c = 0; c < cells.size(); ++c) {
      if (!parse_number(cells[c], v) || !std::isfinite(v))
        throw InputError(src, ln,
                         "column '" + std::string(header[c]) + "': expected a finite number, found '" +
                             std::string(cells[c].substr(0, 30)) + "'");
      if (c == 0)
        times.push_back(v);
      else if ((c - 1) % 3 == 0)
        rec.positions.emplace_back(v, 0, 0);
      else
        rec.positions.back()[static_cast<int>((c - 1) % 3)] = v;
    }
    line_of.push_back(ln);
  }
  const size_t n = times.size();
  if (n < 2) throw InputError(src, 0, "need at least two frames, found " + std::to_string(n));
  // The first two rows set the rate; every row must keep it.
  const double dt = times[1] - times[0];
  if (!(dt > 0)) throw InputError(src, line_of[1], "time must increase");
  for (size_t i = 2; i < n; ++i)
    if (std::abs(times[i] - times[0] - static_cast<double>(i) * dt) > 1e-3 * dt + 1e-6)
      throw InputError(src, line_of[i],
                       "time " + std::to_string(times[i]) + " breaks the uniform frame rate (" +
                           std::to_string(1.0 / dt) + " Hz) of the first rows");
  rec.frame_rate_hz = static_cast<double>(n - 1) / (times.back() - times.front());
  limits::require_rate_hz(rec.frame_rate_hz, src, line_of[1], "frame rate (from the time column)");
  limits::require_time_s(times[0], src, line_of[0], "time");
  limits::require_range(times.back() - times.front(), 0, limits::kMaxDurationS, src, line_of.back(), "duration", "s",
                        "duration limit");
  rec.source.frame_rate_hz = rec.frame_rate_hz;
  rec.source.frames = static_cast<int>(n);
  rec.source.start_time_s = times[0];
  const UpAxis axis = up.value_or(UpAxis::z);
  for (auto& p : rec.positions) p = to_z_up(p, axis);
  (void)J;
  apply_units(rec, units, "units");
  return rec;
}

Recording read_position_csv(const std::string& path, std::optional<LengthUnit> units, std::optional<UpAxis> up) {
  return parse_position_csv(read_file(path), path, units, up);
}

std::string format_position_csv(const Recording& rec) {
  std::string out = "# ginga joint positions\n# units: m\n# up: z\n";
  if (!rec.source.path.empty()) out += "# source: " + rec.source.path + "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "# frame_rate_hz: %.9g\n", rec.frame_rate_hz);
  out += buf;
  out += "time";
  for (const auto& n : rec.joint_names) out += "," + n + ".x," + n + ".y," + n + ".z";
  out += "\n";
  for (int f = 0; f < rec.frames(); ++f) {
    int len = std::snprintf(buf, sizeof buf, "%.6f", rec.source.start_time_s + f / rec.frame_rate_hz);
    out.append(buf, static_cast<size_t>(len));
    for (int j = 0; j < rec.joints(); ++j) {
      const Vec3& p = rec.at(f, j);
      len = std::snprintf(buf, sizeof buf, ",%.7g,%.7g,%.7g", p.x(), p.y(), p.z());
      out.append(buf, static_cast<size_t>(len));
    }
    out += "\n";
  }
  return out;
}

Recording parse_music_to_dance_json(const std::string& text, const std::string& path, std::optional<LengthUnit> units) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, 0, std::string("invalid JSON at byte ") + std::to_string(e.byte) + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {  // out_of_range.406: a number like 1e999
    throw InputError(path, 0, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("skeletons") || !j["skeletons"].is_array())
    throw InputError(path, 0, "expected an object with 'skeletons' (music-to-dance layout)");
  const auto& sk = j["skeletons"];
  const size_t n = sk.size();
  if (j.contains("length") && (!j["length"].is_number_integer() || j["length"].get<long>() != static_cast<long>(n)))
    throw InputError(path, 0, "'length' does not match the " + std::to_string(n) + " frames in 'skeletons'");
  const bool has_center = j.contains("center");
  if (has_center && (!j["center"].is_array() || j["center"].size() != n))
    throw InputError(path, 0, "'center' must hold one [x, y, z] per frame (" + std::to_string(n) + ")");
  if (n < 2) throw InputError(path, 0, "need at least two frames");
  limits::require_motion_work(static_cast<double>(n) / 25.0, 25.0, 23, path, "skeletons");
  constexpr int kPoints = 23;
  auto vec = [&](const nlohmann::json& a, const std::string& field) {
    if (!a.is_array() || a.size() != 3) throw InputError(path, 0, field + ": expected [x, y, z]");
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      if (!a[static_cast<size_t>(k)].is_number()) throw InputError(path, 0, field + ": expected numbers");
      v[k] = a[static_cast<size_t>(k)].get<double>();
      if (!std::isfinite(v[k])) throw InputError(path, 0, field + ": not a finite number");
    }
    return v;
  };
  Recording rec;
  rec.source.path = path;
  rec.source.format = "json";
  rec.frame_rate_hz = 25.0;
  rec.source.frame_rate_hz = 25.0;
  rec.source.frames = static_cast<int>(n);
  rec.positions.resize(n * kPoints);
  for (size_t f = 0; f < n; ++f) {
    const std::string field = "skeletons[" + std::to_string(f) + "]";
    if (!sk[f].is_array() || sk[f].size() != kPoints)
      throw InputError(path, 0, field + ": expected " + std::to_string(kPoints) + " points");
    const Vec3 c = has_center ? vec(j["center"][f], "center[" + std::to_string(f) + "]") : Vec3::Zero();
    for (int p = 0; p < kPoints; ++p)
      rec.positions[f * kPoints + static_cast<size_t>(p)] =
          to_z_up(c + vec(sk[f][static_cast<size_t>(p)], field + "[" + std::to_string(p) + "]"), UpAxis::y);
  }
  // Points 3-11 and 12-20 are the two sides; toes (11, 20) lie ahead of
  // heels (10, 19), which gives the facing direction, and left = up x facing.
  Vec3 facing = Vec3::Zero();
  double side = 0;
  for (size_t f = 0; f < n; ++f) {
    const Vec3* p = &rec.positions[f * kPoints];
    Vec3 fwd = (p[11] - p[10]) + (p[20] - p[19]);
    fwd.z() = 0;
    facing += fwd;
    side += (p[7] - p[16]).dot(Vec3::UnitZ().cross(fwd));
  }
  const bool a_is_left = side > 0;
  static const char* kSide[] = {"shoulder", "elbow", "wrist", "hand", "hip", "knee", "ankle", "heel", "toe"};
  const std::string a = a_is_left ? "left_" : "right_", b = a_is_left ? "right_" : "left_";
  rec.joint_names = {"head_0", "head_1", "spine_base"};
  for (const char* s : kSide) rec.joint_names.push_back(a + s);
  for (const char* s : kSide) rec.joint_names.push_back(b + s);
  rec.joint_names.push_back(b + "hand_dir");
  rec.joint_names.push_back(a + "hand_dir");
  rec.source.notes.push_back(std::string("left/right from facing direction: points 3-11 are the ") +
                             (a_is_left ? "left" : "right") + " side");
  apply_units(rec, units ? units : std::optional<LengthUnit>(LengthUnit::cm), "");
  return rec;
}

Recording read_music_to_dance_json(const std::string& given, std::optional<LengthUnit> units) {
  namespace fs = std::filesystem;
  std::string path = given;
  if (fs::is_directory(path)) path = (fs::path(path) / "skeletons.json").string();
  Recording rec = parse_music_to_dance_json(read_file(path), path, units);
  const fs::path config = fs::path(path).parent_path() / "config.json";
  if (fs::exists(config)) {
    try {
      auto cj = nlohmann::json::parse(read_file(config.string()));
      if (cj.contains("start_position") && cj["start_position"].is_number()) {
        rec.source.start_time_s = cj["start_position"].get<double>() / 25.0;
        limits::require_time_s(rec.source.start_time_s, config.string(), 0, "start_position / 25");
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(config.string(), 0, std::string("invalid config.json: ") + e.what());
    }
  }
  return rec;
}

double music_to_dance_song_offset(const std::string& motion) {
  namespace fs = std::filesystem;
  const fs::path config =
      fs::is_directory(motion) ? fs::path(motion) / "config.json" : fs::path(motion).parent_path() / "config.json";
  if (!fs::exists(config)) return 0;
  const auto j = nlohmann::json::parse(read_file(config.string()), nullptr, false);
  if (!j.is_object() || !j.contains("start_position") || !j["start_position"].is_number())
    throw InputError(config.string(), 0,
                     "field 'start_position': expected the music frame (25 fps) where the dance starts");
  const double offset_s = j["start_position"].get<double>() / 25.0;
  limits::require_time_s(offset_s, config.string(), 0, "start_position / 25");
  return offset_s;
}

}  // namespace tga
