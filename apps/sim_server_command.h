#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio sim-server ...`: the simulated Rovio on 127.0.0.1 (docs/robot.md).
void RegisterSimServerCommand(CLI::App& app);

}  // namespace rovio
