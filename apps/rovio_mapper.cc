// rovio-mapper: the lean runtime. Maps a dataset's 360-degree scans with a
// parameter file exported by the workbench, and plans paths on the map.
// Links rovio::core and rovio::eval only (OpenCV, Eigen, nlohmann-json): no
// Ceres, no libsvm, no gnuplot.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

#include "core/allocator_tuning.h"
#include "core/atomic_file.h"
#include "core/cell_decomposition_planner.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/magnification_ranging.h"
#include "core/map_output.h"
#include "core/output_lock.h"
#include "core/path_planner.h"
#include "core/robot_params.h"
#include "core/ros_map.h"
#include "core/scan_mapper.h"
#include "eval/map_result_comparison.h"

namespace {

Eigen::Vector2d ParsePoint(const std::string& text, const std::string& flag) {
  const size_t comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("");
    size_t used_x = 0, used_y = 0;
    const double x = std::stod(text.substr(0, comma), &used_x);
    const double y = std::stod(text.substr(comma + 1), &used_y);
    if (used_x != comma || used_y != text.size() - comma - 1 || !std::isfinite(x) || !std::isfinite(y)) {
      throw std::invalid_argument("");
    }
    return {x, y};
  } catch (const std::exception&) {
    throw rovio::InputError("", flag, "expected X,Y in metres, found \"" + text + "\"");
  }
}

// Plans with A* ("astar") or the cell decomposition ("cells"); prints the path
// with its length, clearance (to the nearest occupied cell) and planning time.
int RunPlan(const std::string& map_yaml, const std::string& from, const std::string& to, double radius_m,
            bool unknown_free, const std::string& planner) {
  const rovio::RosMap map = rovio::LoadRosMap(map_yaml);
  const rovio::OccupancyGrid grid = rovio::RosMapToGrid(map);
  rovio::CellPlannerOptions options;
  options.planner.robot_radius_m = radius_m;
  options.planner.unknown_is_free = unknown_free;
  const Eigen::Vector2d start = ParsePoint(from, "--from"), goal = ParsePoint(to, "--to");
  const auto began = std::chrono::steady_clock::now();
  const rovio::PathPlan plan = planner == "cells" ? rovio::PlanPathByCells(grid, start, goal, options)
                                                  : rovio::PlanPath(grid, start, goal, options.planner);
  const double planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  if (!plan.ok()) {
    std::cerr << "rovio-mapper plan: no path: " << plan.message << "\n";
    return 3;
  }
  rovio::Json waypoints = rovio::Json::array();
  for (const Eigen::Vector2d& p : plan.waypoints) waypoints.push_back({p.x(), p.y()});
  // clearance_m is null when the map has no occupied cell.
  std::cout << rovio::Json{{"planner", planner},
                           {"length_m", plan.length_m},
                           {"clearance_m", rovio::PathClearance(grid, plan.waypoints)},
                           {"planning_ms", planning_ms},
                           {"waypoints", waypoints}}
                   .dump()
            << "\n";
  return 0;
}

// "accuracy 0.012 m, completeness 0.034 m, F1 0.81 / 0.93 / 0.98 at 0.05 / 0.10 / 0.20 m (...), obstacles
// mapped 9 of 10, false free 0.42 % (51 of 12034 free cells)".
std::string MetricsLine(const rovio::MapComparison& c) {
  const auto number = [](double value, const char* format) {
    if (!std::isfinite(value)) return std::string("n/a");
    char text[32];
    std::snprintf(text, sizeof text, format, value);
    return std::string(text);
  };
  std::string f1, thresholds;
  for (const rovio::PrecisionRecall& pr : c.f1) {
    f1 += (f1.empty() ? "" : " / ") + number(pr.f1, "%.3f");
    thresholds += (thresholds.empty() ? "" : " / ") + number(pr.threshold_m, "%.2f");
  }
  std::string line = "accuracy " + number(c.accuracy_m, "%.4f") + " m, completeness " +
                     number(c.completeness_m, "%.4f") + " m, F1 " + f1 + " at " + thresholds + " m (" +
                     std::to_string(c.occupied_cells) + " occupied cells, " + std::to_string(c.truth_points) +
                     " visible truth points), obstacles mapped " + std::to_string(c.obstacles_mapped) + " of " +
                     std::to_string(c.obstacles_near);
  if (c.false_free) {
    line += ", false free " + number(100.0 * c.false_free->fraction, "%.2f") + " % (" +
            std::to_string(c.false_free->false_free_cells) + " of " + std::to_string(c.false_free->free_cells) +
            " free cells)";
  }
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  rovio::ReuseFreedImageMemory();
  CLI::App app{"rovio-mapper: map a Rovio's 360-degree scans with a workbench parameter file; plan paths on the map.",
               "rovio-mapper"};
  app.require_subcommand(0, 1);
  std::string params_path, scan_dir, out_dir;
  std::string obstacles = "edges", models = "geometric", fusion = "heads", rotation = "orb", points = "columns";
  std::string edge_channels = "colour", floor_variant = "robust", bearing = "exact";
  rovio::MapperOptions options;
  bool quiet = false, no_scan_matching = false, hit_count = false;
  app.add_option("--params", params_path, "Parameter file (rovio-params)");
  app.add_option("--scan", scan_dir, "Dataset folder with scan frames");
  app.add_option("--out", out_dir, "Output folder: map.yaml, map.pgm, map.png, scan.json");
  app.add_option("--obstacles", obstacles, "Obstacle finder")->check(CLI::IsMember({"edges", "floor"}))->capture_default_str();
  app.add_option("--edges", edge_channels, "Edges of the grey image (the paper) or of the strongest colour channel")
      ->check(CLI::IsMember({"grey", "colour"}))
      ->capture_default_str();
  app.add_option("--floor", floor_variant, "--obstacles floor: the paper's min/max colour range or the shadow-tolerant one")
      ->check(CLI::IsMember({"paper", "robust"}))
      ->capture_default_str();
  app.add_option("--bearing", bearing, "Column to bearing: camera model, the first paper's linear rule, the second's sine")
      ->check(CLI::IsMember({"exact", "linear", "sine"}))
      ->capture_default_str();
  app.add_option("--models", models, "Ranging: flat floor + stereo, or the parameter file's fitted curves")
      ->check(CLI::IsMember({"geometric", "curves"}))
      ->capture_default_str();
  app.add_option("--method", fusion, "Which ranges to use and how to fuse them")
      ->check(CLI::IsMember({"down", "up", "stereo", "heads", "paper", "inverse-variance", "bands"}))
      ->capture_default_str();
  app.add_option("--rotation", rotation, "How turns are measured (surf: upright SURF, the first paper's)")
      ->check(CLI::IsMember({"sift", "orb", "akaze", "phase", "surf", "commanded"}))
      ->capture_default_str();
  app.add_option("--points", points, "Rays per column or per angular segment")
      ->check(CLI::IsMember({"columns", "segments"}))
      ->capture_default_str();
  app.add_option("--segments", options.segments, "Angular segments per image")->check(CLI::Range(1, 640))->capture_default_str();
  app.add_option("--cell", options.cell_m, "Grid cell size, metres")->check(CLI::Range(0.005, 1.0))->capture_default_str();
  app.add_option("--max-range", options.max_range_m, "Ranges beyond this only clear space, metres")
      ->check(CLI::Range(0.2, 20.0))
      ->capture_default_str();
  app.add_option("--false-edge-rows", options.false_edge_rows, "Down head: ignore edges in this many bottom rows")
      ->check(CLI::Range(0, 479))
      ->capture_default_str();
  app.add_option("--turn-window", options.turn_window_deg,
                 "A measured turn counts only between 0 and the commanded turn widened by this, degrees")
      ->check(CLI::Range(0.0, 360.0))
      ->capture_default_str();
  app.add_option("--free-margin", options.free_margin_sigmas,
                 "A range clears the floor only up to this many of its standard deviations short of it")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_option("--free-lateral", options.free_lateral_m,
                 "A step's rays clear the floor only as far as one standard deviation of its heading moves them "
                 "this far sideways, metres (0: no limit; 0.10 measured in docs/mapper.md)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_option("--hit-lateral", options.hit_lateral_m,
                 "... and mark an obstacle only as far as it moves them this far, metres (0: no limit; 0.15 measured)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_flag("--hit-count", hit_count, "The second paper's hit-count grid instead of log-odds");
  app.add_flag("--no-scan-matching", no_scan_matching, "Trust the commanded moves between stations");
  bool no_head_check = false, no_weak_edges = false, no_seen_floor = false, no_uprights = false,
       no_floor_marks = false;
  app.add_flag("--no-weak-edges", no_weak_edges,
               "Edges: only the paper's thresholds (fractions of the strongest gradient), no weak floor contacts");
  app.add_flag("--no-head-check", no_head_check,
               "Edges: take each head's boundary as it is (the papers), not only where the other head agrees");
  app.add_flag("--no-seen-floor", no_seen_floor,
               "Edges: a column with no boundary clears nothing (default: as far as both heads see floor)");
  app.add_flag("--no-uprights", no_uprights,
               "Edges: an edge with floor-coloured pixels above it never counts (default: it does at the foot of a "
               "thin upright, a leg the floor model takes for floor)");
  app.add_flag("--no-floor-marks", no_floor_marks,
               "Edges: keep a boundary both heads agree on even when it is a mark on the floor (a rug's border, grout; "
               "default: dropped, core/floor_marks.h)");
  bool magnification = false;
  std::string magnification_features = "sift";
  app.add_flag("--magnification", magnification,
               "Also map obstacles ranged by feature magnification from the dataset's forward pairs (rovio synth "
               "--sets ...,scan,forward): obstacle cells only, never free space (docs/magnification.md)");
  app.add_option("--magnification-features", magnification_features, "--magnification: the features matched")
      ->check(CLI::IsMember({"sift", "orb", "akaze"}))
      ->capture_default_str();
  double magnification_max_range_m = 4.0;
  app.add_option("--magnification-max-range", magnification_max_range_m,
                 "--magnification: points farther than this from the second camera are left out, metres (the lab's "
                 "desk top is only in view from 2.5 m on)")
      ->check(CLI::Range(0.2, 20.0))
      ->capture_default_str();
  app.add_flag("--oracle", options.oracle, "Use the dataset's pose_truth (evaluation only)");
  app.add_flag("--quiet", quiet, "No progress on stderr");

  CLI::App* plan = app.add_subcommand(
      "plan", "Shortest path on a map (A* on the grid inflated by the robot radius, or the cell decomposition)");
  std::string map_yaml, from, to, planner = "astar";
  double radius_m = 0.18;
  bool unknown_free = false;
  plan->add_option("--map", map_yaml, "map.yaml written by rovio-mapper")->required();
  plan->add_option("--from", from, "Start X,Y in metres (world frame)")->required();
  plan->add_option("--to", to, "Goal X,Y in metres")->required();
  plan->add_option("--radius", radius_m, "Robot radius, metres")->check(CLI::Range(0.0, 5.0))->capture_default_str();
  plan->add_flag("--unknown-free", unknown_free, "Plan through unknown cells");
  plan->add_option("--planner", planner,
                   "astar: A* on the inflated grid; cells: the first paper's trapezoidal cell decomposition and "
                   "Dijkstra over the midpoints of the cells' borders")
      ->check(CLI::IsMember({"astar", "cells"}))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
    if (*plan) return RunPlan(map_yaml, from, to, radius_m, unknown_free, planner);
    if (params_path.empty() || scan_dir.empty() || out_dir.empty()) {
      throw CLI::RequiredError("--params, --scan and --out");
    }
    const std::map<std::string, rovio::FusionRule> rules = {{"down", rovio::FusionRule::kDown},
                                                            {"up", rovio::FusionRule::kUp},
                                                            {"stereo", rovio::FusionRule::kStereo},
                                                            {"heads", rovio::FusionRule::kHeads},
                                                            {"paper", rovio::FusionRule::kPaper},
                                                            {"inverse-variance", rovio::FusionRule::kInverseVariance},
                                                            {"bands", rovio::FusionRule::kBands}};
    options.obstacles = obstacles == "floor" ? rovio::ObstacleMethod::kFloor : rovio::ObstacleMethod::kEdges;
    options.models = models == "curves" ? rovio::RangeModels::kCurves : rovio::RangeModels::kGeometric;
    options.fusion = rules.at(fusion);
    options.points = points == "segments" ? rovio::MapPoints::kSegments : rovio::MapPoints::kColumns;
    options.commanded_rotation = rotation == "commanded";
    if (!options.commanded_rotation) options.rotation.method = rovio::ParseRotationMethod(rotation, "", "--rotation");
    options.scan_matching = !no_scan_matching;
    options.head_check = !no_head_check;
    options.weak_edges.enabled = !no_weak_edges;
    options.seen_floor.enabled = !no_seen_floor;
    options.weak_edges.uprights.enabled = !no_uprights;
    options.floor_marks.enabled = !no_floor_marks;
    options.edges.channels = edge_channels == "grey" ? rovio::EdgeChannels::kGrey : rovio::EdgeChannels::kLargestChannel;
    options.floor = floor_variant == "paper" ? rovio::PaperFloorSegmentation() : rovio::RobustFloorSegmentation();
    options.ranging.bearing = rovio::ParseBearingMode(bearing, "", "--bearing");
    if (hit_count) options.grid.mode = rovio::GridMode::kHitCount;
    if (!quiet) options.progress = [](const std::string& line) { std::cerr << "rovio-mapper: " << line << "\n"; };

    // One run per output folder, for the whole run (core/output_lock.h, docs/outputs.md).
    const rovio::OutputLock out_lock(out_dir);
    const rovio::RobotParams params = rovio::LoadRobotParams(params_path);
    const rovio::Dataset dataset = rovio::LoadDataset(scan_dir);
    // The true floor plan, read (and checked) before the long work.
    const rovio::FloorPlanTruth truth =
        rovio::FloorPlanFromSceneTruth(dataset.scene_truth, dataset.PathOf("manifest.json"));
    if (magnification && rovio::ForwardPairs(dataset).empty()) {
      throw rovio::InputError(dataset.PathOf("manifest.json"), "frames",
                              "--magnification needs forward frames (a straight drive from scan steps: rovio synth "
                              "--sets scan,forward), this dataset has none");
    }
    rovio::MapResult result = rovio::MapScan(dataset, params, params_path, options);
    rovio::Json magnification_summary;
    if (magnification) {
      // Ranged by magnification, added as obstacle cells at the mapper's pose of each pair's scan step.
      rovio::MagnificationOptions method;
      method.features = rovio::ParseMagnificationFeatures(magnification_features, "", "--magnification-features");
      const std::vector<rovio::PairMagnification> pairs = rovio::RangeForwardPairs(dataset, params, params_path, method);
      std::map<std::pair<int, int>, rovio::Pose2D> poses;
      for (const rovio::StepResult& s : result.steps) poses[{s.station, s.step}] = s.pose;
      rovio::MagnifiedObstacleOptions obstacles_options;
      obstacles_options.max_range_m = magnification_max_range_m;
      const rovio::MagnifiedObstacles added = rovio::AddMagnifiedObstacles(
          pairs, params,
          [&](int station, int step) -> std::optional<rovio::Pose2D> {
            const auto it = poses.find({station, step});
            return it == poses.end() ? std::nullopt : std::optional<rovio::Pose2D>(it->second);
          },
          obstacles_options, result.grid);
      int ranged = 0;
      for (const rovio::PairMagnification& p : pairs) ranged += static_cast<int>(p.result.points.size());
      magnification_summary = {{"features", magnification_features}, {"pairs", added.pairs},
                               {"points_ranged", ranged}, {"points_mapped", added.points_world.size()},
                               {"cells", added.cells}};
      if (!quiet) {
        std::cerr << "rovio-mapper: magnification: " << added.pairs << " forward pairs, " << ranged
                  << " points ranged, " << added.points_world.size() << " above the cameras within "
                  << magnification_max_range_m << " m, " << added.cells << " obstacle cells\n";
      }
    }
    // The map against the truth: the numbers `rovio evaluate` reports (eval/map_result_comparison.h).
    rovio::Json extras = rovio::Json::object();
    if (!magnification_summary.is_null()) extras["magnification"] = magnification_summary;
    std::optional<rovio::MapComparison> metrics;
    if (!truth.empty()) {
      metrics = rovio::CompareMapResult(result, truth, options).comparison;
      extras["metrics"] = rovio::MapComparisonToJson(*metrics);
      bool from_truth = !result.steps.empty();  // every station's first step has pose_truth
      for (const rovio::StepResult& s : result.steps) from_truth = from_truth && (s.step != 0 || s.truth.has_value());
      extras["metrics"]["stations_seen_from"] = from_truth ? "pose_truth" : "mapper estimate";
      bool every_step = !result.steps.empty();  // the free cells are seen from every step
      for (const rovio::StepResult& s : result.steps) every_step = every_step && s.truth.has_value();
      extras["metrics"]["free_cells_seen_from"] = every_step ? "pose_truth" : "mapper estimate";
      extras["metrics"]["max_range_m"] = options.max_range_m;
    }
    // The folder as one output: map.yaml, map.pgm, map.png and scan.json staged together, then swapped into place.
    rovio::WriteFolderAtomic(out_dir, [&](const std::string& dir) {
      rovio::WriteMapOutputs(dir, result, options, dataset.scene_truth, extras);
    });
    std::cout << "rovio-mapper: " << result.steps.size() << " steps from " << result.stations.size()
              << " stations mapped into " << out_dir << "/map.yaml (" << result.grid.OccupiedCentres().size()
              << " occupied cells)\n";
    if (metrics && !quiet) std::cerr << "rovio-mapper: map against scene_truth: " << MetricsLine(*metrics) << "\n";
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "rovio-mapper: " << e.what() << " (see rovio-mapper --help)\n";
    return 2;
  } catch (const rovio::InputError& e) {
    std::cerr << "rovio-mapper: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rovio-mapper: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
