#pragma once

// The runtime colour classifier: a lookup table over 8-bit RGB, quantised to
// `bits` bits per channel (2^(3 bits) cells), each cell holding a class label
// (0 = background, i = classes[i - 1]). `rovio train-colors` compiles a trained
// SVM into it (classify/color_table_builder.h); the runtime classifies a pixel
// with one lookup and never needs libsvm.
//
// It lives in the parameter file's "colors" section ("rovio-colors", version 1,
// docs/colors.md) together with how each class is located once found
// (TargetClassParams, used by core/target_finding.h). The table is stored
// compactly: each cell XOR the cell one green step before it (neighbouring
// cells mostly agree, so this is mostly zeros), run-length encoded as
// (byte, varint run) pairs, then base64; a CRC-32 of the decoded labels guards
// against a damaged file.

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/robot_params.h"
#include "core/target_shape.h"

namespace rovio {

inline constexpr int kColorsVersion = 1;
inline constexpr int kMinTableBits = 2;
inline constexpr int kMaxTableBits = 8;
inline constexpr uint8_t kBackgroundLabel = 0;

class ColorTable {
 public:
  ColorTable() = default;
  // `labels` has 2^(3 bits) entries, each 0 .. classes.size(); throws
  // std::invalid_argument otherwise (a programming error, not bad input).
  ColorTable(std::vector<std::string> classes, int bits, std::vector<uint8_t> labels);

  int bits() const { return bits_; }
  const std::vector<std::string>& classes() const { return classes_; }
  int class_count() const { return static_cast<int>(classes_.size()); }
  // 1-based label of a class name, 0 when it is not a class.
  int LabelOf(const std::string& class_name) const;
  const std::vector<uint8_t>& labels() const { return labels_; }
  bool empty() const { return labels_.empty(); }

  // Cell of an 8-bit colour: (r >> s) << 2b | (g >> s) << b | (b >> s), s = 8 - bits.
  static size_t CellOf(int r, int g, int b, int bits);
  static size_t CellCount(int bits) { return size_t{1} << (3 * bits); }
  // The middle of a cell's colour range per channel (r, g, b), e.g. 1.5 for the
  // first cell of a 6-bit table (colours 0..3).
  static cv::Vec3d CellCentre(size_t cell, int bits);

  uint8_t Lookup(int r, int g, int b) const { return labels_[CellOf(r, g, b, bits_)]; }
  // One lookup per pixel of a CV_8UC3 BGR image -> CV_8UC1 labels. Throws
  // InputError (field "image") for another type or an empty image.
  cv::Mat Classify(const cv::Mat& bgr) const;
  void Classify(const cv::Mat& bgr, cv::Mat& labels) const;

 private:
  std::vector<std::string> classes_;
  int bits_ = 0;
  std::vector<uint8_t> labels_;
  // Per-channel offsets into labels_, so that a pixel costs three small loads and one table load.
  std::vector<uint32_t> offset_r_, offset_g_, offset_b_;
};

// A 0/255 mask of one label of a label image.
cv::Mat LabelMask(const cv::Mat& labels, int label);

// How a class's blobs become positions (docs/colors.md, "targets").
enum class TargetKind {
  kFloor,  // stands on the floor: its blob's bottom is on the floor (a cone)
  kFace,   // drawn on a vertical face that stands on the floor (a tag on a box)
};
enum class Footprint {
  kPoint,   // the blob's lowest point is the target's position
  kCircle,  // a disc of diameter footprint_m: the centre is behind the near edge
  kSquare,  // a square of side footprint_m (a cone's base plate), any orientation
};

struct TargetClassParams {
  TargetKind kind = TargetKind::kFloor;
  Footprint footprint = Footprint::kPoint;
  double footprint_m = 0.0;  // circle diameter or square side
  // kFace: the height of the target's centre above the floor, used when the
  // base of its face is not in view. Unset: no position then.
  std::optional<double> center_height_m;
  int min_area_px = 20;  // smaller blobs are noise
  // What its blobs must look like to be accepted (core/target_shape.h); the
  // parameter file's optional "shape" (older files: the class's defaults).
  ShapeRules shape;
};

const char* TargetKindName(TargetKind kind);     // "floor" / "face"
const char* FootprintName(Footprint footprint);  // "point" / "circle" / "square"

struct ColorsSection {
  ColorTable table;
  std::map<std::string, TargetClassParams> targets;  // per class; a class without an entry: floor point
  Json training;  // provenance and metrics of the training run, kept as it is (null when absent)

  const TargetClassParams& TargetParams(const std::string& class_name) const;
};

// Default target parameters by class name: "cone" a floor square of 0.207 m
// (the synthetic world's and a common traffic cone's base plate), "tag" a face;
// any other class a floor point. Shapes: DefaultShapeRules.
TargetClassParams DefaultTargetParams(const std::string& class_name);

// The section's JSON (`json` is the value of "colors"); every problem is an
// InputError naming `file` and the field ("colors.table.data", ...).
ColorsSection ColorsSectionFromJson(const Json& json, const std::string& file);
Json ColorsSectionToJson(const ColorsSection& section);
// params.sections["colors"]; InputError "FILE: colors: missing ..." when absent.
ColorsSection LoadColorsSection(const RobotParams& params, const std::string& file);

// The table's storage format, exposed for tests.
std::string EncodeTableLabels(const std::vector<uint8_t>& labels, int bits);
// Throws InputError(file, field, ...) when the data is not valid base64, the
// runs do not add up to exactly 2^(3 bits) cells or a label exceeds max_label.
std::vector<uint8_t> DecodeTableLabels(const std::string& data, int bits, int max_label, const std::string& file,
                                       const std::string& field);
uint32_t Crc32(const uint8_t* data, size_t size);
std::string Base64Encode(const std::string& bytes);
// std::nullopt for a character outside the alphabet, bad padding or a bad length.
std::optional<std::string> Base64Decode(const std::string& text);

}  // namespace rovio
