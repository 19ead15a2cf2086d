#pragma once

// A map against the true floor plan, both ways (docs/metrics.md):
//  - accuracy (occupied -> truth): mean distance from each occupied cell's
//    centre to the nearest true footprint that touches the floor (0 inside);
//  - completeness (truth -> occupied): mean distance from each visible true
//    boundary point to the nearest occupied cell centre. True boundaries are
//    sampled every half cell; a point counts only when some station sees it
//    (within `max_range_m` and with no true footprint in between), so what the
//    robot could never see is not held against the map. Unknown cells count as
//    not occupied.
//  - chamfer: the mean of the two;
//  - precision / recall / F1 of occupied cells at distance thresholds: an
//    occupied cell is right when within t of the truth, a visible truth point
//    found when an occupied cell is within t of it;
//  - the second paper's Table I: for each true point (a landmark, or a corner
//    of a floor-touching footprint that a station sees: a vertex where the
//    outline turns by 30 degrees or more, so a round outline has none), the nearest occupied
//    cell centre within `table_match_radius_m` is its mapped position and the
//    distance between them its error; points with none are listed as not
//    mapped and left out of the mean;
//  - obstacles mapped: of the floor-touching footprints that are not walls
//    and lie within `obstacle_near_m` of a station, the share with an
//    occupied cell within `obstacle_match_m` of them;
//  - false free (when given the grid's free cells): a free cell is false-free
//    when no viewpoint sees its centre, i.e. the straight line from every
//    viewpoint to it passes through a footprint's interior (range unlimited;
//    the last cell before the centre is not tested, so that a free cell
//    straddling a footprint's face is not counted). That covers centres
//    inside a footprint (a wall or an obstacle mapped as floor) and behind
//    one (space that leaked through it). A robot driving on the map must
//    never find free space there.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "eval/error_stats.h"

namespace rovio {

// A true floor plan: polygons of floor-touching footprints (world frame, m)
// and labelled points (landmarks). From a dataset's scene_truth, synthetic or
// hand-measured (docs/dataset.md, "scene_truth").
struct FloorPlanTruth {
  struct Footprint {
    std::string label;
    std::vector<Eigen::Vector2d> polygon;
  };
  struct Landmark {
    std::string label;
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  };
  std::vector<Footprint> footprints;  // touching the floor only
  std::vector<Landmark> landmarks;
  bool empty() const { return footprints.empty() && landmarks.empty(); }
};

// Reads scene_truth ({"obstacles": [{label, footprint [[x, y], ...],
// touches_floor}], "landmarks": [{label, x_m, y_m}]}); InputError naming
// `file` and "scene_truth.obstacles[i].footprint" etc. for malformed entries.
// A null scene_truth gives an empty truth.
FloorPlanTruth FloorPlanFromSceneTruth(const Json& scene_truth, const std::string& file);

// Distance from `p` to the nearest footprint (0 inside or on one; infinity
// without footprints): eval/map_metrics' DistanceToObstaclesM on the polygons.
double DistanceToFloorPlanM(const Eigen::Vector2d& p, const FloorPlanTruth& truth);

// CompareMap's visibility rule: whether some station sees each point, i.e. the
// point is within `max_range_m` of it and the straight line between them
// passes through no footprint's interior, except in the last `near_m` before
// the point (CompareMap: half a cell; the point lies on a footprint's boundary).
std::vector<bool> VisibleTruthPoints(const std::vector<Eigen::Vector2d>& points,
                                     const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                                     double max_range_m, double near_m);

struct TableIRow {
  std::string label;
  Eigen::Vector2d true_xy = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> mapped_xy;  // none: not mapped
  double error_m = kNaN;
};

struct PrecisionRecall {
  double threshold_m = 0.0;
  double precision = kNaN;
  double recall = kNaN;
  double f1 = kNaN;
};

struct MapComparisonOptions {
  double max_range_m = 2.5;           // what a station can see
  double table_match_radius_m = 0.5;  // Table I: farthest mapped point accepted
  std::vector<double> thresholds_m = {0.05, 0.10, 0.20};
  double obstacle_near_m = 1.5;    // obstacles this close to a station should be mapped
  double obstacle_match_m = 0.10;  // ... by an occupied cell this close to them
};

// The grid's free cells and where their rays came from: the input of the
// false-free measure.
struct FreeSpace {
  std::vector<Eigen::Vector2d> centres;     // free cell centres (world, m)
  std::vector<Eigen::Vector2d> viewpoints;  // where the rays were cast from
};

struct FalseFreeCells {
  int free_cells = 0;
  int false_free_cells = 0;  // = inside + behind
  int inside_footprint = 0;  // centre inside a true footprint
  int behind_footprint = 0;  // centre outside every footprint, hidden from every viewpoint
  double fraction = kNaN;    // false_free_cells / free_cells
  std::string reason;        // why `fraction` is undefined ("" when it is defined)
  std::vector<Eigen::Vector2d> centres;  // the false-free cells, for pictures
};

// The false-free cells among `free` seen from its viewpoints (`cell_m`: the
// grid's cell size, the stretch before each centre left untested).
FalseFreeCells MeasureFalseFree(const FreeSpace& free, double cell_m, const FloorPlanTruth& truth);

struct MapComparison {
  int occupied_cells = 0;
  int truth_points = 0;         // visible true boundary samples
  double accuracy_m = kNaN;
  double completeness_m = kNaN;
  double chamfer_m = kNaN;
  ErrorStats occupied_to_truth;  // distances (>= 0) as "errors"
  ErrorStats truth_to_occupied;
  std::vector<PrecisionRecall> f1;  // one per threshold
  std::vector<TableIRow> table_i;
  double table_i_mean_error_m = kNaN;
  int table_i_not_mapped = 0;
  int obstacles_near = 0;    // non-wall footprints within obstacle_near_m of a station
  int obstacles_mapped = 0;  // ... with an occupied cell within obstacle_match_m
  double obstacles_mapped_fraction = kNaN;
  std::optional<FalseFreeCells> false_free;  // when the free cells were given
  std::string unknown_policy;  // the sentence stating how unknown cells count
};

// `occupied_centres`: world positions of the occupied cells; `stations`: where
// the robot scanned from (its down camera); `cell_m` the grid's cell size.
MapComparison CompareMap(const std::vector<Eigen::Vector2d>& occupied_centres, double cell_m,
                         const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                         const MapComparisonOptions& options = {});
// The same and the false-free cells of `free` (MeasureFalseFree).
MapComparison CompareMap(const std::vector<Eigen::Vector2d>& occupied_centres, const FreeSpace& free,
                         double cell_m, const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                         const MapComparisonOptions& options = {});

// map entries: accuracy_m, completeness_m, chamfer_m, occupied_cells,
// truth_points, f1 {"0.05": {precision, recall, f1}, ...}, table_i [{label,
// mapped_xy_m (null), true_xy_m, error_m}], table_i_mean_error_m,
// table_i_not_mapped, obstacles_near, obstacles_mapped,
// obstacles_mapped_fraction, unknown_policy; with the free cells
// free_cells, false_free_cells, false_free_inside_cells,
// false_free_behind_cells and false_free_fraction.
// Undefined numbers are null with their reason in "reasons" (here:
// obstacles_mapped_fraction, false_free_fraction).
Json MapComparisonToJson(const MapComparison& comparison);

}  // namespace rovio
