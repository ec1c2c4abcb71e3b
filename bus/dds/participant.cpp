#include "bus/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bus/dds/security_options.hpp"

namespace pursuit::bus {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

// DDS-Security through the builtin plugins, with this process's identity; the folder is checked
// first, so a missing or garbled file is named instead of a refused participant.
void secure(fdds::DomainParticipantQos& pqos, const DdsOptions& opt) {
  const std::string identity =
      opt.security.identity.empty() ? security_identity(opt.self_id) : opt.security.identity;
  const std::string bad = check_security_files(opt.security.dir, identity);
  if (!bad.empty()) throw std::runtime_error(bad);
  const SecurityFiles f = security_files(opt.security.dir, identity);
  auto& props = pqos.properties().properties();
  auto set = [&props](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Whether /dev/shm holds Fast DDS's lock file of shared-memory port `port` (boost's shared
// folder on Linux; the name is SharedMemGlobal's "fastrtps_port<P>" with RobustExclusiveLock's "_el").
bool shm_port_lock_exists(uint32_t port) {
  struct stat st {};
  return ::stat(("/dev/shm/fastrtps_port" + std::to_string(port) + "_el").c_str(), &st) == 0;
}

// The participant ids this process's participants hold (participant_qos chose them).
std::mutex g_held_mutex;
std::set<int32_t> g_held;

}  // namespace

void release_participant_id(int32_t id) {
  const std::lock_guard<std::mutex> lock(g_held_mutex);
  g_held.erase(id);
}

int32_t first_participant_id_without_port_locks(int32_t domain, const std::function<bool(uint32_t)>& has_lock,
                                                const std::function<bool(int32_t)>& held_here) {
  if (domain < 0) return -1;
  for (int32_t id = 0; id <= kMaxParticipantId; ++id) {
    const UnicastPorts ports = unicast_ports(domain, id);
    if (ports.user > 65535) break;
    if (!has_lock(ports.metatraffic) && !has_lock(ports.user) && !(held_here && held_here(id))) return id;
  }
  return -1;
}

eprosima::fastrtps::Duration_t to_duration(Nanos ns) {
  ns = std::max<Nanos>(ns, 0);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1'000'000'000),
                                        static_cast<uint32_t>(ns % 1'000'000'000));
}

std::string load_qos_profiles(const DdsOptions& opt) {
  const std::string qos_path = qos_file_path(opt);
  if (!std::ifstream(qos_path).good()) {
    throw std::runtime_error("bus.qos_file: cannot read QoS profiles '" + qos_path + "'");
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(qos_path) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("bus.qos_file: '" + qos_path + "' is not a valid Fast DDS profiles file");
  }
  return qos_path;
}

fdds::DomainParticipantQos participant_qos(const DdsOptions& opt, const std::string& name) {
  const std::string qos_path = load_qos_profiles(opt);
  fdds::DomainParticipantQos pqos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile("pursuit_participant", pqos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("bus.qos_file: '" + qos_path + "' has no participant profile 'pursuit_participant'");
  }
  pqos.name(name);
  pqos.wire_protocol().participant_id = opt.participant_id;
  if (opt.participant_id < 0 && opt.transport != "udp") {
    // Past every port a live or a killed participant locked (see the header); Fast DDS still moves
    // on from there if a port is busy, as it does from id 0.
    const std::lock_guard<std::mutex> lock(g_held_mutex);
    const int32_t id = first_participant_id_without_port_locks(
        opt.domain, shm_port_lock_exists, [](int32_t held) { return g_held.count(held) > 0; });
    if (id >= 0) g_held.insert(id);
    pqos.wire_protocol().participant_id = id;
  }

  // Transports are chosen here, not in XML, so one [bus] key switches them.
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = opt.peers_range;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  if (opt.transport != "udp") pqos.transport().user_transports.push_back(shm);
  if (opt.transport != "shm") pqos.transport().user_transports.push_back(udp);

  auto& builtin = pqos.wire_protocol().builtin;
  if (opt.liveliness_ms != 0) {
    // The participant lease is what notices a dead or frozen peer (DdsBus::poll_liveliness). Writer
    // liveliness QoS does not, in Fast DDS 2.9.1: any live participant's AUTOMATIC or
    // MANUAL_BY_PARTICIPANT assertions keep every remote writer of that kind alive
    // (eProsima/Fast-DDS#4373, fixed after 2.9), and MANUAL_BY_TOPIC would need writes a paused
    // world does not make.
    const Nanos lease = static_cast<Nanos>(opt.liveliness_ms) * kMillis;
    builtin.discovery_config.leaseDuration = to_duration(lease);
    builtin.discovery_config.leaseDuration_announcementperiod = to_duration(lease / kAnnouncementsPerLease);
  }
  if (opt.discovery == "peers") {
    std::stringstream list(opt.peers);
    std::string item;
    while (std::getline(list, item, ',')) {
      frtps::Locator_t loc;
      const std::size_t colon = item.find(':');
      frtps::IPLocator::setIPv4(loc, item.substr(0, colon));
      // Port 0: Fast DDS tries the well-known ports of participant ids 0..peers_range-1.
      loc.port = colon == std::string::npos ? 0 : static_cast<uint32_t>(std::stoul(item.substr(colon + 1)));
      builtin.initialPeersList.push_back(loc);
    }
  } else if (opt.discovery == "server") {
    eprosima::fastdds::rtps::RemoteServerList_t servers;
    if (!eprosima::fastdds::rtps::load_environment_server_info(opt.server, servers)) {
      throw std::runtime_error("bus.server: cannot parse '" + opt.server + "' as IP:PORT");
    }
    builtin.discovery_config.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers = servers;
    // Fast DDS's 450 ms sync period makes the first match take about a second.
    builtin.discovery_config.discoveryServer_client_syncperiod = to_duration(100 * kMillis);
  }
  if (opt.security.enabled()) secure(pqos, opt);
  return pqos;
}

}  // namespace pursuit::bus
