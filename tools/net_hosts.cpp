#include "tools/net_hosts.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {

constexpr auto kCommandTimeout = std::chrono::seconds(20);
const char* const kTable = "pursuit_loss";

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

std::string NetHosts::unavailable() {
  if (geteuid() != 0) return "needs root (network namespaces and nftables)";
  if (find_program("ip").empty()) return "needs ip (Debian package iproute2)";
  if (find_program("nft").empty()) return "needs nft (Debian package nftables)";
  return "";
}

NetHosts::NetHosts(int hosts, std::string log_path)
    : log_path_(std::move(log_path)), ip_(find_program("ip")), nft_(find_program("nft")) {
  if (const std::string why = unavailable(); !why.empty()) throw std::runtime_error("network hosts: " + why);
  if (hosts < 1 || hosts > 200) throw std::invalid_argument("network hosts: count must be in [1, 200]");
  static std::atomic<int> made{0};
  tag_ = std::to_string(getpid() % 100000) + static_cast<char>('a' + made++ % 26);
  switch_ = "pursuit-sw-" + tag_;
  try {
    run({ip_, "netns", "add", switch_});
    made_switch_ = true;
    run({ip_, "-n", switch_, "link", "add", "pbr", "type", "bridge"});
    // Without a multicast querier a snooping bridge may stop forwarding discovery traffic.
    run({ip_, "-n", switch_, "link", "set", "pbr", "type", "bridge", "mcast_snooping", "0"});
    run({ip_, "-n", switch_, "link", "set", "pbr", "up"});
    for (int i = 0; i < hosts; ++i) {
      const std::string ns = "pursuit-h" + tag_ + "-" + std::to_string(i);
      const std::string host_if = "pv" + tag_ + "h" + std::to_string(i);
      const std::string switch_if = "pv" + tag_ + "s" + std::to_string(i);
      run({ip_, "netns", "add", ns});
      names_.push_back(ns);
      run({ip_, "link", "add", host_if, "type", "veth", "peer", "name", switch_if});
      run({ip_, "link", "set", switch_if, "netns", switch_});
      run({ip_, "link", "set", host_if, "netns", ns});
      run({ip_, "-n", switch_, "link", "set", switch_if, "master", "pbr"});
      run({ip_, "-n", switch_, "link", "set", switch_if, "up"});
      run({ip_, "-n", ns, "addr", "add", address(i) + "/24", "dev", host_if});
      run({ip_, "-n", ns, "link", "set", "lo", "up"});
      run({ip_, "-n", ns, "link", "set", host_if, "up"});
      run({ip_, "-n", ns, "route", "add", "224.0.0.0/4", "dev", host_if});
      run(in(ns, {nft_, "add", "table", "inet", kTable}));
      run(in(ns, {nft_, "add", "chain", "inet", kTable, "input", "{", "type", "filter", "hook", "input", "priority",
                  "0", ";", "policy", "accept", ";", "}"}));
    }
  } catch (...) {
    teardown();
    throw;
  }
}

NetHosts::~NetHosts() { teardown(); }

void NetHosts::teardown() noexcept {
  try {
    delete_all();
  } catch (const std::exception&) {
    // A log that cannot be written: nothing more can be done here.
  }
}

void NetHosts::delete_all() {
  const std::string pids_path = log_path_ + ".pids";
  for (const std::string& ns : names_) {
    // Whatever still runs there (a robot that outlived its run) goes first: a namespace with a
    // process in it is only unmounted, not freed.
    std::ofstream(pids_path, std::ios::trunc).close();
    run_program({ip_, "netns", "pids", ns}, pids_path, kCommandTimeout);
    std::istringstream pids(read_all(pids_path));
    for (long pid = 0; pids >> pid;) {
      if (pid > 1) kill(static_cast<pid_t>(pid), SIGKILL);
    }
    run_program({ip_, "netns", "del", ns}, log_path_, kCommandTimeout);
  }
  names_.clear();
  if (made_switch_) run_program({ip_, "netns", "del", switch_}, log_path_, kCommandTimeout);
  made_switch_ = false;
  std::remove(pids_path.c_str());
}

std::string NetHosts::address(int host) const { return "10.77.0." + std::to_string(host + 1); }

std::vector<std::string> NetHosts::in(const std::string& ns, std::vector<std::string> argv) const {
  std::vector<std::string> out = {ip_, "netns", "exec", ns};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

std::vector<std::string> NetHosts::wrap(int host, const std::vector<std::string>& argv) const {
  return in(name(host), argv);
}

std::vector<std::string> NetHosts::wrap_run_process(const std::string& process,
                                                    const std::vector<std::string>& argv) const {
  int host = 0;
  if (process == "escapee") host = 1;
  if (process.rfind("chaser.", 0) == 0) host = 1 + std::stoi(process.substr(7));
  return wrap(host, argv);
}

void NetHosts::run(const std::vector<std::string>& argv) {
  const std::string out = log_path_ + ".last";
  std::ofstream(out, std::ios::trunc).close();
  const int rc = run_program(argv, out, kCommandTimeout);
  const std::string text = read_all(out);
  std::ofstream(log_path_, std::ios::app) << "$ " << joined(argv) << "\n" << text;
  std::remove(out.c_str());
  if (rc != 0) {
    std::string first = text.substr(0, text.find('\n'));
    throw std::runtime_error("network hosts: `" + joined(argv) + "` failed (exit " + std::to_string(rc) +
                             (first.empty() ? "" : ": " + first) + ")");
  }
}

uint64_t NetHosts::read_counters() {
  uint64_t total = 0;
  const std::string out = log_path_ + ".counters";
  for (const std::string& ns : names_) {
    std::ofstream(out, std::ios::trunc).close();
    if (run_program(in(ns, {nft_, "list", "chain", "inet", kTable, "input"}), out, kCommandTimeout) != 0) continue;
    const std::string text = read_all(out);
    for (std::size_t at = text.find("packets "); at != std::string::npos; at = text.find("packets ", at + 8)) {
      total += std::strtoull(text.c_str() + at + 8, nullptr, 10);
    }
  }
  std::remove(out.c_str());
  return total;
}

void NetHosts::set_loss_permille(int permille) {
  if (permille < 0 || permille > 1000) throw std::invalid_argument("network hosts: loss must be in [0, 1000] per mille");
  dropped_before_ += read_counters();
  for (const std::string& ns : names_) {
    run(in(ns, {nft_, "flush", "chain", "inet", kTable, "input"}));
    if (permille == 0) continue;
    run(in(ns, {nft_, "add", "rule", "inet", kTable, "input", "iifname", "!=", "lo", "meta", "l4proto", "udp",
                "numgen", "random", "mod", "1000", "<", std::to_string(permille), "counter", "drop"}));
  }
}

uint64_t NetHosts::dropped() { return dropped_before_ + read_counters(); }

}  // namespace pursuit::tools
