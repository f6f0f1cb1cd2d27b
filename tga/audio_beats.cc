#include "tga/audio_beats.h"

#include <aubio/aubio.h>
extern "C" {
#include <libavutil/log.h>
}

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "tga/error.h"

namespace tga {

bool is_audio_file(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".wav", ".flac", ".ogg", ".oga", ".aif", ".aiff", ".mp3"})
    if (ext == e) return true;
  return false;
}

namespace {

// aubio logs errors to stderr; keep the last one for our message instead.
void capture_log(sint_t level, const char_t* message, void* data) {
  if (level == AUBIO_LOG_ERR || level == AUBIO_LOG_WRN) {
    std::string& s = *static_cast<std::string*>(data);
    s = message;
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  }
}

}  // namespace

AudioSamples read_audio(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such audio file");
  static std::mutex log_lock;  // aubio's log hook is global
  const std::lock_guard<std::mutex> lock(log_lock);
  std::string aubio_error;
  aubio_log_set_function(capture_log, &aubio_error);
  // libav's decoder warnings (mp3 "Could not update timestamps ...") are
  // not the user's concern; its errors still reach aubio's message.
  av_log_set_level(AV_LOG_ERROR);
  const uint_t hop = 4096;
  std::unique_ptr<aubio_source_t, void (*)(aubio_source_t*)> src(new_aubio_source(path.c_str(), 0, hop),
                                                                 del_aubio_source);
  aubio_log_reset();
  if (!src)
    throw InputError(path, 0, "cannot read the audio" + (aubio_error.empty() ? std::string() : ": " + aubio_error));
  AudioSamples out;
  out.samplerate = static_cast<int>(aubio_source_get_samplerate(src.get()));
  std::unique_ptr<fvec_t, void (*)(fvec_t*)> in(new_fvec(hop), del_fvec);
  uint_t read = 0;
  do {
    aubio_source_do(src.get(), in.get(), &read);
    out.mono.insert(out.mono.end(), in->data, in->data + read);
  } while (read == hop);
  if (out.mono.empty()) throw InputError(path, 0, "the audio is empty");
  return out;
}

namespace {

constexpr uint_t kWindow = 1024, kHop = 512;

// A song's onset strength: aubio's spectral flux per hop (86 per second at
// 44.1 kHz).
struct OnsetStrength {
  int samplerate = 0;
  double duration_s = 0;
  std::vector<double> strength;
};

std::atomic<int> onset_decodes{0};

OnsetStrength onset_strength_of(const std::string& path) {
  ++onset_decodes;
  const AudioSamples audio = read_audio(path);
  OnsetStrength out;
  out.samplerate = audio.samplerate;
  out.duration_s = audio.duration_s();
  std::unique_ptr<aubio_pvoc_t, void (*)(aubio_pvoc_t*)> pv(new_aubio_pvoc(kWindow, kHop), del_aubio_pvoc);
  std::unique_ptr<aubio_specdesc_t, void (*)(aubio_specdesc_t*)> flux(new_aubio_specdesc("specflux", kWindow),
                                                                      del_aubio_specdesc);
  std::unique_ptr<fvec_t, void (*)(fvec_t*)> in(new_fvec(kHop), del_fvec), desc(new_fvec(1), del_fvec);
  std::unique_ptr<cvec_t, void (*)(cvec_t*)> spectrum(new_cvec(kWindow), del_cvec);
  if (!pv || !flux)
    throw InputError(path, 0, "aubio cannot analyse audio at " + std::to_string(out.samplerate) + " Hz");
  double peak = 0;
  for (float x : audio.mono) peak = std::max(peak, static_cast<double>(std::abs(x)));
  if (peak < 1e-4)
    throw InputError(path, 0, "the audio is silent (peak " + std::to_string(peak) + "): no beats to track");
  for (size_t at = 0; at < audio.mono.size(); at += kHop) {
    const size_t n = std::min<size_t>(kHop, audio.mono.size() - at);
    std::copy_n(&audio.mono[at], n, in->data);
    std::fill(in->data + n, in->data + kHop, 0.0f);  // the last block zero-padded, as aubio's sources do
    aubio_pvoc_do(pv.get(), in.get(), spectrum.get());
    aubio_specdesc_do(flux.get(), spectrum.get(), desc.get());
    out.strength.push_back(desc->data[0]);
  }
  return out;
}

// Decoding dominates tracking, and one song is tracked several times in a
// run (a job's analysis on the motion's clock, then its dance on the
// song's; every live re-synthesis in the viewer): the onset strength is
// kept per file, known by its path, size and modification time.
std::shared_ptr<const OnsetStrength> onset_strength(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code size_error, time_error;
  const auto size = fs::file_size(path, size_error);
  const auto mtime = fs::last_write_time(path, time_error);
  if (size_error || time_error)
    return std::make_shared<const OnsetStrength>(onset_strength_of(path));  // read_audio names the problem
  using Key = std::tuple<std::string, std::uintmax_t, fs::file_time_type>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const OnsetStrength>> kept;
  const Key key{fs::absolute(path).lexically_normal().string(), size, mtime};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = kept.find(key); it != kept.end()) return it->second;
  }
  auto made = std::make_shared<const OnsetStrength>(onset_strength_of(path));
  const std::lock_guard<std::mutex> lock(mutex);
  if (kept.size() >= 8) kept.clear();  // a handful of songs per run; never unbounded
  kept.emplace(key, made);
  return made;
}

}  // namespace

int songs_decoded_for_beats() { return onset_decodes.load(); }

AudioBeats track_beats_from_audio(const std::string& path, double downbeat_s, int beats_per_bar, double min_bpm,
                                  double max_bpm) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const OnsetStrength> onsets = onset_strength(path);
  const std::vector<double>& strength = onsets->strength;
  const uint_t win = kWindow, hop = kHop;
  AudioBeats out;
  out.samplerate = onsets->samplerate;
  out.duration_s = onsets->duration_s;
  // The analysis window ends at each hop: its onset sits half a window back.
  const double rate = static_cast<double>(out.samplerate) / hop,
               start = -0.5 * win / out.samplerate + static_cast<double>(hop) / out.samplerate;
  const std::vector<double> o = above_local_mean(strength, static_cast<int>(60.0 / min_bpm * rate / 2));
  BeatEstimate est = beats_from_onset_strength(o, rate, start, beats_per_bar, min_bpm, max_bpm, false, path);
  out.beats = est.beats;
  out.beats.clock = BeatClock::song;
  out.bpm = est.bpm;
  out.confidence = est.confidence;
  if (!std::isnan(downbeat_s)) {
    size_t best = 0;
    for (size_t i = 1; i < out.beats.times.size(); ++i)
      if (std::abs(out.beats.times[i] - downbeat_s) < std::abs(out.beats.times[best] - downbeat_s)) best = i;
    out.beats.downbeat = static_cast<int>(best);
    out.beats.notes.push_back("downbeat: the beat nearest to " + std::to_string(downbeat_s) + " s (--downbeat)");
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BeatList beats_on_motion_clock(const BeatList& song, double offset, double start_s, double end_s, int beats_per_bar) {
  BeatList b;
  b.clock = BeatClock::motion;
  b.source = song.source;
  b.notes = song.notes;
  int first = -1;
  for (size_t i = 0; i < song.times.size(); ++i) {
    const double t = song.times[i] - offset + start_s;
    if (t < start_s || t > end_s) continue;
    const int from = static_cast<int>(i) - song.downbeat;
    if (first < 0 && ((from % beats_per_bar) + beats_per_bar) % beats_per_bar == 0)
      first = static_cast<int>(b.times.size());
    b.times.push_back(t);
  }
  b.downbeat = std::max(first, 0);
  return b;
}

namespace {

// Motion beats within tol of a song beat under the map, as index pairs.
std::vector<std::pair<size_t, size_t>> matches(const std::vector<double>& motion, const std::vector<double>& song,
                                               double rate, double offset, double tol) {
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t i = 0; i < motion.size(); ++i) {
    const double t = offset + rate * motion[i];
    const auto it = std::lower_bound(song.begin(), song.end(), t - tol);
    if (it != song.end() && *it <= t + tol) out.emplace_back(i, static_cast<size_t>(it - song.begin()));
  }
  return out;
}

// How many of them: one merge pass over both increasing lists (the search
// below asks this for every candidate map).
int count_matches(const std::vector<double>& motion, const std::vector<double>& song, double rate, double offset,
                  double tol) {
  int n = 0;
  size_t j = 0;
  for (double m : motion) {
    const double t = offset + rate * m;
    while (j < song.size() && song[j] < t - tol) ++j;
    n += j < song.size() && song[j] <= t + tol;
  }
  return n;
}

}  // namespace

ClockFit fit_clock(const std::vector<double>& motion, const std::vector<double>& song, double max_drift,
                   double max_offset_s) {
  ClockFit fit;
  fit.motion_beats = static_cast<int>(motion.size());
  if (motion.size() < 2 || song.size() < 2) return fit;
  constexpr double kTolerance = 0.07;
  // Pivot on the middle motion beat so rate and offset search independently;
  // steps small enough to move the ends by 10 ms and 5 ms.
  const double pivot = 0.5 * (motion.front() + motion.back()),
               half_span = std::max(0.5 * (motion.back() - motion.front()), 1.0);
  const double rate_step = 0.010 / half_span, shift_step = 0.005;
  int best = -1;
  double best_rate = 1, best_shift = 0;
  for (double r = 1 - max_drift; r <= 1 + max_drift + 1e-12; r += rate_step)
    for (double sh = -max_offset_s; sh <= max_offset_s + 1e-12; sh += shift_step) {
      const int n = count_matches(motion, song, r, pivot + sh - r * pivot, kTolerance);
      // Ties (a whole beat away, or nearly): the map nearest the clocks as given.
      if (n > best || (n == best && std::abs(sh) + std::abs(r - 1) * half_span <
                                        std::abs(best_shift) + std::abs(best_rate - 1) * half_span))
        best = n, best_rate = r, best_shift = sh;
    }
  fit.rate = best_rate, fit.offset_s = pivot + best_shift - best_rate * pivot;
  const auto pairs = matches(motion, song, fit.rate, fit.offset_s, kTolerance);
  if (pairs.size() >= 3) {  // least squares: song = offset + rate * motion
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = static_cast<double>(pairs.size());
    for (auto [i, j] : pairs) sx += motion[i], sy += song[j], sxx += motion[i] * motion[i], sxy += motion[i] * song[j];
    fit.rate = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    fit.offset_s = (sy - fit.rate * sx) / m;
  }
  const auto final_pairs = matches(motion, song, fit.rate, fit.offset_s, kTolerance);
  fit.matched = static_cast<int>(final_pairs.size());
  double ss = 0;
  for (auto [i, j] : final_pairs) ss += std::pow(song[j] - fit.to_song(motion[i]), 2);
  fit.residual_s = final_pairs.empty() ? 0 : std::sqrt(ss / static_cast<double>(final_pairs.size()));
  return fit;
}

double beat_f_measure(const std::vector<double>& ref, const std::vector<double>& est, double tol) {
  if (ref.empty() || est.empty()) return 0;
  // Both sorted: a greedy two-pointer match is one-to-one.
  size_t i = 0, j = 0;
  int matched = 0;
  while (i < ref.size() && j < est.size()) {
    if (std::abs(ref[i] - est[j]) <= tol)
      ++matched, ++i, ++j;
    else if (est[j] < ref[i])
      ++j;
    else
      ++i;
  }
  const double p = static_cast<double>(matched) / est.size(), r = static_cast<double>(matched) / ref.size();
  return p + r > 0 ? 2 * p * r / (p + r) : 0;
}

}  // namespace tga
