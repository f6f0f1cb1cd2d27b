// The files an MJCF model is made of: the file itself, every file it
// includes (recursively) and the assets it loads (meshes, textures,
// height fields, skins), so a certificate can name exactly what it
// simulated and export can refuse when any of them changed.
#pragma once
#include <string>
#include <vector>

namespace retarget {

// The model file first, then includes and assets in the order MuJoCo
// reads them; paths as resolved (includes relative to the top-level
// file's folder, assets under <compiler meshdir/texturedir/assetdir>).
// tga::InputError for a file that cannot be read or parsed.
std::vector<std::string> model_files(const std::string& mjcf_path);

// SHA-256 over every file of the model (name and contents), hex.
std::string model_digest(const std::string& mjcf_path);

}  // namespace retarget
