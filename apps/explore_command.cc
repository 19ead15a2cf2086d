#include "apps/explore_command.h"

#include <iostream>
#include <memory>

#include "apps/rovio_connection.h"
#include "core/output_lock.h"
#include "core/robot_params.h"
#include "robot/explore.h"

namespace rovio {
namespace {

struct ExploreArgs {
  RovioConnectionArgs connection;
  std::string params;
  std::string out;
  ExploreOptions options;
  bool quiet = false;
};

void RunExplore(ExploreArgs& args) {
  const RobotParams params = LoadRobotParams(args.params);  // bad input before the robot moves
  RovioClient client(RovioClientOptionsFrom(args.connection));
  SetWorkbenchCamera(client);
  const OutputLock lock(args.out);  // one run per output folder (docs/outputs.md)
  if (!args.quiet) {
    args.options.progress = [](const std::string& line) { std::cerr << line << "\n"; };
    args.options.mapper.progress = [](const std::string& line) { std::cerr << "explore: mapper: " << line << "\n"; };
  }
  const ExploreSummary summary = Explore(client, params, args.params, args.out, args.options);
  std::cout << "explore: " << summary.stations.size() << " stations, " << summary.moves.size() << " moves, "
            << summary.lost_turns << " lost turns made up; map in " << args.out << "/map.yaml"
            << (summary.stop_reason.empty() ? "" : " (" + summary.stop_reason + ")") << "\n";
}

}  // namespace

void RegisterExploreCommand(CLI::App& app) {
  auto args = std::make_shared<ExploreArgs>();
  CLI::App* cmd = app.add_subcommand(
      "explore",
      "The second paper's semi-online loop on a Rovio: 360-degree scan, map, drive towards the cleanest direction, "
      "scan again; the dataset and the map written after every station.");
  AddRovioConnectionOptions(*cmd, args->connection);
  cmd->add_option("--params", args->params, "The robot's parameter file (rovio calibrate)")->required();
  cmd->add_option("--out", args->out,
                  "Output folder (must not exist or be empty): dataset/, map.*, scan.json, explore.json")
      ->required();
  cmd->add_option("--stations", args->options.stations, "Stations to scan")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--max-travel", args->options.max_travel_m, "Longest drive between stations, m")
      ->check(CLI::Range(0.1, 10.0))
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args]() { RunExplore(*args); });
}

}  // namespace rovio
