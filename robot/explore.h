#pragma once

// The second paper's semi-online loop on a live Rovio: at each station a
// 360-degree scan (both heads, 18 x 20 degrees; a lost turn is seen in the
// images and made up before the next image, robot/capture.h), the scan mapped
// with core's mapper (vision-measured turns, stations merged by scan
// matching), the cleanest direction on the map (core/navigation.h), a pulsed
// drive there to a safe distance from the nearest obstacle; then the next
// station. After every station the captured dataset, the map (map.yaml,
// map.pgm, map.png, scan.json) and explore.json are written atomically, so a
// run stopped at any point leaves a valid map of the stations done.

#include <string>
#include <vector>

#include "core/navigation.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "robot/capture.h"
#include "robot/rovio_client.h"

namespace rovio {

struct ExploreOptions {
  int stations = 3;
  int steps = 18;
  double max_travel_m = 1.5;  // per move
  double min_travel_m = 0.1;  // a shorter way out ends the run
  int drive_speed = 1;        // 1 (fastest) .. 10
  MapperOptions mapper;
  NavigationOptions navigation;
  LostTurnOptions lost_turn;
  CaptureProgress progress;  // one line per step; may be empty
};

struct ExploreMove {
  DirectionCandidate direction;  // the decision on the map
  int turns = 0;                 // 20-degree turns, counter-clockwise positive
  double forward_m = 0.0;        // the drive commanded
  int pulses = 0;
  int lost_turns = 0;  // lost turn commands seen and made up
};

struct ExploreSummary {
  std::vector<ScanStationLog> stations;
  std::vector<ExploreMove> moves;  // between stations
  int lost_turns = 0;              // scans and moves
  std::string stop_reason;         // "" when every station was done
};

Json ExploreJson(const ExploreSummary& summary);

// Explores from where the robot stands into `out_dir`: dataset/ (the captured
// scans), map.yaml, map.pgm, map.png, scan.json, explore.json. `out_dir` must
// not exist or be empty.
ExploreSummary Explore(RovioClient& client, const RobotParams& params, const std::string& params_path,
                       const std::string& out_dir, const ExploreOptions& options);

}  // namespace rovio
