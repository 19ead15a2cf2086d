#include "core/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "core/atomic_file.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kSets = {"calibration", "scan", "colors", "chessboard", "forward"};
const std::set<std::string> kHeads = {"down", "up"};
const std::set<std::string> kSplits = {"train", "test"};

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A path inside the dataset folder: relative, without "..", and naming an existing file.
std::string RelativeFile(const JsonFields& f, const std::string& key, const std::string& dir) {
  const std::string relative = f.String(key);
  if (relative.empty()) f.Fail(key, "must not be empty");
  const fs::path path(relative);
  if (path.is_absolute() || path.has_root_path()) {
    f.Fail(key, "must be relative to the dataset folder, found \"" + relative + "\"");
  }
  for (const fs::path& part : path) {
    if (part == "..") f.Fail(key, "must not contain \"..\", found \"" + relative + "\"");
  }
  const std::string full = (fs::path(dir) / path).string();
  std::error_code error;
  if (!fs::exists(full, error)) f.Fail(key, "file not found: " + full);
  if (!fs::is_regular_file(full, error)) f.Fail(key, "not a regular file: " + full);
  return relative;
}

std::optional<std::string> OptionalRelativeFile(const JsonFields& f, const std::string& key,
                                                const std::string& dir) {
  if (!f.Has(key)) return std::nullopt;
  return RelativeFile(f, key, dir);
}

Board BoardFromJson(const JsonFields& f) {
  f.RejectUnknownKeys({"cols", "rows", "square_m"});
  Board board;
  board.cols = f.Integer("cols", 2, 100);
  board.rows = f.Integer("rows", 2, 100);
  board.square_m = f.Number("square_m", 1e-4, 1.0);
  return board;
}

CommandedMove CommandedMoveFromJson(const JsonFields& f) {
  f.RejectUnknownKeys({"forward_m", "yaw_deg"});
  CommandedMove move;
  move.forward_m = f.Number("forward_m");
  move.yaw_deg = f.Number("yaw_deg");
  return move;
}

FramePose FramePoseFromJson(const JsonFields& f) {
  f.RejectUnknownKeys({"x_m", "y_m", "yaw_deg"});
  FramePose pose;
  pose.x_m = f.Number("x_m");
  pose.y_m = f.Number("y_m");
  pose.yaw_deg = f.Number("yaw_deg");
  return pose;
}

std::map<std::string, std::string> MasksFromJson(const JsonFields& f, const std::string& dir) {
  std::map<std::string, std::string> masks;
  for (auto it = f.json().begin(); it != f.json().end(); ++it) {
    if (it.key().empty()) f.Fail(it.key(), "mask class name must not be empty");
    masks[it.key()] = RelativeFile(f, it.key(), dir);
    CheckImageSizeLimit((fs::path(dir) / masks[it.key()]).string());  // from the header, before any decode
  }
  return masks;
}

Frame FrameFromJson(const JsonFields& f, const std::string& dir) {
  f.RejectUnknownKeys({"id", "image", "set", "head", "distance_m", "obstacle", "station", "step",
                       "commanded_yaw_deg", "commanded_move", "pose_truth", "masks", "split",
                       "truth_columns"});
  Frame frame;
  frame.id = f.String("id");
  if (frame.id.empty()) f.Fail("id", "must not be empty");
  frame.image = RelativeFile(f, "image", dir);
  CheckImageSizeLimit((fs::path(dir) / frame.image).string());  // from the header, before any decode
  frame.set = f.Choice("set", kSets);
  const bool calibration = frame.set == "calibration";
  const bool scan = frame.set == "scan";
  const bool forward = frame.set == "forward";

  if ((calibration || scan || forward) && !f.Has("head")) {
    f.Fail("head", "missing required field (" + frame.set + " frames need one)");
  }
  if (f.Has("head")) {
    frame.head = ParseHead(f.Choice("head", kHeads), f.file(), f.PathOf("head"));
  }

  if (calibration && !f.Has("distance_m")) {
    f.Fail("distance_m", "missing required field (calibration frames need one)");
  }
  if (f.Has("distance_m")) {
    const double distance = f.Number("distance_m");
    if (!(distance > 0.0 && distance < 100.0)) {
      f.Fail("distance_m", "value " + FormatNumber(distance) + " is outside (0, 100)");
    }
    frame.distance_m = distance;
  }
  if (f.Has("obstacle")) frame.obstacle = f.String("obstacle");

  for (const char* key : {"station", "step"}) {
    if ((scan || forward) && !f.Has(key)) {
      f.Fail(key, "missing required field (" + frame.set + " frames need one)");
    }
  }
  if (f.Has("station")) frame.station = f.Integer("station", 0);
  if (f.Has("step")) frame.step = f.Integer("step", 0);
  if (f.Has("commanded_yaw_deg")) frame.commanded_yaw_deg = f.Number("commanded_yaw_deg");
  if (forward && !f.Has("commanded_move")) {
    f.Fail("commanded_move", "missing required field (forward frames need the move from their scan frame)");
  }
  if (auto move = f.OptionalObject("commanded_move")) {
    frame.commanded_move = CommandedMoveFromJson(*move);
    if (forward && !(frame.commanded_move->forward_m > 0.0)) {
      move->Fail("forward_m", "value " + FormatNumber(frame.commanded_move->forward_m) +
                                  " must be > 0 (a forward frame is a drive straight ahead)");
    }
    if (forward && frame.commanded_move->yaw_deg != 0.0) {
      move->Fail("yaw_deg", "value " + FormatNumber(frame.commanded_move->yaw_deg) +
                                " must be 0 (a forward frame is a drive straight ahead)");
    }
  }
  if (auto pose = f.OptionalObject("pose_truth")) frame.pose_truth = FramePoseFromJson(*pose);
  if (auto masks = f.OptionalObject("masks")) frame.masks = MasksFromJson(*masks, dir);
  if (f.Has("split")) frame.split = f.Choice("split", kSplits);
  frame.truth_columns = OptionalRelativeFile(f, "truth_columns", dir);
  return frame;
}

// Ids are unique, no scan (or forward) station/step/head is photographed
// twice, and every forward frame has the scan frame it drove from.
void CheckFramesUnique(const std::vector<Frame>& frames, const std::string& file) {
  std::map<std::string, size_t> ids;
  std::map<std::tuple<int, int, Head>, size_t> scan_shots, forward_shots;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& frame = frames[i];
    const std::string path = "frames[" + std::to_string(i) + "]";
    const auto [id, id_new] = ids.emplace(frame.id, i);
    if (!id_new) {
      throw InputError(file, path + ".id",
                       "duplicate frame id \"" + frame.id + "\" (first used by frames[" +
                           std::to_string(id->second) + "])");
    }
    if (frame.set != "scan" && frame.set != "forward") continue;
    auto& shots = frame.set == "scan" ? scan_shots : forward_shots;
    const auto [shot, shot_new] = shots.emplace(std::make_tuple(*frame.station, *frame.step, *frame.head), i);
    if (!shot_new) {
      throw InputError(file, path,
                       frame.set + " station " + std::to_string(*frame.station) + ", step " +
                           std::to_string(*frame.step) + ", head " + HeadName(*frame.head) +
                           " already taken by frames[" + std::to_string(shot->second) + "]");
    }
  }
  for (const auto& [key, i] : forward_shots) {
    if (scan_shots.count(key)) continue;
    const Frame& frame = frames[i];
    throw InputError(file, "frames[" + std::to_string(i) + "]",
                     "forward frame of station " + std::to_string(*frame.station) + ", step " +
                         std::to_string(*frame.step) + ", head " + HeadName(*frame.head) +
                         " has no scan frame of that station, step and head to pair with");
  }
}

// Raw JSON of an optional section that must be an object when present.
Json OptionalRawObject(const JsonFields& top, const std::string& key) {
  if (!top.OptionalObject(key)) return Json();
  return top.Raw(key);
}

Json FrameToJson(const Frame& frame) {
  Json json = {{"id", frame.id}, {"image", frame.image}, {"set", frame.set}};
  if (frame.head) json["head"] = HeadName(*frame.head);
  if (frame.distance_m) json["distance_m"] = *frame.distance_m;
  if (frame.obstacle) json["obstacle"] = *frame.obstacle;
  if (frame.station) json["station"] = *frame.station;
  if (frame.step) json["step"] = *frame.step;
  if (frame.commanded_yaw_deg) json["commanded_yaw_deg"] = *frame.commanded_yaw_deg;
  if (frame.commanded_move) {
    json["commanded_move"] = {{"forward_m", frame.commanded_move->forward_m},
                              {"yaw_deg", frame.commanded_move->yaw_deg}};
  }
  if (frame.pose_truth) {
    json["pose_truth"] = {{"x_m", frame.pose_truth->x_m},
                          {"y_m", frame.pose_truth->y_m},
                          {"yaw_deg", frame.pose_truth->yaw_deg}};
  }
  if (!frame.masks.empty()) json["masks"] = frame.masks;
  if (frame.split) json["split"] = *frame.split;
  if (frame.truth_columns) json["truth_columns"] = *frame.truth_columns;
  return json;
}

// One column-truth array: `width` numbers, null for "no value" (NaN).
std::vector<double> ColumnValues(const JsonFields& f, const std::string& key, int width) {
  const Json& values = f.Raw(key);
  if (!values.is_array()) f.Fail(key, std::string("expected an array, found ") + values.type_name());
  if (values.size() != static_cast<size_t>(width)) {
    f.Fail(key, "expected " + std::to_string(width) + " values (width), found " +
                    std::to_string(values.size()));
  }
  std::vector<double> out;
  out.reserve(values.size());
  for (size_t u = 0; u < values.size(); ++u) {
    const Json& v = values[u];
    const std::string element = key + "[" + std::to_string(u) + "]";
    if (v.is_null()) {
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    if (!v.is_number()) f.Fail(element, std::string("expected a number or null, found ") + v.type_name());
    const double number = v.get<double>();
    if (std::isinf(number)) f.Fail(element, "must be finite or null");
    out.push_back(number);
  }
  return out;
}

std::vector<std::string> ColumnLabels(const JsonFields& f, const std::string& key, int width) {
  const Json& values = f.Raw(key);
  if (!values.is_array()) f.Fail(key, std::string("expected an array, found ") + values.type_name());
  if (values.size() != static_cast<size_t>(width)) {
    f.Fail(key, "expected " + std::to_string(width) + " labels (width), found " +
                    std::to_string(values.size()));
  }
  std::vector<std::string> out;
  out.reserve(values.size());
  for (size_t u = 0; u < values.size(); ++u) {
    const Json& v = values[u];
    if (v.is_null()) {
      out.emplace_back();
    } else if (v.is_string()) {
      out.push_back(v.get<std::string>());
    } else {
      f.Fail(key + "[" + std::to_string(u) + "]",
             std::string("expected a string or null, found ") + v.type_name());
    }
  }
  return out;
}

Json NumbersOrNull(const std::vector<double>& values) {
  Json array = Json::array();
  for (double v : values) {
    if (std::isfinite(v)) {
      array.push_back(v);
    } else {
      array.push_back(nullptr);
    }
  }
  return array;
}

}  // namespace

std::string Dataset::PathOf(const std::string& relative) const {
  return (fs::path(dir) / relative).string();
}

std::vector<const Frame*> Dataset::FramesOfSet(const std::string& set) const {
  std::vector<const Frame*> out;
  for (const Frame& frame : frames) {
    if (frame.set == set) out.push_back(&frame);
  }
  return out;
}

std::vector<ForwardPair> ForwardPairs(const Dataset& dataset) {
  std::map<std::tuple<int, int, Head>, const Frame*> scan;
  for (const Frame* frame : dataset.FramesOfSet("scan")) scan[{*frame->station, *frame->step, *frame->head}] = frame;
  std::vector<ForwardPair> pairs;
  for (const Frame* frame : dataset.FramesOfSet("forward")) {
    const auto it = scan.find({*frame->station, *frame->step, *frame->head});
    if (it == scan.end() || !frame->commanded_move) continue;  // LoadDataset rejects both
    pairs.push_back({it->second, frame, frame->commanded_move->forward_m});
  }
  std::sort(pairs.begin(), pairs.end(), [](const ForwardPair& a, const ForwardPair& b) {
    return std::make_tuple(*a.first->station, *a.first->step, *a.first->head) <
           std::make_tuple(*b.first->station, *b.first->step, *b.first->head);
  });
  return pairs;
}

Dataset LoadDataset(const std::string& dir) {
  const std::string file = (fs::path(dir) / "manifest.json").string();
  return DatasetFromJson(ReadJsonFile(file), dir, file);
}

Dataset DatasetFromJson(const Json& json, const std::string& dir, const std::string& file) {
  const JsonFields top(json, file);
  top.RejectUnknownKeys(
      {"format", "version", "name", "truth_params", "board", "frames", "scene_truth", "generator"});
  const std::string format = top.String("format");
  if (format != "rovio-dataset") {
    top.Fail("format", "expected \"rovio-dataset\", found \"" + format + "\"");
  }
  const int version = top.Integer("version");
  if (version != kDatasetVersion) {
    top.Fail("version", "unsupported version " + std::to_string(version) + " (this build reads " +
                            std::to_string(kDatasetVersion) + ")");
  }

  Dataset dataset;
  dataset.dir = dir;
  dataset.name = top.String("name");
  if (dataset.name.empty()) top.Fail("name", "must not be empty");
  dataset.truth_params = OptionalRelativeFile(top, "truth_params", dir);
  if (auto board = top.OptionalObject("board")) dataset.board = BoardFromJson(*board);
  if (top.Has("frames") && top.Raw("frames").is_array() && top.Raw("frames").size() > kMaxDatasetFrames) {
    top.Fail("frames", std::to_string(top.Raw("frames").size()) + " frames, above the limit of " +
                           std::to_string(kMaxDatasetFrames) + " (core/input_limits.h)");
  }
  for (const JsonFields& frame : top.ObjectArray("frames")) {
    dataset.frames.push_back(FrameFromJson(frame, dir));
  }
  CheckFramesUnique(dataset.frames, file);
  dataset.scene_truth = OptionalRawObject(top, "scene_truth");
  dataset.generator = OptionalRawObject(top, "generator");
  return dataset;
}

Json DatasetToJson(const Dataset& dataset) {
  Json json = {{"format", "rovio-dataset"}, {"version", kDatasetVersion}, {"name", dataset.name}};
  if (dataset.truth_params) json["truth_params"] = *dataset.truth_params;
  if (dataset.board) {
    json["board"] = {{"cols", dataset.board->cols},
                     {"rows", dataset.board->rows},
                     {"square_m", dataset.board->square_m}};
  }
  Json frames = Json::array();
  for (const Frame& frame : dataset.frames) frames.push_back(FrameToJson(frame));
  json["frames"] = std::move(frames);
  if (!dataset.scene_truth.is_null()) json["scene_truth"] = dataset.scene_truth;
  if (!dataset.generator.is_null()) json["generator"] = dataset.generator;
  return json;
}

void SaveManifest(const Dataset& dataset) {
  WriteJsonAtomic(dataset.PathOf("manifest.json"), DatasetToJson(dataset));
}

Json ColumnTruthToJson(const ColumnTruth& truth) {
  const size_t width = truth.row_px.size();
  if (truth.range_m.size() != width || truth.bearing_deg.size() != width ||
      truth.label.size() != width) {
    throw std::invalid_argument("ColumnTruthToJson: arrays of frame \"" + truth.frame +
                                "\" differ in length");
  }
  Json labels = Json::array();
  for (const std::string& label : truth.label) {
    if (label.empty()) {
      labels.push_back(nullptr);
    } else {
      labels.push_back(label);
    }
  }
  return Json{{"format", "rovio-column-truth"},
              {"version", 1},
              {"frame", truth.frame},
              {"width", width},
              {"row_px", NumbersOrNull(truth.row_px)},
              {"range_m", NumbersOrNull(truth.range_m)},
              {"bearing_deg", NumbersOrNull(truth.bearing_deg)},
              {"label", std::move(labels)}};
}

ColumnTruth ColumnTruthFromJson(const Json& json, const std::string& file) {
  const JsonFields top(json, file);
  top.RejectUnknownKeys(
      {"format", "version", "frame", "width", "row_px", "range_m", "bearing_deg", "label"});
  const std::string format = top.String("format");
  if (format != "rovio-column-truth") {
    top.Fail("format", "expected \"rovio-column-truth\", found \"" + format + "\"");
  }
  const int version = top.Integer("version");
  if (version != 1) {
    top.Fail("version", "unsupported version " + std::to_string(version) + " (this build reads 1)");
  }
  ColumnTruth truth;
  truth.frame = top.String("frame");
  if (truth.frame.empty()) top.Fail("frame", "must not be empty");
  const int width = top.Integer("width", 1, 100000);
  truth.row_px = ColumnValues(top, "row_px", width);
  truth.range_m = ColumnValues(top, "range_m", width);
  truth.bearing_deg = ColumnValues(top, "bearing_deg", width);
  truth.label = ColumnLabels(top, "label", width);
  return truth;
}

ColumnTruth LoadColumnTruth(const std::string& path) {
  return ColumnTruthFromJson(ReadJsonFile(path), path);
}

}  // namespace rovio
