#pragma once

// The first paper's planned path planner: "a cell decomposition approach with
// obstacles represented as polygons and way-points as midpoints of the borders
// of free space", searched with Dijkstra. docs/mapper.md.
//
//  1. Obstacles: the grid inflated by the robot radius (InflatedObstacles, the
//     A* planner's blocking rule: unknown blocks unless unknown_is_free), traced
//     with cv::findContours (on the mask upsampled twice and grown by one of its
//     pixels, so that the outline runs a quarter cell outside the inflated
//     cells' squares) and simplified with cv::approxPolyDP.
//  2. An exact vertical (trapezoidal) decomposition of the free space between
//     the map's border and the polygons: a sweep over the polygons' vertices;
//     between two consecutive vertex abscissas the polygon edges spanning the
//     strip are ordered by height and the stretches between them with an even
//     number of edges below are free; stretches of consecutive strips bounded by
//     the same two edges are one trapezoid (a cell ends only where a vertex's
//     vertical line meets it).
//  3. Waypoints at the midpoints of the borders between adjacent cells; a graph
//     joining the waypoints on the borders of one cell (and start and goal to
//     the borders of the cells holding them, and to each other when they share
//     one); Dijkstra over it.
//  4. Smoothing (options.planner.shortcut): each waypoint slides along its
//     border towards the taut path while both its segments stay clear, then the
//     greedy line-of-sight pass of the A* planner (ShortcutWaypoints).
//
// Every segment used is checked against the inflated grid (SegmentIsClear):
// the polygons are an approximation of the raster, and the path must never
// cross a cell the A* planner would not enter. The quarter cell of growth costs
// one inflated cell of width: a gap A* passes through one free inflated cell
// wide is closed here (two are open).

#include <Eigen/Core>

#include <vector>

#include "core/occupancy_grid.h"
#include "core/path_planner.h"

namespace rovio {

struct CellPlannerOptions {
  PlannerOptions planner;              // radius, unknown_is_free, shortcut: as for A*
  // approxPolyDP's epsilon: <= 0.25 keeps the polygons covering the inflated cells,
  // <= 0.5 (the limit) keeps them from crossing.
  double polygon_tolerance_cells = 0.25;
};

// One cell of the decomposition, in the world frame: x from x0_m to x1_m, y
// from the lower edge (bottom0_m at x0_m to bottom1_m at x1_m, straight) to the
// upper edge (top0_m to top1_m).
struct TrapezoidCell {
  double x0_m = 0.0, x1_m = 0.0;
  double bottom0_m = 0.0, bottom1_m = 0.0;
  double top0_m = 0.0, top1_m = 0.0;
  std::vector<int> borders;  // indices into FreeSpaceDecomposition::borders
};

// The vertical segment two cells share, and its midpoint (a waypoint).
struct CellBorder {
  int left_cell = -1;  // the cell ending at x_m
  int right_cell = -1;  // the cell starting at x_m
  double x_m = 0.0;
  double y0_m = 0.0, y1_m = 0.0;
  Eigen::Vector2d midpoint() const { return {x_m, 0.5 * (y0_m + y1_m)}; }
};

struct FreeSpaceDecomposition {
  std::vector<std::vector<Eigen::Vector2d>> polygons;  // the simplified obstacles, world frame
  std::vector<TrapezoidCell> cells;
  std::vector<CellBorder> borders;
  cv::Mat1b blocked;  // the inflated grid every edge and the smoothing are checked against
};

// The decomposition of the grid's free space for the options' robot.
// Bad options throw InputError.
FreeSpaceDecomposition DecomposeFreeSpace(const OccupancyGrid& grid, const CellPlannerOptions& options = {});

// Start and goal in the world frame; the same statuses and messages as
// PlanPath for start or goal outside the map, blocked, and no path. Bad options
// and non-finite points throw InputError.
PathPlan PlanPathByCells(const OccupancyGrid& grid, const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy,
                         const CellPlannerOptions& options = {});

}  // namespace rovio
