#pragma once

// The dataset folder: manifest.json ("rovio-dataset", version 1) plus images.
// docs/dataset.md documents every field. Synthetic datasets add truth fields
// (truth_params, pose_truth, scene_truth, per-frame column truth); real
// captured datasets simply lack them.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/robot_params.h"

namespace rovio {

inline constexpr int kDatasetVersion = 1;

struct FramePose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_deg = 0.0;
};

struct CommandedMove {
  double forward_m = 0.0;  // drive straight this far ...
  double yaw_deg = 0.0;    // ... after turning this much (counter-clockwise)
};

struct Board {
  int cols = 9;  // inner corners
  int rows = 6;
  double square_m = 0.025;
};

struct Frame {
  std::string id;
  std::string image;  // relative to the dataset folder
  std::string set;    // calibration | scan | colors | chessboard | forward
  std::optional<Head> head;
  std::optional<double> distance_m;  // calibration: camera to obstacle face, horizontal
  std::optional<std::string> obstacle;  // calibration: label of the obstacle used
  std::optional<int> station;
  std::optional<int> step;
  std::optional<double> commanded_yaw_deg;  // scan: turn commanded before this step
  std::optional<CommandedMove> commanded_move;
  std::optional<FramePose> pose_truth;
  std::map<std::string, std::string> masks;  // class -> relative path of a 0/255 PNG
  std::optional<std::string> split;          // train | test
  std::optional<std::string> truth_columns;  // relative path of the column truth JSON
};

struct Dataset {
  std::string dir;  // folder holding manifest.json
  std::string name;
  std::optional<std::string> truth_params;  // relative path
  std::optional<Board> board;
  std::vector<Frame> frames;
  Json scene_truth;  // null when absent; {"obstacles": [...], "landmarks": [...]}
  Json generator;    // null when absent; how a synthetic dataset was made

  std::string PathOf(const std::string& relative) const;  // dir / relative
  std::vector<const Frame*> FramesOfSet(const std::string& set) const;
};

// Loads and validates DIR/manifest.json; every image and mask named must exist.
Dataset LoadDataset(const std::string& dir);
Dataset DatasetFromJson(const Json& json, const std::string& dir, const std::string& file);
Json DatasetToJson(const Dataset& dataset);

// A `forward` frame and the `scan` frame (same station, step and head) it was
// taken from after a straight drive of move_m (its commanded_move.forward_m):
// the image pair of ranging by magnification (core/magnification_ranging.h).
struct ForwardPair {
  const Frame* first = nullptr;   // the scan frame
  const Frame* second = nullptr;  // the forward frame
  double move_m = 0.0;
};
// Every pair of a loaded dataset, by station, step and head; empty without forward frames.
std::vector<ForwardPair> ForwardPairs(const Dataset& dataset);
void SaveManifest(const Dataset& dataset);  // atomic, DIR/manifest.json

// Exact per-column truth of one rendered frame ("rovio-column-truth", version 1):
// for each image column u (pixel centre x = u), where the visible floor ends when
// walking up the column from the bottom row: the subpixel row, the horizontal
// range from the camera centre to that floor point, its bearing in the robot
// frame (counter-clockwise from straight ahead) and the label of what ends it.
// Columns whose floor boundary is not in view have no value (NaN, null in JSON).
struct ColumnTruth {
  std::string frame;
  std::vector<double> row_px;
  std::vector<double> range_m;
  std::vector<double> bearing_deg;
  std::vector<std::string> label;
};

Json ColumnTruthToJson(const ColumnTruth& truth);
ColumnTruth ColumnTruthFromJson(const Json& json, const std::string& file);
ColumnTruth LoadColumnTruth(const std::string& path);

}  // namespace rovio
