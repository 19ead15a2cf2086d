// The robustness sweep's reduced set (scripts/robustness_sweep.sh runs the
// full one): a built-in world rendered for a robot, the robot calibrated from
// that world's own calibration and chessboard frames, its scans mapped with
// the calibrated file and the mapper's defaults, and the map scored against the
// world's true footprints (the scene truth). The goals are issue 10's: mean
// distance of occupied cells to a footprint <= 5 cm, <= 2 % of them more than
// 20 cm off, >= 90 % of the floor-standing obstacles within 1.5 m of a station
// mapped, <= 1 % of the free cells behind a wall or inside an obstacle (false
// free). The tiled floor's grout lines once passed for obstacle bases in
// calibration (20 cm map error).

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "calib/calibration.h"
#include "core/dataset.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "eval/map_comparison.h"
#include "eval/map_result_comparison.h"
#include "tests/dataset_cache.h"

namespace rovio {
namespace {

struct Case {
  std::string world;
  std::string robot;
};

class MapRobustnessTest : public ::testing::TestWithParam<Case> {};

TEST_P(MapRobustnessTest, CalibratedMapMeetsTheGoals) {
  const Case c = GetParam();
  SynthOptions synth;
  synth.world = c.world;
  synth.robot = c.robot;
  synth.sets = {"calibration", "chessboard", "scan"};
  const std::string dir = CachedDataset("robust-" + c.world + "-" + c.robot, synth);

  const CalibrationResult calibration = Calibrate(dir);
  const std::filesystem::path params_file =
      std::filesystem::temp_directory_path() / ("robust-" + c.world + "-" + c.robot + "-" + std::to_string(getpid()) +
                                                ".params.json");
  SaveRobotParams(params_file.string(), calibration.params);
  const Dataset dataset = LoadDataset(dir);
  const MapperOptions options;
  const MapResult result = MapScan(dataset, calibration.params, params_file.string(), options);
  std::filesystem::remove(params_file);

  const FloorPlanTruth truth = FloorPlanFromSceneTruth(dataset.scene_truth, dir + "/manifest.json");
  const MapComparison m = CompareMapResult(result, truth, options).comparison;
  EXPECT_LE(m.accuracy_m, 0.05);
  double precision_20cm = 0.0;
  for (const PrecisionRecall& pr : m.f1) {
    if (std::abs(pr.threshold_m - 0.20) < 1e-9) precision_20cm = pr.precision;
  }
  EXPECT_GE(precision_20cm, 0.98) << "more than 2 % of the occupied cells are over 20 cm from a footprint";
  EXPECT_GE(m.obstacles_mapped_fraction, 0.9) << m.obstacles_mapped << " of " << m.obstacles_near;
  ASSERT_TRUE(m.false_free.has_value());
  EXPECT_LE(m.false_free->fraction, 0.01) << m.false_free->false_free_cells << " of " << m.false_free->free_cells;
}

INSTANTIATE_TEST_SUITE_P(Worlds, MapRobustnessTest,
                         ::testing::Values(Case{"lab", "rovio-a"}, Case{"baseboard-dark", "rovio-b"},
                                           Case{"tiles", "rovio-a"}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string name = info.param.world + "_" + info.param.robot;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace rovio
