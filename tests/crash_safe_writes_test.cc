// Crash-safe writes (docs/outputs.md): a child process writes a new version of
// an output over an old one and is killed with SIGKILL at a random moment; the
// output must then be the old complete version or the new complete one, and the
// only leftovers the documented temporaries of dead processes, which the next
// write removes. Four writers, each through the library function its command
// calls: the parameter file (SaveRobotParams, `rovio calibrate --out`), a
// dataset's manifest and frames (CaptureDataset::AddFrame, `rovio capture`), a
// report folder (WriteFolderAtomic + WriteReport, `rovio evaluate --report`)
// and a map folder (WriteFolderAtomic + WriteMapOutputs, `rovio-mapper --out`).

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <thread>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/map_output.h"
#include "core/robot_params.h"
#include "core/ros_map.h"
#include "datasets/builtin_data.h"
#include "reports/report_writer.h"
#include "robot/capture.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kKills = 50;  // per writer (the issue asks for at least 50)

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("crash_safe_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Where a killed child was: 0 forked, 1 inside the writer, 2 the writer returned.
volatile int* SharedStage() {
  static volatile int* stage = [] {
    void* p = mmap(nullptr, sizeof(int), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    return static_cast<volatile int*>(p);
  }();
  return stage;
}

// Forks a child that runs `write`; kills it after `delay_s` (never when < 0).
// Returns the child's stage when it died and its PID.
struct ChildEnd {
  int stage = 0;
  pid_t pid = 0;
  bool exited_ok = false;
};

ChildEnd RunChild(const std::function<void()>& write, double delay_s) {
  volatile int* stage = SharedStage();
  *stage = 0;
  const pid_t pid = fork();
  if (pid == 0) {
    *stage = 1;
    try {
      write();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      _exit(1);
    }
    *stage = 2;
    _exit(0);
  }
  if (delay_s >= 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    kill(pid, SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ChildEnd end;
  end.stage = *stage;
  end.pid = pid;
  end.exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return end;
}

// One uninterrupted write (fork to exit), the median of three; write(i) for i = 0, 1, 2.
double MeasureWrite(const std::function<void(int)>& write) {
  std::vector<double> times;
  for (int i = 0; i < 3; ++i) {
    const auto began = Clock::now();
    const ChildEnd end = RunChild([&] { write(i); }, -1);
    times.push_back(std::chrono::duration<double>(Clock::now() - began).count());
    EXPECT_TRUE(end.exited_ok);
  }
  std::sort(times.begin(), times.end());
  return times[1];
}

// Every path under `dir` (relative, '/'-separated), folders too.
std::set<std::string> Tree(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(dir, error); it != fs::recursive_directory_iterator(); ++it) {
    names.insert(fs::relative(it->path(), dir).string());
  }
  return names;
}

// A documented leftover: `.NAME.tmp-PID` or `NAME.partial-PID[/...]` of a dead PID.
bool DocumentedLeftover(const std::string& relative) {
  static const std::regex temp(R"((^|.*/)\.[^/]+\.tmp-([0-9]+)$)");
  static const std::regex partial(R"(^[^/]+\.partial-([0-9]+)(/.*)?$)");
  std::smatch m;
  if (std::regex_match(relative, m, partial)) return kill(std::stol(m[1]), 0) != 0;
  if (std::regex_match(relative, m, temp)) return kill(std::stol(m[2]), 0) != 0;
  return false;
}

struct KillCounts {
  int before = 0;           // before the publish: the old version still in place (the writer started or not)
  int during = 0;           // after the publish, before the writer returned (removing the old tree)
  int after = 0;            // the writer had returned
  int leftovers = 0;        // kills that left a documented temporary
  int max_leftovers = 0;    // the most documented leftovers seen at once
};

// The kill loop shared by the four writers. `write(version)` writes a version;
// `check()` returns the version in place (and fails the test when the output
// is not one complete version); `allowed(relative)` says whether a path under
// `root` belongs to the output.
KillCounts KillLoop(const std::string& what, const fs::path& root, const std::function<void(int)>& write,
                    const std::function<int()>& check, const std::function<bool(const std::string&)>& allowed,
                    bool versions_grow = false) {
  write(1);  // the old version, written whole
  EXPECT_EQ(check(), 1);
  // Versions 2, 3, 4 when they grow (each write adds something), else 2 three times.
  const double write_s = MeasureWrite([&](int i) { write(versions_grow ? 2 + i : 2); });
  int current = check();
  EXPECT_EQ(current, versions_grow ? 4 : 2);
  std::mt19937 random(1234);
  std::uniform_real_distribution<double> delay(0.0, 1.2 * write_s);
  KillCounts counts;
  for (int kill = 0; kill < kKills; ++kill) {
    const int next = versions_grow ? current + 1 : 3 - current;  // alternate 1 and 2 (or grow)
    const ChildEnd end = RunChild([&] { write(next); }, delay(random));
    const int found = check();
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << what << ": kill " << kill << " at stage " << end.stage;
      return counts;
    }
    if (found != current && found != next) {
      ADD_FAILURE() << what << ": found version " << found << ", expected " << current << " or " << next;
      return counts;
    }
    if (end.stage == 0) {
      EXPECT_EQ(found, current) << what << ": the writer had not started";
    }
    if (end.stage == 2) {
      EXPECT_EQ(found, next) << what << ": the writer had returned";
    }
    if (end.stage == 2) {
      ++counts.after;
    } else {
      ++(found == current ? counts.before : counts.during);
    }
    // Nothing but the output and the documented leftovers of dead processes.
    int leftovers = 0;
    for (const std::string& name : Tree(root)) {
      if (allowed(name)) continue;
      EXPECT_TRUE(DocumentedLeftover(name)) << what << ": unexpected " << name << " after a kill at stage " << end.stage;
      if (name.find('/') == std::string::npos || name.find(".tmp-") != std::string::npos) ++leftovers;
    }
    if (leftovers > 0) ++counts.leftovers;
    counts.max_leftovers = std::max(counts.max_leftovers, leftovers);
    current = found;
  }
  // The next run removes the leftovers of the killed ones.
  const int next = versions_grow ? current + 1 : 3 - current;
  EXPECT_TRUE(RunChild([&] { write(next); }, -1).exited_ok);
  EXPECT_EQ(check(), next);
  for (const std::string& name : Tree(root)) EXPECT_TRUE(allowed(name)) << what << ": left behind: " << name;
  std::printf("[measured] %s: one write %.1f ms (fork to exit); %d kills at delays uniform in [0, %.1f ms]: %d before "
              "the publish (old version in place), %d after the publish but before the writer returned, %d after "
              "the write; %d left a documented temporary (at most %d at once), all removed by the next run\n",
              what.c_str(), 1e3 * write_s, kKills, 1.2e3 * write_s, counts.before, counts.during, counts.after,
              counts.leftovers, counts.max_leftovers);
  std::fflush(stdout);
  EXPECT_EQ(counts.before + counts.during + counts.after, kKills);
  return counts;
}

class CrashSafeWrites : public ::testing::Test {
 protected:
  // Forked children must not need OpenCV's thread pool (a pool does not survive fork).
  void SetUp() override { cv::setNumThreads(0); }
};

// ------------------------------------------------------------ parameter file

TEST_F(CrashSafeWrites, ParameterFileIsOldOrNew) {
  TempDir dir("params");
  const fs::path path = dir.path() / "rovio.params.json";
  const RobotParams base = RobotParamsFromJson(Json::parse(BuiltinRobotJson("rovio-a")), "rovio-a");
  const auto write = [&](int version) {
    RobotParams p = base;
    // A version marker and a size that differs between versions: a mix would not parse or not agree.
    p.sections["notes"] = {{"version", version},
                           {"padding", std::string(200000 + 50000 * (version % 2), 'a' + version % 26)}};
    p.camera.fx = 500.0 + version;
    SaveRobotParams(path.string(), p);
  };
  const auto check = [&]() -> int {
    const RobotParams p = LoadRobotParams(path.string());  // the runtime's own validation
    const int version = p.sections["notes"]["version"].get<int>();
    EXPECT_EQ(p.sections["notes"]["padding"].get<std::string>().size(), 200000u + 50000u * (version % 2));
    EXPECT_DOUBLE_EQ(p.camera.fx, 500.0 + version);
    return version;
  };
  KillLoop("parameter file", dir.path(), write, check, [](const std::string& n) { return n == "rovio.params.json"; });
}

// ------------------------------------------------------------ dataset (capture)

TEST_F(CrashSafeWrites, CapturedDatasetManifestIsOldOrNew) {
  TempDir dir("capture");
  const fs::path out = dir.path() / "dataset";
  { CaptureDataset create(out.string(), false, "127.0.0.1:1"); }
  // Version = the number of frames; each write adds one (as `rovio capture` after every frame).
  const auto image_of = [](int n) {
    cv::Mat3b image(120, 160);
    cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
    image(0, 0) = cv::Vec3b(static_cast<uchar>(n), 0, 0);
    return image;
  };
  const auto write = [&](int frames) {
    CaptureDataset dataset(out.string(), true, "127.0.0.1:1");
    while (dataset.FrameCount("chessboard") < frames) {
      Frame frame;
      const int n = dataset.FrameCount("chessboard");
      frame.id = "board_" + std::to_string(n);
      frame.set = "chessboard";
      frame.head = Head::kDown;
      dataset.AddFrame(frame, image_of(n));
    }
  };
  const auto check = [&]() -> int {
    const Dataset dataset = LoadDataset(out.string());  // every image named exists
    for (size_t i = 0; i < dataset.frames.size(); ++i) {
      EXPECT_EQ(dataset.frames[i].id, "board_" + std::to_string(i));
      const cv::Mat image = cv::imread(dataset.PathOf(dataset.frames[i].image), cv::IMREAD_COLOR);
      EXPECT_EQ(image.cols, 160);
      EXPECT_EQ(image.rows, 120);
      if (!image.empty()) {
        EXPECT_EQ(static_cast<size_t>(image.at<cv::Vec3b>(0, 0)[0]), i);
      }
    }
    return static_cast<int>(dataset.frames.size());
  };
  // The dataset's files, and at most the image of the frame being added when the
  // kill came after its image and before the manifest naming it (the next run
  // with that frame's id overwrites it).
  const auto allowed = [&](const std::string& name) {
    if (name == "dataset" || name == "dataset/manifest.json" || name == "dataset/images") return true;
    std::smatch m;
    static const std::regex image(R"(dataset/images/board_([0-9]+)\.png)");
    return std::regex_match(name, m, image);
  };
  KillLoop("dataset manifest (capture)", dir.path(), write, check, allowed, /*versions_grow=*/true);
}

// ------------------------------------------------------------ report folder

ReportDocument Document(int version) {
  ReportDocument doc;
  doc.title = "crash test version " + std::to_string(version);
  ReportSection section = MakeSection("main", "Main");
  for (int i = 0; i < 200 + 100 * (version % 2); ++i) {
    section.paragraphs.push_back("paragraph " + std::to_string(i) + " of version " + std::to_string(version));
  }
  ReportTable table;
  table.id = "versions";
  table.caption = "the version";
  table.columns = {"version", "row"};
  for (int i = 0; i < 500 + 200 * (version % 2); ++i) table.rows.push_back({std::to_string(version), std::to_string(i)});
  section.tables.push_back(table);
  ReportFigure figure;
  figure.id = "marker";
  figure.caption = "the version";
  figure.good = "a number";
  figure.svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><text>version " +
               std::to_string(version) + "</text></svg>";
  section.figures.push_back(figure);
  doc.sections.push_back(section);
  doc.summary.push_back({"main", ReportStatus::kInfo, "version " + std::to_string(version)});
  return doc;
}

int VersionIn(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  if (at == std::string::npos) return -1;
  return std::atoi(text.c_str() + at + prefix.size());
}

TEST_F(CrashSafeWrites, ReportFolderIsOldOrNewAsAWhole) {
  TempDir dir("report");
  const fs::path out = dir.path() / "evaluation";
  const ReportDocument documents[3] = {ReportDocument(), Document(1), Document(2)};
  const auto write = [&](int version) {
    // As `rovio evaluate --report` (apps/evaluate_command.cc).
    WriteFolderAtomic(out.string(), [&](const std::string& staging) {
      WriteReport(documents[version], staging);
      WriteJsonAtomic(staging + "/metrics.json", Json{{"version", version}});
    });
  };
  const auto check = [&]() -> int {
    const int version = Json::parse(ReadFileBytes((out / "metrics.json").string()))["version"].get<int>();
    EXPECT_EQ(VersionIn(ReadFileBytes((out / "report.html").string()), "crash test version "), version);
    const std::string md = ReadFileBytes((out / "report.md").string());
    EXPECT_EQ(VersionIn(md, "crash test version "), version);
    EXPECT_NE(md.find("paragraph " + std::to_string(199 + 100 * (version % 2)) + " of version"), std::string::npos);
    const std::string csv = ReadFileBytes((out / "tables" / "versions.csv").string());
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 500 + 200 * (version % 2));
    EXPECT_EQ(VersionIn(csv, "\n"), version);
    EXPECT_EQ(VersionIn(ReadFileBytes((out / "figures" / "marker.svg").string()), "version "), version);
    return version;
  };
  const std::set<std::string> files = {"evaluation",          "evaluation/metrics.json",        "evaluation/report.html",
                                       "evaluation/report.md", "evaluation/tables",              "evaluation/figures",
                                       "evaluation/tables/versions.csv", "evaluation/figures/marker.svg"};
  KillLoop("report folder", dir.path(), write, check, [&](const std::string& n) { return files.count(n) > 0; });
}

// ------------------------------------------------------------ map folder

MapResult MapOfVersion(int version) {
  GridGeometry geometry;
  geometry.cell_m = 0.05;
  geometry.cols = 50 + 20 * version;
  geometry.rows = 40 + 15 * version;
  geometry.origin_x_m = -1.0 * version;
  geometry.origin_y_m = -0.5;
  cv::Mat1b states(geometry.rows, geometry.cols, static_cast<uchar>(CellState::kFree));
  for (int c = 0; c < geometry.cols; ++c) states(version * 10, c) = static_cast<uchar>(CellState::kOccupied);
  MapResult result;
  result.grid = OccupancyGrid::FromStates(geometry, states);
  return result;
}

TEST_F(CrashSafeWrites, MapFolderIsOldOrNewAsAWhole) {
  TempDir dir("map");
  const fs::path out = dir.path() / "map";
  const MapResult maps[3] = {MapResult(), MapOfVersion(1), MapOfVersion(2)};
  const MapperOptions options;
  cv::Size png_size[3];
  for (int v = 1; v <= 2; ++v) png_size[v] = DrawMap(maps[v], nullptr).size();
  ASSERT_NE(png_size[1], png_size[2]);
  const auto write = [&](int version) {
    // As rovio-mapper (apps/rovio_mapper.cc).
    WriteFolderAtomic(out.string(), [&](const std::string& staging) {
      WriteMapOutputs(staging, maps[version], options, nullptr, Json{{"crash_test_version", version}});
    });
  };
  const auto check = [&]() -> int {
    const Json scan = Json::parse(ReadFileBytes((out / "scan.json").string()));
    const int version = scan["crash_test_version"].get<int>();
    const RosMap map = LoadRosMap((out / "map.yaml").string());
    EXPECT_DOUBLE_EQ(map.origin_x_m, -1.0 * version);
    const cv::Mat pgm = cv::imread((out / "map.pgm").string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(pgm.cols, 50 + 20 * version);
    EXPECT_EQ(pgm.rows, 40 + 15 * version);
    const cv::Mat png = cv::imread((out / "map.png").string(), cv::IMREAD_COLOR);
    EXPECT_EQ(png.size(), png_size[version]);
    return version;
  };
  const std::set<std::string> files = {"map", "map/map.yaml", "map/map.pgm", "map/map.png", "map/scan.json"};
  KillLoop("map folder", dir.path(), write, check, [&](const std::string& n) { return files.count(n) > 0; });
}

// ------------------------------------------------------------ the helpers themselves

TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemovedLiveOnesKept) {
  TempDir dir("stale");
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const fs::path stale = dir.path() / (".a.json.tmp-" + std::to_string(dead));
  const fs::path live = dir.path() / (".b.json.tmp-" + std::to_string(getppid()));
  const fs::path other = dir.path() / ".c.json.tmp-x";
  for (const fs::path& p : {stale, live, other}) std::fclose(std::fopen(p.c_str(), "w"));
  EXPECT_EQ(RemoveStaleTemporaries(dir.path().string()), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
}

TEST(AtomicFile, StagedDirKeepsOtherEntriesAndRestoresAnInterruptedSwap) {
  TempDir dir("staged");
  const fs::path out = dir.path() / "out";
  fs::create_directories(out / "figures");
  std::fclose(std::fopen((out / "mine.txt").c_str(), "w"));
  std::fclose(std::fopen((out / "figures" / "old.svg").c_str(), "w"));
  WriteFolderAtomic(out.string(), [](const std::string& staging) {
    fs::create_directories(fs::path(staging) / "figures");
    WriteFileAtomic(staging + "/figures/new.svg", "new");
  });
  EXPECT_TRUE(fs::exists(out / "mine.txt"));
  EXPECT_TRUE(fs::exists(out / "figures" / "old.svg"));
  EXPECT_EQ(ReadFileBytes((out / "figures" / "new.svg").string()), "new");
  // Replaced exactly without keep_other_entries.
  WriteFolderAtomic(out.string(), [](const std::string& staging) { WriteFileAtomic(staging + "/only", "x"); }, false);
  EXPECT_EQ(Tree(out), std::set<std::string>{"only"});
  // A fallback swap killed between its two renames: OUT missing, OUT.partial-PID.old holds it.
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const fs::path old = dir.path() / ("out.partial-" + std::to_string(dead) + ".old");
  const fs::path partial = dir.path() / ("out.partial-" + std::to_string(dead));
  fs::rename(out, old);
  fs::create_directories(partial);
  EXPECT_EQ(RemoveStaleStagingFolders(out.string()), 1);
  EXPECT_TRUE(fs::exists(out / "only"));
  EXPECT_FALSE(fs::exists(old));
  EXPECT_FALSE(fs::exists(partial));
}

}  // namespace
}  // namespace rovio
