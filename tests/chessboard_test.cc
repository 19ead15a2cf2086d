// OpenCV's own lens calibration on the synthetic chessboard set recovers the
// true intrinsics of the robot that rendered it.

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <iostream>

#include "core/dataset.h"
#include "core/robot_params.h"
#include "datasets/synth.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

struct Calibration {
  cv::Matx33d K;
  cv::Mat distortion;
  double rms = 0.0;
  int views = 0;
};

Calibration CalibrateWithOpenCv(const Dataset& dataset) {
  const Board board = *dataset.board;
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) object.emplace_back(c * board.square_m, r * board.square_m, 0.0f);
  }
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> images;
  cv::Size size;
  for (const Frame* frame : dataset.FramesOfSet("chessboard")) {
    const cv::Mat grey = cv::imread(dataset.PathOf(frame->image), cv::IMREAD_GRAYSCALE);
    size = grey.size();
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(grey, cv::Size(board.cols, board.rows), corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      continue;
    }
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
    objects.push_back(object);
    images.push_back(corners);
  }
  Calibration result;
  result.views = static_cast<int>(images.size());
  if (result.views < 3) return result;
  cv::Mat K, distortion;
  std::vector<cv::Mat> rvecs, tvecs;
  result.rms = cv::calibrateCamera(objects, images, size, K, distortion, rvecs, tvecs);
  result.K = cv::Matx33d(K);
  result.distortion = distortion;
  return result;
}

void ExpectIntrinsicsRecovered(const std::string& robot, bool clean) {
  const fs::path dir = fs::temp_directory_path() / ("rovio_chessboard_" + robot + (clean ? "_clean" : "_noisy"));
  fs::remove_all(dir);
  SynthOptions options;
  options.robot = robot;
  options.sets = {"chessboard"};
  options.clean = clean;
  options.quiet = true;
  options.seed = 7;
  Synthesize(dir.string(), options);
  const Dataset dataset = LoadDataset(dir.string());
  const RobotParams truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  ASSERT_TRUE(dataset.board.has_value());
  EXPECT_GE(dataset.FramesOfSet("chessboard").size(), 12u);

  const Calibration calibration = CalibrateWithOpenCv(dataset);
  ASSERT_GE(calibration.views, 12) << "the board must be found in (nearly) every frame";
  // 3x3 supersampling places a corner to about 1/6 px; noise and JPEG add to that.
  EXPECT_LT(calibration.rms, clean ? 0.2 : 0.35) << "reprojection RMS, px";
  std::cout << robot << (clean ? " clean" : " noisy") << ": rms " << calibration.rms << " px, fx " << calibration.K(0, 0)
            << " (" << truth.camera.fx << "), fy " << calibration.K(1, 1) << " (" << truth.camera.fy << "), cx "
            << calibration.K(0, 2) << " (" << truth.camera.cx << "), cy " << calibration.K(1, 2) << " (" << truth.camera.cy
            << "), k1 " << calibration.distortion.at<double>(0) << " (" << truth.camera.distortion[0] << ")\n";
  const double tolerance = 0.005;  // 0.5 %
  EXPECT_NEAR(calibration.K(0, 0), truth.camera.fx, tolerance * truth.camera.fx) << robot;
  EXPECT_NEAR(calibration.K(1, 1), truth.camera.fy, tolerance * truth.camera.fy) << robot;
  EXPECT_NEAR(calibration.K(0, 2), truth.camera.cx, tolerance * truth.camera.cx) << robot;
  EXPECT_NEAR(calibration.K(1, 2), truth.camera.cy, tolerance * truth.camera.cy) << robot;
  if (!clean) {
    // The lens's main radial term comes back with its sign and size.
    EXPECT_NEAR(calibration.distortion.at<double>(0), truth.camera.distortion[0], 0.03) << robot;
  }
  fs::remove_all(dir);
}

TEST(ChessboardSetTest, OpenCvCalibrationRecoversCleanIntrinsics) { ExpectIntrinsicsRecovered("rovio-a", true); }

TEST(ChessboardSetTest, OpenCvCalibrationRecoversNoisyDistortedIntrinsics) {
  ExpectIntrinsicsRecovered("rovio-b", false);
}

}  // namespace
}  // namespace rovio
