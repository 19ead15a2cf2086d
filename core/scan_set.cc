#include "core/scan_set.h"

#include <map>
#include <string>

namespace rovio {

std::vector<ScanStation> GroupScan(const Dataset& dataset, const std::vector<Head>& needed_heads) {
  const std::string manifest = dataset.PathOf("manifest.json");
  std::map<int, std::map<int, ScanStep>> grouped;
  std::map<int, std::optional<CommandedMove>> moves;
  for (const Frame* frame : dataset.FramesOfSet("scan")) {
    ScanStep& step = grouped[*frame->station][*frame->step];
    step.step = *frame->step;
    step.commanded_yaw_deg = frame->commanded_yaw_deg.value_or(0.0);
    (*frame->head == Head::kDown ? step.down : step.up) = frame;
    if (frame->commanded_move) moves[*frame->station] = frame->commanded_move;
  }
  if (grouped.empty()) throw InputError(manifest, "frames", "no scan frames (set \"scan\")");
  std::vector<ScanStation> stations;
  for (const auto& [station, steps] : grouped) {
    const std::string where = "station " + std::to_string(station);
    if (station != static_cast<int>(stations.size())) {
      throw InputError(manifest, "frames", "scan stations must be numbered 0, 1, ...: " + where + " follows " +
                                               std::to_string(static_cast<int>(stations.size()) - 1));
    }
    ScanStation out;
    out.station = station;
    out.commanded_move = moves[station];
    for (const auto& [index, step] : steps) {
      if (index != static_cast<int>(out.steps.size())) {
        throw InputError(manifest, "frames", where + ": step " + std::to_string(out.steps.size()) + " is missing");
      }
      for (Head head : needed_heads) {
        if ((head == Head::kDown ? step.down : step.up) == nullptr) {
          throw InputError(manifest, "frames",
                           where + " step " + std::to_string(index) + ": no image with head " + HeadName(head));
        }
      }
      out.steps.push_back(step);
    }
    if (out.steps.size() < 2) throw InputError(manifest, "frames", where + ": a scan needs at least 2 steps");
    stations.push_back(out);
  }
  return stations;
}

}  // namespace rovio
