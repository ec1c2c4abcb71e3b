#include "bus/dds/watch_map.hpp"

#include <algorithm>

namespace pursuit::bus {

int WatchMap::add(Topic topic, int32_t robot_id) {
  entries_.push_back(Entry{topic, robot_id});
  return static_cast<int>(entries_.size()) - 1;
}

std::optional<Liveliness> WatchMap::sample(int slot, const ParticipantPrefix& from) {
  Entry& e = entries_[static_cast<std::size_t>(slot)];
  std::optional<Liveliness> back;
  if (e.lost && from != e.last) {
    e.lost = false;
    back = Liveliness{e.topic, e.robot_id, true};
  }
  e.last = from;
  e.written = true;
  return back;
}

std::vector<Liveliness> WatchMap::note(const ParticipantPrefix& who, bool alive, int64_t now_ns) {
  const auto held = std::find_if(held_.begin(), held_.end(), [&](const Held& h) { return h.who == who; });
  if (!alive) {
    if (held == held_.end()) held_.push_back(Held{who, now_ns + hold_ns_});
    return {};
  }
  if (held != held_.end()) {
    held_.erase(held);  // back within the hold: this process's own stall, not the peer's end
    return {};
  }
  return change(who, true);
}

std::vector<Liveliness> WatchMap::due(int64_t now_ns) {
  std::vector<Liveliness> out;
  for (auto it = held_.begin(); it != held_.end();) {
    if (it->until_ns > now_ns) {
      ++it;
      continue;
    }
    for (const Liveliness& l : change(it->who, false)) out.push_back(l);
    it = held_.erase(it);
  }
  return out;
}

std::vector<Liveliness> WatchMap::change(const ParticipantPrefix& who, bool alive) {
  std::vector<Liveliness> out;
  for (Entry& e : entries_) {
    if (!e.written || e.last != who || e.lost == !alive) continue;
    e.lost = !alive;
    out.push_back(Liveliness{e.topic, e.robot_id, alive});
  }
  return out;
}

}  // namespace pursuit::bus
