// One writer per output (core/output_lock.h, docs/outputs.md): the lock file
// `.NAME.lock` beside the output, the in-use error naming the holder's PID, the
// takeover of a lock file left by a killed run, the unlink race, and the real
// binaries: a held lock makes them exit 2 with one line and leave the output
// alone; two real runs at once give one complete output or "in use".

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "command_line_util.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/output_lock.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

std::string InUseMessage(const std::string& output) {
  try {
    OutputLock lock(output);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputLock, LockFileBesideTheOutputHoldsThePid) {
  ScopedTestFolder dir("output_lock");
  EXPECT_EQ(OutputLockPath((dir.path() / "map").string()), (dir.path() / ".map.lock").string());
  EXPECT_EQ(OutputLockPath((dir.path() / "map/").string()), (dir.path() / ".map.lock").string());
  EXPECT_EQ(OutputLockPath("rovio.params.json"), ".rovio.params.json.lock");
  const std::string out = (dir.path() / "out").string();
  {
    OutputLock lock(out);
    EXPECT_EQ(ReadText(lock.path()), std::to_string(getpid()) + "\n");
    const std::string message = InUseMessage(out);  // flock: a second open file conflicts in the same process too
    EXPECT_EQ(message, out + ": in use by another run (pid " + std::to_string(getpid()) + ", lock file " +
                           (dir.path() / ".out.lock").string() + ")");
  }
  EXPECT_FALSE(fs::exists(dir.path() / ".out.lock"));  // removed at the end
  EXPECT_EQ(InUseMessage(out), "");                     // and free again
  EXPECT_FALSE(fs::exists(dir.path() / ".out.lock"));
}

TEST(OutputLock, LockFileOfAKilledRunIsTakenOverAndRemoved) {
  ScopedTestFolder dir("output_lock");
  const std::string out = (dir.path() / "out").string();
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  if (child == 0) {
    OutputLock lock(out);
    (void)!write(ready[1], "x", 1);
    pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  EXPECT_NE(InUseMessage(out).find("in use by another run (pid " + std::to_string(child) + ","), std::string::npos);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  EXPECT_TRUE(fs::exists(dir.path() / ".out.lock"));  // a kill -9 leaves it ...
  {
    OutputLock lock(out);  // ... the kernel released the flock: the next run takes it over
    EXPECT_EQ(ReadText(lock.path()), std::to_string(getpid()) + "\n");
  }
  EXPECT_FALSE(fs::exists(dir.path() / ".out.lock"));  // ... and removes it
}

// Processes locking and unlocking in a tight loop: never two holders at once,
// although each holder unlinks the lock file while others have it open.
TEST(OutputLock, NeverTwoHoldersDespiteTheUnlinkRace) {
  ScopedTestFolder dir("output_lock");
  const std::string out = (dir.path() / "out").string();
  auto* shared = static_cast<std::atomic<int>*>(
      mmap(nullptr, 3 * sizeof(std::atomic<int>), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(shared, MAP_FAILED);
  std::atomic<int>& holders = shared[0];
  std::atomic<int>& overlaps = shared[1];
  std::atomic<int>& acquired = shared[2];
  holders = 0;
  overlaps = 0;
  acquired = 0;
  constexpr int kProcesses = 4, kRounds = 300;
  std::vector<pid_t> children;
  for (int p = 0; p < kProcesses; ++p) {
    const pid_t child = fork();
    if (child == 0) {
      for (int i = 0; i < kRounds; ++i) {
        try {
          OutputLock lock(out);
          if (holders.fetch_add(1) != 0) overlaps.fetch_add(1);
          acquired.fetch_add(1);
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          holders.fetch_sub(1);
        } catch (const InputError&) {
        }
      }
      _exit(0);
    }
    children.push_back(child);
  }
  for (pid_t child : children) waitpid(child, nullptr, 0);
  std::printf("[measured] lock race: %d processes x %d attempts: %d acquired, %d overlaps\n", kProcesses, kRounds,
              acquired.load(), overlaps.load());
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_GT(acquired.load(), kProcesses);  // most attempts find it held: they fail with "in use"
  EXPECT_FALSE(fs::exists(dir.path() / ".out.lock"));
  munmap(shared, 3 * sizeof(std::atomic<int>));
}

// ------------------------------------------------------------ the binaries

class LockedOutputCli : public CommandLineTest {
 protected:
  LockedOutputCli() : CommandLineTest("output_lock_cli") {}

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Holds the lock on `output` (which holds an old version) while `command` runs: exit 2, one line naming the
  // output and this process, the output untouched.
  void ExpectInUse(const fs::path& binary, const std::string& args, const fs::path& output, const fs::path& probe) {
    const std::string before = ReadText(probe);
    OutputLock held(output.string());
    const CommandResult r = RunCommand(binary, args, dir_);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(LineCount(r.err), 1u) << r.err;
    EXPECT_TRUE(Contains(r.err, output.string() + ": in use by another run (pid " + std::to_string(getpid()) + ", lock file "))
        << r.err;
    std::cout << "[stderr] " << r.err;
    EXPECT_EQ(ReadText(probe), before);
    EXPECT_TRUE(fs::exists(held.path()));  // the holder's lock file is not the loser's to remove
  }
};

TEST_F(LockedOutputCli, EveryWriterRefusesAnOutputInUse) {
  // rovio-mapper's output folder.
  const fs::path map = dir_ / "map";
  fs::create_directories(map);
  WriteText(map / "map.yaml", "old map\n");
  ExpectInUse(AppBinary("rovio-mapper"),
              "--params " + ShellQuote(Path("p.json")) + " --scan " + ShellQuote(Path("d")) + " --out " +
                  ShellQuote(map.string()) + " --quiet",
              map, map / "map.yaml");
  // rovio calibrate's parameter file.
  const fs::path params = dir_ / "rovio.params.json";
  WriteText(params, "{\"old\": true}\n");
  ExpectInUse(RovioBinary(), "calibrate " + ShellQuote(Path("d")) + " --out " + ShellQuote(params.string()) + " --quiet",
              params, params);
  // rovio synth's dataset folder (also rovio dataset import-*: StagedFolder).
  const fs::path dataset = dir_ / "dataset";
  fs::create_directories(dataset);
  WriteText(dataset / "manifest.json", "old\n");
  ExpectInUse(RovioBinary(), "synth " + ShellQuote(dataset.string()) + " --force --sets calibration --quiet", dataset,
              dataset / "manifest.json");
}

// Two real `rovio synth` runs on the same folder at once, a few times: each
// either writes a complete dataset or says the output is in use; the folder
// is always one complete dataset, the one of a run that succeeded.
TEST_F(LockedOutputCli, TwoConcurrentRunsGiveOneCompleteOutputOrInUse) {
  const fs::path out = dir_ / "out";
  int in_use = 0, both_ran = 0;
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    std::string script;
    for (int p = 0; p < 2; ++p) {
      const std::string tag = std::to_string(p);
      script += "(" + ShellQuote(RovioBinary().string()) + " synth " + ShellQuote(out.string()) +
                " --force --clean --sets calibration --quiet --seed " + std::to_string(10 * round + p) + " >" +
                ShellQuote(Path("o" + tag)) + " 2>" + ShellQuote(Path("e" + tag)) + "; echo $? >" +
                ShellQuote(Path("c" + tag)) + ") & ";
    }
    script += "wait";
    ASSERT_EQ(std::system(("bash -c " + ShellQuote(script)).c_str()), 0);
    std::vector<int> ok_seeds;
    for (int p = 0; p < 2; ++p) {
      const int code = std::stoi(ReadText(Path("c" + std::to_string(p))));
      const std::string err = ReadText(Path("e" + std::to_string(p)));
      if (code == 0) {
        ok_seeds.push_back(10 * round + p);
      } else {
        EXPECT_EQ(code, 2) << err;
        EXPECT_TRUE(Contains(err, out.string() + ": in use by another run (pid ")) << err;
        EXPECT_EQ(LineCount(err), 1u) << err;
        ++in_use;
      }
    }
    ASSERT_FALSE(ok_seeds.empty());
    if (ok_seeds.size() == 2) ++both_ran;
    const Dataset dataset = LoadDataset(out.string());  // complete: every image named exists
    EXPECT_FALSE(dataset.frames.empty());
    const int seed = dataset.generator.value("seed", -1);
    EXPECT_TRUE(std::find(ok_seeds.begin(), ok_seeds.end(), seed) != ok_seeds.end()) << "seed " << seed;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == "out" || name.size() == 2) << "left behind: " << name;  // o0 e0 c0 ...
    }
  }
  std::printf("[measured] two concurrent rovio synth runs, %d rounds: %d refused as in use, %d rounds where both ran "
              "one after the other\n",
              kRounds, in_use, both_ran);
}

}  // namespace
}  // namespace rovio
