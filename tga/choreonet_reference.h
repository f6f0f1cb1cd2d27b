// ChoreoNet's choreographic-unit annotations (Ye et al., ACM MM 2020) as
// the reference a choreography model's units are reported against (issue
// 17; docs/method.md s.5a): per dance its units (CAUs) and the beats of
// each, from start_pos to end_pos (25 fps music frames, the clock a
// music-to-dance recording plays on). They are counts, not beat times:
// the boundaries sit on a constant-tempo grid from start_pos, 0.08-0.22 s
// off the song's onsets (the shared data's README), well inside the
// +-1 beat tolerance.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tga/choreography.h"

namespace tga {

struct ChoreoNetAnnotation {
  std::string dance, file;        // e.g. "DANCE_C_2", the annotation file holding it
  double start_s = 0, end_s = 0;  // start_pos / 25, end_pos / 25
  std::vector<std::string> movements;
  std::vector<double> beats;  // per unit
  double beat_s() const;      // the span over the beats counted
  // The units' starts and the last one's end, on that constant tempo.
  std::vector<double> boundaries_s() const;
};

// The annotation of a music-to-dance recording (its folder, or a file in
// it): the folder's name looked up in the *.json of choreonet_annotations/
// beside the folder. None when there is no such folder or entry;
// InputError for a file that is not ChoreoNet's format.
std::optional<ChoreoNetAnnotation> find_choreonet_annotation(const std::string& recording_path);

struct ChoreoNetReport {
  std::string file;         // the annotation's file
  int reference_units = 0;  // ChoreoNet's units in the dance
  int placed_units = 0;     // the model's units placed in the dance (bars and half-bars)
  // Boundaries: the placed units' starts and the dance's end, against
  // ChoreoNet's units' starts and end_pos, matched one to one within +-1
  // beat of the annotation's tempo (tga::beat_f_measure).
  double boundary_f = 0;
  double run_boundary_f = 0;  // the starts of runs of one unit, the same way
  int repeat_pairs = 0;       // an annotated movement's later occurrences, paired with its first,
                              // both found at a placed unit's start (within +-1 beat)
  int repeats_same_unit = 0;  // of those, the pairs in the same unit
  double repeat_share() const { return repeat_pairs ? static_cast<double>(repeats_same_unit) / repeat_pairs : 0; }
  std::string line() const;  // one line with the figures
};

// The model's dance `dance` (analysed from `score`) against the annotation.
ChoreoNetReport choreonet_report(const ChoreoNetAnnotation& annotation, const Score& score,
                                 const ChoreographyModel& model, int dance = 0);

}  // namespace tga
