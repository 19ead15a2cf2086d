#pragma once

// One writer per output (docs/outputs.md). A command that writes an output (a
// file or a folder) holds an OutputLock on it for its whole run: flock(LOCK_EX |
// LOCK_NB) on the lock file `.NAME.lock` beside the output NAME (in the same
// parent folder, for files and folders alike), which holds the writer's PID.
// A second run on the same output fails at once with InputError
// "OUT: in use by another run (pid N, lock file DIR/.NAME.lock)" (exit 2).
// The lock file is removed when the lock is released (end of the run, success
// or failure); a run killed with SIGKILL leaves it, the kernel releases the
// flock, and the next run takes it over and removes it in its turn.

#include <string>
#include <vector>

namespace rovio {

// `DIR/.NAME.lock` for the output `DIR/NAME` (a trailing '/' ignored).
std::string OutputLockPath(const std::string& output);

class OutputLock {
 public:
  // Creates the output's parent folder when missing (and removes it at the end
  // when it is still empty). Throws InputError when
  // another process holds the lock or the lock file cannot be created.
  explicit OutputLock(const std::string& output);
  ~OutputLock();  // unlinks the lock file, then releases the lock
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  const std::string& path() const { return path_; }  // the lock file

 private:
  std::string output_;
  std::string path_;
  std::vector<std::string> created_;  // folders made for the lock file, deepest first
  int fd_ = -1;
};

}  // namespace rovio
