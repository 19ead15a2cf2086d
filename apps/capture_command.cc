#include "apps/capture_command.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "apps/command_exit.h"
#include "apps/rovio_connection.h"
#include "calib/calibration.h"
#include "core/error.h"
#include "core/output_lock.h"
#include "core/text_format.h"
#include "datasets/calibration_placement.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "robot/capture.h"
#include "robot/sim_control.h"

namespace rovio {
namespace {

struct CaptureArgs {
  RovioConnectionArgs connection;
  std::string out;
  bool append = false;
  bool quiet = false;
};

// `rovio synth`'s calibration distances from 0.2 m: nearer, the down head sees no base.
std::vector<double> DefaultDistances() {
  std::vector<double> distances;
  for (double d : SynthCalibrationDistancesM()) {
    if (d >= 0.2) distances.push_back(d);
  }
  return distances;
}

struct CalibrationArgs {
  CaptureArgs common;
  std::vector<double> distances = DefaultDistances();
  bool place_with_sim = false;
  std::string world = "lab";
  double up_ahead_m = kNominalUpForwardM - kNominalDownForwardM;
  double down_forward_m = kNominalDownForwardM;
  double up_from_m = 0.35;
  std::string obstacle = "box";
  bool obstacle_given = false;
};

struct ScanArgs {
  CaptureArgs common;
  int steps = 18;
};

struct FramesArgs {
  CaptureArgs common;
  int count = 20;
  std::string head = "down";
  std::string board = "9x6";
  double square_m = 0.025;
  bool board_with_sim = false;
  std::string world = "lab";
  std::string aim_robot = "rovio-a";
  uint64_t seed = 1;
};

void AddCommonOptions(CLI::App* cmd, CaptureArgs& args) {
  AddRovioConnectionOptions(*cmd, args.connection);
  cmd->add_option("--out", args.out, "Dataset folder (created; must not exist or be empty unless --append)")
      ->required();
  cmd->add_flag("--append", args.append, "Add to the dataset in --out");
  cmd->add_flag("--quiet", args.quiet, "No progress on stderr (prompts still go there)");
}

CaptureProgress ProgressOf(const CaptureArgs& args) {
  if (args.quiet) return {};
  return [](const std::string& line) { std::cerr << line << "\n"; };
}

// The client set up for capture, and the dataset opened (in that order: a robot
// that does not answer leaves no folder behind).
struct Session {
  std::unique_ptr<OutputLock> lock;  // the dataset's, for the whole run (docs/outputs.md); released last
  std::unique_ptr<RovioClient> client;
  std::unique_ptr<CaptureDataset> out;
  RovioClientOptions options;
};

Session Open(const CaptureArgs& args) {
  Session s;
  s.options = RovioClientOptionsFrom(args.connection);
  s.client = std::make_unique<RovioClient>(s.options);
  SetWorkbenchCamera(*s.client);
  s.lock = std::make_unique<OutputLock>(args.out);
  s.out = std::make_unique<CaptureDataset>(args.out, args.append, s.client->address());
  return s;
}

// The operator's answer on stdin: false at the end of input or on "q".
bool OperatorReady(const std::string& prompt) {
  std::cerr << prompt << " [Enter to take, q to stop] " << std::flush;
  std::string line;
  if (!std::getline(std::cin, line)) {
    std::cerr << "\n";
    return false;
  }
  return line != "q" && line != "quit";
}

void Finish(const std::string& what, const CaptureSummary& summary, const CaptureDataset& out) {
  const std::string line = what + ": " + std::to_string(summary.frames) + " frames written, " +
                           std::to_string(out.dataset().frames.size()) + " in " + out.dataset().dir + "/manifest.json";
  if (summary.stopped) throw CommandExit(kExitStopped, line + " (stopped before the end; every frame taken is kept)");
  std::cout << line << "\n";
}

void RunCalibration(const CalibrationArgs& args) {
  for (double d : args.distances) {
    if (!(d > args.up_ahead_m) || d > 20.0) {
      throw InputError(
          "", "--distances",
          "distance " + std::to_string(d) + " m is not in (" + std::to_string(args.up_ahead_m) + ", 20] m");
    }
  }
  // The world is read before anything is written: a bad name is bad input.
  std::optional<Scene> world;
  if (args.place_with_sim) world = LoadWorld(args.world);
  Session s = Open(args.common);
  SimControl sim(s.options);
  PlaceRobot place;
  if (args.place_with_sim) {
    place = [&](double distance, int, HeadPosition head) -> std::optional<std::string> {
      CalibrationPlacementOptions faces;
      if (args.obstacle_given) faces.obstacle = args.obstacle;
      const auto at = FindCalibrationPlacement(*world, distance + args.down_forward_m, faces);
      if (!at) throw InputError("", "--distances", "no face of the world allows " + FixedDigits(distance, 3) + " m");
      sim.Place(at->pose, head);
      return at->obstacle;
    };
  } else {
    place = [&](double distance, int index, HeadPosition) -> std::optional<std::string> {
      const bool ready =
          OperatorReady("capture calibration: " + std::to_string(index + 1) + "/" +
                        std::to_string(args.distances.size()) + ": put the robot square to a flat obstacle face (" +
                        args.obstacle + "), its down camera " + FixedDigits(distance, 3) + " m from the face's base");
      if (!ready) return std::nullopt;
      return std::string();
    };
  }
  CalibrationCaptureOptions options;
  options.distances_m = args.distances;
  options.up_ahead_m = args.up_ahead_m;
  options.up_from_m = args.up_from_m;
  options.obstacle = args.obstacle;
  Finish("capture calibration", CaptureCalibration(*s.client, *s.out, options, place, ProgressOf(args.common)), *s.out);
}

void RunScan(const ScanArgs& args) {
  Session s = Open(args.common);
  ScanCaptureOptions options;
  options.steps = args.steps;
  const int station = s.out->NextStation();
  // A further station: the operator moved the robot; how far is not known.
  const ScanStationLog log = CaptureScanStation(*s.client, *s.out, station, options, ProgressOf(args.common));
  std::cout << "capture scan: station " << station << ", " << log.steps << " steps, " << 2 * log.steps
            << " frames written to " << s.out->dataset().dir << "/manifest.json\n";
}

HeadPosition HeadOf(const std::string& name) { return name == "up" ? HeadPosition::kUp : HeadPosition::kDown; }

Board ParseBoard(const FramesArgs& args) {
  Board board;
  char x = 0;
  std::istringstream in(args.board);
  if (!(in >> board.cols >> x >> board.rows) || x != 'x' || !in.eof() || board.cols < 2 || board.rows < 2 ||
      board.cols > 100 || board.rows > 100) {
    throw InputError("", "--board", "expected COLSxROWS inner corners (e.g. 9x6), found \"" + args.board + "\"");
  }
  board.square_m = args.square_m;
  return board;
}

// /sim/board's angles of a panel with these axes: R = [u x v, -u, -v] as yaw-pitch-roll (z, y, x).
SimBoardPose BoardPoseOf(const ChessboardHold& hold, const Board& board) {
  const Eigen::Vector2d size = ChessboardPanelSize(board.cols, board.rows, board.square_m);
  Eigen::Matrix3d R;
  R.col(0) = hold.axis_u.cross(hold.axis_v);
  R.col(1) = -hold.axis_u;
  R.col(2) = -hold.axis_v;
  const Eigen::Vector3d centre = hold.origin + hold.axis_u * size.x() / 2 + hold.axis_v * size.y() / 2;
  return {centre.x(),
          centre.y(),
          centre.z(),
          RadToDeg(std::atan2(R(1, 0), R(0, 0))),
          RadToDeg(std::asin(std::clamp(-R(2, 0), -1.0, 1.0))),
          RadToDeg(std::atan2(R(2, 1), R(2, 2)))};
}

// The simulator's panel held where a person would hold it (datasets/calibration_placement.h),
// aimed with a nominal robot's camera, the robot placed facing a wall at 1.5 m.
ArrangeView SimBoardArranger(const FramesArgs& args, const Board& board, const Scene& world, SimControl& sim) {
  const std::optional<CalibrationPlacement> spot = FindCalibrationPlacement(world, 1.5);
  if (!spot) throw InputError(world.file, "", "no clear spot 1.5 m from a wall to hold the board at");
  sim.Place(spot->pose, HeadOf(args.head));
  auto aim = std::make_shared<RobotParams>(LoadRobot(args.aim_robot));
  auto rng = std::make_shared<std::mt19937_64>(args.seed);
  return [&args, &board, &sim, spot, aim, rng](int i) {
    const Head head = args.head == "up" ? Head::kUp : Head::kDown;
    const std::optional<ChessboardHold> hold = SampleChessboardHold(*aim, head, board, i, args.count, 40.0, *rng);
    if (!hold) throw InputError("", "--aim-robot", "no board pose fits this robot's view");
    const Eigen::Isometry3d to_world = RobotToWorld(spot->pose);
    sim.HoldBoard(BoardPoseOf(
        {to_world * hold->origin, to_world.linear() * hold->axis_u, to_world.linear() * hold->axis_v}, board));
    return true;
  };
}

void RunChessboard(const FramesArgs& args) {
  const Board board = ParseBoard(args);
  std::optional<Scene> world;
  if (args.board_with_sim) world = LoadWorld(args.world);
  Session s = Open(args.common);
  SimControl sim(s.options);
  ArrangeView arrange = [&](int i) {
    return OperatorReady(
        "capture chessboard: " + std::to_string(i + 1) + "/" + std::to_string(args.count) +
        ": hold the board in view at 0.3-0.6 m, tilted another way, covering another part of the image");
  };
  if (args.board_with_sim) arrange = SimBoardArranger(args, board, *world, sim);
  const CaptureSummary summary =
      CaptureChessboard(*s.client, *s.out, args.count, board, HeadOf(args.head), arrange, ProgressOf(args.common));
  if (args.board_with_sim) sim.RemoveBoard();
  Finish("capture chessboard", summary, *s.out);
}

void RunColors(const FramesArgs& args) {
  Session s = Open(args.common);
  const ArrangeView arrange = [&](int i) {
    return OperatorReady("capture colors: " + std::to_string(i + 1) + "/" + std::to_string(args.count) +
                         ": point the robot at targets (cones, tags) from another place");
  };
  Finish("capture colors",
         CaptureColors(*s.client, *s.out, args.count, HeadOf(args.head), arrange, ProgressOf(args.common)), *s.out);
}

void RegisterCalibration(CLI::App& capture) {
  auto args = std::make_shared<CalibrationArgs>();
  CLI::App* cmd = capture.add_subcommand(
      "calibration",
      "Per distance: the operator puts the robot square to a flat obstacle face (or --place-with-sim does), then "
      "an image with each head; written as a calibration set for `rovio calibrate`.");
  AddCommonOptions(cmd, args->common);
  cmd->add_option("--distances", args->distances, "Distances, m, from the down camera to the face (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_flag("--place-with-sim", args->place_with_sim,
                "Place the robot through the simulator's POST /sim/place (a simulated Rovio only)");
  cmd->add_option("--world", args->world, "--place-with-sim: the world the simulator serves")->capture_default_str();
  cmd->add_option("--up-ahead", args->up_ahead_m, "The up camera's offset ahead of the down one, m")
      ->check(CLI::Range(-0.1, 0.1))
      ->capture_default_str();
  cmd->add_option("--up-from", args->up_from_m,
                  "Nearer than this, m, only the down head's image (the up head sees no base)")
      ->check(CLI::Range(0.0, 20.0))
      ->capture_default_str();
  cmd->add_option("--down-forward", args->down_forward_m,
                  "--place-with-sim: the down camera's offset ahead of the turning centre, m")
      ->check(CLI::Range(-0.2, 0.2))
      ->capture_default_str();
  CLI::Option* obstacle = cmd->add_option(
      "--obstacle", args->obstacle,
      "Label of the obstacle the operator uses (--place-with-sim: only faces of the world's objects with this label)");
  obstacle->capture_default_str();
  cmd->callback([args, obstacle]() {
    args->obstacle_given = obstacle->count() > 0;
    RunCalibration(*args);
  });
}

void RegisterScan(CLI::App& capture) {
  auto args = std::make_shared<ScanArgs>();
  CLI::App* cmd = capture.add_subcommand(
      "scan",
      "One 360-degree station, the papers' control sequence: per step the head-down and head-up images and a "
      "20-degree turn; written as a scan set (a further station with --append).");
  AddCommonOptions(cmd, args->common);
  cmd->add_option("--steps", args->steps, "Steps of 20 degrees")->check(CLI::Range(1, 36))->capture_default_str();
  cmd->callback([args]() { RunScan(*args); });
}

void AddFramesOptions(CLI::App* cmd, FramesArgs& args) {
  AddCommonOptions(cmd, args.common);
  cmd->add_option("--count", args.count, "Frames to take")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--head", args.head, "Head position")->check(CLI::IsMember({"down", "up"}))->capture_default_str();
}

void RegisterChessboard(CLI::App& capture) {
  auto args = std::make_shared<FramesArgs>();
  args->head = "up";
  CLI::App* cmd = capture.add_subcommand(
      "chessboard", "Images of a chessboard the operator moves, with live feedback: found or not, views, coverage.");
  AddFramesOptions(cmd, *args);
  cmd->add_option("--board", args->board, "Inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", args->square_m, "Square side, m")->check(CLI::Range(1e-4, 1.0))->capture_default_str();
  cmd->add_flag("--board-with-sim", args->board_with_sim,
                "Hold the simulator's chessboard panel (POST /sim/board) where a person would, instead of asking");
  cmd->add_option("--world", args->world, "--board-with-sim: the world the simulator serves")->capture_default_str();
  cmd->add_option("--aim-robot", args->aim_robot,
                  "--board-with-sim: the camera the board is aimed at (a nominal Rovio)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "--board-with-sim: the board poses' random seed")->capture_default_str();
  cmd->callback([args]() { RunChessboard(*args); });
}

void RegisterColors(CLI::App& capture) {
  auto args = std::make_shared<FramesArgs>();
  CLI::App* cmd = capture.add_subcommand("colors", "Frames to label for colour training (masks are drawn later).");
  AddFramesOptions(cmd, *args);
  cmd->callback([args]() { RunColors(*args); });
}

}  // namespace

void RegisterCaptureCommand(CLI::App& app) {
  CLI::App* capture = app.add_subcommand("capture", "Capture a dataset from a Rovio (docs/robot.md).");
  capture->require_subcommand(1);
  RegisterCalibration(*capture);
  RegisterScan(*capture);
  RegisterChessboard(*capture);
  RegisterColors(*capture);
}

}  // namespace rovio
