#include "datasets/mask_folder_import.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "core/error.h"
#include "datasets/photo_io.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

struct MaskName {
  std::string stem;
  std::string label;
};

// "<stem>.<class>.<png|jpg|jpeg>", the extension in any case.
std::optional<MaskName> ParseMaskName(const fs::path& path) {
  const std::string ext = LowerExtension(path.string());
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") return std::nullopt;
  const std::string base = path.stem().string();
  const size_t dot = base.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == base.size()) return std::nullopt;
  return MaskName{base.substr(0, dot), base.substr(dot + 1)};
}

std::vector<fs::path> SortedFiles(const std::string& dir) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, error)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  if (error) throw InputError(dir, "", "cannot list the folder: " + error.message());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

bool LooksLikeMaskFolder(const std::string& dir) {
  for (const fs::path& file : SortedFiles(dir)) {
    if (ParseMaskName(file)) return true;
  }
  return false;
}

MaskFolder ReadMaskFolder(const std::string& dir) {
  MaskFolder folder;
  std::map<std::string, ImageLabels> by_stem;
  for (const fs::path& file : SortedFiles(dir)) {
    const std::optional<MaskName> name = ParseMaskName(file);
    if (!name) continue;
    const MaskImage mask = ReadMaskImage(file.string());
    if (mask.thresholded) folder.thresholded.push_back(file.string());
    ImageLabels& image = by_stem[name->stem];
    image.image = name->stem;
    image.origin = dir;
    image.rasters.push_back({name->label, mask.mask, file.string()});
  }
  for (auto& [stem, image] : by_stem) folder.images.push_back(std::move(image));
  return folder;
}

}  // namespace rovio
