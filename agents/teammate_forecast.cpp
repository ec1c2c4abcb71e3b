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

// The filter's algebra is written out over the structure of its matrices, skipping only products
// with exact structural zeros and ones, and summing in the order the original dense Eigen
// expressions did (tests/agents/teammate_forecast_test.cpp holds that reference and checks every
// double against it): the forecasts, and so every run's results, are bit for bit those of
// f * P * f^T + g * Q * g^T and the Joseph form, at a fraction of the cost. Of those expressions
// assigned back to P, Eigen summed the left factor's 6-term products in sequence and the right
// factor's as a tree, (t0 + (t1 + t2)) + (t3 + (t4 + t5)), and the 3-term noise products as
// t0 + (t1 + t2); the gain's 3-term products went in sequence.

namespace {

// The step's Jacobian F, by its non-trivial entries: the rows of x and y are e_x + row vx and
// e_y + row vy; heading' = heading + turn; turn' = damping * turn.
struct Jacobian {
  double c, s, ms;   // cos, sin, -sin of the turn
  double vx, mvy;    // the rotated velocity (x, -y)
  double damping;
};

// o = F u, each row's 6 terms summed in sequence (the left factor of F P F^T).
inline void apply_f_sequence(const Jacobian& f, const double* u, double* o) {
  o[0] = ((u[0] + f.c * u[2]) + f.ms * u[3]) + f.mvy * u[5];
  o[1] = ((u[1] + f.s * u[2]) + f.c * u[3]) + f.vx * u[5];
  o[2] = (f.c * u[2] + f.ms * u[3]) + f.mvy * u[5];
  o[3] = (f.s * u[2] + f.c * u[3]) + f.vx * u[5];
  o[4] = u[4] + u[5];
  o[5] = f.damping * u[5];
}

// o = F u, each row's 6 terms summed as a tree (the right factor of F P F^T).
inline void apply_f_tree(const Jacobian& f, const double* u, double* o) {
  o[0] = (u[0] + f.c * u[2]) + (f.ms * u[3] + f.mvy * u[5]);
  o[1] = (u[1] + f.s * u[2]) + (f.c * u[3] + f.vx * u[5]);
  o[2] = f.c * u[2] + (f.ms * u[3] + f.mvy * u[5]);
  o[3] = f.s * u[2] + (f.c * u[3] + f.vx * u[5]);
  o[4] = u[4] + u[5];
  o[5] = f.damping * u[5];
}

// I - K H by its columns x, y and heading (a[j] = row j); its other columns are those of I.
using Gain = double[6][3];

// o = (I - K H) u, 6 terms per row in sequence (the left factor of the Joseph form).
inline void apply_ikh_sequence(const Gain& a, const double* u, double* o) {
  o[0] = (a[0][0] * u[0] + a[0][1] * u[1]) + a[0][2] * u[4];
  o[1] = (a[1][0] * u[0] + a[1][1] * u[1]) + a[1][2] * u[4];
  o[2] = ((a[2][0] * u[0] + a[2][1] * u[1]) + u[2]) + a[2][2] * u[4];
  o[3] = ((a[3][0] * u[0] + a[3][1] * u[1]) + u[3]) + a[3][2] * u[4];
  o[4] = (a[4][0] * u[0] + a[4][1] * u[1]) + a[4][2] * u[4];
  o[5] = ((a[5][0] * u[0] + a[5][1] * u[1]) + a[5][2] * u[4]) + u[5];
}

// o = (I - K H) u, 6 terms per row as a tree (the right factor of the Joseph form).
inline void apply_ikh_tree(const Gain& a, const double* u, double* o) {
  o[0] = (a[0][0] * u[0] + a[0][1] * u[1]) + a[0][2] * u[4];
  o[1] = (a[1][0] * u[0] + a[1][1] * u[1]) + a[1][2] * u[4];
  o[2] = (a[2][0] * u[0] + (a[2][1] * u[1] + u[2])) + a[2][2] * u[4];
  o[3] = (a[3][0] * u[0] + a[3][1] * u[1]) + (u[3] + a[3][2] * u[4]);
  o[4] = (a[4][0] * u[0] + a[4][1] * u[1]) + a[4][2] * u[4];
  o[5] = (a[5][0] * u[0] + a[5][1] * u[1]) + (a[5][2] * u[4] + u[5]);
}

}  // namespace

TeammateForecast::State TeammateForecast::step(const State& s) const {
  return step(s, std::cos(s[kTurn]), std::sin(s[kTurn]));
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

void TeammateForecast::propagate(State* s, Cov* p, uint32_t steps) const {
  steps = std::min(steps, kMaxPredictSteps);
  const double qv = velocity_noise_ * velocity_noise_;
  const double qt = turn_noise_ * turn_noise_;
  for (uint32_t i = 0; i < steps; ++i) {
    const double c = std::cos((*s)[kTurn]);
    const double sn = std::sin((*s)[kTurn]);
    if (p != nullptr) {
      Jacobian f;
      f.c = c;
      f.s = sn;
      f.ms = -sn;
      f.vx = c * (*s)[kVx] - sn * (*s)[kVy];
      f.mvy = -(sn * (*s)[kVx] + c * (*s)[kVy]);
      f.damping = damping_;
      // The noise is a change of move within the step, so it reaches the position of the same
      // step: it enters through F's velocity and turn columns g0, g1, g2 (P += G Q G^T).
      const double g0[6] = {c, sn, c, sn, 0.0, 0.0};
      const double g1[6] = {f.ms, c, f.ms, c, 0.0, 0.0};
      const double g2[6] = {f.mvy, f.vx, f.mvy, f.vx, 1.0, damping_};
      double fp[6][6];  // fp[j] = column j of F P
      for (int j = 0; j < 6; ++j) apply_f_sequence(f, p->data() + 6 * j, fp[j]);
      Cov next;
      for (int r = 0; r < 6; ++r) {
        const double row[6] = {fp[0][r], fp[1][r], fp[2][r], fp[3][r], fp[4][r], fp[5][r]};
        double fpf[6];  // row r of F P F^T
        apply_f_tree(f, row, fpf);
        const double a0 = g0[r] * qv;
        const double a1 = g1[r] * qv;
        const double a2 = g2[r] * qt;
        for (int j = 0; j < 4; ++j) next(r, j) = fpf[j] + (a0 * g0[j] + (a1 * g1[j] + a2 * g2[j]));
        next(r, 4) = fpf[4] + a2;
        next(r, 5) = fpf[5] + a2 * damping_;
      }
      *p = next;
    }
    *s = step(*s, c, sn);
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

  // The measurement H selects x, y and heading.
  constexpr int kMeasured[3] = {kX, kY, kHeading};
  const double r[3] = {position_noise_ * position_noise_, position_noise_ * position_noise_,
                       heading_noise_ * heading_noise_};
  const double innovation[3] = {pose.x - x_[kX], pose.y - x_[kY],
                                bus::wrap_angle(pose.heading - x_[kHeading])};
  Eigen::Matrix3d s;  // H P H^T + R
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) s(a, b) = p_(kMeasured[a], kMeasured[b]);
    s(a, a) += r[a];
  }
  const Eigen::Matrix3d s_inv = s.inverse();
  double k[6][3];  // K = P H^T S^-1
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 3; ++j) {
      k[i][j] = (p_(i, kX) * s_inv(0, j) + p_(i, kY) * s_inv(1, j)) + p_(i, kHeading) * s_inv(2, j);
    }
  }
  for (int i = 0; i < 6; ++i) {
    x_[i] += (k[i][0] * innovation[0] + k[i][1] * innovation[1]) + k[i][2] * innovation[2];
  }
  x_[kHeading] = bus::wrap_angle(x_[kHeading]);
  // Joseph form, P = (I - K H) P (I - K H)^T + K R K^T: stays symmetric and positive definite
  // with near-exact reports.
  Gain ikh;  // columns x, y, heading of I - K H
  for (int i = 0; i < 6; ++i) {
    for (int a = 0; a < 3; ++a) ikh[i][a] = (i == kMeasured[a] ? 1.0 : 0.0) - k[i][a];
  }
  double ip[6][6];  // ip[j] = column j of (I - K H) P
  for (int j = 0; j < 6; ++j) apply_ikh_sequence(ikh, p_.data() + 6 * j, ip[j]);
  Cov next;
  for (int i = 0; i < 6; ++i) {
    const double row[6] = {ip[0][i], ip[1][i], ip[2][i], ip[3][i], ip[4][i], ip[5][i]};
    double ipi[6];  // row i of (I - K H) P (I - K H)^T
    apply_ikh_tree(ikh, row, ipi);
    const double kr0 = k[i][0] * r[0];
    const double kr1 = k[i][1] * r[1];
    const double kr2 = k[i][2] * r[2];
    for (int j = 0; j < 6; ++j) next(i, j) = ipi[j] + (kr0 * k[j][0] + (kr1 * k[j][1] + kr2 * k[j][2]));
  }
  p_ = next;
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
  return bus::wrap_angle(s[kHeading] + s[kTurn]);  // step(s)[kHeading], without its sincos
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
