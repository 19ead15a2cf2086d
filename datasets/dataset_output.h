#pragma once

// A dataset folder written as a whole or not at all: everything goes into
// OUT.partial-PID, which replaces OUT only when finished (and is removed when
// the work fails).

#include <string>

namespace rovio {

class StagedFolder {
 public:
  // InputError when `out_dir` exists and is not an empty folder (unless `force`).
  StagedFolder(const std::string& out_dir, bool force);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& dir() const { return temp_; }  // where to write
  void Publish();                                   // OUT.partial-PID becomes OUT

 private:
  std::string out_;
  std::string temp_;
  bool published_ = false;
};

// The file name `name` made safe to use inside a dataset: every character
// outside [A-Za-z0-9._-] replaced by '_'.
std::string SafeFileName(const std::string& name);

}  // namespace rovio
