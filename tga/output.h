// The output policy, one for every writer (write_file_atomic in
// tga/error.h is its one-file case): may a command write a file, files
// that belong together written together, and no temporary left behind by
// a signal.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace tga {

// May `path` be written? InputError if it exists and `overwrite` is false
// (naming --overwrite), if it is not a regular file (a folder, a device), or
// if its folder does not exist.
void require_writable_output(const std::string& path, bool overwrite);

// Several files that belong together (data and its sidecar): every
// temporary is written and synced first, and only then are they renamed
// into place, in the order given. Put the sidecar first: a data file is then
// never seen without its sidecar. A failure before the renames leaves
// nothing; a kill between two renames leaves only the earlier files (a
// sidecar whose data_sha256 names data that is not there).
void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& path_and_content);

// Temporary files in flight (these writers and write_file_atomic) are
// removed when the process gets SIGINT, SIGTERM or SIGHUP; the signal then
// takes its default effect. Installed once, by main().
void remove_temporaries_on_signal();

}  // namespace tga
