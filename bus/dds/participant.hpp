#pragma once
// How every participant of Pursuit is set up, written once: DdsBus and pursuit-dds-baseline (the bare
// Fast DDS pattern `pursuit bench` compares against) take their participant QoS from here, so the
// baseline cannot drift from the real system. Includes Fast DDS: for bus/dds only.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastrtps/rtps/common/Time_t.h>

#include <cstdint>
#include <functional>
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

/// Fast DDS 2.9.1 resets a shared-memory port that a killed process left (a "zombie": its
/// `fastrtps_port<P>_el` lock file is there and nobody holds it) by unlinking it and making a new
/// one, but peers that had it open keep sending into the old one: a newcomer that lands there (the
/// first free port) hears nothing from them, for good (docs/failures.md). So a participant on
/// shared memory starts its port search at the first participant id whose two unicast ports have
/// no lock file at all: neither a live participant's nor a dead one's, and that this process does
/// not hold already (`held_here`). `has_lock(port)` says whether `fastrtps_port<port>_el` exists;
/// the ports are Fast DDS's (RTPS well-known port formula). Returns -1 (Fast DDS's own choice) if
/// every id up to the domain's last is taken.
int32_t first_participant_id_without_port_locks(int32_t domain, const std::function<bool(uint32_t)>& has_lock,
                                                const std::function<bool(int32_t)>& held_here);

/// participant_qos keeps the id it chose for this process until this is called with it (DdsBus
/// does when its participant is gone, or was refused): Fast DDS refuses a second participant of an
/// id in one process, and cleaning up the refused one broke the first (a crash in its teardown,
/// seen here). A participant that moved its ports off its id leaves that id's ports unlocked, so
/// the lock files alone would not say it is taken. -1 is ignored.
void release_participant_id(int32_t id);

/// The participant QoS of `options` under `name`: the file's pursuit_participant profile, the
/// participant id, the transports (bus.transport), the lease (bus.liveliness_ms), discovery
/// (multicast, peers or a server) and DDS-Security. Loads the profiles first. An id it chose is
/// held for this process until release_participant_id. Throws
/// std::runtime_error naming the culprit (a key, the file, a security file).
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const DdsOptions& options, const std::string& name);

}  // namespace pursuit::bus
