#include "tga/error.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace tga {

namespace {
std::string format_message(const std::string& file, int line, const std::string& what) {
  std::string out = file;
  if (line > 0) out.append(":").append(std::to_string(line));
  return out.append(": ").append(what);
}
}  // namespace

InputError::InputError(const std::string& file, int line, const std::string& what)
    : std::runtime_error(format_message(file, line, what)), file_(file), line_(line) {}

void require_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError(path, 0, "not a regular file (a device, pipe or folder): give a file");
}

std::string read_file(const std::string& path) {
  // Only regular files of a bounded size: /dev/zero or a FIFO would be read
  // until memory runs out, a folder gives a confusing read error.
  require_regular_file(path);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (static_cast<unsigned long long>(st.st_size) > kMaxInputFileBytes)
      throw InputError(
          path, 0,
          "larger than the " + std::to_string(kMaxInputFileBytes >> 20) + " MiB ginga reads from one input file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "read error");
  return ss.str();
}

}  // namespace tga
