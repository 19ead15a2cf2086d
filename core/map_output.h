#pragma once

// What `rovio-mapper` writes: the ROS map_server pair (map.yaml + map.pgm),
// map.png for a person (the grid, the robot's poses and rays, and the true
// obstacle outlines when the dataset has them), and scan.json with the poses,
// per-segment ranges and every confidence.

#include <string>

#include "core/dataset.h"
#include "core/scan_mapper.h"

namespace rovio {

// The picture of a map: free white, occupied black, unknown grey; rays thin
// blue, poses red arrows, stations circles, truth footprints green.
cv::Mat DrawMap(const MapResult& result, const Json& scene_truth, int pixels_per_cell = 6);

// A line of the map picture's legend with its baseline at `baseline_y`, in
// smaller type when the picture is too narrow for it at `scale`.
void PutLegendLine(cv::Mat& image, const std::string& text, int baseline_y, const cv::Scalar& colour,
                   double scale = 0.45);

Json ScanJson(const MapResult& result, const MapperOptions& options);

// Creates `out_dir` when needed and writes map.yaml, map.pgm, map.png and
// scan.json, each atomically. `scan_extras` (an object, may be null): entries
// added to scan.json's top level (rovio-mapper's "metrics").
void WriteMapOutputs(const std::string& out_dir, const MapResult& result, const MapperOptions& options,
                     const Json& scene_truth, const Json& scan_extras = nullptr);

}  // namespace rovio
