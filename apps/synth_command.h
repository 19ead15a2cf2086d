#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio synth OUT_DIR ...`: renders a synthetic Rovio dataset.
void RegisterSynthCommand(CLI::App& app);

}  // namespace rovio
