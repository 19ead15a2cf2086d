#include "apps/fit_curve_command.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "calib/curve_fit.h"
#include "core/atomic_file.h"
#include "core/delimited_rows.h"
#include "core/error.h"
#include "core/input_limits.h"
#include "core/json_fields.h"

namespace rovio {
namespace {

struct FitCurveArgs {
  std::string points;
  std::string model;
  std::string loss = "none";
  double loss_scale = std::numeric_limits<double>::quiet_NaN();
  bool json = false;
};

const char* ModelFormula(FitModel model) {
  switch (model) {
    case FitModel::kExp1:
      return "y = a e^(b x)";
    case FitModel::kExp2:
      return "y = a e^(b x) + c e^(d x)";
    case FitModel::kExp2c:
      return "y = a e^(b x) + c e^(d x) + e";
    case FitModel::kPinhole:
      return "y = a / (x - b) + c";
  }
  return "";
}

RobustLoss ParseLoss(const std::string& name) {
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  return RobustLoss::kNone;
}

Json FitToJson(const CurveFit& fit, const std::string& loss_name, size_t points) {
  const std::vector<std::string> names = ParameterNames(fit.model);
  Json params = Json::object(), errors = Json::object();
  for (size_t i = 0; i < names.size(); ++i) {
    params[names[i]] = fit.params[i];
    // NaN (not determined) prints as null.
    errors[names[i]] = fit.standard_errors[i];
  }
  Json json = {{"model", FitModelName(fit.model)},
               {"params", params},
               {"stderr", errors},
               {"rmse", fit.rmse},
               {"iterations", fit.iterations},
               {"starts", fit.starts},
               {"points", points},
               {"loss", loss_name},
               {"degenerate", fit.degenerate}};
  if (fit.loss != RobustLoss::kNone) json["loss_scale"] = fit.loss_scale;
  if (fit.degenerate) json["reason"] = fit.degenerate_reason;
  return json;
}

std::string FitTable(const CurveFit& fit, const std::string& loss_name, size_t points) {
  std::string text;
  char line[160];
  std::snprintf(line, sizeof line, "model %s: %s, %zu points, loss %s", FitModelName(fit.model),
                ModelFormula(fit.model), points, loss_name.c_str());
  text += line;
  if (fit.loss != RobustLoss::kNone) {
    std::snprintf(line, sizeof line, " (scale %.6g)", fit.loss_scale);
    text += line;
  }
  text += "\n  param            value         stderr\n";
  const std::vector<std::string> names = ParameterNames(fit.model);
  for (size_t i = 0; i < names.size(); ++i) {
    std::snprintf(line, sizeof line, "  %-5s %16.9g %14.4g\n", names[i].c_str(), fit.params[i],
                  fit.standard_errors[i]);
    text += line;
  }
  std::snprintf(line, sizeof line, "  rmse %.6g, %d iterations, %d starts\n", fit.rmse, fit.iterations, fit.starts);
  text += line;
  if (fit.degenerate) text += "  DEGENERATE: " + fit.degenerate_reason + "\n";
  return text;
}

// The two-column table: an optional header "x,y", then one pair of finite
// numbers per line, separated by a comma, a tab or spaces; blank lines and '#'
// comments skipped (core/delimited_rows.h). InputError naming the file, the
// line and the field otherwise.
void ReadXyCsv(const std::string& path, std::vector<double>* x, std::vector<double>* y) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file");
  CheckFileSizeLimit(path, kMaxTableBytes, "a table");
  const std::vector<DelimitedRow> rows = NamingFile(path, [&] { return SplitDelimitedRows(ReadFileBytes(path)); });
  size_t first = 0;
  if (!rows.empty() && !IsNumberField(rows.front().fields.front())) {
    // A header names the columns, so a file of other columns is refused rather than misread.
    if (rows.front().fields != std::vector<std::string>{"x", "y"}) {
      throw InputError(path, LineField(rows.front().line),
                       "expected the header \"x,y\" or numbers, got \"" + JoinFields(rows.front()) + "\"");
    }
    first = 1;
  }
  for (size_t i = first; i < rows.size(); ++i) {
    const DelimitedRow& row = rows[i];
    if (row.fields.size() != 2) {
      throw InputError(path, LineField(row.line),
                       "expected two values \"x,y\", got " + std::to_string(row.fields.size()));
    }
    x->push_back(ParseNumberField(row.fields[0], path, row.line, "x"));
    y->push_back(ParseNumberField(row.fields[1], path, row.line, "y"));
  }
  if (x->empty()) throw InputError(path, "", "no points (expected lines of \"x,y\")");
}

}  // namespace

void RegisterFitCurveCommand(CLI::App& app) {
  auto args = std::make_shared<FitCurveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit-curve",
      "Fit y = f(x) to a two-column CSV (header x,y optional) with Ceres from an automatic multi-start: exp1, exp2, "
      "exp2c or a level pinhole.");
  cmd->add_option("POINTS", args->points,
                  "CSV file: optional header \"x,y\", then one x,y pair per line (comma, tab or spaces; # comments)")
      ->required();
  cmd->add_option("--model", args->model,
                  "exp1: a e^(bx); exp2: a e^(bx) + c e^(dx); exp2c: exp2 + e; pinhole: a / (x - b) + c")
      ->required()
      ->check(CLI::IsMember({"exp1", "exp2", "exp2c", "pinhole"}));
  cmd->add_option("--loss", args->loss, "Robust loss against outliers")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}))
      ->capture_default_str();
  cmd->add_option("--loss-scale", args->loss_scale,
                  "Scale of the robust loss in y units (default: 1.4826 MAD of a least-squares fit's residuals)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "Print the fit as one JSON object");
  cmd->callback([args]() {
    if (!std::isnan(args->loss_scale) && args->loss == "none") {
      throw InputError("", "--loss-scale", "needs --loss huber or --loss cauchy");
    }
    std::vector<double> x, y;
    ReadXyCsv(args->points, &x, &y);
    CurveFitOptions options;
    options.loss = ParseLoss(args->loss);
    options.loss_scale = args->loss_scale;
    const CurveFit fit = FitCurve(ParseFitModel(args->model, "", "--model"), x, y, options, args->points);
    if (fit.degenerate) std::cerr << "rovio: fit-curve: " << args->points << ": degenerate fit: " << fit.degenerate_reason << "\n";
    if (args->json) {
      std::cout << FitToJson(fit, args->loss, x.size()).dump() << "\n";
    } else {
      std::cout << FitTable(fit, args->loss, x.size());
    }
    std::cout << std::flush;
  });
}

}  // namespace rovio
