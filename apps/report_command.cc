#include "apps/report_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/output_lock.h"
#include "core/text_format.h"
#include "reports/gnuplot.h"
#include "reports/plots.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

struct CompareArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool force = false;
};

struct MetricsFile {
  std::string dir;
  std::string file;
  Json json;
};

MetricsFile ReadMetrics(const std::string& dir) {
  MetricsFile m{dir, (std::filesystem::path(dir) / "metrics.json").string(), nullptr};
  if (!std::filesystem::exists(m.file)) throw InputError(m.file, "", "missing: not an evaluation report folder");
  m.json = ReadJsonFile(m.file);  // InputError on bad JSON or beyond the limits (docs/limits.md)
  if (!m.json.is_object() || m.json.value("format", "") != "rovio-metrics") {
    throw InputError(m.file, "format", "expected \"rovio-metrics\"");
  }
  if (!m.json.contains("version") || m.json["version"] != 1) throw InputError(m.file, "version", "expected 1");
  return m;
}

// What an entry of an array of objects is called in a flattened key: its
// identifying fields, else its index.
std::string EntryKey(const Json& entry, size_t index) {
  if (!entry.is_object()) return std::to_string(index);
  std::string key;
  for (const char* field : {"source", "method", "band", "label", "station", "stage", "id"}) {
    if (!entry.contains(field)) continue;
    const Json& v = entry[field];
    key += (key.empty() ? "" : "/") + (v.is_string() ? v.get<std::string>() : v.dump());
  }
  return key.empty() ? std::to_string(index) : key;
}

// Every number of the metrics as "path -> value"; arrays of numbers by index.
void Flatten(const Json& j, const std::string& path, std::map<std::string, double>& out) {
  if (j.is_number()) {
    out[path] = j.get<double>();
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      // A key with a dot of its own (the F1 thresholds "0.05") goes in brackets.
      const std::string step = k.find('.') != std::string::npos ? "[" + k + "]" : (path.empty() ? "" : ".") + k;
      Flatten(v, path + step, out);
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) Flatten(j[i], path + "[" + EntryKey(j[i], i) + "]", out);
  } else if (j.is_null()) {
    out[path] = std::numeric_limits<double>::quiet_NaN();
  }
}

// Refuses reports that do not measure the same thing the same way.
void CheckComparable(const std::vector<MetricsFile>& files, bool force) {
  const MetricsFile& a = files.front();
  for (size_t i = 1; i < files.size(); ++i) {
    const MetricsFile& b = files[i];
    if (a.json.value("definitions", Json()) != b.json.value("definitions", Json()) && !force) {
      throw InputError(b.file, "definitions", "differ from " + a.file + "'s: the metrics are not defined alike (--force compares anyway)");
    }
    if (a.json.value("split", "all") != b.json.value("split", "all") && !force) {
      throw InputError(b.file, "split", "is '" + b.json.value("split", std::string("all")) + "', " + a.file + "'s is '" +
                                            a.json.value("split", std::string("all")) +
                                            "': measured on other frames (--force compares anyway)");
    }
    const Json da = a.json.value("dataset", Json()), db = b.json.value("dataset", Json());
    if (da.value("manifest_sha256", "") != db.value("manifest_sha256", "") && !force) {
      throw InputError(b.file, "dataset", "is '" + db.value("name", std::string("?")) + "' (manifest " +
                                              db.value("manifest_sha256", std::string("?")).substr(0, 12) + "), " + a.file +
                                              " is '" + da.value("name", std::string("?")) + "' (manifest " +
                                              da.value("manifest_sha256", std::string("?")).substr(0, 12) +
                                              "): different datasets (--force compares anyway)");
    }
  }
}

// Metrics worth a person's eye first, by the start of their path.
bool IsHeadline(const std::string& path) {
  static const std::vector<std::string> heads = {
      "map.accuracy_m", "map.completeness_m", "map.chamfer_m", "map.table_i_mean_error_m", "map.f1",
      "map.false_free_fraction", "map.obstacles_mapped_fraction",
      "colors.pixel_accuracy", "colors.mean_image_iou", "colors.mean_iou"};
  for (const std::string& h : heads) {
    if (path.rfind(h, 0) == 0) return true;
  }
  if (path.rfind("rotation.estimators[", 0) == 0) {
    return path.find("rms_step_error_deg") != std::string::npos || path.find("max_step_error_deg") != std::string::npos;
  }
  if (path.rfind("ranging.bands[", 0) == 0) return path.find(".rmse_m") != std::string::npos;
  return false;
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "–";
  const double a = std::abs(v);
  return FixedDigits(v, a >= 100 ? 1 : a >= 1 ? 3 : 4);
}

std::string ReportName(const MetricsFile& f) {
  const Json params = f.json.value("params", Json::object());
  return std::filesystem::path(f.dir).filename().string() + " (" + params.value("robot", std::string("?")) + ")";
}

ReportDocument CompareDocument(const std::vector<MetricsFile>& files,
                               const std::vector<std::map<std::string, double>>& flat) {
  ReportDocument doc;
  doc.title = "Rovio Workbench: evaluation reports compared";
  for (const MetricsFile& f : files) {
    const Json d = f.json.value("dataset", Json::object());
    doc.facts.push_back(ReportName(f) + ": dataset " + d.value("name", std::string("?")) + ", parameter file sha256 " +
                        f.json.value("params", Json::object()).value("sha256", std::string("?")).substr(0, 12));
  }
  std::set<std::string> keys;
  for (const auto& m : flat) {
    for (const auto& [k, v] : m) keys.insert(k);
  }
  const auto table_of = [&](const std::string& id, const std::string& caption, bool headline) {
    ReportTable t = MakeTable(id, caption);
    t.columns = {"metric"};
    for (size_t i = 0; i < files.size(); ++i) t.columns.push_back(ReportName(files[i]));
    for (size_t i = 1; i < files.size(); ++i) t.columns.push_back("delta " + std::to_string(i + 1) + " - 1");
    for (const std::string& k : keys) {
      if (IsHeadline(k) != headline) continue;
      std::vector<std::string> row = {k};
      std::vector<double> values;
      for (const auto& m : flat) {
        const auto it = m.find(k);
        values.push_back(it == m.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
        row.push_back(Number(values.back()));
      }
      for (size_t i = 1; i < values.size(); ++i) row.push_back(Number(values[i] - values[0]));
      t.rows.push_back(row);
    }
    return t;
  };
  ReportSection headline = MakeSection("headline", "Headline metrics");
  headline.paragraphs.push_back("Every number is the metrics.json value of that report; deltas are against the first "
                                "report (negative errors: the later one is better).");
  headline.tables.push_back(table_of("compare_headline", "Headline metrics and their deltas", true));
  // The runtime's range RMSE per feet band, one line per report.
  XyPlot plot;
  plot.title = "Range RMSE per band (calibration placements, runtime method)";
  plot.xlabel = "band upper edge (m)";
  plot.ylabel = "RMSE (m)";
  plot.log_y = true;
  for (const MetricsFile& f : files) {
    PlotSeries s{ReportName(f), {}, {}, "linespoints", ""};
    const Json ranging = f.json.value("ranging", Json());
    if (ranging.is_object() && ranging.contains("bands")) {
      const std::vector<std::string> methods = ranging.value("methods", std::vector<std::string>{});
      const std::string method =
          std::find(methods.begin(), methods.end(), "bands") != methods.end() ? "bands" : "flat_floor_down";
      for (const Json& b : ranging["bands"]) {
        if (b.value("method", "") != method || b.value("unit", "") != "m" || !b["rmse_m"].is_number()) continue;
        if (b.value("source", "") != ranging.value("sources", std::vector<std::string>{"scan"}).front()) continue;
        const double to = b["to_m"].is_number() ? b["to_m"].get<double>() : b["from_m"].get<double>() + 1.0;
        s.x.push_back(to);
        s.y.push_back(std::max(1e-5, b["rmse_m"].get<double>()));
      }
    }
    plot.series.push_back(s);
  }
  ReportFigure figure;
  figure.id = "compare_ranging";
  figure.caption = "The runtime method's range RMSE per metric band, one line per report";
  figure.good = "the later calibration's line at or below the earlier one in every band";
  figure.svg = XyPlotSvg(plot, "compare_ranging");
  headline.figures.push_back(figure);
  doc.sections.push_back(headline);
  ReportSection all = MakeSection("all", "Every metric");
  all.tables.push_back(table_of("compare_all", "All other metrics", false));
  doc.sections.push_back(all);
  doc.summary.push_back({"headline", ReportStatus::kInfo, std::to_string(keys.size()) + " metrics compared across " +
                                                               std::to_string(files.size()) + " reports"});
  return doc;
}

}  // namespace

void RegisterReportCommand(CLI::App& app) {
  CLI::App* report = app.add_subcommand("report", "Work with evaluation reports (rovio evaluate).");
  report->require_subcommand(1);
  auto args = std::make_shared<CompareArgs>();
  CLI::App* compare = report->add_subcommand(
      "compare",
      "Side by side: evaluation report folders (two robots, or one robot before and after recalibration), every "
      "metric with its delta against the first. Refuses reports of different datasets or metric definitions "
      "unless --force.");
  compare->add_option("DIRS", args->dirs, "Report folders (each with metrics.json), at least two")
      ->required()
      ->expected(2, -1);
  compare->add_option("--out", args->out, "Folder for the comparison (created)")->required();
  compare->add_flag("--force", args->force, "Compare reports of different datasets or definitions anyway");
  compare->callback([args]() {
    std::vector<MetricsFile> files;
    for (const std::string& dir : args->dirs) files.push_back(ReadMetrics(dir));
    CheckComparable(files, args->force);
    if (std::filesystem::exists(args->out) && !std::filesystem::is_directory(args->out)) {
      throw InputError(args->out, "--out", "exists and is not a folder");
    }
    if (!GnuplotAvailable()) throw InputError("", "gnuplot", "not found: the comparison's plot needs it (install gnuplot-nox)");
    const OutputLock out_lock(args->out);  // one run per output folder (docs/outputs.md)
    std::vector<std::map<std::string, double>> flat;
    for (const MetricsFile& f : files) {
      std::map<std::string, double> m;
      for (const char* section : {"ranging", "rotation", "map", "colors"}) {
        if (f.json.contains(section)) Flatten(f.json[section], section, m);
      }
      flat.push_back(std::move(m));
    }
    ReportDocument doc;
    try {
      doc = CompareDocument(files, flat);
    } catch (const GnuplotError& e) {
      throw InputError("", "gnuplot", e.what());
    }
    Json json = {{"format", "rovio-compare"}, {"version", 1}, {"reports", Json::array()}, {"metrics", Json::object()}};
    for (const MetricsFile& f : files) json["reports"].push_back({{"dir", f.dir}, {"dataset", f.json.value("dataset", Json())},
                                                                 {"params", f.json.value("params", Json())}});
    std::set<std::string> keys;
    for (const auto& m : flat) {
      for (const auto& [k, v] : m) keys.insert(k);
    }
    for (const std::string& k : keys) {
      Json values = Json::array(), deltas = Json::array();
      for (const auto& m : flat) {
        const auto it = m.find(k);
        values.push_back(it != m.end() && std::isfinite(it->second) ? Json(it->second) : Json(nullptr));
      }
      for (size_t i = 1; i < values.size(); ++i) {
        deltas.push_back(values[i].is_number() && values[0].is_number()
                             ? Json(values[i].get<double>() - values[0].get<double>())
                             : Json(nullptr));
      }
      json["metrics"][k] = {{"values", values}, {"delta_vs_first", deltas}};
    }
    WriteFolderAtomic(args->out, [&](const std::string& dir) {  // the folder as one output
      WriteReport(doc, dir);
      WriteJsonAtomic(dir + "/compare.json", json);
    });
    std::cout << "compared " << files.size() << " reports (" << keys.size() << " metrics): " << args->out
              << "/report.html\n";
  });
}

}  // namespace rovio
