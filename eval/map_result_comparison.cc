#include "eval/map_result_comparison.h"

#include <Eigen/Geometry>

#include "core/camera_model.h"

namespace rovio {

std::vector<Eigen::Vector2d> StationViewpoints(const MapResult& result) {
  std::vector<Eigen::Vector2d> viewpoints;
  for (const StationResult& station : result.stations) {
    const StepResult* first = nullptr;
    for (const StepResult& s : result.steps) {
      if (s.station == station.station && s.step == 0) first = &s;
    }
    if (!first) continue;
    Eigen::Vector2d origin = first->origin_world;
    if (first->truth) {
      // The down camera's offset from the robot, carried from the estimated
      // pose to the true one.
      const Eigen::Vector2d offset = first->origin_world - Eigen::Vector2d(first->pose.x_m, first->pose.y_m);
      const Eigen::Rotation2Dd undo(DegToRad(first->truth->yaw_deg) - first->pose.yaw_rad);
      origin = Eigen::Vector2d(first->truth->x_m, first->truth->y_m) + undo * offset;
    }
    viewpoints.push_back(origin);
  }
  return viewpoints;
}

MapResultComparison CompareMapResult(const MapResult& result, const FloorPlanTruth& truth,
                                     const MapperOptions& mapper) {
  MapResultComparison out;
  out.occupied = result.grid.OccupiedCentres();
  out.viewpoints = StationViewpoints(result);
  MapComparisonOptions compare;
  compare.max_range_m = mapper.max_range_m;
  out.comparison = CompareMap(out.occupied, mapper.cell_m, out.viewpoints, truth, compare);
  return out;
}

}  // namespace rovio
