// Target finding (core/target_finding.h): blobs located in the robot frame and
// compared with where the scene put the targets. Clean renders of a cone and a
// tagged box from several poses and both heads, classified by a colour table
// written by hand, must land within a centimetre or two; the noisy synthetic
// colors set, classified by a table trained on it, within 5 cm up to 1.5 m of
// the scene truth seen from each frame's pose_truth.

#include "core/target_finding.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "classify/color_training.h"
#include "core/camera_model.h"
#include "core/color_table.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/color_test_util.h"
#include "tests/render_test_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

// Orange (R > 1.8 G, G > 1.5 B) is "cone", green (G > 1.3 R, G > 3 B) is "tag": the
// built-in cone_orange and tag_green materials under any light, nothing else in the scene.
ColorsSection HandColors() {
  const int bits = 7, shift = 1;
  std::vector<uint8_t> labels(ColorTable::CellCount(bits), 0);
  for (int r = 0; r < 128; ++r) {
    for (int g = 0; g < 128; ++g) {
      for (int b = 0; b < 128; ++b) {
        const double R = (r << shift) + 0.5, G = (g << shift) + 0.5, B = (b << shift) + 0.5;
        uint8_t label = 0;
        if (R > 1.8 * G && G > 1.5 * B && R > 60) label = 1;
        if (G > 1.3 * R && G > 3.0 * B && G > 60) label = 2;
        labels[(r << 14) | (g << 7) | b] = label;
      }
    }
  }
  ColorsSection colors;
  colors.table = ColorTable({"cone", "tag"}, bits, labels);
  colors.targets["cone"] = DefaultTargetParams("cone");
  colors.targets["tag"] = DefaultTargetParams("tag");
  return colors;
}

// Plain materials, no textures: a cone at (0.8, 0.1) and a box whose -x face, towards the robot, carries a tag.
Scene TargetScene() {
  const Json json = {{"format", "rovio-scene"},
                     {"version", 1},
                     {"name", "targets"},
                     {"materials",
                      {{"grey", {{"texture", "plain"}, {"colors", {{0.35, 0.36, 0.40}}}}},
                       {"white", {{"texture", "plain"}, {"colors", {{0.9, 0.9, 0.88}}}}},
                       {"brown", {{"texture", "plain"}, {"colors", {{0.55, 0.42, 0.28}}}}}}},
                     {"floor", {{"material", "grey"}}},
                     {"objects",
                      {{{"type", "room"}, {"x_m", {-2.0, 4.0}}, {"y_m", {-2.5, 2.5}}, {"material", "white"}},
                       {{"type", "cone"}, {"center", {0.8, 0.1}}},
                       {{"type", "box"},
                        {"center", {1.35, -0.4}},
                        {"size_m", {0.3, 0.34, 0.32}},
                        {"yaw_deg", 15},
                        {"material", "brown"},
                        {"tags", {{{"face", "-x"}, {"width_m", 0.12}, {"height_m", 0.09}, {"z_m", 0.18}}}}}}}};
  return SceneFromJson(json, "test:targets");
}

struct Truth {
  Eigen::Vector3d cone, tag;  // world frame
};

Truth SceneTruth(const Scene& scene) {
  Truth t;
  const Json truth = SceneTruthJson(scene);
  for (const Json& l : truth["landmarks"]) {
    const Eigen::Vector3d p(l["x_m"].get<double>(), l["y_m"].get<double>(), l["z_m"].get<double>());
    (l["label"] == "tag" ? t.tag : t.cone) = p;
  }
  return t;
}

const Target* OnlyTarget(const TargetFindingResult& r, const std::string& name) {
  const Target* found = nullptr;
  for (const Target& t : r.targets) {
    if (t.blob.class_name != name) continue;
    if (found) ADD_FAILURE() << "two " << name << " blobs";
    found = &t;
  }
  return found;
}

class CleanTargetRenders : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Scene scene = TargetScene();
    truth_ = new Truth(SceneTruth(scene));
    PrepareSceneTextures(scene, 1);
    renderer_ = new Renderer(std::move(scene));
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete truth_;
  }
  // Renders the scene from `pose` (lens distortion on, no noise) and finds the targets.
  TargetFindingResult Find(const Pose2D& pose, Head head) {
    const RenderedFrame frame = renderer_->Render(robot_, head, pose, FrameLight{}, CleanRenderOptions(), 1);
    return FindTargets(frame.image, head, HandColors(), robot_);
  }
  Eigen::Vector3d InRobot(const Pose2D& pose, const Eigen::Vector3d& world) {
    return RobotToWorld(pose).inverse() * world;
  }
  static Renderer* renderer_;
  static Truth* truth_;
  RobotParams robot_ = LoadRobot("rovio-a");
};

Renderer* CleanTargetRenders::renderer_ = nullptr;
Truth* CleanTargetRenders::truth_ = nullptr;

TEST_F(CleanTargetRenders, LocateTheConesAxisAndTheTagsCentreFromEveryPose) {
  // Places to look from, each turned towards the middle between the cone and the tag.
  const Eigen::Vector2d middle = (truth_->cone.head<2>() + truth_->tag.head<2>()) / 2.0;
  for (const Eigen::Vector2d& at :
       {Eigen::Vector2d(-0.3, 0.0), Eigen::Vector2d(-0.2, 0.3), Eigen::Vector2d(-0.4, -0.45),
        Eigen::Vector2d(-0.35, -0.3), Eigen::Vector2d(-0.5, 0.15)}) {
    const Pose2D pose{at.x(), at.y(), std::atan2(middle.y() - at.y(), middle.x() - at.x())};
    for (Head head : {Head::kDown, Head::kUp}) {
      SCOPED_TRACE(std::string(HeadName(head)) + " head at " + std::to_string(pose.x_m) + ", " +
                   std::to_string(pose.y_m));
      const TargetFindingResult r = Find(pose, head);
      const Target* cone = OnlyTarget(r, "cone");
      ASSERT_NE(cone, nullptr);
      ASSERT_TRUE(cone->located) << cone->problem;
      EXPECT_EQ(cone->method, "floor square");
      const Eigen::Vector3d cone_truth = InRobot(pose, truth_->cone);
      EXPECT_LT((cone->position_m.head<2>() - cone_truth.head<2>()).norm(), 0.015);
      EXPECT_DOUBLE_EQ(cone->position_m.z(), 0.0);

      const Target* tag = OnlyTarget(r, "tag");
      ASSERT_NE(tag, nullptr);
      ASSERT_TRUE(tag->located) << tag->problem;
      EXPECT_EQ(tag->method, "face base");
      const Eigen::Vector3d tag_truth = InRobot(pose, truth_->tag);
      EXPECT_LT((tag->position_m.head<2>() - tag_truth.head<2>()).norm(), 0.02);
      EXPECT_NEAR(tag->position_m.z(), 0.18, 0.01);
      EXPECT_NEAR(tag->width_m, 0.12, 0.015);
      EXPECT_NEAR(tag->height_m, 0.09, 0.015);
      // The reported distance and bearing are the position's.
      EXPECT_NEAR(tag->distance_m, tag_truth.head<2>().norm(), 0.02);
      EXPECT_NEAR(tag->bearing_deg, RadToDeg(std::atan2(tag_truth.y(), tag_truth.x())), 1.0);
    }
  }
}

TEST_F(CleanTargetRenders, ACutBaseIsNotLocatedAndSaysWhy) {
  // 0.3 m behind the cone's axis the down head's lowest rows see the plate's far half at best.
  const Pose2D close{0.55, 0.1, 0.0};
  const TargetFindingResult r = Find(close, Head::kDown);
  const Target* cone = OnlyTarget(r, "cone");
  ASSERT_NE(cone, nullptr);
  EXPECT_TRUE(cone->blob.touches_bottom);
  EXPECT_FALSE(cone->located);
  EXPECT_EQ(cone->problem, "its base is cut by the image's bottom edge");
}

TEST_F(CleanTargetRenders, AnImageOfAnotherSizeGetsBlobsButNoPositions) {
  // The clean render halved: 320 x 240, the parameter file's camera is 640 x 480.
  const Pose2D pose{-0.3, 0.0, 0.0};
  const RenderedFrame frame = renderer_->Render(robot_, Head::kDown, pose, FrameLight{}, CleanRenderOptions(), 1);
  cv::Mat half;
  cv::resize(frame.image, half, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  const TargetFindingResult r = TargetFinder(robot_, HandColors()).Find(half, Head::kDown);
  EXPECT_FALSE(r.geometry);
  EXPECT_EQ(r.labels.size(), half.size());
  const Target* cone = OnlyTarget(r, "cone");
  ASSERT_NE(cone, nullptr);
  EXPECT_TRUE(cone->accepted) << cone->rejected_because;
  EXPECT_FALSE(cone->located);
  EXPECT_EQ(cone->problem.rfind("no position: the image is 320x240", 0), 0u) << cone->problem;
  EXPECT_GT(cv::countNonZero(r.accepted == cone->blob.label), 0);
}

// ---------------------------------------------------------------------------
// The noisy colors set with a table trained on it.

TEST(ColorsSetTargets, WithinFiveCentimetresUpToOneAndAHalfMetres) {
  const Dataset dataset = LoadDataset(ColorsDatasetDir());
  const ColorTrainingResult trained = TrainColors(dataset, CappedTrainingOptions());
  const RobotParams truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  const TargetFinder finder(truth, trained.section);
  const CameraModel camera(truth.camera, truth.width, truth.height);

  const Json& landmarks = dataset.scene_truth["colors_world"]["landmarks"];
  ASSERT_FALSE(landmarks.empty());
  int checked = 0, checked_test = 0, cones = 0;
  for (const Frame* f : dataset.FramesOfSet("colors")) {
    const cv::Mat image = cv::imread(dataset.PathOf(f->image), cv::IMREAD_COLOR);
    const TargetFindingResult r = finder.Find(image, *f->head);
    const Pose2D pose{f->pose_truth->x_m, f->pose_truth->y_m, DegToRad(f->pose_truth->yaw_deg)};
    const Eigen::Isometry3d world_to_robot = RobotToWorld(pose).inverse();
    const Eigen::Isometry3d robot_to_camera = CameraToRobot(truth.head(*f->head)).inverse();
    // Per blob the nearest landmark whose middle it covers (a nearer one hides those behind it).
    std::map<int, std::pair<double, Eigen::Vector3d>> nearest;
    for (const Json& l : landmarks) {
      const bool tag = l.contains("normal");
      const Eigen::Vector3d world(l["x_m"].get<double>(), l["y_m"].get<double>(), l["z_m"].get<double>());
      const Eigen::Vector3d robot = world_to_robot * world;
      const Eigen::Vector3d middle = robot_to_camera * (robot + Eigen::Vector3d(0, 0, tag ? 0.0 : 0.12));
      if (middle.z() < 0.1) continue;
      if (tag) {  // facing the camera?
        const Eigen::Vector3d camera_world = RobotToWorld(pose) * CameraToRobot(truth.head(*f->head)).translation();
        const Eigen::Vector2d normal(l["normal"][0].get<double>(), l["normal"][1].get<double>());
        if (normal.dot(camera_world.head<2>() - world.head<2>()) <= 0) continue;
      }
      const Eigen::Vector2d px = camera.Project(middle);
      const int u = std::lround(px.x()), v = std::lround(px.y());
      if (u < 0 || v < 0 || u >= image.cols || v >= image.rows) continue;
      const int id = r.blob_ids.at<int>(v, u) - 1;
      if (id < 0 || r.targets[id].blob.class_name != l["label"].get<std::string>()) continue;
      const double distance = robot.head<2>().norm();
      if (!nearest.count(id) || distance < nearest[id].first) nearest[id] = {distance, robot};
    }
    for (const auto& [id, match] : nearest) {
      const Target& t = r.targets[id];
      if (!t.located || match.first > 1.5) continue;
      const double error = (t.position_m.head<2>() - match.second.head<2>()).norm();
      EXPECT_LE(error, 0.05) << f->id << " " << t.blob.class_name << " at " << match.first << " m";
      ++checked;
      checked_test += f->split == "test";
      cones += t.blob.class_name == "cone";
    }
  }
  // Enough of both classes to mean something, on the held-out images too.
  EXPECT_GE(checked, 20);
  EXPECT_GE(checked_test, 6);
  EXPECT_GE(cones, 5);
}

}  // namespace
}  // namespace rovio
