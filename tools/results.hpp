#pragma once
// The files of a run, written from the world's side: rounds.csv (a row per round, flushed as rounds
// finish, nothing in it that depends on the mode or the clock), summary.json (config, capture rates
// with Wilson intervals, counters, throughput), capture_curve.csv and capture_rate.png.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bus/atomic_file.hpp"
#include "tools/config.hpp"
#include "world/world_node.hpp"

namespace pursuit::tools {

/// Writes a run's results as the world reports them.
class ResultsWriter final : public world::RoundSink {
 public:
  /// Opens `dir`/rounds.csv (truncating it) for the experiment `config` with canonical `text`.
  ResultsWriter(const std::string& dir, const ExperimentConfig& config, std::string text, uint64_t id);
  ~ResultsWriter() override;
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  void on_started() override;
  void on_round(const world::RoundRecord& record) override;
  void on_finished(const world::WorldSummary& summary) override;

  /// Called after every round with (training rounds, training captures, cycles so far).
  void on_progress(std::function<void(uint64_t, uint64_t, uint64_t)> f) { progress_ = std::move(f); }
  bool finished() const { return finished_; }

 private:
  /// Disk set aside for summary.json (a few KB; the reports of 15 robots stay far below it) and
  /// for a capture curve of `rounds` rows (at most 8 MiB).
  static constexpr std::size_t kSummaryRoom = 256 * 1024;
  static std::size_t curve_room(uint64_t rounds);

  std::filesystem::path dir_;
  ExperimentConfig config_;
  std::string text_;
  uint64_t id_;
  bus::RecordFile rounds_;  // whole rows only, even on a full disk
  std::vector<uint8_t> train_captured_;  // per training round, for the capture curve
  uint64_t train_ = 0;
  uint64_t captures_ = 0;
  uint64_t cycles_ = 0;
  uint64_t rows_ = 0;  // rounds whose row is in rounds.csv
  bool finished_ = false;
  std::function<void(uint64_t, uint64_t, uint64_t)> progress_;
  std::chrono::steady_clock::time_point start_;
  // The cycling phase: from the first round's start to the last round's end (what
  // cycles_per_second is over; start-up hand-shakes and shutdown are left out).
  std::optional<std::chrono::steady_clock::time_point> cycling_start_;
  std::chrono::steady_clock::time_point cycling_end_;
};

/// summary.json's contents. `cycling_seconds` is the time from the first round's start to the last
/// round's end, over which cycles_per_second is counted; 0 if unknown (then the wall time is used).
/// `rounds_csv_rows` is how many rounds rounds.csv holds: fewer than the world played when a row
/// could not be written (a full disk), so a reader can tell the two apart.
nlohmann::json summary_json(const world::WorldSummary& s, const ExperimentConfig& config,
                            const std::string& text, double wall_seconds, double cycling_seconds,
                            uint64_t rounds_csv_rows);
/// The totals a killed world could not write, rebuilt from its rounds.csv (`csv_text`, read from
/// `origin`; a cut last line ignored): rounds and captures by phase, cycles, degraded rounds. No
/// checkpoints and no robot reports: those lived in the world. Throws RoundsCsvError.
world::WorldSummary summary_from_rounds(const std::string& csv_text, const std::string& origin,
                                        uint64_t experiment_id);
/// Writes JSON to `path` atomically (bus::write_file_atomically); throws naming the file if not.
void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& j);
/// A readable summary table of a summary.json.
std::string format_summary(const nlohmann::json& summary);

}  // namespace pursuit::tools
