// Small helpers shared by the tests.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "tga/error.h"

namespace test_util {

// A fresh folder under the system temp dir for one test, private to this
// process (ctest -j runs the test cases of one file side by side).
inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("ginga-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

// The message of the InputError that f throws, or "no error".
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const tga::InputError& e) {
    return e.what();
  }
  return "no error";
}

// The element of `items` named `name` (its .name); throws if none, which
// fails the test that asked.
template <class Items>
const typename Items::value_type& named(const Items& items, const std::string& name) {
  for (const auto& x : items)
    if (x.name == name) return x;
  throw std::runtime_error("no element named '" + name + "'");
}

inline std::string shared_data(const std::string& rel) { return std::string(GINGA_SHARED_DATA) + "/" + rel; }

}  // namespace test_util
