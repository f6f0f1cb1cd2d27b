// Reading ginga's YAML files (models, maps, hardware limits, jobs, robot
// folders) with ginga's errors: every failure one tga::InputError naming
// the file, the line and the field, with the closest valid key for a
// misspelt one. A public tga header, used by tga/, retarget/ and
// tools/app/ alike, so each file format reports errors the same way. It
// exposes yaml-cpp's types: a target including it links yaml-cpp itself.
#pragma once
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <initializer_list>
#include <new>
#include <string>
#include <vector>

#include "tga/error.h"

namespace tga {

// Levenshtein distance, for "did you mean" hints.
inline size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// A node's line, 1-based (0: unknown, e.g. a node made in memory).
inline int yaml_line(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

// The text parsed; a syntax error is an InputError naming `source` and its line.
inline YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
}

// Runs `parse` (which reads `source`), turning what yaml-cpp or the
// allocator throws (bad conversion, bad subscript, bad_alloc) into one
// InputError naming the file and line: no raw exception text reaches the user.
template <typename Parse>
auto with_yaml_errors(const std::string& source, Parse&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed file: " + e.msg);
  } catch (const std::bad_alloc&) {
    throw InputError(source, 0, "too large to hold in memory (docs/formats.md Limits)");
  }
}

// Every key of the map `n` is one of `known`, else InputError naming the
// key, its line and the closest valid key.
inline void require_known_keys(const YAML::Node& n, std::initializer_list<const char*> known, const std::string& source,
                               const std::string& where = "") {
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())
      throw InputError(source, yaml_line(kv.first),
                       "expected a field name" + (where.empty() ? std::string() : " in '" + where + "'"));
    const std::string key = kv.first.as<std::string>();
    std::string closest;
    size_t best = std::string::npos;
    for (const char* k : known) {
      if (key == k) {
        closest.clear(), best = 0;
        break;
      }
      const size_t d = edit_distance(key, k);
      if (d < best) best = d, closest = k;
    }
    if (best != 0)
      throw InputError(source, yaml_line(kv.first),
                       "unknown field '" + where + key + "'" +
                           (closest.empty() ? "" : " (did you mean '" + where + closest + "'?)"));
  }
}

}  // namespace tga
