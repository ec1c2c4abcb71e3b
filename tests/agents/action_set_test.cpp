#include "agents/action_set.hpp"

#include <gtest/gtest.h>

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
  Move move = Move::kStop;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(runner.next(sees_at(100.0, 0.0, i % 2 == 0), &move)) << i;
    EXPECT_EQ(move, Move::kForward);
  }
  EXPECT_EQ(runner.cycles(), 5u);
  EXPECT_FALSE(runner.next(sees_at(100.0, 0.0), &move));
  EXPECT_FALSE(runner.active());
}

TEST(ActionSetTest, HuntingFollowsTheLatestKnownPosition) {
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  runner.start(kHunting, sees_at(100.0, 0.0));
  Move move = Move::kStop;
  ASSERT_TRUE(runner.next(sees_at(100.0, 0.0), &move));
  EXPECT_EQ(move, Move::kForward);
  ASSERT_TRUE(runner.next(sees_at(100.0, deg(60.0), false), &move));  // a held, stale position
  EXPECT_EQ(move, Move::kTurnLeft);
}

TEST(ActionSetTest, SearchingEndsEarlyWhenTheEscapeeIsFound) {
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  runner.start(kSearching, unknown());
  Move move = Move::kStop;
  ASSERT_TRUE(runner.next(unknown(), &move));
  EXPECT_TRUE(move == Move::kTurnLeft || move == Move::kTurnRight);
  ASSERT_TRUE(runner.next(unknown(), &move));
  EXPECT_FALSE(runner.next(sees_at(150.0, deg(40.0)), &move));  // seen, or reported by a teammate
  EXPECT_EQ(runner.cycles(), 2u);
  EXPECT_FALSE(runner.active());
}

TEST(ActionSetTest, SearchingLastsAtMostMacroLength) {
  ChaserParams p;
  p.macro_length = 3;
  MacroRunner runner(HuntingParams::from(p));
  runner.start(kSearching, unknown());
  Move move = Move::kStop;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(runner.next(unknown(), &move));
  EXPECT_FALSE(runner.next(unknown(), &move));
}

TEST(ActionSetTest, SearchingTurnsTowardWhereTheEscapeeWasLast) {
  MacroRunner runner(HuntingParams::from(ChaserParams{}));
  MacroInput in = sees_at(100.0, deg(-90.0), false);  // held position, to the right
  runner.start(kSearching, in);
  Move move = Move::kStop;
  ASSERT_TRUE(runner.next(in, &move));
  EXPECT_EQ(move, Move::kTurnRight);
}

}  // namespace
}  // namespace pursuit::agents
