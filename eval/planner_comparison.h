#pragma once

// The two path planners (A*, core/path_planner.h PlanPath, and the first
// paper's cell decomposition, core/cell_decomposition_planner.h
// PlanPathByCells) side by side on the map the mapper produced, judged against
// the true floor plan: the planning part of `rovio evaluate`'s map section
// (docs/metrics.md, "Planning on the map").
//
// Start/goal pairs come from the truth (ChoosePlanningPairs): the true
// stations in order, then free points of the true floor plan spread by
// farthest-point sampling; every point is free for the robot on the map too.
// Each pair is planned by both planners with the same robot radius and unknown
// cells blocking; a path is then checked against the true footprints: its
// smallest distance to one (sampled every cell along the path; 0 inside one),
// and whether that is smaller than the robot radius ("collides": the robot's
// disc would touch a true obstacle). For reference, the shortest path on the
// true floor plan (A* on the truth rasterised onto the map's grid).

#include <Eigen/Core>

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/occupancy_grid.h"
#include "core/path_planner.h"
#include "eval/error_stats.h"
#include "eval/map_comparison.h"

namespace rovio {

inline constexpr const char* kPlannerNames[] = {"astar", "cells"};

struct PlanningPairOptions {
  double robot_radius_m = PlannerOptions{}.robot_radius_m;  // the planners' default, as rovio-mapper plan
  int max_pairs = 6;
  double min_separation_m = 1.0;   // start and goal at least this far apart (straight line)
  double lattice_m = 0.25;         // candidate free points: world x, y multiples of this
  double truth_margin_m = 0.10;    // a lattice point is this much beyond the radius from every true footprint
};

struct PlanningEndpoint {
  std::string label;  // "station 0", or "(x, y)" for a lattice point
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
};

struct PlanningPair {
  PlanningEndpoint start, goal;
};

// The pairs, deterministically from the truth (docs/metrics.md has the rule):
//  1. Candidate points: the true stations (`true_stations`, in order) whose
//     position is free for the robot on the map (not within the radius of an
//     occupied or unknown cell: InflatedObstacles) and at least the radius from
//     every true footprint; then the points of a lattice (world multiples of
//     lattice_m) inside the grid, free for the robot on the map, at least
//     radius + truth_margin_m from every true footprint and seen from some
//     station viewpoint on the true floor plan (`viewpoints`, range unlimited:
//     not behind a wall).
//  2. Only those in the map's free region of the first candidate station (the
//     4-connected free cells of the inflated map, where A* can drive from
//     there; the candidate lattice point farthest from the truth when no
//     station is a candidate).
//  3. Pairs: consecutive stations (i, i+1); then lattice points by
//     farthest-point sampling from the chosen stations (each the candidate
//     farthest from every point chosen so far, the first in lattice order on
//     ties), paired in the order they are drawn (q0 -> q1, q2 -> q3, ...).
//     A pair closer than min_separation_m is dropped; at most max_pairs.
std::vector<PlanningPair> ChoosePlanningPairs(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                              const std::vector<PlanningEndpoint>& true_stations,
                                              const std::vector<Eigen::Vector2d>& viewpoints,
                                              const PlanningPairOptions& options = {});

// The smallest distance from the polyline to a true footprint (0 inside one),
// sampled every `step_m` along each segment (both ends included); `closest`
// (may be null) gets the sample where it is reached. +infinity without
// footprints or waypoints.
double PathDistanceToFloorPlanM(const std::vector<Eigen::Vector2d>& waypoints, const FloorPlanTruth& truth,
                                double step_m, Eigen::Vector2d* closest = nullptr);

// The true floor plan on `geometry`'s cells: a cell is occupied when its centre
// lies within half a cell of a true footprint (DistanceToFloorPlanM), else free.
OccupancyGrid RasteriseFloorPlan(const FloorPlanTruth& truth, const GridGeometry& geometry);

struct PlannerRun {
  std::string planner;  // "astar" or "cells"
  PathPlan plan;
  double map_clearance_m = kNaN;    // PathClearance on the map (+inf: no occupied cell); NaN without a path
  double truth_distance_m = kNaN;   // PathDistanceToFloorPlanM, every cell; NaN without a path
  Eigen::Vector2d closest_xy = Eigen::Vector2d::Constant(kNaN);  // where it is reached
  bool collides = false;            // a path with truth_distance_m < robot radius
  double planning_ms = kNaN;        // wall time of the planner call alone (not in metrics.json)
};

struct PlannedPair {
  PlanningPair pair;
  double straight_m = 0.0;           // |goal - start|
  PathPlan truth_plan;               // A* on RasteriseFloorPlan
  std::vector<PlannerRun> runs;      // one per kPlannerNames, in that order
};

struct PlannerComparison {
  double robot_radius_m = 0.0;
  std::vector<PlannedPair> pairs;
  std::string reason;  // why there are no pairs ("" when there are)
};

// Chooses the pairs and plans each with both planners (radius from `options`,
// unknown cells blocking, shortcutting on), then judges the paths against the truth.
PlannerComparison ComparePlanners(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                  const std::vector<PlanningEndpoint>& true_stations,
                                  const std::vector<Eigen::Vector2d>& viewpoints,
                                  const PlanningPairOptions& options = {});
// The same on given pairs.
PlannerComparison ComparePlannersOnPairs(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                         const std::vector<PlanningPair>& pairs, double robot_radius_m);

// metrics.json's map.planning (no times: the file stays byte-stable):
// {"robot_radius_m", "unknown": "blocked", "pairs": [{"from", "to", "start_xy_m",
// "goal_xy_m", "straight_m", "truth_length_m" | null, "truth_status",
// "planners": {"astar": {"status", "message", "length_m" | null,
// "map_clearance_m" | null, "truth_distance_m" | null, "closest_xy_m" | null,
// "collides", "waypoints"}, "cells": {...}}}], "summary": {"astar": {"ok",
// "collides", "min_truth_distance_m" | null, "mean_length_over_truth" | null},
// ...}, "reason" (no pairs only)}.
Json PlannerComparisonToJson(const PlannerComparison& comparison);
// run.json's timing.planning: [{"pair", "planner", "planning_ms"}].
Json PlanningTimesJson(const PlannerComparison& comparison);

}  // namespace rovio
