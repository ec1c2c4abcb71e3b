// The teammate filter's structured algebra must give exactly the doubles of the dense Eigen
// filter it replaced (results are byte-identical across versions): here is that filter, verbatim,
// run beside TeammateForecast on random tracks with gaps, and every output compared bit for bit.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Dense>

#include "agents/teammate_forecast.hpp"
#include "bus/random.hpp"

namespace pursuit::agents {
namespace {

// The filter as it was written with dense 6x6 Eigen products (the reference).
class DenseForecast {
 public:
  explicit DenseForecast(const CooperationParams& params)
      : velocity_noise_(params.forecast_velocity_noise),
        turn_noise_(params.forecast_turn_noise),
        position_noise_(params.forecast_position_noise),
        heading_noise_(params.forecast_heading_noise),
        damping_(params.forecast_turn_damping) {}

  bool update(uint32_t cycle, const bus::Pose& pose, double speed, double* error) {
    if (!has_track_) {
      const double h = bus::wrap_angle(pose.heading);
      x_ << pose.x, pose.y, speed * std::cos(h), speed * std::sin(h), h, 0.0;
      p_ = Cov::Zero();
      p_(kX, kX) = position_noise_ * position_noise_;
      p_(kY, kY) = position_noise_ * position_noise_;
      p_(kVx, kVx) = 3.0 * 3.0;
      p_(kVy, kVy) = 3.0 * 3.0;
      p_(kHeading, kHeading) = heading_noise_ * heading_noise_;
      p_(kTurn, kTurn) = 0.5 * 0.5;
      has_track_ = true;
      last_cycle_ = cycle;
      return true;
    }
    if (cycle <= last_cycle_) return false;
    propagate(&x_, &p_, cycle - last_cycle_);
    *error = std::hypot(x_[kX] - pose.x, x_[kY] - pose.y);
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
    const Cov ikh = Cov::Identity() - k * h;
    p_ = ikh * p_ * ikh.transpose() + k * r.asDiagonal() * k.transpose();
    last_cycle_ = cycle;
    return true;
  }
  bus::Pose predict(uint32_t cycle) const {
    State s = x_;
    if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
    return {s[kX], s[kY], s[kHeading]};
  }
  double expected_heading(uint32_t cycle) const {
    State s = x_;
    if (cycle > last_cycle_) propagate(&s, nullptr, cycle - last_cycle_);
    return step(s)[kHeading];
  }

 private:
  using State = Eigen::Matrix<double, 6, 1>;
  using Cov = Eigen::Matrix<double, 6, 6>;
  enum : int { kX = 0, kY = 1, kVx = 2, kVy = 3, kHeading = 4, kTurn = 5 };

  State step(const State& s) const {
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
  Cov jacobian(const State& s) const {
    const double c = std::cos(s[kTurn]);
    const double sn = std::sin(s[kTurn]);
    const double vx = c * s[kVx] - sn * s[kVy];
    const double vy = sn * s[kVx] + c * s[kVy];
    Cov f = Cov::Identity();
    f(kVx, kVx) = c;
    f(kVx, kVy) = -sn;
    f(kVx, kTurn) = -vy;
    f(kVy, kVx) = sn;
    f(kVy, kVy) = c;
    f(kVy, kTurn) = vx;
    f.row(kX) += f.row(kVx);
    f.row(kY) += f.row(kVy);
    f(kHeading, kTurn) = 1.0;
    f(kTurn, kTurn) = damping_;
    return f;
  }
  void propagate(State* s, Cov* p, uint32_t steps) const {
    steps = std::min<uint32_t>(steps, 4096);
    for (uint32_t i = 0; i < steps; ++i) {
      if (p != nullptr) {
        const Cov f = jacobian(*s);
        Eigen::Matrix<double, 6, 3> g;
        g.col(0) = f.col(kVx);
        g.col(1) = f.col(kVy);
        g.col(2) = f.col(kTurn);
        const Eigen::Vector3d q(velocity_noise_ * velocity_noise_,
                                velocity_noise_ * velocity_noise_, turn_noise_ * turn_noise_);
        *p = f * (*p) * f.transpose() + g * q.asDiagonal() * g.transpose();
      }
      *s = step(*s);
    }
  }

  double velocity_noise_, turn_noise_, position_noise_, heading_noise_, damping_;
  bool has_track_ = false;
  uint32_t last_cycle_ = 0;
  State x_ = State::Zero();
  Cov p_ = Cov::Identity();
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A teammate's random walk of simple moves and turns (reports exact or noisy, some missing).
void expect_exactly_the_dense_filter(const CooperationParams& params, uint64_t seed) {
  bus::Rng rng(seed);
  TeammateForecast fast(params);
  DenseForecast dense(params);
  bus::Pose pose{rng.uniform(0.0, 600.0), rng.uniform(0.0, 600.0), rng.uniform(-3.0, 3.0)};
  double speed = 2.5;
  uint64_t errors = 0;
  double error_sum = 0.0;
  for (uint32_t cycle = 0; cycle < 400; ++cycle) {
    const uint64_t move = rng.below(5);
    if (move == 0) pose.heading = bus::wrap_angle(pose.heading + 0.5236);
    if (move == 1) pose.heading = bus::wrap_angle(pose.heading - 0.5236);
    speed = move == 2 ? -1.25 : (move == 3 ? 0.0 : 2.5);
    pose.x += speed * std::cos(pose.heading) + (seed % 2 ? rng.uniform(-0.3, 0.3) : 0.0);
    pose.y += speed * std::sin(pose.heading);
    if (rng.uniform() < 0.2) continue;  // a report that never came
    double error = 0.0;
    ASSERT_EQ(fast.update(cycle, pose, speed), dense.update(cycle, pose, speed, &error));
    if (fast.error_stats().count > errors) {
      errors = fast.error_stats().count;
      error_sum += error;
      ASSERT_TRUE(same_bits(fast.error_stats().sum, error_sum)) << "cycle " << cycle;
    }
    for (uint32_t ahead : {cycle, cycle + 1, cycle + 3}) {
      const bus::Pose a = fast.predict(ahead);
      const bus::Pose b = dense.predict(ahead);
      ASSERT_TRUE(same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.heading, b.heading))
          << "seed " << seed << " cycle " << cycle << " ahead " << ahead;
      ASSERT_TRUE(same_bits(fast.expected_heading(ahead), dense.expected_heading(ahead)));
    }
  }
  EXPECT_GT(errors, 200u);
}

TEST(TeammateForecastExactTest, GivesTheDenseFiltersDoublesWithDefaultNoise) {
  for (uint64_t seed = 1; seed <= 40; ++seed) expect_exactly_the_dense_filter({}, seed);
}

TEST(TeammateForecastExactTest, GivesTheDenseFiltersDoublesWithOtherNoise) {
  CooperationParams p;
  p.forecast_velocity_noise = 1.7;
  p.forecast_turn_noise = 0.21;
  p.forecast_position_noise = 0.05;
  p.forecast_heading_noise = 0.3;
  p.forecast_turn_damping = 0.5;
  for (uint64_t seed = 100; seed <= 140; ++seed) expect_exactly_the_dense_filter(p, seed);
}

}  // namespace
}  // namespace pursuit::agents
