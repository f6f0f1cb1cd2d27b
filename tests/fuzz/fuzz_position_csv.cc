// libFuzzer target: the joint-position CSV reader, then resampling to 100 Hz.
#include "fuzz_util.h"
#include "tga/position_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::run([&] {
    tga::resample(tga::parse_position_csv(fuzz::text(data, size), "fuzz.csv", std::nullopt, std::nullopt), 100);
  });
}
