#include "core/robot_params.h"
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

// A complete, valid parameter file written by hand.
const char* kValidParams = R"({
  "format": "rovio-params",
  "version": 1,
  "robot": "rovio-7",
  "image": {"width": 640, "height": 480},
  "camera": {"fx": 702.5, "fy": 698.25, "cx": 321.0, "cy": 242.5,
             "distortion": [-0.28, 0.09, 0.001, -0.0005, 0.0]},
  "heads": {
    "down": {"height_m": 0.0889, "pitch_deg": 10.0, "forward_m": 0.05},
    "up": {"height_m": 0.30, "pitch_deg": -2.5, "forward_m": 0.04, "lateral_m": 0.01,
           "yaw_deg": 1.5, "roll_deg": -0.75}
  },
  "hfov_deg": 49.0,
  "ranging": {"curve": [1, 2, 3]},
  "notes": "hand made"
})";

class RobotParamsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("robot_params_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // Parses kValidParams, lets `edit` break it, writes it and expects LoadRobotParams
  // to fail naming the file and `field`, with `problem_part` in the message.
  void ExpectLoadError(const std::function<void(Json&)>& edit, const std::string& field,
                       const std::string& problem_part) const {
    Json json = Json::parse(kValidParams);
    edit(json);
    const std::string path = Write("broken.params.json", json.dump(2));
    ExpectTextError(path, field, problem_part);
  }

  void ExpectTextError(const std::string& path, const std::string& field,
                       const std::string& problem_part) const {
    const InputError e = ThrowsInputError([&] { LoadRobotParams(path); });
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), field);
    EXPECT_NE(e.problem().find(problem_part), std::string::npos) << e.what();
    const std::string prefix = field.empty() ? path + ": " : path + ": " + field + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }

  fs::path dir_;
};

TEST_F(RobotParamsTest, LoadsHandWrittenFile) {
  const RobotParams p = LoadRobotParams(Write("robot.params.json", kValidParams));
  EXPECT_EQ(p.robot, "rovio-7");
  EXPECT_EQ(p.width, 640);
  EXPECT_EQ(p.height, 480);
  EXPECT_EQ(p.camera.fx, 702.5);
  EXPECT_EQ(p.camera.fy, 698.25);
  EXPECT_EQ(p.camera.cx, 321.0);
  EXPECT_EQ(p.camera.cy, 242.5);
  EXPECT_EQ(p.camera.distortion, (std::array<double, 5>{-0.28, 0.09, 0.001, -0.0005, 0.0}));
  EXPECT_EQ(p.down.height_m, 0.0889);
  EXPECT_EQ(p.down.pitch_deg, 10.0);
  EXPECT_EQ(p.down.forward_m, 0.05);
  // Optional head fields default to zero.
  EXPECT_EQ(p.down.lateral_m, 0.0);
  EXPECT_EQ(p.down.yaw_deg, 0.0);
  EXPECT_EQ(p.down.roll_deg, 0.0);
  EXPECT_EQ(p.up.height_m, 0.30);
  EXPECT_EQ(p.up.pitch_deg, -2.5);
  EXPECT_EQ(p.up.lateral_m, 0.01);
  EXPECT_EQ(p.up.yaw_deg, 1.5);
  EXPECT_EQ(p.up.roll_deg, -0.75);
  EXPECT_EQ(&p.head(Head::kDown), &p.down);
  EXPECT_EQ(&p.head(Head::kUp), &p.up);
  EXPECT_EQ(p.hfov_deg, 49.0);
  EXPECT_EQ(p.sections, Json::parse(R"({"ranging": {"curve": [1, 2, 3]}, "notes": "hand made"})"));
}

TEST_F(RobotParamsTest, SaveLoadRoundTripIsExact) {
  RobotParams p;
  p.robot = "synthetic-1";
  p.width = 320;
  p.height = 240;
  p.camera = {351.123456789012, 349.987654321098, 160.1, 119.7, {-0.31, 0.12, 1e-4, -3e-4, -0.02}};
  p.down = {0.0889, 10.3, 0.051, -0.002, 0.7, -0.4};
  p.up = {0.301, 1.0 / 3.0, 0.049, 0.003, -0.1, 0.2};
  p.hfov_deg = 2.0 / 3.0 * 90.0;
  p.sections["colors"] = Json::parse(R"({"cone": [10, 200, 30]})");
  p.sections["source"] = "fit from dataset x";
  const std::string path = (dir_ / "out.params.json").string();
  SaveRobotParams(path, p);
  const RobotParams q = LoadRobotParams(path);

  EXPECT_EQ(q.robot, p.robot);
  EXPECT_EQ(q.width, p.width);
  EXPECT_EQ(q.height, p.height);
  EXPECT_EQ(q.camera.fx, p.camera.fx);
  EXPECT_EQ(q.camera.fy, p.camera.fy);
  EXPECT_EQ(q.camera.cx, p.camera.cx);
  EXPECT_EQ(q.camera.cy, p.camera.cy);
  EXPECT_EQ(q.camera.distortion, p.camera.distortion);
  for (Head h : {Head::kDown, Head::kUp}) {
    SCOPED_TRACE(HeadName(h));
    EXPECT_EQ(q.head(h).height_m, p.head(h).height_m);
    EXPECT_EQ(q.head(h).pitch_deg, p.head(h).pitch_deg);
    EXPECT_EQ(q.head(h).forward_m, p.head(h).forward_m);
    EXPECT_EQ(q.head(h).lateral_m, p.head(h).lateral_m);
    EXPECT_EQ(q.head(h).yaw_deg, p.head(h).yaw_deg);
    EXPECT_EQ(q.head(h).roll_deg, p.head(h).roll_deg);
  }
  EXPECT_EQ(q.hfov_deg, p.hfov_deg);
  EXPECT_EQ(q.sections, p.sections);
}

TEST_F(RobotParamsTest, SaveIsCompleteAndLeavesNoTemporaryFile) {
  const RobotParams p = LoadRobotParams(Write("in.json", kValidParams));
  const std::string path = (dir_ / "robot.params.json").string();
  std::ofstream(path) << "old contents, longer than nothing";
  SaveRobotParams(path, p);

  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"in.json", "robot.params.json"}));

  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  // The whole file parses and holds the same content as the hand-written input.
  EXPECT_EQ(Json::parse(text), RobotParamsToJson(LoadRobotParams(path)));
  const Json saved = Json::parse(text);
  EXPECT_EQ(saved["format"], "rovio-params");
  EXPECT_EQ(saved["version"], 1);
  EXPECT_EQ(saved["camera"]["fx"], 702.5);
  EXPECT_EQ(saved["heads"]["up"]["roll_deg"], -0.75);
  EXPECT_EQ(saved["notes"], "hand made");
}

TEST_F(RobotParamsTest, SaveIntoMissingFolderIsInputError) {
  const RobotParams p = LoadRobotParams(Write("in.json", kValidParams));
  const std::string path = (dir_ / "no" / "such" / "p.json").string();
  const InputError e = ThrowsInputError([&] { SaveRobotParams(path, p); });
  EXPECT_EQ(e.file(), path);
}

TEST_F(RobotParamsTest, MissingFields) {
  ExpectLoadError([](Json& j) { j["heads"]["down"].erase("pitch_deg"); }, "heads.down.pitch_deg",
                  "missing required field");
  ExpectLoadError([](Json& j) { j["camera"].erase("fx"); }, "camera.fx", "missing required field");
  ExpectLoadError([](Json& j) { j.erase("hfov_deg"); }, "hfov_deg", "missing required field");
  ExpectLoadError([](Json& j) { j["heads"].erase("up"); }, "heads.up", "missing required field");
  ExpectLoadError([](Json& j) { j["image"].erase("height"); }, "image.height", "missing");
  ExpectLoadError([](Json& j) { j.erase("robot"); }, "robot", "missing required field");
}

TEST_F(RobotParamsTest, NonFiniteValues) {
  // Text with 1e999: nlohmann refuses the number while parsing (out_of_range.406),
  // so the error names the file but cannot name the field.
  std::string text = kValidParams;
  text.replace(text.find("702.5"), 5, "1e999");
  ExpectTextError(Write("inf.json", text), "", "number overflow");
  // NaN is not JSON at all.
  text = kValidParams;
  text.replace(text.find("0.0889"), 6, "NaN");
  ExpectTextError(Write("nan.json", text), "", "invalid JSON");
  // A NaN that reaches the reader in memory is caught at its field.
  Json json = Json::parse(kValidParams);
  json["heads"]["down"]["pitch_deg"] = std::numeric_limits<double>::quiet_NaN();
  const InputError e = ThrowsInputError([&] { RobotParamsFromJson(json, "mem.json"); });
  EXPECT_STREQ(e.what(), "mem.json: heads.down.pitch_deg: must be finite");
  json = Json::parse(kValidParams);
  json["camera"]["distortion"][3] = std::numeric_limits<double>::infinity();
  const InputError d = ThrowsInputError([&] { RobotParamsFromJson(json, "mem.json"); });
  EXPECT_STREQ(d.what(), "mem.json: camera.distortion[3]: must be finite");
}

TEST_F(RobotParamsTest, WrongTypes) {
  ExpectLoadError([](Json& j) { j["camera"]["fx"] = "702.5"; }, "camera.fx",
                  "expected a number, found string");
  ExpectLoadError([](Json& j) { j["image"]["width"] = 640.5; }, "image.width",
                  "expected an integer");
  ExpectLoadError([](Json& j) { j["heads"]["down"] = 3; }, "heads.down", "expected an object");
  ExpectLoadError([](Json& j) { j["camera"]["distortion"] = 0.0; }, "camera.distortion",
                  "expected an array");
  ExpectLoadError([](Json& j) { j["camera"]["distortion"][2] = nullptr; },
                  "camera.distortion[2]", "expected a number, found null");
  ExpectLoadError([](Json& j) { j["robot"] = 7; }, "robot", "expected a string");
  ExpectLoadError([](Json& j) { j["heads"]["up"]["roll_deg"] = true; }, "heads.up.roll_deg",
                  "expected a number");
}

TEST_F(RobotParamsTest, OutOfRange) {
  ExpectLoadError([](Json& j) { j["heads"]["down"]["pitch_deg"] = 95.0; },
                  "heads.down.pitch_deg", "outside [-89, 89]");
  ExpectLoadError([](Json& j) { j["heads"]["up"]["height_m"] = 0.0; }, "heads.up.height_m",
                  "outside");
  ExpectLoadError([](Json& j) { j["camera"]["fx"] = 0.5; }, "camera.fx", "outside");
  // The principal point must lie inside the image.
  ExpectLoadError([](Json& j) { j["camera"]["cx"] = 641.0; }, "camera.cx", "outside [0, 640]");
  ExpectLoadError([](Json& j) { j["camera"]["cy"] = -1.0; }, "camera.cy", "outside [0, 480]");
  ExpectLoadError([](Json& j) { j["image"]["width"] = 8; }, "image.width", "outside");
  ExpectLoadError([](Json& j) { j["hfov_deg"] = 180.0; }, "hfov_deg", "outside");
  ExpectLoadError([](Json& j) { j["camera"]["distortion"] = {0, 0, 0, 0}; }, "camera.distortion",
                  "expected 5 numbers, found 4");
  ExpectLoadError([](Json& j) { j["heads"]["up"]["yaw_deg"] = -46.0; }, "heads.up.yaw_deg",
                  "outside");
  ExpectLoadError([](Json& j) { j["robot"] = ""; }, "robot", "must not be empty");
}

TEST_F(RobotParamsTest, UnknownFields) {
  ExpectLoadError([](Json& j) { j["heads"]["up"]["pitchdeg"] = 1.0; }, "heads.up.pitchdeg",
                  "unknown field");
  ExpectLoadError([](Json& j) { j["camera"]["k1"] = 0.1; }, "camera.k1", "unknown field");
  ExpectLoadError([](Json& j) { j["heads"]["middle"] = j["heads"]["up"]; }, "heads.middle",
                  "unknown field");
  ExpectLoadError([](Json& j) { j["colours"] = Json::object(); }, "colours", "unknown field");
  ExpectLoadError([](Json& j) { j["image"]["channels"] = 3; }, "image.channels", "unknown field");
}

TEST_F(RobotParamsTest, FormatAndVersion) {
  ExpectLoadError([](Json& j) { j["format"] = "rovio-dataset"; }, "format",
                  "expected \"rovio-params\", found \"rovio-dataset\"");
  ExpectLoadError([](Json& j) { j.erase("format"); }, "format", "missing required field");
  ExpectLoadError([](Json& j) { j["version"] = 2; }, "version", "unsupported version 2");
  ExpectLoadError([](Json& j) { j["version"] = "1"; }, "version", "expected an integer");
  ExpectLoadError([](Json& j) { j.erase("version"); }, "version", "missing required field");
}

TEST_F(RobotParamsTest, MissingAndMalformedFiles) {
  const std::string missing = (dir_ / "absent.json").string();
  ExpectTextError(missing, "", "cannot open file");
  ExpectTextError(Write("cut.json", std::string(kValidParams).substr(0, 100)), "", "invalid JSON");
  ExpectTextError(Write("array.json", "[1, 2]"), "(top level)", "expected an object");
}

TEST(HeadTest, NamesAndParsing) {
  EXPECT_STREQ(HeadName(Head::kDown), "down");
  EXPECT_STREQ(HeadName(Head::kUp), "up");
  EXPECT_EQ(ParseHead("down", "f", "g"), Head::kDown);
  EXPECT_EQ(ParseHead("up", "f", "g"), Head::kUp);
  const InputError e = ThrowsInputError([] { ParseHead("Down", "m.json", "frames[0].head"); });
  EXPECT_STREQ(e.what(), "m.json: frames[0].head: unknown value \"Down\" (expected down|up)");
}

TEST(PinholeHfovTest, HandValues) {
  // fx equal to half the width: each half-angle is atan(1) = 45 degrees.
  EXPECT_NEAR(PinholeHfovDeg(320.0, 640), 90.0, 1e-12);
  // tan(30 deg) = 1/sqrt(3): fx = 320 * sqrt(3) gives 60 degrees.
  EXPECT_NEAR(PinholeHfovDeg(320.0 * std::sqrt(3.0), 640), 60.0, 1e-12);
}

}  // namespace
}  // namespace rovio
