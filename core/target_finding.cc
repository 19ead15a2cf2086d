#include "core/target_finding.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/camera_model.h"
#include "core/error.h"
#include "core/ranging.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double m = values[mid];
  if (values.size() % 2 == 0) m = (m + *std::max_element(values.begin(), values.begin() + mid)) / 2.0;
  return m;
}

// Per column of the blob's box: the lowest row holding component `id` (-1: none).
std::vector<int> LowestRows(const cv::Mat& components, int id, const cv::Rect& box) {
  std::vector<int> lowest(box.width, -1);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* row = components.ptr<int>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (row[x] == id) lowest[x - box.x] = y;
    }
  }
  return lowest;
}

// The floor point (robot frame x, y) seen along `ray` from a camera at `centre`; false above the horizon.
bool FloorPoint(const Eigen::Vector3d& centre, const Eigen::Vector3d& ray, Eigen::Vector2d& point) {
  if (!(ray.z() < 0.0)) return false;
  const double t = -centre.z() / ray.z();
  point = centre.head<2>() + t * ray.head<2>();
  return true;
}

double Azimuth(const Eigen::Vector3d& ray) { return std::atan2(ray.y(), ray.x()); }

// Slides a square of half-side `a` along the ray C + R e so that its near sides
// fit `points`, for the orientation psi: returns the sum of squared distances
// of the points from the square's boundary and sets R.
double FitSquareAlongRay(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& C, const Eigen::Vector2d& e,
                         double a, double psi, double R0, double& R) {
  Eigen::Vector2d normals[4];
  for (int k = 0; k < 4; ++k) normals[k] = Eigen::Vector2d(std::cos(psi + k * kPi / 2), std::sin(psi + k * kPi / 2));
  R = R0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::Vector2d c = C + R * e;
    double num = 0.0, den = 0.0;
    for (const Eigen::Vector2d& p : points) {
      int best = 0;
      double best_out = -1e300;
      for (int k = 0; k < 4; ++k) {
        const double out = normals[k].dot(p - c);
        if (out > best_out) best_out = out, best = k;
      }
      // n . (p - C - R e) = a for the side the point lies on.
      const double ne = normals[best].dot(e);
      num += ne * (normals[best].dot(p - C) - a);
      den += ne * ne;
    }
    if (den < 1e-12) break;
    R = num / den;
  }
  const Eigen::Vector2d c = C + R * e;
  double cost = 0.0;
  for (const Eigen::Vector2d& p : points) {
    double out = -1e300;
    for (int k = 0; k < 4; ++k) out = std::max(out, normals[k].dot(p - c));
    cost += (out - a) * (out - a);
  }
  return cost;
}

// The image with every target pixel (and a 3-pixel rim) replaced by the mean of
// the non-target pixels around it. The edge finder's thresholds are fractions
// of the image's strongest gradient (MATLAB's rule), and a fluorescent tag or an
// orange cone has the strongest gradients in view: left in, they would lift the
// thresholds above a box's base.
cv::Mat WithoutTargets(const cv::Mat& bgr, const cv::Mat& labels) {
  cv::Mat targets;
  cv::dilate(labels != 0, targets, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
  if (cv::countNonZero(targets) == 0) return bgr;
  cv::Mat keep, image, weight, sum;
  cv::Mat(targets == 0).convertTo(keep, CV_32F, 1.0 / 255.0);
  bgr.convertTo(image, CV_32FC3);
  cv::Mat keep3;
  cv::merge(std::vector<cv::Mat>{keep, keep, keep}, keep3);
  constexpr int kFill = 31;  // wide enough to reach across a tag's rim into its surroundings
  cv::blur(image.mul(keep3), sum, {kFill, kFill});
  cv::blur(keep, weight, {kFill, kFill});
  cv::Mat out = bgr.clone();
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* t = targets.ptr<uint8_t>(y);
    const cv::Vec3f* s = sum.ptr<cv::Vec3f>(y);
    const float* w = weight.ptr<float>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (t[x] && w[x] > 1e-3f)
        o[x] = cv::Vec3b(cv::saturate_cast<uint8_t>(s[x][0] / w[x]), cv::saturate_cast<uint8_t>(s[x][1] / w[x]),
                         cv::saturate_cast<uint8_t>(s[x][2] / w[x]));
    }
  }
  return out;
}

// The blob's own pixels, cropped to its box.
cv::Mat BlobMask(const cv::Mat& components, int id, const cv::Rect& box) {
  cv::Mat mask;
  cv::compare(components(box), cv::Scalar(id), mask, cv::CMP_EQ);
  return mask;
}

// A blob whose shape is not its class's: kept with the reason, never located.
void RejectTarget(Target& target, const ShapeVerdict& verdict) {
  Target rejected;
  rejected.blob = std::move(target.blob);
  rejected.accepted = false;
  rejected.rejected_because = verdict.reason;
  rejected.shape = verdict.measures;
  rejected.problem = "rejected: " + verdict.reason;
  target = std::move(rejected);
}

void SetPosition(Target& target, const Eigen::Vector3d& position, const std::string& method) {
  target.located = true;
  target.method = method;
  target.position_m = position;
  target.distance_m = std::hypot(position.x(), position.y());
  target.bearing_deg = RadToDeg(std::atan2(position.y(), position.x()));
}

}  // namespace

TargetFinder::TargetFinder(const RobotParams& params, ColorsSection colors, TargetFindingOptions options)
    : params_(params),
      colors_(std::move(colors)),
      options_(std::move(options)),
      rays_down_(params, Head::kDown),
      rays_up_(params, Head::kUp),
      floor_down_(params, Head::kDown),
      floor_up_(params, Head::kUp) {
  if (colors_.table.empty()) throw InputError("", "colors", "the colour table is empty");
  if (options_.open_px < 1 || options_.close_px < 1) throw InputError("", "open_px", "morphology sizes must be >= 1");
}

TargetFindingResult TargetFinder::Find(const cv::Mat& bgr, Head head, const std::vector<double>* boundary_rows) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("", "image", "expected a non-empty 8-bit BGR image");
  if (boundary_rows && static_cast<int>(boundary_rows->size()) != bgr.cols) {
    throw InputError("", "boundary_rows", "expected one row per image column");
  }
  const ColorTable& table = colors_.table;

  TargetFindingResult result;
  result.geometry = bgr.cols == params_.width && bgr.rows == params_.height;
  const std::string no_geometry = "no position: the image is " + std::to_string(bgr.cols) + "x" +
                                  std::to_string(bgr.rows) + ", the parameter file's camera " +
                                  std::to_string(params_.width) + "x" + std::to_string(params_.height);
  result.labels = table.Classify(bgr);
  result.cleaned = cv::Mat::zeros(bgr.size(), CV_8UC1);
  result.blob_ids = cv::Mat::zeros(bgr.size(), CV_32SC1);
  std::vector<double> own_boundary;
  const std::vector<double>* boundary = boundary_rows;

  // First every class's clean mask, so that a face target can see what stands in front of its base.
  std::vector<cv::Mat> masks(table.class_count() + 1);
  for (int label = 1; label <= table.class_count(); ++label) {
    cv::Mat& mask = masks[label];
    mask = LabelMask(result.labels, label);
    if (options_.open_px > 1) {
      cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                       cv::getStructuringElement(cv::MORPH_RECT, {options_.open_px, options_.open_px}));
    }
    if (options_.close_px > 1) {
      cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                       cv::getStructuringElement(cv::MORPH_RECT, {options_.close_px, options_.close_px}));
    }
    result.cleaned.setTo(label, mask);
  }

  for (int label = 1; label <= table.class_count(); ++label) {
    const std::string& name = table.classes()[label - 1];
    const TargetClassParams& p = colors_.TargetParams(name);
    cv::Mat components, stats, centroids;
    const int count = cv::connectedComponentsWithStats(masks[label], components, stats, centroids, 8, CV_32S);
    std::vector<std::pair<Target, int>> found;  // with its component id
    for (int id = 1; id < count; ++id) {
      const int area = stats.at<int>(id, cv::CC_STAT_AREA);
      if (area < p.min_area_px) continue;
      Target target;
      Blob& blob = target.blob;
      blob.class_name = name;
      blob.label = label;
      blob.area_px = area;
      blob.centroid_px = {centroids.at<double>(id, 0), centroids.at<double>(id, 1)};
      blob.box = {stats.at<int>(id, cv::CC_STAT_LEFT), stats.at<int>(id, cv::CC_STAT_TOP),
                  stats.at<int>(id, cv::CC_STAT_WIDTH), stats.at<int>(id, cv::CC_STAT_HEIGHT)};
      blob.bottom_row_px = blob.box.y + blob.box.height - 1 + 0.5;
      blob.touches_left = blob.box.x == 0;
      blob.touches_top = blob.box.y == 0;
      blob.touches_right = blob.box.x + blob.box.width == bgr.cols;
      blob.touches_bottom = blob.box.y + blob.box.height == bgr.rows;
      const ShapeVerdict verdict = CheckBlobShape(
          BlobMask(components, id, blob.box), p.shape,
          {blob.touches_left, blob.touches_right, blob.touches_top, blob.touches_bottom});
      target.shape = verdict.measures;
      if (!verdict.accepted) {
        RejectTarget(target, verdict);
      } else if (!result.geometry) {
        target.problem = no_geometry;
      } else if (p.kind == TargetKind::kFloor) {
        CheckFloorSize(head, p.shape, target);
        if (target.accepted) LocateFloor(components, id, head, p, target);
      } else {
        if (!boundary) {
          own_boundary = FindEdgeBoundary(WithoutTargets(bgr, result.cleaned), options_.base_edges).row_px;
          boundary = &own_boundary;
        }
        LocateFace(components, id, head, p, *boundary, result.cleaned, target);
        if (target.located && target.method == "face base") {
          ShapeVerdict size{true, "", target.shape};
          const bool cut = blob.touches_left || blob.touches_right || blob.touches_top || blob.touches_bottom;
          CheckFaceSize(target.width_m, target.height_m, cut, p.shape, size);
          target.shape = size.measures;
          if (!size.accepted) RejectTarget(target, size);
        }
      }
      found.emplace_back(std::move(target), id);
    }
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.first.blob.area_px > b.first.blob.area_px; });
    for (auto& [t, id] : found) {
      const int index = static_cast<int>(result.targets.size()) + 1;
      for (int y = t.blob.box.y; y < t.blob.box.y + t.blob.box.height; ++y) {
        const int* c = components.ptr<int>(y);
        int* out = result.blob_ids.ptr<int>(y);
        for (int x = t.blob.box.x; x < t.blob.box.x + t.blob.box.width; ++x) {
          if (c[x] == id) out[x] = index;
        }
      }
      result.targets.push_back(std::move(t));
    }
  }
  result.accepted = cv::Mat::zeros(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const int* id = result.blob_ids.ptr<int>(y);
    uint8_t* out = result.accepted.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (id[x] > 0 && result.targets[id[x] - 1].accepted) out[x] = result.targets[id[x] - 1].blob.label;
    }
  }
  return result;
}

void TargetFinder::CheckFloorSize(Head head, const ShapeRules& rules, Target& target) const {
  const Blob& blob = target.blob;
  if (rules.rule != ShapeRule::kCone || !rules.height_m || blob.touches_bottom) return;  // its base is not in view
  const HeadRays& rays = head == Head::kDown ? rays_down_ : rays_up_;
  const Eigen::Vector3d centre = rays.centre_robot();
  Eigen::Vector2d base;
  ShapeVerdict verdict{true, "", target.shape};
  if (!FloorPoint(centre, rays.RayRobot(blob.centroid_px.x, blob.bottom_row_px), base)) {
    verdict.accepted = false;
    verdict.reason = "its base is at or above the horizon: it cannot stand on the floor";
    RejectTarget(target, verdict);
    return;
  }
  // Where the tip of a cone of the class's height standing there would be in the image.
  const Eigen::Vector3d tip_camera =
      rays.camera_to_robot().inverse() * Eigen::Vector3d(base.x(), base.y(), *rules.height_m);
  if (!(tip_camera.z() > 0.0)) return;
  const double expected_px = blob.bottom_row_px - rays.camera().Project(tip_camera).y();
  // Cut by an edge of the image, the blob may be lower than the cone: only too tall is decided.
  const bool cut = blob.touches_top || blob.touches_left || blob.touches_right;
  CheckConeHeight(blob.box.height, expected_px, cut, rules, verdict);
  target.shape = verdict.measures;
  if (!verdict.accepted) RejectTarget(target, verdict);
}

void TargetFinder::LocateFloor(const cv::Mat& components, int id, Head head, const TargetClassParams& p,
                               Target& target) const {
  const HeadRays& rays = head == Head::kDown ? rays_down_ : rays_up_;
  const FlatFloorRanging& floor = head == Head::kDown ? floor_down_ : floor_up_;
  const Blob& blob = target.blob;
  if (blob.touches_bottom) {
    target.problem = "its base is cut by the image's bottom edge";
    return;
  }
  const std::vector<int> lowest = LowestRows(components, id, blob.box);
  std::vector<cv::Point2d> outline;
  for (int i = 0; i < blob.box.width; ++i) {
    if (lowest[i] >= 0) outline.emplace_back(blob.box.x + i, lowest[i] + 0.5);
  }
  const std::vector<Eigen::Vector3d> outline_rays = rays.RaysRobot(outline);
  const Eigen::Vector3d centre = rays.centre_robot();
  std::vector<Eigen::Vector2d> points;
  std::vector<double> columns;
  for (size_t i = 0; i < outline.size(); ++i) {
    Eigen::Vector2d point;
    if (FloorPoint(centre, outline_rays[i], point)) {
      points.push_back(point);
      columns.push_back(outline[i].x);
    }
  }
  if (points.empty()) {
    target.problem = "its base is at or above the horizon";
    return;
  }

  if (p.footprint == Footprint::kPoint) {
    size_t nearest = 0;
    for (size_t i = 1; i < columns.size(); ++i) {
      if (std::abs(columns[i] - blob.centroid_px.x) < std::abs(columns[nearest] - blob.centroid_px.x)) nearest = i;
    }
    SetPosition(target, Eigen::Vector3d(points[nearest].x(), points[nearest].y(), 0.0), "floor point");
    target.base_px = outline;
    return;
  }
  if (blob.touches_left || blob.touches_right) {
    target.problem = "cut by the image's side, so its axis is not in view";
    return;
  }

  // The axis: midpoints of the rows of the blob's upper part (above the footprint).
  std::vector<cv::Point2d> midpoints;
  const int axis_rows = std::max(1, static_cast<int>(std::lround(0.7 * blob.box.height)));
  for (int y = blob.box.y; y < blob.box.y + axis_rows; ++y) {
    const int* row = components.ptr<int>(y);
    int left = -1, right = -1;
    for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
      if (row[x] != id) continue;
      if (left < 0) left = x;
      right = x;
    }
    if (left >= 0) midpoints.emplace_back((left + right) / 2.0, y);
  }
  std::vector<double> azimuths;
  for (const Eigen::Vector3d& r : rays.RaysRobot(midpoints)) azimuths.push_back(Azimuth(r));
  const double axis = Median(azimuths);
  const Eigen::Vector2d C = centre.head<2>();
  const Eigen::Vector2d e(std::cos(axis), std::sin(axis));
  const Eigen::Vector2d e_perp(-e.y(), e.x());

  double R = kNaN, cost = kNaN;
  if (p.footprint == Footprint::kCircle) {
    const double r = p.footprint_m / 2.0;
    std::vector<double> ranges;
    for (const Eigen::Vector2d& point : points) {
      const double along = e.dot(point - C), across = e_perp.dot(point - C);
      if (std::abs(across) <= r) ranges.push_back(along + std::sqrt(r * r - across * across));
    }
    R = Median(ranges);
    if (std::isfinite(R)) {
      cost = 0.0;
      for (const Eigen::Vector2d& point : points) cost += std::pow((point - (C + R * e)).norm() - r, 2);
    }
  } else {
    const double a = p.footprint_m / 2.0;
    double nearest = 1e300;
    for (const Eigen::Vector2d& point : points) nearest = std::min(nearest, e.dot(point - C));
    const double R0 = nearest + a;
    double best = 1e300;
    const double step = DegToRad(std::max(0.01, options_.square_step_deg));
    for (double psi = 0.0; psi < kPi / 2; psi += step) {
      double r_psi = kNaN;
      const double c = FitSquareAlongRay(points, C, e, a, psi, R0, r_psi);
      if (std::isfinite(c) && c < best) best = c, R = r_psi;
    }
    cost = best;
  }
  if (!std::isfinite(R)) {
    target.problem = "its outline does not fit its footprint";
    return;
  }
  const Eigen::Vector2d c = C + R * e;
  // The fit's residual in pixels (through the floor's metres per row there): more than
  // a pixel or two and the outline is not one footprint (two targets touching, a part hidden).
  const double rms_m = std::sqrt(cost / points.size());
  const size_t middle = points.size() / 2;
  const double m_per_px = std::abs(floor.RangeSlopeMPerPx(outline[middle].x, outline[middle].y));
  if (std::isfinite(m_per_px) && m_per_px > 0.0 && rms_m / m_per_px > options_.max_outline_rms_px) {
    target.problem = "its lower outline does not fit one footprint (two targets touching, or one partly hidden)";
    target.fit_rms_m = rms_m;
    return;
  }
  SetPosition(target, Eigen::Vector3d(c.x(), c.y(), 0.0),
              p.footprint == Footprint::kCircle ? "floor circle" : "floor square");
  target.base_px = outline;
  target.fit_rms_m = rms_m;
}

void TargetFinder::LocateFace(const cv::Mat& components, int id, Head head, const TargetClassParams& p,
                              const std::vector<double>& boundary_rows, const cv::Mat& cleaned, Target& target) const {
  const HeadRays& rays = head == Head::kDown ? rays_down_ : rays_up_;
  const Blob& blob = target.blob;
  const Eigen::Vector3d centre = rays.centre_robot();
  const std::vector<int> lowest = LowestRows(components, id, blob.box);

  // The face's base: the obstacle boundary below the target in its columns.
  std::vector<double> us, vs;
  int columns = 0;
  const int last_row = components.rows - 1;
  if (!blob.touches_bottom) {
    for (int i = options_.face_margin_px; i < blob.box.width - options_.face_margin_px; ++i) {
      if (lowest[i] < 0) continue;
      ++columns;
      const int u = blob.box.x + i;
      const double base = boundary_rows[u];
      // A boundary in the image's last rows is the image's edge, not a base.
      if (!std::isfinite(base) || base <= lowest[i] + 1.0 || base >= last_row - 1.0) continue;
      // Another target between this one and the boundary stands in front of the face: the boundary is its base.
      bool hidden = false;
      const int base_row = std::min(last_row, static_cast<int>(std::ceil(base)));
      for (int y = lowest[i] + 1; y <= base_row && !hidden; ++y) hidden = cleaned.at<uint8_t>(y, u) != 0;
      if (hidden) continue;
      us.push_back(u);
      vs.push_back(base);
    }
  }
  // Drop columns whose base is off the line through the others (another object's base).
  for (int pass = 0; pass < 2 && us.size() >= 2; ++pass) {
    const double n = us.size();
    double su = 0, sv = 0, suu = 0, suv = 0;
    for (size_t i = 0; i < us.size(); ++i) su += us[i], sv += vs[i], suu += us[i] * us[i], suv += us[i] * vs[i];
    const double den = n * suu - su * su;
    const double slope = den > 0 ? (n * suv - su * sv) / den : 0.0, offset = (sv - slope * su) / n;
    std::vector<double> residuals;
    for (size_t i = 0; i < us.size(); ++i) residuals.push_back(std::abs(vs[i] - offset - slope * us[i]));
    const double limit = std::max(options_.max_base_jump_px, 3.0 * Median(residuals));
    std::vector<double> keep_u, keep_v;
    for (size_t i = 0; i < us.size(); ++i) {
      if (residuals[i] <= limit) keep_u.push_back(us[i]), keep_v.push_back(vs[i]);
    }
    us.swap(keep_u);
    vs.swap(keep_v);
  }

  std::vector<cv::Point2d> pixels;
  for (int y = blob.box.y; y < blob.box.y + blob.box.height; ++y) {
    const int* row = components.ptr<int>(y);
    for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
      if (row[x] == id) pixels.emplace_back(x, y);
    }
  }

  const int needed =
      std::max(options_.min_base_columns, static_cast<int>(std::ceil(options_.min_base_fraction * columns)));
  if (static_cast<int>(us.size()) >= needed) {
    std::vector<cv::Point2d> base_pixels;
    for (size_t i = 0; i < us.size(); ++i) base_pixels.emplace_back(us[i], vs[i]);
    std::vector<Eigen::Vector2d> base;
    for (const Eigen::Vector3d& r : rays.RaysRobot(base_pixels)) {
      Eigen::Vector2d point;
      if (FloorPoint(centre, r, point)) base.push_back(point);
    }
    if (static_cast<int>(base.size()) >= needed) {
      // The face's line on the floor: principal direction of the base points.
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& q : base) mean += q;
      mean /= base.size();
      double sxx = 0.0, syy = 0.0, sxy = 0.0;
      for (const Eigen::Vector2d& q : base) {
        sxx += (q.x() - mean.x()) * (q.x() - mean.x());
        syy += (q.y() - mean.y()) * (q.y() - mean.y());
        sxy += (q.x() - mean.x()) * (q.y() - mean.y());
      }
      const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // major axis of the scatter
      const Eigen::Vector2d along(std::cos(angle), std::sin(angle));
      Eigen::Vector2d normal(-along.y(), along.x());
      if (normal.dot(centre.head<2>() - mean) < 0) normal = -normal;  // towards the camera
      double square = 0.0;
      for (const Eigen::Vector2d& q : base) square += std::pow(normal.dot(q - mean), 2);

      const Eigen::Vector3d n3(normal.x(), normal.y(), 0.0);
      const Eigen::Vector3d m3(mean.x(), mean.y(), 0.0);
      const Eigen::Vector3d a3(along.x(), along.y(), 0.0);
      double s_min = 1e300, s_max = -1e300, z_min = 1e300, z_max = -1e300;
      for (const Eigen::Vector3d& r : rays.RaysRobot(pixels)) {
        const double towards = n3.dot(r);
        if (!(towards < 0.0)) continue;  // parallel to the face or away from it
        const Eigen::Vector3d x = centre + (n3.dot(m3 - centre) / towards) * r;
        const double s = a3.dot(x - m3);
        s_min = std::min(s_min, s), s_max = std::max(s_max, s);
        z_min = std::min(z_min, x.z()), z_max = std::max(z_max, x.z());
      }
      if (s_max >= s_min) {
        const Eigen::Vector3d position = m3 + 0.5 * (s_min + s_max) * a3 + Eigen::Vector3d(0, 0, 0.5 * (z_min + z_max));
        SetPosition(target, position, "face base");
        target.base_px = base_pixels;
        target.fit_rms_m = std::sqrt(square / base.size());
        // Pixel centres span one pixel less than the target.
        const double pixel_m = (position - centre).norm() / params_.camera.fx;
        target.width_m = s_max - s_min + pixel_m;
        target.height_m = z_max - z_min + pixel_m;
        return;
      }
    }
  }

  if (p.center_height_m) {
    const Eigen::Vector3d r = rays.RayRobot(blob.centroid_px.x, blob.centroid_px.y);
    const double dz = *p.center_height_m - centre.z();
    if (std::abs(r.z()) > 1e-12 && dz / r.z() > 0.0) {
      SetPosition(target, centre + (dz / r.z()) * r, "face height");
      return;
    }
    target.problem = "its centre ray does not reach the class's center_height_m";
    return;
  }
  target.problem = blob.touches_bottom ? "cut by the image's bottom edge, so the base of its face is not in view"
                                       : "the base of its face is not in view (no clear obstacle boundary below it)";
}

TargetFindingResult FindTargets(const cv::Mat& bgr, Head head, const ColorsSection& colors, const RobotParams& params,
                                const TargetFindingOptions& options, const std::vector<double>* boundary_rows) {
  return TargetFinder(params, colors, options).Find(bgr, head, boundary_rows);
}

Json TargetToJson(const Target& t) {
  const Blob& b = t.blob;
  Json json = {
      {"class", b.class_name},
      {"accepted", t.accepted},
      {"rejected_because", t.accepted ? Json(nullptr) : Json(t.rejected_because)},
      {"located", t.located},
      {"method", t.located ? Json(t.method) : Json(nullptr)},
      {"problem", t.located ? Json(nullptr) : Json(t.problem)},
      {"position_m", t.located ? Json::array({t.position_m.x(), t.position_m.y(), t.position_m.z()}) : Json(nullptr)},
      {"distance_m", NumberOrNull(t.distance_m)},
      {"bearing_deg", NumberOrNull(t.bearing_deg)},
      {"fit_rms_m", NumberOrNull(t.fit_rms_m)},
      {"width_m", NumberOrNull(t.width_m)},
      {"height_m", NumberOrNull(t.height_m)},
      {"blob",
       {{"area_px", b.area_px},
        {"centroid_px", {b.centroid_px.x, b.centroid_px.y}},
        {"box_px", {b.box.x, b.box.y, b.box.width, b.box.height}},
        {"bottom_row_px", b.bottom_row_px},
        {"touches_border", b.touches_left || b.touches_right || b.touches_top || b.touches_bottom}}},
      {"shape", t.shape}};
  return json;
}

}  // namespace rovio
