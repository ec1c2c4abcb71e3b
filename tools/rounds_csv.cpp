#include "tools/rounds_csv.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "bus/messages.hpp"
#include "tools/text.hpp"

namespace pursuit::tools {

std::string exact_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::vector<std::string> rounds_csv_columns(int chasers) {
  // Only what is the same in every mode: samples the world rejects (injected duplicates, stale
  // delayed samples) arrive at times that depend on the transport, so their count per round is in
  // summary.json, not here.
  std::vector<std::string> c{"round",    "phase",      "captured", "cycles",          "captor", "training_round",
                             "eval_index", "stopped", "degraded", "actions_missing", "state_hash"};
  auto robot = [&](int id) {
    const std::string s = std::to_string(id);
    c.insert(c.end(), {"start_x_" + s, "start_y_" + s, "start_heading_" + s});
  };
  robot(bus::kEscapeeId);
  for (int i = 1; i <= chasers; ++i) robot(i);
  return c;
}

std::string rounds_csv_header(int chasers) {
  std::string h;
  for (const std::string& name : rounds_csv_columns(chasers)) h += (h.empty() ? "" : ",") + name;
  return h + "\n";
}

std::string rounds_csv_row(const world::RoundRecord& r) {
  char head[256];
  std::snprintf(head, sizeof head, "%u,%s,%d,%u,%d,%u,%u,%d,%d,%u,%016llx", r.round,
                r.evaluation ? "eval" : "train", r.captured ? 1 : 0, r.cycles, r.captor, r.training_round,
                r.eval_index, r.stopped ? 1 : 0, r.degraded ? 1 : 0, r.actions_missing,
                static_cast<unsigned long long>(r.state_hash));
  std::string row = head;
  for (int i = 0; i < r.robot_count && i < bus::kMaxRobots; ++i) {
    const bus::Pose& p = r.start[static_cast<std::size_t>(i)].pose;
    row += "," + exact_number(p.x) + "," + exact_number(p.y) + "," + exact_number(p.heading);
  }
  return row + "\n";
}

// ---------- reading ----------

RoundsCsvRow::RoundsCsvRow(const std::string& origin, const std::vector<std::string>& names,
                           std::vector<std::string> cells, uint64_t line)
    : origin_(origin), names_(names), cells_(std::move(cells)), line_(line) {}

std::string RoundsCsvRow::where(const std::string& column) const {
  return origin_ + ":" + std::to_string(line_) + ": " + column;
}

bool RoundsCsvRow::has(const std::string& column) const {
  return std::find(names_.begin(), names_.end(), column) != names_.end();
}

const std::string& RoundsCsvRow::cell(const std::string& column) const {
  const auto it = std::find(names_.begin(), names_.end(), column);
  if (it == names_.end()) throw RoundsCsvError(where(column) + ": no such column in the header");
  return cells_[static_cast<std::size_t>(it - names_.begin())];
}

bool RoundsCsvRow::flag(const std::string& column) const {
  const std::string& v = cell(column);
  if (v != "0" && v != "1") throw RoundsCsvError(where(column) + " must be 0 or 1, not \"" + v + "\"");
  return v == "1";
}

uint64_t RoundsCsvRow::count(const std::string& column) const {
  const std::string& v = cell(column);
  const bool digits = !v.empty() && v.size() <= 19 && std::all_of(v.begin(), v.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (!digits) throw RoundsCsvError(where(column) + " must be a whole number, not \"" + v + "\"");
  return std::stoull(v);
}

bool RoundsCsvRow::degraded() const { return has("degraded") && flag("degraded"); }

bool RoundsCsvRow::training() const { return cell("phase") == "train" && !degraded(); }

RoundsCsvReader::RoundsCsvReader(std::string origin, std::vector<std::string> required)
    : origin_(std::move(origin)), required_(std::move(required)) {}

void RoundsCsvReader::reset() {
  names_.clear();
  partial_.clear();
  line_ = 0;
}

void RoundsCsvReader::feed(std::string_view bytes, const std::function<void(const RoundsCsvRow&)>& on_row) {
  partial_.append(bytes.data(), bytes.size());
  std::size_t start = 0;
  for (std::size_t nl; (nl = partial_.find('\n', start)) != std::string::npos; start = nl + 1) {
    std::string line = partial_.substr(start, nl - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_;
    take_line(std::move(line), on_row);
  }
  partial_.erase(0, start);
}

void RoundsCsvReader::take_line(std::string line, const std::function<void(const RoundsCsvRow&)>& on_row) {
  if (names_.empty()) {
    std::vector<std::string> names = split_fields(line, ',');
    for (const std::string& r : required_) {
      if (std::find(names.begin(), names.end(), r) == names.end()) {
        throw RoundsCsvError(origin_ + ":" + std::to_string(line_) + ": the header has no " + r + " column");
      }
    }
    names_ = std::move(names);
    return;
  }
  if (line.empty()) return;
  std::vector<std::string> cells = split_fields(line, ',');
  const std::string where = origin_ + ":" + std::to_string(line_) + ": ";
  const std::string counts =
      " (" + std::to_string(cells.size()) + " cells, the header has " + std::to_string(names_.size()) + ")";
  if (cells.size() < names_.size()) throw RoundsCsvError(where + "no cell for column " + names_[cells.size()] + counts);
  if (cells.size() > names_.size()) {
    throw RoundsCsvError(where + "a cell after the last column, " + names_.back() + counts);
  }
  on_row(RoundsCsvRow(origin_, names_, std::move(cells), line_));
}

void read_rounds_csv(std::string_view text, const std::string& origin, const std::vector<std::string>& required,
                     const std::function<void(const RoundsCsvRow&)>& on_row) {
  RoundsCsvReader reader(origin, required);
  reader.feed(text, on_row);
  if (!reader.has_header()) throw RoundsCsvError(origin + ": no header line");
}

RoundsTail::RoundsTail(std::string path) : path_(path), reader_(std::move(path), {"phase", "captured", "cycles"}) {}

void RoundsTail::start_over() {
  reader_.reset();
  offset_ = 0;
  train_ = captures_ = cycles_ = 0;
}

uint64_t RoundsTail::update() {
  if (!error_.empty()) return train_;
  std::ifstream in(path_, std::ios::binary);
  if (!in) return train_;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<uint64_t>(in.tellg());
  if (size < offset_) start_over();  // the file was replaced
  if (size == offset_) return train_;
  in.seekg(static_cast<std::streamoff>(offset_));
  std::string chunk(size - offset_, '\0');
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  chunk.resize(static_cast<std::size_t>(in.gcount()));
  offset_ += chunk.size();
  try {
    reader_.feed(chunk, [&](const RoundsCsvRow& r) {
      cycles_ += r.count("cycles");
      if (!r.training()) return;
      train_++;
      captures_ += r.flag("captured") ? 1 : 0;
    });
  } catch (const RoundsCsvError& e) {
    error_ = e.what();
  }
  return train_;
}

}  // namespace pursuit::tools
