// Shape-checked targets on the built-in "distractors" world's colors set
// (datasets/worlds/distractors.json): four cones and three tags among an orange
// chair, two orange boxes and two green posters of the targets' very colours.
// The colour table marks them all; the shape checks must reject the things
// that are not targets and keep the targets. Measured against the truth masks,
// which hold the real targets only.

#include <gtest/gtest.h>

#include <iostream>

#include "classify/color_training.h"
#include "classify/target_shape_metrics.h"
#include "core/target_finding.h"
#include "tests/color_test_util.h"

namespace rovio {
namespace {

std::string DistractorsColorsDir() {
  SynthOptions options;
  options.world = "distractors";
  options.sets = {"colors"};
  return CachedDataset("colors-distractors", options);
}

class DistractorWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Dataset dataset = LoadDataset(DistractorsColorsDir());
    // What `--features auto --kernel auto` picks on this set (RBF on rgb, C 1, gamma 1, background weight 3), on
    // capped samples and one grid point, to keep the test short.
    ColorTrainingOptions options = CappedTrainingOptions();
    options.kernel = SvmKernel::kRbf;
    options.grid.folds = 2;
    options.grid.c_values = {1.0};
    options.grid.gamma_values = {1.0};
    options.grid.background_weights = {3.0};
    const ColorTrainingResult trained = TrainColors(dataset, options);
    const RobotParams truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
    const TargetFinder finder(truth, trained.section);
    all_ = new ShapeCheckEvaluation(EvaluateShapeChecks(dataset, finder, false));
    held_out_ = new ShapeCheckEvaluation(EvaluateShapeChecks(dataset, finder, true));
  }
  static void TearDownTestSuite() {
    delete all_;
    delete held_out_;
  }
  static ShapeCheckEvaluation* all_;
  static ShapeCheckEvaluation* held_out_;
};

ShapeCheckEvaluation* DistractorWorld::all_ = nullptr;
ShapeCheckEvaluation* DistractorWorld::held_out_ = nullptr;

// Targets lost for a reason other than being too few pixels across to have a shape.
int LostWithAShape(const ShapeCheckEvaluation& e) {
  int n = 0;
  for (const ShapeBlobNote& lost : e.lost) n += lost.reason.rfind("too small to judge", 0) != 0;
  return n;
}

TEST_F(DistractorWorld, TheColourTableMarksTheDistractorsAndTheShapesRejectThem) {
  // The chair, boxes and posters are of the targets' colours: the table finds many blobs that are not targets.
  EXPECT_GE(all_->Others(), 30);
  // Goal: all rejected. On the held-out frames all are; over every frame at least 90 %.
  EXPECT_EQ(held_out_->RejectedOthers(), held_out_->Others());
  EXPECT_GE(all_->RejectedOthers(), 0.9 * all_->Others());
  for (const ShapeBlobNote& n : all_->let_through) {
    std::cerr << "let through: " << n.frame << " " << n.class_name << "\n";
  }
}

TEST_F(DistractorWorld, NoRealTargetIsLost) {
  EXPECT_GE(all_->Targets(), 40);
  // Slivers a few pixels across (a tag seen edge-on) have no shape to judge. Goal: none lost otherwise; measured
  // (docs/colors.md): a tag whose "face base" is another object's further back (so it measures 0.49 m) and a
  // strip of a cone's plate peeking past a box (it does not narrow).
  for (const ShapeBlobNote& n : all_->lost) {
    std::cerr << "lost: " << n.frame << " " << n.class_name << ": " << n.reason << "\n";
  }
  EXPECT_LE(LostWithAShape(*all_), 2);
  EXPECT_LE(LostWithAShape(*held_out_), 2);
  for (const ShapeClassCounts& c : all_->classes) EXPECT_GE(c.Recall(), 0.9) << c.name;
}

TEST_F(DistractorWorld, AcceptedTargetMasksMatchTheTruthBetterThanTheColourMask) {
  for (const ShapeCheckEvaluation* e : {all_, held_out_}) {
    SCOPED_TRACE(e->frames + " frames");
    EXPECT_GT(e->accepted.pixel_accuracy, e->colour.pixel_accuracy);
    EXPECT_GE(e->accepted.pixel_accuracy, 0.99);
    for (const char* name : {"cone", "tag"}) {
      EXPECT_GT(e->accepted.iou.at(name), e->colour.iou.at(name)) << name;
      EXPECT_GE(e->accepted.iou.at(name), 0.85) << name;
      EXPECT_GE(e->accepted.image_iou.at(name), 0.75) << name;
    }
  }
}

}  // namespace
}  // namespace rovio
