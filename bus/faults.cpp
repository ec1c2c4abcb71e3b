#include "bus/faults.hpp"

namespace pursuit::bus {
namespace {

const FaultRule kNoFault{};

// A uniform number in [0, 1) from a hash.
double unit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

}  // namespace

uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

const FaultRule& FaultParams::rule(Topic topic, int32_t sender, int32_t receiver) const {
  for (const LinkFault& link : links) {
    if (link.topic == topic && link.sender == sender && link.receiver == receiver) return link.rule;
  }
  switch (topic) {
    case Topic::kObservation: return observation;
    case Topic::kReport: return report;
    case Topic::kAction: return action;
    case Topic::kState: return state;
    default: return kNoFault;
  }
}

bool FaultParams::any() const {
  auto active = [](const FaultRule& r) {
    return r.loss > 0.0 || r.duplicate > 0.0 || (r.delay > 0.0 && r.delay_cycles > 0);
  };
  if (active(observation) || active(report) || active(action) || active(state)) return true;
  for (const LinkFault& link : links) {
    if (active(link.rule)) return true;
  }
  return false;
}

FaultDecision decide_fault(const FaultParams& faults, Topic topic, int32_t sender, int32_t receiver,
                           uint32_t round, uint32_t cycle) {
  const FaultRule& rule = faults.rule(topic, sender, receiver);
  FaultDecision d;
  if (rule.loss <= 0.0 && rule.duplicate <= 0.0 && (rule.delay <= 0.0 || rule.delay_cycles == 0)) {
    return d;
  }
  // One hash of the whole key, then independent draws for loss, delay and duplication.
  uint64_t h = mix64(faults.seed);
  h = mix64(h ^ static_cast<uint64_t>(topic));
  h = mix64(h ^ static_cast<uint64_t>(static_cast<uint32_t>(sender)));
  h = mix64(h ^ static_cast<uint64_t>(static_cast<uint32_t>(receiver)));
  h = mix64(h ^ round);
  h = mix64(h ^ cycle);
  if (unit(mix64(h ^ 1)) < rule.loss) {
    d.drop = true;
    return d;
  }
  if (rule.delay_cycles > 0 && unit(mix64(h ^ 2)) < rule.delay) d.delay_cycles = rule.delay_cycles;
  if (unit(mix64(h ^ 3)) < rule.duplicate) d.duplicate = true;
  return d;
}

}  // namespace pursuit::bus
