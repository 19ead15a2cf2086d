#include "eval/color_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace rovio {
namespace {

double Ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

double MeanOfFinite(const std::vector<double>& values) {
  double sum = 0.0;
  int n = 0;
  for (double v : values) {
    if (std::isfinite(v)) sum += v, ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

void CheckNames(const ConfusionMatrix& confusion, const std::vector<std::string>& names, const char* caller) {
  if (static_cast<int>(names.size()) + 1 != confusion.labels()) {
    throw std::invalid_argument(std::string(caller) + ": one name per class");
  }
}

}  // namespace

void ConfusionMatrix::Add(const ConfusionMatrix& other) {
  if (other.labels_ != labels_) throw std::invalid_argument("ConfusionMatrix::Add: sizes differ");
  for (size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

double ConfusionMatrix::total() const { return std::accumulate(counts_.begin(), counts_.end(), 0.0); }

double ConfusionMatrix::TruthTotal(int label) const {
  double sum = 0.0;
  for (int p = 0; p < labels_; ++p) sum += at(label, p);
  return sum;
}

double ConfusionMatrix::PredictedTotal(int label) const {
  double sum = 0.0;
  for (int t = 0; t < labels_; ++t) sum += at(t, label);
  return sum;
}

ColorMetrics ComputeColorMetrics(const ConfusionMatrix& confusion, const std::vector<std::string>& names) {
  CheckNames(confusion, names, "ComputeColorMetrics");
  ColorMetrics m;
  m.confusion = confusion;
  m.pixels = confusion.total();
  double trace = 0.0;
  for (int l = 0; l < confusion.labels(); ++l) trace += confusion.at(l, l);
  m.pixel_accuracy = Ratio(trace, m.pixels);
  std::vector<double> target_iou;
  for (int l = 0; l < confusion.labels(); ++l) {
    ClassMetrics c;
    c.name = l == 0 ? "background" : names[l - 1];
    const double tp = confusion.at(l, l);
    const double truth = confusion.TruthTotal(l), predicted = confusion.PredictedTotal(l);
    const double fn = truth - tp, fp = predicted - tp;
    c.pixels = truth;
    c.accuracy = Ratio(m.pixels - fn - fp, m.pixels);
    c.precision = Ratio(tp, predicted);
    c.recall = Ratio(tp, truth);
    c.iou = Ratio(tp, tp + fp + fn);
    c.f1 = Ratio(2.0 * tp, 2.0 * tp + fp + fn);
    if (l > 0) target_iou.push_back(c.iou);
    m.classes.push_back(c);
  }
  m.mean_iou = MeanOfFinite(target_iou);
  return m;
}

Json ColorMetricsToJson(const ColorMetrics& m) {
  Json classes = Json::object();
  std::vector<std::string> order;
  for (const ClassMetrics& c : m.classes) {
    order.push_back(c.name);
    classes[c.name] = {{"pixels", c.pixels},
                       {"accuracy", NumberOrNull(c.accuracy)},
                       {"precision", NumberOrNull(c.precision)},
                       {"recall", NumberOrNull(c.recall)},
                       {"iou", NumberOrNull(c.iou)},
                       {"f1", NumberOrNull(c.f1)}};
  }
  Json rows = Json::array();
  for (int t = 0; t < m.confusion.labels(); ++t) {
    Json row = Json::array();
    for (int p = 0; p < m.confusion.labels(); ++p) row.push_back(m.confusion.at(t, p));
    rows.push_back(row);
  }
  return {{"pixels", m.pixels},
          {"pixel_accuracy", NumberOrNull(m.pixel_accuracy)},
          {"mean_iou", NumberOrNull(m.mean_iou)},
          {"classes", classes},
          {"confusion", {{"labels", order}, {"rows_truth_columns_predicted", rows}}}};
}

PerImageColorMetrics ComputePerImageColorMetrics(const std::vector<ImageConfusion>& images,
                                                 const std::vector<std::string>& names, int worst) {
  PerImageColorMetrics m;
  std::vector<std::vector<double>> per_class(names.size());
  std::vector<double> image_means;
  for (const ImageConfusion& image : images) {
    CheckNames(image.confusion, names, "ComputePerImageColorMetrics");
    ImageIou result;
    result.id = image.id;
    for (int l = 1; l < image.confusion.labels(); ++l) {
      const ConfusionMatrix& c = image.confusion;
      const double tp = c.at(l, l), truth = c.TruthTotal(l);
      // Absent from the truth: listed, not scored (predicted pixels there are
      // false positives of the pooled metrics).
      const double iou = truth > 0.0 ? tp / (truth + c.PredictedTotal(l) - tp) : kNaN;
      if (!std::isfinite(iou)) result.absent.push_back(names[l - 1]);
      else per_class[l - 1].push_back(iou);
      result.iou.push_back(iou);
    }
    result.mean_iou = MeanOfFinite(result.iou);
    image_means.push_back(result.mean_iou);
    m.images.push_back(result);
  }
  m.mean_image_iou = MeanOfFinite(image_means);
  for (const std::vector<double>& values : per_class) m.class_mean_image_iou.push_back(MeanOfFinite(values));
  // Worst first; ties keep input order; images without a present class are not ranked.
  std::vector<size_t> order;
  for (size_t i = 0; i < m.images.size(); ++i) {
    if (std::isfinite(m.images[i].mean_iou)) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return m.images[a].mean_iou < m.images[b].mean_iou; });
  for (size_t k = 0; k < order.size() && static_cast<int>(k) < worst; ++k) m.worst.push_back(m.images[order[k]].id);
  return m;
}

Json PerImageColorMetricsToJson(const PerImageColorMetrics& m, const std::vector<std::string>& names) {
  Json images = Json::array();
  for (const ImageIou& image : m.images) {
    Json iou = Json::object();
    for (size_t k = 0; k < image.iou.size() && k < names.size(); ++k) {
      if (std::isfinite(image.iou[k])) iou[names[k]] = image.iou[k];
    }
    images.push_back(
        {{"id", image.id}, {"iou", iou}, {"absent", image.absent}, {"mean_iou", NumberOrNull(image.mean_iou)}});
  }
  Json class_mean = Json::object();
  for (size_t k = 0; k < m.class_mean_image_iou.size() && k < names.size(); ++k) {
    class_mean[names[k]] = NumberOrNull(m.class_mean_image_iou[k]);
  }
  return {{"mean_image_iou", NumberOrNull(m.mean_image_iou)},
          {"class_mean_image_iou", class_mean},
          {"worst", m.worst},
          {"images", images}};
}

}  // namespace rovio
