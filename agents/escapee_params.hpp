#pragma once
// Parameters of the escapee ([escapee] section): which of the paper's RunnerAIBase strategies runs
// first, and the knobs of BackAI, RandomAI and HumanControl. Angles are radians, distances arena units.

#include <cstdint>
#include <string>

#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// The escapee's configuration; follows the params convention of bus/params.hpp.
struct EscapeeParams {
  std::string strategy = "back";      // initial strategy: back, random, human (the world applies it)
  double random_turn = 0.5;           // RandomAI: max heading change per cycle
  double back_jitter = 0.05;          // BackAI: uniform noise on the flee heading, +-
  double wall_margin = 30.0;          // BackAI slides along / RandomAI turns from a wall this close
  bool wall_slide = true;             // BackAI near a wall drops the flee component into it; false:
                                      // the literal "opposite direction", into the wall if need be
  uint32_t human_timeout_cycles = 10;  // HumanControl: input older than this many cycles means stop
  double human_turn = 0.5;            // HumanControl: steering turn for up+left / up+right
  uint32_t ready_poll_ms = 20;        // EscapeeNode: poll period of the start-up hand-shake

  // Not keys: the arena, copied from [world] by the config parser, so that observations whose
  // pose lies outside it are rejected.
  double arena_width = 600.0;   // world.arena_width
  double arena_height = 600.0;  // world.arena_height

  /// Lists every key for the config parser (see bus/params.hpp).
  template <class V>
  void visit(V& v) {
    v("strategy", strategy, "initial escapee strategy: back, random or human");
    v("random_turn", random_turn, "RandomAI: max heading change per cycle (radians)", 0.0, bus::kPi);
    v("back_jitter", back_jitter, "BackAI: uniform noise on the flee heading, +- (radians)", 0.0, bus::kPi);
    v("wall_margin", wall_margin, "distance from a wall at which BackAI slides along it and RandomAI turns away", 0.0, 1e6);
    v("wall_slide", wall_slide, "BackAI slides along a wall (true) or flees straight away from the chaser even into it (false, the literal reading)");
    v("human_timeout_cycles", human_timeout_cycles, "HumanControl: stop when the last key input is older than this (cycles)", 1u, 1000000u);
    v("human_turn", human_turn, "HumanControl: turn per cycle while steering forward with left/right (radians)", 0.0, bus::kPi);
    v("ready_poll_ms", ready_poll_ms, "EscapeeNode: poll period while waiting for the world's action reader (ms)", 1u, 60000u);
  }
  /// Cross-field and enum checks: "" if fine, else a one-line message naming the key.
  std::string check() const;
  /// The initial strategy as the wire enum (kBack if `strategy` does not parse; check() reports it).
  bus::EscapeeStrategy strategy_kind() const;
};

using bus::parse_escapee_strategy;  // one definition, beside the enum (bus/messages.hpp)
using bus::escapee_strategy_name;

}  // namespace pursuit::agents
