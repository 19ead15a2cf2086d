#include "eval/map_metrics.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <limits>

namespace rovio {

double DistanceToObstaclesM(const Eigen::Vector2d& p, const Json& scene_truth) {
  double best = std::numeric_limits<double>::infinity();
  for (const Json& obstacle : scene_truth.at("obstacles")) {
    if (!obstacle.value("touches_floor", true)) continue;
    std::vector<cv::Point2f> polygon;
    for (const Json& q : obstacle.at("footprint")) polygon.emplace_back(q[0].get<float>(), q[1].get<float>());
    // pointPolygonTest: signed distance, positive inside.
    const double d = cv::pointPolygonTest(polygon, cv::Point2f(float(p.x()), float(p.y())), true);
    best = std::min(best, d >= 0.0 ? 0.0 : -d);
  }
  return best;
}

MapError MeasureMapError(const std::vector<Eigen::Vector2d>& occupied_centres, const Json& scene_truth) {
  MapError error;
  std::vector<double> distances;
  for (const Eigen::Vector2d& p : occupied_centres) distances.push_back(DistanceToObstaclesM(p, scene_truth));
  error.cells = static_cast<int>(distances.size());
  if (distances.empty()) return error;
  std::sort(distances.begin(), distances.end());
  double sum = 0.0;
  int near = 0;
  for (double d : distances) {
    sum += d;
    near += d <= 0.10;
  }
  error.mean_m = sum / distances.size();
  error.median_m = distances[distances.size() / 2];
  error.p90_m = distances[std::min(distances.size() - 1, distances.size() * 9 / 10)];
  error.within_10cm = static_cast<double>(near) / distances.size();
  return error;
}

}  // namespace rovio
