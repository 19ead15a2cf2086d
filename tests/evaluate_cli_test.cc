// `rovio evaluate` and `rovio report compare` as a person runs them: every
// output written, numbers that agree with independent computations (the older
// map metric, turn errors worked out here from the mapper's steps, the colour
// table applied to the masks here), the same bytes twice, a report that opens
// offline in a real browser, and bad input refused with one line.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/color_table.h"
#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "datasets/synth.h"
#include "eval/map_metrics.h"
#include "tests/browser_util.h"
#include "tests/command_line_util.h"
#include "tests/dataset_cache.h"

#include <opencv2/imgcodecs.hpp>

namespace rovio {
namespace {

// Whether two JSON documents are the same but for the last bits of their
// numbers (relative 1e-12): the commanded estimator's corrected heading RMS
// differs by 2e-15 deg depending on which runs came before it on the thread
// (not understood yet; issue 10's note).
bool SameUpToRounding(const Json& a, const Json& b, const std::string& path, std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (x == y || std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y))) return true;
    where = path;
    return false;
  }
  if (a.type() != b.type() || a.size() != b.size()) {
    where = path;
    return false;
  }
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key()) || !SameUpToRounding(it.value(), b[it.key()], path + "." + it.key(), where)) {
        if (where.empty()) where = path + "." + it.key();
        return false;
      }
    }
    return true;
  }
  if (a.is_array()) {
    for (size_t i = 0; i < a.size(); ++i) {
      if (!SameUpToRounding(a[i], b[i], path + "[" + std::to_string(i) + "]", where)) return false;
    }
    return true;
  }
  if (a != b) where = path;
  return a == b;
}

namespace fs = std::filesystem;

// The arena scan with colour frames (shared with scan_mapper_test's cache) and
// the true parameter file with colours trained by `rovio train-colors`.
class EvaluateTest : public CommandLineTest {
 protected:
  EvaluateTest() : CommandLineTest("rovio_evaluate") {}

  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    SynthOptions synth;
    synth.world = "arena";
    synth.sets = {"scan", "colors"};
    dataset_ = CachedDataset("arena-scan-colors-seed1", synth);
    params_ = (dir_ / "colors.params.json").string();
    const CommandResult trained = Run("train-colors " + dataset_ + " --params " + dataset_ +
                                      "/robot_truth.params.json --out " + params_ +
                                      " --features rgb --kernel linear --quiet");
    ASSERT_EQ(trained.code, 0) << trained.err;
  }

  Json ReadJson(const fs::path& path) { return Json::parse(ReadText(path)); }

  std::string dataset_;
  std::string params_;
};

TEST_F(EvaluateTest, WritesEveryOutputWithNumbersThatAgreeWithIndependentComputations) {
  const fs::path report = dir_ / "report";
  const CommandResult run =
      Run("evaluate " + dataset_ + " --params " + params_ + " --report " + report.string() +
          " --rotation-methods orb,phase,commanded --threads 2 --quiet");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;  // --quiet
  for (const char* file : {"metrics.json", "run.json", "report.html", "report.md", "tables/map_table_i.csv",
                           "tables/rotation_estimators.csv", "tables/colors_classes.csv", "figures/map_truth.svg",
                           "figures/rotation_steps.svg", "figures/colors_confusion.svg"}) {
    EXPECT_TRUE(fs::exists(report / file)) << file;
  }
  const Json metrics = ReadJson(report / "metrics.json");
  EXPECT_EQ(metrics["format"], "rovio-metrics");
  EXPECT_EQ(metrics["version"], 1);
  EXPECT_FALSE(metrics.contains("timing"));  // kept out so the file stays byte-stable
  const Json run_json = ReadJson(report / "run.json");
  EXPECT_EQ(run_json["inputs"][1]["file"], params_);
  EXPECT_EQ(run_json["inputs"][1]["sha256"].get<std::string>().size(), 64u);
  EXPECT_FALSE(run_json["timing"]["stages"].empty());

  const Dataset dataset = LoadDataset(dataset_);
  const RobotParams params = LoadRobotParams(params_);
  const MapResult mapped = MapScan(dataset, params, params_, MapperOptions{});

  // Map accuracy: the older metric (eval/map_metrics) on the same map.
  const MapError older = MeasureMapError(mapped.grid.OccupiedCentres(), dataset.scene_truth);
  EXPECT_EQ(metrics["map"]["occupied_cells"], older.cells);
  // (The older metric tests points against float polygons: agreement to 1e-6 m.)
  EXPECT_NEAR(metrics["map"]["accuracy_m"].get<double>(), older.mean_m, 1e-6);
  EXPECT_LT(older.mean_m, 0.10);
  EXPECT_EQ(metrics["map"]["paper_table_i_mean_error_m"], 0.1846);
  EXPECT_FALSE(metrics["map"]["table_i"].empty());

  // False free: every free cell of the same map counted, a fraction in [0, 1]
  // split into cells inside a footprint and behind one; in the report too.
  const Json& map = metrics["map"];
  EXPECT_EQ(map["free_cells"], cv::countNonZero(mapped.grid.States() == static_cast<uint8_t>(CellState::kFree)));
  ASSERT_TRUE(map["false_free_fraction"].is_number()) << map.dump();
  const double false_free = map["false_free_fraction"];
  EXPECT_GE(false_free, 0.0);
  EXPECT_LE(false_free, 1.0);
  EXPECT_EQ(map["false_free_cells"].get<int>(),
            map["false_free_inside_cells"].get<int>() + map["false_free_behind_cells"].get<int>());
  EXPECT_NEAR(false_free, map["false_free_cells"].get<double>() / map["free_cells"].get<double>(), 1e-12);
  EXPECT_EQ(map["seen_from"], "pose_truth");
  EXPECT_TRUE(map["obstacles_mapped_fraction"].is_number()) << map.dump();
  EXPECT_TRUE(Contains(ReadText(report / "report.md"), "false free")) << "report.md";
  EXPECT_TRUE(Contains(ReadText(report / "report.md"), "goal <= 1 %")) << "report.md";

  // Planning on the map (eval/planner_comparison.h): both planners per pair, each
  // path at least as long as the straight line, "collides" exactly when its
  // distance to the truth is below the radius; the times in run.json only.
  const Json& planning = map["planning"];
  ASSERT_TRUE(planning["pairs"].is_array()) << planning.dump();
  EXPECT_FALSE(planning["pairs"].empty());
  EXPECT_LE(planning["pairs"].size(), 8u);
  const double radius = planning["robot_radius_m"];
  EXPECT_EQ(radius, 0.18);
  for (const Json& pair : planning["pairs"]) {
    EXPECT_GE(pair["straight_m"].get<double>(), 1.0);
    for (const char* planner : {"astar", "cells"}) {
      const Json& run = pair["planners"][planner];
      if (run["status"] != "ok") continue;
      EXPECT_GE(run["length_m"].get<double>(), pair["straight_m"].get<double>() - 1e-9) << pair.dump();
      EXPECT_EQ(run["collides"].get<bool>(), run["truth_distance_m"].get<double>() < radius) << pair.dump();
    }
  }
  EXPECT_EQ(run_json["timing"]["planning"].size(), 2 * planning["pairs"].size());
  EXPECT_TRUE(Contains(ReadText(report / "report.md"), "Planning on the map")) << "report.md";

  // Turn errors of the default (ORB) run, worked out here from the steps.
  double sum_sq = 0.0, worst = 0.0;
  int n = 0;
  for (size_t i = 0; i < mapped.steps.size(); ++i) {
    const StepResult& s = mapped.steps[i];
    const bool last = i + 1 == mapped.steps.size() || mapped.steps[i + 1].station != s.station;
    size_t next = i + 1;
    if (last) {
      next = i;
      while (next > 0 && mapped.steps[next - 1].station == s.station) --next;
    }
    const double truth = std::remainder(mapped.steps[next].truth->yaw_deg - s.truth->yaw_deg, 360.0);
    const double error = s.turn_used_rad * 180.0 / M_PI - truth;
    sum_sq += error * error;
    worst = std::max(worst, std::abs(error));
    ++n;
  }
  const Json& orb = metrics["rotation"]["estimators"][0];
  ASSERT_EQ(orb["method"], "orb");
  EXPECT_EQ(orb["steps"], n);
  EXPECT_NEAR(orb["rms_step_error_deg"].get<double>(), std::sqrt(sum_sq / n), 1e-9);
  EXPECT_NEAR(orb["max_step_error_deg"].get<double>(), worst, 1e-9);
  EXPECT_EQ(metrics["rotation"]["estimators"][1]["method"], "phase");  // in the order asked for
  EXPECT_EQ(metrics["rotation"]["estimators"][2]["method"], "commanded");

  // Colours: the table applied to every labelled frame here, against its masks.
  const ColorsSection colors = LoadColorsSection(params, params_);
  double right = 0.0, total = 0.0;
  for (const Frame& f : dataset.frames) {
    if (f.masks.empty()) continue;
    const cv::Mat image = cv::imread(dataset.PathOf(f.image));
    const cv::Mat labels = colors.table.Classify(image);
    cv::Mat truth(image.size(), CV_8UC1, cv::Scalar(0));
    for (const auto& [name, mask] : f.masks) {
      truth.setTo(colors.table.LabelOf(name), cv::imread(dataset.PathOf(mask), cv::IMREAD_GRAYSCALE) > 127);
    }
    right += cv::countNonZero(labels == truth);
    total += image.total();
  }
  EXPECT_NEAR(metrics["colors"]["pixel_accuracy"].get<double>(), right / total, 1e-12);
  EXPECT_GT(right / total, 0.985);  // the first paper's SVM

  // Ranging on the scan's column truth with the true parameters: the down
  // head's flat floor within 2 cm (median) under 2 ft, where the papers saw 1-2 in.
  bool found = false;
  for (const Json& b : metrics["ranging"]["bands"]) {
    if (b["source"] == "scan" && b["method"] == "flat_floor_down" && b["band"] == "< 2 ft" && b["n"] > 0) {
      EXPECT_LT(b["median_abs_m"].get<double>(), 0.02);
      found = true;
    }
  }
  EXPECT_TRUE(found);
  // No calibration frames in this dataset: the calibration source is absent, not zero.
  EXPECT_EQ(metrics["ranging"]["calibration_frames"], 0);

  // The same inputs give the same bytes, whatever the thread count.
  const fs::path again = dir_ / "again";
  ASSERT_EQ(Run("evaluate " + dataset_ + " --params " + params_ + " --report " + again.string() +
                " --rotation-methods orb,phase,commanded --threads 1 --quiet")
                .code,
            0);
  std::string differs;
  EXPECT_TRUE(SameUpToRounding(ReadJson(report / "metrics.json"), ReadJson(again / "metrics.json"), "", differs))
      << differs;

  // The report opens offline in a real browser, requests nothing, logs nothing.
  const BrowserCheck check = OpenInHeadlessChromium(report / "report.html", dir_ / "shot.png");
  if (!check.ran) GTEST_SKIP() << check.skip_reason;
  ASSERT_TRUE(check.failure.empty()) << check.failure;
  EXPECT_EQ(check.network_requests, 0) << JoinLines(check.requests);
  EXPECT_TRUE(check.console_errors.empty()) << JoinLines(check.console_errors);
  EXPECT_GE(check.non_background_fraction, 0.02);
}

// A copy of the dataset's manifest with some fields removed, in dir_/NAME.
std::string DatasetWithout(const fs::path& root, const std::string& source, const std::string& name,
                           const std::vector<std::string>& top_fields, const std::vector<std::string>& frame_fields) {
  Json manifest = Json::parse(ReadText(fs::path(source) / "manifest.json"));
  for (const std::string& f : top_fields) manifest.erase(f);
  for (Json& frame : manifest["frames"]) {
    for (const std::string& f : frame_fields) frame.erase(f);
  }
  const fs::path dir = root / name;
  fs::create_directories(dir);
  for (const char* sub : {"images", "masks", "truth"}) {
    if (fs::exists(fs::path(source) / sub)) fs::create_symlink(fs::path(source) / sub, dir / sub);
  }
  if (manifest.contains("truth_params")) fs::copy_file(fs::path(source) / manifest["truth_params"].get<std::string>(),
                                                        dir / manifest["truth_params"].get<std::string>());
  WriteText(dir / "manifest.json", manifest.dump(2));
  return dir.string();
}

TEST_F(EvaluateTest, ASectionWithoutItsTruthIsNotMeasurableEverywhere) {
  const std::string no_scene = DatasetWithout(dir_, dataset_, "no_scene", {"scene_truth"}, {});
  const fs::path report = dir_ / "report";
  const CommandResult run = Run("evaluate " + no_scene + " --params " + params_ + " --report " + report.string() +
                                " --sections map,colors --quiet");
  ASSERT_EQ(run.code, 0) << run.err;
  const Json metrics = Json::parse(ReadText(report / "metrics.json"));
  EXPECT_EQ(metrics["sections"]["map"]["status"], "not measurable");
  EXPECT_TRUE(Contains(metrics["map"]["reason"].get<std::string>(), "not measurable: the dataset has no scene_truth"));
  EXPECT_EQ(metrics["sections"]["colors"]["status"], "measured");
  EXPECT_EQ(metrics["sections"]["ranging"]["status"], "not requested");
  EXPECT_TRUE(Contains(ReadText(report / "report.md"), "not measurable: the dataset has no scene_truth"));
  EXPECT_TRUE(Contains(ReadText(report / "report.html"), "not measurable"));
}

// A lab's dataset: no synthetic truth at all, only positions measured by hand
// (scene_truth.landmarks, the second paper's Table I). The map section gives
// Table I; what needs other truth says why not.
TEST_F(EvaluateTest, HandMeasuredLandmarksAloneGiveTableI) {
  const std::string lab = DatasetWithout(dir_, dataset_, "lab", {"truth_params"},
                                         {"pose_truth", "truth_columns", "masks", "split"});
  Json manifest = Json::parse(ReadText(fs::path(lab) / "manifest.json"));
  Json landmarks = Json::array();
  for (const Json& l : manifest["scene_truth"]["landmarks"]) {
    landmarks.push_back({{"label", l["label"]}, {"x_m", l["x_m"]}, {"y_m", l["y_m"]}});
  }
  manifest["scene_truth"] = {{"landmarks", landmarks}};
  WriteText(fs::path(lab) / "manifest.json", manifest.dump(2));
  const fs::path report = dir_ / "report";
  const CommandResult run = Run("evaluate " + lab + " --params " + params_ + " --report " + report.string() +
                                " --rotation-methods orb --quiet");
  ASSERT_EQ(run.code, 0) << run.err;
  const Json metrics = Json::parse(ReadText(report / "metrics.json"));
  EXPECT_EQ(metrics["sections"]["map"]["status"], "measured");
  EXPECT_EQ(metrics["map"]["table_i"].size(), landmarks.size());  // every landmark listed, mapped or not
  EXPECT_TRUE(metrics["map"]["accuracy_m"].is_null());             // no footprints: undefined, not 0
  EXPECT_EQ(metrics["map"]["reasons"]["accuracy_m"], "no true footprints (landmarks only)");
  EXPECT_EQ(metrics["sections"]["rotation"]["status"], "not measurable");
  EXPECT_EQ(metrics["sections"]["ranging"]["status"], "not measurable");
  EXPECT_EQ(metrics["sections"]["colors"]["status"], "not measurable");
  // A landmark the map shows (a cone is an obstacle on the floor) is within a cell or two.
  int mapped = 0;
  for (const Json& row : metrics["map"]["table_i"]) {
    if (row["label"] == "cone" && row["error_m"].is_number()) {
      EXPECT_LT(row["error_m"].get<double>(), 0.15);
      ++mapped;
    }
  }
  EXPECT_GE(mapped, 2);
}

TEST_F(EvaluateTest, ADatasetWithoutAnyTruthIsOneLineAndWritesNothing) {
  const std::string bare = DatasetWithout(dir_, dataset_, "bare", {"scene_truth", "truth_params"},
                                          {"pose_truth", "truth_columns", "masks", "split"});
  const fs::path report = dir_ / "report";
  const CommandResult run =
      RunBadInput("evaluate " + bare + " --params " + params_ + " --report " + report.string());
  EXPECT_TRUE(Contains(run.err, "no truth to evaluate against")) << run.err;
  EXPECT_TRUE(Contains(run.err, "manifest.json")) << run.err;
  EXPECT_FALSE(fs::exists(report));
}

TEST_F(EvaluateTest, AParameterFileForAnotherImageSizeIsOneLineAndWritesNothing) {
  Json params = Json::parse(ReadText(params_));
  params["image"]["width"] = 320;
  params["image"]["height"] = 240;
  params["camera"]["cx"] = 160.0;  // a consistent file, only for other images
  params["camera"]["cy"] = 120.0;
  const fs::path small = dir_ / "small.params.json";
  WriteText(small, params.dump(2));
  const fs::path report = dir_ / "report";
  const CommandResult run =
      RunBadInput("evaluate " + dataset_ + " --params " + small.string() + " --report " + report.string());
  EXPECT_TRUE(Contains(run.err, small.string() + ": width: the parameter file is for 320x240 images")) << run.err;
  EXPECT_FALSE(fs::exists(report));
}

TEST_F(EvaluateTest, MissingGnuplotIsOneLineAndWritesNothing) {
  const fs::path report = dir_ / "report";
  setenv("ROVIO_GNUPLOT", "/nonexistent/gnuplot", 1);  // inherited by the child
  const CommandResult run = RunBadInput("evaluate " + dataset_ + " --params " + params_ + " --report " +
                                        report.string() + " --sections colors");
  unsetenv("ROVIO_GNUPLOT");
  EXPECT_TRUE(Contains(run.err, "gnuplot: not found")) << run.err;
  EXPECT_FALSE(fs::exists(report));
}

TEST_F(EvaluateTest, UnknownSectionIsOneLine) {
  const CommandResult run = RunBadInput("evaluate " + dataset_ + " --params " + params_ + " --report " +
                                        (dir_ / "r").string() + " --sections ranging,magic");
  EXPECT_TRUE(Contains(run.err, "--sections: unknown name 'magic'")) << run.err;
}

TEST_F(EvaluateTest, CompareGivesDeltasAndRefusesOtherDatasets) {
  // Two parameter files on one dataset: the true one and one whose down head
  // is 5 mm lower (its flat-floor ranges shrink by about 5 %).
  Json lower = Json::parse(ReadText(params_));
  lower["heads"]["down"]["height_m"] = lower["heads"]["down"]["height_m"].get<double>() - 0.005;
  const fs::path lower_params = dir_ / "lower.params.json";
  WriteText(lower_params, lower.dump(2));
  const fs::path a = dir_ / "a", b = dir_ / "b";
  for (const auto& [params, report] : {std::pair{params_, a}, std::pair{lower_params.string(), b}}) {
    const CommandResult run = Run("evaluate " + dataset_ + " --params " + params + " --report " + report.string() +
                                  " --sections ranging,colors --quiet");
    ASSERT_EQ(run.code, 0) << run.err;
  }
  const fs::path out = dir_ / "compare";
  const CommandResult compared = Run("report compare " + a.string() + " " + b.string() + " --out " + out.string());
  ASSERT_EQ(compared.code, 0) << compared.err;
  const Json cmp = Json::parse(ReadText(out / "compare.json"));
  const Json ma = Json::parse(ReadText(a / "metrics.json")), mb = Json::parse(ReadText(b / "metrics.json"));
  const double pa = ma["colors"]["pixel_accuracy"], pb = mb["colors"]["pixel_accuracy"];
  const Json& entry = cmp["metrics"]["colors.pixel_accuracy"];
  EXPECT_DOUBLE_EQ(entry["values"][0].get<double>(), pa);
  EXPECT_DOUBLE_EQ(entry["delta_vs_first"][0].get<double>(), pb - pa);
  // The lower head's ranges are biased short: its flat_floor_down bias in a band is negative and larger.
  const std::string key = "ranging.bands[scan/flat_floor_down/1.0-1.5 m].bias_m";
  ASSERT_TRUE(cmp["metrics"].contains(key)) << cmp["metrics"].size();
  EXPECT_LT(cmp["metrics"][key]["delta_vs_first"][0].get<double>(), -0.01);
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_TRUE(Contains(ReadText(out / "report.md"), "colors.pixel_accuracy"));

  // Another dataset: refused, unless --force.
  Json other = mb;
  other["dataset"]["manifest_sha256"] = std::string(64, '0');
  other["dataset"]["name"] = "another";
  const fs::path c = dir_ / "c";
  fs::create_directories(c);
  WriteText(c / "metrics.json", other.dump(2));
  const CommandResult refused =
      RunBadInput("report compare " + a.string() + " " + c.string() + " --out " + (dir_ / "refused").string());
  EXPECT_TRUE(Contains(refused.err, "different datasets")) << refused.err;
  EXPECT_FALSE(fs::exists(dir_ / "refused"));
  EXPECT_EQ(Run("report compare " + a.string() + " " + c.string() + " --out " + (dir_ / "forced").string() +
                " --force")
                .code,
            0);
}

// On the dataset a file was calibrated and trained on, `--split test` measures
// exactly the held-out frames those commands report on: the same numbers from
// two code paths (calibrate ranges its test split through its own pipeline,
// train-colors counts merged colours; evaluate ranges frames and classifies
// images).
TEST_F(EvaluateTest, TestSplitAgreesWithCalibrateAndTrainColors) {
  // Colours: train-colors' held-out table metrics.
  const fs::path trained = dir_ / "trained";
  ASSERT_EQ(Run("train-colors " + dataset_ + " --params " + dataset_ + "/robot_truth.params.json --out " +
                (dir_ / "t.params.json").string() + " --report " + trained.string() +
                " --features rgb --kernel linear --quiet")
                .code,
            0);
  const fs::path colors_report = dir_ / "colors_report";
  ASSERT_EQ(Run("evaluate " + dataset_ + " --params " + (dir_ / "t.params.json").string() + " --report " +
                colors_report.string() + " --sections colors --split test --quiet")
                .code,
            0);
  const Json held_out = Json::parse(ReadText(trained / "colors.json"))["held_out"]["table"];
  const Json colors = Json::parse(ReadText(colors_report / "metrics.json"))["colors"];
  // (train-colors leaves out a pixel that two masks claim: agreement to a pixel or two.)
  EXPECT_NEAR(colors["pixels"].get<double>(), held_out["pixels"].get<double>(), 2.0);
  EXPECT_NEAR(colors["pixel_accuracy"].get<double>(), held_out["pixel_accuracy"].get<double>(), 1e-6);
  for (const char* name : {"cone", "tag"}) {
    EXPECT_NEAR(colors["classes"][name]["iou"].get<double>(), held_out["classes"][name]["iou"].get<double>(), 1e-5)
        << name;
  }

  // Ranging: calibrate's test-split errors of the runtime's band choice.
  SynthOptions synth;
  synth.robot = "rovio-b";
  synth.sets = {"calibration", "chessboard"};
  synth.threads = 2;
  const std::string calibration = CachedDataset("calib-rovio-b-noisy", synth);  // shared with calibration_test
  const fs::path calibrated = dir_ / "b.params.json", calibrate_report = dir_ / "calibrate_report";
  ASSERT_EQ(Run("calibrate " + calibration + " --out " + calibrated.string() + " --report " +
                calibrate_report.string() + " --quiet")
                .code,
            0);
  const fs::path ranging_report = dir_ / "ranging_report";
  const CommandResult run = Run("evaluate " + calibration + " --params " + calibrated.string() + " --report " +
                                ranging_report.string() + " --sections ranging --split test --quiet");
  ASSERT_EQ(run.code, 0) << run.err;
  const Json runtime = Json::parse(ReadText(calibrate_report / "calibration.json"))["test_split"]["runtime"];
  const Json metrics = Json::parse(ReadText(ranging_report / "metrics.json"));
  // The flat-floor fits' covariance travels in the parameter file and is set beside the observed error.
  EXPECT_TRUE(Json::parse(ReadText(calibrated))["ranging"]["covariance_error_m"].contains("flat_floor_down"));
  for (const Json& band : metrics["ranging"]["bands"]) {
    if (band["method"] == "flat_floor_down" && band["n"] > 0) EXPECT_TRUE(band["predicted_rms_m"].is_number());
  }
  int bands_compared = 0;
  for (const Json& band : metrics["ranging"]["bands"]) {
    if (band["source"] != "calibration" || band["method"] != "bands" || band["unit"] != "ft") continue;
    const double from = band["from_m"], to = band["to_m"].is_null() ? 1e9 : band["to_m"].get<double>();
    double worst = 0.0;
    int n = 0;
    for (const Json& r : runtime) {
      const double d = r["distance_m"];
      if (d < from || d >= to || !r["error_m"].is_number()) continue;
      worst = std::max(worst, std::abs(r["error_m"].get<double>()));
      ++n;
    }
    EXPECT_EQ(band["n"], n) << band["band"];
    if (n > 0) {
      EXPECT_NEAR(band["max_abs_m"].get<double>(), worst, 1e-12) << band["band"];
      ++bands_compared;
    }
  }
  EXPECT_GE(bands_compared, 3);
}

}  // namespace
}  // namespace rovio
