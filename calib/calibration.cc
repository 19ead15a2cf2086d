#include "calib/calibration.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "calib/calibration_report.h"
#include "calib/points_csv.h"
#include "core/atomic_file.h"
#include "core/camera_model.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/segments.h"
#include "core/text_format.h"
#include "eval/range_error.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

// Start of the focal length without a chessboard: the second paper's 48.5 deg
// field of view. Only a starting value: the floor fit moves it.
constexpr double kPaperHfovDeg = 48.5;
// Distances at which the pixel-noise model's error is reported.
const std::vector<double> kErrorDistancesM = {0.2, 0.3, 0.45, 0.6, 0.9, 1.2, 1.5, 1.8, 2.4, 3.0, 3.5};

void Say(const CalibrationOptions& options, const std::string& line) {
  if (options.progress) options.progress(line);
}

// The size of the dataset's images: the first calibration or chessboard frame's.
cv::Size DatasetImageSize(const Dataset& dataset) {
  for (const char* set : {"calibration", "chessboard"}) {
    for (const Frame* frame : dataset.FramesOfSet(set)) {
      const std::string path = dataset.PathOf(frame->image);
      const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame->id + ")");
      return image.size();
    }
  }
  return {640, 480};  // the Rovio's
}

// The up camera's offset ahead of the down one: the mean of (down distance -
// up distance) over the placements seen by both heads (each distance is
// measured from its own camera centre). NaN when no placement has both.
double UpAheadOfDownM(const Dataset& dataset) {
  std::map<int, std::map<Head, double>> by_step;
  for (const Frame* frame : dataset.FramesOfSet("calibration")) {
    if (frame->step && frame->head && frame->distance_m) by_step[*frame->step][*frame->head] = *frame->distance_m;
  }
  double sum = 0.0;
  int n = 0;
  for (const auto& [step, heads] : by_step) {
    if (heads.count(Head::kDown) && heads.count(Head::kUp)) {
      sum += heads.at(Head::kDown) - heads.at(Head::kUp);
      ++n;
    }
  }
  return n > 0 ? sum / n : kNaN;
}

RobotParams NominalRobot(const std::string& name, cv::Size size, const std::optional<LensCalibration>& lens,
                         double up_ahead_m) {
  RobotParams p;
  p.robot = name;
  p.width = size.width;
  p.height = size.height;
  if (lens) {
    p.camera = lens->camera;
  } else {
    const double f = 0.5 * size.width / std::tan(DegToRad(0.5 * kPaperHfovDeg));
    p.camera.fx = p.camera.fy = f;
    p.camera.cx = 0.5 * (size.width - 1);
    p.camera.cy = 0.5 * (size.height - 1);
  }
  p.down.height_m = kNominalDownHeightM;
  p.down.forward_m = kNominalDownForwardM;
  p.up.height_m = kNominalUpHeightM;
  p.up.forward_m = std::isfinite(up_ahead_m) ? kNominalDownForwardM + up_ahead_m : kNominalUpForwardM;
  p.hfov_deg = PinholeHfovDeg(p.camera.fx, p.width);
  return p;
}

// fx from a field of view (a pinhole's 2 atan(width / (2 fx))), fy following
// through the camera's fx / fy.
void SetFocalLengthFromHfov(double hfov_deg, RobotParams* params) {
  const double fx = 0.5 * params->width / std::tan(DegToRad(0.5 * hfov_deg));
  params->camera.fy *= fx / params->camera.fx;
  params->camera.fx = fx;
  params->hfov_deg = hfov_deg;
}

// Placements from the frames' base rows: one per calibration step.
std::vector<DistanceSample> SamplesFromBaseRows(const std::vector<BaseRow>& rows) {
  std::map<int, DistanceSample> by_step;
  for (const BaseRow& row : rows) {
    DistanceSample& s = by_step[row.step];
    s.group = row.step;
    if (s.split.empty()) s.split = row.split;
    if (!row.ok) continue;
    FloorObservation o{row.frame_id, row.head, row.distance_m, row.row_px};
    (row.head == Head::kDown ? s.down : s.up) = o;
  }
  std::vector<DistanceSample> samples;
  for (auto& [step, s] : by_step) {
    if (s.down && s.up) s.pair_up_row_px = s.up->row_px;
    if (s.down || s.up) samples.push_back(s);
  }
  return samples;
}

// Placements from hand-recorded points: one per line; lines at the same
// distance (to 0.1 mm) form one group, left out together.
std::vector<DistanceSample> SamplesFromPoints(const std::vector<CalibrationPoint>& points) {
  std::map<long, int> group_of_distance;
  std::vector<DistanceSample> samples;
  for (const CalibrationPoint& p : points) {
    const long key = std::lround(p.distance_m * 1e4);
    const auto [it, added] = group_of_distance.emplace(key, static_cast<int>(group_of_distance.size()));
    DistanceSample s;
    s.group = it->second;
    FloorObservation o{"line " + std::to_string(p.line), p.head, p.distance_m, p.row_px};
    (p.head == Head::kDown ? s.down : s.up) = o;
    if (p.row_up_px) s.pair_up_row_px = *p.row_up_px;
    samples.push_back(s);
  }
  return samples;
}

std::vector<FloorObservation> ObservationsOf(const std::vector<DistanceSample>& samples) {
  std::vector<FloorObservation> out;
  for (const DistanceSample& s : samples) {
    if (s.down) out.push_back(*s.down);
    if (s.up) out.push_back(*s.up);
  }
  return out;
}

// Drops observation `id` from the samples (and the stereo pair it was part of).
void DropObservation(std::vector<DistanceSample>& samples, const std::string& id) {
  for (DistanceSample& s : samples) {
    if (s.down && s.down->id == id) {
      s.down.reset();
      s.pair_up_row_px.reset();
    }
    if (s.up && s.up->id == id) {
      s.up.reset();
      if (s.down) s.pair_up_row_px.reset();
    }
  }
  samples.erase(std::remove_if(samples.begin(), samples.end(), [](const DistanceSample& s) { return !s.down && !s.up; }),
                samples.end());
}

// Adds a count of the rejections to an InputError's problem, so that "too few
// points" says why there were few.
[[noreturn]] void RethrowWithRejections(const InputError& e, const std::vector<RejectedFrame>& rejected) {
  if (rejected.empty()) throw e;
  throw InputError(e.file(), e.field(),
                   e.problem() + " (" + std::to_string(rejected.size()) + " frames rejected, e.g. " +
                       rejected.front().id + ": " + rejected.front().reason + ")");
}

double RobustSigma(const std::vector<double>& values) {
  std::vector<double> deviations;
  const double median = MedianOfFinite(values);
  for (double v : values) deviations.push_back(std::abs(v - median));
  return 1.4826 * MedianOfFinite(deviations);
}

// The runtime's curve model of each kind: the one whose cross-validated errors,
// pooled over all distances and scaled by `scale` (the down head's metres per
// pixel), have the smallest RMS among those that ranged the most samples.
std::map<CurveKind, std::string> RuntimeCurveModels(const ModelComparison& comparison, const FittedModels& models,
                                                    const std::function<double(double)>& scale) {
  std::map<std::string, std::vector<double>> errors;
  for (const RangePrediction& p : comparison.predictions) {
    if (std::isfinite(p.error_m)) errors[p.model].push_back(p.error_m / scale(p.distance_m));
  }
  std::map<CurveKind, std::string> chosen;
  for (CurveKind kind : kCurveKinds) {
    size_t most = 0;
    std::vector<std::string> names;
    for (const RangeModel& m : AllRangeModels()) {
      if (!m.curve || CurveKindOf(m.method) != kind || !models.curves.count(m.Name())) continue;
      names.push_back(m.Name());
      most = std::max(most, errors[m.Name()].size());
    }
    double best = std::numeric_limits<double>::infinity();
    for (const std::string& name : names) {
      const std::vector<double>& e = errors[name];
      if (e.empty() || e.size() < most) continue;
      double squares = 0.0;
      for (double v : e) squares += v * v;
      const double rms = std::sqrt(squares / e.size());
      if (rms < best) {
        best = rms;
        chosen[kind] = name;
      }
    }
  }
  return chosen;
}

CurveModel CurveModelOf(FitModel model) {
  switch (model) {
    case FitModel::kExp1:
      return CurveModel::kExp1;
    case FitModel::kExp2:
      return CurveModel::kExp2;
    default:
      return CurveModel::kExp2c;
  }
}

Json ParamsJson(const CurveFit& fit, const std::vector<double>& values) {
  Json json = Json::object();
  const std::vector<std::string> names = ParameterNames(fit.model);
  for (size_t i = 0; i < names.size(); ++i) json[names[i]] = values[i];
  return json;
}


// Everything the section's tables and bands are built from.
struct RuntimeChoice {
  std::map<CurveKind, std::string> curve_models;  // kind -> "ground_down:exp2c"
  std::vector<std::string> runtime_names;         // the runtime's candidate models
  std::vector<std::string> per_band;              // chosen per comparison band
};

RuntimeChoice ChooseRuntimeModels(const ModelComparison& comparison, const FittedModels& models,
                                  const std::function<double(double)>& scale) {
  RuntimeChoice choice;
  choice.curve_models = RuntimeCurveModels(comparison, models, scale);
  choice.runtime_names = {"flat_floor_down", "flat_floor_up", "stereo_geometric"};
  for (const auto& [kind, name] : choice.curve_models) choice.runtime_names.push_back(name);
  choice.per_band = ChooseModelsPerBand(comparison, choice.runtime_names, scale);
  // A band without cross-validated samples takes its nearest neighbour's choice.
  const std::vector<std::string> own = choice.per_band;
  for (size_t b = 0; b < own.size(); ++b) {
    if (!own[b].empty()) continue;
    for (size_t d = 1; d < own.size(); ++d) {
      if (b >= d && !own[b - d].empty()) {
        choice.per_band[b] = own[b - d];
        break;
      }
      if (b + d < own.size() && !own[b + d].empty()) {
        choice.per_band[b] = own[b + d];
        break;
      }
    }
  }
  return choice;
}

// The down head's flat-floor metres per pixel at a distance: the scale that
// makes range errors at different distances comparable.
std::function<double(double)> DownMetresPerPixel(const RobotParams& params) {
  return [params, flat = std::make_shared<FlatFloorRanging>(params, Head::kDown)](double distance_m) {
    return std::abs(flat->RangeSlopeMPerPx(params.camera.cx, FloorRowAheadPx(params, Head::kDown, distance_m)));
  };
}

RangingMethod MethodOfModelName(const std::string& name) {
  for (const RangeModel& m : AllRangeModels()) {
    if (m.Name() == name) return m.method;
  }
  return RangingMethod::kFlatFloorDown;
}

// The parameter file's "ranging" section.
RangingSection BuildRangingSection(const CalibrationResult& r, const RuntimeChoice& choice, double row_noise_px,
                                   const std::vector<DistanceSample>& train) {
  RangingSection section;
  for (const auto& [kind, name] : choice.curve_models) {
    const CurveFit& fit = r.models.curves.at(name);
    const CurveData data = CurveDataOf(train, kind);
    RangeCurve curve;
    curve.model = CurveModelOf(fit.model);
    double* coefficients[] = {&curve.a, &curve.b, &curve.c, &curve.d, &curve.e};
    for (size_t i = 0; i < fit.params.size(); ++i) *coefficients[i] = fit.params[i];
    curve.valid_lo_px = *std::min_element(data.x.begin(), data.x.end());
    curve.valid_hi_px = *std::max_element(data.x.begin(), data.x.end());
    curve.fit = {{"rmse_m", fit.rmse},
                 {"samples", data.x.size()},
                 {"stderr", ParamsJson(fit, fit.standard_errors)},
                 {"tool", "rovio calibrate"}};
    section.curves[kind] = curve;
  }
  // Expected error per runtime method: per band with cross-validated samples,
  // at the median distance of those samples, the CV RMS, or what the pixel
  // noise alone predicts there when that is more (a band's one or two samples
  // can be lucky).
  for (const std::string& name : choice.runtime_names) {
    ErrorTable table;
    for (size_t b = 0; b < r.comparison.bands.size(); ++b) {
      const auto it = r.comparison.scores[b].find(name);
      if (it == r.comparison.scores[b].end() || it->second.count == 0) continue;
      std::vector<double> at;
      for (const RangePrediction& p : r.comparison.predictions) {
        if (p.model == name && std::isfinite(p.error_m) && r.comparison.bands[b].Contains(p.distance_m)) {
          at.push_back(p.distance_m);
        }
      }
      const double distance = MedianOfFinite(at);
      double sigma = it->second.rms_m;
      const double noise = PixelNoiseSigmaM(r, name, distance, row_noise_px);
      if (std::isfinite(noise)) sigma = std::max(sigma, noise);
      if (!table.distance_m.empty() && !(distance > table.distance_m.back())) continue;
      table.distance_m.push_back(distance);
      table.sigma_m.push_back(std::max(sigma, 1e-4));
    }
    if (!table.distance_m.empty()) section.expected_error_m[MethodOfModelName(name)] = table;
  }
  section.row_noise_px = std::clamp(row_noise_px, 1e-3, 100.0);
  for (size_t b = 0; b < r.comparison.bands.size(); ++b) {
    if (choice.per_band[b].empty()) continue;
    RangingBand band;
    band.from_m = r.comparison.bands[b].from_m;
    band.to_m = std::isfinite(r.comparison.bands[b].to_m) ? r.comparison.bands[b].to_m : 1000.0;
    band.method = MethodOfModelName(choice.per_band[b]);
    const auto it = r.comparison.scores[b].find(choice.per_band[b]);
    const DistanceBand& range = r.comparison.bands[b];
    const double middle = std::isfinite(range.to_m) ? 0.5 * (range.from_m + range.to_m) : range.from_m;
    const double noise = PixelNoiseSigmaM(r, choice.per_band[b], std::max(middle, 0.2), row_noise_px);
    double expected = std::isfinite(noise) ? noise : 0.0;
    if (it != r.comparison.scores[b].end() && it->second.count > 0) expected = std::max(expected, it->second.rms_m);
    if (expected > 0.0) band.expected_error_m = std::max(expected, 1e-4);
    // Neighbouring bands with one method become one band.
    if (!section.bands.empty() && section.bands.back().method == band.method && section.bands.back().to_m == band.from_m) {
      section.bands.back().to_m = band.to_m;
      if (std::isfinite(band.expected_error_m)) {
        section.bands.back().expected_error_m = std::isfinite(section.bands.back().expected_error_m)
                                                    ? std::max(section.bands.back().expected_error_m, band.expected_error_m)
                                                    : band.expected_error_m;
      }
      continue;
    }
    section.bands.push_back(band);
  }
  return section;
}

// The test split ranged by every model and by the runtime's band choice.
void RangeTestSplit(CalibrationResult& r, const std::vector<DistanceSample>& test, const ComparisonOptions& compare,
                    const RangingSection& section) {
  r.test_predictions = PredictSamples(r.models, test, compare);
  const double up_ahead = r.params.up.forward_m - r.params.down.forward_m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const DistanceSample& s : test) {
    if (!s.down && !s.up) continue;
    // The placement's distance from the down camera (the up frame's plus the offset).
    const double truth = s.down ? s.down->distance_m : s.up->distance_m + up_ahead;
    // Every runtime method's range, from the down camera (a points file's
    // row_up is this placement's up row).
    const double up_row = s.up ? s.up->row_px : s.pair_up_row_px.value_or(nan);
    const std::map<RangingMethod, double> candidates =
        PlacementRanges(r.params, section, r.params.camera.cx, s.down ? s.down->row_px : nan, up_row);
    const BandChoice chosen = ChooseByBand(section, candidates);
    RuntimeTestRange t;
    t.group = s.group;
    t.distance_m = truth;
    t.method = std::isfinite(chosen.range_m) ? RangingMethodName(chosen.method) : "";
    t.range_m = chosen.range_m;
    t.error_m = chosen.range_m - truth;
    r.test_runtime.push_back(t);
  }
  std::vector<RangePrediction> all = r.test_predictions;
  for (const RuntimeTestRange& t : r.test_runtime) {
    RangePrediction p;
    p.model = "runtime";
    p.group = t.group;
    p.distance_m = t.distance_m;
    p.predicted_m = t.range_m;
    p.error_m = t.error_m;
    all.push_back(p);
  }
  std::vector<DistanceBand> bands;
  for (const PaperBand& pb : r.paper_bands) bands.push_back({pb.from_m, pb.to_m, pb.label});
  r.test_scores = ScoreByBand(all, bands);
}

// ---------------------------------------------------------------------------
// The report.

Json ScoreJson(const BandScore& s) {
  return {{"count", s.count},         {"missing", s.missing},
          {"rms_m", s.rms_m},         {"max_abs_m", s.max_abs_m},
          {"mean_m", s.mean_m},       {"median_abs_m", NumberOrNull(s.stats.median_abs)},
          {"p95_abs_m", NumberOrNull(s.stats.p95_abs)}};
}

Json HeadFitJson(const FloorHeadFit& h) {
  return {{"observations", h.observations},
          {"pitch_deg", h.pitch_deg},
          {"pitch_stderr_deg", h.pitch_stderr_deg},
          {"height_m", h.height_m},
          {"height_stderr_m", h.height_stderr_m},
          {"height_fixed", h.height_fixed},
          {"horizon_row_px", h.horizon_row_px},
          {"horizon_stderr_px", h.horizon_stderr_px},
          {"rms_px", h.rms_px}};
}

Json ErrorPredictionsJson(const std::vector<RangeErrorPrediction>& errors) {
  Json out = Json::array();
  for (const RangeErrorPrediction& e : errors) {
    out.push_back({{"distance_m", e.distance_m},
                   {"row_px", e.row_px},
                   {"metres_per_px", e.metres_per_px},
                   {"pixel_noise_m", e.pixel_noise_m},
                   {"parameters_m", e.parameters_m},
                   {"total_m", e.total_m}});
  }
  return out;
}

Json FloorFitJson(const FloorModelFit& f) {
  Json residuals = Json::array();
  for (const FloorResidual& r : f.residuals) {
    residuals.push_back({{"id", r.id},
                         {"head", HeadName(r.head)},
                         {"distance_m", r.distance_m},
                         {"row_px", r.row_px},
                         {"predicted_px", r.predicted_px},
                         {"residual_px", r.residual_px}});
  }
  const auto matrix = [](const Eigen::MatrixXd& m) {
    Json out = Json::array();
    for (int i = 0; i < m.rows(); ++i) {
      Json row = Json::array();
      for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
      out.push_back(row);
    }
    return out;
  };
  Json pinning = Json::array();
  for (const FloorParameterInfo& i : f.parameter_info) {
    pinning.push_back({{"name", i.name},
                       {"value", i.value},
                       {"stderr", i.stderr_value},
                       {"stderr_data_only", i.stderr_data_only},
                       {"prior_sigma", i.prior_sigma},
                       {"data_share", i.data_share},
                       {"source", i.source}});
  }
  return {{"model", "flat-floor pinhole per head (core camera model, lens included)"},
          {"params",
           {{"fx_px", f.camera.fx},
            {"fy_px", f.camera.fy},
            {"cx_px", f.camera.cx},
            {"cy_px", f.camera.cy},
            {"distortion", f.camera.distortion}}},
          {"focal_fitted", f.focal_fitted},
          {"fy_stderr_px", f.fy_stderr_px},
          {"heads", {{"down", HeadFitJson(f.down)}, {"up", HeadFitJson(f.up)}}},
          {"rms_px", f.rms_px},
          {"iterations", f.iterations},
          {"parameter_names", f.parameter_names},
          {"covariance", matrix(f.covariance)},
          {"covariance_data_only", f.covariance_data_only.size() > 0 ? matrix(f.covariance_data_only) : Json(nullptr)},
          {"priors", f.priors_used},
          {"row_sigma_px", f.row_sigma_px},
          {"parameters", pinning},
          {"degenerate", f.degenerate},
          {"degenerate_reason", f.degenerate_reason},
          {"residuals", residuals}};
}

Json CurvesJson(const FittedModels& models, const std::vector<DistanceSample>& train) {
  Json out = Json::object();
  for (const RangeModel& m : AllRangeModels()) {
    if (!m.curve) continue;
    const std::string name = m.Name();
    const auto failure = models.failures.find(name);
    if (failure != models.failures.end()) {
      out[name] = {{"fitted", false}, {"reason", failure->second}};
      continue;
    }
    const CurveFit& fit = models.curves.at(name);
    const CurveData data = CurveDataOf(train, CurveKindOf(m.method));
    Json residuals = Json::array();
    for (size_t i = 0; i < data.x.size(); ++i) {
      const double predicted = EvaluateFit(fit.model, fit.params, data.x[i]);
      residuals.push_back({{"group", data.group[i]}, {"x_px", data.x[i]}, {"distance_m", data.y[i]},
                           {"predicted_m", predicted}, {"residual_m", data.y[i] - predicted}});
    }
    out[name] = {{"fitted", true},
                 {"model", FitModelName(fit.model)},
                 {"params", ParamsJson(fit, fit.params)},
                 {"stderr", ParamsJson(fit, fit.standard_errors)},
                 {"rmse_m", fit.rmse},
                 {"iterations", fit.iterations},
                 {"starts", fit.starts},
                 {"loss", fit.loss == RobustLoss::kHuber ? "huber" : fit.loss == RobustLoss::kCauchy ? "cauchy" : "none"},
                 {"loss_scale_m", fit.loss_scale},
                 {"degenerate", fit.degenerate},
                 {"degenerate_reason", fit.degenerate_reason},
                 {"residuals", residuals}};
  }
  return out;
}

Json ComparisonJson(const CalibrationResult& r) {
  Json bands = Json::array();
  for (size_t b = 0; b < r.comparison.bands.size(); ++b) {
    Json models = Json::object();
    for (const auto& [name, score] : r.comparison.scores[b]) models[name] = ScoreJson(score);
    const DistanceBand& band = r.comparison.bands[b];
    bands.push_back({{"label", band.label},
                     {"from_m", band.from_m},
                     {"to_m", std::isfinite(band.to_m) ? Json(band.to_m) : Json(nullptr)},
                     {"models", models},
                     {"best_model", r.comparison.best[b]},
                     {"runtime_model", r.runtime_models[b]}});
  }
  Json predictions = Json::array();
  for (const RangePrediction& p : r.comparison.predictions) {
    predictions.push_back({{"model", p.model}, {"group", p.group}, {"id", p.id}, {"distance_m", p.distance_m},
                           {"predicted_m", p.predicted_m}, {"error_m", p.error_m}});
  }
  return {{"method", "leave-one-distance-out on the train split (both heads of a placement left out together)"},
          {"folds", r.comparison.folds},
          {"failed_folds", r.comparison.failed_folds},
          {"bands", bands},
          {"predictions", predictions}};
}

Json PapersJson(const CalibrationResult& r) {
  Json out = Json::array();
  for (size_t b = 0; b < r.paper_bands.size(); ++b) {
    const PaperBand& pb = r.paper_bands[b];
    Json test = Json::object();
    if (b < r.test_scores.size()) {
      for (const auto& [name, score] : r.test_scores[b]) {
        Json s = ScoreJson(score);
        s["rms_in"] = score.rms_m / kInchM;
        s["max_abs_in"] = score.max_abs_m / kInchM;
        s["better_than_target"] = score.count > 0 && score.max_abs_m < pb.target_in * kInchM;
        test[name] = s;
      }
    }
    // The pixel-noise model at the band's middle (the down head).
    const double middle = 0.5 * (std::max(pb.from_m, 0.3) + pb.to_m);
    const std::vector<RangeErrorPrediction> noise =
        PredictRangeErrors(r.floor, r.params, Head::kDown, {middle}, r.floor.rms_px);
    out.push_back({{"band", pb.label},
                   {"from_m", pb.from_m},
                   {"to_m", pb.to_m},
                   {"paper_error_in", {pb.paper_low_in, pb.paper_high_in}},
                   {"paper", pb.paper_text},
                   {"target_in", pb.target_in},
                   {"covered_by_test_split", b < r.test_scores.size() && r.test_scores[b].count("runtime") &&
                                                 r.test_scores[b].at("runtime").count > 0},
                   {"predicted_flat_floor_down_in", noise[0].total_m / kInchM},
                   {"test", test}});
  }
  return out;
}

Json TruthJson(const CalibrationResult& r) {
  if (!r.truth) return nullptr;
  const RobotParams& t = *r.truth;
  Json heads = Json::object();
  for (Head h : {Head::kDown, Head::kUp}) {
    heads[HeadName(h)] = {{"height_error_m", r.params.head(h).height_m - t.head(h).height_m},
                          {"pitch_error_deg", r.params.head(h).pitch_deg - t.head(h).pitch_deg},
                          {"horizon_row_px", HorizonRowPx(r.params, h)},
                          {"truth_horizon_row_px", HorizonRowPx(t, h)},
                          {"horizon_error_px", HorizonRowPx(r.params, h) - HorizonRowPx(t, h)}};
  }
  return {{"note", "the synthetic dataset's robot_truth.params.json, compared for a person; the fit never reads it"},
          {"fy_error_percent", 100.0 * (r.params.camera.fy / t.camera.fy - 1.0)},
          {"fx_error_percent", 100.0 * (r.params.camera.fx / t.camera.fx - 1.0)},
          {"hfov_error_deg", r.params.hfov_deg - t.hfov_deg},
          {"heads", heads}};
}

Json BuildReport(const CalibrationResult& r, const CalibrationOptions& options) {
  Json base_rows = Json::array();
  for (const BaseRow& b : r.base_rows) {
    base_rows.push_back({{"id", b.frame_id}, {"head", HeadName(b.head)}, {"distance_m", b.distance_m},
                         {"split", b.split}, {"obstacle", b.obstacle}, {"ok", b.ok}, {"row_px", b.row_px},
                         {"column_px", b.column_px}, {"spread_px", b.spread_px}, {"slope", b.slope}, {"edge_fraction", b.edge_fraction},
                         {"contrast_grey", b.contrast_grey}, {"reason", b.reason}});
  }
  Json rejected = Json::array();
  for (const RejectedFrame& f : r.rejected) rejected.push_back({{"id", f.id}, {"stage", f.stage}, {"reason", f.reason}});
  Json lens = nullptr;
  if (r.lens) lens = LensCalibrationToJson(*r.lens);
  Json hfov = {{"source", HfovSourceName(r.hfov.source)}, {"hfov_deg", r.hfov.hfov_deg}, {"detail", r.hfov.detail}};
  if (r.hfov.source == HfovSource::kScan) {
    Json turns = Json::array();
    for (const HfovTurn& t : r.hfov.turns) {
      turns.push_back({{"from", t.from_frame}, {"to", t.to_frame}, {"head", t.head}, {"method", t.method},
                       {"shift_px", t.shift_px}});
    }
    hfov["station"] = r.hfov.station;
    hfov["total_shift_px"] = r.hfov.total_shift_px;
    hfov["turns"] = turns;
  }
  Json test_runtime = Json::array();
  for (const RuntimeTestRange& t : r.test_runtime) {
    test_runtime.push_back({{"group", t.group}, {"distance_m", t.distance_m}, {"method", t.method},
                            {"range_m", t.range_m}, {"error_m", t.error_m}});
  }
  Json test_predictions = Json::array();
  for (const RangePrediction& p : r.test_predictions) {
    test_predictions.push_back({{"model", p.model}, {"group", p.group}, {"id", p.id}, {"distance_m", p.distance_m},
                                {"predicted_m", p.predicted_m}, {"error_m", p.error_m}});
  }
  return {{"format", "rovio-calibration-report"},
          {"version", 1},
          {"dataset", r.dataset_dir},
          {"robot", r.params.robot},
          {"options",
           {{"fix_heights", options.fix_heights},
            {"chessboard", options.use_chessboard},
            {"points", options.points_csv},
            {"hfov_deg", options.hfov_deg ? Json(*options.hfov_deg) : Json(nullptr)},
            {"band_edges_m", options.band_edges_m}}},
          {"lens", lens},
          {"hfov", hfov},
          {"base_rows", base_rows},
          {"rejected_frames", rejected},
          {"floor_fit", FloorFitJson(r.floor)},
          {"predicted_error_m",
           {{"row_noise_px", r.floor.rms_px},
            {"down", ErrorPredictionsJson(r.predicted_errors_down)},
            {"up", ErrorPredictionsJson(r.predicted_errors_up)}}},
          {"curves", CurvesJson(r.models, [&] {
             std::vector<DistanceSample> train;
             for (const DistanceSample& s : r.samples) {
               if (s.split != "test") train.push_back(s);
             }
             return train;
           }())},
          {"cross_validation", ComparisonJson(r)},
          {"test_split", {{"runtime", test_runtime}, {"predictions", test_predictions}}},
          {"papers", PapersJson(r)},
          {"truth", TruthJson(r)}};
}

}  // namespace

double PixelNoiseSigmaM(const CalibrationResult& r, const std::string& model, double distance_m, double row_noise_px) {
  const RobotParams& p = r.params;
  const double up_ahead = p.up.forward_m - p.down.forward_m;
  const double v_down = FloorRowAheadPx(p, Head::kDown, distance_m);
  const double v_up = FloorRowAheadPx(p, Head::kUp, distance_m - up_ahead);
  if (model == "flat_floor_down" || model == "flat_floor_up") {
    const Head head = model == "flat_floor_down" ? Head::kDown : Head::kUp;
    const double d = head == Head::kDown ? distance_m : distance_m - up_ahead;
    return PredictRangeErrors(r.floor, p, head, {d}, row_noise_px)[0].total_m;
  }
  if (model == "stereo_geometric") {
    return StereoRanging(p).RangeSlopesMPerPx(p.camera.cx, v_down, p.camera.cx, v_up).norm() * row_noise_px;
  }
  const auto it = r.models.curves.find(model);
  if (it == r.models.curves.end()) return std::numeric_limits<double>::quiet_NaN();
  const std::string kind = model.substr(0, model.find(':'));
  const double x = kind == "ground_down" ? v_down : kind == "ground_up" ? v_up : v_up - v_down;
  const double noise = row_noise_px * (kind == "stereo" ? std::sqrt(2.0) : 1.0);
  const double h = 0.01;
  const CurveFit& fit = it->second;
  return std::abs(EvaluateFit(fit.model, fit.params, x + h) - EvaluateFit(fit.model, fit.params, x - h)) / (2 * h) *
         noise;
}

std::vector<PaperBand> PaperBands() {
  // The papers' figures of eval's feet bands; "6 ft" is the paper's "about a
  // foot at 6 ft" (eval's 4-6 ft band).
  const auto band = [](const std::string& label, double from_ft, double to_ft, const std::string& paper_band,
                       double target_in) {
    RangeBand feet;
    feet.label = paper_band;
    const PaperFigure paper = PaperFigureFor(feet);
    return PaperBand{label, from_ft * kFootM, to_ft * kFootM, paper.low_in, paper.high_in, paper.text, target_in};
  };
  return {band("under 2 ft", 0.0, 2.0, "< 2 ft", 1.0), band("3-4 ft", 2.5, 4.5, "3-4 ft", 2.0),
          band("6 ft", 5.5, 6.5, "4-6 ft", 6.0)};
}

CalibrationResult Calibrate(const std::string& dataset_dir, const CalibrationOptions& options) {
  CalibrationResult r;
  r.dataset_dir = dataset_dir;
  r.paper_bands = PaperBands();
  const Dataset dataset = LoadDataset(dataset_dir);
  const std::string manifest = dataset.dir + "/manifest.json";
  // Fail early on bad options and inputs, before the long work.
  std::optional<HfovCalibration> user_hfov;
  if (options.hfov_deg) user_hfov = HfovFromUser(*options.hfov_deg, "--hfov-deg");
  std::vector<CalibrationPoint> points;
  if (!options.points_csv.empty()) points = ReadPointsCsv(options.points_csv);
  const std::string data_file = options.points_csv.empty() ? manifest : options.points_csv;
  if (options.points_csv.empty() && dataset.FramesOfSet("calibration").empty()) {
    throw InputError(manifest, "frames", "no calibration frames (set \"calibration\"); give --points CSV instead");
  }

  // 1. Lens.
  const std::vector<const Frame*> boards = dataset.FramesOfSet("chessboard");
  if (options.use_chessboard && !boards.empty()) {
    if (!dataset.board) throw InputError(manifest, "board", "the dataset has chessboard frames but no \"board\"");
    std::vector<std::string> paths;
    for (const Frame* f : boards) paths.push_back(dataset.PathOf(f->image));
    Say(options, "calibrate: lens from " + std::to_string(paths.size()) + " chessboard frames");
    LensOptions lens_options;
    lens_options.quiet = true;
    try {
      r.lens = CalibrateLens(paths, *dataset.board, lens_options);
    } catch (const InputError& e) {
      throw InputError(e.file().empty() ? manifest : e.file(), e.field().empty() ? "chessboard" : e.field(),
                       e.problem());
    }
    Say(options, "calibrate: lens fx " + FixedDigits(r.lens->camera.fx, 2) + " fy " + FixedDigits(r.lens->camera.fy, 2) +
                     " px, RMS reprojection " + FixedDigits(r.lens->rms_px, 3) + " px over " +
                     std::to_string(r.lens->views.size()) + " views");
  }
  const cv::Size size = r.lens ? cv::Size(r.lens->width, r.lens->height) : DatasetImageSize(dataset);
  RobotParams base = NominalRobot(dataset.name, size, r.lens, UpAheadOfDownM(dataset));

  // 2. The field of view, where it is known before the floor: given by the
  // user, the chessboard's, or self-calibrated from the scan. A given or
  // self-calibrated one fixes fx (and fy through the lens's fx / fy, 1 without
  // a chessboard), so that the parameter file's fx and hfov never disagree.
  bool focal_from_hfov = false;
  std::string scan_hfov_failure;
  if (user_hfov) {
    r.hfov = *user_hfov;
    focal_from_hfov = true;
  } else if (r.lens) {
    r.hfov = HfovFromFocalLength(r.lens->camera.fx, size.width);
    r.hfov.source = HfovSource::kChessboard;
  } else if (HasClosedScanTurn(dataset)) {
    Say(options, "calibrate: field of view from the scan's closed turn");
    try {
      r.hfov = HfovFromScan(dataset, base, {}, options.progress);
      focal_from_hfov = true;
    } catch (const InputError& e) {
      // The field of view is one output among many: fall back, and say why.
      scan_hfov_failure = e.what();
      Say(options, "calibrate: warning: " + scan_hfov_failure + "; focal length from the floor fit instead");
    }
  }
  if (focal_from_hfov) SetFocalLengthFromHfov(r.hfov.hfov_deg, &base);
  r.focal_source = r.lens && !focal_from_hfov ? "chessboard"
                   : focal_from_hfov         ? std::string("field of view (") + HfovSourceName(r.hfov.source) + ")"
                                             : "floor fit";

  // 3. Base rows (or points).
  std::vector<DistanceSample> samples;
  if (!points.empty()) {
    samples = SamplesFromPoints(points);
  } else {
    r.base_rows = ExtractCalibrationBaseRows(dataset, size.width, size.height, base.camera.cx, options.base_rows,
                                             options.progress);
    for (const BaseRow& b : r.base_rows) {
      if (!b.ok) r.rejected.push_back({b.frame_id, "base_row", b.reason});
    }
    samples = SamplesFromBaseRows(r.base_rows);
  }
  std::vector<DistanceSample> train, test;
  for (const DistanceSample& s : samples) (s.split == "test" ? test : train).push_back(s);

  // 4. Flat floor on the train split: rows out of order, then outliers, rejected.
  FloorFitOptions floor_options;
  floor_options.fit_focal_length = !r.lens && !focal_from_hfov;
  floor_options.fix_heights = options.fix_heights;
  floor_options.height_prior_sigma_m = options.height_prior_sigma_m;
  floor_options.unmodelled_k1_sigma = r.lens ? 0.0 : options.unmodelled_k1_sigma;
  if (points.empty()) {
    for (std::vector<DistanceSample>* part : {&train, &test}) {
      for (const std::string& id : OrderBreakingObservations(ObservationsOf(*part))) {
        r.rejected.push_back({id, "row_order", "its row breaks the order of the other frames' rows (a row must "
                                                "grow as the distance shrinks): a mis-detected edge"});
        DropObservation(*part, id);
      }
    }
  }
  try {
    for (int round = 0; round < 3; ++round) {
      r.floor = FitFloorModel(ObservationsOf(train), base, floor_options, data_file);
      std::vector<double> residuals;
      for (const FloorResidual& res : r.floor.residuals) residuals.push_back(res.residual_px);
      const double limit = std::max(options.outlier_min_px, options.outlier_sigmas * RobustSigma(residuals));
      std::vector<std::string> outliers;
      for (const FloorResidual& res : r.floor.residuals) {
        if (std::abs(res.residual_px) > limit) {
          outliers.push_back(res.id);
          r.rejected.push_back({res.id, "floor_fit", "residual " + FixedDigits(res.residual_px, 2) +
                                                        " px from the flat-floor fit (limit " + FixedDigits(limit, 2) + " px)"});
        }
      }
      if (outliers.empty()) break;
      for (const std::string& id : outliers) DropObservation(train, id);
    }
  } catch (const InputError& e) {
    RethrowWithRejections(e, r.rejected);
  }
  if (r.floor.degenerate) {
    throw InputError(data_file, "flat-floor fit", "degenerate: " + r.floor.degenerate_reason);
  }
  Say(options, "calibrate: flat floor fy " + FixedDigits(r.floor.camera.fy, 2) + " px, horizon down " +
                   FixedDigits(r.floor.down.horizon_row_px, 2) + " up " + FixedDigits(r.floor.up.horizon_row_px, 2) +
                   " px, heights " + FixedDigits(r.floor.down.height_m * 1000, 1) + " / " +
                   FixedDigits(r.floor.up.height_m * 1000, 1) + " mm, RMS " + FixedDigits(r.floor.rms_px, 3) + " px");
  r.samples = train;
  r.samples.insert(r.samples.end(), test.begin(), test.end());

  // 4. Curves and the model comparison.
  ComparisonOptions compare;
  compare.floor = floor_options;
  compare.curve = options.curve;
  compare.centre_column_px = base.camera.cx;
  r.models = FitModels(train, base, compare, data_file);
  r.params = r.models.params;
  const std::vector<DistanceBand> bands = BandsWithEdges(options.band_edges_m);
  r.comparison = CrossValidate(train, base, compare, bands, data_file, options.progress);
  const RuntimeChoice choice = ChooseRuntimeModels(r.comparison, r.models, DownMetresPerPixel(r.params));
  r.runtime_models = choice.per_band;

  // The field of view from the fitted focal length when nothing gave it.
  if (!r.lens && !focal_from_hfov) {
    r.hfov = HfovFromFocalLength(r.params.camera.fx, size.width);
    if (!scan_hfov_failure.empty()) r.hfov.detail += " (the scan could not self-calibrate it: " + scan_hfov_failure + ")";
  }
  r.params.hfov_deg = PinholeHfovDeg(r.params.camera.fx, r.params.width);

  // 6. The parameter file's sections.
  r.predicted_errors_down = PredictRangeErrors(r.floor, r.params, Head::kDown, kErrorDistancesM, r.floor.rms_px);
  r.predicted_errors_up = PredictRangeErrors(r.floor, r.params, Head::kUp, kErrorDistancesM, r.floor.rms_px);
  RangingSection section = BuildRangingSection(r, choice, r.floor.rms_px, train);
  // The flat-floor fit's covariance (and the row noise) carried to the range,
  // for `rovio evaluate` to set beside what it observes.
  for (const auto& [method, predictions] : {std::pair{RangingMethod::kFlatFloorDown, &r.predicted_errors_down},
                                            std::pair{RangingMethod::kFlatFloorUp, &r.predicted_errors_up}}) {
    ErrorTable table;
    for (const RangeErrorPrediction& p : *predictions) {
      if (!(p.total_m > 0.0) || (!table.distance_m.empty() && !(p.distance_m > table.distance_m.back()))) continue;
      table.distance_m.push_back(p.distance_m);
      table.sigma_m.push_back(p.total_m);
    }
    if (!table.distance_m.empty()) section.covariance_error_m[method] = table;
  }
  r.params.sections["ranging"] = RangingSectionToJson(section);
  r.params.sections["source"] = {
      {"kind", "calibration"},
      {"tool", "rovio calibrate"},
      {"dataset", dataset.dir},
      {"dataset_name", dataset.name},
      {"points", options.points_csv.empty() ? Json(nullptr) : Json(options.points_csv)},
      {"lens", r.lens ? "chessboard" : "none"},
      {"focal_length", r.focal_source},
      {"height_prior_sigma_m", options.fix_heights ? Json(nullptr) : Json(options.height_prior_sigma_m)},
      {"hfov", HfovSourceName(r.hfov.source)},
      {"fix_heights", options.fix_heights},
      {"placements_used", train.size()},
      {"frames_rejected", r.rejected.size()},
      {"not_observable",
       "forward_m, lateral_m, yaw_deg, roll_deg: nominal (calibration distances are measured from the camera "
       "centres); the up head's forward_m is the down one's plus the dataset's paired-distance offset"}};
  // What is written must read back: the runtime's own validation.
  RobotParamsFromJson(RobotParamsToJson(r.params), "(calibrated parameters)");
  RangingSectionFromJson(r.params.sections["ranging"], "(calibrated parameters)");

  // 7. The test split, and the truth for a person.
  if (!test.empty()) RangeTestSplit(r, test, compare, section);
  if (dataset.truth_params) r.truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  r.report = BuildReport(r, options);
  return r;
}

void WriteCalibration(const CalibrationResult& result, const std::string& params_path,
                      const std::string& report_dir, const GnuplotOptions& gnuplot) {
  if (!report_dir.empty()) {
    // Render everything first (the figures too), so that a failure leaves nothing half done.
    const ReportDocument document = CalibrationReport(result, gnuplot);
    const std::string json = result.report.dump(2) + "\n";
    std::error_code error;
    std::filesystem::create_directories(report_dir, error);
    if (error) throw InputError(report_dir, "--report", "cannot create the folder: " + error.message());
    WriteFileAtomic((std::filesystem::path(report_dir) / "calibration.json").string(), json);
    WriteReport(document, report_dir);
  }
  SaveRobotParams(params_path, result.params);
}

}  // namespace rovio
