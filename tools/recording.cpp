#include "tools/recording.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace pursuit::tools {
namespace {

// How long a writer or reader waits for the other's lock before giving up.
constexpr int kBusyMs = 2000;

}  // namespace

namespace {

constexpr const char* kFormat = "pursuit-recording";
constexpr int kVersion = 1;

// The schema (docs/recording.md). WITHOUT ROWID tables keyed by (round, cycle, robot) keep each
// round's rows together, so a replay reads one round with one range scan.
constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE rounds(round INTEGER PRIMARY KEY, training_round INTEGER NOT NULL,
  evaluation INTEGER NOT NULL, eval_index INTEGER NOT NULL, captured INTEGER NOT NULL,
  captor INTEGER NOT NULL, cycles INTEGER NOT NULL, stopped INTEGER NOT NULL, state_hash TEXT NOT NULL);
CREATE TABLE robots(round INTEGER NOT NULL, cycle INTEGER NOT NULL, robot INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, heading REAL NOT NULL, speed REAL NOT NULL,
  far_sees INTEGER NOT NULL, near_sees INTEGER NOT NULL, wall_contact INTEGER NOT NULL,
  teammate_contact INTEGER NOT NULL, final INTEGER NOT NULL,
  move INTEGER, turn REAL, reward REAL, estimate_x REAL, estimate_y REAL,
  mate INTEGER, mate_forecast INTEGER, mate_x REAL, mate_y REAL, reports INTEGER, reports_lost INTEGER);
CREATE INDEX robots_by_round ON robots(round);
CREATE TABLE ids(id INTEGER PRIMARY KEY, bit INTEGER NOT NULL, role TEXT NOT NULL);
CREATE VIEW sightings AS
  SELECT r.round, r.cycle, r.robot AS observer, i.id AS target,
         (r.far_sees >> i.bit) & 1 AS far, (r.near_sees >> i.bit) & 1 AS near
  FROM robots r JOIN ids i ON ((r.far_sees | r.near_sees) >> i.bit) & 1 = 1;
CREATE VIEW report_links AS
  SELECT r.round, r.cycle, c.id AS sender, r.robot AS receiver,
         CASE WHEN (r.reports >> (c.id - 1)) & 1 THEN 'received'
              WHEN (r.reports_lost >> (c.id - 1)) & 1 THEN 'lost'
              ELSE 'late' END AS status
  FROM robots r JOIN ids c ON c.id > 0 AND c.id != r.robot
  WHERE r.robot > 0 AND r.final = 0 AND r.move IS NOT NULL;
)sql";

std::string hex64(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// RecordPolicy

std::optional<RecordPolicy> RecordPolicy::parse(const std::string& text, std::string* why) {
  RecordPolicy p;
  if (text == "none") {
    p.kind = Kind::kNone;
  } else if (text == "eval") {
    p.kind = Kind::kEval;
  } else if (text == "all") {
    p.kind = Kind::kAll;
  } else if (text.rfind("every:", 0) == 0) {
    const std::string k = text.substr(6);
    char* end = nullptr;
    const unsigned long long v = std::strtoull(k.c_str(), &end, 10);
    if (k.empty() || *end != '\0' || k[0] == '-' || v < 1 || v > 0xFFFFFFFFull) {
      if (why) *why = "'" + text + "': every:K needs a whole number K >= 1";
      return std::nullopt;
    }
    p.kind = Kind::kEvery;
    p.every = static_cast<uint32_t>(v);
  } else {
    if (why) *why = "'" + text + "' is not none, eval, all or every:K";
    return std::nullopt;
  }
  return p;
}

std::string RecordPolicy::text() const {
  switch (kind) {
    case Kind::kNone: return "none";
    case Kind::kEval: return "eval";
    case Kind::kAll: return "all";
    case Kind::kEvery: return "every:" + std::to_string(every);
  }
  return "eval";
}

bool RecordPolicy::wants(const world::RoundRecord& r) const {
  switch (kind) {
    case Kind::kNone: return false;
    case Kind::kEval: return r.evaluation;
    case Kind::kAll: return true;
    case Kind::kEvery: return r.evaluation || (every > 0 && r.training_round % every == 0);
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Recorder

Recorder::Recorder(const std::string& path, uint64_t experiment_id, const std::string& config_text,
                   int chasers, RecordPolicy policy)
    : path_(path), policy_(policy) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + suffix, ec);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": cannot create the recording: " + msg);
  }
  sqlite3_busy_timeout(db_, kBusyMs);  // a reader (pursuit replay, sqlite3) takes its lock for a moment
  // WAL: a round's transaction is durable once committed, and an unfinished one rolls back.
  exec("PRAGMA page_size=16384");  // fewer, fuller pages for append-only rows
  exec("PRAGMA cache_size=-16384");
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=OFF");
  exec(kSchema);
  exec("BEGIN");
  sqlite3_stmt* meta = nullptr;
  sqlite3_prepare_v2(db_, "INSERT INTO meta(key, value) VALUES(?, ?)", -1, &meta, nullptr);
  const std::pair<const char*, std::string> rows[] = {
      {"format", kFormat},           {"version", std::to_string(kVersion)},
      {"experiment_id", hex64(experiment_id)}, {"config", config_text},
      {"record", policy.text()},     {"chasers", std::to_string(chasers)}};
  for (const auto& [key, value] : rows) {
    sqlite3_bind_text(meta, 1, key, -1, SQLITE_STATIC);
    sqlite3_bind_text(meta, 2, value.c_str(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(meta) != SQLITE_DONE) {
      sqlite3_finalize(meta);
      fail("writing its header");
    }
    sqlite3_reset(meta);
  }
  sqlite3_finalize(meta);
  exec("INSERT INTO ids VALUES(-1, 0, 'escapee')");
  for (int i = 1; i <= chasers; ++i) {
    const std::string n = std::to_string(i);
    exec(("INSERT INTO ids VALUES(" + n + ", " + n + ", 'chaser')").c_str());
  }
  exec("COMMIT");
  const auto prepare = [this](const char* sql, sqlite3_stmt** st) {
    if (sqlite3_prepare_v2(db_, sql, -1, st, nullptr) != SQLITE_OK) fail("preparing its statements");
  };
  prepare("INSERT INTO robots VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", &robot_);
  prepare("INSERT INTO rounds VALUES(?,?,?,?,?,?,?,?,?)", &round_);
  writer_ = std::thread([this] { writer_loop(); });
}

Recorder::~Recorder() {
  try {
    close();
  } catch (const std::exception&) {
    // close() is called explicitly where its error matters; a destructor must not throw.
  }
}

void Recorder::close() {
  if (writer_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    wake_.notify_all();
    writer_.join();
  }
  if (!db_) return;
  for (sqlite3_stmt* st : {robot_, round_}) sqlite3_finalize(st);
  robot_ = round_ = nullptr;
  // One self-contained file for the user: the log folded back, rollback journal from now on. A
  // reader that holds it open (pursuit replay, sqlite3 during the run) keeps the log in use: the
  // recording is whole all the same, in two files, which is said rather than failing the run.
  const int rc = sqlite3_exec(db_, "PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode=DELETE", nullptr,
                              nullptr, nullptr);
  const std::string msg = sqlite3_errmsg(db_);
  sqlite3_close(db_);
  db_ = nullptr;
  if (!error_.empty()) throw std::runtime_error(error_);
  if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
    spdlog::warn("{}: another program had the recording open at the end, so its last rounds are in {}-wal: keep "
                 "that file beside it (a later writer, such as sqlite3, folds it back)",
                 path_, path_);
  } else if (rc != SQLITE_OK) {
    throw std::runtime_error(path_ + ": closing the recording: " + msg);
  }
}

void Recorder::writer_loop() {
  for (;;) {
    Round r;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing, and everything is written
      r = std::move(queue_.front());
      queue_.pop_front();
      queued_bytes_ -= r.bytes();
    }
    room_.notify_all();
    bool failed = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      failed = !error_.empty();
    }
    if (failed) continue;  // drain: nothing more is written after an error
    try {
      write(r);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
    }
  }
}

void Recorder::rethrow() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error_.empty()) throw std::runtime_error(error_);
}

void Recorder::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error(path_ + ": " + msg);
  }
}

void Recorder::fail(const std::string& what) {
  const std::string msg = sqlite3_errmsg(db_);
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  throw std::runtime_error(path_ + ": " + what + ": " + msg);
}

bool Recorder::begin_round(const world::RoundRecord& record) {
  rethrow();
  current_.observations.clear();
  current_.actions.clear();
  return db_ != nullptr && policy_.wants(record);
}

void Recorder::on_observation(const bus::Observation& o) {
  Seen s;
  s.cycle = o.cycle;
  s.robot = o.robot_id;
  s.pose = o.pose;
  s.speed = o.speed;
  for (int k = 0; k < o.percept_count; ++k) {
    const bus::Percept& p = o.percepts[static_cast<std::size_t>(k)];
    if (p.fields & bus::kFarField) s.far |= bus::sight_bit(p.id);
    if (p.fields & bus::kNearField) s.near |= bus::sight_bit(p.id);
  }
  s.wall_contact = static_cast<uint8_t>(o.wall_contact);
  s.teammate_contact = static_cast<uint8_t>(o.teammate_contact);
  s.final = o.round_over;
  current_.observations.push_back(s);
}

void Recorder::on_action(const bus::Action& a) { current_.actions.push_back(a); }

void Recorder::end_round(const world::RoundRecord& r) {
  rethrow();
  if (!db_) return;
  current_.record = r;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    const std::size_t bytes = current_.bytes();
    room_.wait(lock, [&] { return queue_.empty() || queued_bytes_ + bytes <= kMaxQueuedBytes || !error_.empty(); });
    queued_bytes_ += bytes;
    queue_.push_back(std::move(current_));
  }
  wake_.notify_one();
  current_ = Round{};
  rounds_++;
}

void Recorder::write(const Round& round) {
  const world::RoundRecord& r = round.record;
  // Each action answers the observation of its (cycle, robot): one row holds both.
  std::unordered_map<uint64_t, const bus::Action*> action_of;
  action_of.reserve(round.actions.size());
  const auto key = [](uint32_t cycle, int32_t robot) {
    return (static_cast<uint64_t>(cycle) << 32) | static_cast<uint32_t>(robot);
  };
  for (const bus::Action& a : round.actions) action_of[key(a.cycle, a.robot_id)] = &a;
  exec("BEGIN");
  const auto done = [this](sqlite3_stmt* st, const char* what) {
    if (sqlite3_step(st) != SQLITE_DONE) fail(std::string("writing ") + what);
    sqlite3_reset(st);
  };
  sqlite3_stmt* st = robot_;
  for (const Seen& o : round.observations) {
    sqlite3_bind_int64(st, 1, r.round);
    sqlite3_bind_int64(st, 2, o.cycle);
    sqlite3_bind_int(st, 3, o.robot);
    sqlite3_bind_double(st, 4, o.pose.x);
    sqlite3_bind_double(st, 5, o.pose.y);
    sqlite3_bind_double(st, 6, o.pose.heading);
    sqlite3_bind_double(st, 7, o.speed);
    sqlite3_bind_int(st, 8, o.far);
    sqlite3_bind_int(st, 9, o.near);
    sqlite3_bind_int(st, 10, o.wall_contact);
    sqlite3_bind_int(st, 11, o.teammate_contact);
    sqlite3_bind_int(st, 12, o.final ? 1 : 0);
    const auto found = action_of.find(key(o.cycle, o.robot));
    if (found == action_of.end()) {
      for (int c = 13; c <= 23; ++c) sqlite3_bind_null(st, c);
    } else {
      const bus::Action& a = *found->second;
      const bus::Trace& t = a.trace;
      sqlite3_bind_int(st, 13, static_cast<int>(a.move));
      sqlite3_bind_double(st, 14, a.turn);
      sqlite3_bind_double(st, 15, t.reward);
      if (t.estimate_known) {
        sqlite3_bind_double(st, 16, t.estimate_x);
        sqlite3_bind_double(st, 17, t.estimate_y);
      } else {
        sqlite3_bind_null(st, 16);
        sqlite3_bind_null(st, 17);
      }
      if (t.mate != 0) {
        sqlite3_bind_int(st, 18, t.mate);
        sqlite3_bind_int(st, 19, t.mate_forecast ? 1 : 0);
        sqlite3_bind_double(st, 20, t.mate_x);
        sqlite3_bind_double(st, 21, t.mate_y);
      } else {
        for (int c = 18; c <= 21; ++c) sqlite3_bind_null(st, c);
      }
      sqlite3_bind_int(st, 22, t.reports);
      sqlite3_bind_int(st, 23, t.reports_lost);
    }
    done(st, "a cycle");
  }
  sqlite3_bind_int64(round_, 1, r.round);
  sqlite3_bind_int64(round_, 2, r.training_round);
  sqlite3_bind_int(round_, 3, r.evaluation ? 1 : 0);
  sqlite3_bind_int64(round_, 4, r.eval_index);
  sqlite3_bind_int(round_, 5, r.captured ? 1 : 0);
  sqlite3_bind_int(round_, 6, r.captor);
  sqlite3_bind_int64(round_, 7, r.cycles);
  sqlite3_bind_int(round_, 8, r.stopped ? 1 : 0);
  const std::string hash = hex64(r.state_hash);
  sqlite3_bind_text(round_, 9, hash.c_str(), -1, SQLITE_TRANSIENT);
  done(round_, "the round");
  exec("COMMIT");
}

// ---------------------------------------------------------------------------------------------
// Recording

namespace {

// A prepared statement that is finalized however the scope is left.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql) : db_(db), path_(path) {
    const int rc = sqlite3_prepare_v2(db, sql, -1, &st_, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = sqlite3_errmsg(db);
      sqlite3_finalize(st_);
      // Busy or damaged is not "not ours": say which.
      if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) throw std::runtime_error(path + ": the recording is locked (" + msg + ")");
      if (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB) throw std::runtime_error(path + ": the recording is damaged (" + msg + ")");
      throw std::runtime_error(path + ": not a Pursuit recording (" + msg + ")");
    }
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return st_; }
  // The next row; false at the end. A damaged or locked file is an error, not an end: a round
  // whose rows stop in a damaged page would otherwise replay as a round of fewer (or no) frames.
  bool row() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(path_ + ": " + (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB ? "the recording is damaged"
                                             : rc == SQLITE_BUSY || rc == SQLITE_LOCKED ? "the recording is locked"
                                                                                          : "cannot read the recording") +
                             " (" + sqlite3_errmsg(db_) + ")");
  }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  sqlite3_stmt* st_ = nullptr;
};

std::string column_text(sqlite3_stmt* st, int i) {
  const unsigned char* t = sqlite3_column_text(st, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

Recording::Recording(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such recording");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": cannot open the recording: " + msg);
  }
  sqlite3_busy_timeout(db_, kBusyMs);  // a run still writing it holds its lock for a moment
  try {
    std::map<std::string, std::string> meta;
    {
      Statement st(db_, path_, "SELECT key, value FROM meta");
      while (st.row()) meta[column_text(st.get(), 0)] = column_text(st.get(), 1);
    }
    if (meta["format"] != kFormat) throw std::runtime_error(path + ": not a Pursuit recording");
    if (meta["version"] != std::to_string(kVersion)) {
      throw std::runtime_error(path + ": recording format version " + meta["version"] + ", this build reads " +
                               std::to_string(kVersion));
    }
    experiment_id_ = std::strtoull(meta["experiment_id"].c_str(), nullptr, 16);
    config_text_ = meta["config"];
    policy_ = meta["record"];
    Statement st(db_, path_,
                 "SELECT round, training_round, evaluation, captured, captor, cycles FROM rounds ORDER BY round");
    while (st.row()) {
      RecordedRoundInfo r;
      r.round = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 0));
      r.training_round = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 1));
      r.evaluation = sqlite3_column_int(st.get(), 2) != 0;
      r.captured = sqlite3_column_int(st.get(), 3) != 0;
      r.captor = sqlite3_column_int(st.get(), 4);
      r.cycles = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 5));
      rounds_.push_back(r);
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Recording::~Recording() { sqlite3_close(db_); }

RecordedRound Recording::load(uint32_t round) const {
  RecordedRound out;
  bool found = false;
  {
    Statement st(db_, path_,
                 "SELECT training_round, evaluation, eval_index, captured, captor, cycles FROM rounds WHERE round = ?");
    sqlite3_bind_int64(st.get(), 1, round);
    if (st.row()) {
      found = true;
      out.round = round;
      out.training_round = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 0));
      out.evaluation = sqlite3_column_int(st.get(), 1) != 0;
      out.eval_index = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 2));
      out.captured = sqlite3_column_int(st.get(), 3) != 0;
      out.captor = sqlite3_column_int(st.get(), 4);
      out.cycles = static_cast<uint32_t>(sqlite3_column_int64(st.get(), 5));
    }
  }
  if (!found) throw std::runtime_error(path_ + ": round " + std::to_string(round) + " is not recorded");
  // Frames in cycle order; robots escapee first, then chasers by id (the world's order).
  Statement st(db_, path_,
               "SELECT cycle, robot, x, y, heading, speed, far_sees, near_sees, move, reward, estimate_x, "
               "estimate_y, mate, mate_forecast, mate_x, mate_y, reports, reports_lost FROM robots "
               "WHERE round = ? ORDER BY cycle, robot = -1 DESC, robot");
  sqlite3_bind_int64(st.get(), 1, round);
  while (st.row()) {
    sqlite3_stmt* q = st.get();
    const auto cycle = static_cast<uint32_t>(sqlite3_column_int64(q, 0));
    if (out.frames.empty() || out.frames.back().cycle != cycle) out.frames.push_back(RecordedCycle{cycle, {}});
    RecordedRobot r;
    r.id = sqlite3_column_int(q, 1);
    r.pose = bus::Pose{sqlite3_column_double(q, 2), sqlite3_column_double(q, 3), sqlite3_column_double(q, 4)};
    r.speed = sqlite3_column_double(q, 5);
    r.far_sees = static_cast<uint16_t>(sqlite3_column_int(q, 6));
    r.near_sees = static_cast<uint16_t>(sqlite3_column_int(q, 7));
    r.acted = sqlite3_column_type(q, 8) != SQLITE_NULL;
    if (r.acted) {
      const int move = sqlite3_column_int(q, 8);
      r.move = move >= 0 && move < bus::kMoveCount ? static_cast<bus::Move>(move) : bus::Move::kStop;
      bus::Trace& t = r.trace;
      t.reward = sqlite3_column_double(q, 9);
      t.estimate_known = sqlite3_column_type(q, 10) != SQLITE_NULL;
      t.estimate_x = sqlite3_column_double(q, 10);
      t.estimate_y = sqlite3_column_double(q, 11);
      t.mate = sqlite3_column_type(q, 12) == SQLITE_NULL ? 0 : sqlite3_column_int(q, 12);
      t.mate_forecast = sqlite3_column_int(q, 13) != 0;
      t.mate_x = sqlite3_column_double(q, 14);
      t.mate_y = sqlite3_column_double(q, 15);
      t.reports = static_cast<uint16_t>(sqlite3_column_int(q, 16));
      t.reports_lost = static_cast<uint16_t>(sqlite3_column_int(q, 17));
    }
    out.frames.back().robots.push_back(r);
  }
  // A round is written whole, in one transaction: frames 0..cycles, each once. Fewer or others are
  // a damaged file that SQLite read without noticing, not a shorter round.
  bool whole = out.frames.size() == static_cast<std::size_t>(out.cycles) + 1;
  for (std::size_t k = 0; whole && k < out.frames.size(); ++k) whole = out.frames[k].cycle == k;
  if (!whole) {
    throw std::runtime_error(path_ + ": round " + std::to_string(round) + " has " + std::to_string(out.frames.size()) +
                             " frames where its " + std::to_string(out.cycles) + " cycles make " +
                             std::to_string(out.cycles + 1ull) + " (the recording is damaged)");
  }
  return out;
}

}  // namespace pursuit::tools
