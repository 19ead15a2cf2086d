#include "core/head_agreement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckOption(bool ok, const std::string& name, double value, const std::string& rule) {
  if (!ok) throw InputError("", "head_agreement." + name, "value " + std::to_string(value) + " " + rule);
}

void ValidateOptions(const HeadAgreementOptions& o) {
  CheckOption(std::isfinite(o.sigmas) && o.sigmas > 0.0, "sigmas", o.sigmas, "must be > 0");
  CheckOption(std::isfinite(o.min_tolerance_px) && o.min_tolerance_px >= 0.0, "min_tolerance_px", o.min_tolerance_px,
              "must be >= 0");
  CheckOption(std::isfinite(o.row_noise_px) && o.row_noise_px >= 0.0, "row_noise_px", o.row_noise_px, "must be >= 0");
  CheckOption(std::isfinite(o.support_window_px) && o.support_window_px >= 0.0 && o.support_window_px <= 50.0,
              "support_window_px", o.support_window_px, "must be in [0, 50]");
  CheckOption(o.support_quantile > 0.0 && o.support_quantile < 1.0, "support_quantile", o.support_quantile,
              "must be in (0, 1)");
  CheckOption(std::isfinite(o.support_factor) && o.support_factor > 0.0, "support_factor", o.support_factor,
              "must be > 0");
}

bool InsideImage(const Eigen::Vector2d& px, int width, int height) {
  return px.x() >= -0.5 && px.x() <= width - 0.5 && px.y() >= -0.5 && px.y() <= height - 0.5;
}

// Largest |d/dv| (Sobel units of 8-bit grey) in column u within rows [lo, hi].
double ColumnGradientMax(const EdgeMap& edges, int u, double lo, double hi) {
  const int first = std::max(0, static_cast<int>(std::floor(lo)));
  const int last = std::min(edges.dy.rows - 1, static_cast<int>(std::ceil(hi)));
  int best = 0;
  for (int v = first; v <= last; ++v) best = std::max(best, std::abs(static_cast<int>(edges.dy.at<int16_t>(v, u))));
  return best / kEdgeGreyScale;
}

}  // namespace

std::optional<Eigen::Vector2d> FloorPointInOther(const HeadRays& own, const Eigen::Vector3d& ray, const HeadRays& other,
                                                 const Eigen::Isometry3d& robot_to_other) {
  const Eigen::Vector3d centre = own.centre_robot();
  const Eigen::Vector3d in_camera = robot_to_other * (centre + (-centre.z() / ray.z()) * ray);
  if (!(in_camera.z() > 1e-6)) return std::nullopt;
  return other.camera().Project(in_camera);
}

const char* HeadVerdictName(HeadVerdict verdict) {
  switch (verdict) {
    case HeadVerdict::kNone: return "none";
    case HeadVerdict::kAgreed: return "agreed";
    case HeadVerdict::kSupported: return "supported";
    case HeadVerdict::kUnseen: return "unseen";
    case HeadVerdict::kRejected: return "rejected";
    case HeadVerdict::kFloorMark: return "floor_mark";
  }
  return "none";
}

int HeadCheck::Count(HeadVerdict verdict) const {
  return static_cast<int>(std::count(verdicts.begin(), verdicts.end(), verdict));
}

double FloorGradientLevel(const EdgeMap& edges, const std::vector<double>& rows_px, double quantile) {
  if (edges.dy.empty() || edges.dy.type() != CV_16SC1) throw InputError("", "edges.dy", "expected a CV_16SC1 map");
  CheckColumnCount(rows_px, edges.dy.cols, "rows_px");
  // Every second column, every second row from 3 below its boundary down: the
  // quantile of |dy| from a histogram (|dy| <= 32768), in row order.
  std::vector<int> first_row(edges.dy.cols, edges.dy.rows);
  for (int u = 0; u < edges.dy.cols; u += 2) {
    if (std::isfinite(rows_px[u])) first_row[u] = static_cast<int>(std::ceil(rows_px[u])) + 3;
  }
  std::vector<int> histogram(32769, 0);
  long long count = 0;
  for (int v = 0; v < edges.dy.rows; ++v) {
    const int16_t* dy = edges.dy.ptr<int16_t>(v);
    for (int u = 0; u < edges.dy.cols; u += 2) {
      if (v < first_row[u] || (v - first_row[u]) % 2 != 0) continue;
      ++histogram[std::abs(static_cast<int>(dy[u]))];
      ++count;
    }
  }
  if (count == 0) return 0.0;
  const long long rank = static_cast<long long>(std::floor(quantile * static_cast<double>(count - 1)));
  long long seen = 0;
  for (int m = 0; m < static_cast<int>(histogram.size()); ++m) {
    seen += histogram[m];
    if (seen > rank) return m / kEdgeGreyScale;
  }
  return (histogram.size() - 1) / kEdgeGreyScale;
}

HeadAgreementChecker::HeadAgreementChecker(const RobotParams& params, const HeadAgreementOptions& options)
    : width_(params.width), height_(params.height), options_(options), down_(params, Head::kDown), up_(params, Head::kUp) {
  ValidateOptions(options);
}

HeadCheck HeadAgreementChecker::CheckHead(const HeadRays& own, const std::vector<double>& own_rows,
                                          const HeadRays& other, const std::vector<double>& other_rows,
                                          const EdgeMap* other_edges, double other_level, double row_noise_px) const {
  HeadCheck check;
  check.rows_px = own_rows;
  check.verdicts.assign(own_rows.size(), HeadVerdict::kNone);
  check.other_columns.assign(own_rows.size(), -1);
  // Rays of each boundary pixel and of the pixel one row below: the second
  // gives how fast the projected row moves per row of this image.
  std::vector<cv::Point2d> pixels;
  std::vector<int> columns;
  for (int u = 0; u < width_; ++u) {
    if (!std::isfinite(own_rows[u])) continue;
    pixels.emplace_back(u, own_rows[u]);
    pixels.emplace_back(u, own_rows[u] + 1.0);
    columns.push_back(u);
  }
  const std::vector<Eigen::Vector3d> rays = own.RaysRobot(pixels);
  const Eigen::Isometry3d robot_to_other = other.camera_to_robot().inverse();
  const double threshold = options_.support_factor * other_level;
  for (size_t i = 0; i < columns.size(); ++i) {
    const int u = columns[i];
    if (!(rays[2 * i].z() < 0.0)) continue;  // at or above the horizon: no floor point, no range
    const std::optional<Eigen::Vector2d> at = FloorPointInOther(own, rays[2 * i], other, robot_to_other);
    HeadVerdict& verdict = check.verdicts[u];
    if (!at || !InsideImage(*at, width_, height_)) {
      verdict = HeadVerdict::kUnseen;
      continue;
    }
    const std::optional<Eigen::Vector2d> below =
        rays[2 * i + 1].z() < 0.0 ? FloorPointInOther(own, rays[2 * i + 1], other, robot_to_other) : std::nullopt;
    const double rate = below ? std::abs(below->y() - at->y()) : 0.0;
    const double tolerance =
        options_.sigmas * row_noise_px * std::sqrt(1.0 + rate * rate) + options_.min_tolerance_px;
    const int column = std::clamp(static_cast<int>(std::lround(at->x())), 0, width_ - 1);
    check.other_columns[u] = column;
    const double other_row = other_rows[column];
    if (std::isfinite(other_row) && std::abs(other_row - at->y()) <= tolerance) {
      verdict = HeadVerdict::kAgreed;
    } else if (other_edges && other_level > 0.0 &&
               ColumnGradientMax(*other_edges, column, at->y() - options_.support_window_px,
                                 at->y() + options_.support_window_px) > threshold) {
      verdict = HeadVerdict::kSupported;
    } else {
      verdict = HeadVerdict::kRejected;
      check.rows_px[u] = kNaN;
    }
  }
  return check;
}

HeadAgreement HeadAgreementChecker::Check(const std::vector<double>& down_rows_px, const EdgeMap& down_edges,
                                          const std::vector<double>& up_rows_px, const EdgeMap& up_edges) const {
  CheckColumnCount(down_rows_px, width_, "down_rows_px");
  CheckColumnCount(up_rows_px, width_, "up_rows_px");
  for (const EdgeMap* e : {&down_edges, &up_edges}) {
    if (e->dy.empty() || e->dy.cols != width_ || e->dy.rows != height_) {
      throw InputError("", "edges", "edge maps must be " + std::to_string(width_) + "x" + std::to_string(height_));
    }
  }
  const double down_level = FloorGradientLevel(down_edges, down_rows_px, options_.support_quantile);
  const double up_level = FloorGradientLevel(up_edges, up_rows_px, options_.support_quantile);
  HeadAgreement out;
  out.down = CheckHead(down_, down_rows_px, up_, up_rows_px, &up_edges, up_level, options_.row_noise_px);
  out.up = CheckHead(up_, up_rows_px, down_, down_rows_px, &down_edges, down_level, options_.row_noise_px);
  out.down.floor_gradient_level = down_level;
  out.up.floor_gradient_level = up_level;
  return out;
}

HeadAgreement HeadAgreementChecker::CheckRows(const std::vector<double>& down_rows_px,
                                              const std::vector<double>& up_rows_px, double row_noise_px) const {
  CheckColumnCount(down_rows_px, width_, "down_rows_px");
  CheckColumnCount(up_rows_px, width_, "up_rows_px");
  CheckOption(std::isfinite(row_noise_px) && row_noise_px >= 0.0, "row_noise_px", row_noise_px, "must be >= 0");
  HeadAgreement out;
  out.down = CheckHead(down_, down_rows_px, up_, up_rows_px, nullptr, 0.0, row_noise_px);
  out.up = CheckHead(up_, up_rows_px, down_, down_rows_px, nullptr, 0.0, row_noise_px);
  return out;
}

}  // namespace rovio
