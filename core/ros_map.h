#pragma once

// The ROS map_server map: MAP.yaml (image, resolution, origin [x, y, yaw],
// occupied_thresh, free_thresh, negate, optional mode) next to a binary PGM
// (P5, maxval 255) whose top row is the grid's max-y row. Written in trinary
// form: 254 free, 0 occupied, 205 unknown, with map_saver's thresholds 0.65 and
// 0.196. docs/map.md documents the files.
//
// The YAML is read by a small parser for this flat "key: value" format (no YAML
// library is among our dependencies): one key per line, values a number, a
// word, a quoted string or a flow list [a, b, c]; '#' starts a comment. Unknown
// keys are errors, like everywhere in the workbench.

#include <opencv2/core.hpp>

#include <string>

#include "core/occupancy_grid.h"

namespace rovio {

inline constexpr double kRosOccupiedThresh = 0.65;
inline constexpr double kRosFreeThresh = 0.196;
inline constexpr uint8_t kRosFreePixel = 254;
inline constexpr uint8_t kRosOccupiedPixel = 0;
inline constexpr uint8_t kRosUnknownPixel = 205;

struct RosMap {
  std::string yaml_path;   // where it was read from (for error messages)
  std::string image;       // as written in the YAML
  std::string image_path;  // resolved: relative to the YAML's folder unless absolute
  double resolution_m = 0.05;
  double origin_x_m = 0.0;  // world pose of the lower-left corner of the bottom-left pixel
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;
  double occupied_thresh = kRosOccupiedThresh;
  double free_thresh = kRosFreeThresh;
  bool negate = false;
  cv::Mat1b pixels;  // as in the PGM: row 0 is the max-y row
};

// Writes `yaml_path` and, next to it, the PGM named like it with ".pgm" instead
// of its extension; each file atomically (temporary file, then rename), the PGM
// first, so the YAML never names a missing or half-written image. An empty grid
// is an InputError.
void SaveRosMap(const std::string& yaml_path, const OccupancyGrid& grid);

// Reads and validates both files; errors name the file and the field
// ("map.yaml: resolution: ...", "map.pgm: maxval: ...").
RosMap LoadRosMap(const std::string& yaml_path);

// map_server's trinary reading of the pixels: with p = (255 - value) / 255
// (value / 255 when negate), occupied when p > occupied_thresh, free when
// p < free_thresh, unknown otherwise. Rows flipped so that they grow with y.
cv::Mat1b RosMapStates(const RosMap& map);

// The map as a grid. The grid is axis-aligned, so a non-zero origin yaw is an
// InputError naming the YAML's origin field.
OccupancyGrid RosMapToGrid(const RosMap& map, const OccupancyGridOptions& options = {});

}  // namespace rovio
