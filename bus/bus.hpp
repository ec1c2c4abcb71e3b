#pragma once
// The Bus interface: how a node (WorldNode, ChaserNode, EscapeeNode, tools) talks to the others.
// Two implementations: LocalBus (in-process, deterministic, bus/local_bus.hpp) and DdsBus (Fast DDS,
// bus/dds/dds_bus.hpp). Node code never sees threads: a bus calls every handler and timer of a node
// on one thread, inside that node's run loop (LocalNetwork::run or DdsBus::spin).

#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>

#include "bus/counters.hpp"
#include "bus/faults.hpp"
#include "bus/messages.hpp"

namespace pursuit::bus {

/// Nanoseconds on the bus's clock: virtual time in LocalBus, a steady clock in DdsBus.
using Nanos = int64_t;
constexpr Nanos kMillis = 1'000'000;

/// A handler for samples of type T (the paper's ON_MESSAGE events).
template <class T>
using Handler = std::function<void(const T&)>;

/// Where a node sends the one-line description of an exception its handler or timer threw.
using HandlerFailed = std::function<void(const std::string&)>;

/// Runs `body`, a node's handler or timer, so that no exception escapes into the bus (a bus calls it
/// from its own loop, and DdsBus's sits under Fast DDS): one thrown goes to `failed` as
/// "<what> handler: <message>". The one guard every node uses; what to do next is the node's.
template <class Body>
void guarded(const HandlerFailed& failed, const char* what, Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    failed(std::string(what) + " handler: " + e.what());
  } catch (...) {
    failed(std::string(what) + " handler: an exception that is not a std::exception");
  }
}

/// Identifies a pending timer.
using TimerId = uint64_t;

/// How a sample that a receiver was owed failed to arrive now.
enum class LossKind : uint8_t { kDropped = 0, kDelayed = 1 };

/// Told to a receiver at once when fault injection drops or delays a sample meant for it, so that
/// a barrier waiting for that sample can go on without waiting for a deadline.
struct Lost {
  Topic topic = Topic::kReport;
  int32_t sender = 0;
  uint32_t round = 0;
  uint32_t cycle = 0;
  LossKind kind = LossKind::kDropped;
};

/// Told to a reader when the writers of a per-robot topic it reads (obs, report, action) lose or
/// regain their liveliness: over DDS, the liveliness QoS of bus.liveliness_ms, so a crashed or
/// frozen process is noticed within that lease; LocalBus robots live as long as the process, so
/// only tests raise it there (LocalNetwork::set_writer_alive).
struct Liveliness {
  Topic topic = Topic::kAction;
  int32_t robot_id = 0;  // the per-robot topic's id (kWorldId never: obs/<id> is the robot's own)
  bool alive = false;    // true: a writer of the topic is alive (again); false: none is
};

/// Who wrote a received sample, opaque to nodes: over DDS the writer's GUID (the sample's
/// publication handle), in LocalBus the publishing endpoint and topic. The first 12 bytes name the
/// participant (one per process), the last 4 the writer in it. All zero: unknown.
struct Origin {
  std::array<uint8_t, 16> bytes{};

  bool known() const {
    const Words w = words();
    return (w.head | w.tail) != 0;
  }
  /// True if both are known and written by the same participant (any of its writers).
  bool same_participant(const Origin& other) const {
    if (!known() || !other.known()) return false;
    return std::memcmp(bytes.data(), other.bytes.data(), 12) == 0;
  }
  bool operator==(const Origin& other) const { return bytes == other.bytes; }
  bool operator!=(const Origin& other) const { return bytes != other.bytes; }

 private:
  // The 16 bytes as two words (every sample asks known(): a loop over bytes cost more).
  struct Words {
    uint64_t head = 0;
    uint64_t tail = 0;
  };
  Words words() const {
    Words w;
    std::memcpy(&w.head, bytes.data(), 8);
    std::memcpy(&w.tail, bytes.data() + 8, 8);
    return w;
  }
};

/// True if `c` is the world's kLeave for robot `id` and keeps another participant than `own`: this
/// process speaks as a robot the world already has from another process, and must leave.
inline bool told_to_leave(const Control& c, int32_t id, const Origin& own) {
  if (c.command != Command::kLeave || c.robot != id) return false;
  Origin keep;
  keep.bytes = c.keep;
  return !keep.same_participant(own);
}

/// One participant's view of the message bus.
class Bus {
 public:
  virtual ~Bus() = default;

  /// This participant's id: a robot id, kWorldId, or a tool id (>= kFirstToolId).
  virtual int32_t self() const = 0;

  /// Publishing. Per-robot topics are chosen by the sample's robot_id field.
  virtual void publish(const Experiment& msg) = 0;
  virtual void publish(const RobotStatus& msg) = 0;
  virtual void publish(const Observation& msg) = 0;  // pursuit/obs/<msg.robot_id>
  virtual void publish(const TeamReport& msg) = 0;   // pursuit/report/<msg.robot_id>
  virtual void publish(const Action& msg) = 0;       // pursuit/action/<msg.robot_id>
  virtual void publish(const WorldState& msg) = 0;
  virtual void publish(const RoundResult& msg) = 0;
  virtual void publish(const Control& msg) = 0;
  virtual void publish(const HumanInput& msg) = 0;

  /// Subscribing. A second subscription to the same topic replaces the first.
  virtual void subscribe(Handler<Experiment> handler) = 0;
  virtual void subscribe(Handler<RobotStatus> handler) = 0;
  virtual void subscribe(int32_t robot_id, Handler<Observation> handler) = 0;
  virtual void subscribe(int32_t robot_id, Handler<TeamReport> handler) = 0;
  virtual void subscribe(int32_t robot_id, Handler<Action> handler) = 0;
  virtual void subscribe(Handler<WorldState> handler) = 0;
  virtual void subscribe(Handler<RoundResult> handler) = 0;
  virtual void subscribe(Handler<Control> handler) = 0;
  virtual void subscribe(Handler<HumanInput> handler) = 0;
  /// Called when fault injection drops or delays a sample on a topic this participant reads.
  virtual void on_lost(Handler<Lost> handler) = 0;
  /// Called when the writers of a per-robot topic this participant reads lose or regain liveliness.
  virtual void on_liveliness(Handler<Liveliness> handler) = 0;

  /// The writer of the sample whose handler is running now (unknown outside a handler), so that a
  /// node can accept a sample only from the participant it trusts for that topic.
  virtual Origin origin() const = 0;
  /// This participant as an origin: same_participant() holds between it and the origin of every
  /// sample this participant writes (a robot tells a word about itself from one about another
  /// process speaking as the same robot).
  virtual Origin own_origin() const = 0;

  /// Remote readers matched to this participant's writer on `topic` (per-robot topics: for
  /// `robot_id`). The start-up hand-shake waits on this so that no first sample is lost.
  virtual int matched_readers(Topic topic, int32_t robot_id = 0) const = 0;
  /// Remote writers matched to this participant's reader on `topic` (0 if it does not read it).
  /// The hand-shake waits on both ends: over a lossy network discovery is one-sided for a while,
  /// and a sample from a writer the reader does not know yet is dropped for good.
  virtual int matched_writers(Topic topic, int32_t robot_id = 0) const = 0;

  /// Receiver-side fault injection applied to every sample read from now on.
  virtual void set_faults(const FaultParams& faults) = 0;

  /// The bus clock.
  virtual Nanos now() const = 0;
  /// Calls `fire` once, `after` ns from now, unless cancelled first. In LocalBus a timer fires only
  /// when nothing else can be delivered (virtual time), so deadlines never race with messages.
  virtual TimerId set_timer(Nanos after, std::function<void()> fire) = 0;
  virtual void cancel_timer(TimerId id) = 0;

  /// Counters of this participant's incoming links (faults, rejects); nodes add their own rejects.
  virtual Counters& counters() = 0;
};

}  // namespace pursuit::bus
