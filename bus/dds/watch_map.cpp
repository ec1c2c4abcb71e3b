#include "bus/dds/watch_map.hpp"

#include <algorithm>

namespace pursuit::bus {

int WatchMap::add(Topic topic, int32_t robot_id) {
  entries_.push_back(Entry{topic, robot_id});
  return static_cast<int>(entries_.size()) - 1;
}

bool WatchMap::Entry::wrote(const ParticipantPrefix& who) const {
  return std::find(writers.begin(), writers.begin() + static_cast<std::ptrdiff_t>(writer_count), who) !=
         writers.begin() + static_cast<std::ptrdiff_t>(writer_count);
}

std::optional<Liveliness> WatchMap::matched(int slot, int32_t writers) {
  const Entry& e = entries_[static_cast<std::size_t>(slot)];
  if (!e.lost || writers - e.ghosts < 1) return std::nullopt;
  return back(slot);
}

void WatchMap::removed(int slot, int32_t writers) {
  Entry& e = entries_[static_cast<std::size_t>(slot)];
  e.ghosts = std::max(0, e.ghosts - writers);
}

std::optional<Liveliness> WatchMap::back(int slot) {
  Entry& e = entries_[static_cast<std::size_t>(slot)];
  if (!e.lost) return std::nullopt;
  // Back; the lapsed participant is dead to this topic from now on.
  e.lost = false;
  auto end = e.writers.begin() + static_cast<std::ptrdiff_t>(e.writer_count);
  if (std::remove(e.writers.begin(), end, e.lost_by) != end) e.writer_count--;
  return Liveliness{e.topic, e.robot_id, true};
}

std::optional<Liveliness> WatchMap::sample(int slot, const ParticipantPrefix& from) {
  Entry& e = entries_[static_cast<std::size_t>(slot)];
  std::optional<Liveliness> returned;
  if (e.lost && from != e.lost_by) returned = back(slot);  // another participant writes it
  if (e.writer_count == 0 || e.writers[0] != from) {
    // Latest first, each once; the oldest goes when the list is full.
    auto end = e.writers.begin() + static_cast<std::ptrdiff_t>(e.writer_count);
    auto at = std::find(e.writers.begin(), end, from);
    if (at == end) {
      if (e.writer_count < kWriters) e.writer_count++;
      at = e.writers.begin() + static_cast<std::ptrdiff_t>(e.writer_count) - 1;
    }
    std::rotate(e.writers.begin(), at, at + 1);
    e.writers[0] = from;
  }
  return returned;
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
    if (alive ? !(e.lost && e.lost_by == who) : (e.lost || !e.wrote(who))) continue;
    e.lost = !alive;
    e.lost_by = who;
    e.ghosts = std::max(0, e.ghosts + (alive ? -1 : 1));  // a lapsed writer stays matched; back, it is none
    out.push_back(Liveliness{e.topic, e.robot_id, alive});
  }
  return out;
}

}  // namespace pursuit::bus
