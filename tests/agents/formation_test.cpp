#include "agents/formation.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace pursuit::agents {
namespace {

std::vector<bus::Point> ring(bus::Point centre, int n, double radius, double offset) {
  std::vector<bus::Point> out;
  for (int i = 0; i < n; ++i) {
    const double a = offset + bus::kTwoPi * i / n;
    out.push_back({centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)});
  }
  return out;
}

TEST(FormationTest, EvenRingHasZeroForce) {
  const bus::Point escapee{40.0, -12.0};
  for (int n = 2; n <= 7; ++n) {
    const auto chasers = ring(escapee, n, 30.0, 0.37);
    EXPECT_NEAR(formation_force(chasers.data(), n, escapee), 0.0, 1e-12) << n << " chasers";
  }
}

TEST(FormationTest, EvenAnglesAtUnequalDistancesStillHaveZeroForce) {
  // Only directions count (every chaser pulls with 1 unit), not distances.
  const bus::Point escapee{0.0, 0.0};
  auto chasers = ring(escapee, 3, 10.0, 1.0);
  chasers[1] = {chasers[1].x * 7.0, chasers[1].y * 7.0};
  EXPECT_NEAR(formation_force(chasers.data(), 3, escapee), 0.0, 1e-12);
}

TEST(FormationTest, ChasersInLineOnOneSideHaveForceN) {
  const bus::Point escapee{5.0, 5.0};
  const std::vector<bus::Point> chasers{{15.0, 15.0}, {25.0, 25.0}, {45.0, 45.0}};
  EXPECT_NEAR(formation_force(chasers.data(), 3, escapee), 3.0, 1e-12);
}

TEST(FormationTest, OneChaserHasUnitForce) {
  const bus::Point chaser{-3.0, 4.0};
  EXPECT_NEAR(formation_force(&chaser, 1, {0.0, 0.0}), 1.0, 1e-12);
}

TEST(FormationTest, TwoOppositeChasersCancel) {
  const std::vector<bus::Point> chasers{{-10.0, 0.0}, {30.0, 0.0}};
  EXPECT_NEAR(formation_force(chasers.data(), 2, {0.0, 0.0}), 0.0, 1e-12);
}

TEST(FormationTest, ChaserOnTheEscapeeAddsNothing) {
  const std::vector<bus::Point> chasers{{0.0, 0.0}, {10.0, 0.0}};
  EXPECT_NEAR(formation_force(chasers.data(), 2, {0.0, 0.0}), 1.0, 1e-12);
  EXPECT_EQ(formation_force(nullptr, 0, {0.0, 0.0}), 0.0);
}

TEST(FormationTest, RewardFollowsThePaperFormula) {
  EXPECT_DOUBLE_EQ(formation_reward(0.0), 0.0);
  for (double d : {-3.0, -0.7, 0.2, 1.5, 3.0}) {
    EXPECT_NEAR(formation_reward(d), 2.0 * (1.0 / (1.0 + std::exp(d)) - 0.5), 1e-14) << d;
  }
  EXPECT_NEAR(formation_reward(std::log(3.0)), -0.5, 1e-14);
  EXPECT_NEAR(formation_reward(-std::log(3.0)), 0.5, 1e-14);
}

TEST(FormationTest, RewardIsBoundedForHugeChanges) {
  EXPECT_NEAR(formation_reward(1e6), -1.0, 1e-12);
  EXPECT_NEAR(formation_reward(-1e6), 1.0, 1e-12);
  EXPECT_EQ(formation_reward(std::nan("")), 0.0);
}

TEST(FormationTest, SpreadingOutIsRewardedAndBunchingUpPunished) {
  const bus::Point escapee{0.0, 0.0};
  const std::vector<bus::Point> line{{10.0, 0.0}, {20.0, 0.0}, {30.0, 0.0}};
  const auto even = ring(escapee, 3, 20.0, 0.0);
  FormationTracker tracker;
  EXPECT_EQ(tracker.update(0, line.data(), 3, true, escapee), 0.0);  // first known cycle
  EXPECT_NEAR(tracker.force(), 3.0, 1e-12);
  const double spread = tracker.update(1, even.data(), 3, true, escapee);
  EXPECT_GT(spread, 0.0);
  EXPECT_NEAR(spread, formation_reward(-3.0), 1e-12);
  const double bunch = tracker.update(2, line.data(), 3, true, escapee);
  EXPECT_LT(bunch, 0.0);
  EXPECT_NEAR(bunch, formation_reward(3.0), 1e-12);
  EXPECT_EQ(tracker.update(3, line.data(), 3, true, escapee), 0.0);  // no change, no reward
}

TEST(FormationTest, UnknownEscapeeGivesZeroAndRestartsTheDifference) {
  const bus::Point escapee{0.0, 0.0};
  const std::vector<bus::Point> line{{10.0, 0.0}, {20.0, 0.0}, {30.0, 0.0}};
  const auto even = ring(escapee, 3, 20.0, 0.0);
  FormationTracker tracker;
  tracker.update(0, line.data(), 3, true, escapee);
  EXPECT_EQ(tracker.update(1, even.data(), 3, false, escapee), 0.0);
  EXPECT_FALSE(tracker.has_force());
  // The first known cycle after the gap is a new start: no reward for the change across the gap.
  EXPECT_EQ(tracker.update(2, even.data(), 3, true, escapee), 0.0);
  EXPECT_TRUE(tracker.has_force());
}

TEST(FormationTest, ResetAndChangedChaserCountRestart) {
  const bus::Point escapee{0.0, 0.0};
  const std::vector<bus::Point> line{{10.0, 0.0}, {20.0, 0.0}, {30.0, 0.0}};
  const auto even = ring(escapee, 3, 20.0, 0.0);
  FormationTracker tracker;
  tracker.update(0, line.data(), 3, true, escapee);
  EXPECT_EQ(tracker.update(1, even.data(), 2, true, escapee), 0.0);  // 2 chasers now
  tracker.reset();
  EXPECT_FALSE(tracker.has_force());
  EXPECT_EQ(tracker.update(0, line.data(), 3, true, escapee), 0.0);
}

TEST(FormationTest, SlotIsTheMiddleOfTheWidestGap) {
  const bus::Point escapee{0.0, 0.0};
  // Teammates at 0 and 90 degrees: the widest gap runs from 90 to 360, its middle at 225 degrees.
  const std::vector<bus::Point> mates{{10.0, 0.0}, {0.0, 10.0}};
  const bus::Point at_slot{10.0 * std::cos(bus::deg(225.0)), 10.0 * std::sin(bus::deg(225.0))};
  EXPECT_NEAR(slot_offset(at_slot, mates.data(), 2, escapee), 0.0, 1e-12);
  const bus::Point at_180{-10.0, 0.0};
  EXPECT_NEAR(slot_offset(at_180, mates.data(), 2, escapee), bus::deg(45.0), 1e-12);  // CCW
  // One teammate: the slot is opposite it.
  EXPECT_NEAR(slot_offset({0.0, -10.0}, mates.data(), 1, escapee), bus::deg(-90.0), 1e-12);
  EXPECT_EQ(slot_offset(at_180, mates.data(), 0, escapee), 0.0);
}

TEST(FormationTest, OwnReadingRewardsOnlyThisChasersMove) {
  const bus::Point escapee{0.0, 0.0};
  FormationTracker own(FormationReading::kOwn);
  FormationTracker team(FormationReading::kTeam);
  // This chaser (index 0) and two teammates, all on the +x side: bunched.
  std::vector<bus::Point> c{{50.0, 0.0}, {50.0, 5.0}, {50.0, -5.0}};
  EXPECT_EQ(own.update(1, c.data(), 3, true, escapee), 0.0);
  EXPECT_EQ(team.update(1, c.data(), 3, true, escapee), 0.0);
  // This chaser stays; the teammates spread out. The team's F falls, but not by its doing.
  c[1] = {40.0, 30.0};
  c[2] = {40.0, -30.0};
  EXPECT_GT(team.update(2, c.data(), 3, true, escapee), 0.0);
  EXPECT_NEAR(own.update(2, c.data(), 3, true, escapee), 0.0, 1e-12);
  // Now it moves to the far side of the escapee: its own move lowers F, and it is rewarded.
  c[0] = {-50.0, 0.0};
  EXPECT_GT(own.update(3, c.data(), 3, true, escapee), 0.0);
  // And moving back is punished.
  c[0] = {50.0, 0.0};
  EXPECT_LT(own.update(4, c.data(), 3, true, escapee), 0.0);
}

TEST(FormationTest, SlotReadingRewardsMovingTowardTheSlot) {
  const bus::Point escapee{0.0, 0.0};
  FormationTracker slot(FormationReading::kSlot);
  // Teammates at 90 and 270 degrees: slots at 0 and 180. This chaser at 45 degrees.
  std::vector<bus::Point> c{{50.0 * std::cos(0.785), 50.0 * std::sin(0.785)}, {0.0, 50.0}, {0.0, -50.0}};
  EXPECT_EQ(slot.update(1, c.data(), 3, true, escapee), 0.0);
  EXPECT_NEAR(std::fabs(slot.slot()), 0.785, 1e-9);
  c[0] = {50.0 * std::cos(0.5), 50.0 * std::sin(0.5)};  // toward the slot at 0 degrees
  EXPECT_GT(slot.update(2, c.data(), 3, true, escapee), 0.0);
  c[0] = {50.0 * std::cos(0.9), 50.0 * std::sin(0.9)};  // away again
  EXPECT_LT(slot.update(3, c.data(), 3, true, escapee), 0.0);
}

}  // namespace
}  // namespace pursuit::agents
