// Joining an experiment over DDS (tools/app.cpp join_experiment): a joiner never guesses between
// experiments on its domain, and a fake copy of its experiment from another participant cannot
// capture it (issue 11: "a fake experiment sample captures late joiners").
#include <gtest/gtest.h>

#include <stdexcept>

#include "bus/dds/dds_bus.hpp"
#include "tests/support/domains.hpp"
#include "tools/app.hpp"
#include "tools/config.hpp"

namespace pursuit::tools {
namespace {

bus::DdsOptions options(int domain, int32_t self) {
  bus::DdsOptions o;
  o.domain = domain;
  o.self_id = self;
  return o;
}

bus::Experiment experiment(int seed) {
  bus::Experiment e;
  e.config_text = to_toml(load_config("", {"run.seed=" + std::to_string(seed)}));
  e.experiment_id = experiment_id(e.config_text);
  return e;
}

// A world that published its experiment, as pursuit-world does.
struct World {
  World(int domain, const bus::Experiment& e) : bus(options(domain, bus::kWorldId)) {
    bus.set_experiment(e.experiment_id);
    bus.publish(e);
  }
  bus::DdsBus bus;
};

std::string join_error(bus::DdsBus& joiner, uint64_t want) {
  try {
    join_experiment(joiner, want, 5000);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// Two experiments, a and b, each published by its own world on one domain, and a joiner there.
class JoinTwoExperimentsTest : public ::testing::Test {
 protected:
  const int domain = testing::lease_domain();
  const bus::Experiment a = experiment(1);
  const bus::Experiment b = experiment(2);
  World world_a{domain, a};
  World world_b{domain, b};
  bus::DdsBus joiner{options(domain, 1)};
};

TEST_F(JoinTwoExperimentsTest, WithoutAnIdItRefusesToChooseBetweenTwoExperiments) {
  const std::string why = join_error(joiner, 0);
  EXPECT_NE(why.find("2 experiments"), std::string::npos) << why;
  EXPECT_NE(why.find("--experiment"), std::string::npos) << why;
}

TEST_F(JoinTwoExperimentsTest, WithAnIdItJoinsThatOneAndKnowsItsWorld) {
  const auto joined = join_experiment(joiner, b.experiment_id, 5000);
  ASSERT_TRUE(joined.has_value());
  EXPECT_EQ(joined->id, b.experiment_id);
  EXPECT_TRUE(joined->world.known());
  // The world is b's participant: its observations reach the joiner (same partition), a's never.
  std::vector<bus::Origin> from;
  joiner.subscribe(1, bus::Handler<bus::Observation>([&](const bus::Observation&) { from.push_back(joiner.origin()); }));
  const bus::Nanos end = joiner.now() + 5000 * bus::kMillis;
  joiner.spin([&] { return world_b.bus.matched_readers(bus::Topic::kObservation, 1) >= 1 || joiner.now() > end; });
  ASSERT_EQ(world_b.bus.matched_readers(bus::Topic::kObservation, 1), 1);
  EXPECT_EQ(world_a.bus.matched_readers(bus::Topic::kObservation, 1), 0);
  bus::Observation o;
  o.experiment_id = b.experiment_id;
  o.round = 1;
  o.robot_id = 1;
  world_b.bus.publish(o);
  joiner.spin([&] { return !from.empty() || joiner.now() > end; });
  ASSERT_EQ(from.size(), 1u);
  EXPECT_TRUE(from[0].same_participant(joined->world));
}

TEST(JoinTest, AFakeCopyOfTheExperimentFromAnotherParticipantIsRefused) {
  const int domain = testing::lease_domain();
  const bus::Experiment a = experiment(1);
  World world(domain, a);
  World fake(domain, a);  // the same sample, from a rogue participant
  bus::DdsBus joiner(options(domain, 1));
  const std::string why = join_error(joiner, a.experiment_id);
  EXPECT_NE(why.find("published by 2 participants"), std::string::npos) << why;
}

TEST(JoinTest, OneExperimentOnTheDomainIsJoinedWithoutAnId) {
  const int domain = testing::lease_domain();
  const bus::Experiment a = experiment(1);
  World world(domain, a);
  bus::DdsBus joiner(options(domain, 1));
  const auto joined = join_experiment(joiner, 0, 5000);
  ASSERT_TRUE(joined.has_value());
  EXPECT_EQ(joined->id, a.experiment_id);
}

}  // namespace
// An experiment id is decimal or 0x hex and nothing else: "-5" wrapped to 2^64 - 5 and "010" was
// octal 8.
TEST(ParseExperimentIdTest, DecimalOrHexOnly) {
  EXPECT_EQ(parse_experiment_id("0"), 0u);
  EXPECT_EQ(parse_experiment_id("42"), 42u);
  EXPECT_EQ(parse_experiment_id("0x1F"), 31u);
  EXPECT_EQ(parse_experiment_id("0xffffffffffffffff"), UINT64_MAX);
  for (const char* bad : {"-5", " 5", "5 ", "010", "0x", "0x-1", "+5", "", "0x1g", "18446744073709551616",
                          "0x10000000000000000"}) {
    EXPECT_THROW(parse_experiment_id(bad), ConfigError) << bad;
  }
}

}  // namespace pursuit::tools
