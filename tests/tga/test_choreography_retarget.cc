// A choreography model on a robot (issue 17): accepted where a TGA model
// is, and the dance fidelity of the result.
#include <catch2/catch.hpp>

#include "retarget/pipeline.h"
#include "test_util.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;

TEST_CASE("A choreography model file retargets onto ginga_mini, with its dance fidelity", "[choreography][retarget]") {
  ReferenceDanceSpec spec;
  spec.seconds = 12;
  const ReferenceDance d = make_reference_dance(spec);
  const Recording rec =
      apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
  const ChoreographyModel m =
      analyse_choreography({make_score(rec, make_metric_grid(d.beats, d.beats_per_bar, 2))}, "samba");
  const auto dir = test_util::temp_dir("choreo-retarget");
  const std::string path = (dir / "samba.choreography.yaml").string();
  write_file_atomic(path, format_choreography_model(m));
  retarget::RetargetRequest q;
  q.model_path = path;
  q.robot = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  q.seconds = 4;
  const retarget::RetargetRun run = retarget::retarget_dance(q);
  CHECK(run.choreography);
  REQUIRE(run.robot_model.has_value());
  // Rescaled to the robot: the bone lengths the key-poses keep are the robot's.
  const double thigh = (run.keys.poses[3][kLeftKnee] - run.keys.poses[3][kLeftHip]).norm();
  CHECK(thigh == Approx(run.robot_model->segment_lengths[kLeftKnee]).epsilon(1e-9));
  CHECK(run.fidelity.samples > 100);
  // The arms follow the dance: their paths correlate with the human's.
  CHECK(run.fidelity.path_r[kRightWrist] > 0.5);
  CHECK(run.fidelity.amplitude_kept[kRightWrist] > 0.2);
  // Planted feet do not follow it.
  CHECK(run.fidelity.amplitude_kept[kLeftAnkle] < 0.05);
}
