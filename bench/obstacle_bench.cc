// Obstacle finding per 640x480 image on one core: floor segmentation (the first
// paper's and the robust variant) and the edge boundary (one head, and the
// head-up/head-down pair), against a same-run baseline of plain OpenCV doing the
// second paper's filter chain on the same image: 7x7 GaussianBlur, cvtColor to
// grey, Canny. Reported as x_baseline (time / baseline time; noisy machines:
// ratios, not ms) and ms_per_image.

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <functional>

#include "bench/bench_util.h"
#include "core/allocator_tuning.h"
#include "core/edge_boundary.h"
#include "core/floor_segmentation.h"
#include "core/head_agreement.h"
#include "core/scan_mapper.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace {

// One noisy lab frame per head, same pose, rendered once (sensor noise and lens
// blur on, as the Rovio delivers them).
struct Frames {
  Frames() {
    rovio::Scene scene = rovio::LoadWorld("lab");
    rovio::PrepareSceneTextures(scene, 1);
    const rovio::Renderer renderer(std::move(scene));
    const rovio::RobotParams robot = rovio::LoadRobot("rovio-a");
    rovio::RenderOptions options;
    options.column_truth = false;
    const rovio::Pose2D pose{0.0, 0.0, 0.0};  // facing the desk, chair and boxes
    down = renderer.Render(robot, rovio::Head::kDown, pose, {}, options, 11).image;
    up = renderer.Render(robot, rovio::Head::kUp, pose, {}, options, 12).image;
  }
  cv::Mat down;
  cv::Mat up;
};

const Frames& SharedFrames() {
  static const Frames frames;
  return frames;
}

void Baseline(const cv::Mat& image) {
  cv::Mat blurred, grey, edges;
  cv::GaussianBlur(image, blurred, cv::Size(7, 7), 0);
  cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  cv::Canny(grey, edges, 40, 110, 3, true);
  benchmark::DoNotOptimize(edges.data);
}

// Seconds per image of the baseline, measured once in this run.
double BaselineSeconds() {
  static const double seconds = rovio::SecondsPerCall([] { Baseline(SharedFrames().down); }, 300);
  return seconds;
}

// Runs `work` (which handles `images` images) in the benchmark loop and reports
// its time per image, alone and as a multiple of the baseline's.
void Measure(benchmark::State& state, int images, const std::function<void()>& work) {
  rovio::Measure(state, work, {"ms_per_image", 1e3, static_cast<double>(images)}, {{"x_baseline", BaselineSeconds}});
}

void BM_Baseline_Blur7Grey_Canny(benchmark::State& state) {
  Measure(state, 1, [] { Baseline(SharedFrames().down); });
}
BENCHMARK(BM_Baseline_Blur7Grey_Canny)->Unit(benchmark::kMillisecond);

void BM_FloorSegmentation_Paper(benchmark::State& state) {
  const rovio::FloorSegmentationOptions options = rovio::PaperFloorSegmentation();
  Measure(state, 1, [&] { benchmark::DoNotOptimize(rovio::SegmentFloor(SharedFrames().down, options).row_px.data()); });
}
BENCHMARK(BM_FloorSegmentation_Paper)->Unit(benchmark::kMillisecond);

void BM_FloorSegmentation_Robust(benchmark::State& state) {
  const rovio::FloorSegmentationOptions options = rovio::RobustFloorSegmentation();
  Measure(state, 1, [&] { benchmark::DoNotOptimize(rovio::SegmentFloor(SharedFrames().down, options).row_px.data()); });
}
BENCHMARK(BM_FloorSegmentation_Robust)->Unit(benchmark::kMillisecond);

void BM_EdgeBoundary_OneHead(benchmark::State& state) {
  rovio::EdgeBoundaryOptions options;
  options.ignore_bottom_rows = 250;  // the low head's false-edge cut-off
  Measure(state, 1, [&] { benchmark::DoNotOptimize(rovio::FindEdgeBoundary(SharedFrames().down, options).row_px.data()); });
}
BENCHMARK(BM_EdgeBoundary_OneHead)->Unit(benchmark::kMillisecond);

// The mapper's default: edges of each pixel's strongest colour channel.
void BM_EdgeBoundary_OneHeadColour(benchmark::State& state) {
  rovio::EdgeBoundaryOptions options;
  options.ignore_bottom_rows = 250;
  options.edges.channels = rovio::EdgeChannels::kLargestChannel;
  Measure(state, 1, [&] { benchmark::DoNotOptimize(rovio::FindEdgeBoundary(SharedFrames().down, options).row_px.data()); });
}
BENCHMARK(BM_EdgeBoundary_OneHeadColour)->Unit(benchmark::kMillisecond);

// The mapper's default obstacle finder on one image (MapperOptions' edges and
// weak contacts, FindEdgeBoundary as StepPerception::Observe calls it): the
// figure the 3 ms per image budget is about.
void BM_EdgeBoundary_MapperDefault(benchmark::State& state) {
  const rovio::MapperOptions mapper;
  rovio::EdgeBoundaryOptions options;
  options.edges = mapper.edges;
  options.weak = mapper.weak_edges;
  Measure(state, 1, [&] { benchmark::DoNotOptimize(rovio::FindEdgeBoundary(SharedFrames().down, options).row_px.data()); });
}
BENCHMARK(BM_EdgeBoundary_MapperDefault)->Unit(benchmark::kMillisecond);

// What rovio-mapper does per step by default (MapperOptions): both heads'
// colour edges with the weak floor contacts, then the head agreement check. Two
// images per call.
void BM_MapperObstacles_BothHeads(benchmark::State& state) {
  const rovio::MapperOptions mapper;
  rovio::EdgeBoundaryOptions options;
  options.edges = mapper.edges;
  options.weak = mapper.weak_edges;
  const rovio::HeadAgreementChecker checker(rovio::LoadRobot("rovio-a"), mapper.head_agreement);
  Measure(state, 2, [&] {
    const rovio::EdgeBoundary down = rovio::FindEdgeBoundary(SharedFrames().down, options);
    const rovio::EdgeBoundary up = rovio::FindEdgeBoundary(SharedFrames().up, options);
    benchmark::DoNotOptimize(checker.Check(down.row_px, down.edges, up.row_px, up.edges).down.rows_px.data());
  });
}
BENCHMARK(BM_MapperObstacles_BothHeads)->Unit(benchmark::kMillisecond);

// Two images per call: the per-image figure is half the pair's time.
void BM_EdgeBoundary_UpDownPair(benchmark::State& state) {
  const rovio::StereoEdgeOptions options;
  Measure(state, 2, [&] {
    benchmark::DoNotOptimize(rovio::MatchStereoEdges(SharedFrames().up, SharedFrames().down, options).shift_px.data());
  });
}
BENCHMARK(BM_EdgeBoundary_UpDownPair)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core: OpenCV would otherwise split its filters over threads
  rovio::ReuseFreedImageMemory();  // as rovio-mapper does; the baseline profits alike
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
