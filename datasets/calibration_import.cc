#include "datasets/calibration_import.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/delimited_rows.h"
#include "core/error.h"
#include "core/input_limits.h"
#include "datasets/dataset_output.h"
#include "datasets/photo_io.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

constexpr const char* kNumber = "([0-9]+(?:\\.[0-9]+)?)";

// Metres per unit of each distance field.
const std::map<std::string, double>& DistanceUnits() {
  static const std::map<std::string, double> units = {{"distance_m", 1.0},
                                                      {"distance_cm", 0.01},
                                                      {"distance_mm", 0.001},
                                                      {"distance_in", 0.0254},
                                                      {"distance_ft", 0.3048}};
  return units;
}

std::string EscapeRegex(char c) {
  static const std::string special = ".^$|()[]{}*+?\\";
  return special.find(c) != std::string::npos ? std::string("\\") + c : std::string(1, c);
}

std::string FieldRegex(const std::string& field) {
  if (field == "head") return "(down|up)";
  if (DistanceUnits().count(field)) return kNumber;
  return "([^/]+?)";  // obstacle, placement
}

void CheckDistance(double metres, const std::string& file, const std::string& field) {
  if (!(metres > 0.0 && metres < 100.0)) {
    throw InputError(file, field, "distance " + std::to_string(metres) + " m is outside (0, 100) m");
  }
}

}  // namespace

NamePattern::NamePattern(const std::string& pattern) : text_(pattern) {
  if (pattern.find('/') != std::string::npos) {
    throw InputError("", "--from-names", "the pattern matches file names, not folders: \"" + pattern + "\"");
  }
  std::string regex;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '*') {
      regex += ".*?";
    } else if (pattern[i] == '{') {
      const size_t close = pattern.find('}', i);
      if (close == std::string::npos) throw InputError("", "--from-names", "unclosed \"{\" in \"" + pattern + "\"");
      const std::string field = pattern.substr(i + 1, close - i - 1);
      if (field != "head" && field != "obstacle" && field != "placement" && !DistanceUnits().count(field)) {
        throw InputError("", "--from-names",
                         "unknown field {" + field +
                             "} (expected {head}, {distance_m}, {distance_cm}, {distance_mm}, "
                             "{distance_in}, {distance_ft}, {obstacle}, {placement})");
      }
      if (std::find(fields_.begin(), fields_.end(), field) != fields_.end()) {
        throw InputError("", "--from-names", "{" + field + "} appears twice in \"" + pattern + "\"");
      }
      fields_.push_back(field);
      regex += FieldRegex(field);
      i = close;
    } else {
      regex += EscapeRegex(pattern[i]);
    }
  }
  const bool has_head = std::find(fields_.begin(), fields_.end(), "head") != fields_.end();
  const int distances = static_cast<int>(
      std::count_if(fields_.begin(), fields_.end(), [](const std::string& f) { return DistanceUnits().count(f); }));
  if (!has_head || distances != 1) {
    throw InputError("", "--from-names",
                     "the pattern needs {head} and one distance field ({distance_cm}, ...): \"" + pattern + "\"");
  }
  const std::string tail = pattern.substr(pattern.rfind('}') + 1);
  has_extension_ = tail.find('.') != std::string::npos;
  regex_ = std::regex(regex, std::regex::icase | std::regex::ECMAScript);
}

CalibrationLabel NamePattern::Match(const std::string& path) const {
  const fs::path file(path);
  const std::string name = has_extension_ ? file.filename().string() : file.stem().string();
  std::smatch match;
  if (!std::regex_match(name, match, regex_)) {
    throw InputError(path, "--from-names", "the file name does not match the pattern \"" + text_ + "\"");
  }
  CalibrationLabel label;
  label.image = path;
  for (size_t i = 0; i < fields_.size(); ++i) {
    const std::string value = match[i + 1].str();
    const std::string& field = fields_[i];
    if (field == "head") {
      std::string lower = value;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
      label.head = ParseHead(lower, path, "{head}");
    } else if (field == "obstacle") {
      label.obstacle = value;
    } else if (field == "placement") {
      label.placement = value;
    } else {
      label.distance_m = std::stod(value) * DistanceUnits().at(field);
      CheckDistance(label.distance_m, path, "{" + field + "}");
    }
  }
  return label;
}

std::vector<CalibrationLabel> ReadCalibrationTable(const std::string& path) {
  CheckFileSizeLimit(path, kMaxTableBytes, "a table");  // before reading it (core/input_limits.h)
  const std::vector<DelimitedRow> rows = NamingFile(path, [&] { return SplitDelimitedRows(ReadFileBytes(path)); });
  std::vector<std::string> columns = {"image", "head", "distance_m", "obstacle"};
  size_t first = 0;
  if (!rows.empty() && rows.front().fields.front() == "image") {
    columns = rows.front().fields;
    const std::set<std::string> known = {"image", "head", "distance_m", "obstacle", "placement"};
    for (const std::string& c : columns) {
      if (!known.count(c))
        throw InputError(path, LineField(rows.front().line),
                         "unknown column \"" + c + "\" (expected image,head,distance_m[,obstacle][,placement])");
    }
    for (const char* needed : {"image", "head", "distance_m"}) {
      if (std::find(columns.begin(), columns.end(), needed) == columns.end()) {
        throw InputError(path, LineField(rows.front().line),
                         std::string("the header has no \"") + needed + "\" column");
      }
    }
    first = 1;
  }
  const fs::path folder = fs::path(path).parent_path();
  std::vector<CalibrationLabel> labels;
  for (size_t r = first; r < rows.size(); ++r) {
    const DelimitedRow& row = rows[r];
    size_t minimum = 3;  // image, head, distance_m; later columns may be left out
    if (first == 1) {
      minimum = 0;
      for (size_t c = 0; c < columns.size(); ++c) {
        if (columns[c] == "image" || columns[c] == "head" || columns[c] == "distance_m") minimum = c + 1;
      }
    }
    if (row.fields.size() < minimum || row.fields.size() > columns.size()) {
      throw InputError(path, LineField(row.line),
                       std::to_string(row.fields.size()) + " fields, expected " + std::to_string(minimum) + " to " +
                           std::to_string(columns.size()) + " (image,head,distance_m[,obstacle])");
    }
    CalibrationLabel label;
    for (size_t c = 0; c < row.fields.size(); ++c) {
      const std::string& value = row.fields[c];
      const std::string& column = columns[c];
      if (column == "image") {
        if (value.empty()) throw InputError(path, LineField(row.line, "image"), "empty field");
        label.image = fs::path(value).is_absolute() ? value : (folder / value).string();
      } else if (column == "head") {
        label.head = ParseHead(value, path, LineField(row.line, "head"));
      } else if (column == "distance_m") {
        label.distance_m = ParseNumberField(value, path, row.line, "distance_m");
        CheckDistance(label.distance_m, path, LineField(row.line, "distance_m"));
      } else if (!value.empty()) {
        (column == "obstacle" ? label.obstacle : label.placement) = value;
      }
    }
    labels.push_back(std::move(label));
  }
  if (labels.empty()) throw InputError(path, "", "no rows (expected image,head,distance_m[,obstacle])");
  return labels;
}

namespace {

// The table's rows for the images given (matched by file name), or all of them.
std::vector<CalibrationLabel> TableLabels(const CalibrationImportOptions& options) {
  std::vector<CalibrationLabel> rows = ReadCalibrationTable(options.table);
  if (options.images.empty()) return rows;
  std::map<std::string, const CalibrationLabel*> by_name;
  for (const CalibrationLabel& row : rows) by_name[fs::path(row.image).filename().string()] = &row;
  std::vector<CalibrationLabel> labels;
  for (const std::string& image : options.images) {
    const auto it = by_name.find(fs::path(image).filename().string());
    if (it == by_name.end()) throw InputError(options.table, "image", "no row for " + image);
    labels.push_back(*it->second);
    labels.back().image = image;
  }
  return labels;
}

std::string FormatDistance(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", metres);
  return text;
}

// One step per placement, each holding at most one frame per head.
std::vector<int> AssignSteps(const std::vector<CalibrationLabel>& labels) {
  std::map<std::string, std::vector<int>> steps_of_key;
  std::map<int, std::set<Head>> heads_of_step;
  std::vector<int> steps;
  int next = 0;
  for (const CalibrationLabel& l : labels) {
    const std::string key =
        l.placement ? "p:" + *l.placement : l.obstacle.value_or("") + "@" + FormatDistance(l.distance_m);
    int step = -1;
    for (int s : steps_of_key[key]) {
      if (!heads_of_step[s].count(l.head)) step = s;
    }
    if (step < 0) {
      step = next++;
      steps_of_key[key].push_back(step);
    }
    heads_of_step[step].insert(l.head);
    steps.push_back(step);
  }
  return steps;
}

}  // namespace

CalibrationImportSummary ImportCalibration(const CalibrationImportOptions& options) {
  if (options.from_names.empty() == options.table.empty()) {
    throw InputError("", "--from-names", "give exactly one of --from-names PATTERN and --table CSV");
  }
  std::vector<CalibrationLabel> labels;
  if (!options.from_names.empty()) {
    if (options.images.empty()) throw InputError("", "IMAGES", "no image given");
    const NamePattern pattern(options.from_names);
    for (const std::string& image : options.images) labels.push_back(pattern.Match(image));
  } else {
    labels = TableLabels(options);
  }
  std::stable_sort(labels.begin(), labels.end(), [](const CalibrationLabel& a, const CalibrationLabel& b) {
    return a.distance_m != b.distance_m ? a.distance_m < b.distance_m : a.head < b.head;
  });
  const std::vector<int> steps = AssignSteps(labels);

  StagedFolder out(options.out, options.force);
  Dataset dataset;
  dataset.dir = out.dir();
  dataset.name = fs::path(options.out).lexically_normal().filename().string();
  if (dataset.name.empty()) dataset.name = "imported";
  CalibrationImportSummary summary;
  std::map<std::string, std::string> ids;
  cv::Size size;
  std::string first_image;
  for (size_t i = 0; i < labels.size(); ++i) {
    const CalibrationLabel& l = labels[i];
    const std::string id = SafeFileName(fs::path(l.image).stem().string());
    const auto [it, fresh] = ids.emplace(id, l.image);
    if (!fresh) throw InputError(l.image, "", "two images are named \"" + id + "\" (also " + it->second + ")");
    const Photo photo = ReadPhoto(l.image);
    if (!photo.note.empty() && options.warn) options.warn("note: " + l.image + ": " + photo.note);
    if (first_image.empty()) {
      size = photo.bgr.size();
      first_image = l.image;
    } else if (photo.bgr.size() != size) {
      throw InputError(l.image, "",
                       "image is " + std::to_string(photo.bgr.cols) + "x" + std::to_string(photo.bgr.rows) + " but " +
                           first_image + " is " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                           ": calibration frames must be of one size");
    }
    Frame frame;
    frame.id = id;
    frame.set = "calibration";
    frame.image = StorePhoto(l.image, photo, out.dir(), "images/" + id);
    frame.head = l.head;
    frame.distance_m = l.distance_m;
    frame.obstacle = l.obstacle;
    frame.step = steps[i];
    dataset.frames.push_back(std::move(frame));
    summary.distances_per_head[HeadName(l.head)].push_back(l.distance_m);
    if (options.progress && ((i + 1) % 10 == 0 || i + 1 == labels.size())) {
      options.progress("import-calibration: " + std::to_string(i + 1) + "/" + std::to_string(labels.size()) +
                       " images");
    }
  }
  SaveManifest(dataset);
  out.Publish();
  summary.frames = static_cast<int>(dataset.frames.size());
  summary.placements = steps.empty() ? 0 : *std::max_element(steps.begin(), steps.end()) + 1;
  return summary;
}

}  // namespace rovio
