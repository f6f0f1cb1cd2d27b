// Errors for bad input: every message names the file, the line (when there
// is one) or field, and what was expected, so tools print it as one line.
#pragma once
#include <stdexcept>
#include <string>

namespace tga {

class InputError : public std::runtime_error {
 public:
  // line <= 0: no line (e.g. a JSON field, or the file as a whole).
  InputError(const std::string& file, int line, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

// A broken invariant of ginga's own (not the input's fault): tools exit 3
// asking for a report, instead of blaming the input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// The largest input file ginga reads (motion, models, jobs, maps, reports).
inline constexpr unsigned long long kMaxInputFileBytes = 1ull << 30;

// InputError unless path is missing (the reader says so) or a regular file:
// a device or FIFO would be read without end.
void require_regular_file(const std::string& path);

// Reads a whole regular file of at most kMaxInputFileBytes; InputError if
// it cannot be opened, is not a regular file (a device, FIFO or folder) or
// is larger.
std::string read_file(const std::string& path);

// Writes through a temporary file in the same folder and renames it over
// `path`, so a reader never sees a half-written file.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace tga
