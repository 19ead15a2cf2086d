#include "reports/evaluation_report.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/text_format.h"
#include "reports/plots.h"

namespace rovio {
namespace {

constexpr int kMaxScatterPointsPerMethod = 300;

std::string Count(int n) { return std::to_string(n); }

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

ReportFigure Figure(const std::string& id, const std::string& caption, const std::string& good, std::string svg) {
  ReportFigure f;
  f.id = id;
  f.caption = caption;
  f.good = good;
  f.svg = std::move(svg);
  return f;
}

// The runtime's method among those evaluated: the bands when the parameter
// file has them, else the down head's flat floor.
std::string RuntimeMethod(const RangingEvaluation& r) {
  return std::find(r.methods.begin(), r.methods.end(), "bands") != r.methods.end() ? "bands" : "flat_floor_down";
}

const RangeBandStats* FindBand(const std::vector<RangeBandStats>& bands, const std::string& method,
                               const std::string& label) {
  for (const RangeBandStats& b : bands) {
    if (b.method == method && b.band.label == label) return &b;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------
// Ranging.

SummaryLine RangingSummary(const RangingEvaluation& r) {
  SummaryLine line{"ranging", ReportStatus::kInfo, ""};
  const std::string source = std::find(r.sources.begin(), r.sources.end(), "calibration") != r.sources.end()
                                 ? "calibration"
                                 : r.sources.front();
  const std::string method = RuntimeMethod(r);
  std::vector<std::string> parts;
  bool compared = false, worse = false;
  for (const RangeBand& band : PaperFootBands()) {
    const PaperFigure paper = PaperFigureFor(band);
    if (!std::isfinite(paper.high_in)) continue;
    const RangeBandStats* b = FindBand(r.foot_bands.at(source), method, band.label);
    if (!b || b->stats.n == 0) continue;
    compared = true;
    const bool better = b->stats.median_abs <= paper.high_in * kInchM;
    worse |= !better;
    parts.push_back(Inches(b->stats.median_abs) + " in " + band.label + " (paper " + paper.text + ")");
  }
  line.status = !compared ? ReportStatus::kInfo : worse ? ReportStatus::kWarn : ReportStatus::kPass;
  line.text = method + " on " + source + " frames, median |error|: " +
              (parts.empty() ? "no placement in the papers' bands" : Join(parts, ", "));
  return line;
}

ReportTable BandTable(const std::string& id, const std::string& caption, const std::vector<RangeBandStats>& bands,
                      bool feet) {
  ReportTable t;
  t.id = id;
  t.caption = caption;
  const std::string unit = feet ? " (in)" : " (cm)";
  t.columns = {"method", "band", "n", "missing", "bias" + unit, "median |e|" + unit, "RMSE" + unit,
               "p95 |e|" + unit, "max |e|" + unit, "relative", "predicted" + unit};
  if (feet) t.columns.push_back("paper");
  const auto length = [&](double m) { return feet ? Inches(m) : FixedOrDash(100.0 * m, 2); };
  for (const RangeBandStats& b : bands) {
    if (b.stats.n == 0 && b.missing == 0) continue;
    std::vector<std::string> row = {b.method,
                                    b.band.label,
                                    Count(b.stats.n),
                                    Count(b.missing),
                                    length(b.stats.bias),
                                    length(b.stats.median_abs),
                                    length(b.stats.rmse),
                                    length(b.stats.p95_abs),
                                    length(b.stats.max_abs),
                                    Percent(b.stats.mean_relative, 1),
                                    length(b.predicted_rms_m)};
    if (feet) row.push_back(PaperFigureFor(b.band).text);
    t.rows.push_back(row);
  }
  t.note = "n: ranged samples; missing: samples in the band the method gave no range for; bias: mean signed error "
           "(range - truth); relative: mean |e| / distance; predicted: the calibration's expected error (RMS).";
  return t;
}

// Methods down, bands across: each cell the median |error| (and n), the
// papers' figures in the last row. The table a person reads first.
ReportTable BandOverviewTable(const std::string& id, const std::string& caption,
                              const std::vector<RangeBandStats>& bands, const std::vector<std::string>& methods) {
  ReportTable t = MakeTable(id, caption);
  t.columns = {"method"};
  for (const RangeBand& band : PaperFootBands()) t.columns.push_back(band.label);
  for (const std::string& method : methods) {
    std::vector<std::string> row = {method};
    bool any = false;
    for (const RangeBand& band : PaperFootBands()) {
      const RangeBandStats* b = FindBand(bands, method, band.label);
      if (!b || b->stats.n == 0) {
        row.push_back("–");
        continue;
      }
      any = true;
      row.push_back(Inches(b->stats.median_abs) + " (" + Count(b->stats.n) + ")");
    }
    if (any) t.rows.push_back(row);
  }
  std::vector<std::string> paper = {"paper (first)"};
  for (const RangeBand& band : PaperFootBands()) {
    const std::string text = PaperFigureFor(band).text;
    paper.push_back(text.empty() ? "–" : text);
  }
  t.rows.push_back(paper);
  t.note = "Median |range error| in inches (samples in brackets). The full statistics follow.";
  return t;
}

ReportSection RangingReportSection(const RangingEvaluation& r, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("ranging", "Ranging: distance error by band");
  s.paragraphs.push_back("Every ranging method the parameter file supports, on " + Count(r.calibration_used) + " of " +
                         Count(r.calibration_frames) +
                         " calibration frames (obstacle faces at measured distances, the papers' protocol) and " +
                         Count(r.scan_frames) +
                         " scan frames with column truth (every column, as the mapper ranges it: its edge finder's "
                         "boundary, so a wrong edge counts). Distances are horizontal, from the down camera.");
  if (r.forward_pairs > 0) {
    s.paragraphs.push_back(
        "Ranging by magnification (docs/magnification.md) on " + Count(r.forward_pairs) +
        " forward pairs: " + Count(r.forward_points) +
        " features ranged above the cameras (what rovio-mapper --magnification maps), each against the distance its "
        "true ray meets in the world (scene_truth; " + Count(r.forward_without_truth) +
        " met nothing); distances horizontal from the pair's second camera.");
  }
  s.paragraphs.push_back("Predicted error: " + r.predicted_source + ".");
  for (const std::string& source : r.sources) {
    const std::string what = source == "calibration" ? "calibration placements"
                             : source == "forward"   ? "forward pairs (ranging by magnification)"
                                                     : "scan columns";
    s.tables.push_back(BandOverviewTable("ranging_" + source + "_overview",
                                         "Median error on " + what + " per feet band", r.foot_bands.at(source),
                                         r.methods));
    s.tables.push_back(BandTable("ranging_" + source + "_feet", "Error on " + what + " in the first paper's feet bands",
                                 r.foot_bands.at(source), true));
    s.tables.push_back(BandTable("ranging_" + source + "_metric", "Error on " + what + " in metric bands",
                                 r.metric_bands.at(source), false));
    std::vector<RangeSample> of_source;
    for (const RangeSample& x : r.samples) {
      if (x.source == source) of_source.push_back(x);
    }
    s.figures.push_back(RangeErrorFigure(of_source, r.methods, "range_error_" + source,
                                         "|range error| against distance on " + what + ", per method", gnuplot));
  }
  const std::string predicted_source = std::find(r.sources.begin(), r.sources.end(), "scan") != r.sources.end()
                                           ? "scan"
                                           : r.sources.front();
  s.figures.push_back(PredictedErrorFigure(r.metric_bands.at(predicted_source), "predicted_error", gnuplot));
  return s;
}

// ---------------------------------------------------------------------------
// Rotation.

const RotationStats* DefaultEstimator(const RotationEvaluation& r) {
  for (const RotationStats& s : r.estimators) {
    if (s.method == "orb") return &s;
  }
  return r.estimators.empty() ? nullptr : &r.estimators.front();
}

double MaxAbs(const std::vector<double>& values) {
  double m = kNaN;
  for (double v : values) {
    if (std::isfinite(v)) m = std::isfinite(m) ? std::max(m, std::abs(v)) : std::abs(v);
  }
  return m;
}

SummaryLine RotationSummary(const RotationEvaluation& r) {
  SummaryLine line{"rotation", ReportStatus::kInfo, ""};
  const RotationStats* d = DefaultEstimator(r);
  if (!d) return line;
  std::vector<std::string> parts;
  for (const RotationStats& s : r.estimators) {
    const ErrorStats& measured = r.measured_step_error.at(s.method);
    const std::string turns = s.method == "commanded" ? "commanded turns" : "measured turns (" + Count(measured.n) + ")";
    const ErrorStats& shown = s.method == "commanded" ? s.step_error : measured;
    parts.push_back(s.method + ": " + turns + " median " + Degrees(shown.median_abs) + ", max " +
                    Degrees(shown.max_abs) + "; headings after loop correction max " +
                    Degrees(r.corrected_heading.at(s.method).max_abs));
  }
  // The papers' figures: turns within +-2 deg (first), 2 deg over 36 turns
  // (second): the default estimator's own measurements and the headings the
  // map is drawn with.
  const bool good = r.measured_step_error.at(d->method).max_abs <= 2.0 &&
                    r.corrected_heading.at(d->method).max_abs <= 2.0;
  line.status = good ? ReportStatus::kPass : ReportStatus::kWarn;
  line.text = Join(parts, "; ") + " deg (papers: +-2 deg per turn; 2 deg after 36 turns)";
  return line;
}

ReportSection RotationReportSection(const RotationEvaluation& r, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("rotation", "Rotation: turn error per estimator");
  s.paragraphs.push_back(
      "The mapper run on the scans once per estimator. Step error: the turn the estimator gave the loop correction "
      "(its measurement, or the command when it failed) minus the true turn from pose_truth. Drift: the accumulated "
      "error after each full 360 deg of a station. Failures: turns no vision method measured; fallbacks: turns "
      "measured by another head or method, or commanded.");
  ReportTable t = MakeTable("rotation_estimators", "Per-step turn error (deg)");
  t.columns = {"estimator", "steps", "failures", "fallbacks", "rms", "median |e|", "p95 |e|", "max |e|", "bias",
               "drift per 360", "loop residuals", "measured", "measured rms", "measured max", "corrected rms",
               "corrected max"};
  const auto list = [](const std::vector<double>& values) {
    std::vector<std::string> parts;
    for (double v : values) parts.push_back(Degrees(v));
    return parts.empty() ? std::string("–") : Join(parts, ", ");
  };
  for (const RotationStats& e : r.estimators) {
      t.rows.push_back({e.method, Count(e.steps), Count(e.failures), Count(e.fallbacks), Degrees(e.step_error.rmse),
                      Degrees(e.step_error.median_abs), Degrees(e.step_error.p95_abs),
                      Degrees(e.step_error.max_abs), Degrees(e.step_error.bias), list(e.drift_deg),
                      list(e.loop_residual_deg), Count(r.measured_step_error.at(e.method).n),
                      Degrees(r.measured_step_error.at(e.method).rmse),
                      Degrees(r.measured_step_error.at(e.method).max_abs),
                      Degrees(r.corrected_heading.at(e.method).rmse),
                      Degrees(r.corrected_heading.at(e.method).max_abs)});
  }
  t.note = "The first paper: SURF turns within about +-2 deg; the second: about 2 deg of drift after two full turns "
           "of 18 x 20 deg (36 turns). Measured: the steps a vision method measured (any head or method of the mapper's "
           "chain), without the commanded fallbacks. Corrected: each step's heading after the mapper's loop correction, relative to "
           "its station's first step, against the truth: what the map is drawn with.";
  s.tables.push_back(t);

  XyPlot steps;
  steps.title = "Turn error per step";
  steps.xlabel = "step (stations in order)";
  steps.ylabel = "measured - true turn (deg)";
  XyPlot drift;
  drift.title = "Accumulated turn error";
  drift.xlabel = "step (stations in order)";
  drift.ylabel = "accumulated error (deg)";
  for (const RotationStats& e : r.estimators) {
    PlotSeries per_step{e.method, {}, {}, "linespoints", ""};
    PlotSeries accumulated{e.method, {}, {}, "lines", ""};
    const std::vector<TurnStep>& list_steps = r.steps.at(e.method);
    double sum = 0.0;
    int station = list_steps.empty() ? 0 : list_steps.front().station;
    for (size_t i = 0; i < list_steps.size(); ++i) {
      const TurnStep& ts = list_steps[i];
      if (ts.station != station) {
        sum = 0.0;
        station = ts.station;
        accumulated.x.push_back(kNaN);  // a break between stations
        accumulated.y.push_back(kNaN);
      }
      const double err = ts.Error();
      per_step.x.push_back(static_cast<double>(i));
      per_step.y.push_back(err);
      if (std::isfinite(err)) sum += err;
      accumulated.x.push_back(static_cast<double>(i));
      accumulated.y.push_back(sum);
    }
    steps.series.push_back(per_step);
    drift.series.push_back(accumulated);
  }
  PlotReference band{"paper +-2 deg", 0.0, 0.0, -2.0, 2.0};
  double last = 0.0;
  for (const auto& [method, list_steps] : r.steps) last = std::max(last, static_cast<double>(list_steps.size()));
  band.x_to = last;
  steps.references.push_back(band);
  drift.references.push_back(band);
  s.figures.push_back(Figure("rotation_steps", "Turn error of every step, per estimator",
                             "points close to 0, inside the grey +-2 deg band; no step far outside",
                             XyPlotSvg(steps, "rotation_steps", gnuplot)));
  s.figures.push_back(Figure("rotation_drift", "Accumulated turn error within each station",
                             "lines that stay flat near 0: a station's full turn ends within 2 deg",
                             XyPlotSvg(drift, "rotation_drift", gnuplot)));
  return s;
}

// ---------------------------------------------------------------------------
// Map.

// A robot drives on the map: free space it never observed must be rare.
constexpr double kFalseFreeGoal = 0.01;

// Pass when every goal that can be judged holds: Table I within the paper's
// mean, at most 1 % of the free cells false-free.
SummaryLine MapSummary(const MapEvaluation& m) {
  SummaryLine line{"map", ReportStatus::kInfo, ""};
  const MapComparison& c = m.comparison;
  std::ostringstream text;
  bool judged = false, failed = false;
  if (std::isfinite(c.table_i_mean_error_m)) {
    text << "Table I mean error " << FixedDigits(100.0 * c.table_i_mean_error_m, 1) << " cm over "
         << (c.table_i.size() - c.table_i_not_mapped) << " points (paper 18.46 cm); ";
    judged = true;
    failed |= c.table_i_mean_error_m > 0.1846;
  }
  if (c.false_free && std::isfinite(c.false_free->fraction)) {
    text << "false free " << Percent(c.false_free->fraction) << " of " << Count(c.false_free->free_cells)
         << " free cells (goal <= 1 %); ";
    judged = true;
    failed |= c.false_free->fraction > kFalseFreeGoal;
  }
  if (judged) line.status = failed ? ReportStatus::kWarn : ReportStatus::kPass;
  text << "accuracy " << FixedOrDash(100.0 * c.accuracy_m, 1) << " cm, completeness "
       << FixedOrDash(100.0 * c.completeness_m, 1) << " cm";
  for (const PrecisionRecall& pr : c.f1) {
    if (std::abs(pr.threshold_m - 0.10) < 1e-9) text << ", F1@0.10 m " << FixedOrDash(pr.f1, 3);
  }
  if (c.obstacles_near > 0) text << ", obstacles mapped " << c.obstacles_mapped << " of " << c.obstacles_near;
  if (!m.planning.pairs.empty()) {  // informative: the planners are compared, not judged
    text << "; paths found / touching the truth:";
    for (const char* planner : kPlannerNames) {
      int ok = 0, collides = 0;
      for (const PlannedPair& p : m.planning.pairs) {
        for (const PlannerRun& r : p.runs) {
          if (r.planner != planner || !r.plan.ok()) continue;
          ++ok;
          collides += r.collides ? 1 : 0;
        }
      }
      text << (std::string(planner) == "astar" ? " A* " : ", cells ") << ok << " / " << collides << " of "
           << m.planning.pairs.size();
    }
  }
  line.text = text.str();
  return line;
}

std::string XyText(const Eigen::Vector2d& p) { return "(" + FixedDigits(p.x(), 3) + ", " + FixedDigits(p.y(), 3) + ")"; }

// A* and the cell planner on the map, each path against the true floor plan
// (eval/planner_comparison.h).
ReportTable MapPlanningTable(const PlannerComparison& p) {
  ReportTable t = MakeTable("map_planning", "Planning on the map: A* and the cell decomposition, paths against the truth");
  t.columns = {"pair", "from", "to", "planner", "status", "length (m)", "shortest on truth (m)", "clearance on map (m)",
               "distance to truth (m)", "collides", "time (ms)"};
  for (size_t i = 0; i < p.pairs.size(); ++i) {
    const PlannedPair& pair = p.pairs[i];
    for (const PlannerRun& r : pair.runs) {
      const bool ok = r.plan.ok();
      t.rows.push_back({Count(static_cast<int>(i + 1)), pair.pair.start.label, pair.pair.goal.label,
                        r.planner == "astar" ? "A*" : "cells", PlanStatusName(r.plan.status),
                        ok ? Metres(r.plan.length_m) : "–",
                        pair.truth_plan.ok() ? Metres(pair.truth_plan.length_m) : "–",
                        ok ? Metres(r.map_clearance_m) : "–", ok ? Metres(r.truth_distance_m) : "–",
                        ok ? (r.collides ? "yes" : "no") : "–", FixedOrDash(r.planning_ms, 2)});
    }
  }
  t.note = "Robot radius " + FixedDigits(p.robot_radius_m, 2) +
           " m for both planners, unknown cells blocking. Pairs from the truth: consecutive true stations, then free "
           "points of the true floor plan (a 0.25 m lattice, at least the radius + 0.10 m from every true footprint, "
           "seen from a station, free for the robot on the map and reachable there from the first station) spread "
           "by farthest-point sampling, at least 1 m apart. Clearance on map: the path's smallest distance to an "
           "occupied cell. Distance to truth: its smallest distance to a true footprint, sampled every cell (0 "
           "inside); collides: smaller than the radius. Shortest on truth: A* on the true footprints rasterised "
           "onto the map's cells. Time: the planner call alone (wall clock; not in metrics.json)." +
           (p.reason.empty() ? "" : " " + p.reason + ".");
  return t;
}

ReportSection MapReportSection(const MapEvaluation& m, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("map", "Map: the mapper's grid against the true floor plan");
  const MapComparison& c = m.comparison;
  s.paragraphs.push_back("rovio-mapper's run with the parameter file (" + m.settings + "). " + c.unknown_policy);
  ReportTable metrics = MakeTable("map_metrics", "Map accuracy");
  metrics.columns = {"metric", "value", "what it means"};
  metrics.rows.push_back({"occupied cells", Count(c.occupied_cells), "cells the map marks occupied"});
  metrics.rows.push_back({"accuracy", Metres(c.accuracy_m), "mean distance occupied cell -> true obstacle"});
  metrics.rows.push_back({"completeness", Metres(c.completeness_m), "mean distance visible true boundary -> occupied cell"});
  metrics.rows.push_back({"chamfer", Metres(c.chamfer_m), "mean of the two"});
  for (const PrecisionRecall& pr : c.f1) {
    metrics.rows.push_back({"F1 at " + FixedDigits(pr.threshold_m, 2) + " m",
                            FixedOrDash(pr.f1, 3),
                            "precision " + FixedOrDash(pr.precision, 3) + ", recall " +
                                FixedOrDash(pr.recall, 3)});
  }
  metrics.rows.push_back({"obstacles mapped", Percent(c.obstacles_mapped_fraction, 1),
                          Count(c.obstacles_mapped) + " of " + Count(c.obstacles_near) +
                              " obstacles (not walls) within 1.5 m of a station have an occupied cell within 0.10 m"});
  if (const std::optional<FalseFreeCells>& ff = c.false_free) {
    metrics.rows.push_back({"free cells", Count(ff->free_cells), "cells the map marks free"});
    metrics.rows.push_back({"false free", Percent(ff->fraction),
                            Count(ff->false_free_cells) + " free cells no step's viewpoint sees (" +
                                Count(ff->inside_footprint) + " inside a true footprint, " +
                                Count(ff->behind_footprint) + " behind one); goal <= 1 %" +
                                (ff->reason.empty() ? "" : "; undefined: " + ff->reason)});
  }
  metrics.note = "False free: a free cell whose centre no step's down camera (at " + m.seen_from +
                 ") sees, i.e. every straight line to it crosses a true footprint before its last cell. A robot "
                 "planning on the map would drive there.";
  s.tables.push_back(metrics);

  ReportTable table_i = MakeTable("map_table_i", "The second paper's Table I: mapped against true positions (m)");
  table_i.columns = {"point", "mapped (x, y)", "true (x, y)", "error"};
  for (const TableIRow& row : c.table_i) {
    table_i.rows.push_back({row.label, row.mapped_xy ? XyText(*row.mapped_xy) : "not mapped", XyText(row.true_xy),
                            Metres(row.error_m)});
  }
  table_i.rows.push_back({"average", "", "", Metres(c.table_i_mean_error_m)});
  table_i.rows.push_back({"paper (Table I average)", "", "", "0.185"});
  table_i.note = "A point's mapped position is the nearest occupied cell centre within 0.5 m; points with none are "
                 "not mapped and left out of the average.";
  s.tables.push_back(table_i);

  if (!m.stations.empty()) {
    ReportTable stations = MakeTable("map_stations", "Station poses after scan matching against pose_truth");
    stations.columns = {"station", "position error (m)", "heading error (deg)"};
    for (const StationError& e : m.stations) {
      stations.rows.push_back({Count(e.station), Metres(e.position_error_m), Degrees(e.heading_error_deg)});
    }
    s.tables.push_back(stations);
  }

  s.tables.push_back(MapPlanningTable(m.planning));

  XyPlot plot;
  plot.title = "Occupied cells and the true floor plan";
  plot.xlabel = "x (m)";
  plot.ylabel = "y (m)";
  plot.equal_axes = true;
  PlotSeries truth{"true footprints", {}, {}, "lines", "#009E73"};
  for (const FloorPlanTruth::Footprint& f : m.truth.footprints) {
    for (size_t i = 0; i <= f.polygon.size(); ++i) {
      const Eigen::Vector2d& p = f.polygon[i % f.polygon.size()];
      truth.x.push_back(p.x());
      truth.y.push_back(p.y());
    }
    truth.x.push_back(kNaN);
    truth.y.push_back(kNaN);
  }
  PlotSeries occupied{"occupied cells", {}, {}, "points", "#000000"};
  for (const Eigen::Vector2d& p : m.occupied) {
    occupied.x.push_back(p.x());
    occupied.y.push_back(p.y());
  }
  PlotSeries stations{"stations", {}, {}, "points", "#D55E00"};
  for (const Eigen::Vector2d& p : m.station_xy) {
    stations.x.push_back(p.x());
    stations.y.push_back(p.y());
  }
  PlotSeries errors{"Table I: true -> mapped", {}, {}, "lines", "#CC79A7"};
  for (const TableIRow& row : c.table_i) {
    if (!row.mapped_xy) continue;
    errors.x.insert(errors.x.end(), {row.true_xy.x(), row.mapped_xy->x(), kNaN});
    errors.y.insert(errors.y.end(), {row.true_xy.y(), row.mapped_xy->y(), kNaN});
  }
  PlotSeries false_free{"false-free cells", {}, {}, "points", "#FF00FF"};
  if (c.false_free) {
    for (const Eigen::Vector2d& p : c.false_free->centres) {
      false_free.x.push_back(p.x());
      false_free.y.push_back(p.y());
    }
  }
  plot.series = {truth, occupied, stations, errors};
  if (!false_free.x.empty()) plot.series.push_back(false_free);
  s.figures.push_back(Figure("map_truth",
                             "The map's occupied cells (black) over the true footprints (green); free cells no "
                             "viewpoint sees (false free) magenta",
                             "black cells on the green outlines, none floating in free space or behind walls; no "
                             "magenta (free space leaking into or through a footprint)",
                             XyPlotSvg(plot, "map_truth", gnuplot)));
  if (!m.picture.empty()) {
    std::vector<uchar> png;
    cv::imencode(".png", m.picture, png);
    ReportFigure picture;
    picture.id = "map_picture";
    picture.caption = "The mapper's map.png: free white, occupied black, unknown grey, rays blue, poses red, truth "
                      "green; false-free cells magenta; the planning pairs' paths: A* orange, cells blue, a red x "
                      "where a path comes within the robot radius of a true footprint";
    picture.good = "white free space bounded by black walls that lie on the green truth, no white beyond the walls, "
                   "no magenta; paths through white space only, no red x";
    picture.png.assign(png.begin(), png.end());
    s.figures.push_back(picture);
  }
  return s;
}

// ---------------------------------------------------------------------------
// Colours.

SummaryLine ColorsSummary(const ColorEvaluation& c) {
  SummaryLine line{"colors", ReportStatus::kInfo, ""};
  std::ostringstream text;
  text << "colour table: pixel accuracy " << Percent(c.pooled.pixel_accuracy) << " (paper SVM 98.5 %)";
  for (const ClassMetrics& m : c.pooled.classes) {
    if (m.name != "background") text << ", " << m.name << " IoU " << FixedOrDash(m.iou, 3);
  }
  text << ", mean per-image IoU " << FixedOrDash(c.per_image.mean_image_iou, 3);
  line.status = c.pooled.pixel_accuracy >= 0.985 ? ReportStatus::kPass : ReportStatus::kWarn;
  line.text = text.str();
  return line;
}

ReportSection ColorsReportSection(const ColorEvaluation& c, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("colors", "Colours: the target colour table on labelled frames");
  s.paragraphs.push_back("The parameter file's compiled colour table on " + Count(c.frames) +
                         " labelled frames (every frame with masks; the training frames too if this is the training "
                         "dataset). Pooled over all pixels, and per image over the classes present in its truth.");
  ReportTable classes = MakeTable("colors_classes", "Per class (pixels)");
  classes.columns = {"class", "support (px)", "precision", "recall", "IoU", "F1", "accuracy"};
  for (const ClassMetrics& m : c.pooled.classes) {
    classes.rows.push_back({m.name, FixedDigits(m.pixels, 0), FixedOrDash(m.precision, 3), FixedOrDash(m.recall, 3),
                            FixedOrDash(m.iou, 3), FixedOrDash(m.f1, 3), FixedOrDash(m.accuracy, 3)});
  }
  classes.note = "Pixel accuracy " + Percent(c.pooled.pixel_accuracy) + " (the first paper's SVM: 98.5 %).";
  s.tables.push_back(classes);

  const ConfusionMatrix& cm = c.pooled.confusion;
  std::vector<std::string> names;
  for (const ClassMetrics& m : c.pooled.classes) names.push_back(m.name);
  ReportTable confusion = MakeTable("colors_confusion", "Confusion (pixels; rows truth, columns prediction; row percentages)");
  confusion.columns = {"truth \\ predicted"};
  for (const std::string& n : names) confusion.columns.push_back(n);
  HeatMap heat;
  heat.title = "Confusion, row percentages";
  heat.xlabel = "predicted";
  heat.ylabel = "truth";
  heat.row_labels = names;
  heat.column_labels = names;
  for (int t = 0; t < cm.labels(); ++t) {
    std::vector<std::string> row = {names[t]};
    std::vector<double> percents;
    const double total = cm.TruthTotal(t);
    for (int p = 0; p < cm.labels(); ++p) {
      const double pct = total > 0 ? 100.0 * cm.at(t, p) / total : kNaN;
      row.push_back(FixedDigits(cm.at(t, p), 0) + " (" + FixedOrDash(pct, 2) + " %)");
      percents.push_back(pct);
    }
    confusion.rows.push_back(row);
    heat.values.push_back(percents);
  }
  s.tables.push_back(confusion);
  s.figures.push_back(Figure("colors_confusion", "Confusion matrix, each row in percent of its true pixels",
                             "dark diagonal near 100 %, pale elsewhere", HeatMapSvg(heat, "colors_confusion", gnuplot)));

  BarPlot bars;
  bars.title = "IoU per image";
  bars.ylabel = "IoU";
  for (size_t i = 1; i < names.size(); ++i) bars.series_titles.push_back(names[i]);
  bars.values.assign(bars.series_titles.size(), {});
  for (const ImageIou& image : c.per_image.images) {
    bars.labels.push_back(image.id);
    for (size_t k = 0; k < bars.series_titles.size(); ++k) {
      bars.values[k].push_back(k < image.iou.size() ? image.iou[k] : kNaN);
    }
  }
  s.figures.push_back(Figure("colors_image_iou", "IoU of each class in each labelled image (no bar: class absent)",
                             "every bar close to 1", BarPlotSvg(bars, "colors_image_iou", gnuplot)));
  ReportTable worst = MakeTable("colors_worst", "The worst images (lowest mean IoU over their classes)");
  worst.columns = {"image", "mean IoU", "absent classes"};
  for (const std::string& id : c.per_image.worst) {
    for (const ImageIou& image : c.per_image.images) {
      if (image.id == id) worst.rows.push_back({id, FixedOrDash(image.mean_iou, 3), Join(image.absent, ", ")});
    }
  }
  s.tables.push_back(worst);
  return s;
}

// ---------------------------------------------------------------------------
// Timing and inputs.

ReportSection TimingReportSection(const TimingEvaluation& t, const GnuplotOptions& gnuplot) {
  ReportSection s = MakeSection("timing", "Timing: the mapper per stage");
  s.paragraphs.push_back("Wall time per call of each stage in the map section's run (decode per image; obstacles, "
                         "ranging, grid and targets per step; rotation per pair). Build: " + t.build_type + ", " +
                         t.compiler + "; CPU: " + t.cpu + ". Not part of metrics.json (run.json has it).");
  ReportTable table = MakeTable("timing_stages", "Per stage (ms)");
  table.columns = {"stage", "calls", "median", "p90"};
  BarPlot bars;
  bars.title = "Stage time per call";
  bars.ylabel = "ms";
  bars.series_titles = {"median", "p90"};
  bars.values.assign(2, {});
  for (const StageSummary& st : t.stages) {
    table.rows.push_back({st.stage, Count(st.n), FixedDigits(st.median_ms, 2), FixedDigits(st.p90_ms, 2)});
    bars.labels.push_back(st.stage);
    bars.values[0].push_back(st.median_ms);
    bars.values[1].push_back(st.p90_ms);
  }
  s.tables.push_back(table);
  s.figures.push_back(Figure("timing_stages", "Median and 90th-percentile time per call of each stage",
                             "short bars; p90 close to the median (no stage with rare slow calls)",
                             BarPlotSvg(bars, "timing_stages", gnuplot)));
  return s;
}

ReportSection InputsReportSection(const InputsEvaluation& in) {
  ReportSection s = MakeSection("inputs", "Inputs: frames loaded, used and rejected");
  ReportTable sets = MakeTable("inputs_sets", "Frames per set");
  sets.columns = {"set", "frames"};
  for (const auto& [set, n] : in.frames_per_set) sets.rows.push_back({set, Count(n)});
  s.tables.push_back(sets);
  ReportTable used = MakeTable("inputs_used", "Frames used per section");
  used.columns = {"section", "frames"};
  for (const auto& [section, n] : in.used_per_section) used.rows.push_back({section, Count(n)});
  s.tables.push_back(used);
  ReportTable rejected = MakeTable("inputs_rejected", "Rejected frames (" + Count(static_cast<int>(in.rejected.size())) + ")");
  rejected.columns = {"frame", "section", "reason"};
  for (const RejectedInput& r : in.rejected) rejected.rows.push_back({r.id, r.section, r.reason});
  s.tables.push_back(rejected);
  return s;
}

ReportSection NotMeasurableSection(const std::string& id, const std::string& title, const SectionState& state) {
  ReportSection s = MakeSection(id, title);
  s.status = ReportStatus::kNotMeasurable;
  s.not_measurable = state.reason;
  return s;
}

}  // namespace

std::string Inches(double metres, int digits) { return FixedOrDash(metres / kInchM, digits); }
std::string Metres(double metres, int digits) { return FixedOrDash(metres, digits); }
std::string Degrees(double degrees, int digits) { return FixedOrDash(degrees, digits); }
std::string Percent(double fraction, int digits) {
  return std::isfinite(fraction) ? FixedDigits(100.0 * fraction, digits) + " %" : "–";
}

ReportFigure RangeErrorFigure(const std::vector<RangeSample>& samples, const std::vector<std::string>& methods,
                              const std::string& id, const std::string& caption, const GnuplotOptions& options) {
  XyPlot plot;
  plot.title = "Range error against distance";
  plot.xlabel = "true distance from the down camera (m)";
  plot.ylabel = "|range - truth| (m)";
  plot.log_y = true;
  plot.y_min = 1e-4;
  plot.x_min = 0.0;
  for (const RangeBand& band : PaperFootBands()) {
    if (band.from_m > 0.0) plot.x_marks.push_back(band.from_m);
  }
  double max_x = 0.0;
  for (const std::string& method : methods) {
    std::vector<const RangeSample*> ranged;
    for (const RangeSample& s : samples) {
      if (s.method == method && std::isfinite(s.Error())) ranged.push_back(&s);
    }
    if (ranged.empty()) continue;
    // Thinned evenly (deterministic) so that a scan's thousands of columns stay a readable SVG.
    const size_t stride = std::max<size_t>(1, (ranged.size() + kMaxScatterPointsPerMethod - 1) / kMaxScatterPointsPerMethod);
    PlotSeries series{method, {}, {}, "points", ""};
    for (size_t i = 0; i < ranged.size(); i += stride) {
      series.x.push_back(ranged[i]->truth_m);
      series.y.push_back(std::max(1e-4, std::abs(ranged[i]->Error())));
      max_x = std::max(max_x, ranged[i]->truth_m);
    }
    plot.series.push_back(series);
  }
  // The first paper's figures as grey bands.
  for (const RangeBand& band : PaperFootBands()) {
    const PaperFigure f = PaperFigureFor(band);
    if (!std::isfinite(f.low_in)) continue;
    const double to = std::isfinite(band.to_m) ? band.to_m : band.from_m + 1.0;
    plot.references.push_back({"paper " + band.label + ": " + f.text, band.from_m, to, f.low_in * kInchM,
                               std::max(f.high_in, f.low_in * 1.02) * kInchM});
  }
  plot.x_max = std::max(2.2, max_x * 1.05);
  return Figure(id, caption,
                "points below the grey bands (the first paper's errors) at every distance; the error grows with "
                "distance, as d^2 / (h f) predicts",
                XyPlotSvg(plot, id, options));
}

ReportFigure PredictedErrorFigure(const std::vector<RangeBandStats>& bands, const std::string& id,
                                  const GnuplotOptions& options) {
  XyPlot plot;
  plot.title = "Predicted against observed error";
  plot.xlabel = "predicted RMS error (m)";
  plot.ylabel = "observed RMSE (m)";
  plot.log_x = plot.log_y = true;
  plot.diagonal = true;
  std::map<std::string, PlotSeries> by_method;
  std::vector<std::string> order;
  for (const RangeBandStats& b : bands) {
    if (b.stats.n == 0 || !std::isfinite(b.predicted_rms_m) || !(b.stats.rmse > 0)) continue;
    if (!by_method.count(b.method)) order.push_back(b.method);
    PlotSeries& s = by_method[b.method];
    s.title = b.method;
    s.style = "linespoints";
    s.x.push_back(b.predicted_rms_m);
    s.y.push_back(b.stats.rmse);
  }
  for (const std::string& m : order) plot.series.push_back(by_method[m]);
  return Figure(id, "Each method's observed RMSE per metric band against the calibration's prediction",
                "points on the diagonal: the calibration knows its own error; above it, the errors are worse than "
                "promised",
                XyPlotSvg(plot, id, options));
}

ReportDocument EvaluationReport(const Evaluation& e, const EvaluationReportOptions& options) {
  ReportDocument doc;
  doc.title = "Rovio Workbench evaluation: " + (e.robot.empty() ? std::string("robot") : e.robot) + " on " +
              (e.dataset_name.empty() ? e.dataset_dir : e.dataset_name);
  doc.facts = options.facts;
  const GnuplotOptions& g = options.gnuplot;
  const auto add = [&](const SectionState& state, const std::string& id, const std::string& title,
                       const std::function<SummaryLine()>& summary, const std::function<ReportSection()>& section) {
    if (!state.requested) return;
    if (!state.measurable) {
      doc.summary.push_back({id, ReportStatus::kNotMeasurable, "not measurable: " + state.reason});
      doc.sections.push_back(NotMeasurableSection(id, title, state));
      return;
    }
    SummaryLine line = summary();
    ReportSection s = section();
    s.status = line.status;
    doc.summary.push_back(line);
    doc.sections.push_back(std::move(s));
  };
  add(e.ranging.state, "ranging", "Ranging", [&] { return RangingSummary(e.ranging); },
      [&] { return RangingReportSection(e.ranging, g); });
  add(e.rotation.state, "rotation", "Rotation", [&] { return RotationSummary(e.rotation); },
      [&] { return RotationReportSection(e.rotation, g); });
  add(e.map.state, "map", "Map", [&] { return MapSummary(e.map); }, [&] { return MapReportSection(e.map, g); });
  add(e.colors.state, "colors", "Colours", [&] { return ColorsSummary(e.colors); },
      [&] { return ColorsReportSection(e.colors, g); });
  add(e.timing.state, "timing", "Timing",
      [&] {
        double total = 0.0;
        for (const StageSummary& st : e.timing.stages) total += std::isfinite(st.median_ms) ? st.median_ms : 0.0;
        return SummaryLine{"timing", ReportStatus::kInfo,
                           "sum of stage medians " + FixedDigits(total, 1) + " ms per step (" + e.timing.build_type + ")"};
      },
      [&] { return TimingReportSection(e.timing, g); });
  doc.summary.push_back({"inputs", ReportStatus::kInfo,
                         Count(static_cast<int>(e.inputs.rejected.size())) + " frames rejected (reasons listed)"});
  doc.sections.push_back(InputsReportSection(e.inputs));
  return doc;
}

}  // namespace rovio
