#pragma once

// Crash-safe outputs (docs/outputs.md).
//
// A file NAME is written to `.NAME.tmp-PID` beside it, fsynced and renamed over
// NAME: a reader (or a run killed with SIGKILL at any moment) sees the old
// complete file or the new complete one, never a mix. A kill can leave the
// temporary behind; the next write into the same folder by any process removes
// every `.*.tmp-PID` there whose PID is no longer alive.
//
// A folder output OUT (a map, a report, a dataset) is one output: it is staged in
// `OUT.partial-PID` beside it and swapped into place with
// renameat2(RENAME_EXCHANGE), so there is never a moment without a complete OUT;
// the old tree, now at the staging name, is then removed. A kill can leave
// `OUT.partial-PID` (the new tree before the swap, the old one after it); the
// next StagedDir on OUT removes those of dead PIDs.

#include <functional>
#include <string>

#include "core/json_fields.h"

namespace rovio {

// Writes `bytes` to `path` through `.NAME.tmp-PID` and a rename, after removing
// the stale temporaries of dead processes in the folder. Throws InputError on failure.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

// Pretty-printed JSON (2-space indent, trailing newline), written atomically.
void WriteJsonAtomic(const std::string& path, const Json& json);

std::string ReadFileBytes(const std::string& path);

// True unless kill(pid, 0) says no such process (ESRCH).
bool ProcessAlive(long pid);

// Removes every `.X.tmp-PID` (and the older `.X.tmpPID`) in `folder` whose PID is
// not alive. WriteFileAtomic calls it once per folder and process. Returns how
// many were removed.
int RemoveStaleTemporaries(const std::string& folder);

// Removes `OUT.partial-PID` and `OUT.partial-PID.old` beside `out_dir` whose PID
// is not alive; when OUT itself is missing and such an `.old` tree (the previous
// OUT, left by the fallback two-rename swap) exists, it is renamed back to OUT
// first. Returns how many were removed.
int RemoveStaleStagingFolders(const std::string& out_dir);

// A folder output written as a whole: write into dir(), then Publish(). Without
// Publish the staging folder is removed on destruction. With `keep_other_entries`,
// Publish first hard-links into the staging folder every entry of the existing
// OUT the new output does not have (files of other tools, old figures), so they
// survive the swap as before; without it OUT is replaced exactly.
class StagedDir {
 public:
  explicit StagedDir(const std::string& out_dir, bool keep_other_entries = true);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  const std::string& dir() const { return staging_; }  // where to write
  const std::string& out() const { return out_; }
  void Publish();

 private:
  std::string out_;
  std::string staging_;
  bool keep_other_entries_;
  bool published_ = false;
};

// `write(staging)` into a StagedDir of `out_dir`, then Publish: the folder as one output.
void WriteFolderAtomic(const std::string& out_dir, const std::function<void(const std::string& dir)>& write,
                       bool keep_other_entries = true);

// Replaces the folder `out_dir` by the finished folder `staging` (a sibling):
// renameat2(RENAME_EXCHANGE) then removal of the old tree, or a plain rename when
// OUT does not exist. Throws InputError on failure.
void ReplaceFolder(const std::string& staging, const std::string& out_dir);

}  // namespace rovio
