#include "tga/audio_beats.h"

#include <aubio/aubio.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>

#include "tga/error.h"

namespace tga {

bool is_audio_file(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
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

// aubio's tracker switches between metrical levels within a song (a rumba
// at 88 BPM tracked at 176 for a while). Keep one level: the beat period
// whose intervals cover most of the song's time (its mean interval is the
// tempo: single intervals are quantised to the hop, 11.6 ms at 44.1 kHz);
// drop beats closer than 3/4 of it to the last one kept, fill gaps over
// 1.5 periods evenly.
std::vector<double> one_metrical_level(const std::vector<double>& t, double& period) {
  period = 0;
  if (t.size() < 3) return t;
  std::vector<double> iv;
  for (size_t i = 1; i < t.size(); ++i) iv.push_back(t[i] - t[i - 1]);
  double best_period = 0, best_cover = -1;
  for (double p : iv) {
    double cover = 0;
    for (double x : iv)
      if (std::abs(x - p) <= 0.04 * p) cover += x;
    if (cover > best_cover) best_cover = cover, best_period = p;
  }
  double sum = 0;
  int n = 0;
  for (double x : iv)
    if (std::abs(x - best_period) <= 0.04 * best_period) sum += x, ++n;
  period = sum / n;
  std::vector<double> kept{t[0]};
  for (size_t i = 1; i < t.size(); ++i) {
    const double gap = t[i] - kept.back();
    if (gap < 0.75 * period) continue;
    const int missing = static_cast<int>(std::round(gap / period)) - 1;
    for (int k = 1; k <= missing && gap > 1.5 * period; ++k) kept.push_back(kept.back() + gap / (missing + 1));
    kept.push_back(t[i]);
  }
  return kept;
}

}  // namespace

AudioBeats track_beats_from_audio(const std::string& path, double downbeat_s) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such audio file");
  static std::mutex log_lock;  // aubio's log hook is global
  const std::lock_guard<std::mutex> lock(log_lock);
  std::string aubio_error;
  aubio_log_set_function(capture_log, &aubio_error);
  const auto t0 = std::chrono::steady_clock::now();
  const uint_t win = 1024, hop = 512;
  std::unique_ptr<aubio_source_t, void (*)(aubio_source_t*)> src(new_aubio_source(path.c_str(), 0, hop), del_aubio_source);
  if (!src) {
    aubio_log_reset();
    throw InputError(path, 0, "cannot read the audio" + (aubio_error.empty() ? std::string() : ": " + aubio_error));
  }
  AudioBeats out;
  out.samplerate = static_cast<int>(aubio_source_get_samplerate(src.get()));
  std::unique_ptr<aubio_tempo_t, void (*)(aubio_tempo_t*)> tempo(new_aubio_tempo("default", win, hop, static_cast<uint_t>(out.samplerate)),
                                                                 del_aubio_tempo);
  std::unique_ptr<fvec_t, void (*)(fvec_t*)> in(new_fvec(hop), del_fvec), beat(new_fvec(1), del_fvec);
  aubio_log_reset();
  if (!tempo) throw InputError(path, 0, "aubio cannot track beats at " + std::to_string(out.samplerate) + " Hz");
  uint_t read = 0;
  uint64_t total = 0;
  double peak = 0;
  std::vector<double> times;
  do {
    aubio_source_do(src.get(), in.get(), &read);
    for (uint_t i = 0; i < read; ++i) peak = std::max(peak, static_cast<double>(std::abs(in->data[i])));
    aubio_tempo_do(tempo.get(), in.get(), beat.get());
    if (beat->data[0] != 0) times.push_back(aubio_tempo_get_last_s(tempo.get()));
    total += read;
  } while (read == hop);
  out.duration_s = static_cast<double>(total) / out.samplerate;
  if (total == 0) throw InputError(path, 0, "the audio is empty");
  if (peak < 1e-4) throw InputError(path, 0, "the audio is silent (peak " + std::to_string(peak) + "): no beats to track");
  if (times.size() < 4) throw InputError(path, 0, "no beats found in " + std::to_string(out.duration_s) + " s of audio");
  double period = 0;
  times = one_metrical_level(times, period);
  if (times.size() < 4 || !(period > 0)) throw InputError(path, 0, "no steady beat found in " + std::to_string(out.duration_s) + " s of audio");
  out.bpm = 60.0 / period;
  out.confidence = std::clamp(static_cast<double>(aubio_tempo_get_confidence(tempo.get())), 0.0, 1.0);
  out.beats.times = times;
  out.beats.source = path;
  if (std::isnan(downbeat_s)) {
    out.beats.downbeat = 0;
    out.beats.notes.push_back("aubio finds no downbeat: the first beat is taken as one (give --downbeat T to choose)");
  } else {
    size_t best = 0;
    for (size_t i = 1; i < times.size(); ++i)
      if (std::abs(times[i] - downbeat_s) < std::abs(times[best] - downbeat_s)) best = i;
    out.beats.downbeat = static_cast<int>(best);
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

double beat_f_measure(const std::vector<double>& ref, const std::vector<double>& est, double tol) {
  if (ref.empty() || est.empty()) return 0;
  // Both sorted: a greedy two-pointer match is one-to-one.
  size_t i = 0, j = 0;
  int matched = 0;
  while (i < ref.size() && j < est.size()) {
    if (std::abs(ref[i] - est[j]) <= tol) ++matched, ++i, ++j;
    else if (est[j] < ref[i]) ++j;
    else ++i;
  }
  const double p = static_cast<double>(matched) / est.size(), r = static_cast<double>(matched) / ref.size();
  return p + r > 0 ? 2 * p * r / (p + r) : 0;
}

}  // namespace tga
