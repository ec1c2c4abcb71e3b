#include "tools/local_state_source.hpp"

namespace pursuit::tools {
namespace {

// The keep-alive period: how long a paused in-process run waits (in real time, see
// LocalNetwork::set_real_time) before it looks for the page's controls again.
constexpr bus::Nanos kKeepAlive = 20 * bus::kMillis;

}  // namespace

LocalStateSource::LocalStateSource(bus::LocalNetwork& network, int32_t self, const ViewScene& scene)
    : bus_(network.attach(self)), experiment_id_(scene.experiment_id), board_("in-process run") {
  board_.join(scene);
  feed_board(bus_, board_);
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
  return queue_.push(control, experiment_id_, why);
}

bool LocalStateSource::send(const bus::HumanInput& input, std::string* why) {
  (void)why;
  queue_.push(input, experiment_id_);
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

void LocalStateSource::publish_queued() { queue_.publish(bus_, board_); }

}  // namespace pursuit::tools
