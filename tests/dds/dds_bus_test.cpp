// DdsBus in one process (two participants): options and QoS file errors, rejected samples,
// faults over real DDS, timers, request_stop, matched readers, peers refused for their QoS.
#include "bus/dds/dds_bus.hpp"
#include "bus/dds/participant.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/dds/samples.hpp"

namespace pursuit::bus {
namespace {

using namespace testing;

DdsOptions options(int domain, int32_t self) {
  DdsOptions o;
  o.domain = domain;
  o.self_id = self;
  return o;
}

// Spins `bus` until `cond` holds or `ms` pass; returns cond().
bool spin_until(DdsBus& bus, const std::function<bool()>& cond, int ms = 5000) {
  const Nanos end = bus.now() + ms * kMillis;
  bus.spin([&] { return cond() || bus.now() > end; });
  return cond();
}

std::string error_of(const DdsOptions& o) {
  try {
    DdsBus bus(o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(DdsBusTest, BadOptionsAreAnErrorNamingTheKey) {
  DdsOptions o = options(random_domain(), 0);
  o.profile = "fast";
  EXPECT_NE(error_of(o).find("bus.profile"), std::string::npos);
  o = options(random_domain(), 0);
  o.discovery = "peers";
  o.peers = "10.0.0.1:7412,not-an-ip";
  EXPECT_NE(error_of(o).find("not-an-ip"), std::string::npos);
  o.peers = "10.0.0.1:7412,10.0.0.2";
  EXPECT_EQ(o.check(), "");
  o = options(random_domain(), 0);
  o.discovery = "server";
  o.server = "127.0.0.1";
  EXPECT_NE(error_of(o).find("bus.server"), std::string::npos);
}

TEST(DdsBusTest, MissingOrInvalidQosFileIsAOneLineError) {
  DdsOptions o = options(random_domain(), 0);
  o.qos_file = "/nonexistent/pursuit_qos.xml";
  const std::string missing = error_of(o);
  EXPECT_NE(missing.find("/nonexistent/pursuit_qos.xml"), std::string::npos) << missing;
  EXPECT_EQ(missing.find('\n'), std::string::npos);

  const std::string path = ::testing::TempDir() + "pursuit_bad_qos.xml";
  std::ofstream(path) << "<dds><profiles><participant profile_name=";
  o.qos_file = path;
  const std::string invalid = error_of(o);
  EXPECT_NE(invalid.find("not a valid"), std::string::npos) << invalid;
  std::remove(path.c_str());
}

TEST(DdsBusTest, OnlyWhatAStructCannotHoldIsRejectedByTheBus) {
  // The bus rejects a count beyond the struct's array; content (NaN, enums) is the receiver's to
  // judge, once, with bus::check_content, so it arrives as sent.
  const int domain = random_domain();
  DdsBus world(options(domain, kWorldId));
  DdsBus chaser(options(domain, 2));
  std::vector<Observation> got;
  chaser.subscribe(2, [&](const Observation& m) { got.push_back(m); });
  ASSERT_TRUE(spin_until(world, [&] { return world.matched_readers(Topic::kObservation, 2) >= 1; }));

  Observation nan = sample_observation();
  nan.speed = std::numeric_limits<double>::quiet_NaN();
  Observation oversized = sample_observation();
  oversized.percept_count = 200;
  Observation bad_enum = sample_observation();
  bad_enum.wall_contact = static_cast<Contact>(9);
  Observation good = sample_observation();
  good.cycle = 999;
  for (const Observation* m : {&nan, &oversized, &bad_enum, &good}) world.publish(*m);

  ASSERT_TRUE(spin_until(chaser, [&] { return got.size() >= 3; }));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_TRUE(std::isnan(got[0].speed));
  EXPECT_EQ(static_cast<int>(got[1].wall_contact), 9);
  EXPECT_EQ(diff(got[2], good), "");
  EXPECT_EQ(chaser.counters().rejected(Reject::kOversized), 1u);
  EXPECT_EQ(chaser.counters().rejected_total(), 1u);
}

TEST(DdsBusTest, InjectedFaultsOverDdsFollowTheDecision) {
  const int domain = random_domain();
  DdsBus sender(options(domain, 3));
  DdsBus receiver(options(domain, 1));
  FaultParams p;
  p.seed = 99;
  p.report.loss = 0.25;
  p.report.duplicate = 0.25;
  receiver.set_faults(p);
  std::vector<uint32_t> delivered;
  std::vector<uint32_t> lost;
  receiver.subscribe(3, [&](const TeamReport& m) { delivered.push_back(m.cycle); });
  receiver.on_lost([&](const Lost& l) { lost.push_back(l.cycle); });
  ASSERT_TRUE(spin_until(sender, [&] { return sender.matched_readers(Topic::kReport, 3) >= 1; }));

  constexpr uint32_t kCycles = 60;
  std::vector<uint32_t> want_delivered;
  std::vector<uint32_t> want_lost;
  TeamReport r = sample_report();
  r.robot_id = 3;
  // One cycle at a time, as in the lockstep (the reader keeps the last 16 samples only).
  for (uint32_t c = 0; c < kCycles; ++c) {
    r.cycle = c;
    sender.publish(r);
    const FaultDecision d = decide_fault(p, Topic::kReport, 3, 1, r.round, c);
    if (d.drop) {
      want_lost.push_back(c);
    } else {
      want_delivered.push_back(c);
      if (d.duplicate) want_delivered.push_back(c);
    }
    ASSERT_TRUE(spin_until(receiver, [&] {
      return delivered.size() + lost.size() >= want_delivered.size() + want_lost.size();
    })) << "cycle " << c;
  }
  EXPECT_EQ(delivered, want_delivered);
  EXPECT_EQ(lost, want_lost);
  EXPECT_FALSE(want_lost.empty());
}

TEST(DdsBusTest, TimersFireFromSpinInDueOrder) {
  DdsBus bus(options(random_domain(), 0));
  std::vector<int> fired;
  bus.set_timer(30 * kMillis, [&] { fired.push_back(3); });
  bus.set_timer(10 * kMillis, [&] { fired.push_back(1); });
  const TimerId cancelled = bus.set_timer(20 * kMillis, [&] { fired.push_back(2); });
  bus.cancel_timer(cancelled);
  ASSERT_TRUE(spin_until(bus, [&] { return fired.size() == 2; }));
  EXPECT_EQ(fired, (std::vector<int>{1, 3}));
}

TEST(DdsBusTest, RequestStopEndsSpin) {
  DdsBus bus(options(random_domain(), 0));
  bus.set_timer(5 * kMillis, [&] { bus.request_stop(); });
  const Nanos start = bus.now();
  EXPECT_FALSE(bus.spin([] { return false; }));
  EXPECT_TRUE(bus.stop_requested());
  EXPECT_LT(bus.now() - start, 2000 * kMillis);
}

TEST(DdsBusTest, OriginNamesTheWritingParticipant) {
  const int domain = random_domain();
  DdsBus world(options(domain, kWorldId));
  DdsBus rogue(options(domain, kWorldId));  // claims the same id
  DdsBus chaser(options(domain, 2));
  std::vector<Origin> rounds;
  std::vector<Origin> controls;
  chaser.subscribe([&](const RoundResult&) { rounds.push_back(chaser.origin()); });
  chaser.subscribe([&](const Control&) { controls.push_back(chaser.origin()); });
  ASSERT_TRUE(spin_until(world, [&] {
    return world.matched_readers(Topic::kRound) >= 1 && world.matched_readers(Topic::kControl) >= 1 &&
           rogue.matched_readers(Topic::kRound) >= 1;
  }));
  world.publish(RoundResult{});
  world.publish(Control{});
  ASSERT_TRUE(spin_until(chaser, [&] { return rounds.size() == 1 && controls.size() == 1; }));
  rogue.publish(RoundResult{});
  ASSERT_TRUE(spin_until(chaser, [&] { return rounds.size() == 2; }));
  EXPECT_TRUE(rounds[0].known());
  EXPECT_NE(rounds[0], controls[0]);                  // two writers...
  EXPECT_TRUE(rounds[0].same_participant(controls[0]));  // ...of one participant
  EXPECT_FALSE(rounds[1].same_participant(rounds[0]));   // and another participant's
  EXPECT_FALSE(chaser.origin().known());                 // outside a handler
}

TEST(DdsBusTest, ExperimentsInTheirPartitionsNeverMatchButAllSeeTheExperimentTopic) {
  const int domain = random_domain();
  DdsBus world_a(options(domain, kWorldId));
  DdsBus world_b(options(domain, kWorldId));
  DdsBus chaser_a(options(domain, 1));
  DdsBus tool(options(domain, kFirstToolId));  // not in any experiment yet
  world_a.set_experiment(0xa);
  world_b.set_experiment(0xb);
  chaser_a.set_experiment(0xa);
  std::vector<uint64_t> seen;
  tool.subscribe([&](const Experiment& e) { seen.push_back(e.experiment_id); });
  std::vector<uint64_t> got;
  chaser_a.subscribe(1, [&](const Observation& m) { got.push_back(m.experiment_id); });
  ASSERT_TRUE(spin_until(world_a, [&] { return world_a.matched_readers(Topic::kObservation, 1) >= 1; }));
  ASSERT_TRUE(spin_until(tool, [&] {
    return world_a.matched_readers(Topic::kExperiment) >= 1 && world_b.matched_readers(Topic::kExperiment) >= 1;
  }));
  EXPECT_EQ(world_b.matched_readers(Topic::kObservation, 1), 0) << "experiment b matched a's reader";
  world_a.publish(Experiment{0xa, "a"});
  world_b.publish(Experiment{0xb, "b"});
  ASSERT_TRUE(spin_until(tool, [&] { return seen.size() == 2; }));
  Observation b = sample_observation();
  b.experiment_id = 0xb;
  b.robot_id = 1;
  world_b.publish(b);
  Observation a = sample_observation();
  a.experiment_id = 0xa;
  a.robot_id = 1;
  world_a.publish(a);
  ASSERT_TRUE(spin_until(chaser_a, [&] { return !got.empty(); }));
  EXPECT_EQ(got, std::vector<uint64_t>{0xa});
}

TEST(DdsBusTest, MatchedReadersCountsOnlyOtherParticipants) {
  const int domain = random_domain();
  DdsBus ctl(options(domain, kFirstToolId));
  ctl.subscribe([](const Control&) {});
  EXPECT_EQ(ctl.matched_readers(Topic::kControl), 0);
  DdsBus world(options(domain, kWorldId));
  world.subscribe([](const Control&) {});
  ASSERT_TRUE(spin_until(ctl, [&] { return ctl.matched_readers(Topic::kControl) >= 1; }));
  EXPECT_EQ(ctl.matched_readers(Topic::kControl), 1);
}

TEST(DdsBusTest, MatchedWritersCountsOnlyOtherParticipantsWritingWhatWeRead) {
  const int domain = random_domain();
  DdsBus world(options(domain, kWorldId));
  EXPECT_EQ(world.matched_writers(Topic::kAction, 2), 0) << "no reader yet";
  world.subscribe(2, [](const Action&) {});
  world.subscribe([](const Control&) {});
  world.matched_readers(Topic::kControl);  // our own writer on a topic we read is not counted
  DdsBus chaser(options(domain, 2));
  EXPECT_EQ(world.matched_writers(Topic::kAction, 2), 0) << "the chaser has no action writer yet";
  chaser.matched_readers(Topic::kAction, 2);  // makes its writer
  ASSERT_TRUE(spin_until(world, [&] { return world.matched_writers(Topic::kAction, 2) >= 1; }));
  EXPECT_EQ(world.matched_writers(Topic::kAction, 2), 1);
  EXPECT_EQ(world.matched_writers(Topic::kAction, 3), 0);
  EXPECT_EQ(world.matched_writers(Topic::kControl), 0);
}

TEST(DdsBusTest, APeerWithOtherBusSettingsIsNamedNotJustUnmatched) {
  // A chaser started with --set bus.profile=best_effort against a reliable world: its action
  // writer is discovered but never matched. Both sides name the topic and the policy.
  const int domain = random_domain();
  DdsBus world(options(domain, kWorldId));
  world.subscribe(2, [](const Action&) {});
  DdsOptions co = options(domain, 2);
  co.profile = "best_effort";
  DdsBus chaser(co);
  EXPECT_EQ(chaser.incompatible_qos(), "");
  chaser.matched_readers(Topic::kAction, 2);  // makes its writer
  ASSERT_TRUE(spin_until(world, [&] { return !world.incompatible_qos().empty(); }));
  EXPECT_THAT(world.incompatible_qos(), ::testing::HasSubstr("peer writer of pursuit/action/2 not matched: its reliability QoS"));
  EXPECT_THAT(world.incompatible_qos(), ::testing::HasSubstr("bus.profile reliable"));
  ASSERT_TRUE(spin_until(chaser, [&] { return !chaser.incompatible_qos().empty(); }));
  EXPECT_THAT(chaser.incompatible_qos(), ::testing::HasSubstr("peer reader of pursuit/action/2 not matched"));
  EXPECT_THAT(chaser.incompatible_qos(), ::testing::HasSubstr("bus.profile best_effort"));
  EXPECT_EQ(world.matched_writers(Topic::kAction, 2), 0);
}

TEST(DdsBusTest, PeersWithTheSameBusSettingsAreNotNamed) {
  const int domain = random_domain();
  DdsBus world(options(domain, kWorldId));
  world.subscribe(2, [](const Action&) {});
  DdsBus chaser(options(domain, 2));
  chaser.matched_readers(Topic::kAction, 2);
  ASSERT_TRUE(spin_until(world, [&] { return world.matched_writers(Topic::kAction, 2) >= 1; }));
  // Two liveliness polls (20 ms apart) after the match, spun on both sides.
  const Nanos until = world.now() + 100 * kMillis;
  spin_until(world, [&] { return world.now() > until; });
  spin_until(chaser, [&] { return chaser.now() > until; });
  EXPECT_EQ(world.incompatible_qos(), "");
  EXPECT_EQ(chaser.incompatible_qos(), "");
}

TEST(DdsBusTest, AStalledSpinAnnouncesEveryEndpointAgainAndKeepsItsMatches) {
  // A 2 s lease: a stall is a pass over 1 s after the one before, far above what a loaded machine
  // with sanitizers makes of passes at most 10 ms apart.
  const int domain = random_domain();
  DdsOptions wo = options(domain, kWorldId);
  wo.liveliness_ms = 2000;
  DdsOptions co = options(domain, 2);
  co.liveliness_ms = 2000;
  DdsBus world(wo);
  DdsBus chaser(co);
  std::vector<uint32_t> got;
  chaser.subscribe(2, [&](const Observation& m) { got.push_back(m.cycle); });
  chaser.matched_readers(Topic::kAction, 2);  // makes its action writer
  world.subscribe(2, [](const Action&) {});
  ASSERT_TRUE(spin_until(world, [&] {
    return world.matched_readers(Topic::kObservation, 2) == 1 && world.matched_writers(Topic::kAction, 2) == 1;
  }));
  ASSERT_TRUE(spin_until(chaser, [&] { return chaser.matched_readers(Topic::kAction, 2) == 1; }));
  EXPECT_EQ(chaser.reannouncements(), 0u) << "passes of spin a few ms apart are no stall";

  // A handler that holds spin() for over half the lease looks to it as a stopped process does.
  const uint64_t before = chaser.reannouncements();
  bool slept = false;
  chaser.set_timer(0, [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    slept = true;
  });
  ASSERT_TRUE(spin_until(chaser, [&] { return slept && chaser.reannouncements() > before; }));

  // Announced again, nothing was unmatched: samples go on both ways.
  Observation o = sample_observation();
  o.robot_id = 2;
  o.cycle = 7;
  world.publish(o);
  ASSERT_TRUE(spin_until(chaser, [&] { return !got.empty(); }));
  EXPECT_EQ(got, std::vector<uint32_t>{7});
  EXPECT_EQ(world.matched_readers(Topic::kObservation, 2), 1);
  EXPECT_EQ(world.matched_writers(Topic::kAction, 2), 1);
}

TEST(DdsBusTest, ListenerDispatchDeliversOnTheSpinThread) {
  const int domain = random_domain();
  DdsOptions o = options(domain, 2);
  o.dispatch = "listener";
  DdsBus chaser(o);
  DdsBus world(options(domain, kWorldId));
  const std::thread::id spin_thread = std::this_thread::get_id();
  bool same_thread = false;
  int got = 0;
  chaser.subscribe(2, [&](const Observation&) {
    same_thread = std::this_thread::get_id() == spin_thread;
    got++;
  });
  ASSERT_TRUE(spin_until(world, [&] { return world.matched_readers(Topic::kObservation, 2) >= 1; }));
  world.publish(sample_observation());
  ASSERT_TRUE(spin_until(chaser, [&] { return got == 1; }));
  EXPECT_TRUE(same_thread);
}

std::string lock_file(uint32_t port) { return "/dev/shm/fastrtps_port" + std::to_string(port) + "_el"; }
bool exists(const std::string& path) { return std::filesystem::exists(path); }

TEST(DdsBusTest, ParticipantIdsStartPastEveryPortLockFile) {
  std::set<uint32_t> locks;
  auto has = [&locks](uint32_t port) { return locks.count(port) > 0; };
  EXPECT_EQ(first_participant_id_without_port_locks(7, has, nullptr), 0);
  locks.insert(unicast_ports(7, 0).metatraffic);   // a participant's metatraffic port
  locks.insert(unicast_ports(7, 1).user);  // another's user port
  EXPECT_EQ(first_participant_id_without_port_locks(7, has, nullptr), 2);
  locks.insert(unicast_ports(8, 2).metatraffic);  // another domain's: not ours
  EXPECT_EQ(first_participant_id_without_port_locks(7, has, nullptr), 2);
  EXPECT_EQ(first_participant_id_without_port_locks(7, has, [](int32_t id) { return id == 2; }), 3)
      << "an id this process holds is taken whatever its ports say";
  // Domain 232's ports reach 65535 at id 62; with every one of them taken Fast DDS chooses.
  EXPECT_EQ(first_participant_id_without_port_locks(232, [](uint32_t port) { return port != 65535 && port != 65534; }, nullptr), 62);
  EXPECT_EQ(first_participant_id_without_port_locks(232, [](uint32_t) { return true; }, nullptr), -1);
  EXPECT_EQ(first_participant_id_without_port_locks(0, [](uint32_t) { return true; }, nullptr), -1);
}

// A process killed by SIGKILL leaves its ports' lock files unheld. Fast DDS 2.9.1 lets a newcomer
// take such a port (it resets it), and peers that had it open then never reach the newcomer; so a
// participant on shared memory starts past it, and leaves the dead one's files as they were.
TEST(DdsBusTest, AParticipantOnSharedMemoryStaysOffTheUnheldPortsOfAKilledOne) {
  const int domain = random_domain();
  const auto [meta0, user0] = unicast_ports(domain, 0);
  const auto [meta1, user1] = unicast_ports(domain, 1);
  for (uint32_t port : {meta0, user0, meta1, user1}) ASSERT_FALSE(exists(lock_file(port))) << lock_file(port);
  for (uint32_t port : {meta0, user0}) std::ofstream(lock_file(port)) << "";  // the dead one's, unheld
  {
    DdsBus bus(options(domain, kFirstToolId));
    EXPECT_TRUE(exists(lock_file(meta1))) << "it should listen on participant 1's metatraffic port";
    EXPECT_TRUE(exists(lock_file(user1))) << "it should listen on participant 1's user port";
  }
  EXPECT_FALSE(exists(lock_file(meta1))) << "a participant that closes removes its lock files";
  for (uint32_t port : {meta0, user0}) {
    EXPECT_TRUE(exists(lock_file(port))) << "the dead one's port was not to be touched";
    std::remove(lock_file(port).c_str());
  }
  // Over UDP alone there is no shared-memory port to keep off: none is made.
  DdsOptions udp = options(domain, kFirstToolId);
  udp.transport = "udp";
  DdsBus bus(udp);
  for (uint32_t port : {meta0, user0, meta1, user1}) EXPECT_FALSE(exists(lock_file(port))) << lock_file(port);
}

// An id this process holds is never chosen again, even where its ports have no lock file (a
// participant whose ports moved off its id; here the files are removed by hand). Fast DDS refuses a
// second participant of an id in one process, and cleaning up the refused one crashed the first.
TEST(DdsBusTest, AnIdThisProcessHoldsIsNotChosenAgain) {
  const int domain = random_domain();
  DdsBus first(options(domain, kWorldId));
  const auto [meta0, user0] = unicast_ports(domain, 0);
  const auto [meta1, user1] = unicast_ports(domain, 1);
  ASSERT_TRUE(exists(lock_file(meta0))) << "the first participant should have id 0's ports";
  for (uint32_t port : {meta0, user0}) std::remove(lock_file(port).c_str());
  DdsBus second(options(domain, kFirstToolId));
  EXPECT_TRUE(exists(lock_file(meta1))) << "the second should have id 1's ports, id 0 being the first's";
  Experiment e;
  e.experiment_id = 77;
  int got = 0;
  second.subscribe(Handler<Experiment>([&](const Experiment& m) { got += m.experiment_id == 77 ? 1 : 0; }));
  ASSERT_TRUE(spin_until(first, [&] { return first.matched_readers(Topic::kExperiment) >= 1; }));
  first.publish(e);
  EXPECT_TRUE(spin_until(second, [&] { return got >= 1; })) << "the two participants should talk";
}

}  // namespace
}  // namespace pursuit::bus
