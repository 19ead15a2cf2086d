#include "robot/sim_motion.h"

#include <algorithm>
#include <cmath>

#include "robot/rovio_report.h"

namespace rovio {
namespace {

double Gaussian(std::mt19937_64& rng, double sigma) {
  return sigma > 0 ? std::normal_distribution<double>(0.0, sigma)(rng) : 0.0;
}

// Speed 1 is the fastest, 10 the slowest (a tenth of it).
double SpeedScale(int speed) { return (11 - speed) / 10.0; }

}  // namespace

SimMotion::SimMotion(const Scene* scene, SimMotionOptions options, uint64_t seed)
    : scene_(scene), options_(options), rng_(seed) {}

bool SimMotion::Clear(const Pose2D& pose) const {
  if (!scene_) return true;
  return FloorClearanceM(*scene_, {pose.x_m, pose.y_m}) >= options_.body_radius_m;
}

void SimMotion::Advance(double t) {
  if (!motion_) return;
  Motion& m = *motion_;
  const double until = std::min(t, m.end_t);
  // Small steps, so that a drive stops within a centimetre of an obstacle.
  const double speed = std::hypot(m.forward_m_s, m.left_m_s);
  const double max_dt = std::min(speed > 0 ? 0.01 / speed : 1e9, m.yaw_rad_s != 0 ? 0.01 / std::abs(m.yaw_rad_s) : 1e9);
  while (m.start_t < until) {
    const double dt = std::min(max_dt, until - m.start_t);
    Pose2D next = pose_;
    const double c = std::cos(pose_.yaw_rad), s = std::sin(pose_.yaw_rad);
    next.x_m += (c * m.forward_m_s - s * m.left_m_s) * dt;
    next.y_m += (s * m.forward_m_s + c * m.left_m_s) * dt;
    next.yaw_rad += m.yaw_rad_s * dt;
    // Moving away from an obstacle is always allowed, closer than the body's radius never.
    if (speed > 0 && !Clear(next) && scene_ &&
        FloorClearanceM(*scene_, {next.x_m, next.y_m}) <= FloorClearanceM(*scene_, {pose_.x_m, pose_.y_m})) {
      blocked_ = true;
      motion_.reset();
      return;
    }
    pose_ = next;
    m.start_t += dt;
  }
  if (t >= m.end_t) motion_.reset();
}

void SimMotion::StartMotion(double t, double forward_m_s, double left_m_s, double yaw_rad_s, double duration_s) {
  Advance(t);
  blocked_ = false;
  motion_ = Motion{t, t + duration_s, pose_, forward_m_s, left_m_s, yaw_rad_s};
}

int SimMotion::Drive(double t, int drive, std::optional<int> speed, std::optional<int> angle) {
  Advance(t);
  const bool needs_speed = drive >= 1 && drive <= 10;
  if (needs_speed && !speed) return kRovioNoParameter;
  if (speed && (*speed < 1 || *speed > 10)) return kRovioParameterOutOfRange;
  if (angle && (*angle < 0 || *angle > 15)) return kRovioParameterOutOfRange;
  const double pulse = options_.pulse_s;
  if (needs_speed) {
    const double v = options_.speed1_m_s * SpeedScale(*speed) * (1.0 + Gaussian(rng_, options_.drive_error_fraction));
    const double d = v / std::sqrt(2.0);
    switch (drive) {
      case 1: StartMotion(t, v, 0, 0, pulse); break;
      case 2: StartMotion(t, -v, 0, 0, pulse); break;
      case 3: StartMotion(t, 0, v, 0, pulse); break;
      case 4: StartMotion(t, 0, -v, 0, pulse); break;
      case 5: StartMotion(t, 0, 0, options_.speed1_rad_s * SpeedScale(*speed), pulse); break;
      case 6: StartMotion(t, 0, 0, -options_.speed1_rad_s * SpeedScale(*speed), pulse); break;
      case 7: StartMotion(t, d, d, 0, pulse); break;
      case 8: StartMotion(t, d, -d, 0, pulse); break;
      case 9: StartMotion(t, -d, d, 0, pulse); break;
      case 10: StartMotion(t, -d, -d, 0, pulse); break;
    }
    return kRovioSuccess;
  }
  switch (drive) {
    case 0:
      Stop(t);
      return kRovioSuccess;
    case 11:
    case 12:
    case 13: {
      const double target = drive == 11 ? kHeadPositionUp : drive == 12 ? kHeadPositionDown : kHeadPositionMiddle;
      head_from_ = HeadPositionAt(t);
      head_to_ = target;
      head_start_t_ = t;
      head_end_t_ = t + std::abs(target - head_from_) / (kHeadPositionDown - kHeadPositionUp) * options_.head_travel_s;
      return kRovioSuccess;
    }
    case 17:
    case 18: {
      // angle=A turns about (A + 1) * 11.25 degrees; without it, 20.
      const double nominal = angle ? (*angle + 1) * 11.25 : 20.0;
      const double actual = std::max(0.0, nominal + Gaussian(rng_, options_.turn_error_deg * std::sqrt(nominal / 20.0)));
      const double rate = DegToRad(options_.turn_rate_deg_s) * (drive == 17 ? 1.0 : -1.0);
      StartMotion(t, 0, 0, rate, actual / options_.turn_rate_deg_s);
      return kRovioSuccess;
    }
    default:
      return kRovioParameterOutOfRange;  // 14-16 reserved, anything else unknown
  }
}

void SimMotion::Stop(double t) {
  Advance(t);
  motion_.reset();
}

void SimMotion::Place(double t, const Pose2D& pose, double head_position) {
  motion_.reset();
  blocked_ = false;
  pose_ = pose;
  head_from_ = head_to_ = head_position;
  head_start_t_ = head_end_t_ = t;
}

Pose2D SimMotion::PoseAt(double t) {
  Advance(t);
  return pose_;
}

double SimMotion::HeadPositionAt(double t) {
  if (t >= head_end_t_) return head_to_;
  const double f = (t - head_start_t_) / (head_end_t_ - head_start_t_);
  return head_from_ + std::clamp(f, 0.0, 1.0) * (head_to_ - head_from_);
}

bool SimMotion::Moving(double t) {
  Advance(t);
  return motion_.has_value() || t < head_end_t_;
}

}  // namespace rovio
