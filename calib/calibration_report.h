#pragma once

// The report of `rovio calibrate` for people (REPORT_DIR/report.html,
// report.md, tables/*.csv, figures/*.svg through reports/report_writer.h): a
// summary against the papers' figures, the fitted parameters with their
// standard errors, the rejected frames, the cross-validated model comparison,
// the test split against the papers and, for a synthetic dataset, the truth;
// gnuplot figures of the base rows with the fitted models, the range errors
// and the predicted against the observed error. docs/calibration.md.

#include <string>
#include <vector>

#include "calib/calibration.h"
#include "eval/range_error.h"
#include "reports/gnuplot.h"
#include "reports/report_document.h"

namespace rovio {

// Throws GnuplotError when a figure cannot be drawn (`rovio calibrate --report`
// checks for gnuplot before it starts).
ReportDocument CalibrationReport(const CalibrationResult& result, const GnuplotOptions& gnuplot = {});

// Predictions as eval's range samples (source "calibration"), distances and
// ranges referred to the down camera (up-head models moved by the heads'
// offset), each with the row noise's predicted error (PixelNoiseSigmaM).
std::vector<RangeSample> RangeSamplesOf(const CalibrationResult& result,
                                        const std::vector<RangePrediction>& predictions);

}  // namespace rovio
