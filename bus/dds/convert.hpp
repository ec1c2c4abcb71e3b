#pragma once
// Conversion between the plain message structs (bus/messages.hpp) and the generated wire types
// (idl/pursuit.idl), written once. Receiving validates: a sample with a NaN or infinite number, a
// robot id that does not match its per-robot topic, an enum out of range or a count over its bound
// is rejected with a reason and never delivered. Pure functions, testable without a participant.
// Only bus/dds and its tests include this header (it pulls in generated code).

#include <fastcdr/exceptions/Exception.h>

#include <optional>
#include <string>
#include <type_traits>

#include "bus/counters.hpp"
#include "bus/messages.hpp"
#include "pursuit.h"
#include "pursuitPubSubTypes.h"

namespace pursuit::bus {

/// Plain -> wire. Returns "" or, for a config text over kMaxConfigText, an error naming it.
std::string to_wire(const Experiment& in, wire::Experiment* out);
void to_wire(const RobotStatus& in, wire::RobotStatus* out);
void to_wire(const Observation& in, wire::Observation* out);
void to_wire(const TeamReport& in, wire::TeamReport* out);
void to_wire(const Action& in, wire::Action* out);
void to_wire(const WorldState& in, wire::WorldState* out);
void to_wire(const RoundResult& in, wire::RoundResult* out);
void to_wire(const Control& in, wire::Control* out);
void to_wire(const HumanInput& in, wire::HumanInput* out);

/// Wire -> plain, field by field. Rejects (kOversized) only a count beyond what the struct holds;
/// everything else is the receiver's to check, once, with bus/sample_checks.hpp.
std::optional<Reject> from_wire(const wire::Experiment& in, Experiment* out);
std::optional<Reject> from_wire(const wire::RobotStatus& in, RobotStatus* out);
std::optional<Reject> from_wire(const wire::Observation& in, Observation* out);
std::optional<Reject> from_wire(const wire::TeamReport& in, TeamReport* out);
std::optional<Reject> from_wire(const wire::Action& in, Action* out);
std::optional<Reject> from_wire(const wire::WorldState& in, WorldState* out);
std::optional<Reject> from_wire(const wire::RoundResult& in, RoundResult* out);
std::optional<Reject> from_wire(const wire::Control& in, Control* out);
std::optional<Reject> from_wire(const wire::HumanInput& in, HumanInput* out);

/// Samples that CheckedType could not deserialize on this thread so far. Fast DDS 2.9 skips such a
/// sample inside take_next_sample and says nothing, so the bus counts them by this number.
uint64_t malformed_samples();

namespace detail {
void count_malformed_sample();
}

/// The generated type support `PubSub` (wire::XPubSubType), as registered with Fast DDS, with a
/// deserialize that never throws. The generated one catches only NotEnoughMemoryException, but Fast
/// CDR throws BadParamException for a bad encapsulation header or a boolean octet other than 0 and
/// 1: one such sample from anyone on the domain escaped take_next_sample and ended the process
/// (found by tests/fuzz/wire_fuzz.cpp). Any failure is counted in malformed_samples().
template <class PubSub>
class CheckedType final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      ok = false;
    }
    if (!ok) detail::count_malformed_sample();
    return ok;
  }
};

/// The sender a received sample is counted against (its link), before it is trusted: the topic's
/// robot for per-robot topics, the claimed id for status and control, else world or tool.
int32_t claimed_sender(const wire::Experiment&);
int32_t claimed_sender(const wire::RobotStatus& in);
int32_t claimed_sender(const wire::Observation&);
int32_t claimed_sender(const wire::TeamReport& in);
int32_t claimed_sender(const wire::Action& in);
int32_t claimed_sender(const wire::WorldState&);
int32_t claimed_sender(const wire::RoundResult&);
int32_t claimed_sender(const wire::Control& in);
int32_t claimed_sender(const wire::HumanInput&);

}  // namespace pursuit::bus
