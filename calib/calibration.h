#pragma once

// `rovio calibrate`: a robot's parameter file from its calibration dataset.
//
//   1. lens: the chessboard frames (calib/lens_calibration.h), unless told not to;
//   2. base rows: the obstacle's base in every calibration frame
//      (core/base_row_extraction.h), or hand-recorded points (calib/points_csv.h);
//   3. the flat-floor fit per head (calib/floor_model_fit.h) on the train split,
//      frames that break the row order or sit far off the fit rejected with
//      the reason;
//   4. the second paper's curves (calib/curve_fit.h) and the leave-one-distance-
//      out comparison of every model (calib/model_comparison.h): the method the
//      runtime should use in each distance band;
//   5. the field of view (calib/hfov_calibration.h): given, the chessboard's, or
//      self-calibrated from a scan before the floor fit, where it fixes fx;
//      else the fitted focal length's;
//   6. the test split ranged with the result and compared with the papers'
//      figures; a synthetic dataset's truth compared, for a person (never used).
//
// Everything is computed before anything is written: bad input throws
// InputError and leaves no file. docs/calibration.md.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/base_row_extraction.h"
#include "calib/curve_fit.h"
#include "calib/floor_model_fit.h"
#include "calib/hfov_calibration.h"
#include "calib/lens_calibration.h"
#include "calib/model_comparison.h"
#include "core/json_fields.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "reports/gnuplot.h"

namespace rovio {

// Head geometry the calibration frames cannot show (distances are measured
// from the camera centres): the down camera's offset ahead of the turning
// centre, and the heads' lateral offsets, yaw and roll. The up camera's offset
// ahead of the down one comes from the dataset's paired distances.
inline constexpr double kNominalDownForwardM = 0.040;
inline constexpr double kNominalUpForwardM = 0.055;

struct CalibrationOptions {
  bool fix_heights = false;     // heights held at 3.5 in / 6.0 in
  bool use_chessboard = true;   // false: --no-chessboard (focal length from the floor fit)
  std::string points_csv;       // non-empty: hand-recorded points instead of the frames' base rows
  std::optional<double> hfov_deg;  // user-given field of view: fixes fx
  // Soft prior on the heads' heights around 3.5 in / 6.0 in (calib/floor_model_fit.h); 0: none (--no-priors).
  double height_prior_sigma_m = kHeightPriorSigmaM;
  // Without a chessboard the lens is not modelled: the rows far from the image
  // centre weigh less (FloorFitOptions::unmodelled_k1_sigma; a webcam's barrel
  // k1 is -0.1 to -0.2). Unused with a chessboard.
  double unmodelled_k1_sigma = 0.15;
  // The base rows come from core's edge finder as the runtime mapper runs it
  // (MapperBaseRowOptions): on each pixel's strongest colour channel, and only
  // edges with something other than floor above them (a tiled floor's grout
  // lines in front of the obstacle are no base).
  BaseRowOptions base_rows = MapperBaseRowOptions();
  CurveFitOptions curve = [] {
    CurveFitOptions o;
    o.loss = RobustLoss::kHuber;  // against mis-detected edges; automatic scale
    return o;
  }();
  // Distance bands of the comparison and of the runtime's "bands" list (m).
  std::vector<double> band_edges_m = {0.3, 0.6, 0.9, 1.2, 1.8, 2.5};
  // A train frame is rejected when its residual from the flat-floor fit
  // exceeds max(outlier_min_px, outlier_sigmas x the residuals' robust sigma).
  double outlier_min_px = 2.0;
  double outlier_sigmas = 5.0;
  std::function<void(const std::string&)> progress;  // may be empty
};

struct RejectedFrame {
  std::string id;
  std::string stage;  // "base_row" | "row_order" | "floor_fit"
  std::string reason;
};

// The papers' figures for the distance error (the first paper: 1-2 in under
// 2 ft, 3-4 in at 3-4 ft, about a foot at 6 ft: eval/range_error.h's
// PaperFigureFor) and the workbench's targets. A distance is "at N ft" when it
// rounds to N feet.
struct PaperBand {
  std::string label;
  double from_m = 0.0;
  double to_m = 0.0;
  double paper_low_in = 0.0;
  double paper_high_in = 0.0;
  std::string paper_text;  // "1-2 in", "3-4 in", "~1 ft"
  double target_in = 0.0;  // the calibrated robot must do better than this
};
std::vector<PaperBand> PaperBands();

// One test-split placement ranged as the runtime would (ChooseByBand among the
// runtime methods, all referred to the down camera).
struct RuntimeTestRange {
  int group = 0;
  double distance_m = 0.0;  // from the down camera
  std::string method;
  double range_m = std::numeric_limits<double>::quiet_NaN();
  double error_m = std::numeric_limits<double>::quiet_NaN();
};

struct CalibrationResult {
  RobotParams params;  // what --out receives
  Json report;         // what --report DIR/calibration.json receives

  // The parts, for the picture and the tests.
  std::string dataset_dir;
  std::optional<LensCalibration> lens;
  HfovCalibration hfov;
  std::string focal_source;  // "chessboard" | "field of view (user)" | "field of view (scan)" | "floor fit"
  std::vector<BaseRow> base_rows;       // empty with --points
  std::vector<DistanceSample> samples;  // every placement kept (train and test)
  std::vector<RejectedFrame> rejected;
  FloorModelFit floor;                  // on the train split
  FittedModels models;                  // every model, on the train split
  ModelComparison comparison;           // cross-validated on the train split
  std::vector<std::string> runtime_models;  // per comparison band: the model the runtime uses
  std::vector<RangePrediction> test_predictions;  // every model on the test split
  std::vector<RuntimeTestRange> test_runtime;     // the runtime's choice on the test split
  std::vector<PaperBand> paper_bands;
  BandScores test_scores;          // per paper band, per model (and "runtime")
  std::vector<RangeErrorPrediction> predicted_errors_down;
  std::vector<RangeErrorPrediction> predicted_errors_up;
  std::optional<RobotParams> truth;  // a synthetic dataset's robot_truth.params.json
};

CalibrationResult Calibrate(const std::string& dataset_dir, const CalibrationOptions& options = {});

// What the fit's row noise `row_noise_px` alone predicts for the error of
// `model` (a RangeModel name) at `distance_m` from the down camera, metres; NaN
// for a model that was not fitted.
double PixelNoiseSigmaM(const CalibrationResult& result, const std::string& model, double distance_m,
                        double row_noise_px);

// When report_dir is not empty: REPORT_DIR/calibration.json and the report for
// people (calib/calibration_report.h: report.html, report.md, tables/*.csv,
// figures/*.svg; the folder is created); then the parameter file. Everything
// is rendered first, then each file is written atomically: GnuplotError (from
// rendering the figures) leaves no file.
void WriteCalibration(const CalibrationResult& result, const std::string& params_path,
                      const std::string& report_dir, const GnuplotOptions& gnuplot = {});

}  // namespace rovio
