// Internal to sim: a ginga JSON file of a given format and schema version,
// and typed access to its fields whose every error is one line naming the
// file and the field ("traj.json: field 'rate_hz' must be a number"), never
// nlohmann's type_error text.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "tga/error.h"

namespace sim {

// One JSON object of a file; `where` names it in errors ("" for the top
// level, "robot", "checks[3]"...).
class JsonObject {
 public:
  JsonObject(const nlohmann::json& j, const std::string& path, const std::string& where = "")
      : j_(j), path_(path), where_(where) {
    if (!j.is_object())
      throw tga::InputError(path, 0, where.empty() ? "not a JSON object" : "field '" + where + "' must be an object");
  }

  const std::string& path() const { return path_; }
  bool has(const std::string& key) const { return j_.contains(key) && !j_.at(key).is_null(); }
  std::string field(const std::string& key) const { return where_.empty() ? key : where_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw tga::InputError(path_, 0, "field '" + field(key) + "' " + what);
  }

  // The value of a required field of the given kind.
  const nlohmann::json& at(const std::string& key) const {
    if (!j_.contains(key)) fail(key, "is missing");
    return j_.at(key);
  }
  JsonObject object(const std::string& key) const {
    return JsonObject(of_kind(key, at(key).is_object(), "an object"), path_, field(key));
  }
  const nlohmann::json& array(const std::string& key) const { return of_kind(key, at(key).is_array(), "an array"); }
  double number(const std::string& key) const { return of_kind(key, at(key).is_number(), "a number").get<double>(); }
  bool boolean(const std::string& key) const { return of_kind(key, at(key).is_boolean(), "true or false").get<bool>(); }
  std::string string(const std::string& key) const {
    return of_kind(key, at(key).is_string(), "a string").get<std::string>();
  }
  long long integer(const std::string& key, long long lo, long long hi) const {
    const nlohmann::json& v = at(key);
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(key, range_text(lo, hi));
    if (!v.is_number_integer()) fail(key, "must be an integer");
    const long long x = v.get<long long>();
    if (x < lo || x > hi) fail(key, range_text(lo, hi));
    return x;
  }
  std::uint64_t unsigned_integer(const std::string& key) const {
    return of_kind(key, at(key).is_number_unsigned(), "an integer >= 0").get<std::uint64_t>();
  }
  std::vector<double> numbers(const std::string& key) const {
    return list<double>(key, &nlohmann::json::is_number, "a number");
  }
  std::vector<std::string> strings(const std::string& key) const {
    return list<std::string>(key, &nlohmann::json::is_string, "a string");
  }

  // Optional fields: the fallback when absent (or null), else of the kind.
  double number_or(const std::string& key, double fallback) const { return has(key) ? number(key) : fallback; }
  bool boolean_or(const std::string& key, bool fallback) const { return has(key) ? boolean(key) : fallback; }
  std::string string_or(const std::string& key, const std::string& fallback) const {
    return has(key) ? string(key) : fallback;
  }

 private:
  const nlohmann::json& of_kind(const std::string& key, bool ok, const char* kind) const {
    if (!ok) fail(key, std::string("must be ") + kind);
    return j_.at(key);
  }
  static std::string range_text(long long lo, long long hi) {
    return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  template <class T>
  std::vector<T> list(const std::string& key, bool (nlohmann::json::*is)() const noexcept, const char* kind) const {
    std::vector<T> out;
    const nlohmann::json& a = array(key);
    for (size_t i = 0; i < a.size(); ++i) {
      if (!(a[i].*is)()) fail(key + "[" + std::to_string(i) + "]", std::string("must be ") + kind);
      out.push_back(a[i].get<T>());
    }
    return out;
  }

  const nlohmann::json& j_;
  std::string path_, where_;
};

// The parsed object; tga::InputError for invalid JSON, another format
// ("not a <what> (format: <format>)") or another version.
inline nlohmann::json read_versioned_json(const std::string& path, const std::string& format, int version,
                                          const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(tga::read_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw tga::InputError(path, 0, "invalid JSON: a syntax error at byte " + std::to_string(e.byte));
  } catch (const nlohmann::json::exception&) {  // out_of_range.406 for a number like 1e999
    throw tga::InputError(path, 0, "invalid JSON: a number out of range (e.g. 1e999) or invalid text");
  }
  // A "format" or "version" of another kind is the same refusal, not a type_error.
  const bool format_ok =
      j.is_object() && j.contains("format") && j["format"].is_string() && j["format"].get<std::string>() == format;
  if (!format_ok) throw tga::InputError(path, 0, "not a " + what + " (format: " + format + ")");
  const JsonObject top(j, path);
  const long long v = top.integer("version", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (v != version) throw tga::InputError(path, 0, what + " version " + std::to_string(v) + " is not supported");
  return j;
}

}  // namespace sim
