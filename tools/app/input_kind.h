// What kind of file an input is (ginga view, render and check): a job, a
// TGA model, a trajectory or a raw recording (BVH, CSV, JSON or a
// music-to-dance folder), decided by parsing the file, not by its name alone.
#pragma once
#include <string>

namespace ginga_app {

enum class InputKind { job, tga_model, trajectory, recording };
const char* name_of(InputKind kind);

// YAML: its `format` field (ginga-tga-model: a model; none: a job); JSON:
// its `format` field (ginga-trajectory: a trajectory; another ginga format
// is refused, named; none: a recording); BVH, CSV, a folder: a recording.
// tga::InputError naming the file (and the format's line) otherwise.
InputKind kind_of_input(const std::string& path);

}  // namespace ginga_app
