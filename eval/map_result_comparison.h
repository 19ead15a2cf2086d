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
  MapComparison comparison;
};

// Where each station saw from: its first step's down camera, at the true pose
// (pose_truth) when the dataset has it (what was really visible), else at the
// mapper's estimate. Stations without a step 0 are left out.
std::vector<Eigen::Vector2d> StationViewpoints(const MapResult& result);

// CompareMap of the result's occupied cells against `truth`, seen from the
// stations' viewpoints, with the mapper's cell size and max range.
MapResultComparison CompareMapResult(const MapResult& result, const FloorPlanTruth& truth,
                                     const MapperOptions& mapper);

}  // namespace rovio
