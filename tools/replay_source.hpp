#pragma once
// The web view's state source for a recording (`pursuit replay RUN_DIR`): the same page as a live
// run, fed from recording.sqlite instead of the bus. It takes no run controls; its own commands
// (POST /api/replay) play, pause, step, go back, seek a cycle, change speed, choose a round and
// jump to the next capture. Thread-safe: every call may come from any of the server's threads.
// The playhead moves with the wall clock while playing, kReplayCyclesPerSecond x speed cycles a
// second, and stops at the round's last cycle.

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tools/recording.hpp"
#include "tools/state_source.hpp"

namespace pursuit::tools {

/// What the Environment area shows of a recorded round beside its frames: the run's escapee
/// strategy and sleep time (its config), and the training rounds and captures before the round.
struct ReplayFacts {
  uint8_t escapee_strategy = 0;
  uint32_t sleep_ms = 0;
  uint32_t rounds_done = 0;
  uint32_t captures = 0;
  bool captures_known = false;  // captures counts every training round before the shown one
};

/// The world state a recorded cycle shows (poses, sights, traces), for the page and for export.
bus::WorldState state_of(const RecordedRound& round, std::size_t frame, uint64_t experiment_id,
                         const ReplayFacts& facts = {});

class ReplaySource final : public StateSource {
 public:
  /// Opens `recording` (throws std::runtime_error naming it); shows `round`, else the first
  /// recorded round (throws if `round` is not recorded, or nothing is).
  ReplaySource(const std::string& recording, std::optional<uint32_t> round);

  ViewSnapshot snapshot() const override;
  bool send(const bus::Control& control, std::string* why) override;
  bool send(const bus::HumanInput& input, std::string* why) override;
  /// Applies a replay command; false with `*why` (e.g. a round that is not recorded).
  bool replay(const ReplayCommand& command, std::string* why) override;

  const Recording& recording() const { return recording_; }
  const ViewScene& scene() const { return scene_; }

 private:
  std::size_t frame_now() const;  // the playhead, advanced by the clock while playing (mutex held)
  void show(uint32_t round);      // mutex held
  void rebuild_board(std::size_t frame) const;  // the board at `frame` (mutex held)

  Recording recording_;
  std::string path_;
  ViewScene scene_;
  mutable std::mutex mutex_;
  void read_training_captures();

  RecordedRound round_;
  ReplayFacts facts_;
  // Captured or not, per training round 1..n, from the run's rounds.csv beside the recording, else
  // from the recorded rounds when they are every training round; empty when neither says.
  std::vector<uint8_t> training_captured_;
  std::size_t frame_ = 0;  // when paused; when playing, the frame at started_
  bool playing_ = false;
  double speed_ = 1.0;
  std::chrono::steady_clock::time_point started_;
  mutable std::unique_ptr<ViewBoard> board_;
  mutable std::size_t board_frame_ = static_cast<std::size_t>(-1);
};

}  // namespace pursuit::tools
