#include "robot/explore.h"

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/map_output.h"
#include "core/text_format.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// Where the robot is after station `station`'s closing turn: at the station's
// start, heading as its last step's image plus one more (unmeasured) step.
Pose2D PoseAfterScan(const MapResult& result, int station, double step_deg) {
  Pose2D pose = result.stations.back().start;
  double heading = pose.yaw_rad;
  for (const StepResult& s : result.steps) {
    if (s.station != station) continue;
    if (std::isfinite(s.turn_used_rad) && &s != &result.steps.back()) heading += s.turn_used_rad;
  }
  pose.yaw_rad = std::remainder(heading + DegToRad(step_deg), 2 * kPi);
  return pose;
}

void WriteOutputs(const std::string& out_dir, const MapResult& result, const ExploreOptions& options,
                  const ExploreSummary& summary) {
  const Json explore = ExploreJson(summary);
  WriteMapOutputs(out_dir, result, options.mapper, nullptr, Json{{"explore", explore}});
  WriteJsonAtomic((fs::path(out_dir) / "explore.json").string(), explore);
}

// The move to the next station: turns to the decision's direction (each
// confirmed by the view changing), then the drive.
ExploreMove Move(RovioClient& client, const NavigationDecision& decision, cv::Mat view, const ExploreOptions& options) {
  ExploreMove move;
  move.direction = decision.best;
  move.turns = static_cast<int>(std::lround(RadToDeg(decision.best.turn_rad) / 20.0));
  move.forward_m = std::min(decision.best.travel_m, options.max_travel_m);
  if (move.turns != 0) {
    move.lost_turns = TurnConfirmed(client, std::abs(move.turns), move.turns > 0, view, 4, options.lost_turn);
  }
  move.pulses = client.DriveStraight(move.forward_m, options.drive_speed);
  return move;
}

}  // namespace

Json ExploreJson(const ExploreSummary& summary) {
  Json stations = Json::array(), moves = Json::array();
  for (const ScanStationLog& s : summary.stations) {
    Json frames = Json::array();
    for (const auto& [id, snapshot] : s.frames) frames.push_back({{"id", id}, {"snapshot", snapshot}});
    stations.push_back({{"station", s.station},
                        {"steps", s.steps},
                        {"turn_commands", s.turn_commands},
                        {"lost_turns", s.lost_turns},
                        {"lost_before_step", s.lost_before_step},
                        {"frames", frames}});
  }
  for (const ExploreMove& m : summary.moves) {
    moves.push_back({{"heading_deg", RadToDeg(m.direction.heading_rad)},
                     {"clear_m", m.direction.clear_m},
                     {"travel_m", m.direction.travel_m},
                     {"turns", m.turns},
                     {"yaw_deg", 20.0 * m.turns},
                     {"forward_m", m.forward_m},
                     {"pulses", m.pulses},
                     {"lost_turns", m.lost_turns}});
  }
  return {{"format", "rovio-explore"},
          {"version", 1},
          {"stations", stations},
          {"moves", moves},
          {"lost_turns", summary.lost_turns},
          {"stop_reason", summary.stop_reason}};
}

ExploreSummary Explore(RovioClient& client, const RobotParams& params, const std::string& params_path,
                       const std::string& out_dir, const ExploreOptions& options) {
  if (options.stations < 1) throw InputError("", "--stations", "must be at least 1");
  std::error_code error;
  if (fs::exists(out_dir, error) && (!fs::is_directory(out_dir, error) || !fs::is_empty(out_dir, error))) {
    throw InputError(out_dir, "--out", "exists and is not an empty folder");
  }
  CaptureDataset dataset((fs::path(out_dir) / "dataset").string(), false, client.address());
  ExploreSummary summary;
  std::optional<CommandedMove> move;
  for (int station = 0; station < options.stations; ++station) {
    ScanCaptureOptions scan;
    scan.steps = options.steps;
    scan.move = move;
    scan.make_up_lost_turns = true;
    scan.lost_turn = options.lost_turn;
    summary.stations.push_back(CaptureScanStation(client, dataset, station, scan, options.progress));
    summary.lost_turns += summary.stations.back().lost_turns;

    const MapResult result = MapScan(LoadDataset(dataset.dataset().dir), params, params_path, options.mapper);
    const Pose2D here = PoseAfterScan(result, station, scan.step_deg);
    ReportProgress(options.progress, "explore: station " + std::to_string(station) + " mapped (" +
                                         std::to_string(result.grid.OccupiedCentres().size()) +
                                         " occupied cells), robot at " + FixedDigits(here.x_m, 2) + ", " +
                                         FixedDigits(here.y_m, 2) + " m heading " +
                                         FixedDigits(RadToDeg(here.yaw_rad), 1) + " deg");
    if (station + 1 == options.stations) {
      WriteOutputs(out_dir, result, options, summary);
      break;
    }
    const NavigationDecision decision = CleanestDirection(result.grid, here, options.navigation);
    if (!decision.found || decision.best.travel_m < options.min_travel_m) {
      summary.stop_reason = "no direction clear for " + FixedDigits(options.min_travel_m, 2) + " m after station " +
                            std::to_string(station);
      WriteOutputs(out_dir, result, options, summary);
      ReportProgress(options.progress, "explore: " + summary.stop_reason);
      break;
    }
    WriteOutputs(out_dir, result, options, summary);
    const ExploreMove done = Move(client, decision, summary.stations.back().last_view, options);
    summary.moves.push_back(done);
    summary.lost_turns += done.lost_turns;
    move = CommandedMove{done.forward_m, 20.0 * done.turns};
    ReportProgress(options.progress,
                   "explore: move " + std::to_string(station + 1) + ": heading " +
                       FixedDigits(RadToDeg(done.direction.heading_rad), 0) + " deg (clear " +
                       FixedDigits(done.direction.clear_m, 2) + " m), " + std::to_string(done.turns) +
                       " turns of 20 deg, " + FixedDigits(done.forward_m, 2) + " m in " + std::to_string(done.pulses) +
                       " pulses" +
                       (done.lost_turns ? ", " + std::to_string(done.lost_turns) + " lost turns made up" : ""));
  }
  WriteJsonAtomic((fs::path(out_dir) / "explore.json").string(), ExploreJson(summary));
  return summary;
}

}  // namespace rovio
