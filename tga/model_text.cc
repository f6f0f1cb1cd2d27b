#include "tga/model_text.h"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace tga {

std::string exact_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string yaml_quoted(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string format_segment_lengths(const std::array<double, kTga20JointCount>& lengths) {
  std::string out = "segment_lengths_m:\n";
  for (int j = 1; j < kTga20JointCount; ++j)
    out += "  " + std::string(tga20_name(j)) + ": " + exact_number(lengths[static_cast<size_t>(j)]) + "\n";
  return out;
}

void emit_per_joint(std::string& out, const std::string& indent, const std::function<void(int joint)>& emit) {
  for (int j = 0; j < kTga20JointCount; ++j) {
    out += indent + std::string(tga20_name(j)) + ":\n";
    emit(j);
  }
}

}  // namespace tga
