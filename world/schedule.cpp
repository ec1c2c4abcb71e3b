#include "world/schedule.hpp"

#include <algorithm>

namespace pursuit::world {

RunSchedule::RunSchedule(const WorldRunParams& run)
    : rounds_(run.rounds),
      eval_rounds_per_checkpoint_(run.eval_rounds),
      checkpoints_(run.checkpoint_rounds()) {}

ScheduleStep RunSchedule::end_round(bool captured, uint32_t cycles, bool degraded,
                                    bool stop_requested) {
  ScheduleStep step;
  bool checkpoint_done = false;
  if (degraded) {
    // Played again: the same training round (or evaluation index) comes next, and this one counts
    // in no statistic.
    degraded_rounds_++;
    step.evaluation_next = evaluation_ && !stop_requested;
  } else if (!evaluation_) {
    training_done_++;
    train_stats_.record(captured, cycles);
    recent_[recent_count_ % kTrainWindow] = captured;
    recent_count_++;
    const bool at_checkpoint =
        std::find(checkpoints_.begin(), checkpoints_.end(), training_done_) != checkpoints_.end();
    if (at_checkpoint) {
      eval_index_ = 0;
      eval_captures_ = 0;
      if (eval_rounds_per_checkpoint_ > 0 && !stop_requested) {
        step.evaluation_next = true;
      } else {
        checkpoint_done = true;
      }
    }
  } else {
    eval_rounds_++;
    if (captured) {
      eval_captures_total_++;
      eval_captures_++;
    }
    eval_index_++;
    step.evaluation_next = eval_index_ < eval_rounds_per_checkpoint_ && !stop_requested;
    checkpoint_done = !step.evaluation_next;
  }
  if (checkpoint_done) step.checkpoint = checkpoint_result();
  step.last = stop_requested || (!step.evaluation_next && training_done_ >= rounds_);
  evaluation_ = step.evaluation_next;
  return step;
}

CheckpointResult RunSchedule::checkpoint_result() const {
  CheckpointResult c;
  c.round = training_done_;
  c.train_window = std::min(recent_count_, kTrainWindow);
  uint32_t caught = 0;
  for (uint32_t k = 0; k < c.train_window; ++k) caught += recent_[k] ? 1u : 0u;
  c.train_capture_rate = c.train_window == 0 ? 0.0 : static_cast<double>(caught) / c.train_window;
  c.eval_rounds = evaluation_ ? eval_index_ : 0;
  c.eval_captures = evaluation_ ? eval_captures_ : 0;
  c.eval_capture_rate =
      c.eval_rounds == 0 ? 0.0 : static_cast<double>(c.eval_captures) / c.eval_rounds;
  return c;
}

}  // namespace pursuit::world
