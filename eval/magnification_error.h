#pragma once

// Ranging by magnification against the world: every feature the method
// ranged on a dataset's forward pairs (core/magnification_ranging.h), its
// true distance found by casting the feature's true ray (the truth
// parameters' camera at the forward frame's pose_truth) into the world's
// geometry (the manifest's scene_truth: each obstacle's footprint extruded
// over its z_range_m, and the floor). Samples for eval/range_error.h's bands:
// method "magnification", source "forward", distances horizontal from the
// pair's second camera (the head that took it). docs/magnification.md.

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/magnification_ranging.h"
#include "core/robot_params.h"
#include "eval/range_error.h"

namespace rovio {

// An obstacle of scene_truth as a vertical prism.
struct TruthPrism {
  std::vector<Eigen::Vector2d> footprint;  // world floor plan, >= 3 points
  double z0_m = 0.0;
  double z1_m = 0.0;
  std::string label;
};

// The obstacles of a scene_truth object (footprint and z_range_m; an obstacle
// without z_range_m stands on the floor up to 2.5 m). InputError naming `file`
// and the field for a malformed one.
std::vector<TruthPrism> TruthPrismsFromSceneTruth(const Json& scene_truth, const std::string& file);

// Distance along the unit direction `dir` from `origin` (world, metres) to the
// first surface it meets: a prism's side, top or bottom, or the floor z = 0.
// NaN when it meets none. `label` (optional): what it met ("floor" for the floor).
double FirstSurfaceDistanceM(const std::vector<TruthPrism>& prisms, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& dir, std::string* label = nullptr);

struct MagnificationTruthResult {
  std::vector<RangeSample> samples;
  int pairs = 0;           // forward pairs ranged
  int points = 0;          // points ranged above the floor (those the mapper maps)
  int without_truth = 0;   // their true ray met nothing
  std::string not_measurable;  // why there are no samples ("" when there are)
};

// Ranges every forward pair with `params` (as rovio-mapper --magnification)
// and compares each point it would map (ranged height >= min_height_m) with
// the world. Needs scene_truth and pose_truth on the forward frames; without
// them `not_measurable` says so. `truth_params`: the dataset's true robot
// (the evaluated file when absent). min_height_m NaN: the mapper's default
// (MagnifiedObstacleMinHeightM).
MagnificationTruthResult MagnificationAgainstTruth(const Dataset& dataset, const RobotParams& params,
                                                   const std::string& params_file,
                                                   const std::optional<RobotParams>& truth_params,
                                                   const MagnificationOptions& method = {},
                                                   double min_height_m = std::numeric_limits<double>::quiet_NaN(),
                                                   int threads = 0);

}  // namespace rovio
