#include "agents/action_set.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"

namespace pursuit::agents {
namespace {

using bus::deg;
using bus::Move;

// A chaser at the origin heading +x, and an escapee at (distance, angle) in its frame.
MacroInput sees_at(double distance, double angle, bool fresh = true) {
  MacroInput in;
  in.pose = {0.0, 0.0, 0.0};
  in.target_known = true;
  in.target = bus::from_polar(in.pose, {distance, angle});
  in.target_fresh = fresh;
  return in;
}

MacroInput unknown() {
  MacroInput in;
  in.pose = {0.0, 0.0, 0.0};
  return in;
}

TEST(ActionSetTest, CountsSimpleAndAdvanced) {
  EXPECT_EQ(ActionSet(false).count(), 7u);
  EXPECT_EQ(ActionSet(true).count(), 9u);
  EXPECT_TRUE(ActionSet::is_macro(kHunting));
  EXPECT_TRUE(ActionSet::is_macro(kSearching));
  EXPECT_FALSE(ActionSet::is_macro(static_cast<uint32_t>(Move::kForward)));
  EXPECT_STREQ(ActionSet::name(kHunting), "hunting");
  EXPECT_STREQ(ActionSet::name(99), "invalid");
}

TEST(ActionSetTest, HuntingOnlyWhenKnownSearchingOnlyWhenUnknown) {
  const ActionSet advanced(true);
  EXPECT_EQ(advanced.mask(true), 0x7fu | (1u << kHunting));
  EXPECT_EQ(advanced.mask(false), 0x7fu | (1u << kSearching));
  const ActionSet simple(false);
  EXPECT_EQ(simple.mask(true), 0x7fu);
  EXPECT_EQ(simple.mask(false), 0x7fu);
}

TEST(ActionSetTest, HuntingMoveTurnsTowardThenGoesForward) {
  const HuntingParams h = HuntingParams::from(ChaserParams{});
  const bus::Pose at{0.0, 0.0, 0.0};
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {100.0, deg(10.0)})), Move::kForward);
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {100.0, deg(20.0)})), Move::kTurnLeft);
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {100.0, deg(-20.0)})), Move::kTurnRight);
  // Far behind: turn around rather than crawl backward.
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {100.0, deg(170.0)})), Move::kTurnLeft);
}

TEST(ActionSetTest, HuntingMoveBacksOntoACloseEscapeeBehind) {
  const HuntingParams h = HuntingParams::from(ChaserParams{});
  const bus::Pose at{0.0, 0.0, 0.0};
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {30.0, deg(175.0)})), Move::kBackward);
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {30.0, deg(140.0)})), Move::kLeftBack);
  EXPECT_EQ(hunting_move(h, at, bus::from_polar(at, {30.0, deg(-140.0)})), Move::kRightBack);
}

TEST(ActionSetTest, HuntingLastsMacroLengthCycles) {
  ChaserParams p;
  p.macro_length = 5;
  MacroRunner runner(HuntingParams::from(p));
  runner.start(kHunting, sees_at(100.0, 0.0));
  ChaserStep step;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(runner.next(sees_at(100.0, 0.0, i % 2 == 0), &step)) << i;
    EXPECT_EQ(step.move, Move::kForward);
  }
  EXPECT_EQ(runner.cycles(), 5u);
  EXPECT_FALSE(runner.next(sees_at(100.0, 0.0), &step));
  EXPECT_FALSE(runner.active());
}

TEST(ActionSetTest, HuntingFollowsTheLatestKnownPosition) {
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  runner.start(kHunting, sees_at(100.0, 0.0));
  ChaserStep step;
  ASSERT_TRUE(runner.next(sees_at(100.0, 0.0), &step));
  EXPECT_EQ(step.move, Move::kForward);
  ASSERT_TRUE(runner.next(sees_at(100.0, deg(60.0), false), &step));  // a held, stale position
  EXPECT_EQ(step.move, Move::kTurnLeft);
}

TEST(ActionSetTest, SearchingEndsEarlyWhenTheEscapeeIsFound) {
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  runner.start(kSearching, unknown());
  ChaserStep step;
  ASSERT_TRUE(runner.next(unknown(), &step));
  EXPECT_TRUE(step.move == Move::kTurnLeft || step.move == Move::kTurnRight);
  ASSERT_TRUE(runner.next(unknown(), &step));
  EXPECT_FALSE(runner.next(sees_at(150.0, deg(40.0)), &step));  // seen, or reported by a teammate
  EXPECT_EQ(runner.cycles(), 2u);
  EXPECT_FALSE(runner.active());
}

TEST(ActionSetTest, SearchingLastsAtMostMacroLength) {
  ChaserParams p;
  p.macro_length = 3;
  MacroRunner runner(HuntingParams::from(p));
  runner.start(kSearching, unknown());
  ChaserStep step;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(runner.next(unknown(), &step));
  EXPECT_FALSE(runner.next(unknown(), &step));
}

TEST(ActionSetTest, SearchingTurnsTowardWhereTheEscapeeWasLast) {
  // Searching is chosen when the escapee is unknown: only where it was last fixed is left.
  MacroInput in = unknown();
  in.last_known = true;
  in.last_position = {0.0, -100.0};  // to the right of a chaser heading +x
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  runner.start(kSearching, in);
  ChaserStep step;
  ASSERT_TRUE(runner.next(in, &step));
  EXPECT_EQ(step.move, Move::kTurnRight);
  in.last_position = {0.0, 100.0};
  runner.start(kSearching, in);
  ASSERT_TRUE(runner.next(in, &step));
  EXPECT_EQ(step.move, Move::kTurnLeft);
  // Never seen this round: left.
  runner.start(kSearching, unknown());
  ASSERT_TRUE(runner.next(unknown(), &step));
  EXPECT_EQ(step.move, Move::kTurnLeft);
}

TEST(ActionSetTest, SearchingLeftReadingIgnoresTheLastFix) {
  ChaserParams p;
  p.search_turn = "left";
  MacroInput in = unknown();
  in.last_known = true;
  in.last_position = {0.0, -100.0};
  MacroRunner runner(HuntingParams::from(p));
  runner.start(kSearching, in);
  ChaserStep step;
  ASSERT_TRUE(runner.next(in, &step));
  EXPECT_EQ(step.move, Move::kTurnLeft);
}

TEST(ActionSetTest, SteerHuntingTurnsAndMovesInOneCycle) {
  ChaserParams p;
  p.hunting = "steer";
  const HuntingParams h = HuntingParams::from(p);
  const ChaserStep off = hunting_step(h, sees_at(100.0, deg(60.0)));
  EXPECT_EQ(off.move, Move::kSteer);
  EXPECT_NEAR(off.turn, deg(60.0), 1e-12);  // the world clamps it to its turn step
  const ChaserStep right = hunting_step(h, sees_at(100.0, deg(-20.0)));
  EXPECT_EQ(right.move, Move::kSteer);
  EXPECT_NEAR(right.turn, deg(-20.0), 1e-12);
  // Close behind it still backs onto the escapee.
  EXPECT_EQ(hunting_step(h, sees_at(30.0, deg(175.0))).move, Move::kBackward);
  // The original reading makes simple moves.
  EXPECT_EQ(hunting_step(HuntingParams::from(ChaserParams{}), sees_at(100.0, deg(60.0))).move,
            Move::kTurnLeft);
}

TEST(ActionSetTest, InterceptHuntingLeadsAMovingEscapee) {
  ChaserParams p;
  p.hunting = "intercept";
  p.hunt_lead_cycles = 10.0;
  p.own_speed = 5.0;
  const HuntingParams h = HuntingParams::from(p);
  MacroInput in = sees_at(100.0, 0.0);  // dead ahead at (100, 0)
  // Without a velocity it aims at the escapee itself.
  EXPECT_NEAR(hunting_step(h, in).turn, 0.0, 1e-12);
  in.velocity_known = true;
  in.velocity = {0.0, 10.0};  // running to the left of the chaser
  const bus::Point aim = hunting_aim(h, in);
  EXPECT_NEAR(aim.x, 100.0, 1e-9);
  EXPECT_NEAR(aim.y, 100.0, 1e-9);  // lead min(10, 100 / 5) = 10 cycles
  const ChaserStep step = hunting_step(h, in);
  EXPECT_EQ(step.move, Move::kSteer);
  EXPECT_NEAR(step.turn, deg(45.0), 1e-9);
  // Close: the lead shrinks with the distance.
  in = sees_at(20.0, 0.0);
  in.velocity_known = true;
  in.velocity = {0.0, 10.0};
  EXPECT_NEAR(hunting_aim(h, in).y, 40.0, 1e-9);  // 20 / 5 = 4 cycles
}

TEST(ActionSetTest, ReadingNamesAreChecked) {
  ChaserParams p;
  p.hunting = "chase";
  EXPECT_NE(p.check().find("chaser.hunting"), std::string::npos) << p.check();
  p = ChaserParams{};
  p.close_reward = "near";
  EXPECT_NE(p.check().find("chaser.close_reward"), std::string::npos);
  p = ChaserParams{};
  p.cooperation.formation = "circle";
  EXPECT_NE(p.check().find("chaser.formation"), std::string::npos);
  p = ChaserParams{};
  EXPECT_EQ(p.check(), "");
}

// The ranges of visit() hold for params built in code, not only for those read from a file.
TEST(ActionSetTest, RangesDeclaredInVisitAreChecked) {
  ChaserParams p;
  p.learning_rate = 1.5;
  EXPECT_EQ(p.check(), "chaser.learning_rate (1.5) must be within [0, 1]");
  p = ChaserParams{};
  p.cooperation.forecast_turn_damping = std::nan("");
  EXPECT_EQ(p.check(), "chaser.forecast_turn_damping (nan) must be a finite number");
}

}  // namespace
}  // namespace pursuit::agents
