// Rotation estimation per pair of 640x480 frames on one core: SIFT, ORB, AKAZE,
// upright SURF (each over the whole band and with the column crop of a
// predicted turn) and phase correlation, on two noisy lab renders (sensor
// effects, JPEG quality 70) 20 degrees apart. Against a same-run baseline of
// plain OpenCV on the same pair: cvtColor to grey and a 7x7 GaussianBlur of both
// images. Reported as x_baseline (time / baseline time; noisy machines: ratios,
// not ms) and ms_per_pair.
//
// BM_DetectDescribe: one whole 640x480 grey frame (the noisy before render)
// detected and described by ORB as the rotation estimator configures it (the
// baseline, timed in the same loop) and by U-SURF (core/surf.h, the estimator's
// threshold, at most as many features): ms_per_image and x_orb (the issue's
// goal: under 2).

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <opencv2/features2d.hpp>

#include <chrono>
#include <functional>

#include "bench/bench_util.h"
#include "core/rotation_estimation.h"
#include "core/surf.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace {

constexpr double kTurnDeg = 20.0;  // the scan's step

cv::Mat JpegRoundTrip(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 70});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

// The down head facing the desk, chair and boxes, then turned 20 deg to the left.
struct Pair {
  Pair() : robot(rovio::LoadRobot("rovio-a")) {
    rovio::Scene scene = rovio::LoadWorld("lab");
    rovio::PrepareSceneTextures(scene, 1);
    const rovio::Renderer renderer(std::move(scene));
    rovio::RenderOptions options;
    options.column_truth = false;
    before = JpegRoundTrip(renderer.Render(robot, rovio::Head::kDown, {0.0, 0.0, 0.0}, {}, options, 21).image);
    after = JpegRoundTrip(
        renderer.Render(robot, rovio::Head::kDown, {0.0, 0.0, rovio::DegToRad(kTurnDeg)}, {}, options, 22).image);
  }
  rovio::RobotParams robot;
  cv::Mat before;
  cv::Mat after;
};

const Pair& SharedPair() {
  static const Pair pair;
  return pair;
}

void Baseline(const cv::Mat& before, const cv::Mat& after) {
  cv::Mat grey, blurred;
  for (const cv::Mat* image : {&before, &after}) {
    cv::cvtColor(*image, grey, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(grey, blurred, cv::Size(7, 7), 0);
    benchmark::DoNotOptimize(blurred.data);
  }
}

// Seconds per pair of the baseline, measured once in this run.
double BaselineSeconds() {
  static const double seconds = rovio::SecondsPerCall([] { Baseline(SharedPair().before, SharedPair().after); }, 300);
  return seconds;
}

// Times `work` per pair of images, alone and as a multiple of the baseline's.
void Measure(benchmark::State& state, const std::function<void()>& work) {
  rovio::Measure(state, work, {"ms_per_pair"}, {{"x_baseline", BaselineSeconds}});
}

void BM_Baseline_Grey_Blur7(benchmark::State& state) {
  Measure(state, [] { Baseline(SharedPair().before, SharedPair().after); });
}
BENCHMARK(BM_Baseline_Grey_Blur7)->Unit(benchmark::kMillisecond);

// Args: method, predicted turn given (1) or not (0).
void BM_Rotation(benchmark::State& state) {
  const Pair& pair = SharedPair();
  rovio::RotationOptions options;
  options.method = static_cast<rovio::RotationMethod>(state.range(0));
  const rovio::RotationEstimator estimator(pair.robot, rovio::Head::kDown, options);
  rovio::RotationHints hints;
  if (state.range(1) != 0) hints.predicted_yaw_rad = rovio::DegToRad(kTurnDeg);
  rovio::RotationEstimate estimate;
  Measure(state, [&] {
    estimate = estimator.Estimate(pair.before, pair.after, hints);
    benchmark::DoNotOptimize(estimate.yaw_rad);
  });
  state.counters["error_deg"] = rovio::RadToDeg(estimate.yaw_rad) - kTurnDeg;
  state.counters["inliers"] = estimate.inliers;
  state.SetLabel(std::string(rovio::RotationMethodName(options.method)) +
                 (hints.predicted_yaw_rad ? " + predicted-turn crop" : "") + (estimate.ok ? "" : " (not ok)"));
}
BENCHMARK(BM_Rotation)
    ->Args({static_cast<int>(rovio::RotationMethod::kSift), 0})
    ->Args({static_cast<int>(rovio::RotationMethod::kSift), 1})
    ->Args({static_cast<int>(rovio::RotationMethod::kOrb), 0})
    ->Args({static_cast<int>(rovio::RotationMethod::kOrb), 1})
    ->Args({static_cast<int>(rovio::RotationMethod::kAkaze), 0})
    ->Args({static_cast<int>(rovio::RotationMethod::kAkaze), 1})
    ->Args({static_cast<int>(rovio::RotationMethod::kPhase), 0})
    ->Args({static_cast<int>(rovio::RotationMethod::kSurf), 0})
    ->Args({static_cast<int>(rovio::RotationMethod::kSurf), 1})
    ->Unit(benchmark::kMillisecond);

// The before frame in grey: both detectors get the same input.
const cv::Mat& SharedGrey() {
  static const cv::Mat grey = [] {
    cv::Mat g;
    cv::cvtColor(SharedPair().before, g, cv::COLOR_BGR2GRAY);
    return g;
  }();
  return grey;
}

// ORB and U-SURF with the rotation estimator's defaults (rotation_estimation.cc's MakeDetector).
cv::Ptr<cv::Feature2D> FeatureDetector(bool surf) {
  const rovio::RotationOptions o;
  if (!surf) {
    return cv::ORB::create(o.max_features, 1.2f, 4, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, o.orb_fast_threshold);
  }
  rovio::SurfOptions s;
  s.hessian_threshold = o.surf_hessian_threshold;
  s.max_features = o.max_features;
  return rovio::UprightSurf::create(s);
}

int DetectAndDescribe(cv::Feature2D& detector) {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  detector.detectAndCompute(SharedGrey(), cv::noArray(), keypoints, descriptors);
  benchmark::DoNotOptimize(descriptors.data);
  return static_cast<int>(keypoints.size());
}

// Arg 0: ORB alone. Arg 1: ORB and U-SURF alternately on the same image in one
// loop, each timed on its own, so that a load that changes during the run
// slows both alike: ms_per_image (U-SURF), orb_ms_per_image and x_orb.
void BM_DetectDescribe(benchmark::State& state) {
  const bool surf = state.range(0) != 0;
  const cv::Ptr<cv::Feature2D> orb = FeatureDetector(false);
  const cv::Ptr<cv::Feature2D> usurf = FeatureDetector(true);
  DetectAndDescribe(*orb);  // warm-up: allocations, OpenCV's lazily built tables
  DetectAndDescribe(*usurf);
  using Clock = std::chrono::steady_clock;
  double orb_seconds = 0.0, surf_seconds = 0.0;
  int orb_keypoints = 0, surf_keypoints = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    orb_keypoints = DetectAndDescribe(*orb);
    const auto middle = Clock::now();
    if (surf) surf_keypoints = DetectAndDescribe(*usurf);
    const auto end = Clock::now();
    orb_seconds += std::chrono::duration<double>(middle - start).count();
    surf_seconds += std::chrono::duration<double>(end - middle).count();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["orb_ms_per_image"] = 1e3 * orb_seconds / n;
  state.counters["orb_keypoints"] = orb_keypoints;
  if (surf) {
    state.counters["ms_per_image"] = 1e3 * surf_seconds / n;
    state.counters["keypoints"] = surf_keypoints;
    state.counters["x_orb"] = surf_seconds / orb_seconds;
  }
  state.SetLabel(surf ? "U-SURF 640x480 against ORB in the same loop" : "ORB 640x480 (baseline)");
}
BENCHMARK(BM_DetectDescribe)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core: OpenCV would otherwise split detection and DFTs over threads
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
