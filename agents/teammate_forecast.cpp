#include "agents/teammate_forecast.hpp"

#include <algorithm>
#include <cmath>

#include "bus/portable_math.hpp"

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
  x_ = {};
  position_cov_ = {};
  heading_cov_ = {};
}

void TeammateForecast::clear_stats() {
  errors_ = {};
  gap_errors_ = {};
}

// The covariance is that of the step linearized about a straight track (no turn), where the model
// splits into three filters of two states each: (x, vx), (y, vy) and (heading, turn), each with
// F = [[1, 1], [0, d]] and its noise entering through g = [1, d] (d = 1 for a position axis, the
// turn damping for the heading), and the first state measured. x and y have the same F, noise and
// first covariance, so they share one covariance and one gain. The state itself still steps by the
// coordinated turn. Dropped are the couplings of the turn to the velocity's direction, which the
// 6-state extended filter carried: its 6x6 products were 40 % of a cycle, and with reports every
// cycle it corrects them away (docs/notes/speed.md compares the two filters' errors).

namespace {

// P' = F P F^T + q g g^T.
inline void predict_pair(TeammateForecast::Pair* p, double d, double q) {
  const double vv = p->vv + 2.0 * p->vr + p->rr + q;
  const double vr = d * (p->vr + p->rr) + q * d;
  const double rr = d * d * (p->rr + q);
  *p = {vv, vr, rr};
}

// Takes a measurement of the first state with noise variance r: returns the gain (k0, k1) and
// leaves the corrected covariance in *p.
inline void correct_pair(TeammateForecast::Pair* p, double r, double* k0, double* k1) {
  const double s = p->vv + r;
  *k0 = p->vv / s;
  *k1 = p->vr / s;
  *p = {r * p->vv / s, r * p->vr / s, p->rr - p->vr * p->vr / s};
}

}  // namespace

TeammateForecast::State TeammateForecast::step(const State& s) const {
  const bus::pmath::SinCos turn = bus::pmath::sin_cos(s[kTurn]);
  return step(s, turn.cos, turn.sin);
}

TeammateForecast::State TeammateForecast::step(const State& s, double c, double sn) const {
  State n = s;
  n[kVx] = c * s[kVx] - sn * s[kVy];
  n[kVy] = sn * s[kVx] + c * s[kVy];
  n[kX] = s[kX] + n[kVx];
  n[kY] = s[kY] + n[kVy];
  n[kHeading] = bus::wrap_angle(s[kHeading] + s[kTurn]);
  n[kTurn] = damping_ * s[kTurn];
  return n;
}

void TeammateForecast::propagate(State* s, uint32_t steps) const {
  steps = std::min(steps, kMaxPredictSteps);
  for (uint32_t i = 0; i < steps; ++i) {
    // A turn of exactly zero (a straight track, or the damped turn of a long gap) needs no sincos.
    const double turn = (*s)[kTurn];
    if (turn == 0.0) {
      *s = step(*s, 1.0, 0.0);
    } else {
      const bus::pmath::SinCos t = bus::pmath::sin_cos(turn);
      *s = step(*s, t.cos, t.sin);
    }
  }
}

bool TeammateForecast::update(uint32_t cycle, const bus::Pose& pose, double speed) {
  if (!finite_pose(pose) || !std::isfinite(speed)) return false;
  const double rp = position_noise_ * position_noise_;
  const double rh = heading_noise_ * heading_noise_;
  if (!has_track_) {
    const double h = bus::wrap_angle(pose.heading);
    const bus::pmath::SinCos sc = bus::pmath::sin_cos(h);
    x_ = {pose.x, pose.y, speed * sc.cos, speed * sc.sin, h, 0.0};
    position_cov_ = {rp, 0.0, kInitialVelocityStd * kInitialVelocityStd};
    heading_cov_ = {rh, 0.0, kInitialTurnStd * kInitialTurnStd};
    has_track_ = true;
    last_cycle_ = cycle;
    return true;
  }
  if (cycle <= last_cycle_) return false;
  const uint32_t steps = std::min(cycle - last_cycle_, kMaxPredictSteps);
  propagate(&x_, steps);
  const double qv = velocity_noise_ * velocity_noise_;
  const double qt = turn_noise_ * turn_noise_;
  for (uint32_t i = 0; i < steps; ++i) {
    predict_pair(&position_cov_, 1.0, qv);
    predict_pair(&heading_cov_, damping_, qt);
  }

  const double ex = pose.x - x_[kX];
  const double ey = pose.y - x_[kY];
  const double error = std::sqrt(ex * ex + ey * ey);
  errors_.add(error);
  if (steps > 1) gap_errors_.add(error);

  double kp0 = 0.0;
  double kp1 = 0.0;
  correct_pair(&position_cov_, rp, &kp0, &kp1);
  double kh0 = 0.0;
  double kh1 = 0.0;
  correct_pair(&heading_cov_, rh, &kh0, &kh1);
  const double eh = bus::wrap_angle(pose.heading - x_[kHeading]);
  x_[kX] += kp0 * ex;
  x_[kVx] += kp1 * ex;
  x_[kY] += kp0 * ey;
  x_[kVy] += kp1 * ey;
  x_[kHeading] = bus::wrap_angle(x_[kHeading] + kh0 * eh);
  x_[kTurn] += kh1 * eh;
  last_cycle_ = cycle;
  return true;
}

bus::Pose TeammateForecast::predict(uint32_t cycle) const {
  if (!has_track_) return {};
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, cycle - last_cycle_);
  return {s[kX], s[kY], s[kHeading]};
}

bus::Point TeammateForecast::expected_velocity(uint32_t cycle) const {
  if (!has_track_) return {};
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, cycle - last_cycle_);
  const State n = step(s);
  return {n[kVx], n[kVy]};
}

double TeammateForecast::expected_heading(uint32_t cycle) const {
  if (!has_track_) return 0.0;
  State s = x_;
  if (cycle > last_cycle_) propagate(&s, cycle - last_cycle_);
  return bus::wrap_angle(s[kHeading] + s[kTurn]);  // step(s)[kHeading], without its sincos
}

double TeammateForecast::expected_speed() const {
  if (!has_track_) return 0.0;
  const bus::pmath::SinCos h = bus::pmath::sin_cos(x_[kHeading]);
  const double along = x_[kVx] * h.cos + x_[kVy] * h.sin;
  const double speed = std::sqrt(x_[kVx] * x_[kVx] + x_[kVy] * x_[kVy]);
  return along < 0.0 ? -speed : speed;
}

double TeammateForecast::turn_rate() const { return has_track_ ? x_[kTurn] : 0.0; }

double TeammateForecast::travel_angle() const {
  if (!has_track_ || (x_[kVx] == 0.0 && x_[kVy] == 0.0)) return 0.0;
  return bus::wrap_angle(bus::pmath::atan2(x_[kVy], x_[kVx]) - x_[kHeading]);
}

}  // namespace pursuit::agents
