// Rendering speed of the synthetic Rovio: one 640x480 frame of the lab world on
// one core, against a same-run baseline of OpenCV filling the same image with a
// 7x7 Gaussian blur (a fixed, well-known amount of per-pixel work).

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <filesystem>

#include "bench/bench_util.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace {

struct Fixture {
  Fixture() : robot(rovio::LoadRobot("rovio-a")) {
    rovio::Scene scene = rovio::LoadWorld("lab");
    rovio::PrepareSceneTextures(scene, 1);
    renderer = std::make_unique<rovio::Renderer>(std::move(scene));
  }
  rovio::RobotParams robot;
  std::unique_ptr<rovio::Renderer> renderer;
};

Fixture& Shared() {
  static Fixture fixture;
  return fixture;
}

// Seconds per call of the baseline: OpenCV's 7x7 Gaussian blur of a 640x480 colour image.
double BaselineSeconds() {
  cv::Mat image(480, 640, CV_8UC3), out;
  cv::randu(image, 0, 255);
  return rovio::SecondsPerCall(
      [&] {
        cv::GaussianBlur(image, out, cv::Size(7, 7), 0);
        benchmark::DoNotOptimize(out.data);
      },
      400);
}

void BM_RenderFrame(benchmark::State& state) {
  Fixture& f = Shared();
  rovio::RenderOptions options;
  options.supersample = static_cast<int>(state.range(0));
  options.column_truth = state.range(1) != 0;
  const rovio::Pose2D pose{0.3, -0.2, 0.6};
  f.renderer->Render(f.robot, rovio::Head::kDown, pose, {}, options, 1);  // warm the ray cache
  uint64_t seed = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    rovio::RenderedFrame frame = f.renderer->Render(f.robot, rovio::Head::kDown, pose, {}, options, ++seed);
    benchmark::DoNotOptimize(frame.image.data);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // The frame's time in units of the same-run baseline (noisy machines: ratios, not ms).
  state.counters["x_gaussian7x7"] = seconds / state.iterations() / BaselineSeconds();
  state.SetLabel("supersample " + std::to_string(options.supersample) + (options.column_truth ? " + column truth" : ""));
}
BENCHMARK(BM_RenderFrame)->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond);

void BM_BaselineGaussian7x7(benchmark::State& state) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 120, 150)), out;
  cv::randu(image, 0, 255);
  for (auto _ : state) {
    cv::GaussianBlur(image, out, cv::Size(7, 7), 0);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_BaselineGaussian7x7)->Unit(benchmark::kMillisecond);

// The default world's whole dataset (every set), as `rovio synth` renders it on all cores.
void BM_SynthDefaultDataset(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rovio_bench_synth";
  rovio::SynthOptions options;
  options.quiet = true;
  options.force = true;
  int frames = 0;
  for (auto _ : state) frames = rovio::Synthesize(dir.string(), options).frames;
  state.counters["frames"] = frames;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SynthDefaultDataset)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
