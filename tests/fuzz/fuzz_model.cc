// libFuzzer target: both YAML models of the TGA library, the dance model
// (ginga analyze) and the skeleton map (source skeleton -> TGA-20); the
// input's first byte picks one.
#include "fuzz_util.h"
#include "tga/analysis.h"
#include "tga/skeleton_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text = fuzz::text(data + 1, size - 1);
  return fuzz::run([&] {
    if (data[0] & 1)
      tga::parse_skeleton_map(text, "fuzz.map.yaml");
    else
      tga::parse_tga_model(text, "fuzz.model.yaml");
  });
}
