// libFuzzer target: the BVH reader must reject any input with InputError,
// never crash, hang or read out of bounds.
#include <cstdint>
#include <string_view>

#include "tga/bvh.h"
#include "tga/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const tga::BvhClip clip = tga::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    if (clip.frames > 0 && clip.frames < 64 && clip.skeleton.joints.size() < 256) {
      tga::bvh_to_recording(clip, 0.01, tga::UpAxis::y, 0);
    }
  } catch (const tga::InputError&) {
  }
  return 0;
}
