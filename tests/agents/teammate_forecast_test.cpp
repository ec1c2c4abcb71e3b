#include "agents/teammate_forecast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "agents/chaser_params.hpp"
#include "bus/random.hpp"
#include "tests/support/coop_scenarios.hpp"

namespace pursuit::agents {
namespace {

using coop_test::ctrv_track;
using coop_test::TrackPoint;

double position_error(const bus::Pose& a, const bus::Pose& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

TEST(TeammateForecastTest, ErrorStatsSumUp) {
  ForecastErrorStats s;
  EXPECT_EQ(s.mean(), 0.0);
  EXPECT_EQ(s.rms(), 0.0);
  s.add(3.0);
  s.add(4.0);
  EXPECT_EQ(s.count, 2u);
  EXPECT_DOUBLE_EQ(s.mean(), 3.5);
  EXPECT_DOUBLE_EQ(s.rms(), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  ForecastErrorStats t;
  t.add(10.0);
  s.merge(t);
  EXPECT_EQ(s.count, 3u);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_DOUBLE_EQ(s.mean(), 17.0 / 3.0);
}

TEST(TeammateForecastTest, NoTrackUntilTheFirstReport) {
  TeammateForecast f;
  EXPECT_FALSE(f.has_track());
  const bus::Pose p = f.predict(5);
  EXPECT_EQ(p.x, 0.0);
  EXPECT_EQ(p.y, 0.0);
  EXPECT_TRUE(f.update(3, {1.0, 2.0, 0.5}, 1.5));
  EXPECT_TRUE(f.has_track());
  EXPECT_EQ(f.last_cycle(), 3u);
  EXPECT_EQ(f.error_stats().count, 0u);  // nothing predicted before the first report
}

TEST(TeammateForecastTest, StraightTrackIsPredictedWithinBounds) {
  const auto track = ctrv_track({100.0, 50.0, 0.3}, 2.5, 0.0, 60);
  TeammateForecast f;
  for (uint32_t c = 0; c < 40; ++c) {
    if (c >= 3) {
      // One step ahead, after a short warm-up.
      EXPECT_LT(position_error(f.predict(c), track[c].pose), 1e-3) << "cycle " << c;
    }
    ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  }
  // Twenty cycles ahead without any report.
  EXPECT_LT(position_error(f.predict(59), track[59].pose), 1e-2);
  EXPECT_NEAR(f.expected_speed(), 2.5, 0.01);
  EXPECT_NEAR(f.turn_rate(), 0.0, 0.01);
  EXPECT_NEAR(f.expected_heading(39), 0.3, 0.01);
  const bus::Point v = f.expected_velocity(39);
  EXPECT_NEAR(v.x, 2.5 * std::cos(0.3), 0.02);
  EXPECT_NEAR(v.y, 2.5 * std::sin(0.3), 0.02);
  EXPECT_LT(f.error_stats().max, 2.5);  // even the first prediction misses by less than a step
  EXPECT_LT(f.error_stats().rms(), 0.5);
}

TEST(TeammateForecastTest, TurningTrackIsPredictedWithinBounds) {
  // 0.12 rad per cycle: the heading crosses +-pi several times over the track.
  const auto track = ctrv_track({0.0, 0.0, 2.5}, 3.0, 0.12, 120);
  CooperationParams params;
  params.forecast_turn_damping = 1.0;  // a constant-turn model for a constant-turn track
  TeammateForecast f(params);
  for (uint32_t c = 0; c < 100; ++c) {
    if (c >= 10) {
      EXPECT_LT(position_error(f.predict(c), track[c].pose), 1e-3) << "cycle " << c;
    }
    ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  }
  EXPECT_NEAR(f.turn_rate(), 0.12, 0.005);
  EXPECT_NEAR(bus::wrap_angle(f.expected_heading(99) - track[99].pose.heading), 0.12, 0.01);
  // Five cycles ahead: the forecast follows the arc; a straight-line guess would miss by metres.
  const double arc_error = position_error(f.predict(104), track[104].pose);
  EXPECT_LT(arc_error, 0.01);
  const double straight_guess_error =
      position_error({track[99].pose.x + 5 * 3.0 * std::cos(track[99].pose.heading),
                      track[99].pose.y + 5 * 3.0 * std::sin(track[99].pose.heading), 0.0},
                     track[104].pose);
  EXPECT_GT(straight_guess_error, 1.0);
  EXPECT_GT(straight_guess_error, 10.0 * arc_error);
}

TEST(TeammateForecastTest, DampedTurnStaysCloseOnATurningTrack) {
  // The default model lets the turn rate fade in predictions (chasers turn in short bursts);
  // one step ahead it must still be close on a steady turn.
  const auto track = ctrv_track({0.0, 0.0, 0.0}, 3.0, 0.12, 80);
  TeammateForecast f;
  ForecastErrorStats late;
  for (uint32_t c = 0; c < 80; ++c) {
    if (c >= 10) late.add(position_error(f.predict(c), track[c].pose));
    ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  }
  // Measured: about 0.07 (the fading turn rate undershoots a steady turn by design).
  EXPECT_LT(late.max, 0.1);
}

TEST(TeammateForecastTest, MissingReportsArePredicted) {
  const auto track = ctrv_track({-20.0, 10.0, -1.0}, 2.0, 0.05, 40);
  CooperationParams params;
  params.forecast_turn_damping = 1.0;
  TeammateForecast f(params);
  for (uint32_t c = 0; c < 20; ++c) ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  // Reports of cycles 20..24 are lost: the forecast stands in for them.
  for (uint32_t c = 20; c < 25; ++c) {
    EXPECT_LT(position_error(f.predict(c), track[c].pose), 0.1) << "cycle " << c;
  }
  const uint64_t before = f.error_stats().count;
  EXPECT_EQ(f.gap_error_stats().count, 0u);
  ASSERT_TRUE(f.update(25, track[25].pose, track[25].speed));
  EXPECT_EQ(f.error_stats().count, before + 1);
  EXPECT_EQ(f.gap_error_stats().count, 1u);
  EXPECT_LT(f.gap_error_stats().max, 0.2);
  EXPECT_LT(position_error(f.predict(26), track[26].pose), 0.05);
}

TEST(TeammateForecastTest, ChaserLikeTrackWithLostReportsBeatsHoldingTheLastReport) {
  // A chaser's motion: the Simple Action Set with the world's kinematics, each move held for 1..5
  // cycles; the reports of two cycles in five are lost; a report's speed is that of the move that
  // led to its pose. Measured with the defaults: mean error 1.68 units on the lost cycles against
  // 2.61 for "still where it last reported" (and 2.37 for a speed-along-heading model).
  bus::Rng rng(99);
  bus::Pose truth{300.0, 300.0, 0.0};
  coop_test::ChaserKinematics move;
  uint32_t hold = 0;
  TeammateForecast f;
  bus::Pose last_report;
  double last_speed = 0.0;  // a report carries the speed of the move that led to its pose
  ForecastErrorStats forecast;
  ForecastErrorStats naive;
  for (uint32_t c = 0; c < 4000; ++c) {
    if (hold == 0) {
      move = coop_test::chaser_move(static_cast<int>(rng.below(bus::kSimpleMoveCount)));
      hold = 1 + rng.below(5);
    }
    if (c % 5 >= 3 && f.has_track()) {
      forecast.add(position_error(f.predict(c), truth));
      naive.add(position_error(last_report, truth));
    } else {
      ASSERT_TRUE(f.update(c, truth, last_speed));
      last_report = truth;
    }
    truth.heading = bus::wrap_angle(truth.heading + move.turn);
    truth.x += move.speed * std::cos(truth.heading + move.slip);
    truth.y += move.speed * std::sin(truth.heading + move.slip);
    last_speed = move.speed;
    hold--;
  }
  EXPECT_LT(forecast.mean(), 1.8);
  EXPECT_LT(forecast.mean(), 0.7 * naive.mean());
  EXPECT_EQ(f.gap_error_stats().count, 799u);  // every report after a loss
}

TEST(TeammateForecastTest, DiagonalBackwardMoveIsLearnedFromPositions) {
  const coop_test::ChaserKinematics left_back = coop_test::chaser_move(5);
  const auto track = ctrv_track({0.0, 0.0, 0.4}, left_back.speed, 0.0, 40, left_back.slip);
  TeammateForecast f;
  for (uint32_t c = 0; c < 30; ++c) ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  EXPECT_NEAR(f.travel_angle(), 3.0 * bus::kPi / 4.0, 0.01);
  EXPECT_NEAR(f.expected_speed(), -2.5, 0.01);
  EXPECT_LT(position_error(f.predict(39), track[39].pose), 0.1);
  const bus::Point v = f.expected_velocity(29);
  EXPECT_NEAR(std::atan2(v.y, v.x), bus::wrap_angle(0.4 + 3.0 * bus::kPi / 4.0), 0.01);
}

TEST(TeammateForecastTest, BackwardMotionIsPredicted) {
  const auto track = ctrv_track({0.0, 0.0, 1.0}, -1.5, 0.0, 20);
  TeammateForecast f;
  for (uint32_t c = 0; c < 15; ++c) ASSERT_TRUE(f.update(c, track[c].pose, track[c].speed));
  EXPECT_LT(position_error(f.predict(19), track[19].pose), 0.05);
  EXPECT_NEAR(f.expected_speed(), -1.5, 0.01);
  EXPECT_NEAR(f.expected_heading(14), 1.0, 0.01);  // moving backwards does not turn it round
}

TEST(TeammateForecastTest, PredictDoesNotChangeTheFilter) {
  const auto track = ctrv_track({0.0, 0.0, 0.0}, 2.0, 0.1, 10);
  TeammateForecast f;
  for (uint32_t c = 0; c < 10; ++c) f.update(c, track[c].pose, track[c].speed);
  const bus::Pose a = f.predict(15);
  f.predict(500);
  f.expected_velocity(30);
  const bus::Pose b = f.predict(15);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.heading, b.heading);
  EXPECT_EQ(f.last_cycle(), 9u);
  // At or before the last report, the prediction is the filtered pose of that report.
  EXPECT_LT(position_error(f.predict(9), track[9].pose), 0.01);
  EXPECT_LT(position_error(f.predict(2), track[9].pose), 0.01);
}

TEST(TeammateForecastTest, RejectsBadAndOutOfOrderReports) {
  TeammateForecast f;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(f.update(0, {nan, 0.0, 0.0}, 1.0));
  EXPECT_FALSE(f.has_track());
  EXPECT_TRUE(f.update(5, {0.0, 0.0, 0.0}, 1.0));
  EXPECT_FALSE(f.update(5, {1.0, 0.0, 0.0}, 1.0));  // same cycle again
  EXPECT_FALSE(f.update(4, {1.0, 0.0, 0.0}, 1.0));  // older
  EXPECT_FALSE(f.update(6, {1.0, 0.0, 0.0}, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(f.last_cycle(), 5u);
  EXPECT_TRUE(f.update(6, {1.0, 0.0, 0.0}, 1.0));
}

TEST(TeammateForecastTest, ResetForgetsTheTrackButKeepsStatistics) {
  const auto track = ctrv_track({0.0, 0.0, 0.0}, 2.0, 0.0, 10);
  TeammateForecast f;
  for (uint32_t c = 0; c < 10; ++c) f.update(c, track[c].pose, track[c].speed);
  const uint64_t count = f.error_stats().count;
  EXPECT_EQ(count, 9u);
  f.reset();
  EXPECT_FALSE(f.has_track());
  EXPECT_EQ(f.error_stats().count, count);
  // A new round starts again at cycle 0.
  EXPECT_TRUE(f.update(0, {50.0, 50.0, 1.0}, 0.0));
  EXPECT_EQ(f.error_stats().count, count);
  f.clear_stats();
  EXPECT_EQ(f.error_stats().count, 0u);
}

TEST(TeammateForecastTest, HugeGapDoesNotStall) {
  TeammateForecast f;
  f.update(0, {0.0, 0.0, 0.0}, 1.0);
  const bus::Pose p = f.predict(4'000'000'000u);
  EXPECT_TRUE(std::isfinite(p.x));
}

}  // namespace
}  // namespace pursuit::agents

namespace pursuit::agents {
namespace {

TEST(CooperationParamsTest, KeysAreUniqueAndDefaultsValid) {
  CooperationParams params;
  EXPECT_EQ(params.check(), "");
  coop_test::KeyRecorder keys;
  params.visit(keys);
  EXPECT_EQ(keys.keys.size(), 10u);
  EXPECT_TRUE(keys.duplicates().empty());
  EXPECT_TRUE(keys.out_of_range.empty());
  // They share the [chaser] section with ChaserParams: no key may be listed twice there.
  ChaserParams chaser;
  coop_test::KeyRecorder all;
  chaser.visit(all);
  EXPECT_TRUE(all.duplicates().empty()) << all.duplicates().front();
  for (const std::string& k : keys.keys) {
    EXPECT_NE(std::find(all.keys.begin(), all.keys.end(), k), all.keys.end()) << k;
  }
}

TEST(CooperationParamsTest, BadValuesNameTheKey) {
  CooperationParams params;
  params.forecast_turn_damping = 1.5;
  EXPECT_NE(params.check().find("chaser.forecast_turn_damping"), std::string::npos);
  params = {};
  params.forecast_position_noise = 0.0;
  EXPECT_NE(params.check().find("chaser.forecast_position_noise"), std::string::npos);
  params = {};
  params.formation_weight = std::numeric_limits<double>::infinity();
  EXPECT_NE(params.check().find("chaser.formation_weight"), std::string::npos);
  params = {};
  params.peer_deadline_ms = 0;
  EXPECT_NE(params.check().find("chaser.peer_deadline_ms"), std::string::npos);
}

}  // namespace
}  // namespace pursuit::agents
