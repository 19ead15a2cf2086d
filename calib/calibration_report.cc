#include "calib/calibration_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/text_format.h"
#include "reports/evaluation_report.h"
#include "reports/plots.h"

namespace rovio {
namespace {

const char* const kDownColor = "#0072B2";
const char* const kDownTestColor = "#56B4E9";
const char* const kUpColor = "#D55E00";
const char* const kUpTestColor = "#E69F00";

std::string Mm(double metres, int digits = 1) { return FixedOrDash(1000.0 * metres, digits); }
std::string In(double metres) { return FixedOrDash(metres / kInchM, 2); }
std::string General(double value) {
  if (!std::isfinite(value)) return "–";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// name = value pairs of a curve's parameters ("a = 12.3, b = -0.0123").
std::string ParameterList(const CurveFit& fit, const std::vector<double>& values) {
  const std::vector<std::string> names = ParameterNames(fit.model);
  std::string s;
  for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
    s += (s.empty() ? "" : ", ") + names[i] + " = " + General(values[i]);
  }
  return s;
}

bool IsUpHeadModel(const std::string& model) {
  return model == "flat_floor_up" || model.rfind("ground_up", 0) == 0;
}

// The runtime's curve of each kind, "ground_down:exp2c", from the parameter file.
std::vector<std::string> RuntimeCurves(const CalibrationResult& r) {
  std::vector<std::string> names;
  const Json& ranging = r.params.sections.contains("ranging") ? r.params.sections.at("ranging") : Json();
  if (!ranging.is_object() || !ranging.contains("curves")) return names;
  for (CurveKind kind : kCurveKinds) {
    const std::string k = CurveKindName(kind);
    if (ranging["curves"].contains(k)) names.push_back(k + ":" + ranging["curves"][k]["model"].get<std::string>());
  }
  return names;
}

// The models the runtime chooses among: the geometric three and its curves.
std::vector<std::string> RuntimeCandidates(const CalibrationResult& r) {
  std::vector<std::string> names = {"flat_floor_down", "flat_floor_up", "stereo_geometric"};
  for (const std::string& c : RuntimeCurves(r)) names.push_back(c);
  return names;
}

std::vector<RangeBand> ComparisonBands(const CalibrationResult& r) {
  std::vector<RangeBand> bands;
  for (const DistanceBand& b : r.comparison.bands) {
    RangeBand band;
    band.label = b.label;
    band.unit = "m";
    band.from_m = b.from_m;
    band.to_m = b.to_m;
    bands.push_back(band);
  }
  return bands;
}

// ---------------------------------------------------------------------------
// The fit.

ReportTable ParametersTable(const CalibrationResult& r) {
  ReportTable t = MakeTable("parameters", "Fitted parameters (the parameter file's camera, heads and field of view)");
  t.columns = {"parameter", "value", "standard error", "unit", "from"};
  const CameraIntrinsics& c = r.params.camera;
  const bool lens = r.lens.has_value();
  const std::string lens_from = lens ? "chessboard (" + std::to_string(r.lens->views.size()) + " views)" : "";
  const bool lens_focal = r.focal_source == "chessboard";
  const double fx_se = lens_focal ? r.lens->standard_errors.fx : r.floor.fy_stderr_px * c.fx / c.fy;
  const double fy_se = lens_focal ? r.lens->standard_errors.fy : r.floor.fy_stderr_px;
  const std::string focal_from = r.focal_source == "floor fit" ? "flat-floor fit (fx / fy kept)"
                                 : r.focal_source == "chessboard" ? lens_from
                                                                  : r.focal_source + ", fx fixed";
  t.rows.push_back({"fx", FixedOrDash(c.fx, 2), FixedOrDash(fx_se, 2), "px", focal_from});
  t.rows.push_back({"fy", FixedOrDash(c.fy, 2), FixedOrDash(fy_se, 2), "px", focal_from});
  t.rows.push_back({"cx", FixedOrDash(c.cx, 2), lens ? FixedOrDash(r.lens->standard_errors.cx, 2) : "–", "px",
                    lens ? lens_from : "image centre (nominal)"});
  t.rows.push_back({"cy", FixedOrDash(c.cy, 2), lens ? FixedOrDash(r.lens->standard_errors.cy, 2) : "–", "px",
                    lens ? lens_from : "image centre (nominal)"});
  const char* const distortion_names[] = {"k1", "k2", "p1", "p2", "k3"};
  for (size_t i = 0; i < c.distortion.size() && i < 5; ++i) {
    const double se = lens && i < r.lens->standard_errors.distortion.size() ? r.lens->standard_errors.distortion[i]
                                                                            : kNaN;
    t.rows.push_back({distortion_names[i], General(c.distortion[i]), General(se), "",
                      lens ? lens_from : "none (no lens model)"});
  }
  for (Head h : {Head::kDown, Head::kUp}) {
    const FloorHeadFit& f = r.floor.head(h);
    const std::string head = HeadName(h);
    t.rows.push_back({head + " pitch", FixedOrDash(f.pitch_deg, 3), FixedOrDash(f.pitch_stderr_deg, 3), "deg", "flat-floor fit"});
    t.rows.push_back({head + " height", Mm(f.height_m, 2), f.height_fixed ? "fixed" : Mm(f.height_stderr_m, 2), "mm",
                      f.height_fixed ? "nominal (--fix-heights)" : "flat-floor fit"});
    t.rows.push_back({head + " horizon row", FixedOrDash(f.horizon_row_px, 2), FixedOrDash(f.horizon_stderr_px, 2), "px",
                      "flat-floor fit (the level ray straight ahead)"});
    t.rows.push_back({head + " forward", Mm(r.params.head(h).forward_m), "–", "mm",
                      h == Head::kDown ? "nominal" : "nominal + the dataset's paired-distance offset"});
  }
  t.rows.push_back({"horizontal field of view", FixedOrDash(r.params.hfov_deg, 2), "–", "deg",
                    std::string(HfovSourceName(r.hfov.source)) + ": " + r.hfov.detail});
  t.rows.push_back({"row noise", FixedOrDash(r.floor.rms_px, 3), "–", "px", "the flat-floor fit's RMS residual"});
  t.note = "Standard errors: ceres::Covariance scaled by the residual variance (flat floor), OpenCV's standard "
           "deviations (chessboard).";
  return t;
}

ReportTable HeadsTable(const CalibrationResult& r) {
  ReportTable t = MakeTable("heads", "The flat-floor fit per head");
  t.columns = {"head", r.base_rows.empty() ? "points" : "frames", "pitch (deg)", "± (deg)", "height (mm)", "± (mm)",
               "horizon row (px)", "± (px)", "RMS residual (px)"};
  for (Head h : {Head::kDown, Head::kUp}) {
    const FloorHeadFit& f = r.floor.head(h);
    t.rows.push_back({HeadName(h), std::to_string(f.observations), FixedOrDash(f.pitch_deg, 3), FixedOrDash(f.pitch_stderr_deg, 3),
                      Mm(f.height_m, 2), f.height_fixed ? "fixed" : Mm(f.height_stderr_m, 2), FixedOrDash(f.horizon_row_px, 2),
                      FixedOrDash(f.horizon_stderr_px, 2), FixedOrDash(f.rms_px, 3)});
  }
  t.note = "Flat-floor fit on the train split: " + std::to_string(r.floor.iterations) + " iterations, overall RMS " +
           FixedOrDash(r.floor.rms_px, 3) + " px" + (r.floor.degenerate ? " (degenerate: " + r.floor.degenerate_reason + ")" : "") +
           ".";
  return t;
}

// What the rows pinned and what the priors supplied (calib/floor_model_fit.h FloorParameterInfo).
ReportTable PinningTable(const CalibrationResult& r) {
  ReportTable t = MakeTable("pinning", "What the rows measured and what the priors supplied (flat-floor fit)");
  t.columns = {"parameter", "value", "± with priors", "± rows alone", "prior ±", "data share", "source"};
  for (const FloorParameterInfo& i : r.floor.parameter_info) {
    const bool angle = i.name.find("pitch") != std::string::npos;
    const bool metres = i.name.find("height") != std::string::npos;
    const auto show = [&](double v) {
      return angle ? FixedOrDash(RadToDeg(v), 3) + " deg" : metres ? Mm(v, 2) + " mm" : FixedOrDash(v, 2) + " px";
    };
    t.rows.push_back({i.name, show(i.value), show(i.stderr_value),
                      std::isfinite(i.stderr_data_only) ? show(i.stderr_data_only) : "not determined",
                      std::isfinite(i.prior_sigma) ? show(i.prior_sigma) : "–",
                      FixedOrDash(100.0 * i.data_share, 0) + " %", i.source});
  }
  t.note = r.floor.priors_used
               ? "Soft priors on the heights (3.5 in / 6.0 in). Data share: the variance with the priors over the "
                 "variance from the rows alone, the part of each parameter's information the rows gave. Rows weighed "
                 "by a noise of " + FixedOrDash(r.floor.row_sigma_px, 3) + " px."
               : "No priors: every parameter comes from the rows.";
  return t;
}

ReportTable CurvesTable(const CalibrationResult& r) {
  ReportTable t = MakeTable("curves", "The second paper's curves (Huber loss), fitted on the train split");
  t.columns = {"curve", "parameters", "standard errors", "RMSE (mm)", "loss scale (mm)", "runtime", "note"};
  const std::vector<std::string> runtime = RuntimeCurves(r);
  for (const RangeModel& m : AllRangeModels()) {
    if (!m.curve) continue;
    const std::string name = m.Name();
    const bool used = std::find(runtime.begin(), runtime.end(), name) != runtime.end();
    const auto failure = r.models.failures.find(name);
    if (failure != r.models.failures.end()) {
      t.rows.push_back({name, "–", "–", "–", "–", "", "not fitted: " + failure->second});
      continue;
    }
    const CurveFit& fit = r.models.curves.at(name);
    t.rows.push_back({name, ParameterList(fit, fit.params), ParameterList(fit, fit.standard_errors), Mm(fit.rmse),
                      Mm(fit.loss_scale), used ? "yes" : "", fit.degenerate ? "degenerate: " + fit.degenerate_reason : ""});
  }
  t.note = "x is the down row, the up row or the row difference v_up - v_down (px), y the distance (m); runtime: the "
           "parameter file's curve of that kind.";
  return t;
}

// Distance against the base row per head: the frames, the fitted flat floor
// and the runtime's ground curves.
ReportFigure BaseRowFigure(const CalibrationResult& r, const GnuplotOptions& options) {
  XyPlot plot;
  plot.title = "Base row against distance, with the fitted models";
  plot.xlabel = "base row v (px from the top)";
  plot.ylabel = "distance from the head's camera (m)";
  plot.x_min = 0.0;
  plot.x_max = r.params.height;
  plot.y_min = 0.0;
  double max_distance = 1.0;
  std::map<std::string, PlotSeries> points;
  for (const DistanceSample& s : r.samples) {
    for (const std::optional<FloorObservation>* o : {&s.down, &s.up}) {
      if (!*o) continue;
      const std::string key = std::string(HeadName((*o)->head)) + (s.split == "test" ? " test" : " train");
      points[key].x.push_back((*o)->row_px);
      points[key].y.push_back((*o)->distance_m);
      max_distance = std::max(max_distance, (*o)->distance_m);
    }
  }
  max_distance = std::ceil(max_distance * 1.05 / 0.5) * 0.5;
  plot.y_max = max_distance;
  const std::map<std::string, const char*> colors = {{"down train", kDownColor},
                                                     {"down test", kDownTestColor},
                                                     {"up train", kUpColor},
                                                     {"up test", kUpTestColor}};
  for (const auto& [key, color] : colors) {
    if (!points.count(key)) continue;
    PlotSeries series = points.at(key);
    series.title = key + " frames";
    series.style = "points";
    series.color = color;
    plot.series.push_back(series);
  }
  for (Head head : {Head::kDown, Head::kUp}) {
    PlotSeries line{std::string(HeadName(head)) + " flat floor (fitted)", {}, {}, "lines",
                    head == Head::kDown ? kDownColor : kUpColor};
    for (double d = 0.08; d <= max_distance + 1e-9; d += 0.005) {
      const double v = FloorRowAheadPx(r.params, head, d);
      if (!std::isfinite(v) || v < 0.0 || v > r.params.height) continue;
      line.x.push_back(v);
      line.y.push_back(d);
    }
    plot.series.push_back(line);
  }
  const Json& curves = r.params.sections.at("ranging").at("curves");
  for (const std::string& name : RuntimeCurves(r)) {
    const std::string kind = name.substr(0, name.find(':'));
    if (kind == "stereo" || !r.models.curves.count(name)) continue;  // its x is a row difference
    const CurveFit& fit = r.models.curves.at(name);
    PlotSeries curve{name + " (runtime curve)", {}, {}, "lines", kind == "ground_down" ? "#009E73" : "#CC79A7"};
    const double lo = curves[kind]["valid_px"][0], hi = curves[kind]["valid_px"][1];
    for (double v = lo; v <= hi + 1e-9; v += 1.0) {
      curve.x.push_back(v);
      curve.y.push_back(EvaluateFit(fit.model, fit.params, v));
    }
    plot.series.push_back(curve);
  }
  ReportFigure figure;
  figure.id = "base_rows";
  figure.caption = "Distance against the base row per head: the frames (train and test), the fitted flat-floor model "
                   "and the runtime's ground curves";
  figure.good = "every frame on its head's flat-floor line; the curves on the line over their rows";
  figure.svg = XyPlotSvg(plot, figure.id, options);
  return figure;
}

ReportSection FitSection(const CalibrationResult& r, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("fit", "Fitted parameters");
  s.paragraphs.push_back(
      "The first paper's equation 1 for a pitched, distorting camera, fitted by Ceres to the base rows of the train "
      "split: " +
      std::string(r.lens ? "the lens from the chessboard frames, the heads' pitches" : "the focal length, the heads' pitches") +
      (r.floor.down.height_fixed ? " (heights held at 3.5 in / 6.0 in)." : " and heights."));
  s.tables.push_back(ParametersTable(r));
  s.tables.push_back(HeadsTable(r));
  s.tables.push_back(PinningTable(r));
  s.tables.push_back(CurvesTable(r));
  s.figures.push_back(BaseRowFigure(r, gnuplot));
  return s;
}

// ---------------------------------------------------------------------------
// Frames.

ReportSection FramesSection(const CalibrationResult& r) {
  ReportSection s = MakeSection("frames", "Frames used and rejected");
  int train = 0, test = 0;
  for (const DistanceSample& x : r.samples) (x.split == "test" ? test : train) += (x.down ? 1 : 0) + (x.up ? 1 : 0);
  const std::string unit = r.base_rows.empty() ? " points" : " frames";
  s.paragraphs.push_back(std::to_string(train) + unit + " used for the fit (train split), " + std::to_string(test) +
                         unit + " held out (test split), " + std::to_string(r.rejected.size()) + " rejected.");
  ReportTable t = MakeTable("rejected_frames", "Rejected frames and why");
  t.columns = {"frame", "stage", "reason"};
  for (const RejectedFrame& f : r.rejected) t.rows.push_back({f.id, f.stage, f.reason});
  t.note = "base_row: no clean base edge in the frame; row_order: its row breaks the order of the others' rows; "
           "floor_fit: too far off the flat-floor fit.";
  s.tables.push_back(t);
  return s;
}

// ---------------------------------------------------------------------------
// The model comparison.

std::string Choice(const CalibrationResult& r, size_t band, const std::string& model) {
  std::vector<std::string> parts;
  if (band < r.comparison.best.size() && r.comparison.best[band] == model) parts.push_back("best CV");
  if (band < r.runtime_models.size() && r.runtime_models[band] == model) parts.push_back("runtime");
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

std::vector<std::string> ScoreRow(const std::string& band, const std::string& model, const BandScore& score) {
  return {band, model, std::to_string(score.count), std::to_string(score.missing), Mm(score.stats.bias),
          Mm(score.stats.median_abs), Mm(score.stats.rmse), Mm(score.stats.p95_abs), Mm(score.stats.max_abs)};
}

ReportSection ModelsSection(const CalibrationResult& r, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("models", "Model comparison (cross-validated)");
  s.paragraphs.push_back("Leave-one-distance-out on the train split (" + std::to_string(r.comparison.folds) +
                         " folds, " + std::to_string(r.comparison.failed_folds) +
                         " without a flat-floor refit): every model is fitted on the other placements and predicts "
                         "the one left out. Runtime: the model the parameter file's ranging.bands uses there (chosen "
                         "with the neighbouring bands pooled, errors in pixels).");
  ReportTable t = MakeTable("cross_validation", "Cross-validated range error per band and model (mm)");
  t.columns = {"band", "model", "n", "missing", "bias", "median |e|", "RMSE", "p95 |e|", "max |e|", "choice"};
  for (size_t b = 0; b < r.comparison.bands.size(); ++b) {
    for (const RangeModel& m : AllRangeModels()) {
      const auto it = r.comparison.scores[b].find(m.Name());
      if (it == r.comparison.scores[b].end()) continue;
      std::vector<std::string> row = ScoreRow(r.comparison.bands[b].label, m.Name(), it->second);
      row.push_back(Choice(r, b, m.Name()));
      t.rows.push_back(row);
    }
  }
  t.note = "Errors: predicted - true distance, from the model's camera; bias is their mean.";
  s.tables.push_back(t);
  const std::vector<std::string> candidates = RuntimeCandidates(r);
  std::vector<RangeSample> samples;
  for (const RangeSample& x : RangeSamplesOf(r, r.comparison.predictions)) {
    if (std::find(candidates.begin(), candidates.end(), x.method) != candidates.end()) samples.push_back(x);
  }
  s.figures.push_back(RangeErrorFigure(samples, candidates, "cv_range_error",
                                       "Cross-validated |range error| against distance, per runtime candidate model",
                                       gnuplot));
  ReportFigure predicted = PredictedErrorFigure(RangeStatsByBand(samples, ComparisonBands(r)), "predicted_error", gnuplot);
  predicted.caption = "Each model's cross-validated RMSE per comparison band against what the fit's row noise predicts";
  s.figures.push_back(predicted);
  return s;
}

// ---------------------------------------------------------------------------
// The test split against the papers.

SummaryLine PaperBandLine(const CalibrationResult& r, size_t b) {
  const PaperBand& band = r.paper_bands[b];
  const std::string paper = "paper " + band.paper_text + ", target < " + FixedOrDash(band.target_in, 0) + " in";
  const BandScore* score = nullptr;
  if (b < r.test_scores.size() && r.test_scores[b].count("runtime")) score = &r.test_scores[b].at("runtime");
  if (!score || score->count == 0) {
    return {"test", ReportStatus::kNotMeasurable, "test split " + band.label + ": no test placement (" + paper + ")"};
  }
  const bool good = score->max_abs_m < band.target_in * kInchM;
  return {"test", good ? ReportStatus::kPass : ReportStatus::kWarn,
          "test split " + band.label + ": max error " + In(score->max_abs_m) + " in, RMSE " + In(score->rms_m) +
              " in over " + std::to_string(score->count) + " placements (" + paper + ")"};
}

ReportSection TestSection(const CalibrationResult& r, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("test", "Test split against the papers");
  s.paragraphs.push_back(
      "The held-out placements ranged as the runtime would (every method from the down camera, curves only within "
      "their rows, then the parameter file's band choice: \"runtime\"), and by each model alone. A distance is \"at N "
      "ft\" when it rounds to N feet. The first paper's calibrations: 1-2 in under 2 ft, 3-4 in at 3-4 ft, about a "
      "foot at 6 ft.");
  ReportTable t = MakeTable("test_split", "Test-split range error per paper band (in)");
  t.columns = {"band", "model", "placements", "missing", "median |e|", "RMSE", "max |e|", "paper", "target",
               "max below target"};
  std::vector<std::string> models = RuntimeCandidates(r);
  models.push_back("runtime");
  for (size_t b = 0; b < r.paper_bands.size() && b < r.test_scores.size(); ++b) {
    const PaperBand& band = r.paper_bands[b];
    for (const std::string& model : models) {
      const auto it = r.test_scores[b].find(model);
      if (it == r.test_scores[b].end()) continue;
      const BandScore& score = it->second;
      t.rows.push_back({band.label, model, std::to_string(score.count), std::to_string(score.missing),
                        In(score.stats.median_abs), In(score.stats.rmse), In(score.stats.max_abs), band.paper_text,
                        "< " + FixedOrDash(band.target_in, 0) + " in",
                        score.count == 0 ? "–" : score.max_abs_m < band.target_in * kInchM ? "yes" : "no"});
    }
  }
  s.tables.push_back(t);
  ReportTable placements = MakeTable("test_runtime", "Each test placement ranged as the runtime would");
  placements.columns = {"placement", "distance (m)", "method", "range (m)", "error (in)"};
  for (const RuntimeTestRange& x : r.test_runtime) {
    placements.rows.push_back({std::to_string(x.group), FixedOrDash(x.distance_m, 3), x.method.empty() ? "none" : x.method,
                               FixedOrDash(x.range_m, 4), In(x.error_m)});
  }
  s.tables.push_back(placements);
  std::vector<RangeSample> samples = RangeSamplesOf(r, r.test_predictions);
  for (const RuntimeTestRange& x : r.test_runtime) {
    RangeSample sample;
    sample.method = "runtime";
    sample.source = "calibration";
    sample.id = std::to_string(x.group);
    sample.truth_m = x.distance_m;
    sample.range_m = x.range_m;
    samples.push_back(sample);
  }
  // The runtime first: it takes the palette's first, strongest colour.
  std::vector<std::string> figure_models = {"runtime"};
  figure_models.insert(figure_models.end(), models.begin(), models.end() - 1);
  s.figures.push_back(RangeErrorFigure(samples, figure_models, "test_range_error",
                                       "Test-split |range error| against distance, per model and as the runtime ranges",
                                       gnuplot));
  return s;
}

// ---------------------------------------------------------------------------
// The truth.

ReportSection TruthSection(const CalibrationResult& r, SummaryLine* line) {
  ReportSection s = MakeSection("truth", "Against the synthetic truth");
  const RobotParams& t = *r.truth;
  s.paragraphs.push_back("The synthetic dataset's robot_truth.params.json, compared for a person; the fit never reads it.");
  ReportTable table = MakeTable("truth", "Fitted against true values");
  table.columns = {"quantity", "fitted", "truth", "error"};
  const double fy_error = 100.0 * (r.params.camera.fy / t.camera.fy - 1.0);
  table.rows.push_back({"fy (px)", FixedOrDash(r.params.camera.fy, 2), FixedOrDash(t.camera.fy, 2), FixedOrDash(fy_error, 3) + " %"});
  table.rows.push_back({"fx (px)", FixedOrDash(r.params.camera.fx, 2), FixedOrDash(t.camera.fx, 2),
                        FixedOrDash(100.0 * (r.params.camera.fx / t.camera.fx - 1.0), 3) + " %"});
  table.rows.push_back({"hfov (deg)", FixedOrDash(r.params.hfov_deg, 2), FixedOrDash(t.hfov_deg, 2), FixedOrDash(r.params.hfov_deg - t.hfov_deg, 2)});
  std::string horizons, heights;
  for (Head h : {Head::kDown, Head::kUp}) {
    const std::string head = HeadName(h);
    const double horizon = HorizonRowPx(r.params, h), true_horizon = HorizonRowPx(t, h);
    table.rows.push_back({head + " height (mm)", Mm(r.params.head(h).height_m), Mm(t.head(h).height_m),
                          FixedOrDash(1000.0 * (r.params.head(h).height_m - t.head(h).height_m), 2)});
    table.rows.push_back({head + " pitch (deg)", FixedOrDash(r.params.head(h).pitch_deg, 3), FixedOrDash(t.head(h).pitch_deg, 3),
                          FixedOrDash(r.params.head(h).pitch_deg - t.head(h).pitch_deg, 3)});
    table.rows.push_back({head + " horizon row (px)", FixedOrDash(horizon, 2), FixedOrDash(true_horizon, 2), FixedOrDash(horizon - true_horizon, 2)});
    horizons += (horizons.empty() ? "" : " / ") + FixedOrDash(horizon - true_horizon, 2);
    heights += (heights.empty() ? "" : " / ") + FixedOrDash(1000.0 * (r.params.head(h).height_m - t.head(h).height_m), 2);
  }
  s.tables.push_back(table);
  *line = {"truth", ReportStatus::kInfo,
           "against the truth: fy " + FixedOrDash(fy_error, 2) + " %, horizon down / up " + horizons + " px, height " +
               heights + " mm"};
  return s;
}

}  // namespace

std::vector<RangeSample> RangeSamplesOf(const CalibrationResult& r, const std::vector<RangePrediction>& predictions) {
  const double up_ahead = r.params.up.forward_m - r.params.down.forward_m;
  std::vector<RangeSample> samples;
  for (const RangePrediction& p : predictions) {
    const double shift = IsUpHeadModel(p.model) ? up_ahead : 0.0;
    RangeSample s;
    s.method = p.model;
    s.source = "calibration";
    s.id = p.id;
    s.truth_m = p.distance_m + shift;
    s.range_m = p.predicted_m + shift;
    s.predicted_sigma_m = PixelNoiseSigmaM(r, p.model, s.truth_m, r.floor.rms_px);
    samples.push_back(s);
  }
  return samples;
}

ReportDocument CalibrationReport(const CalibrationResult& r, const GnuplotOptions& gnuplot) {
  ReportDocument doc;
  doc.title = "Rovio Workbench calibration: " + r.params.robot;
  doc.facts = {"dataset: " + r.dataset_dir,
               std::string("lens: ") + (r.lens ? "chessboard, " + std::to_string(r.lens->views.size()) +
                                                    " views, RMS reprojection " + FixedOrDash(r.lens->rms_px, 3) + " px"
                                               : "none (focal length from the floor fit)"),
               std::string("heights: ") + (r.floor.down.height_fixed ? "fixed at 3.5 in / 6.0 in" : "fitted"),
               "tool: rovio calibrate (every number also in calibration.json)"};
  ReportSection fit = FitSection(r, gnuplot);
  doc.summary.push_back({"fit", ReportStatus::kInfo,
                         "fy " + FixedOrDash(r.params.camera.fy, 2) + " px, pitches " + FixedOrDash(r.floor.down.pitch_deg, 2) + " / " +
                             FixedOrDash(r.floor.up.pitch_deg, 2) + " deg, heights " + Mm(r.floor.down.height_m) + " / " +
                             Mm(r.floor.up.height_m) + " mm, RMS residual " + FixedOrDash(r.floor.rms_px, 3) + " px"});
  doc.sections.push_back(std::move(fit));

  doc.summary.push_back({"frames", ReportStatus::kInfo,
                         std::to_string(r.rejected.size()) + " frames rejected (reasons in the table)"});
  doc.sections.push_back(FramesSection(r));
  doc.sections.push_back(ModelsSection(r, gnuplot));

  ReportSection test = TestSection(r, gnuplot);
  ReportStatus worst = ReportStatus::kPass;
  bool any = false;
  for (size_t b = 0; b < r.paper_bands.size(); ++b) {
    const SummaryLine line = PaperBandLine(r, b);
    doc.summary.push_back(line);
    if (line.status == ReportStatus::kNotMeasurable) continue;
    any = true;
    if (line.status == ReportStatus::kWarn) worst = ReportStatus::kWarn;
  }
  test.status = any ? worst : ReportStatus::kInfo;
  doc.sections.push_back(std::move(test));

  if (r.truth) {
    SummaryLine line;
    doc.sections.push_back(TruthSection(r, &line));
    doc.summary.push_back(line);
  }
  return doc;
}

}  // namespace rovio
