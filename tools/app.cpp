#include "tools/app.hpp"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <ctime>
#include <cstdlib>
#include <cstdio>
#include <unistd.h>
#include <vector>

#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
std::atomic<bus::DdsBus*> g_bus{nullptr};
volatile std::sig_atomic_t g_signals = 0;
volatile std::sig_atomic_t g_first_signal_s = 0;  // CLOCK_MONOTONIC seconds of the first stop signal

// One stop may arrive as several signals at once: a terminal's Ctrl-C and a SIGTERM to the whole
// process group reach every process, and `pursuit run` passes the stop on to the world as well.
// Those within 2 s of the first are the same stop; a signal after that means the user insists.
constexpr long kSameStopSeconds = 2;

// How long a joiner listens for other experiments after the first one it saw.
constexpr bus::Nanos kJoinSettle = 300 * bus::kMillis;

extern "C" void on_stop_signal(int) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  if (g_signals == 0) {
    g_first_signal_s = static_cast<std::sig_atomic_t>(now.tv_sec);
  } else if (now.tv_sec - g_first_signal_s > kSameStopSeconds) {
    _exit(130);
  }
  g_signals = g_signals + 1;
  if (bus::DdsBus* b = g_bus.load()) b->request_stop();
}
volatile std::sig_atomic_t g_decided_exit = 0;

extern "C" void on_abort_after_decision(int) {
  static const char kLine[] =
      "abort in the DDS teardown after this process's outcome was decided: exiting with that outcome "
      "(a Fast DDS 2.9.1 assert; docs/dds.md)\n";
  const ssize_t written = write(STDERR_FILENO, kLine, sizeof kLine - 1);  // async-signal-safe
  (void)written;
  _exit(g_decided_exit);
}
}  // namespace

int decided_exit(int code) {
  g_decided_exit = code;
  struct sigaction sa {};
  sa.sa_handler = on_abort_after_decision;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGABRT, &sa, nullptr);
  return code;
}

void setup_logging(const std::string& name, const std::string& log_file) {
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!log_file.empty()) {
    try {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file));
    } catch (const spdlog::spdlog_ex& e) {
      throw ConfigError("--log " + log_file + ": cannot open the log file (" + e.what() + ")");
    }
  }
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  spdlog::cfg::load_env_levels();
  spdlog::flush_on(spdlog::level::info);
}

void stop_on_signals(bus::DdsBus* bus) {
  g_bus.store(bus);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  stop_on_hangup(sa);
}

bool stop_signalled() { return g_signals > 0; }

bool left_out_by_bus_settings(const bus::DdsBus& bus, uint32_t rounds_done) {
  if (rounds_done > 0 || bus.incompatible_qos().empty()) return false;
  // The world ended the experiment before a round: most likely because it never heard us.
  spdlog::error("no round played; {}", bus.incompatible_qos());
  return true;
}

bool spin_robot(bus::DdsBus& bus, const std::function<bool()>& finished, std::chrono::milliseconds grace) {
  g_bus.store(nullptr);  // a signal no longer ends spin() at once: the predicate decides
  std::optional<std::chrono::steady_clock::time_point> signalled_at;
  bus.spin([&] {
    if (finished()) return true;
    if (!stop_signalled()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (!signalled_at) signalled_at = now;
    return now - *signalled_at >= grace;
  });
  return finished();
}

std::optional<Joined> join_experiment(bus::DdsBus& bus, uint64_t want, uint32_t timeout_ms) {
  std::optional<bus::Experiment> got;
  bus::Origin world;
  std::vector<uint64_t> ids;              // every experiment seen on the domain
  std::vector<bus::Origin> publishers;    // every participant that published `got`'s id
  bus.subscribe(bus::Handler<bus::Experiment>([&](const bus::Experiment& e) {
    const bus::Origin from = bus.origin();
    if (std::find(ids.begin(), ids.end(), e.experiment_id) == ids.end()) ids.push_back(e.experiment_id);
    if (want != 0 && e.experiment_id != want) return;
    if (!got) {
      got = e;
      world = from;
    }
    if (e.experiment_id != got->experiment_id) return;
    const bool known = std::any_of(publishers.begin(), publishers.end(),
                                   [&](const bus::Origin& o) { return o.same_participant(from); });
    if (!known) publishers.push_back(from);
  }));
  bool timed_out = false;
  bus::TimerId timer =
      bus.set_timer(static_cast<bus::Nanos>(timeout_ms) * bus::kMillis, [&] { timed_out = true; });
  bus.spin([&] { return got.has_value() || timed_out; });
  bus.cancel_timer(timer);
  if (got) {
    // Transient-local samples of the other writers on the domain arrive within a few ms of the
    // first (discovery is already done): listen that long for another experiment or a second
    // publisher of this one, so that the choice is never the luck of which came first.
    bool settled = false;
    timer = bus.set_timer(kJoinSettle, [&] { settled = true; });
    bus.spin([&] { return settled; });
    bus.cancel_timer(timer);
  }
  bus.subscribe(bus::Handler<bus::Experiment>(nullptr));
  if (!got) return std::nullopt;
  if (want == 0 && ids.size() > 1) {
    std::string list;
    for (uint64_t id : ids) list += (list.empty() ? "" : ", ") + format_experiment_id(id);
    throw ConfigError("domain " + std::to_string(bus.options().domain) + " has " + std::to_string(ids.size()) +
                      " experiments (" + list + "): give --experiment ID");
  }
  if (publishers.size() > 1) {
    throw ConfigError("experiment " + format_experiment_id(got->experiment_id) + " is published by " +
                      std::to_string(publishers.size()) +
                      " participants, so one is not its world: refusing to guess (another run of the same config and "
                      "seed on this domain? give it another --domain or --seed; else a fake copy: secure the domain)");
  }
  Joined j;
  j.id = got->experiment_id;
  j.text = got->config_text;
  j.world = world;
  bus.set_experiment(j.id);  // every endpoint made from now on talks to this experiment only
  j.config = parse_config(j.text, "experiment " + format_experiment_id(j.id));
  if (experiment_id(j.text) != j.id) {
    throw ConfigError("experiment " + format_experiment_id(j.id) +
                      ": config text does not hash to its id (corrupted or another build)");
  }
  return j;
}

void JoinFlags::add(CLI::App& app, bool domain_required) {
  auto* d = app.add_option("--domain", domain, "DDS domain id, 0..232 (default: bus.domain of --config)")
                ->check(CLI::Range(0, 232));
  if (domain_required) d->required();
  app.add_option("--experiment", experiment, "experiment id to join (0 = the only one on the domain)");
  app.add_option("--config", config_path, "experiment file, for the [bus] section before joining");
  app.add_option("--set", sets, "KEY=VALUE override of the [bus] section before joining");
  add_security_flag(app, &security_dir);
}

bus::DdsOptions JoinFlags::options(int32_t self) const {
  // Everything but how to reach the domain comes from the experiment joined: another key would be
  // ignored in silence (a chaser started with --set chaser.learning_rate=0.9 learned at 0.1).
  for (const std::string& s : sets) {
    const std::string key = s.substr(0, s.find('='));
    if (key.rfind("bus.", 0) != 0 && key.rfind("security.", 0) != 0) {
      throw ConfigError("--set " + s + ": only [bus] and [security] keys apply before joining; the rest is the "
                        "joined experiment's (set it where the world is started)");
    }
  }
  const ExperimentConfig config = load_config(config_path, as_sets(sets));
  bus::DdsOptions o = config.bus;
  if (domain >= 0) o.domain = domain;
  o.self_id = self;
  o.security = config.security;
  if (!security_dir.empty()) o.security.dir = security_dir;
  return o;
}

void add_security_flag(CLI::App& app, std::string* dir) {
  app.add_option("--security", *dir,
                 "DDS-Security folder of `pursuit security init` (overrides security.dir; default: off)");
}

std::optional<Joined> join_or_fail(bus::DdsBus& bus, const JoinFlags& flags, int* exit_code) {
  auto joined = join_experiment(bus, parse_experiment_id(flags.experiment), flags.join_timeout_ms);
  if (joined) {
    spdlog::info("joined experiment {}", format_experiment_id(joined->id));
    return joined;
  }
  if (stop_signalled()) {
    *exit_code = 130;
  } else {
    spdlog::error("no experiment seen on domain {} within {} ms", bus.options().domain, flags.join_timeout_ms);
    *exit_code = EXIT_FAILURE;
  }
  return std::nullopt;
}

uint64_t parse_experiment_id(const std::string& text) {
  // Decimal or 0x hex, digits only: stoull alone took "-5" (wrapped to 2^64 - 5), " 5" and "010"
  // (octal 8).
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string digits = hex ? text.substr(2) : text;
  const bool ok = !digits.empty() && std::all_of(digits.begin(), digits.end(), [hex](char c) {
    return hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0 : (c >= '0' && c <= '9');
  }) && (hex || digits.size() == 1 || digits[0] != '0');
  if (ok) {
    try {
      return std::stoull(digits, nullptr, hex ? 16 : 10);
    } catch (const std::exception&) {  // out of range
    }
  }
  throw ConfigError("--experiment " + text + ": expected a decimal or 0x hex id");
}

std::string format_experiment_id(uint64_t id) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(id));
  return buf;
}

}  // namespace pursuit::tools
