// Options of the workbench CLI that no other test ran, each checked against an
// independent expectation: `calibrate --hfov-deg` (fx = (width / 2) / tan(hfov
// / 2) by hand) and `--fix-heights` (the heads held at 3.5 in and 6.0 in while
// the points come from other heights), `synth --force` (a non-empty folder
// replaced), `train-colors --kernel rbf --features hsv --bits 4` (the table
// has the bits asked for and agrees with the dataset's true masks) and
// `--features chroma` (agrees with the true masks too), and
// `classify` (each class's mask against the true mask of that class, not the
// other's; `--head up` locating targets on the true landmarks with the up
// head's geometry).

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <map>

#include "core/camera_model.h"
#include "core/color_table.h"
#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "tests/color_test_util.h"
#include "tests/command_line_util.h"
#include "tests/floor_rows_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// The table's cone and tag masks against the true masks of the held-out colour
// frames: pooled intersection over union per class at least `min_iou`.
void ExpectHeldOutMasksAgree(const ColorTable& table, const Dataset& dataset, double min_iou) {
  for (const std::string name : {"cone", "tag"}) {
    const int label = table.LabelOf(name);
    ASSERT_GT(label, 0) << name;
    int inter = 0, uni = 0;
    for (const Frame* f : dataset.FramesOfSet("colors")) {
      if (f->split != "test" || !f->masks.count(name)) continue;
      const cv::Mat truth = cv::imread(dataset.PathOf(f->masks.at(name)), cv::IMREAD_GRAYSCALE) != 0;
      const cv::Mat found = LabelMask(table.Classify(cv::imread(dataset.PathOf(f->image))), label) != 0;
      inter += cv::countNonZero(truth & found);
      uni += cv::countNonZero(truth | found);
    }
    ASSERT_GT(uni, 0) << name;
    EXPECT_GE(static_cast<double>(inter) / uni, min_iou) << name;
  }
}

class CalibrateOptions : public CommandLineTest {
 protected:
  CalibrateOptions() : CommandLineTest("rovio_calibrate_options") {}
  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    fs::create_directories(dir_ / "hand");
    WriteText(dir_ / "hand" / "manifest.json",
              R"({"format": "rovio-dataset", "version": 1, "name": "hand", "frames": []})");
  }
  // rovio-a without lens distortion, centred, fx = fy (what --no-chessboard assumes).
  RobotParams Robot() const {
    RobotParams robot = LoadRobotParams((SourceDir() / "datasets/robots/rovio-a.params.json").string());
    robot.camera.distortion = {0, 0, 0, 0, 0};
    robot.camera.cx = 319.5;
    robot.camera.cy = 239.5;
    robot.camera.fx = robot.camera.fy;
    return robot;
  }
  std::string Points(const RobotParams& robot) {
    WriteText(dir_ / "points.csv", HandPointsCsv(robot));
    return ShellQuote((dir_ / "points.csv").string());
  }
  std::string Calibrate(const std::string& points, const std::string& extra) {
    return "calibrate " + ShellQuote((dir_ / "hand").string()) + " --points " + points + " --no-chessboard --quiet --out " +
           ShellQuote((dir_ / "out.params.json").string()) + " " + extra;
  }
};

// --hfov-deg 60 fixes fx at 320 / tan(30 deg) = 554.256 px, whatever fy the points need.
TEST_F(CalibrateOptions, HfovDegFixesTheFocalLength) {
  const CommandResult r = Run(Calibrate(Points(Robot()), "--hfov-deg 60"));
  ASSERT_EQ(r.code, 0) << r.err;
  const RobotParams fitted = LoadRobotParams((dir_ / "out.params.json").string());
  EXPECT_NEAR(fitted.camera.fx, 554.2563, 1e-3);
  EXPECT_NEAR(fitted.hfov_deg, 60.0, 1e-9);
}

// Points of a robot whose heads are at 9.5 cm and 16 cm: free heights without
// the soft priors come back as those (exact points), --fix-heights holds them
// at 3.5 in = 0.0889 m and 6.0 in = 0.1524 m.
TEST_F(CalibrateOptions, FixHeightsHoldsTheNominalHeights) {
  RobotParams robot = Robot();
  robot.down.height_m = 0.095;
  robot.up.height_m = 0.160;
  const std::string points = Points(robot);
  CommandResult r = Run(Calibrate(points, "--no-priors"));
  ASSERT_EQ(r.code, 0) << r.err;
  RobotParams fitted = LoadRobotParams((dir_ / "out.params.json").string());
  EXPECT_NEAR(fitted.down.height_m, 0.095, 1e-4);
  EXPECT_NEAR(fitted.up.height_m, 0.160, 1e-4);
  fs::remove(dir_ / "out.params.json");
  r = Run(Calibrate(points, "--fix-heights"));
  ASSERT_EQ(r.code, 0) << r.err;
  fitted = LoadRobotParams((dir_ / "out.params.json").string());
  EXPECT_NEAR(fitted.down.height_m, 0.0889, 1e-9);
  EXPECT_NEAR(fitted.up.height_m, 0.1524, 1e-9);
}

class SynthForce : public CommandLineTest {
 protected:
  SynthForce() : CommandLineTest("rovio_synth_force") {}
};

// A non-empty folder is refused without --force and replaced with it: the old
// file is gone, the new dataset loads.
TEST_F(SynthForce, ForceReplacesANonEmptyFolder) {
  const fs::path out = dir_ / "data";
  fs::create_directories(out);
  WriteText(out / "old.txt", "from before");
  const std::string args = "synth " + ShellQuote(out.string()) + " --sets chessboard --clean --quiet";
  const CommandResult refused = Run(args);
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_TRUE(Contains(refused.err, "not empty")) << refused.err;
  EXPECT_TRUE(fs::exists(out / "old.txt"));
  const CommandResult r = Run(args + " --force");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "old.txt")) << "replaced, not merged";
  const Dataset dataset = LoadDataset(out.string());
  EXPECT_FALSE(dataset.FramesOfSet("chessboard").empty());
  // No leftover of the replaced folder beside it.
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find("data.old"), std::string::npos) << e.path();
  }
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

// One training with the non-default options, shared by the tests below.
class TrainedColours : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    colors_ = new std::string(ColorsDatasetDir());
    dir_ = new fs::path(fs::temp_directory_path() / ("rovio_trained_colours_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    params_ = new std::string((*dir_ / "rbf.params.json").string());
    train_ = new CommandResult(RunCommand(
        RovioBinary(),
        "train-colors " + ShellQuote(*colors_) + " --params " + ShellQuote(*colors_ + "/robot_truth.params.json") +
            " --out " + ShellQuote(*params_) +
            " --kernel rbf --features hsv --bits 4 --cap 1000 --cv-cap 300 --folds 2 --c 1,10 --no-knn --quiet --threads 2",
        *dir_));
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*dir_, ignored);
    delete train_;
    delete params_;
    delete dir_;
    delete colors_;
  }
  void SetUp() override { ASSERT_EQ(train_->code, 0) << train_->err; }

  // Held-out frames of the colors set taken with `head`.
  static std::vector<const Frame*> HeldOut(const Dataset& dataset, Head head) {
    std::vector<const Frame*> frames;
    for (const Frame* f : dataset.FramesOfSet("colors")) {
      if (f->split == "test" && f->head == head) frames.push_back(f);
    }
    return frames;
  }

  static std::string* colors_;
  static fs::path* dir_;
  static std::string* params_;
  static CommandResult* train_;
};

std::string* TrainedColours::colors_ = nullptr;
fs::path* TrainedColours::dir_ = nullptr;
std::string* TrainedColours::params_ = nullptr;
CommandResult* TrainedColours::train_ = nullptr;

// --bits 4: a 2^12-cell table (the automatic choice takes more bits); --kernel rbf --features hsv: the training says
// so; the table agrees with the true masks of the held-out frames (IoU over all
// of them: the cone and the tag are saturated colours the synthetic floor and
// walls never have, so any sound classifier finds most of their pixels).
TEST_F(TrainedColours, RbfOnHsvWithFourBitsAgreesWithTheTrueMasks) {
  const RobotParams params = LoadRobotParams(*params_);
  const ColorsSection colors = LoadColorsSection(params, *params_);
  EXPECT_EQ(colors.table.bits(), 4);
  EXPECT_EQ(colors.table.labels().size(), size_t{1} << 12);
  EXPECT_TRUE(Contains(colors.training.dump(), "\"rbf\"")) << colors.training.dump();
  EXPECT_TRUE(Contains(colors.training.dump(), "\"hsv\"")) << colors.training.dump();
  ExpectHeldOutMasksAgree(colors.table, LoadDataset(*colors_), 0.8);
}

// --features chroma (rg chromaticity plus brightness, docs/colors.md), on its
// own training (linear kernel, the automatic bits): the training says so, and
// the table agrees with the true masks of the held-out frames by the same
// argument as for hsv: the cone and the tag are saturated colours, their
// chromaticity far from the grey floor and walls', so a sound classifier in
// that space finds most of their pixels (pooled IoU >= 0.8 per class).
TEST(TrainColorsOptions, ChromaFeaturesAgreeWithTheTrueMasks) {
  const std::string colors_dir = ColorsDatasetDir();
  const fs::path dir = fs::temp_directory_path() / ("rovio_chroma_colours_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string params_path = (dir / "chroma.params.json").string();
  const CommandResult train = RunCommand(
      RovioBinary(),
      "train-colors " + ShellQuote(colors_dir) + " --params " + ShellQuote(colors_dir + "/robot_truth.params.json") +
          " --out " + ShellQuote(params_path) +
          " --kernel linear --features chroma --cap 1000 --cv-cap 300 --folds 2 --c 1,10 --no-knn --quiet --threads 2",
      dir);
  ASSERT_EQ(train.code, 0) << train.err;
  const RobotParams params = LoadRobotParams(params_path);
  const ColorsSection colors = LoadColorsSection(params, params_path);
  EXPECT_TRUE(Contains(colors.training.dump(), "\"chroma\"")) << colors.training.dump();
  EXPECT_TRUE(Contains(colors.training.dump(), "\"linear\"")) << colors.training.dump();
  ExpectHeldOutMasksAgree(colors.table, LoadDataset(colors_dir), 0.8);
  std::error_code ignored;
  fs::remove_all(dir, ignored);
}

// classify writes each class's masks under that class's name: against the true
// masks of a held-out frame that shows both, the cone file matches the cone
// and not the tag, and the reverse.
TEST_F(TrainedColours, ClassifyWritesEachClassUnderItsOwnName) {
  const Dataset dataset = LoadDataset(*colors_);
  const Frame* both = nullptr;
  for (const Frame* f : dataset.FramesOfSet("colors")) {
    if (f->split != "test" || !f->masks.count("cone") || !f->masks.count("tag")) continue;
    const int cone = cv::countNonZero(cv::imread(dataset.PathOf(f->masks.at("cone")), cv::IMREAD_GRAYSCALE));
    const int tag = cv::countNonZero(cv::imread(dataset.PathOf(f->masks.at("tag")), cv::IMREAD_GRAYSCALE));
    if (cone > 300 && tag > 300) both = f;
  }
  ASSERT_NE(both, nullptr) << "a held-out frame with a cone and a tag";
  const fs::path out = *dir_ / "classified";
  const std::string image = dataset.PathOf(both->image);
  const CommandResult r = RunCommand(RovioBinary(),
                                     "classify --params " + ShellQuote(*params_) + " --out " + ShellQuote(out.string()) +
                                         " --head " + HeadName(*both->head) + " --quiet " + ShellQuote(image),
                                     *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string stem = fs::path(image).stem().string();
  std::map<std::string, cv::Mat> truth, colour, accepted;
  for (const std::string name : {"cone", "tag"}) {
    truth[name] = cv::imread(dataset.PathOf(both->masks.at(name)), cv::IMREAD_GRAYSCALE) != 0;
    colour[name] = cv::imread((out / (stem + "." + name + ".colour.png")).string(), cv::IMREAD_GRAYSCALE);
    accepted[name] = cv::imread((out / (stem + "." + name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(colour[name].empty()) << name;
    ASSERT_FALSE(accepted[name].empty()) << name;
  }
  EXPECT_GE(Iou(colour["cone"], truth["cone"]), 0.7);
  EXPECT_GE(Iou(colour["tag"], truth["tag"]), 0.7);
  EXPECT_LE(Iou(colour["cone"], truth["tag"]), 0.05);
  EXPECT_LE(Iou(colour["tag"], truth["cone"]), 0.05);
}

// --head up: held-out frames taken with the up head, classified with --head
// up, put their located, accepted cones on the true cones (the frame's
// pose_truth to the world). Tolerance 15 cm: at 2 m the up head's floor row
// moves 704 * 0.1524 / 2^2 = 27 px per metre, so a few pixels of a blob's base
// are several centimetres; the down head's geometry (4.3 cm lower, 3.5 deg more
// pitch) would put a cone at 2 m some 40 cm off.
TEST_F(TrainedColours, HeadUpLocatesConesOnTheTrueCones) {
  const Dataset dataset = LoadDataset(*colors_);
  const std::vector<const Frame*> frames = HeldOut(dataset, Head::kUp);
  ASSERT_FALSE(frames.empty());
  std::string images;
  for (const Frame* f : frames) images += " " + ShellQuote(dataset.PathOf(f->image));
  const fs::path out = *dir_ / "up";
  const CommandResult r = RunCommand(RovioBinary(),
                                     "classify --params " + ShellQuote(*params_) + " --out " + ShellQuote(out.string()) +
                                         " --head up --quiet" + images,
                                     *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json targets = ReadJsonFile((out / "targets.json").string());
  EXPECT_EQ(targets.at("head"), "up");
  ASSERT_EQ(targets.at("images").size(), frames.size());
  int checked = 0, within = 0;
  std::string far;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FramePose pose = *frames[i]->pose_truth;
    const double yaw = DegToRad(pose.yaw_deg);
    for (const Json& t : targets["images"][i]["targets"]) {
      if (t["class"] != "cone" || !t["accepted"].get<bool>() || !t["located"].get<bool>() ||
          t["blob"]["touches_border"].get<bool>()) {
        continue;
      }
      const double x = t["position_m"][0].get<double>(), y = t["position_m"][1].get<double>();
      const double wx = pose.x_m + std::cos(yaw) * x - std::sin(yaw) * y;
      const double wy = pose.y_m + std::sin(yaw) * x + std::cos(yaw) * y;
      double nearest = 1e9;
      // The colour frames' world (the arena) when it is not the dataset's main one.
      const Json& world = dataset.scene_truth.contains("colors_world") ? dataset.scene_truth["colors_world"]
                                                                        : dataset.scene_truth;
      for (const Json& l : world["landmarks"]) {
        if (l["label"] != "cone") continue;
        nearest = std::min(nearest, std::hypot(l["x_m"].get<double>() - wx, l["y_m"].get<double>() - wy));
      }
      ++checked;
      within += nearest <= 0.15;
      if (nearest > 0.15) far += " " + std::to_string(nearest);
    }
  }
  ASSERT_GE(checked, 1) << "a located cone in a held-out up frame";
  EXPECT_EQ(within, checked) << "cones off by (m):" << far;
}

}  // namespace
}  // namespace rovio
