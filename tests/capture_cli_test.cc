// `rovio capture` against the simulated Rovio (robot/sim_rovio.h, in this
// process, on 127.0.0.1 and a free port): a calibration set placed by the
// simulator, with a chessboard set it holds, calibrates to the true robot's
// horizons and focal length; a scan station is a scan set the mapper groups,
// its frames where the simulator's truth log says they were taken; a capture
// stopped by the end of the operator's input or by the robot going away keeps
// a valid manifest of the frames taken.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "calib/floor_model_fit.h"
#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "core/scan_set.h"
#include "datasets/synth.h"
#include "robot/sim_rovio.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// The calibration range (the built-in "range" room) with a flat-based foam
// board, as `rovio synth` calibrates on: its face towards -x at x = 5.975 m.
constexpr double kBoardFaceX = 5.975;
const char* const kBoardWorld = R"({
  "format": "rovio-scene", "version": 1, "name": "range-board",
  "floor": {"material": "carpet"},
  "lighting": {"ambient": 0.55, "diffuse": 0.45, "direction": [0.3, 0.2, -1.0]},
  "objects": [
    {"type": "room", "x_m": [-1.5, 7.0], "y_m": [-3.0, 3.0], "height_m": 2.4, "material": "wall_paint"},
    {"type": "box", "label": "board", "center": [6.0, 0.0], "size_m": [0.05, 1.2, 0.6], "material": "foam_white"}
  ]
})";

std::vector<Json> TruthLines(const fs::path& log) {
  std::vector<Json> lines;
  std::istringstream in(ReadText(log));
  for (std::string line; std::getline(in, line);) lines.push_back(Json::parse(line));
  return lines;
}

Head HeadAt(const Json& truth) { return truth.at("head_position").get<double>() < 135 ? Head::kUp : Head::kDown; }

class CaptureCli : public CommandLineTest {
 protected:
  CaptureCli() : CommandLineTest("rovio_capture_cli") {}

  // A simulated Rovio serving `world` with `robot`, its truth log in the test folder.
  void StartSim(const std::string& world, const std::string& robot, double loss = 0.0) {
    SimRovioOptions options;
    options.world = world;
    options.robot = robot;
    options.seed = 5;
    options.loss = loss;
    options.truth_log = TruthLog().string();
    sim_ = std::make_unique<SimRovio>(options);
    port_ = sim_->Start(0);
  }
  void TearDown() override {
    sim_.reset();
    CommandLineTest::TearDown();
  }
  // A generous timeout: the truth log is paired with the frames one snapshot per
  // frame, and a snapshot retried because a loaded machine (or a sanitizer build)
  // rendered it slowly would add a line.
  std::string Rovio() const { return "--rovio 127.0.0.1:" + std::to_string(port_) + " --timeout 30"; }
  fs::path TruthLog() const { return dir_ / "truth.jsonl"; }
  std::string Out() const { return ShellQuote((dir_ / "set").string()); }

  std::unique_ptr<SimRovio> sim_;
  int port_ = 0;
};

TEST_F(CaptureCli, CalibrationPlacedBySimRecoversRobotBHorizonsAndFocalLength) {
  const fs::path world = dir_ / "range-board.json";
  WriteText(world, kBoardWorld);
  StartSim(world.string(), "rovio-b");
  const RobotParams truth = LoadRobot("rovio-b");
  // A person measures the cameras' offsets once with a ruler: the simulator
  // places the turning centre, so the capture must know where the camera is.
  const double up_ahead = truth.up.forward_m - truth.down.forward_m;
  const std::string distances = "0.2,0.25,0.3,0.4,0.5,0.6,0.7,0.8,1.0,1.15,1.3,1.6,2.0,2.5,3.0,3.5";
  const CommandResult capture =
      Run("capture calibration " + Rovio() + " --out " + Out() + " --place-with-sim --world " +
          ShellQuote(world.string()) + " --obstacle board --distances " + distances + " --down-forward " +
          std::to_string(truth.down.forward_m) + " --up-ahead " + std::to_string(up_ahead) + " --quiet");
  ASSERT_EQ(capture.code, 0) << capture.err;
  const CommandResult boards =
      Run("capture chessboard " + Rovio() + " --out " + Out() + " --append --board-with-sim --world " +
          ShellQuote(world.string()) + " --count 16 --quiet");
  ASSERT_EQ(boards.code, 0) << boards.err;

  // The manifest against the truth log: one snapshot per frame, in order; each
  // calibration frame's camera really was distance_m from the board's face.
  const Dataset dataset = LoadDataset((dir_ / "set").string());
  const std::vector<Json> log = TruthLines(TruthLog());
  ASSERT_EQ(log.size(), dataset.frames.size());
  int calibration = 0, chessboard = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    const Frame& frame = dataset.frames[i];
    EXPECT_EQ(log[i].at("board").get<bool>(), frame.set == "chessboard") << frame.id;
    if (frame.set == "chessboard") {
      ++chessboard;
      continue;
    }
    ++calibration;
    ASSERT_EQ(frame.set, "calibration");
    EXPECT_EQ(HeadAt(log[i]), *frame.head) << frame.id;
    EXPECT_NEAR(log[i].at("yaw_deg").get<double>(), 0.0, 1e-6) << frame.id;
    const double camera_x = log[i].at("x_m").get<double>() + truth.head(*frame.head).forward_m;
    EXPECT_NEAR(kBoardFaceX - camera_x, *frame.distance_m, 1e-3) << frame.id;
    EXPECT_EQ(frame.obstacle.value_or(""), "board");
  }
  EXPECT_EQ(calibration, 16 + 13);  // the up head from 0.35 m on
  EXPECT_EQ(chessboard, 16);
  const std::string manifest = ReadText(dir_ / "set" / "manifest.json");
  EXPECT_FALSE(Contains(manifest, "password")) << manifest;

  // With the chessboard set: the focal length within 1 %, both horizons within 1 px.
  const fs::path params = dir_ / "b.params.json";
  const CommandResult fit = Run("calibrate " + Out() + " --out " + ShellQuote(params.string()) + " --quiet");
  ASSERT_EQ(fit.code, 0) << fit.err;
  const RobotParams got = LoadRobotParams(params.string());
  EXPECT_NEAR(got.camera.fx / truth.camera.fx, 1.0, 0.01);
  EXPECT_NEAR(got.camera.fy / truth.camera.fy, 1.0, 0.01);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(HorizonRowPx(got, head), HorizonRowPx(truth, head), 1.0) << HeadName(head);
  }
  // Without it (the focal length from the floor fit, the heights' priors and
  // the unmodelled lens weighed): the horizons still within 1 px, fy within 3 %.
  const CommandResult floor_only =
      Run("calibrate " + Out() + " --no-chessboard --out " + ShellQuote(params.string()) + " --quiet");
  ASSERT_EQ(floor_only.code, 0) << floor_only.err;
  const RobotParams floor = LoadRobotParams(params.string());
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(HorizonRowPx(floor, head), HorizonRowPx(truth, head), 1.0) << HeadName(head);
  }
  EXPECT_NEAR(floor.camera.fy / truth.camera.fy, 1.0, 0.03);
  std::cout << "[measured] chessboard: fx " << got.camera.fx << " fy " << got.camera.fy << ", horizons "
            << HorizonRowPx(got, Head::kDown) - HorizonRowPx(truth, Head::kDown) << " / "
            << HorizonRowPx(got, Head::kUp) - HorizonRowPx(truth, Head::kUp) << " px; floor only: fy "
            << floor.camera.fy << ", horizons " << HorizonRowPx(floor, Head::kDown) - HorizonRowPx(truth, Head::kDown)
            << " / " << HorizonRowPx(floor, Head::kUp) - HorizonRowPx(truth, Head::kUp) << " px\n";
}

TEST_F(CaptureCli, ScanStationsAreAScanSetWhereTheTruthLogSaysTheyWereTaken) {
  StartSim("lab", "rovio-a", 0.1);
  const CommandResult first = Run("capture scan " + Rovio() + " --out " + Out() + " --steps 5 --quiet");
  ASSERT_EQ(first.code, 0) << first.err;
  sim_->Stop();
  // The operator carries the robot elsewhere: a new station.
  StartSim("lab", "rovio-a", 0.1);
  const CommandResult second = Run("capture scan " + Rovio() + " --out " + Out() + " --append --steps 4");
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_EQ(LineCount(second.err), 4u) << second.err;  // one progress line per step

  const Dataset dataset = LoadDataset((dir_ / "set").string());
  const std::vector<ScanStation> stations = GroupScan(dataset, {Head::kDown, Head::kUp});
  ASSERT_EQ(stations.size(), 2u);
  EXPECT_EQ(stations[0].steps.size(), 5u);
  EXPECT_EQ(stations[1].steps.size(), 4u);
  ASSERT_EQ(dataset.frames.size(), 2u * (5 + 4));
  for (const ScanStation& station : stations) {
    for (const ScanStep& step : station.steps) {
      EXPECT_EQ(step.commanded_yaw_deg, step.step == 0 ? 0.0 : 20.0);
      EXPECT_EQ(*step.down->head, Head::kDown);
      EXPECT_EQ(*step.up->head, Head::kUp);
    }
  }
  // The second simulator's truth log holds the second station's snapshots, one per frame in order.
  const std::vector<Json> log = TruthLines(TruthLog());
  ASSERT_EQ(log.size(), 8u);
  for (size_t i = 0; i < log.size(); ++i) {
    const Frame& frame = dataset.frames[10 + i];
    EXPECT_EQ(HeadAt(log[i]), *frame.head) << frame.id;
    EXPECT_EQ(log[i].at("width").get<int>(), 640);  // the capture set the workbench's resolution
    if (i % 2 == 1) {
      // Both heads of a step see from one pose; a turn (or a lost one) separates the steps.
      EXPECT_NEAR(log[i].at("yaw_deg").get<double>(), log[i - 1].at("yaw_deg").get<double>(), 0.05) << frame.id;
    } else if (i > 0) {
      const double turn = log[i].at("yaw_deg").get<double>() - log[i - 1].at("yaw_deg").get<double>();
      EXPECT_TRUE(std::abs(turn) < 0.05 || std::abs(turn - 20.0) < 12.0) << frame.id << ": " << turn;
    }
  }
}

TEST_F(CaptureCli, EndOfOperatorInputKeepsThePlacementsTaken) {
  StartSim("range", "rovio-a");
  const fs::path input = dir_ / "operator.txt";
  WriteText(input, "\n\n");  // two placements confirmed, then the end of input
  const CommandResult r =
      RunCommand(rovio_, "capture calibration " + Rovio() + " --out " + Out() + " --distances 0.5,0.8,1.2,2.0 --quiet",
                 dir_, input);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Contains(r.err, "stopped before the end")) << r.err;
  const Dataset dataset = LoadDataset((dir_ / "set").string());
  ASSERT_EQ(dataset.frames.size(), 4u);
  EXPECT_EQ(*dataset.frames[0].distance_m, 0.5);
  EXPECT_EQ(*dataset.frames[3].step, 1);
}

TEST_F(CaptureCli, ChessboardFeedbackAndColourFramesToLabel) {
  StartSim("lab", "rovio-a");
  const CommandResult boards =
      Run("capture chessboard " + Rovio() + " --out " + Out() + " --board-with-sim --world lab --count 3 --head up");
  ASSERT_EQ(boards.code, 0) << boards.err;
  EXPECT_EQ(LineCount(boards.err), 3u) << boards.err;  // one line per frame: found, views, coverage
  EXPECT_TRUE(Contains(boards.err, "3/3: board found, 3 views with the board, ")) << boards.err;
  EXPECT_TRUE(Contains(boards.err, "% of the image covered")) << boards.err;
  const fs::path input = dir_ / "operator.txt";
  WriteText(input, "\n\n\n");
  const CommandResult colors =
      RunCommand(rovio_, "capture colors " + Rovio() + " --out " + Out() + " --append --count 2 --quiet", dir_, input);
  ASSERT_EQ(colors.code, 0) << colors.err;
  const Dataset dataset = LoadDataset((dir_ / "set").string());
  ASSERT_TRUE(dataset.board.has_value());
  EXPECT_EQ(dataset.board->cols, 9);
  EXPECT_EQ(dataset.FramesOfSet("chessboard").size(), 3u);
  const std::vector<const Frame*> to_label = dataset.FramesOfSet("colors");
  ASSERT_EQ(to_label.size(), 2u);
  for (const Frame* frame : to_label) EXPECT_TRUE(frame->masks.empty()) << frame->id;
  // The truth log: the panel was in the world for the boards only.
  const std::vector<Json> log = TruthLines(TruthLog());
  ASSERT_EQ(log.size(), 5u);
  for (size_t i = 0; i < log.size(); ++i) EXPECT_EQ(log[i].at("board").get<bool>(), i < 3) << i;
}

TEST_F(CaptureCli, RobotGoneMidScanKeepsAValidManifest) {
  StartSim("lab", "rovio-a");
  auto capture = std::async(std::launch::async,
                            [this] { return Run("capture scan " + Rovio() + " --out " + Out() + " --quiet"); });
  // Stop the robot once a few frames are in (bounded: about 30 s).
  const fs::path manifest = dir_ / "set" / "manifest.json";
  for (int i = 0; i < 300; ++i) {
    if (fs::exists(manifest) && Json::parse(ReadText(manifest)).at("frames").size() >= 4) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  sim_->Stop();
  const CommandResult r = capture.get();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(LineCount(r.err), 1u) << r.err;
  EXPECT_TRUE(Contains(r.err, "rovio at 127.0.0.1:" + std::to_string(port_) + ": ")) << r.err;
  const Dataset dataset = LoadDataset((dir_ / "set").string());  // every image it names exists
  EXPECT_GE(dataset.frames.size(), 4u);
  EXPECT_LT(dataset.frames.size(), 36u);
}

TEST_F(CaptureCli, HelpAndBadInput) {
  for (const char* set : {"calibration", "scan", "chessboard", "colors"}) {
    const CommandResult help = Run(std::string("capture ") + set + " --help");
    EXPECT_EQ(help.code, 0) << set;
    for (const char* option : {"--rovio", "--out", "--append", "--user", "--password", "--quiet"}) {
      EXPECT_TRUE(Contains(help.out, option)) << set << " " << option;
    }
  }
  EXPECT_TRUE(Contains(Run("capture calibration --help").out, "--place-with-sim"));
  EXPECT_TRUE(Contains(Run("capture chessboard --help").out, "--board-with-sim"));
  EXPECT_TRUE(Contains(Run("explore --help").out, "--max-travel"));
  StartSim("range", "rovio-a");
  fs::create_directories(dir_ / "set");
  WriteText(dir_ / "set" / "other.txt", "x");
  EXPECT_TRUE(Contains(RunBadInput("capture colors " + Rovio() + " --out " + Out() + " --count 1").err, "--append"));
  EXPECT_TRUE(Contains(RunBadInput("capture scan --rovio https://127.0.0.1 --out " + Out()).err, "https"));
  EXPECT_TRUE(
      Contains(RunBadInput("capture calibration " + Rovio() + " --out " + Out() + " --user u").err, "--password"));
}

}  // namespace
}  // namespace rovio
