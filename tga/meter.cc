#include "tga/meter.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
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
        if (v == "song")
          out.clock = BeatClock::song;
        else if (v == "motion")
          out.clock = BeatClock::motion;
        else
          throw InputError(src, line_no,
                           "clock: expected 'song' or 'motion', found '" + std::string(v.substr(0, 30)) + "'");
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
      throw InputError(src, line_no,
                       "expected a beat time in seconds, found '" + std::string(first.substr(0, 30)) + "'");
    }
    seen_data = true;
    if (!std::isfinite(t)) throw InputError(src, line_no, "beat time is not a finite number");
    limits::require_time_s(t, src, line_no, "beat time");
    if (!out.times.empty() && t <= out.times.back())
      throw InputError(src, line_no,
                       "beat times must increase (" + fmt(t) + " s after " + fmt(out.times.back()) + " s)");
    if (!out.times.empty() && t - out.times.back() < limits::kMinBeatIntervalS)
      throw InputError(src, line_no,
                       "beat " + limits::num(t - out.times.back()) +
                           " s after the previous one: beats must be at least " +
                           limits::num(limits::kMinBeatIntervalS) + " s apart (tempo limit " +
                           limits::num(limits::kMaxBpm) + " BPM, docs/formats.md Limits)");
    if (out.times.size() >= static_cast<size_t>(limits::kMaxBeats))
      throw InputError(
          src, line_no,
          "more than " + std::to_string(limits::kMaxBeats) + " beats (beat limit, docs/formats.md Limits)");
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
    const double ibi =
        out.times.size() > 1 ? (out.times.back() - out.times.front()) / static_cast<double>(out.times.size() - 1) : 1.0;
    if (std::abs(out.times[best] - *downbeat_s) > 0.25 * ibi)
      throw InputError(src, 0,
                       "no beat within a quarter beat of --downbeat " + fmt(*downbeat_s) +
                           " s (nearest: " + fmt(out.times[best]) + " s)");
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
  if (beats.clock != BeatClock::unstated)
    out = beats.clock == BeatClock::song ? "# clock: song\n" : "# clock: motion\n";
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
  limits::require_count(std::max(0.0, (end_s - downbeat_s) / period), limits::kMaxBeats, out.source, 0,
                        "beats from --downbeat to the end", "beats");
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
    throw InputError(b.source, 0,
                     "fewer beats than one bar: " + std::to_string(from_downbeat) + " from the downbeat, a " +
                         std::to_string(beats_per_bar) + "-beat bar needs " + std::to_string(beats_per_bar + 1));
  const double slack = 1e-6;
  for (size_t i = 0; i < b.times.size(); ++i)
    if (b.times[i] < start_s - slack || b.times[i] > end_s + slack)
      throw InputError(
          b.source, line(i),
          "beat at " + fmt(b.times[i]) + " s is outside the recording (" + fmt(start_s) + " to " + fmt(end_s) + " s)");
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
  if (g.cycles > 0) g.beat_times.assign(t.begin() + beats.downbeat, t.begin() + beats.downbeat + g.cycles * B + 1);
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

double same_metrical_position(double t, const std::vector<double>& from, const std::vector<double>& to,
                              int beats_per_bar) {
  if (from.size() < 2 || to.size() < 2 || beats_per_bar < 1)
    throw std::invalid_argument("same_metrical_position: two beats or more on each side");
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

// Beats from the motion alone (when there is no music): the body's speed
// dips on the beats (steps land, bounces turn) and the feet land on them,
// so the beat period follows from those signals' periodicity and the beats
// sit at their peaks.

namespace {

// Gaussian smoothing, sigma in samples, the kernel renormalised at the ends.
std::vector<double> smoothed(const std::vector<double>& s, double sigma) {
  const int n = static_cast<int>(s.size()), half = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> w(static_cast<size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) w[static_cast<size_t>(k + half)] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> out(s.size());
  for (int f = 0; f < n; ++f) {
    double acc = 0, ws = 0;
    for (int k = std::max(-half, -f); k <= half && f + k < n; ++k) {
      acc += w[static_cast<size_t>(k + half)] * s[static_cast<size_t>(f + k)];
      ws += w[static_cast<size_t>(k + half)];
    }
    out[static_cast<size_t>(f)] = acc / ws;
  }
  return out;
}

// Summed speed of some joints (central difference).
double speed_at(const Recording& r, int f, std::initializer_list<int> joints) {
  double v = 0;
  for (int j : joints) v += (r.at(f + 1, j) - r.at(f - 1, j)).norm();
  return v * r.frame_rate_hz / 2;
}

// Total speed of the body: centroid-relative joint speeds plus the
// centroid's own, smoothed (sigma 40 ms).
std::vector<double> body_speed(const Recording& r) {
  const int n = r.frames(), J = r.joints();
  std::vector<Vec3> centroid(static_cast<size_t>(n), Vec3::Zero());
  for (int f = 0; f < n; ++f) {
    for (int j = 0; j < J; ++j) centroid[static_cast<size_t>(f)] += r.at(f, j);
    centroid[static_cast<size_t>(f)] /= J;
  }
  std::vector<double> s(static_cast<size_t>(n), 0.0);
  for (int f = 1; f + 1 < n; ++f) {
    const auto fp = static_cast<size_t>(f + 1), fm = static_cast<size_t>(f - 1);
    double v = (centroid[fp] - centroid[fm]).norm();
    for (int j = 0; j < J; ++j) v += ((r.at(f + 1, j) - centroid[fp]) - (r.at(f - 1, j) - centroid[fm])).norm();
    s[static_cast<size_t>(f)] = v * r.frame_rate_hz / 2;
  }
  if (n > 2) s[0] = s[1], s[static_cast<size_t>(n - 1)] = s[static_cast<size_t>(n - 2)];
  return smoothed(s, 0.040 * r.frame_rate_hz);
}

// Foot landings: how fast each foot (ankle and toe) comes to rest, the
// positive part of its deceleration, both feet summed. It peaks when a
// step lands and the weight arrives on the foot, which a speed dip of the
// whole body does not show when the arms or the hips keep moving.
std::vector<double> foot_landings(const Recording& r) {
  const int n = r.frames();
  std::vector<double> left(static_cast<size_t>(n), 0.0), right(static_cast<size_t>(n), 0.0);
  for (int f = 1; f + 1 < n; ++f) {
    left[static_cast<size_t>(f)] = speed_at(r, f, {kLeftAnkle, kLeftToe});
    right[static_cast<size_t>(f)] = speed_at(r, f, {kRightAnkle, kRightToe});
  }
  left = smoothed(left, 0.040 * r.frame_rate_hz), right = smoothed(right, 0.040 * r.frame_rate_hz);
  std::vector<double> out(static_cast<size_t>(n), 0.0);
  for (size_t f = 1; f + 1 < out.size(); ++f)
    out[f] = std::max(0.0, left[f - 1] - left[f + 1]) + std::max(0.0, right[f - 1] - right[f + 1]);
  return out;
}

// Normalised autocorrelation of a signal (its mean removed) at integer
// lags, read between lags linearly.
struct Autocorrelation {
  std::vector<double> a;
  double at(double lag) const {
    const int i = static_cast<int>(lag);
    const double f = lag - i;
    if (i < 0 || i + 1 >= static_cast<int>(a.size())) return 0;
    return (1 - f) * a[static_cast<size_t>(i)] + f * a[static_cast<size_t>(i + 1)];
  }
  // Mean at 1-4 periods: how strongly the signal repeats every p.
  double beat_comb(double p) const { return (at(p) + at(2 * p) + at(3 * p) + at(4 * p)) / 4; }
  // The same over the bar's beats, with the bar and two bars counted
  // again: a body that repeats on the bar but not on every beat (rumba's
  // steps on 2, 3, 4) still points at the beat that makes its bar.
  double bar_comb(double p, int beats_per_bar) const {
    double beats = 0;
    for (int k = 1; k <= beats_per_bar; ++k) beats += at(k * p);
    return (beats / beats_per_bar + at(beats_per_bar * p) + at(2 * beats_per_bar * p)) / 3;
  }
};

// Empty for a flat signal.
Autocorrelation autocorrelation(const std::vector<double>& o, int max_lag) {
  const size_t n = o.size();
  const double mean = std::accumulate(o.begin(), o.end(), 0.0) / static_cast<double>(std::max<size_t>(n, 1));
  double energy = 0;
  for (double v : o) energy += (v - mean) * (v - mean);
  Autocorrelation ac;
  if (energy <= 1e-300) return ac;
  max_lag = std::min(max_lag, static_cast<int>(n) - 1);
  ac.a.resize(static_cast<size_t>(max_lag + 1));
  for (int lag = 0; lag <= max_lag; ++lag) {
    double acc = 0;
    for (size_t i = 0; i + static_cast<size_t>(lag) < n; ++i)
      acc += (o[i] - mean) * (o[i + static_cast<size_t>(lag)] - mean);
    ac.a[static_cast<size_t>(lag)] =
        acc / energy * static_cast<double>(n) / static_cast<double>(n - static_cast<size_t>(lag));
  }
  return ac;
}

void check_length(size_t n, double rate, double min_bpm, const std::string& source) {
  if (static_cast<double>(n) < 4 * 60.0 / min_bpm * rate)
    throw InputError(source, 0,
                     "too short to estimate beats: need at least 4 beats at " + std::to_string(min_bpm) + " BPM");
}

// The period (in samples, searched at tenths of one) in [shortest, longest]
// with the highest score.
template <class Score>
double best_period(double shortest, double longest, Score score, double* best_score) {
  double best_p = shortest;
  *best_score = -1e300;
  for (double p = shortest; p <= longest + 1e-9; p += 0.1)
    if (const double s = score(p); s > *best_score) *best_score = s, best_p = p;
  return best_p;
}

// Dancers' bodies often repeat every two beats (a step per foot, cha-cha's
// "2, 3, 4-and-1"): a period slower than 67 BPM (an octave around 95 BPM)
// is read as two beats when the double tempo is in the range.
constexpr double kSlowestSingleBeatBpm = 67;

// Beat frames by dynamic programming (Ellis 2007): onset strength at each
// beat, penalised by `tightness` times the squared log deviation of every
// interval from the period at its end (period[f], samples); intervals kept
// inside [shortest, longest] so the tempo stays in the range asked for.
std::vector<int> beat_frames(const std::vector<double>& on, const std::vector<double>& period, double shortest,
                             double longest, double tightness) {
  const int n = static_cast<int>(on.size());
  std::vector<double> score(static_cast<size_t>(n));
  std::vector<int> back(static_cast<size_t>(n), -1);
  for (int f = 0; f < n; ++f) {
    const double p = period[static_cast<size_t>(f)];
    const int lo = std::max(1, static_cast<int>(std::max(std::round(p / 2), std::ceil(shortest - 1e-9))));
    const int hi = static_cast<int>(std::min(std::round(2 * p), std::floor(longest + 1e-9)));
    double best = 0;
    int arg = -1;
    for (int d = lo; d <= hi && f - d >= 0; ++d) {
      const double dev = std::log(d / p);
      const double c = score[static_cast<size_t>(f - d)] - tightness * dev * dev;
      if (arg < 0 || c > best) best = c, arg = f - d;
    }
    score[static_cast<size_t>(f)] = on[static_cast<size_t>(f)] + (arg >= 0 ? best : 0.0);
    back[static_cast<size_t>(f)] = arg;
  }
  int end = n - 1;
  for (int f = std::max(0, n - static_cast<int>(period.back())); f < n; ++f)
    if (score[static_cast<size_t>(f)] > score[static_cast<size_t>(end)]) end = f;
  std::vector<int> frames;
  for (int f = end; f >= 0; f = back[static_cast<size_t>(f)]) frames.push_back(f);
  std::reverse(frames.begin(), frames.end());
  return frames;
}

// Beats at the frames beat_frames picks, refined to the onset's peak;
// tempo: least-squares slope of beat time over index; downbeat: the bar
// position whose beats are strongest on average.
BeatEstimate place_beats(const std::vector<double>& o, double rate, double start_s, const std::vector<double>& period,
                         double shortest, double longest, double tightness, int beats_per_bar,
                         const std::string& source) {
  const int n = static_cast<int>(o.size());
  double energy = 0;
  for (double v : o) energy += v * v;
  const double sd = std::sqrt(energy / n);
  std::vector<double> on(o.size());
  for (size_t i = 0; i < o.size(); ++i) on[i] = o[i] / sd;
  const std::vector<int> frames = beat_frames(on, period, shortest, longest, tightness);

  BeatEstimate est;
  BeatList& b = est.beats;
  b.source = source;
  for (int f : frames) {
    // Sub-frame position of the peak: parabola through the three samples.
    double t = f;
    if (f > 0 && f + 1 < n) {
      const double y0 = on[static_cast<size_t>(f - 1)], y1 = on[static_cast<size_t>(f)],
                   y2 = on[static_cast<size_t>(f + 1)];
      const double den = y0 - 2 * y1 + y2;
      if (den < 0) t += std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5);
    }
    b.times.push_back(start_s + t / rate);
  }
  // Every interval is inside the range; the sub-frame refinement can move
  // the slope a hair past its end.
  est.bpm = std::clamp(beat_list_bpm(b.times), 60 * rate / longest, 60 * rate / shortest);
  double best_acc = -1e300;
  for (int d = 0; d < beats_per_bar && d < static_cast<int>(frames.size()); ++d) {
    double acc = 0;
    int cnt = 0;
    for (size_t i = static_cast<size_t>(d); i < frames.size(); i += static_cast<size_t>(beats_per_bar))
      acc += on[static_cast<size_t>(frames[i])], ++cnt;
    if (acc / cnt > best_acc) best_acc = acc / cnt, b.downbeat = d;
  }
  return est;
}

// The period (samples) at each sample of a song: the best beat-level comb
// within 15 % of the whole song's period p, in 8-beat windows every
// beat, linear between window centres. A tight tracker then follows a
// tempo change without being pulled onto the off-beats of a syncopated bar.
std::vector<double> local_periods(const std::vector<double>& o, double p) {
  const int n = static_cast<int>(o.size()), window = static_cast<int>(8 * p), hop = std::max(1, static_cast<int>(p));
  std::vector<double> centres, periods;
  for (int a = 0; a + window <= n; a += hop) {
    const Autocorrelation ac =
        autocorrelation(std::vector<double>(o.begin() + a, o.begin() + a + window), static_cast<int>(4 * 1.15 * p) + 2);
    double score = 0;
    periods.push_back(ac.a.empty() ? p
                                   : best_period(
                                         p / 1.15, p * 1.15, [&](double q) { return ac.beat_comb(q); }, &score));
    centres.push_back(a + 0.5 * window);
  }
  std::vector<double> out(o.size(), p);
  if (centres.empty()) return out;
  for (int f = 0; f < n; ++f) {
    const size_t k = static_cast<size_t>(std::upper_bound(centres.begin(), centres.end(), f) - centres.begin());
    if (k == 0 || k == centres.size())
      out[static_cast<size_t>(f)] = periods[k == 0 ? 0 : k - 1];
    else
      out[static_cast<size_t>(f)] =
          periods[k - 1] + (periods[k] - periods[k - 1]) * (f - centres[k - 1]) / (centres[k] - centres[k - 1]);
  }
  return out;
}

std::string range_text(double min_bpm, double max_bpm) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f-%.0f BPM", min_bpm, max_bpm);
  return buf;
}

// A best score at or below zero: nothing repeats at any tempo in the range.
void require_periodicity(double score, double min_bpm, double max_bpm, const std::string& source) {
  if (score > 0) return;
  throw BeatsNotFound(
      source + ": no beat found in " + range_text(min_bpm, max_bpm) +
      " (nothing repeats at a tempo there); widen --min-bpm/--max-bpm, or give the tempo: --bpm X --downbeat T, "
      "--beats FILE or --audio SONG");
}

}  // namespace

double beat_list_bpm(const std::vector<double>& times) {
  if (times.size() < 2) return 0;
  const double m = static_cast<double>(times.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < times.size(); ++i) {
    const double x = static_cast<double>(i);
    sx += x, sy += times[i], sxx += x * x, sxy += x * times[i];
  }
  return 60.0 / ((m * sxy - sx * sy) / (m * sxx - sx * sx));
}

std::vector<double> above_local_mean(const std::vector<double>& s, int half) {
  const int n = static_cast<int>(s.size());
  std::vector<double> o(s.size()), cum(s.size() + 1, 0.0);
  for (size_t i = 0; i < s.size(); ++i) cum[i + 1] = cum[i] + s[i];
  for (int i = 0; i < n; ++i) {
    const int a0 = std::max(0, i - half), a1 = std::min(n, i + half + 1);
    o[static_cast<size_t>(i)] =
        s[static_cast<size_t>(i)] - (cum[static_cast<size_t>(a1)] - cum[static_cast<size_t>(a0)]) / (a1 - a0);
  }
  return o;
}

BeatEstimate beats_from_onset_strength(const std::vector<double>& o, double rate, double start_s, int beats_per_bar,
                                       double min_bpm, double max_bpm, bool slow_period_is_two_beats,
                                       const std::string& source) {
  check_length(o.size(), rate, min_bpm, source);
  const double shortest = 60.0 / max_bpm * rate, longest = 60.0 / min_bpm * rate;
  const Autocorrelation ac = autocorrelation(o, static_cast<int>(std::ceil(4 * longest)) + 2);
  if (ac.a.empty()) throw InputError(source, 0, "the signal does not move: no beats to estimate");
  double comb = 0;
  double p = best_period(
      shortest, longest, [&](double q) { return ac.beat_comb(q); }, &comb);
  require_periodicity(comb, min_bpm, max_bpm, source);
  const bool doubled =
      slow_period_is_two_beats && 60 * rate / p < kSlowestSingleBeatBpm && 2 * 60 * rate / p <= max_bpm;
  if (doubled) p /= 2;
  // Tight enough that a syncopated bar does not pull the beats onto the
  // off-beats for a while; a tempo change is still followed within bars.
  constexpr double kSongTightness = 1600;
  BeatEstimate est =
      place_beats(o, rate, start_s, local_periods(o, p), shortest, longest, kSongTightness, beats_per_bar, source);
  est.confidence = std::clamp(comb, 0.0, 1.0);
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "tempo %.2f BPM (searched %s%s), confidence %.2f; downbeat guessed at the strongest beat of the bar",
                est.bpm, range_text(min_bpm, max_bpm).c_str(), doubled ? ", the period read as two beats" : "",
                est.confidence);
  est.beats.notes.emplace_back(buf);
  return est;
}

namespace {

// Local maxima of the landings above a third of their 90th percentile, at
// least 150 ms apart: the steps, to say how many fall on a beat.
int count_landings(const std::vector<double>& landings, double rate) {
  std::vector<double> sorted = landings;
  if (sorted.size() < 3) return 0;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() * 9 / 10), sorted.end());
  const double floor = sorted[sorted.size() * 9 / 10] / 3;
  int count = 0;
  size_t last = 0;
  for (size_t f = 1; f + 1 < landings.size(); ++f)
    if (landings[f] > floor && landings[f] >= landings[f - 1] && landings[f] > landings[f + 1] &&
        (count == 0 || static_cast<double>(f - last) > 0.15 * rate))
      ++count, last = f;
  return count;
}

// The lag (samples, |lag| <= max_lag) by which b, delayed, best matches a.
int best_alignment(const std::vector<double>& a, const std::vector<double>& b, int max_lag) {
  int best = 0;
  double best_c = -1e300;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    double c = 0;
    for (size_t i = static_cast<size_t>(std::max(0, lag));
         i < a.size() && static_cast<long>(i) - lag < static_cast<long>(b.size()); ++i)
      c += a[i] * b[static_cast<size_t>(static_cast<long>(i) - lag)];
    if (c > best_c) best_c = c, best = lag;
  }
  return best;
}

// Which repetition of the body the beat period rests on, for the user.
std::string level_note(const Autocorrelation& speed, const Autocorrelation& feet, double p, int beats_per_bar,
                       double landings_per_beat) {
  auto both = [&](double lag) { return (speed.at(lag) + feet.at(lag)) / 2; };
  // Half a bar is a beat of its own only from 4 beats to the bar.
  const double beat = both(p), bar = both(beats_per_bar * p),
               half = beats_per_bar >= 4 && beats_per_bar % 2 == 0 ? both(beats_per_bar * p / 2) : -1;
  const char* level = bar >= beat && bar >= half ? "every bar" : half >= beat ? "every half bar" : "on every beat";
  char halves[48] = "";
  if (half > -1) std::snprintf(halves, sizeof halves, ", %.2f at half a bar", half);
  char buf[260];
  std::snprintf(buf, sizeof buf,
                "metrical level: the body repeats %s (autocorrelation of speed dips and foot landings %.2f at the bar "
                "of %d beats, "
                "%.2f at one beat%s); the feet land %.2f times a beat",
                level, bar, beats_per_bar, beat, halves, landings_per_beat);
  return buf;
}

// Rise and fall (waltz, foxtrot): the body rises through the bar, is
// highest on its last beat and lowers onto beat 1. Each bar votes for the
// position of its highest pelvis; when one position has more than half of
// the votes and the pelvis moves 3 cm or more within a bar (median over
// bars), the beat after it is the downbeat. Votes per bar, not mean
// heights, so a dancer who stands up at the end does not count.
bool downbeat_after_highest_pelvis(const Recording& r, BeatList& b, int beats_per_bar) {
  constexpr double kRiseAndFallM = 0.03;
  const auto B = static_cast<size_t>(beats_per_bar);
  if (B < 2 || b.times.size() < B) return false;
  std::vector<int> votes(B, 0);
  std::vector<double> swings;
  for (size_t first = 0; first + B <= b.times.size(); first += B) {
    std::vector<double> z(B);
    for (size_t k = 0; k < B; ++k) {
      const double x = (b.times[first + k] - frame_time(r, 0)) * r.frame_rate_hz;
      z[k] = r.at(std::clamp(static_cast<int>(std::lround(x)), 0, r.frames() - 1), kRoot).z();
    }
    const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
    ++votes[static_cast<size_t>(hi - z.begin())];
    swings.push_back(*hi - *lo);
  }
  std::nth_element(swings.begin(), swings.begin() + static_cast<long>(swings.size() / 2), swings.end());
  const auto top = std::max_element(votes.begin(), votes.end());
  if (swings[swings.size() / 2] < kRiseAndFallM || 2 * *top <= static_cast<int>(swings.size())) return false;
  b.downbeat = static_cast<int>((static_cast<size_t>(top - votes.begin()) + 1) % B);
  return true;
}

}  // namespace

namespace {

// The two onset signals of a motion, each above its local mean over one
// slowest beat so slow swells of activity do not mask the beat.
struct MotionOnsets {
  std::vector<double> dips, feet, landings;
};

MotionOnsets motion_onsets(const Recording& r, double min_bpm) {
  const int half = static_cast<int>(60.0 / min_bpm * r.frame_rate_hz / 2);
  MotionOnsets m;
  m.dips = above_local_mean(body_speed(r), half);
  for (double& v : m.dips) v = -v;
  m.landings = foot_landings(r);
  m.feet = above_local_mean(m.landings, half);
  return m;
}

struct MotionPeriod {
  double period = 0, score = 0;  // samples; bar score at the period
  Autocorrelation dips, feet;
};

// The beat period of [from, to) of the onsets. Feet that never move (a
// seated or upper-body dance) leave the dips alone.
MotionPeriod motion_period(const MotionOnsets& m, size_t from, size_t to, int beats_per_bar, double shortest,
                           double longest) {
  const int max_lag = static_cast<int>(std::ceil(2 * beats_per_bar * longest)) + 2;
  MotionPeriod out;
  out.dips = autocorrelation(
      std::vector<double>(m.dips.begin() + static_cast<long>(from), m.dips.begin() + static_cast<long>(to)), max_lag);
  out.feet = autocorrelation(
      std::vector<double>(m.feet.begin() + static_cast<long>(from), m.feet.begin() + static_cast<long>(to)), max_lag);
  if (out.dips.a.empty()) return out;
  // The beat whose bar (--beats-per-bar beats) the body repeats on: this
  // tells 3 from 4 to the bar (a rumba's 3 steps a bar are not 3 beats).
  auto bar_score = [&](double p) {
    return (out.dips.bar_comb(p, beats_per_bar) + out.feet.bar_comb(p, beats_per_bar)) / 2;
  };
  const double p_bar = best_period(shortest, longest, bar_score, &out.score);
  // The bar cannot tell an octave (4 beats at half tempo are 2 bars): the
  // speed dips' beat-level comb picks among the octaves in the range whose
  // bar the body still repeats on (half its score at least: half a waltz
  // beat makes no bar of 3).
  double p = p_bar;
  for (double q : {p_bar / 2, 2 * p_bar})
    if (q >= shortest - 1e-9 && q <= longest + 1e-9 && out.dips.beat_comb(q) > out.dips.beat_comb(p) &&
        bar_score(q) >= 0.5 * out.score)
      p = q;
  out.period = p;
  return out;
}

// One onset for placing the beats: both signals over their rms. The feet
// come to rest a little before the body's speed dips: the landings are
// moved by the lag (within 150 ms) that best lines them up.
std::vector<double> motion_onset(const MotionOnsets& m, double rate) {
  auto rms = [](const std::vector<double>& v) {
    return std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0) / static_cast<double>(v.size()));
  };
  const double sd_dips = rms(m.dips), sd_feet = rms(m.feet);
  const int lag = sd_feet > 0 ? best_alignment(m.dips, m.feet, static_cast<int>(0.15 * rate)) : 0;
  std::vector<double> onset(m.dips.size());
  for (size_t i = 0; i < onset.size(); ++i) {
    const long j = static_cast<long>(i) - lag;
    const bool inside = sd_feet > 0 && j >= 0 && j < static_cast<long>(m.feet.size());
    onset[i] = m.dips[i] / sd_dips + (inside ? m.feet[static_cast<size_t>(j)] / sd_feet : 0.0);
  }
  return onset;
}

// A dancer keeps the music's tempo while single steps land early or late:
// a tight grid (twice a song's tightness) follows the tempo, not each
// step, and lands within 70 ms of the song's beats far more often.
constexpr double kMotionTightness = 3200;

// Both halves of the recording give the whole one's period within 5 %
// (a body that moves at random gives a different tempo in each). True
// when the halves are too short to tell (under 8 slowest beats each).
bool halves_agree(const MotionOnsets& m, double rate, double period, int beats_per_bar, double shortest, double longest,
                  std::string& note) {
  const size_t n = m.dips.size(), half = n / 2;
  if (static_cast<double>(half) < 8 * longest) return true;
  bool agree = true;
  note = "the halves of the recording give";
  for (size_t from : {size_t{0}, half}) {
    const MotionPeriod h = motion_period(m, from, from + half, beats_per_bar, shortest, longest);
    double p = h.period;
    for (double q : {p / 2, 2 * p})  // the same level as the whole (octaves are the whole's to decide)
      if (std::abs(std::log(q / period)) < std::abs(std::log(p / period))) p = q;
    agree = agree && h.period > 0 && std::abs(p / period - 1) < 0.05;
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.1f", h.period > 0 ? 60 * rate / p : 0.0);
    note += buf;
  }
  note +=
      std::string(" BPM at the whole's level (") + (agree ? "they agree" : "they disagree") + " with it within 5 %)";
  return agree;
}

}  // namespace

BeatEstimate estimate_beats_from_motion(const Recording& r, int beats_per_bar, double min_bpm, double max_bpm) {
  const std::string& source = r.source.path;
  const double rate = r.frame_rate_hz;
  check_length(static_cast<size_t>(r.frames()), rate, min_bpm, source);
  const MotionOnsets m = motion_onsets(r, min_bpm);
  const double shortest = 60.0 / max_bpm * rate, longest = 60.0 / min_bpm * rate;
  MotionPeriod mp = motion_period(m, 0, m.dips.size(), beats_per_bar, shortest, longest);
  if (mp.dips.a.empty()) throw InputError(source, 0, "the body does not move: no beats to estimate");
  require_periodicity(mp.score, min_bpm, max_bpm, source);
  double p = mp.period;
  const bool doubled = 60 * rate / p < kSlowestSingleBeatBpm && 2 * 60 * rate / p <= max_bpm;
  if (doubled) p /= 2;

  BeatEstimate est = place_beats(motion_onset(m, rate), rate, frame_time(r, 0), std::vector<double>(m.dips.size(), p),
                                 shortest, longest, kMotionTightness, beats_per_bar, "beats estimated from " + source);
  est.beats.clock = BeatClock::motion;
  est.confidence = std::clamp((mp.dips.bar_comb(p, beats_per_bar) + mp.feet.bar_comb(p, beats_per_bar)) / 2, 0.0, 1.0);
  std::string halves;
  est.halves_agree = halves_agree(m, rate, p, beats_per_bar, shortest, longest, halves);
  const bool rise_and_fall = est.downbeat_from_body = downbeat_after_highest_pelvis(r, est.beats, beats_per_bar);
  const double landings_per_beat =
      count_landings(m.landings, rate) / std::max(1.0, static_cast<double>(est.beats.times.size()));
  char buf[240];
  std::snprintf(buf, sizeof buf, "tempo %.2f BPM (searched %s%s), confidence %.2f; downbeat guessed at %s", est.bpm,
                range_text(min_bpm, max_bpm).c_str(), doubled ? ", the motion period read as two beats" : "",
                est.confidence,
                rise_and_fall ? "the beat after the highest pelvis of the bar (the body rises and falls with the bar)"
                              : "the strongest beat of the bar");
  est.beats.notes.emplace_back(buf);
  est.beats.notes.push_back(level_note(mp.dips, mp.feet, p, beats_per_bar, landings_per_beat));
  if (!halves.empty()) est.beats.notes.push_back(halves);
  return est;
}

}  // namespace tga
