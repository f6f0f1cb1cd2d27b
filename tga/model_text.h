// Writing ginga's model files (internal to tga/: the dance model in
// analysis.cc, the choreography model in choreography.cc): numbers that
// read back exactly, quoted strings, a block per TGA-20 joint.
#pragma once
#include <array>
#include <functional>
#include <string>

#include "tga/tga20.h"

namespace tga {

// 17 significant digits (as %.17g): the same double when read back.
std::string exact_number(double v);
// A YAML double-quoted scalar: a JSON string, escapes and all (bytes that
// are not UTF-8 become U+FFFD: YAML is Unicode).
std::string yaml_quoted(const std::string& s);
// "segment_lengths_m:" and a line "  <joint>: <metres>" per joint but the root.
std::string format_segment_lengths(const std::array<double, kTga20JointCount>& lengths);
// Per TGA-20 joint, in order: a line "<indent><joint>:", then what emit(joint) adds to `out`.
void emit_per_joint(std::string& out, const std::string& indent, const std::function<void(int joint)>& emit);

}  // namespace tga
