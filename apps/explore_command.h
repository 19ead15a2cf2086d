#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio explore --rovio URL --params P.json --out DIR ...`: the second paper's
// semi-online mapping loop on a live Rovio (robot/explore.h, docs/robot.md).
void RegisterExploreCommand(CLI::App& app);

}  // namespace rovio
