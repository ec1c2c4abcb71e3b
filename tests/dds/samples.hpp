#pragma once
// Samples of every message type with every field set to a distinct non-default value, and a
// field-by-field comparison that names the first difference (so a field a conversion forgets fails).

#include <gtest/gtest.h>

#include <string>

#include "bus/messages.hpp"
#include "tests/support/domains.hpp"

namespace pursuit::bus::testing {

inline Pose sample_pose(double base) { return Pose{base + 0.25, base + 0.5, -1.25}; }

inline Experiment sample_experiment() {
  return Experiment{0x1234567890ABCDE0ULL, "[world]\narena_width = 100\n# \xc3\xa9 utf-8 too\n"};
}

inline RobotStatus sample_status() {
  RobotStatus m;
  m.experiment_id = 77;
  m.robot_id = 2;
  m.kind = StatusKind::kSaved;
  m.rounds_trained = 123456;
  m.deadline_expiries = 9;
  m.link_count = kMaxLinkCounters;
  for (int i = 0; i < kMaxLinkCounters; ++i) {
    m.links[i] = LinkCounters{static_cast<Topic>(i % kTopicCount), i - 1, 10u + i, 20u + i, 30u + i,
                              40u + i, 50u + i};
  }
  return m;
}

inline Observation sample_observation() {
  Observation m;
  m.experiment_id = 77;
  m.round = 12;
  m.cycle = 345;
  m.robot_id = 2;
  m.pose = sample_pose(1.0);
  m.speed = -0.75;
  m.percept_count = kMaxPercepts;
  for (int i = 0; i < kMaxPercepts; ++i) {
    m.percepts[i] = Percept{i == 0 ? kEscapeeId : i, i == 0 ? Role::kEscapee : Role::kChaser,
                            static_cast<uint8_t>(1 + i % 3), 3.5 + i, -0.125 * i};
  }
  m.wall_distance = 4.5;
  m.wall_angle = 0.375;
  m.wall_ahead = 17.0;
  m.wall_contact = Contact::kRepeated;
  m.teammate_contact = Contact::kFreed;
  m.escapee_contact = true;
  m.round_over = true;
  m.captured = true;
  m.captor = 3;
  m.evaluation = true;
  m.escapee_strategy = 2;
  return m;
}

inline TeamReport sample_report() {
  TeamReport m;
  m.experiment_id = 77;
  m.round = 12;
  m.cycle = 345;
  m.robot_id = 2;
  m.pose = sample_pose(5.0);
  m.speed = 0.5;
  m.escapee_seen = true;
  m.escapee_distance = 12.25;
  m.escapee_angle = -2.5;
  return m;
}

inline Trace sample_trace(int i) {
  Trace t;
  t.reward = -0.75 + i;
  t.estimate_known = true;
  t.estimate_x = 101.5 + i;
  t.estimate_y = 202.25;
  t.mate = 1 + i % kMaxChasers;
  t.mate_forecast = i % 2 == 1;
  t.mate_x = 33.125;
  t.mate_y = 44.0 + i;
  t.reports = static_cast<uint16_t>(0x0005 + i);
  t.reports_lost = 0x0002;
  return t;
}

inline Action sample_action() {
  Action m;
  m.experiment_id = 77;
  m.round = 12;
  m.cycle = 345;
  m.robot_id = 2;
  m.move = Move::kSteer;
  m.turn = -0.3125;
  m.trace = sample_trace(2);
  return m;
}

inline WorldState sample_state() {
  WorldState m;
  m.experiment_id = 77;
  m.round = 12;
  m.cycle = 345;
  m.robot_count = kMaxRobots;
  for (int i = 0; i < kMaxRobots; ++i) m.robots[i] = RobotPose{i == 0 ? kEscapeeId : i, sample_pose(i)};
  m.rounds_done = 11;
  m.captures = 7;
  m.last_capture_cycles = 222;
  m.sleep_ms = 40;
  m.paused = true;
  m.escapee_strategy = 1;
  m.state_hash = 0xFEEDFACECAFEBEEFULL;
  for (int i = 0; i < kMaxRobots; ++i) {
    m.sees[i] = static_cast<uint16_t>(0x0003 << (i % 8));
    m.traces[i] = sample_trace(i);
  }
  m.cycle_latency_us = 1234;
  return m;
}

inline RoundResult sample_round() {
  return RoundResult{77, 12, true, 345, 3, 0xABCDEF0123456789ULL, true, true};
}

inline Control sample_control() {
  return Control{77, 1000, 42, Command::kEscapeeStrategy, EscapeeStrategy::kHuman, 250};
}

inline HumanInput sample_human() { return HumanInput{77, 42, kKeyUp | kKeyLeft}; }

// ---- comparison: "" if equal, else the first differing field ----

#define PURSUIT_SAME(field)                                                           \
  if (!(a.field == b.field)) return std::string(#field) + " differs"

inline std::string diff(const Pose& a, const Pose& b) {
  PURSUIT_SAME(x);
  PURSUIT_SAME(y);
  PURSUIT_SAME(heading);
  return "";
}
inline std::string diff(const Experiment& a, const Experiment& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(config_text);
  return "";
}
inline std::string diff(const RobotStatus& a, const RobotStatus& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(robot_id);
  PURSUIT_SAME(kind);
  PURSUIT_SAME(rounds_trained);
  PURSUIT_SAME(deadline_expiries);
  PURSUIT_SAME(link_count);
  for (int i = 0; i < kMaxLinkCounters; ++i) {
    PURSUIT_SAME(links[i].topic);
    PURSUIT_SAME(links[i].sender);
    PURSUIT_SAME(links[i].dropped);
    PURSUIT_SAME(links[i].delayed);
    PURSUIT_SAME(links[i].duplicated);
    PURSUIT_SAME(links[i].stale);
    PURSUIT_SAME(links[i].rejected);
  }
  return "";
}
inline std::string diff(const Observation& a, const Observation& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(round);
  PURSUIT_SAME(cycle);
  PURSUIT_SAME(robot_id);
  if (!diff(a.pose, b.pose).empty()) return "pose." + diff(a.pose, b.pose);
  PURSUIT_SAME(speed);
  PURSUIT_SAME(percept_count);
  for (int i = 0; i < kMaxPercepts; ++i) {
    PURSUIT_SAME(percepts[i].id);
    PURSUIT_SAME(percepts[i].role);
    PURSUIT_SAME(percepts[i].fields);
    PURSUIT_SAME(percepts[i].distance);
    PURSUIT_SAME(percepts[i].angle);
  }
  PURSUIT_SAME(wall_distance);
  PURSUIT_SAME(wall_angle);
  PURSUIT_SAME(wall_ahead);
  PURSUIT_SAME(wall_contact);
  PURSUIT_SAME(teammate_contact);
  PURSUIT_SAME(escapee_contact);
  PURSUIT_SAME(round_over);
  PURSUIT_SAME(captured);
  PURSUIT_SAME(captor);
  PURSUIT_SAME(evaluation);
  PURSUIT_SAME(escapee_strategy);
  return "";
}
inline std::string diff(const TeamReport& a, const TeamReport& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(round);
  PURSUIT_SAME(cycle);
  PURSUIT_SAME(robot_id);
  if (!diff(a.pose, b.pose).empty()) return "pose." + diff(a.pose, b.pose);
  PURSUIT_SAME(speed);
  PURSUIT_SAME(escapee_seen);
  PURSUIT_SAME(escapee_distance);
  PURSUIT_SAME(escapee_angle);
  return "";
}
inline std::string diff(const Trace& a, const Trace& b) {
  PURSUIT_SAME(reward);
  PURSUIT_SAME(estimate_known);
  PURSUIT_SAME(estimate_x);
  PURSUIT_SAME(estimate_y);
  PURSUIT_SAME(mate);
  PURSUIT_SAME(mate_forecast);
  PURSUIT_SAME(mate_x);
  PURSUIT_SAME(mate_y);
  PURSUIT_SAME(reports);
  PURSUIT_SAME(reports_lost);
  return "";
}
inline std::string diff(const Action& a, const Action& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(round);
  PURSUIT_SAME(cycle);
  PURSUIT_SAME(robot_id);
  PURSUIT_SAME(move);
  PURSUIT_SAME(turn);
  if (!diff(a.trace, b.trace).empty()) return "trace." + diff(a.trace, b.trace);
  return "";
}
inline std::string diff(const WorldState& a, const WorldState& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(round);
  PURSUIT_SAME(cycle);
  PURSUIT_SAME(robot_count);
  for (int i = 0; i < kMaxRobots; ++i) {
    PURSUIT_SAME(robots[i].id);
    if (!diff(a.robots[i].pose, b.robots[i].pose).empty()) return "robots[].pose differs";
  }
  PURSUIT_SAME(rounds_done);
  PURSUIT_SAME(captures);
  PURSUIT_SAME(last_capture_cycles);
  PURSUIT_SAME(sleep_ms);
  PURSUIT_SAME(paused);
  PURSUIT_SAME(escapee_strategy);
  PURSUIT_SAME(state_hash);
  for (int i = 0; i < kMaxRobots; ++i) {
    PURSUIT_SAME(sees[i]);
    if (!diff(a.traces[i], b.traces[i]).empty()) return "traces[]." + diff(a.traces[i], b.traces[i]);
  }
  PURSUIT_SAME(cycle_latency_us);
  return "";
}
inline std::string diff(const RoundResult& a, const RoundResult& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(round);
  PURSUIT_SAME(captured);
  PURSUIT_SAME(cycles);
  PURSUIT_SAME(captor);
  PURSUIT_SAME(state_hash);
  PURSUIT_SAME(evaluation);
  PURSUIT_SAME(last);
  return "";
}
inline std::string diff(const Control& a, const Control& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(sender);
  PURSUIT_SAME(sequence);
  PURSUIT_SAME(command);
  PURSUIT_SAME(strategy);
  PURSUIT_SAME(sleep_ms);
  return "";
}
inline std::string diff(const HumanInput& a, const HumanInput& b) {
  PURSUIT_SAME(experiment_id);
  PURSUIT_SAME(sequence);
  PURSUIT_SAME(keys);
  return "";
}

#undef PURSUIT_SAME

/// A domain id in [1, 200] leased to this test process alone (tests/support/domains.hpp).
inline int random_domain() { return pursuit::testing::lease_domain(); }

}  // namespace pursuit::bus::testing
