#pragma once

// The report of `rovio train-colors` for people (REPORT_DIR/report.html,
// report.md, tables/*.csv, figures/* through reports/report_writer.h): per
// classifier (the SVM, its compiled colour table, the kNN baseline) on the
// held-out images the per-class precision, recall, IoU and F1, the confusion
// as a heat map and the IoU per image (eval/color_metrics.h, drawn as in
// `rovio evaluate`'s colour section); the candidates of the automatic choice,
// the grid search, the table's bits, the shape checks' precision and recall,
// and the picture of the held-out images (ColorReportPicture). docs/colors.md.

#include <string>

#include "classify/color_training.h"
#include "classify/target_shape_metrics.h"
#include "reports/gnuplot.h"
#include "reports/report_document.h"

namespace rovio {

struct ColorTrainingReportOptions {
  std::string dataset;     // for the facts
  std::string picture_png; // the encoded ColorReportPicture (may be empty: no picture)
  std::vector<ShapeCheckEvaluation> shape_checks;  // the shape checks measured (may be empty: no section)
  GnuplotOptions gnuplot;
};

// Throws GnuplotError when a figure cannot be drawn.
ReportDocument ColorTrainingReport(const ColorTrainingResult& result, const ColorTrainingReportOptions& options);

}  // namespace rovio
