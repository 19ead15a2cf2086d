#pragma once

// `rovio dataset check DATASET`: every problem of a dataset at once (missing
// or unreadable files, masks of the wrong size or not 0/255, calibration
// frames lacking a head, a distance or a step, duplicate ids, ...), then a
// summary: frames per set, head, split and class, image sizes, and the
// calibration frames' distances against what `rovio calibrate` needs.
// docs/dataset.md, "Checking a dataset".

#include <functional>
#include <string>
#include <vector>

namespace rovio {

struct DatasetProblem {
  std::string file;
  std::string field;
  std::string problem;
  std::string Line() const;  // "FILE: FIELD: PROBLEM"
};

struct DatasetCheckResult {
  std::vector<DatasetProblem> problems;
  std::string summary;  // lines for people
};

DatasetCheckResult CheckDataset(const std::string& dir, const std::function<void(const std::string&)>& progress = {});

}  // namespace rovio
