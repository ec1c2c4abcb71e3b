#include "agents/escapee_estimate.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace pursuit::agents {
namespace {

// The escapee truly is here in every test.
constexpr bus::Point kEscapee{30.0, 40.0};

// A sighting of kEscapee from `from`, as the world's sensing would give it.
bus::Polar sight(const bus::Pose& from) { return bus::to_polar(from, kEscapee); }

TEST(EscapeeEstimateTest, UnknownBeforeAnySighting) {
  EscapeeEstimate e;
  e.begin_cycle(0);
  const EscapeeFix fix = e.fuse();
  EXPECT_FALSE(fix.known);
  EXPECT_EQ(fix.source, EstimateSource::kNone);
  const bus::Polar rel = e.relative_to({0.0, 0.0, 0.0});
  EXPECT_EQ(rel.distance, 0.0);
}

TEST(EscapeeEstimateTest, OwnSightingGivesTheGlobalPosition) {
  EscapeeEstimate e;
  const bus::Pose self{10.0, 10.0, 2.0};
  e.begin_cycle(3);
  e.add_own(self, sight(self).distance, sight(self).angle);
  const EscapeeFix fix = e.fuse();
  ASSERT_TRUE(fix.known);
  EXPECT_EQ(fix.source, EstimateSource::kSelf);
  EXPECT_EQ(fix.age, 0u);
  EXPECT_NEAR(fix.position.x, kEscapee.x, 1e-9);
  EXPECT_NEAR(fix.position.y, kEscapee.y, 1e-9);
  const bus::Polar rel = e.relative_to(self);
  EXPECT_NEAR(rel.distance, std::hypot(20.0, 30.0), 1e-9);
  EXPECT_NEAR(rel.angle, sight(self).angle, 1e-9);
}

TEST(EscapeeEstimateTest, TeammateReportIsConvertedFromTheReportersFrame) {
  EscapeeEstimate e;
  // The reporter at (10, 0) faces +y; the escapee 5 ahead of it is at (10, 5).
  e.begin_cycle(7);
  e.add_teammate(7, {10.0, 0.0, bus::kPi / 2.0}, 5.0, 0.0);
  const EscapeeFix fix = e.fuse();
  ASSERT_TRUE(fix.known);
  EXPECT_EQ(fix.source, EstimateSource::kTeammate);
  EXPECT_NEAR(fix.position.x, 10.0, 1e-9);
  EXPECT_NEAR(fix.position.y, 5.0, 1e-9);
}

TEST(EscapeeEstimateTest, OwnSightingWinsOverTeammates) {
  EscapeeEstimate e;
  const bus::Pose self{0.0, 0.0, 0.0};
  e.begin_cycle(1);
  e.add_teammate(1, {100.0, 0.0, 0.0}, 10.0, 0.0);  // a teammate that claims (110, 0)
  e.add_own(self, sight(self).distance, sight(self).angle);
  const EscapeeFix fix = e.fuse();
  EXPECT_EQ(fix.source, EstimateSource::kSelf);
  EXPECT_NEAR(fix.position.x, kEscapee.x, 1e-9);
  EXPECT_EQ(fix.sightings, 1);
}

TEST(EscapeeEstimateTest, SeveralTeammatesAreAveraged) {
  EscapeeEstimate e;
  e.begin_cycle(2);
  e.add_teammate(2, {0.0, 0.0, 0.0}, 10.0, 0.0);             // sees (10, 0)
  e.add_teammate(2, {20.0, 4.0, bus::kPi}, 10.0, 0.0);       // sees (10, 4)
  const EscapeeFix fix = e.fuse();
  EXPECT_EQ(fix.source, EstimateSource::kTeammate);
  EXPECT_EQ(fix.sightings, 2);
  EXPECT_NEAR(fix.position.x, 10.0, 1e-9);
  EXPECT_NEAR(fix.position.y, 2.0, 1e-9);
}

TEST(EscapeeEstimateTest, FresherTeammateReportBeatsALateOne) {
  EscapeeEstimate e;
  e.begin_cycle(10);
  e.add_teammate(8, {0.0, 0.0, 0.0}, 10.0, 0.0);   // late: (10, 0) two cycles ago
  e.add_teammate(10, {0.0, 0.0, 0.0}, 20.0, 0.0);  // fresh: (20, 0)
  e.add_teammate(9, {0.0, 0.0, 0.0}, 30.0, 0.0);   // late, ignored
  const EscapeeFix fix = e.fuse();
  EXPECT_EQ(fix.source, EstimateSource::kTeammate);
  EXPECT_EQ(fix.sightings, 1);
  EXPECT_NEAR(fix.position.x, 20.0, 1e-9);
}

TEST(EscapeeEstimateTest, WithoutSightingTheLastFixIsHeldThenForgotten) {
  EscapeeEstimate e(3);
  e.begin_cycle(5);
  e.add_teammate(5, {0.0, 0.0, 0.0}, 10.0, 0.0);
  e.fuse();
  for (uint32_t c = 6; c <= 8; ++c) {
    e.begin_cycle(c);
    const EscapeeFix fix = e.fuse();
    ASSERT_TRUE(fix.known) << c;
    EXPECT_EQ(fix.source, EstimateSource::kPrediction);
    EXPECT_EQ(fix.age, c - 5);
    EXPECT_NEAR(fix.position.x, 10.0, 1e-9);
  }
  e.begin_cycle(9);
  EXPECT_FALSE(e.fuse().known);  // older than 3 cycles
  EXPECT_FALSE(e.current().known);
}

TEST(EscapeeEstimateTest, LateReportOlderThanTheHeldFixDoesNotReplaceIt) {
  EscapeeEstimate e;
  const bus::Pose self{0.0, 0.0, 0.0};
  e.begin_cycle(4);
  e.add_own(self, sight(self).distance, sight(self).angle);
  e.fuse();
  e.begin_cycle(5);
  e.add_teammate(3, {0.0, 0.0, 0.0}, 10.0, 0.0);  // from before the own sighting
  const EscapeeFix fix = e.fuse();
  EXPECT_EQ(fix.source, EstimateSource::kPrediction);
  EXPECT_EQ(fix.age, 1u);
  EXPECT_NEAR(fix.position.x, kEscapee.x, 1e-9);
}

TEST(EscapeeEstimateTest, BadAndUnseenReportsAreIgnored) {
  EscapeeEstimate e;
  e.begin_cycle(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.add_teammate(1, {0.0, 0.0, 0.0}, nan, 0.0);
  e.add_teammate(1, {0.0, 0.0, 0.0}, -1.0, 0.0);
  e.add_teammate(2, {0.0, 0.0, 0.0}, 10.0, 0.0);  // from the future
  e.add_own({nan, 0.0, 0.0}, 10.0, 0.0);
  bus::TeamReport unseen;
  unseen.cycle = 1;
  unseen.escapee_seen = false;
  unseen.escapee_distance = 10.0;
  e.add_report(unseen);
  EXPECT_FALSE(e.fuse().known);
  bus::TeamReport seen = unseen;
  seen.escapee_seen = true;
  e.add_report(seen);
  EXPECT_TRUE(e.fuse().known);
}

TEST(EscapeeEstimateTest, VelocityFromSuccessiveFixes) {
  EscapeeEstimate e(10, 0.5);
  const bus::Pose self{0.0, 0.0, 0.0};
  auto see = [&](uint32_t cycle, bus::Point p) {
    e.begin_cycle(cycle);
    const bus::Polar rel = bus::to_polar(self, p);
    e.add_own(self, rel.distance, rel.angle);
    e.fuse();
  };
  bus::Point v;
  see(0, {100.0, 0.0});
  EXPECT_FALSE(e.velocity(&v));  // one fix says nothing of motion
  see(1, {100.0, 10.0});
  ASSERT_TRUE(e.velocity(&v));
  EXPECT_NEAR(v.x, 0.0, 1e-9);
  EXPECT_NEAR(v.y, 10.0, 1e-9);
  see(3, {100.0, 30.0});  // two cycles later, 20 further: the same 10 per cycle
  ASSERT_TRUE(e.velocity(&v));
  EXPECT_NEAR(v.y, 10.0, 1e-9);
  see(4, {110.0, 30.0});  // turned: smoothed half-way
  ASSERT_TRUE(e.velocity(&v));
  EXPECT_NEAR(v.x, 5.0, 1e-9);
  EXPECT_NEAR(v.y, 5.0, 1e-9);
  // Unseen for longer than the memory: no velocity, but the last fix is still known.
  e.begin_cycle(20);
  e.fuse();
  EXPECT_FALSE(e.velocity(&v));
  bus::Point last;
  ASSERT_TRUE(e.last_fix(&last));
  EXPECT_NEAR(last.x, 110.0, 1e-9);
  e.reset();
  EXPECT_FALSE(e.last_fix(&last));
}

TEST(EscapeeEstimateTest, ResetForgetsTheRound) {
  EscapeeEstimate e;
  e.begin_cycle(9);
  e.add_teammate(9, {0.0, 0.0, 0.0}, 10.0, 0.0);
  EXPECT_TRUE(e.fuse().known);
  e.reset();
  EXPECT_FALSE(e.current().known);
  e.begin_cycle(0);
  EXPECT_FALSE(e.fuse().known);
}

}  // namespace
}  // namespace pursuit::agents
