#include "agents/escapee_params.hpp"

#include "bus/params.hpp"

namespace pursuit::agents {

std::string EscapeeParams::check() const {
  bus::EscapeeStrategy kind{};
  if (!parse_escapee_strategy(strategy, &kind)) {
    return "escapee.strategy (\"" + strategy + "\") must be one of back, random, human";
  }
  return bus::check_ranges(*this, "escapee");
}

bus::EscapeeStrategy EscapeeParams::strategy_kind() const {
  bus::EscapeeStrategy kind = bus::EscapeeStrategy::kBack;
  parse_escapee_strategy(strategy, &kind);
  return kind;
}

}  // namespace pursuit::agents
