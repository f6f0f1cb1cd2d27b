#include "tga/meter.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/text_util.h"

namespace tga {

namespace {

using text::trim;

// Beat-in-bar from a label: "3.1" (bar.beat) or "1" (beat); 0 if neither.
int beat_in_bar(std::string_view label) {
  label = trim(label);
  if (const size_t dot = label.find('.'); dot != std::string_view::npos) label = label.substr(dot + 1);
  int b = 0;
  auto r = std::from_chars(label.data(), label.data() + label.size(), b);
  return r.ec == std::errc() && r.ptr == label.data() + label.size() && b > 0 ? b : 0;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

BeatList parse_beat_file(const std::string& text, const std::string& src, std::optional<double> downbeat_s) {
  BeatList out;
  out.source = src;
  std::vector<int> label_beat;
  size_t start = 0;
  int line_no = 0;
  bool seen_data = false;
  while (start <= text.size()) {
    size_t end = text.find_first_of("\r\n", start);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    std::string_view line = trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ++start;
    if (!line.empty() && line.front() == '#') {
      const std::string_view c = trim(line.substr(1));
      if (c.substr(0, 6) == "clock:") {
        const std::string_view v = trim(c.substr(6));
        if (v == "song") out.clock = BeatClock::song;
        else if (v == "motion") out.clock = BeatClock::motion;
        else throw InputError(src, line_no, "clock: expected 'song' or 'motion', found '" + std::string(v.substr(0, 30)) + "'");
      }
      continue;
    }
    if (line.empty()) continue;
    size_t cut = line.find_first_of(",\t ");
    const std::string_view first = trim(line.substr(0, cut));
    const std::string_view label = cut == std::string_view::npos ? std::string_view() : trim(line.substr(cut + 1));
    double t;
    if (!text::parse_number(first, t)) {
      if (!seen_data) {  // a header line ("time,label")
        seen_data = true;
        continue;
      }
      throw InputError(src, line_no, "expected a beat time in seconds, found '" + std::string(first.substr(0, 30)) + "'");
    }
    seen_data = true;
    if (!std::isfinite(t)) throw InputError(src, line_no, "beat time is not a finite number");
    limits::require_time_s(t, src, line_no, "beat time");
    if (!out.times.empty() && t <= out.times.back())
      throw InputError(src, line_no, "beat times must increase (" + fmt(t) + " s after " + fmt(out.times.back()) + " s)");
    if (!out.times.empty() && t - out.times.back() < limits::kMinBeatIntervalS)
      throw InputError(src, line_no, "beat " + limits::num(t - out.times.back()) + " s after the previous one: beats must be at least " +
                                         limits::num(limits::kMinBeatIntervalS) + " s apart (tempo limit " + limits::num(limits::kMaxBpm) + " BPM, docs/formats.md Limits)");
    if (out.times.size() >= static_cast<size_t>(limits::kMaxBeats))
      throw InputError(src, line_no, "more than " + std::to_string(limits::kMaxBeats) + " beats (beat limit, docs/formats.md Limits)");
    out.times.push_back(t);
    out.lines.push_back(line_no);
    label_beat.push_back(beat_in_bar(label));
  }
  if (out.times.empty()) throw InputError(src, 0, "no beat times found");
  if (downbeat_s) {
    limits::require_time_s(*downbeat_s, src, 0, "--downbeat");
    size_t best = 0;
    for (size_t i = 1; i < out.times.size(); ++i)
      if (std::abs(out.times[i] - *downbeat_s) < std::abs(out.times[best] - *downbeat_s)) best = i;
    const double ibi = out.times.size() > 1 ? (out.times.back() - out.times.front()) / static_cast<double>(out.times.size() - 1) : 1.0;
    if (std::abs(out.times[best] - *downbeat_s) > 0.25 * ibi)
      throw InputError(src, 0, "no beat within a quarter beat of --downbeat " + fmt(*downbeat_s) + " s (nearest: " +
                                   fmt(out.times[best]) + " s)");
    out.downbeat = static_cast<int>(best);
    out.notes.push_back("downbeat: beat at " + fmt(out.times[best]) + " s (from --downbeat)");
  } else {
    auto one = std::find(label_beat.begin(), label_beat.end(), 1);
    if (one != label_beat.end()) {
      out.downbeat = static_cast<int>(one - label_beat.begin());
      out.notes.push_back("downbeat: beat at " + fmt(out.times[static_cast<size_t>(out.downbeat)]) + " s (labelled 1)");
    } else {
      out.notes.push_back("downbeat: the first beat (no labels; --downbeat T sets it)");
    }
  }
  return out;
}

BeatList read_beat_file(const std::string& path, std::optional<double> downbeat_s) {
  return parse_beat_file(read_file(path), path, downbeat_s);
}

std::string format_beat_file(const BeatList& beats, int beats_per_bar) {
  std::string out;
  if (beats.clock != BeatClock::unstated) out = beats.clock == BeatClock::song ? "# clock: song\n" : "# clock: motion\n";
  char buf[64];
  for (size_t k = 0; k < beats.times.size(); ++k) {
    const long rel = static_cast<long>(k) - beats.downbeat;
    const long bar = rel >= 0 ? rel / beats_per_bar + 1 : (rel + 1) / beats_per_bar;
    const long beat = ((rel % beats_per_bar) + beats_per_bar) % beats_per_bar + 1;
    const int n = std::snprintf(buf, sizeof buf, "%.6f\t%ld.%ld\n", beats.times[k], bar, beat);
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

BeatList constant_tempo_beats(double bpm, double downbeat_s, double end_s) {
  BeatList out;
  out.clock = BeatClock::motion;
  char buf[96];
  std::snprintf(buf, sizeof buf, "--bpm %.6g --downbeat %.6g", bpm, downbeat_s);
  out.source = buf;
  // Bounded first: a downbeat of -1e300 would loop forever (t never moves).
  limits::require_bpm(bpm, out.source, 0, "--bpm");
  limits::require_time_s(downbeat_s, out.source, 0, "--downbeat");
  limits::require_time_s(end_s, out.source, 0, "end of the motion");
  const double period = 60.0 / bpm;
  limits::require_count(std::max(0.0, (end_s - downbeat_s) / period), limits::kMaxBeats, out.source, 0, "beats from --downbeat to the end", "beats");
  for (long k = 0;; ++k) {
    const double t = downbeat_s + static_cast<double>(k) * period;
    if (t > end_s + 1e-9) break;
    out.times.push_back(t);
  }
  return out;
}

void validate_beats(const BeatList& b, int beats_per_bar, double start_s, double end_s) {
  auto line = [&](size_t i) { return i < b.lines.size() ? b.lines[i] : 0; };
  for (size_t i = 0; i < b.times.size(); ++i) {
    if (!std::isfinite(b.times[i])) throw InputError(b.source, line(i), "beat time is not a finite number");
    if (i > 0 && b.times[i] <= b.times[i - 1]) throw InputError(b.source, line(i), "beat times must increase");
  }
  const long from_downbeat = static_cast<long>(b.times.size()) - b.downbeat;
  if (from_downbeat < beats_per_bar + 1)
    throw InputError(b.source, 0, "fewer beats than one bar: " + std::to_string(from_downbeat) + " from the downbeat, a " +
                                      std::to_string(beats_per_bar) + "-beat bar needs " + std::to_string(beats_per_bar + 1));
  const double slack = 1e-6;
  for (size_t i = 0; i < b.times.size(); ++i)
    if (b.times[i] < start_s - slack || b.times[i] > end_s + slack)
      throw InputError(b.source, line(i), "beat at " + fmt(b.times[i]) + " s is outside the recording (" + fmt(start_s) +
                                              " to " + fmt(end_s) + " s)");
}

MetricGrid make_metric_grid(const BeatList& beats, int beats_per_bar, int resolution) {
  MetricGrid g;
  g.beats_per_bar = beats_per_bar;
  g.resolution = resolution;
  const auto& t = beats.times;
  const long B = beats_per_bar;
  // A complete cycle spans B beat intervals: B + 1 beats from its downbeat.
  const long available = static_cast<long>(t.size()) - beats.downbeat - 1;
  g.cycles = available >= B ? static_cast<int>(available / B) : 0;
  g.times.reserve(static_cast<size_t>(g.cycles) * static_cast<size_t>(g.classes()));
  if (g.cycles > 0)
    g.beat_times.assign(t.begin() + beats.downbeat, t.begin() + beats.downbeat + g.cycles * B + 1);
  for (long c = 0; c < g.cycles; ++c)
    for (long k = 0; k < B; ++k) {
      const size_t i = static_cast<size_t>(beats.downbeat + c * B + k);
      for (int s = 0; s < resolution; ++s) {
        g.times.push_back(t[i] + (t[i + 1] - t[i]) * s / resolution);
        g.metric_class.push_back(static_cast<int>(k) * resolution + s);
      }
    }
  return g;
}

double MetricGrid::mean_bpm() const {
  if (beat_times.size() < 2) return 0;
  return 60.0 * static_cast<double>(beat_times.size() - 1) / (beat_times.back() - beat_times.front());
}

double same_metrical_position(double t, const std::vector<double>& from, const std::vector<double>& to, int beats_per_bar) {
  if (from.size() < 2 || to.size() < 2 || beats_per_bar < 1) throw std::invalid_argument("same_metrical_position: two beats or more on each side");
  // Beat position in `from`: the interval holding t (binary search), its phase.
  const size_t n = from.size();
  size_t i = static_cast<size_t>(std::upper_bound(from.begin(), from.end(), t) - from.begin());
  i = std::clamp<size_t>(i, 1, n - 1) - 1;
  double pos = static_cast<double>(i) + (t - from[i]) / (from[i + 1] - from[i]);
  const int bars = static_cast<int>(to.size() - 1) / beats_per_bar;
  const double span = bars > 0 ? bars * beats_per_bar : static_cast<double>(to.size() - 1);
  pos = std::fmod(pos, span);
  if (pos < 0) pos += span;
  const size_t k = std::min(static_cast<size_t>(pos), to.size() - 2);
  return to[k] + (pos - static_cast<double>(k)) * (to[k + 1] - to[k]);
}

double frame_time(const Recording& rec, int frame) { return rec.source.start_time_s + frame / rec.frame_rate_hz; }

void positions_at(const Recording& rec, double t, std::vector<Vec3>& out) {
  const int n = rec.frames(), J = rec.joints();
  out.resize(static_cast<size_t>(J));
  const double x = std::clamp((t - rec.source.start_time_s) * rec.frame_rate_hz, 0.0, static_cast<double>(n - 1));
  const int f = std::min(static_cast<int>(x), n - 2);
  const double a = x - f;
  for (int j = 0; j < J; ++j) out[static_cast<size_t>(j)] = (1 - a) * rec.at(f, j) + a * rec.at(f + 1, j);
}

}  // namespace tga
