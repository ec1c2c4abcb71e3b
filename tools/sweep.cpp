#include "tools/sweep.hpp"
#include "tools/json_text.hpp"

#include "tools/profiles.hpp"
#include "tools/rounds_csv.hpp"
#include "tools/text.hpp"

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

namespace pursuit::tools {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what) {
  throw SweepError(origin + ": " + key + ": " + what);
}

bool safe_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-' || c == '=' || c == '+';
}

// A condition name becomes a folder and a CSV field: keep it to safe characters.
// A condition's name is a folder of the sweep's and part of its runs' log names
// (logs/<name>-seed-<S>.log): at most this long, so both stay inside a file name's 255 bytes.
constexpr std::size_t kMaxConditionName = 200;

void check_condition_name(const std::string& name, const std::string& origin, const std::string& key) {
  if (name.empty()) fail(origin, key, "must not be empty");
  // The sweep folder's own files and folders.
  static const std::set<std::string> kReserved = {
      ".",          "..",           "logs",          "plots",         "exit",          "slurm",
      "runs.csv",   "aggregate.csv", "curves.csv",   "plan.tsv",      "sweep.toml",    "commands.txt",
      "capture_rate.png", "checkpoints.png", ".pursuit.lock", kSweepOriginFile};
  if (kReserved.count(name)) fail(origin, key, "\"" + name + "\" is reserved");
  if (name.size() > kMaxConditionName) {
    fail(origin, key, "is " + std::to_string(name.size()) + " characters long; at most " +
                          std::to_string(kMaxConditionName) + " (it names a folder and log files)");
  }
  for (char c : name) {
    if (!safe_name_char(c)) {
      fail(origin, key, "\"" + name + "\" may only hold letters, digits and . _ - = +");
    }
  }
}

// Keys the sweep sets for each run itself: an override of one would make every seed the same run,
// share one Q-table folder between runs, or wait for a person (and a `--set` wins over the flags).
// run.rounds and run.eval_rounds only when the sweep gives them.
void check_not_owned(std::string key, const SweepSpec& spec, const std::string& origin, const std::string& where) {
  while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
  while (!key.empty() && std::isspace(static_cast<unsigned char>(key.front()))) key.erase(0, 1);
  static const std::map<std::string, std::string> kOwned = {
      {"run.seed", "each run's seed comes from sweep.seeds"},
      {"run.mode", "the mode comes from sweep.mode"},
      {"run.qtable_dir", "each run keeps its Q-tables in its own folder"},
      {"run.fresh", "every run of a sweep starts with new Q-tables"},
      {"run.start_paused", "nobody would start a sweep's paused runs"}};
  std::string why;
  if (const auto it = kOwned.find(key); it != kOwned.end()) why = it->second;
  if (key == "run.rounds" && spec.rounds) why = "sweep.rounds gives it";
  if (key == "run.eval_rounds" && spec.eval_rounds) why = "sweep.eval_rounds gives it";
  if (!why.empty()) fail(origin, where, key + " is set by the sweep for each run (" + why + ")");
}

// An override must look like section.key=value; the experiment parser checks the rest.
std::string check_override(const toml::node& node, const SweepSpec& spec, const std::string& origin,
                           const std::string& key) {
  const auto* s = node.as_string();
  if (!s) fail(origin, key, "must be a string \"section.key=value\"");
  const std::string text = s->get();
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || text.substr(0, eq).find('.') == std::string::npos) {
    fail(origin, key, "\"" + text + "\" must be \"section.key=value\"");
  }
  check_not_owned(text.substr(0, eq), spec, origin, key);
  return text;
}

std::vector<std::string> read_overrides(const toml::node* node, const SweepSpec& spec, const std::string& origin,
                                        const std::string& key) {
  std::vector<std::string> out;
  if (!node) return out;
  const toml::array* arr = node->as_array();
  if (!arr) fail(origin, key, "must be an array of \"section.key=value\" strings");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    out.push_back(check_override(*arr->get(i), spec, origin, key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

uint64_t read_count(const toml::node& node, const std::string& origin, const std::string& key, int64_t min) {
  const auto* v = node.as_integer();
  if (!v || v->get() < min) fail(origin, key, "must be an integer >= " + std::to_string(min));
  return static_cast<uint64_t>(v->get());
}

// The shortest decimal text that reads back as the same double, always with a '.' or exponent so
// TOML keeps it a float.
std::string float_text(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  const auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;  // shortest round-trip text
  *end = '\0';
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// One grid value: its `--set` text and its part of the condition name.
struct GridValue {
  std::string set_text;
  std::string name_text;
};

GridValue grid_value(const toml::node& node, const std::string& origin, const std::string& key) {
  if (const auto* b = node.as_boolean()) return {b->get() ? "true" : "false", b->get() ? "true" : "false"};
  if (const auto* i = node.as_integer()) return {std::to_string(i->get()), std::to_string(i->get())};
  if (const auto* f = node.as_floating_point()) return {float_text(f->get()), float_text(f->get())};
  if (const auto* s = node.as_string()) {
    std::string name = s->get();
    for (char& c : name) {
      if (!safe_name_char(c) || c == '=' || c == '+') c = '_';
    }
    if (name.empty()) name = "_";
    return {toml_string(s->get()), name};
  }
  fail(origin, key, "values must be booleans, numbers or strings");
}

std::string last_part(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::vector<SweepCondition> grid_conditions(const toml::table& grid, const SweepSpec& spec, const std::string& origin) {
  struct Axis {
    std::string key;
    std::string label;
    std::vector<GridValue> values;
  };
  std::vector<Axis> axes;
  std::map<std::string, int> label_uses;
  for (const auto& [k, v] : grid) {
    const std::string key(k.str());
    const std::string where = "grid.\"" + key + "\"";
    if (key.find('.') == std::string::npos) fail(origin, where, "must be a quoted \"section.key\"");
    check_not_owned(key, spec, origin, where);
    const toml::array* arr = v.as_array();
    if (!arr || arr->empty()) fail(origin, where, "must be a non-empty array of values");
    Axis axis{key, last_part(key), {}};
    std::set<std::string> seen;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      GridValue gv = grid_value(*arr->get(i), origin, where + "[" + std::to_string(i) + "]");
      if (!seen.insert(gv.set_text).second) fail(origin, where, "value " + gv.set_text + " appears twice");
      axis.values.push_back(gv);
    }
    label_uses[axis.label]++;
    axes.push_back(std::move(axis));
  }
  if (axes.empty()) fail(origin, "grid", "must list at least one key");
  // Two keys with the same last part (world.x, chaser.x) are named in full.
  for (Axis& a : axes) {
    if (label_uses[a.label] > 1) a.label = a.key;
  }
  // Checked before the product is built: ten keys of ten values are 10^10 conditions, which once
  // hung the parser until memory ran out (tests/fuzz/corpus/sweep/timeout-grid-product).
  uint64_t product = 1;
  for (const Axis& a : axes) {
    product *= a.values.size();
    if (product > kMaxSweepRuns) {
      fail(origin, "grid", "its value counts multiply to more than " + std::to_string(kMaxSweepRuns) +
                               " conditions (the most runs a sweep plans)");
    }
  }
  std::vector<SweepCondition> out{SweepCondition{}};
  for (const Axis& a : axes) {  // first key varies slowest
    std::vector<SweepCondition> next;
    for (const SweepCondition& c : out) {
      for (const GridValue& v : a.values) {
        SweepCondition n = c;
        n.name += (n.name.empty() ? "" : "+") + a.label + "=" + v.name_text;
        n.set.push_back(a.key + "=" + v.set_text);
        next.push_back(std::move(n));
      }
    }
    out = std::move(next);
  }
  return out;
}

std::string stem_of(const std::string& origin) {
  std::string s = fs::path(origin).stem().string();
  for (char& c : s) {
    if (!safe_name_char(c)) c = '_';
  }
  return s.empty() ? "sweep" : s;
}

}  // namespace

std::string format_number(double x) {
  if (std::isnan(x)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

namespace {

std::string format_rate_per_second(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

std::string read_text(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RateStat read_rate(const nlohmann::json& j) {
  RateStat r;
  if (!j.is_object()) return r;
  r.captures = j.value("captures", uint64_t{0});
  r.rounds = j.value("rounds", uint64_t{0});
  if (r.rounds == 0) return r;  // an empty block (no evaluation rounds) counts as absent
  r.rate = j.contains("rate") ? j.at("rate").get<double>()
                              : static_cast<double>(r.captures) / static_cast<double>(r.rounds);
  if (j.contains("ci") && j.at("ci").is_array() && j.at("ci").size() == 2) {
    r.lo = j.at("ci")[0].get<double>();
    r.hi = j.at("ci")[1].get<double>();
  } else {
    std::tie(r.lo, r.hi) = wilson_interval(r.captures, r.rounds);
  }
  r.present = true;
  return r;
}

}  // namespace

// ---------- sweep file ----------

SweepSpec parse_sweep(const std::string& text, const std::string& origin, const std::string& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw SweepError(origin + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " +
                     std::string(e.description()));
  }
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "sweep" && key != "condition" && key != "grid") {
      fail(origin, key, "unknown table (expected [sweep], [[condition]] or [grid])");
    }
  }
  const toml::table* sweep = root.get_as<toml::table>("sweep");
  if (!sweep) fail(origin, "sweep", "missing [sweep] table");
  static const std::set<std::string> kKeys{"name", "config", "mode", "seeds", "set", "rounds", "eval_rounds"};
  for (const auto& [k, v] : *sweep) {
    if (!kKeys.count(std::string(k.str()))) fail(origin, "sweep." + std::string(k.str()), "unknown key");
  }

  SweepSpec spec;
  spec.name = stem_of(origin);
  if (const toml::node* n = sweep->get("name")) {
    const auto* s = n->as_string();
    if (!s) fail(origin, "sweep.name", "must be a string");
    spec.name = s->get();
    check_condition_name(spec.name, origin, "sweep.name");
  }
  if (const toml::node* n = sweep->get("config")) {
    const auto* s = n->as_string();
    if (!s || s->get().empty()) fail(origin, "sweep.config", "must be a non-empty path string");
    if (is_profile(s->get())) {
      spec.config = s->get();  // a built-in profile (profile:paper, profile:literal)
    } else {
      fs::path p(s->get());
      if (p.is_relative()) p = fs::path(base_dir.empty() ? "." : base_dir) / p;
      spec.config = p.lexically_normal().string();
    }
  }
  if (const toml::node* n = sweep->get("mode")) {
    const auto* s = n->as_string();
    if (!s || (s->get() != "inprocess" && s->get() != "distributed")) {
      fail(origin, "sweep.mode", "must be \"inprocess\" or \"distributed\"");
    }
    spec.mode = s->get();
  }
  const toml::node* seeds = sweep->get("seeds");
  if (!seeds) fail(origin, "sweep.seeds", "missing (an array of integer seeds)");
  const toml::array* seed_arr = seeds->as_array();
  if (!seed_arr || seed_arr->empty()) fail(origin, "sweep.seeds", "must be a non-empty array of integers");
  std::set<uint64_t> seen_seeds;
  for (std::size_t i = 0; i < seed_arr->size(); ++i) {
    const std::string key = "sweep.seeds[" + std::to_string(i) + "]";
    const uint64_t s = read_count(*seed_arr->get(i), origin, key, 0);
    if (!seen_seeds.insert(s).second) fail(origin, key, "seed " + std::to_string(s) + " appears twice");
    spec.seeds.push_back(s);
  }
  if (const toml::node* n = sweep->get("rounds")) spec.rounds = read_count(*n, origin, "sweep.rounds", 1);
  if (const toml::node* n = sweep->get("eval_rounds")) {
    spec.eval_rounds = read_count(*n, origin, "sweep.eval_rounds", 0);
  }
  spec.set = read_overrides(sweep->get("set"), spec, origin, "sweep.set");

  const toml::node* conditions = root.get("condition");
  const toml::node* grid = root.get("grid");
  if (conditions && grid) fail(origin, "condition", "give [[condition]] tables or a [grid] table, not both");
  if (conditions) {
    const toml::array* arr = conditions->as_array();
    if (!arr || !arr->is_array_of_tables() || arr->empty()) {
      fail(origin, "condition", "must be [[condition]] tables");
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string where = "condition[" + std::to_string(i) + "]";
      const toml::table& t = *arr->get(i)->as_table();
      for (const auto& [k, v] : t) {
        const std::string key(k.str());
        if (key != "name" && key != "set") fail(origin, where + "." + key, "unknown key (expected name, set)");
      }
      SweepCondition c;
      const auto* name = t.get_as<std::string>("name");
      if (!name) fail(origin, where + ".name", "missing (a string)");
      c.name = name->get();
      check_condition_name(c.name, origin, where + ".name");
      c.set = read_overrides(t.get("set"), spec, origin, where + ".set");
      spec.conditions.push_back(std::move(c));
    }
  } else if (grid) {
    const toml::table* t = grid->as_table();
    if (!t) fail(origin, "grid", "must be a table of \"section.key\" = [values]");
    spec.conditions = grid_conditions(*t, spec, origin);
  } else {
    spec.conditions.push_back(SweepCondition{"default", {}});
  }
  if (spec.conditions.size() * spec.seeds.size() > kMaxSweepRuns) {
    fail(origin, "sweep.seeds", std::to_string(spec.conditions.size()) + " conditions x " +
                                    std::to_string(spec.seeds.size()) + " seeds make more than " +
                                    std::to_string(kMaxSweepRuns) + " runs");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < spec.conditions.size(); ++i) {
    // A grid's names are made from its values: checked like a written one.
    check_condition_name(spec.conditions[i].name, origin, "condition[" + std::to_string(i) + "].name");
    if (!names.insert(spec.conditions[i].name).second) {
      fail(origin, "condition[" + std::to_string(i) + "].name",
           "\"" + spec.conditions[i].name + "\" appears twice");
    }
  }
  return spec;
}

std::string sweep_base_dir(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  // The copy a sweep folder keeps: its relative paths are the original's, from the original's folder.
  if (fs::path(path).filename() == "sweep.toml") {
    bool ok = false;
    std::string origin = read_text((dir / kSweepOriginFile).string(), &ok);
    while (!origin.empty() && (origin.back() == '\n' || origin.back() == '\r')) origin.pop_back();
    if (ok && !origin.empty() && fs::path(origin).is_absolute()) return origin;
  }
  return dir.empty() ? "." : dir.string();
}

SweepSpec load_sweep(const std::string& path) {
  bool ok = false;
  const std::string text = read_text(path, &ok);
  if (!ok) throw SweepError(path + ": cannot read the sweep file");
  SweepSpec spec = parse_sweep(text, path, sweep_base_dir(path));
  // Without sweep.config a sweep runs what `pursuit run` runs without --config.
  if (spec.config.empty()) spec.config = kDefaultProfile;
  if (is_profile(spec.config)) return spec;
  spec.config = fs::absolute(spec.config).lexically_normal().string();
  if (!fs::is_regular_file(spec.config)) {
    throw SweepError(path + ": sweep.config: " + spec.config + " is not a file");
  }
  return spec;
}

std::string run_fingerprint(const SweepRun& r, const SweepSpec& spec) {
  std::vector<std::string> argv(r.argv.begin() + (r.argv.empty() ? 0 : 1), r.argv.end());
  // The run's own folder is named by place, not path: a sweep folder copied or moved elsewhere asks
  // for the same runs (its --out and --qtable-dir are the copy's).
  for (std::string& a : argv) {
    if (a == r.dir || (a.size() > r.dir.size() && a.compare(0, r.dir.size(), r.dir) == 0 && a[r.dir.size()] == '/')) {
      a = "<run folder>" + a.substr(r.dir.size());
    }
  }
  std::string text = shell_line(argv) + "\n";
  if (!spec.config.empty() && !is_profile(spec.config)) {
    bool ok = false;
    const std::string config = read_text(spec.config, &ok);
    text += "--- " + spec.config + (ok ? "\n" + config : " (unreadable)\n");
  }
  return text;
}

std::string write_run_fingerprint(const SweepRun& r, const std::string& fingerprint) {
  std::error_code ec;
  fs::create_directories(r.dir, ec);
  const fs::path path = fs::path(r.dir) / "sweep-run.txt";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << fingerprint;
  return out.flush() ? "" : path.string() + ": cannot write";
}

bool run_matches(const SweepRun& r, const std::string& fingerprint) {
  bool ok = false;
  const std::string text = read_text((fs::path(r.dir) / "sweep-run.txt").string(), &ok);
  return ok && text == fingerprint;
}

OnResume on_resume(const std::string& out_dir, std::size_t task, const SweepRun& r, const SweepSpec& spec) {
  if (run_exit_code(out_dir, task, r.dir) != 0 || !run_finished(r.dir)) return OnResume::kRun;
  return run_matches(r, run_fingerprint(r, spec)) ? OnResume::kKeep : OnResume::kChanged;
}

std::vector<SweepRun> plan_runs(const SweepSpec& spec, const std::string& out_dir, const std::string& pursuit_exe) {
  std::vector<SweepRun> runs;
  for (const SweepCondition& c : spec.conditions) {
    for (uint64_t seed : spec.seeds) {
      SweepRun r;
      r.condition = c.name;
      r.seed = seed;
      r.dir = (fs::path(out_dir) / c.name / ("seed-" + std::to_string(seed))).string();
      r.log = (fs::path(out_dir) / "logs" / (c.name + "-seed-" + std::to_string(seed) + ".log")).string();
      r.overrides = spec.set;
      r.overrides.insert(r.overrides.end(), c.set.begin(), c.set.end());
      r.argv = {pursuit_exe, "run", "--mode", spec.mode};
      if (!spec.config.empty()) {
        r.argv.push_back("--config");
        r.argv.push_back(spec.config);
      }
      for (const std::string& s : r.overrides) {
        r.argv.push_back("--set");
        r.argv.push_back(s);
      }
      if (spec.rounds) {
        r.argv.push_back("--rounds");
        r.argv.push_back(std::to_string(*spec.rounds));
      }
      if (spec.eval_rounds) {
        r.argv.push_back("--eval-rounds");
        r.argv.push_back(std::to_string(*spec.eval_rounds));
      }
      const std::vector<std::string> tail{"--seed", std::to_string(seed), "--out", r.dir,
                                          "--qtable-dir", (fs::path(r.dir) / "qtables").string(),
                                          "--fresh", "--no-progress", "--no-plot", "--record", "none"};
      r.argv.insert(r.argv.end(), tail.begin(), tail.end());
      runs.push_back(std::move(r));
    }
  }
  return runs;
}

void write_plan_tsv(const std::string& path, const std::vector<SweepRun>& plan,
                    const std::vector<uint64_t>& expected_rounds) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw SweepError(path + ": cannot write");
  out << "task\tcondition\tseed\trounds\tdir\tlog\n";
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const uint64_t rounds = i < expected_rounds.size() ? expected_rounds[i] : 0;
    out << i + 1 << '\t' << plan[i].condition << '\t' << plan[i].seed << '\t' << rounds << '\t' << plan[i].dir
        << '\t' << plan[i].log << '\n';
  }
  if (!out.flush()) throw SweepError(path + ": cannot write");
}

std::vector<PlannedTask> read_plan_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SweepError(path + ": cannot read (not a sweep folder? pursuit sweep writes plan.tsv)");
  std::string line;
  if (!std::getline(in, line) || line.rfind("task\tcondition\tseed", 0) != 0) {
    throw SweepError(path + ":1: not a plan.tsv header");
  }
  std::vector<PlannedTask> out;
  uint64_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> f = split_fields(line, '\t');
    const std::string where = path + ":" + std::to_string(line_no);
    if (f.size() != 6) throw SweepError(where + ": expected 6 tab-separated fields");
    PlannedTask t;
    try {
      std::size_t used = 0;
      t.task = std::stoull(f[0], &used);
      if (used != f[0].size() || t.task != out.size() + 1) throw std::invalid_argument("task");
      t.seed = std::stoull(f[2], &used);
      if (used != f[2].size()) throw std::invalid_argument("seed");
      t.rounds = std::stoull(f[3], &used);
      if (used != f[3].size()) throw std::invalid_argument("rounds");
    } catch (const std::exception&) {
      throw SweepError(where + ": task, seed and rounds must be integers (tasks numbered 1, 2, ... in order)");
    }
    t.condition = f[1];
    t.dir = f[4];
    t.log = f[5];
    out.push_back(std::move(t));
  }
  if (out.empty()) throw SweepError(path + ": no tasks");
  return out;
}

bool run_finished(const std::string& dir) {
  bool ok = false;
  const std::string text = read_text((fs::path(dir) / "summary.json").string(), &ok);
  if (!ok) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    return j.is_object() && !j.value("stopped", false);
  } catch (const std::exception&) {
    return false;
  }
}

namespace {

// The exit file of `task` as written by the array script (`echo "$rc"`): nullopt when missing,
// -2 when it does not hold one code 0..255 and a newline (or nothing else but white space).
std::optional<int> read_exit_file(const std::string& out_dir, std::size_t task, std::string* text_out = nullptr) {
  const fs::path path = fs::path(out_dir) / "exit" / std::to_string(task);
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  bool ok = false;
  std::string text = read_text(path.string(), &ok);
  if (!ok) text.clear();
  if (text_out) *text_out = text;
  std::size_t end = text.size();
  while (end > 0 && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  if (!ok || end == 0 || end > 3) return -2;
  int code = 0;
  for (std::size_t i = 0; i < end; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return -2;
    code = code * 10 + (text[i] - '0');
  }
  return code <= 255 ? code : -2;
}

}  // namespace

std::string exit_file_problem(const std::string& out_dir, std::size_t task) {
  std::string text;
  const std::optional<int> code = read_exit_file(out_dir, task, &text);
  if (!code || *code != -2) return "";
  if (text.size() > 40) text = text.substr(0, 40) + "...";
  const std::string quoted = json_text(nlohmann::json(text));
  return (fs::path(out_dir) / "exit" / std::to_string(task)).string() + " holds " + quoted + ", not an exit code";
}

int run_exit_code(const std::string& out_dir, std::size_t task, const std::string& dir) {
  const std::optional<int> in = read_exit_file(out_dir, task);
  bool said_zero = false;
  if (in) {
    const int code = *in;
    if (code == -2) return 1;    // an exit file that does not hold a code: the task wrote it and then died
    if (code == 130) return -1;  // stopped by a signal (scancel, a time limit): not finished
    if (code != 0) return code;
    said_zero = true;
  }
  // Exit 0, or no exit file (a local run): done if its results are whole. A run stopped by a
  // signal exits 0 in older builds and writes a summary marked stopped: not finished either. One
  // that said 0 beside a summary.json that does not parse counts as done, so that reading it
  // names the bad file (--resume runs it again: it is not run_finished).
  if (run_finished(dir)) return 0;
  std::error_code ec;
  const fs::path summary = fs::path(dir) / "summary.json";
  if (said_zero && fs::is_regular_file(summary, ec)) {
    bool ok = false;
    const std::string text = read_text(summary.string(), &ok);
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return 0;
  }
  return -1;
}

bool rebase_plan(std::vector<PlannedTask>* tasks, const std::string& out_dir) {
  std::error_code ec;
  const fs::path here = fs::weakly_canonical(fs::absolute(out_dir, ec), ec);
  bool moved = false;
  for (PlannedTask& t : *tasks) {
    const fs::path dir = here / t.condition / ("seed-" + std::to_string(t.seed));
    if (fs::weakly_canonical(t.dir, ec) == dir) continue;
    t.dir = dir.string();
    t.log = (here / "logs" / (t.condition + "-seed-" + std::to_string(t.seed) + ".log")).string();
    moved = true;
  }
  return moved;
}

int task_exit_code(const std::string& out_dir, const PlannedTask& t) { return run_exit_code(out_dir, t.task, t.dir); }

std::optional<int64_t> toml_integer_at(const std::string& toml_text, const std::string& dotted_key) {
  try {
    const toml::table root = toml::parse(toml_text);
    if (const auto v = root.at_path(dotted_key).value<int64_t>()) return *v;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

std::string shell_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && std::all_of(a.begin(), a.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || std::string("_./=+:,@%-").find(c) != std::string::npos;
    });
    if (plain) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) {
      if (c == '\'') out += "'\\''";
      else out += c;
    }
    out += '\'';
  }
  return out;
}

// ---------- run folders ----------

std::vector<uint8_t> parse_train_captures(const std::string& csv_text, const std::string& origin) {
  std::vector<uint8_t> out;
  try {
    read_rounds_csv(csv_text, origin, {"phase", "captured"}, [&](const RoundsCsvRow& r) {
      if (r.training()) out.push_back(r.flag("captured") ? 1 : 0);
    });
  } catch (const RoundsCsvError& e) {
    throw SweepError(e.what());
  }
  return out;
}

RunOutcome read_run(const std::string& dir, const std::string& condition, uint64_t seed, int exit_code) {
  RunOutcome r;
  r.condition = condition;
  r.seed = seed;
  r.exit_code = exit_code;
  r.dir = dir;
  const std::string summary_path = (fs::path(dir) / "summary.json").string();
  std::optional<uint64_t> summary_rounds, summary_captures;  // training rounds and captures it counts
  bool ok = false;
  const std::string summary_text = read_text(summary_path, &ok);
  if (!ok) {
    r.error = summary_path + ": missing";
  } else {
    try {
      const nlohmann::json j = nlohmann::json::parse(summary_text);
      if (!j.is_object()) throw std::runtime_error("not a JSON object");
      // A run stopped part-way is not one of the runs asked for, whatever its exit code said.
      if (j.value("stopped", false)) r.error = summary_path + ": the run was stopped before its end";
      r.cycles_per_second = j.value("cycles_per_second", 0.0);
      if (j.contains("rounds") && j.at("rounds").is_number_unsigned()) summary_rounds = j.at("rounds").get<uint64_t>();
      if (j.contains("captures") && j.at("captures").is_number_unsigned()) {
        summary_captures = j.at("captures").get<uint64_t>();
      }
      if (j.contains("checkpoints") && !j.at("checkpoints").is_array()) {
        throw std::runtime_error("checkpoints is not an array");
      }
      if (j.contains("checkpoints")) {
        for (const nlohmann::json& c : j.at("checkpoints")) {
          Checkpoint cp;
          cp.rounds = c.at("rounds").get<uint64_t>();
          if (c.contains("train")) cp.train = read_rate(c.at("train"));
          if (c.contains("eval")) cp.eval = read_rate(c.at("eval"));
          r.checkpoints.push_back(cp);
        }
      }
      std::sort(r.checkpoints.begin(), r.checkpoints.end(),
                [](const Checkpoint& a, const Checkpoint& b) { return a.rounds < b.rounds; });
    } catch (const std::exception& e) {
      r.error = summary_path + ": " + e.what();
      r.checkpoints.clear();
    }
  }
  const std::string rounds_path = (fs::path(dir) / "rounds.csv").string();
  const std::string rounds_text = read_text(rounds_path, &ok);
  if (!ok) {
    if (r.error.empty()) r.error = rounds_path + ": missing";
  } else {
    try {
      r.train_captured = parse_train_captures(rounds_text, rounds_path);
    } catch (const SweepError& e) {
      if (r.error.empty()) r.error = e.what();
    }
    // A finished run's rounds.csv holds every training round its summary counts: one cut short (a
    // full disk, a copy that stopped) would draw a shorter capture curve as if it were whole.
    if (r.error.empty() && summary_rounds) {
      const std::size_t captures = std::count(r.train_captured.begin(), r.train_captured.end(), uint8_t{1});
      if (r.train_captured.size() != *summary_rounds || (summary_captures && captures != *summary_captures)) {
        r.error = rounds_path + ": " + std::to_string(r.train_captured.size()) + " training rounds with " +
                  std::to_string(captures) + " captures, but summary.json counts " + std::to_string(*summary_rounds) +
                  (summary_captures ? " with " + std::to_string(*summary_captures) : std::string()) +
                  " (cut short or not this run's?)";
        r.checkpoints.clear();
        r.train_captured.clear();
      }
    }
  }
  return r;
}

std::vector<AggregateRow> aggregate_checkpoints(const std::vector<RunOutcome>& runs) {
  std::vector<std::string> order;
  std::map<std::string, std::map<uint64_t, std::vector<const Checkpoint*>>> by;
  for (const RunOutcome& r : runs) {
    if (std::find(order.begin(), order.end(), r.condition) == order.end()) order.push_back(r.condition);
    if (r.exit_code != 0 || !r.error.empty()) continue;  // a failed run counts in runs.csv only
    for (const Checkpoint& c : r.checkpoints) by[r.condition][c.rounds].push_back(&c);
  }
  std::vector<AggregateRow> out;
  for (const std::string& cond : order) {
    for (const auto& [rounds, cps] : by[cond]) {
      AggregateRow row;
      row.condition = cond;
      row.checkpoint = rounds;
      row.seeds = cps.size();
      std::vector<double> eval, train;
      for (const Checkpoint* c : cps) {
        if (c->eval.present) {
          eval.push_back(c->eval.rate);
          row.eval_captures += c->eval.captures;
          row.eval_rounds += c->eval.rounds;
        }
        if (c->train.present) train.push_back(c->train.rate);
      }
      row.eval = t_interval(eval);
      row.train = t_interval(train);
      if (row.eval_rounds > 0) {
        std::tie(row.pooled_lo, row.pooled_hi) = wilson_interval(row.eval_captures, row.eval_rounds);
      } else {
        row.pooled_lo = row.pooled_hi = kNaN;
      }
      out.push_back(row);
    }
  }
  return out;
}

uint32_t default_curve_step(uint64_t max_rounds) {
  return static_cast<uint32_t>(std::max<uint64_t>(1, (max_rounds + 499) / 500));
}

std::vector<CurvePoint> capture_curves(const std::vector<RunOutcome>& runs, uint32_t window, uint32_t step) {
  if (window == 0) window = 1;
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::vector<uint32_t>>> prefix;  // per condition, per run
  uint64_t max_rounds = 0;
  for (const RunOutcome& r : runs) {
    if (std::find(order.begin(), order.end(), r.condition) == order.end()) order.push_back(r.condition);
    if (r.exit_code != 0 || !r.error.empty()) continue;
    std::vector<uint32_t> p(r.train_captured.size() + 1, 0);
    for (std::size_t i = 0; i < r.train_captured.size(); ++i) p[i + 1] = p[i] + r.train_captured[i];
    max_rounds = std::max<uint64_t>(max_rounds, r.train_captured.size());
    prefix[r.condition].push_back(std::move(p));
  }
  if (step == 0) step = default_curve_step(max_rounds);
  std::vector<CurvePoint> out;
  for (const std::string& cond : order) {
    uint64_t last = 0;
    for (const auto& p : prefix[cond]) last = std::max<uint64_t>(last, p.size() - 1);
    std::vector<uint64_t> at;
    for (uint64_t r = step; r <= last; r += step) at.push_back(r);
    if (last > 0 && (at.empty() || at.back() != last)) at.push_back(last);
    for (uint64_t round : at) {
      std::vector<double> rates;
      for (const auto& p : prefix[cond]) {
        if (p.size() - 1 < round) continue;
        const uint64_t w = std::min<uint64_t>(window, round);
        rates.push_back(static_cast<double>(p[round] - p[round - w]) / static_cast<double>(w));
      }
      out.push_back(CurvePoint{cond, round, t_interval(rates)});
    }
  }
  return out;
}

namespace {

std::ofstream open_out(const std::string& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw SweepError(path + ": cannot write");
  return out;
}

void write_rate(std::ostream& out, const RateStat& r) {
  if (!r.present) {
    out << ",,,";
    return;
  }
  out << ',' << format_number(r.rate) << ',' << format_number(r.lo) << ',' << format_number(r.hi);
}

void write_interval(std::ostream& out, const Interval& i) {
  out << ',' << format_number(i.mean) << ',' << format_number(i.lo) << ',' << format_number(i.hi);
}

}  // namespace

void write_runs_csv(const std::string& path, const std::vector<RunOutcome>& runs) {
  std::ofstream out = open_out(path);
  out << "condition,seed,checkpoint,train_rate,train_lo,train_hi,eval_rate,eval_lo,eval_hi,"
         "cycles_per_second,exit_code\n";
  for (const RunOutcome& r : runs) {
    if (r.checkpoints.empty()) {
      out << r.condition << ',' << r.seed << ",,,,,,,," << format_rate_per_second(r.cycles_per_second) << ','
          << r.exit_code << '\n';
      continue;
    }
    for (const Checkpoint& c : r.checkpoints) {
      out << r.condition << ',' << r.seed << ',' << c.rounds;
      write_rate(out, c.train);
      write_rate(out, c.eval);
      out << ',' << format_rate_per_second(r.cycles_per_second) << ',' << r.exit_code << '\n';
    }
  }
}

void write_aggregate_csv(const std::string& path, const std::vector<AggregateRow>& rows) {
  std::ofstream out = open_out(path);
  out << "condition,checkpoint,seeds,eval_mean,eval_lo,eval_hi,train_mean,train_lo,train_hi,"
         "eval_captures,eval_rounds,eval_pooled_lo,eval_pooled_hi\n";
  for (const AggregateRow& r : rows) {
    out << r.condition << ',' << r.checkpoint << ',' << r.seeds;
    write_interval(out, r.eval);
    write_interval(out, r.train);
    out << ',' << r.eval_captures << ',' << r.eval_rounds << ',' << format_number(r.pooled_lo) << ','
        << format_number(r.pooled_hi) << '\n';
  }
}

void write_curves_csv(const std::string& path, const std::vector<CurvePoint>& points) {
  std::ofstream out = open_out(path);
  out << "condition,round,seeds,rate_mean,rate_lo,rate_hi\n";
  for (const CurvePoint& p : points) {
    out << p.condition << ',' << p.round << ',' << p.rate.n;
    write_interval(out, p.rate);
    out << '\n';
  }
}

}  // namespace pursuit::tools
