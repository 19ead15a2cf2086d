// Path planning: the cell decomposition (core/cell_decomposition_planner.h)
// against the A* planner (core/path_planner.h) as the same-run baseline, on a
// hand-built 10 m x 10 m flat of six rooms at 2 cm (500 x 500 cells) and on the
// maps rovio-mapper makes of the built-in lab and arena worlds (5 cm, rendered
// and mapped once at start-up). Per map and start/goal pair: the time per plan
// ("ms"), the ratio to A*'s ("vs_astar", cells only), and both planners' path
// length and clearance (the nearest occupied cell, PathClearance) as counters.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "bench/bench_util.h"
#include "core/cell_decomposition_planner.h"
#include "core/dataset.h"
#include "core/path_planner.h"
#include "core/scan_mapper.h"
#include "datasets/synth.h"

namespace {

namespace fs = std::filesystem;
using Point = Eigen::Vector2d;

constexpr double kRadius = 0.18;  // the planners' default

struct PlanningMap {
  std::string name;
  rovio::OccupancyGrid grid;
  std::vector<std::pair<Point, Point>> pairs;
};

// Occupied cells over [x0, x1) x [y0, y1) (metres, from the grid's origin).
void FillRect(cv::Mat1b& states, double cell, double x0, double y0, double x1, double y1, rovio::CellState state) {
  const cv::Rect rect(static_cast<int>(std::lround(x0 / cell)), static_cast<int>(std::lround(y0 / cell)),
                      static_cast<int>(std::lround((x1 - x0) / cell)), static_cast<int>(std::lround((y1 - y0) / cell)));
  states(rect & cv::Rect(0, 0, states.cols, states.rows)).setTo(static_cast<uint8_t>(state));
}

// Six rooms (3 x 2) behind 0.1 m walls with 0.8 m doors, and tables.
PlanningMap RoomsMap() {
  constexpr double kCell = 0.02;
  cv::Mat1b states(500, 500, static_cast<uint8_t>(rovio::CellState::kFree));
  const auto wall = [&](double x0, double y0, double x1, double y1) {
    FillRect(states, kCell, x0, y0, x1, y1, rovio::CellState::kOccupied);
  };
  const auto door = [&](double x0, double y0, double x1, double y1) {
    FillRect(states, kCell, x0, y0, x1, y1, rovio::CellState::kFree);
  };
  wall(0.0, 0.0, 10.0, 0.1), wall(0.0, 9.9, 10.0, 10.0), wall(0.0, 0.0, 0.1, 10.0), wall(9.9, 0.0, 10.0, 10.0);
  wall(3.3, 0.0, 3.4, 10.0), wall(6.6, 0.0, 6.7, 10.0), wall(0.0, 5.0, 10.0, 5.1);
  door(3.3, 1.0, 3.4, 1.8), door(3.3, 7.0, 3.4, 7.8), door(6.6, 3.0, 6.7, 3.8), door(6.6, 8.5, 6.7, 9.3);
  door(1.2, 5.0, 2.0, 5.1), door(4.5, 5.0, 5.3, 5.1), door(8.0, 5.0, 8.8, 5.1);
  wall(1.0, 3.0, 2.2, 3.6), wall(4.0, 6.5, 5.5, 7.1), wall(7.5, 1.5, 8.7, 2.1), wall(7.2, 6.0, 7.8, 8.0);
  PlanningMap map;
  map.name = "rooms";
  map.grid = rovio::OccupancyGrid::FromStates(rovio::GridGeometry{0.0, 0.0, kCell, 500, 500}, states);
  map.pairs = {{{0.6, 0.6}, {9.4, 9.4}}, {{1.65, 7.5}, {8.35, 2.5}}, {{5.0, 2.5}, {5.0, 8.5}}, {{0.6, 9.4}, {9.4, 0.6}}};
  return map;
}

// Start/goal pairs on a mapped world: four well-clear free cells spread over the
// map by farthest-point sampling (among those A* reaches from the clearest one).
std::vector<std::pair<Point, Point>> SpreadPairs(const rovio::OccupancyGrid& grid) {
  const cv::Mat1f clearance = rovio::ClearanceMap(grid, false);
  const rovio::GridGeometry& g = grid.geometry();
  cv::Point clearest;
  cv::minMaxLoc(clearance, nullptr, nullptr, nullptr, &clearest);
  // Where A* can go from there: the free cells of the inflated grid 4-connected to it
  // (A* steps diagonally only where both straight steps are free).
  cv::Mat1b reached = rovio::InflatedObstacles(grid, kRadius, false);
  cv::floodFill(reached, clearest, 128, nullptr, 0, 0, 4);
  std::vector<Point> candidates;
  for (int row = 0; row < g.rows; row += 2) {
    for (int col = 0; col < g.cols; col += 2) {
      if (reached(row, col) == 128 && clearance(row, col) >= kRadius + 0.1) candidates.push_back(g.CellCentre({col, row}));
    }
  }
  std::vector<Point> chosen = {g.CellCentre(clearest)};
  while (chosen.size() < 4 && !candidates.empty()) {
    double best = -1.0;
    Point pick;
    for (const Point& c : candidates) {
      double nearest = 1e18;
      for (const Point& p : chosen) nearest = std::min(nearest, (c - p).norm());
      if (nearest > best) best = nearest, pick = c;
    }
    chosen.push_back(pick);
  }
  std::vector<std::pair<Point, Point>> pairs;
  for (size_t i = 1; i < chosen.size(); ++i) pairs.emplace_back(chosen[i - 1], chosen[i]);
  if (chosen.size() == 4) pairs.emplace_back(chosen[0], chosen[3]);
  return pairs;
}

// The map rovio-mapper makes of a built-in world's scan (default noisy render,
// the true parameter file).
PlanningMap MappedWorld(const std::string& world) {
  const fs::path dir = fs::temp_directory_path() / ("rovio_planner_bench_" + world);
  rovio::SynthOptions options;
  options.world = world;
  options.sets = {"scan"};
  options.quiet = true;
  options.force = true;
  rovio::Synthesize(dir.string(), options);
  const rovio::Dataset dataset = rovio::LoadDataset(dir.string());
  const std::string params = dataset.PathOf(*dataset.truth_params);
  PlanningMap map;
  map.name = world;
  map.grid = rovio::MapScan(dataset, rovio::LoadRobotParams(params), params, rovio::MapperOptions{}).grid;
  fs::remove_all(dir);
  map.pairs = SpreadPairs(map.grid);
  return map;
}

const std::vector<PlanningMap>& Maps() {
  static const std::vector<PlanningMap> maps = {RoomsMap(), MappedWorld("lab"), MappedWorld("arena")};
  return maps;
}

rovio::PathPlan Plan(bool cells, const PlanningMap& map, size_t pair) {
  const auto& [start, goal] = map.pairs[pair];
  rovio::CellPlannerOptions options;
  options.planner.robot_radius_m = kRadius;
  return cells ? rovio::PlanPathByCells(map.grid, start, goal, options)
               : rovio::PlanPath(map.grid, start, goal, options.planner);
}

double AStarSeconds(const PlanningMap& map, size_t pair) {
  static std::map<std::pair<std::string, size_t>, double> seconds;
  const auto key = std::make_pair(map.name, pair);
  if (!seconds.count(key)) seconds[key] = rovio::SecondsPerCall([&] { benchmark::DoNotOptimize(Plan(false, map, pair)); }, 40);
  return seconds[key];
}

void BM_Plan(benchmark::State& state, size_t map_index, size_t pair, bool cells) {
  const PlanningMap& map = Maps()[map_index];
  const rovio::PathPlan plan = Plan(cells, map, pair);
  if (!plan.ok()) {
    state.SkipWithError(plan.message.c_str());
    return;
  }
  std::vector<rovio::BaselineRatio> baselines;
  if (cells) baselines.push_back({"vs_astar", [&] { return AStarSeconds(map, pair); }});
  rovio::Measure(state, [&] { benchmark::DoNotOptimize(Plan(cells, map, pair)); }, {"ms", 1e3, 1.0}, baselines);
  state.counters["length_m"] = plan.length_m;
  state.counters["clearance_m"] = rovio::PathClearance(map.grid, plan.waypoints);
  state.counters["waypoints"] = static_cast<double>(plan.waypoints.size());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (size_t m = 0; m < Maps().size(); ++m) {
    const PlanningMap& map = Maps()[m];
    for (size_t p = 0; p < map.pairs.size(); ++p) {
      const auto& [start, goal] = map.pairs[p];
      std::cerr << map.name << " pair " << p << ": (" << start.x() << ", " << start.y() << ") -> (" << goal.x() << ", "
                << goal.y() << ")\n";
      for (bool cells : {false, true}) {
        const std::string name = "BM_Plan/" + map.name + "/pair" + std::to_string(p) + (cells ? "/cells" : "/astar");
        benchmark::RegisterBenchmark(name.c_str(), BM_Plan, m, p, cells)->Unit(benchmark::kMillisecond);
      }
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
