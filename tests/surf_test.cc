// Upright SURF (core/surf.h) against what can be worked out without it: the
// papers' filter sizes, the box filters' responses on polynomial images, the
// scale at which a disc's determinant of Hessian peaks, keypoints and
// descriptors under known image transforms, and turns of the synthetic lab
// against the poses the frames were rendered at.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "core/dataset.h"
#include "core/robot_params.h"
#include "core/rotation_estimation.h"
#include "core/scan_mapper.h"
#include "core/surf.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/dataset_cache.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// ---------------------------------------------------------------------------
// Filters.

TEST(SurfFilterTest, FilterSizesAreThePapers) {
  const int expected[4][4] = {{9, 15, 21, 27}, {15, 27, 39, 51}, {27, 51, 75, 99}, {51, 99, 147, 195}};
  for (int octave = 0; octave < 4; ++octave) {
    for (int layer = 0; layer < 4; ++layer) {
      EXPECT_EQ(SurfFilterSize(octave, layer), expected[octave][layer]) << octave << " " << layer;
    }
  }
}

// The box filters on polynomial images, by hand. With lobe l = L / 3:
// - f = x^2 (x from the centre): Dxx's middle lobe covers l consecutive columns
//   symmetric about 0, the outer lobes the same columns moved by +-l, so per row
//   the lobes give sum (x + l)^2 + sum (x - l)^2 - 2 sum x^2 = 2 l^3; over its
//   2l - 1 rows, Dxx = 2 l^3 (2l - 1). Dyy and Dxy vanish (no y dependence; Dxy's
//   boxes cancel in pairs).
// - f = x y (y down): Dxy's four l x l boxes, one pixel off the axes, each sum
//   +-S^2 with S = 1 + ... + l = l (l + 1) / 2; the top-right (x > 0, y < 0) and
//   bottom-left boxes count +1 and hold -S^2, the others -1 and hold +S^2:
//   Dxy = -4 S^2. Dxx and Dyy vanish (odd in x and in y).
// All normalised by the area L^2 and by 255 (grey to [0, 1]).
TEST(SurfFilterTest, BoxFilterResponsesOnPolynomialImages) {
  constexpr int kCentre = 20;
  for (int filter_size : {9, 15}) {
    const double l = filter_size / 3;
    const double normal = 1.0 / (filter_size * filter_size * 255.0);
    cv::Mat square(41, 41, CV_8U), product(41, 41, CV_8U);
    for (int y = 0; y < 41; ++y) {
      for (int x = 0; x < 41; ++x) {
        const int u = x - kCentre, v = y - kCentre;
        square.at<uchar>(y, x) = static_cast<uchar>(std::min(255, u * u));
        product.at<uchar>(y, x) = static_cast<uchar>(std::clamp(128 + u * v, 0, 255));
      }
    }
    const SurfHessian hs = SurfHessianAt(SurfIntegralImage(square), kCentre, kCentre, filter_size);
    EXPECT_NEAR(hs.dxx, 2.0 * l * l * l * (2.0 * l - 1.0) * normal, 1e-6) << filter_size;
    EXPECT_NEAR(hs.dyy, 0.0, 1e-7) << filter_size;
    EXPECT_NEAR(hs.dxy, 0.0, 1e-7) << filter_size;
    const double s = l * (l + 1.0) / 2.0;
    const SurfHessian hp = SurfHessianAt(SurfIntegralImage(product), kCentre, kCentre, filter_size);
    EXPECT_NEAR(hp.dxy, -4.0 * s * s * normal, 1e-6) << filter_size;
    EXPECT_NEAR(hp.dxx, 0.0, 1e-7) << filter_size;
    EXPECT_NEAR(hp.dyy, 0.0, 1e-7) << filter_size;
    // det with the 0.9 weight.
    EXPECT_FLOAT_EQ(hp.Determinant(), -0.81f * hp.dxy * hp.dxy);
  }
}

// ---------------------------------------------------------------------------
// Blobs of known size.

// Area of the disc of radius r about the origin inside [x0, x1] x [y0, y1]: the
// integral over x of the chord clipped to [y0, y1] (midpoint rule).
double DiscAreaInRectangle(double r, double x0, double x1, double y0, double y1) {
  constexpr int kSteps = 4000;
  const double dx = (x1 - x0) / kSteps;
  double area = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    const double x = x0 + (i + 0.5) * dx;
    if (std::abs(x) >= r) continue;
    const double half_chord = std::sqrt(r * r - x * x);
    area += std::max(0.0, std::min(y1, half_chord) - std::max(y0, -half_chord)) * dx;
  }
  return area;
}

// A disc of radius r (value `inside`) centred at (cx, cy) on `outside`, each
// pixel's grey the exact share of it the disc covers (rounded to 8 bits).
cv::Mat DiscImage(int size, double cx, double cy, double r, int inside, int outside) {
  cv::Mat image(size, size, CV_8U);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      const double covered = d > r + 0.75   ? 0.0
                             : d < r - 0.75 ? 1.0
                                            : DiscAreaInRectangle(r, x - 0.5 - cx, x + 0.5 - cx, y - 0.5 - cy, y + 0.5 - cy);
      image.at<uchar>(y, x) = cv::saturate_cast<uchar>(outside + (inside - outside) * covered);
    }
  }
  return image;
}

// The keypoint nearest to (x, y).
const cv::KeyPoint* Nearest(const std::vector<cv::KeyPoint>& keypoints, double x, double y) {
  const cv::KeyPoint* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const cv::KeyPoint& k : keypoints) {
    const double d = std::hypot(k.pt.x - x, k.pt.y - y);
    if (d < best_d) {
      best_d = d;
      best = &k;
    }
  }
  return best;
}

// The box filters' det at the centre of a disc of radius r and contrast
// `contrast` grey levels, by hand. By symmetry Dyy = Dxx and Dxy = 0 there, so
// det = Dxx^2. Dxx = (whole box - 3 middle lobe) / L^2 / 255 over the disc's
// contrast (the background cancels: the filter sums to zero); with lobe l = L / 3
// the whole box is [-1.5 l, 1.5 l] x [-(l - 1/2), l - 1/2] in pixel edges, the
// middle lobe [-l/2, l/2] x the same rows.
double HandDiscDeterminant(double r, double contrast, double filter_size) {
  const double l = filter_size / 3.0;
  const double whole = DiscAreaInRectangle(r, -1.5 * l, 1.5 * l, -(l - 0.5), l - 0.5);
  const double middle = DiscAreaInRectangle(r, -0.5 * l, 0.5 * l, -(l - 0.5), l - 0.5);
  const double dxx = (whole - 3.0 * middle) * contrast / (255.0 * filter_size * filter_size);
  return dxx * dxx;
}

// The filter sizes' responses at a disc's centre are the hand-computed ones.
// Tolerance: the image rounds each pixel on the disc's edge (at most
// 2 sqrt(2) pi r + 8 of them) by up to half a grey level, i.e. 0.5 / contrast of
// a pixel's area, and Dxx counts the whole box once and the middle lobe 3 times.

TEST(SurfDetectorTest, DiscResponsesAreTheBoxFiltersOnTheDisc) {
  for (double r : {4.5, 8.0, 12.0}) {
    const cv::Mat image = DiscImage(240, 120.0, 120.0, r, 220, 30);
    const SurfIntegralImage integral(image);
    for (int octave = 0; octave < 3; ++octave) {
      for (int layer = 0; layer < 4; ++layer) {
        const int size = SurfFilterSize(octave, layer);
        const double expected = HandDiscDeterminant(r, 190.0, size);
        const double area_error = 4.0 * (2.0 * std::sqrt(2.0) * kPi * r + 8.0) * 0.5 / 190.0;
        const double dxx_error = area_error * 190.0 / (255.0 * size * size);
        const double tolerance = 2.0 * std::sqrt(expected) * dxx_error + dxx_error * dxx_error;
        EXPECT_NEAR(SurfResponses(integral, size, 1).at<float>(120, 120), expected, tolerance)
            << "r " << r << " L " << size;
      }
    }
  }
}

// The grid responses the detector searches equal the box filters at single
// pixels (SurfHessianAt), on every sampling step, and are 0 where the filter
// leaves the image.
TEST(SurfDetectorTest, GridResponsesAreTheBoxFilters) {
  cv::Mat image(97, 131, CV_8U);
  cv::randu(image, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  const SurfIntegralImage integral(image);
  for (int size : {9, 15, 27, 51}) {
    for (int step : {1, 2, 4}) {
      const cv::Mat grid = SurfResponses(integral, size, step);
      ASSERT_EQ(grid.rows, (image.rows - 1) / step + 1);
      ASSERT_EQ(grid.cols, (image.cols - 1) / step + 1);
      const int half = size / 2;
      for (int gy = 0; gy < grid.rows; ++gy) {
        for (int gx = 0; gx < grid.cols; ++gx) {
          const int x = gx * step, y = gy * step;
          const bool fits = x >= half && y >= half && x < image.cols - half && y < image.rows - half;
          const double expected = fits ? SurfHessianAt(integral, x, y, size).Determinant() : 0.0;
          ASSERT_NEAR(grid.at<float>(gy, gx), expected, 1e-6 * std::abs(expected) + 1e-9)
              << "L " << size << " step " << step << " at " << x << "," << y;
        }
      }
    }
  }
}

// Where a disc's determinant of Hessian peaks in scale, by hand.
// - With Gaussian derivatives: blur the disc D of radius r with G of sigma t. At
//   the centre Lxx = Lyy = (Lxx + Lyy) / 2 and Lxy = 0, so det = ((Lxx + Lyy) / 2)^2.
//   The Laplacian of G * D at the centre is the integral of the Laplacian of G
//   over the disc, i.e. (divergence theorem) the flux of grad G through the circle:
//   2 pi r G'(r) = -(r^2 / t^4) exp(-r^2 / 2t^2). Scale-normalised (t^2 per second
//   derivative), t^2 (Lxx + Lyy) = -q exp(-q / 2) with q = r^2 / t^2, largest in
//   magnitude at q = 2: t = r / sqrt(2).
// - With the paper's box filters, HandDiscDeterminant: maximised over the filter
//   size L, it peaks at L* with 1.2 L* / 9 = 0.59-0.63 r / sqrt(2) (r = 4.5..12):
//   the middle lobe, l = L / 3 wide, acts as a narrower Gaussian than the
//   sigma = 1.2 L / 9 the 9x9 filter was matched to. So s = 1.2 L / 9 with L the
//   box filters' own best size is what the detector must find: its scale is
//   checked against L* within half the octave's spacing of filter sizes (the
//   parabola through three sizes 6 2^octave apart), and the ratio to the
//   Gaussian's r / sqrt(2) is printed.
//   Checked twice: the detected size within one filter-size spacing of the
//   continuous L*, and within 1.5 of the parabola through the hand-computed det
//   at the octave's best middle size and its two neighbours (the vertex is
//   pulled towards larger L: the det falls more slowly above L* than below).
TEST(SurfDetectorTest, DiscPeaksAtTheScaleTheBoxFiltersPredict) {
  SurfOptions options;
  options.hessian_threshold = 1e-4;
  for (double r : {4.5, 6.0, 8.0, 10.0, 12.0}) {
    double best_size = 0.0, best_det = 0.0;
    for (double size = 9.0; size <= 150.0; size += 0.25) {
      const double det = HandDiscDeterminant(r, 190.0, size);
      if (det > best_det) {
        best_det = det;
        best_size = size;
      }
    }
    const double cx = 120.3, cy = 119.6;
    for (bool bright : {true, false}) {
      const cv::Mat image = DiscImage(240, cx, cy, r, bright ? 220 : 30, bright ? 30 : 220);
      const std::vector<cv::KeyPoint> keypoints = DetectSurfKeypoints(SurfIntegralImage(image), options);
      const cv::KeyPoint* k = Nearest(keypoints, cx, cy);
      ASSERT_NE(k, nullptr) << "r " << r;
      const double step = options.initial_sample_step << k->octave;
      std::cout << "[ measured ] disc r " << r << (bright ? " bright" : " dark") << ": L " << k->size
                << " (hand L* " << best_size << ", octave " << k->octave << "), s / (r/sqrt2) " << SurfScale(*k) / (r / std::sqrt(2.0))
                << ", at " << k->pt.x - cx << ", " << k->pt.y - cy << " px, octave " << k->octave << "\n";
      EXPECT_NEAR(k->size, best_size, 6 << k->octave) << "r " << r;
      int middle = 1;
      if (HandDiscDeterminant(r, 190.0, SurfFilterSize(k->octave, 2)) >
          HandDiscDeterminant(r, 190.0, SurfFilterSize(k->octave, 1))) {
        middle = 2;
      }
      const double below = HandDiscDeterminant(r, 190.0, SurfFilterSize(k->octave, middle - 1));
      const double centre = HandDiscDeterminant(r, 190.0, SurfFilterSize(k->octave, middle));
      const double above = HandDiscDeterminant(r, 190.0, SurfFilterSize(k->octave, middle + 1));
      const double vertex = SurfFilterSize(k->octave, middle) +
                            (6 << k->octave) * 0.5 * (below - above) / (below + above - 2.0 * centre);
      EXPECT_NEAR(k->size, vertex, 1.5) << "r " << r;
      // A quarter of the sampling step, at least 0.25 px.
      EXPECT_LT(std::hypot(k->pt.x - cx, k->pt.y - cy), std::max(0.25, 0.25 * step)) << "r " << r;
      EXPECT_EQ(k->class_id, bright ? -1 : 1) << "r " << r;
      EXPECT_EQ(k->angle, 0.0f);
    }
  }
}

TEST(SurfDetectorTest, FlatImageHasNoKeypoints) {
  const cv::Mat grey(240, 320, CV_8U, cv::Scalar(128));
  EXPECT_TRUE(DetectSurfKeypoints(SurfIntegralImage(grey), SurfOptions{}).empty());
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  UprightSurf::create()->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  EXPECT_TRUE(keypoints.empty());
  EXPECT_EQ(descriptors.rows, 0);
}

// ---------------------------------------------------------------------------
// Known image transforms on a synthetic Rovio frame.

cv::Mat LabGrey() {
  static const cv::Mat grey = [] {
    Scene scene = LoadWorld("lab");
    PrepareSceneTextures(scene, 1);
    const Renderer renderer(std::move(scene));
    RenderOptions options;
    options.supersample = 2;
    options.sensor_effects = false;
    const RenderedFrame frame =
        renderer.Render(LoadRobot("rovio-a"), Head::kDown, Pose2D{0.0, 0.0, 0.0}, FrameLight{}, options, 1);
    cv::Mat g;
    cv::cvtColor(frame.image, g, cv::COLOR_BGR2GRAY);
    return g;
  }();
  return grey;
}

// A transform of the image plane and the image it makes.
struct Transformed {
  std::string name;
  cv::Matx23d forward;  // original pixel -> transformed pixel
  cv::Mat image;
};

cv::Point2f Apply(const cv::Matx23d& m, const cv::Point2f& p) {
  return {static_cast<float>(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2)),
          static_cast<float>(m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2))};
}

std::vector<Transformed> KnownTransforms(const cv::Mat& grey) {
  std::vector<Transformed> out;
  const cv::Matx23d identity(1, 0, 0, 0, 1, 0);
  {  // An odd shift: the first octave's sampling grid (step 2) falls between the old samples.
    const cv::Matx23d shift(1, 0, 13, 0, 1, -7);
    cv::Mat moved;
    cv::warpAffine(grey, moved, shift, grey.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    out.push_back({"shift 13,-7 px", shift, moved});
  }
  {  // A few degrees about the image centre (U-SURF is meant for up to about 15 degrees).
    const cv::Matx23d rotation = cv::getRotationMatrix2D(cv::Point2f(319.5f, 239.5f), 4.0, 1.0);
    cv::Mat turned;
    cv::warpAffine(grey, turned, rotation, grey.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    out.push_back({"rotation 4 deg", rotation, turned});
  }
  {  // Gain and offset (no grey level saturates: 255 * 0.7 + 40 < 255).
    cv::Mat darker;
    grey.convertTo(darker, CV_8U, 0.7, 40.0);
    out.push_back({"brightness x0.7 +40", identity, darker});
  }
  {
    cv::Mat blurred;
    cv::GaussianBlur(grey, blurred, cv::Size(0, 0), 1.0);
    out.push_back({"blur sigma 1", identity, blurred});
  }
  return out;
}

bool Inside(const cv::Point2f& p, const cv::Size& size, float margin) {
  return p.x >= margin && p.y >= margin && p.x <= size.width - 1 - margin && p.y <= size.height - 1 - margin;
}

// Repeatability (Mikolajczyk and Schmid's): keypoints of the original whose
// mapped position has a keypoint of the transformed image within 1.5 px, of the
// same Laplacian sign and a scale within a factor 1.5, over the smaller of the
// two counts, each counting only keypoints that map inside the other image
// (20 px from its border).
TEST(SurfRepeatabilityTest, SameKeypointsUnderKnownTransforms) {
  const cv::Mat grey = LabGrey();
  SurfOptions options;
  const SurfIntegralImage original_integral(grey);
  const std::vector<cv::KeyPoint> original = DetectSurfKeypoints(original_integral, options);
  ASSERT_GT(original.size(), 100u);
  for (const Transformed& t : KnownTransforms(grey)) {
    const std::vector<cv::KeyPoint> moved = DetectSurfKeypoints(SurfIntegralImage(t.image), options);
    cv::Matx23d inverse;
    cv::invertAffineTransform(t.forward, inverse);
    int original_count = 0, moved_count = 0, repeated = 0;
    for (const cv::KeyPoint& k : moved) moved_count += Inside(Apply(inverse, k.pt), grey.size(), 20.0f) ? 1 : 0;
    for (const cv::KeyPoint& k : original) {
      const cv::Point2f p = Apply(t.forward, k.pt);
      if (!Inside(p, grey.size(), 20.0f)) continue;
      ++original_count;
      for (const cv::KeyPoint& m : moved) {
        const double ratio = std::max(m.size, k.size) / std::min(m.size, k.size);
        if (std::hypot(m.pt.x - p.x, m.pt.y - p.y) <= 1.5 && m.class_id == k.class_id && ratio <= 1.5) {
          ++repeated;
          break;
        }
      }
    }
    const double repeatability = double(repeated) / std::min(original_count, moved_count);
    std::cout << "[ measured ] " << t.name << ": repeatability " << 100.0 * repeatability << " % (" << repeated
              << " of " << original_count << " / " << moved_count << ")\n";
    EXPECT_GE(repeatability, 0.7) << t.name;
  }
}

// Descriptors of the same scene point (the original keypoint, and the
// transformed image described at the mapped position) are close; of different
// points, far: each point's own description is its nearest for at least 90 % of
// the points, and the median distance to its own is under half the median
// distance to the nearest other.
TEST(SurfDescriptorTest, SamePointCloseOtherPointsFar) {
  const cv::Mat grey = LabGrey();
  SurfOptions options;
  options.max_features = 300;
  const SurfIntegralImage original_integral(grey);
  std::vector<cv::KeyPoint> original = DetectSurfKeypoints(original_integral, options);
  for (const Transformed& t : KnownTransforms(grey)) {
    std::vector<cv::KeyPoint> kept, mapped;
    for (const cv::KeyPoint& k : original) {
      cv::KeyPoint m = k;
      m.pt = Apply(t.forward, k.pt);
      if (!Inside(m.pt, grey.size(), 30.0f)) continue;
      kept.push_back(k);
      mapped.push_back(m);
    }
    ASSERT_GT(kept.size(), 50u) << t.name;
    const cv::Mat a = DescribeUprightSurf(original_integral, kept);
    const cv::Mat b = DescribeUprightSurf(SurfIntegralImage(t.image), mapped);
    ASSERT_EQ(a.rows, b.rows);
    ASSERT_EQ(a.cols, 64);
    std::vector<double> own, other;
    int own_nearest = 0;
    for (int i = 0; i < a.rows; ++i) {
      EXPECT_NEAR(cv::norm(a.row(i)), 1.0, 1e-5);
      const double d_own = cv::norm(a.row(i), b.row(i));
      double d_other = std::numeric_limits<double>::infinity();
      for (int j = 0; j < b.rows; ++j) {
        // Other points: further than a descriptor window's cell away.
        if (j == i || cv::norm(kept[i].pt - kept[j].pt) < 0.25 * 20.0 * SurfScale(kept[i])) continue;
        d_other = std::min(d_other, cv::norm(a.row(i), b.row(j)));
      }
      own.push_back(d_own);
      other.push_back(d_other);
      own_nearest += d_own < d_other ? 1 : 0;
    }
    const auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const double fraction = double(own_nearest) / a.rows;
    std::cout << "[ measured ] " << t.name << ": own nearest " << 100.0 * fraction << " %, median distance own "
              << median(own) << ", nearest other " << median(other) << "\n";
    EXPECT_GE(fraction, 0.9) << t.name;
    EXPECT_LT(median(own), 0.5 * median(other)) << t.name;
  }
}

TEST(SurfMatchingTest, MatchesKeepTheLaplacianSignAndTheTransform) {
  const cv::Mat grey = LabGrey();
  const std::vector<Transformed> transforms = KnownTransforms(grey);
  const Transformed& shift = transforms[0];
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  const cv::Ptr<UprightSurf> surf = UprightSurf::create();
  surf->detectAndCompute(grey, cv::noArray(), ka, da);
  surf->detectAndCompute(shift.image, cv::noArray(), kb, db);
  ASSERT_EQ(da.type(), CV_32F);
  ASSERT_EQ(da.cols, 64);
  const std::vector<cv::DMatch> matches = MatchSurfFeatures(ka, da, kb, db, 0.75);
  ASSERT_GT(matches.size(), 50u);
  int right = 0;
  for (const cv::DMatch& m : matches) {
    EXPECT_EQ(ka[m.queryIdx].class_id, kb[m.trainIdx].class_id);
    right += cv::norm(Apply(shift.forward, ka[m.queryIdx].pt) - kb[m.trainIdx].pt) <= 1.5 ? 1 : 0;
  }
  std::cout << "[ measured ] shift: " << right << " of " << matches.size() << " ratio-test matches within 1.5 px\n";
  EXPECT_GE(right, 0.9 * matches.size());
  const cv::Mat mask = SurfLaplacianMask(ka, kb);
  for (int q = 0; q < mask.rows; q += 7) {
    for (int t = 0; t < mask.cols; t += 7) {
      EXPECT_EQ(mask.at<uchar>(q, t) != 0, ka[q].class_id == kb[t].class_id);
    }
  }
}

TEST(SurfInputTest, BadInputNamesTheField) {
  const cv::Mat wide(32, 32, CV_16U, cv::Scalar(0));
  EXPECT_EQ(ThrowsInputError([&] { SurfIntegralImage{wide}; }).field(), "image");
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  EXPECT_EQ(ThrowsInputError([&] { UprightSurf::create()->detectAndCompute(wide, cv::noArray(), keypoints, descriptors); })
                .field(),
            "image");
  SurfOptions bad;
  bad.octaves = 0;
  EXPECT_EQ(ThrowsInputError([&] { UprightSurf::create(bad); }).field(), "surf.octaves");
  bad = {};
  bad.hessian_threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ThrowsInputError([&] { UprightSurf::create(bad); }).field(), "surf.hessian_threshold");
  RotationOptions rotation;
  rotation.method = RotationMethod::kSurf;
  rotation.surf_hessian_threshold = -1.0;
  EXPECT_EQ(ThrowsInputError([&] { RotationEstimator(LoadRobot("rovio-a"), Head::kDown, rotation); }).field(),
            "rotation.surf_hessian_threshold");
  EXPECT_EQ(ParseRotationMethod("surf", "f.json", "rotation.method"), RotationMethod::kSurf);
  EXPECT_STREQ(RotationMethodName(RotationMethod::kSurf), "surf");
}

// ---------------------------------------------------------------------------
// Turns of the synthetic lab, next to the other estimators on the same pairs.

const std::vector<RotationMethod> kMethods = {RotationMethod::kSift, RotationMethod::kOrb, RotationMethod::kAkaze,
                                              RotationMethod::kPhase, RotationMethod::kSurf};

cv::Mat JpegRoundTrip(const cv::Mat& image, int quality) {
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

RobotParams CentredCamera(RobotParams robot) {
  for (Head head : {Head::kDown, Head::kUp}) {
    robot.head(head).forward_m = 0.0;
    robot.head(head).lateral_m = 0.0;
  }
  robot.robot += "-centred";
  return robot;
}

class LabFrames {
 public:
  static LabFrames& Get() {
    static LabFrames frames;
    return frames;
  }
  const RenderedFrame& Frame(const RobotParams& robot, Head head, double yaw_deg, bool noisy) {
    const auto key = std::make_tuple(robot.robot, head, yaw_deg, noisy);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    RenderOptions options;
    options.supersample = 2;
    options.sensor_effects = noisy;
    RenderedFrame frame = renderer_->Render(robot, head, Pose2D{0.0, 0.0, yaw_deg * kDegree}, FrameLight{}, options, 1);
    if (noisy) frame.image = JpegRoundTrip(frame.image, 70);
    return cache_.emplace(key, std::move(frame)).first->second;
  }

 private:
  LabFrames() {
    Scene scene = LoadWorld("lab");
    PrepareSceneTextures(scene, 1);
    renderer_ = std::make_unique<Renderer>(std::move(scene));
  }
  std::unique_ptr<Renderer> renderer_;
  std::map<std::tuple<std::string, Head, double, bool>, RenderedFrame> cache_;
};

// Headings with texture for every method (0: desk, chair, boxes, posters; 60:
// the boxes along the left wall), the scan's 20 deg step, a small and a negative
// turn: the pairs of tests/rotation_estimation_test.cc. With the camera on the
// rotation axis there is no parallax, so each method must give the rendered turn
// (the others were measured within 0.05 deg there); with the real camera offset
// and the column truth's ranges as hints within 0.3 deg, as required of the others.
// The worst error of every method on the same pairs is printed side by side.
void ExpectTurnsNextToTheOthers(bool noisy, bool centred, double tolerance_deg) {
  const RobotParams real = LoadRobot("rovio-a");
  const RobotParams robot = centred ? CentredCamera(real) : real;
  std::map<RotationMethod, double> worst;
  std::map<RotationMethod, int> oks;
  for (RotationMethod method : kMethods) {
    RotationOptions options;
    options.method = method;
    const RotationEstimator estimator(robot, Head::kDown, options);
    for (double start : {0.0, 60.0}) {
      const RenderedFrame& before = LabFrames::Get().Frame(robot, Head::kDown, start, noisy);
      RotationHints hints;
      if (!centred) hints.before_range_m = before.truth.range_m;
      for (double turn : {20.0, 10.0, -15.0}) {
        const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, start + turn, noisy).image;
        const RotationEstimate e = estimator.Estimate(before.image, after, hints);
        const double error = std::abs(e.yaw_rad / kDegree - turn);
        worst[method] = std::max(worst[method], std::isfinite(error) ? error : 1e9);
        oks[method] += e.ok ? 1 : 0;
        if (method == RotationMethod::kSurf) {
          EXPECT_TRUE(e.ok) << start << " + " << turn << ": " << e.reason;
          EXPECT_NEAR(e.yaw_rad / kDegree, turn, tolerance_deg)
              << start << " + " << turn << " (" << e.inliers << " inliers of " << e.matches << ")";
          EXPECT_EQ(e.shift_px > 0.0, turn > 0.0);
        }
      }
    }
  }
  std::cout << "[ measured ] " << (noisy ? "noisy" : "clean") << (centred ? ", camera on the axis" : ", range hints")
            << ", worst |error| deg (ok of 6):";
  for (RotationMethod method : kMethods) {
    std::cout << " " << RotationMethodName(method) << " " << worst[method] << " (" << oks[method] << ")";
  }
  std::cout << "\n";
}

TEST(SurfTurnTest, LabTurnsNextToTheOtherEstimators) {
  {
    SCOPED_TRACE("clean, camera on the axis");
    ExpectTurnsNextToTheOthers(false, true, 0.1);
  }
  {
    SCOPED_TRACE("clean, range hints");
    ExpectTurnsNextToTheOthers(false, false, 0.3);
  }
  {
    SCOPED_TRACE("noisy, range hints");
    ExpectTurnsNextToTheOthers(true, false, 0.3);
  }
}

// Views 180 deg apart share nothing: SURF must not call the pair ok.
TEST(SurfTurnTest, UnrelatedViewsAreNotOk) {
  const RobotParams robot = LoadRobot("rovio-a");
  RotationOptions options;
  options.method = RotationMethod::kSurf;
  const RotationEstimator estimator(robot, Head::kDown, options);
  for (double start : {0.0, 60.0}) {
    const RotationEstimate e = estimator.Estimate(LabFrames::Get().Frame(robot, Head::kDown, start, false).image,
                                                  LabFrames::Get().Frame(robot, Head::kDown, start + 180.0, false).image);
    EXPECT_FALSE(e.ok) << start << ": " << e.yaw_rad / kDegree << " deg, " << e.inliers << " inliers";
  }
  const cv::Mat black(robot.height, robot.width, CV_8UC3, cv::Scalar::all(0));
  const RotationEstimate e = estimator.Estimate(black, black);
  EXPECT_FALSE(e.ok);
  EXPECT_TRUE(std::isnan(e.yaw_rad));
}

// The mapper with --rotation surf on the clean lab scan of
// tests/scan_mapper_test.cc (same cached dataset and options): most turns
// measured by U-SURF itself (not its fallbacks: the other head, phase
// correlation, the command), each within 0.3 deg of pose_truth (what that test
// asks of SIFT).
TEST(SurfTurnTest, MapperMeasuresTheLabScanTurns) {
  SynthOptions synth;
  synth.sets = {"scan"};
  synth.clean = true;
  synth.seed = 5;
  const Dataset dataset = LoadDataset(CachedDataset("lab-scan-clean-seed5", synth));
  const std::string params_path = dataset.PathOf(*dataset.truth_params);
  MapperOptions options;
  options.rotation.method = RotationMethod::kSurf;
  const MapResult result = MapScan(dataset, LoadRobotParams(params_path), params_path, options);
  constexpr int kStepsPerStation = 18;
  int by_surf = 0, measured = 0;
  for (size_t i = 0; i < result.steps.size(); ++i) {
    const StepResult& s = result.steps[i];
    if (!s.rotation.ok) continue;
    ++measured;
    if (s.rotation_source.find("surf") == std::string::npos) continue;
    ++by_surf;
    const StepResult& next = result.steps[i - s.step + (s.step + 1) % kStepsPerStation];
    const double truth = std::remainder(next.truth->yaw_deg - s.truth->yaw_deg, 360.0);
    EXPECT_LE(std::abs(s.rotation.yaw_rad / kDegree - truth), 0.3)
        << "station " << s.station << " step " << s.step << " by " << s.rotation_source;
  }
  std::cout << "[ measured ] lab scan: " << by_surf << " of " << result.steps.size() << " turns by U-SURF, "
            << measured << " measured\n";
  EXPECT_GE(by_surf, 30);
}

}  // namespace
}  // namespace rovio
