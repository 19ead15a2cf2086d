#pragma once

// Upright SURF (U-SURF): Bay, Tuytelaars, Van Gool, "SURF: Speeded Up Robust
// Features", ECCV 2006, and Bay, Ess, Tuytelaars, Van Gool, "Speeded-Up Robust
// Features (SURF)", CVIU 110(3) 2008. Written from the papers (OpenCV's SURF is
// in its non-free module, which Debian's OpenCV lacks). docs/rotation.md.
//
// Detector ("fast Hessian"): box-filter approximations Dxx, Dyy, Dxy of the
// Gaussian second derivatives, computed on the integral image, responses
// normalised by the filter's area; det = Dxx Dyy - (0.9 Dxy)^2 on a scale space
// of 4 filter sizes per octave (octave 1: 9, 15, 21, 27; octave 2: 15, 27, 39,
// 51; octave 3: 27, 51, 75, 99; ...), the sampling step doubling per octave;
// 3x3x3 non-maximum suppression over space and scale and quadratic (Taylor)
// interpolation of position and scale. Filter size L is scale s = 1.2 L / 9.
//
// Descriptor (upright, 64 floats): Haar wavelet responses dx, dy of size 2s at
// 20 x 20 samples spaced s over a 20s window centred on the keypoint, weighted
// by a Gaussian of sigma 3.3s, summed per cell of a 4 x 4 grid (5 x 5 samples
// each) as (sum dx, sum dy, sum |dx|, sum |dy|); the vector unit-normalised.
//
// cv::KeyPoint fields: pt (pixels, pixel centres at integers), size = the
// interpolated filter size L (so s = 1.2 size / 9, SurfScale), response = the
// (interpolated) determinant, octave = 0-based octave, angle = 0 (upright: the
// image axes), class_id = sign of the Laplacian Dxx + Dyy (-1: a bright blob on
// a darker background, +1: a dark blob, 0: flat); features of opposite signs
// never match (SurfLaplacianMask, MatchSurfFeatures).

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <vector>

namespace rovio {

struct SurfOptions {
  // Determinant threshold for grey levels scaled to [0, 1] (responses are
  // normalised by the filter area, so it holds for every scale).
  double hessian_threshold = 0.0004;
  int octaves = 4;
  // Sampling step of the first octave in pixels (doubled per octave). With 2
  // (four times fewer responses) the octaves from the second on sample every 4+
  // pixels, too coarse for the quadratic fit to place blobs of s = 2-5 within
  // 1.5 px (measured: a third of them not found again after a shift).
  int initial_sample_step = 1;
  // Keep at most this many keypoints, the strongest; 0 keeps all.
  int max_features = 0;
};

// Scale s (the sigma of the Gaussian the box filters approximate) of a keypoint
// whose size is its filter size L.
inline double SurfScale(const cv::KeyPoint& keypoint) { return 1.2 * keypoint.size / 9.0; }

// Filter size L of layer `layer` (0..3) of octave `octave` (0-based):
// 3 (2^(octave + 1) (layer + 1) + 1).
int SurfFilterSize(int octave, int layer);

// The integral image SURF works on: rows + 1 by cols + 1 int sums of the 8-bit
// grey image (cv::integral), built once per image.
class SurfIntegralImage {
 public:
  // `grey`: 8-bit, one channel. InputError for other types or for an image so
  // large that its sum could overflow 32 bits.
  explicit SurfIntegralImage(const cv::Mat& grey);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int stride() const { return stride_; }               // ints per row of sums
  const int* sums() const { return sums_.ptr<int>(); }  // sums()[y * stride + x]: pixels above y, left of x

 private:
  cv::Mat sums_;
  int rows_ = 0, cols_ = 0, stride_ = 0;
};

// Keypoints by the fast-Hessian detector.
std::vector<cv::KeyPoint> DetectSurfKeypoints(const SurfIntegralImage& integral, const SurfOptions& options);

// Upright descriptors, one 64-float row per keypoint (CV_32F). Samples whose
// wavelet leaves the image contribute nothing; a keypoint whose pt is outside
// the image is removed from `keypoints`.
cv::Mat DescribeUprightSurf(const SurfIntegralImage& integral, std::vector<cv::KeyPoint>& keypoints);

// The box-filter Hessian at pixel (x, y) for filter size L (odd multiple of 3),
// normalised by the area and for grey levels in [0, 1]. Requires the whole
// filter inside the image: L/2 <= x < cols - L/2, same for y.
struct SurfHessian {
  float dxx = 0.0f, dyy = 0.0f, dxy = 0.0f;
  float Determinant() const { return dxx * dyy - 0.81f * dxy * dxy; }
  float Laplacian() const { return dxx + dyy; }
};
SurfHessian SurfHessianAt(const SurfIntegralImage& integral, int x, int y, int filter_size);

// det of filter size L on the sampling grid of `step`: element (gy, gx) is the
// response at pixel (gx * step, gy * step), 0 where the filter leaves the image.
// What the detector searches (computed row by row, not with SurfHessianAt).
cv::Mat SurfResponses(const SurfIntegralImage& integral, int filter_size, int step);

// 8-bit mask (query rows x train columns) allowing only pairs whose Laplacian
// signs (class_id) agree: for cv::DescriptorMatcher's mask argument.
cv::Mat SurfLaplacianMask(const std::vector<cv::KeyPoint>& query, const std::vector<cv::KeyPoint>& train);

// L2 matching with Lowe's ratio test (best < ratio * second best among the
// candidates of the same Laplacian sign).
std::vector<cv::DMatch> MatchSurfFeatures(const std::vector<cv::KeyPoint>& query_keypoints,
                                          const cv::Mat& query_descriptors,
                                          const std::vector<cv::KeyPoint>& train_keypoints,
                                          const cv::Mat& train_descriptors, double ratio);

// U-SURF as a cv::Feature2D (detect / compute / detectAndCompute) on 8-bit grey,
// BGR or BGRA images. With provided keypoints (compute) their class_id is kept.
class UprightSurf : public cv::Feature2D {
 public:
  static cv::Ptr<UprightSurf> create(const SurfOptions& options = {});
  explicit UprightSurf(const SurfOptions& options);

  void detectAndCompute(cv::InputArray image, cv::InputArray mask, std::vector<cv::KeyPoint>& keypoints,
                        cv::OutputArray descriptors, bool use_provided_keypoints = false) override;
  int descriptorSize() const override { return 64; }
  int descriptorType() const override { return CV_32F; }
  int defaultNorm() const override { return cv::NORM_L2; }
  cv::String getDefaultName() const override { return "rovio.UprightSurf"; }

  const SurfOptions& options() const { return options_; }

 private:
  SurfOptions options_;
};

}  // namespace rovio
