#pragma once
// The chaser's action set (the paper's Section III.A): the seven simple moves, and with the
// Advanced Action Set two macro-actions (options in SMDP terms) that run over several decision
// cycles: HUNTING goes along the escapee's direction for macro_length cycles, SEARCHING turns the
// head for up to macro_length cycles and ends early once the escapee is seen or reported.

#include <cstdint>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// Action indices 0..6 are the simple moves (bus::Move); the macros follow.
constexpr uint32_t kHunting = 7;
constexpr uint32_t kSearching = 8;
constexpr uint32_t kMaxActions = 9;

/// Which actions exist and which are available in a state.
class ActionSet {
 public:
  /// The simple set, plus hunting and searching when `advanced`.
  explicit ActionSet(bool advanced) : advanced_(advanced) {}

  /// 7 or 9.
  uint32_t count() const {
    return advanced_ ? kMaxActions : static_cast<uint32_t>(bus::kSimpleMoveCount);
  }
  /// True for hunting and searching.
  static bool is_macro(uint32_t action) { return action == kHunting || action == kSearching; }
  /// Bit a set when action a may be chosen: hunting needs the escapee's position known (seen or
  /// reported), searching needs it unknown; simple moves are always available.
  uint32_t mask(bool target_known) const;
  /// A short name for logs and tests ("forward", ..., "hunting", "searching").
  static const char* name(uint32_t action);

 private:
  bool advanced_ = true;
};

/// What a macro needs to know each cycle.
struct MacroInput {
  bus::Pose pose;             // own global pose
  bool target_known = false;  // a position of the escapee exists (possibly from an earlier cycle)
  bus::Point target;          // its latest known global position
  bool target_fresh = false;  // seen by this chaser or reported by a teammate this cycle
  bool velocity_known = false;  // the escapee's velocity estimate exists
  bus::Point velocity;          // units per cycle, global
  bool last_known = false;      // the escapee was fixed at some time this round
  bus::Point last_position;     // where (searching turns toward it)
};

/// One cycle's move of a chaser: a simple move, or kSteer with a turn (hunting's steer readings).
struct ChaserStep {
  bus::Move move = bus::Move::kStop;
  double turn = 0.0;  // with kSteer: wanted heading change (the world clamps it to its turn step)
};

/// The geometry of hunting and searching, from ChaserParams.
struct HuntingParams {
  uint32_t macro_length = 5;
  double align = 0.0;           // radians: turn when off by more than this (half a turn step)
  double back_distance = 40.0;  // reverse onto an escapee behind and closer than this
  HuntingReading reading = HuntingReading::kBearing;
  double lead_cycles = 10.0;  // intercept: at most this far ahead
  double own_speed = 5.0;     // intercept: the chaser's speed, for the time to reach the escapee
  SearchReading search = SearchReading::kLastSeen;

  /// Hunting as configured.
  static HuntingParams from(const ChaserParams& params);
};

/// The one simple move hunting makes toward `target` from `pose` (the bearing reading): turn
/// toward its bearing when off by more than `align`, else forward; when it is behind (beyond 135
/// deg) and close, back onto it along the nearest backward direction (backward beyond 157.5 deg,
/// else left-back or right-back).
bus::Move hunting_move(const HuntingParams& params, const bus::Pose& pose,
                       const bus::Point& target);

/// Where hunting aims: the target itself, or for the intercept reading with a known velocity
/// the point the escapee reaches in min(lead_cycles, distance / own_speed) cycles.
bus::Point hunting_aim(const HuntingParams& params, const MacroInput& in);

/// One cycle of hunting under params.reading: hunting_move for kBearing; for kSteer and
/// kIntercept a kSteer toward hunting_aim (turn and move at once), with hunting_move's backing
/// onto a close escapee behind.
ChaserStep hunting_step(const HuntingParams& params, const MacroInput& in);

/// One running macro-action.
class MacroRunner {
 public:
  /// A runner with hunting geometry `params`.
  explicit MacroRunner(const HuntingParams& params) : params_(params) {}

  /// Starts macro `action` (kHunting or kSearching) this cycle; call next() for its first move.
  void start(uint32_t action, const MacroInput& in);
  /// Stops it (round over).
  void cancel() { action_ = 0; }
  /// True while a macro runs.
  bool active() const { return action_ != 0; }
  /// The macro running (kHunting / kSearching), or 0.
  uint32_t action() const { return action_; }
  /// Cycles (moves) made so far.
  uint32_t cycles() const { return cycles_; }
  /// The macro's move for this cycle; false when it has ended (duration reached, or a search found
  /// the escapee), in which case the chaser decides anew this cycle and the runner is idle.
  bool next(const MacroInput& in, ChaserStep* step);

 private:
  HuntingParams params_;
  uint32_t action_ = 0;
  uint32_t cycles_ = 0;
  bool turn_left_ = true;  // searching's turn direction, toward where the escapee was last
};

}  // namespace pursuit::agents
