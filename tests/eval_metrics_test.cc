// eval/: the metric functions on tiny cases worked by hand.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/segments.h"
#include "eval/color_metrics.h"
#include "eval/error_stats.h"
#include "eval/map_comparison.h"
#include "eval/map_metrics.h"
#include "eval/range_error.h"
#include "eval/rotation_error.h"

namespace rovio {
namespace {

using Eigen::Vector2d;
constexpr double kTol = 1e-9;

// ------------------------------------------------------------ error stats ---

TEST(ErrorStats, PercentileInterpolatesBetweenOrderStatistics) {
  // {1, 2, 3, 4}: q = 0.5 at position 1.5 -> 2 + 0.5 (3 - 2) = 2.5;
  // q = 0.95 at position 2.85 -> 3 + 0.85 (4 - 3) = 3.85.
  EXPECT_NEAR(Percentile({1, 2, 3, 4}, 0.5), 2.5, kTol);
  EXPECT_NEAR(Percentile({4, 1, kNaN, 3, 2}, 0.95), 3.85, kTol);  // unsorted, NaN skipped
  EXPECT_NEAR(Percentile({1, 2, 3, 4}, 0.0), 1.0, kTol);
  EXPECT_NEAR(Percentile({1, 2, 3, 4}, 1.0), 4.0, kTol);
  EXPECT_NEAR(MedianOfFinite({5, 1, 3}), 3.0, kTol);
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_THROW(Percentile({1.0}, 1.5), std::invalid_argument);
}

TEST(ErrorStats, SummarisesAKnownErrorList) {
  // e = {-0.1, 0.2, 0.3, -0.4, 0.5} (the NaN is skipped):
  //   bias = 0.5 / 5 = 0.1; |e| sorted {0.1 .. 0.5}: median 0.3, max 0.5,
  //   p95 at position 0.95 x 4 = 3.8 -> 0.4 + 0.8 x 0.1 = 0.48;
  //   rmse = sqrt((0.01 + 0.04 + 0.09 + 0.16 + 0.25) / 5) = sqrt(0.11);
  //   relative over the nonzero truths: (0.1/1 + 0.2/2 + 0.3/3 + 0.4/|-4|) / 4 = 0.1.
  const ErrorStats s = ComputeErrorStats({-0.1, 0.2, 0.3, -0.4, 0.5, kNaN}, {1, 2, 3, -4, 0, 5});
  EXPECT_EQ(s.n, 5);
  EXPECT_NEAR(s.bias, 0.1, kTol);
  EXPECT_NEAR(s.median_abs, 0.3, kTol);
  EXPECT_NEAR(s.p95_abs, 0.48, kTol);
  EXPECT_NEAR(s.max_abs, 0.5, kTol);
  EXPECT_NEAR(s.rmse, std::sqrt(0.11), kTol);
  EXPECT_NEAR(s.mean_relative, 0.1, kTol);

  const ErrorStats none = ComputeErrorStats({kNaN});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.rmse));
  EXPECT_TRUE(std::isnan(ComputeErrorStats({0.2}).mean_relative));  // no truths given

  const Json json = ErrorStatsToJson(s, "_m");
  EXPECT_EQ(json["n"], 5);
  EXPECT_NEAR(json["rmse_m"].get<double>(), std::sqrt(0.11), kTol);
  EXPECT_NEAR(json["p95_abs_m"].get<double>(), 0.48, kTol);
  EXPECT_TRUE(ErrorStatsToJson(none, "_deg")["bias_deg"].is_null());
}

// ------------------------------------------------------------ range error ---

RangeSample Sample(const std::string& method, double truth_m, double error_m, double sigma_m = kNaN) {
  RangeSample s;
  s.method = method;
  s.truth_m = truth_m;
  s.range_m = truth_m + error_m;
  s.predicted_sigma_m = sigma_m;
  return s;
}

TEST(RangeError, BandsHaveThePapersAndMetricEdges) {
  const std::vector<RangeBand> feet = PaperFootBands();
  ASSERT_EQ(feet.size(), 6u);
  EXPECT_EQ(feet[0].label, "< 2 ft");
  EXPECT_EQ(feet[3].label, "4-6 ft");
  EXPECT_NEAR(feet[3].from_m, 4 * kFootM, kTol);
  EXPECT_NEAR(feet[3].to_m, 6 * kFootM, kTol);
  EXPECT_EQ(feet[5].label, "> 10 ft");
  EXPECT_TRUE(std::isinf(feet[5].to_m));
  EXPECT_EQ(feet[5].unit, "ft");
  const std::vector<RangeBand> metric = MetricBands();
  ASSERT_EQ(metric.size(), 6u);
  EXPECT_EQ(metric[1].label, "0.5-1.0 m");
  EXPECT_DOUBLE_EQ(metric[1].from_m, 0.5);
  EXPECT_DOUBLE_EQ(metric[4].to_m, 3.0);
  EXPECT_EQ(metric[5].label, "> 3.0 m");
  EXPECT_EQ(metric[5].unit, "m");
}

TEST(RangeError, StatsByFeetBand) {
  std::vector<RangeSample> samples = {
      Sample("stereo", 12 * kFootM, 1.0),       // > 10 ft
      Sample("bands", 1 * kFootM, 0.02, 0.03),  // < 2 ft
      Sample("bands", 1.5 * kFootM, -0.04, 0.04),
      Sample("bands", 1.8 * kFootM, 0.0, 0.05),  // made missing below
      Sample("bands", 2 * kFootM, 0.05),         // on the edge: the upper band, 2-3 ft
      Sample("bands", 5 * kFootM, 0.1),          // 4-6 ft
  };
  samples[3].range_m = kNaN;
  const std::vector<RangeBandStats> stats = RangeStatsByBand(samples, PaperFootBands());
  // Methods in order of first appearance (not alphabetical), every band each.
  ASSERT_EQ(stats.size(), 12u);
  EXPECT_EQ(stats[0].method, "stereo");
  EXPECT_EQ(stats[6].method, "bands");

  const RangeBandStats& under2 = stats[6];
  EXPECT_EQ(under2.band.label, "< 2 ft");
  // Errors {0.02, -0.04}: bias -0.01, rmse sqrt((0.0004 + 0.0016) / 2) = sqrt(0.001);
  // predicted over the ranged samples only: sqrt((0.03^2 + 0.04^2) / 2) = sqrt(0.00125).
  EXPECT_EQ(under2.stats.n, 2);
  EXPECT_EQ(under2.missing, 1);
  EXPECT_NEAR(under2.stats.bias, -0.01, kTol);
  EXPECT_NEAR(under2.stats.rmse, std::sqrt(0.001), kTol);
  EXPECT_NEAR(under2.predicted_rms_m, std::sqrt(0.00125), kTol);

  EXPECT_EQ(stats[7].band.label, "2-3 ft");
  EXPECT_EQ(stats[7].stats.n, 1);
  EXPECT_NEAR(stats[7].stats.bias, 0.05, kTol);
  EXPECT_TRUE(std::isnan(stats[7].predicted_rms_m));  // no sigma given
  EXPECT_EQ(stats[8].stats.n, 0);                     // 3-4 ft: listed, empty
  EXPECT_EQ(stats[8].missing, 0);
  EXPECT_EQ(stats[9].stats.n, 1);
  EXPECT_NEAR(stats[9].stats.max_abs, 0.1, kTol);

  EXPECT_EQ(stats[0].stats.n, 0);  // stereo < 2 ft
  EXPECT_EQ(stats[5].stats.n, 1);
  EXPECT_NEAR(stats[5].stats.mean_relative, 1.0 / (12 * kFootM), kTol);

  const Json json = RangeBandStatsToJson(stats[5]);
  EXPECT_EQ(json["method"], "stereo");
  EXPECT_EQ(json["band"], "> 10 ft");
  EXPECT_EQ(json["unit"], "ft");
  EXPECT_TRUE(json["to_m"].is_null());
  EXPECT_NEAR(json["bias_m"].get<double>(), 1.0, kTol);
  EXPECT_EQ(json["missing"], 0);
  EXPECT_TRUE(json["predicted_rms_m"].is_null());
  EXPECT_EQ(RangeBandStatsToJson(stats[6])["missing"], 1);
}

TEST(RangeError, PaperFigures) {
  const std::vector<RangeBand> feet = PaperFootBands();
  const PaperFigure under2 = PaperFigureFor(feet[0]);
  EXPECT_EQ(under2.low_in, 1.0);
  EXPECT_EQ(under2.high_in, 2.0);
  EXPECT_EQ(under2.text, "1-2 in");
  const PaperFigure two_three = PaperFigureFor(feet[1]);
  EXPECT_TRUE(std::isnan(two_three.low_in));
  EXPECT_EQ(two_three.text, "");
  EXPECT_EQ(PaperFigureFor(feet[2]).low_in, 3.0);
  EXPECT_EQ(PaperFigureFor(feet[2]).high_in, 4.0);
  const PaperFigure six = PaperFigureFor(feet[3]);
  EXPECT_EQ(six.low_in, 12.0);
  EXPECT_EQ(six.high_in, 12.0);
  EXPECT_EQ(six.text, "~1 ft");
  EXPECT_TRUE(PaperFigureFor(feet[4]).text.empty());
  const PaperFigure far = PaperFigureFor(feet[5]);
  EXPECT_EQ(far.relative_low, 1.0);
  EXPECT_TRUE(std::isnan(far.low_in));
  EXPECT_EQ(far.text, "> 100 %");
  EXPECT_TRUE(PaperFigureFor(MetricBands()[0]).text.empty());
}

// --------------------------------------------------------------- rotation ---

TurnStep Turn(int station, int step, double measured_deg, double true_deg, bool fallback = false) {
  TurnStep t;
  t.station = station;
  t.step = step;
  t.measured_deg = measured_deg;
  t.true_deg = true_deg;
  t.fallback = fallback;
  t.source = fallback ? "commanded" : "vision down";
  return t;
}

TEST(RotationError, StepErrorsFallbacksFailuresAndDrift) {
  std::vector<TurnStep> steps;
  // Station 0: 18 x 20 deg, each measured 0.1 deg long -> drift 18 x 0.1 = 1.8
  // after 360 deg; then a failed step (no measurement): counted, excluded.
  for (int i = 0; i < 18; ++i) steps.push_back(Turn(0, i, 20.1, 20.0));
  steps.push_back(Turn(0, 18, kNaN, 20.0));
  // Station 1: 36 steps (720 deg), each 0.05 long, except step 10 fell back to
  // the 20 deg command where the robot turned 19.5 (error +0.5). True turn
  // after 18 steps: 17 x 20 + 19.5 = 359.5 (>= 359): drift 17 x 0.05 + 0.5 = 1.35;
  // after 36: 719.5: drift 1.35 + 18 x 0.05 = 2.25.
  for (int i = 0; i < 36; ++i) steps.push_back(i == 10 ? Turn(1, i, 20.0, 19.5, true) : Turn(1, i, 20.05, 20.0));
  steps.push_back(Turn(1, 36, 20.0, kNaN));  // no truth: not a step
  const RotationStats s = ComputeRotationStats("vision", steps, {0.3, -0.2});

  EXPECT_EQ(s.method, "vision");
  EXPECT_EQ(s.steps, 19 + 36);
  EXPECT_EQ(s.failures, 1);
  EXPECT_EQ(s.fallbacks, 1);
  // Errors: 18 x 0.1, 35 x 0.05, 1 x 0.5 (n = 54).
  //   bias = (1.8 + 1.75 + 0.5) / 54 = 0.075; max 0.5;
  //   median at position 26.5: both in the 35 x 0.05 -> 0.05;
  //   p95 at 0.95 x 53 = 50.35: positions 50, 51 in the 0.1 run (35..52) -> 0.1;
  //   rmse = sqrt((18 x 0.01 + 35 x 0.0025 + 0.25) / 54) = sqrt(0.5175 / 54).
  EXPECT_EQ(s.step_error.n, 54);
  EXPECT_NEAR(s.step_error.bias, 0.075, 1e-9);
  EXPECT_NEAR(s.step_error.max_abs, 0.5, 1e-9);
  EXPECT_NEAR(s.step_error.median_abs, 0.05, 1e-9);
  EXPECT_NEAR(s.step_error.p95_abs, 0.1, 1e-9);
  EXPECT_NEAR(s.step_error.rmse, std::sqrt(0.5175 / 54), 1e-9);
  ASSERT_EQ(s.drift_deg.size(), 3u);
  EXPECT_NEAR(s.drift_deg[0], 1.8, 1e-9);
  EXPECT_NEAR(s.drift_deg[1], 1.35, 1e-9);
  EXPECT_NEAR(s.drift_deg[2], 2.25, 1e-9);

  const Json json = RotationStatsToJson(s);
  EXPECT_EQ(json["steps"], 55);
  EXPECT_EQ(json["failures"], 1);
  EXPECT_EQ(json["fallbacks"], 1);
  EXPECT_NEAR(json["max_step_error_deg"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(json["bias_step_error_deg"].get<double>(), 0.075, 1e-9);
  EXPECT_NEAR(json["rms_step_error_deg"].get<double>(), std::sqrt(0.5175 / 54), 1e-9);
  EXPECT_NEAR(json["median_abs_step_error_deg"].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(json["p95_abs_step_error_deg"].get<double>(), 0.1, 1e-9);
  ASSERT_EQ(json["drift_deg"].size(), 3u);
  EXPECT_NEAR(json["drift_deg"][2].get<double>(), 2.25, 1e-9);
  EXPECT_EQ(json["loop_residual_deg"], Json::array({0.3, -0.2}));
}

TEST(RotationError, FailureInsideARevolutionLeavesItsDriftUndefined) {
  // Clockwise: |accumulated| counts. Step 3 failed, so this station's
  // accumulated measured turn is unknown; a short station adds no drift.
  std::vector<TurnStep> steps;
  for (int i = 0; i < 18; ++i) steps.push_back(Turn(2, i, i == 3 ? kNaN : -20.2, -20.0));
  for (int i = 0; i < 5; ++i) steps.push_back(Turn(3, i, 20.0, 20.0));
  const RotationStats s = ComputeRotationStats("vision", steps);
  EXPECT_EQ(s.failures, 1);
  EXPECT_EQ(s.step_error.n, 17 + 5);
  ASSERT_EQ(s.drift_deg.size(), 1u);
  EXPECT_TRUE(std::isnan(s.drift_deg[0]));
  EXPECT_TRUE(RotationStatsToJson(s)["drift_deg"][0].is_null());

  steps[3].measured_deg = -20.2;  // all measured: 18 x -0.2 = -3.6
  EXPECT_NEAR(ComputeRotationStats("vision", steps).drift_deg[0], -3.6, 1e-9);
}

// -------------------------------------------------------- map comparison ---

FloorPlanTruth::Footprint Rect(const std::string& label, double x0, double y0, double x1, double y1) {
  return {label, {Vector2d(x0, y0), Vector2d(x1, y0), Vector2d(x1, y1), Vector2d(x0, y1)}};
}

// A 2 x 2 m room ([0, 2]^2 inside) walled by 0.1 m footprints, a 0.2 m box at its centre.
FloorPlanTruth RoomWithBox() {
  FloorPlanTruth truth;
  truth.footprints = {Rect("south", -0.1, -0.1, 2.1, 0.0), Rect("north", -0.1, 2.0, 2.1, 2.1),
                      Rect("west", -0.1, 0.0, 0.0, 2.0), Rect("east", 2.0, 0.0, 2.1, 2.0),
                      Rect("box", 0.9, 0.9, 1.1, 1.1)};
  return truth;
}

TEST(MapComparison, VisibilityIsBlockedByFootprints) {
  const FloorPlanTruth truth = RoomWithBox();
  const Vector2d west_station(0.3, 1.0), east_station(1.7, 1.0);
  const std::vector<Vector2d> points = {
      Vector2d(1.1, 1.0),   // the box's far (east) face, behind the box from the west station
      Vector2d(0.9, 1.0),   // the box's near face
      Vector2d(0.0, 0.5),   // the west wall's inner face
      Vector2d(-0.1, 0.5),  // the west wall's outer face
      Vector2d(2.0, 1.0),   // the east wall's inner face, behind the box
      Vector2d(2.0, 1.5),   // the east wall, past the box
      Vector2d(0.9, 0.9),   // the box's near corner: grazing, seen
  };
  const std::vector<bool> west = VisibleTruthPoints(points, {west_station}, truth, 2.5, 0.025);
  EXPECT_EQ(west, std::vector<bool>({false, true, true, false, false, true, true}));
  const std::vector<bool> both = VisibleTruthPoints(points, {west_station, east_station}, truth, 2.5, 0.025);
  EXPECT_EQ(both, std::vector<bool>({true, true, true, false, true, true, true}));
  // Range: the east wall is 1.7 m from the west station.
  EXPECT_FALSE(VisibleTruthPoints({Vector2d(2.0, 1.5)}, {west_station}, truth, 1.5, 0.025)[0]);

  // In CompareMap the second station adds what only it sees (the box's east
  // face among them), so more truth points are counted.
  const std::vector<Vector2d> cells = {Vector2d(0.875, 1.0)};
  const MapComparison one = CompareMap(cells, 0.05, {west_station}, truth);
  const MapComparison two = CompareMap(cells, 0.05, {west_station, east_station}, truth);
  EXPECT_GT(one.truth_points, 0);
  EXPECT_GE(two.truth_points, one.truth_points + 8);  // >= the 8 samples of the box's 0.2 m east face
}

TEST(MapComparison, ExactNumbersOnAThickWall) {
  // One footprint "wall" [0, 1] x [-1, 0], cell 0.5 (samples every 0.25 m:
  // 16 of them). From station A (0.5, 0.5) above it only the top face is
  // seen: (0, 0), (0.25, 0), (0.5, 0), (0.75, 0), (1, 0); every other sample
  // lies behind the wall (the line to it enters the footprint well before its
  // last 0.25 m).
  FloorPlanTruth truth;
  truth.footprints = {Rect("wall", 0.0, -1.0, 1.0, 0.0)};
  truth.landmarks = {{"near", Vector2d(0.25, 0.0)}, {"far", Vector2d(0.0, -1.0)}};
  const std::vector<Vector2d> cells = {Vector2d(0.25, 0.1), Vector2d(0.75, -0.5), Vector2d(1.3, 0.3)};
  MapComparisonOptions options;
  options.thresholds_m = {0.15, 0.45};
  const MapComparison a = CompareMap(cells, 0.5, {Vector2d(0.5, 0.5)}, truth, options);

  // Cells to truth: 0.1 (above the top), 0 (inside), sqrt(0.3^2 + 0.3^2) = sqrt(0.18) to the corner (1, 0).
  const double accuracy = (0.1 + 0.0 + std::sqrt(0.18)) / 3.0;
  // Seen samples to the nearest cell: (0, 0) sqrt(0.25^2 + 0.1^2) = sqrt(0.0725); (0.25, 0) 0.1;
  // (0.5, 0) sqrt(0.0725); (0.75, 0) 0.5 (the cell inside); (1, 0) sqrt(0.18).
  const double completeness = (2 * std::sqrt(0.0725) + 0.1 + 0.5 + std::sqrt(0.18)) / 5.0;
  EXPECT_EQ(a.occupied_cells, 3);
  EXPECT_EQ(a.truth_points, 5);
  EXPECT_NEAR(a.accuracy_m, accuracy, kTol);
  EXPECT_NEAR(a.completeness_m, completeness, kTol);
  EXPECT_NEAR(a.chamfer_m, 0.5 * (accuracy + completeness), kTol);
  EXPECT_EQ(a.occupied_to_truth.n, 3);
  EXPECT_NEAR(a.occupied_to_truth.max_abs, std::sqrt(0.18), kTol);
  EXPECT_EQ(a.truth_to_occupied.n, 5);

  // 0.15: cells {0.1, 0} of 3 right -> P = 2/3; samples {0.1} of 5 -> R = 1/5;
  //   F1 = 2 (2/3)(1/5) / (2/3 + 1/5) = 4/13.
  // 0.45: P = 3/3; R = 4/5 (all but the 0.5); F1 = 2 (0.8) / 1.8 = 8/9.
  ASSERT_EQ(a.f1.size(), 2u);
  EXPECT_NEAR(a.f1[0].precision, 2.0 / 3.0, kTol);
  EXPECT_NEAR(a.f1[0].recall, 0.2, kTol);
  EXPECT_NEAR(a.f1[0].f1, 4.0 / 13.0, kTol);
  EXPECT_NEAR(a.f1[1].precision, 1.0, kTol);
  EXPECT_NEAR(a.f1[1].recall, 0.8, kTol);
  EXPECT_NEAR(a.f1[1].f1, 8.0 / 9.0, kTol);

  // Table I: the landmarks, then the seen corners (vertices 2 = (1, 0), 3 = (0, 0)).
  //   near (0.25, 0): the cell (0.25, 0.1), 0.1 away; far (0, -1): no cell within 0.5.
  //   corner 2: (1.3, 0.3), sqrt(0.18); corner 3: (0.25, 0.1), sqrt(0.0725).
  ASSERT_EQ(a.table_i.size(), 4u);
  EXPECT_EQ(a.table_i[0].label, "near");
  ASSERT_TRUE(a.table_i[0].mapped_xy.has_value());
  EXPECT_NEAR((*a.table_i[0].mapped_xy - Vector2d(0.25, 0.1)).norm(), 0.0, kTol);
  EXPECT_NEAR(a.table_i[0].error_m, 0.1, kTol);
  EXPECT_EQ(a.table_i[1].label, "far");
  EXPECT_FALSE(a.table_i[1].mapped_xy.has_value());
  EXPECT_TRUE(std::isnan(a.table_i[1].error_m));
  EXPECT_EQ(a.table_i[2].label, "wall corner 2");
  EXPECT_NEAR(a.table_i[2].error_m, std::sqrt(0.18), kTol);
  EXPECT_EQ(a.table_i[3].label, "wall corner 3");
  EXPECT_NEAR(a.table_i[3].error_m, std::sqrt(0.0725), kTol);
  EXPECT_EQ(a.table_i_not_mapped, 1);
  EXPECT_NEAR(a.table_i_mean_error_m, (0.1 + std::sqrt(0.18) + std::sqrt(0.0725)) / 3.0, kTol);

  // A second station B (0.5, -1.5) below sees the bottom face, hidden from A:
  // (0, -1) sqrt(0.75^2 + 0.5^2) = sqrt(0.8125); (0.25, -1) sqrt(0.5);
  // (0.5, -1) sqrt(0.3125); (0.75, -1) 0.5; (1, -1) sqrt(0.3125), all to (0.75, -0.5).
  const MapComparison ab = CompareMap(cells, 0.5, {Vector2d(0.5, 0.5), Vector2d(0.5, -1.5)}, truth, options);
  EXPECT_EQ(ab.truth_points, 10);
  const double bottom = std::sqrt(0.8125) + std::sqrt(0.5) + 2 * std::sqrt(0.3125) + 0.5;
  EXPECT_NEAR(ab.completeness_m, (5 * completeness + bottom) / 10.0, kTol);
  EXPECT_EQ(ab.table_i.size(), 6u);  // all four corners now

  const Json json = MapComparisonToJson(a);
  EXPECT_NEAR(json["accuracy_m"].get<double>(), accuracy, kTol);
  EXPECT_EQ(json["truth_points"], 5);
  EXPECT_EQ(json["occupied_cells"], 3);
  EXPECT_NEAR(json["f1"]["0.15"]["f1"].get<double>(), 4.0 / 13.0, kTol);
  EXPECT_NEAR(json["f1"]["0.45"]["recall"].get<double>(), 0.8, kTol);
  EXPECT_TRUE(json["table_i"][1]["mapped_xy_m"].is_null());
  EXPECT_TRUE(json["table_i"][1]["error_m"].is_null());
  EXPECT_EQ(json["table_i"][0]["true_xy_m"], Json::array({0.25, 0.0}));
  EXPECT_EQ(json["table_i_not_mapped"], 1);
  EXPECT_EQ(json["unknown_policy"],
            "unknown cells count as not occupied; true boundary points hidden from every station or beyond 2.5 m "
            "are not counted");
  EXPECT_TRUE(MapComparisonToJson(CompareMap({}, 0.5, {Vector2d(0.5, 0.5)}, truth))["accuracy_m"].is_null());
  EXPECT_EQ(MapComparisonToJson(CompareMap(cells, 0.5, {}, truth))["f1"].begin().key(), "0.05");
}

// A 2 x 2 m room ([0, 2]^2 inside) walled by 0.2 m footprints labelled
// "wall", for the false-free measure (cell 0.05 m: the last 0.05 m before a
// cell centre is not tested).
FloorPlanTruth ThickWalledRoom() {
  FloorPlanTruth truth;
  truth.footprints = {Rect("wall", -0.2, -0.2, 2.2, 0.0), Rect("wall", -0.2, 2.0, 2.2, 2.2),
                      Rect("wall", -0.2, 0.0, 0.0, 2.0), Rect("wall", 2.0, 0.0, 2.2, 2.0)};
  return truth;
}

TEST(MapComparison, FalseFreeCellsInsideAndBehindWalls) {
  const FloorPlanTruth truth = ThickWalledRoom();
  FreeSpace free;
  free.viewpoints = {Vector2d(1.0, 1.0)};
  free.centres = {
      Vector2d(0.5, 0.5),     // in the room
      Vector2d(1.9, 1.9),     // in the room, near a corner
      Vector2d(0.025, 1.0),   // in the room, against the west wall
      Vector2d(-0.01, 1.0),   // straddles the west wall's inner face: 0.01 m in, within the untested 0.05 m
      Vector2d(-0.01, -0.01), // straddles the south-west inner corner
      Vector2d(-0.1, 1.0),    // deep in the west wall: the line enters it 0.1 m before the centre
      Vector2d(-0.5, 1.0),    // outside the room, behind the west wall
      Vector2d(3.0, 3.0),     // outside, behind the north-east corner
  };
  const FalseFreeCells ff = MeasureFalseFree(free, 0.05, truth);
  EXPECT_EQ(ff.free_cells, 8);
  EXPECT_EQ(ff.false_free_cells, 3);
  EXPECT_EQ(ff.inside_footprint, 1);
  EXPECT_EQ(ff.behind_footprint, 2);
  EXPECT_NEAR(ff.fraction, 3.0 / 8.0, kTol);
  EXPECT_TRUE(ff.reason.empty());
  EXPECT_EQ(ff.centres, std::vector<Vector2d>({Vector2d(-0.1, 1.0), Vector2d(-0.5, 1.0), Vector2d(3.0, 3.0)}));

  // Range does not matter: a cell 20 m away in the open is seen.
  free.centres = {Vector2d(20.0, 0.0)};
  free.viewpoints = {Vector2d(0.0, 0.0)};
  FloorPlanTruth open_floor;
  open_floor.footprints = {Rect("aside", 5.0, 1.0, 6.0, 2.0)};
  EXPECT_EQ(MeasureFalseFree(free, 0.05, open_floor).false_free_cells, 0);
}

TEST(MapComparison, FalseFreeBehindABoxUnlessAnotherViewpointSeesAroundIt) {
  FloorPlanTruth truth = ThickWalledRoom();
  truth.footprints.push_back(Rect("box", 0.9, 0.9, 1.1, 1.1));
  const Vector2d west(0.5, 1.0), south(1.0, 0.4);
  FreeSpace free;
  free.centres = {
      Vector2d(1.5, 1.0),  // east of the box: hidden from the west viewpoint; from the south the line
                           // (1 + 0.5 t, 0.4 + 0.6 t) reaches x = 1.1 at t = 0.2, y = 0.52, below the box
      Vector2d(1.0, 1.0),  // the box's centre, 0.1 m inside every face
      Vector2d(0.7, 1.0),  // between the west viewpoint and the box
  };
  free.viewpoints = {west};
  const FalseFreeCells one = MeasureFalseFree(free, 0.05, truth);
  EXPECT_EQ(one.false_free_cells, 2);
  EXPECT_EQ(one.behind_footprint, 1);
  EXPECT_EQ(one.inside_footprint, 1);
  free.viewpoints = {west, south};
  const FalseFreeCells two = MeasureFalseFree(free, 0.05, truth);
  EXPECT_EQ(two.false_free_cells, 1);  // only the box's centre, which no viewpoint sees
  EXPECT_EQ(two.inside_footprint, 1);
  EXPECT_EQ(two.behind_footprint, 0);
  EXPECT_NEAR(two.fraction, 1.0 / 3.0, kTol);
  free.viewpoints = {south, west};  // the order of the viewpoints does not matter
  EXPECT_EQ(MeasureFalseFree(free, 0.05, truth).false_free_cells, 1);

  // Through CompareMap and into the JSON.
  const MapComparison m = CompareMap({Vector2d(0.875, 1.0)}, free, 0.05, {west}, truth);
  ASSERT_TRUE(m.false_free.has_value());
  const Json json = MapComparisonToJson(m);
  EXPECT_EQ(json["free_cells"], 3);
  EXPECT_EQ(json["false_free_cells"], 1);
  EXPECT_EQ(json["false_free_inside_cells"], 1);
  EXPECT_EQ(json["false_free_behind_cells"], 0);
  EXPECT_NEAR(json["false_free_fraction"].get<double>(), 1.0 / 3.0, kTol);
  EXPECT_FALSE(json.contains("reasons"));  // every number defined
  // Without the free cells, CompareMap says nothing about them.
  EXPECT_FALSE(MapComparisonToJson(CompareMap({Vector2d(0.875, 1.0)}, 0.05, {west}, truth)).contains("free_cells"));
}

TEST(MapComparison, FalseFreeIsUndefinedWithoutFreeCellsOrFootprints) {
  const FloorPlanTruth truth = ThickWalledRoom();
  const MapComparison none = CompareMap({Vector2d(0.0, 1.0)}, FreeSpace{{}, {Vector2d(1.0, 1.0)}}, 0.05,
                                        {Vector2d(1.0, 1.0)}, truth);
  ASSERT_TRUE(none.false_free.has_value());
  EXPECT_TRUE(std::isnan(none.false_free->fraction));
  const Json json = MapComparisonToJson(none);
  EXPECT_EQ(json["free_cells"], 0);
  EXPECT_EQ(json["false_free_cells"], 0);
  EXPECT_TRUE(json["false_free_fraction"].is_null());
  EXPECT_EQ(json["reasons"]["false_free_fraction"], "the map has no free cell");

  FloorPlanTruth landmarks_only;
  landmarks_only.landmarks = {{"tag", Vector2d(1.0, 1.0)}};
  const FalseFreeCells ff = MeasureFalseFree(FreeSpace{{Vector2d(0.5, 0.5)}, {Vector2d(1.0, 1.0)}}, 0.05, landmarks_only);
  EXPECT_EQ(ff.free_cells, 1);
  EXPECT_TRUE(std::isnan(ff.fraction));
  EXPECT_EQ(ff.reason, "no true footprints (landmarks only)");
}

TEST(MapComparison, ObstaclesNearAStationAreMappedWhenAnOccupiedCellIsClose) {
  FloorPlanTruth truth = ThickWalledRoom();  // walls never count
  truth.footprints.push_back(Rect("box", 0.9, 0.9, 1.1, 1.1));    // 0.4 m from the station
  truth.footprints.push_back(Rect("crate", 0.3, 1.6, 0.5, 1.8));  // 0.6 m from it
  truth.footprints.push_back(Rect("far", 1.8, 1.8, 1.9, 1.9));    // |(1.8, 1.8) - (0.5, 1)| = sqrt(2.33) > 1.5 m
  const Vector2d station(0.5, 1.0);
  // (0.85, 1.0) is 0.05 m from the box; (0.5, 1.45) 0.15 m from the crate; (1.85, 1.85) inside "far".
  const std::vector<Vector2d> cells = {Vector2d(0.85, 1.0), Vector2d(0.5, 1.45), Vector2d(1.85, 1.85),
                                       Vector2d(-0.1, 1.0)};
  const MapComparison m = CompareMap(cells, 0.05, {station}, truth);
  EXPECT_EQ(m.obstacles_near, 2);
  EXPECT_EQ(m.obstacles_mapped, 1);
  EXPECT_NEAR(m.obstacles_mapped_fraction, 0.5, kTol);
  const Json json = MapComparisonToJson(m);
  EXPECT_EQ(json["obstacles_near"], 2);
  EXPECT_NEAR(json["obstacles_mapped_fraction"].get<double>(), 0.5, kTol);
  // The crate's cell moved to 0.09 m from it: both mapped.
  const MapComparison closer = CompareMap({Vector2d(0.85, 1.0), Vector2d(0.5, 1.51)}, 0.05, {station}, truth);
  EXPECT_EQ(closer.obstacles_mapped, 2);
  // A station far from every obstacle: undefined, with the reason.
  const Json far = MapComparisonToJson(CompareMap(cells, 0.05, {Vector2d(10.0, 10.0)}, truth));
  EXPECT_TRUE(far["obstacles_mapped_fraction"].is_null());
  EXPECT_EQ(far["reasons"]["obstacles_mapped_fraction"], "no true obstacle (other than a wall) near a station");
}

// Table I lists the corners a person would measure: a square's four, none of
// a round outline's 32 vertices (each turns by 11.25 degrees).
TEST(MapComparison, TableIListsRealCornersOnly) {
  FloorPlanTruth truth;
  truth.footprints.push_back(Rect("box", 1.0, -0.1, 1.2, 0.1));
  FloorPlanTruth::Footprint round;
  round.label = "bin";
  for (int i = 0; i < 32; ++i) {
    const double a = 2.0 * M_PI * i / 32.0;
    round.polygon.emplace_back(0.0 + 0.15 * std::cos(a), 1.0 + 0.15 * std::sin(a));
  }
  truth.footprints.push_back(round);
  const MapComparison m = CompareMap({Vector2d(1.0, 0.1)}, 0.05, {Vector2d(0.0, 0.0)}, truth);
  int box = 0, bin = 0;
  for (const TableIRow& row : m.table_i) {
    box += row.label.rfind("box corner", 0) == 0;
    bin += row.label.rfind("bin", 0) == 0;
  }
  EXPECT_EQ(box, 2);  // the two corners of the face towards the station; the far two are hidden
  EXPECT_EQ(bin, 0);
}

TEST(MapComparison, ReadsSceneTruth) {
  const Json scene_truth = {
      {"obstacles",
       {{{"label", "box"}, {"object", 1}, {"footprint", {{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, {"touches_floor", true}},
        {{"label", "shelf"}, {"footprint", {{2, 2}, {3, 2}, {3, 3}}}, {"touches_floor", false}},
        {{"label", "hand"}, {"footprint", {{5, 5}, {6, 5}, {6, 6}}}}}},  // touches_floor defaults to true
      {"landmarks", {{{"label", "tag"}, {"x_m", 0.5}, {"y_m", -0.25}, {"z_m", 0.1}}}}};
  const FloorPlanTruth truth = FloorPlanFromSceneTruth(scene_truth, "d.json");
  ASSERT_EQ(truth.footprints.size(), 2u);
  EXPECT_EQ(truth.footprints[0].label, "box");
  EXPECT_EQ(truth.footprints[1].label, "hand");
  EXPECT_EQ(truth.footprints[1].polygon.size(), 3u);
  ASSERT_EQ(truth.landmarks.size(), 1u);
  EXPECT_EQ(truth.landmarks[0].xy, Vector2d(0.5, -0.25));
  EXPECT_TRUE(FloorPlanFromSceneTruth(Json(nullptr), "d.json").empty());

  // The same distances as eval/map_metrics on the JSON: 0 inside, to the edge outside.
  for (const Vector2d& p : {Vector2d(0.5, 0.5), Vector2d(1.5, 0.5), Vector2d(-1, -1), Vector2d(4, 4)}) {
    EXPECT_NEAR(DistanceToFloorPlanM(p, truth), DistanceToObstaclesM(p, scene_truth), 1e-6);
  }
  EXPECT_NEAR(DistanceToFloorPlanM(Vector2d(1.5, 0.5), truth), 0.5, kTol);

  Json bad = scene_truth;
  bad["obstacles"][2]["footprint"] = {{5, 5}, {6, 5}};
  try {
    FloorPlanFromSceneTruth(bad, "d.json");
    FAIL() << "a 2-point footprint was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "d.json");
    EXPECT_EQ(e.field(), "scene_truth.obstacles[2].footprint");
    EXPECT_EQ(e.problem(), "needs at least 3 points");
  }
  bad = scene_truth;
  bad["obstacles"][0]["footprint"][1] = {1, "x"};
  try {
    FloorPlanFromSceneTruth(bad, "d.json");
    FAIL() << "a non-numeric point was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scene_truth.obstacles[0].footprint[1]");
  }
  bad = scene_truth;
  bad["landmarks"][0].erase("y_m");
  EXPECT_THROW(FloorPlanFromSceneTruth(bad, "d.json"), InputError);
}

// --------------------------------------------------------- colour metrics ---

TEST(ColorMetrics, TwoClassConfusion) {
  // Truth background: 90 right, 5 called cone; truth cone: 10 missed, 20 right.
  // Cone: TP 20, FP 5, FN 10 -> P 20/25 = 0.8, R 20/30, IoU 20/35 = 4/7,
  //   F1 40/55 = 8/11, accuracy (125 - 15)/125 = 0.88.
  // Background: TP 90, FP 10, FN 5 -> P 0.9, R 90/95, IoU 90/105 = 6/7, F1 180/195 = 12/13.
  ConfusionMatrix confusion(2);
  confusion.Add(0, 0, 90);
  confusion.Add(0, 1, 5);
  confusion.Add(1, 0, 10);
  confusion.Add(1, 1, 20);
  const ColorMetrics m = ComputeColorMetrics(confusion, {"cone"});
  EXPECT_DOUBLE_EQ(m.pixels, 125);
  EXPECT_NEAR(m.pixel_accuracy, 110.0 / 125.0, kTol);
  ASSERT_EQ(m.classes.size(), 2u);
  const ClassMetrics& cone = m.classes[1];
  EXPECT_EQ(cone.name, "cone");
  EXPECT_DOUBLE_EQ(cone.pixels, 30);
  EXPECT_NEAR(cone.precision, 0.8, kTol);
  EXPECT_NEAR(cone.recall, 2.0 / 3.0, kTol);
  EXPECT_NEAR(cone.iou, 4.0 / 7.0, kTol);
  EXPECT_NEAR(cone.f1, 8.0 / 11.0, kTol);
  EXPECT_NEAR(cone.accuracy, 0.88, kTol);
  const ClassMetrics& background = m.classes[0];
  EXPECT_EQ(background.name, "background");
  EXPECT_NEAR(background.precision, 0.9, kTol);
  EXPECT_NEAR(background.recall, 90.0 / 95.0, kTol);
  EXPECT_NEAR(background.iou, 6.0 / 7.0, kTol);
  EXPECT_NEAR(background.f1, 12.0 / 13.0, kTol);
  EXPECT_NEAR(m.mean_iou, 4.0 / 7.0, kTol);  // targets only

  const Json json = ColorMetricsToJson(m);
  EXPECT_NEAR(json["classes"]["cone"]["f1"].get<double>(), 8.0 / 11.0, kTol);
  EXPECT_NEAR(json["classes"]["background"]["iou"].get<double>(), 6.0 / 7.0, kTol);
  EXPECT_EQ(json["confusion"]["labels"], Json::array({"background", "cone"}));
  EXPECT_EQ(json["confusion"]["rows_truth_columns_predicted"][1], Json::array({10.0, 20.0}));

  ConfusionMatrix empty(2);
  empty.Add(0, 0, 10);
  const ColorMetrics none = ComputeColorMetrics(empty, {"cone"});
  EXPECT_TRUE(std::isnan(none.classes[1].f1));
  EXPECT_TRUE(std::isnan(none.mean_iou));
  EXPECT_TRUE(ColorMetricsToJson(none)["classes"]["cone"]["f1"].is_null());
  EXPECT_THROW(ComputeColorMetrics(confusion, {"cone", "ball"}), std::invalid_argument);
}

TEST(ColorMetrics, PerImageIouListsAbsentClasses) {
  // Labels: 0 background, 1 cone, 2 ball.
  std::vector<ImageConfusion> images(4, ImageConfusion{"", ConfusionMatrix(3)});
  // a: cone TP 8, FN 2, FP 2 -> 8/12 = 2/3; ball TP 3, FN 1 -> 3/4; mean 17/24.
  images[0].id = "a";
  images[0].confusion.Add(1, 1, 8), images[0].confusion.Add(1, 0, 2), images[0].confusion.Add(0, 1, 2);
  images[0].confusion.Add(2, 2, 3), images[0].confusion.Add(2, 0, 1), images[0].confusion.Add(0, 0, 50);
  // b: cone TP 1, FN 3 -> 1/4; no true ball, 4 predicted: absent, not 0; mean 1/4.
  images[1].id = "b";
  images[1].confusion.Add(1, 1, 1), images[1].confusion.Add(1, 0, 3), images[1].confusion.Add(0, 2, 4);
  images[1].confusion.Add(0, 0, 50);
  // c: background only: both absent, no mean, not ranked.
  images[2].id = "c";
  images[2].confusion.Add(0, 0, 60), images[2].confusion.Add(0, 1, 1);
  // d: cone 5/5 -> 1; ball TP 1, FN 1 -> 1/2; mean 3/4.
  images[3].id = "d";
  images[3].confusion.Add(1, 1, 5), images[3].confusion.Add(2, 2, 1), images[3].confusion.Add(2, 0, 1);
  images[3].confusion.Add(0, 0, 40);

  const std::vector<std::string> names = {"cone", "ball"};
  const PerImageColorMetrics m = ComputePerImageColorMetrics(images, names, 2);
  ASSERT_EQ(m.images.size(), 4u);
  EXPECT_NEAR(m.images[0].iou[0], 2.0 / 3.0, kTol);
  EXPECT_NEAR(m.images[0].iou[1], 0.75, kTol);
  EXPECT_NEAR(m.images[0].mean_iou, 17.0 / 24.0, kTol);
  EXPECT_TRUE(m.images[0].absent.empty());
  EXPECT_NEAR(m.images[1].iou[0], 0.25, kTol);
  EXPECT_TRUE(std::isnan(m.images[1].iou[1]));
  EXPECT_EQ(m.images[1].absent, std::vector<std::string>({"ball"}));
  EXPECT_NEAR(m.images[1].mean_iou, 0.25, kTol);
  EXPECT_EQ(m.images[2].absent, std::vector<std::string>({"cone", "ball"}));
  EXPECT_TRUE(std::isnan(m.images[2].mean_iou));
  // Means: images (17/24 + 1/4 + 3/4) / 3 = 41/72; cone (2/3 + 1/4 + 1) / 3 = 23/36; ball (3/4 + 1/2) / 2 = 5/8.
  EXPECT_NEAR(m.mean_image_iou, 41.0 / 72.0, kTol);
  ASSERT_EQ(m.class_mean_image_iou.size(), 2u);
  EXPECT_NEAR(m.class_mean_image_iou[0], 23.0 / 36.0, kTol);
  EXPECT_NEAR(m.class_mean_image_iou[1], 5.0 / 8.0, kTol);
  // Worst first: b (0.25), a (0.708); d (0.75) beyond the 2 asked for.
  EXPECT_EQ(m.worst, std::vector<std::string>({"b", "a"}));
  EXPECT_EQ(ComputePerImageColorMetrics(images, names).worst, std::vector<std::string>({"b", "a", "d"}));

  const Json json = PerImageColorMetricsToJson(m, names);
  EXPECT_EQ(json["worst"], Json::array({"b", "a"}));
  EXPECT_FALSE(json["images"][1]["iou"].contains("ball"));
  EXPECT_NEAR(json["images"][1]["iou"]["cone"].get<double>(), 0.25, kTol);
  EXPECT_EQ(json["images"][1]["absent"], Json::array({"ball"}));
  EXPECT_TRUE(json["images"][2]["mean_iou"].is_null());
  EXPECT_NEAR(json["class_mean_image_iou"]["ball"].get<double>(), 5.0 / 8.0, kTol);
  EXPECT_NEAR(json["mean_image_iou"].get<double>(), 41.0 / 72.0, kTol);
  EXPECT_THROW(ComputePerImageColorMetrics(images, {"cone"}), std::invalid_argument);
}

}  // namespace
}  // namespace rovio
