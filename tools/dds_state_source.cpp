#include "tools/dds_state_source.hpp"

#include <spdlog/spdlog.h>

#include "tools/app.hpp"
#include "tools/config.hpp"

namespace pursuit::tools {
namespace {

// How often queued controls are published, and how long the wait for an experiment is quiet.
constexpr bus::Nanos kPublishPeriod = 20 * bus::kMillis;
constexpr bus::Nanos kJoinWarning = 10'000 * bus::kMillis;

}  // namespace

DdsStateSource::DdsStateSource(const bus::DdsOptions& options, uint64_t want)
    : bus_(options), want_(want), board_("domain " + std::to_string(options.domain)) {
  bus_.subscribe(viewer_handler<bus::Experiment>("experiment", [this](const bus::Experiment& e) {
    if (want_ != 0 && e.experiment_id != want_) return;
    if (board_.joined()) {
      // Without --experiment the first experiment seen is the one watched: say so when the domain
      // holds others, once each, so nobody steers the wrong run unknowingly.
      if (e.experiment_id != board_.experiment_id() && e.experiment_id != 0 && others_.insert(e.experiment_id).second) {
        spdlog::warn("domain {} also has experiment {}; watching {} (choose with --experiment)",
                     bus_.options().domain, format_experiment_id(e.experiment_id),
                     format_experiment_id(board_.experiment_id()));
      }
      return;
    }
    std::string why;
    std::optional<ViewScene> scene;
    if (experiment_id(e.config_text) != e.experiment_id) {
      why = "config text does not hash to its id (corrupted or another build)";
    } else {
      scene = scene_from_config(e.experiment_id, e.config_text, &why);
    }
    if (!scene) {
      if (why != bad_experiment_) spdlog::error("experiment {}: {}", format_experiment_id(e.experiment_id), why);
      bad_experiment_ = why;
      return;
    }
    bus_.set_experiment(e.experiment_id);  // its state, rounds and controls: they live in its partition
    board_.join(*scene);
    spdlog::info("watching experiment {}", format_experiment_id(e.experiment_id));
  }));
  feed_board(bus_, board_);
  // Make the writers now, so that they are matched long before the first click.
  bus_.matched_readers(bus::Topic::kControl);
  bus_.matched_readers(bus::Topic::kHuman);
}

ViewSnapshot DdsStateSource::snapshot() const {
  ViewSnapshot v = board_.snapshot();
  v.controllable = true;
  return v;
}

bool DdsStateSource::send(const bus::Control& control, std::string* why) {
  const uint64_t id = board_.experiment_id();
  if (id == 0) {
    if (why) *why = "no experiment seen on domain " + std::to_string(bus_.options().domain) + " yet";
    return false;
  }
  return queue_.push(control, id, why);
}

bool DdsStateSource::send(const bus::HumanInput& input, std::string* why) {
  const uint64_t id = board_.experiment_id();
  if (id == 0) {
    if (why) *why = "no experiment seen on domain " + std::to_string(bus_.options().domain) + " yet";
    return false;
  }
  queue_.push(input, id);
  return true;
}

void DdsStateSource::publish_queued() { queue_.publish(bus_, board_); }

void DdsStateSource::run(const std::function<bool()>& done) {
  const bus::Nanos start = bus_.now();
  bool warned = false;
  bus::TimerId timer = 0;
  std::function<void()> tick = [&] {
    publish_queued();
    if (!warned && !board_.joined() && bus_.now() - start > kJoinWarning) {
      warned = true;
      spdlog::warn("no experiment on domain {} yet; still waiting (pursuit run prints its domain at start)",
                   bus_.options().domain);
    }
    timer = bus_.set_timer(kPublishPeriod, tick);
  };
  tick();
  bus_.spin(done);
  bus_.cancel_timer(timer);  // it refers to this frame
  publish_queued();
}

}  // namespace pursuit::tools
