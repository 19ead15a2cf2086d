#include "apps/evaluate_command.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/provenance.h"
#include "core/allocator_tuning.h"
#include "core/atomic_file.h"
#include "core/output_lock.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/robot_params.h"
#include "core/text_format.h"
#include "eval/evaluation.h"
#include "reports/evaluation_report.h"
#include "reports/gnuplot.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

struct EvaluateArgs {
  std::string dataset;
  std::string params;
  std::string report;
  std::vector<std::string> sections = {"ranging", "rotation", "map", "colors", "timing"};
  std::vector<std::string> rotation = {"sift", "orb", "akaze", "surf", "phase", "commanded"};
  std::string split = "all";
  int threads = 0;
  bool quiet = false;
};

void CheckReportDir(const std::string& dir) {
  namespace fs = std::filesystem;
  if (fs::exists(dir) && !fs::is_directory(dir)) throw InputError(dir, "--report", "exists and is not a folder");
  const fs::path parent = fs::absolute(dir).parent_path();
  if (!fs::is_directory(parent)) throw InputError(dir, "--report", "its parent folder does not exist");
}

// Who and what the metrics are of: names and hashes only (no paths, no times),
// so the same inputs give the same metrics.json wherever they lie.
Json Identity(const Dataset& dataset, const RobotParams& params, const std::string& params_file) {
  return {{"dataset", {{"name", dataset.name}, {"manifest_sha256", Sha256OfFile(dataset.PathOf("manifest.json"))}}},
          {"params", {{"robot", params.robot}, {"sha256", Sha256OfFile(params_file)}}}};
}

Json RunJson(const Dataset& dataset, const std::string& params_file, const Evaluation& evaluation,
             const std::string& started, const std::string& gnuplot_version) {
  Json inputs = Json::array();
  inputs.push_back({{"file", dataset.PathOf("manifest.json")}, {"sha256", Sha256OfFile(dataset.PathOf("manifest.json"))}});
  inputs.push_back({{"file", params_file}, {"sha256", Sha256OfFile(params_file)}});
  for (const Frame& f : dataset.frames) {
    inputs.push_back({{"file", dataset.PathOf(f.image)}, {"sha256", Sha256OfFile(dataset.PathOf(f.image))}});
  }
  return {{"format", "rovio-run"},
          {"version", 1},
          {"tool", kToolVersion},
          {"command_line", CommandLine(RememberedCommandLine())},
          {"started_utc", started},
          {"finished_utc", UtcNow()},
          {"gnuplot", gnuplot_version},
          {"inputs", inputs},
          {"timing", TimingJson(evaluation)}};
}

// A person's summary on stdout: the report's summary lines.
std::string Summary(const ReportDocument& doc, const std::string& report_dir) {
  std::ostringstream s;
  s << doc.title << "\n";
  for (const SummaryLine& line : doc.summary) {
    s << "  " << line.section << " [" << ReportStatusName(line.status) << "]: " << line.text << "\n";
  }
  s << "report: " << report_dir << "/report.html (also report.md, metrics.json, run.json, tables/, figures/)\n";
  return s.str();
}

}  // namespace

void RegisterEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Measure a parameter file on a dataset against whatever truth it has: ranging per distance band, rotation per "
      "estimator, the map against the floor plan, the colour table, timing. Writes metrics.json, run.json, "
      "report.html, report.md, tables/*.csv and figures/ into the report folder (docs/metrics.md).");
  cmd->add_option("DATASET", args->dataset, "Dataset folder (manifest.json)")->required();
  cmd->add_option("--params", args->params, "Parameter file to evaluate")->required();
  cmd->add_option("--report", args->report, "Folder for the report (created)")->required();
  cmd->add_option("--sections", args->sections, "Sections, comma-separated: ranging,rotation,map,colors,timing")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--rotation-methods", args->rotation,
                  "Turn estimators of the rotation section, comma-separated: sift,orb,akaze,surf,phase,commanded")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--split", args->split,
                  "Calibration and labelled frames to use: all, or only those of the train or test split (the "
                  "held-out frames of the dataset a file was calibrated and trained on)")
      ->check(CLI::IsMember({"all", "train", "test"}))
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Mapper runs in parallel (0: one per core); results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args]() {
    const std::string started = UtcNow();
    EvaluationOptions options;
    options.sections = args->sections;
    options.rotation_methods = args->rotation;
    options.threads = args->threads;
    options.split = args->split == "all" ? "" : args->split;
    ValidateEvaluationOptions(options, "--sections", "--rotation-methods");
    CheckReportDir(args->report);
    const OutputLock report_lock(args->report);  // one run per report folder (docs/outputs.md)
    GnuplotOptions gnuplot;
    if (!GnuplotAvailable(gnuplot)) {
      throw InputError("", "gnuplot", "not found: the report's plots need it (install gnuplot-nox)");
    }
    if (!args->quiet) options.progress = [](const std::string& line) { std::cerr << line << "\n"; };
    ReuseFreedImageMemory();  // as rovio-mapper: image-sized temporaries without page faults
    const Dataset dataset = LoadDataset(args->dataset);
    const RobotParams params = LoadRobotParams(args->params);
    const Evaluation evaluation = Evaluate(dataset, params, args->params, options);

    EvaluationReportOptions report_options;
    report_options.gnuplot = gnuplot;
    report_options.facts = {"dataset: " + args->dataset + (dataset.name.empty() ? "" : " (" + dataset.name + ")"),
                            "parameter file: " + args->params + " (robot " + params.robot + ")",
                            std::string("tool: ") + kToolVersion + "; " + started};
    if (options.progress) options.progress("evaluate: drawing the report");
    ReportDocument doc;
    try {
      doc = EvaluationReport(evaluation, report_options);
    } catch (const GnuplotError& e) {
      throw InputError("", "gnuplot", e.what());
    }
    const Json metrics = MetricsJson(evaluation, Identity(dataset, params, args->params));
    const Json run = RunJson(dataset, args->params, evaluation, started, "gnuplot");
    // Everything is computed: now write the folder as one output (staged, then swapped into place).
    WriteFolderAtomic(args->report, [&](const std::string& dir) {
      WriteReport(doc, dir);
      WriteJsonAtomic(dir + "/metrics.json", metrics);
      WriteJsonAtomic(dir + "/run.json", run);
    });
    std::cout << Summary(doc, args->report) << std::flush;
  });
}

}  // namespace rovio
