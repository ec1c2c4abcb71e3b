#pragma once
// Scenario builders for the escapee and cooperation tests: observations made from global poses
// with a simple model of the paper's view fields, and synthetic teammate tracks.

#include <cstdint>
#include <string>
#include <vector>

#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::coop_test {

/// The paper's view fields: a far-field fan of +-half_angle out to far_range, a near-field circle.
struct ViewFields {
  double far_range = 200.0;
  double far_half_angle = bus::kPi / 4.0;
  double near_range = 50.0;
};

/// The escapee's observation at `escapee` with the chasers at `chasers` (ids 1..n): only chasers
/// inside its far or near field become percepts. Walls are far away unless the caller sets them.
bus::Observation escapee_observation(const bus::Pose& escapee, const std::vector<bus::Pose>& chasers,
                                     const ViewFields& fields = {}, uint32_t round = 1,
                                     uint32_t cycle = 0, uint64_t experiment_id = 0);

/// One reported sample of a synthetic teammate track.
struct TrackPoint {
  uint32_t cycle = 0;
  bus::Pose pose;
  double speed = 0.0;
};

/// A track moved as the world moves a robot: each cycle turn by `turn`, then go `speed` (signed)
/// along the new heading + `slip`. Returns cycles 0..cycles-1 starting at `start`.
std::vector<TrackPoint> ctrv_track(const bus::Pose& start, double speed, double turn,
                                   uint32_t cycles, double slip = 0.0);

/// One of the world's chaser moves as (reported signed speed, turn, slip): forward 5, stop, turn
/// in place +-30 degrees, backward 2.5, left-back/right-back 2.5 at +-135 degrees to the heading.
struct ChaserKinematics {
  double speed = 0.0;
  double turn = 0.0;
  double slip = 0.0;
};
/// The kinematics of bus::Move `move` (0..6, the Simple Action Set) with the world's defaults.
ChaserKinematics chaser_move(int move);

}  // namespace pursuit::coop_test

namespace pursuit::coop_test {

/// A params visitor that records every key and whether each default lies in its [min, max].
struct KeyRecorder {
  std::vector<std::string> keys;
  std::vector<std::string> out_of_range;

  template <class T>
  void operator()(const char* key, T& /*field*/, const char* /*help*/) {
    keys.emplace_back(key);
  }
  template <class T, class L>
  void operator()(const char* key, T& field, const char* /*help*/, L min, L max) {
    keys.emplace_back(key);
    if (!(field >= static_cast<T>(min) && field <= static_cast<T>(max))) out_of_range.emplace_back(key);
  }
  /// Keys recorded more than once.
  std::vector<std::string> duplicates() const;
};

}  // namespace pursuit::coop_test
