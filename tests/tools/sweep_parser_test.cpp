// The sweep file: [[condition]] tables, the [grid] product, the child command lines, and bad files
// giving one-line errors that name the key.

#include <gtest/gtest.h>

#include <string>

#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {

// The error message parse_sweep gives for `text` ("" if it parses).
std::string error_of(const std::string& text) {
  try {
    parse_sweep(text, "bad.toml", "/base");
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepParserTest, ConditionsKeepFileOrderAndOverrides) {
  const SweepSpec s = parse_sweep(R"(
[sweep]
name = "table2"
config = "base.toml"
seeds = [3, 1, 2]
set = ["run.eval_rounds=100"]
rounds = 1000
[[condition]]
name = "advanced"
set = ["chaser.advanced=true"]
[[condition]]
name = "simple"
set = ["chaser.advanced=false", "chaser.use_formation=false"]
)",
                                  "/x/table2.toml", "/x/sweeps");
  EXPECT_EQ(s.name, "table2");
  EXPECT_EQ(s.config, "/x/sweeps/base.toml");
  EXPECT_EQ(s.mode, "inprocess");
  EXPECT_EQ(s.seeds, (std::vector<uint64_t>{3, 1, 2}));
  EXPECT_EQ(s.set, (std::vector<std::string>{"run.eval_rounds=100"}));
  ASSERT_TRUE(s.rounds.has_value());
  EXPECT_EQ(*s.rounds, 1000u);
  EXPECT_FALSE(s.eval_rounds.has_value());
  ASSERT_EQ(s.conditions.size(), 2u);
  EXPECT_EQ(s.conditions[0].name, "advanced");
  EXPECT_EQ(s.conditions[1].name, "simple");
  EXPECT_EQ(s.conditions[1].set.size(), 2u);
}

TEST(SweepParserTest, ProfileConfigIsKeptAsNamed) {
  const SweepSpec s = parse_sweep("[sweep]\nseeds = [1]\nconfig = \"profile:literal\"\n", "/x/p.toml", "/x");
  EXPECT_EQ(s.config, "profile:literal");  // not a path relative to the sweep file
}

TEST(SweepParserTest, GridIsTheProductFirstKeySlowest) {
  const SweepSpec s = parse_sweep(R"(
[sweep]
seeds = [1]
mode = "distributed"
[grid]
"chaser.advanced" = [true, false]
"chaser.use_formation" = [true, false]
"world.far_range" = [150.0, 200]
)",
                                  "/x/grid.toml", "/x");
  EXPECT_EQ(s.name, "grid");  // from the file name
  EXPECT_EQ(s.mode, "distributed");
  EXPECT_TRUE(s.config.empty());
  ASSERT_EQ(s.conditions.size(), 8u);
  EXPECT_EQ(s.conditions[0].name, "advanced=true+use_formation=true+far_range=150.0");
  EXPECT_EQ(s.conditions[0].set,
            (std::vector<std::string>{"chaser.advanced=true", "chaser.use_formation=true", "world.far_range=150.0"}));
  EXPECT_EQ(s.conditions[1].name, "advanced=true+use_formation=true+far_range=200");
  EXPECT_EQ(s.conditions[7].name, "advanced=false+use_formation=false+far_range=200");
}

TEST(SweepParserTest, GridStringsAreQuotedAndSameLastKeysNamedInFull) {
  const SweepSpec s = parse_sweep(R"(
[sweep]
seeds = [1]
[grid]
"escapee.strategy" = ["back", "random"]
"world.near_range" = [50.0]
"chaser.near_range" = [0.1]
)",
                                  "g.toml", ".");
  ASSERT_EQ(s.conditions.size(), 2u);
  EXPECT_EQ(s.conditions[0].set[0], "chaser.near_range=0.1");
  EXPECT_EQ(s.conditions[0].set[1], "escapee.strategy=\"back\"");
  EXPECT_EQ(s.conditions[0].name, "chaser.near_range=0.1+strategy=back+world.near_range=50.0");
}

TEST(SweepParserTest, NoConditionsMeansOneDefault) {
  const SweepSpec s = parse_sweep("[sweep]\nseeds = [7]\n", "d.toml", ".");
  ASSERT_EQ(s.conditions.size(), 1u);
  EXPECT_EQ(s.conditions[0].name, "default");
  EXPECT_TRUE(s.conditions[0].set.empty());
}

TEST(SweepParserTest, PlanBuildsOneChildRunPerConditionAndSeed) {
  const SweepSpec s = parse_sweep(R"(
[sweep]
config = "base.toml"
seeds = [1, 2]
set = ["world.max_cycles=50"]
rounds = 200
eval_rounds = 20
[[condition]]
name = "a"
set = ["chaser.advanced=true"]
[[condition]]
name = "b"
)",
                                  "p.toml", "/cfg");
  const std::vector<SweepRun> runs = plan_runs(s, "/out", "/bin/pursuit");
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[1].condition, "a");
  EXPECT_EQ(runs[1].seed, 2u);
  EXPECT_EQ(runs[1].dir, "/out/a/seed-2");
  EXPECT_EQ(runs[1].log, "/out/logs/a-seed-2.log");
  const std::vector<std::string> want{"/bin/pursuit", "run", "--mode", "inprocess", "--config", "/cfg/base.toml",
                                      "--set", "world.max_cycles=50", "--set", "chaser.advanced=true",
                                      "--rounds", "200", "--eval-rounds", "20", "--seed", "2",
                                      "--out", "/out/a/seed-2", "--qtable-dir", "/out/a/seed-2/qtables",
                                      "--fresh", "--no-progress", "--no-plot", "--record", "none"};
  EXPECT_EQ(runs[1].argv, want);
  EXPECT_EQ(runs[2].overrides, (std::vector<std::string>{"world.max_cycles=50"}));
}

TEST(SweepParserTest, ShellLineQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(shell_line({"pursuit", "--set", "escapee.strategy=\"back\"", "a b", "it's"}),
            "pursuit --set 'escapee.strategy=\"back\"' 'a b' 'it'\\''s'");
}

TEST(SweepParserTest, BadFilesGiveOneLineErrorsNamingTheKey) {
  struct Case {
    const char* text;
    const char* want;  // a part of the message
  };
  const Case cases[] = {
      {"[sweep]\nseeds = [1]\nmode = \"cluster\"\n", "bad.toml: sweep.mode:"},
      {"[sweep]\nname = \"x\"\n", "bad.toml: sweep.seeds: missing"},
      {"[sweep]\nseeds = []\n", "sweep.seeds: must be a non-empty array"},
      {"[sweep]\nseeds = [1, -2]\n", "sweep.seeds[1]: must be an integer >= 0"},
      {"[sweep]\nseeds = [4, 4]\n", "sweep.seeds[1]: seed 4 appears twice"},
      {"[sweep]\nseeds = [1]\nset = [\"advanced=true\"]\n", "sweep.set[0]:"},
      {"[sweep]\nseeds = [1]\nset = \"chaser.advanced=true\"\n", "sweep.set: must be an array"},
      {"[sweep]\nseeds = [1]\nround = 5\n", "sweep.round: unknown key"},
      {"[sweep]\nseeds = [1]\nrounds = 0\n", "sweep.rounds: must be an integer >= 1"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nset = []\n", "condition[0].name: missing"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"a/b\"\n", "condition[0].name:"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"logs\"\n", "condition[0].name: \"logs\" is reserved"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"runs.csv\"\n", "condition[0].name: \"runs.csv\" is reserved"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"plan.tsv\"\n", "condition[0].name: \"plan.tsv\" is reserved"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"a\"\n[[condition]]\nname = \"a\"\n",
       "condition[1].name: \"a\" appears twice"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"a\"\nsets = []\n", "condition[0].sets: unknown key"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"a\"\n[grid]\n\"chaser.advanced\" = [true]\n",
       "give [[condition]] tables or a [grid] table, not both"},
      {"[sweep]\nseeds = [1]\n[grid]\n\"chaser.advanced\" = []\n", "grid.\"chaser.advanced\": must be a non-empty"},
      {"[sweep]\nseeds = [1]\n[grid]\nadvanced = [true]\n", "grid.\"advanced\": must be a quoted"},
      {"[sweep]\nseeds = [1]\n[grid]\n\"chaser.advanced\" = [true, true]\n", "value true appears twice"},
      {"[sweep]\nseeds = [1]\n[grid]\n\"world.obstacles\" = [[1, 2]]\n", "grid.\"world.obstacles\"[0]:"},
      {"[sweep]\nseeds = [1]\n[sweeps]\n", "bad.toml: sweeps: unknown table"},
      {"seeds = [1]\n", "bad.toml: seeds: unknown table"},
      {"[sweep\nseeds = [1]\n", "bad.toml:1:"},
      // Keys the sweep sets for each run are not overridden (each seed would be the same run).
      {"[sweep]\nseeds = [1, 2]\nset = [\"run.seed=7\"]\n",
       "sweep.set[0]: run.seed is set by the sweep for each run (each run's seed comes from sweep.seeds)"},
      {"[sweep]\nseeds = [1]\n[[condition]]\nname = \"a\"\nset = [\" run.qtable_dir =\\\"/x\\\"\"]\n",
       "condition[0].set[0]: run.qtable_dir is set by the sweep"},
      {"[sweep]\nseeds = [1]\n[grid]\n\"run.fresh\" = [false]\n", "grid.\"run.fresh\": run.fresh is set by the sweep"},
      {"[sweep]\nseeds = [1]\nset = [\"run.mode=\\\"distributed\\\"\"]\n", "run.mode is set by the sweep"},
      {"[sweep]\nseeds = [1]\nset = [\"run.start_paused=true\"]\n", "run.start_paused is set by the sweep"},
      {"[sweep]\nseeds = [1]\nrounds = 20\nset = [\"run.rounds=50\"]\n", "(sweep.rounds gives it)"},
      {"[sweep]\nseeds = [1]\neval_rounds = 5\n[grid]\n\"run.eval_rounds\" = [1, 2]\n",
       "(sweep.eval_rounds gives it)"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.want), std::string::npos) << "for:\n" << c.text << "got: " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST(SweepParserTest, ALongNameIsRefusedWrittenOrMadeByAGrid) {
  const std::string written = error_of("[sweep]\nseeds = [1]\n[[condition]]\nname = \"" + std::string(201, 'a') + "\"\n");
  EXPECT_NE(written.find("condition[0].name: is 201 characters long; at most 200"), std::string::npos) << written;
  std::string values;
  for (int i = 0; i < 3; ++i) values += std::string(i ? ", " : "") + "\"" + std::string(80, static_cast<char>('a' + i)) + "\"";
  const std::string grid = error_of("[sweep]\nseeds = [1]\n[grid]\n\"escapee.strategy\" = [" + values + "]\n"
                                    "\"world.obstacles_name\" = [\"" + std::string(150, 'z') + "\"]\n");
  EXPECT_NE(grid.find("characters long"), std::string::npos) << grid;
}

TEST(SweepParserTest, RoundsMayVaryByConditionWhenTheSweepGivesNone) {
  const SweepSpec s = parse_sweep("[sweep]\nseeds = [1]\n[grid]\n\"run.rounds\" = [100, 1000]\n", "g.toml", "/x");
  ASSERT_EQ(s.conditions.size(), 2u);
  EXPECT_EQ(s.conditions[1].set, (std::vector<std::string>{"run.rounds=1000"}));
}

TEST(SweepParserTest, TooManyRunsAreRefusedBeforeTheGridIsBuilt) {
  // Eight keys of ten values: 10^8 conditions once took the parser until memory ran out.
  std::string grid = "[sweep]\nseeds = [1]\n[grid]\n";
  for (char k = 'a'; k <= 'h'; ++k) {
    grid += std::string("\"world.") + k + "\" = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n";
  }
  const std::string e = error_of(grid);
  EXPECT_NE(e.find("bad.toml: grid: its value counts multiply to more than 10000"), std::string::npos) << e;
  // 100 conditions x 101 seeds.
  std::string seeds = "[sweep]\nseeds = [0";
  for (int s = 1; s <= 100; ++s) seeds += ", " + std::to_string(s);
  seeds += "]\n[grid]\n\"world.a\" = [0";
  for (int v = 1; v < 10; ++v) seeds += ", " + std::to_string(v);
  seeds += "]\n\"world.b\" = [0";
  for (int v = 1; v < 10; ++v) seeds += ", " + std::to_string(v);
  seeds += "]\n";
  EXPECT_NE(error_of(seeds).find("sweep.seeds: 100 conditions x 101 seeds make more than 10000 runs"),
            std::string::npos) << error_of(seeds);
}

TEST(SweepParserTest, MissingFilesAreNamed) {
  try {
    load_sweep("/nonexistent/sweep.toml");
    FAIL() << "no error";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sweep.toml"), std::string::npos);
  }
}

}  // namespace
}  // namespace pursuit::tools
