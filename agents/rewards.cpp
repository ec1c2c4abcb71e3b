#include "agents/rewards.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::agents {

double RewardItems::total() const {
  return hit_wall + hit_wall_repeated + wall_freed + hit_teammate + hit_teammate_repeated +
         teammate_freed + lost_target + found_target + closer + seize + team_victory;
}

RewardItems reward_items(const RewardFacts& f, const ChaserParams& p, const ChaserReadings& readings) {
  RewardItems r;
  switch (f.wall_contact) {
    case bus::Contact::kFirst: r.hit_wall = p.hit_wall; break;
    case bus::Contact::kRepeated: r.hit_wall_repeated = p.hit_wall_repeated; break;
    case bus::Contact::kFreed: r.wall_freed = p.wall_freed; break;
    default: break;
  }
  switch (f.teammate_contact) {
    case bus::Contact::kFirst: r.hit_teammate = p.hit_teammate; break;
    case bus::Contact::kRepeated: r.hit_teammate_repeated = p.hit_teammate_repeated; break;
    case bus::Contact::kFreed: r.teammate_freed = p.teammate_freed; break;
    default: break;
  }
  if (f.saw_target_before && !f.sees_target) r.lost_target = p.lost_target;
  if (!f.saw_target_before && f.sees_target) r.found_target = p.found_target;
  if (readings.close == CloseReading::kProximity) {
    // "Maximum distance - ... distance": paid every cycle the distance is known, more the closer.
    if (f.distance_known && std::isfinite(f.distance)) {
      r.closer = p.closer * std::max(0.0, p.close_max_distance - f.distance);
    }
  } else if (f.distance_known_before && f.distance_known && std::isfinite(f.distance_before) &&
             std::isfinite(f.distance)) {
    r.closer = p.closer * (f.distance_before - f.distance);
  }
  if (f.captured) {
    if (f.self_captor) {
      r.seize = p.seize;
    } else if (f.distance_known && std::isfinite(f.distance)) {
      r.team_victory = readings.team_victory == TeamVictoryReading::kLiteral
                           ? p.team_victory * f.distance
                           : std::max(0.0, p.team_victory_max - p.team_victory * f.distance);
    }
  }
  return r;
}

}  // namespace pursuit::agents
