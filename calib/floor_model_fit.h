#pragma once

// The flat-floor pinhole fitted per head (the first paper's equation 1 with a
// pitched, distorting camera; core/ranging.h's FlatFloorRanging is its inverse):
// an obstacle's base at horizontal distance d straight ahead of a camera at
// height h, pitched down by p, shows at row
//
//     v = project(R(p)^T (d, 0, -h))       (core's camera model: pinhole + lens)
//
// which is v = cy + fy tan(atan(h / d) - p) without a lens. Unknowns: the focal
// length (shared by both heads, fx/fy kept; or held at the chessboard's), the
// pitch of each head and the height of each head (or held at the nominal
// 3.5 in / 6.0 in). Ceres with automatic derivatives; standard errors from
// ceres::Covariance scaled by the residual variance; and the range error that
// the row noise and the parameters' uncertainty predict at each distance.
//
// A flat floor seen straight ahead shows mostly the product fy * h: without a
// chessboard the focal length and the heights are only weakly separable. So the
// heights carry soft priors, the Ceres way: a residual (h - nominal) / sigma
// beside the rows' (row - model) / row_sigma, with row_sigma the rows' own noise
// estimated from the fit. The fit reports, per parameter, its standard error
// with and without the priors and the share of its information that came from
// the data (FloorParameterInfo), so that a report can say what was measured and
// what was assumed. fx follows fy through the base camera's fx / fy (square
// pixels without a chessboard): rows straight ahead say nothing about fx.

#include <Eigen/Core>

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/robot_params.h"

namespace rovio {

// The papers' nominal camera heights: 3.5 in (down) and 6.0 in (up).
inline constexpr double kNominalDownHeightM = 3.5 * 0.0254;
inline constexpr double kNominalUpHeightM = 6.0 * 0.0254;
// How far a Rovio's camera height may be from those figures (one sigma).
inline constexpr double kHeightPriorSigmaM = 0.005;

struct FloorObservation {
  std::string id;  // frame id, or "line N" of a points file
  Head head = Head::kDown;
  double distance_m = 0.0;  // horizontal, from this head's camera centre to the base, straight ahead
  double row_px = 0.0;      // the base's row at the camera's centre column
};

struct FloorFitOptions {
  bool fit_focal_length = true;  // false: fx, fy stay the given camera's (the chessboard's)
  bool fix_heights = false;      // true: heights held at nominal_height_m
  std::array<double, 2> nominal_height_m = {kNominalDownHeightM, kNominalUpHeightM};  // down, up
  // Prior on each head's height: nominal_height_m +- this (a per-robot spread
  // of a few mm around the papers' figures); 0: no prior. Unused with fix_heights.
  double height_prior_sigma_m = kHeightPriorSigmaM;
  // Without a chessboard the lens's distortion is not modelled; each row then
  // carries a model error of about k1 y^3 fy (y = (v - cy) / fy), which this
  // spread of k1 turns into a per-row sigma beside the row noise, so that the
  // rows far from the image centre, the most distorted, weigh less. 0: none.
  double unmodelled_k1_sigma = 0.0;
  int max_iterations = 200;
};

struct FloorHeadFit {
  Head head = Head::kDown;
  int observations = 0;
  double pitch_deg = 0.0;
  double pitch_stderr_deg = std::numeric_limits<double>::quiet_NaN();
  double height_m = 0.0;
  double height_stderr_m = std::numeric_limits<double>::quiet_NaN();  // NaN when fixed
  bool height_fixed = false;
  double horizon_row_px = 0.0;  // row of the level ray straight ahead (lens included)
  double horizon_stderr_px = std::numeric_limits<double>::quiet_NaN();
  double rms_px = 0.0;
};

// How well the data pinned one free parameter of the fit.
struct FloorParameterInfo {
  std::string name;  // fy_px | pitch_down_rad | pitch_up_rad | height_down_m | height_up_m
  double value = 0.0;
  double stderr_value = std::numeric_limits<double>::quiet_NaN();      // with the priors
  double stderr_data_only = std::numeric_limits<double>::quiet_NaN();  // the rows alone; NaN: not determined by them
  double prior_sigma = std::numeric_limits<double>::quiet_NaN();       // NaN: no prior on it
  // stderr_value^2 / stderr_data_only^2: the share of the parameter's
  // information that the rows give (1: the priors add nothing; 0: all prior).
  double data_share = 1.0;
  std::string source;  // "data" (share >= 0.8) | "data and priors" | "priors" (share <= 0.2)
};

struct FloorResidual {
  std::string id;
  Head head = Head::kDown;
  double distance_m = 0.0;
  double row_px = 0.0;
  double predicted_px = 0.0;
  double residual_px = 0.0;  // measured - predicted
};

struct FloorModelFit {
  CameraIntrinsics camera;  // the lens with the fitted (or kept) focal length
  bool focal_fitted = false;
  double fy_stderr_px = std::numeric_limits<double>::quiet_NaN();
  FloorHeadFit down;
  FloorHeadFit up;
  std::vector<FloorResidual> residuals;  // input order
  double rms_px = 0.0;
  int iterations = 0;
  int parameters = 0;
  // Covariance of the free parameters in the order of parameter_names
  // (fy px, pitch_down rad, pitch_up rad, height_down m, height_up m; fixed ones left out).
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;            // with the priors
  Eigen::MatrixXd covariance_data_only;  // the rows alone; empty when they do not determine every parameter
  bool priors_used = false;
  double row_sigma_px = std::numeric_limits<double>::quiet_NaN();  // the row noise the priors were weighed against
  std::vector<FloorParameterInfo> parameter_info;  // per free parameter, in parameter_names' order
  bool degenerate = false;
  std::string degenerate_reason;

  const FloorHeadFit& head(Head h) const { return h == Head::kDown ? down : up; }
  // `base` with this fit's camera and the heads' pitch and height.
  RobotParams Apply(RobotParams base) const;
};

// Fits the model. `base` gives the image size, the lens (distortion, principal
// point, fx/fy ratio and the starting focal length) and the heads' fixed
// geometry (yaw, roll; forward and lateral do not enter: distances are from the
// camera centres). Throws InputError naming `file` and the point for: a
// non-finite or non-positive value, fewer points than parameters + 1 (in all
// or for one head), a head whose points are all at one distance, rows that
// do not grow as the distance shrinks. Never throws for a poor fit: it says so
// in `degenerate` (with priors, only when even they cannot pin the parameters).
FloorModelFit FitFloorModel(const std::vector<FloorObservation>& observations, const RobotParams& base,
                            const FloorFitOptions& options, const std::string& file);

// The checks FitFloorModel runs first, on their own (InputError naming `file`).
void CheckFloorObservations(const std::vector<FloorObservation>& observations, const FloorFitOptions& options,
                            const std::string& file);
int FloorParameterCount(const FloorFitOptions& options);
int FloorHeadParameterCount(const FloorFitOptions& options);

// Ids of points that break the order "row grows as distance shrinks" for their
// head, removed greedily (the one in most conflicts first) until none is left.
std::vector<std::string> OrderBreakingObservations(const std::vector<FloorObservation>& observations);

// The model's row of a base at `distance_m` straight ahead (lens included).
double FloorRowAheadPx(const RobotParams& params, Head head, double distance_m);
// Row of the level ray straight ahead: the horizon (lens included).
double HorizonRowPx(const RobotParams& params, Head head);

struct RangeErrorPrediction {
  double distance_m = 0.0;
  double row_px = 0.0;
  double metres_per_px = 0.0;  // |d distance / d row|
  double pixel_noise_m = 0.0;  // row_noise_px * metres_per_px
  double parameters_m = 0.0;   // the fitted parameters' uncertainty carried to the distance
  double total_m = 0.0;        // both, independent
};

// Expected error of the flat-floor range of `head` at each distance, for a base
// row with standard deviation row_noise_px (the papers' growth with distance:
// metres_per_px ~ d^2 / (h fy)).
std::vector<RangeErrorPrediction> PredictRangeErrors(const FloorModelFit& fit, const RobotParams& base, Head head,
                                                     const std::vector<double>& distances_m, double row_noise_px);

}  // namespace rovio
