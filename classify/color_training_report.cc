#include "classify/color_training_report.h"

#include <cmath>
#include <cstdio>

#include "core/text_format.h"
#include "reports/evaluation_report.h"

namespace rovio {
namespace {

std::string General(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

struct Classifier {
  std::string id;    // "svm", "table", "knn"
  std::string name;  // for a person
  const std::optional<ColorMetrics>* pooled;
  const std::optional<PerImageColorMetrics>* per_image;
};

std::vector<Classifier> Classifiers(const ColorTrainingResult& r) {
  return {{"table", "colour table (" + std::to_string(r.table.bits) + " bits, the runtime's)", &r.table_test,
           &r.table_test_images},
          {"svm", "SVM (" + std::to_string(r.svm ? r.svm->support_vectors() : 0) + " support vectors)", &r.svm_test,
           &r.svm_test_images},
          {"knn", "kNN baseline", &r.knn_test, &r.knn_test_images}};
}

// One classifier's section: `rovio evaluate`'s colour section of the same
// metrics, its ids prefixed with the classifier's (figures' SVG ids too, so
// that the page can hold all three).
void AddClassifier(const ColorTrainingResult& r, const Classifier& c, const GnuplotOptions& gnuplot,
                   ReportDocument& doc) {
  Evaluation e;
  e.colors.state = {true, true, ""};
  e.colors.kind = c.id;
  e.colors.classes = r.set.classes;
  e.colors.pooled = **c.pooled;
  e.colors.per_image = **c.per_image;
  e.colors.frames = static_cast<int>(r.set.test.size());
  EvaluationReportOptions options;
  options.gnuplot = gnuplot;
  const ReportDocument view = EvaluationReport(e, options);
  for (const SummaryLine& line : view.summary) {
    if (line.section != "colors") continue;
    const std::string evaluate_prefix = "colour table: ";
    SummaryLine own = line;
    own.section = c.id;
    own.text = c.name + ": " +
               (line.text.rfind(evaluate_prefix, 0) == 0 ? line.text.substr(evaluate_prefix.size()) : line.text);
    doc.summary.push_back(own);
  }
  for (const ReportSection& section : view.sections) {
    if (section.id != "colors") continue;
    ReportSection s = section;
    s.id = c.id;
    s.title = "Held out: " + c.name;
    s.paragraphs = {"The " + c.name + " on the " + std::to_string(r.set.test.size()) +
                    " held-out images (never trained on): pooled over their pixels, and per image over the classes "
                    "present in its truth. Background is every pixel outside the masks; ignored pixels are left out."};
    for (ReportTable& t : s.tables) {
      t.id = c.id + "_" + t.id;
      t.caption = c.name + ": " + t.caption;
    }
    for (ReportFigure& f : s.figures) {
      f.id = c.id + "_" + f.id;
      f.caption = c.name + ": " + f.caption;
      if (!f.svg.empty()) f.svg = PrefixSvgIds(f.svg, c.id);
    }
    doc.sections.push_back(std::move(s));
  }
}

ReportSection TrainingSection(const ColorTrainingResult& r) {
  ReportSection s = MakeSection("training", "Training: the classifiers compared, the grid search, the table");
  s.paragraphs.push_back(std::to_string(r.set.train.size()) + " training and " + std::to_string(r.set.test.size()) +
                         " held-out images (the manifest's split, by image). The grid search cross-validates by image "
                         "over the training images; its score is the mean IoU of the target classes.");
  ReportTable overview = MakeTable("classifiers", "The classifiers on the held-out images");
  overview.columns = {"classifier", "pixel accuracy", "mean IoU", "mean per-image IoU"};
  for (const Classifier& c : Classifiers(r)) {
    if (!c.pooled->has_value()) continue;
    overview.rows.push_back({c.name, Percent((*c.pooled)->pixel_accuracy, 3), FixedOrDash((*c.pooled)->mean_iou, 4),
                             FixedOrDash((*c.per_image)->mean_image_iou, 4)});
  }
  overview.note = "The first paper's linear SVM: about 98.5 % of pixels right.";
  s.tables.push_back(overview);

  ReportTable choice = MakeTable("candidates", "Feature spaces and kernels tried (cross-validated, cheapest first)");
  choice.columns = {"features", "kernel", "C", "gamma", "background weight", "CV mean IoU", "CV pixel accuracy",
                    "time (s)", "chosen"};
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const ColorCandidate& c = r.candidates[i];
    if (!c.evaluated) {
      choice.rows.push_back({ColorFeaturesName(c.features), SvmKernelName(c.kernel), "–", "–", "–", "–", "–",
                             "–",
                             "skipped: " + c.skipped_because});
      continue;
    }
    const SvmSettings& best = c.best.settings;
    choice.rows.push_back({ColorFeaturesName(c.features), SvmKernelName(c.kernel), General(best.C),
                           c.kernel == SvmKernel::kRbf ? General(best.gamma) : "–", General(best.background_weight),
                           FixedOrDash(c.best.mean_iou, 4), Percent(c.best.accuracy, 3), FixedOrDash(c.seconds, 1),
                           i == r.chosen ? "yes" : ""});
  }
  choice.note = "The best cross-validated mean IoU wins (a tie keeps the cheaper); a candidate is skipped when the "
                "time budget would be spent before it ends (each kernel's last time is the estimate).";
  s.tables.push_back(choice);

  ReportTable grid = MakeTable("grid_search", "Grid search (" + std::to_string(r.grid.folds) + " folds, by image)");
  grid.columns = {"C", "gamma", "background weight", "mean IoU", "pixel accuracy", "support vectors", "chosen"};
  for (const GridPoint& p : r.grid.points) {
    const bool rbf = p.settings.kernel == SvmKernel::kRbf;
    const bool chosen = p.settings.C == r.grid.best.C && p.settings.background_weight == r.grid.best.background_weight &&
                        (!rbf || p.settings.gamma == r.grid.best.gamma);
    grid.rows.push_back({General(p.settings.C), rbf ? General(p.settings.gamma) : "–",
                         General(p.settings.background_weight), FixedOrDash(p.mean_iou, 4), Percent(p.accuracy, 3),
                         FixedOrDash(p.support_vectors, 0), chosen ? "yes" : ""});
  }
  s.tables.push_back(grid);

  ReportTable bits = MakeTable("table_bits", "The colour table's bits per channel");
  bits.columns = {"bits", "agreement with the SVM (all labelled pixels)", "agreement with svm_predict (sample)",
                  "encoded size (chars)", "chosen"};
  for (const TableAgreement& a : r.table.candidates) {
    bits.rows.push_back({std::to_string(a.bits), Percent(a.dense_agreement, 3), Percent(a.svm_predict_agreement, 3),
                         std::to_string(a.encoded_chars), a.bits == r.table.bits ? "yes" : ""});
  }
  bits.note = "The fewest bits with at least 99.9 % agreement are chosen (unless --bits).";
  s.tables.push_back(bits);
  return s;
}

std::string Count(int part, int all) { return std::to_string(part) + " of " + std::to_string(all); }

// The shape checks: per frame subset a table per class and the masks before and after.
ReportSection ShapeSection(const std::vector<ShapeCheckEvaluation>& evaluations) {
  ReportSection s = MakeSection("shapes", "Shape checks: targets against things of their colour");
  s.paragraphs.push_back(
      "Target finding checks each blob's shape against its class (a cone narrows upward over a wider base, upright, "
      "as tall as a cone standing where its base is; a tag is a convex quadrilateral of the expected aspect and "
      "size). A blob with at least 75 % of its pixels in its class's labelled mask is a target, one with at most 25 % "
      "another thing of its colour, and one in between (a cone in front of an orange box) is mixed and not counted. "
      "Precision: accepted blobs that are targets; recall: targets accepted. The colour mask is the table's raw "
      "labels (classify's <stem>.<class>.colour.png), the accepted mask the pixels of accepted targets "
      "(<stem>.<class>.png).");
  for (const ShapeCheckEvaluation& e : evaluations) {
    ReportTable t = MakeTable("shapes_" + std::string(e.frames == "all" ? "all" : "held_out"),
                              "Shape checks on the " + e.frames + " frames (" + std::to_string(e.images) + ")");
    t.columns = {"class", "targets accepted", "others rejected", "precision", "recall", "measures of the targets"};
    for (const ShapeClassCounts& c : e.classes) {
      std::string measures;
      for (const auto& [name, range] : c.target_measures) {
        if (name == "rows") continue;
        measures += (measures.empty() ? "" : "; ") + name + " " + FixedOrDash(range.first, 2) + "–" +
                    FixedOrDash(range.second, 2);
      }
      t.rows.push_back({c.name, Count(c.targets_accepted, c.targets_accepted + c.targets_rejected),
                        Count(c.others_rejected, c.others_rejected + c.others_accepted), FixedOrDash(c.Precision(), 3),
                        FixedOrDash(c.Recall(), 3), measures});
    }
    s.tables.push_back(t);
    ReportTable m = MakeTable("shape_masks_" + std::string(e.frames == "all" ? "all" : "held_out"),
                              "Masks against the labels, " + e.frames + " frames");
    m.columns = {"mask", "pixel accuracy", "mean IoU", "mean per-image IoU"};
    for (const auto& c : e.classes) m.columns.push_back(c.name + " IoU");
    for (const auto& [label, score] :
         {std::pair{"colour table", &e.colour}, std::pair{"accepted targets", &e.accepted}}) {
      std::vector<std::string> row = {label, Percent(score->pixel_accuracy, 3), FixedOrDash(score->mean_iou, 4),
                                      FixedOrDash(score->mean_image_iou, 4)};
      for (const auto& c : e.classes) row.push_back(FixedOrDash(score->iou.at(c.name), 4));
      m.rows.push_back(row);
    }
    s.tables.push_back(m);
  }
  return s;
}

}  // namespace

ReportDocument ColorTrainingReport(const ColorTrainingResult& r, const ColorTrainingReportOptions& options) {
  ReportDocument doc;
  doc.title = "Rovio Workbench colour training: " + options.dataset;
  std::string classes;
  for (const std::string& c : r.set.classes) classes += (classes.empty() ? "" : ", ") + c;
  doc.facts = {"dataset: " + r.set.dataset_dir,
               "classes: " + classes,
               "SVM: " + std::string(r.report.value("kernel", "")) + " kernel on " + r.report.value("features", "") +
                   " features, C " + General(r.grid.best.C) + ", background weight " +
                   General(r.grid.best.background_weight),
               "tool: rovio train-colors (every number also in colors.json)"};
  if (r.set.test.empty()) {
    doc.summary.push_back({"training", ReportStatus::kNotMeasurable,
                           "not measurable: the dataset has no held-out colors frames (split \"test\")"});
  }
  for (const Classifier& c : Classifiers(r)) {
    if (c.pooled->has_value() && c.per_image->has_value()) AddClassifier(r, c, options.gnuplot, doc);
  }
  doc.sections.insert(doc.sections.begin(), TrainingSection(r));
  if (!options.shape_checks.empty()) {
    doc.sections.insert(doc.sections.begin() + 1, ShapeSection(options.shape_checks));
    const ShapeCheckEvaluation& e = options.shape_checks.front();
    doc.summary.push_back({"shapes", e.LostTargets() == 0 ? ReportStatus::kPass : ReportStatus::kWarn,
                           "shape checks (" + e.frames + " frames): " + Count(e.RejectedOthers(), e.Others()) +
                               " blobs of a target's colour that are not targets rejected, " +
                               Count(e.LostTargets(), e.Targets()) + " targets lost"});
  }
  if (!options.picture_png.empty()) {
    ReportSection s = MakeSection("pictures", "The held-out images");
    ReportFigure f;
    f.id = "colors";
    f.caption = "colors.png: per held-out image (training images when there are none) the image, its masks and the "
                "table's labels, wrong pixels magenta";
    f.good = "the third tile like the second, hardly any magenta";
    f.png = options.picture_png;
    s.figures.push_back(f);
    doc.sections.push_back(std::move(s));
  }
  return doc;
}

}  // namespace rovio
