#include "core/target_shape.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace rovio {
namespace {

// The defaults of a rule, whatever the class.
ShapeRules RuleDefaults(ShapeRule rule) {
  ShapeRules r;
  r.rule = rule;
  if (rule == ShapeRule::kQuad) {
    r.min_solidity = 0.85;  // a quadrilateral is convex
    r.min_quad_fill = 0.75;  // small tags and tags partly hidden reach 1.3 pixels per quadrilateral
  }
  return r;
}

std::string Fixed(double value, int digits = 2) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// Pixel count of a polygon through pixel centres: its area plus the half-pixel
// rim outside it (half its perimeter, plus one for the corners), so that a
// w x h rectangle of pixels gives w h.
double PixelArea(const std::vector<cv::Point>& polygon) {
  if (polygon.empty()) return 0.0;
  return cv::contourArea(polygon) + 0.5 * cv::arcLength(polygon, true) + 1.0;
}

// Per row of the blob (top to bottom): its leftmost and rightmost pixel; rows without a pixel are skipped.
struct RowSpan {
  int y, left, right;
  int width() const { return right - left + 1; }
  double middle() const { return 0.5 * (left + right); }
};

std::vector<RowSpan> RowSpans(const cv::Mat& mask) {
  std::vector<RowSpan> spans;
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    int left = -1, right = -1;
    for (int x = 0; x < mask.cols; ++x) {
      if (!row[x]) continue;
      if (left < 0) left = x;
      right = x;
    }
    if (left >= 0) spans.push_back({y, left, right});
  }
  return spans;
}

// The outer contour of the blob (all its pieces' points, for one hull).
std::vector<cv::Point> OuterPoints(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Point> points;
  for (const auto& c : contours) points.insert(points.end(), c.begin(), c.end());
  return points;
}

double MeanWidth(const std::vector<RowSpan>& spans, size_t begin, size_t end) {
  double sum = 0.0;
  for (size_t i = begin; i < end; ++i) sum += spans[i].width();
  return end > begin ? sum / (end - begin) : 0.0;
}

void Reject(ShapeVerdict& verdict, const std::string& reason) {
  if (!verdict.accepted) return;  // the first reason is kept
  verdict.accepted = false;
  verdict.reason = reason;
}

void CheckCone(const std::vector<RowSpan>& spans, const ShapeRules& rules, const BlobBorders& borders,
               ShapeVerdict& verdict) {
  const size_t band = std::max<size_t>(1, std::lround(0.25 * spans.size()));
  const RowSpan widest = *std::max_element(spans.begin(), spans.end(),
                                           [](const RowSpan& a, const RowSpan& b) { return a.width() < b.width(); });
  const double ratio = MeanWidth(spans, 0, band) / widest.width();
  verdict.measures["top_width_ratio"] = ratio;
  // With its top cut off by the image, a cone's visible part narrows less, but it narrows (a box does not).
  const double limit = borders.top ? rules.max_cut_top_width_ratio : rules.max_top_width_ratio;
  if (ratio > limit) {
    Reject(verdict, "does not narrow upward (top width " + Fixed(ratio) + " of its widest row's, at most " +
                        Fixed(limit) + (borders.top ? " with its top cut" : "") + ")");
  }
  double top_middle = 0.0;
  for (size_t i = 0; i < band; ++i) top_middle += spans[i].middle() / band;
  const double offset = (top_middle - widest.middle()) / widest.width();
  verdict.measures["offset"] = offset;
  // Cut by a side, the widest row's middle is not the base's.
  if (!borders.left && !borders.right && std::abs(offset) > rules.max_offset) {
    Reject(verdict, "not upright over its base (its top is " + Fixed(std::abs(offset)) +
                        " of its widest row off that row's middle, at most " + Fixed(rules.max_offset) + ")");
  }
}

// The convex hull reduced to four corners: the smallest Douglas-Peucker
// tolerance that leaves at most four. Fewer than four (a triangle) or none
// found by a tenth of the perimeter: empty.
std::vector<cv::Point> QuadOfHull(const std::vector<cv::Point>& hull) {
  const double perimeter = cv::arcLength(hull, true);
  for (double fraction = 0.005; fraction <= 0.1 + 1e-9; fraction += 0.005) {
    std::vector<cv::Point> approx;
    cv::approxPolyDP(hull, approx, fraction * perimeter, true);
    if (approx.size() == 4) return approx;
    if (approx.size() < 4) return {};
  }
  return {};
}

// Width / height of a quadrilateral: the mean length of its more horizontal
// pair of opposite sides over that of the other pair (lengths edge to edge:
// one pixel more than centre to centre).
double QuadAspect(const std::vector<cv::Point>& q) {
  auto length = [&](int a, int b) { return std::hypot(q[a].x - q[b].x, q[a].y - q[b].y) + 1.0; };
  auto horizontal = [&](int a, int b) { return std::abs(q[a].x - q[b].x) / length(a, b); };
  const double pair_a = 0.5 * (length(0, 1) + length(2, 3)), pair_b = 0.5 * (length(1, 2) + length(3, 0));
  const bool a_is_width = horizontal(0, 1) + horizontal(2, 3) >= horizontal(1, 2) + horizontal(3, 0);
  return a_is_width ? pair_a / pair_b : pair_b / pair_a;
}

void CheckQuad(const std::vector<cv::Point>& hull, double pixels, const ShapeRules& rules, ShapeVerdict& verdict) {
  const std::vector<cv::Point> quad = QuadOfHull(hull);
  if (quad.empty()) {
    Reject(verdict, "its outline is not a quadrilateral");
    return;
  }
  const double fill = pixels / PixelArea(quad);
  verdict.measures["quad_fill"] = fill;
  if (fill < rules.min_quad_fill || fill > 1.0 / rules.min_quad_fill) {
    Reject(verdict, "its four corners do not cover it (pixels / quadrilateral " + Fixed(fill) + ", expected " +
                        Fixed(rules.min_quad_fill) + " to " + Fixed(1.0 / rules.min_quad_fill) + ")");
  }
  const double aspect = QuadAspect(quad);
  verdict.measures["aspect"] = aspect;
  if (aspect < rules.min_aspect || aspect > rules.max_aspect) {
    Reject(verdict, "width / height " + Fixed(aspect) + " outside " + Fixed(rules.min_aspect) + " to " +
                        Fixed(rules.max_aspect));
  }
}

}  // namespace

const char* ShapeRuleName(ShapeRule rule) {
  switch (rule) {
    case ShapeRule::kCone:
      return "cone";
    case ShapeRule::kQuad:
      return "quad";
    case ShapeRule::kNone:
      break;
  }
  return "none";
}

ShapeRules DefaultShapeRules(const std::string& class_name) {
  if (class_name == "cone") {
    ShapeRules r = RuleDefaults(ShapeRule::kCone);
    r.height_m = 0.315;
    return r;
  }
  if (class_name == "tag") {
    ShapeRules r = RuleDefaults(ShapeRule::kQuad);
    r.min_size_m = 0.05;
    r.max_size_m = 0.35;
    return r;
  }
  return RuleDefaults(ShapeRule::kNone);
}

ShapeRules ShapeRulesFromJson(const JsonFields& f, const ShapeRules& defaults) {
  const std::string name = f.ChoiceOr("rule", {"none", "cone", "quad"}, ShapeRuleName(defaults.rule));
  const ShapeRule rule = name == "cone" ? ShapeRule::kCone : name == "quad" ? ShapeRule::kQuad : ShapeRule::kNone;
  ShapeRules r = rule == defaults.rule ? defaults : RuleDefaults(rule);
  switch (rule) {
    case ShapeRule::kCone:
      f.RejectUnknownKeys({"rule", "min_rows", "min_solidity", "max_top_width_ratio", "max_cut_top_width_ratio",
                           "max_offset", "height_m", "size_ratio"});
      break;
    case ShapeRule::kQuad:
      f.RejectUnknownKeys(
          {"rule", "min_rows", "min_solidity", "min_quad_fill", "aspect", "min_size_m", "max_size_m"});
      break;
    case ShapeRule::kNone:
      f.RejectUnknownKeys({"rule"});
      return r;
  }
  r.min_rows = f.IntegerOr("min_rows", r.min_rows, 1, 100000);
  r.min_solidity = f.NumberOr("min_solidity", r.min_solidity, 0.0, 1.0);
  if (rule == ShapeRule::kCone) {
    r.max_top_width_ratio = f.NumberOr("max_top_width_ratio", r.max_top_width_ratio, 0.0, 10.0);
    r.max_cut_top_width_ratio = f.NumberOr("max_cut_top_width_ratio", r.max_cut_top_width_ratio, 0.0, 10.0);
    r.max_offset = f.NumberOr("max_offset", r.max_offset, 0.0, 100.0);
    if (f.Has("height_m")) r.height_m = f.Number("height_m", 0.001, 10.0);
    if (f.Has("size_ratio")) {
      const std::vector<double> range = f.Numbers("size_ratio", 2, 0.0, 100.0);
      if (!(range[0] < range[1])) f.Fail("size_ratio", "expected [min, max] with min < max");
      r.min_size_ratio = range[0], r.max_size_ratio = range[1];
    }
  } else {
    r.min_quad_fill = f.NumberOr("min_quad_fill", r.min_quad_fill, 0.01, 1.0);
    if (f.Has("aspect")) {
      const std::vector<double> range = f.Numbers("aspect", 2, 0.0, 1000.0);
      if (!(range[0] < range[1])) f.Fail("aspect", "expected [min, max] with min < max");
      r.min_aspect = range[0], r.max_aspect = range[1];
    }
    if (f.Has("min_size_m")) r.min_size_m = f.Number("min_size_m", 0.0, 100.0);
    if (f.Has("max_size_m")) r.max_size_m = f.Number("max_size_m", 0.001, 100.0);
    if (r.min_size_m && r.max_size_m && !(*r.min_size_m < *r.max_size_m)) {
      f.Fail("min_size_m", "must be less than max_size_m");
    }
  }
  return r;
}

Json ShapeRulesToJson(const ShapeRules& r) {
  Json json = {{"rule", ShapeRuleName(r.rule)}};
  if (r.rule == ShapeRule::kNone) return json;
  json["min_rows"] = r.min_rows;
  json["min_solidity"] = r.min_solidity;
  if (r.rule == ShapeRule::kCone) {
    json["max_top_width_ratio"] = r.max_top_width_ratio;
    json["max_cut_top_width_ratio"] = r.max_cut_top_width_ratio;
    json["max_offset"] = r.max_offset;
    if (r.height_m) json["height_m"] = *r.height_m;
    json["size_ratio"] = {r.min_size_ratio, r.max_size_ratio};
  } else {
    json["min_quad_fill"] = r.min_quad_fill;
    json["aspect"] = {r.min_aspect, r.max_aspect};
    if (r.min_size_m) json["min_size_m"] = *r.min_size_m;
    if (r.max_size_m) json["max_size_m"] = *r.max_size_m;
  }
  return json;
}

ShapeVerdict CheckBlobShape(const cv::Mat& mask, const ShapeRules& rules, const BlobBorders& borders) {
  ShapeVerdict verdict;
  if (rules.rule == ShapeRule::kNone) return verdict;
  const std::vector<RowSpan> spans = RowSpans(mask);
  verdict.measures["rows"] = spans.size();
  int columns = 0;
  for (const RowSpan& s : spans) columns = std::max(columns, s.width());
  if (static_cast<int>(spans.size()) < rules.min_rows || columns < rules.min_rows) {
    Reject(verdict, "too small to judge its shape (" + std::to_string(spans.size()) + " rows by " +
                        std::to_string(columns) + " columns, at least " + std::to_string(rules.min_rows) + " each)");
    return verdict;
  }
  const double pixels = cv::countNonZero(mask);
  std::vector<cv::Point> hull;
  cv::convexHull(OuterPoints(mask), hull);
  const double solidity = std::min(1.0, pixels / PixelArea(hull));
  verdict.measures["solidity"] = solidity;
  if (solidity < rules.min_solidity) {
    Reject(verdict, "not convex enough (pixels / convex hull " + Fixed(solidity) + ", at least " +
                        Fixed(rules.min_solidity) + ")");
  }
  if (rules.rule == ShapeRule::kCone) CheckCone(spans, rules, borders, verdict);
  if (rules.rule == ShapeRule::kQuad) CheckQuad(hull, pixels, rules, verdict);
  return verdict;
}

void CheckConeHeight(double observed_px, double expected_px, bool cut, const ShapeRules& rules,
                     ShapeVerdict& verdict) {
  if (!(expected_px > 0.0)) return;
  const double ratio = observed_px / expected_px;
  verdict.measures["size_ratio"] = ratio;
  if ((!cut && ratio < rules.min_size_ratio) || ratio > rules.max_size_ratio) {
    Reject(verdict, "implausible size for where it stands (" + Fixed(observed_px, 0) + " px high, a " +
                        Fixed(*rules.height_m, 3) + " m cone there is " + Fixed(expected_px, 0) + " px)");
  }
}

void CheckFaceSize(double width_m, double height_m, bool cut, const ShapeRules& rules, ShapeVerdict& verdict) {
  if (!std::isfinite(width_m) || !std::isfinite(height_m)) return;
  const double size = std::max(width_m, height_m);
  verdict.measures["size_m"] = size;
  if (rules.max_size_m && size > *rules.max_size_m) {
    Reject(verdict, "too large (" + Fixed(size, 3) + " m on its face, at most " + Fixed(*rules.max_size_m, 3) +
                        " m)");
  }
  if (!cut && rules.min_size_m && size < *rules.min_size_m) {
    Reject(verdict, "too small (" + Fixed(size, 3) + " m on its face, at least " + Fixed(*rules.min_size_m, 3) +
                        " m)");
  }
}

}  // namespace rovio
