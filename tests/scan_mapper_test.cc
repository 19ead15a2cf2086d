// The runtime mapper end to end on a clean synthetic scan of the lab world,
// against the world's ground truth (pose_truth, column truth, footprints).

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <unistd.h>

#include "core/dataset.h"
#include "core/edge_boundary.h"
#include "core/ranging.h"
#include "core/ros_map.h"
#include "core/scan_mapper.h"
#include "core/step_perception.h"
#include "datasets/synth.h"
#include "eval/map_metrics.h"
#include "tests/command_line_util.h"
#include "tests/dataset_cache.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class CleanScanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthOptions options;
    options.sets = {"scan"};
    options.clean = true;
    options.seed = 5;
    dir_ = new fs::path(CachedDataset("lab-scan-clean-seed5", options));
    dataset_ = new Dataset(LoadDataset(dir_->string()));
    params_path_ = new std::string(dataset_->PathOf(*dataset_->truth_params));
    params_ = new RobotParams(LoadRobotParams(*params_path_));
  }
  static void TearDownTestSuite() {
    delete params_;
    delete params_path_;
    delete dataset_;
    delete dir_;
  }
  static fs::path* dir_;
  static Dataset* dataset_;
  static std::string* params_path_;
  static RobotParams* params_;
};

fs::path* CleanScanTest::dir_ = nullptr;
Dataset* CleanScanTest::dataset_ = nullptr;
std::string* CleanScanTest::params_path_ = nullptr;
RobotParams* CleanScanTest::params_ = nullptr;

// A run that reuses another run's images and perception (ScanPerceptionCache)
// maps exactly as one that does its own: same poses, same turns, same cells.
TEST_F(CleanScanTest, ReusedPerceptionMapsExactlyAsItsOwn) {
  MapperOptions commanded;
  commanded.commanded_rotation = true;
  ScanPerceptionCache cache;
  MapScan(*dataset_, *params_, *params_path_, MapperOptions{}, &cache);  // ORB run fills it
  const MapResult reused = MapScan(*dataset_, *params_, *params_path_, commanded, &cache);
  const MapResult own = MapScan(*dataset_, *params_, *params_path_, commanded);
  ASSERT_EQ(reused.steps.size(), own.steps.size());
  for (size_t i = 0; i < own.steps.size(); ++i) {
    EXPECT_EQ(reused.steps[i].pose.x_m, own.steps[i].pose.x_m) << i;
    EXPECT_EQ(reused.steps[i].pose.yaw_rad, own.steps[i].pose.yaw_rad) << i;
    EXPECT_EQ(reused.steps[i].rays.size(), own.steps[i].rays.size()) << i;
  }
  EXPECT_EQ(reused.grid.OccupiedCentres(), own.grid.OccupiedCentres());
  EXPECT_EQ(reused.timing.seconds.count("decode"), 0u);  // nothing decoded again
}

// Without the head check the stereo method is the paper's: the up image's
// lowest edge and the first down edge in the shift window (MatchStereoEdges),
// whatever rows the weak contacts give each head for the other methods.
TEST_F(CleanScanTest, WithoutHeadCheckStereoPairsThePapersRows) {
  MapperOptions options;
  options.fusion = FusionRule::kStereo;
  options.head_check = false;
  ASSERT_TRUE(options.weak_edges.enabled);
  const StepPerception perception(*params_, *params_path_, options);
  const cv::Mat down = cv::imread(dataset_->PathOf("images/scan_s0_k00_down.png"), cv::IMREAD_COLOR);
  const cv::Mat up = cv::imread(dataset_->PathOf("images/scan_s0_k00_up.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(down.empty());
  ASSERT_FALSE(up.empty());
  const StepPerception::Observation seen = perception.Observe(down, up);

  StereoEdgeOptions paper;
  paper.edges = options.edges;
  const ShiftRange shifts = StereoShiftRange(*params_, 0.25, 6.0);
  paper.min_shift_px = shifts.min_px;
  paper.max_shift_px = shifts.max_px;
  const StereoEdgeMatch match = MatchStereoEdges(up, down, paper);
  ASSERT_EQ(seen.stereo_up_rows_px.size(), match.row_up_px.size());
  const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  int pairs = 0;
  for (size_t u = 0; u < match.row_up_px.size(); ++u) {
    EXPECT_TRUE(same(seen.stereo_up_rows_px[u], match.row_up_px[u])) << u;
    EXPECT_TRUE(same(seen.stereo_down_rows_px[u], match.row_down_px[u])) << u;
    pairs += std::isfinite(match.row_down_px[u]) ? 1 : 0;
  }
  EXPECT_GT(pairs, 100);
}

TEST_F(CleanScanTest, ColumnRangesWithinTwoPercentUpToOneAndAHalfMetres) {
  const ColumnRanger ranger(*params_, LoadRangingSection(*params_, *params_path_));
  int columns = 0, within = 0;
  for (const Frame* frame : dataset_->FramesOfSet("scan")) {
    const cv::Mat image = cv::imread(dataset_->PathOf(frame->image));
    const ColumnTruth truth = LoadColumnTruth(dataset_->PathOf(*frame->truth_columns));
    const std::vector<double> rows = FindEdgeBoundary(image).row_px;
    const bool down = *frame->head == Head::kDown;
    const ColumnRanges ranges = ranger.Range(down ? RangingMethod::kFlatFloorDown : RangingMethod::kFlatFloorUp, rows, rows);
    // Ranges are referred to the down camera; the truth is from the frame's own camera.
    const Eigen::Vector2d own = CameraToRobot(params_->head(*frame->head)).translation().head<2>();
    for (int u = 0; u < params_->width; u += 2) {
      if (!std::isfinite(truth.range_m[u]) || truth.range_m[u] > 1.5 || !std::isfinite(ranges.range_m[u])) continue;
      const Eigen::Vector2d p = RangePointXY(ranges.origin_xy_m, ranges.range_m[u], ranges.bearing_rad[u]);
      const double range_own = (p - own).norm();
      ++columns;
      within += std::abs(range_own - truth.range_m[u]) <= 0.02 * truth.range_m[u];
    }
  }
  ASSERT_GT(columns, 2000);
  EXPECT_GT(static_cast<double>(within) / columns, 0.9) << within << " of " << columns << " columns within 2 %";
}

TEST_F(CleanScanTest, MapLiesOnTheTrueFootprints) {
  MapperOptions options;
  const MapResult result = MapScan(*dataset_, *params_, *params_path_, options);
  ASSERT_EQ(result.stations.size(), 2u);
  const MapError error = MeasureMapError(result.grid.OccupiedCentres(), dataset_->scene_truth);
  ASSERT_GT(error.cells, 200);
  EXPECT_LE(error.mean_m, 0.05) << "median " << error.median_m << ", p90 " << error.p90_m;
  // Poses: every heading within 2 deg (measured: 0.7 deg at station 0, whose
  // headings come from vision and loop closure alone, 1.3 deg at station 1,
  // which also carries scan matching's turn), the second station within 5 cm
  // (measured 1.2 cm).
  for (const StepResult& step : result.steps) {
    ASSERT_TRUE(step.truth.has_value());
    EXPECT_NEAR(std::remainder(RadToDeg(step.pose.yaw_rad) - step.truth->yaw_deg, 360.0), 0.0,
                2.0)
        << "station " << step.station << " step " << step.step;
  }
  const StepResult& second = *std::find_if(result.steps.begin(), result.steps.end(), [](const StepResult& s) { return s.station == 1; });
  EXPECT_NEAR(second.pose.x_m, second.truth->x_m, 0.05);
  EXPECT_NEAR(second.pose.y_m, second.truth->y_m, 0.05);
}

// rovio-mapper's scan.json "metrics" (eval/map_result_comparison.h): its
// accuracy is the mean distance of the map's occupied cells to the true
// footprints, which eval/map_metrics' MeasureMapError computes independently
// (OpenCV's pointPolygonTest on the scene_truth JSON) from the occupied cells of
// the map.yaml / map.pgm the same run wrote (measured: 2e-9 m apart).
TEST_F(CleanScanTest, MapperWritesMetricsAgainstTheTruth) {
  const ScopedTestFolder scratch("rovio_mapper_metrics");
  const std::string out = (scratch.path() / "map").string();
  const CommandResult r = RunCommand(AppBinary("rovio-mapper"),
                                     "--params " + ShellQuote(*params_path_) + " --scan " + ShellQuote(dir_->string()) +
                                         " --out " + ShellQuote(out),
                                     scratch.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Contains(r.err, "rovio-mapper: map against scene_truth: accuracy ")) << r.err;
  const Json metrics = ReadJsonFile((fs::path(out) / "scan.json").string()).at("metrics");
  const double accuracy = metrics.at("accuracy_m").get<double>();
  ASSERT_TRUE(std::isfinite(accuracy));
  EXPECT_LE(accuracy, 0.05);  // as MapLiesOnTheTrueFootprints asks of the same scan
  EXPECT_GE(accuracy, 0.0);
  EXPECT_EQ(metrics.at("stations_seen_from"), "pose_truth");
  EXPECT_TRUE(std::isfinite(metrics.at("completeness_m").get<double>()));
  EXPECT_TRUE(metrics.at("f1").contains("0.10"));

  const std::vector<Eigen::Vector2d> occupied =
      RosMapToGrid(LoadRosMap((fs::path(out) / "map.yaml").string())).OccupiedCentres();
  const MapError independent = MeasureMapError(occupied, dataset_->scene_truth);
  EXPECT_EQ(metrics.at("occupied_cells").get<int>(), independent.cells);
  // MeasureMapError works in float (cv::Point2f for pointPolygonTest): a point
  // a few metres out is rounded by up to ~3e-7 m; CompareMap works in double.
  EXPECT_NEAR(accuracy, independent.mean_m, 1e-6);
}

// Errors of the turns measured from the images (not those taken from the
// command), degrees, against pose_truth.
std::vector<double> VisionTurnErrorsDeg(const MapResult& result, int steps_per_station) {
  std::vector<double> errors;
  for (size_t i = 0; i < result.steps.size(); ++i) {
    const StepResult& s = result.steps[i];
    if (!s.rotation.ok) continue;
    // The next image of the same station (the closing pair: its first image, a full turn on).
    const StepResult& next = result.steps[i - s.step + (s.step + 1) % steps_per_station];
    const double truth = std::remainder(next.truth->yaw_deg - s.truth->yaw_deg, 360.0);
    errors.push_back(std::abs(RadToDeg(s.rotation.yaw_rad) - truth));
  }
  return errors;
}

TEST_F(CleanScanTest, SiftTurnsWithinAThirdOfADegree) {
  MapperOptions options;
  options.rotation.method = RotationMethod::kSift;
  const std::vector<double> errors = VisionTurnErrorsDeg(MapScan(*dataset_, *params_, *params_path_, options), 18);
  EXPECT_GE(errors.size(), 30u) << "most turns measured from the images";
  for (double e : errors) EXPECT_LE(e, 0.3);
}

TEST_F(CleanScanTest, DefaultOrbTurnsMostlyWithinAThirdOfADegree) {
  const std::vector<double> errors = VisionTurnErrorsDeg(MapScan(*dataset_, *params_, *params_path_, {}), 18);
  ASSERT_GE(errors.size(), 30u) << "most turns measured from the images";
  const long within = std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.3; });
  // A plain-wall pair left to phase correlation is the exception (docs/mapper.md).
  EXPECT_GE(within, static_cast<long>(errors.size()) - 2);
  for (double e : errors) EXPECT_LE(e, 0.75);
}

TEST_F(CleanScanTest, OracleAndCommandedModesRun) {
  MapperOptions options;
  options.oracle = true;
  const MapResult oracle = MapScan(*dataset_, *params_, *params_path_, options);
  EXPECT_LE(MeasureMapError(oracle.grid.OccupiedCentres(), dataset_->scene_truth).mean_m, 0.03);
  for (const StepResult& s : oracle.steps) EXPECT_NEAR(s.pose.x_m, s.truth->x_m, 1e-9);
}

TEST_F(CleanScanTest, NoRayClearsOrMarksFartherThanItsHeadingAllows) {
  // With a lateral tolerance of 2 mm, one standard deviation of a heading
  // (a few hundredths of a degree here) moves a ray that far sideways within
  // a few metres: each ray may clear only up to free_lateral_m / sigma and mark
  // an obstacle only within hit_lateral_m / sigma of its camera.
  MapperOptions options;
  options.free_lateral_m = 0.002;
  options.hit_lateral_m = 0.003;
  const MapResult map = MapScan(*dataset_, *params_, *params_path_, options);
  int limited = 0;
  for (const StepResult& s : map.steps) {
    if (s.step > 0) EXPECT_GT(s.heading_sigma_rad, 0.0) << "station " << s.station << " step " << s.step;
    if (!(s.heading_sigma_rad > 0.0)) continue;
    const double free_reach = options.free_lateral_m / s.heading_sigma_rad;
    const double hit_reach = options.hit_lateral_m / s.heading_sigma_rad;
    // Ranges are measured from each head's camera, the grid's rays start at
    // the down camera: they differ by the up camera's 1.5 cm further forward.
    constexpr double kCameras = 0.02;
    for (const RayEnd& ray : s.rays) {
      const double range = (ray.end_xy - s.origin_world).norm();
      EXPECT_LE(std::min(range, options.max_range_m) - ray.free_margin_m, free_reach + kCameras);
      if (ray.hit) EXPECT_LE(range, hit_reach + kCameras);
      limited += range > free_reach + kCameras;
    }
  }
  EXPECT_GT(limited, 0);  // the limit did cut some rays
}

// A copy of the dataset to break.
fs::path CopyDataset(const fs::path& from, const std::string& name) {
  const fs::path to = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

TEST_F(CleanScanTest, MissingImageIsAClearError) {
  const fs::path broken = CopyDataset(*dir_, "rovio_mapper_missing_image");
  const Dataset dataset = LoadDataset(broken.string());
  fs::remove(dataset.PathOf(dataset.FramesOfSet("scan")[7]->image));
  EXPECT_THROW(LoadDataset(broken.string()), InputError);  // the loader checks every file
  const InputError e = ThrowsInputError([&] { MapScan(dataset, *params_, *params_path_, MapperOptions{}); });
  EXPECT_NE(std::string(e.what()).find(dataset.FramesOfSet("scan")[7]->image), std::string::npos) << e.what();
  fs::remove_all(broken);
}

TEST_F(CleanScanTest, WrongImageSizeIsAClearError) {
  const fs::path broken = CopyDataset(*dir_, "rovio_mapper_small_image");
  const Dataset dataset = LoadDataset(broken.string());
  cv::imwrite(dataset.PathOf(dataset.FramesOfSet("scan")[3]->image), cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90)));
  const InputError e = ThrowsInputError([&] { MapScan(dataset, *params_, *params_path_, MapperOptions{}); });
  EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  fs::remove_all(broken);
}

TEST_F(CleanScanTest, ScanMissingAHeadOrAStepIsAClearError) {
  for (const std::string drop : {"scan_s1_k04_up", "scan_s0_k07_down"}) {
    Dataset dataset = *dataset_;
    std::vector<Frame> kept;
    for (const Frame& f : dataset.frames) {
      if (f.id != drop) kept.push_back(f);
    }
    dataset.frames = kept;
    const InputError e = ThrowsInputError([&] { MapScan(dataset, *params_, *params_path_, MapperOptions{}); });
    EXPECT_NE(std::string(e.what()).find("no image with head"), std::string::npos) << e.what();
  }
  Dataset dataset = *dataset_;
  std::vector<Frame> kept;
  for (const Frame& f : dataset.frames) {
    if (!(f.station == 0 && f.step == 5)) kept.push_back(f);
  }
  dataset.frames = kept;
  const InputError e = ThrowsInputError([&] { MapScan(dataset, *params_, *params_path_, MapperOptions{}); });
  EXPECT_NE(std::string(e.what()).find("step 5 is missing"), std::string::npos) << e.what();
}

TEST_F(CleanScanTest, CurvesMethodWithoutCurvesIsAClearError) {
  MapperOptions options;
  options.models = RangeModels::kCurves;
  const InputError e = ThrowsInputError([&] { MapScan(*dataset_, *params_, *params_path_, options); });
  EXPECT_NE(std::string(e.what()).find("ranging.curves"), std::string::npos) << e.what();
}

TEST(MapperBinaryTest, LinksNeitherCeresNorLibsvm) {
  const std::string binary = AppBinary("rovio-mapper").string();
  ASSERT_TRUE(fs::exists(binary)) << binary;
  FILE* pipe = popen(("ldd " + binary).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string libraries;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe)) libraries += buffer;
  pclose(pipe);
  EXPECT_NE(libraries.find("libopencv_core"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("ceres"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("libsvm"), std::string::npos) << libraries;
}

}  // namespace
}  // namespace rovio

namespace rovio {
namespace {

TEST(MapperBinaryTest, BadInputIsOneLineExitTwoAndNoOutput) {
  const fs::path binary = AppBinary("rovio-mapper");
  const ScopedTestFolder scratch("rovio_mapper_bad");
  const std::string out = (scratch.path() / "out").string();
  EXPECT_EQ(RunCommand(binary, "--help", scratch.path()).code, 0);
  // Missing files: each fails on "cannot open" before any option check. The
  // option checks themselves (--rotation magic, --from '0;0') are tested with
  // real files in tests/mapper_outputs_test.cc.
  const std::vector<std::string> bad = {
      "--params /nonexistent/p.json --scan /nonexistent --out " + out,
      "--scan /nonexistent --out " + out,
      "--params /nonexistent/p.json --scan /nonexistent --out " + out + " --rotation magic",
      "plan --map /nonexistent/map.yaml --from 0,0 --to 1,1",
      "plan --map /nonexistent/map.yaml --from '0;0' --to 1,1"};
  for (const std::string& args : bad) {
    const CommandResult r = RunCommand(binary, args, scratch.path());
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(LineCount(r.err), 1u) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace rovio

namespace rovio {
namespace {

// The clean lab scan of seed 2, mapped with the defaults and the true parameter file.
MapResult MapCleanLabSeed2() {
  SynthOptions synth;
  synth.sets = {"scan"};
  synth.clean = true;
  synth.seed = 2;
  const Dataset dataset = LoadDataset(CachedDataset("lab-scan-clean-seed2", synth));
  const std::string params = dataset.PathOf(*dataset.truth_params);
  return MapScan(dataset, LoadRobotParams(params), params, MapperOptions{});
}

// Seed 2's first station loses a turn and two of its pairs, one of them the
// closing pair, cannot be measured; the robot then really moves 34 deg and
// 0.73 m off its command. The closing pair must take the loop's residual (it is
// no turn the robot made) and scan matching must search beyond ICP's basin:
// before both, the second station landed 17 deg and 37 cm off.
TEST(ScanMatchingTest, SecondStationFoundAfterALostTurnAndAFarOffMove) {
  const MapResult result = MapCleanLabSeed2();
  const StepResult& second = result.steps.at(18);
  ASSERT_EQ(second.station, 1);
  const FramePose truth = *second.truth;
  const FramePose commanded{result.stations.at(1).start_commanded.x_m, result.stations.at(1).start_commanded.y_m,
                            RadToDeg(result.stations.at(1).start_commanded.yaw_rad)};
  ASSERT_GT(std::abs(std::remainder(commanded.yaw_deg - truth.yaw_deg, 360.0)), 20.0) << "the case this test is for";
  EXPECT_NEAR(second.pose.x_m, truth.x_m, 0.05);
  EXPECT_NEAR(second.pose.y_m, truth.y_m, 0.05);
  EXPECT_NEAR(std::remainder(RadToDeg(second.pose.yaw_rad) - truth.yaw_deg, 360.0), 0.0, 2.0);
}

// A lost turn (the robot did not move between two images) is measured as 0
// from the unchanged views, and no real turn is taken for one: checked against
// pose_truth on the seed whose first station loses a turn.
TEST(LostTurnScanTest, EveryLostTurnAndOnlyThoseSeenAsAnUnchangedView) {
  const MapResult result = MapCleanLabSeed2();
  int lost = 0;
  for (size_t i = 0; i + 1 < result.steps.size(); ++i) {
    const StepResult& s = result.steps[i];
    const StepResult& next = result.steps[i + 1];
    if (next.station != s.station) continue;  // the closing pair
    const double true_turn_deg = std::remainder(next.truth->yaw_deg - s.truth->yaw_deg, 360.0);
    const bool was_lost = std::abs(true_turn_deg) < 0.5;
    lost += was_lost;
    EXPECT_EQ(s.rotation_source == "vision unchanged view", was_lost)
        << "station " << s.station << " step " << s.step << ": true turn " << true_turn_deg << " deg, source "
        << s.rotation_source;
    if (was_lost) EXPECT_EQ(s.turn_used_rad, 0.0);
  }
  EXPECT_GE(lost, 1) << "the case this test is for";
}

// The arena (the first paper's cones and tags): colours trained with
// `rovio train-colors` on the dataset's colors frames, then the scan mapped;
// every map target must lie on a true landmark of its class.
TEST(ScanTargetsTest, MapTargetsLieOnTheTrueLandmarks) {
  SynthOptions synth;
  synth.world = "arena";
  synth.sets = {"scan", "colors"};
  const std::string dir = CachedDataset("arena-scan-colors-seed1", synth);
  const ScopedTestFolder scratch("rovio_mapper_colors");
  const std::string params = (scratch.path() / "colors.params.json").string();
  const std::string args =
      "train-colors " + dir + " --params " + dir + "/robot_truth.params.json --out " + params +
      " --features rgb --kernel linear --quiet";
  const CommandResult trained = RunCommand(RovioBinary(), args, scratch.path());
  ASSERT_EQ(trained.code, 0) << trained.err;
  const Dataset dataset = LoadDataset(dir);
  const MapResult result = MapScan(dataset, LoadRobotParams(params), params, MapperOptions{});

  int cones = 0, tags = 0;
  for (const MapTarget& t : result.targets) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Json& l : dataset.scene_truth["landmarks"]) {
      if (l["label"] != t.class_name) continue;
      nearest = std::min(nearest, std::hypot(l["x_m"].get<double>() - t.position_m.x(),
                                             l["y_m"].get<double>() - t.position_m.y()));
    }
    EXPECT_LE(nearest, 0.05) << t.class_name << " at " << t.position_m.transpose();
    (t.class_name == "cone" ? cones : tags) += 1;
  }
  // In range of the two stations (measured: 4 of 5 cones, 3 of 5 tags).
  EXPECT_GE(cones, 3);
  EXPECT_GE(tags, 2);
}

TEST(ClusterSightingsTest, MergesNearbySightingsOfOneClassAndDropsStrays) {
  const auto sighting = [](const std::string& name, double x, double y, double distance) {
    TargetSighting s;
    s.class_name = name;
    s.world_m = Eigen::Vector3d(x, y, 0.0);
    s.distance_m = distance;
    return s;
  };
  const std::vector<MapTarget> targets = ClusterSightings(
      {sighting("cone", 1.00, 0.00, 1.0), sighting("cone", 1.02, 0.01, 0.5), sighting("cone", 0.99, -0.01, 2.0),
       sighting("tag", 1.01, 0.00, 1.0), sighting("tag", 1.00, 0.02, 1.0), sighting("tag", 1.03, 0.01, 1.5),
       sighting("cone", 3.00, 3.00, 1.0)},
      0.15, 3);
  ASSERT_EQ(targets.size(), 2u);  // the lone cone at (3, 3) is a stray
  EXPECT_EQ(targets[0].class_name, "cone");
  EXPECT_EQ(targets[0].sightings, 3);
  EXPECT_NEAR(targets[0].position_m.x(), 1.00, 1e-12);  // per-coordinate medians
  EXPECT_NEAR(targets[0].position_m.y(), 0.00, 1e-12);
  EXPECT_EQ(targets[1].class_name, "tag");
  EXPECT_NEAR(targets[1].position_m.x(), 1.01, 1e-12);
  EXPECT_NEAR(targets[1].position_m.y(), 0.01, 1e-12);
}

}  // namespace
}  // namespace rovio
