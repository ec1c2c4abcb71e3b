#include "agents/teammate_forecast.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::agents {

namespace {

// Longer gaps are predicted as this many steps: past it the track means nothing anyway, and a
// corrupt cycle number must not stall the caller.
constexpr uint32_t kMaxPredictSteps = 4096;
// Initial uncertainty of the turn rate, which a single report cannot show (rad/cycle, std).
constexpr double kInitialTurnStd = 0.5;
// Initial uncertainty of the slip angle: most moves have none, the diagonal ones pi/4.
constexpr double kInitialSlipStd = 0.5;

enum : int { kX = 0, kY = 1, kHeading = 2, kSpeed = 3, kTurn = 4, kSlip = 5 };

bool finite_pose(const bus::Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.heading);
}

}  // namespace

void ForecastErrorStats::add(double error) {
  count++;
  sum += error;
  sum_sq += error * error;
  max = std::max(max, error);
}

void ForecastErrorStats::merge(const ForecastErrorStats& other) {
  count += other.count;
  sum += other.sum;
  sum_sq += other.sum_sq;
  max = std::max(max, other.max);
}

double ForecastErrorStats::mean() const { return count == 0 ? 0.0 : sum / static_cast<double>(count); }

double ForecastErrorStats::rms() const {
  return count == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(count));
}

TeammateForecast::TeammateForecast(const CooperationParams& params)
    : speed_noise_(params.forecast_speed_noise),
      turn_noise_(params.forecast_turn_noise),
      position_noise_(params.forecast_position_noise),
      heading_noise_(params.forecast_heading_noise),
      report_speed_noise_(params.forecast_report_speed_noise),
      slip_noise_(params.forecast_slip_noise),
      damping_(params.forecast_turn_damping) {}

void TeammateForecast::reset() {
  has_track_ = false;
  last_cycle_ = 0;
  x_ = State::Zero();
  p_ = Cov::Identity();
}

void TeammateForecast::clear_stats() {
  errors_ = {};
  gap_errors_ = {};
}

TeammateForecast::State TeammateForecast::step(const State& s) const {
  State n = s;
  const double h = bus::wrap_angle(s[kHeading] + s[kTurn]);
  n[kHeading] = h;
  n[kX] = s[kX] + s[kSpeed] * std::cos(h + s[kSlip]);
  n[kY] = s[kY] + s[kSpeed] * std::sin(h + s[kSlip]);
  n[kTurn] = damping_ * s[kTurn];
  return n;
}

TeammateForecast::Cov TeammateForecast::jacobian(const State& s) const {
  const double a = s[kHeading] + s[kTurn] + s[kSlip];
  const double v = s[kSpeed];
  const double c = std::cos(a);
  const double sn = std::sin(a);
  Cov f = Cov::Identity();
  f(kX, kHeading) = -v * sn;
  f(kX, kSpeed) = c;
  f(kX, kTurn) = -v * sn;
  f(kX, kSlip) = -v * sn;
  f(kY, kHeading) = v * c;
  f(kY, kSpeed) = sn;
  f(kY, kTurn) = v * c;
  f(kY, kSlip) = v * c;
  f(kHeading, kTurn) = 1.0;
  f(kTurn, kTurn) = damping_;
  return f;
}

void TeammateForecast::propagate(State* s, Cov* p, uint32_t steps) const {
  steps = std::min(steps, kMaxPredictSteps);
  for (uint32_t i = 0; i < steps; ++i) {
    const Cov f = jacobian(*s);
    // The noise is a change of speed and turn rate within the step, so it reaches the position of
    // the same step through the Jacobian's speed and turn columns.
    Eigen::Matrix<double, 6, 3> g;
    g.col(0) = f.col(kSpeed);
    g.col(1) = f.col(kTurn);
    g.col(2) = f.col(kSlip);
    const Eigen::Vector3d q(speed_noise_ * speed_noise_, turn_noise_ * turn_noise_,
                            slip_noise_ * slip_noise_);
    *s = step(*s);
    if (p != nullptr) {
      *p = f * (*p) * f.transpose() + g * q.asDiagonal() * g.transpose();
      // While the teammate stands, its slip is unobservable; cap its variance so that it does not
      // grow past "any direction" and stall the linearisation when it moves again.
      constexpr double kMaxSlipVar = (bus::kPi / 2.0) * (bus::kPi / 2.0);
      if ((*p)(kSlip, kSlip) > kMaxSlipVar) {
        const double k = std::sqrt(kMaxSlipVar / (*p)(kSlip, kSlip));
        p->row(kSlip) *= k;
        p->col(kSlip) *= k;
      }
    }
  }
}

bool TeammateForecast::update(uint32_t cycle, const bus::Pose& pose, double speed) {
  if (!finite_pose(pose) || !std::isfinite(speed)) return false;
  if (!has_track_) {
    x_ << pose.x, pose.y, bus::wrap_angle(pose.heading), speed, 0.0, 0.0;
    p_ = Cov::Zero();
    p_(kX, kX) = position_noise_ * position_noise_;
    p_(kY, kY) = position_noise_ * position_noise_;
    p_(kHeading, kHeading) = heading_noise_ * heading_noise_;
    p_(kSpeed, kSpeed) = report_speed_noise_ * report_speed_noise_;
    p_(kTurn, kTurn) = kInitialTurnStd * kInitialTurnStd;
    p_(kSlip, kSlip) = kInitialSlipStd * kInitialSlipStd;
    has_track_ = true;
    last_cycle_ = cycle;
    return true;
  }
  if (cycle <= last_cycle_) return false;
  const uint32_t steps = cycle - last_cycle_;
  propagate(&x_, &p_, steps);

  const double error = std::hypot(x_[kX] - pose.x, x_[kY] - pose.y);
  errors_.add(error);
  if (steps > 1) gap_errors_.add(error);

  Eigen::Matrix<double, 4, 6> h = Eigen::Matrix<double, 4, 6>::Zero();
  h(0, kX) = 1.0;
  h(1, kY) = 1.0;
  h(2, kHeading) = 1.0;
  h(3, kSpeed) = 1.0;
  Eigen::Vector4d r(position_noise_ * position_noise_, position_noise_ * position_noise_,
                    heading_noise_ * heading_noise_, report_speed_noise_ * report_speed_noise_);
  Eigen::Vector4d innovation(pose.x - x_[kX], pose.y - x_[kY],
                             bus::wrap_angle(pose.heading - x_[kHeading]), speed - x_[kSpeed]);
  const Eigen::Matrix4d s = h * p_ * h.transpose() + Eigen::Matrix4d(r.asDiagonal());
  const Eigen::Matrix<double, 6, 4> k = p_ * h.transpose() * s.inverse();
  x_ += k * innovation;
  x_[kHeading] = bus::wrap_angle(x_[kHeading]);
  x_[kSlip] = bus::wrap_angle(x_[kSlip]);
  // Joseph form: stays symmetric and positive definite with near-exact reports.
  const Cov ikh = Cov::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * r.asDiagonal() * k.transpose();
  last_cycle_ = cycle;
  return true;
}

bus::Pose TeammateForecast::predict(uint32_t cycle) const {
  if (!has_track_) return {};
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
  return {s[kX], s[kY], s[kHeading]};
}

bus::Point TeammateForecast::expected_velocity(uint32_t cycle) const {
  if (!has_track_) return {};
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
  const State n = step(s);
  return {n[kX] - s[kX], n[kY] - s[kY]};
}

double TeammateForecast::expected_heading(uint32_t cycle) const {
  if (!has_track_) return 0.0;
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
  return step(s)[kHeading];
}

double TeammateForecast::expected_speed() const { return has_track_ ? x_[kSpeed] : 0.0; }

double TeammateForecast::turn_rate() const { return has_track_ ? x_[kTurn] : 0.0; }

double TeammateForecast::slip() const { return has_track_ ? x_[kSlip] : 0.0; }

}  // namespace pursuit::agents
