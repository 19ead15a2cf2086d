// Shape checks of colour blobs (core/target_shape.h) on silhouettes drawn by
// hand: a cone on its plate passes the cone rule, a chair (front and side), a
// box and an upside-down cone do not; a tag seen at an angle passes the quad
// rule, a ragged blob, a triangle and a long banner do not. The size checks
// against hand-computed expectations, and the rules' JSON round trip.

#include "core/target_shape.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/color_table.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

cv::Mat Canvas() { return cv::Mat::zeros(240, 240, CV_8UC1); }

void Polygon(cv::Mat& mask, const std::vector<cv::Point>& points) {
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{points}, cv::Scalar(255));
}

// A truncated cone 100 px high from a 70 px base to a 10 px top, standing on an 86 px plate.
cv::Mat Cone() {
  cv::Mat m = Canvas();
  Polygon(m, {{85, 60}, {95, 60}, {125, 160}, {55, 160}});
  cv::rectangle(m, cv::Point(47, 160), cv::Point(133, 170), cv::Scalar(255), cv::FILLED);
  return m;
}

ShapeVerdict Check(const cv::Mat& mask, const std::string& class_name, BlobBorders borders = {}) {
  return CheckBlobShape(mask, DefaultShapeRules(class_name), borders);
}

TEST(ConeShape, AConeOnItsPlateIsAccepted) {
  const ShapeVerdict v = Check(Cone(), "cone");
  EXPECT_TRUE(v.accepted) << v.reason;
  // Top quarter (rows 60..87 of the cone: about 10..29 px) against the bottom quarter (the plate and the base).
  EXPECT_LT(v.measures["top_width_ratio"].get<double>(), 0.4);
  EXPECT_NEAR(v.measures["offset"].get<double>(), 0.0, 0.02);
}

TEST(ConeShape, AnUpsideDownConeDoesNotNarrowUpward) {
  cv::Mat flipped;
  cv::flip(Cone(), flipped, 0);
  const ShapeVerdict v = Check(flipped, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("does not narrow upward", 0) == 0) << v.reason;
}

TEST(ConeShape, ABoxIsRejected) {
  cv::Mat m = Canvas();
  cv::rectangle(m, cv::Point(60, 70), cv::Point(150, 180), cv::Scalar(255), cv::FILLED);
  const ShapeVerdict v = Check(m, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("does not narrow upward", 0) == 0) << v.reason;
  EXPECT_NEAR(v.measures["top_width_ratio"].get<double>(), 1.0, 1e-9);
}

TEST(ConeShape, AChairSeenFromTheSideIsRejected) {
  // Its back (a thin upright) on its seat: narrow above a wide base, but an L, not a cone.
  cv::Mat m = Canvas();
  cv::rectangle(m, cv::Point(60, 40), cv::Point(70, 150), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Point(60, 150), cv::Point(170, 162), cv::Scalar(255), cv::FILLED);
  const ShapeVerdict v = Check(m, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_LT(v.measures["solidity"].get<double>(), 0.5);
}

TEST(ConeShape, AChairSeenFromTheFrontIsRejected) {
  // Its back as wide as its seat.
  cv::Mat m = Canvas();
  cv::rectangle(m, cv::Point(60, 40), cv::Point(160, 130), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Point(55, 130), cv::Point(165, 145), cv::Scalar(255), cv::FILLED);
  const ShapeVerdict v = Check(m, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("does not narrow upward", 0) == 0) << v.reason;
}

TEST(ConeShape, ALeaningTriangleIsNotUpright) {
  // A triangle whose tip is 60 px right of its base's middle: its top quarter's middle is about 0.9 of the base's
  // width off the base's middle.
  cv::Mat m = Canvas();
  Polygon(m, {{150, 40}, {120, 160}, {60, 160}});
  const ShapeVerdict v = Check(m, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("not upright", 0) == 0) << v.reason;
}

TEST(ConeShape, ACutTopMustStillNarrow) {
  // The lower half of the cone, cut by the image's top edge: it narrows (passes), a box cut the same way does not.
  const cv::Mat lower = Cone().rowRange(110, 171);
  EXPECT_TRUE(Check(lower, "cone", {false, false, true, false}).accepted);
  cv::Mat box = Canvas();
  cv::rectangle(box, cv::Point(60, 0), cv::Point(150, 100), cv::Scalar(255), cv::FILLED);
  EXPECT_FALSE(Check(box, "cone", {false, false, true, false}).accepted);
}

TEST(ConeShape, ATinyBlobIsTooSmallToJudge) {
  cv::Mat m = Canvas();
  cv::rectangle(m, cv::Point(10, 10), cv::Point(14, 13), cv::Scalar(255), cv::FILLED);  // 4 rows
  const ShapeVerdict v = Check(m, "cone");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("too small", 0) == 0) << v.reason;
}

TEST(ConeShape, HeightAgainstTheConeStandingThere) {
  const ShapeRules rules = DefaultShapeRules("cone");  // size ratio 0.6 .. 1.6
  ShapeVerdict fits;
  CheckConeHeight(100.0, 110.0, false, rules, fits);
  EXPECT_TRUE(fits.accepted);
  EXPECT_NEAR(fits.measures["size_ratio"].get<double>(), 100.0 / 110.0, 1e-12);
  ShapeVerdict tall;  // a chair's seat seen as a cone: its "base" is far behind it on the floor
  CheckConeHeight(200.0, 60.0, false, rules, tall);
  EXPECT_FALSE(tall.accepted);
  EXPECT_TRUE(tall.reason.rfind("implausible size", 0) == 0) << tall.reason;
  ShapeVerdict small;
  CheckConeHeight(30.0, 100.0, false, rules, small);
  EXPECT_FALSE(small.accepted);
  ShapeVerdict cut;  // the same with its top cut by the image: only a lower bound, not too small
  CheckConeHeight(30.0, 100.0, true, rules, cut);
  EXPECT_TRUE(cut.accepted);
}

TEST(TagShape, ATagSeenAtAnAngleIsAccepted) {
  // A 120 x 90 tag turned about 40 degrees: a trapezoid 92 px wide, 90 px high on the near side, 76 on the far one.
  cv::Mat m = Canvas();
  Polygon(m, {{60, 60}, {152, 68}, {152, 144}, {60, 150}});
  const ShapeVerdict v = Check(m, "tag");
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_NEAR(v.measures["aspect"].get<double>(), 93.0 / 84.0, 0.05);
}

TEST(TagShape, ARaggedBlobIsRejected) {
  // A star: far from convex.
  cv::Mat m = Canvas();
  std::vector<cv::Point> star;
  for (int k = 0; k < 10; ++k) {
    const double r = k % 2 ? 30 : 90, a = k * CV_PI / 5;
    star.emplace_back(120 + r * std::cos(a), 120 + r * std::sin(a));
  }
  Polygon(m, star);
  const ShapeVerdict v = Check(m, "tag");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("not convex enough", 0) == 0) << v.reason;
}

TEST(TagShape, ATriangleAndADiscAreNotQuadrilaterals) {
  cv::Mat triangle = Canvas();
  Polygon(triangle, {{40, 180}, {200, 180}, {120, 40}});
  EXPECT_FALSE(Check(triangle, "tag").accepted);
  cv::Mat disc = Canvas();
  cv::circle(disc, {120, 120}, 80, cv::Scalar(255), cv::FILLED);
  const ShapeVerdict v = Check(disc, "tag");
  EXPECT_FALSE(v.accepted) << v.measures.dump();
}

TEST(TagShape, ALongBannerHasTheWrongAspect) {
  cv::Mat m = Canvas();
  cv::rectangle(m, cv::Point(10, 100), cv::Point(229, 140), cv::Scalar(255), cv::FILLED);  // 220 x 41
  const ShapeVerdict v = Check(m, "tag");
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason.rfind("width / height", 0) == 0) << v.reason;
  EXPECT_NEAR(v.measures["aspect"].get<double>(), 220.0 / 41.0, 0.05);
}

TEST(TagShape, ALocatedFaceTargetLargerThanATagIsRejected) {
  const ShapeRules rules = DefaultShapeRules("tag");  // longer side 0.05 .. 0.35 m
  ShapeVerdict tag, poster;
  CheckFaceSize(0.12, 0.09, false, rules, tag);
  CheckFaceSize(0.6, 0.28, false, rules, poster);
  EXPECT_TRUE(tag.accepted);
  EXPECT_FALSE(poster.accepted);
  EXPECT_TRUE(poster.reason.rfind("too large", 0) == 0) << poster.reason;
  // A 2 cm print on a wall is too small, unless an image edge cuts it (its visible part may be small).
  ShapeVerdict print, cut;
  CheckFaceSize(0.02, 0.015, false, rules, print);
  CheckFaceSize(0.02, 0.015, true, rules, cut);
  EXPECT_FALSE(print.accepted);
  EXPECT_TRUE(cut.accepted);
}

TEST(ShapeRulesJson, OldFilesGetTheClassDefaultsAndNewOnesRoundTrip) {
  // A "targets" entry without "shape" (an older parameter file) keeps the class's default rule.
  const Json old_section = {{"kind", "floor"}, {"footprint", "square"}, {"footprint_m", 0.207}, {"min_area_px", 30}};
  ColorsSection section;
  section.table = ColorTable({"cone", "tag"}, 2, std::vector<uint8_t>(64, 0));
  Json json = ColorsSectionToJson(section);
  json["targets"] = {{"cone", old_section}};
  const ColorsSection read = ColorsSectionFromJson(json, "old.json");
  EXPECT_EQ(read.TargetParams("cone").shape.rule, ShapeRule::kCone);
  ASSERT_TRUE(read.TargetParams("cone").shape.height_m.has_value());
  EXPECT_DOUBLE_EQ(*read.TargetParams("cone").shape.height_m, 0.315);

  // Changed rules survive writing and reading.
  ColorsSection changed = read;
  changed.targets["cone"].shape.max_top_width_ratio = 0.55;
  changed.targets["cone"].shape.min_size_ratio = 0.5;
  changed.targets["tag"] = DefaultTargetParams("tag");
  changed.targets["tag"].shape.max_aspect = 3.0;
  const ColorsSection again = ColorsSectionFromJson(ColorsSectionToJson(changed), "new.json");
  EXPECT_DOUBLE_EQ(again.TargetParams("cone").shape.max_top_width_ratio, 0.55);
  EXPECT_DOUBLE_EQ(again.TargetParams("cone").shape.min_size_ratio, 0.5);
  EXPECT_DOUBLE_EQ(again.TargetParams("tag").shape.max_aspect, 3.0);

  // A field of another rule is an error naming it.
  json["targets"] = {{"tag", {{"kind", "face"}, {"shape", {{"rule", "quad"}, {"max_lean", 0.2}}}}}};
  const InputError e = ThrowsInputError([&] { ColorsSectionFromJson(json, "bad.json"); });
  EXPECT_TRUE(std::string(e.what()).find("colors.targets.tag.shape") != std::string::npos) << e.what();
}

}  // namespace
}  // namespace rovio
