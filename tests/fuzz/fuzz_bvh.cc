// libFuzzer target: the BVH reader, then forward kinematics and resampling
// (the input's first byte picks the rate), bounded by tga/limits.h.
#include <string_view>

#include "fuzz_util.h"
#include "tga/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static constexpr double kRates[] = {0, 1e-9, 0.5, 30, 100, 120, 1000, 1e6};
  const double rate = kRates[data[0] % 8];
  return fuzz::run([&] {
    const tga::BvhClip clip =
        tga::parse_bvh(std::string_view(reinterpret_cast<const char*>(data + 1), size - 1), "fuzz.bvh");
    tga::bvh_to_recording(clip, 0.01, tga::UpAxis::y, rate);
  });
}
