#pragma once
// DdsBus's watch (DdsOptions::watch), without Fast DDS: which per-robot topics a participant's
// lapse takes down, and which come back. DdsBus feeds it every sample a per-robot reader takes and
// every liveliness change of a watched writer (ALIVE to NOT_ALIVE, or back), and reports what it
// returns as Liveliness events, as it reports lost matches.
//
// A lapse of participant P is a loss of every per-robot topic that P has written: a robot's
// pursuit/obs/<id> (its world), the world's pursuit/action/<id> (that robot), also when another
// participant writes it now. The node decides what a loss means: the world then trusts a second
// process that said ready as that robot (its restart), which it refused while the dead one
// seemed alive (docs/failures.md, "The watch"). P's liveliness back, or a sample on such a topic
// from another participant, brings the topic back. A topic that has not had a sample is nobody's
// yet: no lapse touches it.
//
// A lapse is held `hold` before it counts, and a return within that time cancels it. A process
// that was itself stopped or held up past the lease finds, as it runs on, every peer's lease timer
// run out before it has taken in the heartbeats that waited in its socket meanwhile: its readers
// report each live peer lapsed, then back a few milliseconds later (seen here: 4 ms). A dead peer
// sends nothing, so its lapse stands.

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
  explicit WatchMap(int64_t hold_ns) : hold_ns_(hold_ns) {}
  /// Registers a per-robot reader's topic; the slot names it in sample().
  int add(Topic topic, int32_t robot_id);
  /// A sample on `slot` from participant `from`: the topic back, if the watch had taken it for
  /// lost and `from` is another participant; else nothing.
  std::optional<Liveliness> sample(int slot, const ParticipantPrefix& from);
  /// A watched writer of `who` lapsed (alive false) or is back (alive true) at `now_ns`: what to
  /// report now (the return of topics taken for lost); a lapse waits for due().
  std::vector<Liveliness> note(const ParticipantPrefix& who, bool alive, int64_t now_ns);
  /// The lapses held `hold` by `now_ns` with no return: the topics they take down, each once.
  std::vector<Liveliness> due(int64_t now_ns);
  /// Discovery matches `writers` writers of `slot`'s topic now. If the watch had taken it for lost
  /// and more are matched than the lapsed ones it still matches (a restart that has sent nothing
  /// yet: a world that holds a robot lost sends it no observation to answer): the topic back.
  std::optional<Liveliness> matched(int slot, int32_t writers);
  /// Discovery removed `writers` writers of `slot`'s topic: lapsed ones first, by assumption.
  void removed(int slot, int32_t writers);

 private:
  std::vector<Liveliness> change(const ParticipantPrefix& who, bool alive);
  std::optional<Liveliness> back(int slot);

  static constexpr std::size_t kWriters = 4;  // the participants a topic remembers, latest first
  struct Entry {
    Topic topic;
    int32_t robot_id;
    std::array<ParticipantPrefix, kWriters> writers{};
    std::size_t writer_count = 0;
    bool lost = false;           // taken for lost by the watch
    ParticipantPrefix lost_by{};  // whose lapse took it down
    int32_t ghosts = 0;          // lapsed writers that discovery still matches
    bool wrote(const ParticipantPrefix& who) const;
  };
  struct Held {
    ParticipantPrefix who;
    int64_t until_ns;
  };
  std::vector<Entry> entries_;
  std::vector<Held> held_;
  int64_t hold_ns_;
};

}  // namespace pursuit::bus
