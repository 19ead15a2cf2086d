#include "calib/hfov_calibration.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "core/input_limits.h"
#include "core/text_format.h"

namespace rovio {
namespace {

constexpr int kMinTurnInliers = 4;

// Frames of `head` of one station, by step.
using StationSteps = std::map<int, const Frame*>;

std::map<int, StationSteps> ScanStations(const Dataset& dataset, Head head) {
  std::map<int, StationSteps> stations;
  for (const Frame* frame : dataset.FramesOfSet("scan")) {
    if (frame->head != head || !frame->station || !frame->step) continue;
    stations[*frame->station][*frame->step] = frame;
  }
  return stations;
}

// A closed turn: steps 0..K-1 all present, K >= 3, every later step commanded
// the same turn, K of them a full circle.
bool IsClosedTurn(const StationSteps& steps) {
  const int k = static_cast<int>(steps.size());
  if (k < 3 || steps.begin()->first != 0 || steps.rbegin()->first != k - 1) return false;
  double step_deg = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [index, frame] : steps) {
    if (index == 0) continue;
    if (!frame->commanded_yaw_deg) return false;
    if (std::isnan(step_deg)) step_deg = *frame->commanded_yaw_deg;
    if (std::abs(*frame->commanded_yaw_deg - step_deg) > 1e-6) return false;
  }
  return std::abs(std::abs(step_deg) * k - 360.0) < 1e-6;
}

cv::Mat ReadFrame(const Dataset& dataset, const Frame& frame) {
  const std::string path = dataset.PathOf(frame.image);
  CheckImageSizeLimit(path);
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame.id + ")");
  return image;
}

}  // namespace

const char* HfovSourceName(HfovSource source) {
  switch (source) {
    case HfovSource::kUser:
      return "user";
    case HfovSource::kChessboard:
      return "chessboard";
    case HfovSource::kScan:
      return "scan";
    case HfovSource::kFocalLength:
      return "focal_length";
  }
  return "?";
}

HfovCalibration HfovFromFocalLength(double fx_px, int width) {
  HfovCalibration h;
  h.source = HfovSource::kFocalLength;
  h.hfov_deg = PinholeHfovDeg(fx_px, width);
  h.detail = "2 atan(" + std::to_string(width) + " / (2 fx)) with fx " + FixedDigits(fx_px, 2) + " px";
  return h;
}

HfovCalibration HfovFromClosedTurn(const std::vector<double>& shifts_px, int width, const std::string& file) {
  if (shifts_px.size() < 2) {
    throw InputError(file, "scan", "a closed turn needs at least two image shifts, got " +
                                       std::to_string(shifts_px.size()));
  }
  double total = 0.0;
  for (size_t i = 0; i < shifts_px.size(); ++i) {
    if (!std::isfinite(shifts_px[i])) {
      throw InputError(file, "scan", "image shift " + std::to_string(i) + " is NaN or infinite");
    }
    total += shifts_px[i];
  }
  // A counter-clockwise turn moves the content right (positive shifts); a
  // clockwise scan gives a negative sum of the same size.
  total = std::abs(total);
  if (!(total > 0.0)) throw InputError(file, "scan", "the image shifts of the turn add up to 0 px");
  HfovCalibration h;
  h.source = HfovSource::kScan;
  h.total_shift_px = total;
  h.hfov_deg = 360.0 * width / total;
  h.detail = std::to_string(shifts_px.size()) + " turns add up to " + FixedDigits(total, 1) + " px = 360 deg";
  return h;
}

HfovCalibration HfovFromUser(double hfov_deg, const std::string& field) {
  if (!std::isfinite(hfov_deg) || hfov_deg < 1.0 || hfov_deg > 179.0) {
    throw InputError("", field, "value " + FixedDigits(hfov_deg, 3) + " is outside [1, 179]");
  }
  HfovCalibration h;
  h.source = HfovSource::kUser;
  h.hfov_deg = hfov_deg;
  h.detail = "given on the command line";
  return h;
}

bool HasClosedScanTurn(const Dataset& dataset) {
  const std::map<int, StationSteps> down = ScanStations(dataset, Head::kDown);
  const std::map<int, StationSteps> up = ScanStations(dataset, Head::kUp);
  for (const auto& [station, steps] : down) {
    if (IsClosedTurn(steps) && up.count(station) && up.at(station).size() == steps.size()) return true;
  }
  return false;
}

HfovCalibration HfovFromScan(const Dataset& dataset, const RobotParams& params, const RotationOptions& options,
                             const std::function<void(const std::string&)>& progress) {
  const std::string manifest = dataset.dir + "/manifest.json";
  const std::map<int, StationSteps> down = ScanStations(dataset, Head::kDown);
  const std::map<int, StationSteps> up = ScanStations(dataset, Head::kUp);
  RobotParams estimator_params = params;
  if (!(estimator_params.hfov_deg > 0.0 && estimator_params.hfov_deg < 180.0)) estimator_params.hfov_deg = 50.0;
  // Only the pixel shifts are used: the linear rule needs no lens.
  struct Way {
    Head head;
    RotationMethod method;
  };
  const std::vector<Way> ways = {{Head::kDown, RotationMethod::kSift},  {Head::kUp, RotationMethod::kSift},
                                 {Head::kDown, RotationMethod::kAkaze}, {Head::kUp, RotationMethod::kAkaze},
                                 {Head::kDown, RotationMethod::kPhase}, {Head::kUp, RotationMethod::kPhase}};
  std::vector<RotationEstimator> estimators;
  for (const Way& way : ways) {
    RotationOptions o = options;
    o.method = way.method;
    o.shift_to_angle = ShiftToAngle::kLinear;
    // A closed turn needs each turn's median shift, not a navigation-grade
    // turn: a few matches that agree (the spread and inlier-fraction tests
    // still apply) will do where plain walls leave few features.
    o.min_inliers = std::min(o.min_inliers, kMinTurnInliers);
    estimators.emplace_back(estimator_params, way.head, o);
  }
  std::string failures;
  for (const auto& [station, steps] : down) {
    if (!IsClosedTurn(steps) || !up.count(station) || up.at(station).size() != steps.size()) continue;
    const std::array<const StationSteps*, 2> heads = {&steps, &up.at(station)};
    const int k = static_cast<int>(steps.size());
    // Images of both heads, step by step (the first again at the end: the turn back).
    std::array<std::vector<cv::Mat>, 2> images;
    std::array<std::vector<const Frame*>, 2> frames;
    for (int h = 0; h < 2; ++h) {
      for (const auto& [index, frame] : *heads[h]) {
        frames[h].push_back(frame);
        images[h].push_back(ReadFrame(dataset, *frame));
      }
    }
    HfovCalibration result;
    std::vector<double> shifts;
    for (int i = 0; i < k; ++i) {
      const int j = (i + 1) % k;
      HfovTurn turn;
      std::string reasons;
      for (size_t w = 0; w < ways.size() && !turn.ok; ++w) {
        const int h = ways[w].head == Head::kDown ? 0 : 1;
        const RotationEstimate estimate = estimators[w].Estimate(images[h][i], images[h][j]);
        turn.from_frame = frames[h][i]->id;
        turn.to_frame = frames[h][j]->id;
        turn.head = HeadName(ways[w].head);
        turn.method = RotationMethodName(ways[w].method);
        turn.shift_px = estimate.shift_px;
        turn.ok = estimate.ok && std::isfinite(estimate.shift_px);
        turn.reason = estimate.reason;
        if (!turn.ok) reasons += (reasons.empty() ? "" : "; ") + turn.head + " " + turn.method + ": " + turn.reason;
      }
      if (!turn.ok) {
        failures += (failures.empty() ? "" : "; ") + std::string("station ") + std::to_string(station) +
                    ", turn from step " + std::to_string(i) + " to " + std::to_string(j) + " (" + reasons + ")";
        break;
      }
      result.turns.push_back(turn);
      shifts.push_back(turn.shift_px);
    }
    if (static_cast<int>(shifts.size()) < k) continue;  // the next station may close its turn
    const HfovCalibration closed = HfovFromClosedTurn(shifts, params.width, manifest);
    result.source = HfovSource::kScan;
    result.hfov_deg = closed.hfov_deg;
    result.total_shift_px = closed.total_shift_px;
    result.station = station;
    result.detail = "station " + std::to_string(station) + ": " + closed.detail;
    if (progress) progress("calibrate: field of view " + FixedDigits(result.hfov_deg, 2) + " deg from the scan's closed turn");
    return result;
  }
  if (!failures.empty()) {
    throw InputError(manifest, "scan", "cannot self-calibrate the field of view: a turn was not measured: " + failures);
  }
  throw InputError(manifest, "scan", "no scan station closes a 360 deg turn with both heads' frames at every step");
}

}  // namespace rovio
