// The song played in step with the dance (PortAudio), when an output
// device exists: the viewer sets the dance time each frame, the audio
// callback plays from the song time it maps to.
#pragma once
#include <atomic>
#include <memory>
#include <string>

#include "tga/audio_beats.h"

struct PaStreamCallbackTimeInfo;  // portaudio.h

namespace ginga_view {

class SongPlayer {
 public:
  // Decodes the song; `status()` says why it is silent if no device opens.
  SongPlayer(const std::string& path, double song_offset_s);
  ~SongPlayer();
  SongPlayer(const SongPlayer&) = delete;
  SongPlayer& operator=(const SongPlayer&) = delete;
  bool playing_audio() const { return stream_ != nullptr; }
  const std::string& status() const { return status_; }
  // Dance time and whether it runs at normal speed (else the song is muted).
  void sync(double dance_time_s, bool running);

 private:
  static int callback(const void*, void* out, unsigned long frames, const PaStreamCallbackTimeInfo*,
                      unsigned long flags, void* self);
  tga::AudioSamples audio_;
  double offset_s_;
  std::atomic<long long> position_{0};  // next sample to play
  std::atomic<bool> running_{false};
  void* stream_ = nullptr;
  bool initialised_ = false;
  std::string status_;
};

// The sample of the song heard at a dance time (clamped to the song).
long long song_sample_at(double dance_time_s, double song_offset_s, int samplerate, size_t samples);

}  // namespace ginga_view
