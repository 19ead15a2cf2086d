// FitCurve reaches the least-squares optimum from its automatic start on
// problems whose optimum is known independently: noise-free data from known
// parameters (the optimum is the truth), hard exponentials (close rates,
// opposite signs, an offset, data far from any default start), and noisy data
// checked by the normal equations, the cost at the truth, a dense brute-force
// search and random restarts. Also: robust losses against outliers, standard
// errors against the spread over noise seeds, degenerate fits, bad input, and
// `rovio fit-curve` run as a process.

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <iostream>
#include <random>
#include <sstream>

#include "calib/curve_fit.h"
#include "core/json_fields.h"
#include "tests/command_line_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

struct Points {
  std::vector<double> x;
  std::vector<double> y;
};

// n points evenly spread over [x0, x1] of the model with `truth`, plus Gaussian noise.
Points Sample(FitModel model, const std::vector<double>& truth, double x0, double x1, int n, double noise = 0.0,
              uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Points p;
  for (int i = 0; i < n; ++i) {
    const double x = x0 + (x1 - x0) * i / (n - 1);
    p.x.push_back(x);
    p.y.push_back(EvaluateFit(model, truth, x) + noise * gauss(rng));
  }
  return p;
}

double SumOfSquares(FitModel model, const std::vector<double>& params, const Points& p) {
  double sse = 0.0;
  for (size_t i = 0; i < p.x.size(); ++i) sse += std::pow(p.y[i] - EvaluateFit(model, params, p.x[i]), 2);
  return sse;
}

void ExpectRecovers(FitModel model, const std::vector<double>& truth, const Points& p, double relative = 1e-6) {
  const CurveFit fit = FitCurve(model, p.x, p.y, {}, "memory");
  ASSERT_EQ(fit.params.size(), truth.size());
  std::cout << FitModelName(model) << ": " << fit.iterations << " iterations, " << fit.starts << " starts, rmse "
            << fit.rmse << "; relative errors";
  for (size_t i = 0; i < truth.size(); ++i) {
    const double error = std::abs(fit.params[i] - truth[i]) / std::abs(truth[i]);
    std::cout << " " << error;
    EXPECT_LT(error, relative) << FitModelName(model) << " parameter " << ParameterNames(model)[i] << ": "
                               << fit.params[i] << " vs " << truth[i];
  }
  std::cout << "\n";
  EXPECT_FALSE(fit.degenerate) << fit.degenerate_reason;
}

// --- Noise-free data: the optimum is the truth --------------------------------------------------

TEST(CurveFitExactData, Exp1) { ExpectRecovers(FitModel::kExp1, {2.5, -0.8}, Sample(FitModel::kExp1, {2.5, -0.8}, 0, 5, 40)); }

TEST(CurveFitExactData, Exp2) {
  const std::vector<double> truth = {3.0, -1.5, 1.0, -0.2};  // b <= d: the fit's canonical order
  ExpectRecovers(FitModel::kExp2, truth, Sample(FitModel::kExp2, truth, 0, 10, 60));
}

TEST(CurveFitExactData, Exp2c) {
  const std::vector<double> truth = {3.0, -1.5, 1.0, -0.2, 0.5};
  ExpectRecovers(FitModel::kExp2c, truth, Sample(FitModel::kExp2c, truth, 0, 10, 60));
}

// Distance = h f / (v - v_horizon) + offset: camera 0.1 m high, f 520 px, horizon row 200.
TEST(CurveFitExactData, PinholeBelowHorizon) {
  const std::vector<double> truth = {0.1 * 520, 200.0, 0.02};
  ExpectRecovers(FitModel::kPinhole, truth, Sample(FitModel::kPinhole, truth, 260, 470, 30));
}

// The pole above the data (a row difference that grows towards a limit).
TEST(CurveFitExactData, PinholePoleAboveData) {
  const std::vector<double> truth = {-30.0, 95.0, 1.5};
  ExpectRecovers(FitModel::kPinhole, truth, Sample(FitModel::kPinhole, truth, 10, 80, 25));
}

TEST(CurveFitExactData, Exp2CloseRates) {
  const std::vector<double> truth = {1.0, -0.013, 0.5, -0.010};
  ExpectRecovers(FitModel::kExp2, truth, Sample(FitModel::kExp2, truth, 0, 300, 100));
}

TEST(CurveFitExactData, Exp2OppositeSigns) {
  const std::vector<double> truth = {2.0, -0.5, -1.5, -0.1};
  ExpectRecovers(FitModel::kExp2, truth, Sample(FitModel::kExp2, truth, 0, 10, 60));
}

TEST(CurveFitExactData, Exp2GrowingAndDecaying) {
  const std::vector<double> truth = {4.0, -0.9, 0.05, 0.35};
  ExpectRecovers(FitModel::kExp2, truth, Sample(FitModel::kExp2, truth, 0, 10, 60));
}

TEST(CurveFitExactData, Exp2cLargeOffset) {
  const std::vector<double> truth = {0.3, -0.7, 0.2, -0.05, 10.0};
  ExpectRecovers(FitModel::kExp2c, truth, Sample(FitModel::kExp2c, truth, 0, 20, 80));
}

TEST(CurveFitExactData, Exp2cNegativeOffsetOppositeSigns) {
  const std::vector<double> truth = {-2.0, -0.3, 5.0, -0.04, -1.0};
  ExpectRecovers(FitModel::kExp2c, truth, Sample(FitModel::kExp2c, truth, 0, 40, 80));
}

// x in the thousands and y ~ 1e-4: a e^(b x) with a e^(1000 b) = 1e-4.
TEST(CurveFitExactData, Exp1FarFromDefaultStartTinyY) {
  const std::vector<double> truth = {1e-4 * std::exp(2.0), -0.002};
  ExpectRecovers(FitModel::kExp1, truth, Sample(FitModel::kExp1, truth, 1000, 2000, 50));
}

// x in the thousands, y ~ 1e4, two rates.
TEST(CurveFitExactData, Exp2FarFromDefaultStartHugeY) {
  const std::vector<double> truth = {5.0e4 * std::exp(4.0), -0.004, 1.0e4 * std::exp(1.0), -0.001};
  ExpectRecovers(FitModel::kExp2, truth, Sample(FitModel::kExp2, truth, 1000, 2000, 80));
}

TEST(CurveFitExactData, Exp2cFarFromDefaultStart) {
  const std::vector<double> truth = {3e-4 * std::exp(3.0), -0.003, 1e-4 * std::exp(0.5), -0.0005, 2e-5};
  ExpectRecovers(FitModel::kExp2c, truth, Sample(FitModel::kExp2c, truth, 1000, 2000, 80));
}

// --- Noisy data: optimality checked independently ------------------------------------------------

// Hand-written derivatives of exp2 in its own parameters.
Eigen::MatrixXd Exp2Jacobian(const std::vector<double>& q, const Points& p) {
  Eigen::MatrixXd J(p.x.size(), 4);
  for (size_t i = 0; i < p.x.size(); ++i) {
    const double e1 = std::exp(q[1] * p.x[i]), e2 = std::exp(q[3] * p.x[i]);
    J.row(i) << e1, q[0] * p.x[i] * e1, e2, q[2] * p.x[i] * e2;
  }
  return J;
}

// Brute force: for every (b, d) on a fine grid the best a, c by linear least squares.
double DenseGridMinimum(const Points& p, double lo, double hi, double step) {
  const int n = static_cast<int>(p.x.size());
  const Eigen::Map<const Eigen::VectorXd> y(p.y.data(), n);
  double best = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd phi(n, 2);
  for (double b = lo; b <= hi; b += step) {
    for (double d = b + step; d <= hi; d += step) {
      for (int i = 0; i < n; ++i) phi.row(i) << std::exp(b * p.x[i]), std::exp(d * p.x[i]);
      const Eigen::Vector2d ac = phi.colPivHouseholderQr().solve(y);
      best = std::min(best, (y - phi * ac).squaredNorm());
    }
  }
  return best;
}

struct Exp2Residual {
  template <typename T>
  bool operator()(const T* q, T* r) const {
    r[0] = T(y) - q[0] * exp(q[1] * T(x)) - q[2] * exp(q[3] * T(x));
    using std::isfinite;
    return isfinite(r[0]);  // a failed step, not a logged non-finite residual
  }
  double x, y;
};

// The lowest sum of squares of plain Ceres solves from random starts in the
// data's own units (no scaling, no grid): an upper bound on the optimum.
double RandomRestartMinimum(const Points& p, int restarts) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> amplitude(-5.0, 5.0), rate(-3.0, 0.5);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < restarts; ++k) {
    double q[4] = {amplitude(rng), rate(rng), amplitude(rng), rate(rng)};
    ceres::Problem problem;
    for (size_t i = 0; i < p.x.size(); ++i) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Exp2Residual, 1, 4>(new Exp2Residual{p.x[i], p.y[i]}), nullptr, q);
    }
    ceres::Solver::Options options;
    options.max_num_iterations = 500;
    options.function_tolerance = 1e-14;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    const std::vector<double> qv(q, q + 4);
    const double sse = SumOfSquares(FitModel::kExp2, qv, p);
    if (std::isfinite(sse)) best = std::min(best, sse);
  }
  return best;
}

TEST(CurveFitNoisyData, Exp2ReachesTheLeastSquaresOptimum) {
  const std::vector<double> truth = {3.0, -1.5, 1.0, -0.2};
  const Points p = Sample(FitModel::kExp2, truth, 0, 10, 60, 0.02, 5);
  const CurveFit fit = FitCurve(FitModel::kExp2, p.x, p.y);
  ASSERT_FALSE(fit.degenerate) << fit.degenerate_reason;
  const double sse = SumOfSquares(FitModel::kExp2, fit.params, p);

  // Normal equations J^T r = 0: each Jacobian column is orthogonal to the residuals.
  const Eigen::MatrixXd J = Exp2Jacobian(fit.params, p);
  Eigen::VectorXd r(p.x.size());
  for (size_t i = 0; i < p.x.size(); ++i) r[i] = p.y[i] - EvaluateFit(FitModel::kExp2, fit.params, p.x[i]);
  for (int j = 0; j < 4; ++j) {
    const double cosine = std::abs(J.col(j).dot(r)) / (J.col(j).norm() * r.norm());
    EXPECT_LT(cosine, 1e-6) << "column " << j;
  }
  const double at_truth = SumOfSquares(FitModel::kExp2, truth, p);
  const double grid = DenseGridMinimum(p, -3.0, 0.5, 0.01);
  const double restarts = RandomRestartMinimum(p, 100);
  std::cout << "sse: fit " << sse << ", truth " << at_truth << ", dense grid " << grid << ", 100 random restarts "
            << restarts << "\n";
  EXPECT_LE(sse, at_truth);
  EXPECT_LE(sse, grid * (1 + 1e-12));
  EXPECT_LE(sse, restarts * (1 + 1e-9));
}

TEST(CurveFitNoisyData, Exp2CloseRatesNotWorseThanTruth) {
  const std::vector<double> truth = {1.0, -0.013, 0.5, -0.010};
  const Points p = Sample(FitModel::kExp2, truth, 0, 300, 100, 1e-3, 9);
  const CurveFit fit = FitCurve(FitModel::kExp2, p.x, p.y);
  const double sse = SumOfSquares(FitModel::kExp2, fit.params, p);
  const double grid = DenseGridMinimum(p, -0.03, 0.0, 0.0002);
  std::cout << "close rates sse: fit " << sse << ", truth " << SumOfSquares(FitModel::kExp2, truth, p)
            << ", dense grid " << grid << "\n";
  EXPECT_LE(sse, SumOfSquares(FitModel::kExp2, truth, p));
  EXPECT_LE(sse, grid * (1 + 1e-12));
}

// A weak second term beside a dominant one, and a fast term that is gone within
// the first few points: a coarse grid of rate pairs ranks every start by how
// well its grid rate matches the dominant term and misses the weak one.
TEST(CurveFitNoisyData, WeakOrFastSecondTermNotWorseThanTruth) {
  struct Problem {
    FitModel model;
    std::vector<double> truth;
    double x1;
    double noise;
  };
  const std::vector<Problem> problems = {
      {FitModel::kExp2, {0.1413, -0.6912, -7.673, 0.442}, 7.88, 0.05},
      {FitModel::kExp2, {3.923, -0.6276, -1.167, 0.455}, 18.0, 0.42},
      {FitModel::kExp2c, {-6.133, -0.09873, -4.136, 0.2402, 0.9034}, 15.6, 0.02},
      {FitModel::kExp2c, {-9.956, -3.111, -0.6211, -0.01804, 0.679}, 20.7, 0.003},
  };
  for (const Problem& problem : problems) {
    for (uint32_t seed : {1u, 2u, 3u}) {
      const Points p = Sample(problem.model, problem.truth, 0, problem.x1, 60, problem.noise, seed);
      const CurveFit fit = FitCurve(problem.model, p.x, p.y);
      const double sse = SumOfSquares(problem.model, fit.params, p);
      const double at_truth = SumOfSquares(problem.model, problem.truth, p);
      EXPECT_LE(sse, at_truth * (1 + 1e-9)) << FitModelName(problem.model) << " a = " << problem.truth[0]
                                            << ", seed " << seed;
    }
  }
}

// Random two-term problems over wide ranges of rates, signs, amplitudes,
// offsets and noise: the least-squares optimum is never above the cost at
// the truth.
TEST(CurveFitNoisyData, RandomExponentialsNotWorseThanTruth) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int worse = 0;
  for (int k = 0; k < 60; ++k) {
    const FitModel model = k % 2 ? FitModel::kExp2 : FitModel::kExp2c;
    const double sign_a = u(rng) < 0.3 ? -1 : 1, sign_c = u(rng) < 0.4 ? -1 : 1;
    std::vector<double> truth = {sign_a * std::pow(10, 2 * u(rng) - 1), -std::pow(10, -2 + 2.5 * u(rng)),
                                 sign_c * std::pow(10, 2 * u(rng) - 1),
                                 (u(rng) < 0.3 ? 1 : -1) * std::pow(10, -2 + 2 * u(rng))};
    if (model == FitModel::kExp2c) truth.push_back(4 * u(rng) - 2);
    const double x1 = 2 + 20 * u(rng);
    Points p = Sample(model, truth, 0, x1, 60);
    double scale = 0.0;
    for (double y : p.y) scale = std::max(scale, std::abs(y));
    const Points noise = Sample(FitModel::kExp1, {0.0, 0.0}, 0, 1, 60, scale * std::pow(10, -1 - 3 * u(rng)), k);
    for (size_t i = 0; i < p.y.size(); ++i) p.y[i] += noise.y[i];
    const CurveFit fit = FitCurve(model, p.x, p.y);
    const double sse = SumOfSquares(model, fit.params, p), at_truth = SumOfSquares(model, truth, p);
    if (!(sse <= at_truth * (1 + 1e-9))) {
      ++worse;
      ADD_FAILURE() << "problem " << k << " (" << FitModelName(model) << "): sse " << sse << " > " << at_truth;
    }
  }
  EXPECT_EQ(worse, 0);
}

// --- Robust losses ---------------------------------------------------------------------------------

double WorstRelativeError(const std::vector<double>& a, const std::vector<double>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - truth[i]) / std::abs(truth[i]));
  return worst;
}

TEST(CurveFitRobust, TenPercentOutliersMoveLeastSquaresButNotHuberOrCauchy) {
  const std::vector<double> truth = {3.0, -1.5, 1.0, -0.2};
  Points p = Sample(FitModel::kExp2, truth, 0, 10, 100, 0.005, 3);
  // Every tenth point mis-detected: 0.3 .. 0.7 too high (the curve is 0.14 .. 4).
  for (size_t i = 5; i < p.y.size(); i += 10) p.y[i] += 0.3 + 0.04 * (i % 11);
  const CurveFit ls = FitCurve(FitModel::kExp2, p.x, p.y);
  CurveFitOptions options;
  options.loss = RobustLoss::kHuber;
  const CurveFit huber = FitCurve(FitModel::kExp2, p.x, p.y, options);
  options.loss = RobustLoss::kCauchy;
  const CurveFit cauchy = FitCurve(FitModel::kExp2, p.x, p.y, options);
  std::cout << "worst relative parameter error: least squares " << WorstRelativeError(ls.params, truth) << ", huber "
            << WorstRelativeError(huber.params, truth) << " (scale " << huber.loss_scale << "), cauchy "
            << WorstRelativeError(cauchy.params, truth) << " (scale " << cauchy.loss_scale << ")\n";
  EXPECT_GT(WorstRelativeError(ls.params, truth), 0.1);
  EXPECT_LT(WorstRelativeError(huber.params, truth), 0.03);
  EXPECT_LT(WorstRelativeError(cauchy.params, truth), 0.03);
  // The automatic scale is 1.4826 MAD of the least-squares residuals: of the
  // order of the inliers' noise, far below the outliers' 0.3 .. 0.7.
  EXPECT_GT(huber.loss_scale, 0.002);
  EXPECT_LT(huber.loss_scale, 0.1);
  EXPECT_EQ(huber.loss, RobustLoss::kHuber);
}

TEST(CurveFitRobust, GivenScaleIsUsed) {
  const std::vector<double> truth = {2.5, -0.8};
  const Points p = Sample(FitModel::kExp1, truth, 0, 5, 40, 0.01, 2);
  CurveFitOptions options;
  options.loss = RobustLoss::kCauchy;
  options.loss_scale = 0.05;
  const CurveFit fit = FitCurve(FitModel::kExp1, p.x, p.y, options);
  EXPECT_DOUBLE_EQ(fit.loss_scale, 0.05);
  EXPECT_LT(WorstRelativeError(fit.params, truth), 0.02);
}

// --- Standard errors ---------------------------------------------------------------------------------

// The reported standard errors against the spread of the estimates over many
// noise draws (the definition of a standard error).
void ExpectStandardErrorsMatchSpread(FitModel model, const std::vector<double>& truth, double x0, double x1, int n,
                                     double noise, int seeds) {
  const int p = ParameterCount(model);
  std::vector<double> sum(p, 0.0), sum_sq(p, 0.0), reported(p, 0.0);
  for (int s = 0; s < seeds; ++s) {
    const Points pts = Sample(model, truth, x0, x1, n, noise, 1000 + s);
    const CurveFit fit = FitCurve(model, pts.x, pts.y);
    ASSERT_FALSE(fit.degenerate) << fit.degenerate_reason;
    for (int i = 0; i < p; ++i) {
      sum[i] += fit.params[i];
      sum_sq[i] += fit.params[i] * fit.params[i];
      reported[i] += fit.standard_errors[i] / seeds;
    }
  }
  for (int i = 0; i < p; ++i) {
    const double mean = sum[i] / seeds;
    const double spread = std::sqrt((sum_sq[i] - seeds * mean * mean) / (seeds - 1));
    std::cout << FitModelName(model) << " " << ParameterNames(model)[i] << ": spread " << spread
              << ", mean reported standard error " << reported[i] << "\n";
    // With `seeds` draws the spread itself is uncertain by ~1/sqrt(2 seeds) (7 % at 100).
    EXPECT_NEAR(reported[i] / spread, 1.0, 0.2) << ParameterNames(model)[i];
  }
}

TEST(CurveFitStandardErrors, Exp1MatchSpreadOverNoiseSeeds) {
  ExpectStandardErrorsMatchSpread(FitModel::kExp1, {2.5, -0.8}, 0, 5, 40, 0.02, 200);
}

TEST(CurveFitStandardErrors, Exp2MatchSpreadOverNoiseSeeds) {
  ExpectStandardErrorsMatchSpread(FitModel::kExp2, {3.0, -1.5, 1.0, -0.2}, 0, 10, 60, 0.01, 100);
}

// --- Degenerate fits -----------------------------------------------------------------------------------

TEST(CurveFitDegenerate, Exp2OnOneExponentialSaysSo) {
  const Points p = Sample(FitModel::kExp1, {3.0, -0.5}, 0, 10, 60);
  const CurveFit fit = FitCurve(FitModel::kExp2, p.x, p.y);
  std::cout << "reason: " << fit.degenerate_reason << "\n";
  EXPECT_TRUE(fit.degenerate);
  EXPECT_FALSE(fit.degenerate_reason.empty());
  // Still the least-squares curve: exp1 data is an exp2 with coincident terms.
  EXPECT_LT(fit.rmse, 1e-9);
}

TEST(CurveFitDegenerate, Exp2cOnAStraightLineSaysSo) {
  // y = 2 - x/10 has no exponential in it: exp2c can only approach it (rates to 0).
  Points p;
  for (int i = 0; i < 30; ++i) {
    p.x.push_back(i);
    p.y.push_back(2.0 - i / 10.0);
  }
  const CurveFit fit = FitCurve(FitModel::kExp2c, p.x, p.y);
  std::cout << "reason: " << fit.degenerate_reason << "\n";
  EXPECT_TRUE(fit.degenerate);
}

TEST(CurveFitDegenerate, WellPosedFitIsNot) {
  const Points p = Sample(FitModel::kExp2, {3.0, -1.5, 1.0, -0.2}, 0, 10, 60, 0.01);
  const CurveFit fit = FitCurve(FitModel::kExp2, p.x, p.y);
  EXPECT_FALSE(fit.degenerate) << fit.degenerate_reason;
  for (double e : fit.standard_errors) EXPECT_TRUE(std::isfinite(e) && e > 0);
}

// --- Bad input -------------------------------------------------------------------------------------------

TEST(CurveFitBadInput, TooFewPoints) {
  const InputError e = ThrowsInputError(
      [] { FitCurve(FitModel::kExp2, {1, 2, 3, 4}, {1, 2, 3, 4}, {}, "pts.csv"); });
  EXPECT_EQ(e.file(), "pts.csv");
  EXPECT_NE(std::string(e.what()).find("needs at least 5"), std::string::npos) << e.what();
  // exp1 with three points is enough.
  EXPECT_NO_THROW(FitCurve(FitModel::kExp1, {1, 2, 3}, {3, 2, 1.5}, {}, "pts.csv"));
}

TEST(CurveFitBadInput, NaNAndInfinity) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  InputError e = ThrowsInputError([&] { FitCurve(FitModel::kExp1, {1, 2, 3, 4}, {1, nan, 3, 4}, {}, "pts.csv"); });
  EXPECT_EQ(e.file(), "pts.csv");
  EXPECT_EQ(e.field(), "point 2");
  e = ThrowsInputError([&] { FitCurve(FitModel::kExp1, {1, 2, inf, 4}, {1, 2, 3, 4}, {}, "pts.csv"); });
  EXPECT_EQ(e.file(), "pts.csv");
  EXPECT_EQ(e.field(), "point 3");
}

TEST(CurveFitBadInput, AllXEqual) {
  const InputError e = ThrowsInputError([] { FitCurve(FitModel::kExp1, {2, 2, 2, 2}, {1, 2, 3, 4}, {}, "pts.csv"); });
  EXPECT_EQ(e.file(), "pts.csv");
  EXPECT_NE(std::string(e.what()).find("same x"), std::string::npos) << e.what();
}

TEST(CurveFitBadInput, UnknownModelName) {
  const InputError e = ThrowsInputError([] { ParseFitModel("exp3", "", "--model"); });
  EXPECT_EQ(std::string(e.what()), "--model: unknown model \"exp3\" (expected exp1|exp2|exp2c|pinhole)");
}

// --- rovio fit-curve --------------------------------------------------------------------------------------

class FitCurveCli : public CommandLineTest {
 protected:
  FitCurveCli() : CommandLineTest("rovio_fit_curve_test") {}

  std::string WriteCsv(const std::string& name, const std::string& text) {
    WriteText(dir_ / name, text);
    return (dir_ / name).string();
  }

  // Exit 2 and exactly one line on stderr, which is returned.
  std::string BadInputLine(const std::string& args) {
    const CommandResult r = RunBadInput(args);
    EXPECT_TRUE(r.out.empty()) << r.out;
    return r.err;
  }
};

TEST_F(FitCurveCli, JsonOutputHasTheFit) {
  const std::vector<double> truth = {3.0, -1.5, 1.0, -0.2, 0.5};
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y\n";
  for (int i = 0; i <= 40; ++i) csv << 0.25 * i << "," << EvaluateFit(FitModel::kExp2c, truth, 0.25 * i) << "\n";
  const std::string path = WriteCsv("points.csv", csv.str());
  const CommandResult r = Run("fit-curve " + path + " --model exp2c --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json json = ParseJsonText(r.out, "stdout");
  EXPECT_EQ(json.at("model"), "exp2c");
  const std::vector<std::string> names = {"a", "b", "c", "d", "e"};
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_NEAR(json.at("params").at(names[i]).get<double>(), truth[i], 1e-6 * std::abs(truth[i])) << names[i];
    EXPECT_TRUE(json.at("stderr").at(names[i]).is_number()) << names[i];
  }
  EXPECT_LT(json.at("rmse").get<double>(), 1e-9);
  EXPECT_GT(json.at("iterations").get<int>(), 0);
  EXPECT_FALSE(json.at("degenerate").get<bool>());
}

TEST_F(FitCurveCli, TableWithRobustLoss) {
  const std::string path = WriteCsv("points.csv", "x,y\n0,2\n1,1.2\n2,0.75\n3,0.45\n4,0.27\n5,9\n");
  const CommandResult r = Run("fit-curve " + path + " --model exp1 --loss huber");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("loss huber (scale"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rmse"), std::string::npos) << r.out;
}

TEST_F(FitCurveCli, CsvWithoutHeaderWithCommentsTabsAndSpaces) {
  const std::string path = WriteCsv("bare.csv", "# distance, row\n1,2\n\n2\t3\n3 5\n  4  8 \n");
  const CommandResult r = Run("fit-curve " + path + " --model exp1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ParseJsonText(r.out, "stdout").at("points"), 4);
}

TEST_F(FitCurveCli, CsvWithAnotherHeader) {
  const std::string path = WriteCsv("other.csv", "distance,row\n1,2\n2,3\n3,5\n");
  const std::string err = BadInputLine("fit-curve " + path + " --model exp1 --json");
  EXPECT_NE(err.find(path + ": line 1: expected the header \"x,y\" or numbers, got \"distance,row\""),
            std::string::npos)
      << err;
}

TEST_F(FitCurveCli, NaNValueNamesTheLine) {
  const std::string path = WriteCsv("nan.csv", "x,y\n1,2\n2,3\n3,nan\n4,8\n");
  const std::string err = BadInputLine("fit-curve " + path + " --model exp1 --json");
  EXPECT_NE(err.find(path + ": line 4: y: NaN or infinite value: \"nan\""), std::string::npos) << err;
}

TEST_F(FitCurveCli, TooFewPoints) {
  const std::string path = WriteCsv("few.csv", "x,y\n1,2\n2,3\n3,5\n");
  const std::string err = BadInputLine("fit-curve " + path + " --model exp2 --json");
  EXPECT_NE(err.find(path + ": points: 3 points, model exp2 needs at least 5"), std::string::npos) << err;
}

TEST_F(FitCurveCli, NotANumberAndThreeColumns) {
  std::string path = WriteCsv("word.csv", "x,y\n1,2\nten,3\n");
  std::string err = BadInputLine("fit-curve " + path + " --model exp1");
  EXPECT_NE(err.find(path + ": line 3: x: not a number: \"ten\""), std::string::npos) << err;
  path = WriteCsv("three.csv", "x,y\n1,2,3\n");
  err = BadInputLine("fit-curve " + path + " --model exp1");
  EXPECT_NE(err.find(path + ": line 2: expected two values \"x,y\", got 3"), std::string::npos) << err;
}

}  // namespace
}  // namespace rovio
