#pragma once

// Shape checks of colour blobs: colour alone cannot tell a cone from an orange
// chair, nor a tag from a green poster. Each class of the parameter file's
// "colors" section may carry a shape rule (docs/colors.md, "Shape checks"):
//
//  - "cone": an upright silhouette that narrows upward over a wider base: the
//    mean width of its top quarter of rows at most `max_top_width_ratio` of its
//    widest row (`max_cut_top_width_ratio` when the image's top edge cuts it:
//    what is in view must still narrow; the widest row, not the bottom one,
//    because a base plate seen corner-on ends in a point), upright over its
//    base (`max_offset`: the top quarter's middle at most this share of the
//    widest row away from that row's middle; an L such as a chair's back on
//    its seat, about 0.45, fails), convex enough (`min_solidity`: pixels / convex hull;
//    the plate's corners make a cone's about 0.7), and, where the image's
//    geometry is known and its base is in view, as tall as a cone of
//    `height_m` standing where its base meets the flat floor (observed /
//    expected height within `size_ratio`, only the upper bound when its top is
//    cut; checked by core/target_finding.h, which has the camera).
//  - "quad": a convex quadrilateral (`min_solidity`; the hull reduced to four
//    corners covers the blob: pixels / quadrilateral within [min_quad_fill,
//    1 / min_quad_fill]) whose width / height lies in `aspect` (foreshortening
//    included), and, when located on the base of its face, its longer side in
//    [min_size_m, max_size_m] (a poster is larger, the print on a wall far
//    behind smaller; the lower bound only when no image edge cuts it; checked
//    by core/target_finding.h).
//  - "none": every blob of the class is accepted.
//
// A check that the visible part cannot decide (cut by a side: no offset; the
// top cut: no lower size bound) is passed, not failed: a target half in view is
// still a target. A blob fewer than `min_rows` rows high or wide is too small to
// judge and is rejected.

#include <opencv2/core.hpp>

#include <optional>
#include <string>

#include "core/json_fields.h"

namespace rovio {

enum class ShapeRule { kNone, kCone, kQuad };
const char* ShapeRuleName(ShapeRule rule);  // "none" / "cone" / "quad"

struct ShapeRules {
  ShapeRule rule = ShapeRule::kNone;
  int min_rows = 6;  // a blob fewer rows high or columns wide is too small to judge: rejected
  double min_solidity = 0.6;
  // cone
  double max_top_width_ratio = 0.7;
  double max_cut_top_width_ratio = 0.9;
  double max_offset = 0.4;
  std::optional<double> height_m;  // the cone's height above the floor (tip); unset: no size check
  double min_size_ratio = 0.6, max_size_ratio = 1.6;
  // quad
  double min_quad_fill = 0.75;
  double min_aspect = 0.3, max_aspect = 2.2;
  std::optional<double> min_size_m, max_size_m;  // a located face target's longer side; unset: no check
};

// "cone" for class "cone" (height 0.315 m: the synthetic cone on its plate, a
// common 30 cm traffic cone), "quad" for "tag" (longer side 0.05 .. 0.35 m), "none" otherwise.
ShapeRules DefaultShapeRules(const std::string& class_name);

// `f` is the value of a class's "shape": every field optional, defaults from
// `defaults` (or of the rule it names, when another than the default's).
ShapeRules ShapeRulesFromJson(const JsonFields& f, const ShapeRules& defaults);
Json ShapeRulesToJson(const ShapeRules& rules);

// Which sides of the image a blob touches.
struct BlobBorders {
  bool left = false, right = false, top = false, bottom = false;
};

struct ShapeVerdict {
  bool accepted = true;
  std::string reason;  // why it was rejected (empty when accepted)
  Json measures = Json::object();  // the measured quantities, by rule field name
};

// The rule's checks on one blob's own pixels: `mask` is CV_8UC1, non-zero on the
// blob only (any size; a crop around the blob is fine, `borders` say where the image ends).
ShapeVerdict CheckBlobShape(const cv::Mat& mask, const ShapeRules& rules, const BlobBorders& borders);

// The size checks, once the caller knows the geometry: a cone's observed height
// in pixels against the height a cone of rules.height_m would have there; a face
// target's larger side in metres against rules.max_size_m. Each adds its
// measure and, when out of range, rejects `verdict` with a reason.
// `cut`: an edge of the image cuts the blob, so its observed height is only a lower bound.
void CheckConeHeight(double observed_px, double expected_px, bool cut, const ShapeRules& rules,
                     ShapeVerdict& verdict);
void CheckFaceSize(double width_m, double height_m, bool cut, const ShapeRules& rules, ShapeVerdict& verdict);

}  // namespace rovio
