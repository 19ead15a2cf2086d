#include "datasets/label_regions.h"

#include <algorithm>
#include <cmath>

namespace rovio {

void FillPolygonByCentres(cv::Mat& mask, const std::vector<cv::Point2d>& points) {
  CV_Assert(mask.type() == CV_8UC1);
  if (points.size() < 3) return;
  double min_y = points[0].y, max_y = points[0].y;
  for (const cv::Point2d& p : points) {
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const int first_row = std::max(0, static_cast<int>(std::floor(min_y - 0.5)));
  const int last_row = std::min(mask.rows - 1, static_cast<int>(std::ceil(max_y)));
  std::vector<double> crossings;
  for (int row = first_row; row <= last_row; ++row) {
    const double yc = row + 0.5;
    crossings.clear();
    for (size_t i = 0; i < points.size(); ++i) {
      const cv::Point2d& a = points[i];
      const cv::Point2d& b = points[(i + 1) % points.size()];
      if ((a.y <= yc) == (b.y <= yc)) continue;  // half-open: a vertex on the line counts once
      crossings.push_back(a.x + (yc - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::sort(crossings.begin(), crossings.end());
    uint8_t* line = mask.ptr<uint8_t>(row);
    for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
      // Pixels whose centre x + 0.5 lies in [left, right).
      const int from = std::max(0, static_cast<int>(std::ceil(crossings[k] - 0.5)));
      const int to = std::min(mask.cols, static_cast<int>(std::ceil(crossings[k + 1] - 0.5)));
      if (from < to) std::fill(line + from, line + to, uint8_t{255});
    }
  }
}

double PolygonArea(const std::vector<cv::Point2d>& points) {
  double twice = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d& a = points[i];
    const cv::Point2d& b = points[(i + 1) % points.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * std::abs(twice);
}

}  // namespace rovio
