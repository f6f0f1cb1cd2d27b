// Which dance model fits recordings (docs/method.md s.5a): the TGA cycle
// model or a choreography model, decided once here for every command
// (ginga analyze, jobs with a recording, ginga dance). Both models are
// analysed on the recordings' metric grids; the verdict per recording is
// decide_model's.
#pragma once
#include <string>
#include <vector>

#include "tga/choreography.h"
#include "tga/meter.h"

namespace tga {

// fitting: the model the evidence names (a choreography when any
// recording is one); cycle, choreography: that model, whatever it says.
enum class ModelChoice { fitting, cycle, choreography };

struct DanceFitOptions {
  int beats_per_bar = 4, resolution = 4;
  std::string style;
  ModelChoice choice = ModelChoice::fitting;
};

struct DanceFit {
  DanceModelKind kind = DanceModelKind::cycle;     // the model kept
  DanceModelKind fitting = DanceModelKind::cycle;  // the one the evidence names
  TgaModel cycle;                                  // from the first recording (one cycle cannot average several dances)
  ChoreographyModel choreography;                  // one vocabulary over all recordings
  std::vector<ModelEvidence> evidence;             // per recording, in order
  int frames = 0;                                  // the recordings' frames, together
  bool forced() const { return kind != fitting; }
};

// One beat list per recording (same count, at least one). Throws what the
// grids and analyses throw (tga::InputError for beats that do not cover a bar).
DanceFit fit_dance_model(const std::vector<const Recording*>& recordings, const std::vector<BeatList>& beats,
                         const DanceFitOptions& options);
DanceFit fit_dance_model(const Recording& recording, const BeatList& beats, const DanceFitOptions& options);

}  // namespace tga
