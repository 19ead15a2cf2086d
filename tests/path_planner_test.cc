// Path planner and navigation rule on hand-made maps, against path lengths,
// gap geometry and free lengths worked out by hand. Cells are 0.125 m (exact in
// binary); the robot radius is 0.2 m unless a test says otherwise.

#include "core/path_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/navigation.h"
#include "tests/map_drawing_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

constexpr double kCell = kMapCell;
constexpr double kRadius = 0.2;
const double kSqrt2 = std::sqrt(2.0);

Eigen::Vector2d Centre(int col, int row) { return Eigen::Vector2d((col + 0.5) * kCell, (row + 0.5) * kCell); }

PlannerOptions Options(bool shortcut = true, double radius = kRadius) {
  PlannerOptions options;
  options.robot_radius_m = radius;
  options.shortcut = shortcut;
  return options;
}

double DistanceToCell(const Eigen::Vector2d& p, const cv::Point& cell) {
  const double dx = std::max({cell.x * kCell - p.x(), 0.0, p.x() - (cell.x + 1) * kCell});
  const double dy = std::max({cell.y * kCell - p.y(), 0.0, p.y() - (cell.y + 1) * kCell});
  return std::hypot(dx, dy);
}

TEST(ClearanceMapTest, DistancesToOneObstacleByHand) {
  MapDrawing map(9, 9);
  map.Fill(4, 4, 4, 4, kOccupied);
  const cv::Mat1f clearance = ClearanceMap(map.Grid(), /*unknown_is_free=*/true);
  EXPECT_NEAR(clearance(4, 7), 2.5 * kCell, 1e-6);  // 3 cells along the row, less half a cell
  EXPECT_NEAR(clearance(8, 7), 4.5 * kCell, 1e-6);  // (3, 4): 5 cells
  EXPECT_NEAR(clearance(4, 4), -0.5 * kCell, 1e-6);
  // With unknown blocking, the world beyond the edge is one cell past the last column.
  const cv::Mat1f edged = ClearanceMap(MapDrawing(9, 9).Grid(), false);
  EXPECT_NEAR(edged(4, 8), 0.5 * kCell, 1e-6);
  EXPECT_NEAR(edged(4, 4), 4.5 * kCell, 1e-6);
  EXPECT_TRUE(std::isinf(ClearanceMap(MapDrawing(9, 9).Grid(), true)(4, 4)));
}

TEST(PathPlannerTest, StraightCorridorHasTheHandLength) {
  MapDrawing map(40, 9);
  map.Fill(0, 0, 39, 0, kOccupied).Fill(0, 8, 39, 8, kOccupied);  // walls along x
  for (bool shortcut : {false, true}) {
    const PathPlan plan = PlanPath(map.Grid(), Centre(2, 4), Centre(37, 4), Options(shortcut));
    ASSERT_TRUE(plan.ok()) << plan.message;
    EXPECT_TRUE(plan.message.empty());
    ASSERT_EQ(plan.waypoints.size(), 2u);  // collinear cells dropped
    EXPECT_TRUE(plan.waypoints.front().isApprox(Centre(2, 4)));
    EXPECT_TRUE(plan.waypoints.back().isApprox(Centre(37, 4)));
    EXPECT_NEAR(plan.length_m, 35 * kCell, 1e-12);
  }
}

TEST(PathPlannerTest, DiagonalStepsCostSqrtTwo) {
  const OccupancyGrid open = MapDrawing(20, 20).Grid();
  // 10 cells along x and 5 along y: 5 diagonal and 5 straight steps on the grid...
  const PathPlan grid_path = PlanPath(open, Centre(2, 2), Centre(12, 7), Options(false));
  ASSERT_TRUE(grid_path.ok()) << grid_path.message;
  EXPECT_NEAR(grid_path.length_m, (5 * kSqrt2 + 5) * kCell, 1e-9);
  // ... and the straight line once shortcut.
  const PathPlan shortcut = PlanPath(open, Centre(2, 2), Centre(12, 7), Options(true));
  ASSERT_TRUE(shortcut.ok());
  EXPECT_EQ(shortcut.waypoints.size(), 2u);
  EXPECT_NEAR(shortcut.length_m, std::sqrt(125.0) * kCell, 1e-9);
}

// A 30 x 30 room with a wall along row 15 (y in [1.875, 2.0)) and a gap of cols
// gap0..gap1 in it.
MapDrawing WallWithGap(int gap0, int gap1) {
  MapDrawing map(30, 30);
  map.Fill(0, 15, 29, 15, kOccupied).Fill(gap0, 15, gap1, 15, kFree);
  return map;
}

TEST(PathPlannerTest, WallWithAGapForcesThePathThroughIt) {
  // Gap: cols 20..25, x in [2.5, 3.25). The robot's centre may only be in cells
  // with clearance >= 0.2 m: min(c - 19, 26 - c) cells - 0.5 >= 1.6, so cols 22 and
  // 23, x in [2.75, 3.0).
  const MapDrawing map = WallWithGap(20, 25);
  const Eigen::Vector2d start = Centre(5, 5), goal = Centre(5, 25);
  for (bool shortcut : {false, true}) {
    const PathPlan plan = PlanPath(map.Grid(), start, goal, Options(shortcut));
    ASSERT_TRUE(plan.ok()) << plan.message;
    // A line through the wall row that no waypoint (start, goal, cell centres) lies on.
    const double wall_y = 15.3 * kCell;
    int crossings = 0;
    double min_distance = 1e9;
    for (size_t i = 1; i < plan.waypoints.size(); ++i) {
      const Eigen::Vector2d a = plan.waypoints[i - 1], b = plan.waypoints[i];
      if ((a.y() - wall_y) * (b.y() - wall_y) < 0.0) {
        const double x = a.x() + (b.x() - a.x()) * (wall_y - a.y()) / (b.y() - a.y());
        EXPECT_GE(x, 22 * kCell) << "shortcut " << shortcut;
        EXPECT_LE(x, 24 * kCell) << "shortcut " << shortcut;
        ++crossings;
      }
      for (int s = 0; s <= 100; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (s / 100.0);
        for (int col = 0; col < 30; ++col) {
          if (col < 20 || col > 25) min_distance = std::min(min_distance, DistanceToCell(p, {col, 15}));
        }
      }
    }
    EXPECT_EQ(crossings, 1);
    // The centre stays in cells whose centre has clearance >= 0.2 m (centre distance
    // less half a cell). The true distance from that centre to a cell square is at
    // most (sqrt(2) / 2 - 1 / 2) cell less, and a point of the cell is within sqrt(2) / 2
    // cell of its centre: at least 0.2 m - (sqrt(2) - 1 / 2) cell from any wall cell.
    EXPECT_GE(min_distance, kRadius - kCell * (kSqrt2 - 0.5)) << "shortcut " << shortcut;
    // No path through cols 22..23 of the wall row is shorter than the two straight legs
    // via (2.75, 1.9375), the nearest such point midway between start and goal.
    const double legs = 2.0 * std::hypot(22 * kCell - start.x(), 15.5 * kCell - start.y());
    EXPECT_GE(plan.length_m, legs - 1e-9);
    EXPECT_LE(plan.length_m, (shortcut ? 1.1 : 1.2) * legs);  // and no wide detour
  }
}

TEST(PathPlannerTest, InflationClosesAGapNarrowerThanTheRobot) {
  // Gap: cols 20..22, 0.375 m. Its middle cell is 2 cells from both walls:
  // clearance 1.5 cells = 0.1875 m. Closed for r = 0.2 (0.375 < 0.4), open for r = 0.15.
  const OccupancyGrid grid = WallWithGap(20, 22).Grid();
  const PathPlan closed = PlanPath(grid, Centre(5, 5), Centre(5, 25), Options(true, 0.2));
  EXPECT_EQ(closed.status, PlanStatus::kNoPath);
  EXPECT_FALSE(closed.message.empty());
  EXPECT_TRUE(closed.waypoints.empty());
  const PathPlan open = PlanPath(grid, Centre(5, 5), Centre(5, 25), Options(true, 0.15));
  EXPECT_TRUE(open.ok()) << open.message;
  const cv::Mat1b inflated = InflatedObstacles(grid, 0.2, false);
  EXPECT_EQ(inflated(15, 21), 255);
  EXPECT_EQ(InflatedObstacles(grid, 0.15, false)(15, 21), 0);
}

// A* must return the cheapest 8-connected cell path, not merely one the
// heuristic pulls it towards. A 12 x 12 room with a wall on col 3, rows 3..8
// (x in [0.375, 0.5), y in [0.375, 1.125)), a point robot (r = 0), start in
// cell (2, 8) just left of the wall's foot, goal in cell (10, 2), no shortcut:
// the length is the cell path's, straight steps 1 cell and diagonal ones
// sqrt(2) (no diagonal squeezes past a blocked cell's corner). By hand:
//  - round the foot: through col 3 at row >= 9, best at (3, 9): from (2, 8) two
//    straight steps via (2, 9) (the diagonal cuts the corner of (3, 8)), one
//    straight step on to (4, 9) (the diagonal to (4, 8) cuts the same corner),
//    then the octile distance from (4, 9) to (10, 2), six diagonals and one
//    straight step: 4 + 6 sqrt(2) = 12.485 cells, the optimum;
//  - over the head: a diagonal into col 3 needs row <= 2 on both sides of it,
//    so at best straight up to (2, 2) (6) and along row 2 (8): 14 cells.
// A Manhattan heuristic (dx + dy: it overestimates a diagonal step by
// 2 - sqrt(2)) ranks the head's straight climb first and returns the 14 cells;
// the octile heuristic is exact on open floor and never overestimates.
TEST(PathPlannerTest, ShortestRouteRoundAWallIsNotTheHeuristicsFavourite) {
  MapDrawing map(12, 12);
  map.Fill(3, 3, 3, 8, kOccupied);
  const PathPlan plan = PlanPath(map.Grid(), Centre(2, 8), Centre(10, 2), Options(false, 0.0));
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_NEAR(plan.length_m, (4.0 + 6.0 * kSqrt2) * kCell, 1e-9);
  // Round the foot: a turning point in row 9 (y >= 1.125), past the wall's end.
  double max_y = 0.0;
  for (const Eigen::Vector2d& p : plan.waypoints) max_y = std::max(max_y, p.y());
  EXPECT_GE(max_y, 9 * kCell);
}

TEST(PathPlannerTest, FailuresSayWhy) {
  MapDrawing map(30, 30);
  // A closed box of walls around cells 20..24 x 20..24.
  map.Fill(19, 19, 25, 25, kOccupied).Fill(20, 20, 24, 24, kFree);
  map.Fill(5, 20, 5, 20, kOccupied);
  const OccupancyGrid grid = map.Grid();
  const Eigen::Vector2d start = Centre(5, 5);
  EXPECT_EQ(PlanPath(grid, start, Centre(22, 22), Options()).status, PlanStatus::kNoPath);
  const PathPlan in_wall = PlanPath(grid, Centre(5, 20), start, Options());
  EXPECT_EQ(in_wall.status, PlanStatus::kStartBlocked);
  EXPECT_NE(in_wall.message.find("occupied"), std::string::npos) << in_wall.message;
  const PathPlan near_wall = PlanPath(grid, start, Centre(6, 20), Options());  // 1 cell: 0.0625 m clearance
  EXPECT_EQ(near_wall.status, PlanStatus::kGoalBlocked);
  EXPECT_NE(near_wall.message.find("radius"), std::string::npos) << near_wall.message;
  EXPECT_EQ(PlanPath(grid, start, {-1.0, 1.0}, Options()).status, PlanStatus::kGoalOutside);
  EXPECT_EQ(PlanPath(grid, {1.0, 10.0}, start, Options()).status, PlanStatus::kStartOutside);
  EXPECT_EQ(ThrowsInputError([&] { PlanPath(grid, {std::nan(""), 0.0}, start, Options()); }).field(), "start");
  EXPECT_EQ(ThrowsInputError([&] { PlanPath(grid, start, start, Options(true, -1.0)); }).field(),
            "planner.robot_radius_m");
}

TEST(PathPlannerTest, UnknownCellsBlockOrNotByOption) {
  // Free pockets at both ends, unknown in between.
  MapDrawing map(40, 9, kUnknown);
  map.Fill(0, 0, 9, 8, kFree).Fill(30, 0, 39, 8, kFree);
  const OccupancyGrid grid = map.Grid();
  PlannerOptions options = Options();
  const PathPlan blocked = PlanPath(grid, Centre(4, 4), Centre(35, 4), options);
  EXPECT_EQ(blocked.status, PlanStatus::kNoPath);
  options.unknown_is_free = true;
  const PathPlan through = PlanPath(grid, Centre(4, 4), Centre(35, 4), options);
  ASSERT_TRUE(through.ok()) << through.message;
  EXPECT_NEAR(through.length_m, 31 * kCell, 1e-12);
  // A goal in unknown space is blocked unless unknown is free.
  EXPECT_EQ(PlanPath(grid, Centre(4, 4), Centre(20, 4), Options()).status, PlanStatus::kGoalBlocked);
}

// --- Navigation: the cleanest direction and how far to go ------------------

NavigationOptions Navigation() {
  NavigationOptions options;
  options.robot_radius_m = kRadius;
  options.safety_distance_m = 0.35;
  options.max_look_m = 3.0;
  return options;
}

TEST(NavigationTest, CorridorOpenOnlyTowardsPlusX) {
  // Grid x in [-1, 4), y in [-1, 1). Free corridor x in [-0.5, 2.5), y in [-0.375, 0.375);
  // occupied side walls and end wall at x = -0.5; beyond x = 2.5 unknown.
  // Cols c cover x from -1 + 0.125 c, rows r y from -1 + 0.125 r: free cols 4..27 and
  // rows 5..10, walls on col 3 and rows 4 and 11.
  cv::Mat1b states(16, 40, kUnknown);
  states(cv::Rect(3, 4, 25, 8)).setTo(kOccupied);
  states(cv::Rect(4, 5, 24, 6)).setTo(kFree);
  const OccupancyGrid grid = OccupancyGrid::FromStates(GridGeometry{-1.0, -1.0, kCell, 40, 16}, states);
  // The robot at the origin facing +y.
  const NavigationDecision decision = CleanestDirection(grid, Pose2D{0.0, 0.0, kPi / 2}, Navigation());
  ASSERT_TRUE(decision.found);
  ASSERT_EQ(decision.candidates.size(), 36u);
  EXPECT_EQ(decision.bin, 27);  // 90 + 27 * 10 = 360 degrees
  EXPECT_NEAR(decision.best.heading_rad, 0.0, 1e-9);
  EXPECT_NEAR(decision.best.turn_rad, -kPi / 2, 1e-9);
  // Free length 2.5 m to the unknown edge, less the 0.35 m safety distance.
  EXPECT_NEAR(decision.best.clear_m, 2.5, 1e-9);
  EXPECT_NEAR(decision.best.travel_m, 2.5 - 0.35, 1e-9);
  // Backwards (bin 9, world -x) the end wall is 0.5 m away: 0.15 m of travel.
  EXPECT_NEAR(decision.candidates[9].clear_m, 0.5, 1e-9);
  EXPECT_NEAR(decision.candidates[9].travel_m, 0.15, 1e-9);
  // Straight ahead (+y) the side wall's face is at y = 0.375: 0.025 m of travel.
  EXPECT_NEAR(decision.candidates[0].clear_m, 0.375, 1e-9);
  EXPECT_NEAR(decision.candidates[0].travel_m, 0.025, 1e-9);
}

TEST(NavigationTest, TiesGoToLowerOccupancyNearTheRobot) {
  // Free everywhere within 4 m: every direction is clear to max_look_m. One hit makes
  // the cell 0.5 m straight ahead less certainly free (p from 0.12 to 0.24).
  const GridGeometry g{-4.0, -4.0, kCell, 64, 64};
  OccupancyGrid grid = OccupancyGrid::FromStates(g, cv::Mat1b(64, 64, kFree));
  const Eigen::Vector2d robot = Centre(0, 0);
  grid.InsertRay(robot, robot + Eigen::Vector2d(0.5, 0.0), true);
  ASSERT_EQ(grid.StateAt(robot + Eigen::Vector2d(0.5, 0.0)), CellState::kFree);
  const NavigationDecision decision = CleanestDirection(grid, Pose2D{robot.x(), robot.y(), 0.0}, Navigation());
  for (const DirectionCandidate& c : decision.candidates) EXPECT_NEAR(c.clear_m, 3.0, 1e-12);
  EXPECT_GT(decision.candidates[0].near_occupancy, decision.candidates[1].near_occupancy);
  // Bins 1 and 35 tie on everything but k: bin 1, 10 degrees to the left.
  EXPECT_EQ(decision.bin, 1);
  EXPECT_NEAR(decision.best.turn_rad, kPi / 18, 1e-12);
  EXPECT_NEAR(decision.best.travel_m, 3.0 - 0.35, 1e-12);
}

TEST(NavigationTest, BoxedInRobotFindsNoDirection) {
  MapDrawing map(20, 20, kOccupied);
  map.Fill(8, 8, 11, 11, kFree);  // 0.5 m pocket
  const NavigationDecision decision = CleanestDirection(map.Grid(), Pose2D{1.25, 1.25, 0.0}, Navigation());
  EXPECT_FALSE(decision.found);
  for (const DirectionCandidate& c : decision.candidates) EXPECT_LT(c.clear_m, 0.35);
  EXPECT_DOUBLE_EQ(decision.best.travel_m, 0.0);
}

TEST(NavigationTest, TheRobotStandsOnItsOwnUnknownCells) {
  // Nothing mapped under the robot (the rays start at the camera ahead of it).
  MapDrawing map(64, 64);
  map.Fill(31, 31, 32, 32, kUnknown);
  const NavigationDecision decision = CleanestDirection(map.Grid(), Pose2D{4.0, 4.0, 0.0}, Navigation());
  ASSERT_TRUE(decision.found);
  EXPECT_NEAR(decision.best.clear_m, 3.0, 1e-12);
  EXPECT_EQ(decision.bin, 0);  // all tie: no turn
}

TEST(NavigationTest, BadOptionsThrow) {
  const OccupancyGrid grid = MapDrawing(4, 4).Grid();
  NavigationOptions options = Navigation();
  options.safety_distance_m = 0.1;  // less than the radius
  EXPECT_EQ(ThrowsInputError([&] { CleanestDirection(grid, Pose2D{}, options); }).field(),
            "navigation.safety_distance_m");
  options = Navigation();
  options.bins = 0;
  EXPECT_EQ(ThrowsInputError([&] { CleanestDirection(grid, Pose2D{}, options); }).field(), "navigation.bins");
  EXPECT_EQ(ThrowsInputError([&] { CleanestDirection(grid, Pose2D{0.0, 0.0, INFINITY}, Navigation()); }).field(),
            "pose");
}

}  // namespace
}  // namespace rovio
