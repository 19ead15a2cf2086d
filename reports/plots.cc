#include "reports/plots.h"

#include <cmath>
#include <iterator>
#include <regex>
#include <stdexcept>

namespace rovio {
namespace {

// Okabe & Ito's colour-blind-safe sequence: series without a colour take these in order.
const char* const kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00",
                                "#CC79A7", "#56B4E9", "#F0E442", "#000000"};

std::string CheckedColor(const std::string& color) {
  static const std::regex kHexColor("#[0-9A-Fa-f]{6}");
  if (!std::regex_match(color, kHexColor)) {
    throw std::invalid_argument("plot colour \"" + color + "\" is not #rrggbb");
  }
  return color;
}

std::string SeriesColor(const PlotSeries& series, size_t index) {
  return series.color.empty() ? kPalette[index % std::size(kPalette)] : CheckedColor(series.color);
}

// The lines every plot starts with: fonts, a light grid, the labels (text
// from data is always quoted and never enhanced text, so "flat_floor_down"
// stays as it is).
std::string CommonSettings(const std::string& title, const std::string& xlabel, const std::string& ylabel) {
  std::string s;
  s += "set encoding utf8\n";
  s += "set border lw 1 lc rgb '#444444'\n";
  s += "set grid lw 0.5 lc rgb '#dddddd' dt 1\n";
  s += "set tics nomirror out scale 0.6\n";
  if (!title.empty()) s += "set title " + GnuplotQuote(title) + " noenhanced font 'Sans,12'\n";
  if (!xlabel.empty()) s += "set xlabel " + GnuplotQuote(xlabel) + " noenhanced\n";
  if (!ylabel.empty()) s += "set ylabel " + GnuplotQuote(ylabel) + " noenhanced\n";
  return s;
}

// "[a:b]" with "*" for a NaN end: gnuplot autoscales that end.
std::string Range(double low, double high) {
  return "[" + (std::isfinite(low) ? GnuplotNumber(low) : "*") + ":" + (std::isfinite(high) ? GnuplotNumber(high) : "*") + "]";
}

// A coordinate of a reference: "first X", or the graph's edge for an end that
// is infinite or cannot be shown on a log axis.
std::string Coordinate(double value, bool log_axis, bool low_end) {
  if (!std::isfinite(value) || (log_axis && value <= 0.0)) return low_end ? "graph 0" : "graph 1";
  return "first " + GnuplotNumber(value);
}

// Tic labels at 0, 1, 2, ...: "('a' 0, 'b' 1)".
std::string TicList(const std::vector<std::string>& labels) {
  std::string s = "(";
  for (size_t i = 0; i < labels.size(); ++i) {
    if (i > 0) s += ", ";
    s += GnuplotQuote(labels[i]) + " " + std::to_string(i);
  }
  return s + ")";
}

std::string SeriesStyle(const std::string& style) {
  if (style == "points") return "points pt 7 ps 0.55";
  if (style == "lines") return "lines lw 1.6";
  if (style == "linespoints") return "linespoints pt 7 ps 0.55 lw 1.6";
  if (style == "steps") return "steps lw 1.6";
  if (style == "impulses") return "impulses lw 1.6";
  throw std::invalid_argument("plot series style \"" + style + "\" is not points, lines, linespoints, steps or impulses");
}

// The points of a series as datablock rows, a blank row where x or y is NaN
// (one, however many NaN points follow each other): gnuplot breaks the line there.
std::vector<std::vector<double>> SeriesRows(const PlotSeries& series, bool* any_finite) {
  if (series.x.size() != series.y.size()) {
    throw std::invalid_argument("plot series \"" + series.title + "\": x and y differ in length");
  }
  std::vector<std::vector<double>> rows;
  for (size_t i = 0; i < series.x.size(); ++i) {
    if (std::isfinite(series.x[i]) && std::isfinite(series.y[i])) {
      rows.push_back({series.x[i], series.y[i]});
      *any_finite = true;
    } else if (!rows.empty() && !rows.back().empty()) {
      rows.push_back({});
    }
  }
  return rows;
}

std::string Title(const std::string& title) {
  return title.empty() ? "notitle" : "title " + GnuplotQuote(title) + " noenhanced";
}

// The bands and lines of the references, and the dotted band edges.
std::string XyReferences(const XyPlot& plot) {
  std::string s;
  for (const PlotReference& reference : plot.references) {
    const std::string color = GnuplotQuote(CheckedColor(reference.color));
    const std::string x_from = Coordinate(reference.x_from, plot.log_x, true);
    const std::string x_to = Coordinate(reference.x_to, plot.log_x, false);
    const std::string y_low = Coordinate(reference.y_low, plot.log_y, true);
    const std::string y_high = Coordinate(reference.y_high, plot.log_y, false);
    if (reference.y_low == reference.y_high) {
      s += "set arrow from " + x_from + ", " + y_low + " to " + x_to + ", " + y_low + " nohead lw 2 lc rgb " +
           color + " back\n";
    } else {
      s += "set object rect from " + x_from + ", " + y_low + " to " + x_to + ", " + y_high +
           " fs transparent solid 0.15 noborder fc rgb " + color + " behind\n";
    }
  }
  for (const double x : plot.x_marks) {
    if (!std::isfinite(x) || (plot.log_x && x <= 0.0)) continue;
    s += "set arrow from first " + GnuplotNumber(x) + ", graph 0 to first " + GnuplotNumber(x) +
         ", graph 1 nohead dt 3 lw 1 lc rgb '#555555' back\n";
  }
  return s;
}

// References are objects and arrows, which have no key entry: a NaN function
// drawn like each of them gives it one, so the key explains the grey band.
std::string ReferenceKeyEntries(const std::vector<PlotReference>& references, bool first) {
  std::string s;
  for (const PlotReference& reference : references) {
    if (reference.label.empty()) continue;
    const std::string color = GnuplotQuote(CheckedColor(reference.color));
    s += std::string(first && s.empty() ? "" : ", ") + "NaN with " +
         (reference.y_low == reference.y_high ? "lines lw 2 lc rgb " + color
                                               : "boxes fs transparent solid 0.15 noborder fc rgb " + color) +
         " " + Title(reference.label);
  }
  return s;
}

std::string XyScript(const XyPlot& plot) {
  std::string s = CommonSettings(plot.title, plot.xlabel, plot.ylabel);
  if (plot.log_x) s += "set logscale x\n";
  if (plot.log_y) s += "set logscale y\n";
  if (plot.equal_axes) s += "set size ratio -1\n";
  const size_t entries = plot.series.size() + plot.references.size() + (plot.diagonal ? 1 : 0);
  // Maps fill their frame: their key goes beside them.
  s += entries > 4 || plot.equal_axes ? "set key outside right top noenhanced\n" : "set key top left noenhanced opaque\n";

  std::string plots;
  bool any_finite = false;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& series = plot.series[i];
    const std::string name = "s" + std::to_string(i);
    bool series_finite = false;
    s += Datablock(name, SeriesRows(series, &series_finite));
    any_finite = any_finite || series_finite;
    // A series with no point keeps its key entry: a NaN function draws nothing.
    plots += (plots.empty() ? "" : ", ") + (series_finite ? "$" + name + " using 1:2" : std::string("NaN")) +
             " with " + SeriesStyle(series.style) + " lc rgb " + GnuplotQuote(SeriesColor(series, i)) + " " +
             Title(series.title);
  }
  // Nothing to autoscale on: gnuplot would stop with "all points undefined".
  const double low = (plot.log_x || plot.log_y) ? 1.0 : 0.0;
  const bool x_open = !std::isfinite(plot.x_min) || !std::isfinite(plot.x_max);
  const bool y_open = !std::isfinite(plot.y_min) || !std::isfinite(plot.y_max);
  s += "set xrange " + (any_finite || !x_open ? Range(plot.x_min, plot.x_max) : Range(low, 10.0)) + "\n";
  s += "set yrange " + (any_finite || !y_open ? Range(plot.y_min, plot.y_max) : Range(low, 10.0)) + "\n";
  s += XyReferences(plot);
  if (plot.diagonal) {
    plots += std::string(plots.empty() ? "" : ", ") + "x with lines dt 2 lw 1 lc rgb '#777777' title 'y = x'";
  }
  plots += ReferenceKeyEntries(plot.references, plots.empty());
  if (plots.empty()) plots = "NaN notitle";
  return s + "plot " + plots + "\n";
}

// Row-major cells as (column, row, value) rows; with `finite_only` the NaN
// cells are left out (labels), otherwise they stay as holes in the image.
std::vector<std::vector<double>> HeatMapCells(const HeatMap& map, bool finite_only) {
  std::vector<std::vector<double>> cells;
  for (size_t r = 0; r < map.values.size(); ++r) {
    for (size_t c = 0; c < map.values[r].size(); ++c) {
      if (finite_only && !std::isfinite(map.values[r][c])) continue;
      cells.push_back({static_cast<double>(c), static_cast<double>(r), map.values[r][c]});
    }
  }
  return cells;
}

// `values` must be rows x columns (and not empty): a programming error otherwise.
void CheckMatrix(const std::vector<std::vector<double>>& values, size_t rows, size_t columns, const std::string& what) {
  bool fits = !values.empty() && values.size() == rows;
  for (const std::vector<double>& row : values) fits = fits && !row.empty() && row.size() == columns;
  if (!fits) {
    throw std::invalid_argument(what + ": needs " + std::to_string(rows) + " x " + std::to_string(columns) + " values");
  }
}

void CheckHeatMap(const HeatMap& map) {
  const std::string what = "heat map \"" + map.title + "\"";
  CheckMatrix(map.values, map.row_labels.size(), map.column_labels.size(), what + " (rows x column labels)");
  if (!(map.v_max > map.v_min)) throw std::invalid_argument(what + ": v_max <= v_min");
}

std::string HeatMapScript(const HeatMap& map) {
  CheckHeatMap(map);
  const size_t rows = map.values.size(), columns = map.column_labels.size();
  std::string s = CommonSettings(map.title, map.xlabel, map.ylabel);
  s += Datablock("cells", HeatMapCells(map, false));
  s += Datablock("labels", HeatMapCells(map, true));
  s += "unset grid\n";
  s += "set size ratio -1\n";  // square cells
  s += "set xrange [-0.5:" + GnuplotNumber(columns - 0.5) + "]\n";
  s += "set yrange [" + GnuplotNumber(rows - 0.5) + ":-0.5]\n";  // first row at the top
  s += "set xtics " + TicList(map.column_labels) + " noenhanced scale 0\n";
  s += "set ytics " + TicList(map.row_labels) + " noenhanced scale 0\n";
  s += "set palette defined (0 '#ffffff', 1 '#2166ac')\n";
  s += "set cbrange " + Range(map.v_min, map.v_max) + "\n";
  s += "set cbtics out nomirror\n";
  // Dark numbers on light cells, white numbers on dark ones.
  const std::string bright = "(($3 - " + GnuplotNumber(map.v_min) + ") / " + GnuplotNumber(map.v_max - map.v_min) +
                             " > 0.6 ? 0xffffff : 0x222222)";
  // "pixels": one rectangle per cell, never a bitmap a browser would blur.
  s += "plot $cells using 1:2:3 with image pixels notitle, $labels using 1:2:(sprintf(" +
       GnuplotQuote(map.cell_format) + ", $3)):" + bright + " with labels noenhanced tc rgb variable notitle\n";
  return s;
}

std::string BarScript(const BarPlot& plot) {
  CheckMatrix(plot.values, plot.series_titles.size(), plot.labels.size(),
              "bar plot \"" + plot.title + "\" (series x labels)");
  std::string s = CommonSettings(plot.title, "", plot.ylabel);
  // One datablock row per label, one column per series.
  std::vector<std::vector<double>> rows(plot.labels.size());
  for (size_t label = 0; label < plot.labels.size(); ++label) {
    for (const std::vector<double>& series : plot.values) rows[label].push_back(series[label]);
  }
  s += Datablock("bars", rows);
  s += "set grid noxtics ytics\n";
  s += "set style data histogram\n";
  s += "set style histogram clustered gap 1\n";
  s += "set style fill solid 0.85 border lc rgb '#333333'\n";
  s += "set boxwidth 0.9\n";
  s += "set xtics " + TicList(plot.labels) + " noenhanced scale 0\n";
  s += "set xrange [-0.6:" + GnuplotNumber(plot.labels.size() - 0.4) + "]\n";
  if (plot.log_y) s += "set logscale y\n";
  else s += "set yrange [0:*]\n";
  s += "set key outside top center horizontal noenhanced\n";  // never over a bar
  std::string plots;
  for (size_t i = 0; i < plot.values.size(); ++i) {
    plots += std::string(i == 0 ? "$bars" : ", ''") + " using " + std::to_string(i + 1) + " lc rgb " +
             GnuplotQuote(kPalette[i % std::size(kPalette)]) + " " + Title(plot.series_titles[i]);
  }
  return s + "plot " + plots + "\n";
}

}  // namespace

std::string XyPlotSvg(const XyPlot& plot, const std::string& id_prefix, const GnuplotOptions& options) {
  return RenderSvg(XyScript(plot), id_prefix, options);
}

std::string HeatMapSvg(const HeatMap& map, const std::string& id_prefix, const GnuplotOptions& options) {
  return RenderSvg(HeatMapScript(map), id_prefix, options);
}

std::string BarPlotSvg(const BarPlot& plot, const std::string& id_prefix, const GnuplotOptions& options) {
  return RenderSvg(BarScript(plot), id_prefix, options);
}

}  // namespace rovio
