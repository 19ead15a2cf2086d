#pragma once

// Synthetic Rovio datasets: the sets `calibration`, `chessboard`, `scan` and
// `colors` rendered from a world and a true robot, with a manifest, the robot's
// true parameter file and per-frame ground truth. Same seed, same bytes.

#include <cstdint>
#include <map>
#include <set>
#include <string>

#include "core/robot_params.h"
#include "datasets/scene.h"

namespace rovio {

inline const std::set<std::string> kSynthSets = {"calibration", "chessboard", "scan", "colors"};
// Sets rendered only when asked for (not in the default `sets`): `forward`,
// the image pairs of ranging by magnification (needs `scan`).
inline const std::set<std::string> kSynthOptionalSets = {"forward"};

struct SynthOptions {
  std::string world = "lab";      // built-in name or scene JSON path
  std::string robot = "rovio-a";  // built-in name or parameter file path
  std::set<std::string> sets = kSynthSets;
  uint64_t seed = 1;
  bool clean = false;  // no noise, lens distortion or JPEG: exact geometry
  bool force = false;  // replace a non-empty output folder
  bool quiet = false;  // no progress on stderr
  int jpeg_quality = 70;
  int threads = 0;     // 0: all cores
  // The `forward` set: at every forward_every-th step of each scan station
  // (steps 0, forward_every, ...), the robot drives forward_m straight ahead
  // from the step's pose and takes an image with both heads (then backs up to
  // where it was; the scan goes on from its own pose). A heading whose drive
  // would end within 0.15 m of an obstacle gets no pair.
  double forward_m = 0.2;
  int forward_every = 3;
};

struct SynthSummary {
  std::string out_dir;
  std::string world;
  std::string colors_world;
  std::string robot;
  std::map<std::string, int> frames_per_set;
  int frames = 0;
  int calibration_distances = 0;
  int scan_stations = 0;
  int scan_steps = 0;
  int missed_turns = 0;
  int forward_pairs = 0;    // scan steps with a forward frame (per head)
  int forward_blocked = 0;  // headings whose forward drive an obstacle blocked
  int colors_train = 0;
  int colors_test = 0;
  double seconds = 0.0;
};

// Loads a robot by built-in name or path.
RobotParams LoadRobot(const std::string& name_or_path);

// Renders the dataset into `out_dir`, built in a temporary sibling folder and
// renamed into place at the end, so a failure never leaves a partial dataset.
// Throws InputError on bad input (bad world, robot, existing folder, ...).
SynthSummary Synthesize(const std::string& out_dir, const SynthOptions& options);

std::string FormatSynthSummary(const SynthSummary& summary);

}  // namespace rovio
