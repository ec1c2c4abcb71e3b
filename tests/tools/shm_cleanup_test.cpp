// Cleaning /dev/shm after a run takes only the run's own garbage. Files are told apart by their
// names and by who holds them, never by age alone: on a shared host other runs' files appear all
// the time, and a port's mutex (sem.fastrtps_port<P>_mutex) is held by nobody between the moments
// a port is opened. (A bench that swept every new unused file took a starting run's mutexes, and
// that run's robots never joined: the CI failure of IsolationTest.CtlConfirms... beside BenchTest.)
// A file a starting process takes up between the sweep's two looks is kept too (the CI failures of
// WebViewLiveTest and StopTest).

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tests/support/domains.hpp"
#include "tests/support/shm_names.hpp"
#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

std::string make_file(const std::string& name) {
  const std::string path = "/dev/shm/" + name;
  const int fd = ::open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
  EXPECT_GE(fd, 0) << path;
  ::close(fd);
  return path;
}

bool exists(const std::string& name) { return fs::exists("/dev/shm/" + name); }

// A shared-memory port file name of DDS domain `d` (`offset` past the domain's first port).
std::string port_file(int d, int offset) { return "fastrtps_port" + std::to_string(7400 + 250 * d + offset); }
// The named mutex Fast DDS takes while it opens that port: no process holds it otherwise.
std::string port_mutex(int d, int offset) { return "sem." + port_file(d, offset) + "_mutex"; }

// A transport segment's name as Fast DDS makes them (fastrtps_<16 hex digits>), never seen before.
std::string segment_name() {
  std::random_device rd;
  char id[17];
  std::snprintf(id, sizeof id, "%08x%08x", rd(), rd());
  return std::string("fastrtps_") + id;
}

using pursuit::testing::pool_name;

// Those of `names` that are in `found` (other tests' files come and go meanwhile: only this
// test's names are looked at).
std::set<std::string> only(const std::set<std::string>& found, const std::vector<std::string>& names) {
  std::set<std::string> out;
  for (const std::string& f : names) {
    if (found.count(f)) out.insert(f);
  }
  return out;
}

// A segment's owner opens and locks its "_el" file before it makes the segment, and holds it until
// the segment is gone: a pair goes only when nobody holds either file, at both looks.
TEST(ShmCleanupTest, ASegmentGoesOnlyWhenNeitherItNorItsLockIsHeldAtBothLooks) {
  const std::string old = segment_name();
  make_file(old);
  const std::set<std::string> before = fastdds_shm_files();
  const std::string garbage = segment_name();    // a dead process's pair
  const std::string locked = segment_name();     // an owner that holds only the lock
  const std::string starting = segment_name();   // taken up between the looks
  for (const std::string& s : {garbage, locked, starting}) {
    make_file(s);
    make_file(s + "_el");
  }
  const int lock_fd = ::open(("/dev/shm/" + locked + "_el").c_str(), O_RDONLY);
  ASSERT_GE(lock_fd, 0);
  const std::vector<std::string> names{old, garbage, garbage + "_el", locked, locked + "_el", starting,
                                       starting + "_el"};

  const std::set<std::string> candidates = only(unused_shm_files(before, -1, {}), names);
  EXPECT_EQ(candidates, (std::set<std::string>{garbage, garbage + "_el", starting, starting + "_el"}))
      << "an older segment and one whose lock is held are no candidates";
  const int start_fd = ::open(("/dev/shm/" + starting).c_str(), O_RDONLY);
  ASSERT_GE(start_fd, 0);
  EXPECT_EQ(remove_still_unused(candidates), 2);
  EXPECT_FALSE(exists(garbage) || exists(garbage + "_el")) << "an unheld pair is removed";
  EXPECT_TRUE(exists(locked) && exists(locked + "_el")) << "a segment whose lock is held is kept";
  EXPECT_TRUE(exists(starting) && exists(starting + "_el")) << "a pair taken up between the two looks is kept";
  EXPECT_TRUE(exists(old)) << "a file older than the group is not its to judge";
  ::close(lock_fd);
  ::close(start_fd);
  for (const std::string& f : names) fs::remove("/dev/shm/" + f);
}

// Port files as if left by departed participants of a leased domain (an unused port, its unused
// mutex, a port a live process holds) and of another domain (a port, and its mutex, which nobody
// holds while its run goes on). Offsets lie beyond any participant a test of this suite starts
// (10 + 2 * participant id).
struct DomainFiles {
  explicit DomainFiles(int first_offset)
      : domain(pursuit::testing::lease_domain()),
        stale(port_file(domain, first_offset)),
        stale_mutex(port_mutex(domain, first_offset)),
        held(port_file(domain, first_offset + 1)),
        elsewhere(port_file((domain + 1) % 233, first_offset + 2)),
        elsewhere_mutex(port_mutex((domain + 1) % 233, first_offset + 2)) {
    for (const std::string& f : all()) make_file(f);
    held_fd = ::open(("/dev/shm/" + held).c_str(), O_RDONLY);
  }
  ~DomainFiles() {
    if (held_fd >= 0) ::close(held_fd);
    for (const std::string& f : all()) fs::remove("/dev/shm/" + f);
  }
  std::vector<std::string> all() const { return {stale, stale_mutex, held, elsewhere, elsewhere_mutex}; }
  // What a removal by domain must leave: the unused two of the domain gone, the others kept.
  void expect_only_stale_removed() const {
    EXPECT_FALSE(exists(stale)) << "the domain's unused port file is removed";
    EXPECT_FALSE(exists(stale_mutex)) << "the domain's port mutex is removed";
    EXPECT_TRUE(exists(held)) << "a port file a live process holds is kept";
    EXPECT_TRUE(exists(elsewhere)) << "another domain's file is not this process's to judge";
    EXPECT_TRUE(exists(elsewhere_mutex)) << "another domain's port mutex was taken: its run's starting "
                                            "processes could open one port at once";
  }

  int domain;
  std::string stale, stale_mutex, held, elsewhere, elsewhere_mutex;
  int held_fd = -1;
};

// A viewer or the last run on a shared domain outlives peers and re-creates their port files by
// writing to them, under names that were already there when it started: counted by domain, such a
// file goes once nobody holds it, while another domain's files and a held one stay.
TEST(ShmCleanupTest, PortFilesOfTheDomainGoWhenUnusedWhateverTheirAge) {
  const DomainFiles files(240);
  ASSERT_GE(files.held_fd, 0);
  const std::set<std::string> before = fastdds_shm_files();  // all were there "at start"
  EXPECT_EQ(only(domain_port_files(files.domain), files.all()),
            (std::set<std::string>{files.stale, files.stale_mutex, files.held}));

  EXPECT_TRUE(only(unused_shm_files(before, -1, {}), files.all()).empty()) << "without a domain, no port is ours";
  // Even as new files, another domain's are never candidates.
  EXPECT_TRUE(only(unused_shm_files({}, -1, {}), files.all()).empty()) << "by age alone, nothing here is ours";
  const std::set<std::string> candidates = only(unused_shm_files(before, files.domain, {}), files.all());
  EXPECT_EQ(candidates, (std::set<std::string>{files.stale, files.stale_mutex}))
      << "held and other-domain files are no candidates";
  EXPECT_EQ(remove_still_unused(candidates), 2);
  files.expect_only_stale_removed();
}

// What `pursuit ctl`, `human` and `view` do on their way out: such a tool outlives the run it
// talked to, and the run's port files it mapped (or made again) would outlive them both. A new
// segment of another run's starting process is not the sweep's to judge.
TEST(ShmCleanupTest, ASweepRemovesTheDomainsUnusedPortFilesWhenItGoes) {
  const DomainFiles files(245);
  ASSERT_GE(files.held_fd, 0);
  const std::string starting = segment_name();
  {
    const DomainShmSweep sweep(files.domain);
    make_file(starting);  // made while it lives, not yet mapped
    EXPECT_TRUE(exists(files.stale)) << "nothing goes while the process is on the domain";
  }
  files.expect_only_stale_removed();
  EXPECT_TRUE(exists(starting)) << "a starting process's new segment was taken";
  fs::remove("/dev/shm/" + starting);
}

// The flake this guards against: a group (a bench's baseline, a sweep, `pursuit run`) ends while
// another run starts beside it on another domain. The group takes its own: its domain's port
// files, its children's data-sharing pools and the unheld segments that appeared meanwhile; never
// the other run's port mutexes or a pool of a process that is not its child.
TEST(ShmCleanupTest, AGroupTakesItsOwnFilesAndNoneOfARunBesideIt) {
  ProcessGroup group;
  const std::size_t child = group.spawn("true", {"/bin/true"}, "/dev/null");
  ASSERT_TRUE(group.wait_all(std::chrono::seconds(30)));
  const pid_t pid = group.child(child).pid;
  const int domain = pursuit::testing::lease_domain();
  const int other = pursuit::testing::lease_domain();

  const std::string segment = segment_name();
  const std::vector<std::string> own{port_file(domain, 246), port_mutex(domain, 246), pool_name(pid), segment,
                                     segment + "_el"};
  // The other run's: a mutex nobody holds between port openings, and a pool just made, not yet
  // mapped, by a writer that is not the group's child (another process id, low 16 bits).
  const std::vector<std::string> beside{port_mutex(other, 246), pool_name(static_cast<pid_t>((pid + 1) & 0xffff))};
  for (const auto* names : {&own, &beside}) {
    for (const std::string& f : *names) make_file(f);
  }
  const int removed = group.clean_shm(domain);
  for (const std::string& f : own) EXPECT_FALSE(exists(f)) << "the group's own file is left: " << f;
  for (const std::string& f : beside) EXPECT_TRUE(exists(f)) << "another run's file was taken: " << f;
  // The port files (of a leased domain) and the pool (of the group's child) are this group's alone.
  // The segment and its _el are not: to any group started before they were made they are unheld
  // files made since its start, so a test's group that cleans up meanwhile (ctest -j2) may take
  // them first. That is right for files nobody maps; live segments are mapped and left.
  EXPECT_GE(removed, 3);
  EXPECT_LE(removed, static_cast<int>(own.size()));
  for (const auto* names : {&own, &beside}) {
    for (const std::string& f : *names) fs::remove("/dev/shm/" + f);
  }
}

// A discovery server shares domain 0 with every other job's server on the node: the ports it owns
// (their exclusive locks held open) are looked up while it lives, and only those are removed.
TEST(ShmCleanupTest, OnlyThePortsAProcessOwnedAreRemoved) {
  const int domain = pursuit::testing::lease_domain();
  const std::vector<std::string> mine{port_file(domain, 248), port_file(domain, 248) + "_el", port_mutex(domain, 248)};
  const std::string other_mutex = port_mutex(domain, 249);  // another server's, between openings
  for (const std::string& f : mine) make_file(f);
  make_file(other_mutex);
  const int lock_fd = ::open(("/dev/shm/" + mine[1]).c_str(), O_RDONLY);
  ASSERT_GE(lock_fd, 0);
  const std::set<long> owned = ports_owned_by(::getpid());
  EXPECT_EQ(owned.count(7400 + 250 * domain + 248), 1u);
  EXPECT_EQ(owned.count(7400 + 250 * domain + 249), 0u);
  ::close(lock_fd);  // the owner is gone
  EXPECT_GE(remove_unused_ports(owned), 3);
  for (const std::string& f : mine) EXPECT_FALSE(exists(f)) << "the owner's port file is left: " << f;
  EXPECT_TRUE(exists(other_mutex)) << "another process's port mutex was taken";
  fs::remove("/dev/shm/" + other_mutex);
  for (const std::string& f : mine) fs::remove("/dev/shm/" + f);
}

// A world task killed by Slurm leaves its data-sharing pools on its node, under a pid none of
// slurm-run's children has: taken if no live process has that pid (low 16 bits), kept otherwise,
// and kept if it was there before.
TEST(ShmCleanupTest, OrphanPoolsAreThoseOfProcessesAliveNowhere) {
  const std::set<int> live = live_pid16s();
  ASSERT_EQ(live.count(static_cast<int>(::getpid() & 0xffff)), 1u);
  int dead = 1;
  while (live.count(dead)) ++dead;  // some low 16 bits no live process has
  const std::string old_pool = pool_name(static_cast<pid_t>(dead));
  make_file(old_pool);
  const std::set<std::string> before = fastdds_shm_files();
  const std::string orphan = pool_name(static_cast<pid_t>(dead));
  const std::string live_pool = pool_name(::getpid());
  make_file(orphan);
  make_file(live_pool);
  EXPECT_GE(remove_orphan_pools(before), 1);
  EXPECT_FALSE(exists(orphan)) << "a pool of a process alive nowhere";
  EXPECT_TRUE(exists(live_pool)) << "a pool of a live process";
  EXPECT_TRUE(exists(old_pool)) << "a pool that was there before";
  for (const std::string& f : {old_pool, orphan, live_pool}) fs::remove("/dev/shm/" + f);
}

// `pursuit shm-clean` judges the whole host with no group or start to go by: a file goes only if
// its owner is gone from the host, by the same tests of name and holder; a domain's port files go
// only when none of them is held (no participant of it lives here), since its mutexes are held by
// nobody between port openings. Judged from a made-up view, so no real file is touched.
TEST(ShmCleanupTest, AHostSweepTakesOnlyFilesOfProcessesGoneFromTheHost) {
  ShmView v;
  v.live_pid16 = {1000, 2000};
  const std::string dead_segment = "fastrtps_00000000000000aa";
  const std::string live_segment = "fastrtps_00000000000000bb";   // its owner holds the lock
  const std::string idle_port = port_file(7, 10);                 // domain 7: nobody is on it
  const std::string busy_mutex = port_mutex(8, 11);                // domain 8: one port is held
  const std::string busy_port = port_file(8, 12);
  const std::string below_base = "fastrtps_port7399";             // not a domain's
  const std::string orphan_pool = pool_name(3000);
  const std::string live_pool = pool_name(1000);
  const std::string held_orphan_pool = pool_name(4000);           // mapped by someone though
  v.files = {dead_segment, dead_segment + "_el", live_segment, live_segment + "_el", idle_port, idle_port + "_el",
             port_mutex(7, 10), busy_mutex, busy_port, busy_port + "_el", below_base, orphan_pool, live_pool,
             held_orphan_pool, "fastrtps_notasegment"};
  v.in_use = {live_segment + "_el", busy_port + "_el", held_orphan_pool};
  EXPECT_EQ(stale_shm_files(v), (std::set<std::string>{dead_segment, dead_segment + "_el", idle_port, idle_port + "_el",
                                                      port_mutex(7, 10), orphan_pool}));
  // Not root: another user's process may map a port file unseen, so no port file is taken.
  v.sees_all = false;
  EXPECT_EQ(stale_shm_files(v), (std::set<std::string>{dead_segment, dead_segment + "_el", orphan_pool}));
  // The moment a participant comes onto domain 7 (it maps its port), the domain's files stay.
  v.sees_all = true;
  v.in_use.insert(idle_port);
  EXPECT_EQ(stale_shm_files(v), (std::set<std::string>{dead_segment, dead_segment + "_el", orphan_pool}));
}

// A run that starts beside such files says so once, and how to remove them; beside none, nothing.
TEST(ShmCleanupTest, ARunIsToldOfFilesOfGoneProcessesAndHowToRemoveThem) {
  ShmView v;
  v.live_pid16 = {1000};
  const std::string live_segment = "fastrtps_00000000000000cc";
  v.files = {live_segment, live_segment + "_el", pool_name(1000)};
  v.in_use = {live_segment + "_el"};
  EXPECT_EQ(stale_shm_hint(v), "");
  const std::string dead_segment = "fastrtps_00000000000000dd";
  v.files.insert({dead_segment, dead_segment + "_el", pool_name(3000)});
  EXPECT_EQ(stale_shm_hint(v),
            "/dev/shm holds 3 Fast DDS file(s) of processes gone from this host (killed or crashed): "
            "`pursuit shm-clean` removes them (--dry-run to look first)");
}

}  // namespace
}  // namespace pursuit::tools
