#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio dataset import-colors|import-calibration|check ...`: real photographs
// and labels into datasets, and every problem of a dataset at once
// (docs/dataset.md, "Importing" and "Checking a dataset").
void RegisterDatasetCommand(CLI::App& app);

}  // namespace rovio
