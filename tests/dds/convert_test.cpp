// The conversion layer alone, without a participant: every field survives plain -> wire -> plain,
// and bad samples are rejected with the right reason.
#include "bus/dds/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/dds/samples.hpp"

namespace pursuit::bus {
namespace {

using namespace testing;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T, class W>
T round_trip_shared(const T& in) {
  W w;
  to_wire(in, &w);
  T out;
  EXPECT_FALSE(from_wire(w, &out).has_value());
  return out;
}

template <class T, class W>
T round_trip_robot(const T& in) {
  W w;
  to_wire(in, &w);
  T out;
  EXPECT_FALSE(from_wire(w, in.robot_id, &out).has_value());
  return out;
}

TEST(ConvertTest, EveryFieldSurvivesTheWire) {
  const Experiment e = sample_experiment();
  wire::Experiment we;
  ASSERT_EQ(to_wire(e, &we), "");
  Experiment e2;
  ASSERT_FALSE(from_wire(we, &e2).has_value());
  EXPECT_EQ(diff(e, e2), "");
  EXPECT_EQ(diff(sample_status(), round_trip_shared<RobotStatus, wire::RobotStatus>(sample_status())), "");
  EXPECT_EQ(diff(sample_observation(), round_trip_robot<Observation, wire::Observation>(sample_observation())), "");
  EXPECT_EQ(diff(sample_report(), round_trip_robot<TeamReport, wire::TeamReport>(sample_report())), "");
  EXPECT_EQ(diff(sample_action(), round_trip_robot<Action, wire::Action>(sample_action())), "");
  EXPECT_EQ(diff(sample_state(), round_trip_shared<WorldState, wire::WorldState>(sample_state())), "");
  EXPECT_EQ(diff(sample_round(), round_trip_shared<RoundResult, wire::RoundResult>(sample_round())), "");
  EXPECT_EQ(diff(sample_control(), round_trip_shared<Control, wire::Control>(sample_control())), "");
  EXPECT_EQ(diff(sample_human(), round_trip_shared<HumanInput, wire::HumanInput>(sample_human())), "");
}

TEST(ConvertTest, ConfigTextOverTheBoundIsNotSent) {
  Experiment e{1, std::string(kMaxConfigText + 1, 'x')};
  wire::Experiment w;
  const std::string error = to_wire(e, &w);
  EXPECT_NE(error.find("config text"), std::string::npos) << error;
  e.config_text.resize(kMaxConfigText);
  EXPECT_EQ(to_wire(e, &w), "");
  Experiment back;
  ASSERT_FALSE(from_wire(w, &back).has_value());
  EXPECT_EQ(back.config_text.size(), kMaxConfigText);
}

TEST(ConvertTest, NotFiniteNumbersAreRejected) {
  for (double bad : {kNaN, kInf, -kInf}) {
    Observation o = sample_observation();
    o.percepts[3].distance = bad;
    wire::Observation w;
    to_wire(o, &w);
    Observation out;
    EXPECT_EQ(from_wire(w, 2, &out), Reject::kNotFinite);

    TeamReport r = sample_report();
    r.pose.heading = bad;
    wire::TeamReport wr;
    to_wire(r, &wr);
    TeamReport rout;
    EXPECT_EQ(from_wire(wr, 2, &rout), Reject::kNotFinite);

    Action a = sample_action();
    a.turn = bad;
    wire::Action wa;
    to_wire(a, &wa);
    Action aout;
    EXPECT_EQ(from_wire(wa, 2, &aout), Reject::kNotFinite);

    a = sample_action();
    a.trace.estimate_y = bad;
    to_wire(a, &wa);
    EXPECT_EQ(from_wire(wa, 2, &aout), Reject::kNotFinite) << "a trace is checked like the move";

    WorldState s = sample_state();
    s.traces[3].reward = bad;
    wire::WorldState wt;
    to_wire(s, &wt);
    WorldState tout;
    EXPECT_EQ(from_wire(wt, &tout), Reject::kNotFinite);
    s = sample_state();
    s.robots[5].pose.y = bad;
    wire::WorldState ws;
    to_wire(s, &ws);
    WorldState sout;
    EXPECT_EQ(from_wire(ws, &sout), Reject::kNotFinite);
  }
}

TEST(ConvertTest, UnusedPerceptSlotsAreNotInspected) {
  Observation o = sample_observation();
  o.percept_count = 2;
  o.percepts[5].distance = kNaN;  // beyond the count: not part of the sample
  wire::Observation w;
  to_wire(o, &w);
  Observation out;
  EXPECT_FALSE(from_wire(w, 2, &out).has_value());
  EXPECT_EQ(out.percepts[5].distance, 0.0);
}

TEST(ConvertTest, RobotIdMustMatchItsTopic) {
  wire::Observation wo;
  to_wire(sample_observation(), &wo);
  Observation o;
  EXPECT_EQ(from_wire(wo, 3, &o), Reject::kWrongSender);
  wire::TeamReport wr;
  to_wire(sample_report(), &wr);
  TeamReport r;
  EXPECT_EQ(from_wire(wr, 1, &r), Reject::kWrongSender);
  wire::Action wa;
  to_wire(sample_action(), &wa);
  Action a;
  EXPECT_EQ(from_wire(wa, kEscapeeId, &a), Reject::kWrongSender);
  EXPECT_FALSE(from_wire(wa, 2, &a).has_value());
}

TEST(ConvertTest, OversizedCountsAreRejected) {
  wire::Observation wo;
  to_wire(sample_observation(), &wo);
  wo.percept_count(kMaxPercepts + 1);
  Observation o;
  EXPECT_EQ(from_wire(wo, 2, &o), Reject::kOversized);
  wire::WorldState ws;
  to_wire(sample_state(), &ws);
  ws.robot_count(kMaxRobots + 1);
  WorldState s;
  EXPECT_EQ(from_wire(ws, &s), Reject::kOversized);
  wire::RobotStatus wst;
  to_wire(sample_status(), &wst);
  wst.link_count(255);
  RobotStatus st;
  EXPECT_EQ(from_wire(wst, &st), Reject::kOversized);
}

TEST(ConvertTest, EnumsOutOfRangeAreRejected) {
  {
    wire::Action w;
    to_wire(sample_action(), &w);
    w.move(kMoveCount);
    Action out;
    EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
  }
  {
    wire::Observation w;
    to_wire(sample_observation(), &w);
    w.wall_contact(4);
    Observation out;
    EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
    to_wire(sample_observation(), &w);
    w.percepts()[0].role(2);
    EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
    to_wire(sample_observation(), &w);
    w.percepts()[1].fields(4);
    EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
  }
  {
    wire::Control w;
    to_wire(sample_control(), &w);
    w.command(7);  // step, the last command
    Control out;
    EXPECT_EQ(from_wire(w, &out), std::nullopt);
    EXPECT_EQ(out.command, Command::kStep);
    w.command(8);
    EXPECT_EQ(from_wire(w, &out), Reject::kOutOfRange);
    to_wire(sample_control(), &w);
    w.strategy(3);
    EXPECT_EQ(from_wire(w, &out), Reject::kOutOfRange);
  }
  {
    wire::RobotStatus w;
    to_wire(sample_status(), &w);
    w.kind(4);
    RobotStatus out;
    EXPECT_EQ(from_wire(w, &out), Reject::kOutOfRange);
    to_wire(sample_status(), &w);
    w.links()[0].topic(kTopicCount);
    EXPECT_EQ(from_wire(w, &out), Reject::kOutOfRange);
  }
  {
    wire::HumanInput w;
    to_wire(sample_human(), &w);
    w.keys(16);
    HumanInput out;
    EXPECT_EQ(from_wire(w, &out), Reject::kOutOfRange);
  }
}

}  // namespace
TEST(ConvertTest, TraceMasksAndMateIdsOutOfRangeAreRejected) {
  wire::Action w;
  Action out;
  to_wire(sample_action(), &w);
  w.trace().reports(0x8000);  // chaser 16 does not exist
  EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
  to_wire(sample_action(), &w);
  w.trace().mate(kEscapeeId);  // a teammate is a chaser
  EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
  to_wire(sample_action(), &w);
  w.trace().mate(kMaxChasers + 1);
  EXPECT_EQ(from_wire(w, 2, &out), Reject::kOutOfRange);
  to_wire(sample_action(), &w);
  w.trace().mate(0);  // none known
  EXPECT_FALSE(from_wire(w, 2, &out).has_value());

  wire::WorldState ws;
  WorldState s;
  to_wire(sample_state(), &ws);
  ws.traces()[1].reports_lost(0x8000);
  EXPECT_EQ(from_wire(ws, &s), Reject::kOutOfRange);
  to_wire(sample_state(), &ws);
  ws.robot_count(2);
  ws.traces()[5].reward(std::nan(""));  // beyond the robot count: not part of the sample
  ws.sees()[5] = 0xFFFF;
  EXPECT_FALSE(from_wire(ws, &s).has_value());
  EXPECT_EQ(s.sees[5], 0);
  EXPECT_EQ(s.traces[5].reward, 0.0);
}

}  // namespace pursuit::bus
