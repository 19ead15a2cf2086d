#include "core/cell_decomposition_planner.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>

#include "core/error.h"

namespace rovio {
namespace {

// The decomposition works in cell units: cell (col, row)'s centre is (col, row).
// The map's border is the rectangle [-0.5, cols - 0.5] x [-0.5, rows - 0.5].
using Point = Eigen::Vector2d;

constexpr int kBottomBorder = -1;  // "edge" ids of the map's border in a strip
constexpr int kTopBorder = -2;
constexpr double kTiny = 1e-9;

// A non-vertical polygon edge, left end first.
struct Edge {
  Point left, right;
  double YAt(double x) const { return left.y() + (right.y() - left.y()) * (x - left.x()) / (right.x() - left.x()); }
};

// What bounds a free stretch of a strip from below or above.
struct Bound {
  int edge = kBottomBorder;  // index into the edges, or a border id
  double y_left = 0.0, y_right = 0.0;
};

// A free stretch of one strip, and the cell it belongs to.
struct Stretch {
  Bound bottom, top;
  int cell = -1;
};

Point ToWorld(const GridGeometry& g, const Point& p) {
  return {g.origin_x_m + (p.x() + 0.5) * g.cell_m, g.origin_y_m + (p.y() + 0.5) * g.cell_m};
}

void CheckOptions(const CellPlannerOptions& options) {
  const double tolerance = options.polygon_tolerance_cells;
  if (!(tolerance >= 0.0 && tolerance <= 0.5)) {
    throw InputError("", "planner.polygon_tolerance_cells", "must be in [0, 0.5] cells, found " + std::to_string(tolerance));
  }
}

// The blocked cells as simplified polygons (cell units). cv::findContours
// traces the centres of a region's outer pixels, half a pixel inside its
// outline (a one-pixel line has no area at all). So the mask is upsampled
// twice and grown by one of its pixels: the traced outline then runs a quarter
// of a cell outside the blocked cells' squares, and a polygon simplified within
// tolerance <= 0.25 cell still covers them (the cost: a gap stays open when two
// free inflated cells wide; A* passes one). Up to 0.5 cell, two polygons (or a
// polygon and its holes) still never cross. A vertex beyond the map's edge is
// moved onto it.
std::vector<std::vector<Point>> ObstaclePolygons(const cv::Mat1b& blocked, double tolerance_cells) {
  constexpr int kPad = 2;  // free pixels around the map, so that every region has a closed outline
  cv::Mat1b upsampled, padded;
  cv::resize(blocked, upsampled, cv::Size(2 * blocked.cols, 2 * blocked.rows), 0, 0, cv::INTER_NEAREST);
  cv::copyMakeBorder(upsampled, padded, kPad, kPad, kPad, kPad, cv::BORDER_CONSTANT, 0);
  cv::dilate(padded, padded, cv::Mat1b(3, 3, uint8_t{1}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(padded, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const auto to_cells = [](int pixel, int cells) {
    const double v = (pixel - kPad) / 2.0 - 0.25;  // upsampled pixel centre in cell units
    return std::clamp(v, -0.5, cells - 0.5);
  };
  std::vector<std::vector<Point>> polygons;
  for (const std::vector<cv::Point>& contour : contours) {
    std::vector<cv::Point> simplified;
    cv::approxPolyDP(contour, simplified, 2.0 * tolerance_cells, /*closed=*/true);
    std::vector<Point> polygon;
    for (const cv::Point& p : simplified) polygon.emplace_back(to_cells(p.x, blocked.cols), to_cells(p.y, blocked.rows));
    polygons.push_back(std::move(polygon));
  }
  return polygons;
}

std::vector<Edge> NonVerticalEdges(const std::vector<std::vector<Point>>& polygons) {
  std::vector<Edge> edges;
  for (const std::vector<Point>& polygon : polygons) {
    for (size_t i = 0; i < polygon.size(); ++i) {
      const Point& a = polygon[i];
      const Point& b = polygon[(i + 1) % polygon.size()];
      if (a.x() == b.x()) continue;  // vertical edges bound no strip from above or below
      edges.push_back(a.x() < b.x() ? Edge{a, b} : Edge{b, a});
    }
  }
  return edges;
}

// The sweep's stops: every vertex abscissa within the map's border, and the border.
std::vector<double> SweepStops(const std::vector<std::vector<Point>>& polygons, int cols) {
  std::vector<double> stops = {-0.5, cols - 0.5};
  for (const std::vector<Point>& polygon : polygons) {
    for (const Point& p : polygon) stops.push_back(p.x());
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  return stops;
}

// The free stretches of the strip [x0, x1]: between consecutive edges spanning
// it, ordered by height, those with an even number of edges below (the polygons'
// outlines and holes are nested closed curves: even-odd is inside-outside).
std::vector<Stretch> FreeStretches(const std::vector<Edge>& edges, double x0, double x1, int rows) {
  const double mid = 0.5 * (x0 + x1);
  std::vector<std::pair<double, int>> spanning;  // (height at mid, edge)
  for (size_t i = 0; i < edges.size(); ++i) {
    if (edges[i].left.x() <= x0 && edges[i].right.x() >= x1) spanning.emplace_back(edges[i].YAt(mid), static_cast<int>(i));
  }
  std::sort(spanning.begin(), spanning.end());
  std::vector<Bound> bounds = {Bound{kBottomBorder, -0.5, -0.5}};
  for (const auto& [y, e] : spanning) bounds.push_back(Bound{e, edges[e].YAt(x0), edges[e].YAt(x1)});
  bounds.push_back(Bound{kTopBorder, rows - 0.5, rows - 0.5});
  std::vector<Stretch> free;
  for (size_t j = 0; j + 1 < bounds.size(); j += 2) {  // j edges below: free when j is even
    const Bound& bottom = bounds[j];
    const Bound& top = bounds[j + 1];
    if (0.5 * (top.y_left + top.y_right) - 0.5 * (bottom.y_left + bottom.y_right) <= kTiny) continue;
    free.push_back(Stretch{bottom, top, -1});
  }
  return free;
}

// Cells and borders in cell units, from the sweep.
struct Sweep {
  std::vector<TrapezoidCell> cells;
  std::vector<CellBorder> borders;
};

void AddBorders(const std::vector<Stretch>& left, const std::vector<Stretch>& right, double x, Sweep& sweep) {
  for (const Stretch& l : left) {
    for (const Stretch& r : right) {
      if (l.cell == r.cell) continue;
      const double y0 = std::max(l.bottom.y_right, r.bottom.y_left);
      const double y1 = std::min(l.top.y_right, r.top.y_left);
      if (y1 - y0 <= kTiny) continue;
      const int index = static_cast<int>(sweep.borders.size());
      sweep.borders.push_back(CellBorder{l.cell, r.cell, x, y0, y1});
      sweep.cells[l.cell].borders.push_back(index);
      sweep.cells[r.cell].borders.push_back(index);
    }
  }
}

// Strip by strip; a stretch bounded by the same two edges as one of the previous
// strip continues that stretch's cell (no vertex between them on the stop).
Sweep SweepFreeSpace(const std::vector<Edge>& edges, const std::vector<double>& stops, int rows) {
  Sweep sweep;
  std::vector<Stretch> previous;
  for (size_t s = 0; s + 1 < stops.size(); ++s) {
    const double x0 = stops[s], x1 = stops[s + 1];
    std::vector<Stretch> current = FreeStretches(edges, x0, x1, rows);
    for (Stretch& stretch : current) {
      const auto same = std::find_if(previous.begin(), previous.end(), [&](const Stretch& p) {
        return p.bottom.edge == stretch.bottom.edge && p.top.edge == stretch.top.edge;
      });
      if (same != previous.end()) {
        stretch.cell = same->cell;
        TrapezoidCell& cell = sweep.cells[stretch.cell];
        cell.x1_m = x1;
        cell.bottom1_m = stretch.bottom.y_right;
        cell.top1_m = stretch.top.y_right;
        continue;
      }
      stretch.cell = static_cast<int>(sweep.cells.size());
      TrapezoidCell cell;
      cell.x0_m = x0;
      cell.x1_m = x1;
      cell.bottom0_m = stretch.bottom.y_left;
      cell.bottom1_m = stretch.bottom.y_right;
      cell.top0_m = stretch.top.y_left;
      cell.top1_m = stretch.top.y_right;
      sweep.cells.push_back(cell);
    }
    AddBorders(previous, current, x0, sweep);
    previous = std::move(current);
  }
  return sweep;
}

// Cell units to the world frame, in place.
void CellsToWorld(const GridGeometry& g, FreeSpaceDecomposition& d) {
  const auto x = [&](double v) { return g.origin_x_m + (v + 0.5) * g.cell_m; };
  const auto y = [&](double v) { return g.origin_y_m + (v + 0.5) * g.cell_m; };
  for (std::vector<Point>& polygon : d.polygons) {
    for (Point& p : polygon) p = ToWorld(g, p);
  }
  for (TrapezoidCell& c : d.cells) {
    c.x0_m = x(c.x0_m), c.x1_m = x(c.x1_m);
    c.bottom0_m = y(c.bottom0_m), c.bottom1_m = y(c.bottom1_m);
    c.top0_m = y(c.top0_m), c.top1_m = y(c.top1_m);
  }
  for (CellBorder& b : d.borders) {
    b.x_m = x(b.x_m);
    b.y0_m = y(b.y0_m), b.y1_m = y(b.y1_m);
  }
}

// The distance from `p` to the cell (0 inside), near enough to pick the cells
// next to a point that the polygons' growth left outside every cell.
double DistanceToCell(const TrapezoidCell& c, const Point& p) {
  const double x = std::clamp(p.x(), c.x0_m, c.x1_m);
  const double t = c.x1_m > c.x0_m ? (x - c.x0_m) / (c.x1_m - c.x0_m) : 0.0;
  const double bottom = c.bottom0_m + t * (c.bottom1_m - c.bottom0_m);
  const double top = c.top0_m + t * (c.top1_m - c.top0_m);
  return (Point(x, std::clamp(p.y(), bottom, top)) - p).norm();
}

// The cells holding `p`; when none does (it lies within the polygons' quarter
// cell of growth or their tolerance), those within reach of it.
std::vector<int> CellsAround(const FreeSpaceDecomposition& d, const Point& p, double reach_m) {
  std::vector<int> inside, near;
  for (size_t i = 0; i < d.cells.size(); ++i) {
    const double distance = DistanceToCell(d.cells[i], p);
    if (distance <= kTiny) inside.push_back(static_cast<int>(i));
    if (distance <= reach_m) near.push_back(static_cast<int>(i));
  }
  return inside.empty() ? near : inside;
}

// The waypoint graph: border midpoints 0..B-1, start B, goal B + 1.
struct WaypointGraph {
  std::vector<Point> nodes;
  std::vector<std::vector<int>> neighbours;
  void Join(int a, int b) {
    if (a == b) return;
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
};

WaypointGraph BuildGraph(const FreeSpaceDecomposition& d, const Point& start, const Point& goal, double reach_m) {
  WaypointGraph graph;
  for (const CellBorder& b : d.borders) graph.nodes.push_back(b.midpoint());
  const int start_node = static_cast<int>(graph.nodes.size()), goal_node = start_node + 1;
  graph.nodes.push_back(start);
  graph.nodes.push_back(goal);
  graph.neighbours.resize(graph.nodes.size());
  for (const TrapezoidCell& cell : d.cells) {
    for (size_t i = 0; i < cell.borders.size(); ++i) {
      for (size_t j = i + 1; j < cell.borders.size(); ++j) graph.Join(cell.borders[i], cell.borders[j]);
    }
  }
  const std::vector<int> start_cells = CellsAround(d, start, reach_m), goal_cells = CellsAround(d, goal, reach_m);
  for (int c : start_cells) {
    for (int b : d.cells[c].borders) graph.Join(start_node, b);
  }
  for (int c : goal_cells) {
    for (int b : d.cells[c].borders) graph.Join(goal_node, b);
    if (std::find(start_cells.begin(), start_cells.end(), c) != start_cells.end()) graph.Join(start_node, goal_node);
  }
  return graph;
}

// Dijkstra from start to goal; an edge counts only once its segment is seen to
// be clear on the inflated grid (checked when first relaxed: most never are).
std::vector<int> ShortestNodes(const WaypointGraph& graph, int start, int goal, const GridGeometry& g,
                               const cv::Mat1b& blocked) {
  const size_t n = graph.nodes.size();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<uint8_t> done(n, 0);
  std::unordered_map<int64_t, bool> clear;
  const auto is_clear = [&](int a, int b) {
    const int64_t key = static_cast<int64_t>(std::min(a, b)) * static_cast<int64_t>(n) + std::max(a, b);
    const auto [at, inserted] = clear.emplace(key, false);
    if (inserted) at->second = SegmentIsClear(g, blocked, graph.nodes[a], graph.nodes[b]);
    return at->second;
  };
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[start] = 0.0;
  open.emplace(0.0, start);
  while (!open.empty()) {
    const int u = open.top().second;
    open.pop();
    if (done[u]) continue;
    done[u] = 1;
    if (u == goal) break;
    for (int v : graph.neighbours[u]) {
      if (done[v]) continue;
      const double candidate = cost[u] + (graph.nodes[v] - graph.nodes[u]).norm();
      if (candidate < cost[v] && is_clear(u, v)) {
        cost[v] = candidate;
        parent[v] = u;
        open.emplace(candidate, v);
      }
    }
  }
  if (!done[goal]) return {};
  std::vector<int> nodes;
  for (int at = goal; at != -1; at = parent[at]) nodes.push_back(at);
  std::reverse(nodes.begin(), nodes.end());
  return nodes;
}

// The y on the vertical line x that minimises |a - p| + |p - b|, within [y0, y1]
// (the sum is convex in y: the unconstrained minimum clamped). With a and b on
// the same side of the line, b is reflected across it first.
double BestCrossing(const Point& a, Point b, double x, double y0, double y1) {
  if ((a.x() - x) * (b.x() - x) > 0.0) b.x() = 2.0 * x - b.x();
  const double y = a.x() == b.x() ? 0.5 * (a.y() + b.y()) : a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
  return std::clamp(y, y0, y1);
}

// String pulling: each waypoint slides along its border towards where the path
// through its neighbours would cross it, as far as the inflated grid lets both
// of its segments stay clear (halving the step until they do). The midpoints
// are the paper's waypoints; this makes the path through the same cells short.
std::vector<Point> PullAlongBorders(const FreeSpaceDecomposition& d, const std::vector<int>& nodes,
                                    std::vector<Point> points, const GridGeometry& g) {
  constexpr int kPasses = 32, kHalvings = 6;
  for (int pass = 0; pass < kPasses; ++pass) {
    double moved = 0.0;
    for (size_t i = 1; i + 1 < points.size(); ++i) {
      const CellBorder& border = d.borders[nodes[i]];
      const double target = BestCrossing(points[i - 1], points[i + 1], border.x_m, border.y0_m, border.y1_m);
      double step = target - points[i].y();
      for (int h = 0; h < kHalvings && std::abs(step) > 1e-6; ++h, step *= 0.5) {
        const Point candidate(border.x_m, points[i].y() + step);
        if (SegmentIsClear(g, d.blocked, points[i - 1], candidate) && SegmentIsClear(g, d.blocked, candidate, points[i + 1])) {
          moved = std::max(moved, std::abs(step));
          points[i] = candidate;
          break;
        }
      }
    }
    if (moved < 1e-3 * g.cell_m) break;
  }
  return points;
}

}  // namespace

FreeSpaceDecomposition DecomposeFreeSpace(const OccupancyGrid& grid, const CellPlannerOptions& options) {
  CheckOptions(options);
  const GridGeometry& g = grid.geometry();
  FreeSpaceDecomposition d;
  d.blocked = InflatedObstacles(grid, options.planner.robot_radius_m, options.planner.unknown_is_free);
  d.polygons = ObstaclePolygons(d.blocked, options.polygon_tolerance_cells);
  Sweep sweep = SweepFreeSpace(NonVerticalEdges(d.polygons), SweepStops(d.polygons, g.cols), g.rows);
  d.cells = std::move(sweep.cells);
  d.borders = std::move(sweep.borders);
  CellsToWorld(g, d);
  return d;
}

PathPlan PlanPathByCells(const OccupancyGrid& grid, const Eigen::Vector2d& start_xy, const Eigen::Vector2d& goal_xy,
                         const CellPlannerOptions& options) {
  if (!start_xy.allFinite() || !goal_xy.allFinite()) {
    return CheckStartAndGoal(grid, cv::Mat1b(), start_xy, goal_xy, options.planner);  // throws the InputError
  }
  const FreeSpaceDecomposition d = DecomposeFreeSpace(grid, options);
  const PathPlan ends = CheckStartAndGoal(grid, d.blocked, start_xy, goal_xy, options.planner);
  if (!ends.ok()) return ends;
  const GridGeometry& g = grid.geometry();
  // The polygons reach up to a quarter cell plus the tolerance (<= 0.5 cell) into
  // free cells: a free point lies at most that far outside every cell.
  const double reach_m = g.cell_m;
  const WaypointGraph graph = BuildGraph(d, start_xy, goal_xy, reach_m);
  const int start_node = static_cast<int>(d.borders.size());
  const std::vector<int> nodes = ShortestNodes(graph, start_node, start_node + 1, g, d.blocked);
  PathPlan plan;
  if (nodes.empty()) {
    plan.status = PlanStatus::kNoPath;
    plan.message = NoPathMessage(start_xy, goal_xy, options.planner.robot_radius_m) + " through the " +
                   std::to_string(d.cells.size()) + " cells of the decomposition";
    return plan;
  }
  plan.status = PlanStatus::kOk;
  for (int node : nodes) plan.waypoints.push_back(graph.nodes[node]);
  if (options.planner.shortcut) {
    plan.waypoints = ShortcutWaypoints(g, d.blocked, PullAlongBorders(d, nodes, plan.waypoints, g));
  }
  plan.length_m = PolylineLength(plan.waypoints);
  return plan;
}

}  // namespace rovio
