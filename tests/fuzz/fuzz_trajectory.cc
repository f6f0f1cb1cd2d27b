// libFuzzer target: trajectory JSON files (ginga retarget's output), then
// the check against the small humanoid's layout.
#include "fuzz_util.h"
#include "retarget/robot.h"
#include "sim/sim.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const retarget::ModelPtr robot = retarget::load_model(GINGA_SOURCE_DIR "/models/ginga_mini/ginga_mini.xml");
  return fuzz::run([&] {
    const std::string path = fuzz::as_file(data, size, ".json");
    retarget::require_matches_robot(robot.get(), sim::read_trajectory_json(path), path);
  });
}
