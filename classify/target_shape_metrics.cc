#include "classify/target_shape_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "classify/pixel_samples.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

// Pixel counts of one mask (a label image) against the truth, per class and overall.
struct MaskCounts {
  std::vector<uint64_t> tp, fp, fn;  // index = label
  uint64_t correct = 0, counted = 0;
  std::vector<double> image_iou_sum;
  std::vector<int> image_iou_count;

  explicit MaskCounts(int labels)
      : tp(labels, 0), fp(labels, 0), fn(labels, 0), image_iou_sum(labels, 0.0), image_iou_count(labels, 0) {}

  void Add(const cv::Mat& predicted, const cv::Mat& truth) {
    const int labels = static_cast<int>(tp.size());
    std::vector<uint64_t> itp(labels, 0), ifp(labels, 0), ifn(labels, 0);
    for (int y = 0; y < truth.rows; ++y) {
      const uint8_t* t = truth.ptr<uint8_t>(y);
      const uint8_t* p = predicted.ptr<uint8_t>(y);
      for (int x = 0; x < truth.cols; ++x) {
        if (t[x] == kIgnoreLabel) continue;
        ++counted;
        if (p[x] == t[x]) {
          ++correct;
          ++itp[t[x]];
        } else {
          ++ifn[t[x]];
          ++ifp[p[x]];
        }
      }
    }
    for (int l = 1; l < labels; ++l) {
      tp[l] += itp[l], fp[l] += ifp[l], fn[l] += ifn[l];
      const uint64_t any = itp[l] + ifp[l] + ifn[l];
      if (any == 0) continue;  // the class is neither in the truth nor in the mask
      image_iou_sum[l] += double(itp[l]) / any;
      ++image_iou_count[l];
    }
  }

  MaskScore Score(const std::vector<std::string>& classes) const {
    MaskScore s;
    s.pixel_accuracy = Ratio(correct, counted);
    double iou = 0.0, image = 0.0;
    for (size_t c = 0; c < classes.size(); ++c) {
      const size_t l = c + 1;
      s.iou[classes[c]] = Ratio(tp[l], tp[l] + fp[l] + fn[l]);
      s.image_iou[classes[c]] = Ratio(image_iou_sum[l], image_iou_count[l]);
      iou += s.iou[classes[c]];
      image += s.image_iou[classes[c]];
    }
    s.mean_iou = iou / classes.size();
    s.mean_image_iou = image / classes.size();
    return s;
  }
};

// Share of target `index`'s blob pixels that carry its class's truth label.
double TruthOverlap(const TargetFindingResult& r, int index, const cv::Mat& truth) {
  const Target& t = r.targets[index];
  int on = 0, all = 0;
  for (int y = t.blob.box.y; y < t.blob.box.y + t.blob.box.height; ++y) {
    const int* id = r.blob_ids.ptr<int>(y);
    const uint8_t* l = truth.ptr<uint8_t>(y);
    for (int x = t.blob.box.x; x < t.blob.box.x + t.blob.box.width; ++x) {
      if (id[x] != index + 1) continue;
      ++all;
      on += l[x] == t.blob.label;
    }
  }
  return Ratio(on, all);
}

void AddMeasures(const Json& measures, ShapeClassCounts& counts) {
  for (const auto& [name, value] : measures.items()) {
    if (!value.is_number()) continue;
    const double v = value.get<double>();
    auto [it, fresh] = counts.target_measures.try_emplace(name, v, v);
    if (!fresh) it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
  }
}

Json MaskScoreToJson(const MaskScore& s) {
  return {{"pixel_accuracy", NumberOrNull(s.pixel_accuracy)},
          {"mean_iou", NumberOrNull(s.mean_iou)},
          {"mean_image_iou", NumberOrNull(s.mean_image_iou)},
          {"iou", s.iou},
          {"image_iou", s.image_iou}};
}

Json NoteToJson(const ShapeBlobNote& n) {
  Json json = {{"frame", n.frame}, {"class", n.class_name}, {"box_px", {n.box.x, n.box.y, n.box.width, n.box.height}}};
  if (!n.reason.empty()) json["reason"] = n.reason;
  return json;
}

}  // namespace

double ShapeClassCounts::Precision() const { return Ratio(targets_accepted, targets_accepted + others_accepted); }
double ShapeClassCounts::Recall() const { return Ratio(targets_accepted, targets_accepted + targets_rejected); }

namespace {

// A count summed over the classes.
template <typename Count>
int SumOver(const std::vector<ShapeClassCounts>& classes, Count count) {
  int n = 0;
  for (const ShapeClassCounts& c : classes) n += count(c);
  return n;
}

}  // namespace

int ShapeCheckEvaluation::RejectedOthers() const {
  return SumOver(classes, [](const ShapeClassCounts& c) { return c.others_rejected; });
}
int ShapeCheckEvaluation::Others() const {
  return SumOver(classes, [](const ShapeClassCounts& c) { return c.others_rejected + c.others_accepted; });
}
int ShapeCheckEvaluation::LostTargets() const {
  return SumOver(classes, [](const ShapeClassCounts& c) { return c.targets_rejected; });
}
int ShapeCheckEvaluation::Targets() const {
  return SumOver(classes, [](const ShapeClassCounts& c) { return c.targets_rejected + c.targets_accepted; });
}

ShapeCheckEvaluation EvaluateShapeChecks(const Dataset& dataset, const TargetFinder& finder, bool held_out_only,
                                         double min_overlap) {
  const std::vector<std::string>& classes = finder.colors().table.classes();
  const int labels = static_cast<int>(classes.size()) + 1;
  ShapeCheckEvaluation e;
  e.frames = held_out_only ? "held-out" : "all";
  e.min_overlap = min_overlap;
  for (const std::string& c : classes) {
    ShapeClassCounts counts;
    counts.name = c;
    e.classes.push_back(counts);
  }
  MaskCounts colour(labels), accepted(labels);
  for (const Frame* frame : dataset.FramesOfSet("colors")) {
    if (held_out_only && frame->split != "test") continue;
    // The frame's masks, by the table's class names (the table's labels).
    const FrameLabels truth = ReadFrameLabels(dataset, *frame, classes);
    const TargetFindingResult r = finder.Find(truth.image, frame->head.value_or(Head::kDown));
    ++e.images;
    colour.Add(r.labels, truth.labels);
    accepted.Add(r.accepted, truth.labels);
    for (size_t i = 0; i < r.targets.size(); ++i) {
      const Target& t = r.targets[i];
      ShapeClassCounts& counts = e.classes[t.blob.label - 1];
      const double overlap = TruthOverlap(r, static_cast<int>(i), truth.labels);
      if (overlap > 1.0 - min_overlap && overlap < min_overlap) {
        ++counts.mixed;
      } else if (overlap >= min_overlap) {
        (t.accepted ? counts.targets_accepted : counts.targets_rejected)++;
        AddMeasures(t.shape, counts);
        if (!t.accepted) e.lost.push_back({frame->id, t.blob.class_name, t.rejected_because, t.blob.box});
      } else {
        (t.accepted ? counts.others_accepted : counts.others_rejected)++;
        if (t.accepted) e.let_through.push_back({frame->id, t.blob.class_name, "", t.blob.box});
      }
    }
  }
  e.colour = colour.Score(classes);
  e.accepted = accepted.Score(classes);
  return e;
}

Json ShapeCheckEvaluationToJson(const ShapeCheckEvaluation& e) {
  Json classes = Json::object();
  for (const ShapeClassCounts& c : e.classes) {
    Json measures = Json::object();
    for (const auto& [name, range] : c.target_measures) measures[name] = {range.first, range.second};
    classes[c.name] = {{"targets_accepted", c.targets_accepted},
                       {"targets_rejected", c.targets_rejected},
                       {"others_accepted", c.others_accepted},
                       {"others_rejected", c.others_rejected},
                       {"mixed", c.mixed},
                       {"precision", NumberOrNull(c.Precision())},
                       {"recall", NumberOrNull(c.Recall())},
                       {"target_measure_ranges", measures}};
  }
  Json lost = Json::array(), through = Json::array();
  for (const ShapeBlobNote& n : e.lost) lost.push_back(NoteToJson(n));
  for (const ShapeBlobNote& n : e.let_through) through.push_back(NoteToJson(n));
  return {{"frames", e.frames},
          {"images", e.images},
          {"target_rule", "a blob with at least " + std::to_string(static_cast<int>(100 * e.min_overlap)) +
                              " % of its pixels in its class's labelled mask is a target, with at most " +
                              std::to_string(static_cast<int>(100 * (1.0 - e.min_overlap))) +
                              " % another thing, in between mixed"},
          {"classes", classes},
          {"colour_mask", MaskScoreToJson(e.colour)},
          {"accepted_mask", MaskScoreToJson(e.accepted)},
          {"lost_targets", lost},
          {"others_accepted", through}};
}

}  // namespace rovio
