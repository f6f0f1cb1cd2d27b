#include "tools/app/input_kind.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tga/error.h"

namespace ginga_app {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

InputKind kind_of_yaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(tga::read_file(path));
  } catch (const YAML::Exception& e) {
    throw tga::InputError(path, e.mark.line + 1, "not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw tga::InputError(path, 0, "expected a job or a TGA model (a YAML mapping)");
  if (!root["format"]) return InputKind::job;
  const std::string format = root["format"].as<std::string>("");
  if (format == "ginga-tga-model") return InputKind::tga_model;
  if (format == "ginga-choreography-model")
    throw tga::InputError(path, root["format"].Mark().line + 1,
                          "a choreography model: retarget it first (ginga retarget MODEL), then check or view the "
                          "trajectory");
  throw tga::InputError(path, root["format"].Mark().line + 1,
                        "field 'format': '" + format + "' is neither a job nor a TGA model (ginga-tga-model)");
}

// Reads a JSON document only as far as its top-level `format` field: a
// trajectory is megabytes of numbers its loader parses anyway, and the
// format comes early (keys are written in order, "format" before "qpos").
class FormatField : public nlohmann::json_sax<nlohmann::json> {
 public:
  enum class Found { nothing, string, other, syntax_error, out_of_range };
  Found found = Found::nothing;
  std::string format;
  size_t error_byte = 0;

  bool null() override { return value(false); }
  bool boolean(bool) override { return value(false); }
  bool number_integer(number_integer_t) override { return value(false); }
  bool number_unsigned(number_unsigned_t) override { return value(false); }
  bool number_float(number_float_t, const string_t&) override { return value(false); }
  bool string(string_t& s) override {
    if (format_next_) format = s;
    return value(true);
  }
  bool binary(binary_t&) override { return value(false); }
  bool start_object(std::size_t) override { return open(); }
  bool end_object() override { return --depth_, true; }
  bool start_array(std::size_t) override { return open(); }
  bool end_array() override { return --depth_, true; }
  bool key(string_t& k) override {
    format_next_ = depth_ == 1 && k == "format";
    return true;
  }
  bool parse_error(std::size_t byte, const std::string&, const nlohmann::detail::exception& e) override {
    found = e.id == 406 ? Found::out_of_range : Found::syntax_error, error_byte = byte;  // 406: a number like 1e999
    return false;
  }

 private:
  // False stops the parse: the field has been read.
  bool value(bool is_string) {
    if (!format_next_) return true;
    found = is_string ? Found::string : Found::other;
    return false;
  }
  bool open() {
    if (format_next_) return value(false);
    return ++depth_, true;
  }
  int depth_ = 0;
  bool format_next_ = false;
};

InputKind kind_of_json(const std::string& path) {
  FormatField field;
  nlohmann::json::sax_parse(tga::read_file(path), &field);
  switch (field.found) {
    case FormatField::Found::syntax_error:
      throw tga::InputError(path, 0, "not JSON: a syntax error at byte " + std::to_string(field.error_byte));
    case FormatField::Found::out_of_range:
      throw tga::InputError(
          path, 0,
          "not JSON ginga can read: a number out of range (e.g. 1e999) at byte " + std::to_string(field.error_byte));
    case FormatField::Found::nothing: return InputKind::recording;
    case FormatField::Found::other:
      throw tga::InputError(path, 0, "field 'format' must be a string (a trajectory's is 'ginga-trajectory')");
    case FormatField::Found::string: break;
  }
  if (field.format == "ginga-trajectory") return InputKind::trajectory;
  throw tga::InputError(
      path, 0, "field 'format': '" + field.format + "' is not a ginga trajectory (nor a job, a model or a recording)");
}

}  // namespace

const char* name_of(InputKind kind) {
  switch (kind) {
    case InputKind::job: return "job";
    case InputKind::tga_model: return "TGA model";
    case InputKind::trajectory: return "trajectory";
    case InputKind::recording: return "recording";
  }
  return "?";
}

InputKind kind_of_input(const std::string& path) {
  if (fs::is_directory(path)) return InputKind::recording;
  tga::require_regular_file(path);
  const std::string ext = lower_extension(path);
  if (ext == ".yaml" || ext == ".yml") return kind_of_yaml(path);
  if (ext == ".json") return kind_of_json(path);
  if (ext == ".bvh" || ext == ".csv") return InputKind::recording;
  throw tga::InputError(path, 0,
                        "not a ginga input: give a job or model (.yaml), a trajectory (.json), or a recording (.bvh "
                        ".csv .json, a folder)");
}

}  // namespace ginga_app
