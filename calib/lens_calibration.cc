#include "calib/lens_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

std::vector<cv::Point3f> BoardCorners(const Board& board) {
  std::vector<cv::Point3f> corners;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      corners.emplace_back(static_cast<float>(c * board.square_m), static_cast<float>(r * board.square_m), 0.0f);
    }
  }
  return corners;
}

// Smallest distance between neighbouring corners of the detected grid, pixels.
double SmallestCornerSpacing(const std::vector<cv::Point2f>& corners, const Board& board) {
  double spacing = std::numeric_limits<double>::infinity();
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      const cv::Point2f p = corners[r * board.cols + c];
      if (c + 1 < board.cols) spacing = std::min<double>(spacing, cv::norm(p - corners[r * board.cols + c + 1]));
      if (r + 1 < board.rows) spacing = std::min<double>(spacing, cv::norm(p - corners[(r + 1) * board.cols + c]));
    }
  }
  return spacing;
}

int SubpixHalfWindow(const std::vector<cv::Point2f>& corners, const Board& board, const LensOptions& options) {
  if (options.subpix_half_window_px > 0) return options.subpix_half_window_px;
  const int automatic = static_cast<int>(std::floor(0.4 * SmallestCornerSpacing(corners, board)));
  return std::clamp(automatic, 3, 11);
}

// The board's inner corners in one image, to sub-pixel accuracy; false when the
// board is not found.
bool FindBoardCorners(const cv::Mat& grey, const Board& board, const LensOptions& options,
                      std::vector<cv::Point2f>* corners) {
  const cv::Size pattern(board.cols, board.rows);
  if (!cv::findChessboardCorners(grey, pattern, *corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE |
                                     cv::CALIB_CB_FAST_CHECK)) {
    return false;
  }
  const int half = SubpixHalfWindow(*corners, board, options);
  cv::cornerSubPix(grey, *corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 1e-4));
  return true;
}

void ValidateBoard(const Board& board) {
  if (board.cols < 2 || board.rows < 2) {
    throw InputError("", "board", "needs at least 2x2 inner corners, got " + std::to_string(board.cols) + "x" +
                                      std::to_string(board.rows));
  }
  if (!(board.square_m > 0.0) || !std::isfinite(board.square_m)) {
    throw InputError("", "square", "must be a positive length in metres");
  }
}

std::string BoardName(const Board& board) { return std::to_string(board.cols) + "x" + std::to_string(board.rows); }

std::string Number(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

std::string YamlMatrix(const std::string& key, int rows, int cols, const std::vector<double>& data) {
  std::string text = key + ":\n  rows: " + std::to_string(rows) + "\n  cols: " + std::to_string(cols) + "\n  data: [";
  for (size_t i = 0; i < data.size(); ++i) text += (i ? ", " : "") + Number(data[i]);
  return text + "]\n";
}

}  // namespace

LensCalibration CalibrateLens(const std::vector<std::string>& image_paths, const Board& board,
                              const LensOptions& options) {
  ValidateBoard(board);
  if (image_paths.empty()) throw InputError("", "IMAGES", "no chessboard images given");
  LensCalibration result;
  result.board = board;
  result.fix_aspect_ratio = options.fix_aspect_ratio;

  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size size;
  for (size_t i = 0; i < image_paths.size(); ++i) {
    const std::string& path = image_paths[i];
    // Checked first: OpenCV warns on stderr about a file it cannot open.
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) throw InputError(path, "", "no such image file");
    CheckImageSizeLimit(path);
    const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) throw InputError(path, "", "cannot read the image (not an image)");
    if (size.area() == 0) {
      size = grey.size();
    } else if (grey.size() != size) {
      throw InputError(path, "", "image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                                     ", the first image " + std::to_string(size.width) + "x" +
                                     std::to_string(size.height) + ": one camera, one size");
    }
    std::vector<cv::Point2f> corners;
    const bool found = FindBoardCorners(grey, board, options, &corners);
    if (found) {
      image_points.push_back(corners);
      result.views.push_back({path, 0.0});
    } else {
      result.board_not_found.push_back(path);
    }
    if (!options.quiet) {
      std::cerr << "intrinsics: [" << i + 1 << "/" << image_paths.size() << "] " << path
                << (found ? ": board found\n" : ": board NOT found\n");
    }
  }
  const int found = static_cast<int>(image_points.size());
  if (found < options.min_views) {
    const std::string where = image_paths.size() == 1 ? image_paths[0] : "";
    throw InputError(where, "board",
                     "the " + BoardName(board) + " chessboard (inner corners) was found in " + std::to_string(found) +
                         " of " + std::to_string(image_paths.size()) + " images; need at least " +
                         std::to_string(options.min_views));
  }

  const std::vector<std::vector<cv::Point3f>> object_points(found, BoardCorners(board));
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat distortion = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  const int flags = options.fix_aspect_ratio ? cv::CALIB_FIX_ASPECT_RATIO : 0;
  result.rms_px = cv::calibrateCamera(object_points, image_points, size, K, distortion, rvecs, tvecs,
                                      std_intrinsics, std_extrinsics, per_view, flags);
  result.width = size.width;
  result.height = size.height;
  result.camera.fx = K.at<double>(0, 0);
  result.camera.fy = K.at<double>(1, 1);
  result.camera.cx = K.at<double>(0, 2);
  result.camera.cy = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) result.camera.distortion[i] = distortion.at<double>(i);
  // stdDeviationsIntrinsics: fx, fy, cx, cy, k1, k2, p1, p2, k3, ...
  result.standard_errors.fx = std_intrinsics.at<double>(0);
  result.standard_errors.fy = std_intrinsics.at<double>(1);
  result.standard_errors.cx = std_intrinsics.at<double>(2);
  result.standard_errors.cy = std_intrinsics.at<double>(3);
  for (int i = 0; i < 5; ++i) result.standard_errors.distortion[i] = std_intrinsics.at<double>(4 + i);
  for (int v = 0; v < found; ++v) result.views[v].rms_px = per_view.at<double>(v);
  if (!options.quiet) {
    std::cerr << "intrinsics: board found in " << found << " of " << image_paths.size() << " images, RMS "
              << result.rms_px << " px\n";
  }
  return result;
}

Json LensCalibrationToJson(const LensCalibration& c) {
  auto camera_json = [](const CameraIntrinsics& k) {
    return Json{{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"distortion", k.distortion}};
  };
  Json views = Json::array();
  for (const LensView& v : c.views) views.push_back({{"image", v.image}, {"rms_px", v.rms_px}});
  return {
      {"format", "rovio-camera"},
      {"version", 1},
      {"image", {{"width", c.width}, {"height", c.height}}},
      {"board", {{"cols", c.board.cols}, {"rows", c.board.rows}, {"square_m", c.board.square_m}}},
      {"fix_aspect_ratio", c.fix_aspect_ratio},
      {"camera", camera_json(c.camera)},
      {"standard_errors", camera_json(c.standard_errors)},
      {"rms_px", c.rms_px},
      {"views", views},
      {"board_not_found", c.board_not_found},
  };
}

std::string CameraInfoYaml(const LensCalibration& c, const std::string& camera_name) {
  const CameraIntrinsics& k = c.camera;
  std::string text = "image_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) +
                     "\ncamera_name: " + camera_name + "\n";
  text += YamlMatrix("camera_matrix", 3, 3, {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1});
  text += "distortion_model: plumb_bob\n";
  text += YamlMatrix("distortion_coefficients", 1, 5, {k.distortion.begin(), k.distortion.end()});
  text += YamlMatrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  text += YamlMatrix("projection_matrix", 3, 4, {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0});
  return text;
}

std::string CameraInfoPathFor(const std::string& json_path) {
  return std::filesystem::path(json_path).replace_extension(".yaml").string();
}

void WriteLensCalibration(const LensCalibration& calibration, const std::string& json_path,
                          const std::string& camera_name) {
  const std::string yaml_path = CameraInfoPathFor(json_path);
  if (yaml_path == json_path) throw InputError(json_path, "--out", "must not end in .yaml (the ROS file's name)");
  WriteFileAtomic(yaml_path, CameraInfoYaml(calibration, camera_name));
  WriteJsonAtomic(json_path, LensCalibrationToJson(calibration));
}

}  // namespace rovio
