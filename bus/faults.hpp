#pragma once
// Deterministic fault injection, decided at the receiver. Whether a sample is dropped, delayed or
// duplicated is a pure function of (fault seed, topic, sender, receiver, round, cycle), so the same
// seed gives the same faults in one process or in five, and a sender can know what its receiver
// will decide (the world does not wait for an action whose observation was dropped).

#include <cstdint>
#include <string>
#include <vector>

#include "bus/messages.hpp"

namespace pursuit::bus {

/// Faults on one topic kind or one link.
struct FaultRule {
  double loss = 0.0;          // probability in [0, 1]
  uint32_t delay_cycles = 0;  // a delayed sample arrives this many cycles late
  double delay = 1.0;         // probability that a sample is delayed (when delay_cycles > 0)
  double duplicate = 0.0;     // probability in [0, 1]
};

/// A rule for one link that overrides its topic kind's rule.
struct LinkFault {
  Topic topic = Topic::kReport;
  int32_t sender = 0;
  int32_t receiver = 0;
  FaultRule rule;
};

/// All injected faults of an experiment ([faults] in the config).
struct FaultParams {
  uint64_t seed = 0;
  FaultRule observation;  // world -> robot
  FaultRule report;       // chaser -> chaser
  FaultRule action;       // robot -> world
  FaultRule state;        // world -> viewers
  std::vector<LinkFault> links;

  /// The rule in force for a link; topics without faults get an empty rule.
  const FaultRule& rule(Topic topic, int32_t sender, int32_t receiver) const;
  /// True if any fault can happen at all.
  bool any() const;
};

/// What happens to one sample.
struct FaultDecision {
  bool drop = false;
  uint32_t delay_cycles = 0;  // 0 = on time
  bool duplicate = false;
};

/// Decides the fate of the sample (topic, sender -> receiver, round, cycle). Pure.
FaultDecision decide_fault(const FaultParams& faults, Topic topic, int32_t sender, int32_t receiver,
                           uint32_t round, uint32_t cycle);

/// 64-bit mixing (splitmix64 finaliser), used for fault hashes and seeded stream splitting.
uint64_t mix64(uint64_t x);

}  // namespace pursuit::bus
