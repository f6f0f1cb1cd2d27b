// Beats from the motion alone (when there is no music): the body's speed
// dips on the beats (steps land, bounces turn), so the beat period is the
// speed signal's period and the beats sit at its minima.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "tga/error.h"
#include "tga/meter.h"

namespace tga {

namespace {

// Total speed of the body: centroid-relative joint speeds plus the
// centroid's own, smoothed (Gaussian, sigma 40 ms).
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
  const double sigma = 0.040 * r.frame_rate_hz;
  const int half = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> w(static_cast<size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) w[static_cast<size_t>(k + half)] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> out(s.size());
  for (int f = 0; f < n; ++f) {
    double acc = 0, ws = 0;
    for (int k = -half; k <= half; ++k) {
      const int g = f + k;
      if (g < 0 || g >= n) continue;
      acc += w[static_cast<size_t>(k + half)] * s[static_cast<size_t>(g)];
      ws += w[static_cast<size_t>(k + half)];
    }
    out[static_cast<size_t>(f)] = acc / ws;
  }
  return out;
}

// Autocorrelation coefficient of a zero-mean signal at integer lag.
double acf(const std::vector<double>& x, int lag, double energy) {
  double acc = 0;
  const size_t n = x.size();
  for (size_t i = 0; i + static_cast<size_t>(lag) < n; ++i) acc += x[i] * x[i + static_cast<size_t>(lag)];
  return acc / energy * static_cast<double>(n) / static_cast<double>(n - static_cast<size_t>(lag));
}

double acf_at(const std::vector<double>& a, double lag) {
  const int i = static_cast<int>(lag);
  const double f = lag - i;
  if (i + 1 >= static_cast<int>(a.size())) return 0;
  return (1 - f) * a[static_cast<size_t>(i)] + f * a[static_cast<size_t>(i + 1)];
}

}  // namespace

std::vector<double> above_local_mean(const std::vector<double>& s, int half) {
  const int n = static_cast<int>(s.size());
  std::vector<double> o(s.size()), cum(s.size() + 1, 0.0);
  for (size_t i = 0; i < s.size(); ++i) cum[i + 1] = cum[i] + s[i];
  for (int i = 0; i < n; ++i) {
    const int a0 = std::max(0, i - half), a1 = std::min(n, i + half + 1);
    o[static_cast<size_t>(i)] = s[static_cast<size_t>(i)] - (cum[static_cast<size_t>(a1)] - cum[static_cast<size_t>(a0)]) / (a1 - a0);
  }
  return o;
}

BeatEstimate beats_from_onset_strength(const std::vector<double>& o, double rate, double start_s, int beats_per_bar, double min_bpm, double max_bpm,
                                       bool slow_period_is_two_beats, const std::string& source) {
  const int n = static_cast<int>(o.size());
  const double shortest = 60.0 / max_bpm * rate, longest = 60.0 / min_bpm * rate;
  if (n < static_cast<int>(4 * longest))
    throw InputError(source, 0, "too short to estimate beats: need at least 4 beats at " + std::to_string(min_bpm) + " BPM");
  double energy = 0;
  for (double v : o) energy += v * v;
  if (energy <= 0) throw InputError(source, 0, "the signal does not move: no beats to estimate");

  const int max_lag = std::min(n - 1, static_cast<int>(std::ceil(4 * longest)) + 2);
  std::vector<double> a(static_cast<size_t>(max_lag + 1));
  for (int lag = 0; lag <= max_lag; ++lag) a[static_cast<size_t>(lag)] = acf(o, lag, energy);

  // Tempo salience: the autocorrelation at the period and its multiples (a
  // comb), searched at tenths of a frame.
  double best_p = shortest, best_score = -1e300;
  for (double p = shortest; p <= longest; p += 0.1) {
    double score = 0;
    for (int k = 1; k <= 4; ++k) score += acf_at(a, k * p);
    if (score > best_score) best_score = score, best_p = p;
  }
  // Dancers' bodies often repeat every two beats (a step per foot, cha-cha's
  // "2, 3, 4-and-1"): a motion period slower than 67 BPM (an octave around
  // 95 BPM) is read as two beats when the double tempo is in the range.
  constexpr double kSlowestSingleBeatBpm = 67;
  bool doubled = false;
  if (slow_period_is_two_beats && 60 * rate / best_p < kSlowestSingleBeatBpm && 2 * 60 * rate / best_p <= max_bpm) best_p /= 2, doubled = true;

  // Beats by dynamic programming (Ellis 2007): onset strength at each beat,
  // penalised by the squared log deviation of every interval from the period.
  double sd = std::sqrt(energy / n);
  std::vector<double> on(o.size());
  for (size_t i = 0; i < o.size(); ++i) on[i] = o[i] / sd;
  constexpr double kTightness = 100;
  std::vector<double> score(static_cast<size_t>(n));
  std::vector<int> back(static_cast<size_t>(n), -1);
  const int lo = static_cast<int>(std::round(best_p / 2)), hi = static_cast<int>(std::round(2 * best_p));
  for (int f = 0; f < n; ++f) {
    double best = 0;
    int arg = -1;
    for (int d = lo; d <= hi && f - d >= 0; ++d) {
      const double dev = std::log(d / best_p);
      const double c = score[static_cast<size_t>(f - d)] - kTightness * dev * dev;
      if (arg < 0 || c > best) best = c, arg = f - d;
    }
    score[static_cast<size_t>(f)] = on[static_cast<size_t>(f)] + (arg >= 0 ? best : 0.0);
    back[static_cast<size_t>(f)] = arg;
  }
  int end = n - 1;
  for (int f = std::max(0, n - static_cast<int>(best_p)); f < n; ++f)
    if (score[static_cast<size_t>(f)] > score[static_cast<size_t>(end)]) end = f;
  std::vector<int> frames;
  for (int f = end; f >= 0; f = back[static_cast<size_t>(f)]) frames.push_back(f);
  std::reverse(frames.begin(), frames.end());

  BeatEstimate est;
  BeatList& b = est.beats;
  b.source = source;
  for (int f : frames) {
    // Sub-frame position of the peak: parabola through the three samples.
    double t = f;
    if (f > 0 && f + 1 < n) {
      const double y0 = on[static_cast<size_t>(f - 1)], y1 = on[static_cast<size_t>(f)], y2 = on[static_cast<size_t>(f + 1)];
      const double den = y0 - 2 * y1 + y2;
      if (den < 0) t += std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5);
    }
    b.times.push_back(start_s + t / rate);
  }
  // Tempo: least-squares slope of beat time over beat index.
  const double m = static_cast<double>(b.times.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < b.times.size(); ++i) {
    sx += static_cast<double>(i), sy += b.times[i], sxx += static_cast<double>(i * i), sxy += static_cast<double>(i) * b.times[i];
  }
  est.bpm = 60.0 / ((m * sxy - sx * sy) / (m * sxx - sx * sx));
  est.confidence = std::clamp(best_score / 4, 0.0, 1.0);

  // Downbeat: the bar position whose beats are strongest on average.
  double best_acc = -1e300;
  for (int d = 0; d < beats_per_bar && d < static_cast<int>(frames.size()); ++d) {
    double acc = 0;
    int cnt = 0;
    for (size_t i = static_cast<size_t>(d); i < frames.size(); i += static_cast<size_t>(beats_per_bar))
      acc += on[static_cast<size_t>(frames[i])], ++cnt;
    if (acc / cnt > best_acc) best_acc = acc / cnt, b.downbeat = d;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, "tempo %.2f BPM (searched %.0f-%.0f%s), confidence %.2f; downbeat guessed at the strongest beat of the bar",
                est.bpm, min_bpm, max_bpm, doubled ? ", motion period read as two beats" : "", est.confidence);
  b.notes.emplace_back(buf);
  return est;
}

BeatEstimate estimate_beats_from_motion(const Recording& r, int beats_per_bar, double min_bpm, double max_bpm) {
  // Onset strength: how far the speed dips below its local mean (over one
  // slowest beat), so slow swells of activity do not mask the beat.
  std::vector<double> o = above_local_mean(body_speed(r), static_cast<int>(60.0 / min_bpm * r.frame_rate_hz / 2));
  for (double& v : o) v = -v;
  BeatEstimate est = beats_from_onset_strength(o, r.frame_rate_hz, frame_time(r, 0), beats_per_bar, min_bpm, max_bpm, true, r.source.path);
  est.beats.source = "beats estimated from " + r.source.path;
  return est;
}

}  // namespace tga
