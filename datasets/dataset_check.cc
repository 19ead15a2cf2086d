#include "datasets/dataset_check.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "calib/floor_model_fit.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/input_limits.h"
#include "core/json_fields.h"
#include "datasets/photo_io.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kSets = {"calibration", "scan", "colors", "chessboard", "forward"};
constexpr const char* kIgnoreMask = "ignore";

// What the check learnt about one frame (fields absent when missing or bad).
struct FrameFacts {
  std::string path;  // "frames[i]"
  std::optional<std::string> id, set, head, split;
  std::optional<double> distance_m;
  std::optional<int> station, step;
  std::optional<cv::Size> size;
  std::map<std::string, int64_t> mask_pixels;  // class -> pixels set (when the mask is good)
  std::set<std::string> mask_classes;          // every class named
  bool had_problem = false;
};

class Checker {
 public:
  explicit Checker(std::string dir) : dir_(std::move(dir)), manifest_((fs::path(dir_) / "manifest.json").string()) {}

  void Problem(const std::string& file, const std::string& field, const std::string& problem) {
    problems_.push_back({file, field, problem});
  }
  void FrameProblem(FrameFacts& facts, const std::string& field, const std::string& problem) {
    facts.had_problem = true;
    Problem(manifest_, facts.path + (field.empty() ? "" : "." + field), problem);
  }

  const std::string& manifest() const { return manifest_; }
  const std::string& dir() const { return dir_; }
  std::vector<DatasetProblem>& problems() { return problems_; }

  // A relative path inside the dataset naming an existing file: its full path, or nullopt (problem reported).
  std::optional<std::string> File(FrameFacts& facts, const Json& value, const std::string& field) {
    if (!value.is_string()) {
      FrameProblem(facts, field, value.is_null() ? "missing required field" : "expected a relative path (a string)");
      return std::nullopt;
    }
    const fs::path relative(value.get<std::string>());
    if (relative.empty() || relative.is_absolute()) {
      FrameProblem(facts, field, "must be a path relative to the dataset folder, found \"" + relative.string() + "\"");
      return std::nullopt;
    }
    for (const fs::path& part : relative) {
      if (part == "..") {
        FrameProblem(facts, field, "must not contain \"..\", found \"" + relative.string() + "\"");
        return std::nullopt;
      }
    }
    const std::string full = (fs::path(dir_) / relative).string();
    std::error_code error;
    if (!fs::is_regular_file(full, error)) {
      FrameProblem(facts, field, "file not found: " + full);
      return std::nullopt;
    }
    return full;
  }

 private:
  std::string dir_;
  std::string manifest_;
  std::vector<DatasetProblem> problems_;
};

std::optional<std::string> StringField(Checker& c, FrameFacts& facts, const Json& frame, const std::string& key,
                                       bool required, const std::set<std::string>& allowed = {}) {
  if (!frame.contains(key) || frame[key].is_null()) {
    if (required) c.FrameProblem(facts, key, "missing required field");
    return std::nullopt;
  }
  if (!frame[key].is_string()) {
    c.FrameProblem(facts, key, "expected a string");
    return std::nullopt;
  }
  const std::string value = frame[key].get<std::string>();
  if (value.empty() || (!allowed.empty() && !allowed.count(value))) {
    std::string expected;
    for (const std::string& a : allowed) expected += (expected.empty() ? "" : "|") + a;
    c.FrameProblem(facts, key,
                   "\"" + value + "\" is not allowed" + (expected.empty() ? "" : " (expected " + expected + ")"));
    return std::nullopt;
  }
  return value;
}

void CheckImage(Checker& c, FrameFacts& facts, const Json& frame) {
  const std::optional<std::string> path = c.File(facts, frame.contains("image") ? frame["image"] : Json(), "image");
  if (!path) return;
  try {
    facts.size = ReadPhoto(*path).bgr.size();
  } catch (const InputError& e) {
    facts.had_problem = true;
    c.Problem(*path, facts.path + ".image", e.problem());
  }
}

void CheckMask(Checker& c, FrameFacts& facts, const std::string& name, const Json& value) {
  facts.mask_classes.insert(name);
  const std::optional<std::string> path = c.File(facts, value, "masks." + name);
  if (!path) return;
  const std::string field = facts.path + ".masks." + name;
  try {
    CheckImageSizeLimit(*path);
  } catch (const InputError& e) {
    facts.had_problem = true;
    return c.Problem(*path, field, e.problem());
  }
  const cv::Mat raw = cv::imread(*path, cv::IMREAD_UNCHANGED);
  if (raw.empty()) {
    facts.had_problem = true;
    return c.Problem(*path, field, "cannot read mask (not an image file, or damaged)");
  }
  auto fail = [&](const std::string& problem) {
    facts.had_problem = true;
    c.Problem(*path, field, problem);
  };
  if (raw.depth() != CV_8U) return fail("mask must be an 8-bit image (0/255)");
  if (facts.size && raw.size() != *facts.size) {
    fail("mask is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) + " but its image is " +
         std::to_string(facts.size->width) + "x" + std::to_string(facts.size->height));
  }
  std::vector<cv::Mat> planes;
  cv::split(raw, planes);
  if (planes.size() >= 3 &&
      (cv::countNonZero(planes[0] != planes[1]) > 0 || cv::countNonZero(planes[0] != planes[2]) > 0)) {
    return fail("mask is a colour image: a mask must be grey 0/255");
  }
  const cv::Mat bad = (planes[0] != 0) & (planes[0] != 255);
  const int bad_count = cv::countNonZero(bad);
  if (bad_count > 0) {
    std::vector<cv::Point> where;
    cv::findNonZero(bad, where);
    return fail(std::to_string(bad_count) + " pixels are neither 0 nor 255 (value " +
                std::to_string(planes[0].at<uint8_t>(where.front())) + " at (" + std::to_string(where.front().x) +
                ", " + std::to_string(where.front().y) + "))");
  }
  facts.mask_pixels[name] = cv::countNonZero(planes[0]);
}

std::optional<int> IntegerField(Checker& c, FrameFacts& facts, const Json& frame, const std::string& key,
                                bool required) {
  if (!frame.contains(key) || frame[key].is_null()) {
    if (required) c.FrameProblem(facts, key, "missing required field (" + facts.set.value_or("") + " frames need one)");
    return std::nullopt;
  }
  if (!frame[key].is_number_integer() || frame[key].get<long long>() < 0) {
    c.FrameProblem(facts, key, "expected an integer >= 0");
    return std::nullopt;
  }
  return frame[key].get<int>();
}

void CheckSetFields(Checker& c, FrameFacts& facts, const Json& frame) {
  const bool calibration = facts.set == "calibration", scan = facts.set == "scan";
  const bool forward = facts.set == "forward";  // like a scan frame, plus its commanded_move
  facts.head = StringField(c, facts, frame, "head", calibration || scan || forward, {"down", "up"});
  if (frame.contains("distance_m") && !frame["distance_m"].is_null()) {
    const Json& d = frame["distance_m"];
    if (!d.is_number() || !(d.get<double>() > 0.0 && d.get<double>() < 100.0)) {
      c.FrameProblem(facts, "distance_m", "expected a number in (0, 100) m");
    } else {
      facts.distance_m = d.get<double>();
    }
  } else if (calibration) {
    c.FrameProblem(facts, "distance_m", "missing required field (calibration frames need one)");
  }
  facts.station = IntegerField(c, facts, frame, "station", scan || forward);
  facts.step = IntegerField(c, facts, frame, "step", scan || forward);
  if (forward && (!frame.contains("commanded_move") || !frame["commanded_move"].is_object())) {
    c.FrameProblem(facts, "commanded_move", "missing required field (forward frames need the move from their scan frame)");
  }
  if (calibration && !facts.step) {
    c.FrameProblem(facts, "step", "missing: rovio calibrate pairs the two heads of a placement by step");
  }
  facts.split = StringField(c, facts, frame, "split", false, {"train", "test"});
}

FrameFacts CheckFrame(Checker& c, const Json& frame, size_t index) {
  FrameFacts facts;
  facts.path = "frames[" + std::to_string(index) + "]";
  if (!frame.is_object()) {
    c.FrameProblem(facts, "", "expected an object");
    return facts;
  }
  facts.id = StringField(c, facts, frame, "id", true);
  facts.set = StringField(c, facts, frame, "set", true, kSets);
  CheckImage(c, facts, frame);
  CheckSetFields(c, facts, frame);
  if (frame.contains("masks") && !frame["masks"].is_null()) {
    if (!frame["masks"].is_object()) {
      c.FrameProblem(facts, "masks", "expected an object class -> mask path");
    } else {
      for (auto it = frame["masks"].begin(); it != frame["masks"].end(); ++it)
        CheckMask(c, facts, it.key(), it.value());
    }
  }
  if (facts.set == "colors" && facts.mask_classes.empty()) c.FrameProblem(facts, "masks", "a colors frame needs masks");
  return facts;
}

// What the core reader refuses that the checks above did not see (unknown keys, ...).
// `top` is the manifest without its frames.
void CheckWithCoreReader(Checker& c, Json& top, const Json& frame, FrameFacts& facts, size_t index) {
  if (facts.had_problem || !frame.is_object()) return;
  Json& single = top;
  single["frames"] = Json::array({frame});
  if (facts.set == "forward") {
    // Alone, a forward frame lacks its scan frame; CheckAcrossFrames checks that pairing.
    Json partner = frame;
    partner["id"] = frame.value("id", std::string()) + " (scan partner)";
    partner["set"] = "scan";
    partner.erase("commanded_move");
    single["frames"].push_back(partner);
  }
  try {
    DatasetFromJson(single, c.dir(), c.manifest());
  } catch (const InputError& e) {
    std::string field = e.field();
    if (field.rfind("frames[0]", 0) == 0) field = "frames[" + std::to_string(index) + "]" + field.substr(9);
    c.Problem(e.file(), field, e.problem());
  }
}

// The manifest without its frames, checked; true when it has no problem.
bool CheckTopLevel(Checker& c, const Json& manifest, Json* top) {
  *top = Json::object();
  for (auto it = manifest.begin(); it != manifest.end(); ++it) {
    if (it.key() != "frames") (*top)[it.key()] = it.value();
  }
  (*top)["frames"] = Json::array();
  try {
    DatasetFromJson(*top, c.dir(), c.manifest());
    return true;
  } catch (const InputError& e) {
    c.Problem(e.file(), e.field(), e.problem());
    return false;
  }
}

template <typename Key>
void CheckUnique(Checker& c, const std::vector<FrameFacts>& frames,
                 const std::function<std::optional<Key>(const FrameFacts&)>& key,
                 const std::function<std::string(const FrameFacts&)>& what, const std::string& field) {
  std::map<Key, const FrameFacts*> first;
  for (const FrameFacts& f : frames) {
    const std::optional<Key> k = key(f);
    if (!k) continue;
    const auto [it, fresh] = first.emplace(*k, &f);
    if (!fresh) c.Problem(c.manifest(), f.path + field, what(f) + " (first used by " + it->second->path + ")");
  }
}

void CheckAcrossFrames(Checker& c, const std::vector<FrameFacts>& frames) {
  CheckUnique<std::string>(
      c, frames, [](const FrameFacts& f) { return f.id; },
      [](const FrameFacts& f) { return "duplicate frame id \"" + *f.id + "\""; }, ".id");
  CheckUnique<std::tuple<int, int, std::string>>(
      c, frames,
      [](const FrameFacts& f) -> std::optional<std::tuple<int, int, std::string>> {
        if (f.set != "scan" || !f.station || !f.step || !f.head) return std::nullopt;
        return std::make_tuple(*f.station, *f.step, *f.head);
      },
      [](const FrameFacts& f) {
        return "scan station " + std::to_string(*f.station) + ", step " + std::to_string(*f.step) + ", head " +
               *f.head + " taken twice";
      },
      "");
  // Forward frames: one per scan station, step and head, each with its scan frame.
  CheckUnique<std::tuple<int, int, std::string>>(
      c, frames,
      [](const FrameFacts& f) -> std::optional<std::tuple<int, int, std::string>> {
        if (f.set != "forward" || !f.station || !f.step || !f.head) return std::nullopt;
        return std::make_tuple(*f.station, *f.step, *f.head);
      },
      [](const FrameFacts& f) {
        return "forward station " + std::to_string(*f.station) + ", step " + std::to_string(*f.step) + ", head " +
               *f.head + " taken twice";
      },
      "");
  std::set<std::tuple<int, int, std::string>> scan_shots;
  for (const FrameFacts& f : frames) {
    if (f.set == "scan" && f.station && f.step && f.head) scan_shots.insert({*f.station, *f.step, *f.head});
  }
  for (const FrameFacts& f : frames) {
    if (f.set != "forward" || !f.station || !f.step || !f.head) continue;
    if (scan_shots.count({*f.station, *f.step, *f.head})) continue;
    c.Problem(c.manifest(), f.path,
              "forward frame of station " + std::to_string(*f.station) + ", step " + std::to_string(*f.step) +
                  ", head " + *f.head + " has no scan frame of that station, step and head to pair with");
  }
  CheckUnique<std::pair<int, std::string>>(
      c, frames,
      [](const FrameFacts& f) -> std::optional<std::pair<int, std::string>> {
        if (f.set != "calibration" || !f.step || !f.head) return std::nullopt;
        return std::make_pair(*f.step, *f.head);
      },
      [](const FrameFacts& f) {
        return "calibration step " + std::to_string(*f.step) + " has two " + *f.head + " frames";
      },
      ".step");
  // Colours: every frame has every class; every class has a training pixel.
  std::set<std::string> classes;
  for (const FrameFacts& f : frames) {
    if (f.set != "colors") continue;
    for (const std::string& m : f.mask_classes) {
      if (m != kIgnoreMask) classes.insert(m);
    }
  }
  std::map<std::string, int64_t> train_pixels;
  for (const FrameFacts& f : frames) {
    if (f.set != "colors") continue;
    for (const std::string& cls : classes) {
      if (!f.mask_classes.count(cls))
        c.Problem(c.manifest(), f.path + ".masks", "no mask for class \"" + cls + "\" (other frames have one)");
      if (f.split != "test" && f.mask_pixels.count(cls)) train_pixels[cls] += f.mask_pixels.at(cls);
    }
  }
  for (const std::string& cls : classes) {
    if (train_pixels[cls] == 0)
      c.Problem(c.manifest(), "masks." + cls, "class \"" + cls + "\" has no pixel in any training frame");
  }
  // Calibration frames: one image size (rovio calibrate fits one camera).
  std::optional<cv::Size> size;
  const FrameFacts* first = nullptr;
  for (const FrameFacts& f : frames) {
    if (f.set != "calibration" || !f.size) continue;
    if (!size) {
      size = f.size;
      first = &f;
    } else if (*f.size != *size) {
      c.Problem(c.manifest(), f.path + ".image",
                "calibration image is " + std::to_string(f.size->width) + "x" + std::to_string(f.size->height) +
                    " but " + first->path + "'s is " + std::to_string(size->width) + "x" +
                    std::to_string(size->height) + ": calibration frames must be of one size");
    }
  }
}

std::string CountsText(const std::map<std::string, int>& counts) {
  std::string text;
  for (const auto& [name, n] : counts) text += (text.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return text;
}

std::string Metres(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", m);
  return text;
}

void SummariseSets(std::ostringstream& out, const std::vector<FrameFacts>& frames) {
  std::map<std::string, std::vector<const FrameFacts*>> by_set;
  for (const FrameFacts& f : frames) by_set[f.set.value_or("(no set)")].push_back(&f);
  for (const auto& [set, list] : by_set) {
    std::map<std::string, int> heads, splits, classes;
    for (const FrameFacts* f : list) {
      if (f->head) ++heads[*f->head];
      ++splits[f->split.value_or("none")];
      for (const auto& [cls, pixels] : f->mask_pixels) {
        if (pixels > 0 && cls != kIgnoreMask) ++classes[cls];
      }
    }
    out << "  " << set << ": " << list.size() << " frames";
    if (!heads.empty()) out << "; head " << CountsText(heads);
    out << "; split " << CountsText(splits);
    if (!classes.empty()) out << "; frames showing " << CountsText(classes);
    out << "\n";
  }
  std::map<std::string, int> sizes;
  for (const FrameFacts& f : frames) {
    if (f.size) ++sizes[std::to_string(f.size->width) + "x" + std::to_string(f.size->height)];
  }
  out << "  image sizes: " << (sizes.empty() ? "none readable" : CountsText(sizes)) << "\n";
}

void SummariseCoverage(std::ostringstream& out, const std::vector<FrameFacts>& frames) {
  const FloorFitOptions options;  // what rovio calibrate fits without a chessboard
  const int per_head = FloorHeadParameterCount(options) + 1;
  const int total = FloorParameterCount(options) + 1;
  out << "  calibration coverage (rovio calibrate needs, per head, " << per_head
      << " frames at 2 or more distances, and " << total << " frames in all):\n";
  int all = 0;
  for (const char* head : {"down", "up"}) {
    std::vector<double> d;
    for (const FrameFacts& f : frames) {
      if (f.set == "calibration" && f.head == head && f.distance_m) d.push_back(*f.distance_m);
    }
    all += static_cast<int>(d.size());
    std::sort(d.begin(), d.end());
    const size_t distinct = std::set<double>(d.begin(), d.end()).size();
    const bool enough = static_cast<int>(d.size()) >= per_head && distinct >= 2;
    out << "    " << head << ": " << d.size() << " frames, " << distinct << " distances";
    if (!d.empty()) out << " " << Metres(d.front()) << "-" << Metres(d.back()) << " m";
    out << (enough ? ": enough" : ": too few") << "\n";
  }
  out << "    both heads: " << all << " frames" << (all >= total ? ": enough" : ": too few") << "\n";
}

}  // namespace

std::string DatasetProblem::Line() const {
  return (file.empty() ? "" : file + ": ") + (field.empty() ? "" : field + ": ") + problem;
}

DatasetCheckResult CheckDataset(const std::string& dir, const std::function<void(const std::string&)>& progress) {
  Checker c(dir);
  DatasetCheckResult result;
  Json manifest;
  try {
    manifest = ReadJsonFile(c.manifest());
  } catch (const InputError& e) {
    result.problems.push_back({e.file(), e.field(), e.problem()});
    return result;
  }
  if (!manifest.is_object()) {
    result.problems.push_back({c.manifest(), "", "expected a JSON object"});
    return result;
  }
  Json top;
  const bool top_ok = CheckTopLevel(c, manifest, &top);
  std::vector<FrameFacts> frames;
  if (!manifest.contains("frames") || !manifest["frames"].is_array()) {
    c.Problem(c.manifest(), "frames", "missing, or not an array");
  } else {
    const Json& list = manifest["frames"];
    for (size_t i = 0; i < list.size(); ++i) {
      frames.push_back(CheckFrame(c, list[i], i));
      if (top_ok) CheckWithCoreReader(c, top, list[i], frames.back(), i);
      if (progress && ((i + 1) % 50 == 0 || i + 1 == list.size())) {
        progress("check: " + std::to_string(i + 1) + "/" + std::to_string(list.size()) + " frames");
      }
    }
  }
  CheckAcrossFrames(c, frames);
  std::ostringstream out;
  out << "dataset " << dir << ": " << frames.size() << " frames\n";
  SummariseSets(out, frames);
  SummariseCoverage(out, frames);
  result.problems = c.problems();
  result.summary = out.str();
  return result;
}

}  // namespace rovio
