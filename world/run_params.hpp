#pragma once
// The [run] keys of an experiment that the world uses: how many rounds, the seed, checkpoints and
// evaluation, the hand-shake and action bounds, pacing, and what a lost robot does. Plain
// parameters (bus/params.hpp convention), read by the config parser and handed to WorldNode.

#include <cstdint>
#include <string>
#include <vector>

#include "bus/faults.hpp"

namespace pursuit::world {

/// The [run] keys the world uses (bus/params.hpp convention), plus the experiment's faults.
struct WorldRunParams {
  uint32_t rounds = 1000;  // training rounds
  uint64_t seed = 1;
  uint32_t eval_rounds = 100;  // greedy evaluation rounds at each checkpoint (0 = none)
  std::string checkpoints = "100,500,1000,10000";  // training rounds after which to evaluate
  uint32_t ready_timeout_ms = 30000;  // hand-shake bound; also bounds the wait for byes
  uint32_t action_deadline_ms = 2000;
  uint32_t sleep_ms = 0;  // pacing between cycles so a person can watch; 0 = as fast as possible
  bool start_paused = false;  // hold before the first round until a run (or resume) command
  std::string on_robot_lost = "degrade";   // degrade | stop | ignore: what a lost robot does
  uint32_t rejoin_timeout_ms = 60000;      // degrade: how long the run waits for a lost robot
  std::string escapee_strategy = "back";  // back | random | human; set from [escapee] strategy
  bus::FaultParams faults;  // [faults]; not visited here (the config parser reads that section)

  /// Lists every key for the config parser.
  template <class V>
  void visit(V& v) {
    v("rounds", rounds, "training rounds", 0u, 100'000'000u);
    v("seed", seed, "seed of every random stream of the experiment");
    v("eval_rounds", eval_rounds, "greedy evaluation rounds at each checkpoint (0 = none)", 0u,
      1'000'000u);
    v("checkpoints", checkpoints,
      "training rounds after which capture rates are recorded, comma-separated, increasing");
    v("ready_timeout_ms", ready_timeout_ms, "how long the world waits for every robot to be ready",
      1u, 3'600'000u);
    v("action_deadline_ms", action_deadline_ms,
      "how long the world waits for a cycle's actions before counting missing ones as stop", 1u,
      3'600'000u);
    v("sleep_ms", sleep_ms, "pause between cycles, ms (0 = as fast as possible)", 0u, 60'000u);
    v("start_paused", start_paused,
      "hold before the first round, once every robot is ready, until a run (or resume) command: "
      "pursuit ctl run, or Run on the web page (the paper's window starts that way)");
    v("on_robot_lost", on_robot_lost,
      "a robot that dies or freezes (bus.liveliness_ms): degrade (end its round as degraded, wait "
      "for it, go on) | stop (end the run, results kept) | ignore (wait out action deadlines)");
    v("rejoin_timeout_ms", rejoin_timeout_ms,
      "on_robot_lost = degrade: how long the run waits for a lost robot before it stops", 1u,
      86'400'000u);
  }
  /// "" if fine, else a one-line message naming the key.
  std::string check() const;
  /// The checkpoint rounds, parsed (check() must pass; empty if the list is empty).
  std::vector<uint32_t> checkpoint_rounds() const;
};

}  // namespace pursuit::world
