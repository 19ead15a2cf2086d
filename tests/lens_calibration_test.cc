// Lens calibration (calib/lens_calibration.h and `rovio intrinsics`) against
// independent references: OpenCV's own sample calibration of the real left*.jpg
// photographs, and the synthetic chessboard set's true intrinsics. Also the ROS
// camera_info file and bad input (board never found: an error, no file).

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

#include "calib/lens_calibration.h"
#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "tests/command_line_util.h"
#include "tests/dataset_cache.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// OpenCV's sample photographs, shipped in tests/data/opencv-chessboard (see its
// SOURCE.txt), so these tests run, never skip, on every machine set up by the README.
fs::path PhotosDir() { return SourceDir() / "tests" / "data" / "opencv-chessboard"; }

#define REQUIRE_PHOTOS()                                                                    \
  ASSERT_TRUE(fs::exists(PhotosDir() / "left01.jpg"))                                       \
      << "OpenCV's chessboard photographs are missing from " << PhotosDir()               \
      << " (they are part of the repository)"

// OpenCV's reference for these photographs: samples/data/left_intrinsics.yml in
// the opencv/opencv repository (13 views, board 9x6, square 0.025, flags 2 =
// CALIB_FIX_ASPECT_RATIO with aspectRatio 1), written by its calibration sample
// (samples/cpp/calibration.cpp: findChessboardCorners, cornerSubPix with an
// 11 px half-window, calibrateCamera).
struct OpenCvReference {
  double f = 5.3591573396163199e+02;
  double cx = 3.4228315473308373e+02;
  double cy = 2.3557082909788173e+02;
  double distortion[5] = {-2.6637260909660682e-01, -3.8588898922304653e-02, 1.7831947042852964e-03,
                          -2.8122100441115472e-04, 2.3839153080878486e-01};
  double rms = 3.9259098975581364e-01;
  double per_view[13] = {1.92965463e-01, 1.18204820e+00, 1.73180386e-01, 1.93417311e-01, 1.59574091e-01,
                         1.79683909e-01, 2.30989486e-01, 2.41952404e-01, 2.96267658e-01, 1.67184874e-01,
                         2.02002615e-01, 3.81039530e-01, 1.74401343e-01};
};

std::vector<std::string> LeftPhotos() {
  std::vector<std::string> paths;
  for (const char* n : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    paths.push_back((PhotosDir() / ("left" + std::string(n) + ".jpg")).string());
  }
  return paths;
}

std::string Quoted(const std::vector<std::string>& paths) {
  std::string text;
  for (const std::string& p : paths) text += " " + ShellQuote(p);
  return text;
}

class IntrinsicsCli : public CommandLineTest {
 protected:
  IntrinsicsCli() : CommandLineTest("rovio_lens_test") {}

  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    REQUIRE_PHOTOS();
  }

  // CAMERA.yaml parsed by OpenCV's YAML reader (which wants its directive first).
  cv::FileStorage ReadCameraInfo(const fs::path& path) {
    return cv::FileStorage("%YAML:1.0\n---\n" + ReadText(path), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  }
};

std::vector<double> Numbers(const cv::FileNode& node) {
  std::vector<double> values;
  for (auto it = node.begin(); it != node.end(); ++it) values.push_back(static_cast<double>(*it));
  return values;
}

// Run the way OpenCV's sample was (one focal length, 11 px sub-pixel window),
// `rovio intrinsics` gives OpenCV's published numbers. The tolerances are those
// of the calibration itself, not of the code: calibrateCamera's own standard
// deviations on this set are 1.4 px for f and 1.4-1.6 px for cx, cy, and the
// corner detector differs between OpenCV releases (the reference predates 4.6),
// so f within 0.1 % (0.54 px), cx, cy within 0.5 px, the RMS within 0.03 px
// and each view's error within 0.1 px (its worst view, left02, above 1 px there
// and here).
TEST_F(IntrinsicsCli, ReproducesOpenCvSampleCalibrationOfTheLeftPhotographs) {
  const OpenCvReference ref;
  const fs::path out = dir_ / "left.json";
  const CommandResult r = Run("intrinsics --board 9x6 --square 0.025 --fix-aspect-ratio --subpix-window 11 --out '" +
                              out.string() + "' --quiet" + Quoted(LeftPhotos()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet: " << r.err;
  EXPECT_NE(r.out.find("RMS reprojection error"), std::string::npos) << r.out;
  std::cout << r.out;

  const Json json = ReadJsonFile(out.string());
  const Json& camera = json.at("camera");
  EXPECT_NEAR(camera.at("fx").get<double>(), ref.f, 0.001 * ref.f);
  EXPECT_DOUBLE_EQ(camera.at("fx").get<double>(), camera.at("fy").get<double>());
  EXPECT_NEAR(camera.at("cx").get<double>(), ref.cx, 0.5);
  EXPECT_NEAR(camera.at("cy").get<double>(), ref.cy, 0.5);
  // The lens's strong barrel term; the higher terms trade off against each other.
  EXPECT_NEAR(camera.at("distortion")[0].get<double>(), ref.distortion[0], 0.01);
  EXPECT_NEAR(json.at("rms_px").get<double>(), ref.rms, 0.03);
  ASSERT_EQ(json.at("views").size(), 13u);
  for (size_t v = 0; v < 13; ++v) {
    EXPECT_NEAR(json.at("views")[v].at("rms_px").get<double>(), ref.per_view[v], 0.1) << "view " << v;
  }
  EXPECT_TRUE(json.at("board_not_found").empty());
  EXPECT_EQ(json.at("image").at("width"), 640);
  EXPECT_EQ(json.at("image").at("height"), 480);
}

// The default (both focal lengths, a window sized to the corner spacing)
// agrees with the reference within its uncertainty, and fits the corners
// better: the 11 px window overlaps neighbouring corners where the board is
// small (left02), which is what made that view's error 1.2 px.
TEST_F(IntrinsicsCli, DefaultCalibrationAgreesAndFitsTheCornersBetter) {
  const OpenCvReference ref;
  const fs::path out = dir_ / "camera.json";
  const CommandResult r = Run("intrinsics --out '" + out.string() + "'" + Quoted(LeftPhotos()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("[13/13]"), std::string::npos) << "progress on stderr: " << r.err;
  std::cout << r.out;
  const Json json = ReadJsonFile(out.string());
  const Json& camera = json.at("camera");
  // 1 % of f (5.4 px, about 4 of calibrateCamera's standard deviations) and 3 px:
  // the reference's uncertainty, widened for the other corner window.
  EXPECT_NEAR(camera.at("fx").get<double>(), ref.f, 0.01 * ref.f);
  EXPECT_NEAR(camera.at("fy").get<double>(), ref.f, 0.01 * ref.f);
  EXPECT_NEAR(camera.at("cx").get<double>(), ref.cx, 3.0);
  EXPECT_NEAR(camera.at("cy").get<double>(), ref.cy, 3.0);
  EXPECT_LT(json.at("rms_px").get<double>(), ref.rms);
  EXPECT_LT(json.at("views")[1].at("rms_px").get<double>(), 0.5) << "left02";
  EXPECT_GT(json.at("standard_errors").at("fx").get<double>(), 0.0);

  // The ROS camera_info next to it, with the same numbers.
  const fs::path yaml = dir_ / "camera.yaml";
  ASSERT_TRUE(fs::exists(yaml));
  cv::FileStorage info = ReadCameraInfo(yaml);
  ASSERT_TRUE(info.isOpened());
  EXPECT_EQ(static_cast<int>(info["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(info["image_height"]), 480);
  EXPECT_EQ(static_cast<std::string>(info["camera_name"]), "rovio");
  EXPECT_EQ(static_cast<std::string>(info["distortion_model"]), "plumb_bob");
  const double fx = camera.at("fx"), fy = camera.at("fy"), cx = camera.at("cx"), cy = camera.at("cy");
  const std::vector<double> K = Numbers(info["camera_matrix"]["data"]);
  ASSERT_EQ(K.size(), 9u);
  EXPECT_EQ(static_cast<int>(info["camera_matrix"]["rows"]), 3);
  const std::vector<double> expected_K = {fx, 0, cx, 0, fy, cy, 0, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(K[i], expected_K[i], 1e-6 * std::max(1.0, std::abs(expected_K[i])));
  const std::vector<double> D = Numbers(info["distortion_coefficients"]["data"]);
  ASSERT_EQ(D.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(D[i], camera.at("distortion")[i].get<double>(), 1e-9);
  EXPECT_EQ(Numbers(info["rectification_matrix"]["data"]), (std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  const std::vector<double> P = Numbers(info["projection_matrix"]["data"]);
  ASSERT_EQ(P.size(), 12u);
  EXPECT_EQ(static_cast<int>(info["projection_matrix"]["cols"]), 4);
  EXPECT_NEAR(P[0], fx, 1e-6 * fx);
  EXPECT_NEAR(P[6], cy, 1e-6 * cy);
  EXPECT_EQ(P[10], 1.0);
}

TEST_F(IntrinsicsCli, BoardNeverFoundIsAnErrorAndWritesNothing) {
  // Photographs without a board: a smooth gradient and noise.
  std::vector<std::string> images;
  for (int k = 0; k < 3; ++k) {
    cv::Mat image(480, 640, CV_8UC1);
    cv::randu(image, 0, 255 / (k + 1));
    const fs::path path = dir_ / ("blank" + std::to_string(k) + ".png");
    cv::imwrite(path.string(), image);
    images.push_back(path.string());
  }
  const fs::path out = dir_ / "camera.json";
  const CommandResult r = RunBadInput("intrinsics --quiet --out '" + out.string() + "'" + Quoted(images));
  EXPECT_NE(r.err.find("board: the 9x6 chessboard (inner corners) was found in 0 of 3 images"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_ / "camera.yaml"));
}

TEST_F(IntrinsicsCli, WrongBoardSizeIsNotFound) {
  const fs::path out = dir_ / "camera.json";
  const std::vector<std::string> photos = {LeftPhotos()[0], LeftPhotos()[2], LeftPhotos()[4]};
  const CommandResult r = Run("intrinsics --quiet --board 8x5 --out '" + out.string() + "'" + Quoted(photos));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("8x5 chessboard"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(IntrinsicsCli, UnreadableImageAndBadBoardAreNamed) {
  const fs::path out = dir_ / "camera.json";
  const fs::path missing = dir_ / "missing.jpg";
  CommandResult r = Run("intrinsics --quiet --out '" + out.string() + "' '" + missing.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "rovio: " + missing.string() + ": no such image file\n");
  const fs::path text = dir_ / "notes.jpg";
  WriteText(text, "not a JPEG\n");
  r = Run("intrinsics --quiet --out '" + out.string() + "' '" + text.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "rovio: " + text.string() + ": cannot read the image (not an image)\n");
  r = Run("intrinsics --quiet --board 9by6 --out '" + out.string() + "'" + Quoted(LeftPhotos()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--board: expected COLSxROWS"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// --- The library on the synthetic chessboard set --------------------------------------------------

// The noisy, distorted rovio-b chessboard set (rendered once per build tree):
// the library's calibration recovers the robot's true intrinsics to the same
// tolerances tests/chessboard_test.cc holds raw OpenCV to (0.5 %, k1 within 0.03).
TEST(LensCalibrationSynthetic, RecoversRovioBTrueIntrinsics) {
  SynthOptions options;
  options.robot = "rovio-b";
  options.sets = {"chessboard"};
  options.seed = 7;
  const Dataset dataset = LoadDataset(CachedDataset("chessboard-rovio-b-noisy-seed7", options));
  const RobotParams truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  std::vector<std::string> images;
  for (const Frame* frame : dataset.FramesOfSet("chessboard")) images.push_back(dataset.PathOf(frame->image));
  ASSERT_TRUE(dataset.board.has_value());
  LensOptions lens;
  lens.quiet = true;
  const LensCalibration c = CalibrateLens(images, *dataset.board, lens);
  std::cout << "rovio-b: " << c.views.size() << " views, rms " << c.rms_px << " px, fx " << c.camera.fx << " ("
            << truth.camera.fx << "), fy " << c.camera.fy << " (" << truth.camera.fy << "), cx " << c.camera.cx
            << " (" << truth.camera.cx << "), cy " << c.camera.cy << " (" << truth.camera.cy << "), k1 "
            << c.camera.distortion[0] << " (" << truth.camera.distortion[0] << ")\n";
  EXPECT_GE(c.views.size(), 12u);
  EXPECT_EQ(c.views.size() + c.board_not_found.size(), images.size());
  EXPECT_EQ(c.width, truth.width);
  EXPECT_EQ(c.height, truth.height);
  EXPECT_NEAR(c.camera.fx, truth.camera.fx, 0.005 * truth.camera.fx);
  EXPECT_NEAR(c.camera.fy, truth.camera.fy, 0.005 * truth.camera.fy);
  EXPECT_NEAR(c.camera.cx, truth.camera.cx, 0.005 * truth.camera.cx);
  EXPECT_NEAR(c.camera.cy, truth.camera.cy, 0.005 * truth.camera.cy);
  EXPECT_NEAR(c.camera.distortion[0], truth.camera.distortion[0], 0.03);
  // Truth within a few of the calibration's own standard errors.
  EXPECT_LT(std::abs(c.camera.fx - truth.camera.fx), 5 * c.standard_errors.fx + 0.5);
  EXPECT_LT(c.rms_px, 0.35);
}

TEST(LensCalibrationBadInput, NoImagesAndBadBoard) {
  InputError e = ThrowsInputError([] { CalibrateLens({}, Board{}, {}); });
  EXPECT_EQ(e.field(), "IMAGES");
  REQUIRE_PHOTOS();
  Board board;
  board.cols = 1;
  e = ThrowsInputError([&] { CalibrateLens(LeftPhotos(), board, {}); });
  EXPECT_EQ(e.field(), "board");
}

TEST(LensCalibrationBadInput, ImagesOfDifferentSizes) {
  REQUIRE_PHOTOS();
  const fs::path small = fs::temp_directory_path() / ("rovio_lens_small_" + std::to_string(getpid()) + ".png");
  cv::imwrite(small.string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  LensOptions options;
  options.quiet = true;
  const InputError e = ThrowsInputError([&] { CalibrateLens({LeftPhotos()[0], small.string()}, Board{}, options); });
  EXPECT_EQ(e.file(), small.string());
  EXPECT_NE(e.problem().find("320x240"), std::string::npos) << e.what();
  fs::remove(small);
}

}  // namespace
}  // namespace rovio
