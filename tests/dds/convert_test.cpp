// The conversion layer alone, without a participant: every field survives plain -> wire -> plain,
// a count beyond what a struct holds is rejected, and everything else, bad or not, reaches the
// receiver as it was sent (it judges the content, once: tests/bus/sample_checks_test.cpp).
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
  EXPECT_FALSE(from_wire(w, &out).has_value());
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

TEST(ConvertTest, BadContentReachesTheReceiverAsItWasSent) {
  for (double bad : {kNaN, kInf, -kInf}) {
    Observation o = sample_observation();
    o.percepts[3].distance = bad;
    o.robot_id = 3;  // not the topic's robot: the receiver knows its topic
    wire::Observation w;
    to_wire(o, &w);
    Observation out;
    ASSERT_FALSE(from_wire(w, &out).has_value());
    EXPECT_EQ(std::isnan(out.percepts[3].distance), std::isnan(bad));
    EXPECT_EQ(out.robot_id, 3);

    Action a = sample_action();
    a.turn = bad;
    a.trace.estimate_y = bad;
    wire::Action wa;
    to_wire(a, &wa);
    wa.move(kMoveCount);
    wa.trace().reports(0x8000);
    Action aout;
    ASSERT_FALSE(from_wire(wa, &aout).has_value());
    EXPECT_EQ(static_cast<int>(aout.move), kMoveCount);
    EXPECT_EQ(aout.trace.reports, 0x8000);
    EXPECT_FALSE(std::isfinite(aout.turn));
    EXPECT_FALSE(std::isfinite(aout.trace.estimate_y));
  }
  wire::Control wc;
  to_wire(sample_control(), &wc);
  wc.command(200);
  Control c;
  ASSERT_FALSE(from_wire(wc, &c).has_value());
  EXPECT_EQ(static_cast<int>(c.command), 200);
  wire::HumanInput wh;
  to_wire(sample_human(), &wh);
  wh.keys(0xF0);
  HumanInput h;
  ASSERT_FALSE(from_wire(wh, &h).has_value());
  EXPECT_EQ(h.keys, 0xF0);
}

TEST(ConvertTest, UnusedPerceptSlotsAreNotInspected) {
  Observation o = sample_observation();
  o.percept_count = 2;
  o.percepts[5].distance = kNaN;  // beyond the count: not part of the sample
  wire::Observation w;
  to_wire(o, &w);
  Observation out;
  EXPECT_FALSE(from_wire(w, &out).has_value());
  EXPECT_EQ(out.percepts[5].distance, 0.0);
}

TEST(ConvertTest, OversizedCountsAreRejected) {
  wire::Observation wo;
  to_wire(sample_observation(), &wo);
  wo.percept_count(kMaxPercepts + 1);
  Observation o;
  EXPECT_EQ(from_wire(wo, &o), Reject::kOversized);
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

}  // namespace
TEST(ConvertTest, EntriesBeyondTheCountAreNotPartOfTheSample) {
  wire::WorldState ws;
  WorldState s;
  to_wire(sample_state(), &ws);
  ws.robot_count(2);
  ws.traces()[5].reward(std::nan(""));
  ws.sees()[5] = 0xFFFF;
  EXPECT_FALSE(from_wire(ws, &s).has_value());
  EXPECT_EQ(s.sees[5], 0);
  EXPECT_EQ(s.traces[5].reward, 0.0);
}

}  // namespace pursuit::bus
