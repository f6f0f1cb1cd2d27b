// libFuzzer target: landmark maps (robot bodies/sites for the TGA-20
// joints), read against the small humanoid.
#include "fuzz_util.h"
#include "retarget/robot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const retarget::ModelPtr robot = retarget::load_model(GINGA_SOURCE_DIR "/models/ginga_mini/ginga_mini.xml");
  if (size == 0) return 0;
  const retarget::MapCoverage coverage = data[0] & 1 ? retarget::MapCoverage::partial : retarget::MapCoverage::complete;
  return fuzz::run(
      [&] { retarget::parse_landmark_map(fuzz::text(data + 1, size - 1), "fuzz.map.yaml", robot.get(), coverage); });
}
