// The one copy of the content rules a receiver applies to a sample (bus/sample_checks.hpp), on the
// plain structs, whatever bus brought them: numbers finite, enums, ids and bit sets in range,
// positions inside the arena plus a margin.
#include "bus/sample_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/dds/samples.hpp"

namespace pursuit::bus {
namespace {

using namespace testing;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const ArenaBounds kArena{600.0, 600.0};

TEST(SampleChecksTest, SamplesWithEveryFieldSetAreUsable) {
  EXPECT_EQ(check_content(sample_observation(), kArena), std::nullopt);
  EXPECT_EQ(check_content(sample_report(), kArena), std::nullopt);
  EXPECT_EQ(check_content(sample_action()), std::nullopt);
  EXPECT_EQ(check_content(sample_status()), std::nullopt);
  EXPECT_EQ(check_content(sample_state()), std::nullopt);
  EXPECT_EQ(check_content(sample_control()), std::nullopt);
  EXPECT_EQ(check_content(sample_human()), std::nullopt);
}

TEST(SampleChecksTest, NotFiniteNumbersAreRejected) {
  for (double bad : {kNaN, kInf, -kInf}) {
    Observation o = sample_observation();
    o.percepts[3].distance = bad;
    EXPECT_EQ(check_content(o, kArena), Reject::kNotFinite);
    o = sample_observation();
    o.wall_ahead = bad;
    EXPECT_EQ(check_content(o, kArena), Reject::kNotFinite);

    TeamReport r = sample_report();
    r.pose.heading = bad;
    EXPECT_EQ(check_content(r, kArena), Reject::kNotFinite);
    r = sample_report();
    r.escapee_distance = bad;
    EXPECT_EQ(check_content(r, kArena), Reject::kNotFinite);
    r.escapee_seen = false;  // not seen, yet a NaN is never honest
    EXPECT_EQ(check_content(r, kArena), Reject::kNotFinite);

    Action a = sample_action();
    a.turn = bad;
    EXPECT_EQ(check_content(a), Reject::kNotFinite);
    a = sample_action();
    a.trace.estimate_y = bad;
    EXPECT_EQ(check_content(a), Reject::kNotFinite) << "a trace is checked like the move";

    RobotStatus st = sample_status();
    st.forecast_rms = bad;
    EXPECT_EQ(check_content(st), Reject::kNotFinite);

    WorldState s = sample_state();
    s.traces[3].reward = bad;
    EXPECT_EQ(check_content(s), Reject::kNotFinite);
    s = sample_state();
    s.robots[5].pose.y = bad;
    EXPECT_EQ(check_content(s), Reject::kNotFinite);
  }
}

TEST(SampleChecksTest, EntriesBeyondTheCountAreNotInspected) {
  Observation o = sample_observation();
  o.percept_count = 2;
  o.percepts[5].distance = kNaN;
  EXPECT_EQ(check_content(o, kArena), std::nullopt);
  WorldState s = sample_state();
  s.robot_count = 2;
  s.traces[5].reward = kNaN;
  s.sees[5] = 0xFFFF;
  s.robots[5].id = 99;
  EXPECT_EQ(check_content(s), std::nullopt);
}

TEST(SampleChecksTest, EnumsIdsAndBitsOutOfRangeAreRejected) {
  Observation o = sample_observation();
  o.wall_contact = static_cast<Contact>(4);
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.percepts[0].role = static_cast<Role>(2);
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.percepts[1].fields = 4;
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.percepts[2].id = kMaxChasers + 1;  // no such robot
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o.percepts[2].id = kWorldId;
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.percept_count = kMaxPercepts + 1;
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);

  Action a = sample_action();
  a.move = static_cast<Move>(kMoveCount);
  EXPECT_EQ(check_content(a), Reject::kOutOfRange);
  a = sample_action();
  a.trace.reports = 0x8000;  // chaser 16 does not exist
  EXPECT_EQ(check_content(a), Reject::kOutOfRange);
  a = sample_action();
  a.trace.mate = kEscapeeId;  // a teammate is a chaser
  EXPECT_EQ(check_content(a), Reject::kOutOfRange);
  a.trace.mate = kMaxChasers + 1;
  EXPECT_EQ(check_content(a), Reject::kOutOfRange);
  a.trace.mate = 0;  // none known
  EXPECT_EQ(check_content(a), std::nullopt);

  Control c = sample_control();
  c.command = Command::kStep;  // the last command
  EXPECT_EQ(check_content(c), std::nullopt);
  c.command = static_cast<Command>(8);
  EXPECT_EQ(check_content(c), Reject::kOutOfRange);
  c = sample_control();
  c.strategy = static_cast<EscapeeStrategy>(3);
  EXPECT_EQ(check_content(c), Reject::kOutOfRange);

  RobotStatus st = sample_status();
  st.kind = static_cast<StatusKind>(5);
  EXPECT_EQ(check_content(st), Reject::kOutOfRange);
  st = sample_status();
  st.links[0].topic = static_cast<Topic>(kTopicCount);
  EXPECT_EQ(check_content(st), Reject::kOutOfRange);
  st = sample_status();
  st.robot_id = 500;
  EXPECT_EQ(check_content(st), Reject::kOutOfRange);
  st = sample_status();
  st.link_count = kMaxLinkCounters + 1;
  EXPECT_EQ(check_content(st), Reject::kOversized);

  WorldState s = sample_state();
  s.traces[1].reports_lost = 0x8000;
  EXPECT_EQ(check_content(s), Reject::kOutOfRange);
  s = sample_state();
  s.robots[3].id = kWorldId;
  EXPECT_EQ(check_content(s), Reject::kOutOfRange);
  s = sample_state();
  s.escapee_strategy = 3;
  EXPECT_EQ(check_content(s), Reject::kOutOfRange);
  s = sample_state();
  s.robot_count = kMaxRobots + 1;
  EXPECT_EQ(check_content(s), Reject::kOversized);

  HumanInput h = sample_human();
  h.keys = 16;
  EXPECT_EQ(check_content(h), Reject::kOutOfRange);
}

TEST(SampleChecksTest, PositionsAndDistancesMustFitTheArena) {
  Observation o = sample_observation();
  o.pose.x = 600.0 + 0.1 * 600.0 + 1.0;  // beyond the margin
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.pose.x = 600.0 + 0.05 * 600.0;  // within it: rounding at a wall is no lie
  EXPECT_EQ(check_content(o, kArena), std::nullopt);
  o = sample_observation();
  o.percepts[0].distance = 5e10;
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  o = sample_observation();
  o.pose.heading = 100.0;
  EXPECT_EQ(check_content(o, kArena), Reject::kOutOfRange);
  TeamReport r = sample_report();
  r.pose.y = -100.0;
  EXPECT_EQ(check_content(r, kArena), Reject::kOutOfRange);
  r = sample_report();
  r.escapee_distance = -1.0;
  EXPECT_EQ(check_content(r, kArena), Reject::kOutOfRange);
}

TEST(SampleChecksTest, ContentOkCountsTheRejectOnItsLink) {
  Counters counters;
  RobotStatus st = sample_status();
  EXPECT_TRUE(content_ok(counters, Topic::kStatus, st.robot_id, st));
  EXPECT_EQ(counters.rejected_total(), 0u);
  st.forecast_max = kNaN;
  EXPECT_FALSE(content_ok(counters, Topic::kStatus, st.robot_id, st));
  EXPECT_EQ(counters.rejected(Reject::kNotFinite), 1u);
  EXPECT_EQ(counters.rejected_total(), 1u);
}

}  // namespace
}  // namespace pursuit::bus
