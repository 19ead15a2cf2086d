// The synthetic datasets `rovio synth` writes: structure, ground truth and
// determinism, checked against the manifest's own promises and independent
// measurements of the images.

#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/robot_params.h"
#include "datasets/synth.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class DefaultDatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each test of this suite in its own process, in parallel.
    dir_ = new fs::path(fs::temp_directory_path() / ("rovio_synth_default_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    SynthOptions options;  // the default world and robot, every set
    options.quiet = true;
    summary_ = new SynthSummary(Synthesize(dir_->string(), options));
    dataset_ = new Dataset(LoadDataset(dir_->string()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dataset_;
    delete summary_;
    delete dir_;
  }
  static fs::path* dir_;
  static SynthSummary* summary_;
  static Dataset* dataset_;
};

fs::path* DefaultDatasetTest::dir_ = nullptr;
SynthSummary* DefaultDatasetTest::summary_ = nullptr;
Dataset* DefaultDatasetTest::dataset_ = nullptr;

TEST_F(DefaultDatasetTest, HasEverySetAndTheTruthFile) {
  for (const char* set : {"calibration", "chessboard", "scan", "colors"}) {
    EXPECT_FALSE(dataset_->FramesOfSet(set).empty()) << set;
  }
  ASSERT_TRUE(dataset_->truth_params.has_value());
  const RobotParams truth = LoadRobotParams(dataset_->PathOf(*dataset_->truth_params));
  EXPECT_EQ(truth.robot, "rovio-a");
  EXPECT_NEAR(truth.hfov_deg, 2.0 * std::atan(320.0 / truth.camera.fx) * 180.0 / M_PI, 1e-9);
  EXPECT_FALSE(dataset_->scene_truth.is_null());
  EXPECT_FALSE(dataset_->scene_truth["obstacles"].empty());
  for (const Frame& frame : dataset_->frames) {
    const cv::Mat image = cv::imread(dataset_->PathOf(frame.image));
    ASSERT_FALSE(image.empty()) << frame.image;
    EXPECT_EQ(image.cols, truth.width);
    EXPECT_EQ(image.rows, truth.height);
  }
}

TEST_F(DefaultDatasetTest, CalibrationCoversBothHeadsFromTenCentimetresToThreeAndAHalfMetres) {
  std::map<Head, std::set<double>> distances;
  for (const Frame* frame : dataset_->FramesOfSet("calibration")) {
    ASSERT_TRUE(frame->head && frame->distance_m && frame->truth_columns);
    distances[*frame->head].insert(*frame->distance_m);
    // Where the column truth sees the face, it is at distance_m straight ahead.
    const ColumnTruth truth = LoadColumnTruth(dataset_->PathOf(*frame->truth_columns));
    const int centre = static_cast<int>(truth.range_m.size() / 2);
    if (std::isfinite(truth.range_m[centre])) {
      EXPECT_NEAR(truth.range_m[centre], *frame->distance_m, 0.002 * *frame->distance_m + 1e-4) << frame->id;
      EXPECT_TRUE(truth.label[centre] == "board" || truth.label[centre] == "box") << frame->id;
    } else {
      EXPECT_LT(*frame->distance_m, 0.4) << frame->id << ": only the nearest faces may hide their base";
    }
  }
  for (Head head : {Head::kDown, Head::kUp}) {
    ASSERT_GE(distances[head].size(), 20u);
    EXPECT_LE(*distances[head].begin(), 0.11);
    EXPECT_GE(*distances[head].rbegin(), 3.45);
  }
  std::set<std::string> splits;
  for (const Frame* frame : dataset_->FramesOfSet("calibration")) splits.insert(*frame->split);
  EXPECT_EQ(splits, (std::set<std::string>{"test", "train"}));
}

TEST_F(DefaultDatasetTest, ScanTurnsInTwentyDegreeStepsWithNoiseAndLostTurns) {
  std::map<std::pair<int, int>, std::set<Head>> heads;
  std::map<int, std::map<int, double>> yaw;  // station -> step -> yaw
  for (const Frame* frame : dataset_->FramesOfSet("scan")) {
    ASSERT_TRUE(frame->station && frame->step && frame->head && frame->pose_truth && frame->commanded_yaw_deg);
    heads[{*frame->station, *frame->step}].insert(*frame->head);
    yaw[*frame->station][*frame->step] = frame->pose_truth->yaw_deg;
    EXPECT_EQ(*frame->commanded_yaw_deg, *frame->step == 0 ? 0.0 : 20.0);
    if (*frame->station > 0 && *frame->step == 0) EXPECT_TRUE(frame->commanded_move.has_value()) << frame->id;
  }
  EXPECT_GE(yaw.size(), 2u);
  for (const auto& [key, set] : heads) EXPECT_EQ(set.size(), 2u) << "both heads at every step";
  int lost = 0, turned = 0;
  double error_sum = 0.0;
  for (const auto& [station, steps] : yaw) {
    EXPECT_EQ(steps.size(), 18u) << "360 degrees in 20 degree steps";
    for (int step = 1; step < static_cast<int>(steps.size()); ++step) {
      const double turn = std::remainder(steps.at(step) - steps.at(step - 1), 360.0);
      if (std::abs(turn) < 1e-6) {
        ++lost;
      } else {
        ++turned;
        EXPECT_NEAR(turn, 20.0, 6.0);
        error_sum += std::abs(turn - 20.0);
      }
    }
  }
  EXPECT_EQ(lost, summary_->missed_turns);
  EXPECT_GT(error_sum / turned, 0.2) << "turns must not be exact";
  // Station 0 starts at the world origin.
  EXPECT_EQ(yaw[0][0], 0.0);
}

TEST_F(DefaultDatasetTest, ColorMasksAreBinaryAndCoverOrangeConesAndGreenTags) {
  std::set<std::string> splits;
  std::map<std::string, long> positives;
  for (const Frame* frame : dataset_->FramesOfSet("colors")) {
    ASSERT_TRUE(frame->split.has_value());
    splits.insert(*frame->split);
    const cv::Mat image = cv::imread(dataset_->PathOf(frame->image));
    cv::Mat hsv;
    cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
    for (const auto& [cls, path] : frame->masks) {
      const cv::Mat mask = cv::imread(dataset_->PathOf(path), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(mask.type(), CV_8UC1) << path;
      ASSERT_EQ(mask.size(), image.size()) << path;
      const int zeros = cv::countNonZero(mask == 0), full = cv::countNonZero(mask == 255);
      EXPECT_EQ(zeros + full, mask.rows * mask.cols) << path << " must be 0/255";
      if (full < 200) continue;
      positives[cls] += full;
      // OpenCV hue (0..180): orange about 5..20, fluorescent green about 35..60.
      cv::Mat eroded;
      cv::erode(mask, eroded, cv::Mat::ones(5, 5, CV_8U));
      const cv::Scalar mean_hue = cv::mean(hsv, eroded);
      if (cls == "cone") EXPECT_TRUE(mean_hue[0] > 3 && mean_hue[0] < 22) << path << " hue " << mean_hue[0];
      if (cls == "tag") EXPECT_TRUE(mean_hue[0] > 30 && mean_hue[0] < 65) << path << " hue " << mean_hue[0];
    }
  }
  EXPECT_EQ(splits, (std::set<std::string>{"test", "train"}));
  EXPECT_GT(positives["cone"], 10000);
  EXPECT_GT(positives["tag"], 2000);
}

TEST_F(DefaultDatasetTest, ChessboardSetDeclaresItsBoard) {
  ASSERT_TRUE(dataset_->board.has_value());
  EXPECT_EQ(dataset_->board->cols, 9);
  EXPECT_EQ(dataset_->board->rows, 6);
  EXPECT_DOUBLE_EQ(dataset_->board->square_m, 0.025);
  EXPECT_GE(dataset_->FramesOfSet("chessboard").size(), 12u);
}

std::map<std::string, std::string> FolderBytes(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[fs::relative(entry.path(), dir).string()] = ReadFileBytes(entry.path().string());
  }
  return files;
}

TEST(SynthDeterminismTest, SameSeedSameBytesOtherSeedOtherImagesWhateverOtherSets) {
  const fs::path base = fs::temp_directory_path() / "rovio_synth_determinism";
  fs::remove_all(base);
  SynthOptions options;
  options.sets = {"colors"};  // images, masks and column truth; 40 frames
  options.quiet = true;
  options.seed = 11;
  Synthesize((base / "a").string(), options);
  options.threads = 1;  // the schedule must not matter
  Synthesize((base / "b").string(), options);
  options.seed = 12;
  Synthesize((base / "c").string(), options);
  options.seed = 11;
  options.threads = 0;
  options.sets = {"colors", "calibration"};  // another set alongside must not change these frames
  Synthesize((base / "d").string(), options);
  const auto a = FolderBytes(base / "a"), b = FolderBytes(base / "b"), c = FolderBytes(base / "c");
  const auto d = FolderBytes(base / "d");
  for (const auto& [name, bytes] : a) {
    if (name.find("colors_") != std::string::npos) EXPECT_TRUE(d.at(name) == bytes) << name;
  }
  ASSERT_GT(a.size(), 100u);  // images, masks, truth, manifest
  EXPECT_TRUE(a == b) << "same seed must give the same bytes";
  ASSERT_EQ(a.size(), c.size());
  int differing = 0;
  for (const auto& [name, bytes] : a) differing += c.at(name) != bytes;
  EXPECT_GT(differing, static_cast<int>(a.size()) / 2) << "another seed must give other images";
  fs::remove_all(base);
}

// A scene file with a room, a rug or a flat box (a 2 cm mat) in the middle,
// and a one-step scan that drives 1 m onto it without noise.
std::string WriteMatScene(const fs::path& dir, bool as_rug) {
  Json mat = {{"center", {1.0, 0.0}}, {"material", "rug_red"}};
  if (as_rug) {
    mat["type"] = "rug";
    mat["size_m"] = {1.2, 1.0};
    mat["border_material"] = "rug_border";
  } else {
    mat["type"] = "box";
    mat["size_m"] = {1.2, 1.0, 0.02};
  }
  const Json scene = {
      {"format", "rovio-scene"},
      {"version", 1},
      {"name", as_rug ? "rug" : "mat"},
      {"floor", {{"material", "carpet"}}},
      {"scan",
       {{"step_deg", 180},
        {"steps", 1},
        {"yaw_noise_deg", 0},
        {"missed_turn_probability", 0},
        {"move_noise_fraction", 0},
        {"move_yaw_noise_deg", 0},
        {"moves", {{{"yaw_deg", 180}, {"forward_m", 1.0}}}}}},
      {"objects", {{{"type", "room"}, {"x_m", {-1.0, 3.0}}, {"y_m", {-1.5, 1.5}}}, mat}}};
  const fs::path path = dir / (as_rug ? "rug.scene.json" : "mat.scene.json");
  WriteJsonAtomic(path.string(), scene);
  return path.string();
}

TEST(SynthRugTest, TheRobotDrivesOntoARugButNotOntoAMat) {
  const fs::path base = fs::temp_directory_path() / ("rovio_synth_rug_" + std::to_string(getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  SynthOptions options;
  options.sets = {"scan"};
  options.quiet = true;
  options.clean = true;
  // The closing turn (180 deg) and the move's (180 deg) bring the robot back to
  // heading 0; it then drives 1 m to (1, 0), the middle of the rug.
  options.world = WriteMatScene(base, true);
  Synthesize((base / "rug").string(), options);
  const Dataset dataset = LoadDataset((base / "rug").string());
  ASSERT_EQ(dataset.FramesOfSet("scan").size(), 4u);  // 2 stations x 1 step x 2 heads
  EXPECT_EQ(dataset.scene_truth["obstacles"].size(), 4u) << "the walls only";
  EXPECT_EQ(dataset.scene_truth["floor_patches"].size(), 1u);
  for (const Frame* frame : dataset.FramesOfSet("scan")) {
    if (*frame->station != 1) continue;
    EXPECT_NEAR(frame->pose_truth->x_m, 1.0, 1e-6) << frame->id;
    EXPECT_NEAR(frame->pose_truth->y_m, 0.0, 1e-6) << frame->id;
    // Standing on the rug, the robot sees floor up to the wall at x = 3.
    const ColumnTruth truth = LoadColumnTruth(dataset.PathOf(*frame->truth_columns));
    const size_t centre = truth.label.size() / 2;
    EXPECT_EQ(truth.label[centre], "wall") << frame->id;
    EXPECT_GT(truth.range_m[centre], 1.9) << frame->id;
  }
  // The same rectangle as a 2 cm box is an obstacle: the move into it is refused.
  options.world = WriteMatScene(base, false);
  try {
    Synthesize((base / "mat").string(), options);
    ADD_FAILURE() << "a move onto a box must fail";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scan.moves[0]");
  }
  EXPECT_FALSE(fs::exists(base / "mat"));
  fs::remove_all(base);
}

}  // namespace
}  // namespace rovio
