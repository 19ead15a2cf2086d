#include "datasets/labelme_import.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<cv::Point2d> ShapePoints(const JsonFields& shape) {
  const Json& raw = shape.Raw("points");
  if (!raw.is_array()) shape.Fail("points", "expected an array of [x, y] points");
  std::vector<cv::Point2d> points;
  for (size_t i = 0; i < raw.size(); ++i) {
    const Json& p = raw[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
      shape.Fail("points[" + std::to_string(i) + "]", "expected [x, y] numbers");
    }
    points.emplace_back(p[0].get<double>(), p[1].get<double>());
    if (!std::isfinite(points.back().x) || !std::isfinite(points.back().y)) {
      shape.Fail("points[" + std::to_string(i) + "]", "must be finite");
    }
    // Pixel coordinates: far outside any image is a broken file (and would overflow the rasteriser's ints).
    if (std::abs(points.back().x) > kMaxLabelCoordinate || std::abs(points.back().y) > kMaxLabelCoordinate) {
      shape.Fail("points[" + std::to_string(i) + "]", "coordinate outside [-1e6, 1e6] pixels");
    }
  }
  return points;
}

// A rectangle's two opposite corners, a circle's centre and a point on it, as polygons.
std::vector<cv::Point2d> ShapePolygon(const JsonFields& shape, const std::string& type) {
  std::vector<cv::Point2d> points = ShapePoints(shape);
  if (type == "polygon") {
    if (points.size() < 3)
      shape.Fail("points", "a polygon needs at least 3 points, found " + std::to_string(points.size()));
    return points;
  }
  if (points.size() != 2) shape.Fail("points", "a " + type + " needs 2 points, found " + std::to_string(points.size()));
  const cv::Point2d a = points[0], b = points[1];
  if (type == "rectangle") return {a, {b.x, a.y}, b, {a.x, b.y}};
  const double r = std::hypot(b.x - a.x, b.y - a.y);
  std::vector<cv::Point2d> circle;
  for (int k = 0; k < 256; ++k) {
    const double t = 2.0 * kPi * k / 256;
    circle.emplace_back(a.x + r * std::cos(t), a.y + r * std::sin(t));
  }
  return circle;
}

}  // namespace

bool IsLabelmeJson(const Json& json) { return json.is_object() && json.contains("shapes"); }

ImageLabels ParseLabelme(const Json& json, const std::string& file, std::map<std::string, int>* skipped) {
  const JsonFields top(json, file);
  ImageLabels labels;
  labels.origin = file;
  labels.image = top.Has("imagePath") ? top.String("imagePath") : "";
  // Windows-written files use backslashes; only the file name matters.
  for (char& c : labels.image) c = c == '\\' ? '/' : c;
  labels.image = std::filesystem::path(labels.image).filename().string();
  if (top.Has("imageWidth") || top.Has("imageHeight")) {
    labels.width = top.Integer("imageWidth", 1, 100000);
    labels.height = top.Integer("imageHeight", 1, 100000);
  }
  for (const JsonFields& shape : top.ObjectArray("shapes")) {
    const std::string type = shape.StringOr("shape_type", "polygon");
    if (type != "polygon" && type != "rectangle" && type != "circle") {
      ++(*skipped)[type];
      continue;
    }
    const std::string label = shape.String("label");
    if (label.empty()) shape.Fail("label", "must not be empty");
    labels.polygons.push_back({label, ShapePolygon(shape, type)});
  }
  return labels;
}

}  // namespace rovio
