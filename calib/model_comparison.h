#pragma once

// Which ranging model to trust at which distance. Every model is fitted on the
// calibration distances but one, and predicts the distance left out
// (leave-one-distance-out cross-validation: both heads of a placement go out
// together, so a stereo pair never helps predict itself). The errors, pooled
// per distance band, give each model's cross-validated error there; the model
// with the smallest in a band is chosen for it.
//
// Models: the flat-floor pinhole of each head and the geometric head up/down
// stereo (both from calib/floor_model_fit.h, the stereo through
// core/ranging.h's StereoRanging), and the second paper's curves exp1, exp2,
// exp2c (calib/curve_fit.h) of the down row, the up row and the stereo row
// difference v_up - v_down.

#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calib/curve_fit.h"
#include "calib/floor_model_fit.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "eval/error_stats.h"

namespace rovio {

// One obstacle placement: what each head saw of it.
struct DistanceSample {
  int group = 0;      // placement index; cross-validation leaves a group out
  std::string split;  // train | test | "" (none)
  std::optional<FloorObservation> down;
  std::optional<FloorObservation> up;
  // The up head's row of this placement, for stereo (with `down`): the up
  // observation's row, or a points file's row_up.
  std::optional<double> pair_up_row_px;

  bool HasStereo() const { return down.has_value() && pair_up_row_px.has_value(); }
};

// A model compared: a ranging method, and for the curve methods the curve form.
struct RangeModel {
  RangingMethod method = RangingMethod::kFlatFloorDown;
  std::optional<FitModel> curve;  // set for ground_down, ground_up, stereo

  std::string Name() const;  // "flat_floor_down", "ground_up:exp2c", ...
};
std::vector<RangeModel> AllRangeModels();  // the 3 geometric models and the 9 curves
CurveKind CurveKindOf(RangingMethod method);  // ground_down / ground_up / stereo (InputError for others)

struct DistanceBand {
  double from_m = 0.0;
  double to_m = std::numeric_limits<double>::infinity();
  std::string label;  // "0.30-0.60 m"
  bool Contains(double distance_m) const { return distance_m >= from_m && distance_m < to_m; }
};
// Bands with edges `edges_m` (increasing; the first band starts at 0, the last
// runs to infinity).
std::vector<DistanceBand> BandsWithEdges(const std::vector<double>& edges_m);

// The x and y a curve of `kind` is fitted on, from the samples.
struct CurveData {
  std::vector<double> x;  // row, or v_up - v_down
  std::vector<double> y;  // distance, m
  std::vector<int> group;
};
CurveData CurveDataOf(const std::vector<DistanceSample>& samples, CurveKind kind);

// One model's prediction for one sample.
struct RangePrediction {
  std::string model;
  int group = 0;
  std::string id;  // frame id(s)
  double distance_m = 0.0;  // the truth of that sample (from the method's camera)
  double predicted_m = std::numeric_limits<double>::quiet_NaN();  // NaN: the model gives none
  double error_m = std::numeric_limits<double>::quiet_NaN();      // predicted - distance
};

// A model's errors in a band (eval/error_stats.h's ComputeErrorStats; count,
// rms_m, max_abs_m and mean_m repeat its n, rmse, max_abs and bias).
struct BandScore {
  int count = 0;         // predictions with a finite error
  int missing = 0;       // samples in the band the model could not range
  double rms_m = kNaN;
  double max_abs_m = kNaN;
  double mean_m = kNaN;  // bias
  ErrorStats stats;      // with the median and p95 of |error| too
};

// Fitted models, ready to predict: the flat-floor parameters and the curves.
struct FittedModels {
  RobotParams params;  // the flat-floor fit applied
  std::map<std::string, CurveFit> curves;  // by RangeModel::Name()
  std::map<std::string, std::string> failures;  // model -> why it could not be fitted
};

struct ComparisonOptions {
  FloorFitOptions floor;
  CurveFitOptions curve;
  double centre_column_px = std::numeric_limits<double>::quiet_NaN();  // NaN: params.camera.cx
};

// Fits every model on `samples`. A model that cannot be fitted (too few points
// of its kind) is listed in `failures`, not thrown; the flat-floor fit's
// InputErrors propagate (naming `file`).
FittedModels FitModels(const std::vector<DistanceSample>& samples, const RobotParams& base,
                       const ComparisonOptions& options, const std::string& file);

// The predictions of `models` for `samples`, one per model and applicable sample.
std::vector<RangePrediction> PredictSamples(const FittedModels& models, const std::vector<DistanceSample>& samples,
                                            const ComparisonOptions& options);

// Per band, per model name.
using BandScores = std::vector<std::map<std::string, BandScore>>;
BandScores ScoreByBand(const std::vector<RangePrediction>& predictions, const std::vector<DistanceBand>& bands);

struct ModelComparison {
  std::vector<DistanceBand> bands;
  std::vector<RangePrediction> predictions;  // the cross-validated ones
  BandScores scores;
  std::vector<std::string> best;  // per band: the model with the smallest CV RMS ("" when none ranged it)
  int folds = 0;
  int failed_folds = 0;  // folds whose flat-floor refit was not possible (too few points left)
};

// Leave-one-group-out over the samples' groups. `progress` may be empty.
ModelComparison CrossValidate(const std::vector<DistanceSample>& samples, const RobotParams& base,
                              const ComparisonOptions& options, const std::vector<DistanceBand>& bands,
                              const std::string& file, const std::function<void(const std::string&)>& progress = {});

// The band's best among `allowed` model names, from `scores`: smallest RMS
// among the models that ranged the most samples of the band. "" when none.
std::string BestModel(const std::map<std::string, BandScore>& scores, const std::vector<std::string>& allowed);

// The choice per band among `allowed`, made robust to bands that hold one or
// two calibration distances: each model's cross-validated errors over the band
// and `neighbours` bands either side are pooled, each divided by
// `scale(distance)` (e.g. the down head's metres per pixel there, so that
// errors at different distances weigh alike), and the smallest RMS wins among
// the models that ranged the most of those samples. "" for a band with none.
std::vector<std::string> ChooseModelsPerBand(const ModelComparison& comparison, const std::vector<std::string>& allowed,
                                             const std::function<double(double)>& scale, int neighbours = 1);

}  // namespace rovio
