#include "agents/rewards.hpp"

#include <gtest/gtest.h>

#include "agents/chaser_params.hpp"

namespace pursuit::agents {
namespace {

using bus::Contact;

// Scripted events, one per Table 1 row; every other row stays silent.
class RewardsTest : public ::testing::Test {
 protected:
  ChaserParams params_;
  RewardFacts facts_;
  RewardItems items() const { return reward_items(facts_, params_); }
};

TEST_F(RewardsTest, NothingHappeningIsZero) { EXPECT_DOUBLE_EQ(items().total(), 0.0); }

TEST_F(RewardsTest, SingleHitTheWall) {
  facts_.wall_contact = Contact::kFirst;
  EXPECT_DOUBLE_EQ(items().hit_wall, -0.3);
  EXPECT_DOUBLE_EQ(items().total(), -0.3);
}

TEST_F(RewardsTest, RepeatedlyHitTheWall) {
  facts_.wall_contact = Contact::kRepeated;
  EXPECT_DOUBLE_EQ(items().hit_wall_repeated, -0.2);
  EXPECT_DOUBLE_EQ(items().total(), -0.2);
}

TEST_F(RewardsTest, SolvedFromHitTheWall) {
  facts_.wall_contact = Contact::kFreed;
  EXPECT_DOUBLE_EQ(items().wall_freed, 0.1);
  EXPECT_DOUBLE_EQ(items().total(), 0.1);
}

TEST_F(RewardsTest, SingleHitTeammate) {
  facts_.teammate_contact = Contact::kFirst;
  EXPECT_DOUBLE_EQ(items().hit_teammate, -0.3);
  EXPECT_DOUBLE_EQ(items().total(), -0.3);
}

TEST_F(RewardsTest, RepeatedlyHitTeammate) {
  facts_.teammate_contact = Contact::kRepeated;
  EXPECT_DOUBLE_EQ(items().hit_teammate_repeated, -0.2);
  EXPECT_DOUBLE_EQ(items().total(), -0.2);
}

TEST_F(RewardsTest, SolvedFromHitTeammates) {
  facts_.teammate_contact = Contact::kFreed;
  EXPECT_DOUBLE_EQ(items().teammate_freed, 0.1);
  EXPECT_DOUBLE_EQ(items().total(), 0.1);
}

TEST_F(RewardsTest, LostTarget) {
  facts_.saw_target_before = true;
  EXPECT_DOUBLE_EQ(items().lost_target, -0.2);
  EXPECT_DOUBLE_EQ(items().total(), -0.2);
}

TEST_F(RewardsTest, FindTheTarget) {
  facts_.sees_target = true;
  EXPECT_DOUBLE_EQ(items().found_target, 0.2);
  EXPECT_DOUBLE_EQ(items().total(), 0.2);
}

TEST_F(RewardsTest, KeepingTheTargetInSightIsNeitherLostNorFound) {
  facts_.saw_target_before = facts_.sees_target = true;
  EXPECT_DOUBLE_EQ(items().total(), 0.0);
}

TEST_F(RewardsTest, CloseToTheTargetPaysPerUnit) {
  facts_.distance_known_before = facts_.distance_known = true;
  facts_.distance_before = 100.0;
  facts_.distance = 95.0;
  EXPECT_NEAR(items().closer, 0.05, 1e-12);
  facts_.distance = 110.0;  // falling behind costs the same per unit
  EXPECT_NEAR(items().closer, -0.1, 1e-12);
  facts_.distance_known_before = false;  // no previous distance: nothing to compare
  EXPECT_DOUBLE_EQ(items().closer, 0.0);
}

TEST_F(RewardsTest, SolelySeizeTheObject) {
  facts_.captured = true;
  facts_.self_captor = true;
  EXPECT_DOUBLE_EQ(items().seize, 3.0);
  EXPECT_DOUBLE_EQ(items().team_victory, 0.0);
  EXPECT_DOUBLE_EQ(items().total(), 3.0);
}

TEST_F(RewardsTest, TeamVictoryFallsWithTheNonCaptorsDistance) {
  facts_.captured = true;
  facts_.distance_known = true;
  facts_.distance = 20.0;
  EXPECT_NEAR(items().team_victory, 3.0 - 0.05 * 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(items().seize, 0.0);
  facts_.distance = 40.0;
  EXPECT_NEAR(items().team_victory, 1.0, 1e-12);
  facts_.distance = 500.0;  // too far to have helped
  EXPECT_DOUBLE_EQ(items().team_victory, 0.0);
  facts_.distance_known = false;
  EXPECT_DOUBLE_EQ(items().team_victory, 0.0);
}

TEST_F(RewardsTest, RowsThatFireTogetherAdd) {
  facts_.wall_contact = Contact::kFirst;
  facts_.teammate_contact = Contact::kFreed;
  facts_.sees_target = true;
  EXPECT_NEAR(reward(facts_, params_), -0.3 + 0.1 + 0.2, 1e-12);
}

TEST_F(RewardsTest, EveryRowIsItsOwnKey) {
  params_.hit_wall = -1.0;
  params_.found_target = 0.7;
  facts_.wall_contact = Contact::kFirst;
  facts_.sees_target = true;
  EXPECT_NEAR(reward(facts_, params_), -0.3, 1e-12);
}

TEST_F(RewardsTest, ProximityReadingPaysForBeingClose) {
  params_.close_reward = "proximity";
  params_.close_max_distance = 200.0;
  facts_.distance_known = true;
  facts_.distance = 50.0;
  EXPECT_DOUBLE_EQ(items().closer, 0.01 * 150.0);  // no previous distance needed
  facts_.distance = 250.0;
  EXPECT_DOUBLE_EQ(items().closer, 0.0);  // beyond the maximum: nothing, never negative
  facts_.distance_known = false;
  EXPECT_DOUBLE_EQ(items().closer, 0.0);
}

TEST_F(RewardsTest, LiteralTeamVictoryGrowsWithDistance) {
  params_.team_victory_reading = "literal";
  facts_.captured = true;
  facts_.distance_known = true;
  facts_.distance = 80.0;
  EXPECT_DOUBLE_EQ(items().team_victory, 0.05 * 80.0);
  facts_.self_captor = true;
  EXPECT_DOUBLE_EQ(items().team_victory, 0.0);
  EXPECT_DOUBLE_EQ(items().seize, 3.0);
}

}  // namespace
}  // namespace pursuit::agents
