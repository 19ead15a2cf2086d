// ROS map_server files: the bytes and row order of a tiny map checked by hand,
// the write -> read round trip, hand-written files (comments, negate), and bad
// YAML / PGM input.

#include "core/ros_map.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

constexpr uint8_t kUnknownState = static_cast<uint8_t>(CellState::kUnknown);
constexpr uint8_t kFreeState = static_cast<uint8_t>(CellState::kFree);
constexpr uint8_t kOccupiedState = static_cast<uint8_t>(CellState::kOccupied);

class RosMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ros_map_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& bytes) const {
    std::ofstream(Path(name), std::ios::binary) << bytes;
  }

  // 3 x 2 cells of 0.5 m from (-1, 0.5): cell (2, 0) occupied (centre (0.25, 0.75)),
  // cells (0, 0) and (1, 1) free, the rest unknown.
  static OccupancyGrid TinyGrid() {
    cv::Mat1b states(2, 3, kUnknownState);
    states(0, 2) = kOccupiedState;
    states(0, 0) = kFreeState;
    states(1, 1) = kFreeState;
    return OccupancyGrid::FromStates(GridGeometry{-1.0, 0.5, 0.5, 3, 2}, states);
  }

  // A valid hand-written pair: map.yaml + map.pgm (2 x 2).
  void WriteValidMap(const std::string& yaml_extra = "") const {
    Write("map.pgm", std::string("P5\n2 2\n255\n") + std::string("\xfe\x00\xcd\xfe", 4));
    Write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\nnegate: 0\n" + yaml_extra);
  }

  void ExpectYamlError(const std::string& yaml, const std::string& field, const std::string& problem_part) const {
    Write("map.pgm", std::string("P5\n2 2\n255\n") + std::string(4, '\xfe'));
    Write("bad.yaml", yaml);
    const InputError error = ThrowsInputError([&] { LoadRosMap(Path("bad.yaml")); });
    EXPECT_EQ(error.file(), Path("bad.yaml")) << error.what();
    EXPECT_EQ(error.field(), field) << error.what();
    EXPECT_NE(error.problem().find(problem_part), std::string::npos) << error.what();
  }

  void ExpectPgmError(const std::string& pgm, const std::string& field, const std::string& problem_part) const {
    WriteValidMap();
    Write("map.pgm", pgm);
    const InputError error = ThrowsInputError([&] { LoadRosMap(Path("map.yaml")); });
    EXPECT_EQ(error.file(), Path("map.pgm")) << error.what();
    EXPECT_EQ(error.field(), field) << error.what();
    EXPECT_NE(error.problem().find(problem_part), std::string::npos) << error.what();
  }

  fs::path dir_;
};

TEST_F(RosMapTest, TinyMapBytesAndRowOrder) {
  SaveRosMap(Path("tiny.yaml"), TinyGrid());
  // The image's top row is the grid's max-y row (row 1), so by hand:
  //   image row 0 = grid row 1: unknown, free, unknown     -> 205 254 205
  //   image row 1 = grid row 0: free, unknown, occupied    -> 254 205   0
  // and image row 1 lies at y = 0.5 + (2 - 1 - 1 + 0.5) * 0.5 = 0.75, the occupied cell's centre.
  const std::string pgm = ReadFileBytes(Path("tiny.pgm"));
  ASSERT_GE(pgm.size(), 6u);
  EXPECT_EQ(pgm.substr(0, 3), "P5\n");
  EXPECT_NE(pgm.find("\n3 2\n255\n"), std::string::npos);
  EXPECT_EQ(pgm.substr(pgm.size() - 6), std::string("\xcd\xfe\xcd\xfe\xcd\x00", 6));

  std::set<std::string> lines;
  std::istringstream yaml(ReadFileBytes(Path("tiny.yaml")));
  for (std::string line; std::getline(yaml, line);) lines.insert(line);
  for (const char* expected : {"image: tiny.pgm", "resolution: 0.5", "origin: [-1, 0.5, 0]", "negate: 0",
                               "occupied_thresh: 0.65", "free_thresh: 0.196"}) {
    EXPECT_TRUE(lines.count(expected)) << expected;
  }
  // Written atomically: no temporary file is left.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_TRUE(entry.path().filename() == "tiny.yaml" || entry.path().filename() == "tiny.pgm") << entry.path();
  }
  EXPECT_EQ(files, 2);
}

TEST_F(RosMapTest, RoundTripKeepsGeometryAndStates) {
  const OccupancyGrid grid = TinyGrid();
  SaveRosMap(Path("tiny.yaml"), grid);
  const RosMap map = LoadRosMap(Path("tiny.yaml"));
  EXPECT_EQ(map.image, "tiny.pgm");
  EXPECT_EQ(map.image_path, Path("tiny.pgm"));
  EXPECT_EQ(map.resolution_m, 0.5);
  EXPECT_EQ(map.origin_x_m, -1.0);
  EXPECT_EQ(map.origin_y_m, 0.5);
  EXPECT_EQ(map.origin_yaw_rad, 0.0);
  EXPECT_EQ(map.occupied_thresh, 0.65);
  EXPECT_EQ(map.free_thresh, 0.196);
  EXPECT_FALSE(map.negate);
  ASSERT_EQ(map.pixels.size(), cv::Size(3, 2));
  EXPECT_EQ(map.pixels(1, 2), 0);  // the occupied cell, bottom row of the image

  const OccupancyGrid back = RosMapToGrid(map);
  EXPECT_EQ(back.geometry().origin_x_m, -1.0);
  EXPECT_EQ(back.geometry().origin_y_m, 0.5);
  EXPECT_EQ(back.geometry().cell_m, 0.5);
  EXPECT_EQ(cv::countNonZero(cv::Mat(back.States() != grid.States())), 0);
  EXPECT_EQ(back.StateAt({0.25, 0.75}), CellState::kOccupied);
  EXPECT_EQ(back.StateAt({-0.75, 0.75}), CellState::kFree);
  EXPECT_EQ(back.StateAt({-0.25, 1.25}), CellState::kFree);
  EXPECT_EQ(back.StateAt({-0.75, 1.25}), CellState::kUnknown);
}

TEST_F(RosMapTest, ReadsHandWrittenMapsWithCommentsQuotesAndNegate) {
  // Pixels, top row first: 255 0 / 205 128. Without negate p = (255 - v) / 255:
  // 255 -> 0 free, 0 -> 1 occupied, 205 -> 0.19608 unknown (not < 0.196), 128 -> 0.498 unknown.
  Write("room.pgm", std::string("P5\n# made by hand\n2 2\n# maxval next\n255\n") + std::string("\xff\x00\xcd\x80", 4));
  Write("room.yaml",
        "# a map\nimage: \"room.pgm\"  # quoted\nresolution: 0.25\norigin: [ -0.5 , 1, 0 ]\n\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\nmode: trinary\n");
  RosMap map = LoadRosMap(Path("room.yaml"));
  EXPECT_EQ(map.origin_x_m, -0.5);
  EXPECT_EQ(map.origin_y_m, 1.0);
  cv::Mat1b states = RosMapStates(map);
  // Rows grow with y: states row 1 is the image's top row.
  EXPECT_EQ(states(1, 0), kFreeState);
  EXPECT_EQ(states(1, 1), kOccupiedState);
  EXPECT_EQ(states(0, 0), kUnknownState);
  EXPECT_EQ(states(0, 1), kUnknownState);
  // With negate p = v / 255: 255 -> occupied, 0 -> free, 205 -> 0.804 occupied, 128 -> 0.502 unknown.
  Write("room.yaml",
        "image: room.pgm\nresolution: 0.25\norigin: [-0.5, 1, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        "negate: 1\n");
  map = LoadRosMap(Path("room.yaml"));
  EXPECT_TRUE(map.negate);
  states = RosMapStates(map);
  EXPECT_EQ(states(1, 0), kOccupiedState);
  EXPECT_EQ(states(1, 1), kFreeState);
  EXPECT_EQ(states(0, 0), kOccupiedState);
  EXPECT_EQ(states(0, 1), kUnknownState);
}

TEST_F(RosMapTest, BadYamlNamesFileAndField) {
  const std::string image = "image: map.pgm\n";
  const std::string rest = "origin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";
  ExpectYamlError(image + rest, "resolution", "missing");
  ExpectYamlError(image + "resolution: fast\n" + rest, "resolution", "finite number");
  ExpectYamlError(image + "resolution: -0.05\n" + rest, "resolution", "outside");
  ExpectYamlError(image + "resolution: 0.05\norigin: [0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n",
                  "origin", "expected 3 numbers");
  ExpectYamlError(image + "resolution: 0.05\norigin: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n",
                  "origin", "expected a list");
  ExpectYamlError(image + "resolution: 0.05\n" + rest + "negate: 1\n", "negate", "given twice");
  ExpectYamlError(image + "resolution: 0.05\n" + rest + "colour: red\n", "colour", "unknown key");
  ExpectYamlError(image + "resolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 2\n",
                  "negate", "expected 0 or 1");
  ExpectYamlError(image + "resolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.1\nfree_thresh: 0.196\nnegate: 0\n",
                  "free_thresh", "above occupied_thresh");
  ExpectYamlError(image + "resolution: 0.05\n" + rest + "mode: scale\n", "mode", "expected trinary");
  ExpectYamlError("image: nowhere.pgm\nresolution: 0.05\n" + rest, "image", "file not found");
  ExpectYamlError(image + "resolution 0.05\n" + rest, "line 2", "key: value");
}

TEST_F(RosMapTest, BadPgmNamesFileAndField) {
  ExpectPgmError("P2\n2 2\n255\n1 2 3 4\n", "magic", "P5");
  ExpectPgmError(std::string("P5\n2 2\n255\n") + std::string(3, '\xfe'), "pixels", "size mismatch");
  ExpectPgmError(std::string("P5\n2 2\n255\n") + std::string(5, '\xfe'), "pixels", "size mismatch");
  ExpectPgmError(std::string("P5\n2 2\n65535\n") + std::string(8, '\xfe'), "maxval", "expected 255");
  ExpectPgmError(std::string("P5\n2 2\n15\n") + std::string(4, '\x0f'), "maxval", "expected 255");
  ExpectPgmError("P5\n2\n", "height", "decimal integer");
  ExpectPgmError("P5\n0 2\n255\n", "width", "outside");
}

TEST_F(RosMapTest, YawedOriginCannotBecomeAGrid) {
  WriteValidMap();
  Write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.3]\noccupied_thresh: 0.65\n"
                    "free_thresh: 0.196\nnegate: 0\n");
  const RosMap map = LoadRosMap(Path("map.yaml"));
  EXPECT_EQ(map.origin_yaw_rad, 0.3);
  const InputError error = ThrowsInputError([&] { RosMapToGrid(map); });
  EXPECT_EQ(error.file(), Path("map.yaml"));
  EXPECT_EQ(error.field(), "origin");
}

TEST_F(RosMapTest, EmptyGridIsNotWritten) {
  const InputError error = ThrowsInputError([&] { SaveRosMap(Path("empty.yaml"), OccupancyGrid(0.05)); });
  EXPECT_EQ(error.file(), Path("empty.yaml"));
  EXPECT_FALSE(fs::exists(Path("empty.yaml")));
  EXPECT_FALSE(fs::exists(Path("empty.pgm")));
}

}  // namespace
}  // namespace rovio
