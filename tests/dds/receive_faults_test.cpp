// Receiver-side faults without DDS: drop, delay and duplicate do what decide_fault() says, and
// delayed samples come out just before the first later sample at or past their release cycle.
#include "bus/receive_faults.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace pursuit::bus {
namespace {

// Records what reaches the handlers, in order.
struct RecordingSink final : FaultSink {
  void deliver(const Observation& m) override { log.push_back("obs " + key(m.round, m.cycle)); }
  void deliver(const TeamReport& m) override {
    log.push_back("report" + std::to_string(m.robot_id) + " " + key(m.round, m.cycle));
  }
  void deliver(const Action& m) override { log.push_back("action " + key(m.round, m.cycle)); }
  void deliver(const WorldState& m) override { log.push_back("state " + key(m.round, m.cycle)); }
  void lost(const Lost& l) override { losses.push_back(l); }
  static std::string key(uint32_t r, uint32_t c) { return std::to_string(r) + "." + std::to_string(c); }
  std::vector<std::string> log;
  std::vector<Lost> losses;
};

TeamReport report(int32_t from, uint32_t round, uint32_t cycle) {
  TeamReport m;
  m.robot_id = from;
  m.round = round;
  m.cycle = cycle;
  return m;
}

constexpr int32_t kSelf = 1;

TEST(ReceiveFaultsTest, WithoutFaultsEverySampleIsDeliveredOnce) {
  ReceiveFaults faults(kSelf);
  Counters counters;
  RecordingSink sink;
  faults.set(FaultParams{});
  EXPECT_FALSE(faults.active());
  for (uint32_t c = 0; c < 5; ++c) faults.receive(report(2, 1, c), counters, sink);
  EXPECT_EQ(sink.log.size(), 5u);
  EXPECT_TRUE(sink.losses.empty());
}

TEST(ReceiveFaultsTest, DropsFollowTheDecisionAndAreToldAtOnce) {
  FaultParams p;
  p.seed = 42;
  p.report.loss = 0.3;
  ReceiveFaults faults(kSelf);
  faults.set(p);
  Counters counters;
  RecordingSink sink;
  int expected_drops = 0;
  for (uint32_t c = 0; c < 200; ++c) {
    const std::size_t before = sink.log.size();
    faults.receive(report(2, 1, c), counters, sink);
    const bool dropped = decide_fault(p, Topic::kReport, 2, kSelf, 1, c).drop;
    expected_drops += dropped;
    EXPECT_EQ(sink.log.size() - before, dropped ? 0u : 1u) << "cycle " << c;
  }
  EXPECT_GT(expected_drops, 30);
  EXPECT_LT(expected_drops, 90);
  ASSERT_EQ(sink.losses.size(), static_cast<std::size_t>(expected_drops));
  for (const Lost& l : sink.losses) {
    EXPECT_EQ(l.kind, LossKind::kDropped);
    EXPECT_EQ(l.sender, 2);
    EXPECT_EQ(l.topic, Topic::kReport);
  }
  ASSERT_EQ(counters.links().size(), 1u);
  EXPECT_EQ(counters.links()[0].dropped, static_cast<uint32_t>(expected_drops));
}

TEST(ReceiveFaultsTest, DelayedSampleComesOutBeforeTheFirstSampleAtItsReleaseCycle) {
  FaultParams p;
  p.links.push_back(LinkFault{Topic::kReport, 2, kSelf, FaultRule{0.0, 2, 1.0, 0.0}});
  ReceiveFaults faults(kSelf);
  faults.set(p);
  Counters counters;
  RecordingSink sink;
  faults.receive(report(2, 1, 0), counters, sink);  // held until cycle 2
  faults.receive(report(3, 1, 0), counters, sink);  // robot 3's link has no fault
  faults.receive(report(3, 1, 1), counters, sink);
  EXPECT_EQ(sink.log, (std::vector<std::string>{"report3 1.0", "report3 1.1"}));
  ASSERT_EQ(sink.losses.size(), 1u);
  EXPECT_EQ(sink.losses[0].kind, LossKind::kDelayed);
  EXPECT_EQ(sink.losses[0].cycle, 0u);
  faults.receive(report(3, 1, 2), counters, sink);
  EXPECT_EQ(sink.log, (std::vector<std::string>{"report3 1.0", "report3 1.1", "report2 1.0", "report3 1.2"}));
  EXPECT_EQ(faults.held(), 0);
  EXPECT_EQ(counters.links()[0].delayed, 1u);
}

TEST(ReceiveFaultsTest, ANewRoundReleasesEverythingHeld) {
  FaultParams p;
  p.report.delay_cycles = 50;
  ReceiveFaults faults(kSelf);
  faults.set(p);
  Counters counters;
  RecordingSink sink;
  faults.receive(report(2, 1, 7), counters, sink);
  EXPECT_EQ(faults.held(), 1);
  Observation obs;  // any faulted topic releases: an observation of round 2
  obs.round = 2;
  faults.receive(obs, counters, sink);
  ASSERT_FALSE(sink.log.empty());
  EXPECT_EQ(sink.log[0], "report2 1.7");
}

TEST(ReceiveFaultsTest, FullDelayLineCountsADrop) {
  FaultParams p;
  p.action.delay_cycles = 1000;
  ReceiveFaults faults(kSelf);
  faults.set(p);
  Counters counters;
  RecordingSink sink;
  Action a;
  a.robot_id = 2;
  a.round = 1;
  for (uint32_t c = 0; c < 70; ++c) {
    a.cycle = c;
    faults.receive(a, counters, sink);
  }
  EXPECT_TRUE(sink.log.empty());
  EXPECT_EQ(faults.held(), 64);
  const LinkCounters link = counters.links()[0];
  EXPECT_EQ(link.delayed, 64u);
  EXPECT_EQ(link.dropped, 6u);
  EXPECT_EQ(sink.losses.back().kind, LossKind::kDropped);
}

TEST(ReceiveFaultsTest, DuplicatesAreDeliveredTwiceInARow) {
  FaultParams p;
  p.seed = 7;
  p.observation.duplicate = 0.5;
  ReceiveFaults faults(kSelf);
  faults.set(p);
  Counters counters;
  RecordingSink sink;
  Observation o;
  o.robot_id = kSelf;
  o.round = 3;
  int dups = 0;
  for (uint32_t c = 0; c < 100; ++c) {
    o.cycle = c;
    const std::size_t before = sink.log.size();
    faults.receive(o, counters, sink);
    const bool dup = decide_fault(p, Topic::kObservation, kWorldId, kSelf, 3, c).duplicate;
    dups += dup;
    ASSERT_EQ(sink.log.size() - before, dup ? 2u : 1u);
    if (dup) {
      EXPECT_EQ(sink.log[before], sink.log[before + 1]);
    }
  }
  EXPECT_GT(dups, 25);
  EXPECT_EQ(counters.links()[0].duplicated, static_cast<uint32_t>(dups));
}

}  // namespace
}  // namespace pursuit::bus
