#include "datasets/dataset_output.h"

#include <unistd.h>

#include <cctype>
#include <filesystem>

#include "core/error.h"

namespace rovio {

namespace fs = std::filesystem;

StagedFolder::StagedFolder(const std::string& out_dir, bool force) : out_(out_dir) {
  std::error_code error;
  if (out_dir.empty()) throw InputError("", "--out", "must not be empty");
  if (fs::exists(out_dir, error)) {
    if (!fs::is_directory(out_dir, error)) throw InputError(out_dir, "", "exists and is not a folder");
    if (!fs::is_empty(out_dir, error) && !force) {
      throw InputError(out_dir, "", "output folder is not empty (use --force to replace it)");
    }
  }
  temp_ = fs::path(out_dir).lexically_normal().string();
  while (temp_.size() > 1 && temp_.back() == '/') temp_.pop_back();
  temp_ += ".partial-" + std::to_string(getpid());
  fs::remove_all(temp_, error);
  fs::create_directories(temp_, error);
  if (error) throw InputError(out_dir, "", "cannot create the output folder: " + error.message());
}

StagedFolder::~StagedFolder() {
  std::error_code ignored;
  if (!published_) fs::remove_all(temp_, ignored);
}

void StagedFolder::Publish() {
  std::error_code error;
  std::string old;
  if (fs::exists(out_, error)) {
    old = temp_ + ".old";
    fs::rename(out_, old, error);
    if (error) throw InputError(out_, "", "cannot replace: " + error.message());
  }
  fs::rename(temp_, out_, error);
  if (error) throw InputError(out_, "", "cannot move the dataset into place: " + error.message());
  published_ = true;
  if (!old.empty()) fs::remove_all(old, error);
}

std::string SafeFileName(const std::string& name) {
  std::string safe = name;
  for (char& c : safe) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return safe;
}

}  // namespace rovio
