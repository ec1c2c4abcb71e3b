#pragma once
// Formation control (Section IV.B): the artificial-potential "joint force" on the escapee and the
// immediate reward for its change. Each chaser pulls the escapee with a unit force along the line
// from the escapee to it; F = |sum_i (cos theta_i, sin theta_i)|. F = 0 when the chasers are evenly
// spaced around the escapee (the paper's garbled "theta_i = 2 pi / r": theta_i = theta_0 + 2 pi i/n),
// F = n when they are all on one side on one line. r = 2 (1 / (1 + e^dF) - 1/2), dF = F(t) - F(t-1):
// r > 0 when the chasers spread out around the escapee, r < 0 when they bunch up.

#include <cstdint>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"

namespace pursuit::agents {

/// The joint force F >= 0 of `n` chasers at `chasers` on the escapee at `escapee`. A chaser exactly
/// on the escapee has no direction and adds nothing.
double formation_force(const bus::Point* chasers, int n, bus::Point escapee);

/// The immediate formation reward 2 (1 / (1 + e^delta_force) - 1/2), in (-1, 1); the learner
/// multiplies it by CooperationParams::formation_weight.
double formation_reward(double delta_force);

/// The signed angle (CCW positive, around the escapee) from chaser `self`'s bearing to its evenly
/// spread slot: the middle of the widest angular gap between the `n` teammates `others` as seen
/// from the escapee (opposite the one teammate when n = 1). 0 when n = 0 or nothing has a bearing.
double slot_offset(bus::Point self, const bus::Point* others, int n, bus::Point escapee);

/// Per-round tracker of the formation reward: each cycle, from the chaser's best estimate of every
/// chaser's position (chasers[0] is this chaser's own; then teammates' reports or forecasts) and
/// the escapee estimate, returns r under its reading (FormationReading):
/// - kTeam: formation_reward(F(t) - F(t-1)), the whole team's change (the original reading);
/// - kOwn: formation_reward(F(t) - F'), F' the force with this chaser back where it was last cycle
///   and the teammates where they are now: the change this chaser's own move made;
/// - kSlot: formation_reward(|s(t)| - |s'|), s = slot_offset, s' the offset from last cycle's own
///   position against the teammates' present ones: whether its move brought it nearer its slot.
class FormationTracker {
 public:
  /// A tracker for `reading`.
  explicit FormationTracker(FormationReading reading = FormationReading::kTeam)
      : reading_(reading) {}
  /// Forgets the previous F (new round).
  void reset();
  /// This cycle's reward: 0 when the escapee is unknown (which also forgets F, so the next known
  /// cycle starts afresh), at the first cycle with a known escapee, or when the number of chasers
  /// changed; else the reading's reward.
  double update(uint32_t cycle, const bus::Point* chasers, int n, bool escapee_known,
                bus::Point escapee);
  /// F of the latest update with a known escapee (valid when has_force()).
  double force() const { return force_; }
  /// True if the latest update had a known escapee.
  bool has_force() const { return has_force_; }
  /// slot_offset of the latest update under the kSlot reading (0 otherwise, and without a known
  /// escapee or teammates).
  double slot() const { return slot_; }

 private:
  FormationReading reading_;
  bool has_force_ = false;
  double force_ = 0.0;
  double slot_ = 0.0;
  bus::Point self_;  // own position at the latest update with a known escapee
  int n_ = 0;
  uint32_t cycle_ = 0;
};

}  // namespace pursuit::agents
