// The fuzz targets (tests/fuzz/fuzz_targets.h, docs/fuzzing.md) under the normal
// build: every input libFuzzer once crashed on (tests/fuzz/regressions/<target>/)
// and every seed (tests/fuzz/corpus/<target>/) must end in a value or the
// project's input error, which the targets catch; anything else escapes as an
// exception (or crashes the test).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_targets.h"

namespace {

namespace fs = std::filesystem;

fs::path SourceDir() {
  const char* dir = std::getenv("ROVIO_SOURCE_DIR");
  // ctest sets it; run by hand, the source tree this file is in (CMake compiles it by absolute path).
  return dir ? fs::path(dir) : fs::path(__FILE__).parent_path().parent_path();
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs every file of `folder`/<target>/ through its target; returns how many ran.
int RunFolder(const fs::path& folder) {
  int count = 0;
  for (const rovio::fuzz::FuzzTarget& target : rovio::fuzz::FuzzTargets()) {
    for (const fs::path& file : FilesIn(folder / target.name)) {
      SCOPED_TRACE(std::string(target.name) + " (" + target.calls + "): " + file.string());
      const std::string bytes = ReadBytes(file);
      EXPECT_NO_THROW(target.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
      ++count;
    }
  }
  return count;
}

TEST(FuzzRegression, EveryFolderNamesATarget) {
  for (const char* folder : {"regressions", "corpus", "dict"}) {
    const fs::path dir = SourceDir() / "tests/fuzz" / folder;
    ASSERT_TRUE(fs::is_directory(dir) || std::string(folder) == "regressions") << dir;
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      const std::string name = e.is_directory() ? e.path().filename().string() : e.path().stem().string();
      if (e.path().filename() == "README.md") continue;
      EXPECT_NE(rovio::fuzz::FindFuzzTarget(name), nullptr) << e.path() << " names no fuzz target";
    }
  }
}

TEST(FuzzRegression, CrashInputsGiveAValueOrAnInputError) {
  RunFolder(SourceDir() / "tests/fuzz/regressions");
}

TEST(FuzzRegression, SeedsGiveAValueOrAnInputError) {
  EXPECT_GT(RunFolder(SourceDir() / "tests/fuzz/corpus"), 0);
}

TEST(FuzzRegression, EveryTargetHasSeedsAndADictionary) {
  for (const rovio::fuzz::FuzzTarget& target : rovio::fuzz::FuzzTargets()) {
    EXPECT_FALSE(FilesIn(SourceDir() / "tests/fuzz/corpus" / target.name).empty()) << target.name;
    EXPECT_TRUE(fs::is_regular_file(SourceDir() / "tests/fuzz/dict" / (std::string(target.name) + ".dict")))
        << target.name;
  }
}

}  // namespace
