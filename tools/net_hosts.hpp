#pragma once
// Hosts on one machine, for what needs a real network: Linux network namespaces joined by veth
// pairs to a bridge (in a switch namespace of its own, so the machine's own network is untouched).
// Processes started through wrap() talk over UDP across the bridge; each namespace has its own
// Fast DDS host id, so no shared memory or data-sharing crosses between them. Each host can drop a
// share of the UDP packets it receives (nftables, `numgen random`): real packet loss, independent
// per packet and per receiver, for `pursuit bench --loss` and the loss tests.
//
// Needs root, iproute2 and nftables (tools/setup installs both). Every command is run without a
// shell (run_program); a failing one throws with its command line and output.

#include <cstdint>
#include <string>
#include <vector>

namespace pursuit::tools {

class NetHosts {
 public:
  /// "" if hosts can be made here, else why not (one line: not root, no ip, no nft).
  static std::string unavailable();

  /// Makes `hosts` namespaces (10.77.0.1, 10.77.0.2, ... on one /24, multicast routed to the bridge,
  /// so DDS multicast discovery works) without loss. `log_path` gets every command's output.
  NetHosts(int hosts, std::string log_path);
  /// Kills what still runs in the namespaces, then deletes them.
  ~NetHosts();
  NetHosts(const NetHosts&) = delete;
  NetHosts& operator=(const NetHosts&) = delete;

  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int host) const { return names_.at(static_cast<std::size_t>(host)); }
  std::string address(int host) const;
  /// `argv` as run on `host`: ip netns exec <name> argv...
  std::vector<std::string> wrap(int host, const std::vector<std::string>& argv) const;
  /// `argv` of the run's process `process` on a host of its own: the world on host 0, the escapee
  /// on 1, chaser K on 1 + K (anything else on 0). What RunOptions::wrap takes.
  std::vector<std::string> wrap_run_process(const std::string& process, const std::vector<std::string>& argv) const;
  /// From now on every host drops each UDP packet it receives from the bridge with probability
  /// permille / 1000 (0: no loss). Loopback traffic is never dropped.
  void set_loss_permille(int permille);
  /// UDP packets the hosts dropped since they were made.
  uint64_t dropped();

 private:
  void teardown() noexcept;
  void delete_all();
  void run(const std::vector<std::string>& argv);  // throws, naming the command, unless it exits 0
  std::vector<std::string> in(const std::string& ns, std::vector<std::string> argv) const;
  uint64_t read_counters();

  std::string log_path_;
  std::string ip_, nft_;
  std::string tag_;
  std::string switch_;
  std::vector<std::string> names_;
  bool made_switch_ = false;
  uint64_t dropped_before_ = 0;  // counted by rules since flushed
};

}  // namespace pursuit::tools
