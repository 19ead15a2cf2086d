#include "core/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace rovio {
namespace {

constexpr const char* kOptionsField = "occupancy_grid";

std::string FormatPoint(const Eigen::Vector2d& xy) {
  std::ostringstream out;
  out << "(" << xy.x() << ", " << xy.y() << ")";
  return out.str();
}

void RequireFinite(const Eigen::Vector2d& xy, const char* what) {
  if (!xy.allFinite()) {
    throw InputError("", what, "non-finite coordinates " + FormatPoint(xy));
  }
}

void RequireCellSize(double cell_m) {
  if (!std::isfinite(cell_m) || cell_m <= 0.0) {
    throw InputError("", std::string(kOptionsField) + ".cell_m",
                     "must be a positive number of metres, got " + std::to_string(cell_m));
  }
}

void RequireOpenInterval(double value, double low, double high, const char* name) {
  if (!(value > low && value < high)) {
    std::ostringstream problem;
    problem << "value " << value << " is outside (" << low << ", " << high << ")";
    throw InputError("", std::string(kOptionsField) + "." + name, problem.str());
  }
}

void ValidateOptions(const OccupancyGridOptions& o) {
  const std::string prefix = std::string(kOptionsField) + ".";
  if (o.hit_threshold < 1) throw InputError("", prefix + "hit_threshold", "must be at least 1");
  // A hit must raise and a miss must lower the log-odds.
  RequireOpenInterval(o.prob_hit, 0.5, 1.0, "prob_hit");
  RequireOpenInterval(o.prob_miss, 0.0, 0.5, "prob_miss");
  RequireOpenInterval(o.clamp_min, 0.0, 1.0, "clamp_min");
  RequireOpenInterval(o.clamp_max, o.clamp_min, 1.0, "clamp_max");
  RequireOpenInterval(o.occupied_threshold, 0.0, 1.0, "occupied_threshold");
  if (std::isnan(o.max_range_m) || o.max_range_m <= 0.0) {
    throw InputError("", prefix + "max_range_m", "must be positive (or infinity for no limit)");
  }
  if (o.grow_margin_cells < 0) throw InputError("", prefix + "grow_margin_cells", "must not be negative");
  if (o.max_cells < 1) throw InputError("", prefix + "max_cells", "must be at least 1");
}

// A cell as one integer, for sorting and de-duplicating the cells of a scan.
int64_t CellKey(const cv::Point& cell, int cols) { return int64_t{cell.y} * cols + cell.x; }

void SortUnique(std::vector<int64_t>& keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
}

}  // namespace

const char* CellStateName(CellState state) {
  switch (state) {
    case CellState::kFree:
      return "free";
    case CellState::kOccupied:
      return "occupied";
    case CellState::kUnknown:
      break;
  }
  return "unknown";
}

double LogOddsOf(double probability) { return std::log(probability / (1.0 - probability)); }
double ProbabilityOf(double log_odds) { return 1.0 / (1.0 + std::exp(-log_odds)); }

cv::Point GridGeometry::CellOf(const Eigen::Vector2d& xy) const {
  return cv::Point(static_cast<int>(std::floor((xy.x() - origin_x_m) / cell_m)),
                   static_cast<int>(std::floor((xy.y() - origin_y_m) / cell_m)));
}

Eigen::Vector2d GridGeometry::CellCentre(const cv::Point& cell) const {
  return Eigen::Vector2d(origin_x_m + (cell.x + 0.5) * cell_m, origin_y_m + (cell.y + 0.5) * cell_m);
}

bool GridGeometry::Contains(const cv::Point& cell) const {
  return cell.x >= 0 && cell.y >= 0 && cell.x < cols && cell.y < rows;
}

void TraceCells(const GridGeometry& geometry, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                const std::function<bool(const CellCrossing&)>& visit) {
  RequireFinite(from, "ray");
  RequireFinite(to, "ray");
  RequireCellSize(geometry.cell_m);
  const Eigen::Vector2d origin(geometry.origin_x_m, geometry.origin_y_m);
  // Work in lattice units: one cell is 1 x 1, cell (i, j) covers [i, i+1) x [j, j+1).
  const Eigen::Vector2d a = (from - origin) / geometry.cell_m;
  const Eigen::Vector2d b = (to - origin) / geometry.cell_m;
  const Eigen::Vector2d d = b - a;
  const double length_m = (to - from).norm();
  cv::Point cell(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())));
  const cv::Point end(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())));

  constexpr double kNever = std::numeric_limits<double>::infinity();
  const int step_x = d.x() > 0 ? 1 : -1;
  const int step_y = d.y() > 0 ? 1 : -1;
  // Segment parameter t in [0, 1] at which the next x (y) cell boundary is crossed.
  double next_x = kNever, next_y = kNever, delta_x = kNever, delta_y = kNever;
  if (d.x() != 0.0) {
    next_x = ((step_x > 0 ? cell.x + 1 : cell.x) - a.x()) / d.x();
    delta_x = 1.0 / std::abs(d.x());
  }
  if (d.y() != 0.0) {
    next_y = ((step_y > 0 ? cell.y + 1 : cell.y) - a.y()) / d.y();
    delta_y = 1.0 / std::abs(d.y());
  }

  if (!visit({cell, 0.0})) return;
  while (cell != end) {
    // Once one coordinate has reached the end cell only the other may move; this
    // keeps rounding from stepping past the end.
    bool move_x, move_y;
    if (cell.x == end.x) {
      move_x = false;
      move_y = true;
    } else if (cell.y == end.y) {
      move_x = true;
      move_y = false;
    } else {
      move_x = next_x <= next_y;
      move_y = next_y <= next_x;
    }
    const double t = std::clamp(move_x ? next_x : next_y, 0.0, 1.0);
    if (move_x) {
      cell.x += step_x;
      next_x += delta_x;
    }
    if (move_y) {
      cell.y += step_y;
      next_y += delta_y;
    }
    if (!visit({cell, t * length_m})) return;
  }
}

std::vector<cv::Point> CellsOnSegment(const GridGeometry& geometry, const Eigen::Vector2d& from,
                                      const Eigen::Vector2d& to) {
  std::vector<cv::Point> cells;
  TraceCells(geometry, from, to, [&](const CellCrossing& crossing) {
    cells.push_back(crossing.cell);
    return true;
  });
  return cells;
}

OccupancyGrid::OccupancyGrid(double cell_m, const OccupancyGridOptions& options)
    : OccupancyGrid(GridGeometry{0.0, 0.0, cell_m, 0, 0}, options) {}

OccupancyGrid::OccupancyGrid(const GridGeometry& geometry, const OccupancyGridOptions& options)
    : options_(options) {
  RequireCellSize(geometry.cell_m);
  if (!std::isfinite(geometry.origin_x_m) || !std::isfinite(geometry.origin_y_m)) {
    throw InputError("", std::string(kOptionsField) + ".origin", "must be finite");
  }
  if (geometry.cols < 0 || geometry.rows < 0) {
    throw InputError("", std::string(kOptionsField) + ".size", "cols and rows must not be negative");
  }
  if (int64_t{geometry.cols} * geometry.rows > options.max_cells) {
    throw InputError("", std::string(kOptionsField) + ".size", "more cells than max_cells");
  }
  ValidateOptions(options_);
  miss_log_odds_ = LogOddsOf(options_.prob_miss);
  hit_log_odds_ = LogOddsOf(options_.prob_hit);
  min_log_odds_ = LogOddsOf(options_.clamp_min);
  max_log_odds_ = LogOddsOf(options_.clamp_max);
  occupied_log_odds_ = LogOddsOf(options_.occupied_threshold);
  Allocate(geometry);
}

OccupancyGrid OccupancyGrid::FromStates(const GridGeometry& geometry, const cv::Mat1b& states,
                                        const OccupancyGridOptions& options) {
  OccupancyGrid grid(geometry, options);
  if (states.rows != geometry.rows || states.cols != geometry.cols) {
    throw InputError("", "states",
                     "size " + std::to_string(states.cols) + " x " + std::to_string(states.rows) +
                         " does not match the geometry's " + std::to_string(geometry.cols) + " x " +
                         std::to_string(geometry.rows));
  }
  const auto threshold_hits = static_cast<uint16_t>(std::min(options.hit_threshold, 65535));
  for (int row = 0; row < states.rows; ++row) {
    for (int col = 0; col < states.cols; ++col) {
      const uint8_t value = states(row, col);
      if (value > static_cast<uint8_t>(CellState::kOccupied)) {
        throw InputError("", "states", "cell (" + std::to_string(col) + ", " + std::to_string(row) +
                                           ") holds " + std::to_string(value) + ", not a CellState");
      }
      const auto state = static_cast<CellState>(value);
      if (state == CellState::kUnknown) continue;
      grid.observed_(row, col) = 1;
      if (state == CellState::kOccupied) {
        grid.log_odds_(row, col) = static_cast<float>(grid.max_log_odds_);
        grid.hits_(row, col) = threshold_hits;
      } else {
        grid.log_odds_(row, col) = static_cast<float>(grid.min_log_odds_);
      }
    }
  }
  return grid;
}

void OccupancyGrid::Allocate(const GridGeometry& geometry) {
  geometry_ = geometry;
  log_odds_ = cv::Mat1f::zeros(geometry.rows, geometry.cols);
  hits_ = cv::Mat_<uint16_t>::zeros(geometry.rows, geometry.cols);
  observed_ = cv::Mat1b::zeros(geometry.rows, geometry.cols);
}

void OccupancyGrid::GrowToInclude(const Eigen::Vector2d& xy) {
  RequireFinite(xy, "point");
  const cv::Point cell = geometry_.CellOf(xy);
  GrowToIncludeCells(cell, cell);
}

void OccupancyGrid::GrowToIncludeCells(const cv::Point& min_cell, const cv::Point& max_cell) {
  const int margin = options_.grow_margin_cells;
  const bool empty = geometry_.cols == 0 || geometry_.rows == 0;
  // New bounds in the current cell indices, [x0, x1) x [y0, y1).
  int64_t x0 = 0, y0 = 0, x1 = geometry_.cols, y1 = geometry_.rows;
  if (empty) {
    x0 = int64_t{min_cell.x} - margin;
    y0 = int64_t{min_cell.y} - margin;
    x1 = int64_t{max_cell.x} + 1 + margin;
    y1 = int64_t{max_cell.y} + 1 + margin;
  } else {
    if (min_cell.x < 0) x0 = int64_t{min_cell.x} - margin;
    if (min_cell.y < 0) y0 = int64_t{min_cell.y} - margin;
    if (max_cell.x >= geometry_.cols) x1 = int64_t{max_cell.x} + 1 + margin;
    if (max_cell.y >= geometry_.rows) y1 = int64_t{max_cell.y} + 1 + margin;
    if (x0 == 0 && y0 == 0 && x1 == geometry_.cols && y1 == geometry_.rows) return;
  }
  if ((x1 - x0) * (y1 - y0) > options_.max_cells) {
    throw InputError("", "ray",
                     "holding the point at cell (" + std::to_string(max_cell.x) + ", " +
                         std::to_string(max_cell.y) + ") would grow the grid to " + std::to_string(x1 - x0) +
                         " x " + std::to_string(y1 - y0) + " cells, over max_cells " +
                         std::to_string(options_.max_cells));
  }
  GridGeometry grown = geometry_;
  // Whole cells only, so the lattice stays where it was.
  grown.origin_x_m = geometry_.origin_x_m + static_cast<double>(x0) * geometry_.cell_m;
  grown.origin_y_m = geometry_.origin_y_m + static_cast<double>(y0) * geometry_.cell_m;
  grown.cols = static_cast<int>(x1 - x0);
  grown.rows = static_cast<int>(y1 - y0);

  const cv::Mat1f old_log_odds = log_odds_;
  const cv::Mat_<uint16_t> old_hits = hits_;
  const cv::Mat1b old_observed = observed_;
  const GridGeometry old = geometry_;
  Allocate(grown);
  if (!empty) {
    const cv::Rect where(static_cast<int>(-x0), static_cast<int>(-y0), old.cols, old.rows);
    old_log_odds.copyTo(log_odds_(where));
    old_hits.copyTo(hits_(where));
    old_observed.copyTo(observed_(where));
  }
}

RayEnd OccupancyGrid::ClipRay(const Eigen::Vector2d& origin_xy, const RayEnd& ray) const {
  const Eigen::Vector2d along = ray.end_xy - origin_xy;
  const double length_m = along.norm();
  if (length_m <= options_.max_range_m) return ray;
  return RayEnd{origin_xy + along * (options_.max_range_m / length_m), false, ray.free_margin_m};
}

void OccupancyGrid::MarkMiss(const cv::Point& cell) {
  observed_(cell) = 1;
  if (options_.mode == GridMode::kLogOdds) {
    log_odds_(cell) = static_cast<float>(std::max(log_odds_(cell) + miss_log_odds_, min_log_odds_));
  }
}

void OccupancyGrid::MarkHit(const cv::Point& cell) {
  observed_(cell) = 1;
  if (hits_(cell) < 65535) ++hits_(cell);
  if (options_.mode == GridMode::kLogOdds) {
    log_odds_(cell) = static_cast<float>(std::min(log_odds_(cell) + hit_log_odds_, max_log_odds_));
  }
}

void OccupancyGrid::InsertRay(const Eigen::Vector2d& origin_xy, const Eigen::Vector2d& end_xy, bool hit) {
  InsertScan(origin_xy, {RayEnd{end_xy, hit}});
}

void OccupancyGrid::InsertScan(const Eigen::Vector2d& origin_xy, const std::vector<RayEnd>& rays) {
  RequireFinite(origin_xy, "ray origin");
  std::vector<RayEnd> clipped;
  clipped.reserve(rays.size());
  cv::Point min_cell = geometry_.CellOf(origin_xy), max_cell = min_cell;
  for (const RayEnd& ray : rays) {
    RequireFinite(ray.end_xy, "ray end");
    clipped.push_back(ClipRay(origin_xy, ray));
    const cv::Point cell = geometry_.CellOf(clipped.back().end_xy);
    min_cell = cv::Point(std::min(min_cell.x, cell.x), std::min(min_cell.y, cell.y));
    max_cell = cv::Point(std::max(max_cell.x, cell.x), std::max(max_cell.y, cell.y));
  }
  if (clipped.empty()) return;
  // A segment stays inside the bounding box of its end points, so this is enough room.
  GrowToIncludeCells(min_cell, max_cell);

  const int cols = geometry_.cols;
  std::vector<int64_t> free_keys, hit_keys;
  for (const RayEnd& ray : clipped) {
    const cv::Point end_cell = geometry_.CellOf(ray.end_xy);
    const double length = (ray.end_xy - origin_xy).norm();
    const double free_length = length - std::max(0.0, ray.free_margin_m);
    if (free_length > 0.0) {
      const Eigen::Vector2d free_end = origin_xy + (ray.end_xy - origin_xy) * (free_length / length);
      const cv::Point free_end_cell = geometry_.CellOf(free_end);
      TraceCells(geometry_, origin_xy, free_end, [&](const CellCrossing& crossing) {
        if (crossing.cell == end_cell || crossing.cell == free_end_cell) return false;
        free_keys.push_back(CellKey(crossing.cell, cols));
        return true;
      });
    }
    if (ray.hit) hit_keys.push_back(CellKey(end_cell, cols));
  }

  const auto cell_of_key = [cols](int64_t key) {
    return cv::Point(static_cast<int>(key % cols), static_cast<int>(key / cols));
  };
  if (options_.mode == GridMode::kHitCount) {
    // The paper's rule counts every end point; crossed cells only become known.
    for (int64_t key : free_keys) observed_(cell_of_key(key)) = 1;
    for (int64_t key : hit_keys) MarkHit(cell_of_key(key));
    return;
  }
  SortUnique(free_keys);
  SortUnique(hit_keys);
  std::vector<int64_t> miss_keys;
  std::set_difference(free_keys.begin(), free_keys.end(), hit_keys.begin(), hit_keys.end(),
                      std::back_inserter(miss_keys));
  for (int64_t key : miss_keys) MarkMiss(cell_of_key(key));
  for (int64_t key : hit_keys) MarkHit(cell_of_key(key));
}

CellState OccupancyGrid::State(const cv::Point& cell) const {
  if (!geometry_.Contains(cell) || !observed_(cell)) return CellState::kUnknown;
  if (options_.mode == GridMode::kHitCount) {
    return hits_(cell) >= options_.hit_threshold ? CellState::kOccupied : CellState::kFree;
  }
  return log_odds_(cell) >= occupied_log_odds_ ? CellState::kOccupied : CellState::kFree;
}

double OccupancyGrid::Probability(const cv::Point& cell) const {
  if (options_.mode == GridMode::kLogOdds) return ProbabilityOf(LogOdds(cell));
  switch (State(cell)) {
    case CellState::kOccupied:
      return 1.0;
    case CellState::kFree:
      return 0.0;
    case CellState::kUnknown:
      break;
  }
  return 0.5;
}

double OccupancyGrid::LogOdds(const cv::Point& cell) const {
  return geometry_.Contains(cell) ? log_odds_(cell) : 0.0;
}

int OccupancyGrid::Hits(const cv::Point& cell) const { return geometry_.Contains(cell) ? hits_(cell) : 0; }

bool OccupancyGrid::Observed(const cv::Point& cell) const {
  return geometry_.Contains(cell) && observed_(cell) != 0;
}

cv::Mat1b OccupancyGrid::States() const {
  cv::Mat1b states(geometry_.rows, geometry_.cols);
  for (int row = 0; row < geometry_.rows; ++row) {
    for (int col = 0; col < geometry_.cols; ++col) {
      states(row, col) = static_cast<uint8_t>(State(cv::Point(col, row)));
    }
  }
  return states;
}

std::vector<Eigen::Vector2d> OccupancyGrid::OccupiedCentres() const {
  std::vector<Eigen::Vector2d> centres;
  for (int row = 0; row < geometry_.rows; ++row) {
    for (int col = 0; col < geometry_.cols; ++col) {
      const cv::Point cell(col, row);
      if (State(cell) == CellState::kOccupied) centres.push_back(geometry_.CellCentre(cell));
    }
  }
  return centres;
}

}  // namespace rovio
