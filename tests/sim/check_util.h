// Reading a check report in the simulation tests.
#pragma once
#include <string>

#include "sim/sim.h"
#include "test_util.h"

namespace test_util {

inline const sim::Check& check(const sim::CheckReport& r, const std::string& name) { return named(r.checks, name); }

// The failing checks with their details, for a test's INFO.
inline std::string failures(const sim::CheckReport& r) {
  std::string out;
  for (const auto& c : r.checks)
    if (!c.pass) out += c.name + ": " + c.detail + "; ";
  return out;
}

}  // namespace test_util
