// libFuzzer target: check reports (what export reads to decide).
#include "fuzz_util.h"
#include "sim/export.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::run([&] { sim::read_check_report(fuzz::as_file(data, size, ".check.json")); });
}
