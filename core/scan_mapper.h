#pragma once

// The lean runtime's whole job: a dataset's 360-degree scans (both heads per
// step) turned into robot poses and an occupancy grid. Per step the obstacle
// boundary is found (edges or floor segmentation), turned into ranges (flat
// floor, head up/down stereo, or fitted curves) and fused; between steps the
// turn is measured from the images and each station's closed turn is spread
// over its steps; a later station's start comes from its commanded move,
// refined by matching its scan against the map built so far.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base_row_extraction.h"
#include "core/dataset.h"
#include "core/edge_boundary.h"
#include "core/floor_segmentation.h"
#include "core/free_space.h"
#include "core/floor_marks.h"
#include "core/head_agreement.h"
#include "core/lost_turn.h"
#include "core/occupancy_grid.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "core/rotation_estimation.h"
#include "core/scan_matching.h"
#include "core/scan_targets.h"
#include "core/segments.h"
#include "core/stage_timing.h"

namespace rovio {

enum class ObstacleMethod { kEdges, kFloor };
enum class RangeModels { kGeometric, kCurves };  // flat floor + stereo, or the fitted curves
// kHeads: both heads' flat-floor (or ground curve) ranges, without stereo; kPaper,
// kInverseVariance and kBands (the parameter file's ranging bands, `rovio
// calibrate`'s cross-validated choice) fuse all three per segment (the points of kColumns still
// come from each method).
enum class FusionRule { kDown, kUp, kStereo, kHeads, kPaper, kInverseVariance, kBands };
enum class MapPoints { kColumns, kSegments };

struct MapperOptions {
  ObstacleMethod obstacles = ObstacleMethod::kEdges;
  RangeModels models = RangeModels::kGeometric;
  FusionRule fusion = FusionRule::kHeads;
  MapPoints points = MapPoints::kColumns;
  int column_step = 2;          // kColumns: every n-th column becomes a ray
  int segments = 24;
  bool commanded_rotation = false;  // true: trust the turn commands, no vision
  // Turns: ORB by default, as accurate as the paper's SIFT here (docs/mapper.md)
  // at a fifth of its time; any method of RotationOptions may be chosen.
  RotationOptions rotation = [] {
    RotationOptions o;
    o.method = RotationMethod::kOrb;
    return o;
  }();
  // A measured turn is believed only between a lost turn (0) and the command,
  // widened by this much on both sides: a Rovio told to turn 20 deg left turns
  // about that much or not at all, never 17 deg right. Phase correlation on a
  // plain wall aliases to such turns; an implausible reading goes on to the
  // next estimator. +infinity: no check.
  double turn_window_deg = 8.0;
  // A pair whose views did not change (both heads) is a lost turn, measured
  // as 0 before any estimator runs (core/lost_turn.h); enabled = false: off.
  LostTurnOptions lost_turn;
  bool oracle = false;              // poses from pose_truth (evaluation only)
  bool scan_matching = true;
  int false_edge_rows = 0;          // down head: edges in this many bottom rows are carpet
  // Edge finder settings. The paper takes edges of the grey image; by default
  // the mapper takes each pixel's strongest colour channel, which finds the base
  // of a cardboard box on grey-purple carpet that grey misses (docs/mapper.md).
  EdgeDetectionOptions edges = [] {
    EdgeDetectionOptions o;
    o.channels = EdgeChannels::kLargestChannel;
    return o;
  }();
  // Edges: also the weak contacts the paper's thresholds miss, where the floor
  // model says what lies above them is not floor (core/edge_boundary.h
  // WeakEdgeOptions; enabled = false: the paper's lowest edge).
  WeakEdgeOptions weak_edges = [] {
    WeakEdgeOptions o;
    o.enabled = true;
    return o;
  }();
  // Edges: each head's boundary is checked against the other head's image
  // (core/head_agreement.h); a contradicted one is dropped. false: the papers'
  // pipelines, every boundary taken as it is.
  bool head_check = true;
  HeadAgreementOptions head_agreement;  // row_noise_px is replaced by the ranger's
  // Edges with head_check: boundaries both heads agreed on are tested for marks
  // on the floor (a rug's border, grout; core/floor_marks.h) and those dropped;
  // enabled = false keeps them as obstacles.
  FloorMarkOptions floor_marks;
  // Edges with head_check and weak_edges: a column where no boundary was found
  // clears as far as both heads see floor (core/free_space.h); disabled: it
  // clears nothing.
  SeenFloorOptions seen_floor;
  double max_range_m = 2.5;         // ranges beyond are rays that only clear
  // A range clears the floor only up to this many of its standard deviations
  // short of it (the larger of its pixel-noise sigma and its method's expected
  // error): an overshooting range must not clear the obstacle's own cells.
  double free_margin_sigmas = 2.0;
  // A step's rays clear the floor only as far as one standard deviation of its
  // heading (the loop correction's, core/scan_poses.h) moves them
  // free_lateral_m sideways, and mark an obstacle only as far as it moves them
  // hit_lateral_m: after a turn that nothing measured (a command is good to
  // about 3 degrees) and no closed loop, the far floor is not where the ray
  // says. Scan matching aligns later stations to the hits kept. 0: no limit
  // (the default: measured in docs/mapper.md, it trades false free space for
  // far obstacles left out; 0.10 and 0.15 are the values measured there).
  double free_lateral_m = 0.0;
  double hit_lateral_m = 0.0;
  FloorSegmentationOptions floor = RobustFloorSegmentation();  // ObstacleMethod::kFloor
  ColumnRangerOptions ranging;      // bearing mode, stereo matching, row noise
  OccupancyGridOptions grid;
  double cell_m = 0.05;
  // Targets (core/target_finding.h), when the parameter file has a "colors"
  // section: both heads' images of every step; sightings farther than
  // target_max_distance_m are dropped (their range is poor), the rest merged
  // per class within target_cluster_m (less than two tags on one box face are
  // apart), and a map target needs target_min_sightings (a stray blob is seen
  // once or twice, a target within range by several steps and both heads).
  bool targets = true;
  double target_max_distance_m = 2.5;
  double target_cluster_m = 0.15;
  int target_min_sightings = 3;
  std::function<void(const std::string&)> progress;  // one line per station; may be empty
};

// Calibration base rows found with the mapper's default edge finder (its
// channels and weak-contact options): calibrate and evaluate measure the edges
// the mapper will range.
BaseRowOptions MapperBaseRowOptions();

struct StepResult {
  int station = 0;
  int step = 0;
  Pose2D pose;                       // robot pose used for this step's rays
  std::optional<FramePose> truth;    // pose_truth when the dataset has it
  RotationEstimate rotation;         // from this step's image to the next one's
  std::string rotation_source;       // "vision down orb", ..., "vision unchanged view" (a lost turn), "commanded"
  // The turn to the next step's image that the loop correction was given: the
  // measured one, or the command when nothing was measured (radians).
  double turn_used_rad = std::numeric_limits<double>::quiet_NaN();
  // Standard deviation of the heading relative to the station's first step
  // after the loop correction (0: known, or no variances; see free_lateral_m).
  double heading_sigma_rad = 0.0;
  FusedSegments segments;            // robot frame, from the down camera
  Eigen::Vector2d origin_world = Eigen::Vector2d::Zero();  // ray origin: the down camera
  std::vector<RayEnd> rays;          // world frame
};

struct StationResult {
  int station = 0;
  Pose2D start_commanded;  // from the previous station and the commanded move
  Pose2D start;            // after scan matching
  IcpResult icp;
  double loop_residual_rad = 0.0;
  int turns = 0;
  int rotation_fallbacks = 0;  // steps whose turn came from the command
};

struct MapResult {
  OccupancyGrid grid;
  std::vector<StationResult> stations;
  std::vector<StepResult> steps;
  std::vector<TargetSighting> sightings;  // empty without a "colors" section
  std::vector<MapTarget> targets;
  // Per stage ("decode" per image; "obstacles", "ranging", "grid", "targets"
  // per step; "rotation" per measured pair), for reports only.
  StageTimes timing;
};

// The decoded images and the per-step perception (obstacle boundaries, ranges)
// of a scan, shared by MapScan runs that differ only in how turns are measured
// (rovio evaluate maps once per turn estimator). The first run given an empty
// cache fills it; later runs, concurrent ones too, only read it. Valid only
// for runs with the same dataset, parameters and perception settings
// (obstacles, edges, floor, ranging, models, fusion, segments): the caller's
// promise.
class ScanPerceptionCache {
 public:
  ScanPerceptionCache();
  ~ScanPerceptionCache();
  ScanPerceptionCache(const ScanPerceptionCache&) = delete;
  ScanPerceptionCache& operator=(const ScanPerceptionCache&) = delete;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Throws InputError for a missing or unreadable image, an image of another size
// than the parameters', a scan missing a step or a head, or a parameter file
// without the curves the chosen models need.
MapResult MapScan(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                  const MapperOptions& options, ScanPerceptionCache* cache = nullptr);

}  // namespace rovio
