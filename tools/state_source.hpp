#pragma once
// What the web view shows, and where it comes from. A StateSource is anything that can tell the
// page the experiment's scene (arena, obstacles, fields) and its latest world state, and that may
// take the page's controls: a live experiment over DDS (tools/dds_state_source.hpp), an in-process
// run over LocalBus (tools/local_state_source.hpp); later a recording. ViewBoard is the part they all share: it is fed
// the bus samples a viewer reads (Experiment, WorldState, RoundResult, RobotStatus) on the bus's
// thread and hands consistent copies to the web server's threads.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "bus/messages.hpp"
#include "bus/params.hpp"
#include "tools/recorded_round.hpp"

namespace pursuit::tools {

/// What stays fixed during one experiment and the page draws to scale.
struct ViewScene {
  uint64_t experiment_id = 0;
  double arena_width = 600.0;
  double arena_height = 600.0;
  std::vector<bus::Rect> obstacles;
  int32_t chasers = 0;
  double robot_radius = 10.0;
  double far_range = 0.0;
  double far_half_angle = 0.0;  // rad, either side of the heading
  double near_range = 0.0;
  double capture_distance = 0.0;
  uint32_t max_cycles = 0;
  uint32_t rounds = 0;  // training rounds of the run
};

/// Where a capture happened, for the mark on the page.
struct CaptureMark {
  uint32_t round = 0;
  int32_t captor = 0;
  double x = 0.0;  // the escapee's last position
  double y = 0.0;
};

/// Teammate reports on one link (sender -> receiver), as the receiver had them at its decisions.
struct LinkStats {
  int32_t sender = 0;
  int32_t receiver = 0;
  uint64_t received = 0;  // there when it decided
  uint64_t lost = 0;      // told lost: dropped or delayed by fault injection
  uint64_t late = 0;      // not there at its deadline
};

/// The paper's Network area, counted from the world states this view received (a view that
/// misses states, e.g. over a lossy link, counts fewer cycles: cycles_counted says how many).
struct NetworkStats {
  std::vector<LinkStats> links;  // every ordered pair of chasers seen acting
  std::vector<std::pair<int32_t, uint64_t>> reports_sent;  // per chaser: cycles it decided (one report each)
  uint64_t cycles_counted = 0;
  double cycles_per_second = 0.0;  // over the last seconds of wall time
  uint32_t last_latency_us = 0;    // observations out to the last action in, the last cycle
  double mean_latency_us = 0.0;    // over the cycles counted
};

/// Where a replay stands.
struct ReplayInfo {
  std::string path;  // the recording
  std::vector<RecordedRoundInfo> rounds;
  uint32_t round = 0;      // shown now
  std::size_t frame = 0;   // index of the shown cycle in the round
  std::size_t frames = 0;  // cycles recorded in the round (its final observation included)
  bool playing = false;
  double speed = 1.0;  // 1: kReplayCyclesPerSecond cycles a second
  /// The state's captures so far are known: from the run's rounds.csv beside the recording, or
  /// from recorded rounds that are every training round before the shown one. When not, the page
  /// says "unknown" instead of the state's 0.
  bool captures_known = true;
};

/// Cycles a second a replay plays at speed 1.
constexpr double kReplayCyclesPerSecond = 20.0;

/// A consistent copy of everything the page shows now.
struct ViewSnapshot {
  std::string source;  // what the view watches: "domain 17", later "recording ..."
  bool joined = false;  // the scene is known
  ViewScene scene;
  std::optional<bus::WorldState> state;
  /// Per robot of the state (same order): its last positions in this round, oldest first.
  std::vector<std::vector<std::pair<double, double>>> trails;
  std::optional<CaptureMark> last_capture;
  bool finished = false;       // the world announced the last round
  uint32_t saves_confirmed = 0;  // robots that reported their Q-table saved
  uint32_t saves_failed = 0;     // robots that reported a save of their Q-table failed
  uint64_t states_received = 0;
  uint32_t controls_sent = 0;
  bool controllable = false;  // the source takes controls (a recording does not)
  NetworkStats network;
  std::optional<ReplayInfo> replay;  // set by a replay source
};

/// A command of the replay bar (POST /api/replay).
struct ReplayCommand {
  enum class Kind : uint8_t { kPlay, kPause, kStep, kBack, kSeek, kRound, kSpeed, kNextCapture };
  Kind kind = Kind::kPause;
  uint32_t value = 0;  // kSeek: frame index; kRound: round number
  double speed = 1.0;  // kSpeed
};

/// The state source of the web view: thread-safe, called from the web server's threads.
class StateSource {
 public:
  virtual ~StateSource() = default;
  /// Everything the page shows now.
  virtual ViewSnapshot snapshot() const = 0;
  /// Queues a control for the experiment (the same sample `pursuit ctl` sends). Returns false,
  /// with `*why` set, if this source takes no controls or is not joined yet.
  virtual bool send(const bus::Control& control, std::string* why) = 0;
  /// Queues the human controller's keys (KeyBits) for the escapee; false as for send().
  virtual bool send(const bus::HumanInput& input, std::string* why) = 0;
  /// Applies a replay command; live sources have none (false, with `*why`).
  virtual bool replay(const ReplayCommand& command, std::string* why) {
    (void)command;
    if (why) *why = "not a replay: this view shows a live run";
    return false;
  }
};

/// The scene of an experiment from its config text; std::nullopt with `*why` if the text is bad.
std::optional<ViewScene> scene_from_config(uint64_t experiment_id, const std::string& config_text,
                                           std::string* why);

/// The shared board of a viewer: fed on the bus thread, read from any thread.
class ViewBoard {
 public:
  /// Trail length kept per robot, in cycles.
  static constexpr std::size_t kTrailLength = 60;

  explicit ViewBoard(std::string source) : source_(std::move(source)) {}

  /// The experiment is known: from now on only its samples count.
  void join(const ViewScene& scene);
  /// True once join() was called.
  bool joined() const;
  /// The joined experiment's id (0 before).
  uint64_t experiment_id() const;
  /// A world state; samples of other experiments are ignored.
  void on_state(const bus::WorldState& state);
  /// Forgets the state and trails (a replay that jumps) but keeps the scene.
  void clear_state();
  /// A round result: marks captures and the end of the run.
  void on_round(const bus::RoundResult& result);
  /// A robot's status: counts saves.
  void on_status(const bus::RobotStatus& status);
  /// True once the world announced the last round.
  bool finished() const;
  /// Counts a control the source published.
  void count_control();
  /// Everything the page shows now (source-specific fields left default).
  ViewSnapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::string source_;
  bool joined_ = false;
  ViewScene scene_;
  std::optional<bus::WorldState> state_;
  std::vector<int32_t> trail_ids_;
  std::vector<std::deque<std::pair<double, double>>> trails_;
  std::optional<CaptureMark> last_capture_;
  bool finished_ = false;
  uint32_t saves_ = 0;
  uint32_t saves_failed_ = 0;
  uint64_t states_ = 0;
  uint32_t controls_ = 0;
  // The Network area: per (sender, receiver) chaser ids 1..kMaxChasers.
  struct LinkCount {
    uint64_t received = 0, lost = 0, late = 0;
  };
  std::array<std::array<LinkCount, bus::kMaxChasers + 1>, bus::kMaxChasers + 1> links_{};
  std::array<uint64_t, bus::kMaxChasers + 1> decided_{};
  uint32_t counted_round_ = 0;
  uint32_t counted_cycle_ = 0;
  uint64_t cycles_counted_ = 0;
  uint64_t latency_sum_us_ = 0;
  uint32_t last_latency_us_ = 0;
  std::deque<std::pair<std::chrono::steady_clock::time_point, uint64_t>> rate_window_;
};

/// Logs an exception a viewer's bus handler threw (viewer_handler).
void log_handler_error(const char* what, const std::exception& e);

/// A bus handler running `f` whose exceptions are logged and dropped: no exception may escape a
/// bus handler (bus/bus.hpp).
template <class T, class F>
bus::Handler<T> viewer_handler(const char* what, F f) {
  return [what, f](const T& m) {
    try {
      f(m);
    } catch (const std::exception& e) {
      log_handler_error(what, e);
    }
  };
}

/// Subscribes `board` to what every viewer reads from its bus (WorldState, RoundResult,
/// RobotStatus); a handler that throws is logged, never let out of the bus.
void feed_board(bus::Bus& bus, ViewBoard& board);

/// The page's controls and keys on their way from the web server's threads to the bus thread:
/// push() from any thread, publish() on the bus's thread. Controls queue (a bounded number);
/// of the keys only the newest matter.
class ControlQueue {
 public:
  /// Controls queued at most; push() refuses more.
  static constexpr std::size_t kMaxControls = 64;

  /// Queues `control` for experiment `experiment_id`; false with `*why` when full.
  bool push(const bus::Control& control, uint64_t experiment_id, std::string* why);
  /// Replaces the queued keys with `input`, for experiment `experiment_id`.
  void push(const bus::HumanInput& input, uint64_t experiment_id);
  /// Publishes everything queued on `bus` as its own samples (sender, increasing sequence) and
  /// counts the controls on `board`. Cheap when nothing is queued.
  void publish(bus::Bus& bus, ViewBoard& board);

 private:
  std::atomic<bool> queued_{false};
  std::mutex mutex_;
  std::vector<bus::Control> controls_;
  std::vector<bus::HumanInput> inputs_;
  uint32_t sequence_ = 0;  // bus thread only
};

}  // namespace pursuit::tools
