// Loop closure of a 360-degree scan and 2D scan matching, against hand-made cases.

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/camera_model.h"
#include "core/scan_matching.h"
#include "core/scan_poses.h"

namespace rovio {
namespace {

TEST(CorrectLoopTest, SpreadsTheResidualSoTheTurnCloses) {
  // 18 steps of 20 deg measured 0.1 deg too large each: 1.8 deg too much in all.
  std::vector<StepRotation> steps(18, StepRotation{DegToRad(20.1), 0.0});
  const LoopCorrectedHeadings out = CorrectLoop(steps);
  EXPECT_EQ(out.turns, 1);
  EXPECT_NEAR(RadToDeg(out.loop_residual_rad), 1.8, 1e-9);
  for (int k = 0; k < 18; ++k) EXPECT_NEAR(RadToDeg(out.heading_rad[k]), 20.0 * k, 1e-9) << k;
}

TEST(CorrectLoopTest, WeighsTheResidualByVariance) {
  // One noisy step took the whole error: with variances it takes most of the correction.
  std::vector<StepRotation> steps(4, StepRotation{DegToRad(90.0), 1e-6});
  steps[2] = StepRotation{DegToRad(94.0), 99e-6};  // 99 times the variance of the others
  const LoopCorrectedHeadings out = CorrectLoop(steps);
  EXPECT_NEAR(RadToDeg(out.loop_residual_rad), 4.0, 1e-9);
  // Shares: 1/102 for the good steps, 99/102 for the noisy one (worked by hand).
  const double good = 90.0 - 4.0 / 102.0;
  EXPECT_NEAR(RadToDeg(out.heading_rad[1]), good, 1e-9);
  EXPECT_NEAR(RadToDeg(out.heading_rad[2]), 2 * good, 1e-9);
  EXPECT_NEAR(RadToDeg(out.heading_rad[3]), 2 * good + 94.0 - 4.0 * 99.0 / 102.0, 1e-9);
}

TEST(CorrectLoopTest, LostTurnStaysLost) {
  // A lost command: the robot did not turn and the images say 0; the rest still closes.
  std::vector<StepRotation> steps(19, StepRotation{DegToRad(20.0), 0.0});
  steps[5].yaw_rad = 0.0;
  const LoopCorrectedHeadings out = CorrectLoop(steps);
  EXPECT_EQ(out.turns, 1);
  EXPECT_NEAR(out.loop_residual_rad, 0.0, 1e-12);
  EXPECT_NEAR(out.heading_rad[6], out.heading_rad[5], 1e-12);
}

TEST(CorrectLoopTest, HeadingSigmaIsAPartialSumsVarianceGivenTheClosedTurn) {
  // Variances 1, 1, 2 (x 1e-4 rad^2), total 4: heading 1 has 1 - 1/4 = 0.75,
  // heading 2 has 2 - 4/4 = 1 (worked by hand); heading 0 is the reference.
  const std::vector<StepRotation> steps = {{DegToRad(120.0), 1e-4}, {DegToRad(120.0), 1e-4}, {DegToRad(120.0), 2e-4}};
  const LoopCorrectedHeadings out = CorrectLoop(steps);
  ASSERT_EQ(out.heading_sigma_rad.size(), 3u);
  EXPECT_DOUBLE_EQ(out.heading_sigma_rad[0], 0.0);
  EXPECT_NEAR(out.heading_sigma_rad[1], std::sqrt(0.75e-4), 1e-12);
  EXPECT_NEAR(out.heading_sigma_rad[2], std::sqrt(1e-4), 1e-12);
  // A closing step that says nothing (a huge variance) leaves the chain's own sums.
  std::vector<StepRotation> open = steps;
  open.push_back({DegToRad(0.0), 1e6});
  const LoopCorrectedHeadings chained = CorrectLoop(open);
  EXPECT_NEAR(chained.heading_sigma_rad[3], std::sqrt(4e-4), 1e-6);
  // Without variances there is nothing to tell.
  EXPECT_EQ(CorrectLoop(std::vector<StepRotation>(3, StepRotation{DegToRad(120.0), 0.0})).heading_sigma_rad,
            std::vector<double>(3, 0.0));
}

TEST(CorrectLoopTest, RefusesTooFewSteps) { EXPECT_THROW(CorrectLoop({StepRotation{}}), InputError); }

std::vector<Eigen::Vector2d> RoomOutline() {
  // An L-shaped room outline sampled every 2 cm: no symmetry for ICP to slide along.
  std::vector<Eigen::Vector2d> points;
  const auto segment = [&](Eigen::Vector2d a, Eigen::Vector2d b) {
    const int n = static_cast<int>((b - a).norm() / 0.02);
    for (int i = 0; i < n; ++i) points.push_back(a + (b - a) * (double(i) / n));
  };
  segment({-1, -1}, {3, -1});
  segment({3, -1}, {3, 1});
  segment({3, 1}, {1, 1});
  segment({1, 1}, {1, 2});
  segment({1, 2}, {-1, 2});
  segment({-1, 2}, {-1, -1});
  return points;
}

TEST(AlignPointsTest, RecoversAKnownOffset) {
  const std::vector<Eigen::Vector2d> target = RoomOutline();
  Eigen::Isometry2d truth = Eigen::Isometry2d::Identity();
  truth.linear() = Eigen::Rotation2Dd(DegToRad(4.0)).toRotationMatrix();
  truth.translation() = Eigen::Vector2d(0.15, -0.08);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector2d> source;
  for (size_t i = 0; i < target.size(); i += 2) {
    // A partial view (x < 2 m), displaced by the inverse of `truth`, with noise.
    if (target[i].x() > 2.0) continue;
    source.push_back(truth.inverse() * target[i] + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  const IcpResult result = AlignPoints(source, target);
  ASSERT_TRUE(result.ok);
  EXPECT_NEAR(result.transform.translation().x(), 0.15, 0.005);
  EXPECT_NEAR(result.transform.translation().y(), -0.08, 0.005);
  EXPECT_NEAR(RadToDeg(std::atan2(result.transform.linear()(1, 0), result.transform.linear()(0, 0))), 4.0, 0.2);
  EXPECT_LT(result.rms_m, 0.012);
}

TEST(AlignPointsTest, LeavesOpenCVsRandomGeneratorAsItWas) {
  // The k-d tree is built from a fixed state (so the same scans always match
  // alike); the caller's generator must not notice.
  std::vector<Eigen::Vector2d> target = RoomOutline();
  std::vector<Eigen::Vector2d> source;
  for (const Eigen::Vector2d& p : target) source.push_back(p + Eigen::Vector2d(0.05, -0.03));
  cv::theRNG().state = 12345;
  const IcpResult first = AlignPoints(source, target);
  EXPECT_EQ(cv::theRNG().state, 12345u);
  cv::theRNG().state = 777;
  const IcpResult second = AlignPoints(source, target);
  EXPECT_EQ(cv::theRNG().state, 777u);
  EXPECT_TRUE(first.transform.isApprox(second.transform, 0.0));
}

TEST(AlignPointsTest, RefusesWhenThereIsNoOverlap) {
  const std::vector<Eigen::Vector2d> target = RoomOutline();
  std::vector<Eigen::Vector2d> source;
  for (const auto& p : target) source.push_back(p + Eigen::Vector2d(20.0, 0.0));
  EXPECT_FALSE(AlignPoints(source, target).ok);
}

// A station placed after a move whose heading was 30 deg off: the error swings
// the view about where the move began (the pivot), plus a small slip.
TEST(AlignPointsWithSearchTest, RecoversATurnBeyondIcpsBasin) {
  const std::vector<Eigen::Vector2d> target = RoomOutline();
  const Eigen::Vector2d pivot(0.2, 0.1);
  Eigen::Isometry2d truth = Eigen::Isometry2d::Identity();
  const Eigen::Rotation2Dd turn(DegToRad(-30.0));
  truth.linear() = turn.toRotationMatrix();
  truth.translation() = pivot - turn * pivot + Eigen::Vector2d(0.07, -0.12);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector2d> source;
  for (size_t i = 0; i < target.size(); i += 2) {
    if (target[i].x() > 2.0) continue;
    source.push_back(truth.inverse() * target[i] + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  const IcpResult plain = AlignPoints(source, target);
  const double plain_turn = RadToDeg(std::atan2(plain.transform.linear()(1, 0), plain.transform.linear()(0, 0)));
  EXPECT_TRUE(!plain.ok || std::abs(plain_turn + 30.0) > 1.0) << "plain ICP alone should not get there";

  const IcpResult result = AlignPointsWithSearch(source, target, pivot);
  ASSERT_TRUE(result.ok);
  EXPECT_NEAR(RadToDeg(std::atan2(result.transform.linear()(1, 0), result.transform.linear()(0, 0))), -30.0, 0.2);
  EXPECT_NEAR(result.transform.translation().x(), truth.translation().x(), 0.01);
  EXPECT_NEAR(result.transform.translation().y(), truth.translation().y(), 0.01);
}

TEST(ThinPointsTest, KeepsOneMeanPointPerCell) {
  const std::vector<Eigen::Vector2d> points = {{0.01, 0.01}, {0.03, 0.03}, {0.11, 0.02}, {-0.01, 0.0}};
  std::vector<Eigen::Vector2d> thinned = ThinPoints(points, 0.05);
  ASSERT_EQ(thinned.size(), 3u);  // cells (0,0), (2,0), (-1,0)
  std::sort(thinned.begin(), thinned.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  EXPECT_NEAR(thinned[0].x(), -0.01, 1e-12);
  EXPECT_NEAR(thinned[1].x(), 0.02, 1e-12);
  EXPECT_NEAR(thinned[1].y(), 0.02, 1e-12);
  EXPECT_NEAR(thinned[2].x(), 0.11, 1e-12);
}

TEST(FitRigid2DTest, ExactForNoiseFreePairs) {
  Eigen::Isometry2d truth = Eigen::Isometry2d::Identity();
  truth.linear() = Eigen::Rotation2Dd(DegToRad(-30.0)).toRotationMatrix();
  truth.translation() = Eigen::Vector2d(1.0, 2.0);
  const std::vector<Eigen::Vector2d> from = {{0, 0}, {1, 0}, {0, 2}, {3, 1}};
  std::vector<Eigen::Vector2d> to;
  for (const auto& p : from) to.push_back(truth * p);
  const Eigen::Isometry2d fit = FitRigid2D(from, to);
  EXPECT_TRUE(fit.matrix().isApprox(truth.matrix(), 1e-12));
}

}  // namespace
}  // namespace rovio
