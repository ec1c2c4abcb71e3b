#pragma once
// Recordings: every cycle of chosen rounds in one SQLite file, recording.sqlite in the run folder,
// written by the world (a world::CycleRecorder) and read back by `pursuit replay`. docs/recording.md
// documents the schema; this header is the only code that knows it.
//
// Writing: each round is buffered in memory and, when it ends, handed to a writer thread that
// inserts it in one transaction, so the run goes on while SQLite works (on a second core) and the
// file holds whole rounds only, even after a crash or a full disk (SQLite's journal rolls an
// unfinished transaction back). At most kMaxQueuedBytes of rounds wait; then the run waits for the
// writer, so memory stays bounded.
// A write that fails is reported (thrown, naming the file) by the next call from the run's thread.
// The same seed gives the same file contents in both modes.

#include <sqlite3.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include "bus/messages.hpp"
#include "tools/recorded_round.hpp"
#include "world/world_node.hpp"

namespace pursuit::tools {

/// Which rounds a run records (`--record`).
struct RecordPolicy {
  enum class Kind : uint8_t { kNone, kEval, kAll, kEvery };
  Kind kind = Kind::kEval;
  uint32_t every = 0;  // kEvery: training rounds K, 2K, ... (and every evaluation round)

  /// "none", "eval" (default), "all", "every:K" (K >= 1); std::nullopt with `*why` otherwise.
  static std::optional<RecordPolicy> parse(const std::string& text, std::string* why);
  /// The text parse() reads back.
  std::string text() const;
  /// Whether the round that `record` begins is recorded.
  bool wants(const world::RoundRecord& record) const;
};

/// Writes recording.sqlite as the world runs.
class Recorder final : public world::CycleRecorder {
 public:
  /// Creates `path` anew (an existing file is replaced) for the experiment. Throws
  /// std::runtime_error naming the file when it cannot be created.
  Recorder(const std::string& path, uint64_t experiment_id, const std::string& config_text,
           int chasers, RecordPolicy policy);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  bool begin_round(const world::RoundRecord& record) override;
  void on_observation(const bus::Observation& observation) override;
  void on_action(const bus::Action& action) override;
  void end_round(const world::RoundRecord& record) override;

  /// Bytes of rounds waiting for the writer at most.
  static constexpr std::size_t kMaxQueuedBytes = 64u << 20;

  /// Rounds handed to the writer so far.
  uint64_t rounds() const { return rounds_; }
  /// Waits for the writer, folds the write-ahead log back into the one file and closes it; throws
  /// naming the file if any round could not be written.
  void close();

 private:
  // What a row keeps of an observation (the rest is the world's to recompute).
  struct Seen {
    uint32_t cycle = 0;
    int32_t robot = 0;
    bus::Pose pose;
    double speed = 0.0;
    uint16_t far = 0;
    uint16_t near = 0;
    uint8_t wall_contact = 0;
    uint8_t teammate_contact = 0;
    bool final = false;
  };
  struct Round {
    world::RoundRecord record;
    std::vector<Seen> observations;
    std::vector<bus::Action> actions;
    std::size_t bytes() const {
      return observations.size() * sizeof(Seen) + actions.size() * sizeof(bus::Action) + sizeof(Round);
    }
  };
  void exec(const char* sql);
  [[noreturn]] void fail(const std::string& what);
  void write(const Round& round);  // writer thread
  void writer_loop();
  void rethrow();  // the writer's error, on the run's thread

  std::string path_;
  RecordPolicy policy_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* robot_ = nullptr;
  sqlite3_stmt* round_ = nullptr;
  Round current_;  // the round being recorded (run's thread)
  uint64_t rounds_ = 0;

  std::mutex mutex_;
  std::condition_variable wake_;  // the writer: work or closing
  std::condition_variable room_;  // the run: the queue has room
  std::deque<Round> queue_;
  std::size_t queued_bytes_ = 0;
  bool closing_ = false;
  std::string error_;  // the writer's first error
  std::thread writer_;
};

/// One robot at one cycle of a recording.
struct RecordedRobot {
  int32_t id = 0;
  bus::Pose pose;
  double speed = 0.0;
  uint16_t far_sees = 0;   // sight_bit of each robot in its far field
  uint16_t near_sees = 0;  // ... in its near field
  bool acted = false;  // an action of this cycle was recorded (its trace below)
  bus::Move move = bus::Move::kStop;
  bus::Trace trace;
};

/// One cycle of a recorded round: every robot, in the world's order (escapee first).
struct RecordedCycle {
  uint32_t cycle = 0;
  std::vector<RecordedRobot> robots;
};

/// One recorded round, as the replay shows it.
struct RecordedRound {
  uint32_t round = 0;
  uint32_t training_round = 0;
  bool evaluation = false;
  uint32_t eval_index = 0;
  bool captured = false;
  int32_t captor = 0;
  uint32_t cycles = 0;
  std::vector<RecordedCycle> frames;  // cycle 0 .. the final observation
};

/// Reads a recording. Throws std::runtime_error naming the file for a missing, foreign or damaged one.
class Recording {
 public:
  explicit Recording(const std::string& path);
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

  uint64_t experiment_id() const { return experiment_id_; }
  const std::string& config_text() const { return config_text_; }
  const std::string& policy() const { return policy_; }
  /// Every recorded round, in order.
  const std::vector<RecordedRoundInfo>& rounds() const { return rounds_; }
  /// One round's every cycle; throws if `round` is not recorded.
  RecordedRound load(uint32_t round) const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  uint64_t experiment_id_ = 0;
  std::string config_text_;
  std::string policy_;
  std::vector<RecordedRoundInfo> rounds_;
};

}  // namespace pursuit::tools
