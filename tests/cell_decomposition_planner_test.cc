// The cell-decomposition planner (core/cell_decomposition_planner.h) on
// hand-drawn maps with routes worked out by hand, the shared path clearance,
// and `rovio-mapper plan --planner cells|astar` on a hand-written map.yaml/pgm.
// Cells are 0.125 m (exact in binary); the robot radius is 0.2 m unless a test
// says otherwise.

#include "core/cell_decomposition_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/json_fields.h"
#include "core/path_planner.h"
#include "tests/command_line_util.h"
#include "tests/map_drawing_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

constexpr double kCell = kMapCell;
constexpr double kRadius = 0.2;
const double kSqrt2 = std::sqrt(2.0);

Eigen::Vector2d Centre(int col, int row) { return Eigen::Vector2d((col + 0.5) * kCell, (row + 0.5) * kCell); }

CellPlannerOptions Options(double radius = kRadius) {
  CellPlannerOptions options;
  options.planner.robot_radius_m = radius;
  return options;
}

double DistanceToCell(const Eigen::Vector2d& p, const cv::Point& cell) {
  const double dx = std::max({cell.x * kCell - p.x(), 0.0, p.x() - (cell.x + 1) * kCell});
  const double dy = std::max({cell.y * kCell - p.y(), 0.0, p.y() - (cell.y + 1) * kCell});
  return std::hypot(dx, dy);
}

// Every segment clear on the inflated grid, and (sampled every 1 cm) no point of
// the path nearer an occupied cell than the inflated grid allows a cell centre:
// clearance >= r less (sqrt(2) - 1/2) cell (as tests/path_planner_test.cc argues).
void ExpectPathAvoidsObstacles(const OccupancyGrid& grid, const PathPlan& plan, double radius) {
  const cv::Mat1b inflated = InflatedObstacles(grid, radius, false);
  const cv::Mat1b states = grid.States();
  double nearest = 1e9;
  for (size_t i = 1; i < plan.waypoints.size(); ++i) {
    const Eigen::Vector2d a = plan.waypoints[i - 1], b = plan.waypoints[i];
    EXPECT_TRUE(SegmentIsClear(grid.geometry(), inflated, a, b)) << "segment " << i << ": " << a.transpose() << " -> "
                                                                  << b.transpose();
    const int samples = std::max(1, static_cast<int>((b - a).norm() / 0.01));
    for (int s = 0; s <= samples; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / samples);
      for (int row = 0; row < states.rows; ++row) {
        for (int col = 0; col < states.cols; ++col) {
          if (states(row, col) == kOccupied) nearest = std::min(nearest, DistanceToCell(p, {col, row}));
        }
      }
    }
  }
  EXPECT_GE(nearest, radius - kCell * (kSqrt2 - 0.5));
}

// Where the path crosses the vertical line x (the first crossing), or NaN.
double CrossingY(const PathPlan& plan, double x) {
  for (size_t i = 1; i < plan.waypoints.size(); ++i) {
    const Eigen::Vector2d a = plan.waypoints[i - 1], b = plan.waypoints[i];
    if ((a.x() - x) * (b.x() - x) <= 0.0 && a.x() != b.x()) return a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
  }
  return std::nan("");
}

// A 5 m x 3.75 m room (40 x 30 cells), free to its edge, with a box on cells
// 15..24 x 10..19 (x in [1.875, 3.125), y in [1.25, 2.5)) and a robot of radius
// 0. The polygon is the box a quarter cell larger: x in [1.84375, 3.15625], y in
// [1.21875, 2.53125]. The sweep stops at the map's edges (0, 5) and the box's
// sides: left of the box one cell of the room's height, right of it another,
// under it and over it one each; each of the last two meets each of the first
// two on a side of the box.
TEST(FreeSpaceDecompositionTest, BoxInARoomIsFourTrapezoidsByHand) {
  MapDrawing map(40, 30);
  map.Fill(15, 10, 24, 19, kOccupied);
  CellPlannerOptions options = Options(0.0);
  options.planner.unknown_is_free = true;
  const FreeSpaceDecomposition d = DecomposeFreeSpace(map.Grid(), options);
  ASSERT_EQ(d.polygons.size(), 1u);
  EXPECT_EQ(d.polygons[0].size(), 4u);
  ASSERT_EQ(d.cells.size(), 4u);
  ASSERT_EQ(d.borders.size(), 4u);
  const double box_x0 = 1.84375, box_x1 = 3.15625, box_y0 = 1.21875, box_y1 = 2.53125;
  int left = 0, right = 0, under = 0, over = 0;
  for (const TrapezoidCell& c : d.cells) {
    EXPECT_EQ(c.bottom0_m, c.bottom1_m);  // all edges horizontal here
    EXPECT_EQ(c.top0_m, c.top1_m);
    if (c.x0_m == 0.0 && c.x1_m == box_x0 && c.bottom0_m == 0.0 && c.top0_m == 3.75) ++left;
    if (c.x0_m == box_x1 && c.x1_m == 5.0 && c.bottom0_m == 0.0 && c.top0_m == 3.75) ++right;
    if (c.x0_m == box_x0 && c.x1_m == box_x1 && c.bottom0_m == 0.0 && c.top0_m == box_y0) ++under;
    if (c.x0_m == box_x0 && c.x1_m == box_x1 && c.bottom0_m == box_y1 && c.top0_m == 3.75) ++over;
    EXPECT_EQ(c.borders.size(), 2u);
  }
  EXPECT_EQ(left + right + under + over, 4) << left << right << under << over;
  EXPECT_EQ(left * right * under * over, 1);
  for (const CellBorder& b : d.borders) {
    EXPECT_TRUE(b.x_m == box_x0 || b.x_m == box_x1) << b.x_m;
    const bool low = b.y0_m == 0.0 && b.y1_m == box_y0;
    const bool high = b.y0_m == box_y1 && b.y1_m == 3.75;
    EXPECT_TRUE(low || high) << b.y0_m << " " << b.y1_m;
  }
  // The waypoints: the borders' midpoints.
  EXPECT_TRUE(d.borders[0].midpoint().isApprox(Eigen::Vector2d(d.borders[0].x_m, 0.5 * (d.borders[0].y0_m + d.borders[0].y1_m))));
}

// Dijkstra must keep the cheapest way to each waypoint, not the first found.
// The box in a room of BoxInARoomIsFourTrapezoidsByHand (r = 0, its four cells
// and borders worked out there): the waypoints are the borders' midpoints, low
// ones at y = 1.21875 / 2 = 0.609375, high ones at y = (2.53125 + 3.75) / 2 =
// 3.140625, on x = 1.84375 (left, L) and x = 3.15625 (right, R). Start
// (0.9375, 3.1875) high in the left cell, goal (3.3125, 0.5625) low in the
// right cell. Without smoothing the path is the midpoints' polyline:
//  - under the box: |start - L low| + 1.3125 + |R low - goal| =
//    hypot(0.90625, 2.578125) + 1.3125 + hypot(0.15625, 0.046875) = 4.2084 m;
//  - over it: |start - L high| + 1.3125 + |R high - goal| =
//    hypot(0.90625, 0.046875) + 1.3125 + hypot(0.15625, 2.578125) = 4.8028 m.
// The search order meets the goal over the box first: L high (0.907 m) and then
// R high (2.220 m) are settled before L low (2.733 m), and R high reaches the
// goal (4.803 m) and R low (4.751 m) before the way under the box gets there
// (R low at 4.045 m, the goal at 4.208 m). With smoothing the path stays under
// the box (it crosses x = 2.5 below y = 1.21875).
TEST(CellPlannerTest, DijkstraKeepsTheCheaperOfTwoWaysToTheGoal) {
  MapDrawing map(40, 30);
  map.Fill(15, 10, 24, 19, kOccupied);
  CellPlannerOptions options = Options(0.0);
  options.planner.unknown_is_free = true;
  const Eigen::Vector2d start = Centre(7, 25), goal = Centre(26, 4);
  const double under = std::hypot(0.90625, 2.578125) + 1.3125 + std::hypot(0.15625, 0.046875);
  const double over = std::hypot(0.90625, 0.046875) + 1.3125 + std::hypot(0.15625, 2.578125);
  ASSERT_LT(under, over);
  options.planner.shortcut = false;
  const PathPlan midpoints = PlanPathByCells(map.Grid(), start, goal, options);
  ASSERT_TRUE(midpoints.ok()) << midpoints.message;
  ASSERT_EQ(midpoints.waypoints.size(), 4u);
  EXPECT_TRUE(midpoints.waypoints[1].isApprox(Eigen::Vector2d(1.84375, 0.609375)));
  EXPECT_TRUE(midpoints.waypoints[2].isApprox(Eigen::Vector2d(3.15625, 0.609375)));
  EXPECT_NEAR(midpoints.length_m, under, 1e-9);
  options.planner.shortcut = true;
  const PathPlan smoothed = PlanPathByCells(map.Grid(), start, goal, options);
  ASSERT_TRUE(smoothed.ok()) << smoothed.message;
  EXPECT_LT(CrossingY(smoothed, 2.5), 1.21875);
  EXPECT_LE(smoothed.length_m, under + 1e-9);
}

// A straight corridor (walls on rows 0 and 8): one cell, start and goal in it,
// the straight line between them.
TEST(CellPlannerTest, CorridorIsTheStraightLine) {
  MapDrawing map(40, 9);
  map.Fill(0, 0, 39, 0, kOccupied).Fill(0, 8, 39, 8, kOccupied);
  for (bool shortcut : {false, true}) {
    CellPlannerOptions options = Options();
    options.planner.shortcut = shortcut;
    const PathPlan plan = PlanPathByCells(map.Grid(), Centre(3, 4), Centre(36, 4), options);
    ASSERT_TRUE(plan.ok()) << plan.message;
    EXPECT_TRUE(plan.message.empty());
    ASSERT_EQ(plan.waypoints.size(), 2u);
    EXPECT_TRUE(plan.waypoints.front().isApprox(Centre(3, 4)));
    EXPECT_TRUE(plan.waypoints.back().isApprox(Centre(36, 4)));
    EXPECT_NEAR(plan.length_m, 33 * kCell, 1e-12);
    // 3.5 cells from each wall's cell square.
    EXPECT_NEAR(PathClearance(map.Grid(), plan.waypoints), 3.5 * kCell, 1e-12);
  }
}

// A 5 m x 5 m room split by a wall at x in [2.5, 2.625) with a 1 m door at y in
// [3.25, 4.25). From (1.06, 1.06) to (4.06, 1.06) the way is through the door,
// round the corner of its lower jamb (2.5..2.625, 3.25). Hand length: the
// polyline that keeps exactly r above the jamb, via (2.5, 3.45) and
// (2.625, 3.45): 2 hypot(1.4375, 2.3875) + 0.125 = 5.699 m. No path is shorter
// than the one through the jamb's corners themselves (5.360 m); the planner keeps
// a little more than r (whole inflated cells, the polygons a quarter cell beyond
// them): within 6 % over.
TEST(CellPlannerTest, RoomWithOneDoorGoesThroughTheDoor) {
  MapDrawing map(40, 40);
  map.Border().Fill(20, 0, 20, 39, kOccupied).Fill(20, 26, 20, 33, kFree);
  const OccupancyGrid grid = map.Grid();
  const PathPlan plan = PlanPathByCells(grid, Centre(8, 8), Centre(32, 8), Options());
  ASSERT_TRUE(plan.ok()) << plan.message;
  const double hand = 2.0 * std::hypot(1.4375, 2.3875) + 0.125;
  EXPECT_GE(plan.length_m, 2.0 * std::hypot(1.4375, 2.1875) + 0.125);
  EXPECT_LE(plan.length_m, 1.06 * hand);
  const double door_y = CrossingY(plan, 20.5 * kCell);
  EXPECT_GE(door_y, 3.25 + kRadius - kCell) << door_y;
  EXPECT_LE(door_y, 4.25 - kRadius + kCell) << door_y;
  ExpectPathAvoidsObstacles(grid, plan, kRadius);
}

// A 6 m x 4 m maze: a wall at x in [3.0, 3.125) with two doors, A at y in
// [1.0, 2.0) and B at y in [2.75, 3.75); start (0.81, 0.56), goal (5.31, 0.56).
// Through A, hand length (r above A's lower jamb, via (3.0, 1.2) and
// (3.125, 1.2)): 2 hypot(2.1875, 0.6375) + 0.125 = 4.682 m. Through B no path is
// shorter than via B's lower jamb corners: 2 hypot(2.1875, 2.1875) + 0.125 =
// 6.312 m. The planner must take A, within 5 % of the hand length (it keeps a
// little more than r from the jamb, and greedy smoothing is not exactly taut).
TEST(CellPlannerTest, MazeTakesTheShorterOfTwoRoutes) {
  MapDrawing map(48, 32);
  map.Border().Fill(24, 0, 24, 31, kOccupied).Fill(24, 8, 24, 15, kFree).Fill(24, 22, 24, 29, kFree);
  const OccupancyGrid grid = map.Grid();
  for (bool reversed : {false, true}) {
    const Eigen::Vector2d start = reversed ? Centre(42, 4) : Centre(6, 4);
    const Eigen::Vector2d goal = reversed ? Centre(6, 4) : Centre(42, 4);
    const PathPlan plan = PlanPathByCells(grid, start, goal, Options());
    ASSERT_TRUE(plan.ok()) << plan.message;
    const double hand = 2.0 * std::hypot(2.1875, 0.6375) + 0.125;
    EXPECT_LT(plan.length_m, 2.0 * std::hypot(2.1875, 2.1875) + 0.125);
    EXPECT_GE(plan.length_m, hand - 0.05);
    EXPECT_LE(plan.length_m, 1.05 * hand);
    const double door_y = CrossingY(plan, 24.5 * kCell);
    EXPECT_GE(door_y, 1.0 + kRadius - kCell) << door_y;
    EXPECT_LE(door_y, 2.0 - kRadius + kCell) << door_y;
    ExpectPathAvoidsObstacles(grid, plan, kRadius);
  }
  // With door A closed the way is through B: no shorter than B's bound.
  map.Fill(24, 8, 24, 15, kOccupied);
  const PathPlan through_b = PlanPathByCells(map.Grid(), Centre(6, 4), Centre(42, 4), Options());
  ASSERT_TRUE(through_b.ok()) << through_b.message;
  EXPECT_GE(through_b.length_m, 2.0 * std::hypot(2.1875, 2.1875) + 0.125);
  const double door_y = CrossingY(through_b, 24.5 * kCell);
  EXPECT_GE(door_y, 2.75 + kRadius - kCell) << door_y;
  ExpectPathAvoidsObstacles(map.Grid(), through_b, kRadius);
}

// Dijkstra weighs lengths, not cells: a 6 m x 4 m room with a block on cells
// 12..35 x 8..23 (x in [1.5, 4.5), y in [1.0, 3.0)); start (0.56, 1.56) left of
// it, goal (5.44, 1.56) right of it. Under the block the corridor's floor has
// 1-cell teeth (the robot still fits between them and the block: y in [0.45,
// 0.8]), which cut that way into many cells; over it the way is clear but
// longer. Under, hand length (r under the block's lower corners, via (1.5, 0.8)
// and (4.5, 0.8)): 3 + 2 hypot(0.9375, 0.7625) = 5.417 m; over, no path is
// shorter than via its upper corners: 3 + 2 hypot(0.9375, 1.4375) = 6.432 m.
TEST(CellPlannerTest, ShorterRouteWinsOverFewerCells) {
  MapDrawing map(48, 32);
  map.Border().Fill(12, 8, 35, 23, kOccupied);
  for (int col = 14; col <= 34; col += 4) map.Fill(col, 1, col, 1, kOccupied);
  const OccupancyGrid grid = map.Grid();
  const PathPlan plan = PlanPathByCells(grid, Centre(4, 12), Centre(43, 12), Options());
  ASSERT_TRUE(plan.ok()) << plan.message;
  const double hand = 3.0 + 2.0 * std::hypot(0.9375, 0.7625);
  EXPECT_LT(plan.length_m, 3.0 + 2.0 * std::hypot(0.9375, 1.4375));
  EXPECT_GE(plan.length_m, hand - 0.05);
  EXPECT_LE(plan.length_m, 1.05 * hand);
  EXPECT_LT(CrossingY(plan, 3.0), 1.0);  // under the block
  ExpectPathAvoidsObstacles(grid, plan, kRadius);
  // Without smoothing too: the midpoints' route under the block is the shorter one.
  CellPlannerOptions raw = Options();
  raw.planner.shortcut = false;
  const PathPlan midpoints = PlanPathByCells(grid, Centre(4, 12), Centre(43, 12), raw);
  ASSERT_TRUE(midpoints.ok()) << midpoints.message;
  EXPECT_LT(CrossingY(midpoints, 3.0), 1.0);
  ExpectPathAvoidsObstacles(grid, midpoints, kRadius);
}

// Boxes of several sizes in a room: every path between free points avoids the
// inflated obstacles, segment by segment.
TEST(CellPlannerTest, NoPathCrossesAnInflatedObstacle) {
  MapDrawing map(48, 40);
  map.Border().Fill(8, 8, 13, 17, kOccupied).Fill(20, 20, 30, 24, kOccupied).Fill(36, 8, 38, 30, kOccupied);
  map.Fill(10, 30, 15, 33, kOccupied).Fill(24, 10, 27, 12, kOccupied);
  const OccupancyGrid grid = map.Grid();
  const std::vector<Eigen::Vector2d> points = {Centre(4, 4),   Centre(4, 35), Centre(17, 12), Centre(25, 30),
                                               Centre(42, 8),  Centre(43, 28), Centre(25, 6),  Centre(30, 36)};
  int planned = 0;
  for (const Eigen::Vector2d& a : points) {
    for (const Eigen::Vector2d& b : points) {
      if (a == b) continue;
      const PathPlan plan = PlanPathByCells(grid, a, b, Options());
      ASSERT_TRUE(plan.ok()) << plan.message;  // every gap left open is at least 0.625 m wide
      EXPECT_TRUE(PlanPath(grid, a, b, Options().planner).ok());
      EXPECT_GE(plan.length_m, (b - a).norm() - 1e-12);
      ExpectPathAvoidsObstacles(grid, plan, kRadius);
      ++planned;
    }
  }
  EXPECT_EQ(planned, 56);
}

TEST(CellPlannerTest, WallAcrossTheMapIsNoPath) {
  MapDrawing map(40, 20);
  map.Fill(20, 0, 20, 19, kOccupied);
  const PathPlan plan = PlanPathByCells(map.Grid(), Centre(5, 10), Centre(35, 10), Options());
  EXPECT_EQ(plan.status, PlanStatus::kNoPath);
  EXPECT_TRUE(plan.waypoints.empty());
  EXPECT_NE(plan.message.find("no path from (0.6875, 1.3125) to (4.4375, 1.3125)"), std::string::npos)
      << plan.message;
  // A door narrower than the robot: 3 cells (0.375 m) for r = 0.2 is closed, 8 cells are open.
  map.Fill(20, 9, 20, 11, kFree);
  EXPECT_EQ(PlanPathByCells(map.Grid(), Centre(5, 10), Centre(35, 10), Options()).status, PlanStatus::kNoPath);
  map.Fill(20, 6, 20, 13, kFree);
  EXPECT_TRUE(PlanPathByCells(map.Grid(), Centre(5, 10), Centre(35, 10), Options()).ok());
}

// The same statuses and messages as A* (tests/path_planner_test.cc FailuresSayWhy).
TEST(CellPlannerTest, FailuresSayWhyLikeAStar) {
  MapDrawing map(30, 30);
  map.Fill(19, 19, 25, 25, kOccupied).Fill(20, 20, 24, 24, kFree);  // a closed box
  map.Fill(5, 20, 5, 20, kOccupied);
  const OccupancyGrid grid = map.Grid();
  const Eigen::Vector2d start = Centre(5, 5);
  const auto both = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const PathPlan cells = PlanPathByCells(grid, a, b, Options());
    PlannerOptions astar;
    astar.robot_radius_m = kRadius;
    EXPECT_EQ(cells.status, PlanPath(grid, a, b, astar).status);
    return cells;
  };
  EXPECT_EQ(both(start, Centre(22, 22)).status, PlanStatus::kNoPath);
  const PathPlan in_wall = both(Centre(5, 20), start);
  EXPECT_EQ(in_wall.status, PlanStatus::kStartBlocked);
  EXPECT_NE(in_wall.message.find("occupied"), std::string::npos) << in_wall.message;
  const PathPlan goal_in_wall = both(start, Centre(19, 22));
  EXPECT_EQ(goal_in_wall.status, PlanStatus::kGoalBlocked);
  const PathPlan near_wall = both(start, Centre(6, 20));
  EXPECT_EQ(near_wall.status, PlanStatus::kGoalBlocked);
  EXPECT_NE(near_wall.message.find("radius"), std::string::npos) << near_wall.message;
  EXPECT_EQ(both(start, {-1.0, 1.0}).status, PlanStatus::kGoalOutside);
  EXPECT_EQ(both({1.0, 10.0}, start).status, PlanStatus::kStartOutside);
  EXPECT_EQ(ThrowsInputError([&] { PlanPathByCells(grid, {std::nan(""), 0.0}, start, Options()); }).field(), "start");
  EXPECT_EQ(ThrowsInputError([&] { PlanPathByCells(grid, start, start, Options(-1.0)); }).field(),
            "planner.robot_radius_m");
  CellPlannerOptions loose = Options();
  loose.polygon_tolerance_cells = 1.5;
  EXPECT_EQ(ThrowsInputError([&] { PlanPathByCells(grid, start, start, loose); }).field(),
            "planner.polygon_tolerance_cells");
}

TEST(CellPlannerTest, UnknownCellsBlockOrNotByOption) {
  MapDrawing map(40, 9, kUnknown);
  map.Fill(0, 0, 9, 8, kFree).Fill(30, 0, 39, 8, kFree);
  const OccupancyGrid grid = map.Grid();
  CellPlannerOptions options = Options();
  EXPECT_EQ(PlanPathByCells(grid, Centre(4, 4), Centre(35, 4), options).status, PlanStatus::kNoPath);
  EXPECT_EQ(PlanPathByCells(grid, Centre(4, 4), Centre(20, 4), options).status, PlanStatus::kGoalBlocked);
  options.planner.unknown_is_free = true;
  const PathPlan through = PlanPathByCells(grid, Centre(4, 4), Centre(35, 4), options);
  ASSERT_TRUE(through.ok()) << through.message;
  EXPECT_NEAR(through.length_m, 31 * kCell, 1e-12);  // nothing blocks: the straight line
  EXPECT_TRUE(std::isinf(PathClearance(grid, through.waypoints)));  // no occupied cell at all
}

// PathClearance: exact distances to cell squares worked out by hand.
TEST(PathClearanceTest, DistancesToCellSquaresByHand) {
  MapDrawing map(30, 30);
  map.Fill(10, 10, 10, 10, kOccupied);  // x, y in [1.25, 1.375]
  const OccupancyGrid grid = map.Grid();
  EXPECT_NEAR(PathClearance(grid, {{0.0, 2.0}, {3.0, 2.0}}), 2.0 - 1.375, 1e-12);     // above the square
  EXPECT_NEAR(PathClearance(grid, {{0.5, 0.5}, {1.0, 1.0}}), std::hypot(0.25, 0.25), 1e-12);  // to its corner
  EXPECT_NEAR(PathClearance(grid, {{1.0, 0.0}, {1.0, 3.0}, {3.0, 3.0}}), 0.25, 1e-12);  // first leg, to its side
  EXPECT_EQ(PathClearance(grid, {{1.0, 1.3}, {2.0, 1.3}}), 0.0);  // through it
  EXPECT_NEAR(PathClearance(grid, {{1.0, 2.0}}), std::hypot(0.25, 0.625), 1e-12);  // one point
  EXPECT_TRUE(std::isinf(PathClearance(MapDrawing(5, 5).Grid(), {{0.1, 0.1}, {0.5, 0.5}})));
}

// --- rovio-mapper plan --planner cells|astar on a hand-written map ----------------

// A 3 m x 1 m map of 0.1 m cells (30 x 10), occupied border, a full wall at
// x in [2.0, 2.1) (col 20); the PGM's first row is the max-y row.
void WriteWalledMap(const fs::path& dir) {
  std::string pixels;
  for (int image_row = 0; image_row < 10; ++image_row) {
    const int row = 9 - image_row;
    for (int col = 0; col < 30; ++col) {
      const bool occupied = row == 0 || row == 9 || col == 0 || col == 29 || col == 20;
      pixels += static_cast<char>(occupied ? 0 : 254);
    }
  }
  WriteText(dir / "map.pgm", "P5\n30 10\n255\n" + pixels);
  WriteText(dir / "map.yaml",
            "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
            "free_thresh: 0.196\n");
}

class PlanCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = AppBinary("rovio-mapper");
    ASSERT_TRUE(fs::exists(binary_)) << binary_;
    WriteWalledMap(scratch_.path());
  }
  CommandResult Plan(const std::string& args) const {
    return RunCommand(binary_, "plan --map " + ShellQuote((scratch_.path() / "map.yaml").string()) + " " + args,
                      scratch_.path());
  }
  fs::path binary_;
  ScopedTestFolder scratch_{"rovio_plan_cells"};
};

// From (0.5, 0.5) to (1.5, 0.5): the straight line, 1.0 m; its nearest occupied
// squares are the walls of rows 0 and 9, 0.4 m away (the wall at col 20 is 0.5 m
// from the goal). Both planners.
TEST_F(PlanCommandTest, BothPlannersPrintLengthClearanceAndTime) {
  for (const std::string planner : {"cells", "astar"}) {
    const CommandResult r = Plan("--from 0.5,0.5 --to 1.5,0.5 --planner " + planner);
    ASSERT_EQ(r.code, 0) << planner << ": " << r.err;
    const Json out = Json::parse(r.out);
    EXPECT_EQ(out.at("planner"), planner);
    EXPECT_NEAR(out.at("length_m").get<double>(), 1.0, 1e-9) << planner;
    EXPECT_NEAR(out.at("clearance_m").get<double>(), 0.4, 1e-9) << planner;
    EXPECT_GE(out.at("planning_ms").get<double>(), 0.0);
    ASSERT_EQ(out.at("waypoints").size(), 2u) << r.out;
    EXPECT_NEAR(out.at("waypoints")[0][0].get<double>(), 0.5, 1e-12);
    EXPECT_NEAR(out.at("waypoints")[1][0].get<double>(), 1.5, 1e-12);
  }
  // A* stays the default.
  const CommandResult r = Plan("--from 0.5,0.5 --to 1.5,0.5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Json::parse(r.out).at("planner"), "astar");
}

// No path and a start in the wall: exit 3, one line naming the reason, as for A*.
TEST_F(PlanCommandTest, NoPathAndBlockedStartExitThree) {
  for (const std::string planner : {"cells", "astar"}) {
    const CommandResult none = Plan("--from 0.5,0.5 --to 2.5,0.5 --planner " + planner);
    EXPECT_EQ(none.code, 3) << planner << ": " << none.err;
    EXPECT_EQ(LineCount(none.err), 1u) << none.err;
    EXPECT_TRUE(Contains(none.err, "no path from (0.5, 0.5) to (2.5, 0.5)")) << none.err;
    EXPECT_TRUE(none.out.empty()) << none.out;
    const CommandResult in_wall = Plan("--from 2.05,0.5 --to 0.5,0.5 --planner " + planner);
    EXPECT_EQ(in_wall.code, 3) << planner;
    EXPECT_TRUE(Contains(in_wall.err, "start (2.05, 0.5) is in an occupied cell")) << in_wall.err;
    const CommandResult outside = Plan("--from 0.5,0.5 --to 5,0.5 --planner " + planner);
    EXPECT_EQ(outside.code, 3) << planner;
    EXPECT_TRUE(Contains(outside.err, "outside the map")) << outside.err;
  }
}

// An unknown planner is the option's error (the map exists and is valid).
TEST_F(PlanCommandTest, BogusPlannerIsRejectedByTheOptionCheck) {
  const CommandResult r = Plan("--from 0.5,0.5 --to 1.5,0.5 --planner bogus");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(LineCount(r.err), 1u) << r.err;
  EXPECT_TRUE(Contains(r.err, "--planner")) << r.err;
  EXPECT_TRUE(Contains(r.err, "bogus")) << r.err;
  EXPECT_FALSE(Contains(r.err, "map.yaml")) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace rovio
