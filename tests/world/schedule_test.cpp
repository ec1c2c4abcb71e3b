#include "world/schedule.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pursuit::world {
namespace {

WorldRunParams run_of(uint32_t rounds, uint32_t eval_rounds, std::string checkpoints) {
  WorldRunParams run;
  run.rounds = rounds;
  run.eval_rounds = eval_rounds;
  run.checkpoints = std::move(checkpoints);
  return run;
}

// Ends the round being played, undisturbed, after 10 cycles.
ScheduleStep play(RunSchedule& s, bool captured) { return s.end_round(captured, 10, false, false); }

// `step` completed the checkpoint after training round `round` with these counts and rates.
void expect_checkpoint(const ScheduleStep& step, uint32_t round, uint32_t train_window,
                       double train_rate, uint32_t eval_rounds, uint32_t eval_captures,
                       double eval_rate) {
  ASSERT_TRUE(step.checkpoint) << "no checkpoint at " << round;
  const CheckpointResult& c = *step.checkpoint;
  EXPECT_EQ(c.round, round);
  EXPECT_EQ(c.train_window, train_window) << "checkpoint " << round;
  EXPECT_DOUBLE_EQ(c.train_capture_rate, train_rate) << "checkpoint " << round;
  EXPECT_EQ(c.eval_rounds, eval_rounds) << "checkpoint " << round;
  EXPECT_EQ(c.eval_captures, eval_captures) << "checkpoint " << round;
  EXPECT_DOUBLE_EQ(c.eval_capture_rate, eval_rate) << "checkpoint " << round;
}

TEST(ScheduleTest, EvaluationFollowsEachConfiguredCheckpoint) {
  RunSchedule s(run_of(6, 2, "2,5"));
  // Training rounds 1 and 2; the checkpoint at 2 starts evaluation, not a result yet.
  EXPECT_FALSE(s.evaluation());
  EXPECT_EQ(s.training_round(), 1u);
  ScheduleStep step = play(s, true);
  EXPECT_FALSE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_EQ(s.training_round(), 2u);
  step = play(s, false);
  EXPECT_TRUE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_FALSE(step.last);
  // Evaluation 0 and 1 at checkpoint 2.
  EXPECT_TRUE(s.evaluation());
  EXPECT_EQ(s.training_round(), 2u);
  EXPECT_EQ(s.eval_index(), 0u);
  step = play(s, true);
  EXPECT_TRUE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_EQ(s.eval_index(), 1u);
  EXPECT_EQ(s.training_round(), 2u);
  step = play(s, false);
  EXPECT_FALSE(step.evaluation_next);
  expect_checkpoint(step, 2u, 2u, 0.5, 2u, 1u, 0.5);
  // Training goes on at round 3; evaluation leaves the training counts alone.
  EXPECT_FALSE(s.evaluation());
  EXPECT_EQ(s.training_round(), 3u);
  EXPECT_EQ(s.eval_index(), 0u);
  EXPECT_EQ(s.train_stats().rounds, 2u);
  EXPECT_EQ(s.train_stats().captures, 1u);
  EXPECT_EQ(s.eval_rounds(), 2u);
  EXPECT_EQ(s.eval_captures(), 1u);
  play(s, true);
  play(s, true);
  step = play(s, true);  // round 5: the second checkpoint, its evaluation starts at index 0
  EXPECT_TRUE(step.evaluation_next);
  EXPECT_EQ(s.training_round(), 5u);
  EXPECT_EQ(s.eval_index(), 0u);
  play(s, true);
  step = play(s, true);
  expect_checkpoint(step, 5u, 5u, 0.8, 2u, 2u, 1.0);
  EXPECT_EQ(s.eval_rounds(), 4u);
  EXPECT_EQ(s.eval_captures(), 3u);
}

TEST(ScheduleTest, CheckpointWithoutEvaluationRoundsCompletesOnItsTrainingRound) {
  RunSchedule s(run_of(4, 0, "1,3"));
  ScheduleStep step = play(s, true);
  EXPECT_FALSE(step.evaluation_next);
  expect_checkpoint(step, 1u, 1u, 1.0, 0u, 0u, 0.0);
  EXPECT_FALSE(play(s, false).checkpoint);
  step = play(s, false);
  expect_checkpoint(step, 3u, 3u, 1.0 / 3.0, 0u, 0u, 0.0);
  EXPECT_FALSE(s.evaluation());
  EXPECT_EQ(s.training_round(), 4u);
  EXPECT_EQ(s.eval_rounds(), 0u);
}

TEST(ScheduleTest, TrainRateTrailsTheLastHundredTrainingRounds) {
  // Captured in rounds 1-50 and 201-250 only.
  RunSchedule s(run_of(250, 0, "50,100,120,250"));
  std::vector<CheckpointResult> seen;
  for (uint32_t round = 1; round <= 250; ++round) {
    const ScheduleStep step = play(s, round <= 50 || round > 200);
    if (step.checkpoint) seen.push_back(*step.checkpoint);
  }
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].round, 50u);  // fewer than 100 done: all of them
  EXPECT_EQ(seen[0].train_window, 50u);
  EXPECT_DOUBLE_EQ(seen[0].train_capture_rate, 1.0);
  EXPECT_EQ(seen[1].round, 100u);
  EXPECT_EQ(seen[1].train_window, 100u);
  EXPECT_DOUBLE_EQ(seen[1].train_capture_rate, 0.5);
  EXPECT_EQ(seen[2].round, 120u);  // rounds 21-120: 30 captures
  EXPECT_EQ(seen[2].train_window, 100u);
  EXPECT_DOUBLE_EQ(seen[2].train_capture_rate, 0.3);
  EXPECT_EQ(seen[3].round, 250u);  // rounds 151-250
  EXPECT_EQ(seen[3].train_window, 100u);
  EXPECT_DOUBLE_EQ(seen[3].train_capture_rate, 0.5);
  EXPECT_EQ(s.train_stats().rounds, 250u);
  EXPECT_EQ(s.train_stats().captures, 100u);
  EXPECT_DOUBLE_EQ(s.train_stats().capture_rate(), 0.4);
}

TEST(ScheduleTest, DegradedTrainingRoundIsPlayedAgainAndCountsNowhere) {
  RunSchedule s(run_of(3, 1, "2"));
  play(s, true);
  ASSERT_EQ(s.training_round(), 2u);
  // Round 2 (the checkpoint round) degraded, captured or not: no checkpoint, no evaluation.
  ScheduleStep step = s.end_round(true, 7, true, false);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_FALSE(step.evaluation_next);
  EXPECT_FALSE(step.last);
  EXPECT_EQ(s.degraded_rounds(), 1u);
  EXPECT_EQ(s.training_round(), 2u);
  EXPECT_EQ(s.training_done(), 1u);
  EXPECT_EQ(s.train_stats().rounds, 1u);
  EXPECT_EQ(s.train_stats().captures, 1u);
  EXPECT_EQ(s.train_stats().last_capture_cycles, 10u);
  // Played again, it reaches the checkpoint; the degraded round is not in the window.
  step = s.end_round(false, 30, false, false);
  EXPECT_TRUE(step.evaluation_next);
  EXPECT_EQ(s.training_done(), 2u);
  step = play(s, true);
  expect_checkpoint(step, 2u, 2u, 0.5, 1u, 1u, 1.0);
}

TEST(ScheduleTest, DegradedEvaluationRoundKeepsItsIndex) {
  RunSchedule s(run_of(2, 3, "1"));
  play(s, false);
  play(s, true);  // eval 0
  ASSERT_TRUE(s.evaluation());
  ASSERT_EQ(s.eval_index(), 1u);
  ScheduleStep step = s.end_round(true, 5, true, false);
  EXPECT_TRUE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_TRUE(s.evaluation());
  EXPECT_EQ(s.eval_index(), 1u);
  EXPECT_EQ(s.training_round(), 1u);
  EXPECT_EQ(s.eval_rounds(), 1u);
  EXPECT_EQ(s.eval_captures(), 1u);
  EXPECT_EQ(s.degraded_rounds(), 1u);
  play(s, false);  // eval 1, again
  step = play(s, false);
  expect_checkpoint(step, 1u, 1u, 0.0, 3u, 1u, 1.0 / 3.0);
  EXPECT_EQ(s.training_round(), 2u);
}

TEST(ScheduleTest, StopDuringTrainingEndsTheRunAndCountsTheRound) {
  RunSchedule s(run_of(10, 2, "3"));
  play(s, true);
  ScheduleStep step = s.end_round(false, 4, false, true);
  EXPECT_TRUE(step.last);
  EXPECT_FALSE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_EQ(s.train_stats().rounds, 2u);
}

TEST(ScheduleTest, StopOnACheckpointRoundRecordsItWithoutEvaluation) {
  RunSchedule s(run_of(10, 2, "2"));
  play(s, true);
  const ScheduleStep step = s.end_round(true, 4, false, true);
  EXPECT_TRUE(step.last);
  EXPECT_FALSE(step.evaluation_next);
  expect_checkpoint(step, 2u, 2u, 1.0, 0u, 0u, 0.0);
}

TEST(ScheduleTest, StopDuringEvaluationRecordsThePartialCheckpoint) {
  RunSchedule s(run_of(10, 5, "1"));
  play(s, true);
  play(s, true);  // eval 0
  const ScheduleStep step = s.end_round(false, 4, false, true);  // eval 1, stopped
  EXPECT_TRUE(step.last);
  EXPECT_FALSE(step.evaluation_next);
  expect_checkpoint(step, 1u, 1u, 1.0, 2u, 1u, 0.5);
  EXPECT_EQ(s.eval_rounds(), 2u);
}

TEST(ScheduleTest, StopInADegradedEvaluationRoundRecordsNoCheckpoint) {
  // The degraded round counts nowhere, and no evaluation follows to complete the checkpoint.
  RunSchedule s(run_of(10, 5, "1"));
  play(s, true);
  play(s, true);  // eval 0
  const ScheduleStep step = s.end_round(true, 4, true, true);
  EXPECT_TRUE(step.last);
  EXPECT_FALSE(step.evaluation_next);
  EXPECT_FALSE(step.checkpoint);
  EXPECT_EQ(s.eval_rounds(), 1u);
  EXPECT_EQ(s.degraded_rounds(), 1u);
}

TEST(ScheduleTest, LastRoundIsTheFinalTrainingRoundOrItsEvaluation) {
  RunSchedule with_eval(run_of(2, 2, "2,10"));
  EXPECT_FALSE(play(with_eval, true).last);
  EXPECT_FALSE(play(with_eval, true).last);  // training done, but its evaluation follows
  EXPECT_FALSE(play(with_eval, true).last);
  ScheduleStep step = play(with_eval, true);
  EXPECT_TRUE(step.last);
  EXPECT_TRUE(step.checkpoint);

  // The final training round is no checkpoint: it is the last.
  RunSchedule without(run_of(2, 2, "1"));
  EXPECT_FALSE(play(without, true).last);  // checkpoint 1
  EXPECT_FALSE(play(without, true).last);
  EXPECT_FALSE(play(without, true).last);  // its last evaluation round: training goes on
  step = play(without, false);
  EXPECT_TRUE(step.last);
  EXPECT_FALSE(step.checkpoint);

  // A degraded final round is played again.
  RunSchedule degraded(run_of(1, 0, ""));
  EXPECT_FALSE(degraded.end_round(true, 3, true, false).last);
  EXPECT_TRUE(play(degraded, true).last);
}

}  // namespace
}  // namespace pursuit::world
