// Fuzz target: one received DDS sample of any wire type. Input: byte 0 picks the type (mod 9),
// byte 1 is unused (it was the topic's robot id, kept so the corpus stays valid), the rest is the
// serialized payload as Fast DDS hands it to the type (4-byte encapsulation, then CDR). The sample
// is deserialized by the same type the bus registers, converted with from_wire, and checked as a
// receiver checks it (check_content, the default arena for poses). An accepted sample must hold
// only finite numbers and survive to_wire -> from_wire unchanged.

#include <cmath>
#include <cstdint>
#include <cstring>

#include "bus/dds/convert.hpp"
#include "bus/sample_checks.hpp"
#include "pursuitPubSubTypes.h"
#include "tests/fuzz/fuzz_check.hpp"

namespace pursuit::bus {
namespace {

using fuzz::require;

bool finite(const Pose& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.heading); }
bool finite(const Trace& t) {
  return std::isfinite(t.reward) && std::isfinite(t.estimate_x) && std::isfinite(t.estimate_y) &&
         std::isfinite(t.mate_x) && std::isfinite(t.mate_y);
}

bool finite(const Experiment&) { return true; }
bool finite(const RobotStatus& m) {
  return std::isfinite(m.forecast_mean) && std::isfinite(m.forecast_rms) &&
         std::isfinite(m.forecast_max) && std::isfinite(m.forecast_gap_rms);
}
bool finite(const Observation& m) {
  bool ok = finite(m.pose) && std::isfinite(m.speed) && std::isfinite(m.wall_distance) &&
            std::isfinite(m.wall_angle) && std::isfinite(m.wall_ahead);
  for (const Percept& p : m.percepts) ok = ok && std::isfinite(p.distance) && std::isfinite(p.angle);
  return ok;
}
bool finite(const TeamReport& m) {
  return finite(m.pose) && std::isfinite(m.speed) && std::isfinite(m.escapee_distance) &&
         std::isfinite(m.escapee_angle);
}
bool finite(const Action& m) { return std::isfinite(m.turn) && finite(m.trace); }
bool finite(const WorldState& m) {
  bool ok = true;
  for (const RobotPose& r : m.robots) ok = ok && finite(r.pose);
  for (const Trace& t : m.traces) ok = ok && finite(t);
  return ok;
}
bool finite(const RoundResult&) { return true; }
bool finite(const Control&) { return true; }
bool finite(const HumanInput&) { return true; }

template <class T, class W>
void send(const T& msg, W* out) {
  if constexpr (std::is_same_v<T, Experiment>) {
    require(to_wire(msg, out).empty(), "an accepted Experiment does not fit the wire");
  } else {
    to_wire(msg, out);
  }
}

// What a receiver decides of the sample's content.
template <class T>
bool receiver_rejects(const T& msg) {
  if constexpr (std::is_same_v<T, Observation> || std::is_same_v<T, TeamReport>) {
    return check_content(msg, ArenaBounds{}).has_value();
  } else if constexpr (std::is_same_v<T, Experiment> || std::is_same_v<T, RoundResult>) {
    return false;  // no content rule: the Experiment's text is parsed and checked as a config
  } else {
    return check_content(msg).has_value();
  }
}

template <class PubSub, class W, class T>
void one_sample(const uint8_t* data, std::size_t size) {
  CheckedType<PubSub> type;  // what the bus registers
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  W in;
  if (!type.deserialize(&payload, &in)) return;  // Fast DDS drops a sample that does not decode
  T msg;
  if (from_wire(in, &msg) || receiver_rejects(msg)) return;  // rejected and counted: fine
  require(finite(msg), "an accepted sample holds a non-finite number");

  // What we send of what we accepted is accepted again and means the same.
  W once;
  send(msg, &once);
  T again;
  require(!from_wire(once, &again) && !receiver_rejects(again), "to_wire of an accepted sample is rejected");
  W twice;
  send(again, &twice);
  require(once == twice, "to_wire -> from_wire changes an accepted sample");

  // And it travels: serialized and deserialized by the type, it is the same sample.
  eprosima::fastrtps::rtps::SerializedPayload_t out(type.m_typeSize);
  require(type.serialize(&once, &out), "an accepted sample does not serialize");
  W back;
  require(type.deserialize(&out, &back), "a serialized accepted sample does not deserialize");
  require(back == once, "serialize -> deserialize changes an accepted sample");
}

}  // namespace
}  // namespace pursuit::bus

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace pursuit::bus;
  namespace w = pursuit::wire;
  if (size < 2) return 0;
  const uint8_t* payload = data + 2;
  const std::size_t n = size - 2;
  switch (data[0] % 9) {
    case 0: one_sample<w::ExperimentPubSubType, w::Experiment, Experiment>(payload, n); break;
    case 1: one_sample<w::RobotStatusPubSubType, w::RobotStatus, RobotStatus>(payload, n); break;
    case 2: one_sample<w::ObservationPubSubType, w::Observation, Observation>(payload, n); break;
    case 3: one_sample<w::TeamReportPubSubType, w::TeamReport, TeamReport>(payload, n); break;
    case 4: one_sample<w::ActionPubSubType, w::Action, Action>(payload, n); break;
    case 5: one_sample<w::WorldStatePubSubType, w::WorldState, WorldState>(payload, n); break;
    case 6: one_sample<w::RoundResultPubSubType, w::RoundResult, RoundResult>(payload, n); break;
    case 7: one_sample<w::ControlPubSubType, w::Control, Control>(payload, n); break;
    case 8: one_sample<w::HumanInputPubSubType, w::HumanInput, HumanInput>(payload, n); break;
  }
  return 0;
}
