#pragma once
// What a receiver checks of a sample's content before it uses it: the one copy of these rules, for
// every bus and every receiver (nodes and tools alike call check_content on what they take). A
// sample from the wire may come from a rogue or broken participant, so its numbers must be finite,
// its enums, ids and bit sets in range and its coordinates inside the arena (plus a margin). The
// DDS conversion only maps fields (bus/dds/convert.hpp) and rejects only what a message struct
// cannot hold. Protocol state (experiment, round, cycle, sender against topic, writer) stays with
// the node that knows it. No DDS here.

#include <optional>

#include "bus/counters.hpp"
#include "bus/messages.hpp"

namespace pursuit::bus {

/// The arena a receiver believes poses in: [0, width] x [0, height]. Build it once (its bounds are
/// worked out at construction), not per sample.
class ArenaBounds {
 public:
  ArenaBounds() : ArenaBounds(600.0, 600.0) {}
  ArenaBounds(double width, double height);
  double width() const { return width_; }
  double height() const { return height_; }
  /// How far outside the arena a position may lie: robots never leave it, so anything further is
  /// a lie, and learning from it would poison a forecast or a Q-table.
  double margin() const { return margin_; }
  bool contains(double x, double y) const;
  /// A distance or speed no robot in this arena can have: twice its diagonal with margins
  /// (generous, so that no rounding and no scripted test world is near it; a lie of 5e10 is far beyond).
  double max_distance() const { return max_distance_; }

 private:
  double width_;
  double height_;
  double margin_;
  double max_distance_;
};

/// Why an observation's content is unusable, or nullopt if it is fine.
std::optional<Reject> check_content(const Observation& obs, const ArenaBounds& arena);
/// Why a teammate report's content is unusable, or nullopt if it is fine.
std::optional<Reject> check_content(const TeamReport& report, const ArenaBounds& arena);
/// Why an action's content is unusable (move, turn, and its trace), or nullopt if it is fine.
std::optional<Reject> check_content(const Action& action);
/// Why a robot status is unusable (robot id, kind, link counters, forecast numbers), or nullopt.
std::optional<Reject> check_content(const RobotStatus& status);
/// Why a world state is unusable (robot ids, poses, sight masks, traces), or nullopt.
std::optional<Reject> check_content(const WorldState& state);
/// Why a control command is unusable (command, strategy), or nullopt.
std::optional<Reject> check_content(const Control& control);
/// Why a human input is unusable (key bits), or nullopt.
std::optional<Reject> check_content(const HumanInput& input);

/// check_content of a sample whose checks need no arena, for a receiver that acts on nothing
/// else of it: true if usable, else the reject is counted on (topic, sender) and false returned.
template <class T>
bool content_ok(Counters& counters, Topic topic, int32_t sender, const T& msg) {
  if (const std::optional<Reject> why = check_content(msg)) {
    counters.reject(topic, sender, *why);
    return false;
  }
  return true;
}

}  // namespace pursuit::bus
