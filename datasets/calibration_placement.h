#pragma once

// Where a robot stands for a calibration frame in a world: square in front of
// a flat face that stands on the floor (a wall, a box's side), at a given
// distance, with clear floor between the robot and the face's base. The same
// geometry `rovio synth` builds its calibration scenes around (the face
// straight ahead of the robot), found in a world instead of built: how
// `rovio capture calibration --place-with-sim` places the simulated robot.

#include <Eigen/Geometry>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/dataset.h"
#include "core/robot_params.h"
#include "datasets/scene.h"

namespace rovio {

struct CalibrationPlacementOptions {
  double min_face_width_m = 0.5;        // faces narrower than this are not used
  double min_face_height_m = 0.2;       // ... nor lower ones (the up head must see the face above its base)
  double corridor_half_width_m = 0.25;  // floor kept clear either side of the line of sight
  double body_radius_m = 0.16;          // the robot's footprint must be clear of everything
  double body_margin_m = 0.03;
  double slide_step_m = 0.1;  // positions tried along a face, from its middle outwards
  std::string obstacle;       // only the faces of objects with this label; empty: any
};

struct CalibrationPlacement {
  Pose2D pose;                // the robot's rotation centre, facing the face square on
  std::string obstacle;       // the face's object label (e.g. "wall", "box")
  double face_ahead_m = 0.0;  // rotation centre to the face, along the robot's x
};

// The distances of `rovio synth`'s calibration set: the down camera to the
// face, 0.10 to 3.50 m.
const std::vector<double>& SynthCalibrationDistancesM();

// A pose whose rotation centre is `face_ahead_m` in front of a face of
// `world`, facing it, the robot's body and the floor in front of it clear.
// The widest faces are tried first, each from its middle outwards; nullopt
// when no face of the world allows that distance.
std::optional<CalibrationPlacement> FindCalibrationPlacement(const Scene& world, double face_ahead_m,
                                                             const CalibrationPlacementOptions& options = {});

// A chessboard panel held in front of the robot as a person holds it for a lens
// calibration: 0.3-0.6 m from the camera of `head`, its middle in the central
// part of the image, tilted 25-50 degrees, the tilt's direction going round the
// circle over `poses` views (what pins down the principal point), every corner
// at least `margin_px` inside the image of `robot`'s camera and above the floor.
// In the robot frame (the robot at the origin); nullopt when no pose fits.
struct ChessboardHold {
  Eigen::Vector3d origin;  // the panel's corner (ChessboardPanel's origin)
  Eigen::Vector3d axis_u;  // along its columns, unit
  Eigen::Vector3d axis_v;  // along its rows, unit
};
std::optional<ChessboardHold> SampleChessboardHold(const RobotParams& robot, Head head, const Board& board, int pose,
                                                   int poses, double margin_px, std::mt19937_64& rng);

}  // namespace rovio
