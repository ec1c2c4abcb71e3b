#include "bus/local_bus.hpp"

#include "bus/geometry.hpp"
#include "bus/random.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

namespace pursuit::bus {
namespace {

Action action(int32_t robot, uint32_t round, uint32_t cycle, Move move = Move::kForward) {
  Action a;
  a.robot_id = robot;
  a.round = round;
  a.cycle = cycle;
  a.move = move;
  return a;
}

TeamReport report(int32_t robot, uint32_t round, uint32_t cycle) {
  TeamReport r;
  r.robot_id = robot;
  r.round = round;
  r.cycle = cycle;
  return r;
}

TEST(LocalBusTest, DeliversInPublishOrderAcrossTopics) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  LocalBus& robot = net.attach(1);
  std::vector<std::string> seen;
  world.subscribe(1, Handler<Action>([&](const Action& a) { seen.push_back("action" + std::to_string(a.cycle)); }));
  world.subscribe(Handler<RobotStatus>([&](const RobotStatus&) { seen.push_back("status"); }));
  robot.publish(action(1, 1, 0));
  robot.publish(RobotStatus{});
  robot.publish(action(1, 1, 1));
  EXPECT_TRUE(seen.empty()) << "delivery happens in the run loop, not inside publish";
  EXPECT_FALSE(net.run([] { return false; }));
  EXPECT_EQ(seen, (std::vector<std::string>{"action0", "status", "action1"}));
}

TEST(LocalBusTest, HandlerThatPublishesIsServedAfterEarlierSamples) {
  LocalNetwork net;
  LocalBus& a = net.attach(1);
  LocalBus& b = net.attach(2);
  std::vector<std::string> seen;
  // b answers each report of 1 with its own; a records everything in order.
  b.subscribe(1, Handler<TeamReport>([&](const TeamReport& r) {
    seen.push_back("b<-1@" + std::to_string(r.cycle));
    b.publish(report(2, r.round, r.cycle));
  }));
  a.subscribe(2, Handler<TeamReport>([&](const TeamReport& r) { seen.push_back("a<-2@" + std::to_string(r.cycle)); }));
  a.publish(report(1, 1, 0));
  a.publish(report(1, 1, 1));
  net.run([] { return false; });
  EXPECT_EQ(seen, (std::vector<std::string>{"b<-1@0", "b<-1@1", "a<-2@0", "a<-2@1"}));
}

TEST(LocalBusTest, ManySubscribersInAttachOrder) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  std::vector<int32_t> order;
  std::vector<LocalBus*> robots;
  for (int32_t id : {3, 1, 2}) {
    LocalBus& r = net.attach(id);
    r.subscribe(Handler<RoundResult>([&order, id](const RoundResult&) { order.push_back(id); }));
  }
  world.publish(RoundResult{});
  net.run([] { return false; });
  EXPECT_EQ(order, (std::vector<int32_t>{3, 1, 2}));
  EXPECT_EQ(world.matched_readers(Topic::kRound), 3);
  EXPECT_EQ(world.matched_readers(Topic::kObservation, 1), 0);
}

TEST(LocalBusTest, TimerFiresOnlyWhenNothingElseCanBeDelivered) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  LocalBus& robot = net.attach(1);
  std::vector<std::string> seen;
  // A ping-pong of 50 messages must all be delivered before a 0 ns timer fires.
  robot.subscribe(kWorldId, Handler<Observation>([&](const Observation&) {}));
  world.subscribe(1, Handler<Action>([&](const Action& a) {
    seen.push_back("a");
    if (a.cycle < 49) robot.publish(action(1, 1, a.cycle + 1));
  }));
  world.set_timer(0, [&] { seen.push_back("timer"); });
  robot.publish(action(1, 1, 0));
  net.run([] { return false; });
  ASSERT_EQ(seen.size(), 51u);
  EXPECT_EQ(seen.back(), "timer");
}

TEST(LocalBusTest, TimersFireInDueOrderAndAdvanceVirtualTime) {
  LocalNetwork net;
  LocalBus& bus = net.attach(kWorldId);
  std::vector<int> fired;
  bus.set_timer(30 * kMillis, [&] { fired.push_back(30); });
  bus.set_timer(10 * kMillis, [&] { fired.push_back(10); });
  const TimerId cancelled = bus.set_timer(20 * kMillis, [&] { fired.push_back(20); });
  bus.cancel_timer(cancelled);
  EXPECT_FALSE(net.run([] { return false; }));
  EXPECT_EQ(fired, (std::vector<int>{10, 30}));
  EXPECT_EQ(bus.now(), 30 * kMillis);
}

TEST(LocalBusTest, RunStopsWhenDone) {
  LocalNetwork net;
  LocalBus& bus = net.attach(kWorldId);
  int count = 0;
  std::function<void()> tick = [&] {
    count++;
    bus.set_timer(kMillis, tick);
  };
  bus.set_timer(kMillis, tick);
  EXPECT_TRUE(net.run([&] { return count == 5; }));
  EXPECT_EQ(count, 5);
}

TEST(LocalBusTest, UnreadSamplesAreNotQueued) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  world.publish(WorldState{});
  world.publish(Observation{});
  EXPECT_FALSE(net.run([] { return false; }));
  EXPECT_EQ(net.delivered(), 0u);
}

// An observation with n percepts, every field and percept set from `base` so that two differ.
Observation observation(int32_t robot, uint32_t cycle, int n, double base) {
  Observation o;
  o.experiment_id = 0x1234567890abcdefull + static_cast<uint64_t>(base);
  o.round = 7;
  o.cycle = cycle;
  o.robot_id = robot;
  o.pose = {base + 1, base + 2, 0.5};
  o.speed = base + 3;
  o.percept_count = static_cast<uint8_t>(n);
  for (int i = 0; i < n && i < kMaxPercepts; ++i) {
    o.percepts[static_cast<std::size_t>(i)] = {i + 2, Role::kChaser, kFarField, base + 10 * i, 0.01 * i};
  }
  o.wall_distance = base + 4;
  o.wall_angle = -0.25;
  o.wall_ahead = base + 5;
  o.wall_contact = Contact::kFirst;
  o.teammate_contact = Contact::kRepeated;
  o.escapee_contact = true;
  o.round_over = true;
  o.captured = true;
  o.captor = 3;
  o.evaluation = true;
  o.escapee_strategy = 2;
  o.training_round = 11;
  o.eval_index = 13;
  return o;
}

void expect_same_as_read(const Observation& got, const Observation& want) {
  EXPECT_EQ(got.experiment_id, want.experiment_id);
  EXPECT_EQ(got.round, want.round);
  EXPECT_EQ(got.cycle, want.cycle);
  EXPECT_EQ(got.robot_id, want.robot_id);
  EXPECT_EQ(got.pose.x, want.pose.x);
  EXPECT_EQ(got.pose.y, want.pose.y);
  EXPECT_EQ(got.pose.heading, want.pose.heading);
  EXPECT_EQ(got.speed, want.speed);
  ASSERT_EQ(got.percept_count, want.percept_count);
  for (int i = 0; i < want.percept_count; ++i) {
    const Percept& g = got.percepts[static_cast<std::size_t>(i)];
    const Percept& w = want.percepts[static_cast<std::size_t>(i)];
    EXPECT_EQ(g.id, w.id);
    EXPECT_EQ(g.role, w.role);
    EXPECT_EQ(g.fields, w.fields);
    EXPECT_EQ(g.distance, w.distance);
    EXPECT_EQ(g.angle, w.angle);
  }
  EXPECT_EQ(got.wall_distance, want.wall_distance);
  EXPECT_EQ(got.wall_angle, want.wall_angle);
  EXPECT_EQ(got.wall_ahead, want.wall_ahead);
  EXPECT_EQ(got.wall_contact, want.wall_contact);
  EXPECT_EQ(got.teammate_contact, want.teammate_contact);
  EXPECT_EQ(got.escapee_contact, want.escapee_contact);
  EXPECT_EQ(got.round_over, want.round_over);
  EXPECT_EQ(got.captured, want.captured);
  EXPECT_EQ(got.captor, want.captor);
  EXPECT_EQ(got.evaluation, want.evaluation);
  EXPECT_EQ(got.escapee_strategy, want.escapee_strategy);
  EXPECT_EQ(got.training_round, want.training_round);
  EXPECT_EQ(got.eval_index, want.eval_index);
}

TEST(ObservationTest, AssignCopiesEveryFieldAndOnlyTheUsedPercepts) {
  const Observation from = observation(2, 9, 3, 100.0);
  Observation to = observation(-1, 1, kMaxPercepts, 500.0);
  assign_observation(to, from);
  expect_same_as_read(to, from);
  // Past percept_count the array keeps what it held: no reader looks there.
  EXPECT_EQ(to.percepts[3].distance, 530.0);
  EXPECT_EQ(to.percepts[static_cast<std::size_t>(kMaxPercepts - 1)].id, kMaxPercepts + 1);
  // Every byte outside the percept array is the source's (a field added later is copied too).
  constexpr std::size_t head = offsetof(Observation, percepts);
  constexpr std::size_t tail = head + sizeof(Observation::percepts);
  EXPECT_EQ(std::memcmp(&to, &from, head), 0);
  EXPECT_EQ(std::memcmp(reinterpret_cast<const char*>(&to) + tail, reinterpret_cast<const char*>(&from) + tail,
                        sizeof(Observation) - tail),
            0);
}

TEST(ObservationTest, AssignOfACountPastTheArrayCopiesTheArrayAndNoMore) {
  Observation from = observation(1, 0, kMaxPercepts, 1.0);
  from.percept_count = 200;  // a corrupt count (the checks reject it; the copy must still stay inside)
  Observation to;
  assign_observation(to, from);
  EXPECT_EQ(to.percept_count, 200);
  EXPECT_EQ(to.percepts[static_cast<std::size_t>(kMaxPercepts - 1)].distance,
            from.percepts[static_cast<std::size_t>(kMaxPercepts - 1)].distance);
  EXPECT_EQ(to.eval_index, from.eval_index);
}

TEST(LocalBusTest, AnObservationArrivesWholeAfterALongerOneInTheSameQueueSlot) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  LocalBus& robot = net.attach(2);
  std::vector<Observation> got;
  robot.subscribe(2, Handler<Observation>([&](const Observation& o) { got.push_back(o); }));
  // The queue's 16 slots are reused in turn: the 17th sample lands where the first, longer one was.
  std::vector<Observation> sent;
  for (uint32_t c = 0; c < 17; ++c) sent.push_back(observation(2, c, c == 0 ? kMaxPercepts : 2, 10.0 * c));
  for (const Observation& o : sent) {
    world.publish(o);
    ASSERT_TRUE(net.run([&] { return got.size() == static_cast<std::size_t>(o.cycle) + 1; }));
  }
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) expect_same_as_read(got[i], sent[i]);
}

TEST(LocalBusTest, InvalidRobotIdIsNeverDelivered) {
  LocalNetwork net;
  LocalBus& world = net.attach(kWorldId);
  int got = 0;
  world.subscribe(1, Handler<Action>([&](const Action&) { got++; }));
  world.publish(action(999, 1, 0));
  world.publish(action(-7, 1, 0));
  net.run([] { return false; });
  EXPECT_EQ(got, 0);
}

class LocalBusFaultTest : public ::testing::Test {
 protected:
  // Chaser 2 publishes reports of cycles 0..n-1; chaser 1 reads them with `faults`.
  void run_reports(const FaultParams& faults, uint32_t n) {
    LocalNetwork net;
    LocalBus& reader = net.attach(1);
    LocalBus& writer = net.attach(2);
    reader.set_faults(faults);
    reader.subscribe(2, Handler<TeamReport>([&](const TeamReport& r) { got.push_back(r.cycle); }));
    reader.on_lost([&](const Lost& l) {
      (l.kind == LossKind::kDropped ? dropped : delayed).push_back(l.cycle);
    });
    for (uint32_t c = 0; c < n; ++c) writer.publish(report(2, 1, c));
    net.run([] { return false; });
    links = reader.counters().links();
  }
  std::vector<uint32_t> got, dropped, delayed;
  std::vector<LinkCounters> links;
};

TEST_F(LocalBusFaultTest, FullLossDropsEverythingAndTellsTheReceiver) {
  FaultParams f;
  f.report.loss = 1.0;
  run_reports(f, 10);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(dropped.size(), 10u);
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].sender, 2);
  EXPECT_EQ(links[0].dropped, 10u);
}

TEST_F(LocalBusFaultTest, PartialLossMatchesTheFaultDecision) {
  FaultParams f;
  f.seed = 42;
  f.report.loss = 0.3;
  run_reports(f, 200);
  std::vector<uint32_t> expected_drops;
  for (uint32_t c = 0; c < 200; ++c) {
    if (decide_fault(f, Topic::kReport, 2, 1, 1, c).drop) expected_drops.push_back(c);
  }
  EXPECT_EQ(dropped, expected_drops);
  EXPECT_EQ(got.size() + dropped.size(), 200u);
  EXPECT_GT(dropped.size(), 30u);
  EXPECT_LT(dropped.size(), 90u);
}

TEST_F(LocalBusFaultTest, DelayedSampleArrivesAfterTheDelay) {
  FaultParams f;
  f.report.delay_cycles = 2;
  run_reports(f, 5);
  // Every sample is delayed by two cycles: cycle c is released when cycle c+2 arrives; the last
  // two never see a later sample and stay held.
  EXPECT_EQ(delayed, (std::vector<uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(got, (std::vector<uint32_t>{0, 1, 2}));
}

TEST_F(LocalBusFaultTest, DuplicateIsDeliveredTwiceAndCounted) {
  FaultParams f;
  f.report.duplicate = 1.0;
  run_reports(f, 3);
  EXPECT_EQ(got, (std::vector<uint32_t>{0, 0, 1, 1, 2, 2}));
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].duplicated, 3u);
}

TEST_F(LocalBusFaultTest, LinkRuleOverridesTopicRule) {
  FaultParams f;
  f.report.loss = 1.0;
  f.links.push_back(LinkFault{Topic::kReport, 2, 1, FaultRule{}});
  run_reports(f, 4);
  EXPECT_EQ(got.size(), 4u);
}

TEST(FaultTest, DecisionIsAPureFunctionOfItsKey) {
  FaultParams f;
  f.seed = 7;
  f.action.loss = 0.5;
  int differ = 0;
  for (uint32_t c = 0; c < 100; ++c) {
    const bool a = decide_fault(f, Topic::kAction, 1, 0, 3, c).drop;
    EXPECT_EQ(a, decide_fault(f, Topic::kAction, 1, 0, 3, c).drop);
    differ += a != decide_fault(f, Topic::kAction, 2, 0, 3, c).drop;
  }
  EXPECT_GT(differ, 20) << "different links must get independent decisions";
  EXPECT_FALSE(decide_fault(f, Topic::kControl, 1, 0, 3, 0).drop) << "control is never faulted";
}

TEST(CountersTest, FillsStatusWithNonZeroLinksOnly) {
  Counters c;
  c.dropped(Topic::kReport, 2);
  c.reject(Topic::kAction, 3, Reject::kStaleCycle);
  c.reject(Topic::kAction, 3, Reject::kNotFinite);
  c.deadline_expired();
  RobotStatus s;
  c.fill(&s);
  ASSERT_EQ(s.link_count, 2);
  EXPECT_EQ(s.links[0].topic, Topic::kReport);
  EXPECT_EQ(s.links[0].dropped, 1u);
  EXPECT_EQ(s.links[1].sender, 3);
  EXPECT_EQ(s.links[1].stale, 1u);
  EXPECT_EQ(s.links[1].rejected, 1u);
  EXPECT_EQ(s.deadline_expiries, 1u);
  EXPECT_EQ(c.rejected(Reject::kNotFinite), 1u);
  EXPECT_EQ(c.rejected_total(), 2u);
}

TEST(RngTest, SplitStreamsAreReproducibleAndIndependent) {
  Rng a = Rng::split(1, Stream::kStartPositions, {5});
  Rng b = Rng::split(1, Stream::kStartPositions, {5});
  Rng c = Rng::split(1, Stream::kStartPositions, {6});
  int same = 0;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    same += x == c.next();
  }
  EXPECT_EQ(same, 0);
  Rng u(3);
  for (int i = 0; i < 1000; ++i) {
    const double v = u.uniform();
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 1.0);
    ASSERT_LT(u.below(7), 7u);
  }
}

TEST(GeometryTest, PolarRoundTripAndWrap) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  const Pose p{10, 20, deg(90)};
  const Polar rel = to_polar(p, {10, 30});
  EXPECT_NEAR(rel.distance, 10, 1e-12);
  EXPECT_NEAR(rel.angle, 0, 1e-12);
  const Point back = from_polar(p, {5, deg(90)});
  EXPECT_NEAR(back.x, 5, 1e-12);
  EXPECT_NEAR(back.y, 20, 1e-12);
}

TEST(TopicTest, NamesFollowTheDesign) {
  EXPECT_EQ(topic_name(Topic::kObservation, -1), "pursuit/obs/-1");
  EXPECT_EQ(topic_name(Topic::kReport, 2), "pursuit/report/2");
  EXPECT_EQ(topic_name(Topic::kExperiment), "pursuit/experiment");
  Topic t{};
  EXPECT_TRUE(parse_topic_kind("action", &t));
  EXPECT_EQ(t, Topic::kAction);
  EXPECT_FALSE(parse_topic_kind("nope", &t));
}

}  // namespace
}  // namespace pursuit::bus
