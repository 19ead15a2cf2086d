#include "eval/planner_comparison.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "core/cell_decomposition_planner.h"
#include "core/error.h"
#include "core/text_format.h"

namespace rovio {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint8_t kReached = 128;  // flood-fill mark in the inflated mask

std::string PointLabel(const Eigen::Vector2d& p) {
  return "(" + FixedDigits(p.x(), 2) + ", " + FixedDigits(p.y(), 2) + ")";
}

bool FreeFor(const cv::Mat1b& blocked, const GridGeometry& g, const Eigen::Vector2d& xy) {
  const cv::Point cell = g.CellOf(xy);
  return g.Contains(cell) && blocked(cell) == 0;
}

Json XyJson(const Eigen::Vector2d& p) {
  if (!p.allFinite()) return nullptr;
  return Json::array({p.x(), p.y()});
}

}  // namespace

std::vector<PlanningPair> ChoosePlanningPairs(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                              const std::vector<PlanningEndpoint>& true_stations,
                                              const std::vector<Eigen::Vector2d>& viewpoints,
                                              const PlanningPairOptions& options) {
  if (!(options.robot_radius_m > 0.0) || !(options.lattice_m > 0.0) || options.max_pairs < 0) {
    throw InputError("", "planning", "robot radius and lattice spacing must be > 0, max_pairs >= 0");
  }
  const GridGeometry& g = map.geometry();
  std::vector<PlanningPair> pairs;
  if (g.cols == 0 || g.rows == 0 || options.max_pairs == 0) return pairs;
  const double radius = options.robot_radius_m;
  cv::Mat1b blocked = InflatedObstacles(map, radius, false);

  // 1. Candidates.
  std::vector<PlanningEndpoint> stations;
  for (const PlanningEndpoint& s : true_stations) {
    if (s.xy.allFinite() && FreeFor(blocked, g, s.xy) && DistanceToFloorPlanM(s.xy, truth) >= radius) {
      stations.push_back(s);
    }
  }
  std::vector<Eigen::Vector2d> lattice;
  const double step = options.lattice_m;
  const long i0 = static_cast<long>(std::ceil(g.origin_x_m / step)), i1 = static_cast<long>(std::floor(g.max_x_m() / step));
  const long j0 = static_cast<long>(std::ceil(g.origin_y_m / step)), j1 = static_cast<long>(std::floor(g.max_y_m() / step));
  for (long j = j0; j <= j1; ++j) {
    for (long i = i0; i <= i1; ++i) {
      const Eigen::Vector2d p(i * step, j * step);
      if (!FreeFor(blocked, g, p)) continue;
      if (DistanceToFloorPlanM(p, truth) < radius + options.truth_margin_m) continue;
      lattice.push_back(p);
    }
  }
  if (!viewpoints.empty() && !truth.footprints.empty()) {
    const std::vector<bool> seen = VisibleTruthPoints(lattice, viewpoints, truth, kInf, 0.0);
    std::vector<Eigen::Vector2d> kept;
    for (size_t i = 0; i < lattice.size(); ++i) {
      if (seen[i]) kept.push_back(lattice[i]);
    }
    lattice = std::move(kept);
  }

  // 2. The anchor's free region (A* steps diagonally only where both straight
  // steps are free, so its reach is the 4-connected region).
  Eigen::Vector2d anchor;
  if (!stations.empty()) {
    anchor = stations.front().xy;
  } else if (!lattice.empty()) {
    double best = -1.0;
    for (const Eigen::Vector2d& p : lattice) {
      const double d = DistanceToFloorPlanM(p, truth);
      if (d > best) best = d, anchor = p;
    }
  } else {
    return pairs;
  }
  cv::floodFill(blocked, g.CellOf(anchor), kReached, nullptr, 0, 0, 4);
  const auto reached = [&](const Eigen::Vector2d& p) { return blocked(g.CellOf(p)) == kReached; };
  std::erase_if(stations, [&](const PlanningEndpoint& s) { return !reached(s.xy); });
  std::erase_if(lattice, [&](const Eigen::Vector2d& p) { return !reached(p); });

  // 3. Pairs.
  const auto add = [&](const PlanningEndpoint& a, const PlanningEndpoint& b) {
    if (static_cast<int>(pairs.size()) >= options.max_pairs) return;
    if ((b.xy - a.xy).norm() < options.min_separation_m) return;
    pairs.push_back({a, b});
  };
  for (size_t i = 1; i < stations.size(); ++i) add(stations[i - 1], stations[i]);
  std::vector<Eigen::Vector2d> chosen;
  for (const PlanningEndpoint& s : stations) chosen.push_back(s.xy);
  std::vector<double> nearest(lattice.size(), kInf);
  for (size_t i = 0; i < lattice.size(); ++i) {
    for (const Eigen::Vector2d& c : chosen) nearest[i] = std::min(nearest[i], (lattice[i] - c).norm());
  }
  std::vector<bool> used(lattice.size(), false);
  std::vector<PlanningEndpoint> drawn;
  // Enough draws for max_pairs pairs; a dropped (too short) pair does not get a replacement.
  const size_t draws = 2 * static_cast<size_t>(options.max_pairs);
  while (drawn.size() < draws && static_cast<int>(pairs.size()) < options.max_pairs) {
    int pick = -1;
    for (size_t i = 0; i < lattice.size(); ++i) {
      if (used[i]) continue;
      if (pick < 0 || nearest[i] > nearest[pick]) pick = static_cast<int>(i);
    }
    if (pick < 0) break;
    used[pick] = true;
    const Eigen::Vector2d p = lattice[pick];
    for (size_t i = 0; i < lattice.size(); ++i) nearest[i] = std::min(nearest[i], (lattice[i] - p).norm());
    drawn.push_back({PointLabel(p), p});
    if (drawn.size() % 2 == 0) add(drawn[drawn.size() - 2], drawn.back());
  }
  return pairs;
}

double PathDistanceToFloorPlanM(const std::vector<Eigen::Vector2d>& waypoints, const FloorPlanTruth& truth,
                                double step_m, Eigen::Vector2d* closest) {
  if (!(step_m > 0.0)) throw InputError("", "step_m", "must be > 0");
  double best = kInf;
  const auto visit = [&](const Eigen::Vector2d& p) {
    const double d = DistanceToFloorPlanM(p, truth);
    if (d < best) {
      best = d;
      if (closest) *closest = p;
    }
  };
  if (waypoints.size() == 1) visit(waypoints[0]);
  for (size_t i = 1; i < waypoints.size(); ++i) {
    const Eigen::Vector2d a = waypoints[i - 1], b = waypoints[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
    for (int k = (i == 1 ? 0 : 1); k <= n; ++k) visit(a + (b - a) * (static_cast<double>(k) / n));
  }
  return best;
}

OccupancyGrid RasteriseFloorPlan(const FloorPlanTruth& truth, const GridGeometry& geometry) {
  cv::Mat1b states(geometry.rows, geometry.cols, static_cast<uint8_t>(CellState::kFree));
  for (int row = 0; row < geometry.rows; ++row) {
    for (int col = 0; col < geometry.cols; ++col) {
      if (DistanceToFloorPlanM(geometry.CellCentre({col, row}), truth) <= 0.5 * geometry.cell_m) {
        states(row, col) = static_cast<uint8_t>(CellState::kOccupied);
      }
    }
  }
  return OccupancyGrid::FromStates(geometry, states);
}

PlannerComparison ComparePlannersOnPairs(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                         const std::vector<PlanningPair>& pairs, double robot_radius_m) {
  PlannerComparison out;
  out.robot_radius_m = robot_radius_m;
  if (pairs.empty()) {
    out.reason = "no start/goal pair: no two points at least 1 m apart free for the robot on both the map and the "
                 "true floor plan";
    return out;
  }
  PlannerOptions planner;
  planner.robot_radius_m = robot_radius_m;
  planner.unknown_is_free = false;
  CellPlannerOptions cells;
  cells.planner = planner;
  const OccupancyGrid truth_grid = RasteriseFloorPlan(truth, map.geometry());
  const double step_m = map.geometry().cell_m;
  for (const PlanningPair& pair : pairs) {
    PlannedPair planned;
    planned.pair = pair;
    planned.straight_m = (pair.goal.xy - pair.start.xy).norm();
    planned.truth_plan = PlanPath(truth_grid, pair.start.xy, pair.goal.xy, planner);
    for (const char* name : kPlannerNames) {
      PlannerRun run;
      run.planner = name;
      const auto began = std::chrono::steady_clock::now();
      run.plan = run.planner == "astar" ? PlanPath(map, pair.start.xy, pair.goal.xy, planner)
                                        : PlanPathByCells(map, pair.start.xy, pair.goal.xy, cells);
      run.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
      if (run.plan.ok()) {
        run.map_clearance_m = PathClearance(map, run.plan.waypoints);
        run.truth_distance_m = PathDistanceToFloorPlanM(run.plan.waypoints, truth, step_m, &run.closest_xy);
        run.collides = run.truth_distance_m < robot_radius_m;
      }
      planned.runs.push_back(std::move(run));
    }
    out.pairs.push_back(std::move(planned));
  }
  return out;
}

PlannerComparison ComparePlanners(const OccupancyGrid& map, const FloorPlanTruth& truth,
                                  const std::vector<PlanningEndpoint>& true_stations,
                                  const std::vector<Eigen::Vector2d>& viewpoints, const PlanningPairOptions& options) {
  return ComparePlannersOnPairs(map, truth, ChoosePlanningPairs(map, truth, true_stations, viewpoints, options),
                                options.robot_radius_m);
}

Json PlannerComparisonToJson(const PlannerComparison& c) {
  Json j;
  j["robot_radius_m"] = c.robot_radius_m;
  j["unknown"] = "blocked";
  Json pairs = Json::array();
  struct Tally {
    int ok = 0, collides = 0, ratios = 0;
    double min_distance = kInf, ratio_sum = 0.0;
  };
  std::map<std::string, Tally> tally;
  for (const PlannedPair& p : c.pairs) {
    Json planners = Json::object();
    for (const PlannerRun& r : p.runs) {
      Json entry = {{"status", PlanStatusName(r.plan.status)},
                    {"message", r.plan.message},
                    {"length_m", r.plan.ok() ? NumberOrNull(r.plan.length_m) : Json(nullptr)},
                    {"map_clearance_m", NumberOrNull(r.map_clearance_m)},
                    {"truth_distance_m", NumberOrNull(r.truth_distance_m)},
                    {"closest_xy_m", XyJson(r.closest_xy)},
                    {"collides", r.collides},
                    {"waypoints", static_cast<int>(r.plan.waypoints.size())}};
      planners[r.planner] = entry;
      Tally& t = tally[r.planner];
      if (!r.plan.ok()) continue;
      ++t.ok;
      t.collides += r.collides ? 1 : 0;
      t.min_distance = std::min(t.min_distance, r.truth_distance_m);
      if (p.truth_plan.ok() && p.truth_plan.length_m > 0.0) {
        t.ratio_sum += r.plan.length_m / p.truth_plan.length_m;
        ++t.ratios;
      }
    }
    pairs.push_back({{"from", p.pair.start.label},
                     {"to", p.pair.goal.label},
                     {"start_xy_m", XyJson(p.pair.start.xy)},
                     {"goal_xy_m", XyJson(p.pair.goal.xy)},
                     {"straight_m", p.straight_m},
                     {"truth_length_m", p.truth_plan.ok() ? NumberOrNull(p.truth_plan.length_m) : Json(nullptr)},
                     {"truth_status", PlanStatusName(p.truth_plan.status)},
                     {"planners", planners}});
  }
  j["pairs"] = pairs;
  Json summary = Json::object();
  for (const char* name : kPlannerNames) {
    const Tally& t = tally[name];
    summary[name] = {{"pairs", static_cast<int>(c.pairs.size())},
                     {"ok", t.ok},
                     {"collides", t.collides},
                     {"min_truth_distance_m", NumberOrNull(t.min_distance)},
                     {"mean_length_over_truth", t.ratios > 0 ? Json(t.ratio_sum / t.ratios) : Json(nullptr)}};
  }
  j["summary"] = summary;
  if (!c.reason.empty()) j["reason"] = c.reason;
  return j;
}

Json PlanningTimesJson(const PlannerComparison& c) {
  Json out = Json::array();
  for (size_t i = 0; i < c.pairs.size(); ++i) {
    for (const PlannerRun& r : c.pairs[i].runs) {
      out.push_back({{"pair", static_cast<int>(i + 1)}, {"planner", r.planner}, {"planning_ms", NumberOrNull(r.planning_ms)}});
    }
  }
  return out;
}

}  // namespace rovio
