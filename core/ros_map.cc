#include "core/ros_map.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_format.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kYamlKeys = {"image",           "resolution", "origin", "occupied_thresh",
                                         "free_thresh",     "negate",     "mode"};
constexpr int kMaxPgmSide = 100000;

// Shortest text that reads back to the same double.
std::string FormatNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// The line without a '#' comment (a '#' inside quotes is kept).
std::string StripComment(const std::string& line) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return line.substr(0, i);
    }
  }
  return line;
}

std::string Unquote(const std::string& value) {
  if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front()) {
    return value.substr(1, value.size() - 2);
  }
  return value;
}

std::optional<double> ParseDouble(const std::string& text) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // YAML allows a leading '+'; from_chars does not
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The flat "key: value" lines of a map_server YAML, each with its line number.
struct YamlEntry {
  std::string value;
  int line = 0;
};

class FlatYaml {
 public:
  FlatYaml(const std::string& text, std::string file) : file_(std::move(file)) {
    std::istringstream lines(text);
    std::string raw;
    int number = 0;
    while (std::getline(lines, raw)) {
      ++number;
      const std::string line = TrimSpace(StripComment(raw));
      if (line.empty() || line == "---" || line == "...") continue;
      const size_t colon = line.find(':');
      if (colon == std::string::npos || colon == 0) {
        throw InputError(file_, "line " + std::to_string(number), "expected \"key: value\", found \"" + line + "\"");
      }
      const std::string key = TrimSpace(line.substr(0, colon));
      if (!kYamlKeys.count(key)) {
        throw InputError(file_, key,
                         "unknown key (expected image|resolution|origin|occupied_thresh|free_thresh|negate|mode)");
      }
      const auto [it, inserted] = entries_.emplace(key, YamlEntry{TrimSpace(line.substr(colon + 1)), number});
      if (!inserted) {
        throw InputError(file_, key,
                         "given twice (lines " + std::to_string(it->second.line) + " and " + std::to_string(number) +
                             ")");
      }
    }
  }

  bool Has(const std::string& key) const { return entries_.count(key) != 0; }

  const std::string& Value(const std::string& key) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) throw InputError(file_, key, "missing");
    if (it->second.value.empty()) throw InputError(file_, key, "has no value");
    return it->second.value;
  }

  std::string String(const std::string& key) const { return Unquote(Value(key)); }

  double Number(const std::string& key, double min, double max) const {
    const std::string& text = Value(key);
    const std::optional<double> value = ParseDouble(text);
    if (!value) throw InputError(file_, key, "expected a finite number, found \"" + text + "\"");
    if (*value < min || *value > max) {
      throw InputError(file_, key,
                       "value " + text + " is outside [" + FormatNumber(min) + ", " + FormatNumber(max) + "]");
    }
    return *value;
  }

  std::vector<double> NumberList(const std::string& key, size_t count) const {
    const std::string& text = Value(key);
    if (text.size() < 2 || text.front() != '[' || text.back() != ']') {
      throw InputError(file_, key, "expected a list [" + std::to_string(count) + " numbers], found \"" + text + "\"");
    }
    std::vector<double> numbers;
    std::istringstream items(text.substr(1, text.size() - 2));
    std::string item;
    while (std::getline(items, item, ',')) {
      const std::optional<double> value = ParseDouble(TrimSpace(item));
      if (!value) throw InputError(file_, key, "expected finite numbers, found \"" + TrimSpace(item) + "\"");
      numbers.push_back(*value);
    }
    if (numbers.size() != count) {
      throw InputError(file_, key,
                       "expected " + std::to_string(count) + " numbers, found " + std::to_string(numbers.size()));
    }
    return numbers;
  }

  // map_server writes 0/1; YAML booleans are accepted too.
  bool Flag(const std::string& key) const {
    const std::string& text = Value(key);
    if (text == "0" || text == "false" || text == "False") return false;
    if (text == "1" || text == "true" || text == "True") return true;
    throw InputError(file_, key, "expected 0 or 1, found \"" + text + "\"");
  }

 private:
  std::string file_;
  std::map<std::string, YamlEntry> entries_;
};

// Reads the header of a binary PGM: "P5", width, height, maxval, separated by
// whitespace and '#' comments, then exactly one whitespace byte before the pixels.
class PgmHeaderReader {
 public:
  PgmHeaderReader(const std::string& bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}

  void ExpectMagic() {
    if (bytes_.size() < 2 || bytes_.compare(0, 2, "P5") != 0) {
      const std::string found = bytes_.substr(0, std::min<size_t>(2, bytes_.size()));
      throw InputError(file_, "magic", "expected \"P5\" (binary PGM), found \"" + found + "\"");
    }
    position_ = 2;
  }

  int Integer(const char* field, int min, int max) {
    SkipSpaceAndComments();
    const size_t start = position_;
    long value = 0;
    while (position_ < bytes_.size() && std::isdigit(static_cast<unsigned char>(bytes_[position_]))) {
      value = std::min<long>(value * 10 + (bytes_[position_] - '0'), 1L << 40);
      ++position_;
    }
    if (position_ == start) throw InputError(file_, field, "expected a decimal integer in the header");
    if (value < min || value > max) {
      throw InputError(file_, field,
                       "value " + std::to_string(value) + " is outside [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
    }
    return static_cast<int>(value);
  }

  // Offset of the first pixel byte.
  size_t PixelsStart() {
    if (position_ >= bytes_.size() || !std::isspace(static_cast<unsigned char>(bytes_[position_]))) {
      throw InputError(file_, "maxval", "expected one whitespace byte after the header");
    }
    return position_ + 1;
  }

 private:
  void SkipSpaceAndComments() {
    while (position_ < bytes_.size()) {
      const char c = bytes_[position_];
      if (c == '#') {
        while (position_ < bytes_.size() && bytes_[position_] != '\n') ++position_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++position_;
      } else {
        return;
      }
    }
  }

  const std::string& bytes_;
  std::string file_;
  size_t position_ = 0;
};

cv::Mat1b ReadPgm(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  PgmHeaderReader header(bytes, path);
  header.ExpectMagic();
  const int width = header.Integer("width", 1, kMaxPgmSide);
  const int height = header.Integer("height", 1, kMaxPgmSide);
  const int maxval = header.Integer("maxval", 1, 65535);
  if (maxval != 255) {
    throw InputError(path, "maxval", "value " + std::to_string(maxval) + " is not supported (expected 255: 8-bit maps)");
  }
  const size_t start = header.PixelsStart();
  const size_t expected = static_cast<size_t>(width) * height;
  const size_t found = bytes.size() - std::min(start, bytes.size());
  if (found != expected) {
    throw InputError(path, "pixels",
                     "size mismatch: the header says " + std::to_string(width) + " x " + std::to_string(height) +
                         " = " + std::to_string(expected) + " bytes, the file holds " + std::to_string(found));
  }
  cv::Mat1b pixels(height, width);
  std::copy(bytes.begin() + static_cast<std::ptrdiff_t>(start), bytes.end(), pixels.begin());
  return pixels;
}

uint8_t PixelOf(CellState state) {
  switch (state) {
    case CellState::kFree:
      return kRosFreePixel;
    case CellState::kOccupied:
      return kRosOccupiedPixel;
    case CellState::kUnknown:
      break;
  }
  return kRosUnknownPixel;
}

}  // namespace

void SaveRosMap(const std::string& yaml_path, const OccupancyGrid& grid) {
  const GridGeometry& g = grid.geometry();
  if (g.cols == 0 || g.rows == 0) throw InputError(yaml_path, "", "the map is empty (no cells)");
  const fs::path pgm_path = fs::path(yaml_path).replace_extension(".pgm");
  if (pgm_path == fs::path(yaml_path)) {
    throw InputError(yaml_path, "", "the YAML file must not be named .pgm (the image takes that name)");
  }

  // The image's top row is the grid's max-y row.
  const cv::Mat1b states = grid.States();
  std::string pgm = "P5\n# rovio occupancy grid\n" + std::to_string(g.cols) + " " + std::to_string(g.rows) + "\n255\n";
  pgm.reserve(pgm.size() + static_cast<size_t>(g.cols) * g.rows);
  for (int r = 0; r < g.rows; ++r) {
    const int row = g.rows - 1 - r;
    for (int col = 0; col < g.cols; ++col) pgm.push_back(static_cast<char>(PixelOf(CellState(states(row, col)))));
  }

  std::ostringstream yaml;
  yaml << "image: " << pgm_path.filename().string() << "\n"
       << "mode: trinary\n"
       << "resolution: " << FormatNumber(g.cell_m) << "\n"
       << "origin: [" << FormatNumber(g.origin_x_m) << ", " << FormatNumber(g.origin_y_m) << ", 0]\n"
       << "negate: 0\n"
       << "occupied_thresh: " << FormatNumber(kRosOccupiedThresh) << "\n"
       << "free_thresh: " << FormatNumber(kRosFreeThresh) << "\n";

  WriteFileAtomic(pgm_path.string(), pgm);
  WriteFileAtomic(yaml_path, yaml.str());
}

RosMap LoadRosMap(const std::string& yaml_path) {
  const FlatYaml yaml(ReadFileBytes(yaml_path), yaml_path);
  RosMap map;
  map.yaml_path = yaml_path;
  map.image = yaml.String("image");
  if (map.image.empty()) throw InputError(yaml_path, "image", "must not be empty");
  map.resolution_m = yaml.Number("resolution", 0.0, 1e6);
  if (map.resolution_m <= 0.0) throw InputError(yaml_path, "resolution", "must be positive");
  const std::vector<double> origin = yaml.NumberList("origin", 3);
  map.origin_x_m = origin[0];
  map.origin_y_m = origin[1];
  map.origin_yaw_rad = origin[2];
  map.occupied_thresh = yaml.Number("occupied_thresh", 0.0, 1.0);
  map.free_thresh = yaml.Number("free_thresh", 0.0, 1.0);
  if (map.free_thresh > map.occupied_thresh) {
    throw InputError(yaml_path, "free_thresh",
                     "value " + FormatNumber(map.free_thresh) + " is above occupied_thresh " +
                         FormatNumber(map.occupied_thresh));
  }
  map.negate = yaml.Flag("negate");
  if (yaml.Has("mode") && yaml.String("mode") != "trinary") {
    throw InputError(yaml_path, "mode", "unsupported value \"" + yaml.String("mode") + "\" (expected trinary)");
  }

  const fs::path image(map.image);
  map.image_path = image.is_absolute() ? image.string() : (fs::path(yaml_path).parent_path() / image).string();
  if (!fs::is_regular_file(map.image_path)) {
    throw InputError(yaml_path, "image", "file not found: " + map.image_path);
  }
  map.pixels = ReadPgm(map.image_path);
  return map;
}

cv::Mat1b RosMapStates(const RosMap& map) {
  cv::Mat1b states(map.pixels.rows, map.pixels.cols);
  for (int r = 0; r < map.pixels.rows; ++r) {
    const int row = map.pixels.rows - 1 - r;
    for (int col = 0; col < map.pixels.cols; ++col) {
      const int value = map.negate ? 255 - map.pixels(r, col) : map.pixels(r, col);
      const double occupancy = (255 - value) / 255.0;
      CellState state = CellState::kUnknown;
      if (occupancy > map.occupied_thresh) {
        state = CellState::kOccupied;
      } else if (occupancy < map.free_thresh) {
        state = CellState::kFree;
      }
      states(row, col) = static_cast<uint8_t>(state);
    }
  }
  return states;
}

OccupancyGrid RosMapToGrid(const RosMap& map, const OccupancyGridOptions& options) {
  if (map.origin_yaw_rad != 0.0) {
    throw InputError(map.yaml_path, "origin",
                     "yaw " + FormatNumber(map.origin_yaw_rad) + " is not supported (the grid is axis-aligned)");
  }
  const GridGeometry geometry{map.origin_x_m, map.origin_y_m, map.resolution_m, map.pixels.cols, map.pixels.rows};
  return OccupancyGrid::FromStates(geometry, RosMapStates(map), options);
}

}  // namespace rovio
