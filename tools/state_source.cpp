#include "tools/state_source.hpp"

#include <exception>

#include <spdlog/spdlog.h>

#include "bus/sample_checks.hpp"
#include "tools/config.hpp"

namespace pursuit::tools {

std::optional<ViewScene> scene_from_config(uint64_t experiment_id, const std::string& config_text,
                                           std::string* why) {
  try {
    const ExperimentConfig c = parse_config(config_text, "experiment " + std::to_string(experiment_id));
    ViewScene s;
    s.experiment_id = experiment_id;
    s.arena_width = c.world.arena_width;
    s.arena_height = c.world.arena_height;
    s.obstacles = c.world.obstacles;
    s.chasers = c.world.chasers;
    s.robot_radius = c.world.robot_radius;
    s.far_range = c.world.far_range;
    s.far_half_angle = c.world.far_half_angle;
    s.near_range = c.world.near_range;
    s.capture_distance = c.world.capture_distance;
    s.max_cycles = c.world.max_cycles;
    s.rounds = c.run.rounds;
    return s;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return std::nullopt;
  }
}

void ViewBoard::join(const ViewScene& scene) {
  std::lock_guard<std::mutex> lock(mutex_);
  joined_ = true;
  scene_ = scene;
}

bool ViewBoard::joined() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return joined_;
}

uint64_t ViewBoard::experiment_id() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return joined_ ? scene_.experiment_id : 0;
}

void ViewBoard::on_state(const bus::WorldState& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!joined_ || s.experiment_id != scene_.experiment_id) return;
  if (s.robot_count > bus::kMaxRobots) return;  // a bad sample: never index past the array
  const bool new_round = !state_ || state_->round != s.round || s.cycle < state_->cycle;
  states_++;
  // Trails are per robot id and start again with each round.
  std::vector<int32_t> ids;
  for (int i = 0; i < s.robot_count; ++i) ids.push_back(s.robots[static_cast<std::size_t>(i)].id);
  if (new_round || ids != trail_ids_) {
    trail_ids_ = ids;
    trails_.assign(ids.size(), {});
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const bus::Pose& p = s.robots[i].pose;
    trails_[i].emplace_back(p.x, p.y);
    if (trails_[i].size() > kTrailLength) trails_[i].pop_front();
  }
  // The Network area: each stepped cycle once (a paused world republishes the same one).
  if (s.cycle > 0 && (s.round != counted_round_ || s.cycle != counted_cycle_)) {
    counted_round_ = s.round;
    counted_cycle_ = s.cycle;
    cycles_counted_++;
    latency_sum_us_ += s.cycle_latency_us;
    last_latency_us_ = s.cycle_latency_us;
    const auto now = std::chrono::steady_clock::now();
    rate_window_.emplace_back(now, cycles_counted_);
    while (rate_window_.size() > 2 && now - rate_window_.front().first > std::chrono::seconds(3)) rate_window_.pop_front();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const int32_t receiver = ids[i];
      if (receiver < 1 || receiver > bus::kMaxChasers || !(s.acted & (1u << i))) continue;
      decided_[static_cast<std::size_t>(receiver)]++;
      const bus::Trace& t = s.traces[i];
      for (const int32_t sender : ids) {
        if (sender < 1 || sender > bus::kMaxChasers || sender == receiver) continue;
        const uint16_t bit = static_cast<uint16_t>(1u << (sender - 1));
        LinkCount& c = links_[static_cast<std::size_t>(sender)][static_cast<std::size_t>(receiver)];
        if (t.reports & bit) c.received++;
        else if (t.reports_lost & bit) c.lost++;
        else c.late++;
      }
    }
  }
  state_ = s;
}

void ViewBoard::clear_state() {
  std::lock_guard<std::mutex> lock(mutex_);
  state_.reset();
  trail_ids_.clear();
  trails_.clear();
  last_capture_.reset();
}

void ViewBoard::on_round(const bus::RoundResult& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!joined_ || r.experiment_id != scene_.experiment_id) return;
  if (r.last) finished_ = true;
  if (!r.captured) return;
  CaptureMark m;
  m.round = r.round;
  m.captor = r.captor;
  if (state_) {
    for (int i = 0; i < state_->robot_count; ++i) {
      const bus::RobotPose& rp = state_->robots[static_cast<std::size_t>(i)];
      if (rp.id == bus::kEscapeeId) {
        m.x = rp.pose.x;
        m.y = rp.pose.y;
      }
    }
  }
  last_capture_ = m;
}

void ViewBoard::on_status(const bus::RobotStatus& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!joined_ || s.experiment_id != scene_.experiment_id) return;
  if (s.kind == bus::StatusKind::kSaved) saves_++;
  if (s.kind == bus::StatusKind::kSaveFailed) saves_failed_++;
}

bool ViewBoard::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return finished_;
}

void ViewBoard::count_control() {
  std::lock_guard<std::mutex> lock(mutex_);
  controls_++;
}

ViewSnapshot ViewBoard::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ViewSnapshot v;
  v.source = source_;
  v.joined = joined_;
  v.scene = scene_;
  v.state = state_;
  for (const auto& t : trails_) v.trails.emplace_back(t.begin(), t.end());
  v.last_capture = last_capture_;
  v.finished = finished_;
  v.saves_confirmed = saves_;
  v.saves_failed = saves_failed_;
  v.states_received = states_;
  v.controls_sent = controls_;
  NetworkStats& n = v.network;
  for (std::size_t s = 1; s <= static_cast<std::size_t>(bus::kMaxChasers); ++s) {
    if (decided_[s] > 0) n.reports_sent.emplace_back(static_cast<int32_t>(s), decided_[s]);
    for (std::size_t r = 1; r <= static_cast<std::size_t>(bus::kMaxChasers); ++r) {
      const LinkCount& c = links_[s][r];
      if (c.received + c.lost + c.late == 0) continue;
      n.links.push_back(LinkStats{static_cast<int32_t>(s), static_cast<int32_t>(r), c.received, c.lost, c.late});
    }
  }
  n.cycles_counted = cycles_counted_;
  n.last_latency_us = last_latency_us_;
  n.mean_latency_us = cycles_counted_ ? static_cast<double>(latency_sum_us_) / cycles_counted_ : 0.0;
  if (rate_window_.size() >= 2) {
    const double dt = std::chrono::duration<double>(rate_window_.back().first - rate_window_.front().first).count();
    if (dt > 0) n.cycles_per_second = static_cast<double>(rate_window_.back().second - rate_window_.front().second) / dt;
  }
  return v;
}

void log_handler_error(const char* what, const std::exception& e) {
  spdlog::error("web view: {} handler: {}", what, e.what());
}

void feed_board(bus::Bus& bus, ViewBoard& board) {
  ViewBoard* b = &board;
  bus::Counters* counters = &bus.counters();
  bus.subscribe(viewer_handler<bus::WorldState>("state", [b, counters](const bus::WorldState& s) {
    if (bus::content_ok(*counters, bus::Topic::kState, bus::kWorldId, s)) b->on_state(s);
  }));
  bus.subscribe(viewer_handler<bus::RoundResult>("round", [b](const bus::RoundResult& r) { b->on_round(r); }));
  bus.subscribe(viewer_handler<bus::RobotStatus>("status", [b, counters](const bus::RobotStatus& s) {
    if (bus::content_ok(*counters, bus::Topic::kStatus, s.robot_id, s)) b->on_status(s);
  }));
}

bool ControlQueue::push(const bus::Control& control, uint64_t experiment_id, std::string* why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (controls_.size() >= kMaxControls) {
    if (why) *why = "too many controls queued";
    return false;
  }
  controls_.push_back(control);
  controls_.back().experiment_id = experiment_id;
  queued_.store(true, std::memory_order_release);
  return true;
}

void ControlQueue::push(const bus::HumanInput& input, uint64_t experiment_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  inputs_.assign(1, input);
  inputs_.back().experiment_id = experiment_id;
  queued_.store(true, std::memory_order_release);
}

void ControlQueue::publish(bus::Bus& bus, ViewBoard& board) {
  if (!queued_.load(std::memory_order_acquire)) return;
  std::vector<bus::Control> controls;
  std::vector<bus::HumanInput> inputs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    controls.swap(controls_);
    inputs.swap(inputs_);
    queued_.store(false, std::memory_order_relaxed);
  }
  for (bus::Control& c : controls) {
    c.sender = bus.self();
    c.sequence = ++sequence_;
    bus.publish(c);
    board.count_control();
  }
  for (bus::HumanInput& in : inputs) {
    in.sequence = ++sequence_;
    bus.publish(in);
  }
}

}  // namespace pursuit::tools
