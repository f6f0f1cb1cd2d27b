// The paper's experiment (section 3, Tables 1-2): the eight parameterizations
// (Fixed / Variability x resolution 1, 2, 4, 8) plus "original" (the capture
// one cycle later), each compared with the capture from its first downbeat;
// then the choreography model's rows (fixed and variability) on the same
// window, so both models are compared on any recording.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <optional>

#include "tga/choreonet_reference.h"
#include "tga/evaluation.h"
#include "tga/synthesis.h"

namespace tga {

struct ExperimentSpec {
  double seconds = 15;  // compared length (N = seconds * 100 frames)
  int runs = 10;        // syntheses per parameterization (seeds seed .. seed + runs - 1)
  uint64_t seed = 1;
  std::string style;
  int choreography_resolution = 2;  // the choreography model's rows (docs/method.md s.5a)
};

struct MeanStd {
  double mean = 0, std = 0;
};

struct ExperimentRow {
  std::string name;    // "Original", "Fixed-4", "Variability-8", ...
  int resolution = 0;  // 0 for the original
  bool variability = false;
  MeanStd r, v_mm2, e_i, bas_fact, bas_bailando, pfc;
  int dim = 0;                    // 0 for the original (20 x 3 x N)
  double reduction = 0;           // times N
  int forced = 0;                 // forced joints, summed over runs
  bool choreography = false;      // a choreography model's row (dim: the numbers it stores)
  double numbers_per_second = 0;  // numbers stored per second of dance (the capture: 20 x 3 x 100)
};

struct ExperimentResult {
  std::string recording, style;
  int beats_per_bar = 0;
  double bpm = 0;
  int frames = 0;  // N
  int cycles = 0;  // complete cycles inside the compared window
  int runs = 0;
  uint64_t seed = 0;
  double captured_v_mm2 = 0;
  std::vector<ExperimentRow> rows;
  // Kept for the figures: the models per resolution, and the captured,
  // fixed and variability (first run) sequences, centroid-relative.
  std::vector<TgaModel> models;  // resolutions 1, 2, 4, 8
  int choreography_units = 0, choreography_bars = 0;
  // The choreography model's units against ChoreoNet's annotation of the
  // recording (tga/choreonet_reference.h), when it has one.
  std::optional<ChoreoNetReport> choreonet;
  Recording captured;
  std::vector<Recording> fixed, varied;
  std::vector<double> downbeats;  // cycle boundaries of the compared window
};

// progress(done, total) is called after every synthesis.
ExperimentResult run_experiment(const Recording& tga20, const BeatList& beats, int beats_per_bar,
                                const ExperimentSpec& spec, const std::function<void(int, int)>& progress = {});

std::string experiment_markdown(const ExperimentResult& e);
std::string experiment_csv(const ExperimentResult& e);
std::string experiment_json(const ExperimentResult& e);

}  // namespace tga
