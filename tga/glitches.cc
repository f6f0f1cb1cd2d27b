#include "tga/glitches.h"

#include <algorithm>

namespace tga {

GlitchReport find_glitches(const Recording& r, double max_speed_mps, double max_bone_jump_m) {
  GlitchReport out;
  const int n = r.frames(), J = r.joints();
  std::vector<char> speed(static_cast<size_t>(std::max(n, 0)), 0), bone(static_cast<size_t>(std::max(n, 0)), 0);
  const bool tga20 = J == kTga20JointCount;
  for (int f = 1; f < n; ++f)
    for (int j = 0; j < J; ++j) {
      const double v = (r.at(f, j) - r.at(f - 1, j)).norm() * r.frame_rate_hz;
      if (v > out.fastest_mps) out.fastest_mps = v, out.fastest_frame = f, out.fastest_joint = j;
      if (v > max_speed_mps) speed[static_cast<size_t>(f - 1)] = speed[static_cast<size_t>(f)] = 1;
    }
  // Bones: a length that changes by more than max_bone_jump_m from one frame to the next.
  for (int f = 1; tga20 && f < n; ++f)
    for (int j = 1; j < J; ++j) {
      const int p = tga20_parent(j);
      if (std::abs((r.at(f, j) - r.at(f, p)).norm() - (r.at(f - 1, j) - r.at(f - 1, p)).norm()) > max_bone_jump_m)
        bone[static_cast<size_t>(f)] = 1;
    }
  for (int f = 0; f < n; ++f) {
    out.speed_frames += speed[static_cast<size_t>(f)];
    out.bone_frames += bone[static_cast<size_t>(f)];
    if (speed[static_cast<size_t>(f)] || bone[static_cast<size_t>(f)]) out.frames.push_back(f);
  }
  return out;
}

int repair_glitches(Recording& r, const std::vector<int>& frames) {
  const int n = r.frames(), J = r.joints();
  std::vector<char> bad(static_cast<size_t>(std::max(n, 0)), 0);
  for (int f : frames)
    if (f >= 0 && f < n) bad[static_cast<size_t>(f)] = 1;
  if (std::count(bad.begin(), bad.end(), 1) == n) return 0;  // nothing good to interpolate from
  int replaced = 0;
  for (int f = 0; f < n;) {
    if (!bad[static_cast<size_t>(f)]) {
      ++f;
      continue;
    }
    int g = f;
    while (g < n && bad[static_cast<size_t>(g)]) ++g;  // frames f..g-1 are glitched
    const int a = f - 1, b = g;                        // the good frames around them (-1 or n: none)
    for (int k = f; k < g; ++k) {
      const double w = a < 0 ? 1.0 : b >= n ? 0.0 : static_cast<double>(k - a) / (b - a);
      for (int j = 0; j < J; ++j) r.at(k, j) = (1 - w) * r.at(a < 0 ? b : a, j) + w * r.at(b >= n ? a : b, j);
    }
    replaced += g - f;
    f = g;
  }
  return replaced;
}

}  // namespace tga
