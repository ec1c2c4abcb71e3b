#pragma once
// How every participant of Pursuit is set up, written once: DdsBus and pursuit-dds-baseline (the bare
// Fast DDS pattern `pursuit bench` compares against) take their participant QoS from here, so the
// baseline cannot drift from the real system. Includes Fast DDS: for bus/dds only.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastrtps/rtps/common/Time_t.h>

#include <cstdint>
#include <string>

#include "bus/bus.hpp"
#include "bus/dds/dds_options.hpp"

namespace pursuit::bus {

/// A participant announces itself this many times per lease, so a few lost announcements are no death.
constexpr uint32_t kAnnouncementsPerLease = 8;

/// `ns` (clamped at 0) as a Fast DDS duration.
eprosima::fastrtps::Duration_t to_duration(Nanos ns);

/// Loads the QoS profiles file of `options` (bus.qos_file, or the build's bus/qos/pursuit_qos.xml)
/// into the participant factory and returns its path. Throws std::runtime_error naming the file if
/// it cannot be read or is not a Fast DDS profiles file.
std::string load_qos_profiles(const DdsOptions& options);

/// The participant QoS of `options` under `name`: the file's pursuit_participant profile, the
/// participant id, the transports (bus.transport), the lease (bus.liveliness_ms), discovery
/// (multicast, peers or a server) and DDS-Security. Loads the profiles first. Throws
/// std::runtime_error naming the culprit (a key, the file, a security file).
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const DdsOptions& options, const std::string& name);

}  // namespace pursuit::bus
