#include "agents/learner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "agents/chaser_params.hpp"
#include "agents/q_table.hpp"

namespace pursuit::agents {
namespace {

constexpr uint32_t kAll = 0x7u;  // three actions

// A 2-state x 3-action table with Q(0, 2) = 1 (the greedy pick in state 0) and Q(1, .) = {0.5, 2,
// -1}.
class LearnerTest : public ::testing::Test {
 protected:
  LearnerTest() : table_(2, 3) {
    params_.exploration = "epsilon";
    params_.epsilon_start = params_.epsilon_end = 0.0;  // greedy, so the pick is known
    table_.at(0, 2) = 1.0;
    table_.at(1, 0) = 0.5;
    table_.at(1, 1) = 2.0;
    table_.at(1, 2) = -1.0;
  }
  ChaserParams params_;
  QTable table_;
};

TEST_F(LearnerTest, OneStepUpdateMatchesHandComputation) {
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(1, false);
  ASSERT_EQ(learner.decide(0, kAll), 2u);
  learner.reward(0.3);
  learner.complete(1, kAll);
  // 1 + 0.1 (0.3 + 0.9 * 2 - 1) = 1.11
  EXPECT_NEAR(table_.at(0, 2), 1.11, 1e-12);
  EXPECT_FALSE(learner.pending());
}

TEST_F(LearnerTest, BootstrapMaxIsOverAvailableActionsOnly) {
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(1, false);
  learner.decide(0, kAll);
  learner.reward(0.3);
  learner.complete(1, 0x5u);  // action 1 (Q = 2) unavailable in the next state
  // 1 + 0.1 (0.3 + 0.9 * 0.5 - 1) = 0.975
  EXPECT_NEAR(table_.at(0, 2), 0.975, 1e-12);
}

TEST_F(LearnerTest, SmdpUpdateDiscountsRewardsAndNextValue) {
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(1, false);
  learner.decide(0, kAll);
  learner.reward(0.3);
  learner.reward(-0.2);
  learner.reward(0.5);
  EXPECT_EQ(learner.pending_cycles(), 3u);
  learner.complete(1, kAll);
  // R = 0.3 - 0.9 * 0.2 + 0.81 * 0.5 = 0.525; gamma^3 * 2 = 1.458; 1 + 0.1 (1.983 - 1) = 1.0983
  EXPECT_NEAR(table_.at(0, 2), 1.0983, 1e-12);
}

TEST_F(LearnerTest, TerminalUpdateDoesNotBootstrap) {
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(1, false);
  learner.decide(0, kAll);
  learner.reward(3.0);
  learner.terminal();
  EXPECT_NEAR(table_.at(0, 2), 1.2, 1e-12);  // 1 + 0.1 (3 - 1)
  learner.terminal();                        // nothing pending: no second update
  EXPECT_NEAR(table_.at(0, 2), 1.2, 1e-12);
}

TEST_F(LearnerTest, EvaluationIsGreedyAndFrozen) {
  params_.exploration = "softmax";
  params_.temperature_start = params_.temperature_end = 100.0;  // would be nearly uniform
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(5, true);
  const std::vector<double> before = table_.values();
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(learner.decide(1, kAll), 1u);
    learner.reward(1.0);
    learner.complete(0, kAll);
  }
  learner.decide(1, kAll);
  learner.terminal();
  EXPECT_EQ(table_.values(), before);
}

TEST_F(LearnerTest, NewRoundDropsThePendingDecision) {
  Learner learner(&table_, params_, 1, 7);
  learner.begin_round(1, false);
  learner.decide(0, kAll);
  learner.begin_round(2, false);
  learner.complete(1, kAll);
  EXPECT_DOUBLE_EQ(table_.at(0, 2), 1.0);
}

std::vector<uint32_t> draws(QTable* table, const ChaserParams& params, int32_t robot,
                            uint32_t round, uint32_t mask, int n) {
  Learner learner(table, params, robot, 42);
  learner.begin_round(round, false);
  std::vector<uint32_t> out;
  for (int i = 0; i < n; ++i) out.push_back(learner.decide(0, mask));
  return out;
}

TEST_F(LearnerTest, SoftmaxDrawsFromItsRoundStreamDeterministically) {
  params_.exploration = "softmax";
  params_.temperature_start = params_.temperature_end = 1.0;
  const auto a = draws(&table_, params_, 1, 3, kAll, 200);
  EXPECT_EQ(a, draws(&table_, params_, 1, 3, kAll, 200));
  EXPECT_NE(a, draws(&table_, params_, 1, 4, kAll, 200));  // another round
  EXPECT_NE(a, draws(&table_, params_, 2, 3, kAll, 200));  // another robot
}

TEST_F(LearnerTest, SoftmaxFollowsBoltzmannWeights) {
  params_.exploration = "softmax";
  params_.temperature_start = params_.temperature_end = 0.5;
  const auto a = draws(&table_, params_, 1, 1, kAll, 20000);
  // Q(0, .) = {0, 0, 1}: p(2) = e^2 / (2 + e^2) = 0.787
  int picks = 0;
  for (uint32_t x : a) picks += x == 2u;
  EXPECT_NEAR(picks / 20000.0, std::exp(2.0) / (2.0 + std::exp(2.0)), 0.015);
}

TEST_F(LearnerTest, SoftmaxNeverPicksAMaskedAction) {
  params_.exploration = "softmax";
  params_.temperature_start = params_.temperature_end = 10.0;
  for (uint32_t x : draws(&table_, params_, 1, 1, 0x3u, 2000)) EXPECT_NE(x, 2u);
}

TEST_F(LearnerTest, EpsilonExploresUniformlyFromItsStream) {
  params_.epsilon_start = params_.epsilon_end = 1.0;
  const auto a = draws(&table_, params_, 1, 1, 0x5u, 3000);
  EXPECT_EQ(a, draws(&table_, params_, 1, 1, 0x5u, 3000));
  int zero = 0;
  for (uint32_t x : a) {
    ASSERT_TRUE(x == 0u || x == 2u);
    zero += x == 0u;
  }
  EXPECT_NEAR(zero / 3000.0, 0.5, 0.05);
  params_.epsilon_start = params_.epsilon_end = 0.0;
  for (uint32_t x : draws(&table_, params_, 1, 1, kAll, 100)) EXPECT_EQ(x, 2u);
}

TEST(LearnerScheduleTest, TemperatureFallsGeometricallyThenStays) {
  ChaserParams p;
  p.temperature_start = 1.0;
  p.temperature_end = 0.01;
  p.temperature_rounds = 1000;
  EXPECT_DOUBLE_EQ(Learner::temperature_at(p, 0), 1.0);
  EXPECT_NEAR(Learner::temperature_at(p, 500), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(Learner::temperature_at(p, 1000), 0.01);
  EXPECT_DOUBLE_EQ(Learner::temperature_at(p, 5000), 0.01);
}

TEST(LearnerScheduleTest, EpsilonFallsLinearlyWithRoundsTrained) {
  ChaserParams p;
  p.epsilon_start = 0.5;
  p.epsilon_end = 0.1;
  p.epsilon_rounds = 100;
  EXPECT_DOUBLE_EQ(Learner::epsilon_at(p, 0), 0.5);
  EXPECT_NEAR(Learner::epsilon_at(p, 50), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(Learner::epsilon_at(p, 200), 0.1);
  QTable t(1, 2);
  t.set_rounds_trained(50);
  p.exploration = "epsilon";
  Learner learner(&t, p, 1, 1);
  learner.begin_round(1, false);
  EXPECT_NEAR(learner.epsilon(), 0.3, 1e-12);
}

}  // namespace
}  // namespace pursuit::agents
