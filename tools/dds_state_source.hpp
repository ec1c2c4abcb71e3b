#pragma once
// The web view's state source for a live experiment on a DDS domain: a viewer participant that
// reads pursuit/experiment, pursuit/state, pursuit/round and pursuit/status through DdsBus, and
// publishes the page's controls on pursuit/control and its arrow keys on pursuit/human.
// Threads: run() spins the bus on the calling thread (every handler runs there); snapshot() and
// send() may be called from any thread (the web server's); sent samples are published by run().

#include <cstdint>
#include <functional>
#include <set>
#include <string>

#include "bus/dds/dds_bus.hpp"
#include "tools/state_source.hpp"

namespace pursuit::tools {

/// A live experiment on a DDS domain, watched and steered.
class DdsStateSource final : public StateSource {
 public:
  /// Joins as tool participant `self` with `options`; watches experiment `want` (0 = the first).
  DdsStateSource(const bus::DdsOptions& options, uint64_t want);

  ViewSnapshot snapshot() const override;
  bool send(const bus::Control& control, std::string* why) override;
  bool send(const bus::HumanInput& input, std::string* why) override;

  /// Spins the bus until `done()` or request_stop(); publishes what send() queued.
  void run(const std::function<bool()>& done);
  /// The bus (for stop_on_signals).
  bus::DdsBus& bus() { return bus_; }
  /// True once the world announced the last round.
  bool finished() const { return board_.finished(); }

 private:
  void publish_queued();

  bus::DdsBus bus_;
  uint64_t want_ = 0;
  ViewBoard board_;
  ControlQueue queue_;
  std::set<uint64_t> others_;   // other experiments seen on the domain (warned of once each)
  std::string bad_experiment_;  // why the last experiment sample could not be read (logged once)
};

}  // namespace pursuit::tools
