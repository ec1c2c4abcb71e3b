#pragma once
// Plain message structs: one per DDS topic of DESIGN.md, mirroring idl/pursuit.idl field for field.
// No DDS here: cores and nodes use these; only bus/dds converts them to and from the IDL types.
// All types are fixed-size (bounded arrays) so that LocalBus never allocates per message.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace pursuit::bus {

/// Robot ids follow the paper: the escapee is -1, chasers are 1..n, the world is 0.
constexpr int32_t kEscapeeId = -1;
constexpr int32_t kWorldId = 0;
/// Ids at or above this are tools (ctl, viewer, recorder, human controller): they never act.
constexpr int32_t kFirstToolId = 1000;
/// Bounds of the wire types (the IDL uses the same numbers).
constexpr int kMaxChasers = 15;
constexpr int kMaxRobots = kMaxChasers + 1;
constexpr int kMaxPercepts = kMaxRobots - 1;
constexpr int kMaxLinkCounters = 2 * kMaxRobots;
constexpr std::size_t kMaxConfigText = 16384;

/// Which topic a sample travels on; per-robot topics add the robot id to the name.
enum class Topic : uint8_t {
  kExperiment = 0,  // pursuit/experiment
  kStatus,          // pursuit/status
  kObservation,     // pursuit/obs/<id>
  kReport,          // pursuit/report/<id>
  kAction,          // pursuit/action/<id>
  kState,           // pursuit/state
  kRound,           // pursuit/round
  kControl,         // pursuit/control
  kHuman,           // pursuit/human
};
constexpr int kTopicCount = 9;
/// True for the topics that exist once per robot (observation, report, action).
constexpr bool per_robot(Topic t) { return t == Topic::kObservation || t == Topic::kReport || t == Topic::kAction; }
/// The topic's name on the wire; per-robot topics take the robot id ("pursuit/obs/2", "pursuit/obs/-1").
std::string topic_name(Topic topic, int32_t robot_id = 0);
/// Short name of a topic kind ("obs", "report", ...), as used in fault flags and counters.
const char* topic_kind_name(Topic topic);
/// Parses a kind name back; returns false if unknown.
bool parse_topic_kind(const std::string& name, Topic* out);

enum class Role : uint8_t { kChaser = 0, kEscapee = 1 };

/// Bit flags: which of a robot's view fields saw a percept.
enum FieldBits : uint8_t { kFarField = 1, kNearField = 2 };

/// A contact state change as the paper's reward table needs it (Table 1).
enum class Contact : uint8_t {
  kNone = 0,      // not touching, and was not touching
  kFirst = 1,     // touching now, was not touching last cycle ("single hit")
  kRepeated = 2,  // touching now and last cycle ("repeatedly hit")
  kFreed = 3,     // not touching now, was touching last cycle ("solved from hit")
};

/// A global pose: x, y in arena units, heading in radians, counter-clockwise from +x.
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
};

/// One robot seen by another, in the seer's own polar frame (angle 0 = its heading, CCW positive).
struct Percept {
  int32_t id = 0;
  Role role = Role::kChaser;
  uint8_t fields = 0;     // FieldBits
  double distance = 0.0;  // centre to centre
  double angle = 0.0;     // radians in (-pi, pi]
};

/// pursuit/experiment: what every process needs to join. Transient-local, so late joiners get it.
struct Experiment {
  uint64_t experiment_id = 0;  // hash of config text and seed
  std::string config_text;     // the whole effective config, TOML; at most kMaxConfigText bytes
};

// kSaveFailed: a save was asked for (or due) and the table could not be written (its log says why).
enum class StatusKind : uint8_t { kReady = 0, kSaving = 1, kSaved = 2, kBye = 3, kSaveFailed = 4 };

/// Counts one receiver kept about one incoming link (topic kind, sender).
struct LinkCounters {
  Topic topic = Topic::kObservation;
  int32_t sender = 0;
  uint32_t dropped = 0;     // injected loss
  uint32_t delayed = 0;     // injected delay
  uint32_t duplicated = 0;  // injected duplicates
  uint32_t stale = 0;       // samples of a past cycle or round, ignored
  uint32_t rejected = 0;    // failed validation (bad id, NaN, wrong experiment, ...)
};

/// pursuit/status: robots -> world (ready after loading tables, saving, bye with its counters).
struct RobotStatus {
  uint64_t experiment_id = 0;
  int32_t robot_id = 0;
  StatusKind kind = StatusKind::kReady;
  uint32_t rounds_trained = 0;  // rounds in the robot's Q-table (0 for the escapee)
  uint32_t deadline_expiries = 0;
  uint8_t link_count = 0;
  std::array<LinkCounters, kMaxLinkCounters> links{};
  // Teammate forecast error (Section IV.A), with kBye from a chaser: the predicted position of a
  // teammate against its later true report, one cycle ahead and across missing reports.
  uint64_t forecast_count = 0;
  double forecast_mean = 0.0;
  double forecast_rms = 0.0;
  double forecast_max = 0.0;
  uint64_t forecast_gap_count = 0;
  double forecast_gap_rms = 0.0;
};

/// pursuit/obs/<id>: what the world tells one robot at the start of cycle (round, cycle).
struct Observation {
  uint64_t experiment_id = 0;
  uint32_t round = 0;  // 1-based
  uint32_t cycle = 0;  // 0-based within the round
  int32_t robot_id = 0;
  Pose pose;           // own global pose
  double speed = 0.0;  // own speed this cycle (units per cycle, signed: backward < 0)
  uint8_t percept_count = 0;
  std::array<Percept, kMaxPercepts> percepts{};
  double wall_distance = 0.0;  // to the nearest wall or obstacle edge, from the robot's centre
  double wall_angle = 0.0;     // its relative angle
  double wall_ahead = 0.0;     // free distance straight ahead to a wall or obstacle
  Contact wall_contact = Contact::kNone;      // walls and obstacles
  Contact teammate_contact = Contact::kNone;  // other chasers (for the escapee: any chaser)
  bool escapee_contact = false;               // touching the escapee (chasers only)
  bool round_over = false;   // final observation of the round: answer it, then the next round starts
  bool captured = false;     // with round_over: the chasers won
  int32_t captor = 0;        // with captured: the chaser that seized the escapee
  bool evaluation = false;   // an evaluation round: frozen greedy policy, no learning
  uint8_t escapee_strategy = 0;  // EscapeeStrategy in force (the world applies control switches)
  // Which round this is for the robots' random streams: the training round (1-based), or in an
  // evaluation round the checkpoint it evaluates (training rounds done) and its 1-based index.
  // The wire `round` counts training and evaluation rounds together, so a stream keyed by it would
  // shift whenever evaluation is added or resized; these keep training's streams untouched.
  uint32_t training_round = 0;
  uint32_t eval_index = 0;  // 0 in training rounds
};

/// Copies `from` into `to` as far as any reader looks: every field, but only the first
/// percept_count percepts (the rest of `to`'s array keeps what it held). Readers go by
/// percept_count, and a sample is copied several times per cycle (LocalBus's queue, the chaser's
/// cycle), so this copies a third of the bytes with three chasers.
inline void assign_observation(Observation& to, const Observation& from) {
  static_assert(std::is_trivially_copyable_v<Observation> && std::is_standard_layout_v<Observation>);
  constexpr std::size_t head = offsetof(Observation, percepts);
  constexpr std::size_t tail = head + sizeof(Observation::percepts);
  const auto* src = reinterpret_cast<const unsigned char*>(&from);
  auto* dst = reinterpret_cast<unsigned char*>(&to);
  const std::size_t used = from.percept_count < kMaxPercepts ? from.percept_count : kMaxPercepts;
  std::memcpy(dst, src, head);
  std::memcpy(dst + head, src + head, used * sizeof(Percept));
  std::memcpy(dst + tail, src + tail, sizeof(Observation) - tail);
}

/// The key a robot splits its per-round random streams by: (training round, 0) in training,
/// (checkpoint, 1-based evaluation index) in evaluation. Independent of the wire round number.
inline uint64_t stream_round(const Observation& obs) {
  return (static_cast<uint64_t>(obs.training_round) << 32) | obs.eval_index;
}

/// pursuit/report/<id>: the paper's ON_MESSAGE, chaser -> its teammates.
struct TeamReport {
  uint64_t experiment_id = 0;
  uint32_t round = 0;
  uint32_t cycle = 0;
  int32_t robot_id = 0;
  Pose pose;  // global
  double speed = 0.0;
  bool escapee_seen = false;
  double escapee_distance = 0.0;  // relative to the reporter, in the reporter's frame
  double escapee_angle = 0.0;
};

/// The paper's Simple Action Set, plus kSteer for the escapee's continuous heading.
enum class Move : uint8_t {
  kForward = 0,
  kStop = 1,
  kTurnLeft = 2,
  kTurnRight = 3,
  kBackward = 4,
  kLeftBack = 5,
  kRightBack = 6,
  kSteer = 7,  // turn by Action::turn (clamped to the robot's turn limit), then forward
};
constexpr int kSimpleMoveCount = 7;
constexpr int kMoveCount = 8;

/// What a chaser knew and was paid when it chose a move: carried by its Action so that the world
/// can show it to viewers (WorldState::traces) and keep it in recordings. Informational only: the
/// world's physics never reads it, so it changes no result. The escapee's trace stays empty.
struct Trace {
  double reward = 0.0;          // credited for its previous move at this cycle (Table 1 + formation)
  bool estimate_known = false;  // its fused estimate of the escapee's position
  double estimate_x = 0.0;
  double estimate_y = 0.0;
  int32_t mate = 0;             // the nearest teammate it tracks (0: none known)
  bool mate_forecast = false;   // that teammate's position is the Kalman forecast (no report this cycle)
  double mate_x = 0.0;
  double mate_y = 0.0;
  uint16_t reports = 0;       // bit i-1: chaser i's report of this cycle was there at the decision
  uint16_t reports_lost = 0;  // bit i-1: chaser i's report was told lost (fault injection)
};

/// pursuit/action/<id>: a robot's move for cycle (round, cycle).
struct Action {
  uint64_t experiment_id = 0;
  uint32_t round = 0;
  uint32_t cycle = 0;
  int32_t robot_id = 0;
  Move move = Move::kStop;
  double turn = 0.0;  // radians, only for kSteer
  Trace trace;
};

/// One robot in a WorldState.
struct RobotPose {
  int32_t id = 0;
  Pose pose;
};

/// The bit of robot `id` in a sight mask (WorldState::sees): escapee bit 0, chaser i bit i.
inline uint16_t sight_bit(int32_t id) {
  return static_cast<uint16_t>(id == kEscapeeId ? 1u : (id >= 1 && id <= kMaxChasers ? 1u << id : 0u));
}

/// pursuit/state: all poses and the paper's Environment area, world -> viewers and recorders.
struct WorldState {
  uint64_t experiment_id = 0;
  uint32_t round = 0;
  uint32_t cycle = 0;
  uint8_t robot_count = 0;
  std::array<RobotPose, kMaxRobots> robots{};
  uint32_t rounds_done = 0;
  uint32_t captures = 0;
  uint32_t last_capture_cycles = 0;  // "Used Steps"
  uint32_t sleep_ms = 0;
  bool paused = false;
  uint8_t escapee_strategy = 0;
  uint64_t state_hash = 0;
  /// Per robot (same order as robots): whom it sensed in this cycle's observation (sight_bit),
  /// and the trace of the action it answered the previous observation with.
  std::array<uint16_t, kMaxRobots> sees{};
  std::array<Trace, kMaxRobots> traces{};
  uint32_t acted = 0;  // bit per robot (same order): its action for the last cycle arrived, so traces[i] is of it
  uint32_t cycle_latency_us = 0;  // the last cycle, observations out to the last action in (bus clock)
};

/// pursuit/round: the outcome of one round, world -> all.
struct RoundResult {
  uint64_t experiment_id = 0;
  uint32_t round = 0;
  bool captured = false;
  uint32_t cycles = 0;
  int32_t captor = 0;
  uint64_t state_hash = 0;  // hash of the world state at the round's end
  bool evaluation = false;  // an evaluation round (not counted as training)
  bool last = false;        // no round follows: robots save and say bye
};

enum class Command : uint8_t {
  kRun = 0,
  kStop = 1,
  kPause = 2,
  kResume = 3,
  kSave = 4,
  kEscapeeStrategy = 5,
  kSleepTime = 6,
  kStep = 7,  // while paused: one more cycle, then paused again
  // World -> robots only: every process speaking as robot `Control::robot` but the participant of
  // `Control::keep` leaves (a second process started with the same --id). Not a user's word.
  kLeave = 8,
};
/// The control surface's word for a command ("run", "stop", "pause", "resume", "step", "save",
/// "strategy", "sleep") -> the command; false if the word is none of them.
bool parse_command(const std::string& word, Command* out);

/// Escapee strategies (the paper's RunnerAIBase subclasses).
enum class EscapeeStrategy : uint8_t { kBack = 0, kRandom = 1, kHuman = 2 };
/// "back" | "random" | "human" -> strategy; false if the name is none of them.
bool parse_escapee_strategy(const std::string& name, EscapeeStrategy* out);
/// The strategy's name as the config and the control surface spell it ("unknown" if out of range).
const char* escapee_strategy_name(EscapeeStrategy strategy);

/// pursuit/control: ctl and viewer -> world (which relays to robots what concerns them).
struct Control {
  uint64_t experiment_id = 0;  // must be the experiment's: 0 matches none (pursuit ctl learns the id first)
  int32_t sender = 0;
  uint32_t sequence = 0;
  Command command = Command::kRun;
  EscapeeStrategy strategy = EscapeeStrategy::kBack;  // kEscapeeStrategy
  uint32_t sleep_ms = 0;                              // kSleepTime
  int32_t robot = 0;                                  // kLeave: the robot claimed twice
  std::array<uint8_t, 16> keep{};                     // kLeave: Origin bytes of the process kept
};

/// Bit flags of HumanInput::keys.
enum KeyBits : uint8_t { kKeyUp = 1, kKeyDown = 2, kKeyLeft = 4, kKeyRight = 8 };

/// pursuit/human: arrow keys held, terminal or web controller -> escapee.
struct HumanInput {
  uint64_t experiment_id = 0;
  uint32_t sequence = 0;
  uint8_t keys = 0;  // KeyBits
};

}  // namespace pursuit::bus
