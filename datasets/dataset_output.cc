#include "datasets/dataset_output.h"

#include <cctype>
#include <filesystem>

#include "core/error.h"

namespace rovio {

namespace fs = std::filesystem;

StagedFolder::StagedFolder(const std::string& out_dir, bool force) {
  std::error_code error;
  if (out_dir.empty()) throw InputError("", "--out", "must not be empty");
  lock_ = std::make_unique<OutputLock>(out_dir);
  if (fs::exists(out_dir, error)) {
    if (!fs::is_directory(out_dir, error)) throw InputError(out_dir, "", "exists and is not a folder");
    if (!fs::is_empty(out_dir, error) && !force) {
      throw InputError(out_dir, "", "output folder is not empty (use --force to replace it)");
    }
  }
  stage_ = std::make_unique<StagedDir>(out_dir, /*keep_other_entries=*/false);
}

StagedFolder::~StagedFolder() {
  stage_.reset();  // removes OUT.partial-PID unless published
  lock_.reset();
}

void StagedFolder::Publish() { stage_->Publish(); }

std::string SafeFileName(const std::string& name) {
  std::string safe = name;
  for (char& c : safe) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return safe;
}

}  // namespace rovio
