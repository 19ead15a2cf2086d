#pragma once

// The scan frames of a dataset grouped into stations and steps, checked for
// completeness: a 360-degree scan needs every step, each with the heads the
// chosen method uses.

#include <optional>
#include <vector>

#include "core/dataset.h"

namespace rovio {

struct ScanStep {
  int step = 0;
  const Frame* down = nullptr;
  const Frame* up = nullptr;
  double commanded_yaw_deg = 0.0;
};

struct ScanStation {
  int station = 0;
  std::vector<ScanStep> steps;  // steps 0..N-1 in order
  std::optional<CommandedMove> commanded_move;  // how the robot was told to get here (stations after 0)
};

// Groups the `scan` frames. Throws InputError naming the manifest and the
// station/step when the dataset has no scan, a station misses a step, a step
// misses a head in `needed_heads`, or stations are not numbered 0..S-1.
std::vector<ScanStation> GroupScan(const Dataset& dataset, const std::vector<Head>& needed_heads);

}  // namespace rovio
