#pragma once
// The run's schedule of rounds: which round comes next (training, or the greedy evaluation at a
// checkpoint and which of its indices), when a checkpoint is complete and its capture rates, and
// when the run is over. Pure bookkeeping over finished rounds, so WorldNode only plays them.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "world/rounds.hpp"
#include "world/run_params.hpp"

namespace pursuit::world {

/// Window of the trailing training capture rate recorded at checkpoints, in training rounds.
constexpr uint32_t kTrainWindow = 100;

/// Capture rates at one checkpoint.
struct CheckpointResult {
  uint32_t round = 0;                 // training rounds done
  double train_capture_rate = 0.0;    // over the last train_window training rounds
  uint32_t train_window = 0;          // min(kTrainWindow, rounds done)
  uint32_t eval_rounds = 0;           // evaluation rounds played at this checkpoint
  uint32_t eval_captures = 0;
  double eval_capture_rate = 0.0;     // 0 when eval_rounds is 0
};

/// What one finished round did to the schedule.
struct ScheduleStep {
  std::optional<CheckpointResult> checkpoint;  // the checkpoint this round completed, if any
  bool evaluation_next = false;  // the next round is an evaluation round
  bool last = false;             // no round follows: stopped, or every training round is done
};

/// Decides round by round what the run plays next; counts what the finished rounds count for.
class RunSchedule {
 public:
  /// A schedule with no rounds to play.
  RunSchedule() = default;
  /// The schedule of `run` (run.check() must pass): run.rounds training rounds, run.eval_rounds
  /// evaluation rounds after each training round listed in run.checkpoints.
  explicit RunSchedule(const WorldRunParams& run);

  /// Books the round being played as over and decides the next one. A degraded round counts in
  /// nothing and is played again (the same training round or evaluation index). A stop request
  /// ends the run after this round; it still completes the checkpoint of a stopped evaluation.
  ScheduleStep end_round(bool captured, uint32_t cycles, bool degraded, bool stop_requested);

  /// The round being played (or next) is an evaluation round.
  bool evaluation() const { return evaluation_; }
  /// Training rounds done including the round being played; in evaluation, its checkpoint's.
  uint32_t training_round() const { return evaluation_ ? training_done_ : training_done_ + 1; }
  /// 0-based index of the evaluation round being played within its checkpoint; 0 in training.
  uint32_t eval_index() const { return evaluation_ ? eval_index_ : 0; }
  /// Training rounds finished (not degraded).
  uint32_t training_done() const { return training_done_; }
  /// Rounds, captures and the last capture's cycles of the finished training rounds.
  const RoundStats& train_stats() const { return train_stats_; }
  /// Evaluation rounds finished (not degraded), all checkpoints.
  uint32_t eval_rounds() const { return eval_rounds_; }
  /// Captures in the finished evaluation rounds, all checkpoints.
  uint32_t eval_captures() const { return eval_captures_total_; }
  /// Rounds cut short by a lost robot (each played again).
  uint32_t degraded_rounds() const { return degraded_rounds_; }

 private:
  CheckpointResult checkpoint_result() const;

  uint32_t rounds_ = 0;
  uint32_t eval_rounds_per_checkpoint_ = 0;
  std::vector<uint32_t> checkpoints_;

  uint32_t training_done_ = 0;
  bool evaluation_ = false;
  uint32_t eval_index_ = 0;     // evaluation rounds done at the current checkpoint
  uint32_t eval_captures_ = 0;  // at the current checkpoint
  RoundStats train_stats_;
  // Training outcomes of the last kTrainWindow rounds (ring), for the checkpoint train rate.
  std::array<bool, kTrainWindow> recent_{};
  uint32_t recent_count_ = 0;
  uint32_t eval_rounds_ = 0;
  uint32_t eval_captures_total_ = 0;
  uint32_t degraded_rounds_ = 0;
};

}  // namespace pursuit::world
