#include "eval/evaluation.h"
#include "eval/magnification_error.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/base_row_extraction.h"
#include "core/camera_model.h"
#include "core/color_table.h"
#include "core/error.h"
#include "core/map_output.h"
#include "core/ranging.h"
#include "core/scan_set.h"
#include "core/segments.h"
#include "core/step_perception.h"
#include "eval/map_result_comparison.h"

namespace rovio {
namespace {

void Say(const EvaluationOptions& options, const std::string& line) {
  if (options.progress) options.progress(line);
}

bool Requested(const EvaluationOptions& options, const std::string& section) {
  return std::find(options.sections.begin(), options.sections.end(), section) != options.sections.end();
}

bool InSplit(const Frame& frame, const EvaluationOptions& options) {
  return options.split.empty() || frame.split.value_or("") == options.split;
}

SectionState NotMeasurable(const std::string& reason) { return {true, false, reason}; }
SectionState Measurable() { return {true, true, ""}; }

// Angle in [-180, 180] degrees.
double WrapDeg(double deg) { return std::remainder(deg, 360.0); }

// The image of a frame, checked against the parameter file's size.
cv::Mat LoadImageOfSize(const Dataset& dataset, const Frame& frame, const RobotParams& params,
                        const std::string& params_file) {
  const std::string path = dataset.PathOf(frame.image);
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame.id + ")");
  if (image.cols != params.width || image.rows != params.height) {
    throw InputError(params_file, "width",
                     "the parameter file is for " + std::to_string(params.width) + "x" + std::to_string(params.height) +
                         " images but frame " + frame.id + " (" + path + ") is " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows));
  }
  return image;
}

// ---------------------------------------------------------------------------
// Ranging.

// What the calibration predicted for `method` at `distance_m`: its
// covariance table when the file has one (the flat-floor fits), else its
// expected_error_m table, else the pixel-noise sigma the ranger gives (NaN
// when none).
double PredictedSigma(const RangingSection& section, RangingMethod method, double distance_m, double pixel_sigma_m) {
  if (const ErrorTable* table = section.CovarianceError(method)) return table->SigmaM(distance_m);
  if (const ErrorTable* table = section.ExpectedError(method)) return table->SigmaM(distance_m);
  return pixel_sigma_m;
}

// The calibration frames: each placement ranged by every method from its base
// rows, as `rovio calibrate` ranges its test split.
void RangeCalibrationFrames(const Dataset& dataset, const RobotParams& params, const RangingSection& section,
                            RangingEvaluation& out, InputsEvaluation& inputs, const EvaluationOptions& options) {
  std::vector<const Frame*> frames;
  for (const Frame* f : dataset.FramesOfSet("calibration")) {
    if (f->head && f->distance_m && InSplit(*f, options)) frames.push_back(f);
  }
  out.calibration_frames = static_cast<int>(frames.size());
  if (frames.empty()) return;
  Say(options, "evaluate: ranging " + std::to_string(frames.size()) + " calibration frames");
  const BaseRowOptions base_options = MapperBaseRowOptions();  // as the mapper and calibrate
  const std::vector<BaseRow> rows =
      ExtractCalibrationBaseRows(dataset, params.width, params.height, params.camera.cx, base_options);
  struct Placement {
    double down_row = kNaN, up_row = kNaN, down_m = kNaN, up_m = kNaN;
    std::string id;
  };
  std::map<int, Placement> placements;
  for (const BaseRow& row : rows) {
    if (!options.split.empty() && row.split != options.split) continue;
    if (!row.ok) {
      inputs.rejected.push_back({row.frame_id, "ranging", row.reason});
      continue;
    }
    ++out.calibration_used;
    Placement& p = placements[row.step];
    if (row.head == Head::kDown) {
      p.down_row = row.row_px;
      p.down_m = row.distance_m;
    } else {
      p.up_row = row.row_px;
      p.up_m = row.distance_m;
    }
    p.id += (p.id.empty() ? "" : "+") + row.frame_id;
  }
  const double up_ahead_m = params.up.forward_m - params.down.forward_m;
  for (const auto& [step, p] : placements) {
    const double truth = std::isfinite(p.down_m) ? p.down_m : p.up_m + up_ahead_m;
    const std::map<RangingMethod, double> ranges =
        PlacementRanges(params, section, params.camera.cx, p.down_row, p.up_row);
    for (const auto& [method, range] : ranges) {
      out.samples.push_back({RangingMethodName(method), "calibration", p.id, truth, range,
                             PredictedSigma(section, method, truth, kNaN)});
    }
    if (!section.bands.empty()) {
      const BandChoice choice = ChooseByBand(section, ranges);
      const double sigma = choice.band_method ? section.BandAt(choice.reference_m)->expected_error_m : kNaN;
      out.samples.push_back({"bands", "calibration", p.id, truth, choice.range_m, sigma});
    }
  }
}

// Camera centres in the robot frame (x, y), from the truth's geometry when the
// dataset has it: column truth is measured from the true camera centres.
struct CameraCentres {
  Eigen::Vector2d down, up;
};
CameraCentres CentresOf(const RobotParams& params) {
  return {CameraToRobot(params.down).translation().head<2>(), CameraToRobot(params.up).translation().head<2>()};
}

// The up column whose bearing is nearest `bearing_rad` (bearings fall with u).
int NearestBearingColumn(const std::vector<double>& bearings, double bearing_rad) {
  int best = -1;
  double best_d = 1e9;
  for (int u = 0; u < static_cast<int>(bearings.size()); ++u) {
    const double d = std::abs(bearings[u] - bearing_rad);
    if (std::isfinite(d) && d < best_d) best_d = d, best = u;
  }
  return best_d < 0.01 ? best : -1;
}

// Scan frames with column truth: every column of both heads ranged by every
// method exactly as the mapper ranges it (its obstacle finder, its rangers).
void RangeScanColumns(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                      const RangingSection& section, const std::optional<RobotParams>& truth_params,
                      RangingEvaluation& out, InputsEvaluation& inputs, const EvaluationOptions& options) {
  std::vector<ScanStation> stations;
  try {
    stations = GroupScan(dataset, {Head::kDown, Head::kUp});
  } catch (const InputError&) {
    return;  // no complete scan: nothing to range here (the rotation section says why)
  }
  MapperOptions geometric = options.mapper;
  geometric.models = RangeModels::kGeometric;
  geometric.fusion = FusionRule::kPaper;  // all three geometric methods
  const StepPerception perception(params, params_file, geometric);
  const ColumnRanger& ranger = perception.ranger();
  const CameraCentres truth_centres = CentresOf(truth_params ? *truth_params : params);
  std::vector<RangingMethod> curves;
  for (CurveKind kind : kCurveKinds) {
    if (section.HasCurve(kind)) curves.push_back(MethodOfCurve(kind));
  }
  int steps_done = 0;
  for (const ScanStation& station : stations) {
    for (const ScanStep& step : station.steps) {
      if (!step.down->truth_columns || !step.up->truth_columns) {
        inputs.rejected.push_back({step.down->id, "ranging", "scan step without column truth"});
        continue;
      }
      const cv::Mat down = LoadImageOfSize(dataset, *step.down, params, params_file);
      const cv::Mat up = LoadImageOfSize(dataset, *step.up, params, params_file);
      const ColumnTruth truth_down = LoadColumnTruth(dataset.PathOf(*step.down->truth_columns));
      const ColumnTruth truth_up = LoadColumnTruth(dataset.PathOf(*step.up->truth_columns));
      const StepPerception::Observation o = perception.Observe(down, up);
      std::vector<ColumnRanges> columns = o.columns;
      for (RangingMethod method : curves) {
        const bool stereo = method == RangingMethod::kStereoCurve;
        columns.push_back(ranger.Range(method, stereo ? o.stereo_down_rows_px : o.down_rows_px,
                                       stereo ? o.stereo_up_rows_px : o.up_rows_px));
      }
      // True range of each head's column from the down camera.
      const auto truth_from_down = [&](bool up_head, int u) {
        const ColumnTruth& t = up_head ? truth_up : truth_down;
        if (u < 0 || u >= static_cast<int>(t.range_m.size()) || !std::isfinite(t.range_m[u])) return kNaN;
        const double b = DegToRad(t.bearing_deg[u]);
        const Eigen::Vector2d centre = up_head ? truth_centres.up : truth_centres.down;
        const Eigen::Vector2d p = centre + t.range_m[u] * Eigen::Vector2d(std::cos(b), std::sin(b));
        return (p - truth_centres.down).norm();
      };
      const std::string id = step.down->id;
      for (const ColumnRanges& c : columns) {
        const bool up_head = c.method == RangingMethod::kFlatFloorUp || c.method == RangingMethod::kGroundUp;
        for (int u = 0; u < static_cast<int>(c.range_m.size()); ++u) {
          const double truth = truth_from_down(up_head, u);
          if (!std::isfinite(truth)) continue;
          const double sigma = c.sigma_m.empty() ? kNaN : c.sigma_m[u];
          out.samples.push_back({RangingMethodName(c.method), "scan", id, truth, c.range_m[u],
                                 PredictedSigma(section, c.method, truth, sigma)});
        }
      }
      if (!section.bands.empty()) {
        // Per down column, the band choice among every method's range at that
        // bearing (up-head methods at their column of the nearest bearing).
        for (int u = 0; u < params.width; ++u) {
          const double truth = truth_from_down(false, u);
          if (!std::isfinite(truth)) continue;
          std::map<RangingMethod, double> candidates;
          for (const ColumnRanges& c : columns) {
            const bool up_head = c.method == RangingMethod::kFlatFloorUp || c.method == RangingMethod::kGroundUp;
            const int column = up_head ? NearestBearingColumn(c.bearing_rad, columns.front().bearing_rad[u]) : u;
            candidates[c.method] = column >= 0 ? c.range_m[column] : kNaN;
          }
          const BandChoice choice = ChooseByBand(section, candidates);
          const RangingBand* band = std::isfinite(choice.reference_m) ? section.BandAt(choice.reference_m) : nullptr;
          out.samples.push_back({"bands", "scan", id, truth, choice.range_m,
                                 band && choice.band_method ? band->expected_error_m : kNaN});
        }
      }
      ++out.scan_frames;
      if (++steps_done % 12 == 0) Say(options, "evaluate: ranged " + std::to_string(steps_done) + " scan steps");
    }
  }
}

RangingEvaluation EvaluateRanging(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                                  const std::optional<RobotParams>& truth_params, InputsEvaluation& inputs,
                                  const EvaluationOptions& options) {
  RangingEvaluation out;
  const RangingSection section = LoadRangingSection(params, params_file);
  RangeCalibrationFrames(dataset, params, section, out, inputs, options);
  RangeScanColumns(dataset, params, params_file, section, truth_params, out, inputs, options);
  if (!ForwardPairs(dataset).empty()) {
    // Ranging by magnification on the forward pairs, against the world (eval/magnification_error.h).
    Say(options, "evaluate: ranging the forward pairs by magnification");
    const MagnificationTruthResult m =
        MagnificationAgainstTruth(dataset, params, params_file, truth_params, {}, kNaN, options.threads);
    out.forward_pairs = m.pairs;
    out.forward_points = m.points;
    out.forward_without_truth = m.without_truth;
    if (!m.not_measurable.empty()) inputs.rejected.push_back({"forward", "ranging", m.not_measurable});
    out.samples.insert(out.samples.end(), m.samples.begin(), m.samples.end());
  }
  if (out.samples.empty()) {
    out.state = NotMeasurable(out.calibration_frames > 0
                                  ? "no calibration frame's base row was found"
                                  : "the dataset has no calibration frames with a measured distance_m and no scan "
                                    "frames with column truth");
    return out;
  }
  out.state = Measurable();
  // Methods in a fixed order: the geometric ones, the curves, the bands.
  const std::vector<std::string> order = {"flat_floor_down", "flat_floor_up", "stereo_geometric", "ground_down",
                                          "ground_up", "stereo", "bands", "magnification"};
  std::vector<RangeSample> sorted;
  for (const std::string& m : order) {
    bool any = false;
    for (const RangeSample& s : out.samples) {
      if (s.method == m) sorted.push_back(s), any = true;
    }
    if (any) out.methods.push_back(m);
  }
  out.samples = std::move(sorted);
  for (const std::string source : {"calibration", "scan", "forward"}) {
    std::vector<RangeSample> of_source;
    for (const RangeSample& s : out.samples) {
      if (s.source == source) of_source.push_back(s);
    }
    if (of_source.empty()) continue;
    out.sources.push_back(source);
    out.foot_bands[source] = RangeStatsByBand(of_source, PaperFootBands());
    out.metric_bands[source] = RangeStatsByBand(of_source, MetricBands());
  }
  std::ostringstream source;
  if (!section.covariance_error_m.empty()) {
    source << "the calibration's covariance carried to the range (covariance_error_m) for the flat-floor methods; ";
  }
  if (!section.expected_error_m.empty()) {
    source << "the parameter file's expected_error_m tables (cross-validated) for the others; ";
  }
  source << "where neither, the pixel-noise model (row noise " << section.row_noise_px << " px x |d range / d row|)";
  if (out.forward_pairs > 0) source << "; magnification: its per-point model (0.5 px keypoints through the expansion)";
  out.predicted_source = source.str();
  inputs.used_per_section["ranging"] = out.calibration_used + 2 * out.scan_frames + 2 * out.forward_pairs;
  return out;
}

// ---------------------------------------------------------------------------
// Rotation and map.

MapperOptions MapperOptionsFor(const std::string& method, const MapperOptions& base) {
  MapperOptions o = base;
  o.progress = {};
  if (method == "commanded") {
    o.commanded_rotation = true;
    return o;
  }
  o.commanded_rotation = false;
  o.rotation.method = method == "sift"    ? RotationMethod::kSift
                      : method == "akaze" ? RotationMethod::kAkaze
                      : method == "phase" ? RotationMethod::kPhase
                      : method == "surf"  ? RotationMethod::kSurf
                                          : RotationMethod::kOrb;
  return o;
}

std::string MethodNameOf(const MapperOptions& o) {
  return o.commanded_rotation ? "commanded" : RotationMethodName(o.rotation.method);
}

// The mapper run once per method; after the first, the others share the
// threads. Each run is independent, so the results do not depend on the
// thread count.
std::vector<std::optional<MapResult>> MapWithEachEstimator(const Dataset& dataset, const RobotParams& params,
                                                           const std::string& params_file,
                                                           const std::vector<std::string>& methods,
                                                           const std::string& default_method,
                                                           const EvaluationOptions& options) {
  std::vector<std::optional<MapResult>> results(methods.size());
  // The runs differ only in their turns: the first decodes and perceives, the
  // others reuse its images and observations.
  ScanPerceptionCache cache;
  // The default method's run first and alone (its stage timings are
  // reported), or the first method's when the default is not among them.
  const auto found = std::find(methods.begin(), methods.end(), default_method);
  const size_t first = found != methods.end() ? static_cast<size_t>(found - methods.begin()) : 0;
  std::vector<size_t> rest;
  for (size_t i = 0; i < methods.size(); ++i) {
    if (i != first) rest.push_back(i);
  }
  if (!methods.empty()) {
    Say(options, "evaluate: mapping the scans with rotation " + methods[first]);
    results[first] = MapScan(dataset, params, params_file, MapperOptionsFor(methods[first], options.mapper), &cache);
  }
  const int threads = std::max(1, std::min<int>(options.threads > 0 ? options.threads
                                                                   : static_cast<int>(std::thread::hardware_concurrency()),
                                                static_cast<int>(rest.size())));
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::exception_ptr failure;
  const auto work = [&] {
    for (size_t k = next++; k < rest.size(); k = next++) {
      const size_t i = rest[k];
      try {
        {
          const std::lock_guard<std::mutex> lock(mutex);
          Say(options, "evaluate: mapping the scans with rotation " + methods[i]);
        }
        MapResult result =
            MapScan(dataset, params, params_file, MapperOptionsFor(methods[i], options.mapper), &cache);
        const std::lock_guard<std::mutex> lock(mutex);
        results[i] = std::move(result);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return results;
}

// Per step, the turn the estimator gave the loop correction against the true
// turn from this step's pose to the next one's (the closing pair: last to first).
std::vector<TurnStep> TurnStepsOf(const MapResult& result, const std::string& method) {
  std::vector<TurnStep> steps;
  for (size_t i = 0; i < result.steps.size(); ++i) {
    const StepResult& s = result.steps[i];
    // The next step of the same station (the station's first for the last).
    size_t next = i + 1;
    if (next >= result.steps.size() || result.steps[next].station != s.station) {
      next = i;
      while (next > 0 && result.steps[next - 1].station == s.station) --next;
    }
    TurnStep t;
    t.station = s.station;
    t.step = s.step;
    t.source = s.rotation_source;
    t.measured_deg = RadToDeg(s.turn_used_rad);
    if (s.truth && result.steps[next].truth) t.true_deg = WrapDeg(result.steps[next].truth->yaw_deg - s.truth->yaw_deg);
    t.fallback = method != "commanded" && s.rotation_source.rfind("vision down " + method, 0) != 0;
    steps.push_back(t);
  }
  return steps;
}

// Heading errors after the loop correction, relative to each station's first step.
ErrorStats CorrectedHeadingErrors(const MapResult& result) {
  std::vector<double> errors;
  const StepResult* first = nullptr;
  for (const StepResult& s : result.steps) {
    if (!first || first->station != s.station) first = &s;
    if (!s.truth || !first->truth) continue;
    const double estimated = RadToDeg(s.pose.yaw_rad - first->pose.yaw_rad);
    const double truth = s.truth->yaw_deg - first->truth->yaw_deg;
    errors.push_back(WrapDeg(estimated - truth));
  }
  return ComputeErrorStats(errors);
}

std::string MapperSettings(const MapperOptions& o) {
  std::ostringstream s;
  s << "rotation " << MethodNameOf(o) << ", cell " << o.cell_m << " m, max range " << o.max_range_m << " m, "
    << (o.scan_matching ? "scan matching" : "no scan matching");
  return s.str();
}

// Fills the cells holding `centres` on a DrawMap picture (its layout: k
// pixels per cell, the top row the grid's max y), in `colour` (BGR).
void MarkCells(cv::Mat& picture, const GridGeometry& g, int k, const std::vector<Eigen::Vector2d>& centres,
               const cv::Scalar& colour) {
  for (const Eigen::Vector2d& centre : centres) {
    const cv::Point cell = g.CellOf(centre);
    if (!g.Contains(cell)) continue;
    cv::rectangle(picture, cv::Rect(cell.x * k, (g.rows - 1 - cell.y) * k, k, k), colour, cv::FILLED);
  }
}

// Draws the planning pairs' paths on a DrawMap picture (layout as MarkCells):
// A* orange (wide), the cell planner dark blue (thin, on top), each pair's
// number at its start, a red cross where a path comes within the robot radius
// of a true footprint.
void DrawPlans(cv::Mat& picture, const GridGeometry& g, int k, const PlannerComparison& planning) {
  if (picture.empty() || planning.pairs.empty()) return;
  const auto to_pixel = [&](const Eigen::Vector2d& xy) {
    return cv::Point(static_cast<int>(std::lround((xy.x() - g.origin_x_m) / g.cell_m * k)),
                     static_cast<int>(std::lround((g.origin_y_m + g.rows * g.cell_m - xy.y()) / g.cell_m * k)));
  };
  const cv::Scalar astar(0, 140, 255), cells(150, 60, 0), collision(0, 0, 230);
  for (const PlannedPair& p : planning.pairs) {
    for (const PlannerRun& r : p.runs) {
      if (!r.plan.ok()) continue;
      std::vector<cv::Point> line;
      for (const Eigen::Vector2d& w : r.plan.waypoints) line.push_back(to_pixel(w));
      const bool is_astar = r.planner == "astar";
      cv::polylines(picture, line, false, is_astar ? astar : cells, is_astar ? 4 : 1, cv::LINE_AA);
    }
  }
  for (size_t i = 0; i < planning.pairs.size(); ++i) {
    const PlannedPair& p = planning.pairs[i];
    for (const Eigen::Vector2d& end : {p.pair.start.xy, p.pair.goal.xy}) {
      cv::circle(picture, to_pixel(end), 3, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
    }
    cv::putText(picture, std::to_string(i + 1), to_pixel(p.pair.start.xy) + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (const PlannerRun& r : p.runs) {
      if (!r.collides) continue;
      const cv::Point c = to_pixel(r.closest_xy);
      cv::line(picture, c + cv::Point(-5, -5), c + cv::Point(5, 5), collision, 2, cv::LINE_AA);
      cv::line(picture, c + cv::Point(-5, 5), c + cv::Point(5, -5), collision, 2, cv::LINE_AA);
    }
  }
  PutLegendLine(picture, "A* orange, cells blue, n: start of pair n, red x: too near the truth", 54,
                cv::Scalar(0, 0, 0), 0.4);
}

MapEvaluation EvaluateMap(const Dataset& dataset, const MapResult& result, const MapperOptions& mapper) {
  MapEvaluation out;
  out.settings = MapperSettings(mapper);
  out.truth = FloorPlanFromSceneTruth(dataset.scene_truth, dataset.PathOf("manifest.json"));
  if (out.truth.empty()) {
    out.state = NotMeasurable("the dataset has no scene_truth (true footprints or measured landmarks)");
    return out;
  }
  out.state = Measurable();
  out.cell_m = mapper.cell_m;
  // The comparison rovio-mapper writes into scan.json too (eval/map_result_comparison.h).
  MapResultComparison compared = CompareMapResult(result, out.truth, mapper);
  out.occupied = std::move(compared.occupied);
  out.station_xy = std::move(compared.viewpoints);
  out.comparison = std::move(compared.comparison);
  const bool from_truth =
      !result.steps.empty() && std::all_of(result.steps.begin(), result.steps.end(),
                                           [](const StepResult& s) { return s.truth.has_value(); });
  out.seen_from = from_truth ? "pose_truth" : "mapper estimate";
  for (const StationResult& station : result.stations) {
    for (const StepResult& first : result.steps) {
      if (first.station != station.station || first.step != 0 || !first.truth) continue;
      StationError e;
      e.station = station.station;
      e.position_error_m = std::hypot(station.start.x_m - first.truth->x_m, station.start.y_m - first.truth->y_m);
      e.heading_error_deg = WrapDeg(RadToDeg(station.start.yaw_rad) - first.truth->yaw_deg);
      out.stations.push_back(e);
      break;
    }
  }
  constexpr int kPixelsPerCell = 4;
  out.picture = DrawMap(result, dataset.scene_truth, kPixelsPerCell);
  if (out.comparison.false_free) {
    MarkCells(out.picture, result.grid.geometry(), kPixelsPerCell, out.comparison.false_free->centres,
              cv::Scalar(255, 0, 255));
    PutLegendLine(out.picture, "magenta: false free (no viewpoint sees it)", 36, cv::Scalar(255, 0, 255));
  }
  // Planning on the map: both planners on pairs from the truth (eval/planner_comparison.h).
  std::vector<PlanningEndpoint> true_stations;
  for (const StationResult& station : result.stations) {
    for (const StepResult& first : result.steps) {
      if (first.station != station.station || first.step != 0 || !first.truth) continue;
      true_stations.push_back({"station " + std::to_string(station.station), {first.truth->x_m, first.truth->y_m}});
      break;
    }
  }
  out.planning = ComparePlanners(result.grid, out.truth, true_stations, out.station_xy);
  DrawPlans(out.picture, result.grid.geometry(), kPixelsPerCell, out.planning);
  return out;
}

// ---------------------------------------------------------------------------
// Colours.

ColorEvaluation EvaluateColors(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                               InputsEvaluation& inputs, const EvaluationOptions& options) {
  ColorEvaluation out;
  out.kind = "table";
  if (!params.sections.contains("colors")) {
    out.state = NotMeasurable("the parameter file has no colour table (run rovio train-colors)");
    return out;
  }
  const ColorsSection colors = LoadColorsSection(params, params_file);
  out.classes = colors.table.classes();
  std::vector<const Frame*> frames;
  for (const Frame& f : dataset.frames) {
    if (!f.masks.empty() && InSplit(f, options)) frames.push_back(&f);
  }
  if (frames.empty()) {
    out.state = NotMeasurable("the dataset has no frames with hand-labelled masks");
    return out;
  }
  Say(options, "evaluate: colours on " + std::to_string(frames.size()) + " labelled frames");
  const int labels = colors.table.class_count() + 1;
  ConfusionMatrix pooled(labels);
  std::vector<ImageConfusion> images;
  for (const Frame* f : frames) {
    const std::string path = dataset.PathOf(f->image);
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + f->id + ")");
    // Truth labels: each class's mask (a class the table does not know stays background).
    cv::Mat truth(image.size(), CV_8UC1, cv::Scalar(0));
    bool usable = true;
    for (const auto& [class_name, mask_file] : f->masks) {
      const int label = colors.table.LabelOf(class_name);
      if (label == 0) continue;
      const cv::Mat mask = cv::imread(dataset.PathOf(mask_file), cv::IMREAD_GRAYSCALE);
      if (mask.size() != image.size()) {
        inputs.rejected.push_back({f->id, "colors", "mask " + mask_file + " is not the image's size"});
        usable = false;
        break;
      }
      truth.setTo(label, mask > 127);
    }
    if (!usable) continue;
    const cv::Mat predicted = colors.table.Classify(image);
    ImageConfusion ic{f->id, ConfusionMatrix(labels)};
    for (int r = 0; r < truth.rows; ++r) {
      const uint8_t* t = truth.ptr<uint8_t>(r);
      const uint8_t* p = predicted.ptr<uint8_t>(r);
      for (int c = 0; c < truth.cols; ++c) ic.confusion.Add(t[c], p[c], 1.0);
    }
    pooled.Add(ic.confusion);
    images.push_back(std::move(ic));
  }
  out.frames = static_cast<int>(images.size());
  if (images.empty()) {
    out.state = NotMeasurable("no labelled frame could be used (see inputs)");
    return out;
  }
  out.state = Measurable();
  out.pooled = ComputeColorMetrics(pooled, out.classes);
  out.per_image = ComputePerImageColorMetrics(images, out.classes);
  inputs.used_per_section["colors"] = out.frames;
  return out;
}

// ---------------------------------------------------------------------------
// Timing.

std::string CpuName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "unknown";
}

TimingEvaluation SummariseTiming(const StageTimes& times) {
  TimingEvaluation out;
  out.state = Measurable();
#ifdef NDEBUG
  out.build_type = "optimised (NDEBUG)";
#else
  out.build_type = "debug (assertions on)";
#endif
#if defined(__clang__)
  out.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  out.compiler = "gcc " __VERSION__;
#else
  out.compiler = "unknown";
#endif
  out.cpu = CpuName();
  for (const char* stage : {"decode", "obstacles", "ranging", "rotation", "grid", "targets"}) {
    const auto it = times.seconds.find(stage);
    if (it == times.seconds.end() || it->second.empty()) continue;
    std::vector<double> ms;
    for (double s : it->second) ms.push_back(1e3 * s);
    out.stages.push_back({stage, static_cast<int>(ms.size()), MedianOfFinite(ms), Percentile(ms, 0.9)});
  }
  return out;
}

// What each requested section would measure, from the manifest alone (no
// image read): "" when its truth is there, else why not. Lets a dataset with
// no truth at all fail at once, before any slow work.
std::map<std::string, std::string> MissingTruth(const Dataset& dataset, const RobotParams& params,
                                                const EvaluationOptions& options) {
  std::map<std::string, std::string> why;
  bool calibration = false, columns = false, poses = !dataset.FramesOfSet("scan").empty(), masks = false;
  for (const Frame& f : dataset.frames) {
    calibration |= f.set == "calibration" && f.head && f.distance_m && InSplit(f, options);
    columns |= f.set == "scan" && f.truth_columns.has_value();
    if (f.set == "scan") poses &= f.pose_truth.has_value();
    masks |= !f.masks.empty() && InSplit(f, options);
  }
  if (!calibration && !columns) {
    why["ranging"] = "the dataset has no calibration frames with a measured distance_m and no scan frames with column truth";
  }
  if (!poses) why["rotation"] = "the scan frames have no pose_truth";
  if (dataset.scene_truth.is_null() || dataset.scene_truth.empty()) {
    why["map"] = "the dataset has no scene_truth (true footprints or measured landmarks)";
  }
  if (!params.sections.contains("colors")) {
    why["colors"] = "the parameter file has no colour table (run rovio train-colors)";
  } else if (!masks) {
    why["colors"] = "the dataset has no frames with hand-labelled masks";
  }
  return why;
}

}  // namespace

void ValidateEvaluationOptions(const EvaluationOptions& options, const std::string& option_sections,
                               const std::string& option_methods) {
  const auto check = [](const std::vector<std::string>& given, const auto& known, const std::string& option) {
    for (const std::string& name : given) {
      if (std::find(std::begin(known), std::end(known), name) == std::end(known)) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        throw InputError("", option, "unknown name '" + name + "' (one of " + list + ")");
      }
    }
    if (given.empty()) throw InputError("", option, "empty list");
  };
  check(options.sections, kEvaluationSections, option_sections);
  check(options.rotation_methods, kRotationEstimators, option_methods);
}

Evaluation Evaluate(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                    const EvaluationOptions& options) {
  Evaluation e;
  e.dataset_dir = dataset.dir;
  e.dataset_name = dataset.name;
  e.params_file = params_file;
  e.robot = params.robot;
  e.synthetic = dataset.truth_params.has_value();
  e.split = options.split;
  for (const Frame& f : dataset.frames) ++e.inputs.frames_per_set[f.set];
  const std::map<std::string, std::string> missing = MissingTruth(dataset, params, options);
  std::string why_none;
  bool any_truth = false, any_asked = false;
  for (const char* section : {"ranging", "rotation", "map", "colors"}) {
    if (!Requested(options, section)) continue;
    any_asked = true;
    const auto it = missing.find(section);
    if (it == missing.end()) {
      any_truth = true;
    } else {
      why_none += (why_none.empty() ? "" : "; ") + std::string(section) + ": " + it->second;
    }
  }
  if (any_asked && !any_truth) throw InputError(dataset.PathOf("manifest.json"), "", "no truth to evaluate against (" + why_none + ")");
  std::optional<RobotParams> truth_params;
  if (dataset.truth_params) truth_params = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  // A parameter file for other images cannot range anything: say so once, first.
  for (const Frame& f : dataset.frames) {
    if (f.set == "scan" || f.set == "calibration") {
      LoadImageOfSize(dataset, f, params, params_file);
      break;
    }
  }

  if (Requested(options, "ranging")) {
    e.ranging = EvaluateRanging(dataset, params, params_file, truth_params, e.inputs, options);
  }

  // Rotation and map: the mapper, once per estimator; the map and the timing
  // come from the run with the mapper's own settings.
  const bool want_rotation = Requested(options, "rotation"), want_map = Requested(options, "map");
  const bool want_timing = Requested(options, "timing");
  bool has_scan = true;
  std::string no_scan_reason;
  try {
    GroupScan(dataset, {Head::kDown, Head::kUp});
  } catch (const InputError& error) {
    has_scan = false;
    no_scan_reason = "no complete scan: " + error.problem();
  }
  const std::string default_method = MethodNameOf(options.mapper);
  if (want_rotation) {
    e.rotation.state.requested = true;
    if (!has_scan) {
      e.rotation.state = NotMeasurable(no_scan_reason);
    } else if (missing.count("rotation")) {
      e.rotation.state = NotMeasurable(missing.at("rotation"));
    } else {
      e.rotation.state = Measurable();
    }
  }
  std::optional<MapResult> default_run;
  if (has_scan && ((want_rotation && e.rotation.state.measurable) || want_map || want_timing)) {
    std::vector<std::string> methods;
    if (want_rotation && e.rotation.state.measurable) methods = options.rotation_methods;
    if ((want_map || want_timing) && std::find(methods.begin(), methods.end(), default_method) == methods.end()) {
      methods.push_back(default_method);
    }
    std::vector<std::optional<MapResult>> results = MapWithEachEstimator(dataset, params, params_file, methods,
                                                                         default_method, options);
    for (size_t i = 0; i < methods.size(); ++i) {
      const std::string& method = methods[i];
      MapResult& result = *results[i];
      if (want_rotation && e.rotation.state.measurable &&
          std::find(options.rotation_methods.begin(), options.rotation_methods.end(), method) !=
              options.rotation_methods.end()) {
        std::vector<TurnStep> steps = TurnStepsOf(result, method);
        std::vector<double> residuals;
        for (const StationResult& s : result.stations) residuals.push_back(RadToDeg(s.loop_residual_rad));
        RotationStats stats = ComputeRotationStats(method, steps, residuals);
        stats.failures = 0;
        for (const TurnStep& t : steps) {
          if (method != "commanded" && t.source == "commanded") ++stats.failures;
        }
        e.rotation.estimators.push_back(stats);
        e.rotation.corrected_heading[method] = CorrectedHeadingErrors(result);
        std::vector<double> measured;
        for (const TurnStep& t : steps) {
          if (t.source.rfind("vision", 0) == 0) measured.push_back(t.Error());
        }
        e.rotation.measured_step_error[method] = ComputeErrorStats(measured);
        e.rotation.steps[method] = std::move(steps);
      }
      if (method == default_method) default_run = std::move(result);
    }
    e.inputs.used_per_section["rotation"] = static_cast<int>(dataset.FramesOfSet("scan").size());
  }
  if (want_map) {
    if (!default_run) {
      e.map.state = NotMeasurable(no_scan_reason);
    } else {
      e.map = EvaluateMap(dataset, *default_run, options.mapper);
      if (e.map.state.measurable) e.inputs.used_per_section["map"] = static_cast<int>(dataset.FramesOfSet("scan").size());
    }
  }
  if (Requested(options, "colors")) e.colors = EvaluateColors(dataset, params, params_file, e.inputs, options);
  if (want_timing) {
    if (!default_run) {
      e.timing.state = NotMeasurable(no_scan_reason);
    } else {
      e.timing = SummariseTiming(default_run->timing);
    }
  }
  return e;
}

// ---------------------------------------------------------------------------
// metrics.json

namespace {

Json SectionStateJson(const SectionState& s) {
  if (!s.requested) return {{"status", "not requested"}};
  if (!s.measurable) return {{"status", "not measurable"}, {"reason", s.reason}};
  return {{"status", "measured"}};
}

Json RangingJson(const RangingEvaluation& r) {
  Json bands = Json::array();
  for (const std::string& source : r.sources) {
    for (const auto* list : {&r.foot_bands.at(source), &r.metric_bands.at(source)}) {
      for (const RangeBandStats& b : *list) {
        Json entry = RangeBandStatsToJson(b);
        entry["source"] = source;
        if (b.stats.n == 0) {
          entry["reason"] = b.missing > 0 ? "the method ranged none of the band's samples" : "no sample in this band";
        }
        bands.push_back(entry);
      }
    }
  }
  Json papers = Json::array();
  for (const RangeBand& band : PaperFootBands()) {
    const PaperFigure f = PaperFigureFor(band);
    if (f.text.empty()) continue;
    papers.push_back({{"band", band.label}, {"paper", f.text}, {"low_m", NumberOrNull(f.low_in * kInchM)},
                      {"high_m", NumberOrNull(f.high_in * kInchM)}, {"relative_low", NumberOrNull(f.relative_low)}});
  }
  Json json = {{"methods", r.methods},
          {"sources", r.sources},
          {"bands", bands},
          {"papers", papers},
          {"predicted_error", r.predicted_source},
          {"calibration_frames", r.calibration_frames},
          {"calibration_frames_used", r.calibration_used},
          {"scan_frames", r.scan_frames},
          {"samples", static_cast<int>(r.samples.size())}};
  if (r.forward_pairs > 0) {  // only with forward frames: other datasets' metrics stay as they were
    json["forward_pairs"] = r.forward_pairs;
    json["forward_points"] = r.forward_points;
    json["forward_points_without_truth"] = r.forward_without_truth;
  }
  return json;
}

Json RotationJson(const RotationEvaluation& r) {
  Json estimators = Json::array();
  for (const RotationStats& s : r.estimators) {
    Json entry = RotationStatsToJson(s);
    const ErrorStats& corrected = r.corrected_heading.at(s.method);
    entry["corrected_heading_rms_deg"] = NumberOrNull(corrected.rmse);
    entry["corrected_heading_max_deg"] = NumberOrNull(corrected.max_abs);
    const ErrorStats& measured = r.measured_step_error.at(s.method);
    entry["measured_steps"] = measured.n;
    entry["measured_rms_step_error_deg"] = NumberOrNull(measured.rmse);
    entry["measured_max_step_error_deg"] = NumberOrNull(measured.max_abs);
    estimators.push_back(entry);
  }
  return {{"estimators", estimators},
          {"paper", {{"drift_deg", 2.0}, {"turns", 36}, {"text", "about 2 deg after two full turns of 18 x 20 deg"}}},
          {"paper_first", {{"step_error_deg", 2.0}, {"text", "SURF turns +-2 deg"}}}};
}

Json MapJson(const MapEvaluation& m) {
  Json j = MapComparisonToJson(m.comparison);
  Json stations = Json::array();
  for (const StationError& s : m.stations) {
    stations.push_back({{"station", s.station},
                        {"position_error_m", NumberOrNull(s.position_error_m)},
                        {"heading_error_deg", NumberOrNull(s.heading_error_deg)}});
  }
  j["stations"] = stations;
  // Undefined numbers say why.
  Json reasons = Json::object();
  if (m.truth.footprints.empty()) {
    reasons["accuracy_m"] = reasons["completeness_m"] = "no true footprints (landmarks only)";
  } else if (m.occupied.empty()) {
    reasons["accuracy_m"] = reasons["completeness_m"] = "the map has no occupied cell";
  }
  if (!std::isfinite(m.comparison.table_i_mean_error_m)) {
    reasons["table_i_mean_error_m"] = m.comparison.table_i.empty() ? "no landmark and no visible corner"
                                                                    : "no Table I point has an occupied cell within 0.5 m";
  }
  for (const auto& [key, why] : reasons.items()) j["reasons"][key] = why;  // beside the comparison's own
  j["paper_table_i_mean_error_m"] = 0.1846;
  j["seen_from"] = m.seen_from;
  j["mapper"] = m.settings;
  j["planning"] = PlannerComparisonToJson(m.planning);  // its times are in run.json's timing
  return j;
}

Json ColorsJson(const ColorEvaluation& c) {
  Json j = ColorMetricsToJson(c.pooled);
  const Json per_image = PerImageColorMetricsToJson(c.per_image, c.classes);
  j["mean_image_iou"] = per_image.contains("mean_image_iou") ? per_image["mean_image_iou"] : Json(nullptr);
  j["per_image"] = per_image;
  j["kind"] = c.kind;
  j["frames"] = c.frames;
  j["paper_accuracy"] = 0.985;
  return j;
}

Json InputsJson(const InputsEvaluation& in) {
  Json rejected = Json::array();
  for (const RejectedInput& r : in.rejected) rejected.push_back({{"id", r.id}, {"section", r.section}, {"reason", r.reason}});
  return {{"frames_per_set", in.frames_per_set}, {"used_per_section", in.used_per_section}, {"rejected", rejected}};
}

}  // namespace

Json MetricDefinitionsJson() {
  Json foot = Json::array(), metric = Json::array();
  for (const RangeBand& b : PaperFootBands()) foot.push_back(b.label);
  for (const RangeBand& b : MetricBands()) metric.push_back(b.label);
  return {{"percentile", "linear between order statistics (type 7)"},
          {"foot_bands", foot},
          {"metric_bands", metric},
          {"map_thresholds_m", {0.05, 0.10, 0.20}},
          {"rotation_drift", "accumulated measured - true turn per station at each full 360 deg"}};
}

Json MetricsJson(const Evaluation& e, const Json& identity) {
  Json j = identity.is_object() ? identity : Json::object();
  j["format"] = "rovio-metrics";
  j["version"] = 1;
  j["definitions"] = MetricDefinitionsJson();
  j["split"] = e.split.empty() ? "all" : e.split;
  j["sections"] = {{"ranging", SectionStateJson(e.ranging.state)},
                   {"rotation", SectionStateJson(e.rotation.state)},
                   {"map", SectionStateJson(e.map.state)},
                   {"colors", SectionStateJson(e.colors.state)},
                   {"timing", SectionStateJson(e.timing.state)}};
  const auto section = [&](const SectionState& s, const std::function<Json()>& body) -> Json {
    if (!s.requested) return nullptr;
    if (!s.measurable) return {{"reason", "not measurable: " + s.reason}};
    return body();
  };
  j["ranging"] = section(e.ranging.state, [&] { return RangingJson(e.ranging); });
  j["rotation"] = section(e.rotation.state, [&] { return RotationJson(e.rotation); });
  j["map"] = section(e.map.state, [&] { return MapJson(e.map); });
  j["colors"] = section(e.colors.state, [&] { return ColorsJson(e.colors); });
  j["inputs"] = InputsJson(e.inputs);
  return j;
}

Json TimingJson(const Evaluation& e) {
  if (!e.timing.state.measurable) {
    Json j = {{"reason", "not measurable: " + e.timing.state.reason}};
    if (e.map.state.measurable) j["planning"] = PlanningTimesJson(e.map.planning);  // the map section's planner calls
    return j;
  }
  Json stages = Json::array();
  for (const StageSummary& s : e.timing.stages) {
    stages.push_back({{"stage", s.stage}, {"n", s.n}, {"median_ms", NumberOrNull(s.median_ms)},
                      {"p90_ms", NumberOrNull(s.p90_ms)}});
  }
  Json j = {{"stages", stages}, {"build_type", e.timing.build_type}, {"compiler", e.timing.compiler}, {"cpu", e.timing.cpu}};
  // The map section's planner calls (kept out of metrics.json, as every time).
  if (e.map.state.measurable) j["planning"] = PlanningTimesJson(e.map.planning);
  return j;
}

}  // namespace rovio
