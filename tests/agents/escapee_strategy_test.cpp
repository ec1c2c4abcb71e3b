#include "agents/escapee_strategy.hpp"

#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/coop_scenarios.hpp"

namespace pursuit::agents {
namespace {

using coop_test::escapee_observation;

EscapeeParams no_jitter() {
  EscapeeParams p;
  p.back_jitter = 0.0;
  return p;
}

// Turns a strategy makes over `cycles` cycles of round `round`, with nothing in sight.
std::vector<double> lonely_turns(EscapeeStrategy& s, uint32_t round, int cycles) {
  s.reset_round(round);
  std::vector<double> turns;
  const bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {});
  for (int i = 0; i < cycles; ++i) turns.push_back(s.decide(obs).turn);
  return turns;
}

TEST(EscapeeStrategyTest, BackAIFleesTheNearestSeenChaser) {
  BackAI back(no_jitter(), 7);
  back.reset_round(1);
  // Two chasers in the near field: the nearer one, front-left, is the one to flee.
  const bus::Pose escapee{0.0, 0.0, 0.0};
  const bus::Observation obs = escapee_observation(
      escapee, {{30.0 * std::cos(0.5), 30.0 * std::sin(0.5), 0.0},
                {40.0 * std::cos(-1.0), 40.0 * std::sin(-1.0), 0.0}});
  ASSERT_EQ(obs.percept_count, 2);
  const bus::Action a = back.decide(obs);
  EXPECT_EQ(a.move, bus::Move::kSteer);
  EXPECT_NEAR(a.turn, bus::wrap_angle(0.5 + bus::kPi), 1e-9);
}

TEST(EscapeeStrategyTest, BackAIIgnoresANearerUnseenChaser) {
  BackAI back(no_jitter(), 7);
  back.reset_round(1);
  // Chaser 1 is 150 ahead, in the far field. Chaser 2 is 100 behind: nearer, but outside both
  // the near field (50) and the far-field fan (+-45 degrees), so the escapee does not know it.
  const bus::Observation obs =
      escapee_observation({0.0, 0.0, 0.0}, {{150.0, 10.0, 0.0}, {-100.0, 0.0, 0.0}});
  ASSERT_EQ(obs.percept_count, 1);
  ASSERT_EQ(obs.percepts[0].id, 1);
  const bus::Action a = back.decide(obs);
  EXPECT_NEAR(std::abs(a.turn), bus::kPi - std::atan2(10.0, 150.0), 1e-9);  // turn round

  // A percept the world listed with no field bit is not a sighting either.
  bus::Observation ghost = obs;
  ghost.percepts[1] = {2, bus::Role::kChaser, 0, 10.0, bus::kPi / 2.0};
  ghost.percept_count = 2;
  EXPECT_NEAR(back.decide(ghost).turn, a.turn, 1e-9);
}

TEST(EscapeeStrategyTest, BackAIFleesChasersNotOtherRoles) {
  BackAI back(no_jitter(), 7);
  back.reset_round(1);
  bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {{40.0, 0.0, 0.0}});
  obs.percepts[1] = {9, bus::Role::kEscapee, bus::kNearField, 5.0, 1.0};
  obs.percept_count = 2;
  EXPECT_NEAR(std::abs(back.decide(obs).turn), bus::kPi, 1e-9);
}

TEST(EscapeeStrategyTest, BackAIJitterIsBoundedAndSeeded) {
  EscapeeParams p;
  p.back_jitter = 0.2;
  BackAI a(p, 11);
  BackAI b(p, 11);
  a.reset_round(3);
  b.reset_round(3);
  const bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {{0.0, 30.0, 0.0}});
  bool varied = false;
  double first = 0.0;
  for (int i = 0; i < 20; ++i) {
    const double ta = a.decide(obs).turn;
    EXPECT_EQ(ta, b.decide(obs).turn);
    EXPECT_NEAR(ta, -bus::kPi / 2.0, 0.2 + 1e-12);
    if (i == 0) first = ta;
    if (ta != first) varied = true;
  }
  EXPECT_TRUE(varied);
}

TEST(EscapeeStrategyTest, BackAIWithNoneSeenMovesRandomlyFromItsSeed) {
  const EscapeeParams p;
  BackAI a(p, 42);
  BackAI b(p, 42);
  BackAI other(p, 43);
  const auto ta = lonely_turns(a, 1, 30);
  EXPECT_EQ(ta, lonely_turns(b, 1, 30));
  EXPECT_NE(ta, lonely_turns(other, 1, 30));
  EXPECT_NE(ta, lonely_turns(a, 2, 30));  // another round, another stream
  EXPECT_EQ(ta, lonely_turns(a, 1, 30));  // and the round replays after a reset
  std::set<double> distinct(ta.begin(), ta.end());
  EXPECT_GT(distinct.size(), 25u);
  for (double t : ta) EXPECT_LE(std::abs(t), p.random_turn);
}

TEST(EscapeeStrategyTest, BackAISlidesAlongAWallInsteadOfPinningItself) {
  BackAI back(no_jitter(), 1);
  back.reset_round(1);
  // The chaser is behind-right, so the flee direction is ahead-left (pi/4); a wall on the left.
  bus::Observation obs = escapee_observation(
      {0.0, 0.0, 0.0}, {{30.0 * std::cos(-0.75 * bus::kPi), 30.0 * std::sin(-0.75 * bus::kPi), 0.0}});
  ASSERT_EQ(obs.percept_count, 1);
  EXPECT_NEAR(back.decide(obs).turn, bus::kPi / 4.0, 1e-9);  // open field: straight away
  obs.wall_distance = 5.0;
  obs.wall_angle = bus::kPi / 2.0;
  EXPECT_NEAR(back.decide(obs).turn, 0.0, 1e-9);  // along the wall, still away from the chaser
  // A wall on the right does not stand in the way of a flight to the left.
  obs.wall_angle = -bus::kPi / 2.0;
  EXPECT_NEAR(back.decide(obs).turn, bus::kPi / 4.0, 1e-9);
}

TEST(EscapeeStrategyTest, BackAIFleeingStraightIntoAWallTakesATangent) {
  BackAI back(no_jitter(), 1);
  back.reset_round(1);
  bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {{-30.0, 0.0, 0.0}});
  obs.wall_distance = 5.0;
  obs.wall_angle = 0.0;
  obs.wall_ahead = 5.0;
  EXPECT_NEAR(std::abs(back.decide(obs).turn), bus::kPi / 2.0, 1e-9);
}

TEST(EscapeeStrategyTest, BackAILiteralFleeIgnoresTheWall) {
  EscapeeParams p = no_jitter();
  p.wall_slide = false;
  BackAI back(p, 1);
  back.reset_round(1);
  // As in the sliding test: flee ahead-left, wall on the left. The literal reading flees into it.
  bus::Observation obs = escapee_observation(
      {0.0, 0.0, 0.0}, {{30.0 * std::cos(-0.75 * bus::kPi), 30.0 * std::sin(-0.75 * bus::kPi), 0.0}});
  obs.wall_distance = 5.0;
  obs.wall_angle = bus::kPi / 2.0;
  EXPECT_NEAR(back.decide(obs).turn, bus::kPi / 4.0, 1e-9);
}

TEST(EscapeeStrategyTest, RandomAIIsDeterministicFromItsSeed) {
  const EscapeeParams p;
  RandomAI a(p, 5);
  RandomAI b(p, 5);
  RandomAI other(p, 6);
  const auto ta = lonely_turns(a, 4, 50);
  EXPECT_EQ(ta, lonely_turns(b, 4, 50));
  EXPECT_NE(ta, lonely_turns(other, 4, 50));
  for (double t : ta) EXPECT_LE(std::abs(t), p.random_turn);
  // It ignores chasers altogether.
  a.reset_round(4);
  const bus::Observation chased = escapee_observation({0.0, 0.0, 0.0}, {{20.0, 0.0, 0.0}});
  EXPECT_EQ(a.decide(chased).turn, ta[0]);
  EXPECT_EQ(a.kind(), bus::EscapeeStrategy::kRandom);
}

TEST(EscapeeStrategyTest, RandomAITurnsAwayFromAWallAhead) {
  EscapeeParams p;
  p.random_turn = 0.3;
  RandomAI a(p, 5);
  a.reset_round(1);
  bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {});
  obs.wall_ahead = 3.0;
  obs.wall_distance = 3.0;
  obs.wall_angle = 0.2;
  for (int i = 0; i < 20; ++i) {
    EXPECT_GE(std::abs(a.decide(obs).turn), bus::kPi - 0.2 - 0.3 - 1e-9);
  }
}

TEST(EscapeeStrategyTest, HumanKeysMapToMoves) {
  const double turn = 0.4;
  EXPECT_EQ(keys_to_action(0, turn).move, bus::Move::kStop);
  EXPECT_EQ(keys_to_action(bus::kKeyUp, turn).move, bus::Move::kForward);
  EXPECT_EQ(keys_to_action(bus::kKeyDown, turn).move, bus::Move::kBackward);
  EXPECT_EQ(keys_to_action(bus::kKeyLeft, turn).move, bus::Move::kTurnLeft);
  EXPECT_EQ(keys_to_action(bus::kKeyRight, turn).move, bus::Move::kTurnRight);
  EXPECT_EQ(keys_to_action(bus::kKeyDown | bus::kKeyLeft, turn).move, bus::Move::kLeftBack);
  EXPECT_EQ(keys_to_action(bus::kKeyDown | bus::kKeyRight, turn).move, bus::Move::kRightBack);
  const bus::Action up_left = keys_to_action(bus::kKeyUp | bus::kKeyLeft, turn);
  EXPECT_EQ(up_left.move, bus::Move::kSteer);
  EXPECT_DOUBLE_EQ(up_left.turn, turn);
  const bus::Action up_right = keys_to_action(bus::kKeyUp | bus::kKeyRight, turn);
  EXPECT_EQ(up_right.move, bus::Move::kSteer);
  EXPECT_DOUBLE_EQ(up_right.turn, -turn);
  EXPECT_EQ(keys_to_action(bus::kKeyUp | bus::kKeyDown, turn).move, bus::Move::kStop);
  EXPECT_EQ(keys_to_action(bus::kKeyUp | bus::kKeyLeft | bus::kKeyRight, turn).move,
            bus::Move::kForward);
}

TEST(EscapeeStrategyTest, HumanControlStopsWithoutInput) {
  EscapeeParams p;
  p.human_timeout_cycles = 3;
  HumanControl human(p);
  human.reset_round(1);
  const bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {});
  EXPECT_EQ(human.decide(obs).move, bus::Move::kStop);  // nothing yet
  bus::HumanInput in;
  in.sequence = 5;
  in.keys = bus::kKeyUp;
  ASSERT_TRUE(human.on_input(in));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(human.decide(obs).move, bus::Move::kForward) << i;
  EXPECT_EQ(human.decide(obs).move, bus::Move::kStop);  // older than 3 cycles
  EXPECT_FALSE(human.input_fresh());
}

TEST(EscapeeStrategyTest, HumanControlKeepsTheNewestInput) {
  EscapeeParams p;
  p.human_timeout_cycles = 2;
  HumanControl human(p);
  const bus::Observation obs = escapee_observation({0.0, 0.0, 0.0}, {});
  bus::HumanInput in;
  in.sequence = 10;
  in.keys = bus::kKeyLeft;
  ASSERT_TRUE(human.on_input(in));
  bus::HumanInput old = in;
  old.sequence = 9;
  old.keys = bus::kKeyRight;
  EXPECT_FALSE(human.on_input(old));  // overtaken
  EXPECT_EQ(human.decide(obs).move, bus::Move::kTurnLeft);
  // Ageing by cycles decided elsewhere (another strategy in force) counts too.
  human.skip_cycle();
  human.skip_cycle();
  EXPECT_EQ(human.decide(obs).move, bus::Move::kStop);
  // After the held input went stale, a restarted controller (low sequence) is accepted.
  EXPECT_TRUE(human.on_input(old));
  EXPECT_EQ(human.decide(obs).move, bus::Move::kTurnRight);
}

TEST(EscapeeStrategyTest, FactoryMakesEveryKind) {
  const EscapeeParams p;
  for (auto kind : {bus::EscapeeStrategy::kBack, bus::EscapeeStrategy::kRandom,
                    bus::EscapeeStrategy::kHuman}) {
    auto s = make_escapee_strategy(kind, p, 1);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->kind(), kind);
  }
  EXPECT_EQ(make_escapee_strategy(static_cast<bus::EscapeeStrategy>(9), p, 1), nullptr);
}

TEST(EscapeeStrategyTest, ParamsNameTheBadKey) {
  EscapeeParams p;
  EXPECT_EQ(p.check(), "");
  EXPECT_EQ(p.strategy_kind(), bus::EscapeeStrategy::kBack);
  p.strategy = "sideways";
  EXPECT_NE(p.check().find("escapee.strategy"), std::string::npos);
  p.strategy = "human";
  EXPECT_EQ(p.strategy_kind(), bus::EscapeeStrategy::kHuman);
  p.random_turn = -1.0;
  EXPECT_NE(p.check().find("escapee.random_turn"), std::string::npos);
  bus::EscapeeStrategy kind{};
  EXPECT_TRUE(parse_escapee_strategy("random", &kind));
  EXPECT_EQ(kind, bus::EscapeeStrategy::kRandom);
  EXPECT_FALSE(parse_escapee_strategy("Back", &kind));
  EXPECT_STREQ(escapee_strategy_name(bus::EscapeeStrategy::kHuman), "human");
}

}  // namespace
}  // namespace pursuit::agents

namespace pursuit::agents {
namespace {

TEST(EscapeeParamsTest, KeysAreUniqueAndDefaultsValid) {
  EscapeeParams params;
  coop_test::KeyRecorder keys;
  params.visit(keys);
  EXPECT_EQ(keys.keys.size(), 8u);
  EXPECT_TRUE(keys.duplicates().empty());
  EXPECT_TRUE(keys.out_of_range.empty());
  EXPECT_EQ(params.check(), "");
}

}  // namespace
}  // namespace pursuit::agents
