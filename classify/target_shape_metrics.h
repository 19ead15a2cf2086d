#pragma once

// How well the shape checks of target finding (core/target_shape.h) separate
// targets from things of the same colour, measured on a dataset's labelled
// colors frames: a blob of a class is a target when at least 75 % of its pixels
// are in that class's labelled mask, another thing (an orange chair, a green
// poster) when at most 25 % are, and "mixed" in between (a cone in front of an
// orange box: one blob of both, counted apart). Per class: targets accepted and lost, others rejected and
// let through, the precision and recall of "accepted", and the range of each
// shape measure over the targets (how close the rules come to losing one).
// Per class and pooled: the colour table's raw mask and the mask of accepted
// targets against the labelled masks (pixel accuracy, IoU pooled over the
// pixels, mean per-image IoU over the images where the class is in the truth
// or the mask). `rovio train-colors` reports these (docs/colors.md).

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/target_finding.h"

namespace rovio {

struct ShapeClassCounts {
  std::string name;
  int targets_accepted = 0, targets_rejected = 0;  // blobs on a labelled mask
  int others_accepted = 0, others_rejected = 0;    // blobs off every mask of their class
  // Blobs partly on a mask (between 1 - min_overlap and min_overlap): a target merged with a thing of its colour.
  int mixed = 0;
  std::map<std::string, std::pair<double, double>> target_measures;  // min and max over the targets
  double Precision() const;  // accepted blobs that are targets (NaN: none accepted)
  double Recall() const;     // targets accepted (NaN: no target)
};

struct MaskScore {
  double pixel_accuracy = 0.0;               // every label, every counted pixel
  std::map<std::string, double> iou;         // per class, pooled over the pixels
  std::map<std::string, double> image_iou;   // per class, mean per image
  double mean_iou = 0.0, mean_image_iou = 0.0;  // over the classes
};

struct ShapeBlobNote {
  std::string frame, class_name, reason;  // reason: why a target was lost ("" for a let-through other)
  cv::Rect box;
};

struct ShapeCheckEvaluation {
  std::string frames;  // "held-out" or "all"
  int images = 0;
  double min_overlap = 0.75;
  std::vector<ShapeClassCounts> classes;
  MaskScore colour;    // the colour table's raw mask (what <stem>.<class>.colour.png holds)
  MaskScore accepted;  // the pixels of accepted targets (<stem>.<class>.png)
  std::vector<ShapeBlobNote> lost;           // targets rejected
  std::vector<ShapeBlobNote> let_through;    // others accepted
  int RejectedOthers() const;
  int Others() const;
  int LostTargets() const;
  int Targets() const;
};

// The colors frames of `dataset` (only the held-out ones when `held_out_only`),
// read with their masks (classify/pixel_samples.h) and run through `finder`.
ShapeCheckEvaluation EvaluateShapeChecks(const Dataset& dataset, const TargetFinder& finder, bool held_out_only,
                                         double min_overlap = 0.75);
Json ShapeCheckEvaluationToJson(const ShapeCheckEvaluation& evaluation);

}  // namespace rovio
