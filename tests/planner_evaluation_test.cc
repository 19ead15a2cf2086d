// The map section's planning (eval/planner_comparison.h) on hand-made maps and
// true floor plans whose answers are worked out by hand: a 4 m x 3 m room
// (0.05 m walls on the grid's border) with one box, A* and the cell planner
// from (0.5, 1.5) to (3.5, 1.5), robot radius 0.18 m, 0.05 m cells.

#include "eval/planner_comparison.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/occupancy_grid.h"

namespace rovio {
namespace {

constexpr double kCell = 0.05;
constexpr double kRadius = 0.18;
constexpr int kCols = 80, kRows = 60;  // 4 m x 3 m
constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);

const Eigen::Vector2d kStart(0.5, 1.5), kGoal(3.5, 1.5);

FloorPlanTruth::Footprint Rectangle(const std::string& label, double x0, double y0, double x1, double y1) {
  return {label, {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

// The room's walls, exactly the grid's border cells; with the box
// [1.61, 2.39] x [1.11, 1.89] (its faces inside cells, not on their edges).
FloorPlanTruth Room(bool with_box) {
  FloorPlanTruth truth;
  truth.footprints.push_back(Rectangle("wall", 0.0, 0.0, 4.0, 0.05));
  truth.footprints.push_back(Rectangle("wall", 0.0, 2.95, 4.0, 3.0));
  truth.footprints.push_back(Rectangle("wall", 0.0, 0.0, 0.05, 3.0));
  truth.footprints.push_back(Rectangle("wall", 3.95, 0.0, 4.0, 3.0));
  if (with_box) truth.footprints.push_back(Rectangle("box", 1.61, 1.11, 2.39, 1.89));
  return truth;
}

struct Drawing {
  Drawing() : states(kRows, kCols, kFree) {
    Fill(0, 0, kCols - 1, 0).Fill(0, kRows - 1, kCols - 1, kRows - 1).Fill(0, 0, 0, kRows - 1).Fill(kCols - 1, 0, kCols - 1, kRows - 1);
  }
  // Cells col0..col1 x row0..row1 inclusive, occupied.
  Drawing& Fill(int col0, int row0, int col1, int row1) {
    states(cv::Rect(col0, row0, col1 - col0 + 1, row1 - row0 + 1)).setTo(kOccupied);
    return *this;
  }
  OccupancyGrid Grid() const { return OccupancyGrid::FromStates(GridGeometry{0.0, 0.0, kCell, kCols, kRows}, states); }
  cv::Mat1b states;
};

// The map of the box: the cells it touches (x 1.60-2.40, y 1.10-1.90: cols
// 32-47, rows 22-37) and one ring more, as a mapper's cells straddling a face:
// x 1.55-2.45, y 1.05-1.95.
OccupancyGrid MapWithBox() { return Drawing().Fill(31, 21, 48, 38).Grid(); }

// The shortest way around a rectangle for a disc of radius r, by hand: from
// the start tangent to the circle of radius r about the near top corner,
// along that arc, straight along the top, and the mirror image to the goal
// (start and goal on the box's horizontal centre line).
double AroundBoxLength(double x0, double x1, double top, const Eigen::Vector2d& start, double r) {
  const Eigen::Vector2d to_corner = Eigen::Vector2d(x0, top) - start;
  const double d = to_corner.norm();
  const double tangent = std::sqrt(d * d - r * r);
  const double turn = std::atan2(to_corner.y(), to_corner.x()) + std::asin(r / d);  // tangent direction to level
  return 2.0 * (tangent + r * turn) + (x1 - x0);
}

PlannerComparison Compare(const OccupancyGrid& map, const FloorPlanTruth& truth) {
  return ComparePlannersOnPairs(map, truth, {{{"start", kStart}, {"goal", kGoal}}}, kRadius);
}

TEST(PlannerEvaluationTest, BothPlannersGoRoundTheMappedBoxAndKeepTheRadiusFromTheTruth) {
  const PlannerComparison c = Compare(MapWithBox(), Room(true));
  ASSERT_EQ(c.pairs.size(), 1u);
  const PlannedPair& p = c.pairs[0];
  EXPECT_DOUBLE_EQ(p.straight_m, 3.0);
  // Around the mapped box (x 1.55-2.45, top 1.95): 3.359 m by hand.
  const double around_map = AroundBoxLength(1.55, 2.45, 1.95, kStart, kRadius);
  EXPECT_NEAR(around_map, 3.359, 0.001);
  ASSERT_EQ(p.runs.size(), 2u);
  EXPECT_EQ(p.runs[0].planner, "astar");
  EXPECT_EQ(p.runs[1].planner, "cells");
  for (const PlannerRun& r : p.runs) {
    SCOPED_TRACE(r.planner);
    ASSERT_TRUE(r.plan.ok()) << r.plan.message;
    // Two cells of discretisation either way.
    EXPECT_NEAR(r.plan.length_m, around_map, 0.10);
    // The planners keep r less (sqrt(2) - 1/2) cell from occupied squares
    // (tests/path_planner_test.cc), and the mapped box reaches at least 0.06 m
    // beyond the true one (1.61 - 1.55): so at least 0.134 + 0.06 > r from it.
    EXPECT_GE(r.map_clearance_m, kRadius - (std::sqrt(2.0) - 0.5) * kCell);
    EXPECT_GE(r.truth_distance_m, kRadius);
    EXPECT_FALSE(r.collides);
    EXPECT_GE(r.truth_distance_m, r.map_clearance_m);  // the map covers the truth
    EXPECT_GE(r.planning_ms, 0.0);
  }
  // The reference on the true floor plan: around the true box, 3.282 m by hand.
  ASSERT_TRUE(p.truth_plan.ok()) << p.truth_plan.message;
  const double around_truth = AroundBoxLength(1.61, 2.39, 1.89, kStart, kRadius);
  EXPECT_NEAR(around_truth, 3.282, 0.001);
  EXPECT_NEAR(p.truth_plan.length_m, around_truth, 0.10);

  const Json j = PlannerComparisonToJson(c);
  EXPECT_EQ(j["robot_radius_m"], kRadius);
  EXPECT_EQ(j["pairs"][0]["planners"]["astar"]["status"], "ok");
  EXPECT_EQ(j["pairs"][0]["planners"]["cells"]["collides"], false);
  EXPECT_EQ(j["summary"]["cells"]["ok"], 1);
  EXPECT_EQ(j["summary"]["astar"]["collides"], 0);
  EXPECT_FALSE(j.dump().find("planning_ms") != std::string::npos);  // times stay out of metrics.json
  EXPECT_EQ(PlanningTimesJson(c).size(), 2u);
}

TEST(PlannerEvaluationTest, AMapMissingTheBoxGivesPathsThroughItThatCollide) {
  const OccupancyGrid map = Drawing().Grid();  // the walls only
  const PlannerComparison c = Compare(map, Room(true));
  ASSERT_EQ(c.pairs.size(), 1u);
  const PlannedPair& p = c.pairs[0];
  for (const PlannerRun& r : p.runs) {
    SCOPED_TRACE(r.planner);
    ASSERT_TRUE(r.plan.ok()) << r.plan.message;
    // Nothing in the way on the map: the straight line, 3 m, along y = 1.5.
    EXPECT_NEAR(r.plan.length_m, 3.0, 1e-9);
    // Nearest occupied square: the left wall's face x = 0.05, 0.45 m from the start.
    EXPECT_NEAR(r.map_clearance_m, 0.45, 1e-9);
    // Through the true box (y 1.11-1.89 holds 1.5): distance 0, a collision,
    // found inside the box.
    EXPECT_DOUBLE_EQ(r.truth_distance_m, 0.0);
    EXPECT_TRUE(r.collides);
    EXPECT_GE(r.closest_xy.x(), 1.61);
    EXPECT_LE(r.closest_xy.x(), 2.39);
    EXPECT_NEAR(r.closest_xy.y(), 1.5, 1e-9);
  }
  // The way that would have been safe is longer than the one planned.
  ASSERT_TRUE(p.truth_plan.ok());
  EXPECT_NEAR(p.truth_plan.length_m, AroundBoxLength(1.61, 2.39, 1.89, kStart, kRadius), 0.10);
  const Json j = PlannerComparisonToJson(c);
  EXPECT_EQ(j["summary"]["astar"]["collides"], 1);
  EXPECT_EQ(j["summary"]["cells"]["collides"], 1);
  EXPECT_EQ(j["pairs"][0]["planners"]["astar"]["truth_distance_m"], 0.0);
}

TEST(PlannerEvaluationTest, PathDistanceIsSampledAlongEverySegment) {
  const FloorPlanTruth truth = Room(true);
  // Along y = 2.2, 0.31 m above the box's top face (1.89) and 0.75 m below the
  // top wall, then down to (3.5, 0.5): that leg stays 0.684 m from the box's
  // corner (2.39, 1.89) and ends 0.45 m from the right and bottom walls.
  Eigen::Vector2d closest;
  const double d = PathDistanceToFloorPlanM({{1.0, 2.2}, {3.0, 2.2}, {3.5, 0.5}}, truth, kCell, &closest);
  EXPECT_NEAR(d, 0.31, 1e-9);
  EXPECT_NEAR(closest.y(), 2.2, 1e-9);
  EXPECT_GE(closest.x(), 1.61 - 1e-9);
  EXPECT_LE(closest.x(), 2.39 + 1e-9);
  // A single point.
  EXPECT_NEAR(PathDistanceToFloorPlanM({{2.0, 0.5}}, truth, kCell), 0.45, 1e-9);  // bottom wall face y = 0.05
}

TEST(PlannerEvaluationTest, PairsFollowTheRule) {
  // The map: the walls, the box, and a closed ring of cells (x 3.0-3.8, y 0.3-1.1)
  // the truth does not have: free inside on the map, unreachable there.
  Drawing drawing;
  drawing.Fill(31, 21, 48, 38);
  drawing.Fill(60, 6, 75, 6).Fill(60, 21, 75, 21).Fill(60, 6, 60, 21).Fill(75, 6, 75, 21);
  const OccupancyGrid map = drawing.Grid();
  const FloorPlanTruth truth = Room(true);
  // Station 2 stands within the radius of the box: not a candidate.
  const std::vector<PlanningEndpoint> stations = {
      {"station 0", {0.5, 2.5}}, {"station 1", {3.4, 2.5}}, {"station 2", {2.0, 2.0}}};
  const std::vector<Eigen::Vector2d> viewpoints = {{0.5, 2.5}, {3.4, 2.5}};
  PlanningPairOptions options;
  options.max_pairs = 5;
  const std::vector<PlanningPair> pairs = ChoosePlanningPairs(map, truth, stations, viewpoints, options);
  ASSERT_FALSE(pairs.empty());
  EXPECT_LE(pairs.size(), 5u);
  EXPECT_EQ(pairs[0].start.label, "station 0");
  EXPECT_EQ(pairs[0].goal.label, "station 1");
  const cv::Mat1b blocked = InflatedObstacles(map, kRadius, false);
  for (size_t i = 0; i < pairs.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_GE((pairs[i].goal.xy - pairs[i].start.xy).norm(), 1.0);
    for (const PlanningEndpoint& e : {pairs[i].start, pairs[i].goal}) {
      EXPECT_NE(e.label, "station 2");
      EXPECT_EQ(blocked(map.geometry().CellOf(e.xy)), 0) << e.label;  // the robot fits there on the map
      EXPECT_GE(DistanceToFloorPlanM(e.xy, truth), kRadius) << e.label;
      // Not inside the ring: nothing there is reachable from station 0.
      EXPECT_FALSE(e.xy.x() > 3.0 && e.xy.x() < 3.8 && e.xy.y() > 0.3 && e.xy.y() < 1.1) << e.label;
      if (i > 0) {  // lattice points: multiples of 0.25 m, radius + 0.10 m clear of the truth
        EXPECT_NEAR(std::remainder(e.xy.x(), 0.25), 0.0, 1e-9);
        EXPECT_NEAR(std::remainder(e.xy.y(), 0.25), 0.0, 1e-9);
        EXPECT_GE(DistanceToFloorPlanM(e.xy, truth), kRadius + 0.10) << e.label;
      }
    }
  }
  // The first lattice point drawn is the candidate farthest from both stations
  // ((0.5, 2.5), (3.4, 2.5)): on the lowest candidate row, y = 0.5 (0.28 m clear
  // of the bottom wall's face at 0.05), by hand (2.0, 0.5), 2.441 m from station 1
  // ((3.5, 0.5), farther, is inside the ring).
  ASSERT_GT(pairs.size(), 1u);
  EXPECT_NEAR(pairs[1].start.xy.x(), 2.0, 1e-9);
  EXPECT_NEAR(pairs[1].start.xy.y(), 0.5, 1e-9);
  // Deterministic.
  const std::vector<PlanningPair> again = ChoosePlanningPairs(map, truth, stations, viewpoints, options);
  ASSERT_EQ(again.size(), pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(again[i].start.xy, pairs[i].start.xy);
    EXPECT_EQ(again[i].goal.xy, pairs[i].goal.xy);
  }
}

}  // namespace
}  // namespace rovio
