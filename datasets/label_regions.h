#pragma once

// What a labelling tool says about one image, whatever the tool: labelled
// polygons (LabelMe, COCO polygons) and labelled rasters (COCO RLE, mask
// files), rasterised into one 0/255 mask per class (docs/dataset.md, "Importing").

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rovio {

// The largest label coordinate (pixels, either sign) the importers accept: far
// beyond any image, well within int when rasterised.
inline constexpr double kMaxLabelCoordinate = 1e6;

struct LabelledPolygon {
  std::string label;
  std::vector<cv::Point2d> points;  // pixel coordinates: pixel (i, j) covers [i, i+1) x [j, j+1)
};

struct LabelledRaster {
  std::string label;
  cv::Mat mask;        // CV_8UC1, nonzero inside
  std::string origin;  // where it came from, for messages (a file, or file: field)
};

struct ImageLabels {
  std::string image;   // the image's file name as the labels give it
  std::string origin;  // the label file (and field), for messages
  int width = 0;       // the image size the labels were drawn on; 0 when not given
  int height = 0;
  std::vector<LabelledPolygon> polygons;
  std::vector<LabelledRaster> rasters;
};

// Sets (to 255) every pixel of `mask` whose centre lies inside the polygon
// (even-odd rule): a mask's pixel count is the polygon's area to within its
// boundary's rounding. (cv::fillPoly also sets every pixel its outline
// touches: a 100 x 80 rectangle gives 101 x 81 pixels.)
void FillPolygonByCentres(cv::Mat& mask, const std::vector<cv::Point2d>& points);

// The polygon's area by the shoelace formula.
double PolygonArea(const std::vector<cv::Point2d>& points);

}  // namespace rovio
