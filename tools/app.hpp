#pragma once
// What every executable of tools/ shares: logging set-up, SIGINT/SIGTERM -> DdsBus::request_stop,
// and joining an experiment from its pursuit/experiment sample.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "bus/dds/dds_bus.hpp"
#include "tools/config.hpp"

namespace pursuit::tools {

/// A number flag in [lo, hi]. CLI::Range alone lets "nan" through (every comparison with NaN is
/// false), and a NaN length or rate then became undefined behaviour downstream.
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(s, &used);
          if (used != s.size()) return "\"" + s + "\" is not a number";
        } catch (const std::exception&) {
          return "\"" + s + "\" is not a number";
        }
        if (!(v >= lo && v <= hi)) return s + " is not in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]";
        return "";
      },
      "FINITE in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

/// Sets the default spdlog logger to `name`, to stderr (and `log_file` if given); the level comes
/// from SPDLOG_LEVEL (default info). Throws ConfigError naming a log file that cannot be opened.
void setup_logging(const std::string& name, const std::string& log_file = "");

/// SIGINT and SIGTERM ask `bus` to stop its spin loop (async-signal-safe); a second signal exits.
void stop_on_signals(bus::DdsBus* bus);
/// True once SIGINT or SIGTERM arrived.
bool stop_signalled();
/// Returns `code`, the process's outcome, now decided (its results written and its bye said, or
/// its failure logged). From here on an abort exits with `code` after one line on stderr: one can
/// only come from a Fast DDS thread as the participants wind down. Fast DDS 2.9.1 (Debian builds
/// it with its asserts) can fail an assert in PDP::check_remote_participant_liveliness while peers
/// leave; once it made a finished 14-process run count as failed (docs/dds.md).
int decided_exit(int code);
/// A robot's main loop: spins `bus` until `finished()`. After SIGINT or SIGTERM it goes on for at
/// most `grace`, so that a world signalled at the same moment (a Slurm job cancelled or out of
/// time signals every task) can end the experiment and the robot save and say bye as at a normal
/// end, instead of leaving the world to wait for its bye. Returns finished().
bool spin_robot(bus::DdsBus& bus, const std::function<bool()>& finished,
                std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
/// True, after one line saying why, if a robot that played `rounds_done` rounds was left out of
/// the run by its own [bus] settings: it played none, and its bus refused a peer for its QoS.
bool left_out_by_bus_settings(const bus::DdsBus& bus, uint32_t rounds_done);

/// A joined experiment: its id, its canonical text and the parsed config.
struct Joined {
  uint64_t id = 0;
  std::string text;
  ExperimentConfig config;
  bus::Origin world;  // the participant that published it: the one the robots take as its world
};

/// Waits (spinning `bus`) for the pursuit/experiment sample with id `want` (0 = the only one on the
/// domain), at most `timeout_ms`, then listens a little longer for others. Returns nothing on
/// timeout or stop; throws ConfigError on a bad text, when `want` is 0 and several experiments are
/// on the domain, or when the experiment is published by more than one participant (one of them
/// is not its world: a fake sample must not capture a joiner).
std::optional<Joined> join_experiment(bus::DdsBus& bus, uint64_t want, uint32_t timeout_ms);

/// The flags every process that joins a running experiment shares (robots, ctl, human, view).
struct JoinFlags {
  int32_t domain = -1;  // -1: bus.domain of --config
  std::string experiment = "0";
  std::string config_path;
  std::vector<std::string> sets;
  uint32_t join_timeout_ms = 60000;
  std::string security_dir;  // "": security.dir of --config

  /// Registers --domain (required if `domain_required`), --experiment, --config, --set, --security.
  void add(CLI::App& app, bool domain_required);
  /// The DdsBus options for participant `self`: [bus] and [security] of --config and --set, then
  /// --domain and --security.
  bus::DdsOptions options(int32_t self) const;
};

/// Registers --security DIR (the DDS-Security folder, bus/dds/security_options.hpp) into `dir`.
void add_security_flag(CLI::App& app, std::string* dir);

/// Joins the experiment named by `flags` on `bus`; on failure logs why and sets `*exit_code`
/// (130 if a signal interrupted the wait, else EXIT_FAILURE).
std::optional<Joined> join_or_fail(bus::DdsBus& bus, const JoinFlags& flags, int* exit_code);

/// Parses an experiment id given on the command line (decimal or 0x hex); throws ConfigError.
uint64_t parse_experiment_id(const std::string& text);
/// The id as it is printed everywhere: 16 hex digits.
std::string format_experiment_id(uint64_t id);

}  // namespace pursuit::tools
