// libFuzzer target: job files (retarget/job.h). The job is written into a
// private copy of the repository's layout (scenes/ beside models/, by
// symlinks), so the shipped jobs' relative paths resolve as they do in CI.
#include <filesystem>

#include "fuzz_util.h"
#include "tools/app/job.h"

namespace {

std::string job_dir() {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("ginga-fuzz-job-" + std::to_string(::getpid()));
  fs::create_directories(root / "scenes");
  const fs::path src = GINGA_SOURCE_DIR;
  std::error_code ec;
  fs::create_directory_symlink(src / "models", root / "models", ec);
  for (const auto& e : fs::directory_iterator(src / "scenes"))
    fs::create_symlink(e.path(), root / "scenes" / e.path().filename(), ec);
  return (root / "scenes").string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = job_dir();
  const std::string path = dir + "/fuzz.job.yaml";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return fuzz::run([&] { ginga_app::load_job(path); });
}
