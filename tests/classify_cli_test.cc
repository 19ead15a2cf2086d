// `rovio train-colors` and `rovio classify` run as real processes: help, one
// training on the synthetic colors set and classifying two of its images, and
// bad input (exit 2, exactly one line on stderr naming the file and the field
// or problem, no output file left behind).

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/color_table.h"
#include "core/dataset.h"
#include "core/robot_params.h"
#include "tests/color_test_util.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class ClassifyCli : public CommandLineTest {
 protected:
  ClassifyCli() : CommandLineTest("rovio_classify_cli") {}

  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    colors_ = ColorsDatasetDir();
    truth_params_ = (fs::path(colors_) / "robot_truth.params.json").string();
  }

  // Exit 2, one line, nothing named out* in the test folder.
  std::string ExpectBadInput(const std::string& args) {
    const CommandResult r = RunBadInput(args);
    EXPECT_EQ(r.err.rfind("rovio: ", 0), 0u) << r.err;
    ExpectNothingNamed("out");
    return r.err;
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // The true parameters plus a colours section with a one-class table.
  std::string ParamsWithTable(const std::string& name, bool corrupt) {
    RobotParams params = LoadRobotParams(truth_params_);
    std::vector<uint8_t> labels(ColorTable::CellCount(5), 0);
    for (size_t i = 0; i < labels.size(); i += 7) labels[i] = 1;
    ColorsSection section;
    section.table = ColorTable({"cone"}, 5, labels);
    Json json = ColorsSectionToJson(section);
    if (corrupt) {
      std::string data = json["table"]["data"];
      data[10] = data[10] == 'Q' ? 'R' : 'Q';
      json["table"]["data"] = data;
    }
    params.sections["colors"] = json;
    WriteJsonAtomic(Path(name), RobotParamsToJson(params));
    return Path(name);
  }

  // The report of a training with --no-knn: per classifier the per-class
  // table, the confusion heat map, the IoU per image; the picture embedded.
  void ExpectReport(const std::string& report, const Json& metrics) const {
    const fs::path dir(report);
    // colors.json: F1 and IoU of each class from its own confusion rows.
    const Json& table = metrics["held_out"]["table"];
    const Json& rows = table["confusion"]["rows_truth_columns_predicted"];
    const std::vector<std::string> labels = table["confusion"]["labels"];
    for (size_t l = 1; l < labels.size(); ++l) {
      double tp = rows[l][l], truth = 0.0, predicted = 0.0;
      for (size_t k = 0; k < labels.size(); ++k) truth += rows[l][k].get<double>(), predicted += rows[k][l].get<double>();
      const double fp = predicted - tp, fn = truth - tp;
      const Json& c = table["classes"][labels[l]];
      EXPECT_NEAR(c["iou"].get<double>(), tp / (tp + fp + fn), 1e-12) << labels[l];
      EXPECT_NEAR(c["f1"].get<double>(), 2 * tp / (2 * tp + fp + fn), 1e-12) << labels[l];
    }
    // Per image: one entry per held-out frame of the manifest.
    size_t held_out = 0;
    const Dataset dataset = LoadDataset(colors_);
    for (const Frame* f : dataset.FramesOfSet("colors")) held_out += f->split == "test";
    ASSERT_GT(held_out, 0u);
    EXPECT_EQ(table["per_image"]["images"].size(), held_out);
    EXPECT_EQ(metrics["held_out"]["svm"]["per_image"]["images"].size(), held_out);
    const double mean = table["per_image"]["mean_image_iou"];
    EXPECT_GT(mean, 0.8);
    EXPECT_LE(mean, 1.0);

    const std::string markdown = ReadText(dir / "report.md");
    EXPECT_TRUE(Contains(markdown, "## Held out: colour table")) << markdown;
    EXPECT_TRUE(Contains(markdown, "## Held out: SVM")) << markdown;
    EXPECT_FALSE(Contains(markdown, "kNN baseline")) << "--no-knn";
    EXPECT_TRUE(Contains(markdown, "(paper SVM 98.5 %)")) << markdown;
    for (const char* classifier : {"table", "svm"}) {
      const std::string prefix = classifier;
      const std::string classes = ReadText(dir / "tables" / (prefix + "_colors_classes.csv"));
      EXPECT_EQ(classes.rfind("class,support (px),precision,recall,IoU,F1,accuracy\nbackground,", 0), 0u) << classes;
      EXPECT_TRUE(Contains(classes, "\ncone,")) << classes;
      EXPECT_TRUE(Contains(classes, "\ntag,")) << classes;
      for (const char* figure : {"_colors_confusion.svg", "_colors_image_iou.svg"}) {
        EXPECT_NE(ReadText(dir / "figures" / (prefix + figure)).find("<svg"), std::string::npos) << prefix << figure;
      }
    }
    EXPECT_FALSE(fs::exists(dir / "tables" / "knn_colors_classes.csv"));
    EXPECT_TRUE(fs::exists(dir / "tables" / "grid_search.csv"));
    // The automatic choice's candidates (every feature space and kernel) and the shape checks.
    const std::string candidates = ReadText(dir / "tables" / "candidates.csv");
    for (const char* features : {"\nrgb,", "\nhsv,", "\nchroma,", "\nnrgb,"}) {
      EXPECT_TRUE(Contains(candidates, features)) << candidates;
    }
    EXPECT_TRUE(fs::exists(dir / "tables" / "shapes_held_out.csv"));
    EXPECT_TRUE(fs::exists(dir / "tables" / "shape_masks_all.csv"));
    EXPECT_FALSE(cv::imread((dir / "figures" / "colors.png").string()).empty());
    const std::string html = ReadText(dir / "report.html");
    EXPECT_TRUE(Contains(html, "data:image/png;base64,")) << "colors.png embedded";
  }

  std::string colors_;
  std::string truth_params_;
};

TEST_F(ClassifyCli, HelpNamesTheOptions) {
  CommandResult r = Run("train-colors --help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* option :
       {"DATASET_DIR", "--params", "--out", "--kernel", "--features", "--bits", "--report", "--quiet"}) {
    EXPECT_TRUE(Contains(r.out, option)) << option;
  }
  r = Run("classify --help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* option : {"IMAGE", "--params", "--out", "--head"}) EXPECT_TRUE(Contains(r.out, option)) << option;
}

TEST_F(ClassifyCli, TrainsThenClassifies) {
  const std::string params = Path("trained.params.json"), report = Path("report");
  CommandResult r = Run("train-colors " + ShellQuote(colors_) + " --params " + ShellQuote(truth_params_) + " --out " +
                        ShellQuote(params) + " --report " + ShellQuote(report) +
                        " --cap 1000 --cv-cap 300 --folds 2 --c 0.1,1 --background-weight 10"
                        " --no-knn --quiet --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  EXPECT_TRUE(Contains(r.out, "held-out table: pixel accuracy")) << r.out;
  const RobotParams trained = LoadRobotParams(params);
  const ColorsSection colors = LoadColorsSection(trained, params);
  EXPECT_EQ(colors.table.classes(), (std::vector<std::string>{"cone", "tag"}));
  EXPECT_EQ(trained.camera.fx, LoadRobotParams(truth_params_).camera.fx);  // the rest kept
  const Json metrics = ReadJsonFile((fs::path(report) / "colors.json").string());
  EXPECT_GE(metrics["held_out"]["table"]["pixel_accuracy"].get<double>(), 0.995);
  EXPECT_FALSE(cv::imread((fs::path(report) / "colors.png").string()).empty());
  ExpectReport(report, metrics);

  // Two held-out frames, one per head.
  const Dataset dataset = LoadDataset(colors_);
  std::string down, up;
  for (const Frame* f : dataset.FramesOfSet("colors")) {
    if (f->split != "test") continue;
    (*f->head == Head::kDown ? down : up) = dataset.PathOf(f->image);
  }
  ASSERT_FALSE(down.empty());
  const std::string out = Path("classified");
  r = Run("classify --params " + ShellQuote(params) + " --out " + ShellQuote(out) + " --quiet " + ShellQuote(down));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string stem = fs::path(down).stem().string();
  const cv::Mat image = cv::imread(down);
  for (const char* name : {"cone", "tag"}) {
    const cv::Mat mask = cv::imread((fs::path(out) / (stem + "." + name + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << name;
    EXPECT_EQ(mask.type(), CV_8UC1);
    EXPECT_EQ(mask.size(), image.size());
    EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
  }
  EXPECT_FALSE(cv::imread((fs::path(out) / (stem + ".overlay.png")).string()).empty());
  const Json targets = ReadJsonFile((fs::path(out) / "targets.json").string());
  ASSERT_EQ(targets["images"].size(), 1u);
  EXPECT_EQ(targets["head"], "down");
  EXPECT_TRUE(targets["images"][0]["targets"].is_array());
}

// --report draws its figures with gnuplot: without it train-colors stops before
// training (one line, exit 2, nothing written).
TEST_F(ClassifyCli, ReportWithoutGnuplotIsOneLineAndNothingWritten) {
  const ScopedEnvironment no_gnuplot("ROVIO_GNUPLOT", Path("no-such-gnuplot"));
  const std::string err = ExpectBadInput("train-colors " + ShellQuote(colors_) + " --params " +
                                         ShellQuote(truth_params_) + " --out " + ShellQuote(Path("out.params.json")) +
                                         " --report " + ShellQuote(Path("out_report")) + " --quiet");
  EXPECT_TRUE(Contains(err, "rovio: gnuplot: not found")) << err;
}

TEST_F(ClassifyCli, RefusesACorruptColourTable) {
  const std::string params = ParamsWithTable("corrupt.params.json", true);
  const std::string image = (fs::path(colors_) / "images" / "colors_007.jpg").string();
  const std::string err = ExpectBadInput("classify --params " + ShellQuote(params) + " --out " +
                                         ShellQuote(Path("out")) + " " + ShellQuote(image));
  EXPECT_TRUE(Contains(err, params + ": colors.table.data: corrupt colour table")) << err;
  // train-colors reads the input's table too: a damaged one is not silently replaced.
  ExpectBadInput("train-colors " + ShellQuote(colors_) + " --params " + ShellQuote(params) + " --out " +
                 ShellQuote(Path("out.json")));
}

// Photographs of another size than the parameter file's camera: masks and blobs for each, positions for none,
// and one line on stderr saying so (not one per image).
TEST_F(ClassifyCli, ClassifiesImagesOfAnySizeAndSaysOncePositionsAreSkipped) {
  const std::string params = ParamsWithTable("any-size.params.json", false);
  const cv::Mat frame = cv::imread((fs::path(colors_) / "images" / "colors_007.jpg").string());
  ASSERT_FALSE(frame.empty());
  cv::Mat small, large;
  cv::resize(frame, small, cv::Size(320, 240));
  cv::resize(frame, large, cv::Size(1000, 750));
  const std::string small_path = Path("small.png"), large_path = Path("large.jpg");
  cv::imwrite(small_path, small);
  cv::imwrite(large_path, large);
  const std::string out = Path("any-size");
  const CommandResult r = Run("classify --params " + ShellQuote(params) + " --out " + ShellQuote(out) + " --quiet " +
                              ShellQuote(small_path) + " " + ShellQuote(large_path));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(Contains(r.err, "target positions skipped")) << r.err;
  for (const auto& [stem, size] : {std::pair{"small", small.size()}, std::pair{"large", large.size()}}) {
    for (const char* suffix : {".cone.png", ".cone.colour.png"}) {
      const cv::Mat mask = cv::imread((fs::path(out) / (stem + std::string(suffix))).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(mask.empty()) << stem << suffix;
      EXPECT_EQ(mask.size(), size) << stem << suffix;
    }
  }
  const Json targets = ReadJsonFile((fs::path(out) / "targets.json").string());
  ASSERT_EQ(targets["images"].size(), 2u);
  for (const Json& image : targets["images"]) {
    EXPECT_FALSE(image["positions"].get<bool>());
    for (const Json& t : image["targets"]) EXPECT_FALSE(t["located"].get<bool>());
  }
  EXPECT_EQ(targets["images"][1]["size_px"], Json::array({1000, 750}));
}

TEST_F(ClassifyCli, RefusesAnUnreadableImage) {
  const std::string params = ParamsWithTable("fine.params.json", false);
  const std::string image = Path("photo.png");
  std::ofstream(image) << "not a PNG";
  const std::string err = ExpectBadInput("classify --params " + ShellQuote(params) + " --out " +
                                         ShellQuote(Path("out")) + " " + ShellQuote(image));
  EXPECT_TRUE(Contains(err, image + ": cannot read image")) << err;
}

TEST_F(ClassifyCli, RefusesBadTrainingMasksAndImages) {
  const std::string train = "train-colors ";
  const std::string rest = " --params " + ShellQuote(truth_params_) + " --out " + ShellQuote(Path("out.json")) +
                           " --report " + ShellQuote(Path("out-report")) + " --quiet";
  {
    const TinyColorsDataset tiny("cli_size");
    cv::imwrite(tiny.train_cone_mask, cv::Mat(24, 32, CV_8UC1, cv::Scalar(0)));
    const std::string err = ExpectBadInput(train + ShellQuote(tiny.dir.string()) + rest);
    EXPECT_TRUE(Contains(err, tiny.train_cone_mask + ": mask is 32x24 but its image")) << err;
  }
  {
    const TinyColorsDataset tiny("cli_values");
    cv::Mat mask = cv::imread(tiny.train_tag_mask, cv::IMREAD_GRAYSCALE);
    mask.at<uint8_t>(0, 0) = 1;
    cv::imwrite(tiny.train_tag_mask, mask);
    const std::string err = ExpectBadInput(train + ShellQuote(tiny.dir.string()) + rest);
    EXPECT_TRUE(Contains(err, tiny.train_tag_mask + ": mask has value 1 at pixel (0, 0)")) << err;
  }
  {
    const TinyColorsDataset tiny("cli_empty");
    cv::imwrite(tiny.train_cone_mask, cv::Mat(30, 40, CV_8UC1, cv::Scalar(0)));
    const std::string err = ExpectBadInput(train + ShellQuote(tiny.dir.string()) + rest);
    EXPECT_TRUE(Contains(err, "masks.cone: class \"cone\" has no positive pixel")) << err;
  }
  {
    const TinyColorsDataset tiny("cli_unreadable");
    std::ofstream(tiny.train_image, std::ios::trunc) << "garbage";
    const std::string err = ExpectBadInput(train + ShellQuote(tiny.dir.string()) + rest);
    EXPECT_TRUE(Contains(err, tiny.train_image + ": cannot read image")) << err;
  }
}

}  // namespace
}  // namespace rovio
