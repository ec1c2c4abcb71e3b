#pragma once
// DdsBus's watch (DdsOptions::watch), without Fast DDS: which per-robot topics a participant's
// lapse takes down, and which come back. DdsBus feeds it every sample a per-robot reader takes and
// every liveliness change of a watched writer (ALIVE to NOT_ALIVE, or back), and reports what it
// returns as Liveliness events, as it reports lost matches.
//
// A lapse of participant P is a loss of every per-robot topic whose last sample came from P: a
// robot's pursuit/obs/<id> (its world), the world's pursuit/action/<id> (that robot). P's
// liveliness back, or a sample on such a topic from another participant (a restarted robot),
// brings the topic back. A topic that has not had a sample is nobody's yet: no lapse touches it.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "bus/bus.hpp"

namespace pursuit::bus {

/// A participant's GUID prefix: the first 12 bytes of each of its writers' GUIDs.
using ParticipantPrefix = std::array<uint8_t, 12>;

class WatchMap {
 public:
  /// Registers a per-robot reader's topic; the slot names it in sample().
  int add(Topic topic, int32_t robot_id);
  /// A sample on `slot` from participant `from`: the topic back, if the watch had taken it for
  /// lost and `from` is another participant; else nothing.
  std::optional<Liveliness> sample(int slot, const ParticipantPrefix& from);
  /// A watched writer of `who` lapsed (alive false) or is back (alive true): the changes of the
  /// topics last written by `who`, each once.
  std::vector<Liveliness> change(const ParticipantPrefix& who, bool alive);

 private:
  struct Entry {
    Topic topic;
    int32_t robot_id;
    ParticipantPrefix last{};
    bool written = false;  // a sample has come
    bool lost = false;     // taken for lost by the watch
  };
  std::vector<Entry> entries_;
};

}  // namespace pursuit::bus
