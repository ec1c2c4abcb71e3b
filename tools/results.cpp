#include "tools/results.hpp"
#include "tools/json_text.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "bus/atomic_file.hpp"
#include "tools/app.hpp"
#include "tools/experiment.hpp"
#include "tools/rounds_csv.hpp"
#include "tools/statistics.hpp"

namespace pursuit::tools {
namespace fs = std::filesystem;
namespace {

nlohmann::json rate_json(uint64_t k, uint64_t n) {
  const auto [lo, hi] = wilson_interval(k, n);
  return {{"captures", k}, {"rounds", n}, {"rate", n ? static_cast<double>(k) / static_cast<double>(n) : 0.0},
          {"ci", {lo, hi}}};
}

nlohmann::json config_json(const std::string& text) {
  try {
    const toml::table t = toml::parse(text);
    std::ostringstream out;
    out << toml::json_formatter{t};
    return nlohmann::json::parse(out.str());
  } catch (const std::exception& e) {
    return nlohmann::json(text);
  }
}

nlohmann::json links_json(const std::vector<bus::LinkCounters>& links, int32_t receiver) {
  nlohmann::json out = nlohmann::json::array();
  for (const bus::LinkCounters& l : links) {
    out.push_back({{"topic", bus::topic_kind_name(l.topic)}, {"from", l.sender}, {"to", receiver},
                   {"dropped", l.dropped}, {"delayed", l.delayed}, {"duplicated", l.duplicated},
                   {"stale", l.stale}, {"rejected", l.rejected}});
  }
  return out;
}

}  // namespace

ResultsWriter::ResultsWriter(const std::string& dir, const ExperimentConfig& config, std::string text, uint64_t id)
    : dir_(dir), config_(config), text_(std::move(text)), id_(id), start_(std::chrono::steady_clock::now()) {
  fs::create_directories(dir_);
  // Room for the files written at the end, set aside now: a run that fills the disk with
  // rounds.csv (or a recording) still says in summary.json how far it got and why it stopped.
  for (const auto& [name, bytes] : {std::pair<const char*, std::size_t>{"summary.json", kSummaryRoom},
                                    {"capture_curve.csv", curve_room(config_.run.rounds)}}) {
    const std::string err = bus::reserve_atomic_write((dir_ / name).string(), bytes);
    if (!err.empty()) throw std::runtime_error(err);
  }
  std::string err = rounds_.open((dir_ / "rounds.csv").string());
  if (err.empty()) err = rounds_.append(rounds_csv_header(config_.world.chasers));
  if (!err.empty()) throw std::runtime_error(err);
}

std::size_t ResultsWriter::curve_room(uint64_t rounds) {
  // "training_round,capture_rate_last100\n", then per round at most 20 digits, a comma, 0.xx
  // with exact_number's 17 significant digits and a newline: under 48 bytes. At most 8 MiB (about
  // 175,000 rounds): a run asked for far more rounds than it will play (stopped by ctl) is not
  // refused for room it would never use.
  constexpr uint64_t kMax = 8u << 20;
  return static_cast<std::size_t>(std::min<uint64_t>(kMax, 64 + 48 * std::min<uint64_t>(rounds, kMax)));
}

ResultsWriter::~ResultsWriter() = default;

void ResultsWriter::on_started() {
  if (!cycling_start_) cycling_start_ = std::chrono::steady_clock::now();
}

void ResultsWriter::on_round(const world::RoundRecord& record) {
  cycling_end_ = std::chrono::steady_clock::now();
  // A round is on disk as soon as it is over; a full disk or an I/O error names the file, and a
  // row that could not be written whole is cut off again (rounds.csv never ends in half a row).
  // The world has played (and its chasers have learnt from) this round even when its row does
  // not fit: the error says how many rounds the file keeps.
  const std::string err = rounds_.append(rounds_csv_row(record));
  if (!err.empty()) {
    throw std::runtime_error(err + " (it keeps the first " + std::to_string(rows_) + " of the " +
                             std::to_string(rows_ + 1) + " rounds played)");
  }
  rows_++;
  cycles_ += record.cycles;
  if (!record.evaluation) {
    train_++;
    captures_ += record.captured ? 1 : 0;
    train_captured_.push_back(record.captured ? 1 : 0);
  }
  if (progress_) progress_(train_, captures_, cycles_);
}

void ResultsWriter::on_finished(const world::WorldSummary& summary) {
  const std::string closed = rounds_.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double cycling = cycling_start_ && cycling_end_ > *cycling_start_
                             ? std::chrono::duration<double>(cycling_end_ - *cycling_start_).count()
                             : 0.0;
  write_json_atomically(dir_ / "summary.json", summary_json(summary, config_, text_, wall, cycling, rows_));
  if (!closed.empty()) throw std::runtime_error(closed);
  // The capture curve: capture rate of the trailing 100 training rounds, for plots.
  std::string curve = "training_round,capture_rate_last100\n";
  uint64_t window = 0;
  for (std::size_t i = 0; i < train_captured_.size(); ++i) {
    window += train_captured_[i];
    if (i >= 100) window -= train_captured_[i - 100];
    const std::size_t n = std::min<std::size_t>(i + 1, 100);
    curve += std::to_string(i + 1) + "," + exact_number(static_cast<double>(window) / static_cast<double>(n)) + "\n";
  }
  const std::string err = bus::write_file_atomically((dir_ / "capture_curve.csv").string(), curve);
  if (!err.empty()) throw std::runtime_error(err);
  finished_ = true;
}

nlohmann::json summary_json(const world::WorldSummary& s, const ExperimentConfig& config,
                            const std::string& text, double wall_seconds, double cycling_seconds,
                            uint64_t rounds_csv_rows) {
  nlohmann::json j;
  j["mode"] = config.launch.mode;
  j["seed"] = config.run.seed;
  j["experiment_id"] = format_experiment_id(s.experiment_id);
  j["config"] = config_json(text);
  j["rounds"] = s.training_rounds;
  j["captures"] = s.training_captures;
  j["capture_rate"] = s.capture_rate;
  j["capture_rate_ci"] = rate_json(s.training_captures, s.training_rounds)["ci"];
  j["eval_rounds"] = s.eval_rounds;
  j["eval_captures"] = s.eval_captures;
  // Rounds played (training, evaluation and degraded) against rows kept: they differ only when
  // a row could not be written, and then the error below names rounds.csv.
  j["rounds_csv_rows"] = rounds_csv_rows;
  nlohmann::json cps = nlohmann::json::array();
  for (const world::CheckpointResult& c : s.checkpoints) {
    const auto train_k = static_cast<uint64_t>(std::llround(c.train_capture_rate * c.train_window));
    cps.push_back({{"rounds", c.round},
                   {"train", rate_json(train_k, c.train_window)},
                   {"eval", rate_json(c.eval_captures, c.eval_rounds)}});
  }
  j["checkpoints"] = cps;
  nlohmann::json rejects = nlohmann::json::object();
  for (int i = 0; i < bus::kRejectCount; ++i) {
    if (s.rejects[static_cast<std::size_t>(i)]) rejects[bus::reject_name(static_cast<bus::Reject>(i))] = s.rejects[static_cast<std::size_t>(i)];
  }
  nlohmann::json links = links_json(s.links, bus::kWorldId);
  uint64_t expiries = s.deadline_expiries;
  nlohmann::json robots = nlohmann::json::array();
  for (const world::RobotReport& r : s.robots) {
    for (auto& l : links_json(r.links, r.id)) links.push_back(l);
    expiries += r.deadline_expiries;
    nlohmann::json robot = {{"id", r.id}, {"ready", r.ready}, {"said_bye", r.said_bye},
                            {"rounds_trained", r.rounds_trained}, {"deadline_expiries", r.deadline_expiries},
                            {"save_failures", r.save_failures}, {"duplicates_sent_away", r.duplicates_sent_away}};
    if (r.id != bus::kEscapeeId && r.said_bye) {
      robot["forecast_error"] = {{"predictions", r.bye.forecast_count}, {"mean", r.bye.forecast_mean},
                                 {"rms", r.bye.forecast_rms}, {"max", r.bye.forecast_max},
                                 {"gap_predictions", r.bye.forecast_gap_count}, {"gap_rms", r.bye.forecast_gap_rms}};
    }
    robots.push_back(robot);
  }
  uint64_t dropped = 0, delayed = 0, duplicated = 0;
  for (const auto& l : links) {
    dropped += l["dropped"].get<uint64_t>();
    delayed += l["delayed"].get<uint64_t>();
    duplicated += l["duplicated"].get<uint64_t>();
  }
  j["counters"] = {{"actions_missing", s.actions_missing},
                   {"observations_lost", s.observations_lost},
                   {"world_deadline_expiries", s.deadline_expiries},
                   {"deadline_expiries", expiries},
                   {"controls_ignored", s.controls_ignored},
                   {"strategy_changes", s.strategy_changes},
                   {"degraded_rounds", s.degraded_rounds},
                   {"hostile_rejects", s.hostile_rejects},
                   {"rejected_by_world", rejects},
                   {"faults", {{"dropped", dropped}, {"delayed", delayed}, {"duplicated", duplicated}}},
                   {"links", links}};
  j["robots"] = robots;
  nlohmann::json losses = nlohmann::json::array();
  for (const world::RobotLoss& l : s.losses) {
    losses.push_back({{"id", l.id}, {"round", l.round}, {"cycle", l.cycle}, {"lost_at_s", l.lost_at_s},
                      {"back_at_s", l.back_at_s >= 0 ? nlohmann::json(l.back_at_s) : nlohmann::json(nullptr)}});
  }
  j["robots_lost"] = losses;
  j["cycles"] = s.cycles;
  j["wall_seconds"] = wall_seconds;
  // Decision cycles per second while the rounds run: the start-up hand-shake (seconds over a lossy
  // network) and the shutdown are not decision cycles.
  j["cycling_seconds"] = cycling_seconds;
  const double over = cycling_seconds > 0 ? cycling_seconds : wall_seconds;
  j["cycles_per_second"] = over > 0 ? static_cast<double>(s.cycles) / over : 0.0;
  j["deterministic"] = s.deterministic;
  // What "deterministic" promises, in words: the same config and seed give this rounds.csv again.
  const uint64_t expired = j["counters"]["deadline_expiries"].get<uint64_t>();
  if (config.escapee.strategy == "human" || s.human_steered) {
    j["reproducible"] = "no: a human steered the escapee (the rounds follow the keys and their timing)";
  } else if (s.strategy_changes > 0) {
    j["reproducible"] = "no: the escapee's strategy was changed " + std::to_string(s.strategy_changes) +
                        " time(s) during the run (the round a change lands in depends on when it came)";
  } else if (!s.losses.empty()) {
    // Say what became of the rounds a loss cut: played again, cut by the stop, or none (with
    // run.on_robot_lost = ignore the rounds go on with the robot's deadlines).
    std::string rounds;
    if (s.degraded_rounds > 0) {
      rounds = s.stopped ? "; degraded rounds are played again, but the run was stopped: the last may not have been"
                         : "; degraded rounds were played again";
    }
    j["reproducible"] = "no: " + std::to_string(s.losses.size()) + " robot(s) lost during the run (see robots_lost)" +
                        rounds;
  } else if (s.hostile_rejects > 0) {
    j["reproducible"] = "no: " + std::to_string(s.hostile_rejects) +
                        " sample(s) no honest participant sends were rejected (a rogue or broken participant; "
                        "see rejected_by_world and links)";
  } else if (!s.deterministic) {
    j["reproducible"] = "no: " + std::to_string(expired) +
                        " action deadline(s) expired (a slow, stopped or lost process), so the rounds depended on timing";
  } else if (s.stopped) {
    j["reproducible"] = "up to the stop: no deadline expired; the stop itself came from outside";
  } else {
    j["reproducible"] = "yes: no deadline expired and no human input; the same config and seed give the same rounds.csv";
  }
  j["stopped"] = s.stopped;
  if (!s.error.empty()) j["error"] = s.error;
  return j;
}

world::WorldSummary summary_from_rounds(const std::string& csv_text, const std::string& origin,
                                        uint64_t experiment_id) {
  world::WorldSummary s;
  s.experiment_id = experiment_id;
  read_rounds_csv(csv_text, origin, {"phase", "captured", "cycles"}, [&](const RoundsCsvRow& r) {
    s.cycles += r.count("cycles");
    if (r.degraded()) {
      s.degraded_rounds++;
      return;
    }
    const bool caught = r.flag("captured");
    if (r.cell("phase") == "train") {
      s.training_rounds++;
      s.training_captures += caught ? 1 : 0;
    } else {
      s.eval_rounds++;
      s.eval_captures += caught ? 1 : 0;
    }
  });
  s.capture_rate = s.training_rounds == 0 ? 0.0 : static_cast<double>(s.training_captures) / s.training_rounds;
  return s;
}

void write_json_atomically(const fs::path& path, const nlohmann::json& j) {
  const std::string err = bus::write_file_atomically(path.string(), json_text(j, 2) + "\n");
  if (!err.empty()) throw std::runtime_error(err);
}

std::string format_summary(const nlohmann::json& s) {
  std::ostringstream out;
  char line[256];
  auto pct = [](const nlohmann::json& v) { return 100.0 * v.get<double>(); };
  std::snprintf(line, sizeof line, "\n%s run, seed %llu, experiment %s\n", s.value("mode", "?").c_str(),
                static_cast<unsigned long long>(s.value("seed", 0ULL)), s.value("experiment_id", "?").c_str());
  out << line;
  if (s.contains("capture_rate_ci")) {
    std::snprintf(line, sizeof line, "training rounds %u, captures %u, capture rate %.1f%% [%.1f, %.1f]\n",
                  s.value("rounds", 0u), s.value("captures", 0u), 100.0 * s.value("capture_rate", 0.0),
                  pct(s["capture_rate_ci"][0]), pct(s["capture_rate_ci"][1]));
    out << line;
  }
  if (s.contains("checkpoints") && !s["checkpoints"].empty()) {
    out << "  checkpoint   train (last 100)             eval (greedy, fresh seeds)\n";
    for (const auto& c : s["checkpoints"]) {
      std::snprintf(line, sizeof line, "  %10u   %5.1f%% [%5.1f, %5.1f] n=%-4u   ", c.value("rounds", 0u),
                    pct(c["train"]["rate"]), pct(c["train"]["ci"][0]), pct(c["train"]["ci"][1]),
                    c["train"].value("rounds", 0u));
      out << line;
      if (c["eval"].value("rounds", 0u) == 0) {
        out << "-\n";  // no evaluation rounds were asked for
        continue;
      }
      std::snprintf(line, sizeof line, "%5.1f%% [%5.1f, %5.1f] n=%u\n", pct(c["eval"]["rate"]),
                    pct(c["eval"]["ci"][0]), pct(c["eval"]["ci"][1]), c["eval"].value("rounds", 0u));
      out << line;
    }
  }
  if (s.contains("counters")) {
    const auto& c = s["counters"];
    std::snprintf(line, sizeof line,
                  "cycles %llu, %.0f cycles/s, %.1f s; missing actions %llu, deadline expiries %llu, "
                  "faults dropped %llu delayed %llu duplicated %llu; %s\n",
                  static_cast<unsigned long long>(s.value("cycles", 0ULL)), s.value("cycles_per_second", 0.0),
                  s.value("wall_seconds", 0.0), static_cast<unsigned long long>(c.value("actions_missing", 0ULL)),
                  static_cast<unsigned long long>(c.value("deadline_expiries", 0ULL)),
                  static_cast<unsigned long long>(c["faults"].value("dropped", 0ULL)),
                  static_cast<unsigned long long>(c["faults"].value("delayed", 0ULL)),
                  static_cast<unsigned long long>(c["faults"].value("duplicated", 0ULL)),
                  s.value("reproducible", std::string(s.value("deterministic", false) ? "deterministic" : "NOT deterministic")).c_str());
    out << line;
  }
  if (s.contains("robots")) {
    for (const auto& r : s["robots"]) {
      if (!r.contains("forecast_error")) continue;
      const auto& f = r["forecast_error"];
      std::snprintf(line, sizeof line,
                    "chaser %d teammate forecast error: mean %.2f, rms %.2f, max %.1f units over %llu "
                    "predictions (rms %.2f across missing reports, %llu)\n",
                    r.value("id", 0), f.value("mean", 0.0), f.value("rms", 0.0), f.value("max", 0.0),
                    static_cast<unsigned long long>(f.value("predictions", 0ULL)), f.value("gap_rms", 0.0),
                    static_cast<unsigned long long>(f.value("gap_predictions", 0ULL)));
      out << line;
    }
  }
  if (s.contains("error")) out << "error: " << s["error"].get<std::string>() << "\n";
  return out.str();
}

}  // namespace pursuit::tools
