#include "tools/view/song_player.h"

#include <fcntl.h>
#include <portaudio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ginga_view {

long long song_sample_at(double t, double offset, int rate, size_t samples) {
  const double s = std::floor((offset + t) * rate);
  return static_cast<long long>(std::clamp(s, 0.0, static_cast<double>(samples)));
}

namespace {
// ALSA and JACK print pages of probing errors to stderr on machines without
// a sound card; PortAudio's own result says what matters.
class QuietStderr {
 public:
  QuietStderr() : saved_(dup(2)) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, 2), close(null);
  }
  ~QuietStderr() {
    if (saved_ >= 0) dup2(saved_, 2), close(saved_);
  }

 private:
  int saved_;
};
}  // namespace

SongPlayer::SongPlayer(const std::string& path, double offset) : audio_(tga::read_audio(path)), offset_s_(offset) {
  const QuietStderr quiet;
  if (Pa_Initialize() != paNoError) {
    status_ = "no audio system: the song is not played";
    return;
  }
  initialised_ = true;
  if (Pa_GetDefaultOutputDevice() == paNoDevice) {
    status_ = "no audio output device: the song is not played";
    return;
  }
  PaStream* stream = nullptr;
  const PaError e = Pa_OpenDefaultStream(&stream, 0, 1, paFloat32, audio_.samplerate, paFramesPerBufferUnspecified,
                                         &SongPlayer::callback, this);
  if (e != paNoError || Pa_StartStream(stream) != paNoError) {
    status_ = std::string("the audio device did not open (") + Pa_GetErrorText(e) + "): the song is not played";
    if (stream) Pa_CloseStream(stream);
    return;
  }
  stream_ = stream;
  status_ = "playing " + path;
}

SongPlayer::~SongPlayer() {
  if (stream_) {
    Pa_StopStream(static_cast<PaStream*>(stream_));
    Pa_CloseStream(static_cast<PaStream*>(stream_));
  }
  if (initialised_) Pa_Terminate();
}

void SongPlayer::sync(double t, bool running) {
  const long long want = song_sample_at(t, offset_s_, audio_.samplerate, audio_.mono.size());
  // Re-seek only when the audio drifted audibly (> 40 ms) from the dance:
  // the callback's own clock is smoother than the frame loop's.
  if (!running || std::llabs(want - position_.load()) > audio_.samplerate / 25) position_ = want;
  running_ = running;
}

int SongPlayer::callback(const void*, void* out, unsigned long frames, const PaStreamCallbackTimeInfo*, unsigned long,
                         void* self) {
  auto* p = static_cast<SongPlayer*>(self);
  float* o = static_cast<float*>(out);
  std::memset(o, 0, frames * sizeof(float));
  if (!p->running_) return paContinue;
  const long long at = p->position_.load(), n = static_cast<long long>(p->audio_.mono.size());
  const long long k = std::clamp<long long>(n - at, 0, static_cast<long long>(frames));
  if (k > 0) std::memcpy(o, &p->audio_.mono[static_cast<size_t>(at)], static_cast<size_t>(k) * sizeof(float));
  p->position_ = at + static_cast<long long>(frames);
  return paContinue;
}

}  // namespace ginga_view
