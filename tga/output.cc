#include "tga/output.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <utility>

#include "tga/error.h"

namespace tga {

namespace {

// Live temporary paths, for the signal handler: fixed slots of owned C
// strings, claimed and released atomically (no allocation in the handler).
constexpr int kTempSlots = 64;
std::atomic<char*> g_temp[kTempSlots];

int claim_slot(const std::string& path) {
  char* copy = ::strdup(path.c_str());
  for (int i = 0; i < kTempSlots && copy; ++i) {
    char* expected = nullptr;
    if (g_temp[i].compare_exchange_strong(expected, copy)) return i;
  }
  std::free(copy);  // more than kTempSlots at once: not cleaned on a signal (found on the next run)
  return -1;
}

void release_slot(int slot) {
  if (slot >= 0) std::free(g_temp[slot].exchange(nullptr));
}

void unlink_temporaries() {
  for (auto& slot : g_temp)
    if (char* p = slot.load()) ::unlink(p);
}

extern "C" void remove_temporaries_and_reraise(int sig) {
  unlink_temporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

std::string error_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// A temporary beside `path` (path.ginga-tmp.XXXXXX + suffix), open, held under
// flock and registered for the signal handler. Retried if a cleaner of
// another run removed it between its creation and the lock.
struct HeldTemporary {
  std::string name;
  int fd = -1, slot = -1;
};

HeldTemporary create_held_temporary(const std::string& path, const std::string& suffix) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    HeldTemporary t{path + ".ginga-tmp.XXXXXX" + suffix};
    t.fd = ::mkstemps(t.name.data(), static_cast<int>(suffix.size()));
    if (t.fd < 0) throw InputError(path, 0, error_text("cannot create output"));
    struct stat st {};
    if (::flock(t.fd, LOCK_EX) == 0 && ::fstat(t.fd, &st) == 0 && st.st_nlink > 0) {
      t.slot = claim_slot(t.name);
      ::fchmod(t.fd, 0644);  // mkstemp creates 0600; outputs are ordinary files
      return t;
    }
    ::close(t.fd);
  }
  throw InputError(path, 0,
                   "cannot create output: its temporary keeps disappearing (another ginga cleaning this folder?)");
}

void drop(HeldTemporary& t, bool unlink) {
  if (unlink) ::unlink(t.name.c_str());
  if (t.fd >= 0) ::close(t.fd);
  release_slot(t.slot);
  t.fd = t.slot = -1;
}

void write_all(HeldTemporary& t, const std::string& path, const std::string& content) {
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(t.fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path, 0, error_text("write failed"));
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(t.fd) != 0) throw InputError(path, 0, error_text("write failed"));
}

// Is `name` the temporary of `base`: base.ginga-tmp. + 6 letters or digits, then
// nothing or a suffix starting with '.'?
bool is_temporary_of(const std::string& name, const std::string& base) {
  const std::string head = base + ".ginga-tmp.";
  if (name.size() < head.size() + 6 || name.compare(0, head.size(), head) != 0) return false;
  for (size_t i = head.size(); i < head.size() + 6; ++i)
    if (!std::isalnum(static_cast<unsigned char>(name[i]))) return false;
  return name.size() == head.size() + 6 || name[head.size() + 6] == '.';
}

std::string folder_of(const std::string& path) {
  const std::string::size_type slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

// Removes `file` if it is a regular file no live writer holds.
bool remove_if_unheld(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  const bool stale = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  const bool removed = stale && ::unlink(file.c_str()) == 0;
  ::close(fd);
  return removed;
}

}  // namespace

std::vector<std::string> remove_stale_temporaries(const std::string& path) {
  std::vector<std::string> removed;
  const std::string dir = folder_of(path);
  const std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return removed;
  std::vector<std::string> candidates;
  while (const dirent* e = ::readdir(d))
    if (is_temporary_of(e->d_name, base))
      candidates.push_back(base.size() == path.size() ? e->d_name : dir + "/" + e->d_name);
  ::closedir(d);
  for (const auto& c : candidates)
    if (remove_if_unheld(c)) removed.push_back(c);
  return removed;
}

void write_file_atomic(const std::string& path, const std::string& content) { write_files_atomic({{path, content}}); }

void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<HeldTemporary> temps;
  temps.reserve(files.size());
  try {
    for (const auto& [path, content] : files) {
      temps.push_back(create_held_temporary(path, ""));
      write_all(temps.back(), path, content);
    }
  } catch (...) {
    for (auto& t : temps) drop(t, true);
    throw;
  }
  // The locks are held until every rename is done: no cleaner takes a
  // temporary about to be renamed.
  for (size_t i = 0; i < files.size(); ++i) {
    if (std::rename(temps[i].name.c_str(), files[i].first.c_str()) != 0) {
      const std::string why = error_text("cannot rename output into place");
      for (size_t k = 0; k < temps.size(); ++k) drop(temps[k], k >= i);
      throw InputError(files[i].first, 0, why);
    }
  }
  for (auto& t : temps) drop(t, false);
}

void require_writable_output(const std::string& path, bool overwrite) {
  for (const auto& stale : remove_stale_temporaries(path))
    std::fprintf(stderr, "ginga: removed %s: a temporary an interrupted run left behind\n", stale.c_str());
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw InputError(path, 0, "exists and is not a regular file (a folder or device): give a file name");
    if (!overwrite) throw InputError(path, 0, "exists: give --overwrite to replace it");
    return;
  }
  const std::string dir = folder_of(path);
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(path, 0, "its folder " + dir + " does not exist");
}

TemporaryOutput::TemporaryOutput(const std::string& path, const std::string& suffix) : path_(path) {
  HeldTemporary t = create_held_temporary(path, suffix);
  name_ = t.name, fd_ = t.fd, slot_ = t.slot;
}

TemporaryOutput::~TemporaryOutput() {
  HeldTemporary t{name_, fd_, slot_};
  drop(t, fd_ >= 0);
}

void TemporaryOutput::commit() {
  if (std::rename(name_.c_str(), path_.c_str()) != 0)
    throw InputError(path_, 0, error_text("cannot rename output into place"));
  HeldTemporary t{name_, fd_, slot_};
  drop(t, false);
  fd_ = slot_ = -1;
}

ChildInputPipe::ChildInputPipe(const std::string& command) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw InputError(command, 0, error_text("cannot start"));
  // Built before the fork: the child of a threaded process only execs.
  const std::string exec_command = "exec " + command;  // the shell replaced: the death signal reaches the program
  const pid_t parent = ::getpid();
  std::signal(SIGPIPE, SIG_IGN);  // a child that stops reading is a write error (EPIPE), not ginga's silent death
  pid_ = ::fork();
  if (pid_ == 0) {
    // The child: killed when ginga dies (also if it died before the prctl).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fds[0], STDIN_FILENO);
    ::execl("/bin/sh", "sh", "-c", exec_command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[0]);
  if (pid_ < 0) {
    ::close(fds[1]);
    throw InputError(command, 0, error_text("cannot start"));
  }
  stream_ = ::fdopen(fds[1], "w");
  if (!stream_) ::close(fds[1]);
}

int ChildInputPipe::close() {
  if (stream_) std::fclose(std::exchange(stream_, nullptr));
  if (pid_ < 0) return -1;
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return r < 0 ? -1 : status;
}

ChildInputPipe::~ChildInputPipe() { close(); }

void remove_temporaries_on_signal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temporaries_and_reraise);
}

void remove_temporaries_and_exit(int code) {
  unlink_temporaries();
  std::_Exit(code);
}

}  // namespace tga
