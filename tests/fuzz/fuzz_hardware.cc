// libFuzzer target: hardware.yaml (retarget/hardware.h).
#include "fuzz_util.h"
#include "retarget/hardware.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::run([&] { retarget::load_hardware_limits(fuzz::as_file(data, size, ".hardware.yaml")); });
}
