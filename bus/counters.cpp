#include "bus/counters.hpp"

#include <algorithm>
#include <array>

namespace pursuit::bus {
namespace {
constexpr std::array<const char*, kRejectCount> kRejectNames = {
    "wrong_experiment", "wrong_sender", "stale_round", "stale_cycle",  "future_cycle",
    "duplicate",        "not_finite",   "out_of_range", "oversized", "late",
    "wrong_writer",     "far_future"};
}  // namespace

bool hostile(Reject reason) {
  // A future cycle (kFutureCycle: ahead of the receiver within the rounds the world can be in; not
  // kFarFuture, beyond them) is timing: a receiver that lost its own observations to injected
  // faults sees honest teammates' reports ahead of it (418 such with obs:0-1=1), and they are
  // dropped without changing anything.
  return reason != Reject::kStaleRound && reason != Reject::kStaleCycle && reason != Reject::kDuplicate &&
         reason != Reject::kLate && reason != Reject::kFutureCycle;
}

uint64_t Counters::hostile_total() const {
  uint64_t n = 0;
  for (int r = 0; r < kRejectCount; ++r) {
    if (hostile(static_cast<Reject>(r))) n += by_reason_[r];
  }
  return n;
}

const char* reject_name(Reject reason) { return kRejectNames[static_cast<int>(reason)]; }

int Counters::slot(int32_t sender) {
  if (sender == kEscapeeId) return 0;
  if (sender >= 0 && sender <= kMaxChasers) return sender + 1;  // world 0 -> 1, chasers 1..15
  return kSlots - 1;                                           // tools and anything unknown
}

int32_t Counters::sender_of(int s) {
  if (s == 0) return kEscapeeId;
  if (s == kSlots - 1) return kFirstToolId;
  return s - 1;
}

LinkCounters& Counters::link(Topic topic, int32_t sender) {
  LinkCounters& c = links_[static_cast<int>(topic)][slot(sender)];
  c.topic = topic;
  c.sender = sender_of(slot(sender));
  return c;
}

void Counters::reject(Topic topic, int32_t sender, Reject reason) {
  by_reason_[static_cast<int>(reason)]++;
  LinkCounters& c = link(topic, sender);
  // A link's `rejected` is what no honest participant sends (the world sums the robots' ones as
  // hostile); timing rejects count as stale.
  if (hostile(reason)) {
    c.rejected++;
  } else {
    c.stale++;
  }
}

uint64_t Counters::rejected_total() const {
  uint64_t total = 0;
  for (uint64_t n : by_reason_) total += n;
  return total;
}

std::vector<LinkCounters> Counters::links() const {
  std::vector<LinkCounters> out;
  for (const auto& per_topic : links_) {
    for (const LinkCounters& c : per_topic) {
      if (c.dropped || c.delayed || c.duplicated || c.stale || c.rejected) out.push_back(c);
    }
  }
  return out;
}

void Counters::fill(RobotStatus* status) const {
  const std::vector<LinkCounters> all = links();
  const std::size_t n = std::min<std::size_t>(all.size(), kMaxLinkCounters);
  std::copy_n(all.begin(), n, status->links.begin());
  status->link_count = static_cast<uint8_t>(n);
  status->deadline_expiries = deadline_expiries_;
}

}  // namespace pursuit::bus
