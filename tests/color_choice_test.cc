// The automatic choice of colour features and kernel (`train-colors --features
// auto --kernel auto`, classify/color_training.h) on a set built so that one
// feature space is clearly the right one: an orange target whose brightness
// varies over the image (0.3 .. 1), between a redder and a yellower orange of the same
// brightness. In RGB the three are rays from black in one plane, the target's
// the middle one (the average of the other two): no plane cuts it out, and rg
// chromaticity maps that plane to a line, the target's point between the
// others'. On the HSV colour wheel the three are points of one circle (same
// saturation), the target's outside the chord of the others: a linear SVM on
// hsv separates it at every brightness.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <random>

#include "classify/color_training.h"
#include "core/dataset.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// Eight 64 x 48 frames (six train, two test): columns of brightness 0.3 .. 1, rows in
// three bands (redder orange, the target, yellower orange), a little noise.
std::string OrangeBandsDataset() {
  const fs::path dir = fs::temp_directory_path() / ("rovio_orange_bands_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "masks");
  Dataset dataset;
  dataset.dir = dir.string();
  dataset.name = "orange-bands";
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(-2, 2);
  for (int f = 0; f < 8; ++f) {
    const std::string id = "colors_" + std::to_string(f);
    cv::Mat image(48, 64, CV_8UC3), mask(48, 64, CV_8UC1, cv::Scalar(0));
    const int band = 12 + 2 * f;  // the target's rows move a little from frame to frame
    for (int y = 0; y < 48; ++y) {
      const double green = y < band ? 0.15 : y < band + 14 ? 0.5 : 0.85;
      if (green == 0.5) mask.row(y).setTo(255);
      for (int x = 0; x < 64; ++x) {
        const double k = 255.0 * (0.3 + 0.7 * x / 63.0);
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(0.1 * k + noise(rng)),
                                              cv::saturate_cast<uint8_t>(green * k + noise(rng)),
                                              cv::saturate_cast<uint8_t>(k - 3 + noise(rng)));
      }
    }
    cv::imwrite((dir / "images" / (id + ".png")).string(), image);
    cv::imwrite((dir / "masks" / (id + ".cone.png")).string(), mask);
    Frame frame;
    frame.id = id;
    frame.image = "images/" + id + ".png";
    frame.set = "colors";
    frame.head = Head::kDown;
    frame.split = f < 6 ? "train" : "test";
    frame.masks = {{"cone", "masks/" + id + ".cone.png"}};
    dataset.frames.push_back(frame);
  }
  SaveManifest(dataset);
  return dir.string();
}

ColorTrainingOptions SmallChoice() {
  ColorTrainingOptions options;
  options.feature_choices.assign(std::begin(kAllColorFeatures), std::end(kAllColorFeatures));
  options.kernel_choices = {SvmKernel::kLinear};
  options.cap_per_label = 600;
  options.grid.cap_per_label = 300;
  options.grid.eval_per_label = 500;
  options.grid.folds = 3;
  options.grid.c_values = {1.0, 100.0};
  options.grid.background_weights = {1.0};
  options.kernel_grids[SvmKernel::kLinear] = options.grid;
  options.knn = false;
  options.threads = 2;
  return options;
}

const ColorCandidate& Named(const ColorTrainingResult& r, ColorFeatures features, SvmKernel kernel) {
  for (const ColorCandidate& c : r.candidates) {
    if (c.features == features && c.kernel == kernel) return c;
  }
  throw std::logic_error("no such candidate");
}

class ColorChoice : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new std::string(OrangeBandsDataset()); }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* ColorChoice::dir_ = nullptr;

TEST_F(ColorChoice, PicksTheFeatureSpaceThatSeparatesABrightnessVaryingTarget) {
  const ColorTrainingResult r = TrainColors(LoadDataset(*dir_), SmallChoice());
  ASSERT_EQ(r.candidates.size(), 4u);
  for (const ColorCandidate& c : r.candidates) EXPECT_TRUE(c.evaluated) << ColorFeaturesName(c.features);
  EXPECT_EQ(r.features, ColorFeatures::kHsv);
  EXPECT_EQ(r.kernel, SvmKernel::kLinear);
  const double hsv = Named(r, ColorFeatures::kHsv, SvmKernel::kLinear).best.mean_iou;
  EXPECT_GE(hsv, 0.95);
  for (ColorFeatures other : {ColorFeatures::kRgb, ColorFeatures::kChroma, ColorFeatures::kNrgb}) {
    EXPECT_LT(Named(r, other, SvmKernel::kLinear).best.mean_iou, hsv - 0.2) << ColorFeaturesName(other);
  }
  // The trained table keeps what the cross-validation saw, on the held-out frames.
  ASSERT_TRUE(r.table_test.has_value());
  EXPECT_GE(r.table_test->pixel_accuracy, 0.97);
  EXPECT_EQ(r.report["features"], "hsv");
  EXPECT_EQ(r.report["choice"]["candidates"].size(), 4u);
}

TEST_F(ColorChoice, TheChosenCandidateHasTheBestScoreOfTheTable) {
  ColorTrainingOptions options = SmallChoice();
  options.kernel_choices = {SvmKernel::kRbf, SvmKernel::kLinear};  // tried linear first whatever the order given
  GridSearchOptions rbf = options.grid;
  rbf.c_values = {10.0};
  rbf.gamma_values = {1.0, 10.0};
  options.kernel_grids[SvmKernel::kRbf] = rbf;
  const ColorTrainingResult r = TrainColors(LoadDataset(*dir_), options);
  ASSERT_EQ(r.candidates.size(), 8u);
  EXPECT_EQ(r.candidates.front().kernel, SvmKernel::kLinear);
  EXPECT_EQ(r.candidates.back().kernel, SvmKernel::kRbf);
  double best = -1.0;
  for (const ColorCandidate& c : r.candidates) {
    ASSERT_TRUE(c.evaluated);
    best = std::max(best, c.best.mean_iou);
  }
  EXPECT_EQ(r.candidates[r.chosen].best.mean_iou, best);
  for (size_t i = 0; i < r.chosen; ++i) EXPECT_LT(r.candidates[i].best.mean_iou, best) << "a tie keeps the cheaper";
  const Json& rows = r.report["choice"]["candidates"];
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_TRUE(rows[r.chosen]["chosen"].get<bool>());
  EXPECT_DOUBLE_EQ(rows[r.chosen]["cv_mean_iou"].get<double>(), best);
}

TEST_F(ColorChoice, ASpentBudgetSkipsTheRestAndSaysSo) {
  ColorTrainingOptions options = SmallChoice();
  options.budget_s = 0.0;  // the first candidate always runs; after it the budget is spent
  const ColorTrainingResult r = TrainColors(LoadDataset(*dir_), options);
  ASSERT_EQ(r.candidates.size(), 4u);
  EXPECT_TRUE(r.candidates[0].evaluated);
  EXPECT_EQ(r.chosen, 0u);
  for (size_t i = 1; i < r.candidates.size(); ++i) {
    EXPECT_FALSE(r.candidates[i].evaluated);
    EXPECT_EQ(r.candidates[i].skipped_because.rfind("time budget", 0), 0u) << r.candidates[i].skipped_because;
  }
}

}  // namespace
}  // namespace rovio
