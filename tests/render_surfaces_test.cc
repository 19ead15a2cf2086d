// Floors and walls of the synthetic rooms, measured on rendered pixels and
// texture maps: grout lines of tiled floors at the tile pitch, hardwood seams
// at the plank width, walls with and without a baseboard, and rugs, which are
// floor: the column truth looks across them. Expected rows and columns come from
// the pinhole camera worked out by hand (the same formula as
// render_geometry_test's FaceBaseRowTest).

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/texture.h"
#include "tests/render_test_util.h"

namespace rovio {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// Camera of a head with no yaw, roll or lateral offset, pitched down by p at
// height h: a floor point X ahead of the camera and Y to its left is at
//   u = cx - fx Y / (cos p X + sin p h),  v = cy + fy (cos p h - sin p X) / (cos p X + sin p h),
// and a point at height z on a face X ahead at v = cy + fy tan(atan((h - z) / X) - p).
struct PinholeView {
  double fx, fy, cx, cy, h, p;

  explicit PinholeView(const RobotParams& robot, Head head = Head::kDown)
      : fx(robot.camera.fx), fy(robot.camera.fy), cx(robot.camera.cx), cy(robot.camera.cy),
        h(robot.head(head).height_m), p(robot.head(head).pitch_deg * kDegree) {}

  // The floor distance X seen at row v (the inverse of FloorRow).
  double FloorDistance(double v) const {
    const double t = (v - cy) / fy;
    return h * (std::cos(p) - t * std::sin(p)) / (t * std::cos(p) + std::sin(p));
  }
  double FloorRow(double X) const {
    return cy + fy * (std::cos(p) * h - std::sin(p) * X) / (std::cos(p) * X + std::sin(p) * h);
  }
  double FloorColumn(double X, double Y) const { return cx - fx * Y / (std::cos(p) * X + std::sin(p) * h); }
  double FaceRow(double X, double z) const { return cy + fy * std::tan(std::atan((h - z) / X) - p); }
};

// Centre of the dark line nearest `expected` in a profile: the middle of its
// two edges, each where the profile crosses halfway between the line's
// darkest value and the surface on that side (the window's end there), so the
// slightly different tiles either side of a line do not pull it their way.
double DarkCentre(const std::vector<float>& profile, double expected, int half_window) {
  const int c = static_cast<int>(std::lround(expected));
  const int lo = std::max(0, c - half_window), hi = std::min(static_cast<int>(profile.size()) - 1, c + half_window);
  const int m = static_cast<int>(std::min_element(profile.begin() + lo, profile.begin() + hi + 1) - profile.begin());
  const float left_level = 0.5f * (profile[m] + profile[lo]), right_level = 0.5f * (profile[m] + profile[hi]);
  int i = m;
  while (i > lo && profile[i] < left_level) --i;  // profile[i] >= level > profile[i + 1]
  const double left = i + (profile[i] - left_level) / (profile[i] - profile[i + 1]);
  int j = m;
  while (j < hi && profile[j] < right_level) ++j;  // profile[j - 1] < level <= profile[j]
  const double right = j - (profile[j] - right_level) / (profile[j] - profile[j - 1]);
  return 0.5 * (left + right);
}

Json PlainMaterial(double grey) { return {{"texture", "plain"}, {"colors", {{grey, grey, grey}}}}; }

// A floor of `floor` and a plain grey room far enough away not to be seen
// near the image's bottom; no shadows unless `contact_shadow`.
Json FloorScene(const Json& materials, const std::string& floor, const Json& objects, double contact_shadow = 0.0) {
  Json all = materials;
  all["room_grey"] = PlainMaterial(0.3);
  Json list = Json::array({{{"type", "room"}, {"x_m", {-2.0, 8.0}}, {"y_m", {-5.0, 5.0}}, {"material", "room_grey"}}});
  for (const Json& o : objects) list.push_back(o);
  return {{"format", "rovio-scene"},
          {"version", 1},
          {"name", "surfaces"},
          {"materials", all},
          {"floor", {{"material", floor}}},
          {"lighting", {{"contact_shadow", contact_shadow}, {"under_shadow", 0.0}}},
          {"objects", list}};
}

// --- Tiles --------------------------------------------------------------------------------------

TEST(TilesTexture, MapHoldsAWholeNumberOfTiles) {
  // 1024 texels of the asked-for 2 mm are 2.048 m, 6.83 tiles of 0.3 m: the
  // map holds 7 tiles, so its texel is 7 x 0.3 / 1024 m and the grout repeats seamlessly.
  Material m;
  m.name = "t";
  m.texture = "tiles";
  m.colors = {cv::Vec3f(0.6f, 0.6f, 0.6f), cv::Vec3f(0.1f, 0.1f, 0.1f)};
  m.texel_m = 0.002;
  m.tile_m = 0.3;
  const auto texture = Texture::Generate(m, 3);
  ASSERT_TRUE(texture);
  EXPECT_NEAR(texture->texel_m(), 0.00205078125, 1e-9);
  EXPECT_EQ(texture->level(0).cols, 1024);
}

TEST(TilesTexture, GroutLinesLieAtTheTilePitchInTheImage) {
  // Tiles of 0.2 m with 15 mm grout. The robot stands at (0, 0.1): the image's
  // centre column runs down the middle of a row of tiles, grout lines across
  // it at world x = 0.2 n, and along it at world y = 0 and 0.2.
  const Json materials = {{"test_tiles",
                           {{"texture", "tiles"},
                            {"texel_m", 0.002},
                            {"tile_m", 0.2},
                            {"grout_m", 0.015},
                            {"colors", {{0.85, 0.85, 0.85}, {0.15, 0.15, 0.15}}}}}};
  Renderer renderer(SceneFromJson(FloorScene(materials, "test_tiles", Json::array()), "test:tiles"));
  const RobotParams robot = CleanRobot("rovio-a");
  const double forward = robot.down.forward_m;
  const RenderedFrame frame = renderer.Render(robot, Head::kDown, Pose2D{0.0, 0.1, 0.0}, FrameLight{}, ExactOptions(), 1);
  const cv::Mat1f grey = Grey(frame.image);
  const PinholeView view(robot);

  // Across the centre column: lines at X = 0.2 n - forward, n = 2..5 (X 0.36..0.96 m).
  const int u = static_cast<int>(std::floor(robot.camera.cx));
  std::vector<float> column(grey.rows);
  for (int v = 0; v < grey.rows; ++v) column[v] = grey(v, u);
  for (int n = 2; n <= 5; ++n) {
    const double X = 0.2 * n - forward;
    const double expected = view.FloorRow(X);
    const int half = std::max(3, static_cast<int>(0.3 * (view.FloorRow(X - 0.2) - expected)));
    EXPECT_NEAR(DarkCentre(column, expected, std::min(half, 12)), expected, 0.3) << "line x = " << 0.2 * n;
    // Grout is dark, the tile halfway to the next line bright.
    EXPECT_LT(column[std::lround(expected)] + 40.0f, column[std::lround(view.FloorRow(X - 0.1))]) << "line x = " << 0.2 * n;
  }

  // Along the row nearest halfway between the lines x = 0.6 and 0.8: lines at y = 0 and 0.2, Y = -0.1 and 0.1.
  const int v = static_cast<int>(std::lround(view.FloorRow(0.7 - forward)));
  const double X = view.FloorDistance(v);
  std::vector<float> row(grey.cols);
  for (int c = 0; c < grey.cols; ++c) row[c] = grey(v, c);
  for (double Y : {-0.1, 0.1}) {
    const double expected = view.FloorColumn(X, Y);
    EXPECT_NEAR(DarkCentre(row, expected, 25), expected, 0.3) << "line y = " << 0.1 + Y;
  }
  // The pitch in pixels: 0.2 m at this distance.
  EXPECT_NEAR(view.FloorColumn(X, -0.1) - view.FloorColumn(X, 0.1), robot.camera.fx * 0.2 / (X * std::cos(view.p) + view.h * std::sin(view.p)),
              1e-9);
}

// --- Planks -------------------------------------------------------------------------------------

TEST(PlanksTexture, SeamsRunAlongEveryPlankEdgeAndEndsAreStaggered) {
  Material m;
  m.name = "oak";
  m.texture = "planks";
  m.colors = {cv::Vec3f(0.5f, 0.3f, 0.15f), cv::Vec3f(0.35f, 0.2f, 0.1f)};
  m.texel_m = 0.002;
  m.plank_m = 0.1;
  m.grout_m = 0.004;
  const auto texture = Texture::Generate(m, 5);
  ASSERT_TRUE(texture);
  // 1024 texels of 2 mm hold 20.48 planks of 0.1 m: 20 planks, texel 2 / 1024 m.
  EXPECT_NEAR(texture->texel_m(), 20 * 0.1 / 1024, 1e-12);
  const auto luminance = [&](double s, double t) {
    const cv::Vec3f c = texture->Sample(static_cast<float>(s), static_cast<float>(t), 0.0005f);
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  };
  const double plank = 0.3 * 0.5 + 0.7 * 0.35;  // about the grain's luminance; seams are 0.3 x the darker colour

  // Across the planks (along t): the median over 16 places along s is dark only
  // at the long seams, t = 0.1 n (within half the seam and one texel).
  std::vector<double> dark_t;
  for (double t = 0.0; t < 1.0; t += 0.0005) {
    std::vector<double> across;
    for (int k = 0; k < 16; ++k) across.push_back(luminance(0.23 * k + 0.011, t));
    std::nth_element(across.begin(), across.begin() + 8, across.end());
    if (across[8] < 0.5 * plank) dark_t.push_back(t);
  }
  ASSERT_FALSE(dark_t.empty());
  for (double t : dark_t) EXPECT_LE(std::abs(t - 0.1 * std::round(t / 0.1)), 0.002 + texture->texel_m()) << "t " << t;
  for (int n = 1; n < 10; ++n) {
    EXPECT_TRUE(std::any_of(dark_t.begin(), dark_t.end(), [&](double t) { return std::abs(t - 0.1 * n) < 0.002; }))
        << "no seam at t = " << 0.1 * n;
  }

  // Along the middle of two neighbouring planks: end seams between 0.3 and 2 m
  // apart over the map's 4 m repeat, at other places in the two rows.
  const double repeat = 2048 * texture->texel_m();
  std::vector<std::vector<double>> ends(2);
  for (int row = 0; row < 2; ++row) {
    bool in_seam = false;
    for (double s = 0.0; s < repeat; s += 0.0005) {
      const bool dark = luminance(s, 0.05 + 0.1 * row) < 0.5 * plank;
      if (dark && !in_seam) ends[row].push_back(s);
      in_seam = dark;
    }
    ASSERT_GE(ends[row].size(), 2u) << "row " << row;
    for (size_t i = 0; i < ends[row].size(); ++i) {
      const double next = i + 1 < ends[row].size() ? ends[row][i + 1] : ends[row][0] + repeat;
      EXPECT_GT(next - ends[row][i], 0.3) << "row " << row;
      EXPECT_LT(next - ends[row][i], 2.0) << "row " << row;
    }
  }
  EXPECT_NE(ends[0], ends[1]);
}

// --- Baseboards ---------------------------------------------------------------------------------

// Median grey of the wall 0.8 m ahead between heights z0 and z1, over 200 columns.
double WallBand(const cv::Mat1f& grey, const PinholeView& view, double X, double z0, double z1) {
  const int top = static_cast<int>(std::ceil(view.FaceRow(X, z1))), bottom = static_cast<int>(std::floor(view.FaceRow(X, z0)));
  std::vector<float> values;
  const int cx = static_cast<int>(view.cx);
  for (int v = top; v <= bottom; ++v) {
    for (int u = cx - 100; u <= cx + 100; ++u) values.push_back(grey(v, u));
  }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

cv::Mat1f RenderWall(const Json& baseboard_m) {
  Json paint = {{"texture", "wall"},
                {"texel_m", 0.005},
                {"feature_density", 0},  // no posters, outlets or door: paint and baseboard only
                {"colors", {{0.8, 0.8, 0.8}, {0.1, 0.1, 0.1}}}};
  if (!baseboard_m.is_null()) paint["baseboard_m"] = baseboard_m;
  const RobotParams robot = CleanRobot("rovio-a");
  const double face_x = robot.down.forward_m + 0.8;
  const Json wall = {{"type", "box"}, {"center", {face_x + 0.05, 0.0}}, {"size_m", {0.1, 6.0, 1.5}}, {"material", "paint"}};
  Renderer renderer(SceneFromJson(FloorScene({{"paint", paint}, {"floor_grey", PlainMaterial(0.3)}}, "floor_grey", Json::array({wall})),
                                  "test:wall"));
  return Grey(renderer.Render(robot, Head::kDown, Pose2D{}, FrameLight{}, ExactOptions(), 1).image);
}

TEST(WallTexture, DefaultBaseboardIsAnEightCentimetreDarkBand) {
  const PinholeView view(CleanRobot("rovio-a"));
  const cv::Mat1f grey = RenderWall(nullptr);
  const double paint = WallBand(grey, view, 0.8, 0.12, 0.18);
  // Dark below 7.5 cm (the top 5 mm is the lighter lip), paint above 8 cm.
  EXPECT_LT(WallBand(grey, view, 0.8, 0.01, 0.07), 0.35 * paint);
  EXPECT_GT(WallBand(grey, view, 0.8, 0.09, 0.11), 0.9 * paint);
}

TEST(WallTexture, ZeroBaseboardLeavesNoDarkBand) {
  const PinholeView view(CleanRobot("rovio-a"));
  const cv::Mat1f grey = RenderWall(0.0);
  const double paint = WallBand(grey, view, 0.8, 0.12, 0.18);
  EXPECT_NEAR(WallBand(grey, view, 0.8, 0.01, 0.07), paint, 0.06 * paint);
  EXPECT_NEAR(WallBand(grey, view, 0.8, 0.07, 0.12), paint, 0.06 * paint);
}

TEST(WallTexture, TallBaseboardReachesItsHeight) {
  const PinholeView view(CleanRobot("rovio-a"));
  const cv::Mat1f grey = RenderWall(0.15);
  const double paint = WallBand(grey, view, 0.8, 0.16, 0.19);
  EXPECT_LT(WallBand(grey, view, 0.8, 0.02, 0.14), 0.35 * paint);
  EXPECT_GT(paint, 120.0);  // the paint (sRGB 0.8 under the default light) is well lit
}

// --- Rugs ---------------------------------------------------------------------------------------

// A red rug with a blue border lying x 0.4..1.0, y -0.5..0.5 on a grey floor,
// and a white face at x = 1.3 behind it.
Scene RugScene() {
  const Json materials = {{"red", {{"texture", "plain"}, {"colors", {{0.8, 0.1, 0.1}}}}},
                          {"blue", {{"texture", "plain"}, {"colors", {{0.1, 0.1, 0.8}}}}},
                          {"white", PlainMaterial(0.95)},
                          {"floor_grey", PlainMaterial(0.3)}};
  const Json objects = {{{"type", "rug"},
                         {"center", {0.7, 0.0}},
                         {"size_m", {0.6, 1.0}},
                         {"material", "red"},
                         {"border_material", "blue"},
                         {"border_m", 0.05}},
                        {{"type", "box"}, {"center", {1.35, 0.0}}, {"size_m", {0.1, 6.0, 1.0}}, {"material", "white"}}};
  return SceneFromJson(FloorScene(materials, "floor_grey", objects, 0.45), "test:rug");
}

TEST(Rug, IsNoObstacleInTheSceneTruth) {
  const Scene scene = RugScene();
  EXPECT_EQ(scene.shapes.size(), 5u);  // four walls and the face
  const Json truth = SceneTruthJson(scene);
  EXPECT_EQ(truth["obstacles"].size(), 5u);
  for (const Json& o : truth["obstacles"]) EXPECT_NE(o["label"], "rug");
  ASSERT_EQ(truth["floor_patches"].size(), 1u);
  EXPECT_EQ(truth["floor_patches"][0]["label"], "rug");
  EXPECT_EQ(truth["floor_patches"][0]["object"], 4);  // after the room's four walls
}

TEST(Rug, ColumnTruthLooksAcrossTheRugToTheFaceBehindIt) {
  const RobotParams robot = CleanRobot("rovio-a");
  const double forward = robot.down.forward_m;
  Renderer renderer(RugScene());
  const RenderedFrame frame = renderer.Render(robot, Head::kDown, Pose2D{}, FrameLight{}, ExactOptions(), 1);
  const PinholeView view(robot);
  // The face's base is 1.3 - forward ahead of the camera; the rug's far edge
  // (1.0 - forward) would be some 15 rows lower.
  const double face = 1.3 - forward;
  const double expected = view.FaceRow(face, 0.0);
  ASSERT_GT(view.FloorRow(1.0 - forward) - expected, 10.0);
  for (int u : {60, 200, static_cast<int>(robot.camera.cx), 450, 580}) {
    EXPECT_NEAR(frame.truth.row_px[u], expected, 1e-3) << "column " << u;
    EXPECT_EQ(frame.truth.label[u], "box") << "column " << u;
  }
  const int cx = static_cast<int>(robot.camera.cx);
  // range_m is horizontal from the camera centre; at the centre column straight ahead.
  EXPECT_NEAR(frame.truth.range_m[cx], face, 1e-4 * face);

  // The rug is drawn: red in its middle, blue in its near border (x 0.40..0.45).
  const cv::Vec3b middle = frame.image.at<cv::Vec3b>(static_cast<int>(std::lround(view.FloorRow(0.7 - forward))), cx);
  EXPECT_GT(middle[2], middle[1] + 60) << "BGR " << middle;
  const cv::Vec3b border = frame.image.at<cv::Vec3b>(static_cast<int>(std::lround(view.FloorRow(0.425 - forward))), cx);
  EXPECT_GT(border[0], border[1] + 60) << "BGR " << border;

  // No contact shadow at its edge: the floor 2..4 cm past the rug (where a
  // contact shadow would darken it by 0.45 exp(-0.03 / 0.035), a fifth) is as
  // bright as the floor 0.2 m from the face (0.45 exp(-0.2 / 0.035), 0.15 %).
  const cv::Mat1f grey = Grey(frame.image);
  const int past_edge = static_cast<int>(std::lround(view.FloorRow(1.03 - forward)));
  const int open_floor = static_cast<int>(std::lround(view.FloorRow(1.1 - forward)));
  ASSERT_LE(past_edge + 0.5, view.FloorRow(1.0 - forward));  // the whole pixel is past the rug
  EXPECT_NEAR(grey(past_edge, cx), grey(open_floor, cx), 1.0);
}

}  // namespace
}  // namespace rovio
