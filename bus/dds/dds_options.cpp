#include "bus/dds/dds_options.hpp"

#include <arpa/inet.h>

#include <sstream>

#include "bus/messages.hpp"
#include "bus/params.hpp"

namespace pursuit::bus {
namespace {

bool one_of(const std::string& s, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (s == a) return true;
  }
  return false;
}

// "IP" or "IP:PORT" with a dotted IPv4 address and a port in 1..65535.
bool valid_locator(const std::string& item, bool port_required) {
  const std::size_t colon = item.find(':');
  const std::string ip = item.substr(0, colon);
  in_addr addr{};
  if (inet_pton(AF_INET, ip.c_str(), &addr) != 1) return false;
  if (colon == std::string::npos) return !port_required;
  const std::string port = item.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  const long p = std::stol(port);
  return p >= 1 && p <= 65535;
}

// Checks a separated list of locators; returns the first bad item or "".
std::string bad_item(const std::string& list, char separator, bool port_required) {
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, separator)) {
    if (!valid_locator(item, port_required)) return item.empty() ? "(empty)" : item;
  }
  return "";
}

}  // namespace

std::string DdsOptions::check() const {
  if (!one_of(profile, {"reliable", "lossy", "best_effort"})) {
    return "bus.profile (" + profile + ") must be reliable, lossy or best_effort";
  }
  if (!one_of(transport, {"default", "udp", "shm"})) {
    return "bus.transport (" + transport + ") must be default, udp or shm";
  }
  if (!one_of(discovery, {"multicast", "peers", "server"})) {
    return "bus.discovery (" + discovery + ") must be multicast, peers or server";
  }
  if (!one_of(dispatch, {"waitset", "listener"})) {
    return "bus.dispatch (" + dispatch + ") must be waitset or listener";
  }
  if (std::string err = check_ranges(*this, "bus"); !err.empty()) return err;
  if (discovery == "peers") {
    if (peers.empty()) return "bus.peers must list IP[:port] peers when bus.discovery = peers";
    if (transport == "shm") return "bus.discovery = peers needs UDP: bus.transport must not be shm";
    const std::string bad = bad_item(peers, ',', false);
    if (!bad.empty()) return "bus.peers: '" + bad + "' is not IPv4[:port]";
  }
  if (discovery == "server") {
    if (server.empty()) return "bus.server must be IP:PORT when bus.discovery = server";
    if (transport == "shm") return "bus.discovery = server needs UDP: bus.transport must not be shm";
    const std::string bad = bad_item(server, ';', true);
    if (!bad.empty()) return "bus.server: '" + bad + "' is not IPv4:PORT";
  }
  if (liveliness_ms != 0 && liveliness_ms < 50) {
    return "bus.liveliness_ms (" + std::to_string(liveliness_ms) +
           ") must be 0 (not watched) or at least 50: a shorter lease mistakes scheduling delays for deaths";
  }
  if (participant_id < -1 || participant_id > kMaxParticipantId) {
    return "participant id must be -1 (auto) or 0.." + std::to_string(kMaxParticipantId);
  }
  return "";
}

bool DdsOptions::watching() const { return watch && liveliness_ms != 0 && self_id < kFirstToolId; }

std::string qos_file_path(const DdsOptions& options) {
  if (!options.qos_file.empty()) return options.qos_file;
  return std::string(PURSUIT_QOS_DIR) + "/pursuit_qos.xml";
}

}  // namespace pursuit::bus
