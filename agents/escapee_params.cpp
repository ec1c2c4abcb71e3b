#include "agents/escapee_params.hpp"

namespace pursuit::agents {


std::string EscapeeParams::check() const {
  bus::EscapeeStrategy kind{};
  if (!parse_escapee_strategy(strategy, &kind)) {
    return "escapee.strategy (\"" + strategy + "\") must be one of back, random, human";
  }
  if (!(random_turn >= 0.0 && random_turn <= bus::kPi)) return "escapee.random_turn must be in [0, pi]";
  if (!(back_jitter >= 0.0 && back_jitter <= bus::kPi)) return "escapee.back_jitter must be in [0, pi]";
  if (!(wall_margin >= 0.0)) return "escapee.wall_margin must be >= 0";
  if (!(human_turn >= 0.0 && human_turn <= bus::kPi)) return "escapee.human_turn must be in [0, pi]";
  if (human_timeout_cycles == 0) return "escapee.human_timeout_cycles must be >= 1";
  if (ready_poll_ms == 0) return "escapee.ready_poll_ms must be >= 1";
  return "";
}

bus::EscapeeStrategy EscapeeParams::strategy_kind() const {
  bus::EscapeeStrategy kind = bus::EscapeeStrategy::kBack;
  parse_escapee_strategy(strategy, &kind);
  return kind;
}

}  // namespace pursuit::agents
