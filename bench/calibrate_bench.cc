// `rovio calibrate` of the default dataset (lab world, robot rovio-a; its
// calibration and chessboard sets, rendered once before any timing), against a
// same-run baseline: core's edge finder on the same calibration frames (read
// from disk, as calibrate reads them), the least a calibration from these
// frames must do. Reported as x_baseline (time / baseline time) and seconds.

#include <benchmark/benchmark.h>
#include <unistd.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <functional>
#include <string>

#include "bench/bench_util.h"
#include "core/base_row_extraction.h"
#include "calib/calibration.h"
#include "calib/floor_model_fit.h"
#include "core/dataset.h"
#include "core/edge_boundary.h"
#include "datasets/synth.h"

namespace {

namespace fs = std::filesystem;

// The default dataset's calibration and chessboard sets, rendered once.
struct DefaultDataset {
  DefaultDataset() {
    dir = (fs::temp_directory_path() / ("rovio_calibrate_bench_" + std::to_string(getpid()))).string();
    fs::remove_all(dir);
    rovio::SynthOptions options;  // lab, rovio-a, seed 1
    options.sets = {"calibration", "chessboard"};
    options.quiet = true;
    rovio::Synthesize(dir, options);
    dataset = rovio::LoadDataset(dir);
  }
  ~DefaultDataset() { fs::remove_all(dir); }
  std::string dir;
  rovio::Dataset dataset;
};

const DefaultDataset& Shared() {
  static const DefaultDataset data;
  return data;
}

const rovio::CalibrationOptions& Options() {
  static const rovio::CalibrationOptions options;  // the command's defaults, no progress
  return options;
}

// Core's edge finder on every calibration frame, as calibrate runs it.
void Baseline() {
  const rovio::Dataset& dataset = Shared().dataset;
  for (const rovio::Frame* frame : dataset.FramesOfSet("calibration")) {
    const cv::Mat image = cv::imread(dataset.PathOf(frame->image), cv::IMREAD_COLOR);
    benchmark::DoNotOptimize(rovio::FindEdgeBoundary(image, Options().base_rows.edges).row_px.data());
  }
}

double BaselineSeconds() {
  static const double seconds = rovio::SecondsPerCall(Baseline, 5);
  return seconds;
}

// Times `work` per call, in seconds and as a multiple of the baseline's.
void Measure(benchmark::State& state, const std::function<void()>& work) {
  rovio::Measure(state, work, {"seconds", 1.0}, {{"x_baseline", BaselineSeconds}});
}

void BM_Baseline_EdgesOfTheCalibrationFrames(benchmark::State& state) { Measure(state, Baseline); }
BENCHMARK(BM_Baseline_EdgesOfTheCalibrationFrames)->Unit(benchmark::kMillisecond)->Iterations(5);

// The whole command but the writing: lens, base rows, flat floor, curves,
// cross-validation, field of view, test split, report.
void BM_Calibrate_DefaultDataset(benchmark::State& state) {
  Measure(state, [] { benchmark::DoNotOptimize(rovio::Calibrate(Shared().dir, Options()).params.camera.fy); });
}
BENCHMARK(BM_Calibrate_DefaultDataset)->Unit(benchmark::kMillisecond)->Iterations(5);

// Its parts: the base rows alone, and the flat-floor fit of the rows.
void BM_Calibrate_BaseRowsOnly(benchmark::State& state) {
  Measure(state, [] {
    benchmark::DoNotOptimize(
        rovio::ExtractCalibrationBaseRows(Shared().dataset, 640, 480, 319.5, Options().base_rows).size());
  });
}
BENCHMARK(BM_Calibrate_BaseRowsOnly)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_Calibrate_FlatFloorFitOnly(benchmark::State& state) {
  const rovio::CalibrationResult result = rovio::Calibrate(Shared().dir, Options());
  std::vector<rovio::FloorObservation> rows;
  for (const rovio::DistanceSample& s : result.samples) {
    if (s.split == "test") continue;
    if (s.down) rows.push_back(*s.down);
    if (s.up) rows.push_back(*s.up);
  }
  rovio::FloorFitOptions options;
  options.fit_focal_length = false;
  Measure(state, [&] { benchmark::DoNotOptimize(rovio::FitFloorModel(rows, result.params, options, "bench").rms_px); });
  state.counters["frames"] = static_cast<double>(rows.size());
}
BENCHMARK(BM_Calibrate_FlatFloorFitOnly)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the other benches
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Shared();  // render before any timing
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
