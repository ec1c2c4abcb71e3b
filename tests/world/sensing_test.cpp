#include "world/sensing.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bus/geometry.hpp"
#include "tests/support/world_scenarios.hpp"
#include "world/physics.hpp"

namespace pursuit::world {
namespace {

using testing::make_state;
using testing::params_with;

constexpr double kTol = 1e-9;

// A target at (distance, angle) in the frame of a seer at (300, 300) facing `heading`.
bus::Point at(double distance, double angle_deg, double heading = 0.3) {
  return bus::from_polar({300, 300, heading}, {distance, bus::deg(angle_deg)});
}

uint8_t fields(const WorldParams& p, double distance, double angle_deg) {
  return seen_fields(p, {300, 300, 0.3}, at(distance, angle_deg));
}

TEST(SensingTest, FarFieldIsTheFanAhead) {
  const WorldParams p;
  EXPECT_EQ(fields(p, 150, 0), bus::kFarField);
  EXPECT_EQ(fields(p, 150, 30), bus::kFarField);
  EXPECT_EQ(fields(p, 150, -30), bus::kFarField);
  EXPECT_EQ(fields(p, 150, 50), 0);
  EXPECT_EQ(fields(p, 150, 180), 0);
}

TEST(SensingTest, ExactlyOnHalfAngleIsSeen) {
  const WorldParams p;
  EXPECT_EQ(fields(p, 150, 45), bus::kFarField);
  EXPECT_EQ(fields(p, 150, -45), bus::kFarField);
  EXPECT_EQ(fields(p, 150, 45.001), 0);
  EXPECT_EQ(fields(p, 150, -45.001), 0);
}

TEST(SensingTest, ExactlyAtFarRangeIsSeen) {
  const WorldParams p;
  // Axis-aligned so that the distance is exact.
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {500, 300}), bus::kFarField);
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {500.001, 300}), 0);
}

TEST(SensingTest, NearFieldIsTheWholeCircleInclusive) {
  const WorldParams p;
  EXPECT_EQ(fields(p, 40, 180), bus::kNearField);
  EXPECT_EQ(fields(p, 40, 90), bus::kNearField);
  EXPECT_EQ(fields(p, 40, 10), bus::kFarField | bus::kNearField);
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {250, 300}), bus::kNearField);  // exactly 50 behind
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {249.999, 300}), 0);
}

TEST(SensingTest, ObstacleBlocksFarAndNearField) {
  WorldParams p;
  p.obstacles = {{340, 290, 10, 20}};
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {400, 300}), 0);  // far, behind the obstacle
  p.obstacles = {{320, 295, 5, 10}};
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {340, 300}), 0);  // near, behind the obstacle
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {340, 320}), bus::kFarField | bus::kNearField);
}

TEST(SensingTest, LineGrazingObstacleEdgeIsNotBlocked) {
  WorldParams p;
  p.obstacles = {{320, 300, 20, 20}};  // its lower face lies on the line of sight
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {400, 300}), bus::kFarField);
  p.obstacles = {{320, 299.9, 20, 20}};
  EXPECT_EQ(seen_fields(p, {300, 300, 0}, {400, 300}), 0);
}

TEST(SensingTest, PerceptsAreInSeersFrameCounterClockwisePositive) {
  const WorldParams p = params_with(2);
  // Escapee faces +y; chaser 1 to its left (-x), chaser 2 far off behind.
  WorldState s = make_state({{300, 300, bus::kPi / 2}, {270, 300, 0}, {300, 50, 0}});
  bus::Observation obs;
  sense(p, s, 0, &obs);
  ASSERT_EQ(obs.percept_count, 1);
  EXPECT_EQ(obs.percepts[0].id, 1);
  EXPECT_EQ(obs.percepts[0].role, bus::Role::kChaser);
  EXPECT_EQ(obs.percepts[0].fields, bus::kNearField);
  EXPECT_NEAR(obs.percepts[0].distance, 30.0, kTol);
  EXPECT_NEAR(obs.percepts[0].angle, bus::kPi / 2, kTol);

  // Chaser 1 faces +x and sees the escapee dead ahead in both fields.
  sense(p, s, 1, &obs);
  ASSERT_EQ(obs.percept_count, 1);
  EXPECT_EQ(obs.percepts[0].id, bus::kEscapeeId);
  EXPECT_EQ(obs.percepts[0].role, bus::Role::kEscapee);
  EXPECT_EQ(obs.percepts[0].fields, bus::kFarField | bus::kNearField);
  EXPECT_NEAR(obs.percepts[0].angle, 0.0, kTol);
}

TEST(SensingTest, PerceptsListEverySeenRobotInSlotOrder) {
  const WorldParams p = params_with(3);
  WorldState s = make_state({{400, 300, 0}, {300, 300, 0}, {350, 320, 0}, {330, 280, 0}});
  bus::Observation obs;
  sense(p, s, 1, &obs);
  ASSERT_EQ(obs.percept_count, 3);
  EXPECT_EQ(obs.percepts[0].id, bus::kEscapeeId);
  EXPECT_EQ(obs.percepts[1].id, 2);
  EXPECT_EQ(obs.percepts[2].id, 3);
  EXPECT_GT(obs.percepts[1].angle, 0.0);
  EXPECT_LT(obs.percepts[2].angle, 0.0);
}

TEST(SensingTest, WallDistanceAngleAndFreeDistanceAhead) {
  const WorldParams p = params_with(1);
  WorldState s = make_state({{30, 300, bus::kPi / 2}, {300, 300, 0}});
  bus::Observation obs;
  sense(p, s, 0, &obs);
  EXPECT_NEAR(obs.wall_distance, 30.0, kTol);
  EXPECT_NEAR(obs.wall_angle, bus::kPi / 2, kTol);  // left wall is to its left
  EXPECT_NEAR(obs.wall_ahead, 300.0, kTol);         // top wall, centre to wall
}

TEST(SensingTest, ObstacleCountsAsWall) {
  WorldParams p = params_with(1);
  p.obstacles = {{100, 280, 40, 40}};
  WorldState s = make_state({{300, 300, bus::kPi}, {500, 500, 0}});
  bus::Observation obs;
  sense(p, s, 0, &obs);
  EXPECT_NEAR(obs.wall_ahead, 160.0, kTol);
  EXPECT_NEAR(obs.wall_distance, 160.0, kTol);
  EXPECT_NEAR(obs.wall_angle, 0.0, kTol);
}

TEST(SensingTest, ObservationCarriesPoseContactsAndRoundFlags) {
  WorldParams p = params_with(1);
  p.max_cycles = 2;
  WorldState s = make_state({{300, 300, 0}, {13, 100, bus::kPi}});
  Moves moves = testing::all(bus::Move::kStop);
  moves[1].move = bus::Move::kForward;
  step(p, s, moves);
  bus::Observation obs;
  build_observation(p, s, 1, {42, true, 1}, &obs);
  EXPECT_EQ(obs.experiment_id, 42u);
  EXPECT_EQ(obs.robot_id, 1);
  EXPECT_EQ(obs.round, 1u);
  EXPECT_EQ(obs.cycle, 1u);
  EXPECT_NEAR(obs.pose.x, 10.0, 1e-6);
  EXPECT_NEAR(obs.speed, 3.0, 1e-6);
  EXPECT_EQ(obs.wall_contact, bus::Contact::kFirst);
  EXPECT_EQ(obs.teammate_contact, bus::Contact::kNone);
  EXPECT_FALSE(obs.round_over);
  EXPECT_TRUE(obs.evaluation);
  EXPECT_EQ(obs.escapee_strategy, 1);
  step(p, s, moves);
  build_observation(p, s, 1, {42, false, 0}, &obs);
  EXPECT_TRUE(obs.round_over);
  EXPECT_FALSE(obs.captured);
  EXPECT_EQ(obs.captor, 0);
}

}  // namespace
}  // namespace pursuit::world
