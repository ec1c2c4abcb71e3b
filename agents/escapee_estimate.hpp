#pragma once
// Where the escapee is, for one chaser, this cycle: its own sighting and its teammates' reports
// (the paper's ON_MESSAGE: the reporter's global pose plus the escapee's distance and angle in the
// reporter's frame) fused into one global position with an age and a source.
//
// Use per cycle: begin_cycle(cycle); add_own(...) if this chaser sees the escapee; add_teammate(...)
// for each report taken; then fuse(). Rules: a sighting of this cycle beats an older one; at equal
// age the chaser's own sighting wins; several teammates' sightings of the same age are averaged
// (they see the same robot, so averaging only smooths sensing noise). With no sighting this cycle
// the last fix is held, as a stale prediction, for at most escapee_memory_cycles.

#include <cstdint>

#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// Where a fused escapee position came from.
enum class EstimateSource : uint8_t {
  kNone = 0,        // unknown: never seen this round, or the last fix is too old
  kSelf = 1,        // this chaser's own far or near field, this cycle
  kTeammate = 2,    // teammates' reports (averaged), this cycle
  kPrediction = 3,  // no sighting this cycle: the last fix held (age > 0)
};

/// The fused escapee position of one cycle.
struct EscapeeFix {
  bool known = false;
  bus::Point position;  // global
  uint32_t age = 0;     // cycles since the sighting it rests on (0 = this cycle)
  EstimateSource source = EstimateSource::kNone;
  int sightings = 0;    // sightings averaged into position (teammates) or 1
};

/// Fuses escapee sightings into one global position per cycle; one per chaser, reset per round.
class EscapeeEstimate {
 public:
  /// `memory_cycles`: how long the last fix is held without a new sighting.
  explicit EscapeeEstimate(uint32_t memory_cycles = 10, double velocity_smoothing = 0.5);

  /// Forgets everything (new round).
  void reset();
  /// Starts fusing for `cycle` (cycles only go forward within a round).
  void begin_cycle(uint32_t cycle);
  /// This chaser sees the escapee at (distance, angle) in its own frame, from pose `self`.
  void add_own(const bus::Pose& self, double distance, double angle);
  /// A teammate's report: it saw the escapee at (distance, angle) in its frame from pose
  /// `reporter`, at `report_cycle` (the current cycle, or older for a late report). Ignored if
  /// not finite or from the future.
  void add_teammate(uint32_t report_cycle, const bus::Pose& reporter, double distance,
                    double angle);
  /// Convenience: add_teammate from a TeamReport (ignored when it did not see the escapee).
  void add_report(const bus::TeamReport& report);
  /// The fused position for the current cycle; also remembered as the last fix.
  EscapeeFix fuse();
  /// The latest fuse() result.
  const EscapeeFix& current() const { return current_; }
  /// The fused position in the frame of a robot at `self` (distance, angle); {0, 0} if unknown.
  bus::Polar relative_to(const bus::Pose& self) const;
  /// The escapee's velocity (units per cycle, global), estimated from successive fixes of this
  /// round: the displacement between two fixes over the cycles between them, smoothed
  /// exponentially (weight velocity_smoothing on the newest). False until two fixes at most
  /// memory_cycles apart exist, and once the newest fix is older than memory_cycles.
  bool velocity(bus::Point* v) const;
  /// Where the escapee was last fixed this round, however long ago (searching turns toward it).
  bool last_fix(bus::Point* p) const;

 private:
  uint32_t memory_cycles_;
  double velocity_smoothing_;
  bool has_velocity_ = false;
  bus::Point velocity_;
  uint32_t cycle_ = 0;
  bool own_ = false;
  bus::Point own_position_;
  uint32_t team_age_ = 0;  // age of the freshest teammate sightings taken this cycle
  int team_count_ = 0;
  bus::Point team_sum_;
  bool has_fix_ = false;  // a sighting was fused this round
  bus::Point fix_position_;
  uint32_t fix_cycle_ = 0;  // cycle the held fix was seen at
  EscapeeFix current_;
};

}  // namespace pursuit::agents
