#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio capture calibration|scan|chessboard|colors --rovio URL --out DATASET ...`:
// datasets captured from a Rovio (robot/capture.h, docs/robot.md).
void RegisterCaptureCommand(CLI::App& app);

}  // namespace rovio
