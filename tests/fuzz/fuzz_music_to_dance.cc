// libFuzzer target: the music-to-dance skeletons.json reader.
#include "fuzz_util.h"
#include "tga/position_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::run(
      [&] { tga::parse_music_to_dance_json(fuzz::text(data, size), "fuzz/skeletons.json", std::nullopt); });
}
