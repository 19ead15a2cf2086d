#pragma once

// The report of `rovio evaluate` for people: an Evaluation (eval/evaluation.h)
// as a ReportDocument, a summary line per section judged against the papers'
// figures, tables, and gnuplot figures that each say what "good" looks like.
// docs/metrics.md.

#include <string>
#include <vector>

#include "eval/evaluation.h"
#include "reports/gnuplot.h"
#include "reports/report_document.h"

namespace rovio {

struct EvaluationReportOptions {
  std::vector<std::string> facts;  // lines under the title (dataset, parameter file, tool)
  GnuplotOptions gnuplot;
};

// Throws GnuplotError when a figure cannot be drawn.
ReportDocument EvaluationReport(const Evaluation& evaluation, const EvaluationReportOptions& options);

// One range-error figure (error against distance per method, log scale, with
// the band edges and the papers' figures) and the predicted-against-observed
// figure, for `rovio calibrate`'s report too.
ReportFigure RangeErrorFigure(const std::vector<RangeSample>& samples, const std::vector<std::string>& methods,
                              const std::string& id, const std::string& caption, const GnuplotOptions& options);
ReportFigure PredictedErrorFigure(const std::vector<RangeBandStats>& bands, const std::string& id,
                                  const GnuplotOptions& options);

// Feet / inches / metres for tables.
std::string Inches(double metres, int digits = 2);
std::string Metres(double metres, int digits = 3);
std::string Degrees(double degrees, int digits = 2);
std::string Percent(double fraction, int digits = 2);

}  // namespace rovio
