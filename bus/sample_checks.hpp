#pragma once
// What a receiver checks of a sample's content before it uses it, written once for every node: a
// sample from the wire may come from a rogue or broken participant, so its numbers must be finite,
// its enums in range and its coordinates inside the arena (plus a margin). Protocol state (round,
// cycle, sender) stays with the node that knows it. No DDS here.

#include <optional>

#include "bus/counters.hpp"
#include "bus/messages.hpp"

namespace pursuit::bus {

/// The arena a receiver believes poses in: [0, width] x [0, height].
struct ArenaBounds {
  double width = 600.0;
  double height = 600.0;
  /// How far outside the arena a position may lie: robots never leave it, so anything further is
  /// a lie, and learning from it would poison a forecast or a Q-table.
  double margin() const;
  bool contains(double x, double y) const;
};

/// Why an observation's content is unusable, or nullopt if it is fine.
std::optional<Reject> check_content(const Observation& obs, const ArenaBounds& arena);
/// Why a teammate report's content is unusable, or nullopt if it is fine.
std::optional<Reject> check_content(const TeamReport& report, const ArenaBounds& arena);

}  // namespace pursuit::bus
