#pragma once
// Teammate behaviour forecast (Section IV.A): a Kalman filter per teammate, fed by its TeamReports
// (global pose and speed), that predicts where it is and where it heads when a report is missing or
// late, and gives the learner the nearest teammate's expected heading and speed.
//
// Model: the world moves a robot once per cycle, turn first, then by its speed along its heading
// or at an angle to it (backward, the diagonal backward moves). The filter's state per cycle is
// (x, y, vx, vy, heading, turn rate): v is the displacement of the last move, and a step assumes
// the move goes on, turning its displacement with the heading (a coordinated turn):
//   v' = R(turn) v,  x' = x + v',  heading' = heading + turn,  turn' = damping * turn.
// Velocity as a vector, not speed along the heading, because a report's speed belongs to the move
// that led to its pose and says nothing of a diagonal move's direction; positions do. The
// measurement (x, y, heading) is linear; the step is not. The covariance is that of the step
// linearized about a straight track, three 2-state filters (teammate_forecast.cpp says why).
// Time is counted in cycles, never in wall time.

#include <array>
#include <cstdint>

#include "agents/cooperation_params.hpp"
#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// Running statistics of forecast errors (distance between predicted and reported position).
struct ForecastErrorStats {
  uint64_t count = 0;
  double sum = 0.0;
  double sum_sq = 0.0;
  double max = 0.0;

  /// Adds one error.
  void add(double error);
  /// Adds every error of `other` (to sum over teammates or chasers for the run summary).
  void merge(const ForecastErrorStats& other);
  /// Mean error (0 when empty).
  double mean() const;
  /// Root mean square error (0 when empty).
  double rms() const;
};

/// One teammate's forecast (construct one per teammate; reset() at each round).
class TeammateForecast {
 public:
  /// A filter with the noise levels of `params`.
  explicit TeammateForecast(const CooperationParams& params = {});

  /// Forgets the track (new round); keeps the error statistics.
  void reset();
  /// Takes the teammate's report of cycle `cycle`. Before correcting, the prediction for `cycle`
  /// is compared with the reported position and the error counted (in gap_error_stats() too when
  /// at least one report was missed). Returns false (nothing changed) for a report that is not
  /// finite or not after the last one taken.
  /// `speed` (signed, of the move that led to `pose`) seeds the velocity of a new track only.
  bool update(uint32_t cycle, const bus::Pose& pose, double speed);
  /// The teammate's predicted pose at `cycle` (no mutation). At or before the last report's cycle:
  /// the filtered pose of that report. Without a track: a zero pose (check has_track()).
  bus::Pose predict(uint32_t cycle) const;
  /// True once a report was taken this round.
  bool has_track() const { return has_track_; }
  /// Cycle of the last report taken.
  uint32_t last_cycle() const { return last_cycle_; }

  /// Expected velocity (units per cycle, global frame) of the move made in cycle `cycle` (i.e. the
  /// step from `cycle` to `cycle + 1`): where the teammate is heading.
  bus::Point expected_velocity(uint32_t cycle) const;
  /// Expected heading after the move of cycle `cycle` (radians, global, wrapped).
  double expected_heading(uint32_t cycle) const;
  /// Current speed estimate (units per cycle; negative when travelling backward of the heading).
  double expected_speed() const;
  /// Current turn rate estimate (radians per cycle).
  double turn_rate() const;
  /// Current direction of travel relative to the heading (0 forward, pi backward, about +-3pi/4
  /// for left-back and right-back; 0 when standing).
  double travel_angle() const;

  /// Errors of every prediction compared with a report (one-step and across gaps).
  const ForecastErrorStats& error_stats() const { return errors_; }
  /// Errors of predictions across at least one missing report only.
  const ForecastErrorStats& gap_error_stats() const { return gap_errors_; }
  /// Clears both statistics.
  void clear_stats();

  /// Symmetric covariance of a (value, rate) pair: [[vv, vr], [vr, rr]].
  struct Pair {
    double vv = 0.0;
    double vr = 0.0;
    double rr = 0.0;
  };

 private:
  using State = std::array<double, 6>;  // x, y, vx, vy, heading, turn
  State step(const State& s) const;
  State step(const State& s, double cos_turn, double sin_turn) const;
  void propagate(State* s, uint32_t steps) const;

  double velocity_noise_;
  double turn_noise_;
  double position_noise_;
  double heading_noise_;
  double damping_;

  bool has_track_ = false;
  uint32_t last_cycle_ = 0;
  State x_{};
  Pair position_cov_;  // of (x, vx) and of (y, vy)
  Pair heading_cov_;   // of (heading, turn)
  ForecastErrorStats errors_;
  ForecastErrorStats gap_errors_;
};

}  // namespace pursuit::agents
