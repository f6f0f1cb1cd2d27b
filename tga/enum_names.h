// An enum's values with their names in files, options and reports. One
// table per enum serves printing, parsing and the list of names an error
// offers, so a new value is one line and no name is spelled twice.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tga {

template <class E, size_t N>
struct EnumNames {
  std::array<std::pair<E, const char*>, N> entries;

  // The value's name (the first entry's for a value not in the table).
  constexpr const char* name(E value) const {
    for (const auto& [e, n] : entries)
      if (e == value) return n;
    return entries[0].second;
  }
  // nullopt: not one of the names (exact, case-sensitive).
  std::optional<E> parse(std::string_view text) const {
    for (const auto& [e, n] : entries)
      if (text == n) return e;
    return std::nullopt;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& entry : entries) out.emplace_back(entry.second);
    return out;
  }
  // "a, b, c": for messages.
  std::string list() const {
    std::string out;
    for (const auto& entry : entries) out += (out.empty() ? "" : ", ") + std::string(entry.second);
    return out;
  }
};

}  // namespace tga
