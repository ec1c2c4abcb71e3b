#include "world/rounds.hpp"

#include <gtest/gtest.h>

#include "bus/geometry.hpp"
#include "world/arena.hpp"
#include "world/physics.hpp"

namespace pursuit::world {
namespace {

void expect_valid_start(const WorldParams& p, const WorldState& s) {
  ASSERT_EQ(s.robot_count, p.robot_count());
  EXPECT_EQ(s.cycle, 0u);
  EXPECT_FALSE(s.round_over);
  EXPECT_EQ(s.robots[0].id, bus::kEscapeeId);
  EXPECT_EQ(s.robots[0].role, bus::Role::kEscapee);
  for (int i = 0; i < s.robot_count; ++i) {
    const bus::Point c = bus::position(s.robots[i].pose);
    EXPECT_TRUE(circle_free(p, s, i, c)) << "robot " << i;
    EXPECT_FALSE(touches_wall(p, c)) << "robot " << i;
    if (i > 0) {
      EXPECT_EQ(s.robots[i].id, i);
      EXPECT_EQ(s.robots[i].role, bus::Role::kChaser);
      EXPECT_GE(bus::distance(c, bus::position(s.robots[0].pose)), p.min_start_separation);
    }
  }
}

TEST(RoundsTest, StartPositionsAreValidInEveryRound) {
  WorldParams p;
  p.obstacles = {{100, 100, 150, 150}, {400, 50, 20, 500}};
  WorldState s;
  for (uint32_t round = 1; round <= 2000; ++round) {
    ASSERT_TRUE(start_round(p, s, round, training_start_rng(5, round)));
    EXPECT_EQ(s.round, round);
    expect_valid_start(p, s);
    if (HasFailure()) return;
  }
}

TEST(RoundsTest, StartPositionsDependOnlyOnSeedAndRound) {
  const WorldParams p;
  WorldState a;
  WorldState b;
  ASSERT_TRUE(start_round(p, a, 17, training_start_rng(3, 17)));
  ASSERT_TRUE(start_round(p, b, 16, training_start_rng(3, 16)));
  ASSERT_TRUE(start_round(p, b, 17, training_start_rng(3, 17)));
  EXPECT_EQ(state_hash(a), state_hash(b));
  ASSERT_TRUE(start_round(p, b, 17, training_start_rng(4, 17)));
  EXPECT_NE(state_hash(a), state_hash(b));
}

TEST(RoundsTest, EvaluationStreamDiffersFromTraining) {
  const WorldParams p;
  WorldState a;
  WorldState b;
  ASSERT_TRUE(start_round(p, a, 100, training_start_rng(3, 100)));
  ASSERT_TRUE(start_round(p, b, 100, evaluation_start_rng(3, 100, 0)));
  EXPECT_NE(a.robots[0].pose.x, b.robots[0].pose.x);
}

TEST(RoundsTest, StartWithTooManyRobotsForMapFails) {
  WorldParams p;
  p.arena_width = 60;
  p.arena_height = 60;
  p.chasers = 15;
  p.min_start_separation = 30;
  WorldState s;
  EXPECT_FALSE(start_round(p, s, 1, training_start_rng(1, 1)));
}

TEST(RoundsTest, StatsCountCapturesRateAndUsedSteps) {
  RoundStats stats;
  EXPECT_EQ(stats.capture_rate(), 0.0);
  stats.record(true, 120);
  stats.record(false, 500);
  stats.record(true, 80);
  stats.record(false, 500);
  EXPECT_EQ(stats.rounds, 4u);
  EXPECT_EQ(stats.captures, 2u);
  EXPECT_EQ(stats.last_capture_cycles, 80u);
  EXPECT_DOUBLE_EQ(stats.capture_rate(), 0.5);
}

}  // namespace
}  // namespace pursuit::world
