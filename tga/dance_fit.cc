#include "tga/dance_fit.h"

#include <stdexcept>

namespace tga {

DanceFit fit_dance_model(const std::vector<const Recording*>& recs, const std::vector<BeatList>& beats,
                         const DanceFitOptions& o) {
  if (recs.empty() || recs.size() != beats.size())
    throw std::invalid_argument("fit_dance_model: one beat list per recording, at least one");
  DanceFit fit;
  std::vector<Score> scores;
  std::vector<MetricGrid> grids;
  for (size_t i = 0; i < recs.size(); ++i) {
    grids.push_back(make_metric_grid(beats[i], o.beats_per_bar, o.resolution));
    scores.push_back(make_score(*recs[i], grids.back()));
    fit.frames += recs[i]->frames();
  }
  fit.choreography = analyse_choreography(scores, o.style);
  fit.cycle = analyse_tga(*recs[0], grids[0], o.style);
  for (size_t i = 0; i < recs.size(); ++i) {
    // Each recording judged against its own cycle: does it repeat itself?
    fit.evidence.push_back(
        decide_model(scores[i], i == 0 ? fit.cycle : analyse_tga(*recs[i], grids[i], o.style), fit.choreography));
    if (fit.evidence.back().kind == DanceModelKind::choreography) fit.fitting = DanceModelKind::choreography;
  }
  fit.kind = o.choice == ModelChoice::fitting ? fit.fitting
             : o.choice == ModelChoice::cycle ? DanceModelKind::cycle
                                              : DanceModelKind::choreography;
  return fit;
}

DanceFit fit_dance_model(const Recording& recording, const BeatList& beats, const DanceFitOptions& options) {
  return fit_dance_model(std::vector<const Recording*>{&recording}, std::vector<BeatList>{beats}, options);
}

}  // namespace tga
