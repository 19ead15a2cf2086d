#pragma once

// `rovio dataset import-calibration`: photographs of an obstacle at measured
// distances into a dataset's "calibration" frames, the head and the distance
// read from each file name (a pattern such as "{head}_{distance_cm}cm.jpg") or
// from a table (image,head,distance_m[,obstacle]). docs/dataset.md, "Importing".

#include <functional>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "core/robot_params.h"

namespace rovio {

struct CalibrationLabel {
  std::string image;  // the photograph's path
  Head head = Head::kDown;
  double distance_m = 0.0;
  std::optional<std::string> obstacle;
  std::optional<std::string> placement;  // frames of one placement (both heads) share it
};

// A file-name pattern: literal text, "*" (any text) and the fields {head}
// (down|up), {distance_m}, {distance_cm}, {distance_mm}, {distance_in},
// {distance_ft} (a number), {obstacle} and {placement} (any text). It must
// hold {head} and one distance. Matched against the whole file name, or its
// stem when the pattern has no extension; letters in any case.
class NamePattern {
 public:
  explicit NamePattern(const std::string& pattern);  // InputError "--from-names: ..." for a bad pattern
  // The frame's fields; InputError naming the file when the name does not match.
  CalibrationLabel Match(const std::string& path) const;
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  std::regex regex_;
  std::vector<std::string> fields_;  // capture group i + 1 holds fields_[i]
  bool has_extension_ = false;
};

// The rows of a calibration table (CSV: image,head,distance_m[,obstacle]; an
// optional header may also name a "placement" column). Image paths are relative
// to the table's folder. InputError naming the file, the line and the field.
std::vector<CalibrationLabel> ReadCalibrationTable(const std::string& path);

struct CalibrationImportOptions {
  std::vector<std::string> images;  // with --table: optional (then every image of the table)
  std::string out;
  std::string from_names;  // a NamePattern, or
  std::string table;       // a calibration table
  bool force = false;
  std::function<void(const std::string&)> progress;
  std::function<void(const std::string&)> warn;
};

struct CalibrationImportSummary {
  int frames = 0;
  int placements = 0;
  std::map<std::string, std::vector<double>> distances_per_head;  // sorted
};

// Writes the dataset (all of it or, on InputError, nothing). Frames of one
// placement (the same {placement}, else the same distance and obstacle) share
// a `step`, one frame per head, as `rovio calibrate` pairs them.
CalibrationImportSummary ImportCalibration(const CalibrationImportOptions& options);

}  // namespace rovio
