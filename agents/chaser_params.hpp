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

// Readings of the paper where its words allow more than one (docs/paper-notes.md, "Readings of the
// chaser"); the first value of each is the project's original reading.

/// What one cycle of HUNTING does ("move ... along the escapee's direction ... adjust its posture").
enum class HuntingReading : uint8_t {
  kBearing = 0,    // one simple move toward the latest fix: turn in place when off, else forward
  kSteer = 1,      // turn toward the latest fix and move forward in the same cycle (kSteer)
  kIntercept = 2,  // as kSteer, aimed where the escapee will be (its velocity from the fixes)
};
/// The "Close to the target" row.
enum class CloseReading : uint8_t {
  kDelta = 0,      // closer * (distance before - distance now)
  kProximity = 1,  // closer * (close_max_distance - distance), never below 0
};
/// The "Team victory" row, for the non-captors of a capture.
enum class TeamVictoryReading : uint8_t {
  kFalloff = 0,  // max(0, team_victory_max - team_victory * distance)
  kLiteral = 1,  // team_victory * distance, as printed
};
/// What the formation reward measures (Section IV.B).
enum class FormationReading : uint8_t {
  kTeam = 0,  // the change of the whole team's joint force F
  kOwn = 1,   // the change of F due to this chaser's own move (teammates held where they are now)
  kSlot = 2,  // the change of this chaser's angular distance to its evenly spread slot
};
/// Which way SEARCHING turns.
enum class SearchReading : uint8_t {
  kLastSeen = 0,  // toward where the escapee was last known this round (left if never)
  kLeft = 1,      // always left (the behaviour before the fix)
};

/// Every reading of a chaser, resolved once from its string keys (ChaserParams::readings), so
/// that nothing per cycle compares strings.
struct ChaserReadings {
  HuntingReading hunting = HuntingReading::kBearing;
  SearchReading search = SearchReading::kLastSeen;
  CloseReading close = CloseReading::kDelta;
  TeamVictoryReading team_victory = TeamVictoryReading::kFalloff;
  FormationReading formation = FormationReading::kTeam;
};

/// The most values a Q-table may hold (states x actions: 1 GiB of doubles); check() refuses more.
inline constexpr uint64_t kMaxQTableEntries = uint64_t{1} << 27;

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
  // "rounds": the schedules run over temperature_rounds / epsilon_rounds; "run": over the run's
  // own length (the config parser sets both to run.rounds), so exploration lasts the whole run.
  std::string exploration_schedule = "rounds";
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
  std::string hunting = "bearing";   // HuntingReading: bearing, steer or intercept
  double hunt_lead_cycles = 10.0;    // intercept: aim at most this many cycles ahead
  std::string search_turn = "last_seen";  // SearchReading: last_seen or left

  // State grid (see agents/discretizer.hpp).
  double target_near = 40.0;  // escapee distance bins: [0, near), [near, far), [far, inf)
  double target_far = 120.0;
  uint32_t target_sectors = 8;  // escapee relative-angle sectors
  double mate_near = 60.0;      // nearest teammate: near / far
  uint32_t mate_sectors = 4;    // teammate relative-angle sectors
  double wall_near = 30.0;      // a wall closer than this counts as near (ahead or behind)
  // Optional state features (each multiplies the grid; off keeps the original grid and signature).
  bool state_spread = false;      // where this chaser stands against its evenly spread slot
  bool state_mate_speed = false;  // whether the nearest teammate is expected to move
  bool state_escapee_wall = false;  // whether the escapee is near a wall, or in a corner
  double escapee_wall_near = 60.0;  // the escapee's distance to a wall that counts as near
  uint32_t state_position = 1;  // own x, y in this many cells per axis (1 = left out, the original)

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
  std::string close_reward = "delta";  // CloseReading: delta or proximity
  double close_max_distance = 200.0;   // proximity: the "maximum distance" the row starts from
  double seize = 3.0;             // this chaser captured the escapee
  double team_victory = 0.05;     // per unit of the non-captor's distance, subtracted from the max
  double team_victory_max = 3.0;  // a teammate's capture is worth max(0, max - team_victory * d)
  std::string team_victory_reading = "falloff";  // TeamVictoryReading: falloff or literal

  // Section IV: teammate forecast, escapee fusion, formation reward (keys in [chaser] too).
  CooperationParams cooperation;

  // Persistence.
  uint32_t save_every = 500;  // save the Q-table every K rounds (0 = only on save and at the end)

  // Not keys: facts of the world the chaser's readings need, copied from [world] by the config
  // parser (every process parses the same experiment text, so they agree).
  double own_speed = 5.0;       // world.chaser_speed: the intercept's lead
  uint32_t max_cycles = 10'000'000;  // world.max_cycles: no honest sample has a later cycle
  double arena_width = 600.0;   // world.arena_width: the escapee's wall feature
  double arena_height = 600.0;  // world.arena_height

  /// The readings the string keys name (the first value of a key that check() would refuse).
  ChaserReadings readings() const;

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
    v("exploration_schedule", exploration_schedule,
      "rounds (temperature_rounds / epsilon_rounds) or run (the schedules span run.rounds)");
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
    v("hunting", hunting,
      "reading of hunting: bearing (turn or move toward the fix), steer (turn and move in one "
      "cycle), intercept (steer toward where the escapee will be)");
    v("hunt_lead_cycles", hunt_lead_cycles, "intercept: aim at most this many cycles ahead", 0.0,
      1e4);
    v("search_turn", search_turn,
      "searching turns toward where the escapee was last known (last_seen) or always left (left)");
    v("target_near", target_near, "escapee distance bin edge: near", 0.0, 1e6);
    v("target_far", target_far, "escapee distance bin edge: far", 0.0, 1e6);
    v("target_sectors", target_sectors, "escapee relative-angle sectors", 1u, 64u);
    v("mate_near", mate_near, "nearest teammate distance bin edge", 0.0, 1e6);
    v("mate_sectors", mate_sectors, "nearest teammate relative-angle sectors", 1u, 64u);
    v("wall_near", wall_near, "a wall closer than this is near", 0.0, 1e6);
    v("state_spread", state_spread,
      "state feature: on, left or right of the chaser's evenly spread slot around the escapee");
    v("state_mate_speed", state_mate_speed,
      "state feature: the nearest teammate's expected speed (moving or not)");
    v("state_escapee_wall", state_escapee_wall,
      "state feature: the escapee free, near a wall, or in a corner");
    v("escapee_wall_near", escapee_wall_near, "escapee wall feature: distance that counts as near",
      0.0, 1e6);
    v("state_position", state_position,
      "state feature: own x and y, each cut into this many cells (1 = left out)", 1u, 16u);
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
    v("close_reward", close_reward,
      "reading of close to the target: delta (per unit closer) or proximity (max distance - "
      "distance)");
    v("close_max_distance", close_max_distance, "proximity reading: the maximum distance", 0.0,
      1e6);
    v("seize", seize, "reward: solely seize the escapee", -1e3, 1e3);
    v("team_victory", team_victory, "team victory: reward lost per unit of distance", 0.0, 1e3);
    v("team_victory_max", team_victory_max, "team victory: reward at distance 0", -1e3, 1e3);
    v("team_victory_reading", team_victory_reading,
      "reading of team victory: falloff (max - team_victory * d) or literal (team_victory * d)");
    v("save_every", save_every, "save the Q-table every K rounds (0 = only on save and at the end)",
      0u, 100000000u);
    cooperation.visit(v);
  }

  /// Cross-field rules; "" if fine, else a one-line message naming the keys.
  std::string check() const;
};

}  // namespace pursuit::agents
