#include "datasets/renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "datasets/texture.h"

namespace rovio {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;
constexpr int kAzimuthBins = 720;
constexpr int kFloor = -1;  // shape index of the floor
constexpr int kNothing = -2;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Approximately standard normal from one 64-bit hash: the sum of four 16-bit
// uniforms (Irwin-Hall), rescaled to unit variance. Cheap and deterministic.
float HashGaussian(uint64_t key) {
  const uint64_t h = SplitMix64(key);
  const float sum = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) +
                                       ((h >> 48) & 0xFFFF));
  return (sum / 65535.0f - 2.0f) * 1.7320508f;  // var of the sum of 4 U(0,1) is 1/3
}

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d dir;  // unit
};

}  // namespace

// Per-shape constants of the intersection tests, computed once per renderer.
struct ShapeGeometry {
  double cos_yaw = 1.0, sin_yaw = 0.0;  // box
  double slope = 0.0, radius_at_0 = 0.0;  // conic: r(z) = radius_at_0 + slope * z
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // panel
};

namespace {

ShapeGeometry GeometryOf(const Shape& s) {
  ShapeGeometry g;
  g.cos_yaw = std::cos(s.yaw_rad);
  g.sin_yaw = std::sin(s.yaw_rad);
  if (s.kind == ShapeKind::kConic) {
    g.slope = (s.radius_top - s.radius_bottom) / (s.z1 - s.z0);
    g.radius_at_0 = s.radius_bottom - g.slope * s.z0;
  }
  if (s.kind == ShapeKind::kPanel) g.normal = s.axis_u.cross(s.axis_v);
  return g;
}

struct Hit {
  double t = kInf;
  int shape = kNothing;
  int face = 0;  // box: 0..3 sides (+x,-x,+y,-y), 4 top, 5 bottom; conic: 0 side, 4 top, 5 bottom
};

// Ray/box in the box's own frame (slab test).
bool IntersectBox(const Shape& s, const ShapeGeometry& g, const Ray& ray, double t_max, Hit& hit) {
  const double c = g.cos_yaw, sn = g.sin_yaw;
  const double ox = ray.origin.x() - s.center.x(), oy = ray.origin.y() - s.center.y();
  const double lo[3] = {-s.half_size.x(), -s.half_size.y(), s.z0};
  const double hi[3] = {s.half_size.x(), s.half_size.y(), s.z1};
  const double o[3] = {c * ox + sn * oy, -sn * ox + c * oy, ray.origin.z()};
  const double d[3] = {c * ray.dir.x() + sn * ray.dir.y(), -sn * ray.dir.x() + c * ray.dir.y(), ray.dir.z()};
  double t_enter = -kInf, t_exit = kInf;
  int enter_axis = 0;
  bool enter_negative = false;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
    bool negative = true;  // entering through the low face
    if (t0 > t1) {
      std::swap(t0, t1);
      negative = false;
    }
    if (t0 > t_enter) {
      t_enter = t0;
      enter_axis = a;
      enter_negative = negative;
    }
    t_exit = std::min(t_exit, t1);
    if (t_enter > t_exit) return false;
  }
  if (t_enter <= kEps || t_enter >= t_max) return false;
  hit.t = t_enter;
  hit.face = enter_axis == 0 ? (enter_negative ? 1 : 0)
             : enter_axis == 1 ? (enter_negative ? 3 : 2)
                               : (enter_negative ? 5 : 4);
  return true;
}

// Ray/vertical truncated cone (a cylinder when both radii agree), with caps.
bool IntersectConic(const Shape& s, const ShapeGeometry& g, const Ray& ray, double t_max, Hit& hit) {
  const double ox = ray.origin.x() - s.center.x(), oy = ray.origin.y() - s.center.y();
  const double oz = ray.origin.z();
  const double dx = ray.dir.x(), dy = ray.dir.y(), dz = ray.dir.z();
  const double k = g.slope;
  const double a0 = g.radius_at_0;  // r(z) = a0 + k z
  const double rz = a0 + k * oz;
  const double A = dx * dx + dy * dy - k * k * dz * dz;
  const double B = 2.0 * (ox * dx + oy * dy - k * dz * rz);
  const double C = ox * ox + oy * oy - rz * rz;
  bool found = false;
  if (std::abs(A) > 1e-15) {
    const double disc = B * B - 4.0 * A * C;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      // Numerically stable pair of roots.
      const double q = -0.5 * (B + std::copysign(root, B));
      double t0 = q / A, t1 = std::abs(q) > 0.0 ? C / q : t0;
      if (t0 > t1) std::swap(t0, t1);
      for (double t : {t0, t1}) {
        if (t <= kEps || t >= t_max) continue;
        const double z = oz + t * dz;
        if (z < s.z0 || z > s.z1 || a0 + k * z < 0.0) continue;
        hit.t = t;
        hit.face = 0;
        t_max = t;
        found = true;
        break;
      }
    }
  }
  const auto cap = [&](double z, double r, int face) {
    if (!s.capped || r <= 0.0 || std::abs(dz) < 1e-15) return;
    const double t = (z - oz) / dz;
    if (t <= kEps || t >= t_max) return;
    const double px = ox + t * dx, py = oy + t * dy;
    if (px * px + py * py > r * r) return;
    hit.t = t;
    hit.face = face;
    t_max = t;
    found = true;
  };
  cap(s.z1, s.radius_top, 4);
  if (s.z0 > 0.0) cap(s.z0, s.radius_bottom, 5);
  return found;
}

bool IntersectPanel(const Shape& s, const ShapeGeometry& g, const Ray& ray, double t_max, Hit& hit) {
  const Eigen::Vector3d& normal = g.normal;
  const double denom = normal.dot(ray.dir);
  if (std::abs(denom) < 1e-12) return false;
  const double t = normal.dot(s.origin - ray.origin) / denom;
  if (t <= kEps || t >= t_max) return false;
  const Eigen::Vector3d p = ray.origin + t * ray.dir - s.origin;
  const double u = p.dot(s.axis_u), v = p.dot(s.axis_v);
  if (u < 0.0 || u > s.width_m || v < 0.0 || v > s.height_m) return false;
  hit.t = t;
  hit.face = 0;
  return true;
}

bool IntersectShape(const Shape& s, const ShapeGeometry& g, const Ray& ray, double t_max, Hit& hit) {
  switch (s.kind) {
    case ShapeKind::kBox: return IntersectBox(s, g, ray, t_max, hit);
    case ShapeKind::kConic: return IntersectConic(s, g, ray, t_max, hit);
    case ShapeKind::kPanel: return IntersectPanel(s, g, ray, t_max, hit);
  }
  return false;
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

bool InsideConvex(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool positive = false, negative = false;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const double cross = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    positive |= cross > 0;
    negative |= cross < 0;
  }
  return !(positive && negative);
}

}  // namespace

// Rays of one camera and head in the robot frame: supersamples for the image
// and pixel centres for the column truth.
struct Renderer::RayMap {
  int width = 0, height = 0, supersample = 1;
  Eigen::Vector3d camera_robot;            // camera centre in the robot frame
  Eigen::Matrix3d camera_to_robot;
  std::vector<Eigen::Vector3f> samples;    // unit directions, robot frame, row-major supersamples
  std::vector<float> sample_azimuth;       // atan2(y, x) of each sample direction
  std::vector<float> sample_horizontal;    // |(x, y)| of each sample direction
  std::vector<Eigen::Vector3d> centres;    // unit directions through pixel centres (u, v)
  CameraModel camera{CameraIntrinsics{}, 1, 1};
};

// Per-frame acceleration: shapes binned by the azimuth interval they cover as
// seen from the camera, each bin sorted by the nearest possible distance.
struct Renderer::FrameContext {
  const std::vector<ShapeGeometry>* geometry = nullptr;
  Eigen::Vector3d camera_world;
  Eigen::Matrix3d robot_to_world;
  double yaw = 0.0;
  std::vector<int> bin_start;       // kAzimuthBins + 1 offsets into bin_shapes
  std::vector<int> bin_shapes;
  std::vector<double> bin_nearest;  // horizontal distance to the shape's bounding circle
};

namespace {

using FrameContext = Renderer::FrameContext;

// Bins each shape over the exact azimuth interval its footprint covers as seen
// from the camera, keyed by the true horizontal distance to the footprint.
void BuildBins(const std::vector<std::vector<Eigen::Vector2d>>& footprints, FrameContext& ctx) {
  std::vector<std::vector<std::pair<double, int>>> bins(kAzimuthBins);
  const Eigen::Vector2d c = ctx.camera_world.head<2>();
  const double scale = kAzimuthBins / (2.0 * kPi);
  for (size_t i = 0; i < footprints.size(); ++i) {
    const std::vector<Eigen::Vector2d>& polygon = footprints[i];
    if (InsideConvex(c, polygon)) {  // camera above or inside the footprint: every direction
      for (auto& bin : bins) bin.emplace_back(0.0, static_cast<int>(i));
      continue;
    }
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : polygon) centroid += p;
    centroid /= static_cast<double>(polygon.size());
    const double mid = std::atan2(centroid.y() - c.y(), centroid.x() - c.x());
    double lo = 0.0, hi = 0.0, nearest = kInf;
    for (size_t k = 0; k < polygon.size(); ++k) {
      const double angle = std::remainder(std::atan2(polygon[k].y() - c.y(), polygon[k].x() - c.x()) - mid, 2.0 * kPi);
      lo = std::min(lo, angle);
      hi = std::max(hi, angle);
      nearest = std::min(nearest, PointSegmentDistance(c, polygon[k], polygon[(k + 1) % polygon.size()]));
    }
    const int first = static_cast<int>(std::floor((mid + lo + kPi) * scale));
    const int last = static_cast<int>(std::floor((mid + hi + kPi) * scale));
    for (int b = first; b <= last; ++b) {
      bins[((b % kAzimuthBins) + kAzimuthBins) % kAzimuthBins].emplace_back(nearest * (1.0 - 1e-9), static_cast<int>(i));
    }
  }
  ctx.bin_start.assign(kAzimuthBins + 1, 0);
  ctx.bin_shapes.clear();
  ctx.bin_nearest.clear();
  for (int b = 0; b < kAzimuthBins; ++b) {
    std::sort(bins[b].begin(), bins[b].end());
    ctx.bin_start[b] = static_cast<int>(ctx.bin_shapes.size());
    for (const auto& [nearest, shape] : bins[b]) {
      ctx.bin_shapes.push_back(shape);
      ctx.bin_nearest.push_back(nearest);
    }
  }
  ctx.bin_start[kAzimuthBins] = static_cast<int>(ctx.bin_shapes.size());
}

// Nearest surface along a ray from the camera; `azimuth` and `horizontal` are
// the world azimuth and horizontal length of the unit direction.
Hit Trace(const Scene& scene, const FrameContext& ctx, const Ray& ray, double azimuth, double horizontal) {
  Hit best;
  if (ray.dir.z() < -1e-12) {
    best.t = -ray.origin.z() / ray.dir.z();
    best.shape = kFloor;
  }
  int bin = static_cast<int>(std::floor((azimuth + kPi) * (kAzimuthBins / (2.0 * kPi))));
  bin = ((bin % kAzimuthBins) + kAzimuthBins) % kAzimuthBins;
  const double inv_horizontal = horizontal > 1e-12 ? 1.0 / horizontal : kInf;
  for (int i = ctx.bin_start[bin]; i < ctx.bin_start[bin + 1]; ++i) {
    if (ctx.bin_nearest[i] * inv_horizontal >= best.t) break;  // sorted: nothing nearer follows
    Hit hit;
    const int shape = ctx.bin_shapes[i];
    if (IntersectShape(scene.shapes[shape], (*ctx.geometry)[shape], ray, best.t, hit)) {
      best = hit;
      best.shape = shape;
    }
  }
  return best;
}

struct Surface {
  cv::Vec3f albedo;
  float emissive = 0.0f;
  float light = 1.0f;  // shading factor
  int material = 0;
};

double Wrap01(double x) { return x - std::floor(x); }

}  // namespace

namespace {

// The materials the floor, the shapes and their tags use.
std::vector<bool> UsedMaterials(const Scene& scene) {
  std::vector<bool> used(scene.materials.size(), false);
  used[scene.floor_material] = true;
  for (const FloorPatch& patch : scene.floor_patches) {
    used[patch.material] = true;
    if (patch.border_material >= 0) used[patch.border_material] = true;
  }
  for (const Shape& shape : scene.shapes) {
    used[shape.material] = true;
    for (const Decal& decal : shape.decals) used[decal.material] = true;
  }
  return used;
}

bool MissesTextures(const Scene& scene) {
  const std::vector<bool> used = UsedMaterials(scene);
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    if (used[i] && !m.map && m.texture != "plain" && !m.is_chessboard) return true;
  }
  return false;
}

}  // namespace

void PrepareSceneTextures(Scene& scene, uint64_t seed) {
  // Only the materials the scene uses: the built-in library merged into every
  // scene would otherwise cost most of a small scene's set-up.
  const std::vector<bool> used = UsedMaterials(scene);
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    Material& m = scene.materials[i];
    if (used[i] && !m.map) m.map = Texture::Generate(m, SplitMix64(seed ^ std::hash<std::string>{}(m.name)));
  }
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const uint64_t h = SplitMix64(seed * 1315423911ull + i);
    scene.shapes[i].texture_offset = {Wrap01(static_cast<double>(h & 0xFFFFFF) / 0xFFFFFF) * 10.0,
                                      Wrap01(static_cast<double>((h >> 24) & 0xFFFFFF) / 0xFFFFFF) * 10.0};
  }
  for (size_t i = 0; i < scene.floor_patches.size(); ++i) {
    const uint64_t h = SplitMix64(~seed * 2654435761ull + i);  // a stream apart from the shapes'
    scene.floor_patches[i].texture_offset = {Wrap01(static_cast<double>(h & 0xFFFFFF) / 0xFFFFFF) * 10.0,
                                             Wrap01(static_cast<double>((h >> 24) & 0xFFFFFF) / 0xFFFFFF) * 10.0};
  }
}

Renderer::Renderer(Scene scene) : scene_(std::move(scene)) {
  if (MissesTextures(scene_)) PrepareSceneTextures(scene_, 0);
  for (const Shape& s : scene_.shapes) {
    footprints_.push_back(ShapeFootprint(s));  // convex; contains the shape
    geometry_.push_back(GeometryOf(s));
  }

  // Floor shading: soft contact shadows around everything standing on the floor
  // and a blurred shadow under raised parts (a desk top, a chair seat).
  const double margin = 0.5;
  floor_origin_ = scene_.bounds_min - Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d extent = scene_.bounds_max - scene_.bounds_min + Eigen::Vector2d::Constant(2 * margin);
  // 1 cm cells resolve a contact shadow; very large worlds get coarser ones.
  floor_cell_m_ = std::max(0.01, std::max(extent.x(), extent.y()) / 1500.0);
  const int cols = std::max(8, static_cast<int>(std::ceil(extent.x() / floor_cell_m_)));
  const int rows = std::max(8, static_cast<int>(std::ceil(extent.y() / floor_cell_m_)));
  cv::Mat1b free_floor(rows, cols, uchar(255));
  cv::Mat1f under(rows, cols, 0.0f);
  const SceneLighting& light = scene_.lighting;
  for (const Shape& s : scene_.shapes) {
    std::vector<cv::Point> polygon;
    for (const Eigen::Vector2d& p : ShapeFootprint(s)) {
      const Eigen::Vector2d q = (p - floor_origin_) / floor_cell_m_;
      polygon.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    }
    if (s.kind == ShapeKind::kPanel) continue;  // thin: casts no floor shadow
    const double bottom = s.z0;
    if (bottom < 0.02) {
      cv::fillConvexPoly(free_floor, polygon, cv::Scalar(0));
    } else if (bottom < 1.5) {
      cv::Mat1f one(rows, cols, 0.0f);
      cv::fillConvexPoly(one, polygon, cv::Scalar(1.0));
      const double sigma = std::max(1.0, 0.25 * bottom / floor_cell_m_);
      cv::GaussianBlur(one, one, cv::Size(0, 0), sigma);
      under = cv::max(under, one);
    }
  }
  cv::Mat1f distance;
  cv::distanceTransform(free_floor, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  floor_shading_.create(rows, cols);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const double d = distance(y, x) * floor_cell_m_;
      floor_shading_(y, x) = static_cast<float>((1.0 - light.contact_shadow * std::exp(-d / light.contact_radius_m)) *
                                                (1.0 - light.under_shadow * under(y, x)));
    }
  }
}

Renderer::~Renderer() = default;

std::shared_ptr<const Renderer::RayMap> Renderer::Rays(const RobotParams& params, Head head,
                                                       int supersample) {
  static std::mutex cache_mutex;
  static std::map<std::string, std::shared_ptr<const RayMap>> cache;
  std::ostringstream key;
  key.precision(17);
  const CameraIntrinsics& k = params.camera;
  const HeadPose& h = params.head(head);
  key << params.width << ' ' << params.height << ' ' << k.fx << ' ' << k.fy << ' ' << k.cx << ' ' << k.cy;
  for (double d : k.distortion) key << ' ' << d;
  key << ' ' << h.height_m << ' ' << h.pitch_deg << ' ' << h.forward_m << ' ' << h.lateral_m << ' '
      << h.yaw_deg << ' ' << h.roll_deg << ' ' << supersample;
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    auto it = cache.find(key.str());
    if (it != cache.end()) return it->second;
  }
  auto map = std::make_shared<RayMap>();
  map->width = params.width;
  map->height = params.height;
  map->supersample = supersample;
  map->camera = CameraModel(params.camera, params.width, params.height);
  const Eigen::Isometry3d T = CameraToRobot(h);
  map->camera_robot = T.translation();
  map->camera_to_robot = T.linear();

  const int sw = params.width * supersample, sh = params.height * supersample;
  std::vector<cv::Point2d> pixels;
  pixels.reserve(static_cast<size_t>(sw) * sh);
  for (int y = 0; y < sh; ++y) {
    for (int x = 0; x < sw; ++x) {
      // Pixel (u, v) covers [u - 0.5, u + 0.5]; samples at the centres of its sub-cells.
      pixels.emplace_back((x + 0.5) / supersample - 0.5, (y + 0.5) / supersample - 0.5);
    }
  }
  const std::vector<cv::Point2d> normalized = map->camera.UndistortMany(pixels);
  map->samples.resize(normalized.size());
  map->sample_azimuth.resize(normalized.size());
  map->sample_horizontal.resize(normalized.size());
  for (size_t i = 0; i < normalized.size(); ++i) {
    const Eigen::Vector3d d = (map->camera_to_robot * Eigen::Vector3d(normalized[i].x, normalized[i].y, 1.0)).normalized();
    map->samples[i] = d.cast<float>();
    map->sample_azimuth[i] = static_cast<float>(std::atan2(d.y(), d.x()));
    map->sample_horizontal[i] = static_cast<float>(d.head<2>().norm());
  }
  pixels.clear();
  for (int v = 0; v < params.height; ++v) {
    for (int u = 0; u < params.width; ++u) pixels.emplace_back(u, v);
  }
  const std::vector<cv::Point2d> centres = map->camera.UndistortMany(pixels);
  map->centres.resize(centres.size());
  for (size_t i = 0; i < centres.size(); ++i) {
    map->centres[i] = (map->camera_to_robot * Eigen::Vector3d(centres[i].x, centres[i].y, 1.0)).normalized();
  }
  std::lock_guard<std::mutex> lock(cache_mutex);
  if (cache.size() >= 8) cache.clear();  // bounded: each map holds tens of MB
  return cache.emplace(key.str(), map).first->second;
}

namespace {

// The material of the floor at a point and its texture coordinates there: a
// rug's (in the rug's own frame, so its texture turns with it) or the floor's.
// A rug is part of the floor: it changes only how the floor looks, never what a
// ray hits, so the column truth and the shading treat it as floor.
struct FloorSpot {
  int material = 0;
  Eigen::Vector2d st = Eigen::Vector2d::Zero();
};

FloorSpot FloorMaterialAt(const Scene& scene, const Eigen::Vector2d& p) {
  // The last rug listed lies on top where rugs overlap.
  for (auto it = scene.floor_patches.rbegin(); it != scene.floor_patches.rend(); ++it) {
    const FloorPatch& rug = *it;
    const Eigen::Vector2d local = Eigen::Rotation2Dd(-rug.yaw_rad) * (p - rug.center);
    const Eigen::Vector2d margin = rug.half_size - local.cwiseAbs();
    if (margin.minCoeff() < 0.0) continue;
    const bool border = rug.border_material >= 0 && margin.minCoeff() < rug.border_m;
    return {border ? rug.border_material : rug.material, local + rug.texture_offset};
  }
  return {scene.floor_material, p};
}

// What the camera sees at a hit: albedo, emission and the light it receives.
Surface Shade(const Scene& scene, const std::vector<ShapeGeometry>& geometry, const cv::Mat1f& floor_shading, const Eigen::Vector2d& floor_origin,
              double floor_cell, const FrameLight& light, const Ray& ray, const Hit& hit,
              double footprint_per_m) {
  Surface out;
  const Eigen::Vector3d p = ray.origin + hit.t * ray.dir;
  const float footprint = static_cast<float>(hit.t * footprint_per_m);
  const SceneLighting& lighting = scene.lighting;
  const double ambient = lighting.ambient, diffuse = lighting.diffuse;
  if (hit.shape == kNothing) {
    out.albedo = cv::Vec3f(0.2f, 0.2f, 0.22f);
    out.light = 1.0f;
    out.material = -1;
    return out;
  }
  if (hit.shape == kFloor) {
    // The floor's footprint stretches along the ray at grazing angles.
    const float grazing = static_cast<float>(std::max(0.02, std::abs(ray.dir.z())));
    const FloorSpot spot = FloorMaterialAt(scene, p.head<2>());
    const Material& m = scene.materials[spot.material];
    out.material = spot.material;
    out.albedo = m.map ? m.map->Sample(static_cast<float>(spot.st.x()), static_cast<float>(spot.st.y()),
                                       footprint / std::sqrt(grazing))
                       : m.colors[0];
    out.emissive = static_cast<float>(m.emissive);
    // Bilinear look-up of the shading map.
    const double gx = (p.x() - floor_origin.x()) / floor_cell - 0.5, gy = (p.y() - floor_origin.y()) / floor_cell - 0.5;
    float shade = 1.0f;
    if (gx >= 0 && gy >= 0 && gx < floor_shading.cols - 1 && gy < floor_shading.rows - 1) {
      const int x0 = static_cast<int>(gx), y0 = static_cast<int>(gy);
      const float ax = static_cast<float>(gx - x0), ay = static_cast<float>(gy - y0);
      const float* r0 = floor_shading.ptr<float>(y0);
      const float* r1 = floor_shading.ptr<float>(y0 + 1);
      shade = (r0[x0] * (1 - ax) + r0[x0 + 1] * ax) * (1 - ay) + (r1[x0] * (1 - ax) + r1[x0 + 1] * ax) * ay;
    }
    out.light = static_cast<float>((ambient + diffuse * std::max(0.0, -light.direction.z())) * shade);
    return out;
  }

  const Shape& s = scene.shapes[hit.shape];
  int material = s.material;
  Eigen::Vector3d normal;
  double u = 0.0, v = 0.0;
  switch (s.kind) {
    case ShapeKind::kBox: {
      const ShapeGeometry& g = geometry[hit.shape];
      Eigen::Matrix2d R;
      R << g.cos_yaw, -g.sin_yaw, g.sin_yaw, g.cos_yaw;
      const Eigen::Vector2d local = R.transpose() * (p.head<2>() - s.center);
      if (hit.face < 4) {
        const Eigen::Vector2d n_local = hit.face == 0 ? Eigen::Vector2d(1, 0)
                                        : hit.face == 1 ? Eigen::Vector2d(-1, 0)
                                        : hit.face == 2 ? Eigen::Vector2d(0, 1)
                                                        : Eigen::Vector2d(0, -1);
        const Eigen::Vector2d right(-n_local.y(), n_local.x());  // to a viewer's right, facing the face
        const double along = local.dot(right);
        normal << R * n_local, 0.0;
        u = along;
        v = p.z();
        for (const Decal& d : s.decals) {
          if (d.face == hit.face && std::abs(along - d.u_m) <= d.width_m / 2 && std::abs(p.z() - d.z_m) <= d.height_m / 2) {
            material = d.material;
          }
        }
      } else {
        normal = Eigen::Vector3d(0, 0, hit.face == 4 ? 1.0 : -1.0);
        u = local.x();
        v = local.y();
      }
      break;
    }
    case ShapeKind::kConic: {
      const double dx = p.x() - s.center.x(), dy = p.y() - s.center.y();
      if (hit.face == 0) {
        const double k = (s.radius_top - s.radius_bottom) / (s.z1 - s.z0);
        const double r = s.radius_bottom + k * (p.z() - s.z0);
        normal = Eigen::Vector3d(dx, dy, -k * r).normalized();
        u = std::atan2(dy, dx) * std::max(s.radius_bottom, s.radius_top);
        v = p.z();
      } else {
        normal = Eigen::Vector3d(0, 0, hit.face == 4 ? 1.0 : -1.0);
        u = dx;
        v = dy;
      }
      break;
    }
    case ShapeKind::kPanel: {
      normal = s.axis_u.cross(s.axis_v);
      if (normal.dot(ray.dir) > 0) normal = -normal;
      const Eigen::Vector3d q = p - s.origin;
      u = q.dot(s.axis_u);
      v = q.dot(s.axis_v);
      break;
    }
  }
  const Material& m = scene.materials[material];
  out.material = material;
  const bool vertical = std::abs(normal.z()) < 0.5;
  if (m.is_chessboard && s.board_cols > 0) {
    // (cols + 1) x (rows + 1) squares centred on the panel, white margin around.
    const double mx = (s.width_m - (s.board_cols + 1) * s.square_m) / 2;
    const double my = (s.height_m - (s.board_rows + 1) * s.square_m) / 2;
    const double i = std::floor((u - mx) / s.square_m), j = std::floor((v - my) / s.square_m);
    const bool inside = i >= 0 && j >= 0 && i <= s.board_cols && j <= s.board_rows;
    const bool dark = inside && (static_cast<long>(i + j) % 2 == 0);
    out.albedo = m.colors[dark && m.colors.size() > 1 ? 1 : 0];
  } else if (m.map) {
    // Vertical faces keep t = height, so a wall's baseboard stays at the floor.
    const double v_offset = vertical ? 0.0 : s.texture_offset.y();
    out.albedo = m.map->Sample(static_cast<float>(u + s.texture_offset.x()), static_cast<float>(v + v_offset), footprint);
  } else {
    out.albedo = m.colors[0];
  }
  out.emissive = static_cast<float>(m.emissive);
  double shade = ambient + diffuse * std::max(0.0, -normal.dot(light.direction));
  // Ambient occlusion where a standing obstacle meets the floor.
  if (s.kind != ShapeKind::kPanel && s.z0 < 0.02 && vertical) {
    shade *= 1.0 - 0.35 * lighting.contact_shadow * std::exp(-p.z() / lighting.contact_radius_m);
  }
  out.light = static_cast<float>(shade);
  return out;
}

void ComputeColumnTruth(const Scene& scene, const FrameContext& ctx, const Renderer::RayMap& rays,
                        const Eigen::Matrix3d& robot_to_world, ColumnTruth& truth) {
  const int w = rays.width, h = rays.height;
  truth.row_px.assign(w, std::numeric_limits<double>::quiet_NaN());
  truth.range_m.assign(w, std::numeric_limits<double>::quiet_NaN());
  truth.bearing_deg.assign(w, std::numeric_limits<double>::quiet_NaN());
  truth.label.assign(w, "");
  const auto trace_robot_dir = [&](const Eigen::Vector3d& dir_robot) {
    const Eigen::Vector3d dir = robot_to_world * dir_robot;
    return std::make_pair(Trace(scene, ctx, {ctx.camera_world, dir}, std::atan2(dir.y(), dir.x()),
                                dir.head<2>().norm()),
                          dir);
  };
  // Walk up each column from the bottom row, two rows at a time, to the first
  // pixel centre that does not see floor. (Only something under two pixels tall
  // with floor visible above it could slip between; no scene object is so flat.)
  // A rug is floor here too: it is no shape, so rays through it hit the floor.
  const auto sees_floor = [&](int u, int v) {
    return trace_robot_dir(rays.centres[static_cast<size_t>(v) * w + u]).first.shape == kFloor;
  };
  std::vector<int> columns;
  std::vector<double> floor_row, other_row;
  for (int u = 0; u < w; ++u) {
    for (int v = h - 1; v >= 0; v -= 2) {
      if (sees_floor(u, v)) continue;
      const int other = v + 1 <= h - 1 && !sees_floor(u, v + 1) ? v + 1 : v;  // v + 2 saw floor
      if (other < h - 1) {
        columns.push_back(u);
        floor_row.push_back(other + 1);
        other_row.push_back(other);
      }
      break;
    }
  }
  // Bisect between the two rows, with the ray interpolated between the two pixel
  // centres' rays (the lens bends a ray by well under 1e-4 px across one pixel).
  for (size_t i = 0; i < columns.size(); ++i) {
    const int u = columns[i], v = static_cast<int>(other_row[i]);
    const Eigen::Vector3d& top = rays.centres[static_cast<size_t>(v) * w + u];
    const Eigen::Vector3d& bottom = rays.centres[static_cast<size_t>(v + 1) * w + u];
    double lo = 0.0, hi = 1.0;  // fraction from `top` (not floor) to `bottom` (floor)
    for (int iteration = 0; iteration < 24; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      const bool floor = trace_robot_dir(((1.0 - mid) * top + mid * bottom).normalized()).first.shape == kFloor;
      (floor ? hi : lo) = mid;
    }
    floor_row[i] = v + hi;
    other_row[i] = v + lo;
  }
  std::vector<cv::Point2d> probes(columns.size());
  for (size_t i = 0; i < columns.size(); ++i) probes[i] = {double(columns[i]), floor_row[i]};
  const std::vector<cv::Point2d> normalized = rays.camera.UndistortMany(probes);
  const Eigen::Matrix3d world_to_robot = robot_to_world.transpose();
  for (size_t i = 0; i < columns.size(); ++i) {
    const int u = columns[i];
    const Eigen::Vector3d dir_robot = (rays.camera_to_robot * Eigen::Vector3d(normalized[i].x, normalized[i].y, 1.0)).normalized();
    // The floor point itself (not whatever the ray hits: at an object's side
    // edge the exact ray may graze the object).
    const Eigen::Vector3d dir = robot_to_world * dir_robot;
    if (dir.z() >= 0.0) continue;
    const Eigen::Vector3d floor_point = ctx.camera_world + (-ctx.camera_world.z() / dir.z()) * dir;
    const Eigen::Vector3d offset_robot = world_to_robot * (floor_point - ctx.camera_world);
    truth.row_px[u] = 0.5 * (floor_row[i] + other_row[i]);
    truth.range_m[u] = offset_robot.head<2>().norm();
    truth.bearing_deg[u] = RadToDeg(std::atan2(offset_robot.y(), offset_robot.x()));
    // What ends the floor: the surface seen through the pixel centre just above.
    const Hit above = trace_robot_dir(rays.centres[static_cast<size_t>(std::floor(other_row[i])) * w + u]).first;
    truth.label[u] = above.shape >= 0 ? scene.objects[scene.shapes[above.shape].object].label : "none";
  }
}

}  // namespace

RenderedFrame Renderer::Render(const RobotParams& params, Head head, const Pose2D& robot_pose,
                               const FrameLight& light, const RenderOptions& options,
                               uint64_t noise_seed) const {
  const int ss = std::max(1, options.supersample);
  const std::shared_ptr<const RayMap> rays = Rays(params, head, ss);
  const Eigen::Isometry3d robot_to_world = RobotToWorld(robot_pose);

  FrameContext ctx;
  ctx.geometry = &geometry_;
  ctx.robot_to_world = robot_to_world.linear();
  ctx.camera_world = robot_to_world * rays->camera_robot;
  ctx.yaw = robot_pose.yaw_rad;
  BuildBins(footprints_, ctx);

  const int w = params.width, h = params.height, sw = w * ss;
  const double footprint_per_m = 1.0 / (std::max(params.camera.fx, params.camera.fy) * ss);
  cv::Mat3f linear(h, w, cv::Vec3f(0, 0, 0));
  std::vector<std::string> classes;
  for (const Material& m : scene_.materials) {
    if (!m.mask_class.empty() && std::find(classes.begin(), classes.end(), m.mask_class) == classes.end()) {
      classes.push_back(m.mask_class);
    }
  }
  std::vector<cv::Mat1b> coverage;
  if (options.masks) {
    for (size_t c = 0; c < classes.size(); ++c) coverage.emplace_back(h, w, uchar(0));
  }
  std::vector<int> class_of_material(scene_.materials.size(), -1);
  for (size_t i = 0; i < scene_.materials.size(); ++i) {
    const auto it = std::find(classes.begin(), classes.end(), scene_.materials[i].mask_class);
    if (it != classes.end()) class_of_material[i] = static_cast<int>(it - classes.begin());
  }

  const float inv_samples = 1.0f / (ss * ss);
  const float yaw = static_cast<float>(robot_pose.yaw_rad);
  for (int y = 0; y < h * ss; ++y) {
    cv::Vec3f* out = linear.ptr<cv::Vec3f>(y / ss);
    for (int x = 0; x < sw; ++x) {
      const size_t i = static_cast<size_t>(y) * sw + x;
      const Eigen::Vector3d dir = ctx.robot_to_world * rays->samples[i].cast<double>();
      const Ray ray{ctx.camera_world, dir};
      const Hit hit = Trace(scene_, ctx, ray, rays->sample_azimuth[i] + yaw, rays->sample_horizontal[i]);
      const Surface surface = Shade(scene_, geometry_, floor_shading_, floor_origin_, floor_cell_m_, light, ray, hit, footprint_per_m);
      out[x / ss] += (surface.albedo * (surface.light + surface.emissive)) * inv_samples;
      if (!coverage.empty() && surface.material >= 0 && class_of_material[surface.material] >= 0) {
        ++coverage[class_of_material[surface.material]](y / ss, x / ss);
      }
    }
  }

  RenderedFrame frame;
  if (options.sensor_effects) cv::GaussianBlur(linear, linear, cv::Size(3, 3), 0.6);  // webcam optics
  // Exposure, tint and vignetting in linear light, then sRGB encoding and sensor noise.
  std::array<float, 4097> srgb;
  for (int i = 0; i <= 4096; ++i) srgb[i] = 255.0f * LinearToSrgb(i / 4096.0f);
  frame.image.create(h, w, CV_8UC3);
  const double corner2 = 0.25 * (double(w) * w + double(h) * h);
  const float gain[3] = {static_cast<float>(light.exposure * light.tint[0]), static_cast<float>(light.exposure * light.tint[1]),
                         static_cast<float>(light.exposure * light.tint[2])};
  for (int v = 0; v < h; ++v) {
    const cv::Vec3f* in = linear.ptr<cv::Vec3f>(v);
    cv::Vec3b* px = frame.image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < w; ++u) {
      const double du = u - params.camera.cx, dv = v - params.camera.cy;
      const float vignette = static_cast<float>(1.0 - options.vignetting * (du * du + dv * dv) / corner2);
      for (int c = 0; c < 3; ++c) {
        const float value = std::clamp(in[u][c] * gain[c] * vignette, 0.0f, 1.0f);
        float encoded = srgb[static_cast<int>(value * 4096.0f)];
        if (options.sensor_effects) {
          const uint64_t key = noise_seed * 0x100000001B3ull + (static_cast<uint64_t>(v) * w + u) * 3 + c;
          const float sigma = static_cast<float>(std::sqrt(options.read_noise * options.read_noise + options.shot_noise * encoded));
          encoded += sigma * HashGaussian(key);
        }
        px[u][2 - c] = cv::saturate_cast<uchar>(encoded);  // BGR
      }
    }
  }
  if (options.masks) {
    const int half = (ss * ss + 1) / 2;
    for (size_t c = 0; c < classes.size(); ++c) {
      cv::Mat1b mask;
      cv::compare(coverage[c], half - 1, mask, cv::CMP_GT);
      frame.masks[classes[c]] = mask;
    }
  }
  if (options.column_truth) ComputeColumnTruth(scene_, ctx, *rays, ctx.robot_to_world, frame.truth);
  return frame;
}

FrameLight SampleFrameLight(const SceneLighting& l, std::mt19937_64& rng, double spread) {
  const auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  FrameLight light;
  light.exposure = 1.0 + spread * l.exposure_jitter * uniform(-1.0, 1.0);
  for (int c = 0; c < 3; ++c) light.tint[c] = static_cast<float>(1.0 + spread * l.tint_jitter * uniform(-1.0, 1.0));
  const double jitter = DegToRad(l.direction_jitter_deg);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(uniform(-jitter, jitter), Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(uniform(-jitter, jitter), Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  light.direction = (R * l.direction).normalized();
  if (light.direction.z() > -0.2) light.direction = l.direction;
  return light;
}

}  // namespace rovio
