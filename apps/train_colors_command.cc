#include "apps/train_colors_command.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "classify/color_report.h"
#include "classify/color_training.h"
#include "classify/color_training_report.h"
#include "classify/target_shape_metrics.h"
#include "classify/target_truth.h"
#include "core/atomic_file.h"
#include "core/output_lock.h"
#include "core/color_table.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/robot_params.h"
#include "core/target_finding.h"
#include "reports/gnuplot.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// Target positions are reported up to this distance (the 1.5 m).
constexpr double kTargetReportRangeM = 1.5;

struct TrainColorsArgs {
  std::string dataset;
  std::string params;
  std::string out;
  std::string report;
  std::string kernel = "auto";
  std::string features = "auto";
  double budget_s = 60.0;
  int bits = 0;  // 0: choose
  size_t cap = 3000;
  size_t cv_cap = 1000;
  int folds = 4;
  std::vector<double> c_values;  // empty: the kernel's default grid (DefaultGrid)
  std::vector<double> gamma_values;
  std::vector<double> background_weights;
  int knn_k = 5;
  bool no_knn = false;
  int edge_ignore = 0;
  uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;
};

std::string Percent(double fraction, int digits = 2) {
  if (!std::isfinite(fraction)) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f %%", digits, 100.0 * fraction);
  return text;
}

std::string Summary(const ColorTrainingResult& r, const TrainColorsArgs& args,
                    const std::optional<TargetTruthSummary>& positions,
                    const std::vector<ShapeCheckEvaluation>& shapes) {
  std::ostringstream out;
  out << "rovio train-colors: " << r.set.images.size() << " colors frames (" << r.set.train.size() << " train / "
      << r.set.test.size() << " test), classes";
  for (const std::string& c : r.set.classes) out << " " << c;
  if (r.candidates.size() > 1) {
    int evaluated = 0;
    for (const ColorCandidate& c : r.candidates) evaluated += c.evaluated;
    out << "\n  chosen by cross-validation among " << evaluated << " of " << r.candidates.size()
        << " feature/kernel candidates (" << r.candidates.size() - evaluated << " skipped for the time budget)";
  }
  out << "\n  SVM " << SvmKernelName(r.kernel) << " on " << ColorFeaturesName(r.features) << ": C " << r.grid.best.C;
  if (r.kernel == SvmKernel::kRbf) out << ", gamma " << r.grid.best.gamma;
  out << ", background weight " << r.grid.best.background_weight;
  out << ", " << r.svm->support_vectors() << " support vectors (cross-validation by image, " << r.grid.folds
      << " folds)\n";
  const Json table = r.table.ToJson();
  out << "  table " << r.table.bits << " bits per channel: agrees with the SVM on "
      << Percent(table["agreement_dense_all_pixels"].get<double>(), 3) << " of " << r.table.labelled_pixels
      << " labelled pixels (svm_predict: " << Percent(table["agreement_svm_predict_sample"].get<double>(), 3) << " of "
      << r.table.sample_pixels << " sampled)\n";
  auto metrics = [&](const char* name, const std::optional<ColorMetrics>& m) {
    if (!m) return;
    out << "  held-out " << name << ": pixel accuracy " << Percent(m->pixel_accuracy);
    for (const ClassMetrics& c : m->classes) {
      if (c.name == "background") continue;
      out << ", " << c.name << " IoU " << (std::isfinite(c.iou) ? std::to_string(c.iou).substr(0, 5) : "n/a");
    }
    out << "\n";
  };
  metrics("SVM  ", r.svm_test);
  metrics("table", r.table_test);
  metrics("kNN  ", r.knn_test);
  if (positions) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "  target positions against the scene truth: %d of %d targets in view located; up to %.1f m: "
                  "%d, max error %.3f m, mean %.3f m\n",
                  positions->located, positions->landmarks, kTargetReportRangeM, positions->within_range,
                  positions->max_error_within_m, positions->mean_error_within_m);
    out << line;
  }
  for (const ShapeCheckEvaluation& e : shapes) {
    out << "  shape checks (" << e.frames << " frames): " << e.RejectedOthers() << " of " << e.Others()
        << " other blobs of a target colour rejected, " << e.LostTargets() << " of " << e.Targets()
        << " targets lost; accepted-target mask IoU";
    for (const auto& [name, iou] : e.accepted.iou) out << " " << name << " " << Percent(iou, 1);
    out << " (colour mask";
    for (const auto& [name, iou] : e.colour.iou) out << " " << name << " " << Percent(iou, 1);
    out << ")\n";
  }
  out << "  wrote " << args.out;
  if (!args.report.empty())
    out << ", " << (fs::path(args.report) / "colors.json").string() << ", "
        << (fs::path(args.report) / "colors.png").string() << ", "
        << (fs::path(args.report) / "report.html").string() << " (and report.md, tables/, figures/)";
  out << " in " << r.report["timings"]["total_s"].get<double>() << " s\n";
  return out.str();
}

void Run(const TrainColorsArgs& args) {
  // Every input is read and checked before anything is written.
  const RobotParams params = LoadRobotParams(args.params);
  std::optional<ColorsSection> previous;
  if (params.sections.contains("colors") && !params.sections["colors"].is_null()) {
    previous = LoadColorsSection(params, args.params);  // a corrupt table is an error, not silently replaced
  }
  const Dataset dataset = LoadDataset(args.dataset);
  if (!args.report.empty() && fs::exists(args.report) && !fs::is_directory(args.report)) {
    throw InputError(args.report, "--report", "exists and is not a folder");
  }
  // One run per output, for the whole run (core/output_lock.h, docs/outputs.md).
  const OutputLock out_lock(args.out);
  std::optional<OutputLock> report_lock;
  if (!args.report.empty()) report_lock.emplace(args.report);
  // The report's figures need gnuplot: say so now, not after the training.
  if (!args.report.empty() && !GnuplotAvailable()) {
    throw InputError("", "gnuplot", "not found: the report's figures need it (install gnuplot-nox)");
  }
  const fs::path out_folder = fs::absolute(args.out).parent_path();
  if (!fs::is_directory(out_folder)) throw InputError(args.out, "--out", "its folder does not exist");

  ColorTrainingOptions options;
  if (args.kernel == "auto") {
    options.kernel_choices = {SvmKernel::kLinear, SvmKernel::kRbf};
  } else {
    options.kernel = ParseSvmKernel(args.kernel, "", "--kernel");
  }
  if (args.features == "auto") {
    options.feature_choices.assign(std::begin(kAllColorFeatures), std::end(kAllColorFeatures));
  } else {
    options.features = ParseColorFeatures(args.features, "", "--features");
  }
  options.budget_s = args.budget_s;
  if (args.bits > 0) options.bits = args.bits;
  options.cap_per_label = args.cap;
  // Each kernel's grid: its defaults, with the caps, folds and any lists given.
  const auto grid_of = [&](SvmKernel kernel) {
    GridSearchOptions grid = DefaultGrid(kernel);
    grid.cap_per_label = args.cv_cap;
    grid.folds = args.folds;
    if (!args.c_values.empty()) grid.c_values = args.c_values;
    if (!args.gamma_values.empty()) grid.gamma_values = args.gamma_values;
    if (!args.background_weights.empty()) grid.background_weights = args.background_weights;
    return grid;
  };
  options.grid = grid_of(options.kernel);
  for (SvmKernel kernel : options.kernel_choices) options.kernel_grids[kernel] = grid_of(kernel);
  options.knn_k = args.knn_k;
  options.knn = !args.no_knn;
  options.edge_ignore_px = args.edge_ignore;
  options.seed = args.seed;
  options.threads = args.threads > 0 ? args.threads : std::max(1u, std::thread::hardware_concurrency());
  if (!args.quiet) options.progress = [](const std::string& line) { std::cerr << "train-colors: " << line << "\n"; };

  ColorTrainingResult result = TrainColors(dataset, options, previous ? &*previous : nullptr);

  RobotParams out = params;
  out.sections["colors"] = ColorsSectionToJson(result.section);
  const TargetFinder finder(params, result.section);
  // The shape checks against the labels: a blob on its class's mask is a target, any other is not.
  std::vector<ShapeCheckEvaluation> shapes;
  if (!result.set.test.empty()) shapes.push_back(EvaluateShapeChecks(dataset, finder, true));
  shapes.push_back(EvaluateShapeChecks(dataset, finder, false));
  result.report["shape_checks"] = Json::object();
  for (const ShapeCheckEvaluation& e : shapes) {
    result.report["shape_checks"][e.frames == "all" ? "all" : "held_out"] = ShapeCheckEvaluationToJson(e);
  }
  if (options.progress) {
    const ShapeCheckEvaluation& e = shapes.front();
    options.progress("shape checks (" + e.frames + " frames): " + std::to_string(e.RejectedOthers()) + " of " +
                     std::to_string(e.Others()) + " other blobs rejected, " + std::to_string(e.LostTargets()) +
                     " of " + std::to_string(e.Targets()) + " targets lost");
  }
  // A synthetic dataset knows where its targets are: score the positions too.
  std::optional<TargetTruthSummary> positions;
  if (!dataset.scene_truth.is_null()) {
    const std::vector<TargetTruthMatch> matches = MatchTargetsToTruth(dataset, finder);
    if (!matches.empty()) {
      result.report["targets"] = TargetTruthToJson(matches, kTargetReportRangeM);
      positions = SummarizeTargetTruth(matches, kTargetReportRangeM);
    }
  }
  // The report, figures rendered, before anything is written.
  std::string png;
  ReportDocument document;
  if (!args.report.empty()) {
    std::vector<uchar> encoded;
    cv::imencode(".png", ColorReportPicture(dataset, result.set, result.table.table), encoded);
    png.assign(encoded.begin(), encoded.end());
    ColorTrainingReportOptions report_options;
    report_options.dataset = dataset.name;
    report_options.picture_png = png;
    report_options.shape_checks = shapes;
    try {
      document = ColorTrainingReport(result, report_options);
    } catch (const GnuplotError& e) {
      throw InputError("", "gnuplot", e.what());
    }
  }
  if (!args.report.empty()) {
    WriteFolderAtomic(args.report, [&](const std::string& dir) {  // the folder as one output
      WriteFileAtomic((fs::path(dir) / "colors.png").string(), png);
      WriteJsonAtomic((fs::path(dir) / "colors.json").string(), result.report);
      WriteReport(document, dir);
    });
  }
  SaveRobotParams(args.out, out);
  std::cout << Summary(result, args, positions, shapes) << std::flush;
}

}  // namespace

void RegisterTrainColorsCommand(CLI::App& app) {
  auto args = std::make_shared<TrainColorsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train-colors",
      "Train the per-pixel colour SVM (libsvm) on a dataset's colors frames and write the parameter file with the "
      "compiled colour table (docs/colors.md).");
  cmd->add_option("DATASET_DIR", args->dataset, "Dataset folder with colors frames and their masks")->required();
  cmd->add_option("--params", args->params, "Input parameter file (its \"colors\" targets are kept)")->required();
  cmd->add_option("--out", args->out, "Output parameter file: the input plus the \"colors\" section")->required();
  cmd->add_option("--kernel", args->kernel, "SVM kernel; auto: chosen by cross-validation")
      ->check(CLI::IsMember({"linear", "rbf", "auto"}))
      ->capture_default_str();
  cmd->add_option("--features", args->features,
                  "Colour features (nrgb: normalised rgb); auto: chosen by cross-validation")
      ->check(CLI::IsMember({"rgb", "hsv", "chroma", "nrgb", "auto"}))
      ->capture_default_str();
  cmd->add_option("--budget-s", args->budget_s,
                  "Time for the automatic choice's cross-validations (candidates cheapest first; the rest skipped)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--bits", args->bits, "Table bits per channel, 4..8 (default: the fewest with >= 99.9 % agreement)")
      ->check(CLI::Range(4, 8));
  cmd->add_option("--report", args->report,
                  "Folder for colors.json (metrics), colors.png (a picture) and the report: report.html, report.md, "
                  "tables/*.csv, figures/ (gnuplot)");
  cmd->add_option("--cap", args->cap, "Training samples per class (distinct colours)")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->add_option("--cv-cap", args->cv_cap, "Training samples per class in each cross-validation fold")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->add_option("--folds", args->folds, "Cross-validation folds (by image)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--c", args->c_values, "Grid of C values, comma-separated (linear: 0.01,0.1,1,10,100; rbf: 1,10)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--gamma", args->gamma_values, "Grid of RBF gamma values (default 1,3,10)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--background-weight", args->background_weights,
                  "Grid of background weights after class balancing (linear: 1,3,10,30; rbf: 1,3,10)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--knn-k", args->knn_k, "k of the kNN baseline")->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_flag("--no-knn", args->no_knn, "Skip the kNN baseline");
  cmd->add_option("--edge-ignore", args->edge_ignore, "Ignore training pixels this close to a mask edge")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed of the sampling")->capture_default_str();
  cmd->add_option("--threads", args->threads, "Threads (0: all cores)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args]() { Run(*args); });
}

}  // namespace rovio
