#pragma once
// How a DdsBus joins the system: domain, QoS profile, transport, discovery. It is the [bus] section
// of an experiment file (bus/params.hpp convention), plus the per-process fields the mains set.

#include <cstdint>
#include <string>

#include "bus/dds/security_options.hpp"

namespace pursuit::bus {

/// The largest Fast DDS participant id (its ports stay below 65536 on domain 0).
constexpr int32_t kMaxParticipantId = 119;

/// RTPS well-known ports as Fast DDS numbers them (its defaults, which the profiles file keeps):
/// domain d owns [kPortBase + kPortsPerDomain * d, that + kPortsPerDomain).
constexpr uint32_t kPortBase = 7400;
constexpr uint32_t kPortsPerDomain = 250;
constexpr uint32_t first_port(int32_t domain) {
  return kPortBase + kPortsPerDomain * static_cast<uint32_t>(domain);
}
/// Participant `id`'s unicast ports on `domain` (domain, id >= 0): discovery and user data.
struct UnicastPorts {
  uint32_t metatraffic = 0;
  uint32_t user = 0;
};
constexpr UnicastPorts unicast_ports(int32_t domain, int32_t id) {
  const uint32_t p = first_port(domain) + 2 * static_cast<uint32_t>(id);
  return {p + 10, p + 11};
}

/// Options of one DdsBus (one DomainParticipant).
struct DdsOptions {
  int32_t domain = 0;                 // DDS domain id
  std::string profile = "reliable";   // QoS of the per-cycle topics: reliable | lossy | best_effort
  std::string transport = "default";  // default (shared memory + UDPv4) | udp | shm
  bool data_sharing = true;  // Fast DDS data-sharing on one host where the QoS profile allows it (best-effort per-cycle topics)
  std::string discovery = "multicast";  // multicast | peers | server
  std::string peers;                  // discovery = peers: "IP[:port],IP[:port],..."
  uint32_t peers_range = 16;          // participants tried per peer given without a port
  std::string server;                 // discovery = server: "IP:PORT[;IP:PORT]" of `fastdds discovery`
  std::string qos_file;               // QoS XML; empty = bus/qos/pursuit_qos.xml of the source tree
  std::string dispatch = "waitset";   // how spin() learns of data: waitset | listener
  uint32_t liveliness_ms = 800;       // participant lease: a peer silent this long is lost; 0 = not watched
  bool watch = true;  // robots and world also offer a liveliness of their own (DdsBus, "the watch"); needs liveliness_ms

  // Per process, set by the main from its flags (not part of the shared [bus] section).
  int32_t self_id = 0;          // Bus::self(): robot id, kWorldId or a tool id
  int32_t participant_id = -1;  // Fast DDS participant id (fixes its ports); -1 = first free (participant.hpp)
  SecurityOptions security;     // the [security] section and this process's identity; dir "" = off

  /// The [bus] keys (bus/params.hpp convention).
  template <class V>
  void visit(V& v) {
    v("domain", domain,
      "DDS domain id (pick one per experiment on a shared network; pursuit run takes it if no other "
      "run on the machine holds it, and leases a free one if it is 0 or held)",
      0, 232);
    v("profile", profile, "QoS of per-cycle topics: reliable | lossy (reliable, for links that drop packets) | best_effort");
    v("transport", transport, "default (shared memory + UDPv4) | udp | shm");
    v("data_sharing", data_sharing,
      "Fast DDS data-sharing between processes on one host, where the QoS profiles allow it (the best-effort per-cycle topics); false: the network path everywhere");
    v("discovery", discovery, "multicast | peers (bus.peers) | server (bus.server)");
    v("peers", peers, "discovery = peers: comma-separated IP[:port] initial peers");
    v("peers_range", peers_range, "participants tried on a peer given without a port", 1, 120);
    v("server", server, "discovery = server: IP:PORT of a `fastdds discovery` server");
    v("qos_file", qos_file, "QoS profiles XML; empty = the build's bus/qos/pursuit_qos.xml");
    v("dispatch", dispatch, "how spin() learns of data: waitset | listener");
    v("liveliness_ms", liveliness_ms,
      "a robot or world silent this long (crashed, frozen) is reported lost; 0 = never", 0u, 600'000u);
    v("watch", watch,
      "robots and world also assert a liveliness of their own on pursuit/status and pursuit/experiment (lease "
      "2 x liveliness_ms), so that a peer's end is seen where discovery never reports it (a discovery-server "
      "client the server dropped for a moment); false: the participant lease alone");
  }
  /// "" if the options are consistent, else a one-line message naming the key.
  std::string check() const;
  /// Whether this process offers and reads the watch's liveliness: robots and the world, with
  /// `watch` and a lease; tools (ids >= kFirstToolId) read with Fast DDS's default, which any
  /// offered liveliness satisfies, so they join experiments of any such setting.
  bool watching() const;
  /// The watch's lease: twice the participant lease, so that the participant lease stays the first
  /// to notice what it can notice, and a hold-up of up to one lease trips neither.
  int64_t watch_lease_ns() const { return 2 * static_cast<int64_t>(liveliness_ms) * 1'000'000; }
};

/// The QoS file a DdsBus loads for `options` (resolves the empty default).
std::string qos_file_path(const DdsOptions& options);

}  // namespace pursuit::bus
