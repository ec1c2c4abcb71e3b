// Duplicate robots sent away must not leave a reliable writer holding an old sample for good
// (docs/failures.md, "A run slowed after duplicates left"). Fast DDS 2.9.1 could keep, in a
// volatile reliable writer, a sample that a reader which matched and left never acknowledged; the
// writer's heartbeats then span from that sample to the newest, a GAP over the whole span went
// with every sample, and the kept robot walked it one sequence number at a time, slower with every
// cycle. DdsBus trims the histories of its volatile reliable writers (DdsBus::Impl::publish).
//
// The test watches the run's own RTPS traffic on the loopback (a packet socket: root only) and
// checks the span of every heartbeat a user writer of the run's domain sends. The span is what the
// slowdown grew from, so the test needs no clock. Before any trim, 4 of 4 runs failed, the widest
// writer spanning 1,166 to 11,561 samples (more than the 150 rounds: per-robot writers); with the
// per-robot trim alone, 2 of 4 runs of a three-pair version still failed on the world's round
// results (66 and 74 samples); with both trims 4 of 4 spanned at most 15.

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/dds/process.hpp"
#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"

namespace {

namespace fs = std::filesystem;

// The widest span any user writer's heartbeat may have: the per-robot writers are emptied every 16
// samples, the status, round and control writers whenever every reader has acknowledged them all.
constexpr int64_t kMaxWidth = 64;

// RTPS heartbeats seen on the loopback for one domain: how many came from user writers, and the
// widest span (last - first available sample) among them.
class HeartbeatWatch {
 public:
  explicit HeartbeatWatch(int domain) : first_port_(7400 + 250 * domain) {
    fd_ = socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
    if (fd_ < 0) {
      error_ = std::string("packet socket: ") + std::strerror(errno);
      return;
    }
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_IP);
    where.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    const int buffer = 8 << 20;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    timeval tick{0, 100'000};  // recv wakes every 0.1 s to see stop_
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tick, sizeof tick);
    if (where.sll_ifindex == 0 || bind(fd_, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      error_ = std::string("binding the packet socket to lo: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { watch(); });
  }
  ~HeartbeatWatch() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) close(fd_);
  }
  const std::string& error() const { return error_; }
  uint64_t heartbeats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return heartbeats_;
  }
  int64_t widest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return widest_;
  }
  std::string widest_writer() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return widest_writer_;
  }

 private:
  void watch() {
    std::vector<uint8_t> packet(65536);
    while (!stop_) {
      const ssize_t n = recv(fd_, packet.data(), packet.size(), 0);
      if (n > 0) look_at(packet.data(), static_cast<size_t>(n));
    }
  }

  static uint32_t u32(const uint8_t* p, bool little) {
    return little ? (uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24)
                  : (uint32_t{p[3]} | uint32_t{p[2]} << 8 | uint32_t{p[1]} << 16 | uint32_t{p[0]} << 24);
  }
  static int64_t sequence(const uint8_t* p, bool little) {
    return static_cast<int64_t>(static_cast<int32_t>(u32(p, little))) * (int64_t{1} << 32) + u32(p + 4, little);
  }

  // One IPv4 packet: UDP to a port of our domain, carrying RTPS.
  void look_at(const uint8_t* ip, size_t n) {
    if (n < 20 || (ip[0] >> 4) != 4 || ip[9] != IPPROTO_UDP) return;
    const size_t ihl = static_cast<size_t>(ip[0] & 0x0f) * 4;
    if (n < ihl + 8 + 20) return;
    const int port = ip[ihl + 2] << 8 | ip[ihl + 3];
    if (port < first_port_ || port >= first_port_ + 250) return;
    const uint8_t* rtps = ip + ihl + 8;
    const size_t size = n - ihl - 8;
    if (std::memcmp(rtps, "RTPS", 4) != 0) return;
    std::string prefix;
    char hex[3];
    for (int i = 8; i < 20; ++i) {
      std::snprintf(hex, sizeof hex, "%02x", rtps[i]);
      prefix += hex;
    }
    size_t at = 20;
    while (at + 4 <= size) {
      const uint8_t id = rtps[at];
      const bool little = (rtps[at + 1] & 1) != 0;
      const size_t length = little ? (rtps[at + 2] | rtps[at + 3] << 8) : (rtps[at + 2] << 8 | rtps[at + 3]);
      const uint8_t* body = rtps + at + 4;
      const size_t left = size - at - 4;
      if (id == 0x07 && left >= 28) {  // HEARTBEAT: reader id, writer id, first, last, count
        const uint8_t kind = body[7];  // the writer's entity kind
        if (kind == 0x02 || kind == 0x03) {  // user-defined writers, with and without key
          const int64_t width = sequence(body + 16, little) - sequence(body + 8, little);
          std::lock_guard<std::mutex> lock(mutex_);
          heartbeats_++;
          if (width > widest_) {
            widest_ = width;
            std::ostringstream w;
            w << "writer " << prefix << ":" << std::hex << (u32(body + 4, false)) << std::dec << ", first "
              << sequence(body + 8, little) << ", last " << sequence(body + 16, little);
            widest_writer_ = w.str();
          }
        }
      }
      if (length == 0 && id != 0x01 && id != 0x09) break;  // the last submessage runs to the end
      at += 4 + length;
    }
  }

  int first_port_;
  int fd_ = -1;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  uint64_t heartbeats_ = 0;
  int64_t widest_ = 0;
  std::string widest_writer_;
};

TEST(DuplicateHistoryTest, NoWriterKeepsAnOldSampleAfterDuplicatesLeave) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root: it reads the run's packets on the loopback";
  const int domain_id = pursuit::testing::lease_domain();
  HeartbeatWatch watch(domain_id);
  ASSERT_TRUE(watch.error().empty()) << watch.error();

  // Declared before the processes, so it is removed after they are gone.
  const pursuit::testing::TempFolder folder("pursuit-dup-history");
  const fs::path& dir = folder.path();

  const std::string domain = std::to_string(domain_id);
  const std::string bin = PURSUIT_BIN_DIR;
  const std::vector<std::string> udp{"--domain", domain, "--set", "bus.transport=udp"};
  using pursuit::bus::testing::Child;
  auto program = [&](std::vector<std::string> argv, const std::string& log) {
    argv.insert(argv.end(), udp.begin(), udp.end());
    return std::make_unique<Child>(argv, (dir / log).string());
  };
  const auto world = program({bin + "/pursuit-world", "--out", (dir / "run").string(), "--set", "run.rounds=150",
                              "--set", "run.eval_rounds=0", "--set", "run.sleep_ms=0", "--set", "world.max_cycles=100"},
                             "world.log");
  std::vector<std::unique_ptr<Child>> robots;
  for (int id = 1; id <= 3; ++id) {
    robots.push_back(program({bin + "/pursuit-chaser", "--id", std::to_string(id), "--qtable-dir",
                              (dir / ("q" + std::to_string(id))).string()},
                             "chaser." + std::to_string(id) + ".log"));
  }
  robots.push_back(program({bin + "/pursuit-escapee"}, "escapee.log"));
  const auto world_log = [&] { return pursuit::testing::read_file(dir / "world.log"); };
  ASSERT_TRUE(pursuit::testing::wait_until([&] { return world_log().find("all robots ready") != std::string::npos; },
                                           std::chrono::seconds(60)))
      << world_log();

  // Five times a second chaser 2 and a second escapee, each pair once the world sent the last away.
  std::vector<std::unique_ptr<Child>> duplicates;
  for (int k = 1; k <= 5; ++k) {
    duplicates.push_back(program({bin + "/pursuit-chaser", "--id", "2", "--qtable-dir",
                                  (dir / ("q-again-" + std::to_string(k))).string()},
                                 "chaser.2.again." + std::to_string(k) + ".log"));
    duplicates.push_back(program({bin + "/pursuit-escapee"}, "escapee.again." + std::to_string(k) + ".log"));
    const auto gone = [&] {
      const std::string log = world_log();
      using pursuit::testing::occurrences;
      return occurrences(log, "chaser 2: the second process is gone") >= static_cast<size_t>(k) &&
             occurrences(log, "escapee (-1): the second process is gone") >= static_cast<size_t>(k);
    };
    ASSERT_TRUE(pursuit::testing::wait_until(gone, std::chrono::seconds(60))) << "pair " << k << "\n" << world_log();
  }

  const int world_status = world->wait_exit(240000);
  ASSERT_NE(world_status, -1) << world_log();
  EXPECT_TRUE(WIFEXITED(world_status) && WEXITSTATUS(world_status) == 0) << world_log();
  for (auto& d : duplicates) {
    const int status = d->wait_exit(30000);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "a duplicate was not sent away";
  }
  for (auto& r : robots) EXPECT_NE(r->wait_exit(30000), -1);

  std::printf("%llu heartbeats of user writers seen; the widest spans %lld samples (%s)\n",
              static_cast<unsigned long long>(watch.heartbeats()), static_cast<long long>(watch.widest()),
              watch.widest_writer().c_str());
  // The check can fail: the run's writers were seen heartbeating, many times.
  EXPECT_GT(watch.heartbeats(), 100u) << "too few heartbeats seen on lo for domain " << domain;
  EXPECT_LE(watch.widest(), kMaxWidth) << "a writer's history spans " << watch.widest() << " samples ("
                                       << watch.widest_writer() << "): it keeps an old sample";
}

}  // namespace
