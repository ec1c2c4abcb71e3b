#include "world/physics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bus/geometry.hpp"
#include "bus/random.hpp"
#include "tests/support/world_scenarios.hpp"
#include "world/arena.hpp"
#include "world/rounds.hpp"

namespace pursuit::world {
namespace {

using bus::Contact;
using bus::Move;
using testing::all;
using testing::make_state;
using testing::params_with;

constexpr double kTol = 1e-6;

TEST(KinematicsTest, EachSimpleMoveDoesWhatTheNotesSay) {
  const WorldParams p;
  RobotTruth chaser;
  chaser.role = bus::Role::kChaser;
  chaser.pose = {100, 100, 0.0};
  auto motion = [&](Move m, double turn = 0.0) { return kinematics(p, chaser, {m, turn}); };

  Motion m = motion(Move::kForward);
  EXPECT_NEAR(m.dx, 5.0, kTol);
  EXPECT_NEAR(m.dy, 0.0, kTol);
  EXPECT_EQ(m.direction, 1.0);

  m = motion(Move::kStop);
  EXPECT_EQ(m.dx, 0.0);
  EXPECT_EQ(m.dy, 0.0);
  EXPECT_EQ(m.heading, 0.0);

  m = motion(Move::kTurnLeft);
  EXPECT_NEAR(m.heading, bus::deg(30), kTol);
  EXPECT_EQ(m.dx, 0.0);
  m = motion(Move::kTurnRight);
  EXPECT_NEAR(m.heading, -bus::deg(30), kTol);

  m = motion(Move::kBackward);
  EXPECT_NEAR(m.dx, -2.5, kTol);
  EXPECT_NEAR(m.dy, 0.0, kTol);
  EXPECT_EQ(m.direction, -1.0);
  EXPECT_EQ(m.heading, 0.0);

  // Left-back: backs away diagonally to the rear-left, still facing ahead.
  m = motion(Move::kLeftBack);
  EXPECT_NEAR(m.dx, -2.5 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(m.dy, 2.5 * std::sqrt(0.5), kTol);
  EXPECT_EQ(m.heading, 0.0);
  m = motion(Move::kRightBack);
  EXPECT_NEAR(m.dx, -2.5 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(m.dy, -2.5 * std::sqrt(0.5), kTol);
}

TEST(KinematicsTest, SteerIsClampedToTheTurnLimitThenForward) {
  const WorldParams p;
  RobotTruth escapee;
  escapee.role = bus::Role::kEscapee;
  escapee.pose = {100, 100, 0.0};
  Motion m = kinematics(p, escapee, {Move::kSteer, 2.0});
  EXPECT_NEAR(m.heading, bus::deg(45), kTol);
  EXPECT_NEAR(std::hypot(m.dx, m.dy), 10.0, kTol);
  EXPECT_NEAR(std::atan2(m.dy, m.dx), bus::deg(45), kTol);
  m = kinematics(p, escapee, {Move::kSteer, -0.1});
  EXPECT_NEAR(m.heading, -0.1, kTol);
  m = kinematics(p, escapee, {Move::kSteer, std::nan("")});
  EXPECT_EQ(m.heading, 0.0);
}

TEST(KinematicsTest, HeadingWrapsIntoHalfOpenInterval) {
  const WorldParams p;
  RobotTruth chaser;
  chaser.pose = {100, 100, bus::kPi - 0.1};
  const Motion m = kinematics(p, chaser, {Move::kTurnLeft, 0.0});
  EXPECT_GT(m.heading, -bus::kPi);
  EXPECT_LE(m.heading, bus::kPi);
  EXPECT_NEAR(m.heading, bus::wrap_angle(bus::kPi - 0.1 + bus::deg(30)), kTol);
}

TEST(KinematicsTest, HeadingSetFromOutsideIsNotServedFromTheTrigCache) {
  const WorldParams p = params_with(1);
  WorldState s = make_state({{300, 300, 0}, {100, 100, 0}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;
  step(p, s, moves);  // caches cos/sin of heading 0
  EXPECT_NEAR(s.robots[1].pose.x, 105.0, kTol);
  s.robots[1].pose.heading = bus::kPi / 2;  // a test (or a tool) moves the robot by hand
  step(p, s, moves);
  EXPECT_NEAR(s.robots[1].pose.x, 105.0, kTol);
  EXPECT_NEAR(s.robots[1].pose.y, 105.0, kTol);
}

TEST(CollisionTest, WallStopsRobotAtContact) {
  const WorldParams p = params_with(1);
  WorldState s = make_state({{300, 300, 0}, {13, 100, bus::kPi}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;
  const StepEvents ev = step(p, s, moves);
  EXPECT_NEAR(s.robots[1].pose.x, 10.0, kTol);
  EXPECT_GE(s.robots[1].pose.x, 10.0);
  EXPECT_NEAR(s.robots[1].speed, 3.0, kTol);
  EXPECT_EQ(ev.blocked, 1u << 1);
}

TEST(CollisionTest, WallContactGoesFirstRepeatedFreedNone) {
  const WorldParams p = params_with(1);
  WorldState s = make_state({{300, 300, 0}, {13, 100, bus::kPi}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;
  step(p, s, moves);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kFirst);
  step(p, s, moves);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kRepeated);
  moves[1].move = Move::kTurnLeft;  // turning in place keeps touching
  for (int i = 0; i < 6; ++i) step(p, s, moves);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kRepeated);
  EXPECT_NEAR(s.robots[1].pose.heading, 0.0, kTol);
  moves[1].move = Move::kForward;
  step(p, s, moves);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kFreed);
  step(p, s, moves);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kNone);
  EXPECT_EQ(s.robots[0].wall_contact, Contact::kNone);
}

TEST(CollisionTest, ObstacleFaceStopsRobot) {
  WorldParams p = params_with(1);
  p.obstacles = {{100, 100, 50, 50}};
  WorldState s = make_state({{300, 300, 0}, {87, 125, 0}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;
  step(p, s, moves);
  EXPECT_NEAR(s.robots[1].pose.x, 90.0, kTol);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kFirst);
}

TEST(CollisionTest, ObstacleCornerStopsDiagonalApproach) {
  WorldParams p = params_with(1);
  p.obstacles = {{100, 100, 50, 50}};
  // Heading at the corner (100, 100) along the diagonal: stops where centre is r from the corner.
  const double start = 100.0 - 10.0 / std::sqrt(2.0) - 2.0;
  WorldState s = make_state({{300, 300, 0}, {start, start, bus::deg(45)}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;
  step(p, s, moves);
  EXPECT_NEAR(bus::distance(bus::position(s.robots[1].pose), {100, 100}), 10.0, kTol);
  EXPECT_EQ(s.robots[1].wall_contact, Contact::kFirst);
}

TEST(CollisionTest, FastRobotCannotTunnelThroughThinObstacle) {
  WorldParams p = params_with(1);
  p.escapee_speed = 50.0;
  p.obstacles = {{200, 250, 0.5, 100}};
  WorldState s = make_state({{185, 300, 0}, {500, 500, 0}});
  Moves moves = all(Move::kStop);
  moves[0].move = Move::kForward;
  step(p, s, moves);
  EXPECT_NEAR(s.robots[0].pose.x, 190.0, kTol);
}

TEST(CollisionTest, HeadOnChasersStopTouchingAndReportTeammateContact) {
  const WorldParams p = params_with(2);
  WorldState s = make_state({{500, 500, 0}, {100, 100, 0}, {128, 100, bus::kPi}});
  step(p, s, all(Move::kForward));
  const double d = bus::distance(bus::position(s.robots[1].pose), bus::position(s.robots[2].pose));
  EXPECT_GE(d, 20.0);
  EXPECT_NEAR(d, 20.0, kTol);
  EXPECT_NEAR(s.robots[1].pose.x, 105.0, kTol);  // chaser 1 moves first, chaser 2 is cut short
  EXPECT_EQ(s.robots[1].teammate_contact, Contact::kFirst);
  EXPECT_EQ(s.robots[2].teammate_contact, Contact::kFirst);
  EXPECT_EQ(s.robots[0].teammate_contact, Contact::kNone);
  // Backing apart frees them.
  step(p, s, all(Move::kBackward));
  EXPECT_EQ(s.robots[1].teammate_contact, Contact::kFreed);
  EXPECT_EQ(s.robots[2].teammate_contact, Contact::kFreed);
}

TEST(CollisionTest, EscapeeTouchingChaserIsTeammateContactForEscapee) {
  WorldParams p = params_with(1);
  p.capture_distance = 25.0;
  WorldState s = make_state({{100, 100, 0}, {125, 100, bus::kPi}});
  Moves moves = all(Move::kStop);
  moves[0].move = Move::kForward;
  const StepEvents ev = step(p, s, moves);
  EXPECT_EQ(s.robots[0].teammate_contact, Contact::kFirst);
  EXPECT_TRUE(s.robots[1].escapee_touch);
  EXPECT_TRUE(ev.captured);
}

// Independent checks of the invariants, with their own arithmetic.
void expect_valid(const WorldParams& p, const WorldState& s, int cycle) {
  const double r = p.robot_radius;
  for (int i = 0; i < s.robot_count; ++i) {
    const bus::Pose& a = s.robots[i].pose;
    ASSERT_TRUE(a.x >= r - 1e-9 && a.x <= p.arena_width - r + 1e-9) << "cycle " << cycle;
    ASSERT_TRUE(a.y >= r - 1e-9 && a.y <= p.arena_height - r + 1e-9) << "cycle " << cycle;
    ASSERT_TRUE(a.heading > -bus::kPi && a.heading <= bus::kPi) << "cycle " << cycle;
    for (const bus::Rect& o : p.obstacles) {
      const double cx = std::fmin(std::fmax(a.x, o.x), o.x + o.width);
      const double cy = std::fmin(std::fmax(a.y, o.y), o.y + o.height);
      ASSERT_GE(std::hypot(a.x - cx, a.y - cy), r - 1e-9) << "cycle " << cycle << " robot " << i;
    }
    for (int j = i + 1; j < s.robot_count; ++j) {
      const bus::Pose& b = s.robots[j].pose;
      ASSERT_GE(std::hypot(a.x - b.x, a.y - b.y), 2 * r - 1e-9)
          << "cycle " << cycle << " robots " << i << "," << j;
    }
  }
}

// Random walks that favour moving, with robots kept near each other and the obstacles.
void random_walk(WorldParams p, uint64_t seed, int steps) {
  WorldState s;
  ASSERT_TRUE(start_round(p, s, 1, training_start_rng(seed, 1)));
  bus::Rng rng(seed);
  uint32_t round = 1;
  for (int t = 0; t < steps; ++t) {
    Moves moves{};
    for (int i = 0; i < s.robot_count; ++i) {
      moves[i].move = static_cast<Move>(rng.below(bus::kMoveCount));
      if (rng.below(3) == 0) moves[i].move = Move::kForward;
      moves[i].turn = rng.uniform(-1.0, 1.0);
    }
    const StepEvents ev = step(p, s, moves);
    expect_valid(p, s, t);
    if (::testing::Test::HasFatalFailure()) return;
    if (ev.round_over) {
      round++;
      ASSERT_TRUE(start_round(p, s, round, training_start_rng(seed, round)));
    }
  }
}

TEST(CollisionTest, RandomWalksNeverLeaveArenaEnterObstacleOrOverlap) {
  WorldParams p;
  p.chasers = 3;
  p.arena_width = 200;
  p.arena_height = 200;
  p.min_start_separation = 30;
  p.capture_distance = 20.0;  // touching is capture; keeps rounds long enough to crowd
  p.max_cycles = 2000;
  p.obstacles = {{60, 60, 30, 30}, {120, 20, 5, 100}, {20, 150, 100, 2}};
  random_walk(p, 7, 100000);
}

TEST(CollisionTest, RandomWalksWithManyChasersStayValid) {
  WorldParams p;
  p.chasers = bus::kMaxChasers;
  p.min_start_separation = 30;
  p.obstacles = {{200, 200, 200, 200}};
  random_walk(p, 11, 20000);
}

TEST(CaptureTest, ChaserWithinCaptureDistanceEndsRound) {
  const WorldParams p = params_with(1);
  WorldState s = make_state({{100, 100, 0}, {130, 100, bus::kPi}});
  Moves moves = all(Move::kStop);
  moves[1].move = Move::kForward;  // 30 -> 25: exactly at capture distance captures
  const StepEvents ev = step(p, s, moves);
  EXPECT_TRUE(ev.round_over);
  EXPECT_TRUE(ev.captured);
  EXPECT_EQ(ev.captor, 1);
  EXPECT_EQ(ev.cycles, 1u);
  EXPECT_TRUE(s.round_over);
  EXPECT_TRUE(s.captured);
  EXPECT_EQ(s.captor, 1);
}

TEST(CaptureTest, NearestChaserIsCaptor) {
  const WorldParams p = params_with(3);
  WorldState s = make_state({{300, 300, 0}, {324, 300, 0}, {300, 278, 0}, {500, 500, 0}});
  const StepEvents ev = step(p, s, all(Move::kStop));
  EXPECT_TRUE(ev.captured);
  EXPECT_EQ(ev.captor, 2);
}

TEST(CaptureTest, TieGoesToLowestId) {
  const WorldParams p = params_with(3);
  WorldState s = make_state({{300, 300, 0}, {500, 500, 0}, {322, 300, 0}, {278, 300, 0}});
  const StepEvents ev = step(p, s, all(Move::kStop));
  EXPECT_TRUE(ev.captured);
  EXPECT_EQ(ev.captor, 2);
}

TEST(CaptureTest, RoundEndsUncapturedAfterMaxCycles) {
  WorldParams p = params_with(1);
  p.max_cycles = 3;
  WorldState s = make_state({{100, 100, 0}, {400, 400, 0}});
  EXPECT_FALSE(step(p, s, all(Move::kStop)).round_over);
  EXPECT_FALSE(step(p, s, all(Move::kStop)).round_over);
  const StepEvents ev = step(p, s, all(Move::kStop));
  EXPECT_TRUE(ev.round_over);
  EXPECT_FALSE(ev.captured);
  EXPECT_EQ(ev.cycles, 3u);
}

TEST(CaptureTest, FinishedRoundIsNotStepped) {
  WorldParams p = params_with(1);
  p.max_cycles = 1;
  WorldState s = make_state({{100, 100, 0}, {400, 400, 0}});
  step(p, s, all(Move::kStop));
  const uint64_t before = state_hash(s);
  const StepEvents ev = step(p, s, all(Move::kForward));
  EXPECT_TRUE(ev.round_over);
  EXPECT_EQ(state_hash(s), before);
  EXPECT_EQ(s.cycle, 1u);
}

TEST(StateHashTest, OneBitOfAnyPoseChangesIt) {
  WorldState a = make_state({{100, 100, 0}, {400, 400, 0}});
  WorldState b = a;
  EXPECT_EQ(state_hash(a), state_hash(b));
  b.robots[1].pose.heading = std::nextafter(0.0, 1.0);
  EXPECT_NE(state_hash(a), state_hash(b));
  b = a;
  b.cycle = 1;
  EXPECT_NE(state_hash(a), state_hash(b));
}

}  // namespace
}  // namespace pursuit::world
