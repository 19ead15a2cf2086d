// Occupancy grid: cell lattice, ray traversal, both update modes, checked
// against cells and log-odds worked out by hand. Cell sizes are powers of two
// (0.125 m, 0.25 m) so that every cell edge and centre is exact in binary.

#include "core/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>

#include "tests/test_util.h"

namespace rovio {
namespace {

constexpr double kCell = 0.125;

// The centre of cell (col, row) of a grid whose lattice has a corner at the world origin.
Eigen::Vector2d Centre(int col, int row) { return Eigen::Vector2d((col + 0.5) * kCell, (row + 0.5) * kCell); }

// Probability after k equal updates from unknown (0.5): p^k / (p^k + (1 - p)^k),
// clamped like OctoMap.
double AfterUpdates(double p, int k, double clamp_min = 0.12, double clamp_max = 0.97) {
  const double odds = std::pow(p, k) / (std::pow(p, k) + std::pow(1.0 - p, k));
  return std::clamp(odds, clamp_min, clamp_max);
}

TEST(GridGeometryTest, WorldToCellAndBack) {
  const GridGeometry g{-1.0, 2.0, 0.5, 4, 3};
  EXPECT_EQ(g.CellOf({-0.9, 2.1}), cv::Point(0, 0));
  EXPECT_EQ(g.CellOf({-1.1, 2.1}), cv::Point(-1, 0));  // outside, floor not truncation
  EXPECT_EQ(g.CellOf({0.0, 3.49}), cv::Point(2, 2));
  EXPECT_EQ(g.CellOf({0.0, 3.5}), cv::Point(2, 3));    // cell edges belong to the upper cell
  EXPECT_TRUE(g.CellCentre({2, 3}).isApprox(Eigen::Vector2d(0.25, 3.75)));
  EXPECT_TRUE(g.Contains({3, 2}));
  EXPECT_FALSE(g.Contains({4, 2}));
  EXPECT_FALSE(g.Contains({0, -1}));
  EXPECT_DOUBLE_EQ(g.max_x_m(), 1.0);
  EXPECT_DOUBLE_EQ(g.max_y_m(), 3.5);
}

TEST(TraceCellsTest, VisitsCellsInOrderWithEntryDistances) {
  // Cell 0.25 m: lattice coordinates from (0.4, 0.4) to (3.6, 1.4), d = (3.2, 1.0).
  // Crossings by hand: x = 1 at t = 0.6 / 3.2 = 0.1875, x = 2 at t = 0.5, y = 1 at
  // t = 0.6, x = 3 at t = 0.8125.
  const GridGeometry g{0.0, 0.0, 0.25, 0, 0};
  std::vector<CellCrossing> crossings;
  TraceCells(g, {0.1, 0.1}, {0.9, 0.35}, [&](const CellCrossing& c) {
    crossings.push_back(c);
    return true;
  });
  const double length = std::hypot(0.8, 0.25);
  const std::vector<std::pair<cv::Point, double>> expected = {
      {{0, 0}, 0.0}, {{1, 0}, 0.1875 * length}, {{2, 0}, 0.5 * length}, {{2, 1}, 0.6 * length}, {{3, 1}, 0.8125 * length}};
  ASSERT_EQ(crossings.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(crossings[i].cell, expected[i].first) << i;
    EXPECT_NEAR(crossings[i].enter_m, expected[i].second, 1e-12) << i;
  }
}

TEST(TraceCellsTest, ExactDiagonalStepsThroughCorners) {
  const GridGeometry g{0.0, 0.0, kCell, 0, 0};
  const std::vector<cv::Point> cells = CellsOnSegment(g, Centre(0, 0), Centre(4, 4));
  EXPECT_EQ(cells, (std::vector<cv::Point>{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}}));
  // Backwards and into negative cells.
  EXPECT_EQ(CellsOnSegment(g, Centre(0, 0), Centre(-3, 0)),
            (std::vector<cv::Point>{{0, 0}, {-1, 0}, {-2, 0}, {-3, 0}}));
  EXPECT_EQ(CellsOnSegment(g, Centre(2, 2), Centre(2, 2)), (std::vector<cv::Point>{{2, 2}}));
}

TEST(TraceCellsTest, StopsWhenTheVisitorSaysSo) {
  const GridGeometry g{0.0, 0.0, kCell, 0, 0};
  int visited = 0;
  TraceCells(g, Centre(0, 0), Centre(9, 0), [&](const CellCrossing&) { return ++visited < 3; });
  EXPECT_EQ(visited, 3);
}

// A square room seen from the centre of cell (0, 0): walls on the ring of cells
// at Chebyshev distance 10, one ray to the centre of each of its 80 cells.
std::vector<RayEnd> RoomScan() {
  std::vector<RayEnd> rays;
  for (int col = -10; col <= 10; ++col) {
    for (int row = -10; row <= 10; ++row) {
      if (std::max(std::abs(col), std::abs(row)) == 10) rays.push_back({Centre(col, row), true});
    }
  }
  return rays;
}

bool OnRing(const cv::Point& c) { return std::max(std::abs(c.x), std::abs(c.y)) == 10; }

class RoomTest : public ::testing::TestWithParam<GridMode> {};

TEST_P(RoomTest, WallsOccupiedRaysFreeOutsideUnknown) {
  OccupancyGridOptions options;
  options.mode = GetParam();
  options.hit_threshold = 1;
  OccupancyGrid grid(kCell, options);
  grid.InsertScan(Centre(0, 0), RoomScan());
  const GridGeometry& g = grid.geometry();
  // The grid grew to hold the ring (plus its margin) on the lattice of the origin.
  EXPECT_DOUBLE_EQ(std::remainder(g.origin_x_m, kCell), 0.0);
  EXPECT_TRUE(g.Contains(g.CellOf(Centre(-10, -10))));
  EXPECT_TRUE(g.Contains(g.CellOf(Centre(10, 10))));

  const auto state = [&](int col, int row) { return grid.StateAt(Centre(col, row)); };
  // Along the four axis rays and the four diagonal rays, worked out by hand.
  for (int k = 0; k < 10; ++k) {
    for (const cv::Point& c : {cv::Point(k, 0), cv::Point(-k, 0), cv::Point(0, k), cv::Point(0, -k),
                               cv::Point(k, k), cv::Point(-k, k), cv::Point(k, -k), cv::Point(-k, -k)}) {
      EXPECT_EQ(state(c.x, c.y), CellState::kFree) << c;
    }
  }
  std::set<std::pair<int, int>> occupied;
  for (int col = -14; col <= 14; ++col) {
    for (int row = -14; row <= 14; ++row) {
      const CellState s = state(col, row);
      const int ring = std::max(std::abs(col), std::abs(row));
      if (ring == 10) {
        EXPECT_EQ(s, CellState::kOccupied) << col << ", " << row;
      } else if (ring > 10) {
        EXPECT_EQ(s, CellState::kUnknown) << col << ", " << row;
      } else {
        EXPECT_NE(s, CellState::kOccupied) << col << ", " << row;
      }
    }
  }
  // The occupied centres are exactly the wall cells' centres.
  for (const Eigen::Vector2d& p : grid.OccupiedCentres()) {
    const cv::Point c(static_cast<int>(std::floor(p.x() / kCell)), static_cast<int>(std::floor(p.y() / kCell)));
    EXPECT_TRUE(OnRing(c)) << c;
    EXPECT_TRUE(p.isApprox(Centre(c.x, c.y))) << c;
    occupied.insert({c.x, c.y});
  }
  EXPECT_EQ(occupied.size(), 80u);
}

INSTANTIATE_TEST_SUITE_P(Modes, RoomTest, ::testing::Values(GridMode::kHitCount, GridMode::kLogOdds),
                         [](const auto& info) { return info.param == GridMode::kHitCount ? "HitCount" : "LogOdds"; });

TEST(HitCountTest, OccupiedOnceHitsReachTheThreshold) {
  OccupancyGridOptions options;
  options.mode = GridMode::kHitCount;
  options.hit_threshold = 3;
  OccupancyGrid grid(kCell, options);
  const Eigen::Vector2d origin = Centre(0, 0);
  const auto wall_cell = [&] { return grid.geometry().CellOf(Centre(6, 0)); };
  // Two end points in the wall cell (one at its centre, one near its corner): below 3.
  grid.InsertRay(origin, Centre(6, 0), true);
  grid.InsertRay(origin, Centre(6, 0) + Eigen::Vector2d(0.06, 0.06), true);
  EXPECT_EQ(grid.Hits(wall_cell()), 2);
  EXPECT_EQ(grid.StateAt(Centre(6, 0)), CellState::kFree);  // seen, below the threshold
  // A third end point in the same scan call counts too: each end point is one hit.
  grid.InsertScan(origin, {{Centre(6, 0), true}, {Centre(6, 0), true}});
  EXPECT_EQ(grid.Hits(wall_cell()), 4);
  EXPECT_EQ(grid.StateAt(Centre(6, 0)), CellState::kOccupied);
  EXPECT_DOUBLE_EQ(grid.Probability(wall_cell()), 1.0);
  // Rays through a counted cell never lower its count.
  for (int i = 0; i < 10; ++i) grid.InsertRay(origin, Centre(9, 0), true);
  EXPECT_EQ(grid.Hits(wall_cell()), 4);
  EXPECT_EQ(grid.StateAt(Centre(6, 0)), CellState::kOccupied);
  EXPECT_EQ(grid.StateAt(Centre(3, 0)), CellState::kFree);
  EXPECT_EQ(grid.StateAt(Centre(3, 1)), CellState::kUnknown);
  EXPECT_DOUBLE_EQ(grid.Probability(grid.geometry().CellOf(Centre(3, 1))), 0.5);
}

TEST(LogOddsTest, ValuesAfterHitsAndMissesFromTheDefaults) {
  OccupancyGrid grid(kCell);  // log-odds, OctoMap defaults
  const Eigen::Vector2d origin = Centre(0, 0);
  const auto p = [&](int col, int row) { return grid.Probability(grid.geometry().CellOf(Centre(col, row))); };
  // k hits on cell (4, 0), k misses on cells (0..3, 0).
  const double kTolerance = 1e-6;  // cells store float log-odds
  for (int k = 1; k <= 6; ++k) {
    grid.InsertRay(origin, Centre(4, 0), true);
    EXPECT_NEAR(p(4, 0), AfterUpdates(0.7, k), kTolerance) << k << " hits";
    EXPECT_NEAR(p(2, 0), AfterUpdates(0.4, k), kTolerance) << k << " misses";
    EXPECT_EQ(grid.StateAt(Centre(4, 0)), CellState::kOccupied);
    EXPECT_EQ(grid.StateAt(Centre(2, 0)), CellState::kFree);
  }
  // By hand: 0.7 after one hit, 0.49 / 0.58 after two, clamped at 0.97 from five on.
  grid = OccupancyGrid(kCell);
  grid.InsertRay(origin, Centre(4, 0), true);
  EXPECT_NEAR(p(4, 0), 0.7, kTolerance);
  EXPECT_NEAR(grid.LogOdds(grid.geometry().CellOf(Centre(4, 0))), std::log(0.7 / 0.3), 1e-6);
  grid.InsertRay(origin, Centre(4, 0), true);
  EXPECT_NEAR(p(4, 0), 0.49 / 0.58, kTolerance);
  for (int k = 0; k < 3; ++k) grid.InsertRay(origin, Centre(4, 0), true);
  EXPECT_NEAR(p(4, 0), 0.97, kTolerance);
  EXPECT_NEAR(p(1, 0), 0.12, kTolerance);  // five misses: 0.4^5 / (0.4^5 + 0.6^5) = 0.116 -> 0.12
}

TEST(LogOddsTest, OccupiedUntilTheMissesOutweighTheHit) {
  OccupancyGrid grid(kCell);
  const Eigen::Vector2d origin = Centre(0, 0);
  grid.InsertRay(origin, Centre(3, 0), true);
  // 1 hit + 2 misses: 0.7 * 0.4^2 / (0.7 * 0.4^2 + 0.3 * 0.6^2) = 0.112 / 0.22 = 0.509: still occupied.
  grid.InsertRay(origin, Centre(8, 0), true);
  grid.InsertRay(origin, Centre(8, 0), true);
  EXPECT_NEAR(grid.Probability(grid.geometry().CellOf(Centre(3, 0))), 0.112 / 0.22, 1e-6);
  EXPECT_EQ(grid.StateAt(Centre(3, 0)), CellState::kOccupied);
  // A third miss: 0.0448 / (0.0448 + 0.0648) = 0.409: free.
  grid.InsertRay(origin, Centre(8, 0), true);
  EXPECT_NEAR(grid.Probability(grid.geometry().CellOf(Centre(3, 0))), 0.0448 / 0.1096, 1e-6);
  EXPECT_EQ(grid.StateAt(Centre(3, 0)), CellState::kFree);
}

TEST(LogOddsTest, ScanUpdatesEachCellOnceAndHitsWin) {
  OccupancyGrid scanned(kCell), one_by_one(kCell);
  const Eigen::Vector2d origin = Centre(0, 0);
  // Two rays that share cells (1..3, 0); the second ends in cell (4, 0), which the first crosses.
  const std::vector<RayEnd> rays = {{Centre(8, 0), true}, {Centre(4, 0), true}};
  scanned.InsertScan(origin, rays);
  for (const RayEnd& ray : rays) one_by_one.InsertRay(origin, ray.end_xy, ray.hit);
  const auto p = [](const OccupancyGrid& g, int col) { return g.Probability(g.geometry().CellOf(Centre(col, 0))); };
  EXPECT_NEAR(p(scanned, 2), 0.4, 1e-6);                   // one miss per scan
  EXPECT_NEAR(p(one_by_one, 2), AfterUpdates(0.4, 2), 1e-6);  // two rays, two misses
  EXPECT_NEAR(p(scanned, 4), 0.7, 1e-6);                   // the hit wins over the crossing
  EXPECT_NEAR(p(one_by_one, 4), 0.7 * 0.4 / (0.7 * 0.4 + 0.3 * 0.6), 1e-6);  // hit, then a miss
  EXPECT_NEAR(p(scanned, 8), 0.7, 1e-6);
}

TEST(LogOddsTest, NoHitRaysClearUpToTheMaximumRange) {
  OccupancyGridOptions options;
  options.max_range_m = 1.0;  // 8 cells
  OccupancyGrid grid(kCell, options);
  const Eigen::Vector2d origin = Centre(0, 0);
  // A no-hit ray towards +x, far longer than the range: cut at x = 1.0625 (cell 8).
  grid.InsertRay(origin, Centre(40, 0), false);
  for (int col = 0; col < 8; ++col) EXPECT_EQ(grid.StateAt(Centre(col, 0)), CellState::kFree) << col;
  for (int col = 8; col <= 40; ++col) EXPECT_EQ(grid.StateAt(Centre(col, 0)), CellState::kUnknown) << col;
  // A hit beyond the range counts as a no-hit ray of that range: it marks nothing occupied.
  grid.InsertRay(origin, Centre(0, 20), true);
  for (int row = 0; row < 8; ++row) EXPECT_EQ(grid.StateAt(Centre(0, row)), CellState::kFree) << row;
  EXPECT_EQ(grid.StateAt(Centre(0, 20)), CellState::kUnknown);
  // A short no-hit ray clears up to its end cell and leaves the end cell alone.
  grid.InsertRay(origin, Centre(-4, 0), false);
  for (int col = -3; col <= 0; ++col) EXPECT_EQ(grid.StateAt(Centre(col, 0)), CellState::kFree) << col;
  EXPECT_EQ(grid.StateAt(Centre(-4, 0)), CellState::kUnknown);
  EXPECT_TRUE(grid.OccupiedCentres().empty());
}

TEST(LogOddsTest, FreeMarginStopsClearingShortOfTheEnd) {
  OccupancyGrid grid(kCell);
  const Eigen::Vector2d origin = Centre(0, 0);
  // A hit at the centre of cell 10 (x = 1.3125) with a 0.5 m margin: clearing
  // stops at x = 0.8125, in cell 6, which is left alone like an end cell.
  grid.InsertScan(origin, {RayEnd{Centre(10, 0), true, 0.5}});
  for (int col = 0; col <= 5; ++col) EXPECT_EQ(grid.StateAt(Centre(col, 0)), CellState::kFree) << col;
  for (int col = 6; col <= 9; ++col) EXPECT_EQ(grid.StateAt(Centre(col, 0)), CellState::kUnknown) << col;
  EXPECT_EQ(grid.StateAt(Centre(10, 0)), CellState::kOccupied);
  // A margin longer than the ray clears nothing but still marks the hit.
  grid.InsertScan(origin, {RayEnd{Centre(0, 3), true, 1.0}});
  for (int row = 1; row <= 2; ++row) EXPECT_EQ(grid.StateAt(Centre(0, row)), CellState::kUnknown) << row;
  EXPECT_EQ(grid.StateAt(Centre(0, 3)), CellState::kOccupied);
  // Clipped at the maximum range, a ray keeps its margin.
  OccupancyGridOptions options;
  options.max_range_m = 1.0;  // cut at x = 1.0625, then 0.25 m short: x = 0.8125, cell 6 again
  OccupancyGrid clipped(kCell, options);
  clipped.InsertScan(origin, {RayEnd{Centre(0, -40), false, 0.25}, RayEnd{Centre(40, 0), false, 0.25}});
  for (int col = 0; col <= 5; ++col) EXPECT_EQ(clipped.StateAt(Centre(col, 0)), CellState::kFree) << col;
  EXPECT_EQ(clipped.StateAt(Centre(6, 0)), CellState::kUnknown);
}

TEST(OccupancyGridTest, GrowingKeepsTheLatticeAndTheData) {
  OccupancyGridOptions options;
  options.grow_margin_cells = 0;
  options.max_range_m = 100.0;
  OccupancyGrid grid(GridGeometry{0.5, 0.25, kCell, 4, 4}, options);
  EXPECT_EQ(grid.StateAt({0.6, 0.3}), CellState::kUnknown);
  grid.InsertRay({0.5625, 0.3125}, {0.9375, 0.3125}, true);  // cells (0, 0) -> (3, 0) of the first extent
  EXPECT_EQ(grid.geometry().cols, 4);
  grid.InsertRay({0.5625, 0.3125}, {-2.0 + 0.0625, 5.0 + 0.0625}, true);
  const GridGeometry& g = grid.geometry();
  // With no margin the grid now spans exactly from x = -2 and up to y = 5.125.
  EXPECT_DOUBLE_EQ(g.origin_x_m, -2.0);
  EXPECT_DOUBLE_EQ(g.origin_y_m, 0.25);
  EXPECT_DOUBLE_EQ(g.max_x_m(), 1.0);
  EXPECT_DOUBLE_EQ(g.max_y_m(), 5.125);
  EXPECT_EQ(grid.StateAt({0.9375, 0.3125}), CellState::kOccupied);
  EXPECT_EQ(grid.StateAt({0.6875, 0.3125}), CellState::kFree);
  EXPECT_EQ(grid.StateAt({-1.9375, 5.0625}), CellState::kOccupied);
}

TEST(OccupancyGridTest, FromStatesReadsBackTheStates) {
  const GridGeometry g{-1.0, -1.0, 0.5, 3, 2};
  cv::Mat1b states(2, 3, static_cast<uint8_t>(CellState::kUnknown));
  states(0, 2) = static_cast<uint8_t>(CellState::kOccupied);
  states(1, 0) = static_cast<uint8_t>(CellState::kFree);
  for (GridMode mode : {GridMode::kHitCount, GridMode::kLogOdds}) {
    OccupancyGridOptions options;
    options.mode = mode;
    const OccupancyGrid grid = OccupancyGrid::FromStates(g, states, options);
    EXPECT_EQ(grid.StateAt({0.25, -0.75}), CellState::kOccupied);  // cell (2, 0)
    EXPECT_EQ(grid.StateAt({-0.75, -0.25}), CellState::kFree);     // cell (0, 1)
    EXPECT_EQ(grid.StateAt({-0.25, -0.25}), CellState::kUnknown);
    EXPECT_EQ(grid.StateAt({5.0, 5.0}), CellState::kUnknown);  // outside
    EXPECT_EQ(cv::countNonZero(cv::Mat(grid.States() != states)), 0);
  }
  cv::Mat1b bad = states.clone();
  bad(0, 0) = 7;
  EXPECT_EQ(ThrowsInputError([&] { OccupancyGrid::FromStates(g, bad); }).field(), "states");
  EXPECT_EQ(ThrowsInputError([&] { OccupancyGrid::FromStates(g, cv::Mat1b(3, 3, uchar{0})); }).field(), "states");
}

TEST(OccupancyGridTest, BadInputThrowsInputError) {
  OccupancyGrid grid(kCell);
  const double nan = std::nan("");
  EXPECT_EQ(ThrowsInputError([&] { grid.InsertRay({nan, 0.0}, {1.0, 0.0}, true); }).field(), "ray origin");
  EXPECT_EQ(ThrowsInputError([&] { grid.InsertRay({0.0, 0.0}, {1.0, INFINITY}, true); }).field(), "ray end");
  EXPECT_EQ(ThrowsInputError([] { OccupancyGrid bad(0.0); }).field(), "occupancy_grid.cell_m");
  OccupancyGridOptions options;
  options.prob_hit = 0.4;
  EXPECT_EQ(ThrowsInputError([&] { OccupancyGrid bad(kCell, options); }).field(), "occupancy_grid.prob_hit");
  options = {};
  options.clamp_max = 0.1;  // below clamp_min
  EXPECT_EQ(ThrowsInputError([&] { OccupancyGrid bad(kCell, options); }).field(), "occupancy_grid.clamp_max");
  options = {};
  options.hit_threshold = 0;
  EXPECT_EQ(ThrowsInputError([&] { OccupancyGrid bad(kCell, options); }).field(), "occupancy_grid.hit_threshold");
  // Growth is bounded.
  options = {};
  options.max_cells = 1000;
  options.max_range_m = INFINITY;
  OccupancyGrid small(kCell, options);
  const InputError error = ThrowsInputError([&] { small.InsertRay({0.0, 0.0}, {100.0, 100.0}, true); });
  EXPECT_NE(error.problem().find("max_cells"), std::string::npos) << error.what();
  EXPECT_EQ(small.geometry().cols, 0);  // nothing inserted
}

}  // namespace
}  // namespace rovio
