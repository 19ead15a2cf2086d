#pragma once

// The second paper's control step (its section IV.C): after a full rotation
// sequence the robot looks at its map for the cleanest direction to travel and
// drives until it is a safety distance away from the first obstacle or map
// edge. The exact rule (docs/map.md):
//
//  1. Directions: `bins` headings theta_k = yaw + 2 pi k / bins, k = 0 straight ahead.
//  2. Blocking cells: occupied ones and unknown ones (the edge of the map; the
//     world outside the grid counts as unknown). Unknown cells whose centre lies
//     within robot_radius_m of the robot are free: the robot stands on them.
//  3. clear_k: how far the strip the robot's width sweeps along theta_k is open.
//     Parallel rays start at lateral offsets spread evenly over [-radius, +radius]
//     (at most half a cell apart) and run up to max_look_m; each ends where it
//     first enters a blocking cell; clear_k is the shortest, capped at max_look_m.
//  4. travel_k = max(0, clear_k - safety_distance_m). The safety distance is
//     measured from the robot's centre, so it includes the robot radius.
//  5. The best bin has the largest clear_k. Bins within tie_tolerance_m of it tie;
//     among them the lowest near-occupancy wins (the mean occupancy probability,
//     unknown = 0.5, of the cells whose centre is within near_radius_m of the robot
//     and within half a bin of theta_k; equal within 1e-6), then the smallest
//     turn, then the lowest k.

#include <vector>

#include "core/camera_model.h"
#include "core/occupancy_grid.h"

namespace rovio {

struct NavigationOptions {
  int bins = 36;                   // 10 degree steps
  double robot_radius_m = 0.18;    // as PlannerOptions
  double safety_distance_m = 0.35; // from the robot centre: radius + 0.17 m margin
  double max_look_m = 3.0;         // the paper's useful ranging ends about here
  double near_radius_m = 1.0;      // the tie-break's "near the robot"
  double tie_tolerance_m = -1.0;   // < 0: half a cell
};

struct DirectionCandidate {
  double heading_rad = 0.0;     // world frame, (-pi, pi]
  double turn_rad = 0.0;        // from the robot's heading, (-pi, pi]
  double clear_m = 0.0;
  double travel_m = 0.0;
  double near_occupancy = 0.5;  // mean probability in the bin's near sector
};

struct NavigationDecision {
  bool found = false;  // some direction allows travel_m > 0
  int bin = -1;        // index into candidates of the chosen direction
  DirectionCandidate best;
  std::vector<DirectionCandidate> candidates;  // one per bin, k = 0 first
};

// Bad options or a non-finite pose throw InputError. When no bin allows any
// travel, found is false and best is still the bin the rule picks.
NavigationDecision CleanestDirection(const OccupancyGrid& grid, const Pose2D& pose,
                                     const NavigationOptions& options = {});

}  // namespace rovio
