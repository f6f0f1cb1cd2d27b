// The one place where MuJoCo 2.2.2 and 3.x differ for ginga (see
// ../shared/docs/build-notes.md). Everything else uses calls both have.
#pragma once
#include <mujoco/mujoco.h>

namespace retarget::compat {

inline constexpr bool kMujoco3 = mjVERSION_HEADER >= 300;

}  // namespace retarget::compat
