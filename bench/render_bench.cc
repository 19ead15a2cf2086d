// Rendering speed of the synthetic Rovio: one 640x480 frame of the lab world on
// one core, against a same-run baseline of OpenCV filling the same image with a
// 7x7 Gaussian blur (a fixed, well-known amount of per-pixel work).

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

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

void BM_RenderFrame(benchmark::State& state) {
  Fixture& f = Shared();
  rovio::RenderOptions options;
  options.supersample = static_cast<int>(state.range(0));
  options.column_truth = state.range(1) != 0;
  const rovio::Pose2D pose{0.3, -0.2, 0.6};
  f.renderer->Render(f.robot, rovio::Head::kDown, pose, {}, options, 1);  // warm the ray cache
  uint64_t seed = 0;
  for (auto _ : state) {
    rovio::RenderedFrame frame = f.renderer->Render(f.robot, rovio::Head::kDown, pose, {}, options, ++seed);
    benchmark::DoNotOptimize(frame.image.data);
  }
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

}  // namespace

BENCHMARK_MAIN();
