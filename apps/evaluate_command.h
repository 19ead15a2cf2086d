#pragma once

#include <CLI/CLI.hpp>

namespace rovio {

// `rovio evaluate DATASET --params P.json --report DIR [--sections ...]`: a
// parameter file measured on a dataset (eval/evaluation.h), reported for people
// and machines (reports/evaluation_report.h, docs/metrics.md).
void RegisterEvaluateCommand(CLI::App& app);

}  // namespace rovio
