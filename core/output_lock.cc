#include "core/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace rovio {

namespace fs = std::filesystem;

std::string OutputLockPath(const std::string& output) {
  std::string s = output;
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  fs::path p = fs::path(s).lexically_normal();
  if (p.filename().empty() || p.filename() == "." || p.filename() == "..") {
    std::error_code error;
    p = fs::absolute(p, error).lexically_normal();
    std::string a = p.string();
    while (a.size() > 1 && a.back() == '/') a.pop_back();
    p = fs::path(a);
  }
  std::string name = ".";
  name += p.filename().string();
  name += ".lock";
  return (p.parent_path() / name).string();
}

OutputLock::OutputLock(const std::string& output) : output_(output), path_(OutputLockPath(output)) {
  std::error_code error;
  const fs::path parent = fs::path(path_).parent_path();
  if (!parent.empty() && !fs::exists(parent, error)) {
    // Created for the lock file; removed again at the end when the run left them empty.
    for (fs::path p = parent; !p.empty() && !fs::exists(p, error); p = p.parent_path()) {
      created_.push_back(p.string());
      if (p == p.parent_path()) break;
    }
    fs::create_directories(parent, error);
    if (error) throw InputError(output, "", "cannot create the folder for its lock file: " + error.message());
  }
  for (int attempt = 0;; ++attempt) {
    const int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(output, "", "cannot create the lock file " + path_ + ": " + std::strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int failure = errno;
      char text[32] = {};
      const ssize_t n = pread(fd, text, sizeof text - 1, 0);
      close(fd);
      if (failure != EWOULDBLOCK) {
        throw InputError(output, "", "cannot lock " + path_ + ": " + std::strerror(failure));
      }
      std::string pid = n > 0 ? std::string(text, static_cast<size_t>(n)) : std::string();
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw InputError(output, "",
                       "in use by another run (pid " + (pid.empty() ? std::string("unknown") : pid) + ", lock file " +
                           path_ + ")");
    }
    // The holder before us may have unlinked the file between our open and our
    // flock: then we hold a lock on a name nobody else sees. Retry on the file
    // that is at the path now.
    struct stat held, named;
    if (fstat(fd, &held) != 0 || stat(path_.c_str(), &named) != 0 || held.st_ino != named.st_ino ||
        held.st_dev != named.st_dev) {
      close(fd);
      if (attempt > 100) throw InputError(output, "", "cannot lock " + path_ + ": it keeps changing");
      continue;
    }
    const std::string pid = std::to_string(getpid()) + "\n";
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      const std::string message = std::strerror(errno);
      unlink(path_.c_str());
      close(fd);
      throw InputError(output, "", "cannot write the lock file " + path_ + ": " + message);
    }
    fd_ = fd;
    return;
  }
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  unlink(path_.c_str());  // while still holding the lock (see the inode check)
  close(fd_);
  for (const std::string& dir : created_) {
    if (rmdir(dir.c_str()) != 0) break;  // not empty: the run wrote there
  }
}

}  // namespace rovio
