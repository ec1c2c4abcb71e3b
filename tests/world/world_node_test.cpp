#include "world/world_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "bus/local_bus.hpp"
#include "tests/support/world_fake_robots.hpp"

namespace pursuit::world {
namespace {

using bus::Command;
using bus::Move;
using bus::Reject;
using testing::ScriptedRobot;
using testing::TapBus;

constexpr uint64_t kExperiment = 0xfeedbeef;

struct RecordingSink : RoundSink {
  std::vector<RoundRecord> rounds;
  WorldSummary summary;
  int finished_calls = 0;
  bool full = false;  // every on_round fails, as rounds.csv on a full disk
  void on_round(const RoundRecord& r) override {
    rounds.push_back(r);
    if (full) throw std::runtime_error("run/rounds.csv: cannot write: No space left on device");
  }
  void on_finished(const WorldSummary& s) override {
    summary = s;
    finished_calls++;
  }
};

// A world with scripted robots and a tool endpoint (for controls) on one LocalNetwork.
struct WorldRig {
  WorldRig() {
    params.chasers = 2;
    params.max_cycles = 5;
    run.rounds = 2;
    run.eval_rounds = 0;
    run.checkpoints = "";
    run.action_deadline_ms = 100;
    run.ready_timeout_ms = 1000;
  }

  void build() {
    for (int slot = 0; slot < params.robot_count(); ++slot) {
      robots.push_back(std::make_unique<ScriptedRobot>(net.attach(id_of(slot)), kExperiment));
    }
    tool = &net.attach(bus::kFirstToolId);
    tool->subscribe(bus::Handler<bus::WorldState>([this](const bus::WorldState& s) { states.push_back(s); }));
    tool->subscribe(bus::Handler<bus::RoundResult>([this](const bus::RoundResult& r) { results.push_back(r); }));
    tap = std::make_unique<TapBus>(net.attach(bus::kWorldId));
    world = std::make_unique<WorldNode>(*tap, params, run, kExperiment, "# config", &sink);
  }

  void start() {
    if (!world) build();
    for (auto& r : robots) r->start();
    world->start();
  }

  bool run_to_end() { return net.run([this] { return world->finished(); }); }

  ScriptedRobot& robot(int32_t id) { return *robots[slot_of(id, params.chasers)]; }

  void control(Command command, uint64_t experiment = kExperiment) { control_as(command, ++sequence, experiment); }
  // A control with the given sequence number (a controller repeating itself sends the same one).
  void control_as(Command command, uint32_t seq, uint64_t experiment = kExperiment) {
    bus::Control c;
    c.experiment_id = experiment;
    c.sender = bus::kFirstToolId;
    c.sequence = seq;
    c.command = command;
    tool->publish(c);
  }

  bus::Action action_for(const bus::Observation& o, Move move = Move::kStop) {
    bus::Action a;
    a.experiment_id = kExperiment;
    a.round = o.round;
    a.cycle = o.cycle;
    a.robot_id = o.robot_id;
    a.move = move;
    return a;
  }

  WorldParams params;
  WorldRunParams run;
  bus::LocalNetwork net;
  std::vector<std::unique_ptr<ScriptedRobot>> robots;
  bus::LocalBus* tool = nullptr;
  std::unique_ptr<TapBus> tap;
  std::unique_ptr<WorldNode> world;
  RecordingSink sink;
  std::vector<bus::WorldState> states;
  std::vector<bus::RoundResult> results;
  uint32_t sequence = 0;
};

class WorldNodeTest : public ::testing::Test, public WorldRig {};

TEST_F(WorldNodeTest, RunsEveryRoundThenCollectsByes) {
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  const WorldSummary& s = world->summary();
  EXPECT_EQ(s.training_rounds, 2u);
  EXPECT_EQ(s.cycles, 10u);
  EXPECT_TRUE(s.deterministic);
  EXPECT_EQ(s.deadline_expiries, 0u);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].round, 1u);
  EXPECT_FALSE(results[0].last);
  EXPECT_EQ(results[1].round, 2u);
  EXPECT_TRUE(results[1].last);
  EXPECT_EQ(results[1].cycles, 5u);
  ASSERT_EQ(s.robots.size(), 3u);
  for (const RobotReport& r : s.robots) EXPECT_TRUE(r.said_bye) << r.id;
  // Each robot saw cycles 0..4 and the final observation (cycle 5, round_over) of each round.
  const auto& obs = robot(1).observations;
  ASSERT_EQ(obs.size(), 12u);
  EXPECT_EQ(obs[5].cycle, 5u);
  EXPECT_TRUE(obs[5].round_over);
  EXPECT_FALSE(obs[4].round_over);
  EXPECT_EQ(obs[6].round, 2u);
  EXPECT_EQ(obs[6].cycle, 0u);
  ASSERT_EQ(sink.rounds.size(), 2u);
  EXPECT_EQ(sink.finished_calls, 1);
  EXPECT_EQ(sink.rounds[0].robot_count, 3);
  EXPECT_EQ(sink.rounds[0].start[0].id, bus::kEscapeeId);
  EXPECT_EQ(sink.rounds[0].state_hash, results[0].state_hash);
}

TEST_F(WorldNodeTest, ResultsThatCannotBeWrittenEndTheRunAtOnce) {
  run.rounds = 50;
  sink.full = true;
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "round sink: run/rounds.csv: cannot write: No space left on device");
  ASSERT_EQ(results.size(), 1u);  // not 50 rounds of training whose results are lost
  EXPECT_TRUE(results[0].last);
}

TEST_F(WorldNodeTest, SameSeedGivesSameRoundHashes) {
  start();
  ASSERT_TRUE(run_to_end());
  WorldRig other;
  other.params = params;
  other.run = run;
  other.start();
  ASSERT_TRUE(other.run_to_end());
  ASSERT_EQ(other.results.size(), results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(other.results[i].state_hash, results[i].state_hash);
  }
}

// Chasers steer at the escapee when they see it, else spin; the escapee stands still.
void hunt(ScriptedRobot& r, const bus::Observation& o) {
  for (int i = 0; i < o.percept_count; ++i) {
    if (o.percepts[i].role == bus::Role::kEscapee) {
      r.answer(o, Move::kSteer, o.percepts[i].angle);
      return;
    }
  }
  r.answer(o, Move::kTurnLeft);
}

TEST_F(WorldNodeTest, CaptureEndsRoundWithCaptor) {
  params.arena_width = 200;
  params.arena_height = 200;
  params.min_start_separation = 40;
  params.max_cycles = 400;
  run.rounds = 3;
  build();
  robot(1).script = hunt;
  robot(2).script = hunt;
  start();
  ASSERT_TRUE(run_to_end());
  ASSERT_EQ(results.size(), 3u);
  int captures = 0;
  for (const bus::RoundResult& r : results) {
    if (!r.captured) continue;
    captures++;
    EXPECT_TRUE(r.captor == 1 || r.captor == 2) << r.captor;
    EXPECT_LT(r.cycles, 400u);
  }
  EXPECT_GE(captures, 1);
  EXPECT_EQ(world->summary().training_captures, static_cast<uint32_t>(captures));
  // The final observation tells every robot who won.
  const bus::Observation& last = robot(bus::kEscapeeId).observations.back();
  EXPECT_TRUE(last.round_over);
  EXPECT_EQ(last.captured, results.back().captured);
  EXPECT_EQ(last.captor, results.back().captor);
}

TEST_F(WorldNodeTest, CheckpointsRunEvaluationRounds) {
  run.rounds = 4;
  run.checkpoints = "2,4";
  run.eval_rounds = 2;
  start();
  ASSERT_TRUE(run_to_end());
  ASSERT_EQ(results.size(), 8u);
  const bool eval[] = {false, false, true, true, false, false, true, true};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(results[i].round, static_cast<uint32_t>(i + 1));
    EXPECT_EQ(results[i].evaluation, eval[i]) << i;
    EXPECT_EQ(results[i].last, i == 7) << i;
  }
  // Observations of evaluation rounds say so.
  for (const bus::Observation& o : robot(1).observations) {
    EXPECT_EQ(o.evaluation, eval[o.round - 1]) << o.round;
  }
  const WorldSummary& s = world->summary();
  EXPECT_EQ(s.training_rounds, 4u);
  EXPECT_EQ(s.eval_rounds, 4u);
  ASSERT_EQ(s.checkpoints.size(), 2u);
  EXPECT_EQ(s.checkpoints[0].round, 2u);
  EXPECT_EQ(s.checkpoints[0].eval_rounds, 2u);
  EXPECT_EQ(s.checkpoints[0].train_window, 2u);
  EXPECT_EQ(s.checkpoints[1].round, 4u);
  EXPECT_EQ(sink.rounds[2].training_round, 2u);
  EXPECT_EQ(sink.rounds[3].eval_index, 1u);
  // Evaluation start positions differ from the next training round's.
  EXPECT_NE(sink.rounds[2].start[0].pose.x, sink.rounds[4].start[0].pose.x);
}

TEST_F(WorldNodeTest, EachKindOfBadActionIsRejectedAndCounted) {
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 1) {
      bus::Action a = action_for(o);
      a.experiment_id = 1;
      tap->inject(1, a);  // another experiment
      a = action_for(o);
      a.robot_id = 2;
      tap->inject(1, a);  // chaser 2's action on chaser 1's topic
      a = action_for(o);
      a.move = static_cast<Move>(99);
      tap->inject(1, a);
      a = action_for(o, Move::kSteer);
      a.turn = std::numeric_limits<double>::quiet_NaN();
      tap->inject(1, a);
      a = action_for(o);
      a.round = 0;
      tap->inject(1, a);
      a = action_for(o);
      a.cycle = 3;
      tap->inject(1, a);
      a = action_for(o);
      a.cycle = 0;
      tap->inject(1, a);  // last cycle's
      r.answer(o);
      r.answer(o);  // the duplicate
      return;
    }
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  const bus::Counters& c = tap->counters();
  EXPECT_EQ(c.rejected(Reject::kWrongExperiment), 1u);
  EXPECT_EQ(c.rejected(Reject::kWrongSender), 1u);
  EXPECT_EQ(c.rejected(Reject::kOutOfRange), 1u);
  EXPECT_EQ(c.rejected(Reject::kNotFinite), 1u);
  EXPECT_EQ(c.rejected(Reject::kStaleRound), 1u);
  EXPECT_EQ(c.rejected(Reject::kFutureCycle), 1u);
  EXPECT_EQ(c.rejected(Reject::kStaleCycle), 1u);
  EXPECT_EQ(c.rejected(Reject::kDuplicate), 1u);
  EXPECT_EQ(world->summary().rejects[static_cast<int>(Reject::kDuplicate)], 1u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
  EXPECT_EQ(sink.rounds[0].samples_rejected, 8u);
  EXPECT_EQ(sink.rounds[1].samples_rejected, 0u);
}

TEST_F(WorldNodeTest, MissingActionCountsAsStopAfterDeadline) {
  run.rounds = 1;
  build();
  robot(1).script = [](ScriptedRobot& r, const bus::Observation& o) {
    if (o.cycle == 2) return;  // silent for one cycle
    if (o.cycle == 3) {
      bus::Action late;
      late.experiment_id = kExperiment;
      late.round = o.round;
      late.cycle = 2;
      late.robot_id = r.id();
      late.move = Move::kForward;
      r.send(late);  // too late: cycle 2 was stepped without it
    }
    r.answer(o, Move::kForward);
  };
  start();
  ASSERT_TRUE(run_to_end());
  const WorldSummary& s = world->summary();
  EXPECT_EQ(s.deadline_expiries, 1u);
  EXPECT_EQ(s.actions_missing, 1u);
  EXPECT_FALSE(s.deterministic);
  EXPECT_EQ(sink.rounds[0].actions_missing, 1u);
  EXPECT_EQ(tap->counters().rejected(Reject::kLate), 1u);
  EXPECT_EQ(tap->counters().deadline_expiries(), 1u);
  // States after cycles 2 and 3 (entries 3 and 4: entry 0 is the start): chaser 1 stood still.
  ASSERT_GE(states.size(), 5u);
  const bus::Pose a = states[2].robots[1].pose;
  const bus::Pose b = states[3].robots[1].pose;
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(states[3].cycle, 3u);
  EXPECT_GE(net.now(), 100 * bus::kMillis);
}

TEST_F(WorldNodeTest, DroppedObservationIsNotWaitedFor) {
  bus::LinkFault lf;
  lf.topic = bus::Topic::kObservation;
  lf.sender = bus::kWorldId;
  lf.receiver = 1;
  lf.rule.loss = 1.0;
  run.faults.links.push_back(lf);
  build();
  for (auto& r : robots) r->bus().set_faults(run.faults);
  start();
  ASSERT_TRUE(run_to_end());
  const WorldSummary& s = world->summary();
  EXPECT_EQ(s.deadline_expiries, 0u);
  EXPECT_TRUE(s.deterministic);
  EXPECT_EQ(s.observations_lost, 12u);  // 2 rounds x (5 cycles + final)
  EXPECT_EQ(robot(1).observations.size(), 0u);
  EXPECT_EQ(robot(2).observations.size(), 12u);
  EXPECT_EQ(s.actions_missing, 10u);
  EXPECT_EQ(net.now(), 0);  // no deadline ever ran
}

TEST_F(WorldNodeTest, DroppedActionIsNotWaitedFor) {
  bus::LinkFault lf;
  lf.topic = bus::Topic::kAction;
  lf.sender = 2;
  lf.receiver = bus::kWorldId;
  lf.rule.loss = 0.5;
  run.faults.links.push_back(lf);
  run.faults.seed = 3;
  start();
  ASSERT_TRUE(run_to_end());
  const WorldSummary& s = world->summary();
  EXPECT_EQ(s.deadline_expiries, 0u);
  EXPECT_GT(s.actions_missing, 0u);
  EXPECT_EQ(net.now(), 0);
}

TEST_F(WorldNodeTest, EveryObservationLostStillAdvances) {
  run.faults.observation.loss = 1.0;
  build();
  for (auto& r : robots) r->bus().set_faults(run.faults);
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().cycles, 10u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
}

TEST_F(WorldNodeTest, ReadyTimeoutNamesTheMissingRobot) {
  build();
  robot(2).say_ready = false;
  start();
  ASSERT_TRUE(run_to_end());
  const std::string err = world->error();
  EXPECT_NE(err.find("chaser 2"), std::string::npos) << err;
  EXPECT_EQ(err.find("chaser 1"), std::string::npos) << err;
  EXPECT_EQ(err.find("escapee"), std::string::npos) << err;
  EXPECT_EQ(net.now(), 1000 * bus::kMillis);
  // The robots that came are told there is no run.
  net.run_for(0);
  ASSERT_EQ(robot(1).results.size(), 1u);
  EXPECT_TRUE(robot(1).results[0].last);
  EXPECT_EQ(sink.finished_calls, 1);
}

TEST_F(WorldNodeTest, StatusFromAnotherExperimentOrUnknownRobotIsRejected) {
  build();
  robot(2).say_ready = false;
  start();
  bus::RobotStatus forged;
  forged.experiment_id = kExperiment + 1;
  forged.robot_id = 2;
  forged.kind = bus::StatusKind::kReady;
  tool->publish(forged);  // another experiment's chaser 2
  forged.experiment_id = kExperiment;
  forged.robot_id = 7;
  tool->publish(forged);  // no such robot here
  forged.robot_id = 2;
  forged.kind = static_cast<bus::StatusKind>(42);
  tool->publish(forged);
  forged.kind = bus::StatusKind::kBye;
  forged.link_count = 200;
  tool->publish(forged);
  ASSERT_TRUE(run_to_end());
  EXPECT_NE(world->error().find("chaser 2"), std::string::npos) << world->error();
  const bus::Counters& c = tap->counters();
  EXPECT_EQ(c.rejected(Reject::kWrongExperiment), 1u);
  EXPECT_EQ(c.rejected(Reject::kWrongSender), 1u);
  EXPECT_EQ(c.rejected(Reject::kOutOfRange), 1u);
  EXPECT_EQ(c.rejected(Reject::kOversized), 1u);
}

TEST_F(WorldNodeTest, ReadyRobotWithoutObservationReaderIsNamed) {
  build();
  robot(bus::kEscapeeId).subscribe_observations = false;
  start();
  ASSERT_TRUE(run_to_end());
  const std::string err = world->error();
  EXPECT_NE(err.find("escapee (-1) (ready, but nothing reads pursuit/obs/-1)"), std::string::npos)
      << err;
}

// The world relays `save` on pursuit/control: cycle 0 waits until every robot reads it (a relay
// sent before a robot's reader matched the writer was lost, and a secured save went unconfirmed).
TEST_F(WorldNodeTest, CycleZeroWaitsForEveryRobotToReadTheControlRelay) {
  build();
  robot(1).subscribe_controls = false;
  start();
  ASSERT_TRUE(run_to_end());
  for (int32_t id : {bus::kEscapeeId, 1, 2}) EXPECT_TRUE(robot(id).observations.empty()) << id;
  const std::string err = world->error();
  EXPECT_NE(err.find("every robot ready, but only 2 of the 3 robots read our pursuit/control"), std::string::npos)
      << err;
}

TEST_F(WorldNodeTest, BadParamsFailAtStartNamingTheKey) {
  params.near_range = 500;
  start();
  EXPECT_TRUE(world->finished());
  EXPECT_NE(world->error().find("world.far_range"), std::string::npos) << world->error();
  WorldRig other;
  other.run.checkpoints = "100,50";
  other.start();
  EXPECT_NE(other.world->error().find("run.checkpoints"), std::string::npos);
}

TEST_F(WorldNodeTest, PauseHoldsBeforeTheNextCycleAndResumeGoesOn) {
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 2) control(Command::kPause);
    r.answer(o);
  };
  start();
  EXPECT_FALSE(run_to_end());  // idle: paused, nothing to deliver, no timer
  EXPECT_TRUE(world->paused());
  EXPECT_EQ(world->state().cycle, 3u);
  EXPECT_EQ(robot(1).observations.size(), 3u);
  EXPECT_TRUE(states.back().paused);
  control(Command::kResume);
  ASSERT_TRUE(run_to_end());
  EXPECT_FALSE(world->paused());
  EXPECT_EQ(world->summary().training_rounds, 2u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
}

// The paper's window starts on Run: with run.start_paused the world holds once every robot is
// ready, before the first round, and run (as resume or a step would) begins it; the rounds are
// those of a run that never held.
TEST_F(WorldNodeTest, StartPausedHoldsBeforeTheFirstRoundUntilRun) {
  run.start_paused = true;
  start();
  EXPECT_FALSE(run_to_end());  // idle: every robot ready, no round begun
  EXPECT_TRUE(world->paused());
  EXPECT_EQ(robot(1).observations.size(), 0u);
  ASSERT_FALSE(states.empty()) << "a paused world says so";
  EXPECT_TRUE(states.back().paused);
  EXPECT_EQ(states.back().round, 0u);
  control(Command::kRun);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_FALSE(world->paused());

  WorldRig unpaused;
  unpaused.start();
  ASSERT_TRUE(unpaused.run_to_end());
  ASSERT_EQ(sink.rounds.size(), unpaused.sink.rounds.size());
  ASSERT_EQ(sink.rounds.size(), 2u);
  for (std::size_t i = 0; i < sink.rounds.size(); ++i) {
    EXPECT_EQ(sink.rounds[i].state_hash, unpaused.sink.rounds[i].state_hash) << "round " << i + 1;
    EXPECT_EQ(sink.rounds[i].cycles, unpaused.sink.rounds[i].cycles) << "round " << i + 1;
  }
  EXPECT_EQ(world->summary().training_rounds, 2u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
  EXPECT_EQ(world->summary().controls_ignored, 0u);
}

// A stop while it holds before the first round ends the run with no round played.
TEST_F(WorldNodeTest, StopWhileStartPausedEndsTheRunWithNoRound) {
  run.start_paused = true;
  start();
  EXPECT_FALSE(run_to_end());
  control(Command::kStop);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().training_rounds, 0u);
  EXPECT_TRUE(sink.rounds.empty());
  EXPECT_EQ(robot(1).observations.size(), 0u);
}

TEST_F(WorldNodeTest, StepWhilePausedAdvancesExactlyOneCycle) {
  params.max_cycles = 50;  // the steps stay inside the round
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 2) control(Command::kPause);
    r.answer(o);
  };
  start();
  EXPECT_FALSE(run_to_end());  // paused: idle
  ASSERT_EQ(world->state().cycle, 3u);
  for (uint32_t step = 1; step <= 2; ++step) {
    control(Command::kStep);
    EXPECT_FALSE(run_to_end()) << "step " << step << " did not hold again";
    EXPECT_TRUE(world->paused());
    EXPECT_EQ(world->state().cycle, 3u + step);
    EXPECT_EQ(robot(1).observations.size(), 3u + step);
    ASSERT_FALSE(states.empty());
    EXPECT_EQ(states.back().cycle, 3u + step) << "the stepped cycle is published";
    EXPECT_TRUE(states.back().paused);
  }
  control(Command::kResume);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().training_rounds, 2u);
  EXPECT_EQ(world->summary().controls_ignored, 0u);
}

// pursuit ctl sends its command again until it sees it done (its first copy may reach only a
// robot's reader): the world obeys a repeat of one writer's sequence once, and the next sequence
// again.
TEST_F(WorldNodeTest, ARepeatedControlIsObeyedOnce) {
  params.max_cycles = 50;
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 2) control(Command::kPause);
    r.answer(o);
  };
  start();
  EXPECT_FALSE(run_to_end());
  ASSERT_EQ(world->state().cycle, 3u);
  for (int copy = 0; copy < 3; ++copy) control_as(Command::kStep, 500);
  EXPECT_FALSE(run_to_end());
  EXPECT_EQ(world->state().cycle, 4u) << "three copies of one step stepped more than once";
  control_as(Command::kStep, 501);
  EXPECT_FALSE(run_to_end());
  EXPECT_EQ(world->state().cycle, 5u) << "the next sequence is a new command";
  control(Command::kResume);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().training_rounds, 2u);
}

TEST_F(WorldNodeTest, StepWhileRunningChangesNothing) {
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 2) control(Command::kStep);
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_FALSE(world->paused());
  EXPECT_EQ(world->summary().training_rounds, 2u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
}

TEST_F(WorldNodeTest, StopEndsRunAfterCurrentCycleWithLastResult) {
  run.rounds = 5;
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 2 && o.cycle == 1) control(Command::kStop);
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  ASSERT_EQ(results.size(), 2u);
  EXPECT_TRUE(results[1].last);
  EXPECT_EQ(results[1].cycles, 2u);
  EXPECT_FALSE(results[1].captured);
  EXPECT_TRUE(sink.rounds[1].stopped);
  EXPECT_TRUE(world->summary().stopped);
  EXPECT_EQ(world->summary().training_rounds, 2u);
  for (const RobotReport& r : world->summary().robots) EXPECT_TRUE(r.said_bye) << r.id;
  EXPECT_TRUE(robot(1).observations.back().round_over);
}

TEST_F(WorldNodeTest, StopWhilePausedEndsRun) {
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 1) control(Command::kPause);
    r.answer(o);
  };
  start();
  EXPECT_FALSE(run_to_end());
  control(Command::kStop);
  ASSERT_TRUE(run_to_end());
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].last);
  EXPECT_EQ(results[0].cycles, 2u);
}

TEST_F(WorldNodeTest, StopDuringHandshakeEndsRunWithLastMarker) {
  run.ready_timeout_ms = 30000;
  build();
  robot(2).say_ready = false;
  start();
  control(Command::kStop);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_TRUE(world->summary().stopped);
  EXPECT_EQ(world->summary().training_rounds, 0u);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].last);
  EXPECT_EQ(results[0].round, 1u);
  EXPECT_EQ(results[0].cycles, 0u);
  EXPECT_TRUE(robot(1).observations.empty());
  // Robot 2 never said ready: it is not waited for past a short grace (it was, for
  // run.ready_timeout_ms, and a stopped world stayed up that long).
  EXPECT_LT(net.now(), static_cast<bus::Nanos>(run.ready_timeout_ms) * bus::kMillis);
}

TEST_F(WorldNodeTest, StrategySwitchAppliesFromTheNextCycle) {
  build();
  robot(bus::kEscapeeId).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 2) {
      bus::Control c;
      c.experiment_id = kExperiment;
      c.sender = bus::kFirstToolId;
      c.command = Command::kEscapeeStrategy;
      c.strategy = bus::EscapeeStrategy::kRandom;
      tool->publish(c);
    }
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  for (const bus::Observation& o : robot(bus::kEscapeeId).observations) {
    const bool switched = o.round > 1 || o.cycle > 2;
    EXPECT_EQ(o.escapee_strategy, switched ? 1 : 0) << o.round << "/" << o.cycle;
  }
  EXPECT_EQ(world->escapee_strategy(), bus::EscapeeStrategy::kRandom);
  // The cycle the switch lands on is timing: the run is not its config and seed's any more.
  EXPECT_EQ(world->summary().strategy_changes, 1u);
  EXPECT_FALSE(world->summary().human_steered);
  EXPECT_FALSE(world->summary().deterministic);
}

TEST_F(WorldNodeTest, SaveIsRelayedFromTheWorld) {
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 0) control(Command::kSave);
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  int from_world = 0;
  for (const bus::Control& c : robot(2).controls) {
    if (c.sender == bus::kWorldId && c.command == Command::kSave) {
      from_world++;
      EXPECT_EQ(c.experiment_id, kExperiment);
    }
  }
  EXPECT_EQ(from_world, 1);
}

TEST_F(WorldNodeTest, ControlForAnotherExperimentIsIgnoredAndCounted) {
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 0) control(Command::kStop, kExperiment + 1);
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_FALSE(world->summary().stopped);
  EXPECT_EQ(world->summary().training_rounds, 2u);
  EXPECT_EQ(world->summary().controls_ignored, 1u);
  EXPECT_EQ(tap->counters().rejected(Reject::kWrongExperiment), 1u);
}

TEST_F(WorldNodeTest, SleepTimePacesCycles) {
  run.rounds = 1;
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.cycle == 0) {
      bus::Control c;
      c.experiment_id = kExperiment;
      c.sender = bus::kFirstToolId;
      c.command = Command::kSleepTime;
      c.sleep_ms = 50;
      tool->publish(c);
    }
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->sleep_ms(), 50u);
  EXPECT_EQ(net.now(), 4 * 50 * bus::kMillis);  // pauses between cycles 0..4
  EXPECT_EQ(world->summary().deadline_expiries, 0u);
}

TEST_F(WorldNodeTest, DestroyedWorldIgnoresLaterSamples) {
  run.rounds = 1;
  start();
  ASSERT_TRUE(run_to_end());
  world.reset();
  // A straggler's action and a control after the world is gone must not reach it.
  bus::Action a;
  a.experiment_id = kExperiment;
  a.robot_id = 1;
  robot(1).send(a);
  control(Command::kPause);
  net.run_for(10 * bus::kMillis);
  SUCCEED();
}

TEST_F(WorldNodeTest, RunParamsCheckNamesTheKey) {
  WorldRunParams p;
  EXPECT_EQ(p.check(), "");
  EXPECT_EQ(p.checkpoint_rounds(), (std::vector<uint32_t>{100, 500, 1000, 10000}));
  p.escapee_strategy = "sideways";
  EXPECT_NE(p.check().find("run.escapee_strategy"), std::string::npos);
  p = WorldRunParams{};
  for (const char* bad : {"1,,2", "a", "0", "5,5", "3, 2", "1;2"}) {
    p.checkpoints = bad;
    EXPECT_NE(p.check().find("run.checkpoints"), std::string::npos) << bad;
  }
  p.checkpoints = " 10, 20 ,30";
  EXPECT_EQ(p.check(), "");
  EXPECT_EQ(p.checkpoint_rounds(), (std::vector<uint32_t>{10, 20, 30}));
  p.checkpoints = "";
  EXPECT_EQ(p.check(), "");
  EXPECT_TRUE(p.checkpoint_rounds().empty());
}

}  // namespace
}  // namespace pursuit::world

namespace pursuit::world {
namespace {

// A chaser that "dies" (stops answering) at round 2, cycle 1, and whose death the bus then reports,
// as DdsBus does when its liveliness lease runs out.
class RobotLostTest : public ::testing::Test, public WorldRig {
 protected:
  void SetUp() override {
    run.rounds = 3;
    build();
    robot(2).script = [this](ScriptedRobot& r, const bus::Observation& o) {
      if (o.round == 2 && o.cycle == 1) dead = true;
      if (dead) return;
      r.answer(o);
    };
    start();
    ASSERT_TRUE(net.run([this] { return dead; }));
    net.set_writer_alive(bus::Topic::kAction, 2, false);
  }
  // Runs until the world holds between rounds for the lost robot (nothing left but its timers).
  void run_until_held() {
    ASSERT_TRUE(net.run([this] { return sink.rounds.size() == 2; }));
    net.run_for(200 * bus::kMillis);
  }
  bool dead = false;
};

TEST_F(RobotLostTest, TheRoundIsCutDegradedTheRunWaitsAndThePlayedAgainRoundCounts) {
  ASSERT_NO_FATAL_FAILURE(run_until_held());
  ASSERT_EQ(sink.rounds.size(), 2u);
  const RoundRecord cut = sink.rounds[1];
  EXPECT_TRUE(cut.degraded);
  EXPECT_FALSE(cut.stopped);
  EXPECT_FALSE(cut.captured);
  EXPECT_EQ(cut.training_round, 2u);
  EXPECT_LE(cut.cycles, 2u) << "the round is cut at the loss, not played to max_cycles";
  // Held: no new round begins while chaser 2 is lost.
  const std::size_t observations = robot(1).observations.size();
  net.run_for(5000 * bus::kMillis);
  EXPECT_EQ(robot(1).observations.size(), observations);
  EXPECT_FALSE(world->finished());

  // Back (a frozen process resumes): the run goes on and plays training round 2 again.
  dead = false;
  net.set_writer_alive(bus::Topic::kAction, 2, true);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  const WorldSummary& s = world->summary();
  ASSERT_EQ(sink.rounds.size(), 4u);
  EXPECT_EQ(sink.rounds[2].training_round, 2u);
  EXPECT_FALSE(sink.rounds[2].degraded);
  EXPECT_EQ(sink.rounds[3].training_round, 3u);
  for (int k = 0; k < cut.robot_count; ++k) {
    EXPECT_EQ(sink.rounds[2].start[k].pose.x, cut.start[k].pose.x) << "the replay starts where the cut round did";
  }
  EXPECT_EQ(s.training_rounds, 3u);
  EXPECT_EQ(s.degraded_rounds, 1u);
  ASSERT_EQ(s.losses.size(), 1u);
  EXPECT_EQ(s.losses[0].id, 2);
  EXPECT_EQ(s.losses[0].round, 2u);
  EXPECT_GE(s.losses[0].back_at_s, s.losses[0].lost_at_s);
  EXPECT_FALSE(s.deterministic);
}

TEST_F(RobotLostTest, ARestartedRobotIsBackOnItsReady) {
  ASSERT_NO_FATAL_FAILURE(run_until_held());
  dead = false;
  bus::RobotStatus ready;
  ready.experiment_id = kExperiment;
  ready.robot_id = 2;
  ready.kind = bus::StatusKind::kReady;
  robot(2).bus().publish(ready);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_EQ(world->summary().training_rounds, 3u);
  EXPECT_EQ(sink.rounds.size(), 4u);
}

// The race of a restart: the restarted process's writers match (the world takes the robot back on
// them alone) before that process says ready. Until the robot's trusted participant acts, the
// first other participant to say ready as it is the restarted process and is trusted from then on.
TEST_F(RobotLostTest, ARestartTakenBackOnItsWritersIsTrustedOnItsLaterReady) {
  ASSERT_NO_FATAL_FAILURE(run_until_held());
  ScriptedRobot restarted(net.attach(2), kExperiment);
  restarted.start();
  net.set_writer_alive(bus::Topic::kAction, 2, true);  // its writers match; no ready yet
  ASSERT_TRUE(net.run([&] { return tap->counters().rejected(Reject::kWrongWriter) >= 1; }))
      << "the world takes the robot back on its writers and goes on; before its ready, the new "
         "participant's answers are not the robot's";
  EXPECT_FALSE(restarted.observations.empty());
  const uint64_t refused = tap->counters().rejected(Reject::kWrongWriter);

  bus::RobotStatus ready;
  ready.experiment_id = kExperiment;
  ready.robot_id = 2;
  ready.kind = bus::StatusKind::kReady;
  restarted.bus().publish(ready);
  const uint32_t expiries_before = world->summary().deadline_expiries;
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_EQ(world->summary().training_rounds, 3u);
  EXPECT_LE(tap->counters().rejected(Reject::kWrongWriter), refused + 1)
      << "after its ready the restarted process's actions are taken (at most the answer in flight is refused)";
  EXPECT_LE(world->summary().deadline_expiries, expiries_before + 1);
  EXPECT_FALSE(sink.rounds.back().degraded);
}

// The other side of the race: the lost robot's own process comes back (it was frozen) and acts
// first. It is the robot; a later ready from another participant is a rogue's and is refused.
TEST_F(RobotLostTest, AfterTheTrustedProcessActsAnotherReadyIsRefused) {
  ASSERT_NO_FATAL_FAILURE(run_until_held());
  dead = false;
  net.set_writer_alive(bus::Topic::kAction, 2, true);
  const std::size_t seen = robot(2).observations.size();
  ASSERT_TRUE(net.run([&] { return robot(2).observations.size() > seen + 1; }));
  bus::LocalBus& rogue = net.attach(2);
  bus::RobotStatus ready;
  ready.experiment_id = kExperiment;
  ready.robot_id = 2;
  ready.kind = bus::StatusKind::kReady;
  const uint64_t before = tap->counters().rejected(Reject::kWrongWriter);
  rogue.publish(ready);
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_EQ(tap->counters().rejected(Reject::kWrongWriter), before + 1) << "the rogue's ready";
  EXPECT_EQ(world->summary().training_rounds, 3u);
}

TEST_F(RobotLostTest, ARobotThatNeverComesBackStopsTheRunWithResultsKept) {
  ASSERT_NO_FATAL_FAILURE(run_until_held());
  const bus::Nanos held_at = net.now();
  ASSERT_TRUE(run_to_end());
  const WorldSummary& s = world->summary();
  EXPECT_NE(world->error().find("chaser 2 lost and not back within 60000 ms"), std::string::npos) << world->error();
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.training_rounds, 1u);
  EXPECT_EQ(sink.finished_calls, 1);
  // The rejoin wait, then the byes: the lost robot's is not waited for (that would add the rig's
  // 1000 ms ready timeout).
  EXPECT_LT(net.now() - held_at, (60000 + 500) * bus::kMillis);
  EXPECT_FALSE(s.robots[static_cast<std::size_t>(slot_of(2, params.chasers))].said_bye);
  ASSERT_FALSE(results.empty());
  EXPECT_TRUE(results.back().last);
}

class RobotLostPolicyTest : public ::testing::Test, public WorldRig {
 protected:
  // Builds the rig for `rounds` under `policy`; chaser 2 goes silent at round 2, cycle 1, and the
  // bus then reports it lost.
  void lose_chaser_two(uint32_t rounds, const char* policy) {
    run.rounds = rounds;
    run.on_robot_lost = policy;
    build();
    robot(2).script = [this](ScriptedRobot& r, const bus::Observation& o) {
      if (o.round == 2 && o.cycle == 1) dead = true;
      if (!dead) r.answer(o);
    };
    start();
    ASSERT_TRUE(net.run([this] { return dead; }));
    net.set_writer_alive(bus::Topic::kAction, 2, false);
  }
  bool dead = false;
};

TEST_F(RobotLostPolicyTest, StopEndsTheRunAtTheLossNamingTheRobot) {
  ASSERT_NO_FATAL_FAILURE(lose_chaser_two(3, "stop"));
  ASSERT_TRUE(run_to_end());
  EXPECT_NE(world->error().find("chaser 2 lost at round 2"), std::string::npos) << world->error();
  ASSERT_EQ(sink.rounds.size(), 2u);
  EXPECT_TRUE(sink.rounds[1].degraded);
  EXPECT_TRUE(sink.rounds[1].stopped);
  EXPECT_EQ(world->summary().training_rounds, 1u);
}

TEST_F(RobotLostPolicyTest, IgnoreWaitsOutTheDeadlinesAsBefore) {
  ASSERT_NO_FATAL_FAILURE(lose_chaser_two(2, "ignore"));
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().degraded_rounds, 0u);
  EXPECT_EQ(world->summary().losses.size(), 1u);
  EXPECT_GT(world->summary().deadline_expiries, 0u);
  EXPECT_EQ(world->summary().training_rounds, 2u);
}

TEST_F(RobotLostPolicyTest, BadPolicyIsNamed) {
  run.on_robot_lost = "retry";
  EXPECT_NE(run.check().find("run.on_robot_lost = \"retry\""), std::string::npos) << run.check();
}

TEST_F(RobotLostPolicyTest, ALossBeforeAnyRoundOrAfterTheByesChangesNothing) {
  build();
  start();
  ASSERT_TRUE(run_to_end());
  const WorldSummary before = world->summary();
  net.set_writer_alive(bus::Topic::kAction, 1, false);  // the robots exit after their byes
  EXPECT_TRUE(world->finished());
  EXPECT_EQ(world->summary().losses.size(), before.losses.size());
  EXPECT_TRUE(world->summary().deterministic);
}


// ---- samples of a rogue participant (issue 11) ----

TEST_F(WorldNodeTest, AControlWithExperimentIdZeroStopsNothing) {
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 1) {
      control(Command::kPause, 0);  // id 0 once meant "whatever experiment runs"
      control(Command::kStop, 0);
    }
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  const WorldSummary& s = world->summary();
  EXPECT_FALSE(s.stopped);
  EXPECT_EQ(s.training_rounds, 2u);
  EXPECT_EQ(tap->counters().rejected(Reject::kWrongExperiment), 2u);
  EXPECT_EQ(s.controls_ignored, 2u);
  EXPECT_FALSE(s.deterministic) << "a rejected sample must make the run say it is not reproducible";
}

// The rounds an honest run of the rig plays, for comparison.
std::vector<uint64_t> honest_hashes() {
  WorldRig honest;
  honest.start();
  EXPECT_TRUE(honest.run_to_end());
  std::vector<uint64_t> hashes;
  for (const RoundRecord& r : honest.sink.rounds) hashes.push_back(r.state_hash);
  return hashes;
}

TEST_F(WorldNodeTest, ARogueAnsweringARobotsObservationFirstDoesNotSteerIt) {
  build();
  robot(1).script = [this](ScriptedRobot& r, const bus::Observation& o) {
    if (!o.round_over) tap->inject(1, action_for(o, Move::kForward));  // before the real answer
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  std::vector<uint64_t> hashes;
  for (const RoundRecord& r : sink.rounds) hashes.push_back(r.state_hash);
  EXPECT_EQ(hashes, honest_hashes()) << "the rogue's moves were taken for chaser 1's";
  EXPECT_EQ(tap->counters().rejected(Reject::kWrongWriter), world->summary().cycles);  // one a cycle
  EXPECT_EQ(tap->counters().rejected(Reject::kDuplicate), 0u) << "the real actions were taken as duplicates";
  EXPECT_FALSE(world->summary().deterministic);
  EXPECT_GT(world->summary().hostile_rejects, 0u);
}

// A robot that missed the last result (under packet loss its reader can be matched again too late
// for it) gets it again while the world waits for its bye, and the run ends without the timeout.
TEST_F(WorldNodeTest, TheLastResultIsSentAgainToARobotThatHasNotSaidBye) {
  build();
  robot(2).say_bye = false;  // as if the first last result never reached it
  start();
  ASSERT_TRUE(net.run([&] {
    return std::any_of(results.begin(), results.end(), [](const bus::RoundResult& r) { return r.last; });
  }));
  const bus::Nanos first_last = net.now();
  robot(2).say_bye = true;  // its reader is back
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->error(), "");
  EXPECT_TRUE(world->summary().robots[slot_of(2, params.chasers)].said_bye);
  EXPECT_LT(net.now() - first_last, static_cast<bus::Nanos>(run.ready_timeout_ms) * bus::kMillis)
      << "the bye came on a resent result, not after the timeout";
  const auto lasts = std::count_if(robot(2).results.begin(), robot(2).results.end(),
                                   [](const bus::RoundResult& r) { return r.last; });
  EXPECT_GE(lasts, 2);
  const auto to_chaser_1 = std::count_if(robot(1).results.begin(), robot(1).results.end(),
                                         [](const bus::RoundResult& r) { return r.last; });
  EXPECT_GE(to_chaser_1, 1) << "robots that said bye may see it again and ignore it";
}

TEST_F(WorldNodeTest, ASecondParticipantSayingReadyAsALiveRobotIsNotTrusted) {
  build();
  bus::LocalBus& rogue = net.attach(1);
  robot(1).script = [&](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 0) {
      bus::RobotStatus ready;
      ready.experiment_id = kExperiment;
      ready.robot_id = 1;
      ready.kind = bus::StatusKind::kReady;
      rogue.publish(ready);
    }
    r.answer(o);
  };
  std::vector<bus::Control> told;
  rogue.subscribe(bus::Handler<bus::Control>([&](const bus::Control& c) {
    if (c.command == bus::Command::kLeave) told.push_back(c);
  }));
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(tap->counters().rejected(Reject::kWrongWriter), 1u);
  EXPECT_EQ(world->summary().deadline_expiries, 0u) << "chaser 1's own actions were refused after the rogue's ready";
  // Chaser 1 acted after the second ready: that process is told to leave, once, and chaser 1 kept.
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0].robot, 1);
  EXPECT_EQ(told[0].sender, bus::kWorldId);
  EXPECT_TRUE(bus::told_to_leave(told[0], 1, rogue.own_origin()));
  EXPECT_FALSE(bus::told_to_leave(told[0], 1, robot(1).bus().own_origin())) << "the first stays";
  EXPECT_FALSE(bus::told_to_leave(told[0], 2, robot(2).bus().own_origin())) << "another robot stays";
  EXPECT_EQ(world->summary().robots[1].duplicates_sent_away, 1u);
  EXPECT_EQ(world->summary().robots[2].duplicates_sent_away, 0u);
}

TEST_F(WorldNodeTest, ALeaveFromAnyoneButTheWorldIsRefused) {
  build();
  bus::LocalBus& tool = net.attach(bus::kFirstToolId);
  robot(1).script = [&](ScriptedRobot& r, const bus::Observation& o) {
    if (o.round == 1 && o.cycle == 0) {
      bus::Control leave;
      leave.experiment_id = kExperiment;
      leave.sender = bus::kFirstToolId;
      leave.sequence = 1;
      leave.command = bus::Command::kLeave;
      leave.robot = 2;
      leave.keep = tool.own_origin().bytes;
      tool.publish(leave);
    }
    r.answer(o);
  };
  start();
  ASSERT_TRUE(run_to_end());
  EXPECT_EQ(world->summary().controls_ignored, 1u);
  EXPECT_EQ(tap->counters().rejected(Reject::kOutOfRange), 1u);
}

}  // namespace
}  // namespace pursuit::world
