#include "datasets/coco_import.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/input_limits.h"
#include "datasets/coco_rle.h"

namespace rovio {
namespace {

// A JSON id: an integer, or a string (some exporters write them so).
std::string IdOf(const JsonFields& f, const std::string& key) {
  const Json& id = f.Raw(key);
  if (id.is_number_integer()) return std::to_string(id.get<long long>());
  if (id.is_string()) return id.get<std::string>();
  f.Fail(key, "expected an integer or a string id");
}

std::vector<cv::Point2d> CocoPolygon(const Json& flat, const JsonFields& f, const std::string& field) {
  if (!flat.is_array() || flat.size() % 2 != 0 || flat.size() < 6) {
    f.Fail(field, "a polygon is [x1, y1, x2, y2, x3, y3, ...] with at least 3 points");
  }
  std::vector<cv::Point2d> points;
  for (size_t i = 0; i < flat.size(); i += 2) {
    if (!flat[i].is_number() || !flat[i + 1].is_number()) f.Fail(field, "polygon coordinates must be numbers");
    points.emplace_back(flat[i].get<double>(), flat[i + 1].get<double>());
    if (!std::isfinite(points.back().x) || !std::isfinite(points.back().y)) f.Fail(field, "must be finite");
    // Pixel coordinates: far outside any image is a broken file (and would overflow the rasteriser's ints).
    if (std::abs(points.back().x) > kMaxLabelCoordinate || std::abs(points.back().y) > kMaxLabelCoordinate) {
      f.Fail(field, "coordinate outside [-1e6, 1e6] pixels");
    }
  }
  return points;
}

cv::Mat CocoRle(const JsonFields& rle, const std::string& file) {
  const std::vector<double> size = rle.Numbers("size", 2, 1, 100000);
  const int height = static_cast<int>(size[0]), width = static_cast<int>(size[1]);
  // The mask is allocated before the runs are read: a 100000 x 100000 "size" would take 10 GB.
  if (int64_t{height} * width > kMaxImagePixels) {
    rle.Fail("size", std::to_string(height) + " x " + std::to_string(width) + " is above the limit of " +
                         std::to_string(kMaxImagePixels) + " pixels (core/input_limits.h)");
  }
  const Json& counts = rle.Raw("counts");
  std::vector<int64_t> runs;
  if (counts.is_string()) {
    runs = DecodeRleString(counts.get<std::string>(), file, rle.PathOf("counts"));
  } else if (counts.is_array()) {
    for (const Json& c : counts) {
      if (!c.is_number_integer()) rle.Fail("counts", "run lengths must be integers");
      runs.push_back(c.get<int64_t>());
    }
  } else {
    rle.Fail("counts", "expected an array of run lengths or a compressed RLE string");
  }
  return RleToMask(runs, height, width, file, rle.PathOf("counts"));
}

void AddSegmentation(const JsonFields& annotation, const std::string& label, ImageLabels& image) {
  const Json& segmentation = annotation.Raw("segmentation");
  const std::string field = annotation.PathOf("segmentation");
  if (segmentation.is_array()) {
    for (size_t i = 0; i < segmentation.size(); ++i) {
      image.polygons.push_back(
          {label, CocoPolygon(segmentation[i], annotation, "segmentation[" + std::to_string(i) + "]")});
    }
    return;
  }
  if (!segmentation.is_object()) annotation.Fail("segmentation", "expected polygons or an RLE object");
  const cv::Mat mask = CocoRle(annotation.Object("segmentation"), annotation.file());
  if (image.width > 0 && (mask.cols != image.width || mask.rows != image.height)) {
    annotation.Fail("segmentation.size", "RLE size " + std::to_string(mask.rows) + "x" + std::to_string(mask.cols) +
                                             " [h, w] differs from the image's " + std::to_string(image.height) + "x" +
                                             std::to_string(image.width));
  }
  image.rasters.push_back({label, mask, annotation.file() + ": " + field});
}

}  // namespace

bool IsCocoJson(const Json& json) {
  return json.is_object() && json.contains("images") && json.contains("annotations");
}

std::vector<ImageLabels> ParseCoco(const Json& json, const std::string& file) {
  const JsonFields top(json, file);
  std::map<std::string, std::string> category_names;
  if (top.Has("categories")) {
    for (const JsonFields& c : top.ObjectArray("categories")) category_names[IdOf(c, "id")] = c.String("name");
  }
  std::vector<ImageLabels> images;
  std::map<std::string, size_t> image_index;
  for (const JsonFields& f : top.ObjectArray("images")) {
    ImageLabels image;
    std::string name = f.String("file_name");
    for (char& c : name) c = c == '\\' ? '/' : c;
    image.image = std::filesystem::path(name).filename().string();
    image.origin = file + ": " + f.PathOf("file_name");
    image.width = f.Integer("width", 1, 100000);
    image.height = f.Integer("height", 1, 100000);
    if (!image_index.emplace(IdOf(f, "id"), images.size()).second) f.Fail("id", "duplicate image id");
    images.push_back(std::move(image));
  }
  for (const JsonFields& a : top.ObjectArray("annotations")) {
    const auto image = image_index.find(IdOf(a, "image_id"));
    if (image == image_index.end()) a.Fail("image_id", "no image has id " + IdOf(a, "image_id"));
    const std::string category = IdOf(a, "category_id");
    const auto name = category_names.find(category);
    if (name == category_names.end()) a.Fail("category_id", "no category has id " + category);
    AddSegmentation(a, name->second, images[image->second]);
  }
  return images;
}

}  // namespace rovio
