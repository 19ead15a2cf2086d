#include "classify/color_training.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <iomanip>
#include <sstream>
#include <thread>

namespace rovio {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string Percent(double fraction, int digits = 2) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << 100.0 * fraction << " %";
  return out.str();
}

// One label per colour, `predict` spread over the threads in blocks.
std::vector<int> PredictParallel(const std::vector<uint32_t>& colors, int threads,
                                 const std::function<int(uint32_t)>& predict) {
  std::vector<int> labels(colors.size());
  constexpr size_t kBlock = 4096;
  const size_t blocks = (colors.size() + kBlock - 1) / kBlock;
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (size_t b = next++; b < blocks; b = next++) {
      for (size_t i = b * kBlock; i < std::min(colors.size(), (b + 1) * kBlock); ++i) labels[i] = predict(colors[i]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, std::min<int>(threads, static_cast<int>(blocks))); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return labels;
}

Json GridToJson(const GridSearchResult& grid) {
  Json points = Json::array();
  for (const GridPoint& p : grid.points) {
    Json point = {{"C", p.settings.C},
                  {"background_weight", p.settings.background_weight},
                  {"mean_iou", p.mean_iou},
                  {"pixel_accuracy", p.accuracy},
                  {"support_vectors", p.support_vectors}};
    if (p.settings.kernel == SvmKernel::kRbf) point["gamma"] = p.settings.gamma;
    points.push_back(point);
  }
  Json best = {{"C", grid.best.C}, {"background_weight", grid.best.background_weight}};
  if (grid.best.kernel == SvmKernel::kRbf) best["gamma"] = grid.best.gamma;
  return {{"folds", grid.folds},
          {"split", "by image"},
          {"score", "mean IoU of the target classes"},
          {"points", points},
          {"best", best}};
}

// The grid a candidate's kernel is searched on.
GridSearchOptions GridFor(const ColorTrainingOptions& options, SvmKernel kernel) {
  if (options.kernel_choices.empty()) return options.grid;
  if (const auto it = options.kernel_grids.find(kernel); it != options.kernel_grids.end()) return it->second;
  GridSearchOptions grid = options.grid;
  const GridSearchOptions values = DefaultGrid(kernel);
  grid.c_values = values.c_values;
  grid.gamma_values = values.gamma_values;
  grid.background_weights = values.background_weights;
  return grid;
}

// Cheapest first: every linear candidate (in kAllColorFeatures order), then RBF.
std::vector<ColorCandidate> CandidatesOf(const ColorTrainingOptions& options) {
  std::vector<ColorFeatures> spaces = options.feature_choices;
  if (spaces.empty()) spaces = {options.features};
  std::vector<SvmKernel> kernels = options.kernel_choices;
  if (kernels.empty()) kernels = {options.kernel};
  std::stable_sort(kernels.begin(), kernels.end(),
                   [](SvmKernel a, SvmKernel b) { return a == SvmKernel::kLinear && b != SvmKernel::kLinear; });
  std::vector<ColorCandidate> candidates;
  for (SvmKernel kernel : kernels) {
    for (ColorFeatures space : spaces) {
      ColorCandidate c;
      c.features = space;
      c.kernel = kernel;
      candidates.push_back(c);
    }
  }
  return candidates;
}

GridPoint ChosenPoint(const GridSearchResult& grid) {
  for (const GridPoint& p : grid.points) {
    const SvmSettings& a = p.settings;
    if (a.C == grid.best.C && a.background_weight == grid.best.background_weight &&
        (a.kernel != SvmKernel::kRbf || a.gamma == grid.best.gamma))
      return p;
  }
  return grid.points.empty() ? GridPoint{} : grid.points.front();
}

std::string CandidateName(const ColorCandidate& c) {
  return std::string(SvmKernelName(c.kernel)) + " " + ColorFeaturesName(c.features);
}

// Grid-searches the candidates, cheapest first, while the budget lasts; returns the winner's index.
size_t ChooseCandidate(const LabelledSet& set, const ColorTrainingOptions& options,
                       std::vector<ColorCandidate>& candidates,
                       const std::function<void(const std::string&)>& progress) {
  const bool choosing = candidates.size() > 1;
  double spent = 0.0;
  std::map<SvmKernel, double> last_seconds;  // the time of the last candidate of each kernel: the next one's estimate
  size_t chosen = 0;
  bool any = false;
  for (ColorCandidate& c : candidates) {
    const auto estimate = last_seconds.find(c.kernel);
    const double expected = estimate != last_seconds.end() ? estimate->second : 0.0;
    if (any && spent + expected > options.budget_s) {
      char reason[160];
      std::snprintf(reason, sizeof reason, "time budget: %.1f s of %.1f s spent, this would take about %.1f s",
                    spent, options.budget_s, expected);
      c.skipped_because = reason;
      continue;
    }
    const auto start = Clock::now();
    GridSearchOptions grid = GridFor(options, c.kernel);
    grid.seed = options.seed;
    grid.threads = options.threads;
    if (!choosing) grid.progress = options.progress;
    c.grid = GridSearch(set, c.features, c.kernel, grid);
    c.best = ChosenPoint(c.grid);
    c.seconds = SecondsSince(start);
    c.evaluated = true;
    spent += c.seconds;
    last_seconds[c.kernel] = c.seconds;
    if (choosing) {
      char line[200];
      std::snprintf(line, sizeof line, "candidate %s: cross-validated mean IoU %.4f, pixel accuracy %.3f %% (%.1f s)",
                    CandidateName(c).c_str(), c.best.mean_iou, 100.0 * c.best.accuracy, c.seconds);
      progress(line);
    }
    // Strictly better only: a tie keeps the cheaper candidate tried before.
    if (!any || c.best.mean_iou > candidates[chosen].best.mean_iou) chosen = &c - candidates.data();
    any = true;
  }
  if (choosing) {
    std::string skipped;
    for (const ColorCandidate& c : candidates) {
      if (!c.evaluated) skipped += (skipped.empty() ? "" : ", ") + CandidateName(c);
    }
    progress("chose " + CandidateName(candidates[chosen]) +
             (skipped.empty() ? std::string() : "; skipped for the time budget: " + skipped));
  }
  return chosen;
}

Json CandidatesToJson(const std::vector<ColorCandidate>& candidates, size_t chosen, double budget_s) {
  Json rows = Json::array();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const ColorCandidate& c = candidates[i];
    Json row = {{"features", ColorFeaturesName(c.features)},
                {"kernel", SvmKernelName(c.kernel)},
                {"evaluated", c.evaluated},
                {"chosen", i == chosen}};
    if (c.evaluated) {
      row["C"] = c.best.settings.C;
      row["background_weight"] = c.best.settings.background_weight;
      row["gamma"] = c.kernel == SvmKernel::kRbf ? Json(c.best.settings.gamma) : Json(nullptr);
      row["cv_mean_iou"] = c.best.mean_iou;
      row["cv_pixel_accuracy"] = c.best.accuracy;
      row["grid_points"] = c.grid.points.size();
      row["seconds"] = c.seconds;
    } else {
      row["skipped_because"] = c.skipped_because;
    }
    rows.push_back(row);
  }
  return {{"budget_s", budget_s}, {"score", "cross-validated mean IoU of the target classes"}, {"candidates", rows}};
}

}  // namespace

ColorTrainingResult TrainColors(const Dataset& dataset, const ColorTrainingOptions& options,
                                const ColorsSection* previous) {
  const auto start = Clock::now();
  auto progress = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  ColorTrainingResult result;
  Json timings = Json::object();

  SampleOptions sample_options;
  sample_options.edge_ignore_px = options.edge_ignore_px;
  sample_options.threads = options.threads;
  sample_options.progress = options.progress;
  auto stage = Clock::now();
  result.set = LoadLabelledSet(dataset, sample_options);
  timings["read_s"] = SecondsSince(stage);
  const LabelledSet& set = result.set;
  const int labels = set.label_count();
  std::string class_list;
  for (const std::string& c : set.classes) class_list += (class_list.empty() ? "" : ", ") + c;
  progress(std::to_string(set.train.size()) + " training and " + std::to_string(set.test.size()) +
           " held-out images; classes " + class_list);

  stage = Clock::now();
  result.candidates = CandidatesOf(options);
  result.chosen = ChooseCandidate(set, options, result.candidates, progress);
  const ColorCandidate& winner = result.candidates[result.chosen];
  result.features = winner.features;
  result.kernel = winner.kernel;
  result.grid = winner.grid;
  const ColorFeatures space = result.features;
  const SvmKernel kernel = result.kernel;
  timings["grid_search_s"] = SecondsSince(stage);
  {
    std::ostringstream line;
    line << "best C " << result.grid.best.C;
    if (kernel == SvmKernel::kRbf) line << ", gamma " << result.grid.best.gamma;
    line << ", background weight " << result.grid.best.background_weight;
    progress(line.str());
  }

  stage = Clock::now();
  const std::vector<ColorCount> merged_train = MergeColorCounts(set.Images(set.train));
  const std::vector<ColorCount> samples =
      DrawBalancedSamples(merged_train, labels, options.cap_per_label, options.seed);
  const FeatureMap features{space, FitFeatureScaling(RawFeaturesOf(samples, space))};
  result.svm.emplace(ColorSvm::Train(samples, features, result.grid.best));
  const ColorSvm& svm = *result.svm;
  timings["final_training_s"] = SecondsSince(stage);
  progress("trained on " + std::to_string(samples.size()) + " samples: " + std::to_string(svm.support_vectors()) +
           " support vectors");

  stage = Clock::now();
  std::vector<size_t> all(set.images.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  const std::vector<ColorCount> merged_all = MergeColorCounts(set.Images(all));
  result.table = ChooseColorTable(svm, set.classes, merged_all, options.bits, options.min_agreement, 20000,
                                  options.seed, options.threads);
  timings["table_s"] = SecondsSince(stage);
  {
    double agreement = 0.0;
    for (const TableAgreement& a : result.table.candidates) {
      if (a.bits == result.table.bits) agreement = a.dense_agreement;
    }
    progress("colour table: " + std::to_string(result.table.bits) + " bits per channel, " + Percent(agreement, 3) +
             " of labelled pixels agree with the SVM");
  }

  Json test = Json::object();
  Json speed = Json::object();
  if (!set.test.empty()) {
    stage = Clock::now();
    const std::vector<const LabelledImage*> test_images = set.Images(set.test);
    const std::vector<ColorCount> merged_test = MergeColorCounts(test_images);
    const ColorTable& table = result.table.table;
    // Pooled and per-image metrics of one classifier on the held-out images.
    const auto score = [&](const std::function<std::vector<int>(const std::vector<uint32_t>&)>& predict,
                           std::optional<ColorMetrics>* pooled, std::optional<PerImageColorMetrics>* per_image) {
      const ImageConfusions confusions = EvaluateColorsPerImage(merged_test, test_images, labels, predict);
      pooled->emplace(ComputeColorMetrics(confusions.pooled, set.classes));
      per_image->emplace(ComputePerImageColorMetrics(confusions.images, set.classes));
      Json json = ColorMetricsToJson(**pooled);
      json["per_image"] = PerImageColorMetricsToJson(**per_image, set.classes);
      return json;
    };
    test["svm"] = score(
        [&](const std::vector<uint32_t>& colors) {
          return PredictParallel(colors, options.threads, [&](uint32_t c) { return svm.PredictDense(c); });
        },
        &result.svm_test, &result.svm_test_images);
    test["table"] = score(
        [&](const std::vector<uint32_t>& colors) {
          std::vector<int> out;
          for (uint32_t c : colors) out.push_back(table.Lookup(RedOf(c), GreenOf(c), BlueOf(c)));
          return out;
        },
        &result.table_test, &result.table_test_images);
    timings["evaluation_s"] = SecondsSince(stage);
    if (options.knn) {
      stage = Clock::now();
      const KnnColorClassifier knn(merged_train, features, options.knn_k, labels);
      const double build_s = SecondsSince(stage);
      stage = Clock::now();
      size_t colors = 0;
      test["knn"] = score(
          [&](const std::vector<uint32_t>& distinct) {
            colors = distinct.size();
            return knn.Predict(distinct);
          },
          &result.knn_test, &result.knn_test_images);
      const double query_s = SecondsSince(stage);
      test["knn"]["k"] = options.knn_k;
      test["knn"]["points"] = knn.points();
      speed["knn_build_s"] = build_s;
      speed["knn_us_per_colour"] = colors ? 1e6 * query_s / colors : 0.0;
      progress("kNN (k " + std::to_string(options.knn_k) + ", " + std::to_string(knn.points()) +
               " training colours): " + Percent(result.knn_test->pixel_accuracy) + " of held-out pixels");
    }
    progress("held-out images: SVM " + Percent(result.svm_test->pixel_accuracy) + ", table " +
             Percent(result.table_test->pixel_accuracy) + " of pixels right");
  }
  timings["total_s"] = SecondsSince(start);

  // The parameter file's section: the table, the targets, a summary.
  result.section.table = result.table.table;
  for (const std::string& c : set.classes) {
    const bool kept = previous && previous->targets.count(c);
    result.section.targets[c] = kept ? previous->targets.at(c) : DefaultTargetParams(c);
  }
  Json summary = {{"tool", "rovio train-colors"},
                  {"dataset", dataset.name},
                  {"kernel", SvmKernelName(kernel)},
                  {"features", ColorFeaturesName(space)},
                  {"C", result.grid.best.C},
                  {"background_weight", result.grid.best.background_weight},
                  {"support_vectors", svm.support_vectors()},
                  {"bits_per_channel", result.table.bits},
                  {"agreement_with_svm", result.table.ToJson()["agreement_dense_all_pixels"]}};
  if (kernel == SvmKernel::kRbf) summary["gamma"] = result.grid.best.gamma;
  if (result.table_test) {
    Json iou = Json::object();
    for (const ClassMetrics& c : result.table_test->classes) {
      if (c.name != "background") iou[c.name] = std::isfinite(c.iou) ? Json(c.iou) : Json(nullptr);
    }
    summary["test_pixel_accuracy"] = result.table_test->pixel_accuracy;
    summary["test_iou"] = iou;
  }
  result.section.training = summary;

  Json images = Json::array();
  for (const LabelledImage& image : set.images) {
    Json pixels = Json::object();
    for (int l = 0; l < labels; ++l) pixels[l == 0 ? "background" : set.classes[l - 1]] = image.pixels_per_label[l];
    images.push_back({{"frame", image.frame_id},
                      {"split", image.test ? "test" : "train"},
                      {"distinct_colours", image.colors.size()},
                      {"pixels", pixels},
                      {"ignored_px", image.ignored_px}});
  }
  Json scaling = features.scaling.ToJson();
  result.report = {{"format", "rovio-colors-report"},
                   {"version", 1},
                   {"dataset", dataset.dir},
                   {"classes", set.classes},
                   {"kernel", SvmKernelName(kernel)},
                   {"features", ColorFeaturesName(space)},
                   {"choice", CandidatesToJson(result.candidates, result.chosen, options.budget_s)},
                   {"scaling", scaling},
                   {"samples",
                    {{"per_label_cap", options.cap_per_label},
                     {"drawn", samples.size()},
                     {"distinct_training_colours", DistinctColors(merged_train).size()},
                     {"edge_ignore_px", options.edge_ignore_px}}},
                   {"grid_search", GridToJson(result.grid)},
                   {"svm",
                    {{"C", result.grid.best.C},
                     {"background_weight", result.grid.best.background_weight},
                     {"support_vectors", svm.support_vectors()}}},
                   {"table", result.table.ToJson()},
                   {"held_out", test},
                   {"images", images},
                   {"speed", speed},
                   {"timings", timings}};
  if (kernel == SvmKernel::kRbf) result.report["svm"]["gamma"] = result.grid.best.gamma;
  return result;
}

}  // namespace rovio
