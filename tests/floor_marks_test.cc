// Floor marks (core/floor_marks.h): a rug's border in front of the robot is
// found as a mark on the floor, a box's base at the same distance is not; the
// renderer's column truth says which boundary is which (a rug is no obstacle:
// the truth row of a column is that of the nearest thing standing on the floor).

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "core/edge_boundary.h"
#include "core/error.h"
#include "core/floor_marks.h"
#include "core/head_agreement.h"
#include "core/scan_mapper.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace rovio {
namespace {

// A room with carpet and, 0.6 m in front of the robot, either a rug (its
// border 12 cm wide) or a cardboard box as wide as the rug.
Scene RoomWith(const std::string& thing) {
  Json objects = Json::array();
  objects.push_back({{"type", "room"}, {"x_m", {-1.5, 4.0}}, {"y_m", {-2.5, 2.5}}, {"height_m", 2.4},
                     {"material", "wall_paint"}});
  if (thing == "rug") {
    objects.push_back({{"type", "rug"}, {"center", {1.0, 0.0}}, {"size_m", {0.8, 1.6}}, {"material", "rug_red"},
                       {"border_material", "rug_border"}, {"border_m", 0.12}});
  } else {
    objects.push_back({{"type", "box"}, {"center", {0.75, 0.0}}, {"size_m", {0.3, 1.6, 0.3}},
                       {"material", "cardboard"}});
  }
  const Json json = {{"format", "rovio-scene"}, {"version", 1}, {"name", thing}, {"floor", {{"material", "carpet"}}},
                     {"objects", objects}};
  Scene scene = SceneFromJson(json, thing + ".json");
  PrepareSceneTextures(scene, 3);
  return scene;
}

struct Looked {
  std::vector<double> rows_px;     // the down head's accepted boundaries
  std::vector<double> truth_px;    // the true row of the nearest obstacle per column
  std::vector<char> marks;         // per down column: called a floor mark
};

// What the mapper's perception makes of one pose, up to the floor-mark test.
Looked Look(const Scene& scene, const Pose2D& pose) {
  const RobotParams robot = LoadRobot("rovio-a");
  const Renderer renderer(scene);
  RenderOptions options;
  const RenderedFrame down = renderer.Render(robot, Head::kDown, pose, {}, options, 21);
  options.column_truth = false;
  const RenderedFrame up = renderer.Render(robot, Head::kUp, pose, {}, options, 22);
  const MapperOptions mapper;
  EdgeBoundaryOptions edges;
  edges.edges = mapper.edges;
  edges.weak = mapper.weak_edges;
  const EdgeBoundary d = FindEdgeBoundary(down.image, edges), u = FindEdgeBoundary(up.image, edges);
  const HeadAgreement check = HeadAgreementChecker(robot, mapper.head_agreement).Check(d.row_px, d.edges, u.row_px, u.edges);
  const FloorMarks marks = FloorMarkFinder(robot).Find(check, {&d.weak_edges, &d.edges}, {&u.weak_edges, &u.edges});
  return {check.down.rows_px, down.truth.row_px, marks.down};
}

TEST(FloorMarks, ARugsBorderInFrontOfTheRobotIsAFloorMark) {
  const Looked looked = Look(RoomWith("rug"), {0.0, 0.0, 0.0});
  int border = 0, marked = 0;
  for (size_t u = 0; u < looked.rows_px.size(); ++u) {
    // More than 4 px below the nearest obstacle's base: nearer than anything standing.
    if (!std::isfinite(looked.rows_px[u]) || looked.rows_px[u] <= looked.truth_px[u] + 4.0) continue;
    ++border;
    marked += looked.marks[u];
  }
  std::cout << "[measured] rug border: " << marked << " of " << border << " columns called floor marks\n";
  ASSERT_GE(border, 200) << "the rug's border should be the boundary of most columns";
  EXPECT_GE(marked, 0.6 * border) << marked << " of " << border;
}

TEST(FloorMarks, ABoxsBaseAtTheSameDistanceIsNoFloorMark) {
  const Looked looked = Look(RoomWith("box"), {0.0, 0.0, 0.0});
  int bases = 0, marked = 0;
  for (size_t u = 0; u < looked.rows_px.size(); ++u) {
    if (!std::isfinite(looked.rows_px[u]) || std::abs(looked.rows_px[u] - looked.truth_px[u]) > 2.0) continue;
    ++bases;
    marked += looked.marks[u];
  }
  std::cout << "[measured] box base: " << marked << " of " << bases << " columns called floor marks\n";
  ASSERT_GE(bases, 200) << "the box's base should be the boundary of most columns";
  EXPECT_EQ(marked, 0);
}

TEST(FloorMarks, RemovedMarksLeaveNoRowAndSaySo) {
  HeadAgreement check;
  check.down.rows_px = {100.0, 101.0};
  check.down.verdicts = {HeadVerdict::kAgreed, HeadVerdict::kAgreed};
  check.up.rows_px = {120.0, 121.0};
  check.up.verdicts = {HeadVerdict::kAgreed, HeadVerdict::kAgreed};
  FloorMarks marks;
  marks.down = {0, 1};
  marks.up = {1, 0};
  RemoveFloorMarks(marks, check);
  EXPECT_EQ(check.down.rows_px[0], 100.0);
  EXPECT_TRUE(std::isnan(check.down.rows_px[1]));
  EXPECT_EQ(check.down.verdicts[1], HeadVerdict::kFloorMark);
  EXPECT_TRUE(std::isnan(check.up.rows_px[0]));
  EXPECT_EQ(check.up.rows_px[1], 121.0);
  EXPECT_STREQ(HeadVerdictName(HeadVerdict::kFloorMark), "floor_mark");
}

TEST(FloorMarks, BadOptionsNameTheirField) {
  const RobotParams robot = LoadRobot("rovio-a");
  FloorMarkOptions options;
  options.min_fraction = 0.0;
  try {
    FloorMarkFinder finder(robot, options);
    FAIL() << "accepted min_fraction 0";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("floor_marks.min_fraction"), std::string::npos) << e.what();
  }
  const FloorMarkFinder finder(robot);
  HeadAgreement check;
  check.down.rows_px.assign(robot.width, 1.0);
  check.up.rows_px.assign(robot.width, 1.0);
  const cv::Mat small(10, 10, CV_8UC1, cv::Scalar(0));
  EdgeMap map;
  EXPECT_THROW(finder.Find(check, {&small, &map}, {&small, &map}), InputError);
}

}  // namespace
}  // namespace rovio
