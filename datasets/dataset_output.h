#pragma once

// A dataset folder written as a whole or not at all: everything goes into
// OUT.partial-PID, which replaces OUT only when finished (and is removed when
// the work fails); the swap is atomic (core/atomic_file.h StagedDir). The run
// holds the output's lock `.OUT.lock` from construction to destruction
// (core/output_lock.h): a second run on the same OUT fails with "in use".
// docs/outputs.md.

#include <memory>
#include <string>

#include "core/atomic_file.h"
#include "core/output_lock.h"

namespace rovio {

class StagedFolder {
 public:
  // InputError when `out_dir` exists and is not an empty folder (unless `force`).
  StagedFolder(const std::string& out_dir, bool force);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& dir() const { return stage_->dir(); }  // where to write
  void Publish();                                           // OUT.partial-PID becomes OUT

 private:
  std::unique_ptr<OutputLock> lock_;  // taken first, released last
  std::unique_ptr<StagedDir> stage_;
};

// The file name `name` made safe to use inside a dataset: every character
// outside [A-Za-z0-9._-] replaced by '_'.
std::string SafeFileName(const std::string& name);

}  // namespace rovio
