#include "datasets/calibration_placement.h"

#include <algorithm>
#include <cmath>

namespace rovio {
namespace {

// One vertical face of a box standing on the floor.
struct Face {
  Eigen::Vector2d a, b;    // ends on the floor plan
  Eigen::Vector2d normal;  // outwards, unit
  double width_m = 0.0;
  int object = 0;
};

std::vector<Face> FloorFaces(const Scene& world, const CalibrationPlacementOptions& options) {
  std::vector<Face> faces;
  for (const Shape& shape : world.shapes) {
    if (shape.kind != ShapeKind::kBox || shape.z0 > 0.01 || shape.z1 - shape.z0 < options.min_face_height_m) continue;
    if (!options.obstacle.empty() && world.objects[shape.object].label != options.obstacle) continue;
    const std::vector<Eigen::Vector2d> outline = ShapeFootprint(shape);  // counter-clockwise
    for (size_t i = 0; i < outline.size(); ++i) {
      Face face;
      face.a = outline[i];
      face.b = outline[(i + 1) % outline.size()];
      const Eigen::Vector2d along = face.b - face.a;
      face.width_m = along.norm();
      if (face.width_m < options.min_face_width_m) continue;
      face.normal = Eigen::Vector2d(along.y(), -along.x()) / face.width_m;
      face.object = shape.object;
      faces.push_back(face);
    }
  }
  // The widest first: walls before boxes.
  std::stable_sort(faces.begin(), faces.end(), [](const Face& x, const Face& y) { return x.width_m > y.width_m; });
  return faces;
}

bool InsideBounds(const Scene& world, const Eigen::Vector2d& p) {
  return (p.array() >= world.bounds_min.array()).all() && (p.array() <= world.bounds_max.array()).all();
}

// Nothing but the face stands in the strip from behind the robot to the face:
// every sample point is at least as far from all obstacles as from the face
// (or than a few centimetres).
bool CorridorClear(const Scene& world, const Eigen::Vector2d& base, const Eigen::Vector2d& normal, double length_m,
                   const CalibrationPlacementOptions& options) {
  constexpr double kStep = 0.04, kNear = 0.05;
  const Eigen::Vector2d side(-normal.y(), normal.x());
  for (double s = kStep / 2; s <= length_m; s += kStep) {
    for (double l = -options.corridor_half_width_m; l <= options.corridor_half_width_m + 1e-9; l += kStep) {
      const Eigen::Vector2d q = base + s * normal + l * side;
      if (!InsideBounds(world, q) || FloorClearanceM(world, q) < std::min(s, kNear) - 1e-3) return false;
    }
  }
  return true;
}

}  // namespace

const std::vector<double>& SynthCalibrationDistancesM() {
  static const std::vector<double> distances = {0.10, 0.125, 0.15, 0.175, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45,
                                                0.50, 0.60,  0.70, 0.80,  0.90, 1.00, 1.15, 1.30, 1.45, 1.60,
                                                1.80, 2.00,  2.25, 2.50,  2.75, 3.00, 3.25, 3.50};
  return distances;
}

std::optional<CalibrationPlacement> FindCalibrationPlacement(const Scene& world, double face_ahead_m,
                                                             const CalibrationPlacementOptions& options) {
  if (!(face_ahead_m > 0.0) || !std::isfinite(face_ahead_m)) return std::nullopt;
  const double body_clear = options.body_radius_m + options.body_margin_m;
  for (const Face& face : FloorFaces(world, options)) {
    const Eigen::Vector2d along = (face.b - face.a) / face.width_m;
    const double usable = face.width_m / 2 - options.corridor_half_width_m;
    for (double slide = 0.0; slide <= usable; slide += options.slide_step_m) {
      for (double sign : {1.0, -1.0}) {
        if (slide == 0.0 && sign < 0) continue;
        const Eigen::Vector2d base = (face.a + face.b) / 2 + sign * slide * along;
        const Eigen::Vector2d centre = base + face_ahead_m * face.normal;
        if (!InsideBounds(world, centre) || FloorClearanceM(world, centre) < std::min(body_clear, face_ahead_m) - 1e-3)
          continue;
        if (!CorridorClear(world, base, face.normal, face_ahead_m + options.body_radius_m, options)) continue;
        CalibrationPlacement placement;
        placement.pose = Pose2D{centre.x(), centre.y(), std::atan2(-face.normal.y(), -face.normal.x())};
        placement.obstacle = world.objects[face.object].label;
        placement.face_ahead_m = face_ahead_m;
        return placement;
      }
    }
  }
  return std::nullopt;
}

std::optional<ChessboardHold> SampleChessboardHold(const RobotParams& robot, Head head, const Board& board, int pose,
                                                   int poses, double margin_px, std::mt19937_64& rng) {
  const auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const Eigen::Vector2d panel_size = ChessboardPanelSize(board.cols, board.rows, board.square_m);
  const double width = panel_size.x(), height = panel_size.y();
  const CameraModel camera(robot.camera, robot.width, robot.height);
  const Eigen::Isometry3d camera_to_robot = CameraToRobot(robot.head(head));
  for (int attempt = 0; attempt < 5000; ++attempt) {
    const double z = uniform(0.3, 0.6);
    const double u = uniform(0.3, 0.7) * robot.width, v = uniform(0.3, 0.7) * robot.height;
    const Eigen::Vector3d centre((u - robot.camera.cx) / robot.camera.fx * z,
                                 (v - robot.camera.cy) / robot.camera.fy * z, z);
    const double phi = 2.0 * kPi * pose / poses + DegToRad(uniform(-10, 10));
    const Eigen::Vector3d tilt_axis(std::cos(phi), std::sin(phi), 0.0);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(DegToRad(uniform(25, 50)), tilt_axis) *
                               Eigen::AngleAxisd(DegToRad(uniform(-20, 20)), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    const Eigen::Vector3d axis_u = R.col(0), axis_v = R.col(1);
    const Eigen::Vector3d origin = centre - axis_u * width / 2 - axis_v * height / 2;
    bool ok = true;
    for (const Eigen::Vector3d& corner :
         {origin, Eigen::Vector3d(origin + axis_u * width), Eigen::Vector3d(origin + axis_v * height),
          Eigen::Vector3d(origin + axis_u * width + axis_v * height)}) {
      const Eigen::Vector2d px = camera.Project(corner);
      if (corner.z() < 0.1 || px.x() < margin_px || px.y() < margin_px || px.x() > robot.width - 1 - margin_px ||
          px.y() > robot.height - 1 - margin_px || (camera_to_robot * corner).z() < 0.01) {
        ok = false;
      }
    }
    if (ok)
      return ChessboardHold{camera_to_robot * origin, camera_to_robot.linear() * axis_u,
                            camera_to_robot.linear() * axis_v};
  }
  return std::nullopt;
}

}  // namespace rovio
