// Shared by the libFuzzer targets: every parser must answer any input with
// a tga::InputError (or a value), never crash, hang, leak, read out of
// bounds or let another exception escape (libFuzzer reports that as a crash).
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "tga/error.h"

namespace fuzz {

inline std::string text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// For readers that take a path: the input written to a file private to this
// process (libFuzzer -jobs runs several side by side).
inline std::string as_file(const uint8_t* data, size_t size, const char* ext) {
  const std::string path = "/tmp/ginga-fuzz-" + std::to_string(::getpid()) + ext;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

// Runs the parser; an InputError is the expected answer to a bad input.
template <typename F>
int run(F&& parse) {
  try {
    parse();
  } catch (const tga::InputError&) {
  }
  return 0;
}

}  // namespace fuzz
