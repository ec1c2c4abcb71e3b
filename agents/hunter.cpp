#include "agents/hunter.hpp"

#include <cmath>

#include "bus/geometry.hpp"
#include "bus/portable_math.hpp"

namespace pursuit::agents {
namespace {

// This chaser's own sighting of the escapee, if any.
const bus::Percept* own_sighting(const bus::Observation& obs) {
  for (int i = 0; i < obs.percept_count; ++i) {
    const bus::Percept& p = obs.percepts[i];
    if (p.role == bus::Role::kEscapee || p.id == bus::kEscapeeId) return &p;
  }
  return nullptr;
}

// The nearest teammate, first of equals, by squared distance.
struct NearestTeammate {
  int index = -1;
  bus::Point position;
  double d2 = 0.0;

  void offer(int i, bus::Point from, bus::Point p) {
    const double dx = from.x - p.x;
    const double dy = from.y - p.y;
    const double d2_new = dx * dx + dy * dy;
    if (index >= 0 && !(d2_new < d2)) return;
    index = i;
    position = p;
    d2 = d2_new;
  }
};

}  // namespace

RewardFacts reward_facts(const PreviousCycle& prev, const bus::Observation& obs, bool sees,
                         bool distance_known, double distance) {
  RewardFacts rf;
  rf.wall_contact = obs.wall_contact;
  rf.teammate_contact = obs.teammate_contact;
  rf.saw_target_before = prev.seen;
  rf.sees_target = sees;
  rf.distance_known_before = prev.distance_known;
  rf.distance_before = prev.distance;
  rf.distance_known = distance_known;
  rf.distance = distance;
  return rf;
}

Hunter::Hunter(const ChaserParams& params, int32_t id, int chasers, uint64_t seed, QTable* table)
    : params_(params),
      readings_(params.readings()),
      id_(id),
      discretizer_(StateLayout::from(params)),
      actions_(params.advanced),
      learner_(table, params, id, seed),
      macro_(HuntingParams::from(params)),
      estimate_(params.cooperation.escapee_memory_cycles),
      formation_(readings_.formation) {
  for (int32_t j = 1; j <= chasers && mate_count_ < bus::kMaxChasers; ++j) {
    if (j == id) continue;
    mate_ids_[static_cast<std::size_t>(mate_count_)] = j;
    forecasts_[static_cast<std::size_t>(mate_count_)] = TeammateForecast(params.cooperation);
    mate_count_++;
  }
}

void Hunter::begin_round(uint64_t stream_round, bool evaluation) {
  learner_.begin_round(stream_round, evaluation);
  macro_.cancel();
  estimate_.reset();
  formation_.reset();
  for (int i = 0; i < mate_count_; ++i) forecasts_[static_cast<std::size_t>(i)].reset();
  prev_ = PreviousCycle{};
}

HunterStep Hunter::step(const bus::Observation& o, const HeldReports& reports) {
  HunterStep out;
  const bus::Percept* seen = own_sighting(o);

  // Fuse the escapee and place every teammate: its report, else its forecast.
  estimate_.begin_cycle(o.cycle);
  if (seen) estimate_.add_own(o.pose, seen->distance, seen->angle);
  bus::Point* const chasers = team_.data();  // only the first chaser_count are this cycle's
  int chaser_count = 0;
  chasers[chaser_count++] = bus::position(o.pose);
  NearestTeammate nearest;
  for (int i = 0; i < mate_count_; ++i) {
    TeammateForecast& forecast = forecasts_[static_cast<std::size_t>(i)];
    const bus::TeamReport* report = reports.by_mate[static_cast<std::size_t>(i)];
    bus::Point p;
    if (report != nullptr) {
      forecast.update(o.cycle, report->pose, report->speed);
      estimate_.add_report(*report);
      p = bus::position(report->pose);
    } else if (forecast.has_track()) {
      p = bus::position(forecast.predict(o.cycle));
    } else {
      continue;
    }
    chasers[chaser_count++] = p;
    nearest.offer(i, bus::position(o.pose), p);
  }
  const double nearest_speed =
      nearest.index >= 0 ? forecasts_[static_cast<std::size_t>(nearest.index)].expected_speed() : 0.0;
  const bus::Point nearest_position = nearest.position;
  const EscapeeFix fix = estimate_.fuse();
  out.estimate_known = fix.known;
  out.estimate = fix.position;
  out.nearest = nearest.index;
  out.nearest_position = nearest_position;
  out.nearest_forecast = nearest.index >= 0 && reports.by_mate[static_cast<std::size_t>(nearest.index)] == nullptr;

  // The state.
  StateFacts f;
  f.own_position = bus::position(o.pose);
  f.wall_distance = o.wall_distance;
  f.wall_angle = o.wall_angle;
  if (seen) {
    f.target = TargetKnowledge::kSeen;
    f.target_distance = seen->distance;
    f.target_angle = seen->angle;
  } else if (fix.known) {
    const bus::Polar rel = estimate_.relative_to(o.pose);
    f.target = TargetKnowledge::kReported;
    f.target_distance = rel.distance;
    f.target_angle = rel.angle;
  }
  if (nearest.index >= 0) {
    const TeammateForecast& mate = forecasts_[static_cast<std::size_t>(nearest.index)];
    const bus::Polar rel = bus::to_polar(o.pose, nearest_position);
    f.mate_known = true;
    f.mate_distance = rel.distance;
    f.mate_angle = rel.angle;
    if (fix.known && mate.has_track()) {
      const double bearing =
          bus::pmath::atan2(fix.position.y - nearest_position.y, fix.position.x - nearest_position.x);
      f.mate_heading_known = true;
      f.mate_heading_offset = bus::wrap_angle(mate.expected_heading(o.cycle) - bearing);
    }
    f.mate_speed_known = mate.has_track();
    f.mate_speed = nearest_speed;
  }
  if (fix.known) {
    f.target_position_known = true;
    f.target_position = fix.position;
    if (params_.state_spread && chaser_count > 1) {
      f.slot_known = true;
      f.slot_offset = slot_offset(chasers[0], chasers + 1, chaser_count - 1, fix.position);
    }
  }
  const uint32_t state = discretizer_.index(f);
  const bool known = f.target != TargetKnowledge::kUnknown;
  const uint32_t mask = actions_.mask(known);

  // The reward of the previous move (Table 1 plus the formation term), fed to the pending decision.
  const double formation =
      formation_.update(o.cycle, chasers, chaser_count, fix.known, fix.position);
  if (prev_.valid && learner_.pending()) {
    out.rewarded = true;
    out.reward = reward_items(reward_facts(prev_, o, seen != nullptr, known, f.target_distance),
                              params_, readings_);
    out.formation =
        params_.cooperation.use_formation ? params_.cooperation.formation_weight * formation : 0.0;
    learner_.reward(out.reward.total() + out.formation);
  }
  prev_ = PreviousCycle{true, seen != nullptr, known, f.target_distance};

  // A running macro goes on; else learn from the decision that ended and make a new one.
  MacroInput in;
  in.pose = o.pose;
  in.target_known = fix.known;
  in.target = fix.position;
  in.target_fresh = seen != nullptr || fix.source == EstimateSource::kSelf ||
                    fix.source == EstimateSource::kTeammate;
  in.velocity_known = estimate_.velocity(&in.velocity);
  in.last_known = estimate_.last_fix(&in.last_position);
  if (macro_.active() && macro_.next(in, &out.step)) return out;
  if (learner_.pending()) learner_.complete(state, mask);
  const uint32_t action = learner_.decide(state, mask);
  out.decided = true;
  out.state = state;
  out.action = action;
  if (ActionSet::is_macro(action)) {
    macro_.start(action, in);
    if (!macro_.next(in, &out.step)) out.step = ChaserStep{};
  } else {
    out.step = {static_cast<bus::Move>(action), 0.0};
  }
  return out;
}

HunterStep Hunter::end_round(const bus::Observation* obs, bool captured, int32_t captor) {
  HunterStep out;
  RewardFacts rf;
  if (obs) {
    const bus::Percept* seen = own_sighting(*obs);
    estimate_.begin_cycle(obs->cycle);
    if (seen) estimate_.add_own(obs->pose, seen->distance, seen->angle);
    const EscapeeFix fix = estimate_.fuse();
    rf = reward_facts(prev_, *obs, seen != nullptr, seen != nullptr || fix.known,
                      seen ? seen->distance : estimate_.relative_to(obs->pose).distance);
  }
  rf.captured = captured;
  rf.self_captor = captured && captor == id_;
  if (learner_.pending()) {
    out.rewarded = true;
    out.reward = reward_items(rf, params_, readings_);
    out.formation = 0.0;
    learner_.reward(out.reward.total());
  }
  learner_.terminal();
  macro_.cancel();
  return out;
}

}  // namespace pursuit::agents
