#include "retarget/model_files.h"

#include <tinyxml2.h>

#include <filesystem>

#include "retarget/retarget.h"
#include "tga/error.h"

namespace retarget {

namespace {

namespace fs = std::filesystem;

struct AssetDirs {
  fs::path mesh, texture;
};

class FileCollector {
 public:
  explicit FileCollector(const fs::path& top) : base_(top.parent_path()) {}
  std::vector<std::string> files;

  void read(const fs::path& file) {
    files.push_back(file.string());
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(file.string().c_str()) != tinyxml2::XML_SUCCESS)
      throw tga::InputError(file.string(), doc.ErrorLineNum(), std::string("cannot read the MJCF: ") + doc.ErrorStr());
    visit(doc.RootElement());
  }

 private:
  void visit(const tinyxml2::XMLElement* e) {
    for (; e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      const char* file = e->Attribute("file");
      if (tag == "compiler") compiler(e);
      if (tag == "include" && file) read(base_ / file);
      if (file && (tag == "mesh" || tag == "skin")) asset(dirs_.mesh / file);
      if (file && (tag == "texture" || tag == "hfield")) asset((tag == "texture" ? dirs_.texture : dirs_.mesh) / file);
      visit(e->FirstChildElement());
    }
  }
  void compiler(const tinyxml2::XMLElement* e) {
    const char* assetdir = e->Attribute("assetdir");
    if (assetdir) dirs_.mesh = dirs_.texture = assetdir;
    if (const char* d = e->Attribute("meshdir")) dirs_.mesh = d;
    if (const char* d = e->Attribute("texturedir")) dirs_.texture = d;
  }
  void asset(const fs::path& relative) {
    const fs::path p = relative.is_absolute() ? relative : base_ / relative;
    if (fs::is_regular_file(p)) files.push_back(p.string());
  }
  fs::path base_;
  AssetDirs dirs_;
};

}  // namespace

std::vector<std::string> model_files(const std::string& mjcf_path) {
  FileCollector c{fs::path(mjcf_path)};
  c.read(mjcf_path);
  return c.files;
}

std::string model_digest(const std::string& mjcf_path) {
  const fs::path base = fs::path(mjcf_path).parent_path();
  std::string listing;
  for (const auto& f : model_files(mjcf_path))
    listing += fs::path(f).lexically_relative(base).string() + " " + sha256_file(f) + "\n";
  return sha256_hex(listing);
}

}  // namespace retarget
