#include "core/scan_mapper.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "core/edge_boundary.h"
#include "core/floor_segmentation.h"
#include "core/lost_turn.h"
#include "core/ranging.h"
#include "core/scan_poses.h"
#include "core/scan_set.h"
#include "core/step_perception.h"
#include "core/target_finding.h"

namespace rovio {
namespace {

cv::Mat LoadFrameImage(const Dataset& dataset, const Frame& frame, const RobotParams& params) {
  const std::string path = dataset.PathOf(frame.image);
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame.id + ")");
  if (image.cols != params.width || image.rows != params.height) {
    throw InputError(path, "", "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                   " but the parameters say " + std::to_string(params.width) + "x" +
                                   std::to_string(params.height));
  }
  return image;
}

// Whether a measured turn lies between no turn and the commanded one, widened
// by `window_rad` (see MapperOptions::turn_window_deg).
bool PlausibleTurn(double measured_rad, double commanded_rad, double window_rad) {
  const double lo = std::min(0.0, commanded_rad) - window_rad;
  const double hi = std::max(0.0, commanded_rad) + window_rad;
  return measured_rad >= lo && measured_rad <= hi;
}

Pose2D PoseFromTruth(const FramePose& truth) { return {truth.x_m, truth.y_m, DegToRad(truth.yaw_deg)}; }

Pose2D Compose(const Eigen::Isometry2d& correction, const Pose2D& pose) {
  const Eigen::Vector2d xy = correction * Eigen::Vector2d(pose.x_m, pose.y_m);
  const double turn = std::atan2(correction.linear()(1, 0), correction.linear()(0, 0));
  return {xy.x(), xy.y(), pose.yaw_rad + turn};
}

// How far short of a range its ray stops clearing: free_margin_sigmas times
// the larger of the range's pixel-noise sigma and its method's expected error.
// Per column of `c` (0 where it has no range).
std::vector<double> FreeMarginsM(const ColumnRanges& c, const RangingSection& ranging, const MapperOptions& options) {
  std::vector<double> margins(c.range_m.size(), 0.0);
  if (!(options.free_margin_sigmas > 0.0)) return margins;
  const ErrorTable* table = ranging.ExpectedError(c.method);
  for (size_t u = 0; u < c.range_m.size(); ++u) {
    if (!std::isfinite(c.range_m[u])) continue;
    double sigma = u < c.sigma_m.size() && std::isfinite(c.sigma_m[u]) ? c.sigma_m[u] : 0.0;
    if (table) {
      const double expected = table->SigmaM(c.range_m[u]);
      if (std::isfinite(expected)) sigma = std::max(sigma, expected);
    }
    margins[u] = options.free_margin_sigmas * sigma;
  }
  return margins;
}

// Per column: how far the floor is seen free in that direction, the nearest
// range (less its margin) of any method within `window` columns. All ranges
// are measured from the down camera, and a head's columns keep their bearing
// to within a column or two. The up head sees over a low obstacle (a cone's
// base plate) to the wall behind it; the floor behind the plate is no free
// space for a robot on the floor.
std::vector<double> FreeReachM(const std::vector<ColumnRanges>& columns, const std::vector<std::vector<double>>& margins,
                               int window) {
  if (columns.empty()) return {};
  const int width = static_cast<int>(columns.front().range_m.size());
  std::vector<double> nearest(width, std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < columns.size(); ++i) {
    const ColumnRanges& c = columns[i];
    for (int u = 0; u < width; ++u) {
      if (std::isfinite(c.range_m[u])) nearest[u] = std::min(nearest[u], c.range_m[u] - margins[i][u]);
    }
  }
  std::vector<double> reach(width);
  for (int u = 0; u < width; ++u) {
    const int lo = std::max(0, u - window), hi = std::min(width - 1, u + window);
    reach[u] = *std::min_element(nearest.begin() + lo, nearest.begin() + hi + 1);
  }
  return reach;
}

// How far a ray of a step whose heading has this standard deviation lands
// within `lateral_m` of where it says; infinite when the heading is known.
double HeadingReachM(double heading_sigma_rad, double lateral_m) {
  if (!(lateral_m > 0.0) || !(heading_sigma_rad > 0.0)) return std::numeric_limits<double>::infinity();
  return lateral_m / heading_sigma_rad;
}

// A ray of one observation in the robot frame, before a pose places it: it
// is built once per step and placed twice (for scan matching, then for the
// grid after the station's start was corrected).
struct LocalRay {
  Eigen::Vector2d end_xy;  // robot frame
  double range_m = 0.0;
  bool hit = true;
  double margin_m = 0.0;  // from the range's own error (and the free reach)
};

// Rays of one observation, robot frame.
std::vector<LocalRay> LocalRaysOf(const StepPerception::Observation& observation, const RangingSection& ranging,
                                  const MapperOptions& options) {
  const int step = std::max(1, options.column_step);
  std::vector<std::vector<double>> margins;
  for (const ColumnRanges& c : observation.columns) margins.push_back(FreeMarginsM(c, ranging, options));
  const std::vector<double> reach = FreeReachM(observation.columns, margins, 3 * step);
  std::vector<LocalRay> rays;
  const auto add_columns = [&](const ColumnRanges& c, const std::vector<double>& margin_of, bool hit) {
    for (size_t u = 0; u < c.range_m.size(); u += step) {
      if (!std::isfinite(c.range_m[u])) continue;
      double margin = margin_of[u];
      if (u < reach.size()) margin = std::max(margin, c.range_m[u] - reach[u]);
      rays.push_back({RangePointXY(c.origin_xy_m, c.range_m[u], c.bearing_rad[u]), c.range_m[u], hit, margin});
    }
  };
  if (options.points == MapPoints::kSegments) {
    const FusedSegments& f = observation.fused;
    for (size_t i = 0; i < f.range_m.size(); ++i) {
      if (!std::isfinite(f.range_m[i])) continue;
      const double sigma = i < f.sigma_m.size() && std::isfinite(f.sigma_m[i]) ? f.sigma_m[i] : 0.0;
      rays.push_back({RangePointXY(f.origin_xy_m, f.range_m[i], f.bearing_rad[i]), f.range_m[i], true,
                      std::max(0.0, options.free_margin_sigmas) * sigma});
    }
  } else {
    for (size_t i = 0; i < observation.columns.size(); ++i) add_columns(observation.columns[i], margins[i], true);
  }
  for (const ColumnRanges& c : observation.seen_floor) add_columns(c, FreeMarginsM(c, ranging, options), false);
  return rays;
}

// The rays placed for a robot at `pose` (world frame) whose heading has this
// standard deviation: a ray clears no further than the heading keeps it within
// free_lateral_m, and marks a hit only as far as it keeps it within hit_lateral_m.
std::vector<RayEnd> PlaceRays(const std::vector<LocalRay>& local, const Pose2D& pose, const MapperOptions& options,
                              double heading_sigma_rad = 0.0) {
  const Eigen::Isometry2d T = Eigen::Translation2d(pose.x_m, pose.y_m) * Eigen::Rotation2Dd(pose.yaw_rad);
  const double free_reach = HeadingReachM(heading_sigma_rad, options.free_lateral_m);
  const double hit_reach = HeadingReachM(heading_sigma_rad, options.hit_lateral_m);
  std::vector<RayEnd> rays;
  rays.reserve(local.size());
  for (const LocalRay& r : local) {
    // Against the length the grid clears from (a longer ray is cut at max_range_m).
    const double margin = std::max(r.margin_m, std::min(r.range_m, options.max_range_m) - free_reach);
    const bool placed = r.range_m <= hit_reach;  // else the obstacle may be anywhere sideways
    rays.push_back({T * r.end_xy, r.hit && placed, margin});
  }
  return rays;
}

std::vector<Eigen::Vector2d> HitPoints(const std::vector<RayEnd>& rays, const Eigen::Vector2d& origin, double max_range_m) {
  std::vector<Eigen::Vector2d> points;
  for (const RayEnd& r : rays) {
    if (r.hit && (r.end_xy - origin).norm() <= max_range_m) points.push_back(r.end_xy);
  }
  return points;
}

std::string Degrees(double rad) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << RadToDeg(rad);
  return out.str();
}

// The located targets of one image as world-frame sightings from step `s`.
void AddSightings(const TargetFinder& finder, const cv::Mat& image, Head head, const std::vector<double>* boundary_rows,
                  const StepResult& s, const MapperOptions& options, std::vector<TargetSighting>& sightings) {
  const Eigen::Rotation2Dd turn(s.pose.yaw_rad);
  for (const Target& t : finder.Find(image, head, boundary_rows).targets) {
    if (!t.located || !(t.distance_m <= options.target_max_distance_m)) continue;
    TargetSighting sighting;
    sighting.station = s.station;
    sighting.step = s.step;
    sighting.head = head;
    sighting.class_name = t.blob.class_name;
    sighting.method = t.method;
    sighting.distance_m = t.distance_m;
    const Eigen::Vector2d xy = Eigen::Vector2d(s.pose.x_m, s.pose.y_m) + turn * t.position_m.head<2>();
    sighting.world_m = Eigen::Vector3d(xy.x(), xy.y(), t.position_m.z());
    sightings.push_back(sighting);
  }
}

}  // namespace

BaseRowOptions MapperBaseRowOptions() {
  const MapperOptions mapper;
  BaseRowOptions o;
  o.edges.edges = mapper.edges;
  o.edges.weak = mapper.weak_edges;
  return o;
}

struct ScanPerceptionCache::Impl {
  bool filled = false;
  // Per station (in scan order), per step.
  std::vector<std::vector<cv::Mat>> down, up;
  std::vector<std::vector<StepPerception::Observation>> observations;
};

ScanPerceptionCache::ScanPerceptionCache() : impl_(std::make_unique<Impl>()) {}
ScanPerceptionCache::~ScanPerceptionCache() = default;

MapResult MapScan(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                  const MapperOptions& options, ScanPerceptionCache* cache) {
  const std::vector<ScanStation> stations = GroupScan(dataset, {Head::kDown, Head::kUp});
  if (options.oracle) {
    for (const Frame* frame : dataset.FramesOfSet("scan")) {
      if (!frame->pose_truth) {
        throw InputError(dataset.PathOf("manifest.json"), "frames", "--oracle needs pose_truth, frame " + frame->id + " has none");
      }
    }
  }
  const StepPerception perception(params, params_file, options);
  // The chosen method on the down pair, then the up pair; for a feature method
  // then a more sensitive detector on both (plain views have few strong
  // corners); last phase correlation (it needs texture, not corners).
  RotationOptions sensitive_options = options.rotation;
  sensitive_options.sift_contrast_threshold *= 0.125;
  sensitive_options.orb_fast_threshold = std::max(1, sensitive_options.orb_fast_threshold / 2);
  sensitive_options.akaze_threshold *= 0.25;
  sensitive_options.surf_hessian_threshold *= 0.25;
  RotationOptions phase_options = options.rotation;
  phase_options.method = RotationMethod::kPhase;
  std::vector<RotationOptions> chain = {options.rotation};
  if (options.rotation.method != RotationMethod::kPhase) {
    chain.push_back(sensitive_options);
    chain.push_back(phase_options);
  }
  struct Attempt {
    RotationEstimator estimator;
    Head head;
    std::string name;
  };
  std::vector<Attempt> estimators;
  for (size_t i = 0; i < chain.size(); ++i) {
    for (Head head : {Head::kDown, Head::kUp}) {
      const std::string name = std::string("vision ") + HeadName(head) + " " + RotationMethodName(chain[i].method) +
                               (i == 1 ? " (sensitive)" : "");
      estimators.push_back({RotationEstimator(params, head, chain[i]), head, name});
    }
  }
  std::optional<TargetFinder> target_finder;
  if (options.targets && params.sections.contains("colors")) {
    target_finder.emplace(params, LoadColorsSection(params, params_file));
  }
  OccupancyGridOptions grid_options = options.grid;
  grid_options.max_range_m = options.max_range_m;
  MapResult result{OccupancyGrid(options.cell_m, grid_options), {}, {}, {}, {}, {}};
  std::vector<Eigen::Vector2d> map_points;  // hits of the stations mapped so far
  const Eigen::Vector2d camera_xy = CameraToRobot(params.down).translation().head<2>();

  const double turn_window_rad = DegToRad(options.turn_window_deg);
  const bool reuse = cache && cache->impl().filled;
  Pose2D station_start;  // station 0 starts at the world origin
  for (size_t station_index = 0; station_index < stations.size(); ++station_index) {
    const ScanStation& station = stations[station_index];
    const int n = static_cast<int>(station.steps.size());
    // Observe every step and measure every turn (k -> k + 1, and the closing N-1 -> 0).
    std::vector<cv::Mat> down(n), up(n);
    std::vector<StepPerception::Observation> observations(n);
    if (reuse) {
      down = cache->impl().down.at(station_index);
      up = cache->impl().up.at(station_index);
      observations = cache->impl().observations.at(station_index);
    }
    for (int k = 0; k < n && !reuse; ++k) {
      {
        const ScopedStageTimer timer(&result.timing, "decode");
        down[k] = LoadFrameImage(dataset, *station.steps[k].down, params);
      }
      {
        const ScopedStageTimer timer(&result.timing, "decode");
        up[k] = LoadFrameImage(dataset, *station.steps[k].up, params);
      }
      observations[k] = perception.Observe(down[k], up[k], &result.timing);
    }
    if (cache && !reuse) {
      cache->impl().down.push_back(down);
      cache->impl().up.push_back(up);
      cache->impl().observations.push_back(observations);
    }
    StationResult station_result;
    station_result.station = station.station;
    std::vector<StepResult> steps(n);
    std::vector<StepRotation> turns(n);
    // The lost-turn test's textures, each image's computed once when first needed.
    std::vector<cv::Mat> down_textures(n), up_textures(n);
    const auto unchanged = [&](std::vector<cv::Mat>& textures, const std::vector<cv::Mat>& images, int a, int b) {
      for (int i : {a, b}) {
        if (textures[i].empty()) textures[i] = ViewTexture(images[i], options.lost_turn);
      }
      return TextureCorrelationOf(textures[a], textures[b]) >= options.lost_turn.min_correlation;
    };
    for (int k = 0; k < n; ++k) {
      const int next = (k + 1) % n;
      const double commanded = DegToRad(station.steps[next == 0 ? 1 : next].commanded_yaw_deg);
      StepResult& s = steps[k];
      s.station = station.station;
      s.step = k;
      if (station.steps[k].down->pose_truth) s.truth = station.steps[k].down->pose_truth;
      if (options.commanded_rotation) {
        s.rotation_source = "commanded";
        s.turn_used_rad = commanded;
        turns[k] = {commanded, 0.0};
        continue;
      }
      const ScopedStageTimer rotation_timer(&result.timing, "rotation");
      // A lost turn: both heads' views unchanged (core/lost_turn.h).
      if (options.lost_turn.enabled && unchanged(down_textures, down, k, next) && unchanged(up_textures, up, k, next)) {
        s.rotation.ok = true;
        s.rotation.yaw_rad = 0.0;
        s.rotation_source = "vision unchanged view";
        s.turn_used_rad = 0.0;
        turns[k] = {0.0, std::pow(DegToRad(0.1), 2)};
        continue;
      }
      RotationHints hints;
      hints.predicted_yaw_rad = commanded;
      for (const Attempt& attempt : estimators) {
        const bool is_down = attempt.head == Head::kDown;
        RotationHints head_hints = hints;
        head_hints.before_range_m = is_down ? observations[k].down_ranges_m : observations[k].up_ranges_m;
        head_hints.before_boundary_row_px = is_down ? observations[k].down_rows_px : observations[k].up_rows_px;
        RotationEstimate estimate = attempt.estimator.Estimate(is_down ? down[k] : up[k],
                                                               is_down ? down[next] : up[next], head_hints);
        // The closing pair is no commanded turn (a lost turn anywhere widens it): not checked.
        if (estimate.ok && next != 0 && !PlausibleTurn(estimate.yaw_rad, commanded, turn_window_rad)) {
          estimate.ok = false;
          estimate.reason = "measured " + Degrees(estimate.yaw_rad) + " deg, outside 0.." + Degrees(commanded) +
                            " deg widened by " + Degrees(turn_window_rad) + " deg";
        }
        if (s.rotation_source.empty() || estimate.ok) {
          s.rotation = estimate;
          s.rotation_source = attempt.name;
        }
        if (estimate.ok) break;
      }
      if (s.rotation.ok) {
        const double spread = std::isfinite(s.rotation.spread_rad) ? s.rotation.spread_rad : 0.0;
        // Feature methods: the variance of their median; phase correlation: its
        // measured accuracy (docs/rotation.md: about 0.25 deg).
        const double variance = s.rotation.inliers > 0 ? std::pow(1.4826 * spread, 2) / s.rotation.inliers
                                                       : std::pow(DegToRad(0.25), 2);
        turns[k] = {s.rotation.yaw_rad, std::max(variance, 1e-10)};
        s.turn_used_rad = s.rotation.yaw_rad;
      } else {
        s.rotation_source = "commanded";
        ++station_result.rotation_fallbacks;
        // A command's error is degrees, not hundredths. The closing pair (last
        // image to first) is no turn the robot made: it is whatever the other
        // turns leave of the full circle (a lost turn anywhere widens it), so
        // without a measurement it takes the loop's residual.
        const double sigma_deg = next == 0 ? 90.0 : 3.0;
        turns[k] = {commanded, DegToRad(sigma_deg) * DegToRad(sigma_deg)};
        s.turn_used_rad = commanded;
      }
    }
    const LoopCorrectedHeadings headings = CorrectLoop(turns);
    station_result.loop_residual_rad = headings.loop_residual_rad;
    station_result.turns = headings.turns;

    // Where the station starts: the origin, the truth, or the commanded move refined by scan matching.
    if (options.oracle) {
      station_start = PoseFromTruth(*station.steps[0].down->pose_truth);
    }
    // A heading error before the move (a lost closing turn, a slipping turn)
    // swings the new station about where the move began: the search pivot.
    const Eigen::Vector2d move_began(station_start.x_m, station_start.y_m);
    if (!options.oracle && station.station > 0 && station.commanded_move) {
      station_start.yaw_rad += DegToRad(station.commanded_move->yaw_deg);
      station_start.x_m += station.commanded_move->forward_m * std::cos(station_start.yaw_rad);
      station_start.y_m += station.commanded_move->forward_m * std::sin(station_start.yaw_rad);
    }
    station_result.start_commanded = station_start;
    std::vector<std::vector<LocalRay>> local_rays(n);
    for (int k = 0; k < n; ++k) local_rays[k] = LocalRaysOf(observations[k], perception.ranger().ranging(), options);
    const auto step_pose = [&](int k) {
      if (options.oracle) return PoseFromTruth(*station.steps[k].down->pose_truth);
      return Pose2D{station_start.x_m, station_start.y_m, station_start.yaw_rad + headings.heading_rad[k]};
    };
    if (station.station > 0 && options.scan_matching && !options.oracle && !map_points.empty()) {
      std::vector<Eigen::Vector2d> source;
      for (int k = 0; k < n; ++k) {
        const Pose2D pose = step_pose(k);
        const Eigen::Vector2d origin = Eigen::Vector2d(pose.x_m, pose.y_m) + Eigen::Rotation2Dd(pose.yaw_rad) * camera_xy;
        const std::vector<RayEnd> rays = PlaceRays(local_rays[k], pose, options);
        for (const Eigen::Vector2d& p : HitPoints(rays, origin, options.max_range_m)) source.push_back(p);
      }
      // Thinned to a quarter of the grid's cell: dense enough for its accuracy.
      const double thin_m = 0.25 * options.cell_m;
      station_result.icp = AlignPointsWithSearch(ThinPoints(source, thin_m), ThinPoints(map_points, thin_m),
                                                 move_began);
      if (station_result.icp.ok) station_start = Compose(station_result.icp.transform, station_start);
    }
    station_result.start = station_start;

    for (int k = 0; k < n; ++k) {
      StepResult& s = steps[k];
      s.pose = step_pose(k);
      s.segments = observations[k].fused;
      s.origin_world = Eigen::Vector2d(s.pose.x_m, s.pose.y_m) + Eigen::Rotation2Dd(s.pose.yaw_rad) * camera_xy;
      s.heading_sigma_rad = options.oracle ? 0.0 : headings.heading_sigma_rad[k];
      s.rays = PlaceRays(local_rays[k], s.pose, options, s.heading_sigma_rad);
      {
        const ScopedStageTimer timer(&result.timing, "grid");
        result.grid.InsertScan(s.origin_world, s.rays);
      }
      if (target_finder) {
        const ScopedStageTimer timer(&result.timing, "targets");
        AddSightings(*target_finder, down[k], Head::kDown, &observations[k].down_rows_px, s, options, result.sightings);
        AddSightings(*target_finder, up[k], Head::kUp, &observations[k].up_rows_px, s, options, result.sightings);
      }
      // Scan matching aligns later stations to the hits the grid took: those
      // of an uncertain heading's far rays would pull them askew.
      // Scan matching aligns later stations to the hits the grid took: those
      // of an uncertain heading's far rays would pull them askew.
      for (const Eigen::Vector2d& p : HitPoints(s.rays, s.origin_world, options.max_range_m)) map_points.push_back(p);
      result.steps.push_back(std::move(s));
    }
    if (options.progress) {
      std::ostringstream line;
      line << "station " << station.station << ": " << n << " steps, loop residual "
           << Degrees(station_result.loop_residual_rad) << " deg, " << station_result.rotation_fallbacks
           << " turns from commands";
      if (station.station > 0 && !options.oracle) {
        line << ", scan matching ";
        if (station_result.icp.ok) {
          line << "moved the start by " << std::fixed << std::setprecision(3)
               << station_result.icp.transform.translation().norm() << " m";
        } else {
          line << "kept the commanded start";
        }
      }
      options.progress(line.str());
    }
    // The closing turn brings the robot back to about this station's first
    // heading, so the next station's move starts from station_start.
    result.stations.push_back(station_result);
  }
  if (cache) cache->impl().filled = true;
  result.targets = ClusterSightings(result.sightings, options.target_cluster_m, options.target_min_sightings);
  return result;
}

}  // namespace rovio
