#pragma once
// The web view's state source for an in-process run: a tool participant on the run's LocalNetwork
// that reads the WorldState, RoundResult and RobotStatus samples the nodes publish there, and
// publishes the page's controls and arrow keys on the same LocalBus, so the WorldNode obeys them
// exactly as it obeys `pursuit ctl` in a distributed run.
// Threads: the run's single thread delivers samples to the board and calls publish_queued() (from
// its run loop, e.g. LocalNetwork::run's done predicate); snapshot() and send() may be called from
// any thread (the web server's). A keep-alive timer keeps the network running while the world is
// paused (a paused world has nothing pending of its own).

#include <cstdint>

#include "bus/local_bus.hpp"
#include "tools/state_source.hpp"

namespace pursuit::tools {

/// An in-process run, watched and steered from the page.
class LocalStateSource final : public StateSource {
 public:
  /// Attaches as tool participant `self` to `network`; the run's scene is known from its config.
  LocalStateSource(bus::LocalNetwork& network, int32_t self, const ViewScene& scene);
  /// Cancels the keep-alive timer (the network outlives this).
  ~LocalStateSource() override;
  LocalStateSource(const LocalStateSource&) = delete;
  LocalStateSource& operator=(const LocalStateSource&) = delete;

  ViewSnapshot snapshot() const override;
  bool send(const bus::Control& control, std::string* why) override;
  bool send(const bus::HumanInput& input, std::string* why) override;

  /// Arms the keep-alive timer (until the world announces its last round). Run thread only.
  void start();
  /// Publishes what send() queued; cheap when nothing is. Run thread only.
  void publish_queued();
  /// True once the world announced the last round.
  bool finished() const { return board_.finished(); }

 private:
  void keep_alive();

  bus::LocalBus& bus_;
  uint64_t experiment_id_ = 0;
  ViewBoard board_;
  ControlQueue queue_;
  bus::TimerId timer_ = 0;
};

}  // namespace pursuit::tools
