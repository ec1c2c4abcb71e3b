#include "agents/teammate_forecast.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::agents {

namespace {

// Longer gaps are predicted as this many steps: past it the track means nothing anyway, and a
// corrupt cycle number must not stall the caller.
constexpr uint32_t kMaxPredictSteps = 4096;
// Initial uncertainty of what one report cannot show: the turn rate (rad/cycle) and the velocity
// (units/cycle per axis; seeded from the reported speed along the heading, which a diagonal move
// or a change of move makes wrong).
constexpr double kInitialTurnStd = 0.5;
constexpr double kInitialVelocityStd = 3.0;

enum : int { kX = 0, kY = 1, kVx = 2, kVy = 3, kHeading = 4, kTurn = 5 };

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
    : velocity_noise_(params.forecast_velocity_noise),
      turn_noise_(params.forecast_turn_noise),
      position_noise_(params.forecast_position_noise),
      heading_noise_(params.forecast_heading_noise),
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
  const double c = std::cos(s[kTurn]);
  const double sn = std::sin(s[kTurn]);
  State n = s;
  n[kVx] = c * s[kVx] - sn * s[kVy];
  n[kVy] = sn * s[kVx] + c * s[kVy];
  n[kX] = s[kX] + n[kVx];
  n[kY] = s[kY] + n[kVy];
  n[kHeading] = bus::wrap_angle(s[kHeading] + s[kTurn]);
  n[kTurn] = damping_ * s[kTurn];
  return n;
}

TeammateForecast::Cov TeammateForecast::jacobian(const State& s) const {
  const double c = std::cos(s[kTurn]);
  const double sn = std::sin(s[kTurn]);
  const double vx = c * s[kVx] - sn * s[kVy];  // the rotated velocity
  const double vy = sn * s[kVx] + c * s[kVy];
  Cov f = Cov::Identity();
  f(kVx, kVx) = c;
  f(kVx, kVy) = -sn;
  f(kVx, kTurn) = -vy;
  f(kVy, kVx) = sn;
  f(kVy, kVy) = c;
  f(kVy, kTurn) = vx;
  f.row(kX) += f.row(kVx);  // x' = x + vx'
  f.row(kY) += f.row(kVy);
  f(kHeading, kTurn) = 1.0;
  f(kTurn, kTurn) = damping_;
  return f;
}

void TeammateForecast::propagate(State* s, Cov* p, uint32_t steps) const {
  steps = std::min(steps, kMaxPredictSteps);
  for (uint32_t i = 0; i < steps; ++i) {
    if (p != nullptr) {
      const Cov f = jacobian(*s);
      // The noise is a change of move within the step, so it reaches the position of the same
      // step: inject it through the Jacobian's velocity and turn columns.
      Eigen::Matrix<double, 6, 3> g;
      g.col(0) = f.col(kVx);
      g.col(1) = f.col(kVy);
      g.col(2) = f.col(kTurn);
      const Eigen::Vector3d q(velocity_noise_ * velocity_noise_, velocity_noise_ * velocity_noise_,
                              turn_noise_ * turn_noise_);
      *p = f * (*p) * f.transpose() + g * q.asDiagonal() * g.transpose();
    }
    *s = step(*s);
  }
}

bool TeammateForecast::update(uint32_t cycle, const bus::Pose& pose, double speed) {
  if (!finite_pose(pose) || !std::isfinite(speed)) return false;
  if (!has_track_) {
    const double h = bus::wrap_angle(pose.heading);
    x_ << pose.x, pose.y, speed * std::cos(h), speed * std::sin(h), h, 0.0;
    p_ = Cov::Zero();
    p_(kX, kX) = position_noise_ * position_noise_;
    p_(kY, kY) = position_noise_ * position_noise_;
    p_(kVx, kVx) = kInitialVelocityStd * kInitialVelocityStd;
    p_(kVy, kVy) = kInitialVelocityStd * kInitialVelocityStd;
    p_(kHeading, kHeading) = heading_noise_ * heading_noise_;
    p_(kTurn, kTurn) = kInitialTurnStd * kInitialTurnStd;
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

  Eigen::Matrix<double, 3, 6> h = Eigen::Matrix<double, 3, 6>::Zero();
  h(0, kX) = 1.0;
  h(1, kY) = 1.0;
  h(2, kHeading) = 1.0;
  const Eigen::Vector3d r(position_noise_ * position_noise_, position_noise_ * position_noise_,
                          heading_noise_ * heading_noise_);
  const Eigen::Vector3d innovation(pose.x - x_[kX], pose.y - x_[kY],
                                   bus::wrap_angle(pose.heading - x_[kHeading]));
  const Eigen::Matrix3d s = h * p_ * h.transpose() + Eigen::Matrix3d(r.asDiagonal());
  const Eigen::Matrix<double, 6, 3> k = p_ * h.transpose() * s.inverse();
  x_ += k * innovation;
  x_[kHeading] = bus::wrap_angle(x_[kHeading]);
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
  return {n[kVx], n[kVy]};
}

double TeammateForecast::expected_heading(uint32_t cycle) const {
  if (!has_track_) return 0.0;
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
  return step(s)[kHeading];
}

double TeammateForecast::expected_speed() const {
  if (!has_track_) return 0.0;
  const double along = x_[kVx] * std::cos(x_[kHeading]) + x_[kVy] * std::sin(x_[kHeading]);
  const double speed = std::hypot(x_[kVx], x_[kVy]);
  return along < 0.0 ? -speed : speed;
}

double TeammateForecast::turn_rate() const { return has_track_ ? x_[kTurn] : 0.0; }

double TeammateForecast::travel_angle() const {
  if (!has_track_ || (x_[kVx] == 0.0 && x_[kVy] == 0.0)) return 0.0;
  return bus::wrap_angle(std::atan2(x_[kVy], x_[kVx]) - x_[kHeading]);
}

}  // namespace pursuit::agents
