// Seeded random draws that are identical on every platform and standard
// library (std::normal_distribution is not), so a seed replays exactly.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>

namespace tga {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Standard normal (Box-Muller).
  double normal() {
    if (has_spare_) return has_spare_ = false, spare_;
    double u1 = uniform(), u2 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;  // its output sequence is fixed by the standard
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace tga
