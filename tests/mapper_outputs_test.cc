// rovio-mapper's normal run, read back from what it writes (core/map_output.cc,
// apps/rovio_mapper.cc): map.yaml / map.pgm as ROS map_server reads them,
// map.png's cells against the pgm's, scan.json's steps against the dataset's
// pose_truth, the true obstacles near the stations all mapped (completeness,
// not only precision), `plan` on the written map, the option checks with real
// files (so the error cannot be "cannot open"), and the mapper's other modes
// (commanded rotation: poses follow the manifest's commands exactly).
//
// Expectations come from the synthetic world's ground truth, the ROS map
// format and the manifest's commands, never from an earlier run.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "datasets/synth.h"
#include "tests/command_line_util.h"
#include "tests/dataset_cache.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// Distance from p to the segment ab.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Distance from p to a polygon's outline (points inside count as their distance to the outline too).
double OutlineDistance(const Eigen::Vector2d& p, const Json& footprint) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < footprint.size(); ++i) {
    const Json& a = footprint[i];
    const Json& b = footprint[(i + 1) % footprint.size()];
    best = std::min(best, SegmentDistance(p, {a[0].get<double>(), a[1].get<double>()},
                                          {b[0].get<double>(), b[1].get<double>()}));
  }
  return best;
}

class MapperOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthOptions options;  // as tests/scan_mapper_test.cc's CleanScanTest (one cached dataset)
    options.sets = {"scan"};
    options.clean = true;
    options.seed = 5;
    dir_ = new std::string(CachedDataset("lab-scan-clean-seed5", options));
    dataset_ = new Dataset(LoadDataset(*dir_));
    params_ = new std::string(dataset_->PathOf(*dataset_->truth_params));
    out_ = new fs::path(fs::temp_directory_path() / ("rovio_mapper_outputs_" + std::to_string(getpid())));
    fs::remove_all(*out_);
    fs::create_directories(*out_);
    run_ = new CommandResult(RunCommand(AppBinary("rovio-mapper"),
                                        "--params " + ShellQuote(*params_) + " --scan " + ShellQuote(*dir_) +
                                            " --out " + ShellQuote((*out_ / "map").string()) + " --quiet",
                                        *out_));
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*out_, ignored);
    delete run_;
    delete out_;
    delete params_;
    delete dataset_;
    delete dir_;
  }
  void SetUp() override { ASSERT_EQ(run_->code, 0) << run_->err; }

  static fs::path Map() { return *out_ / "map"; }
  // Each station's true start (its step 0's pose_truth).
  static std::map<int, FramePose> StationStarts() {
    std::map<int, FramePose> starts;
    for (const Frame* f : dataset_->FramesOfSet("scan")) {
      if (f->step == 0 && f->pose_truth) starts[*f->station] = *f->pose_truth;
    }
    return starts;
  }

  static std::string* dir_;
  static Dataset* dataset_;
  static std::string* params_;
  static fs::path* out_;
  static CommandResult* run_;
};

std::string* MapperOutputs::dir_ = nullptr;
Dataset* MapperOutputs::dataset_ = nullptr;
std::string* MapperOutputs::params_ = nullptr;
fs::path* MapperOutputs::out_ = nullptr;
CommandResult* MapperOutputs::run_ = nullptr;

// map_server's format: the yaml names the pgm, the default 5 cm cell, trinary
// values 0 (occupied), 254 (free), 205 (unknown), thresholds 0.65 / 0.196.
TEST_F(MapperOutputs, MapYamlAndPgmAreWhatMapServerReads) {
  const std::string yaml = ReadText(Map() / "map.yaml");
  EXPECT_TRUE(Contains(yaml, "image: map.pgm\n")) << yaml;
  EXPECT_TRUE(Contains(yaml, "resolution: 0.05\n")) << yaml;
  EXPECT_TRUE(Contains(yaml, "negate: 0\n")) << yaml;
  EXPECT_TRUE(Contains(yaml, "occupied_thresh: 0.65\n")) << yaml;
  EXPECT_TRUE(Contains(yaml, "free_thresh: 0.196\n")) << yaml;
  const cv::Mat pgm = cv::imread((Map() / "map.pgm").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(pgm.empty());
  ASSERT_EQ(pgm.type(), CV_8UC1);
  const int occupied = cv::countNonZero(pgm == 0), free = cv::countNonZero(pgm == 254),
            unknown = cv::countNonZero(pgm == 205);
  EXPECT_EQ(occupied + free + unknown, static_cast<int>(pgm.total())) << "only the three trinary values";
  EXPECT_GT(occupied, 200);
  EXPECT_GT(free, occupied) << "a room seen from inside is mostly free floor";
}

// map.png: 6 pixels per cell, the pgm's rows in the same order (top = max y);
// occupied cells dark, free ones light. Rays are blended over the cells at 35 %
// and the truth outlines, arrows and text cover a few: 90 % of each kind must show.
TEST_F(MapperOutputs, MapPngDrawsThePgmsCells) {
  const cv::Mat pgm = cv::imread((Map() / "map.pgm").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat png = cv::imread((Map() / "map.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(pgm.empty());
  ASSERT_FALSE(png.empty());
  ASSERT_EQ(png.rows, 6 * pgm.rows);
  ASSERT_EQ(png.cols, 6 * pgm.cols);
  int occupied = 0, dark = 0, free = 0, light = 0;
  for (int r = 0; r < pgm.rows; ++r) {
    for (int c = 0; c < pgm.cols; ++c) {
      const cv::Vec3b p = png.at<cv::Vec3b>(6 * r + 3, 6 * c + 3);
      const int brightest = std::max({p[0], p[1], p[2]}), darkest = std::min({p[0], p[1], p[2]});
      if (pgm.at<uint8_t>(r, c) == 0) {
        ++occupied;
        dark += brightest < 110;  // 20 blended with at most 35 % of a ray's 230
      } else if (pgm.at<uint8_t>(r, c) == 254) {
        ++free;
        light += darkest > 150;  // 255 blended with at most 35 % of a ray's 90
      }
    }
  }
  ASSERT_GT(occupied, 0);
  EXPECT_GE(dark, 0.9 * occupied) << dark << " of " << occupied << " occupied cells drawn dark";
  EXPECT_GE(light, 0.9 * free) << light << " of " << free << " free cells drawn light";
}

// scan.json: every step of both stations, its pose near the dataset's
// pose_truth (within the second paper's 2 deg drift after 36 turns, and one
// 5 cm cell), bearings inside the camera's field of view (half of it is
// atan(320 / fx), plus a degree for the lens distortion), ranges positive.
TEST_F(MapperOutputs, ScanJsonHoldsEveryStepNearItsTruePose) {
  const Json scan = ReadJsonFile((Map() / "scan.json").string());
  EXPECT_EQ(scan.at("format"), "rovio-scan");
  EXPECT_EQ(scan.at("options").at("rotation"), "orb");
  EXPECT_EQ(scan.at("options").at("obstacles"), "edges");
  EXPECT_EQ(scan.at("stations").size(), 2u);
  std::map<std::pair<int, int>, FramePose> truth;
  for (const Frame* f : dataset_->FramesOfSet("scan")) {
    if (f->pose_truth) truth[{*f->station, *f->step}] = *f->pose_truth;
  }
  const Json& steps = scan.at("steps");
  ASSERT_EQ(steps.size(), truth.size());
  const double half_fov_deg = RadToDeg(std::atan(320.0 / LoadRobotParams(*params_).camera.fx)) + 1.0;
  int segments = 0;
  for (const Json& s : steps) {
    const auto key = std::pair{s.at("station").get<int>(), s.at("step").get<int>()};
    ASSERT_EQ(truth.count(key), 1u) << key.first << "/" << key.second;
    const FramePose& t = truth.at(key);
    const Json& pose = s.at("pose");
    EXPECT_NEAR(std::remainder(pose.at("yaw_deg").get<double>() - t.yaw_deg, 360.0), 0.0, 2.0);
    EXPECT_NEAR(pose.at("x_m").get<double>(), t.x_m, 0.05);
    EXPECT_NEAR(pose.at("y_m").get<double>(), t.y_m, 0.05);
    for (const Json& g : s.at("segments")) {
      if (g.at("range_m").is_null()) continue;
      ++segments;
      EXPECT_GT(g.at("range_m").get<double>(), 0.0);
      EXPECT_LE(std::abs(g.at("bearing_deg").get<double>()), half_fov_deg);
    }
  }
  EXPECT_GT(segments, 0);
}

// Completeness: every true obstacle other than a wall whose outline comes
// within 1.5 m of a station's true start (well inside the mapper's 2.5 m
// range; the lab's are in the open, each seen by the turning robot from its
// near side) has an occupied cell within 10 cm (two cells) of its outline.
TEST_F(MapperOutputs, EveryObstacleNearAStationIsMapped) {
  std::vector<Eigen::Vector2d> occupied;
  const cv::Mat pgm = cv::imread((Map() / "map.pgm").string(), cv::IMREAD_UNCHANGED);
  const std::string yaml = ReadText(Map() / "map.yaml");
  const size_t at = yaml.find("origin: [");
  ASSERT_NE(at, std::string::npos);
  double ox = 0, oy = 0;
  ASSERT_EQ(std::sscanf(yaml.c_str() + at, "origin: [%lf, %lf", &ox, &oy), 2) << yaml;
  for (int r = 0; r < pgm.rows; ++r) {
    for (int c = 0; c < pgm.cols; ++c) {
      // Row 0 is the top (max y); the origin is the lower-left corner of the lower-left cell.
      if (pgm.at<uint8_t>(r, c) == 0) occupied.push_back({ox + (c + 0.5) * 0.05, oy + (pgm.rows - r - 0.5) * 0.05});
    }
  }
  int near = 0, mapped = 0;
  std::string missed;
  for (const Json& o : dataset_->scene_truth.at("obstacles")) {
    if (o.at("label") == "wall" || !o.value("touches_floor", true)) continue;
    bool close = false;
    for (const auto& entry : StationStarts()) close |= OutlineDistance({entry.second.x_m, entry.second.y_m}, o.at("footprint")) <= 1.5;
    if (!close) continue;
    ++near;
    const bool hit = std::any_of(occupied.begin(), occupied.end(),
                                 [&](const Eigen::Vector2d& p) { return OutlineDistance(p, o.at("footprint")) <= 0.10; });
    mapped += hit;
    if (!hit) missed += " " + o.at("label").get<std::string>();
  }
  EXPECT_GE(near, 2) << "the case this test is for";
  EXPECT_EQ(mapped, near) << "not mapped:" << missed;
}

// plan on the written map: from one station's true start to the other's, both
// on floor the robot stood on (--unknown-free: the cells under the robot need
// not have been seen). Exit 0, a path from start to goal no shorter than the
// straight line; a goal outside the map is exit 3.
TEST_F(MapperOutputs, PlanRunsOnTheWrittenMap) {
  const std::map<int, FramePose> starts = StationStarts();
  ASSERT_EQ(starts.size(), 2u);
  const FramePose a = starts.at(0), b = starts.at(1);
  const auto point = [](const FramePose& p) { return std::to_string(p.x_m) + "," + std::to_string(p.y_m); };
  const fs::path mapper = AppBinary("rovio-mapper");
  const std::string map = " --map " + ShellQuote((Map() / "map.yaml").string());
  const CommandResult r = RunCommand(mapper, "plan" + map + " --from " + point(a) + " --to " + point(b) + " --radius 0.1 --unknown-free", *out_);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json plan = Json::parse(r.out);
  const double straight = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
  EXPECT_GE(plan.at("length_m").get<double>(), straight - 1e-6);
  const Json& w = plan.at("waypoints");
  ASSERT_GE(w.size(), 2u);
  EXPECT_NEAR(w.front()[0].get<double>(), a.x_m, 0.05);
  EXPECT_NEAR(w.back()[1].get<double>(), b.y_m, 0.05);
  const CommandResult outside = RunCommand(mapper, "plan" + map + " --from " + point(a) + " --to 100,100", *out_);
  EXPECT_EQ(outside.code, 3) << outside.err;
}

// The option checks, with files that exist: the only thing wrong is the option.
TEST_F(MapperOutputs, BadOptionValuesAreRejectedWithRealFiles) {
  const fs::path mapper = AppBinary("rovio-mapper");
  const std::string out = (*out_ / "bad").string();
  const CommandResult rotation = RunCommand(
      mapper, "--params " + ShellQuote(*params_) + " --scan " + ShellQuote(*dir_) + " --out " + ShellQuote(out) +
                  " --quiet --rotation magic",
      *out_);
  EXPECT_EQ(rotation.code, 2) << rotation.err;
  EXPECT_EQ(LineCount(rotation.err), 1u) << rotation.err;
  EXPECT_TRUE(Contains(rotation.err, "--rotation")) << rotation.err;
  EXPECT_FALSE(fs::exists(out));
  const std::string map = " --map " + ShellQuote((Map() / "map.yaml").string());
  for (const std::string& from : {"'0;0'", "0", "0,0,0", "nan,0", "0,x"}) {
    const CommandResult r = RunCommand(mapper, "plan" + map + " --from " + from + " --to 0,0", *out_);
    EXPECT_EQ(r.code, 2) << from << ": " << r.err;
    EXPECT_EQ(LineCount(r.err), 1u) << r.err;
    EXPECT_TRUE(Contains(r.err, "--from")) << from << ": " << r.err;
  }
}

// --rotation commanded: no vision, every turn the manifest's command, so each
// step's heading is the station's first heading plus the commanded turns of
// the steps up to it (read from the manifest here), exactly.
TEST_F(MapperOutputs, CommandedRotationFollowsTheManifestsCommands) {
  MapperOptions options;
  options.commanded_rotation = true;
  const MapResult result = MapScan(*dataset_, LoadRobotParams(*params_), *params_, options);
  std::map<std::pair<int, int>, double> command;
  for (const Frame* f : dataset_->FramesOfSet("scan")) {
    if (f->commanded_yaw_deg) command[{*f->station, *f->step}] = *f->commanded_yaw_deg;
  }
  ASSERT_FALSE(result.steps.empty());
  double first_yaw = 0.0, sum = 0.0;
  int steps = 0;
  for (const StepResult& s : result.steps) {
    EXPECT_EQ(s.rotation_source, "commanded") << s.station << "/" << s.step;
    if (s.step == 0) {
      first_yaw = RadToDeg(s.pose.yaw_rad);
      sum = 0.0;
      continue;
    }
    ASSERT_EQ(command.count({s.station, s.step}), 1u);
    sum += command.at({s.station, s.step});
    EXPECT_NEAR(std::remainder(RadToDeg(s.pose.yaw_rad) - first_yaw - sum, 360.0), 0.0, 1e-6)
        << s.station << "/" << s.step;
    ++steps;
  }
  EXPECT_GE(steps, 30);
}

// Other modes through the command line: floor-colour obstacles, SIFT turns
// and per-segment rays. Each measured turn says it came from SIFT and each
// step has the --segments asked for; the map still lies on the truth (mean
// distance of its occupied cells to the true outlines within 10 cm, two
// cells: the floor finder's boundary is coarser than the edges').
TEST_F(MapperOutputs, FloorObstaclesSiftTurnsAndSegments) {
  const std::string out = (*out_ / "floor").string();
  const CommandResult r = RunCommand(AppBinary("rovio-mapper"),
                                     "--params " + ShellQuote(*params_) + " --scan " + ShellQuote(*dir_) + " --out " +
                                         ShellQuote(out) +
                                         " --quiet --obstacles floor --rotation sift --points segments --segments 12",
                                     *out_);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json scan = ReadJsonFile((fs::path(out) / "scan.json").string());
  EXPECT_EQ(scan.at("options").at("obstacles"), "floor");
  int sift = 0;
  for (const Json& s : scan.at("steps")) {
    const Json& rotation = s.at("rotation_to_next");
    const std::string source = rotation.at("source");
    if (rotation.at("ok").get<bool>() && source != "vision unchanged view") {
      EXPECT_TRUE(Contains(source, "sift")) << source;
      ++sift;
    }
    EXPECT_EQ(s.at("segments").size(), 12u);
  }
  EXPECT_GE(sift, 30) << "most turns measured";
  const double accuracy = scan.at("metrics").at("accuracy_m").get<double>();
  EXPECT_LE(accuracy, 0.10);
}

}  // namespace
}  // namespace rovio
