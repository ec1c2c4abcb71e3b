#pragma once
// Holds samples that fault injection delays, and releases them once the receiver has moved on by
// the delay. Both buses use it, so a delay means the same thing in one process or in five.

#include <array>
#include <cstdint>

#include "bus/bus.hpp"

namespace pursuit::bus {

/// A fixed-capacity queue of delayed samples of one type (no allocation).
template <class T, int kCapacity = 64>
class DelayLine {
 public:
  /// Holds `sample`, sent at (round, cycle), for `delay` cycles. Returns false (and holds nothing)
  /// when full: the caller counts it as dropped.
  bool hold(const T& sample, int32_t sender, uint32_t round, uint32_t cycle, uint32_t delay,
            const Origin& origin = {}) {
    if (size_ == kCapacity) return false;
    slots_[(head_ + size_) % kCapacity] = Held{sample, sender, round, cycle + delay, origin};
    size_++;
    return true;
  }
  /// Delivers (calls `deliver(sample, sender, origin)`) every held sample that is due once the receiver is
  /// at (round, cycle): a later round, or the same round at or past its release cycle. Order kept.
  template <class F>
  void release_due(uint32_t round, uint32_t cycle, F&& deliver) {
    int kept = 0;
    const int n = size_;
    for (int i = 0; i < n; ++i) {
      Held& h = slots_[(head_ + i) % kCapacity];
      if (round > h.round || (round == h.round && cycle >= h.release_cycle)) {
        deliver(h.sample, h.sender, h.origin);
      } else {
        slots_[(head_ + kept) % kCapacity] = h;
        kept++;
      }
    }
    size_ = kept;
  }
  int size() const { return size_; }

 private:
  struct Held {
    T sample{};
    int32_t sender = 0;
    uint32_t round = 0;
    uint32_t release_cycle = 0;
    Origin origin;  // its writer: a delayed sample is still judged by who wrote it
  };
  std::array<Held, kCapacity> slots_{};
  int head_ = 0;
  int size_ = 0;
};

}  // namespace pursuit::bus
