#pragma once

// The plots of the workbench's reports, each a gnuplot script built from the
// numbers (reports/gnuplot.h) and rendered to an embeddable SVG.

#include <limits>
#include <string>
#include <vector>

#include "reports/gnuplot.h"

namespace rovio {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  std::string style = "points";  // "points" | "lines" | "linespoints" | "steps" | "impulses"
  std::string color;             // "#rrggbb"; empty: gnuplot's sequence
  // Optional: the series is drawn as polylines broken where x or y is NaN.
};

// A horizontal band or line for reference figures (e.g. the paper's 1-2 in
// under 2 ft): drawn from x_from to x_to between y_low and y_high (a line
// when equal), with a label.
struct PlotReference {
  std::string label;
  double x_from = 0.0, x_to = 0.0;
  double y_low = 0.0, y_high = 0.0;
  std::string color = "#999999";
};

struct XyPlot {
  std::string title;
  std::string xlabel, ylabel;
  bool log_x = false, log_y = false;
  double x_min = std::numeric_limits<double>::quiet_NaN(), x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN(), y_max = std::numeric_limits<double>::quiet_NaN();
  bool equal_axes = false;  // same scale on x and y (maps)
  bool diagonal = false;    // draw y = x (predicted against observed)
  std::vector<double> x_marks;  // vertical dotted lines (band edges)
  std::vector<PlotSeries> series;
  std::vector<PlotReference> references;
};
std::string XyPlotSvg(const XyPlot& plot, const std::string& id_prefix, const GnuplotOptions& options = {});

// A matrix as a heat map with its numbers written in the cells (row labels
// down, column labels across; e.g. a confusion matrix in row percentages).
struct HeatMap {
  std::string title;
  std::string xlabel, ylabel;
  std::vector<std::string> row_labels, column_labels;
  std::vector<std::vector<double>> values;  // [row][column]
  std::string cell_format = "%.1f";         // printf format of the numbers in the cells
  double v_min = 0.0, v_max = 100.0;
};
std::string HeatMapSvg(const HeatMap& map, const std::string& id_prefix, const GnuplotOptions& options = {});

// Bars with labels on x, one group per label and one bar per series.
struct BarPlot {
  std::string title;
  std::string ylabel;
  bool log_y = false;
  std::vector<std::string> labels;
  std::vector<std::string> series_titles;
  std::vector<std::vector<double>> values;  // [series][label]; NaN: no bar
};
std::string BarPlotSvg(const BarPlot& plot, const std::string& id_prefix, const GnuplotOptions& options = {});

}  // namespace rovio
