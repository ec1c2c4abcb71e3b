#include "agents/hunter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bus/geometry.hpp"

namespace pursuit::agents {
namespace {

constexpr uint64_t kSeed = 91;

// Chaser 1's observation of (round 1, cycle): at (x, 300) heading +x, the escapee `distance`
// straight ahead (not seen when <= 0), walls far away.
bus::Observation observation(uint32_t cycle, double distance, double x = 300.0) {
  bus::Observation o;
  o.round = 1;
  o.cycle = cycle;
  o.robot_id = 1;
  o.pose = {x, 300.0, 0.0};
  o.wall_distance = 250.0;
  o.wall_ahead = 250.0;
  if (distance > 0.0) {
    o.percept_count = 1;
    o.percepts[0].id = bus::kEscapeeId;
    o.percepts[0].role = bus::Role::kEscapee;
    o.percepts[0].fields = bus::kFarField;
    o.percepts[0].distance = distance;
  }
  return o;
}

bus::TeamReport report(int32_t id, uint32_t cycle, double x, double y, double heading = 0.0) {
  bus::TeamReport r;
  r.round = 1;
  r.cycle = cycle;
  r.robot_id = id;
  r.pose = {x, y, heading};
  r.speed = 2.5;
  return r;
}

class HunterTest : public ::testing::Test {
 protected:
  // A hunter of a team of `chasers` on a zero Q-table (so the learner's updates are visible).
  Hunter make(int chasers = 3) {
    const Discretizer d(StateLayout::from(params_));
    const ActionSet a(params_.advanced);
    table_ = QTable(d.state_count(), a.count());
    Hunter h(params_, 1, chasers, kSeed, &table_);
    h.begin_round(1, false);
    return h;
  }
  ChaserParams params_;
  QTable table_;
};

TEST_F(HunterTest, TeammatesAreEveryOtherIdInOrder) {
  Hunter h = make(4);
  ASSERT_EQ(h.teammate_count(), 3);
  EXPECT_EQ(h.teammate_id(0), 2);
  EXPECT_EQ(h.teammate_id(1), 3);
  EXPECT_EQ(h.teammate_id(2), 4);
}

TEST_F(HunterTest, FirstCycleDecidesWithoutReward) {
  Hunter h = make();
  const HunterStep s = h.step(observation(0, 100.0), {});
  EXPECT_TRUE(s.decided);
  EXPECT_FALSE(s.rewarded);
  EXPECT_LT(s.action, h.actions().count());
}

TEST_F(HunterTest, ClosingInIsRewardedPerUnit) {
  params_.advanced = false;  // only simple moves: every cycle decides
  params_.cooperation.use_formation = false;
  Hunter h = make();
  h.step(observation(0, 100.0), {});
  const HunterStep s = h.step(observation(1, 90.0), {});
  ASSERT_TRUE(s.rewarded);
  EXPECT_DOUBLE_EQ(s.reward.closer, params_.closer * 10.0);
  EXPECT_EQ(s.reward.found_target, 0.0);
  EXPECT_EQ(s.reward.lost_target, 0.0);
  EXPECT_EQ(s.formation, 0.0);
  EXPECT_TRUE(s.decided);
}

TEST_F(HunterTest, LosingSightIsTheLostRowAndTheRewardReachesTheTable) {
  params_.advanced = false;
  params_.cooperation.use_formation = false;
  Hunter h = make();
  const HunterStep first = h.step(observation(0, 100.0), {});
  const HunterStep s = h.step(observation(1, 0.0), {});
  ASSERT_TRUE(s.rewarded);
  EXPECT_EQ(s.reward.lost_target, params_.lost_target);
  // Nothing else was known, so the Q-update of the first decision is alpha * (r + gamma * 0).
  EXPECT_DOUBLE_EQ(table_.at(first.state, first.action),
                   params_.learning_rate * s.reward.total());
}

TEST_F(HunterTest, ARoundEndedByItsOwnCaptureIsTheSeizeRowAndATerminalUpdate) {
  params_.advanced = false;
  Hunter h = make();
  const HunterStep first = h.step(observation(0, 20.0), {});
  bus::Observation last = observation(1, 10.0);
  last.round_over = true;
  last.captured = true;
  last.captor = 1;
  const HunterStep end = h.end_round(&last, true, 1);
  ASSERT_TRUE(end.rewarded);
  EXPECT_EQ(end.reward.seize, params_.seize);
  EXPECT_DOUBLE_EQ(end.reward.closer, params_.closer * 10.0);
  EXPECT_EQ(end.reward.team_victory, 0.0);
  EXPECT_DOUBLE_EQ(table_.at(first.state, first.action),
                   params_.learning_rate * end.reward.total());
  // Nothing is pending any more: a second end rewards nothing.
  EXPECT_FALSE(h.end_round(nullptr, true, 1).rewarded);
}

TEST_F(HunterTest, ATeammatesCaptureWithoutTheFinalObservationPaysNoDistance) {
  params_.advanced = false;
  Hunter h = make();
  h.step(observation(0, 20.0), {});
  const HunterStep end = h.end_round(nullptr, true, 2);
  ASSERT_TRUE(end.rewarded);
  EXPECT_EQ(end.reward.seize, 0.0);
  EXPECT_EQ(end.reward.team_victory, 0.0);  // its distance is unknown without the observation
}

TEST_F(HunterTest, ReportsFeedTheForecastAndAMissingOneIsPredicted) {
  Hunter h = make();
  const bus::TeamReport r2 = report(2, 0, 200.0, 300.0);
  const bus::TeamReport r3 = report(3, 0, 400.0, 500.0);
  HeldReports held;
  held.by_mate[0] = &r2;
  held.by_mate[1] = &r3;
  h.step(observation(0, 100.0), held);
  EXPECT_TRUE(h.forecast(0).has_track());
  EXPECT_TRUE(h.forecast(1).has_track());
  EXPECT_EQ(h.forecast(0).last_cycle(), 0u);
  // Cycle 1: teammate 3's report is missing; its forecast stays at cycle 0, teammate 2's moves on.
  const bus::TeamReport r2b = report(2, 1, 202.5, 300.0);
  HeldReports partial;
  partial.by_mate[0] = &r2b;
  h.step(observation(1, 100.0), partial);
  EXPECT_EQ(h.forecast(0).last_cycle(), 1u);
  EXPECT_EQ(h.forecast(1).last_cycle(), 0u);
  EXPECT_EQ(h.forecast(0).error_stats().count, 1u);
}

TEST_F(HunterTest, ATeammatesSightingMakesTheEscapeeKnown) {
  Hunter h = make();
  bus::TeamReport r2 = report(2, 0, 200.0, 300.0);
  r2.escapee_seen = true;
  r2.escapee_distance = 50.0;  // straight ahead of teammate 2: (250, 300)
  HeldReports held;
  held.by_mate[0] = &r2;
  h.step(observation(0, 0.0), held);
  const EscapeeFix& fix = h.estimate().current();
  ASSERT_TRUE(fix.known);
  EXPECT_EQ(fix.source, EstimateSource::kTeammate);
  EXPECT_NEAR(fix.position.x, 250.0, 1e-9);
  EXPECT_NEAR(fix.position.y, 300.0, 1e-9);
}

TEST_F(HunterTest, AHuntingDecisionRunsItsMacroWithoutDeciding) {
  params_.macro_length = 3;
  Hunter h = make();
  h.begin_round(1, true);  // greedy
  const bus::Observation o = observation(0, 100.0);
  // Make hunting the best action in every state, so the greedy learner picks it.
  for (uint32_t s = 0; s < table_.states(); ++s) table_.at(s, kHunting) = 1.0;
  const HunterStep first = h.step(o, {});
  ASSERT_TRUE(first.decided);
  EXPECT_EQ(first.action, kHunting);
  EXPECT_TRUE(h.macro_active());
  const HunterStep second = h.step(observation(1, 100.0), {});
  EXPECT_FALSE(second.decided);
  EXPECT_EQ(second.step.move, bus::Move::kForward);  // the escapee is straight ahead
  EXPECT_TRUE(second.rewarded);                      // macro cycles still earn the pending reward
  h.step(observation(2, 100.0), {});
  const HunterStep fourth = h.step(observation(3, 100.0), {});
  EXPECT_TRUE(fourth.decided);  // three cycles of hunting, then a new decision
}

TEST_F(HunterTest, SameInputsSameDecisions) {
  Hunter a = make();
  QTable table_a = table_;
  Hunter b(params_, 1, 3, kSeed, &table_a);
  b.begin_round(1, false);
  for (uint32_t t = 0; t < 50; ++t) {
    const bus::Observation o = observation(t, 100.0 - t, 300.0 + t);
    const bus::TeamReport r = report(2, t, 200.0 + 2.5 * t, 300.0);
    HeldReports held;
    held.by_mate[0] = t % 3 == 0 ? nullptr : &r;
    const HunterStep sa = a.step(o, held);
    const HunterStep sb = b.step(o, held);
    ASSERT_EQ(sa.decided, sb.decided) << t;
    ASSERT_EQ(sa.step.move, sb.step.move) << t;
    ASSERT_EQ(sa.action, sb.action) << t;
    ASSERT_EQ(sa.reward.total(), sb.reward.total()) << t;
  }
  EXPECT_EQ(table_.values(), table_a.values());
}

TEST(RewardFactsTest, CarriesThePreviousCycleAndTheContacts) {
  PreviousCycle prev{true, true, true, 42.0};
  bus::Observation o;
  o.wall_contact = bus::Contact::kFirst;
  o.teammate_contact = bus::Contact::kFreed;
  const RewardFacts f = reward_facts(prev, o, false, true, 40.0);
  EXPECT_EQ(f.wall_contact, bus::Contact::kFirst);
  EXPECT_EQ(f.teammate_contact, bus::Contact::kFreed);
  EXPECT_TRUE(f.saw_target_before);
  EXPECT_FALSE(f.sees_target);
  EXPECT_TRUE(f.distance_known_before);
  EXPECT_EQ(f.distance_before, 42.0);
  EXPECT_TRUE(f.distance_known);
  EXPECT_EQ(f.distance, 40.0);
  EXPECT_FALSE(f.captured);
}

}  // namespace
}  // namespace pursuit::agents
