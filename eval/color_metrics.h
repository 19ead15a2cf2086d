#pragma once

// How well a colour classifier labels pixels: the confusion matrix over pixels
// (truth x prediction, background is label 0), per class one-vs-rest accuracy,
// precision, recall, IoU, F1 and support, and per image the IoU of each class
// present in that image's truth (a class absent from an image is listed as
// absent there, never scored 0). docs/metrics.md.

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "eval/error_stats.h"

namespace rovio {

class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(int labels = 0) : labels_(labels), counts_(static_cast<size_t>(labels) * labels, 0.0) {}

  void Add(int truth, int predicted, double pixels) { counts_[truth * labels_ + predicted] += pixels; }
  void Add(const ConfusionMatrix& other);
  double at(int truth, int predicted) const { return counts_[truth * labels_ + predicted]; }
  int labels() const { return labels_; }
  double total() const;
  double TruthTotal(int label) const;      // row sum
  double PredictedTotal(int label) const;  // column sum

 private:
  int labels_;
  std::vector<double> counts_;
};

struct ClassMetrics {
  std::string name;
  double pixels = 0.0;     // true pixels of the class (support)
  double accuracy = 0.0;   // (TP + TN) / all pixels
  double precision = 0.0;  // TP / (TP + FP); NaN when nothing was predicted as the class
  double recall = 0.0;     // TP / (TP + FN); NaN when the class has no pixel
  double iou = 0.0;        // TP / (TP + FP + FN); NaN when both are empty
  double f1 = 0.0;         // 2 TP / (2 TP + FP + FN); NaN when both are empty
};

struct ColorMetrics {
  double pixels = 0.0;
  double pixel_accuracy = 0.0;        // trace / total
  double mean_iou = 0.0;              // over the target classes (not background) with a defined IoU
  std::vector<ClassMetrics> classes;  // background first, then the classes in label order
  ConfusionMatrix confusion;
};

// `names`: the classes without background (label i = names[i - 1]).
ColorMetrics ComputeColorMetrics(const ConfusionMatrix& confusion, const std::vector<std::string>& names);
// {pixels, pixel_accuracy, mean_iou, classes {name: {pixels, accuracy,
// precision, recall, iou, f1}}, confusion {labels, rows_truth_columns_predicted}}.
Json ColorMetricsToJson(const ColorMetrics& metrics);

// One labelled image's confusion, for the per-image view.
struct ImageConfusion {
  std::string id;
  ConfusionMatrix confusion;
};

struct ImageIou {
  std::string id;
  std::vector<double> iou;  // per target class (label 1..), NaN where the class is absent from the image's truth
  std::vector<std::string> absent;  // names of the target classes absent from this image's truth
  double mean_iou = kNaN;   // over the classes present
};

struct PerImageColorMetrics {
  std::vector<ImageIou> images;             // in input order
  double mean_image_iou = kNaN;             // mean of the images' mean_iou (images with a class present)
  std::vector<double> class_mean_image_iou; // per target class: mean IoU over the images that hold it
  std::vector<std::string> worst;           // ids of up to `worst` images with the lowest mean_iou, worst first
};

// IoU of a target class in one image: TP / (TP + FP + FN), NaN when the class
// has no true pixel there (even if some were predicted: those count as false
// positives of the pooled metrics instead).
PerImageColorMetrics ComputePerImageColorMetrics(const std::vector<ImageConfusion>& images,
                                                 const std::vector<std::string>& names, int worst = 5);
// {mean_image_iou, class_mean_image_iou {name: iou}, worst [ids], images [{id,
// iou {name: iou, present classes only}, absent [names], mean_iou}]}.
Json PerImageColorMetricsToJson(const PerImageColorMetrics& metrics, const std::vector<std::string>& names);

}  // namespace rovio
