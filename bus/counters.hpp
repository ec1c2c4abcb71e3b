#pragma once
// What one participant counts about what it received: injected faults and rejected samples per
// incoming link (topic kind, sender), and rejects by reason. Fixed-size: counting never allocates.

#include <array>
#include <cstdint>
#include <vector>

#include "bus/messages.hpp"

namespace pursuit::bus {

/// Why a received sample was not delivered or not used.
enum class Reject : uint8_t {
  kWrongExperiment = 0,  // another experiment's sample on the same domain
  kWrongSender,          // sender id does not match the topic, or is not part of the experiment
  kStaleRound,           // a past round
  kStaleCycle,           // a past cycle of the current round
  kFutureCycle,          // a cycle this receiver cannot be at yet
  kDuplicate,            // already received (injected duplicate or a resend)
  kNotFinite,            // NaN or infinite number
  kOutOfRange,           // enum value, count or magnitude out of range
  kOversized,            // text or count over the bound
  kLate,                 // arrived after its deadline had passed
  kWrongWriter,          // not written by the participant trusted for it (the world, the robot that said ready)
  kFarFuture,            // a round or cycle beyond what the receiver can be at: never waited for or adopted
};
constexpr int kRejectCount = 12;
/// True for a reason no honest participant of the experiment causes, injected faults and timing
/// included (they cause only stale, duplicate, late and future-cycle samples: a receiver that lost
/// its own observations sees honest reports ahead of it): one such reject makes a run not
/// reproducible.
bool hostile(Reject reason);
/// A reason's name as it appears in summary.json ("wrong_experiment", ...).
const char* reject_name(Reject reason);

/// Counters of one participant. Senders are slotted by id: escapee, world, chasers 1..15, tools.
class Counters {
 public:
  /// Counts one rejected sample from `sender` on `topic`.
  void reject(Topic topic, int32_t sender, Reject reason);
  void dropped(Topic topic, int32_t sender) { link(topic, sender).dropped++; }
  void delayed(Topic topic, int32_t sender) { link(topic, sender).delayed++; }
  void duplicated(Topic topic, int32_t sender) { link(topic, sender).duplicated++; }
  /// A deadline that expired with a sample still missing (makes a run non-deterministic).
  void deadline_expired() { deadline_expiries_++; }

  uint64_t rejected(Reject reason) const { return by_reason_[static_cast<int>(reason)]; }
  uint64_t rejected_total() const;
  /// Rejects whose reason is hostile().
  uint64_t hostile_total() const;
  uint32_t deadline_expiries() const { return deadline_expiries_; }
  /// The links with any non-zero count, in a fixed order (topic, then sender slot).
  std::vector<LinkCounters> links() const;
  /// Copies the non-zero links into a status message (at most kMaxLinkCounters of them).
  void fill(RobotStatus* status) const;

 private:
  static constexpr int kSlots = kMaxRobots + 2;
  static int slot(int32_t sender);
  static int32_t sender_of(int slot);
  LinkCounters& link(Topic topic, int32_t sender);

  std::array<std::array<LinkCounters, kSlots>, kTopicCount> links_{};
  std::array<uint64_t, kRejectCount> by_reason_{};
  uint32_t deadline_expiries_ = 0;
};

}  // namespace pursuit::bus
