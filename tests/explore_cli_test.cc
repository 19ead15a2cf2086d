// `rovio explore` against the simulated Rovio (in this process, 127.0.0.1, a
// free port) in the lab world, losing a tenth of its drive commands and
// turning with 3-degree errors: three stations mapped within 10 cm of the
// world's true obstacle footprints, and every lost turn seen in the images
// and made up (the truth log against the run's log and the mapper's turn
// sources). The simulated head and turns run at twice the robot's speed, the
// client's waits scaled with them: the same motions, in less test time.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/ros_map.h"
#include "core/scan_set.h"
#include "eval/map_metrics.h"
#include "robot/sim_rovio.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

std::vector<Json> TruthLines(const fs::path& log) {
  std::vector<Json> lines;
  std::istringstream in(ReadText(log));
  for (std::string line; std::getline(in, line);) lines.push_back(Json::parse(line));
  return lines;
}

double TurnDeg(const Json& from, const Json& to) {
  return std::remainder(to.at("yaw_deg").get<double>() - from.at("yaw_deg").get<double>(), 360.0);
}

double MovedM(const Json& from, const Json& to) {
  return std::hypot(to.at("x_m").get<double>() - from.at("x_m").get<double>(),
                    to.at("y_m").get<double>() - from.at("y_m").get<double>());
}

class ExploreCli : public CommandLineTest {
 protected:
  ExploreCli() : CommandLineTest("rovio_explore_cli") {}
};

TEST_F(ExploreCli, ThreeStationsInTheLabMapTheObstaclesAndMakeUpEveryLostTurn) {
  const fs::path source = SourceDir();
  SimRovioOptions options;
  options.world = "lab";
  options.robot = "rovio-a";
  options.seed = 11;
  options.loss = 0.1;
  options.motion.turn_error_deg = 3.0;
  options.motion.head_travel_s = 0.5;  // twice the robot's speed ...
  options.motion.turn_rate_deg_s = 114.0;
  options.truth_log = (dir_ / "truth.jsonl").string();
  SimRovio sim(options);
  const int port = sim.Start(0);

  const fs::path out = dir_ / "explore";
  const CommandResult r = Run("explore --rovio 127.0.0.1:" + std::to_string(port) + " --params " +
                              ShellQuote((source / "datasets/robots/rovio-a.params.json").string()) + " --out " +
                              ShellQuote(out.string()) + " --stations 3 --max-travel 1.2 --head-wait 0.55" +
                              " --turn-wait 0.3 --timeout 30 --quiet");  // ... and the waits with it; a slow
                              // snapshot on a loaded machine must not be retried (one truth line per frame)
  ASSERT_EQ(r.code, 0) << r.err;
  sim.Stop();

  // The captured dataset: three full stations, both heads, the moves between them.
  const Dataset dataset = LoadDataset((out / "dataset").string());
  const std::vector<ScanStation> stations = GroupScan(dataset, {Head::kDown, Head::kUp});
  ASSERT_EQ(stations.size(), 3u);
  for (const ScanStation& s : stations) {
    EXPECT_EQ(s.steps.size(), 18u);
    EXPECT_EQ(s.commanded_move.has_value(), s.station > 0);
  }

  // The map against the world's true footprints (eval's map error, as for synthetic datasets).
  const OccupancyGrid grid = RosMapToGrid(LoadRosMap((out / "map.yaml").string()));
  const MapError error = MeasureMapError(grid.OccupiedCentres(), SceneTruthJson(sim.world()));
  EXPECT_GT(error.cells, 200);
  EXPECT_LE(error.mean_m, 0.10);

  // Lost turns in the truth log: two snapshots with the same head in a row have
  // a turn command between them; a lost one leaves the pose as it was.
  const std::vector<Json> truth = TruthLines(dir_ / "truth.jsonl");
  int lost = 0;
  for (size_t i = 1; i < truth.size(); ++i) {
    if (truth[i].at("head_position") != truth[i - 1].at("head_position")) continue;
    if (std::abs(TurnDeg(truth[i - 1], truth[i])) < 1.0 && MovedM(truth[i - 1], truth[i]) < 0.01) ++lost;
  }
  const Json run = ReadJsonFile((out / "explore.json").string());
  EXPECT_GE(lost, 2);  // the simulator did lose some: the check below can fail
  EXPECT_EQ(run.at("lost_turns").get<int>(), lost);
  // ... and none is left in the data: every step's first image is a real turn after the last one's.
  for (const Json& station : run.at("stations")) {
    const Json& frames = station.at("frames");
    ASSERT_EQ(frames.size(), 36u);
    for (size_t k = 2; k < frames.size(); k += 2) {
      const Json& before = truth.at(frames[k - 1].at("snapshot").get<size_t>());
      const Json& after = truth.at(frames[k].at("snapshot").get<size_t>());
      EXPECT_GT(TurnDeg(before, after), 8.0) << frames[k].at("id");
    }
  }
  const Json scan = ReadJsonFile((out / "scan.json").string());
  for (const Json& step : scan.at("steps")) {
    EXPECT_NE(step.at("rotation_to_next").at("source"), "vision unchanged view");
  }
  std::cout << "[measured] map mean error " << error.mean_m << " m over " << error.cells << " cells (p90 "
            << error.p90_m << " m); lost turns " << run.at("lost_turns") << " detected of " << lost << "\n";
}

}  // namespace
}  // namespace rovio
