// libFuzzer target: beat files, with and without a downbeat to pick (the
// input's first byte says which).
#include "fuzz_util.h"
#include "tga/meter.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::optional<double> downbeat = data[0] & 1 ? std::optional<double>(0.5 * (data[0] >> 1)) : std::nullopt;
  return fuzz::run([&] { tga::parse_beat_file(fuzz::text(data + 1, size - 1), "fuzz.beats.txt", downbeat); });
}
