#include "tga/experiment.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "tga/choreography.h"
#include "tga/error.h"

namespace tga {

namespace {

constexpr int kResolutions[] = {1, 2, 4, 8};

MeanStd mean_std(const std::vector<double>& x) {
  MeanStd m;
  for (double v : x) m.mean += v / static_cast<double>(x.size());
  if (x.size() > 1) {
    for (double v : x) m.std += (v - m.mean) * (v - m.mean);
    m.std = std::sqrt(m.std / static_cast<double>(x.size() - 1));
  }
  return m;
}

struct Scores {
  std::vector<double> r, v, e, fact, bailando, pfc;
};

}  // namespace

ExperimentResult run_experiment(const Recording& rec, const BeatList& beats, int B, const ExperimentSpec& spec,
                                const std::function<void(int, int)>& progress) {
  ExperimentResult e;
  e.recording = rec.source.path;
  e.style = spec.style;
  e.beats_per_bar = B;
  e.runs = spec.runs;
  e.seed = spec.seed;
  const MetricGrid beat_grid = make_metric_grid(beats, B, 1);
  if (beat_grid.cycles < 3) throw InputError(beats.source, 0, "the experiment needs at least three complete cycles");
  e.bpm = beat_grid.mean_bpm();
  // Cycle boundaries; the compared window starts at the first downbeat and
  // the original one cycle later, so N is what both can hold.
  std::vector<double> bounds;
  for (size_t i = 0; i < beat_grid.beat_times.size(); i += static_cast<size_t>(B))
    bounds.push_back(beat_grid.beat_times[i]);
  const double t0 = bounds[0], t1 = bounds[1];
  const double end = std::min(frame_time(rec, rec.frames() - 1), bounds.back());
  e.frames =
      std::min(static_cast<int>(std::lround(spec.seconds * 100)), static_cast<int>(std::floor((end - t1) * 100)) + 1);
  if (e.frames < 200)
    throw InputError(
        rec.source.path, 0,
        "too short for the experiment: need " + std::to_string(spec.seconds) + " s after the second downbeat");
  const double span = (e.frames - 1) / 100.0;
  for (double b : bounds)
    if (b <= t0 + span + 1e-9) e.downbeats.push_back(b);
  e.cycles = static_cast<int>(e.downbeats.size()) - 1;
  if (e.cycles < 2)
    throw InputError(rec.source.path, 0,
                     "the compared window (" + std::to_string(span) + " s) holds " + std::to_string(e.cycles) +
                         " complete cycle(s); the variance across cycles needs 2: compare more seconds");
  std::vector<double> shifted;  // the original's cycles: one cycle later
  for (double b : bounds)
    if (b >= t1 - 1e-9 && b <= t1 + span + 1e-9) shifted.push_back(b - (t1 - t0));
  std::vector<double> music;
  for (double b : beats.times)
    if (b >= t0 - 1e-9 && b <= t0 + span + 1e-9) music.push_back(b);

  e.captured = excerpt(rec, t0, e.frames, true);
  const Recording captured_abs = excerpt(rec, t0, e.frames, false);
  e.captured_v_mm2 = cycle_variance_mm2(e.captured, e.downbeats);
  const int total =
      1 + (1 + static_cast<int>(std::size(kResolutions))) * (1 + spec.runs);  // original, fixed once, variability runs
  int done = 0;
  auto tick = [&] {
    if (progress) progress(++done, total);
  };

  auto score = [&](const Recording& rel, const Recording& abs, const std::vector<double>& cycle_bounds,
                   const std::vector<double>& beats_in_window, const std::array<double, kTga20JointCount>* lengths,
                   Scores& s) {
    s.r.push_back(similarity_r(rel, e.captured, e.frames));
    s.v.push_back(cycle_variance_mm2(rel, cycle_bounds));
    if (lengths) s.e.push_back(interpolation_error_percent(abs, *lengths));
    const BeatAlignment ba = beat_alignment(motion_beats(abs), beats_in_window);
    s.fact.push_back(ba.fact);
    s.bailando.push_back(ba.bailando);
    s.pfc.push_back(physical_foot_contact(abs));
  };
  auto row = [](const std::string& name, int res, bool var, const Scores& s) {
    ExperimentRow r;
    r.name = name;
    r.resolution = res;
    r.variability = var;
    r.r = mean_std(s.r), r.v_mm2 = mean_std(s.v), r.bas_fact = mean_std(s.fact), r.bas_bailando = mean_std(s.bailando);
    r.pfc = mean_std(s.pfc);
    if (!s.e.empty()) r.e_i = mean_std(s.e);
    return r;
  };

  {  // Original: the capture one cycle later, on its own clock.
    Scores s;
    Recording rel = excerpt(rec, t1, e.frames, true), abs = excerpt(rec, t1, e.frames, false);
    rel.source.start_time_s = abs.source.start_time_s = t0;  // compared frame by frame with the capture
    std::vector<double> beats_shifted;
    for (double b : beats.times)
      if (b >= t1 - 1e-9 && b <= t1 + span + 1e-9) beats_shifted.push_back(b - (t1 - t0));
    score(rel, abs, shifted, beats_shifted, nullptr, s);
    e.rows.push_back(row("Original", 0, false, s));
    e.rows.back().numbers_per_second = 3.0 * kTga20JointCount * rec.frame_rate_hz;
    tick();
  }
  for (bool var : {false, true})
    for (size_t ri = 0; ri < std::size(kResolutions); ++ri) {
      const int res = kResolutions[ri];
      const MetricGrid grid = make_metric_grid(beats, B, res);
      if (!var) e.models.push_back(analyse_tga(rec, grid, spec.style));
      const TgaModel& model = e.models[ri];
      Scores s;
      int forced = 0;
      const int runs = var ? spec.runs : 1;  // fixed synthesis has no random draw
      for (int run = 0; run < runs; ++run) {
        SynthesisOptions opt;
        opt.variability = var;
        opt.seed = spec.seed + static_cast<uint64_t>(run);
        const KeyPoses keys = synthesize_key_poses(model, grid, opt);
        forced += keys.forced;
        const Recording synth = interpolate_key_poses(keys, model);
        const Recording abs = excerpt(synth, t0, e.frames, false);
        const Recording rel = normalize_to_centroid(abs).relative;
        score(rel, abs, e.downbeats, music, &model.segment_lengths, s);
        if (run == 0) (var ? e.varied : e.fixed).push_back(rel);
        tick();
      }
      ExperimentRow r = row(std::string(var ? "Variability-" : "Fixed-") + std::to_string(res), res, var, s);
      r.dim = model_dimensionality(kTga20JointCount, var ? 4 : 3, model.classes());
      r.reduction = reduction_factor(var ? 4 : 3, model.classes());
      r.forced = forced;
      r.numbers_per_second = r.dim / rec.duration();
      e.rows.push_back(r);
    }
  const MetricGrid grid = make_metric_grid(beats, B, spec.choreography_resolution);
  const Score bars = make_score(rec, grid);
  const ChoreographyModel choreo = analyse_choreography({bars}, spec.style);
  e.choreography_units = static_cast<int>(choreo.units.size()), e.choreography_bars = choreo.bars();
  if (const auto annotation = find_choreonet_annotation(rec.source.path))
    e.choreonet = choreonet_report(*annotation, bars, choreo);
  const TgaModel view = cycle_view(choreo);
  for (bool var : {false, true}) {
    Scores s;
    int forced = 0;
    for (int run = 0; run < (var ? spec.runs : 1); ++run) {
      ChoreographySynthesisOptions opt;
      opt.variability = var;
      opt.seed = spec.seed + static_cast<uint64_t>(run);
      const KeyPoses keys = synthesize_choreography(choreo, grid, opt);
      forced += keys.forced;
      const Recording abs = excerpt(interpolate_key_poses(keys, view), t0, e.frames, false);
      score(normalize_to_centroid(abs).relative, abs, e.downbeats, music, &choreo.segment_lengths, s);
      tick();
    }
    ExperimentRow r =
        row(std::string(var ? "Choreography-Variability-" : "Choreography-Fixed-") + std::to_string(grid.resolution),
            grid.resolution, var, s);
    r.choreography = true, r.forced = forced, r.dim = choreo.numbers_stored();
    r.numbers_per_second = r.dim / (grid.beat_times.back() - grid.beat_times.front());
    r.reduction = 3.0 * kTga20JointCount * rec.frame_rate_hz /
                  r.numbers_per_second;  // a constant factor: the model grows with the dance
    e.rows.push_back(r);
  }
  return e;
}

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string ms(const MeanStd& m, const char* f) { return fmt(f, m.mean) + " (" + fmt(f, m.std) + ")"; }
std::string dim_text(const ExperimentRow& r, int B, int res) {
  if (r.dim == 0) return "20x3xN";
  if (r.choreography) return std::to_string(r.dim) + " numbers";
  return "20x" + std::to_string(r.variability ? 4 : 3) + "x" + std::to_string(B * res) + " = " + std::to_string(r.dim);
}
}  // namespace

// Reductions are rounded half up, as the paper prints them (0.125 -> 0.13).
std::string experiment_markdown(const ExperimentResult& e) {
  std::string out = "Table 2 for " + e.recording + " (" + e.style + ", " + fmt("%.2f", e.bpm) + " BPM, " +
                    std::to_string(e.beats_per_bar) + " beats to the bar): N = " + std::to_string(e.frames) +
                    " frames, " + std::to_string(e.cycles) + " cycles, " + std::to_string(e.runs) + " runs (seeds " +
                    std::to_string(e.seed) + "-" + std::to_string(e.seed + static_cast<uint64_t>(e.runs) - 1) +
                    "), mean (std)\n\n";
  out += "| sequence | r | v (mm²) | Dim | Reduction | numbers/s | e_i (%) | BAS FACT | BAS Bailando | PFC |\n";
  out += "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : e.rows) {
    const std::string reduction = !r.dim           ? "0"
                                  : r.choreography ? fmt("%.0f", r.reduction) + "x"
                                                   : fmt("%.2f", std::floor(r.reduction * 100 + 0.5) / 100) + "N";
    out += "| " + r.name + " | " + ms(r.r, "%.2f") + " | " + ms(r.v_mm2, "%.2f") + " | " +
           dim_text(r, e.beats_per_bar, r.resolution) + " | " + reduction + " | " + fmt("%.0f", r.numbers_per_second) +
           " | " + (r.dim ? ms(r.e_i, "%.2f") : "-") + " | " + ms(r.bas_fact, "%.3f") + " | " +
           ms(r.bas_bailando, "%.3f") + " | " + ms(r.pfc, "%.4f") + " |\n";
  }
  out += "\nChoreography rows: " + std::to_string(e.choreography_units) + " movement units over " +
         std::to_string(e.choreography_bars) +
         " bars; Dim is the numbers the model stores, Reduction the capture's numbers per second over the model's (it "
         "grows with the dance).\n";
  out += "\n" +
         (e.choreonet ? e.choreonet->line() : std::string("ChoreoNet units: no annotations for this recording")) +
         ".\n";
  out +=
      "\nr (Eq. 7) and v (Eq. 8, a variance) on centroid-relative positions; BAS with sigma = 50 ms on "
      "kinetic-velocity minima "
      "(smoothing sigma 83 ms); PFC as EDGE at 30 fps (lower is better). Fixed syntheses are deterministic (std 0).\n";
  return out;
}

std::string experiment_csv(const ExperimentResult& e) {
  std::string out =
      "sequence,resolution,variability,r_mean,r_std,v_mm2_mean,v_mm2_std,dim,reduction_per_frame,e_i_mean,e_i_std,bas_"
      "fact_mean,bas_fact_std,"
      "bas_bailando_mean,bas_bailando_std,pfc_mean,pfc_std,forced_joints,choreography,numbers_per_second\n";
  for (const auto& r : e.rows) {
    char buf[600];
    std::snprintf(buf, sizeof buf,
                  "%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%d,%.6g,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%.6g\n",
                  r.name.c_str(), r.resolution, r.variability ? 1 : 0, r.r.mean, r.r.std, r.v_mm2.mean, r.v_mm2.std,
                  r.dim, r.reduction, r.dim ? fmt("%.6g", r.e_i.mean).c_str() : "",
                  r.dim ? fmt("%.6g", r.e_i.std).c_str() : "", r.bas_fact.mean, r.bas_fact.std, r.bas_bailando.mean,
                  r.bas_bailando.std, r.pfc.mean, r.pfc.std, r.forced, r.choreography ? 1 : 0, r.numbers_per_second);
    out += buf;
  }
  return out;
}

std::string experiment_json(const ExperimentResult& e) {
  nlohmann::json j;
  j["recording"] = e.recording;
  j["style"] = e.style;
  j["beats_per_bar"] = e.beats_per_bar;
  j["bpm"] = e.bpm;
  j["frames"] = e.frames;
  j["cycles"] = e.cycles;
  j["runs"] = e.runs;
  j["seed"] = e.seed;
  j["captured_v_mm2"] = e.captured_v_mm2;
  auto ms_json = [](const MeanStd& m) { return nlohmann::json{{"mean", m.mean}, {"std", m.std}}; };
  for (const auto& r : e.rows) {
    nlohmann::json row = {{"sequence", r.name},
                          {"resolution", r.resolution},
                          {"variability", r.variability},
                          {"r", ms_json(r.r)},
                          {"v_mm2", ms_json(r.v_mm2)},
                          {"bas_fact", ms_json(r.bas_fact)},
                          {"bas_bailando", ms_json(r.bas_bailando)},
                          {"pfc", ms_json(r.pfc)},
                          {"forced_joints", r.forced},
                          {"choreography", r.choreography},
                          {"numbers_per_second", r.numbers_per_second}};
    if (r.dim) row["dim"] = r.dim, row["reduction_per_frame"] = r.reduction, row["e_i_percent"] = ms_json(r.e_i);
    j["rows"].push_back(row);
  }
  j["choreonet"] = {{"annotated", e.choreonet.has_value()}};
  if (const auto& c = e.choreonet)
    j["choreonet"].update({{"file", c->file},
                           {"annotated_units", c->reference_units},
                           {"placed_units", c->placed_units},
                           {"boundary_f", c->boundary_f},
                           {"run_boundary_f", c->run_boundary_f},
                           {"tolerance_beats", 1},
                           {"repeat_pairs", c->repeat_pairs},
                           {"repeats_same_unit", c->repeats_same_unit}});
  return j.dump(2) + "\n";
}

}  // namespace tga
