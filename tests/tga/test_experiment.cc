#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "reference_tga20.h"
#include "test_util.h"

#include "tga/experiment.h"
#include "tga/figures.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;

namespace {
ExperimentResult experiment_on(DanceStyle style, int runs = 5) {
  const auto [d, rec] = test_util::reference_tga20(style, 30);
  ExperimentSpec es;
  es.runs = runs;
  es.style = std::string(dance_style_name(style));
  return run_experiment(rec, d.beats, d.beats_per_bar, es);
}

const ExperimentRow& row(const ExperimentResult& e, const std::string& name) { return test_util::named(e.rows, name); }
}  // namespace

TEST_CASE("The paper's trends on the reference samba and Charleston", "[experiment]") {
  for (DanceStyle style : {DanceStyle::samba, DanceStyle::charleston}) {
    const ExperimentResult e = experiment_on(style);
    INFO(experiment_markdown(e));
    REQUIRE(e.rows.size() == 11);
    CHECK(e.frames == 1500);
    CHECK(row(e, "Fixed-4").r.mean > row(e, "Fixed-1").r.mean);
    for (int res : {1, 2, 4, 8}) {
      const std::string n = std::to_string(res);
      CHECK(row(e, "Variability-" + n).v_mm2.mean > row(e, "Fixed-" + n).v_mm2.mean);
      CHECK(row(e, "Variability-" + n).v_mm2.mean < row(e, "Original").v_mm2.mean);  // far below the capture's own
    }
    // Similarity saturates at quarter-beat resolution.
    CHECK(row(e, "Fixed-8").r.mean - row(e, "Fixed-4").r.mean <= 0.02);
    CHECK(row(e, "Variability-8").r.mean - row(e, "Variability-4").r.mean <= 0.02);
    CHECK(row(e, "Fixed-4").dim == model_dimensionality(20, 3, e.beats_per_bar * 4));
    CHECK(row(e, "Fixed-1").r.std == 0);
  }
}

TEST_CASE("The experiment is reproducible and writes its tables and figures", "[experiment]") {
  const ExperimentResult a = experiment_on(DanceStyle::samba, 2), b = experiment_on(DanceStyle::samba, 2);
  CHECK(experiment_json(a) == experiment_json(b));
  const std::string md = experiment_markdown(a), csv = experiment_csv(a);
  CHECK_THAT(md, Catch::Contains("| Fixed-4 |") && Catch::Contains("0.13N") && Catch::Contains("20x3x8 = 480"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 12);
  // A reference dancer has no ChoreoNet annotation: said so, in the JSON too.
  CHECK_FALSE(a.choreonet);
  CHECK_THAT(md, Catch::Contains("ChoreoNet units: no annotations for this recording"));
  CHECK(nlohmann::json::parse(experiment_json(a))["choreonet"] == nlohmann::json{{"annotated", false}});
  const Figure f = trajectory_figure(a);
  CHECK(f.png.substr(1, 3) == "PNG");
  CHECK(f.png.size() > 20000);
  CHECK_THAT(f.svg, Catch::Contains("<svg"));
}
