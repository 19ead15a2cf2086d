#include "core/navigation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace rovio {
namespace {

double WrapAngle(double rad) {
  double wrapped = std::remainder(rad, 2.0 * kPi);  // [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

void ValidateOptions(const NavigationOptions& o) {
  if (o.bins < 1 || o.bins > 3600) throw InputError("", "navigation.bins", "must be in [1, 3600]");
  if (!std::isfinite(o.robot_radius_m) || o.robot_radius_m < 0.0) {
    throw InputError("", "navigation.robot_radius_m", "must be a finite number >= 0");
  }
  if (!std::isfinite(o.safety_distance_m) || o.safety_distance_m < o.robot_radius_m) {
    throw InputError("", "navigation.safety_distance_m",
                     "must be at least robot_radius_m (it is measured from the robot's centre)");
  }
  if (!std::isfinite(o.max_look_m) || o.max_look_m <= 0.0) {
    throw InputError("", "navigation.max_look_m", "must be a positive number");
  }
  if (!std::isfinite(o.near_radius_m) || o.near_radius_m < 0.0) {
    throw InputError("", "navigation.near_radius_m", "must be a finite number >= 0");
  }
  if (std::isnan(o.tie_tolerance_m)) throw InputError("", "navigation.tie_tolerance_m", "must be a number");
}

class DirectionScorer {
 public:
  DirectionScorer(const OccupancyGrid& grid, const Pose2D& pose, const NavigationOptions& options)
      : grid_(grid), position_(pose.x_m, pose.y_m), options_(options) {}

  // Step 3 of the rule: the open length of the strip swept along `heading_rad`.
  double ClearDistance(double heading_rad) const {
    const Eigen::Vector2d along(std::cos(heading_rad), std::sin(heading_rad));
    const Eigen::Vector2d left(-along.y(), along.x());
    const double radius = options_.robot_radius_m;
    const int rays = 1 + static_cast<int>(std::ceil(2.0 * radius / (0.5 * grid_.geometry().cell_m)));
    double clear = options_.max_look_m;
    for (int i = 0; i < rays; ++i) {
      const double offset = rays == 1 ? 0.0 : -radius + 2.0 * radius * i / (rays - 1);
      const Eigen::Vector2d from = position_ + offset * left;
      TraceCells(grid_.geometry(), from, from + options_.max_look_m * along, [&](const CellCrossing& crossing) {
        if (crossing.enter_m >= clear) return false;
        if (Blocks(crossing.cell)) {
          clear = crossing.enter_m;
          return false;
        }
        return true;
      });
    }
    return clear;
  }

  // Step 5's tie-break: mean occupancy of the near cells within half a bin of the heading.
  double NearOccupancy(double heading_rad, double half_bin_rad) const {
    const GridGeometry& g = grid_.geometry();
    const double r = options_.near_radius_m;
    const cv::Point low = g.CellOf(position_ - Eigen::Vector2d(r, r));
    const cv::Point high = g.CellOf(position_ + Eigen::Vector2d(r, r));
    double sum = 0.0;
    int count = 0;
    for (int row = low.y; row <= high.y; ++row) {
      for (int col = low.x; col <= high.x; ++col) {
        const cv::Point cell(col, row);
        const Eigen::Vector2d offset = g.CellCentre(cell) - position_;
        const double distance = offset.norm();
        if (distance > r || distance == 0.0) continue;
        const double bearing = std::atan2(offset.y(), offset.x());
        if (std::abs(WrapAngle(bearing - heading_rad)) > half_bin_rad) continue;
        sum += grid_.Probability(cell);
        ++count;
      }
    }
    return count == 0 ? 0.5 : sum / count;
  }

 private:
  bool Blocks(const cv::Point& cell) const {
    switch (grid_.State(cell)) {
      case CellState::kOccupied:
        return true;
      case CellState::kFree:
        return false;
      case CellState::kUnknown:
        break;
    }
    // The robot stands on its own footprint, mapped or not.
    return (grid_.geometry().CellCentre(cell) - position_).norm() > options_.robot_radius_m;
  }

  const OccupancyGrid& grid_;
  Eigen::Vector2d position_;
  const NavigationOptions& options_;
};

// Step 5's tie-break between two bins that tie on clearance: whether a beats b
// (b has the lower k, so an exact tie keeps b).
bool WinsTie(const DirectionCandidate& a, const DirectionCandidate& b) {
  // Means over sectors of different cell counts differ by rounding even when every
  // cell holds the same value; such differences are no reason to turn.
  constexpr double kSameOccupancy = 1e-6;
  if (std::abs(a.near_occupancy - b.near_occupancy) > kSameOccupancy) return a.near_occupancy < b.near_occupancy;
  constexpr double kSameTurn = 1e-9;  // +10 and -10 degrees come out of different sums
  return std::abs(a.turn_rad) < std::abs(b.turn_rad) - kSameTurn;
}

}  // namespace

NavigationDecision CleanestDirection(const OccupancyGrid& grid, const Pose2D& pose, const NavigationOptions& options) {
  ValidateOptions(options);
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.yaw_rad)) {
    throw InputError("", "pose", "non-finite robot pose");
  }
  const double tolerance_m = options.tie_tolerance_m < 0.0 ? 0.5 * grid.geometry().cell_m : options.tie_tolerance_m;
  const double bin_rad = 2.0 * kPi / options.bins;
  const DirectionScorer scorer(grid, pose, options);

  NavigationDecision decision;
  for (int k = 0; k < options.bins; ++k) {
    DirectionCandidate candidate;
    candidate.turn_rad = WrapAngle(bin_rad * k);
    candidate.heading_rad = WrapAngle(pose.yaw_rad + bin_rad * k);
    candidate.clear_m = scorer.ClearDistance(candidate.heading_rad);
    candidate.travel_m = std::max(0.0, candidate.clear_m - options.safety_distance_m);
    candidate.near_occupancy = scorer.NearOccupancy(candidate.heading_rad, 0.5 * bin_rad);
    decision.candidates.push_back(candidate);
  }
  // The best clearance first, then the tie-break among those within tolerance of it.
  double best_clear = 0.0;
  for (const DirectionCandidate& c : decision.candidates) best_clear = std::max(best_clear, c.clear_m);
  for (int k = 0; k < options.bins; ++k) {
    const DirectionCandidate& c = decision.candidates[k];
    if (c.clear_m < best_clear - tolerance_m) continue;
    if (decision.bin < 0 || WinsTie(c, decision.best)) {
      decision.bin = k;
      decision.best = c;
    }
  }
  decision.found = decision.best.travel_m > 0.0;
  return decision;
}

}  // namespace rovio
