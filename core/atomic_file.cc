#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <vector>

namespace rovio {

namespace fs = std::filesystem;

namespace {

// fsync of each file before its rename: a SIGKILL never needs it (the page cache
// survives the process), a power cut does (without it a filesystem may publish a
// renamed but empty file). Measured (docs/outputs.md): `rovio synth` of the
// default dataset (446 files) takes the same time with and without it; a lone
// small write pays 1.4-2.5 ms on an idle ext4 disk, tens of ms on a busy one.
// It stays on.
constexpr bool kSyncBeforeRename = true;

std::string Errno() { return std::strerror(errno); }

// "digits" -> the number, anything else -> -1.
long ParsePid(const std::string& digits) {
  if (digits.empty() || digits.size() > 9) return -1;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
  }
  return std::stol(digits);
}

// The PID of a temporary name `.X.tmp-PID` (or the older `.X.tmpPID`), else -1.
long TemporaryPid(const std::string& name) {
  if (name.size() < 3 || name[0] != '.') return -1;
  const size_t tmp = name.rfind(".tmp");
  if (tmp == std::string::npos || tmp == 0) return -1;
  std::string rest = name.substr(tmp + 4);
  if (!rest.empty() && rest[0] == '-') rest = rest.substr(1);
  return ParsePid(rest);
}

// Once per folder and process (a forked child cleans again).
bool FirstWriteInto(const std::string& folder) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  static pid_t owner = 0;
  std::lock_guard<std::mutex> lock(mutex);
  if (owner != getpid()) {
    cleaned.clear();
    owner = getpid();
  }
  return cleaned.insert(folder).second;
}

// `out_dir` made absolute and normal, without a trailing '/'.
fs::path Normal(const std::string& out_dir) {
  std::error_code error;
  fs::path p = fs::absolute(fs::path(out_dir), error).lexically_normal();
  std::string s = p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  // A symlink to a folder: the folder it names is the output (staged beside it).
  if (fs::is_symlink(fs::path(s), error)) {
    const fs::path target = fs::canonical(fs::path(s), error);
    if (!error) return target;
  }
  return fs::path(s);
}

// True when `dir` is the working folder or one of its ancestors (or the root):
// swapping it away would pull the floor from under the process.
bool ContainsWorkingFolder(const fs::path& dir) {
  std::error_code error;
  const fs::path cwd = fs::current_path(error).lexically_normal();
  if (error) return false;
  if (dir == dir.root_path()) return true;
  const std::string d = dir.string(), c = cwd.string();
  return c == d || (c.size() > d.size() && c.compare(0, d.size(), d) == 0 && c[d.size()] == '/');
}

int Renameat2Exchange(const char* from, const char* to) {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 28))
  return renameat2(AT_FDCWD, from, AT_FDCWD, to, RENAME_EXCHANGE);
#elif defined(SYS_renameat2)
  return static_cast<int>(syscall(SYS_renameat2, AT_FDCWD, from, AT_FDCWD, to, 2 /* RENAME_EXCHANGE */));
#else
  errno = ENOSYS;
  return -1;
#endif
}

// Hard-links (or copies) into `to` every entry of `from` that `to` lacks,
// merging folders present in both. Temporaries are left out.
void LinkMissing(const fs::path& from, const fs::path& to) {
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(from, error)) {
    const std::string name = entry.path().filename().string();
    if (TemporaryPid(name) >= 0) continue;
    const fs::path target = to / name;
    const fs::file_status have = fs::symlink_status(target, error);
    const fs::file_status source = entry.symlink_status(error);
    std::error_code step;
    if (fs::is_directory(source)) {
      if (!fs::exists(have)) {
        fs::create_directory(target, step);
        if (step) throw InputError(target.string(), "", "cannot create the folder: " + step.message());
        LinkMissing(entry.path(), target);
      } else if (fs::is_directory(have)) {
        LinkMissing(entry.path(), target);
      }
      continue;
    }
    if (fs::exists(have) || fs::is_symlink(have)) continue;
    if (fs::is_symlink(source)) {
      fs::copy_symlink(entry.path(), target, step);
    } else {
      fs::create_hard_link(entry.path(), target, step);
      if (step) {
        step.clear();
        fs::copy_file(entry.path(), target, step);
      }
    }
    if (step) throw InputError(target.string(), "", "cannot keep the existing file: " + step.message());
  }
}

}  // namespace

bool ProcessAlive(long pid) {
  if (pid <= 0) return true;  // not ours to judge
  if (kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno != ESRCH;
}

int RemoveStaleTemporaries(const std::string& folder) {
  int removed = 0;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder.empty() ? "." : folder, error)) {
    const long pid = TemporaryPid(entry.path().filename().string());
    if (pid < 0 || ProcessAlive(pid)) continue;
    std::error_code ignored;
    if (!entry.is_regular_file(ignored)) continue;
    if (fs::remove(entry.path(), ignored)) ++removed;
  }
  return removed;
}

int RemoveStaleStagingFolders(const std::string& out_dir) {
  const fs::path out = Normal(out_dir);
  const std::string base = out.filename().string();
  if (base.empty()) return 0;
  struct Stale {
    fs::path path;
    bool old_tree;  // the previous OUT (fallback swap)
  };
  std::vector<Stale> stale;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(out.parent_path(), error)) {
    const std::string name = entry.path().filename().string();
    std::string rest;
    bool old_tree = false;
    for (const std::string& prefix : {base + ".partial-", base + ".old-"}) {
      if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) {
        rest = name.substr(prefix.size());
        old_tree = prefix == base + ".old-";
      }
    }
    if (rest.empty()) continue;
    if (rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".old") == 0) {
      rest.resize(rest.size() - 4);
      old_tree = true;
    }
    const long pid = ParsePid(rest);
    if (pid < 0 || ProcessAlive(pid)) continue;
    stale.push_back({entry.path(), old_tree});
  }
  int removed = 0;
  for (const Stale& s : stale) {
    std::error_code ignored;
    if (s.old_tree && !fs::exists(fs::symlink_status(out, ignored))) {
      fs::rename(s.path, out, ignored);  // a swap killed halfway: the old OUT comes back
      if (!ignored) continue;
    }
    if (fs::remove_all(s.path, ignored) > 0) ++removed;
  }
  return removed;
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const fs::path target(path);
  const fs::path parent = target.parent_path();
  if (FirstWriteInto(parent.string())) RemoveStaleTemporaries(parent.string());
  std::string temp_name = ".";  // (appends: GCC 12 warns falsely on "." + string)
  temp_name += target.filename().string();
  temp_name += ".tmp-";
  temp_name += std::to_string(getpid());
  const fs::path temp = parent / temp_name;
  const int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw InputError(path, "", "cannot create file: " + Errno());
  const auto fail = [&](const std::string& what) {
    const std::string message = what + ": " + Errno();
    close(fd);
    unlink(temp.c_str());
    throw InputError(path, "", message);
  };
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed");
    done += static_cast<size_t>(n);
  }
  if (kSyncBeforeRename && fsync(fd) != 0) fail("write failed (fsync)");
  if (close(fd) != 0) {
    const std::string message = "write failed: " + Errno();
    unlink(temp.c_str());
    throw InputError(path, "", message);
  }
  if (rename(temp.c_str(), target.c_str()) != 0) {
    const std::string message = "cannot rename temporary file: " + Errno();
    unlink(temp.c_str());
    throw InputError(path, "", message);
  }
}

void WriteJsonAtomic(const std::string& path, const Json& json) {
  WriteFileAtomic(path, json.dump(2) + "\n");
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

void ReplaceFolder(const std::string& staging, const std::string& out_dir) {
  std::error_code ignored;
  struct stat st;
  if (lstat(out_dir.c_str(), &st) != 0) {
    if (rename(staging.c_str(), out_dir.c_str()) != 0) {
      throw InputError(out_dir, "", "cannot move the output into place: " + Errno());
    }
    return;
  }
  if (Renameat2Exchange(staging.c_str(), out_dir.c_str()) == 0) {
    fs::remove_all(staging, ignored);  // the old tree, now at the staging name
    return;
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
    throw InputError(out_dir, "", "cannot swap the new output into place: " + Errno());
  }
  // No RENAME_EXCHANGE (old kernel or glibc, or a filesystem without it): the
  // old two renames. A kill between them leaves no OUT but OUT.partial-PID.old,
  // which the next run's RemoveStaleStagingFolders renames back to OUT.
  const std::string old = staging + ".old";
  if (rename(out_dir.c_str(), old.c_str()) != 0) throw InputError(out_dir, "", "cannot replace: " + Errno());
  if (rename(staging.c_str(), out_dir.c_str()) != 0) {
    const std::string message = "cannot move the output into place: " + Errno();
    rename(old.c_str(), out_dir.c_str());
    throw InputError(out_dir, "", message);
  }
  fs::remove_all(old, ignored);
}

StagedDir::StagedDir(const std::string& out_dir, bool keep_other_entries)
    : out_(out_dir), keep_other_entries_(keep_other_entries) {
  if (out_dir.empty()) throw InputError("", "--out", "must not be empty");
  std::error_code error;
  const fs::path out = Normal(out_dir);
  if (fs::exists(out, error) && !fs::is_directory(out, error)) {
    throw InputError(out_dir, "", "exists and is not a folder");
  }
  if (ContainsWorkingFolder(out)) {
    // The working folder (or an ancestor) cannot be swapped away: written in
    // place, file by file, each atomically.
    staging_ = out_dir;
    fs::create_directories(out, error);
    if (error) throw InputError(out_dir, "", "cannot create the output folder: " + error.message());
    return;
  }
  fs::create_directories(out.parent_path(), error);
  if (error) throw InputError(out_dir, "", "cannot create the parent folder: " + error.message());
  RemoveStaleStagingFolders(out.string());
  staging_ = out.string() + ".partial-" + std::to_string(getpid());
  fs::remove_all(staging_, error);
  error.clear();
  fs::create_directory(staging_, error);
  if (error) throw InputError(out_dir, "", "cannot create the output folder: " + error.message());
}

StagedDir::~StagedDir() {
  if (published_ || staging_ == out_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

void StagedDir::Publish() {
  if (published_) return;
  if (staging_ != out_) {
    const fs::path out = Normal(out_);
    std::error_code error;
    if (keep_other_entries_ && fs::is_directory(out, error)) LinkMissing(out, staging_);
    ReplaceFolder(staging_, out.string());
  }
  published_ = true;
}

void WriteFolderAtomic(const std::string& out_dir, const std::function<void(const std::string& dir)>& write,
                       bool keep_other_entries) {
  StagedDir stage(out_dir, keep_other_entries);
  write(stage.dir());
  stage.Publish();
}

}  // namespace rovio
