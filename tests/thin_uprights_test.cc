// Thin uprights (a leg the floor model takes for floor) checked on drawn
// images whose geometry is known, and on a rendered metal leg on carpet
// against the renderer's column truth.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/edge_boundary.h"
#include "core/error.h"
#include "core/scan_mapper.h"
#include "core/thin_uprights.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/render_test_util.h"

namespace rovio {
namespace {

constexpr int kWidth = 320, kHeight = 240, kScale = 4;

// A floor of grey 90 everywhere, with what the test draws on it in grey 150.
cv::Mat Floor() { return cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 90, 90)); }

// The floor model's mask at 1 / kScale saying floor everywhere: it takes the
// leg for floor, which is the case thin uprights are for.
cv::Mat AllFloor() { return cv::Mat(kHeight / kScale, kWidth / kScale, CV_8UC1, cv::Scalar(255)); }

std::vector<ThinUpright> UprightsOf(const cv::Mat& image, const cv::Mat& mask = AllFloor()) {
  const EdgeMap edges = DetectEdges(image);
  return FindThinUprights(edges.edges, edges.dx, edges.dy, mask, kScale);
}

// A bar (a leg seen from the side) over columns [u0, u1], rows [v0, v1].
cv::Mat Bar(int u0, int u1, int v0, int v1) {
  cv::Mat image = Floor();
  image(cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1)).setTo(cv::Scalar(150, 150, 150));
  return image;
}

TEST(ThinUprights, ABarStandingOnTheFloorIsOneUprightWithItsFootAtTheBarsEnd) {
  // Columns 150..157, rows 40..179: its sides' edges lie between columns
  // 149/150 and 157/158, its foot between rows 179 and 180.
  const std::vector<ThinUpright> uprights = UprightsOf(Bar(150, 157, 40, 179));
  ASSERT_EQ(uprights.size(), 1u);
  EXPECT_NEAR(uprights[0].left_u, 149.5, 1.5);
  EXPECT_NEAR(uprights[0].right_u, 157.5, 1.5);
  EXPECT_NEAR(uprights[0].bottom_row, 179.5, 3.0);
}

TEST(ThinUprights, ABarThatRunsOutOfTheImageIsNoUpright) {
  // A straight line on the floor does not stop in the middle of the floor.
  EXPECT_TRUE(UprightsOf(Bar(150, 157, 40, kHeight - 1)).empty());
}

TEST(ThinUprights, AShortMarkIsNoUpright) {
  // 10 rows: shorter than the 16 a side needs.
  EXPECT_TRUE(UprightsOf(Bar(150, 157, 170, 179)).empty());
}

TEST(ThinUprights, ALeaningStripeIsNoUpright) {
  // A stripe leaning 0.5 px per row (27 degrees), ending mid-image: a rug's
  // border seen at an angle, not a leg.
  cv::Mat image = Floor();
  cv::line(image, {100, 40}, {170, 180}, cv::Scalar(150, 150, 150), 6);
  EXPECT_TRUE(UprightsOf(image).empty());
}

TEST(ThinUprights, AWanderingStripeIsNoUpright) {
  // A stripe whose sides wave 2.5 px left and right over 40 rows, ending
  // mid-image: a texture's edge, not a leg's straight side (1.8 px RMS from a
  // line, leaning at most 0.39 px per row, 3 1/2 waves: no net lean).
  cv::Mat image = Floor();
  for (int v = 40; v <= 179; ++v) {
    const int shift = static_cast<int>(std::lround(2.5 * std::sin(2.0 * 3.14159265358979323846 * (v - 40) / 40.0)));
    image(cv::Rect(150 + shift, v, 8, 1)).setTo(cv::Scalar(150, 150, 150));
  }
  EXPECT_TRUE(UprightsOf(image).empty());
  // Only its wandering tells it from a leg: without the straightness test it passes.
  ThinUprightOptions lax;
  lax.max_line_residual_px = 100.0;
  const EdgeMap edges = DetectEdges(image);
  EXPECT_FALSE(FindThinUprights(edges.edges, edges.dx, edges.dy, AllFloor(), kScale, lax).empty());
}

TEST(ThinUprights, NoFloorBelowTheFootIsNoUpright) {
  // The same bar, with the floor model saying the rows below its foot are not
  // floor (a poster's side ending at the frame: wall below).
  cv::Mat mask = AllFloor();
  mask.rowRange(180 / kScale, mask.rows).setTo(0);
  EXPECT_TRUE(UprightsOf(Bar(150, 157, 40, 179), mask).empty());
}

TEST(ThinUprights, ABarWiderThanTheLargestWidthCountsOnlyNextToItsSides) {
  // 100 px wide: too wide for a pair, so each side covers the columns within
  // single_side_px (8) of it, and the middle of the bar is not covered.
  const std::vector<int> bottoms = ThinUprightBottoms(UprightsOf(Bar(100, 199, 40, 179)), kWidth);
  EXPECT_NEAR(bottoms[100], 179.5, 3.0);
  EXPECT_NEAR(bottoms[199], 179.5, 3.0);
  EXPECT_EQ(bottoms[150], -1);
  EXPECT_EQ(bottoms[80], -1);
  EXPECT_EQ(bottoms[220], -1);
}

TEST(ThinUprights, DisabledFindsNone) {
  ThinUprightOptions options;
  options.enabled = false;
  const EdgeMap edges = DetectEdges(Bar(150, 157, 40, 179));
  EXPECT_TRUE(FindThinUprights(edges.edges, edges.dx, edges.dy, AllFloor(), kScale, options).empty());
}

TEST(ThinUprights, BadOptionsThrow) {
  const EdgeMap edges = DetectEdges(Floor());
  ThinUprightOptions options;
  options.max_width_px = 0;
  EXPECT_THROW(FindThinUprights(edges.edges, edges.dx, edges.dy, AllFloor(), kScale, options), InputError);
  EXPECT_THROW(FindThinUprights(edges.edges, edges.dx, edges.dy, cv::Mat(), kScale), InputError);
}

TEST(ThinUprights, ARenderedMetalLegOnCarpetIsFoundAtItsFoot) {
  // The legs world from its second station, facing the table: its 30 mm grey
  // metal leg 0.71 m away stands on a grey carpet in front of the wall. With
  // the webcam's noise and JPEG the floor model's colour range is wide enough
  // to take the leg for floor.
  Scene scene = LoadWorld("legs");
  PrepareSceneTextures(scene, 1);
  const Renderer renderer(scene);
  const RobotParams robot = CleanRobot("rovio-a");
  const Pose2D pose{0.805, -0.243, -16.77 * 3.14159265358979323846 / 180.0};
  FrameLight light;
  light.direction = scene.lighting.direction;
  const RenderedFrame frame = renderer.Render(robot, Head::kDown, pose, light, RenderOptions{}, 1);
  // The webcam's JPEG, at rovio synth's quality.
  std::vector<uchar> bytes;
  cv::imencode(".jpg", frame.image, bytes, {cv::IMWRITE_JPEG_QUALITY, SynthOptions{}.jpeg_quality});
  const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  // The leg's columns: where the truth's row is well below the wall's (the median).
  std::vector<double> sorted = frame.truth.row_px;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double wall_row = sorted[sorted.size() / 2];
  std::vector<int> leg_columns;
  for (int u = 0; u < robot.width; ++u) {
    if (frame.truth.row_px[u] > wall_row + 40.0) leg_columns.push_back(u);
  }
  ASSERT_GE(leg_columns.size(), 15u);
  const MapperOptions mapper;
  const EdgeMap edges = DetectEdges(image, mapper.edges);
  const auto found = [&](bool uprights) {
    WeakEdgeOptions weak = mapper.weak_edges;
    weak.uprights.enabled = uprights;
    const WeakEdgeRows rows = LowestContactRows(image, edges, 0, weak, true);
    int at_foot = 0;
    for (int u : leg_columns) at_foot += std::abs(rows.row_px[u] - frame.truth.row_px[u]) <= 2.0;
    return at_foot;
  };
  // Without the upright test the floor model takes the leg for floor and the
  // columns read the wall behind it. With it, the columns next to the side the
  // edge map kept read the leg's foot (its shaded side is lost on the carpet),
  // at least 10 of its columns (a third of the leg).
  EXPECT_LE(found(false), static_cast<int>(leg_columns.size()) / 4);
  EXPECT_GE(found(true), 10);
}

}  // namespace
}  // namespace rovio
