#include "core/surf.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <sstream>
#include <string>
#include <tuple>

#include "core/error.h"
#include "core/grey_image.h"

namespace rovio {
namespace {

constexpr int kLayersPerOctave = 4;  // the papers' 4 filter sizes per octave
constexpr float kGreyScale = 1.0f / 255.0f;

// One box of a filter, as the four integral-image offsets from the filter's
// centre pixel: sum = p[a] - p[b] - p[c] + p[d].
struct Box {
  int a = 0, b = 0, c = 0, d = 0;
};

Box MakeBox(int stride, int top, int left, int height, int width) {
  return {top * stride + left, top * stride + left + width, (top + height) * stride + left,
          (top + height) * stride + left + width};
}

inline int BoxSum(const int* p, const Box& box) { return p[box.a] - p[box.b] - p[box.c] + p[box.d]; }

// The boxes of the three second-derivative filters of size L (lobe l = L / 3).
// Dxx: three lobes of l x (2l - 1) side by side weighted +1 -2 +1, computed as the
// whole (3l x (2l - 1)) box minus 3 x the middle lobe; Dyy transposed; Dxy:
// four l x l boxes around the centre with a one-pixel gap, +1 on one diagonal
// and -1 on the other.
struct HessianFilter {
  Box xx_whole, xx_middle, yy_whole, yy_middle, xy_tr, xy_bl, xy_tl, xy_br;
  float scale = 0.0f;  // 1 / area, and grey levels to [0, 1]
  int half = 0;        // (L - 1) / 2: the filter covers centre +- half
};

HessianFilter MakeHessianFilter(int stride, int filter_size) {
  const int l = filter_size / 3, half = (filter_size - 1) / 2;
  HessianFilter f;
  f.xx_whole = MakeBox(stride, -(l - 1), -half, 2 * l - 1, filter_size);
  f.xx_middle = MakeBox(stride, -(l - 1), -(l / 2), 2 * l - 1, l);
  f.yy_whole = MakeBox(stride, -half, -(l - 1), filter_size, 2 * l - 1);
  f.yy_middle = MakeBox(stride, -(l / 2), -(l - 1), l, 2 * l - 1);
  f.xy_tr = MakeBox(stride, -l, 1, l, l);
  f.xy_bl = MakeBox(stride, 1, -l, l, l);
  f.xy_tl = MakeBox(stride, -l, -l, l, l);
  f.xy_br = MakeBox(stride, 1, 1, l, l);
  f.scale = kGreyScale / static_cast<float>(filter_size * filter_size);
  f.half = half;
  return f;
}

inline SurfHessian ApplyHessian(const int* p, const HessianFilter& f) {
  SurfHessian h;
  h.dxx = static_cast<float>(BoxSum(p, f.xx_whole) - 3 * BoxSum(p, f.xx_middle)) * f.scale;
  h.dyy = static_cast<float>(BoxSum(p, f.yy_whole) - 3 * BoxSum(p, f.yy_middle)) * f.scale;
  h.dxy = static_cast<float>(BoxSum(p, f.xy_tr) + BoxSum(p, f.xy_bl) - BoxSum(p, f.xy_tl) - BoxSum(p, f.xy_br)) *
          f.scale;
  return h;
}

void ValidateOptions(const SurfOptions& o) {
  const auto fail = [](const std::string& field, double value, const std::string& expected) {
    std::ostringstream problem;
    problem << "value " << value << " is invalid (expected " << expected << ")";
    throw InputError("", "surf." + field, problem.str());
  };
  if (!(o.hessian_threshold >= 0.0) || !std::isfinite(o.hessian_threshold)) {
    fail("hessian_threshold", o.hessian_threshold, ">= 0");
  }
  if (o.octaves < 1 || o.octaves > 8) fail("octaves", o.octaves, "[1, 8]");
  if (o.initial_sample_step < 1 || o.initial_sample_step > 8) {
    fail("initial_sample_step", o.initial_sample_step, "[1, 8]");
  }
  if (o.max_features < 0) fail("max_features", o.max_features, ">= 0");
}

// Responses of one filter size on one octave's sampling grid: grid point
// (gx, gy) is pixel (gx * step, gy * step). Zero where the filter leaves the
// image; [first, last] the grid range where it fits (empty when last < first).
struct ResponseLayer {
  int filter_size = 0;
  int step = 1;
  cv::Mat det;  // CV_32F, grid rows x grid cols
  int first_x = 0, last_x = -1, first_y = 0, last_y = -1;
};

// First and last grid index whose pixel keeps a filter of half-size `half`
// inside [0, length).
std::pair<int, int> ValidGridRange(int length, int half, int step) {
  return {(half + step - 1) / step, (length - 1 - half) >= 0 ? (length - 1 - half) / step : -1};
}

// x86-64's baseline is SSE2 (4 ints per vector); on CPUs with AVX2 the loader
// picks a clone of the row kernel compiled for it (8). Integer arithmetic and
// unfused float products: both clones give identical results.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define ROVIO_SURF_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ROVIO_SURF_VECTOR_CLONES
#endif

// The filter's three derivatives along one image row y, from row vectors of
// the integral image I: per column prefix x,
//   R(x) = I[y + l][x] - I[y - l + 1][x]   (the rows of Dxx's lobes),
//   V(x) = I[y + half + 1][x] - I[y - half][x] - 3 (I[y - l/2 + l][x] - I[y - l/2][x])
//          (Dyy's lobes, weighted),
//   E(x) = (I[y][x] - I[y - l][x]) - (I[y + l + 1][x] - I[y + 1][x])
//          (Dxy's upper minus lower boxes),
// so that at centre column c
//   Dxx = R(c + half + 1) - R(c - half) - 3 (R(c - l/2 + l) - R(c - l/2)),
//   Dyy = V(c + l) - V(c - l + 1),
//   Dxy = E(c + l + 1) - E(c + 1) - E(c) + E(c - l).
// 10 loads per centre instead of 32 box corners, and few streams per loop, so
// that the compiler vectorises every pass. det at the centres first, first +
// step, ... (count of them) goes to out[0], out[1], ...; r, v, e: scratch of
// cols + 1 ints.
ROVIO_SURF_VECTOR_CLONES
void RowDeterminants(const int* sums, int stride, int filter_size, int y, int first, int count, int step,
                     int* __restrict r, int* __restrict v, int* __restrict e, float* __restrict out) {
  const int l = filter_size / 3, half = (filter_size - 1) / 2, m = l / 2;
  const float scale = kGreyScale / static_cast<float>(filter_size * filter_size);
  const int begin = first - half, end = first + (count - 1) * step + half + 2;  // column prefixes used
  {
    const int* __restrict r1 = sums + (y + l) * stride;
    const int* __restrict r0 = sums + (y - l + 1) * stride;
    for (int x = begin; x < end; ++x) r[x] = r1[x] - r0[x];
  }
  {
    const int* __restrict a = sums + (y + half + 1) * stride;
    const int* __restrict b = sums + (y - half) * stride;
    const int* __restrict c = sums + (y - m + l) * stride;
    const int* __restrict d = sums + (y - m) * stride;
    for (int x = begin; x < end; ++x) v[x] = (a[x] - b[x]) - 3 * (c[x] - d[x]);
  }
  {
    const int* __restrict a = sums + y * stride;
    const int* __restrict b = sums + (y - l) * stride;
    const int* __restrict c = sums + (y + l + 1) * stride;
    const int* __restrict d = sums + (y + 1) * stride;
    for (int x = begin; x < end; ++x) e[x] = (a[x] - b[x]) - (c[x] - d[x]);
  }
  const int* __restrict rc = r + first;
  const int* __restrict vc = v + first;
  const int* __restrict ec = e + first;
  if (step == 1) {  // contiguous: one vector per lanes-many centres
    for (int c = 0; c < count; ++c) {
      const int xx = rc[c + half + 1] - rc[c - half] - 3 * (rc[c - m + l] - rc[c - m]);
      const int yy = vc[c + l] - vc[c - l + 1];
      const int xy = ec[c + l + 1] - ec[c + 1] - ec[c] + ec[c - l];
      const float dxx = static_cast<float>(xx) * scale, dyy = static_cast<float>(yy) * scale;
      const float dxy = static_cast<float>(xy) * scale;
      out[c] = dxx * dyy - 0.81f * dxy * dxy;
    }
    return;
  }
  for (int i = 0; i < count; ++i) {
    const int c = i * step;
    const int xx = rc[c + half + 1] - rc[c - half] - 3 * (rc[c - m + l] - rc[c - m]);
    const int yy = vc[c + l] - vc[c - l + 1];
    const int xy = ec[c + l + 1] - ec[c + 1] - ec[c] + ec[c - l];
    const float dxx = static_cast<float>(xx) * scale, dyy = static_cast<float>(yy) * scale;
    const float dxy = static_cast<float>(xy) * scale;
    out[i] = dxx * dyy - 0.81f * dxy * dxy;
  }
}

// Zeroes the samples of `layer.det` outside [first, last] (what the filter
// cannot reach); the inside is written by the filter.
void ZeroOutsideValidRange(ResponseLayer& layer) {
  cv::Mat& det = layer.det;
  det.rowRange(0, layer.first_y).setTo(0.0f);
  det.rowRange(layer.last_y + 1, det.rows).setTo(0.0f);
  det.rowRange(layer.first_y, layer.last_y + 1).colRange(0, layer.first_x).setTo(0.0f);
  det.rowRange(layer.first_y, layer.last_y + 1).colRange(layer.last_x + 1, det.cols).setTo(0.0f);
}

ResponseLayer ComputeResponseLayer(const SurfIntegralImage& integral, int filter_size, int step) {
  ResponseLayer layer;
  layer.filter_size = filter_size;
  layer.step = step;
  const int grid_rows = (integral.rows() - 1) / step + 1, grid_cols = (integral.cols() - 1) / step + 1;
  const int half = (filter_size - 1) / 2;
  std::tie(layer.first_x, layer.last_x) = ValidGridRange(integral.cols(), half, step);
  std::tie(layer.first_y, layer.last_y) = ValidGridRange(integral.rows(), half, step);
  if (layer.last_x < layer.first_x || layer.last_y < layer.first_y) {
    layer.det = cv::Mat::zeros(grid_rows, grid_cols, CV_32F);
    return layer;
  }
  layer.det.create(grid_rows, grid_cols, CV_32F);
  ZeroOutsideValidRange(layer);
  std::vector<int> r(integral.cols() + 1), v(integral.cols() + 1), e(integral.cols() + 1);
  const int count = layer.last_x - layer.first_x + 1;
  for (int gy = layer.first_y; gy <= layer.last_y; ++gy) {
    RowDeterminants(integral.sums(), integral.stride(), filter_size, gy * step, layer.first_x * step, count, step,
                    r.data(), v.data(), e.data(), layer.det.ptr<float>(gy) + layer.first_x);
  }
  return layer;
}

// `fine` (a filter size of the previous octave) on the grid of twice its step:
// octaves share two filter sizes, computed once.
ResponseLayer SubsampledLayer(const ResponseLayer& fine, const SurfIntegralImage& integral) {
  ResponseLayer layer;
  layer.filter_size = fine.filter_size;
  layer.step = 2 * fine.step;
  const int grid_rows = (integral.rows() - 1) / layer.step + 1, grid_cols = (integral.cols() - 1) / layer.step + 1;
  layer.det = cv::Mat::zeros(grid_rows, grid_cols, CV_32F);
  const int half = (fine.filter_size - 1) / 2;
  std::tie(layer.first_x, layer.last_x) = ValidGridRange(integral.cols(), half, layer.step);
  std::tie(layer.first_y, layer.last_y) = ValidGridRange(integral.rows(), half, layer.step);
  for (int gy = layer.first_y; gy <= layer.last_y; ++gy) {
    const float* in = fine.det.ptr<float>(2 * gy);
    float* out = layer.det.ptr<float>(gy);
    for (int gx = layer.first_x; gx <= layer.last_x; ++gx) out[gx] = in[2 * gx];
  }
  return layer;
}

// Whether det(x, y) of the middle layer is larger than its 26 neighbours in
// space and scale (the grids of one octave coincide). rows[layer * 3 + dy + 1]
// points at row y + dy of layer below / middle / above. The middle layer's own
// row first: most samples fail there.
bool IsLocalMaximum(const std::array<const float*, 9>& rows, int x) {
  const float value = rows[4][x];
  if (!(value > rows[4][x - 1] && value > rows[4][x + 1])) return false;
  for (int r = 0; r < 9; ++r) {
    const float* row = rows[r];
    if (r == 4) continue;
    if (!(value > row[x - 1] && value > row[x] && value > row[x + 1])) return false;
  }
  return true;
}

// Quadratic (Taylor) fit of det around a discrete maximum: the offset (grid
// steps in x and y, layers in scale) of the fitted extremum and its value.
// False when the fit is degenerate or the offset leaves the neighbourhood.
bool InterpolateExtremum(const ResponseLayer& b, const ResponseLayer& m, const ResponseLayer& t, int x, int y,
                         Eigen::Vector3d& offset, double& value) {
  const auto at = [x, y](const ResponseLayer& layer, int dx, int dy) {
    return static_cast<double>(layer.det.ptr<float>(y + dy)[x + dx]);
  };
  const double v = at(m, 0, 0);
  const Eigen::Vector3d gradient(0.5 * (at(m, 1, 0) - at(m, -1, 0)), 0.5 * (at(m, 0, 1) - at(m, 0, -1)),
                                 0.5 * (at(t, 0, 0) - at(b, 0, 0)));
  Eigen::Matrix3d hessian;
  hessian(0, 0) = at(m, 1, 0) + at(m, -1, 0) - 2.0 * v;
  hessian(1, 1) = at(m, 0, 1) + at(m, 0, -1) - 2.0 * v;
  hessian(2, 2) = at(t, 0, 0) + at(b, 0, 0) - 2.0 * v;
  hessian(0, 1) = hessian(1, 0) = 0.25 * (at(m, 1, 1) - at(m, -1, 1) - at(m, 1, -1) + at(m, -1, -1));
  hessian(0, 2) = hessian(2, 0) = 0.25 * (at(t, 1, 0) - at(t, -1, 0) - at(b, 1, 0) + at(b, -1, 0));
  hessian(1, 2) = hessian(2, 1) = 0.25 * (at(t, 0, 1) - at(t, 0, -1) - at(b, 0, 1) + at(b, 0, -1));
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(hessian);
  if (!lu.isInvertible()) return false;
  offset = -lu.solve(gradient);
  // Beyond one sample the quadratic model of the neighbourhood says little.
  if (!(offset.cwiseAbs().maxCoeff() <= 1.0)) return false;
  value = v + 0.5 * gradient.dot(offset);
  return true;
}

// Sign of Dxx + Dyy at a sample of the detector (the filter fits there).
int LaplacianSign(const SurfIntegralImage& integral, int x, int y, int filter_size) {
  const float laplacian = SurfHessianAt(integral, x, y, filter_size).Laplacian();
  return (laplacian > 0.0f) - (laplacian < 0.0f);
}

// Keypoints of one octave: maxima of its two middle layers.
void FindOctaveKeypoints(const SurfIntegralImage& integral, const std::array<ResponseLayer, kLayersPerOctave>& layers,
                         int octave, float threshold, std::vector<cv::KeyPoint>& keypoints) {
  for (int i = 1; i + 1 < kLayersPerOctave; ++i) {
    const ResponseLayer &b = layers[i - 1], &m = layers[i], &t = layers[i + 1];
    // The largest filter (above) fits in the smallest range; one more sample
    // for the neighbourhood.
    for (int y = t.first_y + 1; y <= t.last_y - 1; ++y) {
      std::array<const float*, 9> rows{};
      for (int dy = -1; dy <= 1; ++dy) {
        rows[dy + 1] = b.det.ptr<float>(y + dy);
        rows[3 + dy + 1] = m.det.ptr<float>(y + dy);
        rows[6 + dy + 1] = t.det.ptr<float>(y + dy);
      }
      const float* row = rows[4];
      for (int x = t.first_x + 1; x <= t.last_x - 1; ++x) {
        if (!(row[x] > threshold) || !IsLocalMaximum(rows, x)) continue;
        Eigen::Vector3d offset;
        double value = 0.0;
        if (!InterpolateExtremum(b, m, t, x, y, offset, value)) continue;
        const double step = m.step;
        const double filter_size = m.filter_size + offset.z() * (t.filter_size - m.filter_size);
        cv::KeyPoint k(static_cast<float>((x + offset.x()) * step), static_cast<float>((y + offset.y()) * step),
                       static_cast<float>(filter_size), 0.0f, static_cast<float>(value), octave);
        k.class_id = LaplacianSign(integral, x * m.step, y * m.step, m.filter_size);
        keypoints.push_back(k);
      }
    }
  }
}

// Gaussian weights (sigma 3.3 s) of the descriptor's 20 x 20 samples, spaced s
// and centred on the keypoint: in units of s they do not depend on s.
const std::array<float, 400>& DescriptorWeights() {
  static const std::array<float, 400> weights = [] {
    std::array<float, 400> w{};
    constexpr double kSigma = 3.3;
    for (int j = 0; j < 20; ++j) {
      for (int i = 0; i < 20; ++i) {
        const double u = i - 9.5, v = j - 9.5;
        w[j * 20 + i] = static_cast<float>(std::exp(-(u * u + v * v) / (2.0 * kSigma * kSigma)));
      }
    }
    return w;
  }();
  return weights;
}

// One keypoint's 64 values. The Haar wavelets of size 2h (h = round(s)) at a
// sample pixel (x, y) cover [x - h, x + h) x [y - h, y + h); their four h x h
// quadrants come from 9 integral-image values.
void DescribeKeypoint(const SurfIntegralImage& integral, const cv::KeyPoint& keypoint, float* out) {
  const double s = SurfScale(keypoint);
  const int h = std::max(1, static_cast<int>(std::lround(s)));
  std::array<int, 20> xs{}, ys{};
  for (int k = 0; k < 20; ++k) {
    xs[k] = static_cast<int>(std::lround(keypoint.pt.x + (k - 9.5) * s));
    ys[k] = static_cast<int>(std::lround(keypoint.pt.y + (k - 9.5) * s));
  }
  const int stride = integral.stride();
  const int* sums = integral.sums();
  // Offsets of the 3 x 3 corners (-h, 0, +h in each direction) from the sample.
  std::array<int, 9> corner{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) corner[r * 3 + c] = (r - 1) * h * stride + (c - 1) * h;
  }
  const bool inside = xs[0] - h >= 0 && xs[19] + h <= integral.cols() && ys[0] - h >= 0 &&
                      ys[19] + h <= integral.rows();
  const std::array<float, 400>& weights = DescriptorWeights();
  std::array<float, 64> cells{};
  for (int j = 0; j < 20; ++j) {
    const bool row_inside = inside || (ys[j] - h >= 0 && ys[j] + h <= integral.rows());
    if (!row_inside) continue;
    const int* row = sums + ys[j] * stride;
    for (int i = 0; i < 20; ++i) {
      // Near the border, samples whose wavelet leaves the image contribute nothing.
      if (!inside && (xs[i] - h < 0 || xs[i] + h > integral.cols())) continue;
      const int* p = row + xs[i];
      const int i00 = p[corner[0]], i01 = p[corner[1]], i02 = p[corner[2]];
      const int i10 = p[corner[3]], i11 = p[corner[4]], i12 = p[corner[5]];
      const int i20 = p[corner[6]], i21 = p[corner[7]], i22 = p[corner[8]];
      const int top_left = i11 - i10 - i01 + i00, top_right = i12 - i11 - i02 + i01;
      const int bottom_left = i21 - i20 - i11 + i10, bottom_right = i22 - i21 - i12 + i11;
      const float w = weights[j * 20 + i];
      const float dx = w * static_cast<float>(top_right + bottom_right - top_left - bottom_left);
      const float dy = w * static_cast<float>(bottom_left + bottom_right - top_left - top_right);
      float* cell = &cells[((j / 5) * 4 + i / 5) * 4];
      cell[0] += dx;
      cell[1] += dy;
      cell[2] += std::abs(dx);
      cell[3] += std::abs(dy);
    }
  }
  double norm = 0.0;
  for (float v : cells) norm += static_cast<double>(v) * v;
  const float inverse = norm > 0.0 ? static_cast<float>(1.0 / std::sqrt(norm)) : 0.0f;
  for (int k = 0; k < 64; ++k) out[k] = cells[k] * inverse;
}

}  // namespace

int SurfFilterSize(int octave, int layer) { return 3 * ((2 << octave) * (layer + 1) + 1); }

SurfIntegralImage::SurfIntegralImage(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1) throw InputError("", "image", "SURF needs an 8-bit grey image");
  // 32-bit sums hold any image of up to INT_MAX / 255 pixels.
  if (grey.total() > static_cast<size_t>(INT_MAX / 255)) {
    throw InputError("", "image", "image of " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                                      " pixels is too large for SURF's 32-bit integral image");
  }
  cv::integral(grey, sums_, CV_32S);
  rows_ = grey.rows;
  cols_ = grey.cols;
  stride_ = static_cast<int>(sums_.step1());
}

SurfHessian SurfHessianAt(const SurfIntegralImage& integral, int x, int y, int filter_size) {
  const HessianFilter filter = MakeHessianFilter(integral.stride(), filter_size);
  return ApplyHessian(integral.sums() + y * integral.stride() + x, filter);
}

cv::Mat SurfResponses(const SurfIntegralImage& integral, int filter_size, int step) {
  if (filter_size < 9 || filter_size % 6 != 3) {
    throw InputError("", "surf.filter_size", "value " + std::to_string(filter_size) + " is not 9, 15, 21, ...");
  }
  if (step < 1) throw InputError("", "surf.step", "value " + std::to_string(step) + " is not >= 1");
  return ComputeResponseLayer(integral, filter_size, step).det;
}

std::vector<cv::KeyPoint> DetectSurfKeypoints(const SurfIntegralImage& integral, const SurfOptions& options) {
  ValidateOptions(options);
  std::vector<cv::KeyPoint> keypoints;
  const float threshold = static_cast<float>(options.hessian_threshold);
  std::array<ResponseLayer, kLayersPerOctave> previous;
  for (int octave = 0; octave < options.octaves; ++octave) {
    const int step = options.initial_sample_step << octave;
    // An octave whose smallest filter does not fit (with its neighbours) finds nothing; nor do larger ones.
    if (SurfFilterSize(octave, kLayersPerOctave - 1) + 2 * step > std::min(integral.rows(), integral.cols())) break;
    std::array<ResponseLayer, kLayersPerOctave> layers;
    for (int layer = 0; layer < kLayersPerOctave; ++layer) {
      // Filter sizes 1 and 3 of an octave are sizes 2 and 4 of the one before.
      if (octave > 0 && (layer == 0 || layer == 1)) {
        layers[layer] = SubsampledLayer(previous[2 * layer + 1], integral);
      } else {
        layers[layer] = ComputeResponseLayer(integral, SurfFilterSize(octave, layer), step);
      }
    }
    FindOctaveKeypoints(integral, layers, octave, threshold, keypoints);
    previous = std::move(layers);
  }
  if (options.max_features > 0) cv::KeyPointsFilter::retainBest(keypoints, options.max_features);
  return keypoints;
}

cv::Mat DescribeUprightSurf(const SurfIntegralImage& integral, std::vector<cv::KeyPoint>& keypoints) {
  keypoints.erase(std::remove_if(keypoints.begin(), keypoints.end(),
                                 [&](const cv::KeyPoint& k) {
                                   return !(k.pt.x >= 0.0f && k.pt.x <= integral.cols() - 1.0f && k.pt.y >= 0.0f &&
                                            k.pt.y <= integral.rows() - 1.0f && k.size > 0.0f);
                                 }),
                  keypoints.end());
  cv::Mat descriptors(static_cast<int>(keypoints.size()), 64, CV_32F);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    DescribeKeypoint(integral, keypoints[i], descriptors.ptr<float>(static_cast<int>(i)));
  }
  return descriptors;
}

cv::Mat SurfLaplacianMask(const std::vector<cv::KeyPoint>& query, const std::vector<cv::KeyPoint>& train) {
  cv::Mat mask(static_cast<int>(query.size()), static_cast<int>(train.size()), CV_8U);
  for (size_t q = 0; q < query.size(); ++q) {
    uchar* row = mask.ptr<uchar>(static_cast<int>(q));
    for (size_t t = 0; t < train.size(); ++t) row[t] = query[q].class_id == train[t].class_id ? 1 : 0;
  }
  return mask;
}

std::vector<cv::DMatch> MatchSurfFeatures(const std::vector<cv::KeyPoint>& query_keypoints,
                                          const cv::Mat& query_descriptors,
                                          const std::vector<cv::KeyPoint>& train_keypoints,
                                          const cv::Mat& train_descriptors, double ratio) {
  std::vector<cv::DMatch> kept;
  if (query_descriptors.empty() || train_descriptors.empty()) return kept;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> candidates;
  matcher.knnMatch(query_descriptors, train_descriptors, candidates, 2,
                   SurfLaplacianMask(query_keypoints, train_keypoints), false);
  for (const std::vector<cv::DMatch>& c : candidates) {
    if (c.empty()) continue;
    if (c.size() > 1 && !(c[0].distance < ratio * c[1].distance)) continue;
    kept.push_back(c[0]);
  }
  return kept;
}

cv::Ptr<UprightSurf> UprightSurf::create(const SurfOptions& options) { return cv::makePtr<UprightSurf>(options); }

UprightSurf::UprightSurf(const SurfOptions& options) : options_(options) { ValidateOptions(options_); }

void UprightSurf::detectAndCompute(cv::InputArray image, cv::InputArray mask, std::vector<cv::KeyPoint>& keypoints,
                                   cv::OutputArray descriptors, bool use_provided_keypoints) {
  const cv::Mat input = image.getMat();
  if (input.empty()) {
    if (!use_provided_keypoints) keypoints.clear();
    if (descriptors.needed()) descriptors.release();
    return;
  }
  const SurfIntegralImage integral(GreyImage(input, "image"));
  if (!use_provided_keypoints) {
    SurfOptions all = options_;
    all.max_features = 0;  // the strongest within the mask, not of the whole image
    keypoints = DetectSurfKeypoints(integral, all);
    if (!mask.empty()) cv::KeyPointsFilter::runByPixelsMask(keypoints, mask.getMat());
    if (options_.max_features > 0) cv::KeyPointsFilter::retainBest(keypoints, options_.max_features);
  }
  if (descriptors.needed()) DescribeUprightSurf(integral, keypoints).copyTo(descriptors);
}

}  // namespace rovio
