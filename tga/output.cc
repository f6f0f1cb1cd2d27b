#include "tga/output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "tga/error.h"

namespace tga {

namespace {

// Live temporary paths, for the signal handler: fixed slots of owned C
// strings, claimed and released atomically (no allocation in the handler).
constexpr int kTempSlots = 64;
std::atomic<char*> g_temp[kTempSlots];

class LiveTemp {
 public:
  explicit LiveTemp(const std::string& path) {
    char* copy = ::strdup(path.c_str());
    for (int i = 0; i < kTempSlots && copy; ++i) {
      char* expected = nullptr;
      if (g_temp[i].compare_exchange_strong(expected, copy)) {
        slot_ = i;
        return;
      }
    }
    std::free(copy);  // more than kTempSlots at once: not cleaned on a signal
  }
  ~LiveTemp() {
    if (slot_ >= 0) std::free(g_temp[slot_].exchange(nullptr));
  }
  LiveTemp(const LiveTemp&) = delete;
  LiveTemp& operator=(const LiveTemp&) = delete;

 private:
  int slot_ = -1;
};

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (auto& slot : g_temp)
    if (char* p = slot.load()) ::unlink(p);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// A synced temporary beside `path` holding `content`; its name, registered.
std::string write_temporary(const std::string& path, const std::string& content,
                            std::vector<std::unique_ptr<LiveTemp>>& live) {
  std::string tmpl = path + ".tmp.XXXXXX";
  int fd = mkstemp(tmpl.data());
  if (fd < 0) throw InputError(path, 0, std::string("cannot create output: ") + std::strerror(errno));
  live.push_back(std::make_unique<LiveTemp>(tmpl));
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      ::unlink(tmpl.c_str());
      throw InputError(path, 0, std::string("write failed: ") + std::strerror(err));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int err = errno;
    ::unlink(tmpl.c_str());
    throw InputError(path, 0, std::string("write failed: ") + std::strerror(err));
  }
  // mkstemp creates 0600; outputs are ordinary files.
  ::chmod(tmpl.c_str(), 0644);
  return tmpl;
}

}  // namespace

void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<LiveTemp>> live;
  std::vector<std::string> temps;
  try {
    for (const auto& [path, content] : files) temps.push_back(write_temporary(path, content, live));
  } catch (...) {
    for (const auto& t : temps) ::unlink(t.c_str());
    throw;
  }
  for (size_t i = 0; i < files.size(); ++i) {
    if (std::rename(temps[i].c_str(), files[i].first.c_str()) != 0) {
      int err = errno;
      for (size_t k = i; k < temps.size(); ++k) ::unlink(temps[k].c_str());
      throw InputError(files[i].first, 0, std::string("cannot rename output into place: ") + std::strerror(err));
    }
  }
}

void require_writable_output(const std::string& path, bool overwrite) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw InputError(path, 0, "exists and is not a regular file (a folder or device): give a file name");
    if (!overwrite) throw InputError(path, 0, "exists: give --overwrite to replace it");
    return;
  }
  const std::string::size_type slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(path, 0, "its folder " + dir + " does not exist");
}

void remove_temporaries_on_signal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temporaries_and_reraise);
}

}  // namespace tga
