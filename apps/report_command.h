#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio report compare DIR_A DIR_B [...] --out DIR [--force]`: evaluation
// reports side by side, every metric with its delta against the first.
void RegisterReportCommand(CLI::App& app);

}  // namespace rovio
