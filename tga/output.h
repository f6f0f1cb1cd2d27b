// The output policy, one for every writer (implemented in tga/output.cc
// with write_file_atomic): may a command write a file, files that belong
// together written together, no temporary left behind by a signal, and
// those a kill left behind found on the next run.
//
// Temporaries are named `OUTPUT.ginga-tmp.XXXXXX` (a suffix may follow, e.g.
// `.mp4` for ffmpeg) in the output's folder, and are held under an
// exclusive flock(2) while their writer lives: a temporary of that name
// that nobody holds was left by a killed run.
#pragma once
#include <sys/types.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace tga {

// May `path` be written? InputError if it exists and `overwrite` is false
// (naming --overwrite), if it is not a regular file (a folder, a device), or
// if its folder does not exist. Temporaries of `path` left by a killed run
// are removed first, each reported on stderr.
void require_writable_output(const std::string& path, bool overwrite);

// The temporaries of `path` no live writer holds (see above): removed, and
// their names returned.
std::vector<std::string> remove_stale_temporaries(const std::string& path);

// Several files that belong together (data and its sidecar): every
// temporary is written and synced first, and only then are they renamed
// into place, in the order given. Put the sidecar first: a data file is then
// never seen without its sidecar. A failure before the renames leaves
// nothing; a kill between two renames leaves only the earlier files (a
// sidecar whose data_sha256 names data that is not there).
void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& path_and_content);

// A temporary for `path` that another process fills (ffmpeg): created
// empty and held (see above), removed by the destructor and by signals
// unless commit() renamed it over `path`.
class TemporaryOutput {
 public:
  TemporaryOutput(const std::string& path, const std::string& suffix);
  ~TemporaryOutput();
  TemporaryOutput(const TemporaryOutput&) = delete;
  TemporaryOutput& operator=(const TemporaryOutput&) = delete;
  const std::string& name() const { return name_; }
  void commit();  // InputError naming the output if the rename fails

 private:
  std::string path_, name_;
  int fd_ = -1, slot_ = -1;
};

// `sh -c "exec COMMAND"` with its standard input a pipe, as
// popen(COMMAND, "w"), but the child dies with ginga (PR_SET_PDEATHSIG): a
// killed render leaves no ffmpeg finishing its file. COMMAND is one program
// with its arguments and redirections (exec replaces the shell by it). close() waits and returns the exit status
// (as pclose), -1 if it could not be waited for.
class ChildInputPipe {
 public:
  explicit ChildInputPipe(const std::string& command);  // InputError naming the command if it cannot start
  ~ChildInputPipe();
  ChildInputPipe(const ChildInputPipe&) = delete;
  ChildInputPipe& operator=(const ChildInputPipe&) = delete;
  FILE* stream() const { return stream_; }
  pid_t pid() const { return pid_; }
  int close();

 private:
  FILE* stream_ = nullptr;
  pid_t pid_ = -1;
};

// Temporary files in flight (these writers and write_file_atomic) are
// removed when the process gets SIGINT, SIGTERM or SIGHUP; the signal then
// takes its default effect. Installed once, by main().
void remove_temporaries_on_signal();
// The same for an error that cannot unwind (MuJoCo's mju_error, called
// from C): temporaries removed, then _Exit(code).
[[noreturn]] void remove_temporaries_and_exit(int code);

}  // namespace tga
