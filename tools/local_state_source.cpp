#include "tools/local_state_source.hpp"

#include <spdlog/spdlog.h>

#include <exception>

namespace pursuit::tools {
namespace {

// The keep-alive period: how long a paused in-process run waits (in real time, see
// LocalNetwork::set_real_time) before it looks for the page's controls again.
constexpr bus::Nanos kKeepAlive = 20 * bus::kMillis;
// Controls queued at most, as for the DDS source.
constexpr std::size_t kMaxQueued = 64;

// No exception may escape a bus handler: a bad sample is logged and dropped.
template <class T, class F>
bus::Handler<T> guarded(const char* what, F f) {
  return [what, f](const T& m) {
    try {
      f(m);
    } catch (const std::exception& e) {
      spdlog::error("web view: {} handler: {}", what, e.what());
    }
  };
}

}  // namespace

LocalStateSource::LocalStateSource(bus::LocalNetwork& network, int32_t self, const ViewScene& scene)
    : bus_(network.attach(self)), experiment_id_(scene.experiment_id), board_("in-process run") {
  board_.join(scene);
  bus_.subscribe(guarded<bus::WorldState>("state", [this](const bus::WorldState& s) { board_.on_state(s); }));
  bus_.subscribe(guarded<bus::RoundResult>("round", [this](const bus::RoundResult& r) { board_.on_round(r); }));
  bus_.subscribe(guarded<bus::RobotStatus>("status", [this](const bus::RobotStatus& s) { board_.on_status(s); }));
}

LocalStateSource::~LocalStateSource() {
  if (timer_ != 0) bus_.cancel_timer(timer_);
}

ViewSnapshot LocalStateSource::snapshot() const {
  ViewSnapshot v = board_.snapshot();
  v.controllable = true;
  return v;
}

bool LocalStateSource::send(const bus::Control& control, std::string* why) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  if (controls_.size() >= kMaxQueued) {
    if (why) *why = "too many controls queued";
    return false;
  }
  controls_.push_back(control);
  controls_.back().experiment_id = experiment_id_;
  queued_.store(true, std::memory_order_release);
  return true;
}

bool LocalStateSource::send(const bus::HumanInput& input, std::string* why) {
  (void)why;
  std::lock_guard<std::mutex> lock(queue_mutex_);
  inputs_.assign(1, input);  // only the newest keys matter
  inputs_.back().experiment_id = experiment_id_;
  queued_.store(true, std::memory_order_release);
  return true;
}

void LocalStateSource::start() { keep_alive(); }

void LocalStateSource::keep_alive() {
  timer_ = 0;
  publish_queued();
  // After the last round the run ends on its own; without this timer a stalled run is seen as
  // stalled again (LocalNetwork::run returns false).
  if (!board_.finished()) timer_ = bus_.set_timer(kKeepAlive, [this] { keep_alive(); });
}

void LocalStateSource::publish_queued() {
  if (!queued_.load(std::memory_order_acquire)) return;
  std::vector<bus::Control> controls;
  std::vector<bus::HumanInput> inputs;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    controls.swap(controls_);
    inputs.swap(inputs_);
    queued_.store(false, std::memory_order_relaxed);
  }
  for (bus::Control& c : controls) {
    c.sender = bus_.self();
    c.sequence = ++sequence_;
    bus_.publish(c);
    board_.count_control();
  }
  for (bus::HumanInput& in : inputs) {
    in.sequence = ++sequence_;
    bus_.publish(in);
  }
}

}  // namespace pursuit::tools
