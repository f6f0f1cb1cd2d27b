// Small helpers shared by the tests.
#pragma once
#include <filesystem>
#include <string>

namespace test_util {

// A fresh folder under the system temp dir for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("ginga-test-" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

inline std::string shared_data(const std::string& rel) { return std::string(GINGA_SHARED_DATA) + "/" + rel; }

}  // namespace test_util
