#pragma once

// Hand-recorded calibration points, as the second paper collected them: a CSV
// file with the header `distance_m,head,row[,row_up]` and one obstacle
// placement per line.
//
//   distance_m  horizontal distance (m) from that head's camera centre to the
//               obstacle's base, straight ahead
//   head        down | up: the head whose image `row` was read in
//   row         the base's row (pixels from the top, pixel centres at integers)
//               at the image's centre column
//   row_up      optional, only with head "down": the base's row in the up
//               image of the same placement (the stereo pixel difference is
//               row_up - row)
//
// The header is optional (without one, each line holds 3 or 4 fields in this
// order); blank lines and lines starting with '#' are skipped; commas, tabs or
// spaces separate the fields (core/delimited_rows.h). docs/calibration.md.

#include <optional>
#include <string>
#include <vector>

#include "core/robot_params.h"

namespace rovio {

struct CalibrationPoint {
  int line = 0;  // 1-based line in the file
  double distance_m = 0.0;
  Head head = Head::kDown;
  double row_px = 0.0;
  std::optional<double> row_up_px;
};

// InputError "FILE: line N: FIELD: problem" for: a wrong header, a
// wrong number of fields, a field that is not a number, NaN or infinite
// values, a non-positive distance, an unknown head, row_up on an "up" line, no
// points at all.
std::vector<CalibrationPoint> ParsePointsCsv(const std::string& text, const std::string& file);
std::vector<CalibrationPoint> ReadPointsCsv(const std::string& path);

}  // namespace rovio
