#pragma once

// The whole of `rovio train-colors`: read a dataset's labelled colors frames,
// search C (and gamma) by cross-validation over the training images, train the
// final SVM on balanced, capped samples of all training images, compile it into
// the colour table, and score the SVM, the table and the kNN baseline on the
// held-out images. docs/colors.md describes the method and the report.
//
// Several feature spaces or kernels (`--features auto --kernel auto`): each
// (features, kernel) candidate gets its own grid search, cheapest first (every
// linear one, then RBF), until the time budget is spent; the candidate with the
// best cross-validated score wins (ties: the cheaper), and the rest are skipped
// with the reason. Every candidate is in the result's table.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "classify/color_metrics.h"
#include "classify/color_table_builder.h"
#include "classify/pixel_samples.h"
#include "classify/svm_training.h"
#include "core/color_table.h"
#include "core/dataset.h"
#include "core/json_fields.h"

namespace rovio {

struct ColorTrainingOptions {
  SvmKernel kernel = SvmKernel::kLinear;
  ColorFeatures features = ColorFeatures::kRgb;
  // The automatic choice: the spaces and kernels to choose among (empty: just
  // `features`, `kernel`), each kernel's grid (absent: DefaultGrid's values with
  // `grid`'s caps, folds and seed), and the time the candidates may take.
  std::vector<ColorFeatures> feature_choices;
  std::vector<SvmKernel> kernel_choices;
  std::map<SvmKernel, GridSearchOptions> kernel_grids;
  double budget_s = 60.0;
  std::optional<int> bits;  // unset: the fewest bits with >= min_agreement
  double min_agreement = 0.999;
  size_t cap_per_label = 3000;  // final training samples per label
  GridSearchOptions grid;       // its cap, folds, grid values, seed and threads
  int knn_k = 5;
  bool knn = true;         // score the kNN baseline too
  int edge_ignore_px = 0;  // SampleOptions::edge_ignore_px
  uint64_t seed = 1;
  int threads = 1;
  std::function<void(const std::string&)> progress;  // may be empty
};

// One (features, kernel) candidate of the choice.
struct ColorCandidate {
  ColorFeatures features = ColorFeatures::kRgb;
  SvmKernel kernel = SvmKernel::kLinear;
  bool evaluated = false;
  std::string skipped_because;  // when not evaluated
  GridSearchResult grid;
  GridPoint best;  // its grid's chosen point (cross-validated mean IoU, accuracy)
  double seconds = 0.0;
};

struct ColorTrainingResult {
  LabelledSet set;
  std::vector<ColorCandidate> candidates;  // in the order tried
  size_t chosen = 0;                       // index of the winner
  ColorFeatures features = ColorFeatures::kRgb;  // the winner's
  SvmKernel kernel = SvmKernel::kLinear;
  GridSearchResult grid;  // the winner's grid search
  std::optional<ColorSvm> svm;
  TableChoice table;
  std::optional<ColorMetrics> svm_test, table_test, knn_test;  // when there are held-out images
  std::optional<PerImageColorMetrics> svm_test_images, table_test_images, knn_test_images;  // the same, per image
  ColorsSection section;                                       // the table, the targets, a training summary
  Json report;                                                 // colors.json
};

// `previous`: the input parameter file's colors section, whose "targets" are
// kept (the defaults of DefaultTargetParams otherwise). Throws InputError for
// bad masks, images or classes (classify/pixel_samples.h).
ColorTrainingResult TrainColors(const Dataset& dataset, const ColorTrainingOptions& options,
                                const ColorsSection* previous = nullptr);

}  // namespace rovio
