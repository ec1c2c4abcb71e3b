#include "agents/escapee_node.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "bus/local_bus.hpp"
#include "tests/support/coop_scenarios.hpp"

namespace pursuit::agents {
namespace {

constexpr uint64_t kExperiment = 0xC00Bu;
constexpr uint64_t kSeed = 1234;

// A stand-in for the world: reads the escapee's actions and status, publishes what the world would.
class EscapeeNodeTest : public ::testing::Test {
 protected:
  EscapeeNodeTest()
      : world_(network_.attach(bus::kWorldId)),
        escapee_bus_(network_.attach(bus::kEscapeeId)),
        tool_(network_.attach(bus::kFirstToolId)) {
    params_.back_jitter = 0.0;
  }

  void listen() {
    world_.subscribe(bus::kEscapeeId,
                     bus::Handler<bus::Action>([this](const bus::Action& a) { actions_.push_back(a); }));
    world_.subscribe(
        bus::Handler<bus::RobotStatus>([this](const bus::RobotStatus& s) { statuses_.push_back(s); }));
  }

  // Runs the network until `done` or 10 s of virtual time, whichever comes first.
  bool run_until(const std::function<bool()>& done) {
    const bus::Nanos limit = network_.now() + 10'000 * bus::kMillis;
    network_.run([&] { return done() || network_.now() > limit; });
    return done();
  }

  // Starts a node and completes its hand-shake.
  void start(EscapeeNode& node) {
    listen();
    node.start();
    ASSERT_TRUE(run_until([&] { return node.ready() && !statuses_.empty(); }));
    ASSERT_EQ(statuses_.back().kind, bus::StatusKind::kReady);
    statuses_.clear();
  }

  bus::Observation observation(uint32_t round, uint32_t cycle,
                               bus::EscapeeStrategy strategy = bus::EscapeeStrategy::kBack) const {
    bus::Observation obs = coop_test::escapee_observation(
        {0.0, 0.0, 0.3}, {{20.0, 10.0, 0.0}, {-60.0, 5.0, 0.0}}, {}, round, cycle, kExperiment);
    obs.escapee_strategy = static_cast<uint8_t>(strategy);
    obs.training_round = round;  // a training round, as the world numbers them
    return obs;
  }

  // Publishes `obs` and returns how many actions it produced (0 or 1).
  std::size_t send(const bus::Observation& obs) {
    const std::size_t before = actions_.size();
    world_.publish(obs);
    run_until([&] { return actions_.size() > before; });
    return actions_.size() - before;
  }

  bus::LocalNetwork network_;
  bus::LocalBus& world_;
  bus::LocalBus& escapee_bus_;
  bus::LocalBus& tool_;
  EscapeeParams params_;
  std::vector<bus::Action> actions_;
  std::vector<bus::RobotStatus> statuses_;
};

TEST_F(EscapeeNodeTest, SaysReadyOnlyOnceTheWorldListens) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  ASSERT_EQ(node.error(), "");
  world_.subscribe(
      bus::Handler<bus::RobotStatus>([this](const bus::RobotStatus& s) { statuses_.push_back(s); }));
  node.start();
  network_.run_for(500 * bus::kMillis);  // the world reads status but not yet our actions
  EXPECT_FALSE(node.ready());
  EXPECT_TRUE(statuses_.empty());
  world_.subscribe(bus::kEscapeeId,
                   bus::Handler<bus::Action>([this](const bus::Action& a) { actions_.push_back(a); }));
  ASSERT_TRUE(run_until([&] { return !statuses_.empty(); }));
  EXPECT_TRUE(node.ready());
  EXPECT_EQ(statuses_[0].kind, bus::StatusKind::kReady);
  EXPECT_EQ(statuses_[0].robot_id, bus::kEscapeeId);
  EXPECT_EQ(statuses_[0].experiment_id, kExperiment);
  network_.run_for(500 * bus::kMillis);
  EXPECT_EQ(statuses_.size(), 1u);  // once
}

TEST_F(EscapeeNodeTest, AnswersEveryObservationForItsCycle) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  BackAI oracle(params_, kSeed);
  oracle.reset_round(bus::stream_round(observation(1, 0)));
  for (uint32_t c = 0; c < 5; ++c) {
    ASSERT_EQ(send(observation(1, c)), 1u) << "cycle " << c;
    const bus::Action& a = actions_.back();
    EXPECT_EQ(a.experiment_id, kExperiment);
    EXPECT_EQ(a.robot_id, bus::kEscapeeId);
    EXPECT_EQ(a.round, 1u);
    EXPECT_EQ(a.cycle, c);
    const bus::Action expected = oracle.decide(observation(1, c));
    EXPECT_EQ(a.move, expected.move);
    EXPECT_EQ(a.turn, expected.turn);
  }
  // It fled the seen chaser ahead-left (20, 10), not the unseen one behind.
  EXPECT_EQ(actions_.back().move, bus::Move::kSteer);
  EXPECT_NEAR(actions_.back().turn, bus::wrap_angle(std::atan2(10.0, 20.0) - 0.3 + bus::kPi), 1e-9);
  EXPECT_EQ(node.actions_sent(), 5u);
  // A cycle skipped (its observation lost) does not stop the next one being answered.
  EXPECT_EQ(send(observation(1, 7)), 1u);
  EXPECT_EQ(escapee_bus_.counters().rejected_total(), 0u);
}

TEST_F(EscapeeNodeTest, RejectsStaleDuplicateAndForeignObservationsAndCountsThem) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  const bus::Counters& counters = escapee_bus_.counters();
  EXPECT_EQ(send(observation(2, 3)), 1u);
  EXPECT_EQ(send(observation(2, 3)), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kDuplicate), 1u);
  EXPECT_EQ(send(observation(2, 1)), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kStaleCycle), 1u);
  EXPECT_EQ(send(observation(1, 9)), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kStaleRound), 1u);
  bus::Observation foreign = observation(2, 4);
  foreign.experiment_id = kExperiment + 1;
  EXPECT_EQ(send(foreign), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kWrongExperiment), 1u);
  bus::Observation broken = observation(2, 4);
  broken.pose.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(send(broken), 0u);
  broken = observation(2, 4);
  broken.percepts[0].distance = std::numeric_limits<double>::infinity();
  EXPECT_EQ(send(broken), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kNotFinite), 2u);
  broken = observation(2, 4);
  broken.escapee_strategy = 9;
  EXPECT_EQ(send(broken), 0u);
  broken = observation(2, 4);
  broken.percept_count = bus::kMaxPercepts + 1;
  EXPECT_EQ(send(broken), 0u);
  broken = observation(0, 4);
  EXPECT_EQ(send(broken), 0u);
  broken = observation(2, 4);
  broken.percepts[0].role = static_cast<bus::Role>(7);
  EXPECT_EQ(send(broken), 0u);
  EXPECT_EQ(counters.rejected(bus::Reject::kOutOfRange), 4u);
  // None of that disturbed the cycle: the next one is answered.
  EXPECT_EQ(send(observation(2, 4)), 1u);
  EXPECT_EQ(send(observation(3, 0)), 1u);
  EXPECT_EQ(node.actions_sent(), 3u);
  EXPECT_EQ(counters.rejected_total(), 10u);
}

TEST_F(EscapeeNodeTest, SwitchesStrategyByTheObservationField) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  ASSERT_EQ(send(observation(1, 0, bus::EscapeeStrategy::kBack)), 1u);
  EXPECT_EQ(node.strategy(), bus::EscapeeStrategy::kBack);

  RandomAI oracle(params_, kSeed);
  oracle.reset_round(bus::stream_round(observation(1, 0)));
  ASSERT_EQ(send(observation(1, 1, bus::EscapeeStrategy::kRandom)), 1u);
  EXPECT_EQ(node.strategy(), bus::EscapeeStrategy::kRandom);
  EXPECT_EQ(actions_.back().turn, oracle.decide(observation(1, 1)).turn);

  ASSERT_EQ(send(observation(1, 2, bus::EscapeeStrategy::kHuman)), 1u);
  EXPECT_EQ(actions_.back().move, bus::Move::kStop);  // no person at the keys yet
  bus::HumanInput keys;
  keys.experiment_id = kExperiment;
  keys.sequence = 1;
  keys.keys = bus::kKeyUp | bus::kKeyRight;
  tool_.publish(keys);
  bus::HumanInput foreign = keys;
  foreign.experiment_id = kExperiment + 5;
  foreign.keys = bus::kKeyDown;
  tool_.publish(foreign);
  ASSERT_EQ(send(observation(1, 3, bus::EscapeeStrategy::kHuman)), 1u);
  EXPECT_EQ(actions_.back().move, bus::Move::kSteer);
  EXPECT_DOUBLE_EQ(actions_.back().turn, -params_.human_turn);
  EXPECT_EQ(escapee_bus_.counters().rejected(bus::Reject::kWrongExperiment), 1u);

  ASSERT_EQ(send(observation(1, 4, bus::EscapeeStrategy::kBack)), 1u);
  EXPECT_EQ(node.strategy(), bus::EscapeeStrategy::kBack);
  EXPECT_EQ(actions_.back().move, bus::Move::kSteer);
}

TEST_F(EscapeeNodeTest, HumanInputGoesStaleAfterTheTimeout) {
  params_.human_timeout_cycles = 2;
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  bus::HumanInput keys;
  keys.experiment_id = 0;  // matches no experiment: rejected
  keys.sequence = 1;
  keys.keys = bus::kKeyUp;
  tool_.publish(keys);
  keys.experiment_id = kExperiment;
  keys.sequence = 2;
  keys.keys = bus::kKeyDown;
  tool_.publish(keys);
  std::vector<bus::Move> moves;
  for (uint32_t c = 0; c < 4; ++c) {
    ASSERT_EQ(send(observation(1, c, bus::EscapeeStrategy::kHuman)), 1u);
    moves.push_back(actions_.back().move);
  }
  EXPECT_EQ(moves, (std::vector<bus::Move>{bus::Move::kBackward, bus::Move::kBackward,
                                           bus::Move::kStop, bus::Move::kStop}));
  EXPECT_EQ(escapee_bus_.counters().rejected(bus::Reject::kWrongExperiment), 1u);
}

TEST_F(EscapeeNodeTest, AnswersTheFinalObservationWithStop) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  ASSERT_EQ(send(observation(1, 0)), 1u);
  ASSERT_EQ(send(observation(1, 1)), 1u);
  bus::Observation over = observation(1, 1);
  over.round_over = true;
  over.captured = true;
  over.captor = 2;
  ASSERT_EQ(send(over), 1u);
  EXPECT_EQ(actions_.back().move, bus::Move::kStop);
  EXPECT_EQ(actions_.back().cycle, 1u);
  EXPECT_EQ(node.rounds_done(), 1u);
  EXPECT_EQ(send(over), 0u);
  EXPECT_EQ(escapee_bus_.counters().rejected(bus::Reject::kDuplicate), 1u);
  EXPECT_EQ(send(observation(1, 2)), 0u);  // the round is over
  EXPECT_EQ(escapee_bus_.counters().rejected(bus::Reject::kStaleRound), 1u);
  ASSERT_EQ(send(observation(2, 0)), 1u);
  EXPECT_EQ(actions_.back().move, bus::Move::kSteer);
}

TEST_F(EscapeeNodeTest, SaysByeWithItsCountersAfterTheLastRound) {
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  start(node);
  ASSERT_EQ(send(observation(1, 0)), 1u);
  ASSERT_EQ(send(observation(1, 0)), 0u);  // one duplicate to show in the bye's counters
  bus::RoundResult result;
  result.experiment_id = kExperiment;
  result.round = 1;
  world_.publish(result);
  network_.run_for(100 * bus::kMillis);
  EXPECT_FALSE(node.finished());
  EXPECT_TRUE(statuses_.empty());

  result.round = 2;
  result.last = true;
  bus::RoundResult foreign = result;
  foreign.experiment_id = 1;
  world_.publish(foreign);  // another experiment's last round ends nothing here
  network_.run_for(100 * bus::kMillis);
  EXPECT_FALSE(node.finished());
  world_.publish(result);
  ASSERT_TRUE(run_until([&] { return !statuses_.empty(); }));
  EXPECT_TRUE(node.finished());
  const bus::RobotStatus& bye = statuses_.back();
  EXPECT_EQ(bye.kind, bus::StatusKind::kBye);
  EXPECT_EQ(bye.robot_id, bus::kEscapeeId);
  EXPECT_EQ(bye.experiment_id, kExperiment);
  ASSERT_GE(bye.link_count, 1);
  bool saw_obs_link = false;
  for (int i = 0; i < bye.link_count; ++i) {
    if (bye.links[i].topic == bus::Topic::kObservation && bye.links[i].stale == 1) saw_obs_link = true;
  }
  EXPECT_TRUE(saw_obs_link);
  world_.publish(result);  // a resend: no second bye
  network_.run_for(100 * bus::kMillis);
  EXPECT_EQ(statuses_.size(), 1u);
  EXPECT_EQ(send(observation(3, 0)), 0u);  // finished: no more answers
}

// Plays a scripted run (three rounds, strategy switches, chasers coming and going) on a fresh
// network and returns the escapee's actions.
std::vector<bus::Action> scripted_run(uint64_t seed) {
  bus::LocalNetwork network;
  bus::LocalBus& world = network.attach(bus::kWorldId);
  bus::LocalBus& escapee_bus = network.attach(bus::kEscapeeId);
  std::vector<bus::Action> actions;
  world.subscribe(bus::kEscapeeId,
                  bus::Handler<bus::Action>([&](const bus::Action& a) { actions.push_back(a); }));
  world.subscribe(bus::Handler<bus::RobotStatus>([](const bus::RobotStatus&) {}));
  EscapeeNode node(escapee_bus, EscapeeParams{}, kExperiment, seed);
  node.start();
  network.run([&] { return node.ready(); });
  for (uint32_t round = 1; round <= 3; ++round) {
    for (uint32_t cycle = 0; cycle < 40; ++cycle) {
      std::vector<bus::Pose> chasers;
      if (cycle % 7 < 4) chasers.push_back({10.0 * cycle, 30.0, 0.0});  // in view, then gone
      bus::Observation obs = coop_test::escapee_observation({0.0, 0.0, 0.1 * cycle}, chasers, {},
                                                            round, cycle, kExperiment);
      obs.escapee_strategy = static_cast<uint8_t>(cycle < 20 ? bus::EscapeeStrategy::kBack
                                                             : bus::EscapeeStrategy::kRandom);
      world.publish(obs);
      network.run([&] { return actions.size() == (round - 1) * 40 + cycle + 1; });
    }
  }
  return actions;
}

bool same_actions(const std::vector<bus::Action>& a, const std::vector<bus::Action>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].move != b[i].move || a[i].turn != b[i].turn || a[i].cycle != b[i].cycle) return false;
  }
  return true;
}

TEST(EscapeeNodeDeterminismTest, SameSeedSameActionsBitForBit) {
  const auto first = scripted_run(kSeed);
  ASSERT_EQ(first.size(), 120u);
  EXPECT_TRUE(same_actions(first, scripted_run(kSeed)));
  EXPECT_FALSE(same_actions(first, scripted_run(kSeed + 1)));
}

TEST_F(EscapeeNodeTest, RefusesABusThatIsNotTheEscapees) {
  bus::LocalBus& chaser_bus = network_.attach(2);
  EscapeeNode node(chaser_bus, params_, kExperiment, kSeed);
  EXPECT_NE(node.error(), "");
  listen();
  node.start();
  network_.run_for(200 * bus::kMillis);
  EXPECT_FALSE(node.ready());
  EXPECT_TRUE(statuses_.empty());
}

TEST_F(EscapeeNodeTest, BadParametersAreAnErrorNamingTheKey) {
  params_.strategy = "zigzag";
  EscapeeNode node(escapee_bus_, params_, kExperiment, kSeed);
  EXPECT_NE(node.error().find("escapee.strategy"), std::string::npos);
}

}  // namespace
}  // namespace pursuit::agents
