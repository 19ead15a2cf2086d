#pragma once

// Shortest paths on an occupancy grid for a round robot: A* over the cells,
// 8-connected (diagonal steps cost sqrt(2) cells and may not cut the corner of a
// blocked cell), on the grid inflated by the robot radius. docs/map.md.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/occupancy_grid.h"

namespace rovio {

struct PlannerOptions {
  double robot_radius_m = 0.18;  // the Rovio is about 0.3-0.35 m across; measure yours
  bool unknown_is_free = false;  // false: unknown cells (and the world outside the grid) block
  bool shortcut = true;          // line-of-sight shortcutting on the inflated grid
};

enum class PlanStatus { kOk, kStartOutside, kGoalOutside, kStartBlocked, kGoalBlocked, kNoPath };

const char* PlanStatusName(PlanStatus status);

struct PathPlan {
  PlanStatus status = PlanStatus::kNoPath;
  std::string message;                     // why there is no path; empty when ok
  std::vector<Eigen::Vector2d> waypoints;  // world frame: start, turning points, goal
  double length_m = 0.0;                   // along the waypoints
  bool ok() const { return status == PlanStatus::kOk; }
};

// Per cell (rows growing with y, like the grid), the distance in metres from its
// centre to the nearest blocking cell, taken as that cell's centre distance less
// half a cell (exact for a blocking cell straight along a row or column). Blocking
// cells are the occupied ones, the unknown ones unless `unknown_is_free`, and,
// likewise, the world outside the grid. +infinity when nothing blocks.
cv::Mat1f ClearanceMap(const OccupancyGrid& grid, bool unknown_is_free);

// 255 where the robot's centre may not be (clearance < robot_radius_m), else 0.
cv::Mat1b InflatedObstacles(const OccupancyGrid& grid, double robot_radius_m, bool unknown_is_free);

// Whether the segment a-b (world frame) crosses only cells of the grid of
// `geometry` that are 0 in `blocked` (e.g. InflatedObstacles): the line-of-sight
// check of the shortcut pass, shared by the planners.
bool SegmentIsClear(const GridGeometry& geometry, const cv::Mat1b& blocked, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b);

// Greedy line-of-sight smoothing: from each kept point, jump to the farthest
// later point whose segment is clear (SegmentIsClear); neighbours are kept even
// when their segment is not.
std::vector<Eigen::Vector2d> ShortcutWaypoints(const GridGeometry& geometry, const cv::Mat1b& blocked,
                                               const std::vector<Eigen::Vector2d>& points);

double PolylineLength(const std::vector<Eigen::Vector2d>& points);

// The smallest distance in metres from the polyline to an occupied cell (the
// cell's square, exactly: 0 when the path enters one). Unknown cells do not
// count: this is how near the path comes to something seen. +infinity when the
// grid has no occupied cell; the single point for a one-point path.
double PathClearance(const OccupancyGrid& grid, const std::vector<Eigen::Vector2d>& waypoints);

// The checks every planner makes before searching, with the statuses and
// messages of PlanPath: start/goal non-finite (InputError), outside the grid, or
// blocked in `blocked` (the inflated grid). kOk with no waypoints when both are fine.
PathPlan CheckStartAndGoal(const OccupancyGrid& grid, const cv::Mat1b& blocked, const Eigen::Vector2d& start_xy,
                           const Eigen::Vector2d& goal_xy, const PlannerOptions& options);

// "no path from (x, y) to (x, y) for a robot of radius r m".
std::string NoPathMessage(const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy, double robot_radius_m);

// Start and goal in the world frame. Never throws for an unreachable goal: the
// status says why there is no path (start or goal outside the grid, within
// robot_radius_m of an obstacle, or no connection). Bad options throw InputError.
PathPlan PlanPath(const OccupancyGrid& grid, const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy,
                  const PlannerOptions& options = {});

}  // namespace rovio
