#include "core/path_planner.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kUnreached = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.41421356237309504880;

std::string FormatPoint(const Eigen::Vector2d& xy) {
  std::ostringstream out;
  out << "(" << xy.x() << ", " << xy.y() << ")";
  return out.str();
}

bool Blocks(CellState state, bool unknown_is_free) {
  return state == CellState::kOccupied || (state == CellState::kUnknown && !unknown_is_free);
}

PathPlan Failure(PlanStatus status, const std::string& message) {
  PathPlan plan;
  plan.status = status;
  plan.message = message;
  return plan;
}

// Octile distance in cells: the exact 8-connected cost on an empty grid.
double OctileCells(const cv::Point& a, const cv::Point& b) {
  const int dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

// A* over the free cells of `blocked`; the cells from start to goal, or empty.
std::vector<cv::Point> SearchCells(const cv::Mat1b& blocked, const cv::Point& start, const cv::Point& goal) {
  const int cols = blocked.cols, rows = blocked.rows;
  const auto index = [cols](const cv::Point& c) { return c.y * cols + c.x; };
  std::vector<double> cost(static_cast<size_t>(cols) * rows, kUnreached);
  std::vector<int> parent(cost.size(), -1);
  std::vector<uint8_t> closed(cost.size(), 0);
  using Entry = std::pair<double, int>;  // (cost + heuristic, cell index)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[index(start)] = 0.0;
  open.emplace(OctileCells(start, goal), index(start));

  const auto is_free = [&](int x, int y) { return x >= 0 && y >= 0 && x < cols && y < rows && !blocked(y, x); };
  while (!open.empty()) {
    const int current = open.top().second;
    open.pop();
    if (closed[current]) continue;
    closed[current] = 1;
    const cv::Point c(current % cols, current / cols);
    if (c == goal) break;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !is_free(c.x + dx, c.y + dy)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        // No squeezing past the corner of a blocked cell.
        if (diagonal && (!is_free(c.x + dx, c.y) || !is_free(c.x, c.y + dy))) continue;
        const cv::Point n(c.x + dx, c.y + dy);
        const double step = diagonal ? kSqrt2 : 1.0;
        const double candidate = cost[current] + step;
        if (candidate < cost[index(n)]) {
          cost[index(n)] = candidate;
          parent[index(n)] = current;
          open.emplace(candidate + OctileCells(n, goal), index(n));
        }
      }
    }
  }
  if (!closed[index(goal)]) return {};
  std::vector<cv::Point> cells;
  for (int at = index(goal); at != -1; at = parent[at]) cells.emplace_back(at % cols, at / cols);
  std::reverse(cells.begin(), cells.end());
  return cells;
}

// Start, the centres of the cells where the path turns, goal.
std::vector<Eigen::Vector2d> TurningPoints(const GridGeometry& geometry, const std::vector<cv::Point>& cells,
                                           const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy) {
  std::vector<Eigen::Vector2d> points = {start_xy};
  for (size_t i = 1; i + 1 < cells.size(); ++i) {
    if (cells[i] - cells[i - 1] != cells[i + 1] - cells[i]) points.push_back(geometry.CellCentre(cells[i]));
  }
  points.push_back(goal_xy);
  return points;
}

// Distance from p to the axis-aligned box [lo, hi] (0 inside).
double PointBoxDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double squared = ab.squaredNorm();
  const double t = squared > 0.0 ? std::clamp((p - a).dot(ab) / squared, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Liang-Barsky: whether the segment a-b meets the closed box [lo, hi].
bool SegmentMeetsBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                     const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0.0) {
      if (a[axis] < lo[axis] || a[axis] > hi[axis]) return false;
      continue;
    }
    double enter = (lo[axis] - a[axis]) / d[axis], leave = (hi[axis] - a[axis]) / d[axis];
    if (enter > leave) std::swap(enter, leave);
    t0 = std::max(t0, enter);
    t1 = std::min(t1, leave);
    if (t0 > t1) return false;
  }
  return true;
}

// Two disjoint convex sets are nearest at a vertex of one of them: the segment's
// end points against the box, the box's corners against the segment.
double SegmentBoxDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                          const Eigen::Vector2d& hi) {
  if (SegmentMeetsBox(a, b, lo, hi)) return 0.0;
  double best = std::min(PointBoxDistance(a, lo, hi), PointBoxDistance(b, lo, hi));
  for (const Eigen::Vector2d& corner : {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    best = std::min(best, PointSegmentDistance(corner, a, b));
  }
  return best;
}

}  // namespace

const char* PlanStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartOutside:
      return "start outside the map";
    case PlanStatus::kGoalOutside:
      return "goal outside the map";
    case PlanStatus::kStartBlocked:
      return "start blocked";
    case PlanStatus::kGoalBlocked:
      return "goal blocked";
    case PlanStatus::kNoPath:
      break;
  }
  return "no path";
}

cv::Mat1f ClearanceMap(const OccupancyGrid& grid, bool unknown_is_free) {
  const GridGeometry& g = grid.geometry();
  // One ring of "outside" cells around the grid, so that the edge blocks like unknown.
  const uint8_t outside = Blocks(CellState::kUnknown, unknown_is_free) ? 0 : 255;
  cv::Mat1b free_mask(g.rows + 2, g.cols + 2, outside);
  const cv::Mat1b states = grid.States();
  int blockers = outside == 0 ? 1 : 0;
  for (int row = 0; row < g.rows; ++row) {
    for (int col = 0; col < g.cols; ++col) {
      const bool blocks = Blocks(static_cast<CellState>(states(row, col)), unknown_is_free);
      free_mask(row + 1, col + 1) = blocks ? 0 : 255;
      blockers += blocks;
    }
  }
  if (blockers == 0) return cv::Mat1f(g.rows, g.cols, std::numeric_limits<float>::infinity());
  cv::Mat1f distance_cells;
  cv::distanceTransform(free_mask, distance_cells, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat1f clearance = distance_cells(cv::Rect(1, 1, g.cols, g.rows)).clone();
  clearance = (clearance - 0.5f) * static_cast<float>(g.cell_m);
  return clearance;
}

cv::Mat1b InflatedObstacles(const OccupancyGrid& grid, double robot_radius_m, bool unknown_is_free) {
  if (!(robot_radius_m >= 0.0) || !std::isfinite(robot_radius_m)) {
    throw InputError("", "planner.robot_radius_m", "must be a finite number >= 0");
  }
  const cv::Mat1f clearance = ClearanceMap(grid, unknown_is_free);
  cv::Mat1b blocked(clearance.size());
  for (int row = 0; row < clearance.rows; ++row) {
    for (int col = 0; col < clearance.cols; ++col) {
      blocked(row, col) = clearance(row, col) < robot_radius_m ? 255 : 0;
    }
  }
  return blocked;
}

bool SegmentIsClear(const GridGeometry& geometry, const cv::Mat1b& blocked, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b) {
  bool clear = true;
  TraceCells(geometry, a, b, [&](const CellCrossing& crossing) {
    clear = geometry.Contains(crossing.cell) && !blocked(crossing.cell);
    return clear;
  });
  return clear;
}

std::vector<Eigen::Vector2d> ShortcutWaypoints(const GridGeometry& geometry, const cv::Mat1b& blocked,
                                               const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> kept = {points.front()};
  size_t at = 0;
  while (at + 1 < points.size()) {
    size_t next = at + 1;  // neighbours along the path are kept even if the check fails
    for (size_t j = points.size() - 1; j > at + 1; --j) {
      if (SegmentIsClear(geometry, blocked, points[at], points[j])) {
        next = j;
        break;
      }
    }
    kept.push_back(points[next]);
    at = next;
  }
  return kept;
}

double PolylineLength(const std::vector<Eigen::Vector2d>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

double PathClearance(const OccupancyGrid& grid, const std::vector<Eigen::Vector2d>& waypoints) {
  const GridGeometry& g = grid.geometry();
  const cv::Mat1b states = grid.States();
  double best = std::numeric_limits<double>::infinity();
  if (waypoints.empty()) return best;
  for (int row = 0; row < g.rows; ++row) {
    for (int col = 0; col < g.cols; ++col) {
      if (states(row, col) != static_cast<uint8_t>(CellState::kOccupied)) continue;
      const Eigen::Vector2d lo(g.origin_x_m + col * g.cell_m, g.origin_y_m + row * g.cell_m);
      const Eigen::Vector2d hi = lo + Eigen::Vector2d::Constant(g.cell_m);
      if (waypoints.size() == 1) best = std::min(best, PointBoxDistance(waypoints[0], lo, hi));
      for (size_t i = 1; i < waypoints.size() && best > 0.0; ++i) {
        best = std::min(best, SegmentBoxDistance(waypoints[i - 1], waypoints[i], lo, hi));
      }
    }
  }
  return best;
}

PathPlan CheckStartAndGoal(const OccupancyGrid& grid, const cv::Mat1b& blocked, const Eigen::Vector2d& start_xy,
                           const Eigen::Vector2d& goal_xy, const PlannerOptions& options) {
  if (!start_xy.allFinite()) throw InputError("", "start", "non-finite coordinates " + FormatPoint(start_xy));
  if (!goal_xy.allFinite()) throw InputError("", "goal", "non-finite coordinates " + FormatPoint(goal_xy));
  const GridGeometry& g = grid.geometry();
  const cv::Point start = g.CellOf(start_xy), goal = g.CellOf(goal_xy);
  if (!g.Contains(start)) return Failure(PlanStatus::kStartOutside, "start " + FormatPoint(start_xy) + " is outside the map");
  if (!g.Contains(goal)) return Failure(PlanStatus::kGoalOutside, "goal " + FormatPoint(goal_xy) + " is outside the map");
  const auto why_blocked = [&](const cv::Point& cell) {
    const CellState state = grid.State(cell);
    if (Blocks(state, options.unknown_is_free)) return std::string("is in an ") + CellStateName(state) + " cell";
    return std::string("is within the robot radius of an obstacle");
  };
  if (blocked(start)) return Failure(PlanStatus::kStartBlocked, "start " + FormatPoint(start_xy) + " " + why_blocked(start));
  if (blocked(goal)) return Failure(PlanStatus::kGoalBlocked, "goal " + FormatPoint(goal_xy) + " " + why_blocked(goal));
  PathPlan plan;
  plan.status = PlanStatus::kOk;
  return plan;
}

std::string NoPathMessage(const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy, double robot_radius_m) {
  return "no path from " + FormatPoint(start_xy) + " to " + FormatPoint(goal_xy) + " for a robot of radius " +
         std::to_string(robot_radius_m) + " m";
}

PathPlan PlanPath(const OccupancyGrid& grid, const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy,
                  const PlannerOptions& options) {
  if (!start_xy.allFinite()) throw InputError("", "start", "non-finite coordinates " + FormatPoint(start_xy));
  if (!goal_xy.allFinite()) throw InputError("", "goal", "non-finite coordinates " + FormatPoint(goal_xy));
  const cv::Mat1b blocked = InflatedObstacles(grid, options.robot_radius_m, options.unknown_is_free);
  const PathPlan ends = CheckStartAndGoal(grid, blocked, start_xy, goal_xy, options);
  if (!ends.ok()) return ends;
  const GridGeometry& g = grid.geometry();
  const std::vector<cv::Point> cells = SearchCells(blocked, g.CellOf(start_xy), g.CellOf(goal_xy));
  if (cells.empty()) return Failure(PlanStatus::kNoPath, NoPathMessage(start_xy, goal_xy, options.robot_radius_m));
  PathPlan plan;
  plan.status = PlanStatus::kOk;
  plan.waypoints = TurningPoints(g, cells, start_xy, goal_xy);
  if (options.shortcut) plan.waypoints = ShortcutWaypoints(g, blocked, plan.waypoints);
  plan.length_m = PolylineLength(plan.waypoints);
  return plan;
}

}  // namespace rovio
