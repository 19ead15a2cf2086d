#include "apps/intrinsics_command.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calib/lens_calibration.h"
#include "core/error.h"
#include "core/output_lock.h"

namespace rovio {
namespace {

struct IntrinsicsArgs {
  std::string board = "9x6";
  double square_m = 0.025;
  std::string out;
  std::string camera_name = "rovio";
  std::vector<std::string> images;
  LensOptions options;
};

// "9x6": inner corners per row x per column.
Board ParseBoard(const std::string& text, double square_m) {
  Board board;
  board.square_m = square_m;
  const size_t x = text.find('x');
  auto parse = [&](const std::string& part, int* value) {
    const auto [ptr, error] = std::from_chars(part.data(), part.data() + part.size(), *value);
    return !part.empty() && error == std::errc() && ptr == part.data() + part.size() && *value >= 2;
  };
  if (x == std::string::npos || !parse(text.substr(0, x), &board.cols) || !parse(text.substr(x + 1), &board.rows)) {
    throw InputError("", "--board", "expected COLSxROWS inner corners (each at least 2), e.g. 9x6, got \"" + text + "\"");
  }
  return board;
}

// Fails before the slow part when the output cannot be written.
void CheckOutputPath(const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw InputError(out, "--out", "folder does not exist");
  if (fs::path(out).extension() == ".yaml") {
    throw InputError(out, "--out", "must not end in .yaml (that name is the ROS camera_info file's)");
  }
}

bool IsRosName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

std::string Summary(const LensCalibration& c, const std::string& json_path) {
  char text[512];
  std::snprintf(text, sizeof text,
                "RMS reprojection error %.4f px over %zu views (board not found in %zu)\n"
                "fx %.3f  fy %.3f  cx %.3f  cy %.3f  (px, image %dx%d)\n"
                "distortion k1 %.5f  k2 %.5f  p1 %.6f  p2 %.6f  k3 %.5f\n",
                c.rms_px, c.views.size(), c.board_not_found.size(), c.camera.fx, c.camera.fy, c.camera.cx,
                c.camera.cy, c.width, c.height, c.camera.distortion[0], c.camera.distortion[1],
                c.camera.distortion[2], c.camera.distortion[3], c.camera.distortion[4]);
  return std::string(text) + "wrote " + json_path + " and " + CameraInfoPathFor(json_path) + "\n";
}

}  // namespace

void RegisterIntrinsicsCommand(CLI::App& app) {
  auto args = std::make_shared<IntrinsicsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "intrinsics",
      "Lens calibration from chessboard photographs (OpenCV): fx, fy, cx, cy, 5 distortion coefficients, "
      "per-view reprojection errors; writes CAMERA.json and a ROS camera_info CAMERA.yaml.");
  cmd->add_option("IMAGES", args->images, "Chessboard photographs, one camera, one size")->required();
  cmd->add_option("--board", args->board, "Inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", args->square_m, "Square side, metres")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--out", args->out, "Output CAMERA.json (CAMERA.yaml is written next to it)")->required();
  cmd->add_option("--camera-name", args->camera_name, "camera_name of the ROS file")->capture_default_str();
  cmd->add_flag("--fix-aspect-ratio", args->options.fix_aspect_ratio, "Fit one focal length (fx = fy)");
  cmd->add_option("--subpix-window", args->options.subpix_half_window_px,
                  "Half-size of cornerSubPix's window, px (0: 40 % of the corner spacing, 3..11)")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  cmd->add_flag("--quiet", args->options.quiet, "No progress on stderr");
  cmd->callback([args]() {
    const Board board = ParseBoard(args->board, args->square_m);
    if (!IsRosName(args->camera_name)) {
      throw InputError("", "--camera-name", "letters, digits and _ only, got \"" + args->camera_name + "\"");
    }
    CheckOutputPath(args->out);
    const OutputLock out_lock(args->out);  // one run per output (docs/outputs.md)
    const LensCalibration calibration = CalibrateLens(args->images, board, args->options);
    WriteLensCalibration(calibration, args->out, args->camera_name);
    std::cout << Summary(calibration, args->out) << std::flush;
  });
}

}  // namespace rovio
