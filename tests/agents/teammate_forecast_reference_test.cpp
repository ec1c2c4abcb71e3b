// The teammate filter against two dense Eigen references run beside it on the same tracks:
// - the same model written as 6x6 products (the straight-track linearization, block diagonal in
//   (x, vx), (y, vy), (heading, turn)): the 2x2 algebra must agree with it to rounding;
// - the full coordinated-turn extended filter the project used until the 2x2 form replaced it for
//   speed: the forecasts across lost reports must stay as good as its forecasts.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "agents/teammate_forecast.hpp"
#include "bus/random.hpp"
#include "tests/support/coop_scenarios.hpp"

namespace pursuit::agents {
namespace {

// A dense filter over (x, y, vx, vy, heading, turn) with the coordinated-turn step. `extended`
// takes the step's full Jacobian (the old filter); otherwise its straight-track linearization.
class DenseForecast {
 public:
  DenseForecast(const CooperationParams& params, bool extended)
      : velocity_noise_(params.forecast_velocity_noise),
        turn_noise_(params.forecast_turn_noise),
        position_noise_(params.forecast_position_noise),
        heading_noise_(params.forecast_heading_noise),
        damping_(params.forecast_turn_damping),
        extended_(extended) {}

  bool update(uint32_t cycle, const bus::Pose& pose, double speed) {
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
    Cov f = Cov::Identity();
    if (extended_) {
      const double c = std::cos(s[kTurn]);
      const double sn = std::sin(s[kTurn]);
      f(kVx, kVx) = c;
      f(kVx, kVy) = -sn;
      f(kVx, kTurn) = -(sn * s[kVx] + c * s[kVy]);
      f(kVy, kVx) = sn;
      f(kVy, kVy) = c;
      f(kVy, kTurn) = c * s[kVx] - sn * s[kVy];
    }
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
        Eigen::Matrix<double, 6, 3> g;  // the noise enters through the velocity and turn columns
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
  bool extended_;
  bool has_track_ = false;
  uint32_t last_cycle_ = 0;
  State x_ = State::Zero();
  Cov p_ = Cov::Identity();
};

double error(const bus::Pose& a, const bus::Pose& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// A teammate's random walk of simple moves and turns (reports exact or noisy, some missing).
void expect_the_dense_linearized_filter(const CooperationParams& params, uint64_t seed) {
  bus::Rng rng(seed);
  TeammateForecast fast(params);
  DenseForecast dense(params, false);
  bus::Pose pose{rng.uniform(0.0, 600.0), rng.uniform(0.0, 600.0), rng.uniform(-3.0, 3.0)};
  for (uint32_t cycle = 0; cycle < 400; ++cycle) {
    const uint64_t move = rng.below(5);
    if (move == 0) pose.heading = bus::wrap_angle(pose.heading + 0.5236);
    if (move == 1) pose.heading = bus::wrap_angle(pose.heading - 0.5236);
    const double speed = move == 2 ? -1.25 : (move == 3 ? 0.0 : 2.5);
    pose.x += speed * std::cos(pose.heading) + (seed % 2 ? rng.uniform(-0.3, 0.3) : 0.0);
    pose.y += speed * std::sin(pose.heading);
    if (rng.uniform() < 0.2) continue;  // a report that never came
    ASSERT_EQ(fast.update(cycle, pose, speed), dense.update(cycle, pose, speed));
    for (uint32_t ahead : {cycle, cycle + 1, cycle + 3}) {
      const bus::Pose a = fast.predict(ahead);
      const bus::Pose b = dense.predict(ahead);
      ASSERT_NEAR(a.x, b.x, 1e-9) << "seed " << seed << " cycle " << cycle << " ahead " << ahead;
      ASSERT_NEAR(a.y, b.y, 1e-9) << "seed " << seed << " cycle " << cycle << " ahead " << ahead;
      ASSERT_NEAR(bus::wrap_angle(a.heading - b.heading), 0.0, 1e-9) << "seed " << seed << " cycle " << cycle;
    }
  }
}

TEST(TeammateForecastReferenceTest, IsTheDenseLinearizedFilterWithDefaultNoise) {
  for (uint64_t seed = 1; seed <= 40; ++seed) expect_the_dense_linearized_filter({}, seed);
}

TEST(TeammateForecastReferenceTest, IsTheDenseLinearizedFilterWithOtherNoise) {
  CooperationParams p;
  p.forecast_velocity_noise = 1.7;
  p.forecast_turn_noise = 0.21;
  p.forecast_position_noise = 0.05;
  p.forecast_heading_noise = 0.3;
  p.forecast_turn_damping = 0.5;
  for (uint64_t seed = 100; seed <= 140; ++seed) expect_the_dense_linearized_filter(p, seed);
}

// Chaser motion (the Simple Action Set with the world's kinematics, each move held 1..5 cycles),
// reports lost at random with probability `loss` (at least one report in 50 cycles): mean position
// error of the predictions for the lost cycles, for the filter and for the full extended filter.
struct GapErrors {
  double filter = 0.0;
  double extended = 0.0;
};
GapErrors gap_errors(double loss, uint64_t seed) {
  bus::Rng rng(seed);
  bus::Pose truth{300.0, 300.0, 0.0};
  coop_test::ChaserKinematics move;
  uint32_t hold = 0;
  TeammateForecast f;
  DenseForecast ekf({}, true);
  double last_speed = 0.0;
  ForecastErrorStats ours;
  ForecastErrorStats theirs;
  uint32_t since_report = 0;
  for (uint32_t c = 0; c < 20000; ++c) {
    if (hold == 0) {
      move = coop_test::chaser_move(static_cast<int>(rng.below(bus::kSimpleMoveCount)));
      hold = 1 + static_cast<uint32_t>(rng.below(5));
    }
    if (f.has_track() && since_report < 50 && rng.uniform() < loss) {
      ours.add(error(f.predict(c), truth));
      theirs.add(error(ekf.predict(c), truth));
      since_report++;
    } else {
      f.update(c, truth, last_speed);
      ekf.update(c, truth, last_speed);
      since_report = 0;
    }
    truth.heading = bus::wrap_angle(truth.heading + move.turn);
    truth.x += move.speed * std::cos(truth.heading + move.slip);
    truth.y += move.speed * std::sin(truth.heading + move.slip);
    last_speed = move.speed;
    hold--;
  }
  return {ours.mean(), theirs.mean()};
}

TEST(TeammateForecastReferenceTest, ForecastsLostReportsAsWellAsTheExtendedFilter) {
  // Mean error on the lost cycles, this filter vs the extended one. Measured on seed 7 when the
  // 2 % bound was set: 0.939 vs 0.940 at 5 % loss, 1.395 vs 1.401 at 20 %, 3.157 vs 3.210 at 50 %.
  // Seeds 11 and 23, run only after: 1.127 vs 1.129, 1.534 vs 1.541, 3.263 vs 3.335; and 1.038 vs
  // 1.039, 1.486 vs 1.491, 3.170 vs 3.231.
  for (uint64_t seed : {7, 11, 23}) {
    for (double loss : {0.05, 0.2, 0.5}) {
      const GapErrors e = gap_errors(loss, seed);
      const std::string key = "seed_" + std::to_string(seed) + "_loss_" + std::to_string(static_cast<int>(loss * 100));
      RecordProperty(key + "_filter", std::to_string(e.filter));
      RecordProperty(key + "_extended", std::to_string(e.extended));
      EXPECT_LT(e.filter, 1.02 * e.extended) << "seed " << seed << ", loss " << loss;
      EXPECT_GT(e.filter, 0.0);
    }
  }
}

}  // namespace
}  // namespace pursuit::agents
