#include "retarget/model_files.h"

#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>

#include "retarget/retarget.h"
#include "tga/error.h"

namespace retarget {

namespace {

namespace fs = std::filesystem;

struct AssetDirs {
  fs::path mesh, texture;
};

// An asset named by the MJCF, resolved only once the whole model is read.
struct AssetReference {
  std::string tag, file;  // <mesh file="..."> and the like
  std::string named_in;   // the MJCF file that names it
  int line = 0;
};

// MuJoCo 2.2.2 expands the includes into one document (include paths
// relative to the top-level file's folder), then applies every <compiler>
// before any asset: one meshdir/texturedir for the whole model, the last
// one set in document order, relative to the top-level file's folder. So
// a robot file's own <compiler meshdir> is overridden by a scene that
// includes it and sets another after the include.
class FileCollector {
 public:
  explicit FileCollector(const fs::path& top) : base_(top.parent_path()) {}
  std::vector<std::string> files;

  void read(const fs::path& file) {
    files.push_back(file.string());
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(file.string().c_str()) != tinyxml2::XML_SUCCESS)
      throw tga::InputError(file.string(), doc.ErrorLineNum(), std::string("cannot read the MJCF: ") + doc.ErrorStr());
    // A file that includes itself (or one that includes it back) would
    // recurse until the stack overflows.
    const std::string key = fs::weakly_canonical(file).string();
    if (std::find(reading_.begin(), reading_.end(), key) != reading_.end())
      throw tga::InputError(reading_.back(), 0, "<include file=\"" + file.string() + "\">: includes itself");
    reading_.push_back(key);
    visit(doc.RootElement(), file.string());
    reading_.pop_back();
  }
  // After read: the assets in the order they were named, a missing one an error.
  void resolve_assets() {
    for (const AssetReference& a : assets_) {
      const fs::path dir = a.tag == "texture" ? dirs_.texture : dirs_.mesh;
      const fs::path relative = dir / a.file;
      const fs::path p = relative.is_absolute() ? relative : base_ / relative;
      if (!fs::is_regular_file(p))
        throw tga::InputError(a.named_in, a.line,
                              "<" + a.tag + " file=\"" + a.file + "\">: no such file " + p.string());
      files.push_back(p.string());
    }
  }

 private:
  std::vector<std::string> reading_;  // the files being read, outermost first
  void visit(const tinyxml2::XMLElement* e, const std::string& named_in) {
    for (; e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      const char* file = e->Attribute("file");
      if (tag == "compiler") compiler(e);
      if (tag == "include" && file) read(base_ / file);
      if (file && (tag == "mesh" || tag == "skin" || tag == "texture" || tag == "hfield"))
        assets_.push_back({tag, file, named_in, e->GetLineNum()});
      if (tag == "texture")  // a cube texture's faces, each its own file
        for (const char* face : {"fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"})
          if (const char* f = e->Attribute(face)) assets_.push_back({tag, f, named_in, e->GetLineNum()});
      visit(e->FirstChildElement(), named_in);
    }
  }
  void compiler(const tinyxml2::XMLElement* e) {
    const char* assetdir = e->Attribute("assetdir");
    if (assetdir) dirs_.mesh = dirs_.texture = assetdir;
    if (const char* d = e->Attribute("meshdir")) dirs_.mesh = d;
    if (const char* d = e->Attribute("texturedir")) dirs_.texture = d;
  }
  fs::path base_;
  AssetDirs dirs_;
  std::vector<AssetReference> assets_;
};

}  // namespace

std::vector<std::string> model_files(const std::string& mjcf_path) {
  FileCollector c{fs::path(mjcf_path)};
  c.read(mjcf_path);
  c.resolve_assets();
  return c.files;
}

std::string model_digest(const std::string& mjcf_path) {
  const fs::path base = fs::path(mjcf_path).parent_path();
  std::string listing;
  for (const auto& f : model_files(mjcf_path))
    listing += fs::path(f).lexically_relative(base).string() + " " + sha256_file(f) + "\n";
  return sha256_hex(listing);
}

ModelPtr load_model_with_digest(const std::string& mjcf_path, std::string& sha256) {
  try {
    sha256 = model_digest(mjcf_path);
  } catch (const tga::InputError&) {
    load_model(mjcf_path);  // MuJoCo's own message first where it cannot load the file either
    throw;
  }
  ModelPtr m = load_model(mjcf_path);
  if (model_digest(mjcf_path) != sha256)
    throw tga::InputError(mjcf_path, 0, "changed while MuJoCo read it (it or a file it includes): run again");
  return m;
}

}  // namespace retarget
