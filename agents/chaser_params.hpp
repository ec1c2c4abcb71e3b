#pragma once
// The [chaser] section: learning (Section III.C and V of the paper), the state grid (III.B), the
// action sets (III.A) and every reward of the paper's Table 1, each value its own key with the
// paper's number as default. Follows the params convention of bus/params.hpp.

#include <cstdint>
#include <string>

#include "agents/cooperation_params.hpp"
#include "bus/geometry.hpp"

namespace pursuit::agents {

/// How a chaser picks actions while training (evaluation rounds are always greedy).
enum class Exploration : uint8_t { kSoftmax = 0, kEpsilon = 1 };

/// Everything a chaser learns with; [chaser] in the experiment file.
struct ChaserParams {
  // Q-learning (the paper's Section V: alpha 0.1, gamma 0.9).
  double learning_rate = 0.1;
  double discount = 0.9;
  std::string exploration = "softmax";  // "softmax" or "epsilon"
  // Softmax temperature falls geometrically from start to end over `temperature_rounds` rounds
  // trained, then stays at end.
  double temperature_start = 0.1;
  double temperature_end = 0.005;
  uint32_t temperature_rounds = 1000;
  // Epsilon-greedy: epsilon falls linearly from start to end over `epsilon_rounds` rounds trained.
  double epsilon_start = 0.3;
  double epsilon_end = 0.02;
  uint32_t epsilon_rounds = 3000;
  double q_init_scale = 0.01;  // Q starts uniform in [-scale, scale) (the paper's "random value")

  // Action sets.
  bool advanced = true;                // hunting and searching (the paper's Advanced Action Set)
  uint32_t macro_length = 5;           // decision cycles of a hunt, and the most a search may take
  double hunt_align = bus::deg(15.0);  // hunting turns when off by more (rad): half a turn step
  double hunt_back_distance = 40.0;  // hunting reverses onto an escapee behind it closer than this

  // State grid (see agents/discretizer.hpp).
  double target_near = 40.0;  // escapee distance bins: [0, near), [near, far), [far, inf)
  double target_far = 120.0;
  uint32_t target_sectors = 8;  // escapee relative-angle sectors
  double mate_near = 60.0;      // nearest teammate: near / far
  uint32_t mate_sectors = 4;    // teammate relative-angle sectors
  double wall_near = 30.0;      // a wall closer than this counts as near (ahead or behind)

  // Rewards: the paper's Table 1, one key per row.
  double hit_wall = -0.3;
  double hit_wall_repeated = -0.2;
  double wall_freed = 0.1;
  double hit_teammate = -0.3;
  double hit_teammate_repeated = -0.2;
  double teammate_freed = 0.1;
  double lost_target = -0.2;
  double found_target = 0.2;
  double closer = 0.01;           // per unit the escapee distance shrinks (negative when it grows)
  double seize = 3.0;             // this chaser captured the escapee
  double team_victory = 0.05;     // per unit of the non-captor's distance, subtracted from the max
  double team_victory_max = 3.0;  // a teammate's capture is worth max(0, max - team_victory * d)

  // Section IV: teammate forecast, escapee fusion, formation reward (keys in [chaser] too).
  CooperationParams cooperation;

  // Persistence.
  uint32_t save_every = 500;  // save the Q-table every K rounds (0 = only on save and at the end)

  /// The exploration enum for `exploration` (check() guarantees it parses).
  Exploration exploration_kind() const {
    return exploration == "epsilon" ? Exploration::kEpsilon : Exploration::kSoftmax;
  }

  /// Lists every key (the params convention).
  template <class V>
  void visit(V& v) {
    v("learning_rate", learning_rate, "Q-learning rate alpha", 0.0, 1.0);
    v("discount", discount, "discount rate gamma", 0.0, 0.999999);
    v("exploration", exploration, "action selection while training: softmax or epsilon");
    v("temperature_start", temperature_start, "softmax temperature at round 0", 1e-6, 1e6);
    v("temperature_end", temperature_end, "softmax temperature after temperature_rounds", 1e-6,
      1e6);
    v("temperature_rounds", temperature_rounds, "rounds trained over which the temperature falls",
      0u, 100000000u);
    v("epsilon_start", epsilon_start, "epsilon at round 0", 0.0, 1.0);
    v("epsilon_end", epsilon_end, "epsilon after epsilon_rounds", 0.0, 1.0);
    v("epsilon_rounds", epsilon_rounds, "rounds trained over which epsilon falls", 0u, 100000000u);
    v("q_init_scale", q_init_scale, "initial Q values are uniform in [-scale, scale)", 0.0, 1e3);
    v("advanced", advanced, "use the Advanced Action Set (hunting, searching)");
    v("macro_length", macro_length, "decision cycles of hunting, and at most of searching", 1u,
      1000u);
    v("hunt_align", hunt_align,
      "hunting turns when off the escapee by more, rad (half a turn step)", 0.0, bus::kPi);
    v("hunt_back_distance", hunt_back_distance, "hunting reverses onto a close escapee behind it",
      0.0, 1e6);
    v("target_near", target_near, "escapee distance bin edge: near", 0.0, 1e6);
    v("target_far", target_far, "escapee distance bin edge: far", 0.0, 1e6);
    v("target_sectors", target_sectors, "escapee relative-angle sectors", 1u, 64u);
    v("mate_near", mate_near, "nearest teammate distance bin edge", 0.0, 1e6);
    v("mate_sectors", mate_sectors, "nearest teammate relative-angle sectors", 1u, 64u);
    v("wall_near", wall_near, "a wall closer than this is near", 0.0, 1e6);
    v("hit_wall", hit_wall, "reward: single hit the wall", -1e3, 1e3);
    v("hit_wall_repeated", hit_wall_repeated, "reward: repeatedly hit the wall", -1e3, 1e3);
    v("wall_freed", wall_freed, "reward: solved from hit the wall state", -1e3, 1e3);
    v("hit_teammate", hit_teammate, "reward: single hit teammate", -1e3, 1e3);
    v("hit_teammate_repeated", hit_teammate_repeated, "reward: repeatedly hit teammate", -1e3, 1e3);
    v("teammate_freed", teammate_freed, "reward: solved from the state of hit teammates", -1e3,
      1e3);
    v("lost_target", lost_target, "reward: lost sight of the escapee", -1e3, 1e3);
    v("found_target", found_target, "reward: found the escapee", -1e3, 1e3);
    v("closer", closer, "reward per unit the escapee distance shrinks", -1e3, 1e3);
    v("seize", seize, "reward: solely seize the escapee", -1e3, 1e3);
    v("team_victory", team_victory, "team victory: reward lost per unit of distance", 0.0, 1e3);
    v("team_victory_max", team_victory_max, "team victory: reward at distance 0", -1e3, 1e3);
    v("save_every", save_every, "save the Q-table every K rounds (0 = only on save and at the end)",
      0u, 100000000u);
    cooperation.visit(v);
  }

  /// Cross-field rules; "" if fine, else a one-line message naming the keys.
  std::string check() const;
};

}  // namespace pursuit::agents
