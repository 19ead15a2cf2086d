#include "core/dataset.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

namespace rovio {
namespace {

namespace fs = std::filesystem;

// A small valid manifest using every field, written by hand.
const char* kManifest = R"({
  "format": "rovio-dataset",
  "version": 1,
  "name": "tiny",
  "truth_params": "robot_truth.params.json",
  "board": {"cols": 9, "rows": 6, "square_m": 0.025},
  "frames": [
    {"id": "cal-down-1.2", "image": "images/cal_down_1.2.png", "set": "calibration",
     "head": "down", "distance_m": 1.2, "obstacle": "board", "split": "train",
     "pose_truth": {"x_m": -1.2, "y_m": 0.0, "yaw_deg": 0.0}},
    {"id": "cal-up-0.8", "image": "images/cal_up_0.8.png", "set": "calibration",
     "head": "up", "distance_m": 0.8, "obstacle": "board", "split": "test"},
    {"id": "s0-0-down", "image": "images/s0_0_down.png", "set": "scan", "head": "down",
     "station": 0, "step": 0, "commanded_yaw_deg": 0.0,
     "pose_truth": {"x_m": 0.0, "y_m": 0.0, "yaw_deg": 0.0},
     "truth_columns": "truth/s0-0-down.columns.json"},
    {"id": "s0-1-down", "image": "images/s0_1_down.png", "set": "scan", "head": "down",
     "station": 0, "step": 1, "commanded_yaw_deg": 20.0},
    {"id": "s0-0-up", "image": "images/s0_0_up.png", "set": "scan", "head": "up",
     "station": 0, "step": 0, "commanded_yaw_deg": 0.0},
    {"id": "s1-0-down", "image": "images/s1_0_down.png", "set": "scan", "head": "down",
     "station": 1, "step": 0, "commanded_yaw_deg": 0.0,
     "commanded_move": {"forward_m": 0.8, "yaw_deg": -40.0},
     "pose_truth": {"x_m": 0.61, "y_m": -0.51, "yaw_deg": -20.5}},
    {"id": "colors-1", "image": "images/colors_1.png", "set": "colors",
     "masks": {"cone": "masks/colors_1.cone.png", "tag": "masks/colors_1.tag.png"}},
    {"id": "board-1", "image": "images/board_1.png", "set": "chessboard", "head": "down"}
  ],
  "scene_truth": {"obstacles": [{"kind": "box", "x_m": 1.5, "size_m": [0.3, 0.2, 0.25]}],
                  "landmarks": []},
  "generator": {"tool": "rovio_synth", "seed": 7}
})";

const char* kFiles[] = {"robot_truth.params.json",
                        "images/cal_down_1.2.png",
                        "images/cal_up_0.8.png",
                        "images/s0_0_down.png",
                        "images/s0_1_down.png",
                        "images/s0_0_up.png",
                        "images/s1_0_down.png",
                        "images/colors_1.png",
                        "images/board_1.png",
                        "masks/colors_1.cone.png",
                        "masks/colors_1.tag.png",
                        "truth/s0-0-down.columns.json"};

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("dataset_test_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
    for (const char* name : kFiles) {
      const fs::path path = fs::path(dir_) / name;
      fs::create_directories(path.parent_path());
      std::ofstream(path) << "x";  // only existence matters to the manifest reader
    }
    manifest_ = dir_ + "/manifest.json";
  }
  void TearDown() override { fs::remove_all(dir_); }

  void WriteManifest(const std::string& text) const { std::ofstream(manifest_) << text; }

  // Breaks the valid manifest with `edit`; loading must fail naming the manifest
  // and exactly `field`, with `problem_part` in the problem.
  void ExpectLoadError(const std::function<void(Json&)>& edit, const std::string& field,
                       const std::string& problem_part) const {
    Json json = Json::parse(kManifest);
    edit(json);
    WriteManifest(json.dump(2));
    const InputError e = ThrowsInputError([&] { LoadDataset(dir_); });
    EXPECT_EQ(e.file(), manifest_);
    EXPECT_EQ(e.field(), field);
    EXPECT_NE(e.problem().find(problem_part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(manifest_ + ": " + field + ": ", 0), 0u) << e.what();
  }

  std::vector<std::string> FolderEntries() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  std::string dir_;
  std::string manifest_;
};

TEST_F(DatasetTest, LoadsValidManifest) {
  WriteManifest(kManifest);
  const Dataset d = LoadDataset(dir_);
  EXPECT_EQ(d.dir, dir_);
  EXPECT_EQ(d.name, "tiny");
  ASSERT_TRUE(d.truth_params.has_value());
  EXPECT_EQ(*d.truth_params, "robot_truth.params.json");
  ASSERT_TRUE(d.board.has_value());
  EXPECT_EQ(d.board->cols, 9);
  EXPECT_EQ(d.board->rows, 6);
  EXPECT_EQ(d.board->square_m, 0.025);
  ASSERT_EQ(d.frames.size(), 8u);

  const Frame& cal = d.frames[0];
  EXPECT_EQ(cal.id, "cal-down-1.2");
  EXPECT_EQ(cal.image, "images/cal_down_1.2.png");
  EXPECT_EQ(cal.set, "calibration");
  EXPECT_EQ(cal.head, Head::kDown);
  EXPECT_EQ(cal.distance_m, 1.2);
  EXPECT_EQ(cal.obstacle, "board");
  EXPECT_EQ(cal.split, "train");
  ASSERT_TRUE(cal.pose_truth.has_value());
  EXPECT_EQ(cal.pose_truth->x_m, -1.2);
  EXPECT_FALSE(cal.station.has_value());
  EXPECT_FALSE(cal.truth_columns.has_value());
  EXPECT_EQ(d.frames[1].head, Head::kUp);
  EXPECT_EQ(d.frames[1].split, "test");
  EXPECT_FALSE(d.frames[1].pose_truth.has_value());

  const Frame& scan = d.frames[3];
  EXPECT_EQ(scan.station, 0);
  EXPECT_EQ(scan.step, 1);
  EXPECT_EQ(scan.commanded_yaw_deg, 20.0);
  EXPECT_FALSE(scan.commanded_move.has_value());
  EXPECT_FALSE(scan.distance_m.has_value());
  EXPECT_EQ(d.frames[2].truth_columns, "truth/s0-0-down.columns.json");

  const Frame& moved = d.frames[5];
  ASSERT_TRUE(moved.commanded_move.has_value());
  EXPECT_EQ(moved.commanded_move->forward_m, 0.8);
  EXPECT_EQ(moved.commanded_move->yaw_deg, -40.0);
  EXPECT_EQ(moved.pose_truth->y_m, -0.51);
  EXPECT_EQ(moved.pose_truth->yaw_deg, -20.5);

  const Frame& colors = d.frames[6];
  EXPECT_FALSE(colors.head.has_value());
  EXPECT_EQ(colors.masks, (std::map<std::string, std::string>{
                              {"cone", "masks/colors_1.cone.png"},
                              {"tag", "masks/colors_1.tag.png"}}));
  EXPECT_EQ(d.frames[7].set, "chessboard");

  EXPECT_EQ(d.scene_truth["obstacles"][0]["kind"], "box");
  EXPECT_EQ(d.generator, Json::parse(R"({"tool": "rovio_synth", "seed": 7})"));
}

TEST_F(DatasetTest, MinimalManifestHasNoOptionalParts) {
  WriteManifest(R"({"format": "rovio-dataset", "version": 1, "name": "real",
    "frames": [{"id": "c", "image": "images/colors_1.png", "set": "colors"}]})");
  const Dataset d = LoadDataset(dir_);
  EXPECT_FALSE(d.truth_params.has_value());
  EXPECT_FALSE(d.board.has_value());
  EXPECT_TRUE(d.scene_truth.is_null());
  EXPECT_TRUE(d.generator.is_null());
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_TRUE(d.frames[0].masks.empty());
  EXPECT_FALSE(d.frames[0].split.has_value());
  EXPECT_EQ(DatasetToJson(d), Json::parse(R"({"format": "rovio-dataset", "version": 1,
    "name": "real", "frames": [{"id": "c", "image": "images/colors_1.png", "set": "colors"}]})"));
}

TEST_F(DatasetTest, ToJsonReproducesTheManifestExactly) {
  WriteManifest(kManifest);
  EXPECT_EQ(DatasetToJson(LoadDataset(dir_)), Json::parse(kManifest));
}

TEST_F(DatasetTest, SaveManifestRoundTripAndNoTemporaryFile) {
  WriteManifest(kManifest);
  Dataset d = LoadDataset(dir_);
  d.name = "renamed";
  d.frames[3].commanded_yaw_deg = 1.0 / 3.0;
  SaveManifest(d);
  EXPECT_EQ(FolderEntries(), (std::vector<std::string>{"images", "manifest.json", "masks",
                                                       "robot_truth.params.json", "truth"}));
  Json expected = Json::parse(kManifest);
  expected["name"] = "renamed";
  expected["frames"][3]["commanded_yaw_deg"] = 1.0 / 3.0;
  EXPECT_EQ(ReadJsonFile(manifest_), expected);
  const Dataset again = LoadDataset(dir_);
  EXPECT_EQ(again.frames[3].commanded_yaw_deg, 1.0 / 3.0);
}

TEST_F(DatasetTest, FramesOfSetAndPaths) {
  WriteManifest(kManifest);
  const Dataset d = LoadDataset(dir_);
  const std::vector<const Frame*> scan = d.FramesOfSet("scan");
  ASSERT_EQ(scan.size(), 4u);
  EXPECT_EQ(scan[0]->id, "s0-0-down");
  EXPECT_EQ(scan[3]->id, "s1-0-down");
  EXPECT_EQ(d.FramesOfSet("calibration").size(), 2u);
  EXPECT_EQ(d.FramesOfSet("colors").size(), 1u);
  EXPECT_EQ(d.FramesOfSet("chessboard").size(), 1u);
  EXPECT_TRUE(d.FramesOfSet("nothing").empty());
  EXPECT_EQ(d.PathOf("images/a.png"), dir_ + "/images/a.png");
}

TEST_F(DatasetTest, MissingManifest) {
  const InputError e = ThrowsInputError([&] { LoadDataset(dir_); });
  EXPECT_EQ(e.file(), manifest_);
  EXPECT_NE(e.problem().find("cannot open file"), std::string::npos);
}

TEST_F(DatasetTest, MissingFiles) {
  fs::remove(fs::path(dir_) / "images/s0_1_down.png");
  ExpectLoadError([](Json&) {}, "frames[3].image",
                  "file not found: " + dir_ + "/images/s0_1_down.png");
  std::ofstream(fs::path(dir_) / "images/s0_1_down.png") << "x";
  ExpectLoadError([](Json& j) { j["frames"][6]["masks"]["cone"] = "masks/none.png"; },
                  "frames[6].masks.cone", "file not found: " + dir_ + "/masks/none.png");
  ExpectLoadError([](Json& j) { j["frames"][2]["truth_columns"] = "truth/x.json"; },
                  "frames[2].truth_columns", "file not found: " + dir_ + "/truth/x.json");
  ExpectLoadError([](Json& j) { j["truth_params"] = "robot.json"; }, "truth_params",
                  "file not found: " + dir_ + "/robot.json");
  ExpectLoadError([](Json& j) { j["frames"][0]["image"] = "images"; }, "frames[0].image",
                  "not a regular file");
}

TEST_F(DatasetTest, PathsMustStayInsideTheFolder) {
  const std::string absolute = dir_ + "/images/colors_1.png";  // exists, but absolute
  ExpectLoadError([&](Json& j) { j["frames"][1]["image"] = absolute; }, "frames[1].image",
                  "must be relative");
  ExpectLoadError([&](Json& j) { j["frames"][6]["masks"]["tag"] = absolute; },
                  "frames[6].masks.tag", "must be relative");
  ExpectLoadError([](Json& j) { j["frames"][1]["image"] = "images/../images/colors_1.png"; },
                  "frames[1].image", "must not contain \"..\"");
  ExpectLoadError([](Json& j) { j["truth_params"] = "../x.json"; }, "truth_params",
                  "must not contain \"..\"");
  ExpectLoadError([](Json& j) { j["frames"][1]["image"] = ""; }, "frames[1].image",
                  "must not be empty");
}

TEST_F(DatasetTest, FrameIds) {
  ExpectLoadError([](Json& j) { j["frames"][4]["id"] = "s0-0-down"; }, "frames[4].id",
                  "duplicate frame id \"s0-0-down\" (first used by frames[2])");
  ExpectLoadError([](Json& j) { j["frames"][0]["id"] = ""; }, "frames[0].id", "must not be empty");
  ExpectLoadError([](Json& j) { j["frames"][0].erase("id"); }, "frames[0].id", "missing");
}

TEST_F(DatasetTest, SetAndHead) {
  ExpectLoadError([](Json& j) { j["frames"][0]["set"] = "calib"; }, "frames[0].set",
                  "unknown value \"calib\" (expected calibration|chessboard|colors|forward|scan)");
  ExpectLoadError([](Json& j) { j["frames"][0].erase("set"); }, "frames[0].set", "missing");
  ExpectLoadError([](Json& j) { j["frames"][1].erase("head"); }, "frames[1].head",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][3].erase("head"); }, "frames[3].head",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][7]["head"] = "sideways"; }, "frames[7].head",
                  "unknown value \"sideways\"");
}

TEST_F(DatasetTest, CalibrationDistance) {
  ExpectLoadError([](Json& j) { j["frames"][0].erase("distance_m"); }, "frames[0].distance_m",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][1]["distance_m"] = 0.0; }, "frames[1].distance_m",
                  "outside (0, 100)");
  ExpectLoadError([](Json& j) { j["frames"][1]["distance_m"] = -0.5; }, "frames[1].distance_m",
                  "outside (0, 100)");
  ExpectLoadError([](Json& j) { j["frames"][1]["distance_m"] = 100.0; }, "frames[1].distance_m",
                  "outside (0, 100)");
  ExpectLoadError([](Json& j) { j["frames"][1]["distance_m"] = "1.2"; }, "frames[1].distance_m",
                  "expected a number");
}

TEST_F(DatasetTest, ScanStationAndStep) {
  ExpectLoadError([](Json& j) { j["frames"][2].erase("station"); }, "frames[2].station",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][3].erase("step"); }, "frames[3].step",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][3]["step"] = -1; }, "frames[3].step", "outside");
  ExpectLoadError([](Json& j) { j["frames"][5]["station"] = 1.5; }, "frames[5].station",
                  "expected an integer");
  // s0-1-down made into a second station 0 / step 0 / down shot.
  ExpectLoadError([](Json& j) { j["frames"][3]["step"] = 0; }, "frames[3]",
                  "scan station 0, step 0, head down already taken by frames[2]");
}

TEST_F(DatasetTest, SameStationStepWithOtherHeadIsFine) {
  // s0-0-down and s0-0-up share station 0 / step 0 in the valid manifest.
  WriteManifest(kManifest);
  EXPECT_NO_THROW(LoadDataset(dir_));
}

TEST_F(DatasetTest, OtherFrameFields) {
  ExpectLoadError([](Json& j) { j["frames"][0]["split"] = "validation"; }, "frames[0].split",
                  "unknown value \"validation\"");
  ExpectLoadError([](Json& j) { j["frames"][5]["commanded_move"].erase("forward_m"); },
                  "frames[5].commanded_move.forward_m", "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][5]["commanded_move"]["turn_deg"] = 1; },
                  "frames[5].commanded_move.turn_deg", "unknown field");
  ExpectLoadError([](Json& j) { j["frames"][5]["commanded_move"]["yaw_deg"] = "left"; },
                  "frames[5].commanded_move.yaw_deg", "expected a number");
  ExpectLoadError([](Json& j) { j["frames"][3]["commanded_yaw_deg"] = true; },
                  "frames[3].commanded_yaw_deg", "expected a number");
  ExpectLoadError([](Json& j) { j["frames"][2]["pose_truth"].erase("yaw_deg"); },
                  "frames[2].pose_truth.yaw_deg", "missing required field");
  ExpectLoadError([](Json& j) { j["frames"][6]["masks"]["cone"] = 3; }, "frames[6].masks.cone",
                  "expected a string");
  ExpectLoadError([](Json& j) { j["frames"][6]["masks"] = "masks/colors_1.cone.png"; },
                  "frames[6].masks", "expected an object");
  ExpectLoadError([](Json& j) { j["frames"][0]["obstacle"] = 1; }, "frames[0].obstacle",
                  "expected a string");
}

TEST_F(DatasetTest, NonFiniteValueInText) {
  std::string text = kManifest;
  text.replace(text.find("0.8, \"yaw_deg\""), 3, "1e999");
  WriteManifest(text);
  const InputError e = ThrowsInputError([&] { LoadDataset(dir_); });
  EXPECT_EQ(e.file(), manifest_);
  EXPECT_NE(e.problem().find("overflow"), std::string::npos) << e.what();
}

TEST_F(DatasetTest, UnknownKeys) {
  ExpectLoadError([](Json& j) { j["frames"][3]["stepp"] = 1; }, "frames[3].stepp",
                  "unknown field");
  ExpectLoadError([](Json& j) { j["robot"] = "x"; }, "robot", "unknown field");
  ExpectLoadError([](Json& j) { j["board"]["size"] = 9; }, "board.size", "unknown field");
  ExpectLoadError([](Json& j) { j["frames"][0]["pose_truth"]["z_m"] = 0; },
                  "frames[0].pose_truth.z_m", "unknown field");
}

TEST_F(DatasetTest, TopLevel) {
  ExpectLoadError([](Json& j) { j["format"] = "rovio-params"; }, "format",
                  "expected \"rovio-dataset\", found \"rovio-params\"");
  ExpectLoadError([](Json& j) { j["version"] = 2; }, "version", "unsupported version 2");
  ExpectLoadError([](Json& j) { j.erase("name"); }, "name", "missing required field");
  ExpectLoadError([](Json& j) { j.erase("frames"); }, "frames", "missing required field");
  ExpectLoadError([](Json& j) { j["frames"] = Json::object(); }, "frames", "expected an array");
  ExpectLoadError([](Json& j) { j["frames"][2] = "s0-0-down"; }, "frames[2]",
                  "expected an object");
  ExpectLoadError([](Json& j) { j["board"]["cols"] = 9.5; }, "board.cols", "expected an integer");
  ExpectLoadError([](Json& j) { j["board"]["square_m"] = 0.0; }, "board.square_m", "outside");
  ExpectLoadError([](Json& j) { j["scene_truth"] = Json::array(); }, "scene_truth",
                  "expected an object");
  ExpectLoadError([](Json& j) { j["generator"] = "synth"; }, "generator", "expected an object");
}

TEST_F(DatasetTest, FromJsonUsesGivenFileInErrors) {
  Json json = Json::parse(kManifest);
  json["frames"][0]["set"] = "x";
  const InputError e = ThrowsInputError([&] { DatasetFromJson(json, dir_, "given.json"); });
  EXPECT_EQ(e.file(), "given.json");
  EXPECT_EQ(e.field(), "frames[0].set");
}

// ---- Column truth ----

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(ColumnTruthTest, ToJsonWritesNullForMissingValues) {
  ColumnTruth truth;
  truth.frame = "s0-0-down";
  truth.row_px = {300.25, kNaN, 290.5};
  truth.range_m = {1.5, kNaN, 2.0};
  truth.bearing_deg = {24.0, 0.0, kNaN};
  truth.label = {"wall", "", "box"};
  const Json expected = Json::parse(R"({"format": "rovio-column-truth", "version": 1,
    "frame": "s0-0-down", "width": 3,
    "row_px": [300.25, null, 290.5], "range_m": [1.5, null, 2.0],
    "bearing_deg": [24.0, 0.0, null], "label": ["wall", null, "box"]})");
  const Json json = ColumnTruthToJson(truth);
  EXPECT_EQ(json, expected);
  EXPECT_EQ(json.dump().find("NaN"), std::string::npos);
}

TEST(ColumnTruthTest, ToJsonRejectsUnequalArrays) {
  ColumnTruth truth;
  truth.frame = "f";
  truth.row_px = {1, 2};
  truth.range_m = {1};
  truth.bearing_deg = {1, 2};
  truth.label = {"", ""};
  EXPECT_THROW(ColumnTruthToJson(truth), std::invalid_argument);
}

TEST(ColumnTruthTest, FromJsonReadsNullAsNaN) {
  const Json json = Json::parse(R"({"format": "rovio-column-truth", "version": 1,
    "frame": "f1", "width": 2, "row_px": [null, 100.5], "range_m": [null, 0.75],
    "bearing_deg": [null, -3], "label": [null, "cone"]})");
  const ColumnTruth t = ColumnTruthFromJson(json, "t.json");
  EXPECT_EQ(t.frame, "f1");
  ASSERT_EQ(t.row_px.size(), 2u);
  EXPECT_TRUE(std::isnan(t.row_px[0]));
  EXPECT_TRUE(std::isnan(t.range_m[0]));
  EXPECT_TRUE(std::isnan(t.bearing_deg[0]));
  EXPECT_EQ(t.row_px[1], 100.5);
  EXPECT_EQ(t.range_m[1], 0.75);
  EXPECT_EQ(t.bearing_deg[1], -3.0);
  EXPECT_EQ(t.label, (std::vector<std::string>{"", "cone"}));
}

TEST(ColumnTruthTest, FileRoundTrip) {
  ColumnTruth truth;
  truth.frame = "x";
  truth.row_px = {kNaN, 1.0 / 3.0, 479.999};
  truth.range_m = {kNaN, 0.1, 12.5};
  truth.bearing_deg = {kNaN, 25.125, -25.125};
  truth.label = {"", "wall", "floor_edge"};
  const std::string path = (fs::temp_directory_path() /
                            ("column_truth_test_" + std::to_string(getpid()) + ".json"))
                               .string();
  std::ofstream(path) << ColumnTruthToJson(truth).dump();
  const ColumnTruth back = LoadColumnTruth(path);
  fs::remove(path);
  EXPECT_EQ(back.frame, "x");
  EXPECT_EQ(back.label, truth.label);
  const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(back.row_px, truth.row_px));
  EXPECT_TRUE(same(back.range_m, truth.range_m));
  EXPECT_TRUE(same(back.bearing_deg, truth.bearing_deg));
}

TEST(ColumnTruthTest, Validation) {
  const Json valid = Json::parse(R"({"format": "rovio-column-truth", "version": 1,
    "frame": "f", "width": 3, "row_px": [1, 2, 3], "range_m": [1, 2, 3],
    "bearing_deg": [1, 2, 3], "label": ["a", "b", "c"]})");
  const auto expect_error = [&](const std::function<void(Json&)>& edit, const std::string& field,
                                const std::string& part) {
    Json json = valid;
    edit(json);
    const InputError e = ThrowsInputError([&] { ColumnTruthFromJson(json, "c.json"); });
    EXPECT_EQ(e.file(), "c.json");
    EXPECT_EQ(e.field(), field);
    EXPECT_NE(e.problem().find(part), std::string::npos) << e.what();
  };
  EXPECT_NO_THROW(ColumnTruthFromJson(valid, "c.json"));
  expect_error([](Json& j) { j["range_m"].erase(0); }, "range_m",
               "expected 3 values (width), found 2");
  expect_error([](Json& j) { j["label"].push_back("d"); }, "label",
               "expected 3 labels (width), found 4");
  expect_error([](Json& j) { j["width"] = 4; }, "row_px", "expected 4 values");
  expect_error([](Json& j) { j["width"] = 0; }, "width", "outside");
  expect_error([](Json& j) { j["row_px"][1] = "2"; }, "row_px[1]", "expected a number or null");
  expect_error([](Json& j) { j["label"][2] = 5; }, "label[2]", "expected a string or null");
  expect_error([](Json& j) { j["bearing_deg"] = 1; }, "bearing_deg", "expected an array");
  expect_error([](Json& j) { j["format"] = "rovio-columns"; }, "format", "rovio-column-truth");
  expect_error([](Json& j) { j["version"] = 3; }, "version", "unsupported version 3");
  expect_error([](Json& j) { j["extra"] = 1; }, "extra", "unknown field");
  expect_error([](Json& j) { j.erase("frame"); }, "frame", "missing required field");
  expect_error([](Json& j) { j["range_m"][0] = std::numeric_limits<double>::infinity(); },
               "range_m[0]", "must be finite or null");
}

TEST(ColumnTruthTest, MissingFile) {
  const InputError e = ThrowsInputError([] { LoadColumnTruth("/nonexistent/t.columns.json"); });
  EXPECT_EQ(e.file(), "/nonexistent/t.columns.json");
}

}  // namespace
}  // namespace rovio
