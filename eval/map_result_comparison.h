#pragma once

// A mapper run against the true floor plan: the one comparison that
// `rovio-mapper` writes into scan.json ("metrics") and `rovio evaluate`
// reports in its map section (eval/evaluation.h), so that the two cannot
// disagree. docs/metrics.md, docs/mapper.md.

#include <Eigen/Core>

#include <vector>

#include "core/scan_mapper.h"
#include "eval/map_comparison.h"

namespace rovio {

struct MapResultComparison {
  std::vector<Eigen::Vector2d> occupied;    // the grid's occupied cell centres (world, m)
  std::vector<Eigen::Vector2d> viewpoints;  // per station (in order): where it scanned from
  FreeSpace free;                           // the grid's free cells, seen from every step
  MapComparison comparison;
};

// Where a step saw from: its down camera, at the true pose (pose_truth) when
// the dataset has it (what was really visible), else at the mapper's estimate.
Eigen::Vector2d StepViewpoint(const StepResult& step);

// Each station's first step's viewpoint, in order. Stations without a step 0
// are left out.
std::vector<Eigen::Vector2d> StationViewpoints(const MapResult& result);

// Every step's viewpoint: the free space's. A station's steps see from spots
// a few cm apart (the camera sits ahead of the turning axis), and a free cell
// seen by any of them was observed.
std::vector<Eigen::Vector2d> StepViewpoints(const MapResult& result);

// The centres of the grid's free cells (world, m), row by row.
std::vector<Eigen::Vector2d> FreeCentres(const OccupancyGrid& grid);

// CompareMap of the result's occupied cells against `truth`, seen from the
// stations' viewpoints, with the mapper's cell size and max range; its free
// cells' false-free measure from every step's viewpoint.
MapResultComparison CompareMapResult(const MapResult& result, const FloorPlanTruth& truth,
                                     const MapperOptions& mapper);

}  // namespace rovio
