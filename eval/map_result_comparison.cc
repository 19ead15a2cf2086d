#include "eval/map_result_comparison.h"

#include <Eigen/Geometry>

#include "core/camera_model.h"

namespace rovio {

Eigen::Vector2d StepViewpoint(const StepResult& step) {
  if (!step.truth) return step.origin_world;
  // The down camera's offset from the robot, carried from the estimated pose
  // to the true one.
  const Eigen::Vector2d offset = step.origin_world - Eigen::Vector2d(step.pose.x_m, step.pose.y_m);
  const Eigen::Rotation2Dd undo(DegToRad(step.truth->yaw_deg) - step.pose.yaw_rad);
  return Eigen::Vector2d(step.truth->x_m, step.truth->y_m) + undo * offset;
}

std::vector<Eigen::Vector2d> StationViewpoints(const MapResult& result) {
  std::vector<Eigen::Vector2d> viewpoints;
  for (const StationResult& station : result.stations) {
    const StepResult* first = nullptr;
    for (const StepResult& s : result.steps) {
      if (s.station == station.station && s.step == 0) first = &s;
    }
    if (first) viewpoints.push_back(StepViewpoint(*first));
  }
  return viewpoints;
}

std::vector<Eigen::Vector2d> StepViewpoints(const MapResult& result) {
  std::vector<Eigen::Vector2d> viewpoints;
  for (const StepResult& s : result.steps) viewpoints.push_back(StepViewpoint(s));
  return viewpoints;
}

std::vector<Eigen::Vector2d> FreeCentres(const OccupancyGrid& grid) {
  const cv::Mat1b states = grid.States();
  std::vector<Eigen::Vector2d> centres;
  for (int row = 0; row < states.rows; ++row) {
    for (int col = 0; col < states.cols; ++col) {
      if (states(row, col) == static_cast<uint8_t>(CellState::kFree)) {
        centres.push_back(grid.geometry().CellCentre(cv::Point(col, row)));
      }
    }
  }
  return centres;
}

MapResultComparison CompareMapResult(const MapResult& result, const FloorPlanTruth& truth,
                                     const MapperOptions& mapper) {
  MapResultComparison out;
  out.occupied = result.grid.OccupiedCentres();
  out.viewpoints = StationViewpoints(result);
  out.free.centres = FreeCentres(result.grid);
  out.free.viewpoints = StepViewpoints(result);
  MapComparisonOptions compare;
  compare.max_range_m = mapper.max_range_m;
  out.comparison = CompareMap(out.occupied, out.free, mapper.cell_m, out.viewpoints, truth, compare);
  return out;
}

}  // namespace rovio
