#pragma once
// rounds.csv in one place: its columns, its header and its rows as the world writes them, and the
// one reader every tool uses. A reader finds columns by their header names, never by position (a
// new column once broke a reader that counted commas), and a row is complete at its newline: the
// last line of a file still being written, or of a world that died while writing it, is left out.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "world/world_node.hpp"

namespace pursuit::tools {

/// A rounds.csv that cannot be read: the message names the file, the line and the column.
class RoundsCsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A double as the run's CSV files write it (%.17g: it reads back as the same double).
std::string exact_number(double v);
/// rounds.csv's column names for `chasers` chasers, in order: the round's facts, then each robot's
/// start pose (escapee first, then chasers 1..n).
std::vector<std::string> rounds_csv_columns(int chasers);
/// The rounds.csv header line (with its newline) for `chasers` chasers.
std::string rounds_csv_header(int chasers);
/// One rounds.csv row (with its newline), its cells in the order of rounds_csv_columns.
std::string rounds_csv_row(const world::RoundRecord& r);

/// One complete row of a rounds.csv, its cells found by the header's column names.
class RoundsCsvRow {
 public:
  /// Whether the file has `column` (one written before a column existed lacks it).
  bool has(const std::string& column) const;
  /// The cell of `column`; throws RoundsCsvError naming the line and the column if there is none.
  const std::string& cell(const std::string& column) const;
  /// A 0/1 cell; throws RoundsCsvError naming the line and the column if it is anything else.
  bool flag(const std::string& column) const;
  /// A whole-number cell; throws RoundsCsvError naming the line and the column if it is not one.
  uint64_t count(const std::string& column) const;
  /// A round that was degraded (a robot lost) and is played again; false in files without the column.
  bool degraded() const;
  /// A training round played to its end: phase "train", not degraded.
  bool training() const;
  /// Its line in the file (the header is line 1).
  uint64_t line() const { return line_; }

 private:
  friend class RoundsCsvReader;
  RoundsCsvRow(const std::string& origin, const std::vector<std::string>& names, std::vector<std::string> cells,
               uint64_t line);
  std::string where(const std::string& column) const;

  const std::string& origin_;
  const std::vector<std::string>& names_;
  std::vector<std::string> cells_;
  uint64_t line_;
};

/// Reads a rounds.csv, whole or piece by piece as it grows.
class RoundsCsvReader {
 public:
  /// `origin` names the file in errors; its header must have every column of `required`.
  RoundsCsvReader(std::string origin, std::vector<std::string> required);
  /// Takes the next bytes of the file and calls `on_row` for each row they complete; an unfinished
  /// last line waits for the next call. Throws RoundsCsvError for a header without a required
  /// column, or a complete row with a cell missing or a cell too many (naming the column).
  void feed(std::string_view bytes, const std::function<void(const RoundsCsvRow&)>& on_row);
  /// Whether the header has been read.
  bool has_header() const { return !names_.empty(); }
  /// Forgets all that was read (the file was replaced).
  void reset();

 private:
  void take_line(std::string line, const std::function<void(const RoundsCsvRow&)>& on_row);

  std::string origin_;
  std::vector<std::string> required_;
  std::vector<std::string> names_;
  std::string partial_;
  uint64_t line_ = 0;
};

/// Calls `on_row` for every complete row of rounds.csv text `text` (a cut last line left out);
/// throws RoundsCsvError naming `origin`, also when the text has no header.
void read_rounds_csv(std::string_view text, const std::string& origin, const std::vector<std::string>& required,
                     const std::function<void(const RoundsCsvRow&)>& on_row);

/// Follows a growing rounds.csv on disk for a progress line, reading only what was appended:
/// training rounds done, their captures, and decision cycles of every round.
class RoundsTail {
 public:
  /// Follows the file at `path` (it may not exist yet).
  explicit RoundsTail(std::string path);
  /// Reads what was appended since the last call (all of it again if the file was replaced);
  /// returns the training rounds so far. A file that stops making sense is no longer counted
  /// (error() says why): a progress line never stops a run.
  uint64_t update();
  uint64_t train() const { return train_; }
  uint64_t captures() const { return captures_; }
  uint64_t cycles() const { return cycles_; }
  /// Why counting stopped ("" while it goes on).
  const std::string& error() const { return error_; }

 private:
  void start_over();

  std::string path_;
  RoundsCsvReader reader_;
  uint64_t offset_ = 0;
  uint64_t train_ = 0;
  uint64_t captures_ = 0;
  uint64_t cycles_ = 0;
  std::string error_;
};

}  // namespace pursuit::tools
