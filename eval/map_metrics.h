#pragma once

// How well a map matches the synthetic world: the distance from each occupied
// cell's centre to the nearest true obstacle footprint (0 inside one), the
// papers' "map error" made exact.

#include <Eigen/Core>

#include <vector>

#include "core/json_fields.h"

namespace rovio {

struct MapError {
  int cells = 0;
  double mean_m = 0.0;
  double median_m = 0.0;
  double p90_m = 0.0;
  double within_10cm = 0.0;  // fraction of cells within 10 cm of an obstacle
};

// Distance from `p` to the nearest footprint of `scene_truth["obstacles"]` that
// touches the floor (0 inside a footprint).
double DistanceToObstaclesM(const Eigen::Vector2d& p, const Json& scene_truth);

MapError MeasureMapError(const std::vector<Eigen::Vector2d>& occupied_centres, const Json& scene_truth);

}  // namespace rovio
