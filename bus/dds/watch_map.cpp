#include "bus/dds/watch_map.hpp"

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
