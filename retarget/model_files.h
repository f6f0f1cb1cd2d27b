// The files an MJCF model is made of: the file itself, every file it
// includes (recursively) and the assets it loads (meshes, textures,
// height fields, skins), so a certificate can name exactly what it
// simulated and export can refuse when any of them changed.
#pragma once
#include <string>
#include <vector>

#include "retarget/robot.h"

namespace retarget {

// The model file first, then includes and assets in the order MuJoCo
// reads them; paths as MuJoCo 2.2.2 resolves them: includes relative to
// the top-level file's folder, assets under the one meshdir/texturedir
// (or assetdir) of the whole model, the last <compiler> in the expanded
// document that sets it, also relative to the top-level file's folder.
// tga::InputError for a file that cannot be read or parsed, and for an
// asset file the MJCF names that does not exist (naming the MJCF and line).
std::vector<std::string> model_files(const std::string& mjcf_path);

// SHA-256 over every file of the model (name and contents), hex.
std::string model_digest(const std::string& mjcf_path);

// The model loaded (load_model) with its digest as MuJoCo read it: hashed
// before and after loading, tga::InputError if a file changed in between.
// A certificate names this digest, not one taken when its run ends.
ModelPtr load_model_with_digest(const std::string& mjcf_path, std::string& sha256);

}  // namespace retarget
