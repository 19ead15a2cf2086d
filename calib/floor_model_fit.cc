#include "calib/floor_model_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "core/camera_model.h"
#include "core/error.h"
#include "core/segments.h"
#include "core/text_format.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The fixed part of one head's camera: everything but fy, pitch and height.
struct FixedCamera {
  double aspect = 1.0;  // fx / fy, kept while fy is fitted
  double cx = 0.0;
  double cy = 0.0;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  double yaw_rad = 0.0;
  double roll_rad = 0.0;
};

FixedCamera FixedCameraOf(const RobotParams& params, Head head) {
  FixedCamera k;
  k.aspect = params.camera.fx / params.camera.fy;
  k.cx = params.camera.cx;
  k.cy = params.camera.cy;
  k.distortion = params.camera.distortion;
  k.yaw_rad = DegToRad(params.head(head).yaw_deg);
  k.roll_rad = DegToRad(params.head(head).roll_deg);
  return k;
}

// Pixel of a point at robot-frame offset r from the camera centre: core's
// camera model (CameraToRobot's rotation yaw . pitch . axes . roll, inverted,
// then CameraModel::Project), written once for doubles and Ceres jets.
// tests/calibration_test.cc checks it against core.
template <typename T>
bool ProjectOffset(const FixedCamera& k, const T& fy, const T& pitch, const T r[3], T* u, T* v) {
  using std::cos;
  using std::sin;
  const double cyaw = std::cos(k.yaw_rad), syaw = std::sin(k.yaw_rad);
  const T q0 = cyaw * r[0] + syaw * r[1], q1 = -syaw * r[0] + cyaw * r[1], q2 = r[2];
  const T cp = cos(pitch), sp = sin(pitch);
  const T w0 = cp * q0 - sp * q2, w1 = q1, w2 = sp * q0 + cp * q2;
  const T a0 = -w1, a1 = -w2, a2 = w0;  // the axes' transpose: camera x = -y, y = -z, z = x
  const double croll = std::cos(k.roll_rad), sroll = std::sin(k.roll_rad);
  const T X = croll * a0 + sroll * a1, Y = -sroll * a0 + croll * a1, Z = a2;
  if (!(Z > T(0.0))) return false;
  const T x = X / Z, y = Y / Z;
  const auto& d = k.distortion;
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const T xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const T yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  *u = k.aspect * fy * xd + k.cx;
  *v = fy * yd + k.cy;
  return true;
}

// Row of the floor point `distance_m` straight ahead of a camera `height` up.
template <typename T>
bool RowAhead(const FixedCamera& k, const T& fy, const T& pitch, const T& height, double distance_m, T* v) {
  const T r[3] = {T(distance_m * std::cos(k.yaw_rad)), T(distance_m * std::sin(k.yaw_rad)), -height};
  T u;
  return ProjectOffset(k, fy, pitch, r, &u, v);
}

// (measured row - model row) / row_sigma: whitened, so that the priors' residuals
// weigh against the rows' by their noise.
struct BaseRowResidual {
  BaseRowResidual(const FixedCamera& camera, double distance_m, double row_px, double row_sigma_px)
      : camera(camera), distance_m(distance_m), row_px(row_px), row_sigma_px(row_sigma_px) {}
  template <typename T>
  bool operator()(const T* fy, const T* pitch, const T* height, T* residual) const {
    T v;
    if (!RowAhead(camera, fy[0], pitch[0], height[0], distance_m, &v)) return false;
    residual[0] = (T(row_px) - v) / row_sigma_px;
    return true;
  }
  FixedCamera camera;
  double distance_m;
  double row_px;
  double row_sigma_px;
};

// (value - prior) / sigma: a Gaussian prior on one parameter.
struct PriorResidual {
  PriorResidual(double prior, double sigma) : prior(prior), sigma(sigma) {}
  template <typename T>
  bool operator()(const T* value, T* residual) const {
    residual[0] = (value[0] - prior) / sigma;
    return true;
  }
  double prior;
  double sigma;
};

// The five parameters, each its own block so that any may be held constant.
enum ParameterIndex { kFy = 0, kPitchDown = 1, kPitchUp = 2, kHeightDown = 3, kHeightUp = 4 };
constexpr const char* kParameterNames[5] = {"fy_px", "pitch_down_rad", "pitch_up_rad", "height_down_m",
                                            "height_up_m"};
int PitchIndex(Head head) { return head == Head::kDown ? kPitchDown : kPitchUp; }
int HeightIndex(Head head) { return head == Head::kDown ? kHeightDown : kHeightUp; }
int HeadIndex(Head head) { return head == Head::kDown ? 0 : 1; }

double RowOf(const FixedCamera& k, const std::array<double, 5>& p, Head head, double distance_m) {
  double v = kNaN;
  if (!RowAhead(k, p[kFy], p[PitchIndex(head)], p[HeightIndex(head)], distance_m, &v)) return kNaN;
  return v;
}

double HorizonOf(const FixedCamera& k, double fy, double pitch) {
  const double r[3] = {std::cos(k.yaw_rad), std::sin(k.yaw_rad), 0.0};
  double u = kNaN, v = kNaN;
  if (!ProjectOffset(k, fy, pitch, r, &u, &v)) return kNaN;
  return v;
}

// Variance of f(parameters) by first-order propagation of the covariance of
// the free parameters (central differences of f).
double PropagatedVariance(const FloorModelFit& fit, const std::vector<int>& free,
                          const std::array<double, 5>& p, const std::function<double(const std::array<double, 5>&)>& f) {
  if (fit.covariance.rows() != static_cast<int>(free.size()) || free.empty()) return kNaN;
  Eigen::VectorXd g(free.size());
  for (size_t i = 0; i < free.size(); ++i) {
    const double step = 1e-6 * std::max(1.0, std::abs(p[free[i]]));
    std::array<double, 5> hi = p, lo = p;
    hi[free[i]] += step;
    lo[free[i]] -= step;
    g[i] = (f(hi) - f(lo)) / (2.0 * step);
  }
  return g.dot(fit.covariance * g);
}

std::array<double, 5> ParametersOf(const FloorModelFit& fit) {
  return {fit.camera.fy, DegToRad(fit.down.pitch_deg), DegToRad(fit.up.pitch_deg), fit.down.height_m,
          fit.up.height_m};
}

std::vector<int> FreeParameters(const FloorModelFit& fit) {
  std::vector<int> free;
  for (int i = 0; i < 5; ++i) {
    if (std::find(fit.parameter_names.begin(), fit.parameter_names.end(), kParameterNames[i]) !=
        fit.parameter_names.end()) {
      free.push_back(i);
    }
  }
  return free;
}

// The free parameters' indices, in kParameterNames' order.
std::vector<int> FreeParameterIndices(const FloorFitOptions& options) {
  std::vector<int> free;
  if (options.fit_focal_length) free.push_back(kFy);
  free.push_back(kPitchDown);
  free.push_back(kPitchUp);
  if (!options.fix_heights) {
    free.push_back(kHeightDown);
    free.push_back(kHeightUp);
  }
  return free;
}

// A clean synthetic set's rows fit to a hundredth of a pixel; weighing them as
// if they were exact would let them override any prior for nothing.
constexpr double kMinRowSigmaPx = 0.05;

// The unmodelled lens's error of one row (FloorFitOptions::unmodelled_k1_sigma),
// from the measured row, so that the weights stay fixed during a solve.
double LensModelErrorPx(const FloorFitOptions& options, const FixedCamera& camera, const std::array<double, 5>& p,
                        const FloorObservation& o) {
  if (!(options.unmodelled_k1_sigma > 0.0)) return 0.0;
  const double y = (o.row_px - camera.cy) / p[kFy];
  return options.unmodelled_k1_sigma * std::abs(y * y * y) * p[kFy];
}

// The rows' residuals (and, with `priors`, the heights' priors) on the five
// blocks of `p`, the fixed ones held constant.
void AddFloorProblem(const std::vector<FloorObservation>& observations, const std::array<FixedCamera, 2>& cameras,
                     const FloorFitOptions& options, double row_sigma_px, bool priors, std::array<double, 5>* p,
                     ceres::Problem* problem) {
  std::array<double, 5>& q = *p;
  for (double& value : q) problem->AddParameterBlock(&value, 1);
  for (const FloorObservation& o : observations) {
    auto* cost = new ceres::AutoDiffCostFunction<BaseRowResidual, 1, 1, 1, 1>(
        new BaseRowResidual(cameras[HeadIndex(o.head)], o.distance_m, o.row_px,
                            std::hypot(row_sigma_px, LensModelErrorPx(options, cameras[HeadIndex(o.head)], *p, o))));
    problem->AddResidualBlock(cost, nullptr, &q[kFy], &q[PitchIndex(o.head)], &q[HeightIndex(o.head)]);
  }
  for (Head head : {Head::kDown, Head::kUp}) {
    if (priors) {
      auto* cost = new ceres::AutoDiffCostFunction<PriorResidual, 1, 1>(
          new PriorResidual(options.nominal_height_m[HeadIndex(head)], options.height_prior_sigma_m));
      problem->AddResidualBlock(cost, nullptr, &q[HeightIndex(head)]);
    }
    problem->SetParameterLowerBound(&q[HeightIndex(head)], 0, 1e-3);
    problem->SetParameterLowerBound(&q[PitchIndex(head)], 0, DegToRad(-80.0));
    problem->SetParameterUpperBound(&q[PitchIndex(head)], 0, DegToRad(80.0));
    if (options.fix_heights) problem->SetParameterBlockConstant(&q[HeightIndex(head)]);
  }
  problem->SetParameterLowerBound(&q[kFy], 0, 1.0);
  if (!options.fit_focal_length) problem->SetParameterBlockConstant(&q[kFy]);
}

// The row noise sigma that makes the rows' chi-square, each weighed by
// sigma^2 + its lens model error^2, equal to `dof` (a fixed-point iteration;
// with no lens term it is RMS over dof), at least kMinRowSigmaPx.
double EstimateRowSigmaPx(const std::vector<FloorObservation>& observations, const std::array<FixedCamera, 2>& cameras,
                          const FloorFitOptions& options, const std::array<double, 5>& p, double dof) {
  std::vector<double> squares, lens_squares;
  for (const FloorObservation& o : observations) {
    const FixedCamera& k = cameras[HeadIndex(o.head)];
    squares.push_back(std::pow(o.row_px - RowOf(k, p, o.head, o.distance_m), 2));
    lens_squares.push_back(std::pow(LensModelErrorPx(options, k, p, o), 2));
  }
  double variance = 1.0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    double chi2 = 0.0;
    for (size_t i = 0; i < squares.size(); ++i) chi2 += squares[i] / (variance + lens_squares[i]);
    variance = std::max(kMinRowSigmaPx * kMinRowSigmaPx, variance * chi2 / dof);
  }
  return std::sqrt(variance);
}

// (J^T J)^-1 of the free parameters at *p, of the rows weighed by row_sigma_px
// (and the priors when `priors`); nothing when J is rank-deficient.
std::optional<Eigen::MatrixXd> FloorCovariance(const std::vector<FloorObservation>& observations,
                                               const std::array<FixedCamera, 2>& cameras,
                                               const FloorFitOptions& options, double row_sigma_px, bool priors,
                                               const std::vector<int>& free, std::array<double, 5>* p) {
  ceres::Problem problem;
  AddFloorProblem(observations, cameras, options, row_sigma_px, priors, p, &problem);
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;  // report rank deficiency rather than hide it
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (int i : free) {
    for (int j : free) {
      if (j >= i) blocks.emplace_back(&(*p)[i], &(*p)[j]);
    }
  }
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd out(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      double value = 0.0;
      covariance.GetCovarianceBlock(&(*p)[free[a]], &(*p)[free[b]], &value);
      out(a, b) = out(b, a) = value;
    }
  }
  return out;
}

// A rank-deficient problem can still give a finite but huge covariance: not
// conditioned when the condition number is beyond any use.
bool Conditioned(const Eigen::MatrixXd& covariance) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(covariance);
  const double largest = svd.singularValues()(0), smallest = svd.singularValues()(covariance.rows() - 1);
  return smallest > 0.0 && largest / smallest <= 1e16;
}

}  // namespace

int FloorHeadParameterCount(const FloorFitOptions& options) { return options.fix_heights ? 1 : 2; }

int FloorParameterCount(const FloorFitOptions& options) {
  return 2 * FloorHeadParameterCount(options) + (options.fit_focal_length ? 1 : 0);
}

void CheckFloorObservations(const std::vector<FloorObservation>& observations, const FloorFitOptions& options,
                            const std::string& file) {
  std::map<Head, std::vector<const FloorObservation*>> by_head;
  for (const FloorObservation& o : observations) {
    if (!std::isfinite(o.distance_m) || !std::isfinite(o.row_px)) {
      throw InputError(file, o.id, "NaN or infinite value (distance_m " + FixedDigits(o.distance_m) + ", row " +
                                       FixedDigits(o.row_px, 2) + ")");
    }
    if (!(o.distance_m > 0.0)) throw InputError(file, o.id, "distance_m " + FixedDigits(o.distance_m) + " is not > 0");
    by_head[o.head].push_back(&o);
  }
  const int parameters = FloorParameterCount(options);
  if (static_cast<int>(observations.size()) < parameters + 1) {
    throw InputError(file, "", std::to_string(observations.size()) + " points, fewer than the flat-floor fit's " +
                                   std::to_string(parameters) + " parameters + 1");
  }
  for (Head head : {Head::kDown, Head::kUp}) {
    const std::vector<const FloorObservation*>& points = by_head[head];
    const int needed = FloorHeadParameterCount(options) + 1;
    if (static_cast<int>(points.size()) < needed) {
      throw InputError(file, std::string("head ") + HeadName(head),
                       std::to_string(points.size()) + " points, fewer than the head's " +
                           std::to_string(needed - 1) + " parameters + 1 (both heads are needed)");
    }
    std::set<double> distances;
    for (const FloorObservation* o : points) distances.insert(o->distance_m);
    if (distances.size() < 2) {
      throw InputError(file, std::string("head ") + HeadName(head),
                       "all " + std::to_string(points.size()) + " points are at one distance (" +
                           FixedDigits(*distances.begin()) + " m): the fit needs several distances");
    }
    // Rows must grow as the distance shrinks (nearer floor is lower in the image).
    std::vector<const FloorObservation*> sorted = points;
    std::sort(sorted.begin(), sorted.end(), [](const FloorObservation* a, const FloorObservation* b) {
      return a->distance_m < b->distance_m;
    });
    for (size_t i = 0; i + 1 < sorted.size(); ++i) {
      for (size_t j = i + 1; j < sorted.size(); ++j) {
        const FloorObservation& near = *sorted[i];
        const FloorObservation& far = *sorted[j];
        if (near.distance_m < far.distance_m && !(near.row_px > far.row_px)) {
          throw InputError(file, far.id,
                           "row " + FixedDigits(far.row_px, 2) + " at " + FixedDigits(far.distance_m) + " m is not above row " +
                               FixedDigits(near.row_px, 2) + " at " + FixedDigits(near.distance_m) + " m (" + near.id +
                               "): rows must grow as the distance shrinks");
        }
      }
    }
  }
}

std::vector<std::string> OrderBreakingObservations(const std::vector<FloorObservation>& observations) {
  std::vector<bool> removed(observations.size(), false);
  std::vector<std::string> ids;
  const auto conflict = [&](size_t i, size_t j) {
    const FloorObservation &a = observations[i], &b = observations[j];
    if (a.head != b.head || a.distance_m == b.distance_m) return false;
    return a.distance_m < b.distance_m ? !(a.row_px > b.row_px) : !(a.row_px < b.row_px);
  };
  while (true) {
    size_t worst = observations.size();
    int worst_count = 0;
    for (size_t i = 0; i < observations.size(); ++i) {
      if (removed[i]) continue;
      int count = 0;
      for (size_t j = 0; j < observations.size(); ++j) count += !removed[j] && j != i && conflict(i, j);
      if (count > worst_count) {
        worst_count = count;
        worst = i;
      }
    }
    if (worst == observations.size()) break;
    removed[worst] = true;
    ids.push_back(observations[worst].id);
  }
  return ids;
}

double FloorRowAheadPx(const RobotParams& params, Head head, double distance_m) {
  double v = kNaN;
  if (!RowAhead(FixedCameraOf(params, head), params.camera.fy, DegToRad(params.head(head).pitch_deg),
                params.head(head).height_m, distance_m, &v)) {
    return kNaN;
  }
  return v;
}

double HorizonRowPx(const RobotParams& params, Head head) {
  return HorizonOf(FixedCameraOf(params, head), params.camera.fy, DegToRad(params.head(head).pitch_deg));
}

RobotParams FloorModelFit::Apply(RobotParams base) const {
  base.camera = camera;
  for (Head h : {Head::kDown, Head::kUp}) {
    base.head(h).pitch_deg = head(h).pitch_deg;
    base.head(h).height_m = head(h).height_m;
  }
  return base;
}

FloorModelFit FitFloorModel(const std::vector<FloorObservation>& observations, const RobotParams& base,
                            const FloorFitOptions& options, const std::string& file) {
  CheckFloorObservations(observations, options, file);
  const std::array<FixedCamera, 2> cameras = {FixedCameraOf(base, Head::kDown), FixedCameraOf(base, Head::kUp)};

  // Start: the lens's focal length, nominal heights, and per head the median
  // pitch that puts each point's row right at that height.
  std::array<double, 5> p{};
  p[kFy] = base.camera.fy;
  for (Head head : {Head::kDown, Head::kUp}) {
    const double h = options.nominal_height_m[HeadIndex(head)];
    std::vector<double> pitches;
    for (const FloorObservation& o : observations) {
      if (o.head != head) continue;
      pitches.push_back(std::atan2(h, o.distance_m) - std::atan((o.row_px - base.camera.cy) / base.camera.fy));
    }
    p[PitchIndex(head)] = MedianOfFinite(pitches);
    p[HeightIndex(head)] = h;
  }

  const std::vector<int> free = FreeParameterIndices(options);
  const bool priors = options.height_prior_sigma_m > 0.0 && !options.fix_heights;
  const bool weighted = priors || options.unmodelled_k1_sigma > 0.0;
  FloorModelFit fit;
  fit.focal_fitted = options.fit_focal_length;
  fit.priors_used = priors;
  fit.parameters = static_cast<int>(free.size());
  for (int i : free) fit.parameter_names.push_back(kParameterNames[i]);

  // Without priors or lens term the rows' weight does not matter: one solve
  // with unit weights, the covariance scaled by the residual variance
  // afterwards. Else the rows are weighed by their noise, estimated from the
  // previous solve's residuals (the priors counted as observations), and
  // solved again.
  double row_sigma_px = 1.0;
  ceres::Solver::Summary summary;
  const int solves = weighted ? 3 : 1;
  for (int solve = 0; solve < solves; ++solve) {
    ceres::Problem problem;
    AddFloorProblem(observations, cameras, options, row_sigma_px, priors, &p, &problem);
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.function_tolerance = 1e-15;
    solver_options.gradient_tolerance = 1e-15;
    solver_options.parameter_tolerance = 1e-14;
    solver_options.num_threads = 1;
    ceres::Solve(solver_options, &problem, &summary);
    fit.iterations += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable()) break;
    if (weighted) {
      const int dof = std::max(1, static_cast<int>(observations.size()) + (priors ? 2 : 0) - fit.parameters);
      row_sigma_px = EstimateRowSigmaPx(observations, cameras, options, p, dof);
    }
  }
  fit.camera = base.camera;
  fit.camera.fy = p[kFy];
  fit.camera.fx = base.camera.fx / base.camera.fy * p[kFy];
  if (!summary.IsSolutionUsable()) {
    fit.degenerate = true;
    fit.degenerate_reason = "the solver failed: " + summary.message;
  }

  // Residuals and per-head summaries.
  double sum_squares = 0.0;
  std::array<double, 2> head_squares{};
  std::array<int, 2> head_counts{};
  for (const FloorObservation& o : observations) {
    FloorResidual r;
    r.id = o.id;
    r.head = o.head;
    r.distance_m = o.distance_m;
    r.row_px = o.row_px;
    r.predicted_px = RowOf(cameras[HeadIndex(o.head)], p, o.head, o.distance_m);
    r.residual_px = o.row_px - r.predicted_px;
    sum_squares += r.residual_px * r.residual_px;
    head_squares[HeadIndex(o.head)] += r.residual_px * r.residual_px;
    ++head_counts[HeadIndex(o.head)];
    fit.residuals.push_back(r);
  }
  const int n = static_cast<int>(observations.size());
  fit.rms_px = std::sqrt(sum_squares / n);
  for (Head head : {Head::kDown, Head::kUp}) {
    FloorHeadFit& h = head == Head::kDown ? fit.down : fit.up;
    h.head = head;
    h.observations = head_counts[HeadIndex(head)];
    h.pitch_deg = RadToDeg(p[PitchIndex(head)]);
    h.height_m = p[HeightIndex(head)];
    h.height_fixed = options.fix_heights;
    h.horizon_row_px = HorizonOf(cameras[HeadIndex(head)], p[kFy], p[PitchIndex(head)]);
    h.rms_px = std::sqrt(head_squares[HeadIndex(head)] / std::max(1, h.observations));
  }

  // Standard errors. Without priors: (J^T J)^-1 of the unit-weight rows scaled
  // by s^2 = SSR / (n - P). With priors: the whitened problem's (J^T J)^-1 as
  // it is, and the rows alone (the same weights) beside it.
  fit.row_sigma_px = weighted ? row_sigma_px : std::sqrt(sum_squares / std::max(1, n - fit.parameters));
  const double scale = weighted ? 1.0 : fit.row_sigma_px * fit.row_sigma_px;
  std::array<double, 5> at = p;  // the covariance problems' own copy of the solution
  const std::optional<Eigen::MatrixXd> data_only =
      FloorCovariance(observations, cameras, options, weighted ? row_sigma_px : 1.0, false, free, &at);
  const std::optional<Eigen::MatrixXd> with_priors =
      priors ? FloorCovariance(observations, cameras, options, row_sigma_px, true, free, &at) : data_only;
  if (data_only) fit.covariance_data_only = *data_only * scale;
  if (with_priors) {
    fit.covariance = *with_priors * scale;
  } else {
    fit.degenerate = true;
    fit.degenerate_reason =
        "rank-deficient Jacobian: the points do not determine every parameter (fix the heights or use a chessboard)";
  }
  if (with_priors && !Conditioned(fit.covariance)) {
    fit.degenerate = true;
    fit.degenerate_reason = "the covariance is numerically singular: the points do not determine every parameter";
  }
  if (fit.covariance_data_only.size() > 0 && !Conditioned(fit.covariance_data_only)) fit.covariance_data_only.resize(0, 0);
  const auto stderr_in = [&](const Eigen::MatrixXd& covariance, int index) {
    for (size_t a = 0; a < free.size(); ++a) {
      if (free[a] == index && covariance.size() > 0) return std::sqrt(covariance(a, a));
    }
    return kNaN;
  };
  const auto stderr_of = [&](int index) { return stderr_in(fit.covariance, index); };
  for (int i : free) {
    FloorParameterInfo info;
    info.name = kParameterNames[i];
    info.value = p[i];
    info.stderr_value = stderr_of(i);
    info.stderr_data_only = stderr_in(fit.covariance_data_only, i);
    if (priors && (i == kHeightDown || i == kHeightUp)) info.prior_sigma = options.height_prior_sigma_m;
    info.data_share = std::isfinite(info.stderr_data_only) && info.stderr_data_only > 0.0
                          ? std::min(1.0, std::pow(info.stderr_value / info.stderr_data_only, 2))
                          : 0.0;
    info.source = info.data_share >= 0.8 ? "data" : info.data_share <= 0.2 ? "priors" : "data and priors";
    fit.parameter_info.push_back(info);
  }
  fit.fy_stderr_px = options.fit_focal_length ? stderr_of(kFy) : kNaN;
  for (Head head : {Head::kDown, Head::kUp}) {
    FloorHeadFit& h = head == Head::kDown ? fit.down : fit.up;
    h.pitch_stderr_deg = RadToDeg(stderr_of(PitchIndex(head)));
    h.height_stderr_m = stderr_of(HeightIndex(head));
    const FixedCamera& k = cameras[HeadIndex(head)];
    const int pitch_index = PitchIndex(head);
    h.horizon_stderr_px = std::sqrt(PropagatedVariance(
        fit, free, p, [&](const std::array<double, 5>& q) { return HorizonOf(k, q[kFy], q[pitch_index]); }));
  }
  return fit;
}

std::vector<RangeErrorPrediction> PredictRangeErrors(const FloorModelFit& fit, const RobotParams& base, Head head,
                                                     const std::vector<double>& distances_m, double row_noise_px) {
  const FixedCamera k = FixedCameraOf(fit.Apply(base), head);
  const std::array<double, 5> p = ParametersOf(fit);
  const std::vector<int> free = FreeParameters(fit);
  std::vector<RangeErrorPrediction> out;
  for (double d : distances_m) {
    RangeErrorPrediction e;
    e.distance_m = d;
    e.row_px = RowOf(k, p, head, d);
    const double step = 1e-6 * d;
    const double dv_dd = (RowOf(k, p, head, d + step) - RowOf(k, p, head, d - step)) / (2.0 * step);
    e.metres_per_px = 1.0 / std::abs(dv_dd);
    e.pixel_noise_m = row_noise_px * e.metres_per_px;
    // At a fixed measured row, a parameter change dq moves the range by
    // -(dv/dq) / (dv/dd) dq.
    const double variance = PropagatedVariance(
        fit, free, p, [&](const std::array<double, 5>& q) { return RowOf(k, q, head, d); });
    e.parameters_m = std::isfinite(variance) ? std::sqrt(std::max(0.0, variance)) * e.metres_per_px : kNaN;
    e.total_m = std::hypot(e.pixel_noise_m, e.parameters_m);
    out.push_back(e);
  }
  return out;
}

}  // namespace rovio
