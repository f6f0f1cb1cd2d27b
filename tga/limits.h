// The bounds on every input ginga accepts (docs/formats.md "Limits"): one
// set, applied alike whether a value comes from an option, a model, a
// trajectory, a beat file or a report. A value outside them, or a request
// whose implied work exceeds them, is an InputError naming the file, the
// field and the limit, before any work starts: small hostile inputs must
// not hang, exhaust memory or convert out of range.
#pragma once
#include <cmath>
#include <cstdio>
#include <string>

#include "tga/error.h"

namespace tga::limits {

// Motion: 4 hours, at most 10 kHz and at least 1 Hz (a BVH Frame Time of
// 1e-4 .. 1 s), 1000 named points (joints, end sites, landmarks).
inline constexpr double kMaxDurationS = 4 * 3600.0;
inline constexpr double kMinRateHz = 1.0, kMaxRateHz = 10000.0;
inline constexpr int kMaxJoints = 1000;
inline constexpr int kMaxFrames = 10'000'000;
// Frames x points a recording, a resampling or a synthesis may produce
// (5e7 points: 1.2 GB of positions); the work a request implies is
// estimated against it before memory is asked for.
inline constexpr double kMaxPointSamples = 5e7;
// Meter: tempo 10..1000 BPM (beats at least 60 ms apart), 100k beats,
// bars of at most 32 beats, 100k cycles (bars).
inline constexpr double kMinBpm = 10, kMaxBpm = 1000;
inline constexpr double kMinBeatIntervalS = 60.0 / kMaxBpm;
inline constexpr int kMaxBeats = 100'000;
inline constexpr int kMaxBeatsPerBar = 32;
inline constexpr int kMaxCycles = 100'000;
// Times on any clock (beat times, --downbeat, start times): within a day.
inline constexpr double kMaxAbsTimeS = 86400;
// Lengths (offsets, positions, radii) in metres: within 1 km of the origin.
inline constexpr double kMaxAbsLengthM = 1000;

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// `v` finite and in [lo, hi], else InputError "<field>: <v> outside lo..hi <unit> (<why>)".
inline void require_range(double v, double lo, double hi, const std::string& file, int line, const std::string& field,
                          const char* unit, const char* why) {
  if (!std::isfinite(v)) throw InputError(file, line, field + ": " + num(v) + " is not a finite number");
  if (v < lo || v > hi)
    throw InputError(file, line,
                     field + ": " + num(v) + (*unit ? " " : "") + unit + " is outside " + num(lo) + " .. " + num(hi) +
                         (*unit ? " " : "") + unit + " (" + why + ", docs/formats.md Limits)");
}

inline void require_rate_hz(double hz, const std::string& file, int line, const std::string& field) {
  require_range(hz, kMinRateHz, kMaxRateHz, file, line, field, "Hz", "frame rate limit");
}
inline void require_bpm(double bpm, const std::string& file, int line, const std::string& field) {
  require_range(bpm, kMinBpm, kMaxBpm, file, line, field, "BPM", "tempo limit");
}
inline void require_time_s(double t, const std::string& file, int line, const std::string& field) {
  require_range(t, -kMaxAbsTimeS, kMaxAbsTimeS, file, line, field, "s", "time limit");
}
inline void require_length_m(double m, const std::string& file, int line, const std::string& field) {
  require_range(m, -kMaxAbsLengthM, kMaxAbsLengthM, file, line, field, "m", "length limit");
}
inline void require_count(double n, double max, const std::string& file, int line, const std::string& field,
                          const char* what) {
  require_range(n, 0, max, file, line, field, what, "count limit");
}

// The work a request implies: `duration_s` of motion at `rate_hz` for
// `points` points, refused when longer than kMaxDurationS or when it would
// produce more than kMaxPointSamples (estimated in double: no overflow).
inline void require_motion_work(double duration_s, double rate_hz, double points, const std::string& file,
                                const std::string& field) {
  if (!std::isfinite(duration_s) || duration_s > kMaxDurationS)
    throw InputError(file, 0,
                     field + ": implies " + num(duration_s) + " s of motion, more than the limit of " +
                         num(kMaxDurationS) + " s (docs/formats.md Limits)");
  const double samples = (duration_s * rate_hz + 1) * points;
  if (!(samples <= kMaxPointSamples))
    throw InputError(file, 0,
                     field + ": implies " + num(samples) + " point samples (" + num(duration_s) + " s at " +
                         num(rate_hz) + " Hz x " + num(points) + " points), more than the limit of " +
                         num(kMaxPointSamples) + " (docs/formats.md Limits)");
}

}  // namespace tga::limits
