#pragma once

// Target finding, the first paper's section III after the classifier: every
// pixel is classified with the parameter file's colour table (one lookup), each
// class's mask is cleaned up (an opening drops specks, a closing fills pinholes),
// its connected components become blobs (centroid, box, area, bottom row), and
// each blob is located in the robot frame through the camera model and the head
// pose (core/bearing.h HeadRays, core/ranging.h FloorRangeOfRay: the flat-floor
// model), the way its class's "targets" entry says (core/color_table.h):
//
//  - floor targets (a cone): the blob's lowest pixel in each column is the near
//    edge of its footprint on the floor (z = 0). Footprint "point": the floor
//    point under the blob's centroid column. "circle"/"square": the footprint's
//    centre lies on the ray of the blob's symmetry axis (the azimuth of the
//    midpoints of its rows, which is the bearing of a vertical axis); a circle
//    of the given diameter, or a square of the given side at the orientation
//    that fits the lower outline best, is slid along that ray onto the outline.
//    The position is the centre on the floor.
//  - face targets (a tag on a box): a vertical face seen in one image has no
//    range by itself. What can honestly be measured is the base of the face
//    below the target: the obstacle boundary (the lowest edge, as the mapper
//    finds it, on the image with the targets' own pixels filled in from their
//    surroundings) in the target's columns gives floor points of the face's
//    bottom edge, a line through them gives the face's vertical plane, and the
//    target's pixels are intersected with that plane. The position is the
//    target's centre (x, y and its height z). Columns whose boundary is the
//    image's edge or lies below another target (a cone in front) do not count.
//    When the base is not in view and the class has center_height_m, the
//    centroid ray meets that height instead.
//
// A blob that cannot be located says why (`problem`), e.g. its base is cut by
// the image's bottom edge, or its outline does not fit one footprint (two
// cones touching in the image). docs/colors.md has the details and the accuracy.
//
// Before it is located each blob's shape is checked against its class's rule
// (core/target_shape.h: a cone narrows upward over a wider base, upright, and is
// as tall as a cone standing where its base meets the floor; a tag is a convex
// quadrilateral of the expected aspect and size): colour alone cannot tell a
// cone from an orange chair. A rejected blob stays in `targets`, not accepted,
// not located, with the reason.
//
// Images of any size are classified; positions (and the size checks, which need
// the same geometry) only for images of the parameter file's size.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <vector>

#include "core/bearing.h"
#include "core/color_table.h"
#include "core/edge_boundary.h"
#include "core/json_fields.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "core/target_shape.h"

namespace rovio {

struct TargetFindingOptions {
  int open_px = 3;   // square opening of each class mask (1 = none)
  int close_px = 3;  // square closing after it (1 = none)
  // Face targets: the obstacle boundary in their columns (the mapper's edge
  // finder with the strongest colour channel, docs/obstacle_finding.md).
  EdgeBoundaryOptions base_edges = [] {
    EdgeBoundaryOptions o;
    o.edges.channels = EdgeChannels::kLargestChannel;
    return o;
  }();
  int face_margin_px = 2;           // columns dropped at each side of a face target (its blurred edges)
  int min_base_columns = 4;         // fewer columns with a base below the target: no base
  double min_base_fraction = 0.3;   // nor fewer than this share of the target's columns
  double max_base_jump_px = 3.0;    // base rows further than this from their median are another object
  double square_step_deg = 0.5;     // orientation grid of the square footprint fit
  double max_outline_rms_px = 1.5;  // a worse footprint fit is not one target
};

struct Blob {
  std::string class_name;
  int label = 0;  // the colour table's label of the class
  int area_px = 0;
  cv::Point2d centroid_px;
  cv::Rect box;
  double bottom_row_px = 0.0;  // lower border of the lowest pixel (its row + 0.5)
  bool touches_left = false, touches_right = false, touches_top = false, touches_bottom = false;
};

struct Target {
  Blob blob;
  // Whether its shape passed its class's checks (core/target_shape.h); a
  // rejected blob is never located and says why in `rejected_because`.
  bool accepted = true;
  std::string rejected_because;
  Json shape = Json::object();  // the shape measures
  bool located = false;
  std::string method;   // "floor point" | "floor circle" | "floor square" | "face base" | "face height"
  std::string problem;  // why it is not located (empty when located)
  // Robot frame (x forward, y left, z up, origin on the floor at the rotation
  // centre): the footprint's centre on the floor, or the face target's centre.
  Eigen::Vector3d position_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double distance_m = std::numeric_limits<double>::quiet_NaN();   // horizontal, from the rotation centre
  double bearing_deg = std::numeric_limits<double>::quiet_NaN();  // of the position, counter-clockwise
  // RMS distance of the outline's floor points from the fitted footprint, or of
  // the base points from the face line; NaN for a point footprint or a height fix.
  double fit_rms_m = std::numeric_limits<double>::quiet_NaN();
  // Face targets located from the base: the target's width and height on the face.
  double width_m = std::numeric_limits<double>::quiet_NaN();
  double height_m = std::numeric_limits<double>::quiet_NaN();
  // The pixels the position came from: a floor target's lower outline, a face
  // target's base (for overlays; empty when not located).
  std::vector<cv::Point2d> base_px;
};

struct TargetFindingResult {
  cv::Mat labels;               // CV_8UC1 table labels, one lookup per pixel (before clean-up)
  cv::Mat cleaned;              // the same after each class's opening and closing
  std::vector<Target> targets;  // in order of class, then blob area (largest first)
  cv::Mat blob_ids;             // CV_32SC1: i + 1 where targets[i]'s blob is, 0 elsewhere
  cv::Mat accepted;             // CV_8UC1: the class label on the pixels of accepted targets, 0 elsewhere
  // False when the image is not of the parameter file's size: no positions, no size checks.
  bool geometry = true;
};

class TargetFinder {
 public:
  // Throws InputError for an empty colour table or morphology sizes below 1.
  TargetFinder(const RobotParams& params, ColorsSection colors, TargetFindingOptions options = {});

  // `bgr`: a CV_8UC3 image taken with `head`, of any size; only one of the
  // parameter file's size gets positions and size checks (result.geometry).
  // `boundary_rows`: the obstacle boundary per column (NaN: none) if the caller
  // already has it, e.g. the mapper; otherwise it is computed, with the targets
  // masked out, when a face target needs it. Throws InputError for an image of
  // another type, or boundary rows of another width.
  TargetFindingResult Find(const cv::Mat& bgr, Head head, const std::vector<double>* boundary_rows = nullptr) const;

  const ColorsSection& colors() const { return colors_; }
  const RobotParams& params() const { return params_; }

 private:
  // The cone height check: the blob's height against a cone of the class's height standing at its base.
  void CheckFloorSize(Head head, const ShapeRules& rules, Target& target) const;
  void LocateFloor(const cv::Mat& components, int id, Head head, const TargetClassParams& p, Target& target) const;
  void LocateFace(const cv::Mat& components, int id, Head head, const TargetClassParams& p,
                  const std::vector<double>& boundary_rows, const cv::Mat& cleaned, Target& target) const;

  RobotParams params_;
  ColorsSection colors_;
  TargetFindingOptions options_;
  HeadRays rays_down_;
  HeadRays rays_up_;
  FlatFloorRanging floor_down_;
  FlatFloorRanging floor_up_;
};

// One call per image: the lead's entry point for maps.
TargetFindingResult FindTargets(const cv::Mat& bgr, Head head, const ColorsSection& colors, const RobotParams& params,
                                const TargetFindingOptions& options = {},
                                const std::vector<double>* boundary_rows = nullptr);

// {"class", "accepted", "rejected_because", "located", "method", "problem", "position_m": [x, y, z], "distance_m",
//  "bearing_deg", "fit_rms_m", "width_m", "height_m", "blob": {"area_px",
//  "centroid_px": [u, v], "box_px": [x, y, w, h], "bottom_row_px", "touches_border"},
//  "shape": {measures}} (NaN values are null).
Json TargetToJson(const Target& target);

}  // namespace rovio
