#include "tools/config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace pursuit::tools {
namespace {

std::string error_of(const std::string& text, const std::vector<Override>& sets = {}) {
  try {
    parse_config(text, "exp.toml", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTest, EveryKeyHasADefault) {
  const ExperimentConfig c = parse_config("", "empty");
  EXPECT_EQ(c.world.chasers, 3);
  EXPECT_DOUBLE_EQ(c.world.arena_width, 600.0);
  EXPECT_DOUBLE_EQ(c.chaser.learning_rate, 0.1);
  EXPECT_DOUBLE_EQ(c.chaser.discount, 0.9);
  EXPECT_EQ(c.launch.mode, "distributed");
}

TEST(ConfigTest, FileValuesAndOverridesApplyInOrder) {
  const ExperimentConfig c = parse_config("[world]\nfar_range = 250\n[run]\nseed = 9\n", "exp.toml",
                                          {"world.far_range=300", "escapee.strategy=random"});
  EXPECT_DOUBLE_EQ(c.world.far_range, 300.0);
  EXPECT_EQ(c.run.seed, 9u);
  EXPECT_EQ(c.escapee.strategy, "random");
}

TEST(ConfigTest, UnknownKeyIsNamed) {
  EXPECT_EQ(error_of("[world]\nfar_rnage = 3\n"), "exp.toml: unknown key world.far_rnage (did you mean world.far_range?)");
  EXPECT_EQ(error_of("[wrld]\n"), "exp.toml: unknown section [wrld] (did you mean world?)");
  // An unknown key or section a --set added names the --set, not the file it was set over.
  EXPECT_EQ(error_of("", {"chaser.nope=1"}), "--set chaser.nope=1: unknown key chaser.nope");
  EXPECT_EQ(error_of("", {"faults.report.nope=1"}), "--set faults.report.nope=1: unknown key faults.report.nope");
  EXPECT_EQ(error_of("", {"wrld.x=1"}), "--set wrld.x=1: unknown section [wrld] (did you mean world?)");
  EXPECT_EQ(error_of("[wrld]\nx = 2\n", {"wrld.x=1"}), "exp.toml: unknown section [wrld] (did you mean world?)");
}

// A link fault set with --set is named by it, whatever is wrong with it; one from the file by the file.
TEST(ConfigTest, LinkSetErrorNamesTheAssignment) {
  EXPECT_EQ(error_of("", {"faults.links.report:1->2.loss=2"}),
            "--set faults.links.report:1->2.loss=2: faults.links.\"report:1->2\".loss = 2.0 is out of range [0, 1]");
  EXPECT_EQ(error_of("", {"faults.links.report:1->9.loss=0.2"}),
            "--set faults.links.report:1->9.loss=0.2: faults.links: robot 9 is not in this experiment (escapee -1, "
            "world 0, chasers 1..3)");
  EXPECT_EQ(error_of("", {"faults.links.report:1-2.loss=0.2"}),
            "--set faults.links.report:1-2.loss=0.2: faults.links.\"report:1-2\": expected "
            "\"obs|report|action|state:FROM->TO\"");
  EXPECT_EQ(error_of("", {"faults.links.report:1->2.lost=0.2"}),
            "--set faults.links.report:1->2.lost=0.2: unknown key faults.links.\"report:1->2\".lost (did you mean "
            "faults.links.\"report:1->2\".loss?)");
  EXPECT_EQ(error_of("[faults.links.\"report:1->9\"]\nloss = 0.2\n", {"faults.links.report:1->2.loss=0.1"}),
            "exp.toml: faults.links: robot 9 is not in this experiment (escapee -1, world 0, chasers 1..3)");
}

// A value TOML cannot hold is refused, not taken as a bare word holding its quotes.
TEST(ConfigTest, ASetValueThatIsNotUtf8OrNotTomlIsRefused) {
  EXPECT_EQ(error_of("", {"run.qtable_dir=\"caf\xe9\""}),
            "--set run.qtable_dir=\"caf\xe9\": not valid UTF-8 (a config is TOML text, UTF-8 only)");
  EXPECT_NE(error_of("", {"escapee.strategy=\xc3\x28"}).find("not valid UTF-8"), std::string::npos);   // a bad continuation
  EXPECT_NE(error_of("", {"escapee.strategy=\xed\xa0\x80"}).find("not valid UTF-8"), std::string::npos);  // a surrogate
  EXPECT_NE(error_of("", {"escapee.strategy=\xc0\xaf"}).find("not valid UTF-8"), std::string::npos);   // overlong
  EXPECT_EQ(error_of("", {"run.qtable_dir=\"caf\xc3\xa9\""}), "");                       // UTF-8 is fine
  EXPECT_EQ(error_of("", {"run.qtable_dir=\"abc"}).rfind("--set run.qtable_dir=\"abc: \"abc is not a TOML value (", 0),
            0u);
  EXPECT_EQ(error_of("", {"run.checkpoints=[1, 2"}).rfind("--set run.checkpoints=[1, 2: [1, 2 is not a TOML value", 0),
            0u);
  EXPECT_EQ(parse_config("", "d", {"escapee.strategy=random"}).escapee.strategy, "random");  // a bare word still is
}

// A key under a value that is not a table is the fault of whoever wrote that value.
TEST(ConfigTest, SetUnderANonTableNamesWhatMadeIt) {
  EXPECT_EQ(error_of("world = 3\n", {"world.far_range=5"}),
            "exp.toml: world is not a table, so --set world.far_range=5 cannot set a key in it");
  EXPECT_EQ(error_of("", {"faults.report=1", "faults.report.loss=0.1"}),
            "--set faults.report=1: faults.report is not a table, so --set faults.report.loss=0.1 cannot set a key in it");
}

// A check across keys names the file and each --set of a key it names, and no other.
TEST(ConfigTest, CrossKeyErrorNamesTheSetsItInvolves) {
  EXPECT_EQ(error_of("[world]\nfar_range = 40\n", {"world.near_range=50", "run.seed=3"}),
            "exp.toml with --set world.near_range=50: world.far_range (40) must be >= world.near_range (50)");
  EXPECT_EQ(error_of("[world]\nnear_range = 50\n", {"world.far_range=40", "world.near_range=60"}),
            "exp.toml with --set world.far_range=40, --set world.near_range=60: world.far_range (40) must be >= "
            "world.near_range (60)");
}

TEST(ConfigTest, WrongTypeIsNamedWithItsLine) {
  EXPECT_EQ(error_of("[world]\nfar_range = \"far\"\n"), "exp.toml:2: world.far_range: expected a number");
  EXPECT_EQ(error_of("[world]\nchasers = 2.5\n"), "exp.toml:2: world.chasers: expected an integer");
  EXPECT_EQ(error_of("[chaser]\n\nadvanced = 1\n"), "exp.toml:3: chaser.advanced: expected true or false");
  EXPECT_EQ(error_of("[world]\nfar_range = -5\n").rfind("exp.toml:2: world.far_range = -5", 0), 0u);
}

TEST(ConfigTest, SetValueIsReadForItsKeysType) {
  // A string key takes the text as written, even when it looks like a number.
  const ExperimentConfig c = parse_config("", "defaults", {"run.checkpoints=100"});
  EXPECT_EQ(c.run.checkpoints, "100");
  const ExperimentConfig d = parse_config("", "defaults", {"run.checkpoints=25,100"});
  EXPECT_EQ(d.run.checkpoints, "25,100");
}

TEST(ConfigTest, SetErrorNamesTheAssignment) {
  EXPECT_EQ(error_of("[world]\nfar_range = 250\n", {"world.far_range=far"}),
            "--set world.far_range=far: world.far_range: expected a number");
  EXPECT_EQ(error_of("", {"world.chasers=0"}).rfind("--set world.chasers=0: world.chasers = 0", 0), 0u);
  // The file's own values still name the file and line.
  EXPECT_EQ(error_of("[world]\nchasers = 2.5\n", {"world.far_range=300"}),
            "exp.toml:2: world.chasers: expected an integer");
}

TEST(ConfigTest, ImpossibleValueIsNamed) {
  const std::string radius = error_of("[world]\nrobot_radius = -1\n");
  EXPECT_NE(radius.find("world.robot_radius"), std::string::npos) << radius;
  const std::string far = error_of("[world]\nfar_range = 40\nnear_range = 50\n");
  EXPECT_NE(far.find("far_range"), std::string::npos) << far;
  const std::string n = error_of("[world]\nchasers = 0\n");
  EXPECT_NE(n.find("world.chasers"), std::string::npos) << n;
  EXPECT_NE(error_of("[run]\nmode = \"cloud\"\n").find("run.mode"), std::string::npos);
}

TEST(ConfigTest, SyntaxErrorNamesTheLine) {
  const std::string e = error_of("[world]\nfar_range = = 3\n");
  EXPECT_EQ(e.rfind("exp.toml:2:", 0), 0u) << e;
}

TEST(ConfigTest, WorldFactsReachTheChaserAndTheRunScheduleSpansTheRun) {
  const ExperimentConfig c =
      parse_config("[world]\nchaser_speed = 4\narena_width = 500\n[chaser]\nexploration_schedule = \"run\"\n",
                   "exp.toml", {"run.rounds=7000"});
  EXPECT_DOUBLE_EQ(c.chaser.own_speed, 4.0);
  EXPECT_DOUBLE_EQ(c.chaser.arena_width, 500.0);
  EXPECT_EQ(c.chaser.temperature_rounds, 7000u);
  EXPECT_EQ(c.chaser.epsilon_rounds, 7000u);
  const ExperimentConfig d = parse_config("", "exp.toml", {"run.rounds=7000"});
  EXPECT_EQ(d.chaser.temperature_rounds, 1000u);  // "rounds": the key as set
  EXPECT_NE(error_of("", {"chaser.exploration_schedule=forever"}).find("chaser.exploration_schedule"),
            std::string::npos);
  EXPECT_NE(error_of("", {"chaser.hunting=chase"}).find("chaser.hunting"), std::string::npos);
}

TEST(ConfigTest, BuiltInProfiles) {
  // profile:paper is examples/paper.toml compiled in: the study's chosen readings.
  const ExperimentConfig paper = pursuit::tools::load_config("profile:paper");
  EXPECT_EQ(paper.chaser.hunting, "intercept");
  EXPECT_EQ(paper.chaser.cooperation.formation, "own");
  EXPECT_FALSE(paper.escapee.wall_slide);
  // profile:literal is every key at its default.
  const ExperimentConfig literal = pursuit::tools::load_config("profile:literal");
  EXPECT_EQ(to_toml(literal), to_toml(parse_config("", "defaults")));
  EXPECT_EQ(literal.chaser.hunting, "bearing");
  try {
    pursuit::tools::load_config("profile:fancy");
    ADD_FAILURE() << "an unknown profile must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("profile:fancy"), std::string::npos) << e.what();
  }
  // An error in a --set over a profile names the --set.
  try {
    pursuit::tools::load_config("profile:paper", {"chaser.hunting=chase"});
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("chaser.hunting"), std::string::npos) << e.what();
  }
}

TEST(ConfigTest, CanonicalTextRoundTripsExactly) {
  ExperimentConfig c = parse_config("[world]\nfar_range = 200.1\nobstacles = [{x = 100, y = 100, width = 50, height = 20}]\n",
                                    "exp.toml", {"faults.report.loss=0.3", "faults.links.action:2->0.loss=0.5"});
  const std::string text = to_toml(c);
  const ExperimentConfig back = parse_config(text, "canonical");
  EXPECT_EQ(to_toml(back), text);
  EXPECT_EQ(back.world.obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(back.world.far_range, 200.1);
  EXPECT_DOUBLE_EQ(back.faults.report.loss, 0.3);
  ASSERT_EQ(back.faults.links.size(), 1u);
  EXPECT_EQ(back.faults.links[0].sender, 2);
  EXPECT_EQ(back.faults.links[0].receiver, 0);
  EXPECT_DOUBLE_EQ(back.run.faults.report.loss, 0.3) << "the world sees the faults too";
  EXPECT_EQ(experiment_id(text), experiment_id(to_toml(back)));
  EXPECT_NE(experiment_id(text), experiment_id(to_toml(parse_config("", "d"))));
}

TEST(ConfigTest, FaultFlagsBecomeOverrides) {
  const auto sets = fault_flag_overrides({"report=0.3", "report:1-2=0.5"}, {"obs=2"}, {"action:-1-0=0.1"});
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(sets[0].assignment, "faults.report.loss=0.3");
  EXPECT_EQ(sets[1].assignment, "faults.links.report:1->2.loss=0.5");
  EXPECT_EQ(sets[2].assignment, "faults.obs.delay_cycles=2");
  EXPECT_EQ(sets[3].assignment, "faults.links.action:-1->0.duplicate=0.1");
  EXPECT_EQ(sets[1].origin, "--loss report:1-2=0.5");
  EXPECT_EQ(sets[3].origin, "--dup action:-1-0=0.1");
  // An error about a value a flag gave names the flag as typed, not the --set it became.
  EXPECT_EQ(error_of("", std::vector<Override>{Override("faults.report.loss=1.5", "--loss report=1.5")}),
            "--loss report=1.5: faults.report.loss = 1.5 is out of range [0, 1]");
  EXPECT_EQ(error_of("", fault_flag_overrides({"report:1-9=0.5"}, {}, {})),
            "--loss report:1-9=0.5: faults.links: robot 9 is not in this experiment (escapee -1, world 0, chasers 1..3)");
  EXPECT_EQ(error_of("[world]\nnear_range = 50\n", std::vector<Override>{Override("world.far_range=40", "--far 40")}),
            "exp.toml with --far 40: world.far_range (40) must be >= world.near_range (50)");
  const ExperimentConfig c = parse_config("", "flags", sets);
  EXPECT_EQ(c.faults.observation.delay_cycles, 2u);
  EXPECT_THROW(fault_flag_overrides({"radio=0.3"}, {}, {}), ConfigError);
  EXPECT_THROW(fault_flag_overrides({"report"}, {}, {}), ConfigError);
  EXPECT_NE(error_of("", {"faults.report.loss=1.5"}).find("faults.report.loss"), std::string::npos);
}

TEST(ConfigTest, DescribeListsEveryKey) {
  const std::string keys = describe_keys();
  for (const char* k : {"world.far_range", "chaser.learning_rate", "escapee.strategy", "bus.domain",
                        "run.rounds", "run.mode", "faults.seed"}) {
    EXPECT_NE(keys.find(k), std::string::npos) << k;
  }
}

// Many link faults make a valid config whose canonical text no experiment sample can carry.
std::vector<std::string> many_link_faults() {
  std::vector<std::string> sets{"world.chasers=15"};
  for (int from = 1; from <= 15; ++from) {
    for (int to = 1; to <= 15; ++to) {
      if (from != to) sets.push_back("faults.links.report:" + std::to_string(from) + "->" + std::to_string(to) + ".loss=0.1");
    }
  }
  return sets;
}

// A link to a robot the experiment does not have would inject nothing, silently.
TEST(ConfigTest, ALinkFaultToARobotThatDoesNotExistIsNamed) {
  const std::string err = error_of("", {"faults.links.report:9->1.loss=1"});
  EXPECT_EQ(err, "--set faults.links.report:9->1.loss=1: faults.links: robot 9 is not in this experiment (escapee -1, world 0, chasers 1..3)");
  EXPECT_EQ(error_of("", {"world.chasers=9", "faults.links.report:9->1.loss=1"}), "");
  EXPECT_NE(error_of("", {"faults.links.obs:0->4.loss=1"}).find("robot 4 is not"), std::string::npos);
}

TEST(ConfigTest, ConfigLargerThanAnExperimentSampleIsAnErrorNamingTheLimit) {
  const std::string err = error_of("", as_sets(many_link_faults()));
  EXPECT_EQ(err.rfind("exp.toml: the effective config is ", 0), 0u) << err;
  EXPECT_NE(err.find("more than the limit of 16384 bytes"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  std::vector<std::string> fewer = many_link_faults();
  fewer.resize(20);
  EXPECT_EQ(error_of("", as_sets(fewer)), "");
}

TEST(ConfigTest, FolderAsConfigIsAnError) {
  const std::string dir = ::testing::TempDir();
  try {
    load_config(dir);
    FAIL() << "a folder was read as a config";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": not a regular file (--config needs a TOML file or profile:NAME)");
  }
  EXPECT_THROW(load_config("/dev/null"), ConfigError);
}

}  // namespace
}  // namespace pursuit::tools
