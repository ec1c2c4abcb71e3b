// summary.json's "reproducible" says, in words, why a run is or is not its config and seed's: each
// reason named for what happened, not for what might have.

#include "tools/results.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tools/config.hpp"

namespace pursuit::tools {
namespace {

std::string reproducible(const world::WorldSummary& s) {
  const ExperimentConfig config = parse_config("", "test");
  return summary_json(s, config, to_toml(config), 1.0, 1.0, 0)["reproducible"].get<std::string>();
}

TEST(SummaryJsonTest, ReproducibleSaysWhatBecameOfTheRoundsALossCut) {
  world::WorldSummary s;
  s.deterministic = true;
  EXPECT_EQ(reproducible(s).rfind("yes", 0), 0u);
  s.deterministic = false;
  s.losses.push_back(world::RobotLoss{});
  // run.on_robot_lost = ignore: no round was cut, none played again.
  EXPECT_EQ(reproducible(s), "no: 1 robot(s) lost during the run (see robots_lost)");
  s.degraded_rounds = 1;
  EXPECT_EQ(reproducible(s), "no: 1 robot(s) lost during the run (see robots_lost); degraded rounds were played again");
  s.stopped = true;
  EXPECT_EQ(reproducible(s), "no: 1 robot(s) lost during the run (see robots_lost); degraded rounds are played again, "
                             "but the run was stopped: the last may not have been");
}

TEST(SummaryJsonTest, AStrategyChangedOrSteeredWhileRunningIsNotReproducible) {
  world::WorldSummary s;
  s.strategy_changes = 2;
  EXPECT_EQ(reproducible(s), "no: the escapee's strategy was changed 2 time(s) during the run (the round a change "
                             "lands in depends on when it came)");
  s.human_steered = true;
  EXPECT_EQ(reproducible(s).rfind("no: a human steered the escapee", 0), 0u);
}

}  // namespace
}  // namespace pursuit::tools
