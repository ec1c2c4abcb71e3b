// pursuit bench: how fast the system decides, in one process and distributed, against the bare
// Fast DDS message pattern (pursuit-dds-baseline) measured in the same invocation, how the cost grows
// with the number of chasers, and how much memory each kind of process takes. Targets are reported,
// never asserted: the machine may be shared.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/commands.hpp"
#include "tools/app.hpp"
#include "tools/json_text.hpp"
#include "tools/config.hpp"
#include "tools/experiment.hpp"
#include "tools/launcher.hpp"
#include "tools/net_hosts.hpp"
#include "tools/statistics.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

constexpr uint64_t kSeed = 1;          // fixed: the same work every time
constexpr uint64_t kPaperRounds = 10000;  // the paper's longest experiment
constexpr const char* kPaperProfile = "profile:paper";  // `pursuit run`'s default config

struct BenchOptions {
  bool json = false;
  bool quick = false;
  bool inprocess_only = false;  // 3, 6 and 12 chasers in one process; no DDS runs
  std::string out;
  double seconds = 4.0;  // target length of each measurement
  int loss_pct = 10;     // real packet loss between network hosts (0: not measured)
  bool loss_only = false;
  int repeats = 3;       // distributed cells: Pursuit and both baselines, interleaved, this many times
  std::set<std::pair<int, std::string>> cells;  // --cell N:PROFILE; empty: every cell and part
};

// One measured experiment.
struct Measured {
  bool ok = false;
  std::string error;
  double cycles_per_s = 0.0;
  uint64_t cycles = 0;
  uint64_t rounds = 0;  // training rounds
  double wall_s = 0.0;
  bool deterministic = false;
  std::map<std::string, double> rss_mb;  // kind (world, chaser, escapee, inprocess) -> peak
};

std::string kind_of(const std::string& process) {
  const auto dot = process.find('.');
  return dot == std::string::npos ? process : process.substr(0, dot);
}

/// One run; distributed over `hosts` (one per process, UDP only) when given, else on this host.
/// `bus_profile` is the per-cycle QoS profile (distributed only); `config` the experiment file or
/// built-in profile, empty for every key at its default (the literal reading).
Measured measure(const std::string& mode, int chasers, uint64_t rounds, const std::string& bus_profile,
                 const fs::path& dir, NetHosts* hosts = nullptr, const std::string& config = "") {
  Measured m;
  try {
    ExperimentConfig c = load_config(config);
    c.world.chasers = chasers;
    c.run.seed = kSeed;
    c.run.rounds = static_cast<uint32_t>(rounds);
    c.run.eval_rounds = 0;  // decision cycles of training only
    c.launch.mode = mode;
    c.launch.qtable_dir = (dir / "qtables").string();
    c.launch.fresh = true;
    c.chaser.save_every = 0;
    RunOptions o;
    std::optional<DomainLease> lease;  // a domain no other run on the host holds, for this run only
    if (mode == "distributed") {
      c.bus.profile = bus_profile;
      c.bus.domain = lease.emplace().domain();
    }
    if (hosts != nullptr) {
      // Hosts share no memory: UDP is the only way between them (as between machines).
      c.bus.transport = "udp";
      c.bus.data_sharing = false;
      o.wrap = [hosts](const std::string& process, const std::vector<std::string>& argv) {
        return hosts->wrap_run_process(process, argv);
      };
    }
    o.out_dir = dir.string();
    o.progress = false;
    o.plot = false;
    o.record = "none";  // recording has its own measurement
    o.print_summary = false;
    const RunResult r = run_experiment(c, o);
    m.wall_s = r.wall_seconds;
    if (r.exit_code != 0 || !r.summary.is_object()) {
      m.error = mode + " run failed (exit " + std::to_string(r.exit_code) + "): see " + dir.string();
      return m;
    }
    m.cycles = r.summary.value("cycles", uint64_t{0});
    m.rounds = r.summary.value("rounds", uint64_t{0});
    m.cycles_per_s = r.summary.value("cycles_per_second", 0.0);
    m.deterministic = r.summary.value("deterministic", false);
    if (m.cycles_per_s <= 0.0 && r.wall_seconds > 0) m.cycles_per_s = static_cast<double>(m.cycles) / r.wall_seconds;
    for (const ProcessStat& p : r.processes) {
      double& v = m.rss_mb[kind_of(p.name)];
      v = std::max(v, static_cast<double>(p.max_rss_kb) / 1024.0);
    }
    m.ok = m.cycles > 0;
    if (!m.ok) m.error = mode + " run did no cycles: see " + dir.string();
  } catch (const std::exception& e) {
    m.error = e.what();
  }
  return m;
}

// Runs a short calibration first, then enough rounds for about `seconds`.
Measured measure_for(const std::string& mode, int chasers, const std::string& profile, double seconds,
                     uint64_t calib_rounds, uint64_t max_rounds, const fs::path& dir, std::string* note,
                     NetHosts* hosts = nullptr) {
  const Measured calib = measure(mode, chasers, calib_rounds, profile, dir / "calibrate", hosts);
  if (!calib.ok) return calib;
  const double cycles_per_round = static_cast<double>(calib.cycles) / static_cast<double>(std::max<uint64_t>(1, calib.rounds));
  const double want = seconds * calib.cycles_per_s / std::max(1.0, cycles_per_round);
  const uint64_t rounds = std::clamp<uint64_t>(static_cast<uint64_t>(want), calib_rounds, max_rounds);
  if (note) *note = std::to_string(rounds) + " rounds";
  return measure(mode, chasers, rounds, profile, dir / "measure", hosts);
}


struct Baseline {
  bool ok = false;
  std::string error;
  double cycles_per_s = 0.0;
  bool data_shared = false;  // its observation writers used data-sharing
  std::string retried_after;  // the error of a first run that failed, when this is its retry
};

std::string baseline_log(const fs::path& dir, const std::string& profile, int robots, const std::string& data_sharing) {
  return (dir / ("baseline-" + profile + "-" + std::to_string(robots) + "-ds-" + data_sharing + ".log")).string();
}

std::optional<nlohmann::json> last_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::optional<nlohmann::json> out;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '{') continue;
    try {
      out = nlohmann::json::parse(line);
    } catch (const std::exception&) {
    }
  }
  return out;
}

/// The bare pattern once: in one group of this host's processes (`--role all`), or with `hosts`
/// its world on host 0 and robot K on host K, over UDP, as Pursuit's processes are in measure().
/// `data_sharing` (auto: as the QoS profiles say, as DdsBus; on; off) applies on one host only
/// (hosts share no memory: UDP, data-sharing off).
Baseline run_baseline_once(int robots, uint64_t cycles, const std::string& profile, const std::string& data_sharing,
                           const fs::path& dir, NetHosts* hosts = nullptr) {
  Baseline b;
  const std::string exe = executable_dir() + "/pursuit-dds-baseline";
  if (access(exe.c_str(), X_OK) != 0) {
    b.error = exe + ": missing (build the pursuit-dds-baseline target)";
    return b;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string log = baseline_log(dir, profile, robots, data_sharing);
  fs::remove(log, ec);
  ProcessGroup group;
  const DomainLease lease;
  // Robots are the chasers and the escapee; like Pursuit's escapee, the last one sends no reports.
  std::vector<std::string> common{"--robots", std::to_string(robots), "--reporters", std::to_string(robots - 1),
                                  "--cycles", std::to_string(cycles), "--profile", profile, "--domain",
                                  std::to_string(lease.domain())};
  const auto with = [&](std::vector<std::string> argv) {
    argv.insert(argv.end(), common.begin(), common.end());
    return argv;
  };
  if (hosts == nullptr) {
    common.insert(common.end(), {"--data-sharing", data_sharing});
    group.spawn("baseline", with({exe, "--role", "all"}), log);
  } else {
    common.insert(common.end(), {"--transport", "udp", "--data-sharing", "off"});
    group.spawn("baseline", hosts->wrap(0, with({exe, "--role", "world"})), log);
    for (int k = 1; k <= robots; ++k) {
      group.spawn("baseline." + std::to_string(k), hosts->wrap(k, with({exe, "--role", "robot", "--id", std::to_string(k)})),
                  log + "." + std::to_string(k));
    }
  }
  if (!group.wait_all(std::chrono::minutes(3))) {
    group.stop_all();
    b.error = "pursuit-dds-baseline did not finish in 3 minutes: see " + log;
    return b;
  }
  group.clean_shm(lease.domain());
  const auto j = last_json_line(log);
  if (group.child(0).exit_code != 0 || !j || !j->contains("cycles_per_s")) {
    b.error = "pursuit-dds-baseline failed (exit " + std::to_string(group.child(0).exit_code) + "): see " + log;
    return b;
  }
  b.cycles_per_s = j->at("cycles_per_s").get<double>();
  b.data_shared = j->value("data_shared", false);
  b.ok = b.cycles_per_s > 0;
  return b;
}

// A short calibration (200 cycles) first, so a slow baseline still takes about `seconds`.
Baseline run_baseline_attempt(int robots, double seconds, const std::string& profile, const std::string& data_sharing,
                              const fs::path& dir) {
  const Baseline calib = run_baseline_once(robots, 200, profile, data_sharing, dir);
  if (!calib.ok) return calib;
  const auto cycles = std::clamp<uint64_t>(static_cast<uint64_t>(calib.cycles_per_s * seconds), 200, 200000);
  return run_baseline_once(robots, cycles, profile, data_sharing, dir);
}

// The bare pattern is a reference, not the thing measured: a run that fails is run once more (Fast
// DDS 2.9.1 aborts a participant now and then on its assertion in
// PDP::check_remote_participant_liveliness, more often with many processes). The failed run's log
// is kept beside the retry's as *.failed.log, and the retry says what the first run said.
Baseline run_baseline(int robots, double seconds, const std::string& profile, const std::string& data_sharing,
                      const fs::path& dir) {
  const Baseline first = run_baseline_attempt(robots, seconds, profile, data_sharing, dir);
  if (first.ok) return first;
  const std::string log = baseline_log(dir, profile, robots, data_sharing);
  const std::string kept = log.substr(0, log.size() - 4) + ".failed.log";
  std::error_code ec;
  fs::rename(log, kept, ec);
  Baseline again = run_baseline_attempt(robots, seconds, profile, data_sharing, dir);
  again.retried_after = first.error;
  if (const auto at = again.retried_after.find(log); !ec && at != std::string::npos) {
    again.retried_after.replace(at, log.size(), kept);
  }
  return again;
}

std::string stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

nlohmann::json number_or_null(double x, bool ok) { return ok && std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

// The cost of recording at its default (--record eval): the same in-process run with evaluation
// checkpoints, recorded and not, alternated `repeats` times; the best wall time of each counts
// (the machine is shared: the best is the least disturbed). Returns wall seconds {none, eval}.
std::pair<double, double> measure_recording(uint32_t rounds, uint32_t eval_rounds, int repeats, const fs::path& dir,
                                            std::string* error) {
  double best[2] = {0.0, 0.0};
  for (int k = 0; k < repeats; ++k) {
    for (int r = 0; r < 2; ++r) {
      ExperimentConfig c = load_config("");
      c.run.seed = kSeed;
      c.run.rounds = rounds;
      c.run.eval_rounds = eval_rounds;
      c.run.checkpoints = std::to_string(rounds / 10) + "," + std::to_string(rounds / 2) + "," + std::to_string(rounds);
      c.launch.mode = "inprocess";
      c.launch.qtable_dir = (dir / "qtables").string();
      c.launch.fresh = true;
      c.chaser.save_every = 0;
      RunOptions o;
      o.out_dir = (dir / (r == 0 ? "none" : "eval")).string();
      o.progress = false;
      o.plot = false;
      o.print_summary = false;
      o.record = r == 0 ? "none" : "eval";
      std::error_code ec;
      fs::remove_all(o.out_dir, ec);
      const RunResult res = run_experiment(c, o);
      if (res.exit_code != 0) {
        *error = "recording run failed: see " + o.out_dir;
        return {0.0, 0.0};
      }
      best[r] = best[r] == 0.0 ? res.wall_seconds : std::min(best[r], res.wall_seconds);
    }
  }
  return {best[0], best[1]};
}

nlohmann::json ratio(double a, double b) {
  return (a > 0 && b > 0) ? nlohmann::json(a / b) : nlohmann::json();
}

// (f) Real packet loss: the world, the escapee and the 3 chasers each on a network host of its own
// (NetHosts: namespaces on a bridge, UDP only), each host dropping `pct` % of the UDP packets it
// receives; each per-cycle QoS profile without loss and with it, in this order, on the same hosts.
nlohmann::json measure_loss(int pct, double seconds, bool quick, const fs::path& dir, std::vector<std::string>* problems,
                            const std::function<void(const std::string&)>& say) {
  if (const std::string why = NetHosts::unavailable(); !why.empty()) {
    say("under packet loss: skipped (" + why + ")");
    return {{"skipped", why}};
  }
  nlohmann::json rows = nlohmann::json::array();
  try {
    std::error_code ec;
    fs::create_directories(dir, ec);
    NetHosts hosts(5, (dir / "hosts.log").string());
    double default_free = 0.0;
    for (const char* profile : {"reliable", "lossy"}) {
      Measured m[2];
      uint64_t dropped = 0;
      Baseline bare[2];
      for (int lossy = 0; lossy < 2; ++lossy) {
        const int at = lossy ? pct : 0;
        const std::string what = std::to_string(at) + " % loss, " + profile;
        say("5 network hosts, " + what + " ...");
        hosts.set_loss_permille(at * 10);
        const uint64_t before = hosts.dropped();
        m[lossy] = measure_for("distributed", 3, profile, seconds, quick ? 2 : 3, 100000,
                               dir / (std::string(profile) + "-" + std::to_string(at) + "pct"), nullptr, &hosts);
        if (lossy) dropped = hosts.dropped() - before;
        if (!m[lossy].ok) problems->push_back("loss " + what + ": " + m[lossy].error);
        // The bare pattern on the same hosts at the same loss, for about as long.
        say("5 network hosts, " + what + ", bare Fast DDS baseline ...");
        const auto cycles = std::clamp<uint64_t>(
            static_cast<uint64_t>((m[lossy].ok ? m[lossy].cycles_per_s : 100.0) * seconds), 200, 200000);
        bare[lossy] = run_baseline_once(4, cycles, profile, "off", dir / ("baseline-" + std::to_string(at) + "pct"), &hosts);
        if (!bare[lossy].ok) problems->push_back("loss " + what + ", baseline: " + bare[lossy].error);
      }
      hosts.set_loss_permille(0);
      if (std::string(profile) == "reliable" && m[0].ok) default_free = m[0].cycles_per_s;
      rows.push_back({{"profile", profile},
                      {"loss_free_cycles_per_s", number_or_null(m[0].cycles_per_s, m[0].ok)},
                      {"lossy_cycles_per_s", number_or_null(m[1].cycles_per_s, m[1].ok)},
                      {"lossy_to_loss_free", ratio(m[1].ok ? m[1].cycles_per_s : 0, m[0].ok ? m[0].cycles_per_s : 0)},
                      {"lossy_to_default_loss_free", ratio(m[1].ok ? m[1].cycles_per_s : 0, default_free)},
                      {"lossy_deterministic", m[1].ok ? nlohmann::json(m[1].deterministic) : nlohmann::json()},
                      {"lossy_cycles", m[1].cycles},
                      {"packets_dropped", dropped},
                      {"baseline_loss_free_cycles_per_s", number_or_null(bare[0].cycles_per_s, bare[0].ok)},
                      {"baseline_lossy_cycles_per_s", number_or_null(bare[1].cycles_per_s, bare[1].ok)},
                      {"baseline_lossy_to_loss_free", ratio(bare[1].cycles_per_s, bare[0].cycles_per_s)},
                      {"lossy_to_baseline_lossy", ratio(m[1].ok ? m[1].cycles_per_s : 0, bare[1].cycles_per_s)}});
    }
  } catch (const std::exception& e) {
    problems->push_back(std::string("under packet loss: ") + e.what());
  }
  return {{"percent", pct}, {"hosts", 5}, {"profiles", rows}};
}

std::string fmt_rate(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v.get<double>());
  return buf;
}

std::string fmt_ratio(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v.get<double>());
  return buf;
}

int run_bench(const BenchOptions& o) {
  const fs::path dir = o.out.empty() ? fs::path("runs") / ("bench-" + stamp()) : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "pursuit bench: %s: %s\n", dir.c_str(), ec.message().c_str());
    return 2;
  }
  const double seconds = o.quick ? 1.0 : o.seconds;
  const bool only_cells = !o.cells.empty();  // --cell: those distributed cells and nothing else
  auto say = [&](const std::string& s) {
    if (!o.json) std::fprintf(stderr, "bench: %s\n", s.c_str());
  };
  nlohmann::json j;
  j["quick"] = o.quick;
  j["seed"] = kSeed;
  j["cores"] = std::thread::hardware_concurrency();
  j["target_seconds_per_measurement"] = seconds;
  std::vector<std::string> problems;
  std::vector<std::string> notes;  // worth a look, not a failure of the bench
  std::map<std::string, double> rss;  // kind -> peak over the 3-chaser runs
  auto keep_rss = [&](const Measured& m) {
    for (const auto& [k, v] : m.rss_mb) rss[k] = std::max(rss[k], v);
  };

  nlohmann::json scaling = nlohmann::json::array();
  nlohmann::json mem = nlohmann::json::object();
  if (!o.loss_only) {
    Measured inproc;
    if (!only_cells) {
      // (a) in-process, 3 chasers.
      std::string note;
      say("in-process, 3 chasers ...");
      inproc = measure_for("inprocess", 3, "", seconds, o.quick ? 20 : 50, 1000000, dir / "inprocess-3", &note);
      if (!inproc.ok) problems.push_back("in-process: " + inproc.error);
      keep_rss(inproc);
      j["inprocess_cycles_per_s"] = number_or_null(inproc.cycles_per_s, inproc.ok);
      j["inprocess_rounds"] = inproc.rounds;
      j["inprocess_cycles"] = inproc.cycles;

      // The paper's 10,000-round experiment in-process: measured when it should take under a minute
      // (and not --quick), else extrapolated from the rate and the cycles per round just measured.
      if (inproc.ok) {
        const double cycles_per_round = static_cast<double>(inproc.cycles) / static_cast<double>(std::max<uint64_t>(1, inproc.rounds));
        const double estimate = kPaperRounds * cycles_per_round / inproc.cycles_per_s;
        if (!o.quick && estimate < 60.0) {
          // Twice: with every key at its default (the figure the targets were set on), and with
          // `pursuit run`'s default config, profile:paper, whose chasers capture sooner.
          const auto paper_rounds = [&](const std::string& config, const std::string& sub, const std::string& what) {
            say("in-process, the paper's 10,000 rounds" + what + " ...");
            const Measured m = measure("inprocess", 3, kPaperRounds, "", dir / sub, nullptr, config);
            keep_rss(m);
            if (!m.ok) problems.push_back("10,000 rounds" + what + ": " + m.error);
            return m;
          };
          const Measured full = paper_rounds("", "inprocess-10000", "");
          if (full.ok) {
            j["ten_thousand_rounds_s"] = full.wall_s;
            j["ten_thousand_rounds_method"] = "measured";
            j["ten_thousand_rounds_cycles"] = full.cycles;
          }
          const Measured paper = paper_rounds(kPaperProfile, "inprocess-10000-paper", ", profile:paper");
          if (paper.ok) {
            j["ten_thousand_rounds_paper_profile_s"] = paper.wall_s;
            j["ten_thousand_rounds_paper_profile_cycles"] = paper.cycles;
          }
        }
        if (!j.contains("ten_thousand_rounds_s")) {
          j["ten_thousand_rounds_s"] = estimate;
          j["ten_thousand_rounds_method"] =
              "extrapolated from the measured rate and the mean cycles per round of the first " +
              std::to_string(inproc.rounds) + " rounds (later rounds are shorter as the chasers learn)";
        }
      }
    }

    // (b) distributed: 3, 6 and 12 chasers (n + 2 processes), both reliable per-cycle profiles,
    // each for the full `seconds` (at half of it, about 2 s, the 6- and 12-chaser ratios moved by up
    // to 0.1 between sittings of the same code), each against the bare Fast DDS pattern with as
    // many robots (chasers + escapee) for about as long, twice: configured as Pursuit's bus is
    // (explains where the difference goes), and with data-sharing forced the other way. The lean
    // baseline, the limit, is the faster of the two: what the middleware does for this pattern on
    // this host at its best.
    const bool pursuit_data_sharing = load_config("").bus.data_sharing;
    const std::string as_pursuit = pursuit_data_sharing ? "auto" : "off";
    j["distributed_data_sharing"] = pursuit_data_sharing;
    nlohmann::json distributed = nlohmann::json::array();
    const char* profiles[2] = {"best_effort", "reliable"};
    // Each cell is measured `repeats` times, Pursuit and both baselines back to back each time, so
    // that a disturbance of the shared machine hits all three alike; a cell reports the medians,
    // and its ratios are the medians of the paired ratios of each repetition.
    const int repeats = o.quick ? 1 : o.repeats;
    j["distributed_repeats"] = repeats;
    for (int n : {3, 6, 12}) {
      for (int p = 0; p < 2 && !o.inprocess_only; ++p) {
        const std::string profile = profiles[p];
        if (only_cells && !o.cells.count({n, profile})) continue;
        const std::string what = std::to_string(n) + " chasers, " + profile;
        std::vector<double> rates, as_rates, flipped_rates, lean_rates, to_lean, to_baseline, baseline_to_lean;
        bool deterministic = true;
        bool as_shared = false;
        bool lean_shared = false;
        int baseline_retries = 0;
        for (int k = 0; k < repeats; ++k) {
          const std::string rep = repeats > 1 ? " (" + std::to_string(k + 1) + "/" + std::to_string(repeats) + ")" : "";
          say("distributed, " + what + rep + " ...");
          const fs::path run_dir = dir / ("distributed-" + std::to_string(n) + "-" + profile +
                                          (repeats > 1 ? "-" + std::to_string(k + 1) : ""));
          const Measured d = measure_for("distributed", n, profile, seconds, o.quick || n > 3 ? 2 : 5, 100000, run_dir, nullptr);
          if (!d.ok) problems.push_back("distributed " + what + ": " + d.error);
          if (n == 3) keep_rss(d);
          say("bare Fast DDS pattern, " + std::to_string(n + 1) + " robots, " + profile + ", as Pursuit" + rep + " ...");
          const Baseline as = run_baseline(n + 1, seconds, profile, as_pursuit, dir / "baseline");
          if (!as.ok) problems.push_back("baseline " + what + ": " + as.error);
          const std::string other = as.data_shared ? "off" : "on";
          say("bare Fast DDS pattern, " + std::to_string(n + 1) + " robots, " + profile + ", data-sharing " + other + rep + " ...");
          const Baseline flipped = run_baseline(n + 1, seconds, profile, other, dir / "baseline");
          if (!flipped.ok) problems.push_back("baseline " + what + ", data-sharing " + other + ": " + flipped.error);
          for (const Baseline* b : {&as, &flipped}) {
            if (b->retried_after.empty()) continue;
            baseline_retries++;
            notes.push_back("baseline " + what + rep + " run again after: " + b->retried_after);
          }
          // The lean figure is the faster of the two baselines: a repetition with one of them
          // missing has none (the other alone would make its ratio look better than it is).
          const bool both = as.ok && flipped.ok;
          const Baseline& lean = both && flipped.cycles_per_s > as.cycles_per_s ? flipped : as;
          if (d.ok) {
            rates.push_back(d.cycles_per_s);
            deterministic = deterministic && d.deterministic;
          }
          if (as.ok) {
            as_rates.push_back(as.cycles_per_s);
            as_shared = as.data_shared;
          }
          if (flipped.ok) flipped_rates.push_back(flipped.cycles_per_s);
          if (both) lean_rates.push_back(lean.cycles_per_s);
          if (d.ok && both) to_lean.push_back(d.cycles_per_s / lean.cycles_per_s);
          if (d.ok && as.ok) to_baseline.push_back(d.cycles_per_s / as.cycles_per_s);
          if (both) baseline_to_lean.push_back(as.cycles_per_s / lean.cycles_per_s);
          if (both) lean_shared = lean.data_shared;
        }
        const auto med_or_null = [&](const std::vector<double>& v) {
          return v.empty() ? nlohmann::json() : nlohmann::json(median(v));
        };
        const auto spread = [](const std::vector<double>& v) {
          if (v.empty()) return nlohmann::json();
          return nlohmann::json::array({*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())});
        };
        nlohmann::json row = {{"chasers", n},
                              {"profile", profile},
                              {"repeats", repeats},
                              {"cycles_per_s", med_or_null(rates)},
                              {"deterministic", rates.empty() ? nlohmann::json() : nlohmann::json(deterministic)},
                              {"baseline_cycles_per_s", med_or_null(as_rates)},
                              {"lean_cycles_per_s", med_or_null(lean_rates)},
                              {"to_baseline", med_or_null(to_baseline)},
                              {"to_lean", med_or_null(to_lean)},
                              {"to_lean_range", spread(to_lean)},
                              {"baseline_to_lean", med_or_null(baseline_to_lean)},
                              {"baseline_data_sharing", as_rates.empty() ? nlohmann::json() : nlohmann::json(as_shared)},
                              {"lean_data_sharing", lean_rates.empty() ? nlohmann::json() : nlohmann::json(lean_shared)},
                              {"data_sharing_flipped_cycles_per_s", med_or_null(flipped_rates)},
                              {"lean_repeats", lean_rates.size()},
                              {"baseline_retries", baseline_retries}};
        distributed.push_back(row);
      }
    }
    j["distributed"] = distributed;
    auto cell = [&](int n, const std::string& profile, const char* key) {
      for (const nlohmann::json& row : distributed) {
        if (row["chasers"] == n && row["profile"] == profile) return row[key];
      }
      return nlohmann::json();
    };
    j["distributed_best_effort_cycles_per_s"] = cell(3, "best_effort", "cycles_per_s");
    j["distributed_reliable_cycles_per_s"] = cell(3, "reliable", "cycles_per_s");
    j["baseline_best_effort_cycles_per_s"] = cell(3, "best_effort", "baseline_cycles_per_s");
    j["baseline_reliable_cycles_per_s"] = cell(3, "reliable", "baseline_cycles_per_s");
    j["lean_best_effort_cycles_per_s"] = cell(3, "best_effort", "lean_cycles_per_s");
    j["lean_reliable_cycles_per_s"] = cell(3, "reliable", "lean_cycles_per_s");
    j["distributed_best_effort_to_baseline"] = cell(3, "best_effort", "to_baseline");
    j["distributed_reliable_to_baseline"] = cell(3, "reliable", "to_baseline");
    j["distributed_best_effort_to_lean"] = cell(3, "best_effort", "to_lean");
    j["distributed_reliable_to_lean"] = cell(3, "reliable", "to_lean");

    if (!only_cells) {
      // (c) how the in-process cost grows with the team: 6 and 12 chasers against 3.
      scaling = nlohmann::json::array();
      scaling.push_back({{"chasers", 3}, {"inprocess_cycles_per_s", j["inprocess_cycles_per_s"]}});
      for (int n : {6, 12}) {
        say("in-process, " + std::to_string(n) + " chasers ...");
        const Measured in = measure_for("inprocess", n, "", seconds / 2, o.quick ? 10 : 30, 1000000,
                                        dir / ("inprocess-" + std::to_string(n)), nullptr);
        if (!in.ok) problems.push_back("in-process " + std::to_string(n) + ": " + in.error);
        // Cost per cycle against the 3-chaser one, and against how the reports grow (n (n - 1)).
        const double cost = in.ok && inproc.ok ? inproc.cycles_per_s / in.cycles_per_s : 0.0;
        const double reports = static_cast<double>(n * (n - 1)) / 6.0;
        scaling.push_back({{"chasers", n},
                           {"inprocess_cycles_per_s", number_or_null(in.cycles_per_s, in.ok)},
                           {"inprocess_cost_to_3_chasers", number_or_null(cost, cost > 0)},
                           {"inprocess_cost_to_report_growth", number_or_null(cost / reports, cost > 0)}});
      }
      j["scaling"] = scaling;

      // (e) peak resident memory per kind of process (3-chaser runs).
      mem = nlohmann::json::object();
      for (const char* k : {"world", "chaser", "escapee", "inprocess"}) {
        mem[k] = rss.count(k) ? nlohmann::json(rss[k]) : nlohmann::json();
      }
      j["peak_rss_mb"] = mem;

      // (e) recording at its default: the evaluation rounds of three checkpoints.
      say("in-process with and without recording ...");
      {
        std::string err;
        const auto [none_s, eval_s] = measure_recording(o.quick ? 300 : 1000, o.quick ? 20 : 50, o.quick ? 2 : 3,
                                                        dir / "recording", &err);
        if (!err.empty()) {
          problems.push_back(err);
        } else {
          std::error_code ec;
          const auto bytes = fs::file_size(dir / "recording" / "eval" / "recording.sqlite", ec);
          j["recording"] = {{"unrecorded_s", none_s},
                            {"recorded_s", eval_s},
                            {"speed_recorded_to_unrecorded", ratio(none_s, eval_s)},
                            {"recording_bytes", ec ? nlohmann::json() : nlohmann::json(bytes)}};
        }
      }
    }
  }

  if (!o.inprocess_only && !only_cells && o.loss_pct > 0) {
    j["loss"] = measure_loss(o.loss_pct, seconds, o.quick, dir / "loss", &problems, say);
  }

  auto meets = [](const nlohmann::json& v, double threshold, bool below) -> nlohmann::json {
    if (!v.is_number()) return nlohmann::json();
    return below ? v.get<double>() < threshold : v.get<double>() >= threshold;
  };
  j["targets"] = {{"inprocess_at_least_500000_cycles_per_s", meets(j["inprocess_cycles_per_s"], 500000, false)},
                  {"inprocess_at_least_1000000_cycles_per_s", meets(j["inprocess_cycles_per_s"], 1000000, false)},
                  {"distributed_best_effort_at_least_70pct_of_baseline",
                   meets(j["distributed_best_effort_to_baseline"], 0.7, false)},
                  {"ten_thousand_rounds_under_30_s",
                   meets(j.contains("ten_thousand_rounds_s") ? j["ten_thousand_rounds_s"] : nlohmann::json(), 30, true)},
                  {"ten_thousand_rounds_under_5_s",  // issue 13's
                   meets(j.contains("ten_thousand_rounds_s") ? j["ten_thousand_rounds_s"] : nlohmann::json(), 5, true)},
                  {"ten_thousand_rounds_paper_profile_under_5_s",
                   meets(j.contains("ten_thousand_rounds_paper_profile_s") ? j["ten_thousand_rounds_paper_profile_s"]
                                                                           : nlohmann::json(),
                         5, true)},
                  {"recording_costs_at_most_10pct",
                   meets(j.contains("recording") ? j["recording"]["speed_recorded_to_unrecorded"] : nlohmann::json(), 0.9,
                         false)}};
  // Distributed: at least 90 % of the lean bare pattern, per team size and profile.
  if (j.contains("distributed")) {
    for (const auto& row : j["distributed"]) {
      j["targets"]["distributed_" + row["profile"].get<std::string>() + "_" + std::to_string(row["chasers"].get<int>()) +
                   "_chasers_at_least_90pct_of_lean"] = meets(row["to_lean"], 0.9, false);
    }
  }
  // Under loss: at least half the loss-free cycles/s, per profile (against its own loss-free rate).
  if (j.contains("loss") && j["loss"].contains("profiles")) {
    for (const auto& row : j["loss"]["profiles"]) {
      j["targets"]["under_" + std::to_string(o.loss_pct) + "pct_loss_keeps_half_" + row["profile"].get<std::string>()] =
          meets(row["lossy_to_loss_free"], 0.5, false);
    }
  }
  j["problems"] = problems;
  j["notes"] = notes;
  j["out"] = dir.string();

  if (o.json) {
    std::printf("%s\n", json_text(j).c_str());
  } else {
    std::printf("pursuit bench (%s, seed %llu, %u cores; figures in decision cycles per second)\n",
                o.quick ? "quick" : only_cells ? "chosen cells" : "full", static_cast<unsigned long long>(kSeed), std::thread::hardware_concurrency());
    if (!o.loss_only) {
      std::printf("  %-44s %12s\n", "", "cycles/s");
      std::printf("  %-44s %12s\n", "in-process, 3 chasers (one core)", fmt_rate(j["inprocess_cycles_per_s"]).c_str());
      for (const auto& s : scaling) {
        const int n = s["chasers"].get<int>();
        if (n == 3) continue;
        std::printf("  %-44s %12s   cost per cycle x%s of 3 chasers (reports x%.0f)\n",
                    ("in-process, " + std::to_string(n) + " chasers").c_str(), fmt_rate(s["inprocess_cycles_per_s"]).c_str(),
                    fmt_ratio(s["inprocess_cost_to_3_chasers"]).c_str(), n * (n - 1) / 6.0);
      }
      if (!o.inprocess_only) {
        std::printf("  %-44s %12s %12s %8s %12s %8s\n", "", "cycles/s", "baseline", "ratio", "lean", "ratio");
        for (const auto& row : j["distributed"]) {
          const int n = row["chasers"].get<int>();
          const std::string what = "distributed " + row["profile"].get<std::string>() + ", " + std::to_string(n) +
                                   " chasers (" + std::to_string(n + 2) + " procs)";
          const nlohmann::json& range = row["to_lean_range"];
          const std::string spread = range.is_array() && row.value("repeats", 1) > 1
                                         ? "  (" + fmt_ratio(range[0]) + "-" + fmt_ratio(range[1]) + ")"
                                         : "";
          std::printf("  %-44s %12s %12s %8s %12s %8s%s\n", what.c_str(), fmt_rate(row["cycles_per_s"]).c_str(),
                      fmt_rate(row["baseline_cycles_per_s"]).c_str(), fmt_ratio(row["to_baseline"]).c_str(),
                      fmt_rate(row["lean_cycles_per_s"]).c_str(), fmt_ratio(row["to_lean"]).c_str(), spread.c_str());
        }
        std::printf("  (baseline: the bare Fast DDS pattern configured as Pursuit's bus; lean: the faster of it and the\n"
                    "   same with data-sharing the other way; medians of %d back-to-back repetitions, ratios paired)\n",
                    j.value("distributed_repeats", 1));
      }
      std::printf("  peak RSS (MB): world %s, chaser %s, escapee %s, in-process %s\n",
                  fmt_ratio(mem["world"]).c_str(), fmt_ratio(mem["chaser"]).c_str(), fmt_ratio(mem["escapee"]).c_str(),
                  fmt_ratio(mem["inprocess"]).c_str());
      if (j.contains("ten_thousand_rounds_s")) {
        std::printf("  the paper's 10,000 rounds in-process: %.1f s (%s; every key at its default)\n",
                    j["ten_thousand_rounds_s"].get<double>(), j["ten_thousand_rounds_method"].get<std::string>().c_str());
      }
      if (j.contains("ten_thousand_rounds_paper_profile_s")) {
        std::printf("  the paper's 10,000 rounds in-process, profile:paper: %.1f s (%llu cycles)\n",
                    j["ten_thousand_rounds_paper_profile_s"].get<double>(),
                    static_cast<unsigned long long>(j["ten_thousand_rounds_paper_profile_cycles"].get<uint64_t>()));
      }
      std::printf("  targets: in-process >= 500,000/s: %s, >= 1,000,000/s: %s; distributed best-effort >= 70%% of baseline: %s; "
                  "10,000 rounds < 30 s: %s, < 5 s: %s (profile:paper: %s)\n",
                  j["targets"]["inprocess_at_least_500000_cycles_per_s"].dump().c_str(),
                  j["targets"]["inprocess_at_least_1000000_cycles_per_s"].dump().c_str(),
                  j["targets"]["distributed_best_effort_at_least_70pct_of_baseline"].dump().c_str(),
                  j["targets"]["ten_thousand_rounds_under_30_s"].dump().c_str(),
                  j["targets"]["ten_thousand_rounds_under_5_s"].dump().c_str(),
                  j["targets"]["ten_thousand_rounds_paper_profile_under_5_s"].dump().c_str());
      if (!o.inprocess_only) {
        std::string met, missed;
        for (const auto& [k, v] : j["targets"].items()) {
          if (k.rfind("distributed_", 0) != 0 || k.find("_of_lean") == std::string::npos) continue;
          std::string& list = v.is_boolean() && v.get<bool>() ? met : missed;
          list += (list.empty() ? "" : ", ") + k.substr(12, k.find("_chasers") - 12);
        }
        std::printf("  distributed >= 90%% of lean: met %s; missed or not measured %s\n", met.empty() ? "-" : met.c_str(),
                    missed.empty() ? "-" : missed.c_str());
      }
      if (j.contains("recording")) {
        const auto& r = j["recording"];
        std::printf("  recording (--record eval): %.2f s recorded vs %.2f s not, speed ratio %s (target >= 0.90: %s), %s bytes\n",
                    r["recorded_s"].get<double>(), r["unrecorded_s"].get<double>(),
                    fmt_ratio(r["speed_recorded_to_unrecorded"]).c_str(),
                    j["targets"]["recording_costs_at_most_10pct"].dump().c_str(), r["recording_bytes"].dump().c_str());
      }
    }
    if (j.contains("loss")) {
      const auto& l = j["loss"];
      if (l.contains("skipped")) {
        std::printf("  under packet loss: skipped (%s)\n", l["skipped"].get<std::string>().c_str());
      } else {
        std::printf("  %-44s %12s %12s %10s\n", "", "under loss", "loss-free", "ratio");
        for (const auto& row : l["profiles"]) {
          const std::string what = "5 hosts, UDP, " + row["profile"].get<std::string>() + ": 0 % / " +
                                   std::to_string(l["percent"].get<int>()) + " % loss";
          std::printf("  %-44s %12s %12s %10s   (%s packets dropped; deterministic %s)\n",
                      what.c_str(), fmt_rate(row["lossy_cycles_per_s"]).c_str(), fmt_rate(row["loss_free_cycles_per_s"]).c_str(),
                      fmt_ratio(row["lossy_to_loss_free"]).c_str(), row["packets_dropped"].dump().c_str(),
                      row["lossy_deterministic"].dump().c_str());
          std::printf("  %-44s %12s %12s %10s\n", ("  bare Fast DDS, " + row["profile"].get<std::string>()).c_str(),
                      fmt_rate(row["baseline_lossy_cycles_per_s"]).c_str(),
                      fmt_rate(row["baseline_loss_free_cycles_per_s"]).c_str(),
                      fmt_ratio(row["baseline_lossy_to_loss_free"]).c_str());
        }
      }
    }
    for (const std::string& n : notes) std::printf("  note: %s\n", n.c_str());
    for (const std::string& p : problems) std::printf("  problem: %s\n", p.c_str());
    std::printf("  run folders: %s\n", dir.c_str());
  }
  std::ofstream(dir / "bench.json") << json_text(j, 2) << '\n';
  return problems.empty() ? 0 : 1;
}

// "N:PROFILE" of --cell into *cell; false unless N is 3, 6 or 12 and PROFILE a per-cycle profile.
bool parse_cell(const std::string& v, std::pair<int, std::string>* cell) {
  const auto colon = v.find(':');
  if (colon == std::string::npos) return false;
  const std::string n = v.substr(0, colon), profile = v.substr(colon + 1);
  if ((n != "3" && n != "6" && n != "12") || (profile != "best_effort" && profile != "reliable")) return false;
  *cell = {std::stoi(n), profile};
  return true;
}

}  // namespace

Command add_bench_command(CLI::App& sub) {
  auto o = std::make_shared<BenchOptions>();
  sub.add_flag("--json", o->json, "print one JSON object instead of the table");
  sub.add_flag("--quick", o->quick, "short measurements (about 1 s each)");
  sub.add_flag("--inprocess", o->inprocess_only, "in-process only: 3, 6 and 12 chasers, no DDS runs");
  sub.add_option("--out", o->out, "folder for the runs it makes (default: runs/bench-<time>)");
  sub.add_option("--seconds", o->seconds, "target length of each measurement, s")->check(finite_range(0.2, 600.0));
  sub.add_option("--loss", o->loss_pct,
                 "real packet loss, %, between 5 network hosts (needs root, iproute2, nftables; 0: skip)")
      ->check(CLI::Range(0, 90));
  sub.add_flag("--loss-only", o->loss_only, "only the measurement under packet loss");
  sub.add_option("--repeats", o->repeats,
                 "distributed cells: Pursuit and both baselines measured back to back this many times; medians of "
                 "the paired ratios (--quick: 1)")
      ->check(CLI::Range(1, 15));
  auto cells = std::make_shared<std::vector<std::string>>();
  sub.add_option("--cell", *cells,
                 "N:PROFILE (N 3, 6 or 12; PROFILE best_effort or reliable): measure only this distributed cell; "
                 "repeatable")
      ->check([](const std::string& v) -> std::string {
        std::pair<int, std::string> cell;
        return parse_cell(v, &cell) ? "" : "expected N:PROFILE with N 3, 6 or 12 and PROFILE best_effort or reliable";
      })
      ->excludes("--inprocess")
      ->excludes("--loss-only");
  return [o, cells] {
    for (const std::string& v : *cells) {
      std::pair<int, std::string> cell;
      if (parse_cell(v, &cell)) o->cells.insert(cell);
    }
    return run_bench(*o);
  };
}

}  // namespace pursuit::tools
