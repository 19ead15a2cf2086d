#pragma once

// Running the real `rovio` binaries from a test: their paths, shell quoting, a
// run with stdout and stderr captured, a fresh folder per test, and a fixture
// with the checks every bad-input run shares. (For command-line tests; ctest
// sets ROVIO_BINARY_DIR and ROVIO_SOURCE_DIR.)

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>

namespace rovio {

struct CommandResult {
  int code = -1;
  std::string out;
  std::string err;
};

// The whole file, or "" when it cannot be read (the test's own checks then fail).
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline size_t LineCount(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

inline bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// build/apps/NAME, or an empty path (and a test failure) outside ctest.
inline std::filesystem::path AppBinary(const std::string& name) {
  const char* binary_dir = std::getenv("ROVIO_BINARY_DIR");
  if (!binary_dir) {
    ADD_FAILURE() << "ROVIO_BINARY_DIR not set (run through ctest)";
    return {};
  }
  return std::filesystem::path(binary_dir) / "apps" / name;
}

inline std::filesystem::path RovioBinary() { return AppBinary("rovio"); }

// The source tree, or an empty path (and a test failure) outside ctest.
inline std::filesystem::path SourceDir() {
  const char* source_dir = std::getenv("ROVIO_SOURCE_DIR");
  if (!source_dir) {
    ADD_FAILURE() << "ROVIO_SOURCE_DIR not set (run through ctest)";
    return {};
  }
  return source_dir;
}

// An empty folder <temp>/PREFIX_<pid>_<test name> for the running test (the
// pid and name keep parallel ctest runs apart).
inline std::filesystem::path FreshTestFolder(const std::string& prefix) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (prefix + "_" + std::to_string(getpid()) + "_" + (test ? test->name() : "suite"));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A FreshTestFolder removed again when it goes out of scope.
class ScopedTestFolder {
 public:
  explicit ScopedTestFolder(const std::string& prefix) : path_(FreshTestFolder(prefix)) {}
  ~ScopedTestFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTestFolder(const ScopedTestFolder&) = delete;
  ScopedTestFolder& operator=(const ScopedTestFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Sets an environment variable for the commands run while it lives (e.g.
// ROVIO_GNUPLOT, to run them as if gnuplot were missing), then unsets it.
class ScopedEnvironment {
 public:
  ScopedEnvironment(std::string name, const std::string& value) : name_(std::move(name)) {
    setenv(name_.c_str(), value.c_str(), 1);
  }
  ~ScopedEnvironment() { unsetenv(name_.c_str()); }
  ScopedEnvironment(const ScopedEnvironment&) = delete;
  ScopedEnvironment& operator=(const ScopedEnvironment&) = delete;

 private:
  std::string name_;
};

// Runs `binary ARGS` with stdin from `input` (/dev/null: none); the captured output goes through files in `scratch`.
inline CommandResult RunCommand(const std::filesystem::path& binary, const std::string& args,
                                const std::filesystem::path& scratch,
                                const std::filesystem::path& input = "/dev/null") {
  const std::filesystem::path out = scratch / ".stdout.txt", err = scratch / ".stderr.txt";
  const std::string command = ShellQuote(binary.string()) + " " + args + " >" + ShellQuote(out.string()) + " 2>" +
                              ShellQuote(err.string()) + " <" + ShellQuote(input.string());
  const int status = std::system(command.c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out);
  r.err = ReadText(err);
  std::error_code ignored;
  std::filesystem::remove(out, ignored);
  std::filesystem::remove(err, ignored);
  return r;
}

// A test that runs `rovio` in its own fresh folder dir_ (removed afterwards).
// A derived SetUp calls this one first and returns on HasFatalFailure().
class CommandLineTest : public ::testing::Test {
 protected:
  // `folder_prefix` names the test folder (see FreshTestFolder).
  explicit CommandLineTest(std::string folder_prefix) : folder_prefix_(std::move(folder_prefix)) {}

  void SetUp() override {
    rovio_ = RovioBinary();
    ASSERT_TRUE(std::filesystem::exists(rovio_)) << rovio_;
    dir_ = FreshTestFolder(folder_prefix_);
  }

  void TearDown() override {
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }

  // Runs `rovio ARGS` with stdout and stderr captured.
  CommandResult Run(const std::string& args) const { return RunCommand(rovio_, args, dir_); }

  // Runs `rovio ARGS` and checks what all bad input shares: exit 2 and exactly
  // one line on stderr (echoed to the log). The caller checks the rest.
  CommandResult RunBadInput(const std::string& args) const {
    CommandResult r = Run(args);
    EXPECT_EQ(r.code, 2) << args << "\nstderr: " << r.err;
    EXPECT_EQ(LineCount(r.err), 1u) << args << "\nstderr: " << r.err;
    std::cout << "[stderr] " << r.err;
    return r;
  }

  // Fails for each entry of dir_ whose name starts with `prefix`.
  void ExpectNothingNamed(const std::string& prefix) const {
    for (const std::filesystem::directory_entry& e : std::filesystem::directory_iterator(dir_)) {
      EXPECT_NE(e.path().filename().string().rfind(prefix, 0), 0u) << "left behind: " << e.path();
    }
  }

  std::filesystem::path rovio_;
  std::filesystem::path dir_;

 private:
  std::string folder_prefix_;
};

}  // namespace rovio
