#include "agents/chaser_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "agents/q_table_file.hpp"
#include "tests/support/agents_chaser_scenario.hpp"

namespace pursuit::agents {
namespace {

namespace fs = std::filesystem;
using testing::ChaserScenario;
using testing::kExperiment;

constexpr uint64_t kSeed = 77;

// Chaser 1 of a team of three, with a scripted world and teammates around it.
class ChaserNodeTest : public ::testing::Test {
 protected:
  void SetUp() override { params_.cooperation.peer_deadline_ms = 200; }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  std::string temp_dir() {
    std::random_device rd;
    dir_ = (fs::temp_directory_path() /
            ("pursuit-chaser-" + std::to_string(::getpid()) + "-" + std::to_string(rd())))
               .string();
    fs::create_directories(dir_);
    return dir_;
  }

  // Starts the node and lets it hand-shake; true once it said ready.
  bool start(ChaserNode& node) {
    node.start();
    s_.settle(100 * bus::kMillis);
    return node.ready();
  }

  // A control as the world sends it (`experiment` 0 used to mean "any experiment").
  static bus::Control world_control(bus::Command command, uint64_t experiment = kExperiment) {
    bus::Control c;
    c.experiment_id = experiment;
    c.sender = bus::kWorldId;
    c.command = command;
    return c;
  }

  // Sends `obs` and the teammates' reports of its cycle; true once the chaser answered it, with its
  // `answers`-th action in all.
  bool play(const bus::Observation& obs, std::size_t answers) {
    s_.send(obs);
    s_.send_reports(obs.round, obs.cycle);
    return s_.run_until_actions(answers);
  }
  // Sends the final observation of round `round` (cycle `cycle`, round_over; `evaluation` as the
  // round's); true once the chaser answered it, with its `answers`-th action in all.
  bool end_round(uint32_t round, uint32_t cycle, std::size_t answers, bool evaluation = false) {
    bus::Observation over = ChaserScenario::observation(round, cycle);
    over.evaluation = evaluation;
    over.round_over = true;
    s_.send(over);
    return s_.run_until_actions(answers);
  }

  ChaserNode make(const std::string& dir = "", bool fresh = false) {
    return ChaserNode(s_.chaser_bus(), 1, params_, 3, kExperiment, kSeed, QTableStore(dir, fresh));
  }

  ChaserParams params_;
  ChaserScenario s_;
  std::string dir_;
};

TEST_F(ChaserNodeTest, SaysReadyOnceTeammatesAndWorldRead) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  ASSERT_EQ(s_.statuses.size(), 1u);
  EXPECT_EQ(s_.statuses[0].kind, bus::StatusKind::kReady);
  EXPECT_EQ(s_.statuses[0].robot_id, 1);
  EXPECT_EQ(s_.statuses[0].experiment_id, kExperiment);
  EXPECT_EQ(node.table().states(), Discretizer(StateLayout::from(params_)).state_count());
  EXPECT_EQ(node.table().actions(), 9u);
}

TEST(ChaserNodeReadyTest, WaitsForTeammatesToRead) {
  ChaserScenario s(4);  // teammates 2..4 read its reports; 5 never joins
  ChaserParams p;
  ChaserNode node(s.chaser_bus(), 1, p, 5, kExperiment, kSeed, QTableStore("", false));
  node.start();
  s.settle(100 * bus::kMillis);
  EXPECT_FALSE(node.ready());  // team of five, three readers of its reports
  EXPECT_TRUE(s.statuses.empty());
}

TEST_F(ChaserNodeTest, BarrierProceedsAtOnceWithEveryReport) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  const bus::Nanos t0 = s_.network().now();
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_EQ(s_.network().now(), t0);  // no deadline waited for
  EXPECT_EQ(node.deadline_expiries(), 0u);
  EXPECT_EQ(s_.actions[0].round, 1u);
  EXPECT_EQ(s_.actions[0].cycle, 0u);
  EXPECT_EQ(s_.actions[0].robot_id, 1);
  EXPECT_EQ(s_.actions[0].experiment_id, kExperiment);
  // Its own report went out first, with what it saw.
  ASSERT_EQ(s_.reports.size(), 2u);  // one per teammate endpoint
  EXPECT_TRUE(s_.reports[0].escapee_seen);
  EXPECT_DOUBLE_EQ(s_.reports[0].escapee_distance, 100.0);
  EXPECT_DOUBLE_EQ(s_.reports[0].pose.x, 300.0);
}

TEST_F(ChaserNodeTest, ReportsBeforeItsOwnObservationAreBuffered) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  const bus::Nanos t0 = s_.network().now();
  s_.send_reports(1, 0);
  s_.settle();
  s_.send(ChaserScenario::observation(1, 0));
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_EQ(s_.network().now(), t0);
  EXPECT_EQ(node.barrier_waits(), 0u);
}

TEST_F(ChaserNodeTest, BarrierProceedsAtOnceOnAnInjectedDrop) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  bus::FaultParams faults;
  bus::LinkFault link;
  link.topic = bus::Topic::kReport;
  link.sender = 3;
  link.receiver = 1;
  link.rule.loss = 1.0;
  faults.links.push_back(link);
  s_.chaser_bus().set_faults(faults);
  const bus::Nanos t0 = s_.network().now();
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_EQ(s_.network().now(), t0);
  EXPECT_EQ(node.deadline_expiries(), 0u);
  EXPECT_EQ(s_.chaser_bus().counters().deadline_expiries(), 0u);
  const auto links = s_.chaser_bus().counters().links();
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].sender, 3);
  EXPECT_EQ(links[0].dropped, 1u);
}

TEST_F(ChaserNodeTest, BarrierDoesNotWaitForATeammateWhoseObservationWasDropped) {
  ChaserNode node = make();
  bus::FaultParams faults;
  bus::LinkFault link;
  link.topic = bus::Topic::kObservation;
  link.sender = bus::kWorldId;
  link.receiver = 3;  // teammate 3 never sees its observation, so it never reports
  link.rule.loss = 1.0;
  faults.links.push_back(link);
  node.set_faults(faults);
  ASSERT_TRUE(start(node));
  const bus::Nanos t0 = s_.network().now();
  s_.send(ChaserScenario::observation(1, 0));
  s_.send(ChaserScenario::report(2, 1, 0));
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_EQ(s_.network().now(), t0);
  EXPECT_EQ(node.deadline_expiries(), 0u);
}

TEST_F(ChaserNodeTest, WaitsForTheDeadlineOnARealMissingReport) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  const bus::Nanos t0 = s_.network().now();
  s_.send(ChaserScenario::observation(1, 0));
  s_.send(ChaserScenario::report(2, 1, 0));  // teammate 3 stays silent
  s_.settle();
  EXPECT_TRUE(s_.actions.empty());  // still at the barrier
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_EQ(s_.network().now() - t0, 200 * bus::kMillis);
  EXPECT_EQ(node.deadline_expiries(), 1u);
  EXPECT_EQ(s_.chaser_bus().counters().deadline_expiries(), 1u);
  // The late report, when it comes, is stale.
  s_.send(ChaserScenario::observation(1, 1));
  s_.send(ChaserScenario::report(3, 1, 0));
  s_.send_reports(1, 1);
  ASSERT_TRUE(s_.run_until_actions(2));
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kStaleCycle), 1u);
  EXPECT_EQ(node.deadline_expiries(), 1u);
}

TEST_F(ChaserNodeTest, StaleDuplicateAndForeignObservationsAreRejectedAndCounted) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  s_.send(ChaserScenario::observation(1, 1));
  s_.send_reports(1, 1);
  ASSERT_TRUE(s_.run_until_actions(2));

  bus::Observation foreign = ChaserScenario::observation(1, 2);
  foreign.experiment_id = kExperiment + 1;
  s_.send(foreign);
  s_.send(ChaserScenario::observation(1, 1));  // duplicate
  s_.send(ChaserScenario::observation(1, 0));  // stale cycle
  bus::Observation broken = ChaserScenario::observation(1, 3);
  broken.pose.x = std::nan("");
  s_.send(broken);
  bus::Observation too_many = ChaserScenario::observation(1, 3);
  too_many.percept_count = 200;
  s_.send(too_many);
  s_.settle(1000 * bus::kMillis);
  EXPECT_EQ(s_.actions.size(), 2u);
  const bus::Counters& c = s_.chaser_bus().counters();
  EXPECT_EQ(c.rejected(bus::Reject::kWrongExperiment), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kDuplicate), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kStaleCycle), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kNotFinite), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kOutOfRange), 1u);
  EXPECT_EQ(node.deadline_expiries(), 0u);  // rejected samples open no barrier
}

TEST_F(ChaserNodeTest, ForeignAndDuplicateReportsAreRejectedAndCounted) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  bus::TeamReport foreign = ChaserScenario::report(2, 1, 0);
  foreign.experiment_id = 1;
  s_.send(foreign);
  bus::TeamReport wrong = ChaserScenario::report(2, 1, 0);
  wrong.pose.heading = INFINITY;
  s_.send(wrong);
  s_.send_reports(1, 0);
  s_.send(ChaserScenario::report(2, 1, 0));  // duplicate
  ASSERT_TRUE(s_.run_until_actions(1));
  s_.settle();
  EXPECT_EQ(node.deadline_expiries(), 0u);
  const bus::Counters& c = s_.chaser_bus().counters();
  EXPECT_EQ(c.rejected(bus::Reject::kWrongExperiment), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kNotFinite), 1u);
  EXPECT_EQ(c.rejected(bus::Reject::kDuplicate), 1u);
}

TEST_F(ChaserNodeTest, RoundOverGetsATerminalUpdateAndAStop) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  for (uint32_t t = 0; t < 3; ++t) {
    s_.send(ChaserScenario::observation(1, t, 100.0 - 10.0 * t));
    s_.send_reports(1, t);
    ASSERT_TRUE(s_.run_until_actions(t + 1));
  }
  EXPECT_NEAR(node.last_reward().closer, 0.1, 1e-12);  // 10 units closer
  bus::Observation over = ChaserScenario::observation(1, 3, 20.0);
  over.round_over = true;
  over.captured = true;
  over.captor = 1;
  s_.send(over);
  ASSERT_TRUE(s_.run_until_actions(4));
  EXPECT_EQ(s_.actions[3].move, bus::Move::kStop);
  EXPECT_EQ(s_.actions[3].cycle, 3u);
  EXPECT_DOUBLE_EQ(node.last_reward().seize, 3.0);
  EXPECT_EQ(node.rounds_done(), 1u);
  EXPECT_EQ(node.table().rounds_trained(), 1u);
  // The round's result after its final observation changes nothing more.
  bus::RoundResult result;
  result.experiment_id = kExperiment;
  result.round = 1;
  result.captured = true;
  result.captor = 1;
  s_.world().publish(result);
  s_.settle();
  EXPECT_EQ(node.rounds_done(), 1u);
  EXPECT_EQ(node.table().rounds_trained(), 1u);
  // Nothing of round 1 is taken any more.
  s_.send(ChaserScenario::observation(1, 4));
  s_.settle();
  EXPECT_EQ(s_.actions.size(), 4u);
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kStaleRound), 1u);
}

TEST_F(ChaserNodeTest, RoundResultEndsARoundWhoseFinalObservationWasLost) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  bus::RoundResult result;
  result.experiment_id = kExperiment;
  result.round = 1;
  result.captured = true;
  result.captor = 2;
  s_.world().publish(result);
  s_.settle();
  EXPECT_EQ(node.rounds_done(), 1u);
  EXPECT_EQ(node.table().rounds_trained(), 1u);
  // Round 2 goes on normally.
  s_.send(ChaserScenario::observation(2, 0));
  s_.send_reports(2, 0);
  ASSERT_TRUE(s_.run_until_actions(2));
  EXPECT_EQ(s_.actions[1].round, 2u);
}

TEST_F(ChaserNodeTest, EvaluationRoundsLeaveTheTableAlone) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  const std::vector<double> before = node.table().values();
  for (uint32_t t = 0; t < 6; ++t) {
    bus::Observation o = ChaserScenario::observation(1, t, 100.0 - 5.0 * t);
    o.evaluation = true;
    s_.send(o);
    s_.send_reports(1, t);
    ASSERT_TRUE(s_.run_until_actions(t + 1));
  }
  bus::Observation over = ChaserScenario::observation(1, 6);
  over.evaluation = true;
  over.round_over = true;
  s_.send(over);
  ASSERT_TRUE(s_.run_until_actions(7));
  EXPECT_EQ(node.table().values(), before);
  EXPECT_EQ(node.table().rounds_trained(), 0u);
}

TEST_F(ChaserNodeTest, ALostTeammateIsNotWaitedForAndIsAgainOnceBack) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  const bus::Nanos t0 = s_.network().now();
  s_.send(ChaserScenario::observation(1, 0));
  s_.send(ChaserScenario::report(2, 1, 0));  // teammate 3 died: its report never comes
  s_.settle();
  EXPECT_TRUE(s_.actions.empty());
  s_.network().set_writer_alive(bus::Topic::kReport, 3, false);
  s_.settle();
  ASSERT_EQ(s_.actions.size(), 1u) << "the barrier goes on at the loss, not at the deadline";
  EXPECT_LT(s_.network().now() - t0, 200 * bus::kMillis);
  EXPECT_EQ(node.deadline_expiries(), 0u);
  // Back: its reports are waited for again.
  s_.network().set_writer_alive(bus::Topic::kReport, 3, true);
  s_.send(ChaserScenario::observation(1, 1));
  s_.send(ChaserScenario::report(2, 1, 1));
  s_.settle();
  EXPECT_EQ(s_.actions.size(), 1u) << "a teammate that is back is waited for";
  ASSERT_TRUE(s_.run_until_actions(2));
  EXPECT_EQ(node.deadline_expiries(), 1u);
}

TEST_F(ChaserNodeTest, ALostWorldEndsTheNodeWithItsTableSaved) {
  const std::string dir = temp_dir();
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  EXPECT_FALSE(fs::exists(qtable_path(dir, 1)));
  s_.network().set_writer_alive(bus::Topic::kObservation, 1, false);
  EXPECT_TRUE(node.finished());
  EXPECT_TRUE(node.world_lost());
  EXPECT_NE(node.error().find("the world was lost"), std::string::npos) << node.error();
  EXPECT_NE(node.error().find("Q-table saved"), std::string::npos) << node.error();
  EXPECT_TRUE(fs::exists(qtable_path(dir, 1)));
  EXPECT_FALSE(fs::exists(qtable_temp_path(qtable_path(dir, 1))));
}

TEST_F(ChaserNodeTest, AStaleTempFileOfACrashedSaveIsRemovedAtStart) {
  const std::string dir = temp_dir();
  const std::string temp = qtable_temp_path(qtable_path(dir, 1));
  std::ofstream(temp) << "half a table";
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  EXPECT_FALSE(fs::exists(temp));
}

// A save that fails is said as failed: ctl and the page took any kSaved as a save done, and the
// chaser published kSaved after every attempt.
TEST_F(ChaserNodeTest, AFailedSaveIsSaidAsFailed) {
  const std::string dir = temp_dir();
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  fs::remove_all(dir);
  std::ofstream(dir) << "a file where the folder was";  // every save now fails
  s_.world().publish(world_control(bus::Command::kSave));
  s_.settle();
  fs::remove(dir);
  ASSERT_EQ(s_.statuses.size(), 3u);
  EXPECT_EQ(s_.statuses[1].kind, bus::StatusKind::kSaving);
  EXPECT_EQ(s_.statuses[2].kind, bus::StatusKind::kSaveFailed);
  EXPECT_NE(node.error().find(dir), std::string::npos) << node.error();
}

// A second process started as chaser 1 is told by the world to leave, naming the process it keeps:
// the chaser that is not that one ends with an error and saves nothing; the kept one, and other
// robots, play on.
TEST_F(ChaserNodeTest, ALeaveKeepingAnotherProcessEndsItWithoutSaving) {
  const std::string dir = temp_dir();
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  bus::Control leave = world_control(bus::Command::kLeave);
  leave.robot = 1;
  leave.keep = s_.chaser_bus().own_origin().bytes;  // keeps this very process
  s_.world().publish(leave);
  leave.robot = 2;
  leave.keep = s_.world().own_origin().bytes;  // another robot's second process
  s_.world().publish(leave);
  s_.settle();
  EXPECT_FALSE(node.finished());
  EXPECT_EQ(node.error(), "");
  leave.robot = 1;  // chaser 1, keeping another process
  s_.world().publish(leave);
  s_.settle();
  EXPECT_TRUE(node.finished());
  EXPECT_EQ(node.error(), "chaser 1: the world has another process as chaser 1 (the first to say ready) and told this "
                          "one to leave: give each robot process its own --id");
  EXPECT_FALSE(fs::exists(qtable_path(dir, 1))) << "a table of a run that went on without it is not saved";
  ASSERT_EQ(s_.statuses.size(), 1u) << "no saving, no bye: the world does not hear it as chaser 1";
}

TEST_F(ChaserNodeTest, ALeaveThatKeepsNoOneIsRefused) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  bus::Control leave = world_control(bus::Command::kLeave);
  leave.robot = 1;  // keep all zero: no process to keep
  s_.world().publish(leave);
  s_.settle();
  EXPECT_FALSE(node.finished());
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kOutOfRange), 1u);
}

TEST_F(ChaserNodeTest, SavesOnTheWorldsSaveAndSaysByeAfterTheLastRound) {
  const std::string dir = temp_dir();
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  bus::Control save;
  save.experiment_id = kExperiment;
  save.sender = 1000;  // a ctl tool: robots listen to the world only
  save.command = bus::Command::kSave;
  s_.world().publish(save);
  s_.settle();
  EXPECT_FALSE(fs::exists(qtable_path(dir, 1)));
  save.sender = bus::kWorldId;
  s_.world().publish(save);
  s_.settle();
  ASSERT_EQ(s_.statuses.size(), 3u);
  EXPECT_EQ(s_.statuses[1].kind, bus::StatusKind::kSaving);
  EXPECT_EQ(s_.statuses[2].kind, bus::StatusKind::kSaved);
  EXPECT_TRUE(fs::exists(qtable_path(dir, 1)));

  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  bus::RoundResult last;
  last.experiment_id = kExperiment;
  last.round = 1;
  last.last = true;
  s_.world().publish(last);
  s_.settle();
  EXPECT_TRUE(node.finished());
  EXPECT_EQ(node.error(), "");
  ASSERT_GE(s_.statuses.size(), 6u);
  EXPECT_EQ(s_.statuses.back().kind, bus::StatusKind::kBye);
  EXPECT_EQ(s_.statuses.back().rounds_trained, 1u);
  QTable loaded;
  const QTableShape shape{node.signature(), node.table().actions(), node.table().states()};
  ASSERT_EQ(load_qtable(qtable_path(dir, 1), shape, &loaded), "");
  EXPECT_EQ(loaded.rounds_trained(), 1u);
  EXPECT_EQ(loaded.values(), node.table().values());
}

TEST_F(ChaserNodeTest, SavesEveryKRounds) {
  const std::string dir = temp_dir();
  params_.save_every = 2;
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  for (uint32_t r = 1; r <= 2; ++r) {
    ASSERT_TRUE(play(ChaserScenario::observation(r, 0), 2 * r - 1));
    ASSERT_TRUE(end_round(r, 1, 2 * r));
    EXPECT_EQ(fs::exists(qtable_path(dir, 1)), r == 2) << r;
  }
}

// A checkpoint's evaluation begins with its table on disk: a chaser restarted during the evaluation
// used to load its last periodic save (none here: save_every 0) and play the checkpoint's
// evaluation rounds untrained.
TEST_F(ChaserNodeTest, AnEvaluationBeginsWithTheTableItEvaluatesSaved) {
  const std::string dir = temp_dir();
  params_.save_every = 0;
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  ASSERT_TRUE(play(ChaserScenario::observation(1, 0), 1));
  ASSERT_TRUE(end_round(1, 1, 2));
  EXPECT_FALSE(fs::exists(qtable_path(dir, 1))) << "save_every 0: no save in training";
  for (uint32_t r = 2; r <= 3; ++r) {  // two evaluation rounds: one save, before the first
    bus::Observation eval = ChaserScenario::observation(r, 0);
    eval.evaluation = true;
    ASSERT_TRUE(play(eval, 2 * r - 1));
    ASSERT_TRUE(end_round(r, 1, 2 * r, true));
    ASSERT_TRUE(fs::exists(qtable_path(dir, 1))) << r;
  }
  QTable loaded;
  const QTableShape shape{node.signature(), node.table().actions(), node.table().states()};
  ASSERT_EQ(load_qtable(qtable_path(dir, 1), shape, &loaded), "");
  EXPECT_EQ(loaded.rounds_trained(), 1u);
  EXPECT_EQ(loaded.values(), node.table().values());
  const auto saves = std::count_if(s_.statuses.begin(), s_.statuses.end(),
                                   [](const bus::RobotStatus& st) { return st.kind == bus::StatusKind::kSaved; });
  EXPECT_EQ(saves, 1) << "saved once, at the first evaluation round";
}

TEST_F(ChaserNodeTest, ByeCarriesTheCounters) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  bus::Observation foreign = ChaserScenario::observation(1, 0);
  foreign.experiment_id = 3;
  s_.send(foreign);
  s_.world().publish(world_control(bus::Command::kStop));
  s_.settle();
  ASSERT_TRUE(node.finished());
  const bus::RobotStatus& bye = s_.statuses.back();
  EXPECT_EQ(bye.kind, bus::StatusKind::kBye);
  ASSERT_EQ(bye.link_count, 1u);
  EXPECT_EQ(bye.links[0].topic, bus::Topic::kObservation);
  EXPECT_EQ(bye.links[0].rejected, 1u);
}

TEST_F(ChaserNodeTest, ABadTableFileEndsTheNodeWithAnError) {
  const std::string dir = temp_dir();
  { std::ofstream(qtable_path(dir, 1)) << "not a table"; }
  ChaserNode node = make(dir);
  node.start();
  s_.settle(100 * bus::kMillis);
  EXPECT_TRUE(node.finished());
  EXPECT_FALSE(node.ready());
  EXPECT_NE(node.error().find("chaser-1.qtable"), std::string::npos) << node.error();
  EXPECT_TRUE(s_.statuses.empty());
}

TEST_F(ChaserNodeTest, FreshStartBacksUpTheOldTable) {
  const std::string dir = temp_dir();
  { std::ofstream(qtable_path(dir, 1)) << "old"; }
  ChaserNode node = make(dir, true);
  ASSERT_TRUE(start(node));
  EXPECT_TRUE(fs::exists(qtable_path(dir, 1) + ".bak-1"));
}

TEST_F(ChaserNodeTest, BadArgumentsAreAnErrorNotACrash) {
  ChaserNode wrong_id(s_.chaser_bus(), 5, params_, 3, kExperiment, kSeed, QTableStore("", false));
  EXPECT_TRUE(wrong_id.finished());
  EXPECT_NE(wrong_id.error().find("chaser id 5"), std::string::npos) << wrong_id.error();
  ChaserParams bad = params_;
  bad.exploration = "random";
  ChaserNode bad_params(s_.chaser_bus(), 1, bad, 3, kExperiment, kSeed, QTableStore("", false));
  EXPECT_NE(bad_params.error().find("chaser.exploration"), std::string::npos);
}

TEST_F(ChaserNodeTest, HuntingRunsItsCyclesWithoutNewDecisions) {
  // A table that prefers hunting everywhere, and a near-greedy softmax.
  const std::string dir = temp_dir();
  const Discretizer grid(StateLayout::from(params_));
  QTable table(grid.state_count(), 9);
  for (uint32_t s = 0; s < table.states(); ++s) table.at(s, kHunting) = 10.0;
  ASSERT_EQ(save_qtable(qtable_path(dir, 1), table, grid.signature(9), kSeed), "");
  params_.temperature_start = params_.temperature_end = 1e-6;
  ChaserNode node = make(dir);
  ASSERT_TRUE(start(node));
  for (uint32_t t = 0; t < 10; ++t) {
    s_.send(ChaserScenario::observation(1, t, 150.0));
    s_.send_reports(1, t);
    ASSERT_TRUE(s_.run_until_actions(t + 1));
    EXPECT_EQ(s_.actions[t].move, bus::Move::kForward) << t;  // straight at the escapee ahead
  }
  EXPECT_EQ(node.decisions(), 2u);  // cycles 0 and 5
  EXPECT_EQ(node.last_action(), kHunting);
  // The first hunt's SMDP update moved Q(s, hunting) off 10 (five discounted rewards, gamma^5).
  EXPECT_NE(node.table().at(node.last_state(), kHunting), 10.0);
}

TEST_F(ChaserNodeTest, SameSeedSameActions) {
  auto run = [](uint64_t seed) {
    ChaserScenario s;
    ChaserParams p;
    ChaserNode node(s.chaser_bus(), 1, p, 3, kExperiment, seed, QTableStore("", false));
    node.start();
    s.settle(100 * bus::kMillis);
    for (uint32_t t = 0; t < 40; ++t) {
      s.send(ChaserScenario::observation(1, t, t % 7 == 0 ? 0.0 : 80.0 + t));
      s.send_reports(1, t);
      s.run_until_actions(t + 1);
    }
    std::vector<int> moves;
    for (const bus::Action& a : s.actions) moves.push_back(static_cast<int>(a.move));
    return moves;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}


// ---- samples of a rogue participant (issue 11) ----

TEST_F(ChaserNodeTest, ARoundResultOrControlNotFromItsWorldIsRejected) {
  ChaserNode node = make();
  node.set_world(s_.world().writer(bus::Topic::kExperiment));
  ASSERT_TRUE(start(node));
  bus::LocalBus& rogue = s_.network().attach(bus::kWorldId);  // claims to be the world
  bus::RoundResult last;
  last.experiment_id = kExperiment;
  last.round = 1;
  last.last = true;
  rogue.publish(last);
  rogue.publish(world_control(bus::Command::kStop));
  s_.settle();
  EXPECT_FALSE(node.finished()) << "a forged result or stop made the chaser say bye";
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kWrongWriter), 2u);
  // The real world's are obeyed.
  s_.world().publish(world_control(bus::Command::kStop));
  s_.settle();
  EXPECT_TRUE(node.finished());
}

TEST_F(ChaserNodeTest, AControlWithExperimentIdZeroIsRejected) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.world().publish(world_control(bus::Command::kStop, 0));  // 0 used to mean "any experiment"
  s_.settle();
  EXPECT_FALSE(node.finished());
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kWrongExperiment), 1u);
}

TEST_F(ChaserNodeTest, AnObservationNotFromItsWorldIsRejected) {
  ChaserNode node = make();
  node.set_world(s_.world().writer(bus::Topic::kExperiment));
  ASSERT_TRUE(start(node));
  bus::LocalBus& rogue = s_.network().attach(bus::kWorldId);
  rogue.publish(ChaserScenario::observation(1, 0));
  s_.settle();
  EXPECT_TRUE(s_.actions.empty());
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kWrongWriter), 1u);
}

TEST_F(ChaserNodeTest, AnObservationForAFarRoundIsRejectedNotAdopted) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  s_.send(ChaserScenario::observation(4'000'000'000u, 0));
  s_.settle();
  EXPECT_EQ(s_.actions.size(), 1u);
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kFarFuture), 1u);
  // The real next cycle is still taken.
  s_.send(ChaserScenario::observation(1, 1));
  s_.send_reports(1, 1);
  ASSERT_TRUE(s_.run_until_actions(2));
  EXPECT_EQ(s_.actions[1].cycle, 1u);
}

TEST_F(ChaserNodeTest, AReportForAFarCycleDoesNotPushOutTheRealOnes) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send_reports(1, 0);
  ASSERT_TRUE(s_.run_until_actions(1));
  s_.send(ChaserScenario::report(2, 1, 4'000'000'000u));
  s_.settle();
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kFarFuture), 1u);
  const bus::Nanos t0 = s_.network().now();
  s_.send_reports(1, 1);
  s_.send(ChaserScenario::observation(1, 1));
  ASSERT_TRUE(s_.run_until_actions(2));
  EXPECT_EQ(s_.network().now(), t0) << "the real report was lost behind the far one";
  EXPECT_EQ(node.deadline_expiries(), 0u);
}

// A chaser that lost its own observations (injected loss) sees honest teammates' reports many
// cycles, or a round, ahead of it: dropped as timing, not counted against the run's honesty. A
// round beyond what the world can be in is no honest teammate's.
TEST_F(ChaserNodeTest, AReportAheadOfAChaserThatLostItsObservationsIsTimingNotHostile) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  ASSERT_TRUE(play(ChaserScenario::observation(1, 0), 1));
  s_.send(ChaserScenario::report(2, 1, 40));  // cycles 1..39 of this chaser were lost
  s_.send(ChaserScenario::report(3, 2, 30));  // and the round's end
  s_.settle();
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kFutureCycle), 2u);
  EXPECT_EQ(s_.chaser_bus().counters().hostile_total(), 0u);
  s_.send(ChaserScenario::report(2, 4, 0));  // three rounds on
  s_.settle();
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kFarFuture), 1u);
  EXPECT_EQ(s_.chaser_bus().counters().hostile_total(), 1u);
}

TEST_F(ChaserNodeTest, AReportWithAPoseOutsideTheArenaIsRejected) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0));
  s_.send(ChaserScenario::report(2, 1, 0, 5e10, 5e10));  // finite, and far outside the 600 x 600 arena
  s_.send(ChaserScenario::report(3, 1, 0));
  s_.settle();
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kOutOfRange), 1u);
  s_.settle(1000 * bus::kMillis);  // chaser 2's report never came: the deadline
  ASSERT_EQ(s_.actions.size(), 1u);
  for (uint32_t c = 1; c < 4; ++c) {
    s_.send(ChaserScenario::observation(1, c));
    s_.send_reports(1, c);
    ASSERT_TRUE(s_.run_until_actions(1 + c));
  }
  EXPECT_LT(node.forecast_errors().max, 1000.0) << "the lie reached the teammate forecast";
}

TEST_F(ChaserNodeTest, AnObservationOutsideTheArenaIsRejected) {
  ChaserNode node = make();
  ASSERT_TRUE(start(node));
  s_.send(ChaserScenario::observation(1, 0, 100.0, 1e9, 300.0));
  s_.settle();
  EXPECT_TRUE(s_.actions.empty());
  EXPECT_EQ(s_.chaser_bus().counters().rejected(bus::Reject::kOutOfRange), 1u);
}

}  // namespace
}  // namespace pursuit::agents
