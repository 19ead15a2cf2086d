#include "apps/calibrate_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "calib/calibration.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/output_lock.h"
#include "core/text_format.h"
#include "eval/range_error.h"
#include "reports/gnuplot.h"

namespace rovio {
namespace {

struct CalibrateArgs {
  std::string dataset;
  std::string out;
  std::string report;
  std::string points;
  double hfov_deg = std::numeric_limits<double>::quiet_NaN();
  bool fix_heights = false;
  bool no_chessboard = false;
  bool no_priors = false;
  bool quiet = false;
};

// Fails before the slow part when an output cannot be written.
void CheckOutputs(const CalibrateArgs& args) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(args.out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw InputError(args.out, "--out", "folder does not exist");
  if (fs::is_directory(args.out)) throw InputError(args.out, "--out", "is a folder, expected a file name");
  if (!args.report.empty() && fs::exists(args.report) && !fs::is_directory(args.report)) {
    throw InputError(args.report, "--report", "exists and is not a folder");
  }
  // The report's figures need gnuplot: say so now, not after the fit.
  if (!args.report.empty() && !GnuplotAvailable()) {
    throw InputError("", "gnuplot", "not found: the report's figures need it (install gnuplot-nox)");
  }
}

// What a person wants to see on stdout: the fitted values and the errors.
std::string Summary(const CalibrationResult& r, const CalibrateArgs& args) {
  std::string s = "calibrated " + r.params.robot + " from " + r.dataset_dir + "\n";
  s += "  camera fx " + FixedDigits(r.params.camera.fx, 2) + " fy " + FixedDigits(r.params.camera.fy, 2) + " cx " +
       FixedDigits(r.params.camera.cx, 2) + " cy " + FixedDigits(r.params.camera.cy, 2) + " px (" +
       (r.lens ? "chessboard, RMS " + FixedDigits(r.lens->rms_px, 3) + " px" : std::string("no chessboard")) +
       "; focal length from the " + r.focal_source + ")\n";
  for (Head h : {Head::kDown, Head::kUp}) {
    const FloorHeadFit& f = r.floor.head(h);
    s += std::string("  ") + HeadName(h) + " head: height " + FixedDigits(f.height_m * 1000, 1) + " mm" +
         (f.height_fixed ? " (fixed)" : " +- " + FixedDigits(f.height_stderr_m * 1000, 2)) + ", pitch " +
         FixedDigits(f.pitch_deg, 3) + " +- " + FixedDigits(f.pitch_stderr_deg, 3) + " deg, horizon row " + FixedDigits(f.horizon_row_px, 2) +
         " px, " + std::to_string(f.observations) + (r.base_rows.empty() ? " points" : " frames") + ", RMS " +
         FixedDigits(f.rms_px, 3) + " px\n";
  }
  s += "  hfov " + FixedDigits(r.params.hfov_deg, 2) + " deg (" + HfovSourceName(r.hfov.source) + ")\n";
  std::string from_priors;
  for (const FloorParameterInfo& i : r.floor.parameter_info) {
    if (i.source != "data") from_priors += " " + i.name + " (" + FixedDigits(100.0 * (1.0 - i.data_share), 0) + " %)";
  }
  if (!from_priors.empty()) s += "  leaning on the height priors:" + from_priors + "\n";
  s += "  " + std::to_string(r.rejected.size()) + (r.base_rows.empty() ? " points" : " frames") +
       " rejected (reasons in the report)\n";
  for (size_t b = 0; b < r.comparison.bands.size(); ++b) {
    s += "  band " + r.comparison.bands[b].label + ": " +
         (r.runtime_models[b].empty() ? std::string("-") : r.runtime_models[b]) + "\n";
  }
  for (size_t b = 0; b < r.paper_bands.size() && b < r.test_scores.size(); ++b) {
    const auto it = r.test_scores[b].find("runtime");
    if (it == r.test_scores[b].end() || it->second.count == 0) continue;
    s += "  test split " + r.paper_bands[b].label + ": max error " + FixedDigits(it->second.max_abs_m / kInchM, 2) +
         " in over " + std::to_string(it->second.count) + " placements (papers " + r.paper_bands[b].paper_text +
         ", target < " +
         FixedDigits(r.paper_bands[b].target_in, 0) + " in)\n";
  }
  s += "wrote " + args.out +
       (args.report.empty() ? "" : " and " + args.report + "/{calibration.json,report.html,report.md,tables,figures}") +
       "\n";
  return s;
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit a robot's parameter file from its calibration dataset: lens (chessboard), flat-floor focal length, "
      "pitches and heights per head (Ceres), the second paper's curves, a cross-validated model choice per "
      "distance band, the field of view.");
  cmd->add_option("DATASET_DIR", args->dataset, "Dataset folder (manifest.json)")->required();
  cmd->add_option("--out", args->out, "Parameter file to write (PARAMS.json)")->required();
  cmd->add_option("--report", args->report,
                  "Folder for calibration.json (every fit) and the report: report.html, report.md, tables/*.csv, "
                  "figures/*.svg (gnuplot)");
  cmd->add_flag("--fix-heights", args->fix_heights, "Hold the heads' heights at 3.5 in / 6.0 in");
  cmd->add_flag("--no-chessboard", args->no_chessboard,
                "Ignore the chessboard frames: the focal length comes from the floor fit (principal point at "
                "the image centre, no lens distortion)");
  cmd->add_flag("--no-priors", args->no_priors,
                "No soft priors on the heads' heights (3.5 in / 6.0 in +- 5 mm): the rows alone, which without a "
                "chessboard or --hfov-deg barely separate the focal length from the heights");
  cmd->add_option("--points", args->points,
                  "Hand-recorded points CSV (distance_m,head,row[,row_up]) instead of the frames' base rows");
  CLI::Option* hfov = cmd->add_option("--hfov-deg", args->hfov_deg,
                                      "Horizontal field of view, degrees, measured by hand: fixes fx (and fy, "
                                      "square pixels unless a chessboard says otherwise)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args, hfov]() {
    CheckOutputs(*args);
    // One run per output, for the whole run (core/output_lock.h, docs/outputs.md).
    const OutputLock params_lock(args->out);
    std::optional<OutputLock> report_lock;
    if (!args->report.empty()) report_lock.emplace(args->report);
    CalibrationOptions options;
    options.fix_heights = args->fix_heights;
    if (args->no_priors) options.height_prior_sigma_m = 0.0;
    options.use_chessboard = !args->no_chessboard;
    options.points_csv = args->points;
    if (hfov->count() > 0) options.hfov_deg = args->hfov_deg;
    if (!args->quiet) options.progress = [](const std::string& line) { std::cerr << line << "\n"; };
    const CalibrationResult result = Calibrate(args->dataset, options);
    try {
      if (args->report.empty()) {
        WriteCalibration(result, args->out, "");
      } else {
        // The report folder as one output: staged, then swapped into place.
        WriteFolderAtomic(args->report, [&](const std::string& dir) { WriteCalibration(result, args->out, dir); });
      }
    } catch (const GnuplotError& e) {
      throw InputError("", "gnuplot", e.what());  // nothing was written
    }
    std::cout << Summary(result, *args) << std::flush;
  });
}

}  // namespace rovio
