#include "tests/fuzz/fuzz_targets.h"

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/core.hpp>

#include "calib/points_csv.h"
#include "core/color_table.h"
#include "core/dataset.h"
#include "core/delimited_rows.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "core/ros_map.h"
#include "datasets/calibration_import.h"
#include "datasets/coco_import.h"
#include "datasets/coco_rle.h"
#include "datasets/label_regions.h"
#include "datasets/labelme_import.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "robot/rovio_report.h"
// After Eigen (robot/sim_rovio.h includes it): httplib's resolv.h defines `_res`.
#include "robot/sim_rovio.h"

namespace rovio::fuzz {
namespace {

namespace fs = std::filesystem;

std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// Writes the input to DIR/name (truncating: one fixed file per target and process).
std::string WriteInput(const std::string& name, const std::string& bytes) {
  const std::string path = FuzzScratchDir() + "/" + name;
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// Runs `body`; InputError is the expected way to refuse an input.
template <typename F>
void ExpectValueOrInputError(F&& body) {
  try {
    body();
  } catch (const InputError&) {
  }
}

// The reply parsers' documented error (robot/rovio_report.h).
template <typename F>
void ExpectValueOrReplyFormatError(F&& body) {
  try {
    body();
  } catch (const ReplyFormatError&) {
  }
}

// A valid parameter file whose sections the section targets replace.
const RobotParams& BaseParams() {
  static const RobotParams params = LoadRobot("rovio-a");
  return params;
}

// The JSON text as a parameter file section, as LoadRobotParams would keep it.
RobotParams ParamsWithSection(const std::string& key, const std::string& text, const std::string& file) {
  RobotParams params = BaseParams();
  params.sections[key] = ParseJsonText(text, file);
  return params;
}

// Standard CRC-32 (the colour table's, core/color_table.cc), as 8 hex digits.
std::string Crc32Hex(const std::vector<uint8_t>& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
  }
  char text[9];
  std::snprintf(text, sizeof text, "%08x", crc ^ 0xFFFFFFFFu);
  return text;
}

// The polygons rasterised as the colour import does (datasets/color_import.cc),
// on the labels' own image size when small, else on a 64 x 48 image.
void Rasterise(const ImageLabels& labels) {
  const bool small = labels.width > 0 && labels.height > 0 && labels.width <= 512 && labels.height <= 512;
  const cv::Size size = small ? cv::Size(labels.width, labels.height) : cv::Size(64, 48);
  for (const LabelledPolygon& p : labels.polygons) {
    cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
    FillPolygonByCentres(mask, p.points);
  }
}

// A fixed dataset folder whose files the manifest may name: those of
// docs/dataset.md's example and of the seed corpus.
const std::string& DatasetDir() {
  static const std::string dir = [] {
    const std::string d = FuzzScratchDir() + "/dataset";
    for (const char* name : {"robot_truth.params.json", "images/cal_down_1.2.png", "images/cal_up_0.8.png",
                             "images/s0_0_down.png", "images/s0_1_down.png", "images/s1_0_down.png",
                             "images/s1_0_fwd.png", "images/colors_1.png", "masks/colors_1.cone.png",
                             "masks/colors_1.tag.png", "images/board_1.png", "truth/s0-0-down.columns.json", "a.png",
                             "b.png"}) {
      const fs::path path = fs::path(d) / name;
      fs::create_directories(path.parent_path());
      std::ofstream(path, std::ios::binary) << "x";
    }
    fs::create_directories(fs::path(d) / "folder.png");  // a name that is not a regular file
    return d;
  }();
  return dir;
}

// A valid 4 x 3 binary PGM.
std::string SmallPgm() {
  std::string pgm = "P5\n4 3\n255\n";
  for (int i = 0; i < 12; ++i) pgm.push_back(static_cast<char>(i % 3 == 0 ? 0 : 254));
  return pgm;
}

// The simulator behind requests: built once (the world's textures take a while), on
// the smallest built-in world, at the smallest resolution.
SimRovio& Simulator() {
  static SimRovio* sim = [] {
    SimRovioOptions options;
    options.world = "range";
    options.resolution = 0;
    return new SimRovio(options);  // leaked on purpose: lives as long as the process
  }();
  return *sim;
}

}  // namespace

const std::string& FuzzScratchDir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/rovio-fuzz-" + std::to_string(::getpid());
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Parameter files: the file, then the sections the commands load from it.
void FuzzOne_robot_params(const uint8_t* data, size_t size) {
  const std::string path = WriteInput("robot.params.json", Text(data, size));
  ExpectValueOrInputError([&] {
    const RobotParams params = LoadRobotParams(path);
    ExpectValueOrInputError([&] { ColumnRanger ranger(params, LoadRangingSection(params, path)); });
    ExpectValueOrInputError([&] { LoadColorsSection(params, path); });
  });
}

// The "ranging" section (JSON text) in a valid parameter file, loaded as rovio-mapper does.
void FuzzOne_ranging_section(const uint8_t* data, size_t size) {
  const std::string file = "ranging.params.json";
  ExpectValueOrInputError([&] {
    const RobotParams params = ParamsWithSection("ranging", Text(data, size), file);
    ColumnRanger ranger(params, LoadRangingSection(params, file));
  });
}

// The "colors" section (JSON text) in a valid parameter file, loaded as rovio classify
// does. A "crc32" of "auto" is replaced with the CRC of the decoded cells (when they
// decode) so that inputs get past the checksum to the targets.
void FuzzOne_colors_section(const uint8_t* data, size_t size) {
  const std::string file = "colors.params.json";
  ExpectValueOrInputError([&] {
    RobotParams params = ParamsWithSection("colors", Text(data, size), file);
    Json& colors = params.sections["colors"];
    if (colors.is_object() && colors.contains("table") && colors["table"].is_object()) {
      Json& table = colors["table"];
      if (table.value("crc32", Json()).is_string() && table["crc32"] == "auto" && table.value("data", Json()).is_string() &&
          colors.value("bits_per_channel", Json()).is_number_integer()) {
        const int bits = colors["bits_per_channel"].get<int>();
        if (bits >= kMinTableBits && bits <= kMaxTableBits) {
          ExpectValueOrInputError([&] {
            table["crc32"] = Crc32Hex(DecodeTableLabels(table["data"].get<std::string>(), bits, 254, file, "data"));
          });
        }
      }
    }
    LoadColorsSection(params, file);
  });
}

// A dataset manifest in a folder holding the files it may name.
void FuzzOne_dataset(const uint8_t* data, size_t size) {
  const std::string dir = DatasetDir();
  WriteInput("dataset/manifest.json", Text(data, size));
  ExpectValueOrInputError([&] { LoadDataset(dir); });
}

void FuzzOne_column_truth(const uint8_t* data, size_t size) {
  const std::string path = WriteInput("s0-0-down.columns.json", Text(data, size));
  ExpectValueOrInputError([&] { LoadColumnTruth(path); });
}

void FuzzOne_scene(const uint8_t* data, size_t size) {
  const std::string path = WriteInput("world.scene.json", Text(data, size));
  ExpectValueOrInputError([&] { LoadScene(path); });
}

// Hand-recorded calibration points (rovio calibrate --points), the in-memory reader.
void FuzzOne_points_csv(const uint8_t* data, size_t size) {
  ExpectValueOrInputError([&] { ParsePointsCsv(Text(data, size), "points.csv"); });
}

// fit-curve's x,y table: core/delimited_rows as apps/fit_curve_command.cc's ReadXyCsv
// (file-local there) uses it: rows, an optional "x,y" header, two numbers per row.
void FuzzOne_xy_csv(const uint8_t* data, size_t size) {
  const std::string file = "points.xy.csv";
  ExpectValueOrInputError([&] {
    const std::vector<DelimitedRow> rows = SplitDelimitedRows(Text(data, size));
    size_t first = 0;
    if (!rows.empty() && !IsNumberField(rows.front().fields.front())) {
      if (rows.front().fields != std::vector<std::string>{"x", "y"}) {
        throw InputError(file, LineField(rows.front().line), "header \"" + JoinFields(rows.front()) + "\"");
      }
      first = 1;
    }
    for (size_t i = first; i < rows.size(); ++i) {
      const DelimitedRow& row = rows[i];
      if (row.fields.size() != 2) throw InputError(file, LineField(row.line), "expected two values");
      ParseNumberField(row.fields[0], file, row.line, "x");
      ParseNumberField(row.fields[1], file, row.line, "y");
    }
  });
}

// rovio dataset import-calibration --table CSV.
void FuzzOne_calibration_table(const uint8_t* data, size_t size) {
  const std::string path = WriteInput("calibration.csv", Text(data, size));
  ExpectValueOrInputError([&] { ReadCalibrationTable(path); });
}

// A LabelMe file as rovio dataset import-colors reads it, then rasterised.
void FuzzOne_labelme(const uint8_t* data, size_t size) {
  const std::string file = "image.json";
  ExpectValueOrInputError([&] {
    const Json json = ParseJsonText(Text(data, size), file);
    if (!IsLabelmeJson(json)) return;  // the import refuses it as neither LabelMe nor COCO
    std::map<std::string, int> skipped;
    Rasterise(ParseLabelme(json, file, &skipped));
  });
}

// A COCO file (polygons and RLE) as rovio dataset import-colors reads it, then rasterised.
void FuzzOne_coco(const uint8_t* data, size_t size) {
  const std::string file = "instances.json";
  ExpectValueOrInputError([&] {
    const Json json = ParseJsonText(Text(data, size), file);
    if (!IsCocoJson(json)) return;
    for (const ImageLabels& labels : ParseCoco(json, file)) Rasterise(labels);
  });
}

// A compressed COCO RLE string: the first two bytes give the mask's height and
// width (1..64 each), the rest is the string.
void FuzzOne_coco_rle(const uint8_t* data, size_t size) {
  if (size < 2) return;
  const int height = 1 + data[0] % 64, width = 1 + data[1] % 64;
  const std::string text = Text(data + 2, size - 2);
  ExpectValueOrInputError([&] {
    RleToMask(DecodeRleString(text, "instances.json", "counts"), height, width, "instances.json", "counts");
  });
}

// GetReport's reply (robot/rovio_client.cc calls it on every body).
void FuzzOne_rovio_report(const uint8_t* data, size_t size) {
  ExpectValueOrReplyFormatError([&] { ParseRovioReport(Text(data, size)); });
}

void FuzzOne_nav_response(const uint8_t* data, size_t size) {
  ExpectValueOrReplyFormatError([&] { ParseNavResponse(Text(data, size)); });
}

// A ROS map: the YAML, then optionally a line "#pgm" and the PGM's bytes (a valid
// 4 x 3 PGM otherwise), as map.yaml and map.pgm (rovio-mapper plan --map).
void FuzzOne_ros_map(const uint8_t* data, size_t size) {
  const std::string input = Text(data, size);
  const std::string separator = "\n#pgm\n";
  const size_t at = input.find(separator);
  WriteInput("map/map.pgm", at == std::string::npos ? SmallPgm() : input.substr(at + separator.size()));
  const std::string yaml = WriteInput("map/map.yaml", input.substr(0, at));
  ExpectValueOrInputError([&] {
    const RosMap map = LoadRosMap(yaml);
    ExpectValueOrInputError([&] { RosMapToGrid(map); });
  });
}

// The simulated Rovio's request handling without sockets (SimRovio::Respond): one
// request per line, "METHOD TARGET[ BODY]" (TARGET = path?query, BODY a form body),
// at most 8 per input, against one simulator that lives across inputs. Replies are
// values whatever the request; nothing may throw.
void FuzzOne_sim_rovio(const uint8_t* data, size_t size) {
  SimRovio& sim = Simulator();
  const std::string input = Text(data, size);
  size_t start = 0;
  for (int n = 0; n < 8 && start < input.size(); ++n) {
    size_t end = input.find('\n', start);
    if (end == std::string::npos) end = input.size();
    const std::string line = input.substr(start, end - start);
    start = end + 1;
    const size_t space = line.find(' ');
    if (space == std::string::npos) continue;
    const size_t second = line.find(' ', space + 1);
    const std::string method = line.substr(0, space);
    const std::string target = line.substr(space + 1, second == std::string::npos ? std::string::npos : second - space - 1);
    const std::string body = second == std::string::npos ? "" : line.substr(second + 1);
    sim.Respond(method, target, body);
  }
}

const std::vector<FuzzTarget>& FuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"nav_response", FuzzOne_nav_response, "robot/rovio_report ParseNavResponse"},
      {"rovio_report", FuzzOne_rovio_report, "robot/rovio_report ParseRovioReport"},
      {"points_csv", FuzzOne_points_csv, "calib/points_csv ParsePointsCsv"},
      {"xy_csv", FuzzOne_xy_csv, "core/delimited_rows SplitDelimitedRows, IsNumberField, ParseNumberField"},
      {"calibration_table", FuzzOne_calibration_table, "datasets/calibration_import ReadCalibrationTable"},
      {"coco_rle", FuzzOne_coco_rle, "datasets/coco_rle DecodeRleString, RleToMask"},
      {"ros_map", FuzzOne_ros_map, "core/ros_map LoadRosMap, RosMapToGrid"},
      {"column_truth", FuzzOne_column_truth, "core/dataset LoadColumnTruth"},
      {"labelme", FuzzOne_labelme, "datasets/labelme_import ParseLabelme, FillPolygonByCentres"},
      {"coco", FuzzOne_coco, "datasets/coco_import ParseCoco (coco_rle), FillPolygonByCentres"},
      {"robot_params", FuzzOne_robot_params,
       "core/robot_params LoadRobotParams, LoadRangingSection + ColumnRanger, LoadColorsSection"},
      {"ranging_section", FuzzOne_ranging_section, "core/ranging LoadRangingSection + ColumnRanger"},
      {"colors_section", FuzzOne_colors_section, "core/color_table LoadColorsSection (DecodeTableLabels)"},
      {"dataset", FuzzOne_dataset, "core/dataset LoadDataset"},
      {"scene", FuzzOne_scene, "datasets/scene LoadScene"},
      {"sim_rovio", FuzzOne_sim_rovio, "robot/sim_rovio SimRovio::Respond"},
  };
  return targets;
}

const FuzzTarget* FindFuzzTarget(const std::string& name) {
  for (const FuzzTarget& t : FuzzTargets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace rovio::fuzz
