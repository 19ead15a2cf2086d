#pragma once

// A 2D occupancy grid in the world frame (x forward, y left of the world
// origin; metres), fed with range rays by the scan mapper. Two update modes:
//
//  - kHitCount, the second paper's rule: each ray's end point adds a hit to its
//    cell; a cell is occupied when its hits reach `hit_threshold`. Rays only mark
//    the cells they cross as observed (free unless occupied); nothing is cleared.
//  - kLogOdds, OctoMap-style: each ray lowers the log-odds of the cells it
//    crosses by log(p_miss / (1 - p_miss)) and raises its end cell by
//    log(p_hit / (1 - p_hit)), clamped to [logit(clamp_min), logit(clamp_max)].
//
// Both modes: a cell no ray has touched is unknown. The grid grows to hold what
// is inserted, in whole cells on the lattice fixed at construction.
// docs/map.md documents the rules and defaults.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace rovio {

enum class GridMode { kHitCount, kLogOdds };

// Values of the cv::Mat1b that OccupancyGrid::States() returns.
enum class CellState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

const char* CellStateName(CellState state);  // "unknown" / "free" / "occupied"

// Where the grid lies: cell (col, row) covers x in [origin_x + col * cell,
// origin_x + (col + 1) * cell) and y likewise with row. Row indices grow with y
// (the ROS image files store the rows the other way up, see core/ros_map.h).
// Cells are cv::Point(col, row), so cv::Mat::at(cell) addresses them.
struct GridGeometry {
  double origin_x_m = 0.0;  // world x of the grid's min-x edge
  double origin_y_m = 0.0;  // world y of the grid's min-y edge
  double cell_m = 0.05;
  int cols = 0;  // cells along x
  int rows = 0;  // cells along y

  // The cell holding a world point (floor; may lie outside the grid).
  cv::Point CellOf(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d CellCentre(const cv::Point& cell) const;
  bool Contains(const cv::Point& cell) const;
  double max_x_m() const { return origin_x_m + cols * cell_m; }
  double max_y_m() const { return origin_y_m + rows * cell_m; }
};

// One cell a segment passes through, with the distance from the segment's start
// at which it enters the cell (0 for the start cell).
struct CellCrossing {
  cv::Point cell;
  double enter_m = 0.0;
};

// Amanatides-Woo traversal of the (unbounded) cell lattice of `geometry` from
// `from` to `to`, in order, both end cells included. Where the segment passes
// exactly through a cell corner it steps diagonally. The visitor returns false
// to stop early. Non-finite points throw InputError.
void TraceCells(const GridGeometry& geometry, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                const std::function<bool(const CellCrossing&)>& visit);
std::vector<cv::Point> CellsOnSegment(const GridGeometry& geometry, const Eigen::Vector2d& from,
                                      const Eigen::Vector2d& to);

struct OccupancyGridOptions {
  GridMode mode = GridMode::kLogOdds;
  // kHitCount: occupied when hits >= hit_threshold.
  int hit_threshold = 2;
  // kLogOdds (OctoMap's defaults).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  double occupied_threshold = 0.5;  // occupied when probability >= this
  // Rays are cut at this length from their origin; a hit further away counts as
  // a "no hit" ray of this length (it clears, it marks nothing occupied).
  // +infinity for no limit.
  double max_range_m = 3.5;
  // When a ray leaves the grid, the grid grows to hold it plus this many cells.
  int grow_margin_cells = 32;
  int64_t max_cells = int64_t{1} << 24;  // growth beyond this throws InputError
};

// One measured range: the end point in the world frame, and whether an
// obstacle was seen there (false: free up to there, e.g. nothing in range).
struct RayEnd {
  Eigen::Vector2d end_xy;
  bool hit = true;
  // The cells it clears stop this far short of the end (a range's expected
  // error: an overshooting range must not clear the obstacle's own cells).
  double free_margin_m = 0.0;
};

class OccupancyGrid {
 public:
  // Empty grid of `cell_m` cells whose lattice has a corner at the world origin.
  explicit OccupancyGrid(double cell_m, const OccupancyGridOptions& options = {});
  OccupancyGrid() : OccupancyGrid(0.05) {}  // not explicit: results holding a grid may be `= {}`
  // Unknown grid covering `geometry` at first; its lattice is that of `geometry`.
  explicit OccupancyGrid(const GridGeometry& geometry, const OccupancyGridOptions& options = {});

  // A grid holding given states (CellState values, rows growing with y), e.g. a
  // map read from disk or drawn by hand: occupied cells get clamp_max (and
  // hit_threshold hits), free ones clamp_min, unknown ones stay unknown.
  static OccupancyGrid FromStates(const GridGeometry& geometry, const cv::Mat1b& states,
                                  const OccupancyGridOptions& options = {});

  // One ray from the sensor at `origin_xy` to `end_xy` (world frame, metres).
  // The cells from the origin's up to, not including, the end point's are seen
  // free (with a RayEnd's free_margin_m, those up to the point that far short
  // of the end); with `hit` the end cell is seen occupied. See the class comment for
  // what that does in each mode, and max_range_m for long rays.
  void InsertRay(const Eigen::Vector2d& origin_xy, const Eigen::Vector2d& end_xy, bool hit);
  // All rays of one scan from one origin. kLogOdds updates each cell at most
  // once per scan, occupied winning over free (OctoMap's rule: dense rays do
  // not wear away a wall they graze). kHitCount counts every end point.
  void InsertScan(const Eigen::Vector2d& origin_xy, const std::vector<RayEnd>& rays);

  // Grows the grid (by whole cells, plus the growth margin) to hold `xy`.
  void GrowToInclude(const Eigen::Vector2d& xy);

  const GridGeometry& geometry() const { return geometry_; }
  const OccupancyGridOptions& options() const { return options_; }

  // Cells outside the grid are unknown.
  CellState State(const cv::Point& cell) const;
  CellState StateAt(const Eigen::Vector2d& xy) const { return State(geometry_.CellOf(xy)); }
  // kLogOdds: the cell's probability (0.5 when unknown). kHitCount: 1 occupied,
  // 0 free, 0.5 unknown.
  double Probability(const cv::Point& cell) const;
  double LogOdds(const cv::Point& cell) const;  // 0 when unknown or outside
  int Hits(const cv::Point& cell) const;        // end points counted in the cell
  bool Observed(const cv::Point& cell) const;   // touched by any ray

  // geometry().rows x geometry().cols, CellState values.
  cv::Mat1b States() const;
  std::vector<Eigen::Vector2d> OccupiedCentres() const;

 private:
  void Allocate(const GridGeometry& geometry);
  void GrowToIncludeCells(const cv::Point& min_cell, const cv::Point& max_cell);
  // The ray clipped to max_range_m, with its hit flag cleared when clipped.
  RayEnd ClipRay(const Eigen::Vector2d& origin_xy, const RayEnd& ray) const;
  void MarkMiss(const cv::Point& cell);
  void MarkHit(const cv::Point& cell);

  OccupancyGridOptions options_;
  GridGeometry geometry_;
  double miss_log_odds_ = 0.0;
  double hit_log_odds_ = 0.0;
  double min_log_odds_ = 0.0;
  double max_log_odds_ = 0.0;
  double occupied_log_odds_ = 0.0;
  cv::Mat1f log_odds_;
  cv::Mat_<uint16_t> hits_;  // saturates at 65535
  cv::Mat1b observed_;
};

double LogOddsOf(double probability);
double ProbabilityOf(double log_odds);

}  // namespace rovio
