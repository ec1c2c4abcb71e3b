#include "tools/config.hpp"
#include "tools/profiles.hpp"
#include "tools/suggest.hpp"
#include "tools/text.hpp"

#include <sys/stat.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "bus/messages.hpp"

namespace pursuit::tools {
namespace {

// ---------- value formatting ----------

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // The shortest text that reads back to the same double ("600", "0.1", "0.7853981633974483"),
  // so canonical configs stay readable and exact.
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <class T>
std::string format_value(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, double>) {
    return format_double(v);
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return quote(v);
  } else {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += (i ? ", " : "") + std::string("{x = ") + format_double(v[i].x) + ", y = " +
             format_double(v[i].y) + ", width = " + format_double(v[i].width) +
             ", height = " + format_double(v[i].height) + "}";
    }
    return out + "]";
  }
}

template <class T>
std::string format_bound(T v) {
  if constexpr (std::is_same_v<T, double>) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  } else {
    return std::to_string(v);
  }
}

// ---------- reading ----------

// The overrides applied, by dotted key: a value from one of them is read for its key's type (a
// string key takes the text as written), and an error about it names the override's origin.
using Overrides = std::map<std::string, Override>;

// Who put the key at dotted `path` there: the --set assignment that did, else `origin` (the file).
std::string origin_of(const Overrides* overrides, const std::string& path, const std::string& origin) {
  if (overrides) {
    const auto it = overrides->find(path);
    if (it != overrides->end()) return it->second.origin;
  }
  return origin;
}

// Who made the table at dotted `prefix`: the first --set assignment of a key inside it when the
// file has no such table, else `origin`.
std::string origin_of_table(const Overrides* overrides, const std::string& prefix, const std::string& origin,
                            bool in_file) {
  if (in_file || !overrides) return origin;
  for (const auto& [path, o] : *overrides) {
    if (path.rfind(prefix + ".", 0) == 0) return o.origin;
  }
  return origin;
}

class Reader {
 public:
  // `path` is the section's dotted path as --set writes it (`name` unless that is quoted).
  Reader(const toml::table* section, std::string name, std::string origin,
         const Overrides* overrides = nullptr, std::string path = "")
      : section_(section), name_(std::move(name)), path_(path.empty() ? name_ : std::move(path)),
        origin_(std::move(origin)), overrides_(overrides) {}

  template <class T>
  void operator()(const char* key, T& value, const char* /*help*/) {
    read(key, value);
  }
  template <class T, class B>
  void operator()(const char* key, T& value, const char* /*help*/, B lo, B hi) {
    if (!read(key, value)) return;
    if constexpr (std::is_arithmetic_v<T>) {
      const T min = static_cast<T>(lo);
      const T max = static_cast<T>(hi);
      if (!(value >= min && value <= max)) {
        fail(std::string(key) + " = " + format_value(value) + " is out of range [" +
             format_bound(min) + ", " + format_bound(max) + "]");
      }
    }
  }
  const std::set<std::string>& seen() const { return seen_; }

 private:
  // Where the value being read came from: "--set KEY=VALUE", "file:line", or the origin.
  std::string where() const {
    if (overriding_) return overriding_->origin;
    if (line_ > 0) return origin_ + ":" + std::to_string(line_);
    return origin_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(where() + ": " + name_ + "." + what);
  }

  template <class T>
  bool read(const char* key, T& value) {
    seen_.insert(key);
    overriding_ = nullptr;
    line_ = 0;
    if (!section_) return false;
    const toml::node* node = section_->get(key);
    if (!node) return false;
    if (overrides_) {
      const auto it = overrides_->find(path_ + "." + key);
      if (it != overrides_->end()) overriding_ = &it->second;
    }
    if (!overriding_) line_ = static_cast<int>(node->source().begin.line);
    if constexpr (std::is_same_v<T, bool>) {
      const auto* b = node->as_boolean();
      if (!b) fail(std::string(key) + ": expected true or false");
      value = b->get();
    } else if constexpr (std::is_same_v<T, double>) {
      if (const auto* f = node->as_floating_point()) {
        value = f->get();
      } else if (const auto* i = node->as_integer()) {
        value = static_cast<double>(i->get());
      } else {
        fail(std::string(key) + ": expected a number");
      }
      if (!std::isfinite(value)) fail(std::string(key) + ": must be a finite number");
    } else if constexpr (std::is_integral_v<T>) {
      const auto* i = node->as_integer();
      if (!i) fail(std::string(key) + ": expected an integer");
      const int64_t raw = i->get();
      if (raw < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
          (raw > 0 && static_cast<uint64_t>(raw) > static_cast<uint64_t>(std::numeric_limits<T>::max()))) {
        fail(std::string(key) + " = " + std::to_string(raw) + " does not fit its type");
      }
      value = static_cast<T>(raw);
    } else if constexpr (std::is_same_v<T, std::string>) {
      const auto* s = node->as_string();
      if (s) {
        value = s->get();
      } else if (overriding_) {
        // `--set run.checkpoints=100` parses as an integer; a string key takes it as written.
        value = overriding_->assignment.substr(overriding_->assignment.find('=') + 1);
      } else {
        fail(std::string(key) + ": expected a string");
      }
    } else {
      const auto* arr = node->as_array();
      if (!arr) fail(std::string(key) + ": expected an array of {x, y, width, height}");
      value.clear();
      for (std::size_t n = 0; n < arr->size(); ++n) {
        const auto* t = arr->get(n)->as_table();
        if (!t) fail(std::string(key) + "[" + std::to_string(n) + "]: expected {x, y, width, height}");
        bus::Rect r;
        double* fields[] = {&r.x, &r.y, &r.width, &r.height};
        const char* names[] = {"x", "y", "width", "height"};
        for (int k = 0; k < 4; ++k) {
          const toml::node* f = t->get(names[k]);
          if (!f || !(f->is_floating_point() || f->is_integer())) {
            fail(std::string(key) + "[" + std::to_string(n) + "]." + names[k] + ": missing or not a number");
          }
          *fields[k] = f->is_integer() ? static_cast<double>(f->as_integer()->get()) : f->as_floating_point()->get();
        }
        for (const auto& [k, v] : *t) {
          const std::string kk(k.str());
          if (kk != "x" && kk != "y" && kk != "width" && kk != "height") {
            fail(std::string(key) + "[" + std::to_string(n) + "]: unknown field " + kk);
          }
        }
        value.push_back(r);
      }
    }
    return true;
  }

  const toml::table* section_;
  std::string name_;
  std::string path_;
  std::string origin_;
  const Overrides* overrides_ = nullptr;
  const Override* overriding_ = nullptr;  // the override the value being read came from
  int line_ = 0;                             // else its line in the file (0 if unknown)
  std::set<std::string> seen_;
};

// ---------- writing and describing ----------

class Writer {
 public:
  explicit Writer(std::ostringstream& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, T& value, const char* /*help*/) {
    out_ << key << " = " << format_value(value) << "\n";
  }
  template <class T, class B>
  void operator()(const char* key, T& value, const char* help, B, B) {
    (*this)(key, value, help);
  }

 private:
  std::ostringstream& out_;
};

class Describer {
 public:
  Describer(std::ostringstream& out, std::string section) : out_(out), section_(std::move(section)) {}
  template <class T>
  void operator()(const char* key, T& value, const char* help) {
    line(key, format_value(value), help, "");
  }
  template <class T, class B>
  void operator()(const char* key, T& value, const char* help, B lo, B hi) {
    line(key, format_value(value), help,
         "  [" + format_bound(static_cast<T>(lo)) + ", " + format_bound(static_cast<T>(hi)) + "]");
  }

 private:
  void line(const char* key, const std::string& value, const char* help, const std::string& range) {
    std::string lhs = section_ + "." + key + " = " + value;
    if (lhs.size() < 44) lhs.resize(44, ' ');
    out_ << "  " << lhs << " " << help << range << "\n";
  }
  std::ostringstream& out_;
  std::string section_;
};

// ---------- faults ----------

struct FaultKind {
  const char* name;
  bus::Topic topic;
  bus::FaultRule bus::FaultParams::*rule;
};
constexpr FaultKind kFaultKinds[] = {
    {"obs", bus::Topic::kObservation, &bus::FaultParams::observation},
    {"report", bus::Topic::kReport, &bus::FaultParams::report},
    {"action", bus::Topic::kAction, &bus::FaultParams::action},
    {"state", bus::Topic::kState, &bus::FaultParams::state},
};

// A fault rule as a params struct, so it reads, writes and describes like any section.
struct RuleParams {
  bus::FaultRule& r;
  template <class V>
  void visit(V& v) {
    v("loss", r.loss, "probability a sample is dropped", 0.0, 1.0);
    v("delay_cycles", r.delay_cycles, "a delayed sample arrives this many cycles late", 0u, 1000u);
    v("delay", r.delay, "probability a sample is delayed (when delay_cycles > 0)", 0.0, 1.0);
    v("duplicate", r.duplicate, "probability a sample is delivered twice", 0.0, 1.0);
  }
};

struct FaultSeed {
  uint64_t& seed;
  template <class V>
  void visit(V& v) {
    v("seed", seed, "fault seed: the same seed gives the same faults", uint64_t{0},
      static_cast<uint64_t>(std::numeric_limits<int64_t>::max()));
  }
};

// "report:1->2" <-> (topic, sender, receiver)
std::string link_key(const bus::LinkFault& l) {
  const char* name = "?";
  for (const FaultKind& k : kFaultKinds) {
    if (k.topic == l.topic) name = k.name;
  }
  return std::string(name) + ":" + std::to_string(l.sender) + "->" + std::to_string(l.receiver);
}

bool parse_link_key(const std::string& key, bus::LinkFault* out) {
  const auto colon = key.find(':');
  const auto arrow = key.find("->");
  if (colon == std::string::npos || arrow == std::string::npos || arrow < colon) return false;
  const std::string kind = key.substr(0, colon);
  bool found = false;
  for (const FaultKind& k : kFaultKinds) {
    if (kind == k.name) {
      out->topic = k.topic;
      found = true;
    }
  }
  if (!found) return false;
  try {
    std::size_t used = 0;
    const std::string from = key.substr(colon + 1, arrow - colon - 1);
    const std::string to = key.substr(arrow + 2);
    out->sender = std::stoi(from, &used);
    if (used != from.size()) return false;
    out->receiver = std::stoi(to, &used);
    if (used != to.size()) return false;
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

// ---------- sections ----------

template <class P>
void read_section(const toml::table& root, const char* name, P& params, const std::string& origin,
                  std::set<std::string>* seen, const Overrides& overrides) {
  const toml::node* node = root.get(name);
  const toml::table* section = node ? node->as_table() : nullptr;
  if (node && !section) throw ConfigError(origin + ": [" + name + "] must be a table");
  Reader reader(section, name, origin, &overrides);
  params.visit(reader);
  seen->insert(reader.seen().begin(), reader.seen().end());
}

// An unknown key is named with where it came from: the file, or the --set that added it (`path`
// is the section as --set writes it, `name` as errors print it).
void check_unknown(const toml::table* section, const std::string& name, const std::set<std::string>& seen,
                   const std::string& origin, const Overrides& overrides, const std::set<std::string>& subtables = {},
                   const std::string& path = "") {
  if (!section) return;
  for (const auto& [k, v] : *section) {
    const std::string key(k.str());
    if (!seen.count(key) && !subtables.count(key)) {
      std::vector<std::string> known(seen.begin(), seen.end());
      for (std::string& k : known) k = name + "." + k;
      const std::string where = origin_of(&overrides, (path.empty() ? name : path) + "." + key, origin);
      throw ConfigError(where + ": unknown key " + name + "." + key + did_you_mean(name + "." + key, known));
    }
  }
}

// `file_links` is the file's own [faults.links] (before --set), to tell which links came from --set;
// `link_origins` gets, per link read, the file or the --set that wrote it.
void read_faults(const toml::table& root, bus::FaultParams& faults, const std::string& origin,
                 const Overrides& overrides, const toml::table* file_links, std::vector<std::string>* link_origins) {
  const toml::node* node = root.get("faults");
  if (!node) return;
  const toml::table* section = node->as_table();
  if (!section) throw ConfigError(origin + ": [faults] must be a table");
  std::set<std::string> seen;
  FaultSeed seed{faults.seed};
  Reader seed_reader(section, "faults", origin, &overrides);
  seed.visit(seed_reader);
  seen = seed_reader.seen();
  std::set<std::string> subtables{"links"};
  for (const FaultKind& k : kFaultKinds) {
    subtables.insert(k.name);
    const toml::node* sub = section->get(k.name);
    if (!sub) continue;
    if (!sub->as_table()) throw ConfigError(origin + ": faults." + k.name + " must be a table");
    RuleParams rule{faults.*(k.rule)};
    Reader r(sub->as_table(), std::string("faults.") + k.name, origin, &overrides);
    rule.visit(r);
    check_unknown(sub->as_table(), std::string("faults.") + k.name, r.seen(), origin, overrides);
  }
  if (const toml::node* links = section->get("links")) {
    if (!links->as_table()) throw ConfigError(origin + ": faults.links must be a table of \"kind:from->to\"");
    for (const auto& [k, v] : *links->as_table()) {
      const std::string key(k.str());
      bus::LinkFault link;
      const std::string path = "faults.links." + key;  // as --set writes it
      const std::string where = origin_of_table(&overrides, path, origin, file_links && file_links->get(key));
      if (!parse_link_key(key, &link)) {
        throw ConfigError(where + ": faults.links.\"" + key + "\": expected \"obs|report|action|state:FROM->TO\"");
      }
      if (!v.as_table()) throw ConfigError(where + ": faults.links.\"" + key + "\" must be a table");
      RuleParams rule{link.rule};
      Reader r(v.as_table(), "faults.links.\"" + key + "\"", origin, &overrides, path);
      rule.visit(r);
      check_unknown(v.as_table(), "faults.links.\"" + key + "\"", r.seen(), origin, overrides, {}, path);
      faults.links.push_back(link);
      if (link_origins) link_origins->push_back(where);
    }
  }
  check_unknown(section, "faults", seen, origin, overrides, subtables);
}

// Puts `value` (TOML syntax, or a bare string) at the dotted `path` of `root`.
// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

// A key under a value that is not a table is the fault of whoever wrote that value: `origin` (the
// file) or an earlier --set.
void apply_override(toml::table& root, const Override& override, Overrides* applied, const std::string& origin) {
  const std::string& assignment = override.assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(override.origin + ": expected KEY=VALUE");
  }
  std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  // Dots separate keys, except inside a link key ("faults.links.report:1->2.loss").
  std::vector<std::string> parts = split_fields(path, '.');
  for (const std::string& p : parts) {
    if (p.empty()) throw ConfigError(override.origin + ": empty key part");
  }
  if (parts.size() < 2) throw ConfigError(override.origin + ": KEY must be section.key");
  toml::table* cur = &root;
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix += (i ? "." : "") + parts[i];
    toml::node* next = cur->get(parts[i]);
    if (!next) {
      cur->insert_or_assign(parts[i], toml::table{});
      next = cur->get(parts[i]);
    }
    if (!next->as_table()) {
      throw ConfigError(origin_of(applied, prefix, origin) + ": " + prefix + " is not a table, so " + override.origin +
                        " cannot set a key in it");
    }
    cur = next->as_table();
  }
  applied->insert_or_assign(path, override);
  // A config is TOML, UTF-8 only: a value that is not (a Latin-1 path) could be neither written to
  // config.toml nor read back by a robot.
  if (!valid_utf8(text)) throw ConfigError(override.origin + ": not valid UTF-8 (a config is TOML text, UTF-8 only)");
  toml::table parsed;
  std::string why;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error& e) {
    why = std::string(e.description());
  }
  if (why.empty() && parsed.get("v")) {
    parsed.get("v")->visit([&](auto&& node) { cur->insert_or_assign(parts.back(), node); });
  } else if (!text.empty() && std::string("\"'[{").find(text[0]) != std::string::npos) {
    // Meant as a TOML string, array or table but malformed: taken as a bare word it would be a
    // string holding the quote ('"a' as a folder named with a quote).
    throw ConfigError(override.origin + ": " + text.substr(0, 80) + " is not a TOML value (" + why + ")");
  } else {
    cur->insert_or_assign(parts.back(), text);  // a bare word is a string: --set escapee.strategy=random
  }
}

template <class P>
void write_section(std::ostringstream& out, const char* name, P& params) {
  out << "[" << name << "]\n";
  Writer w(out);
  params.visit(w);
  out << "\n";
}

template <class P>
void describe_section(std::ostringstream& out, const char* name, P& params) {
  Describer d(out, name);
  params.visit(d);
}

// A check across keys names the file and every --set of a key the message names.
template <class P>
void check_params(const P& params, const std::string& origin, const Overrides& overrides) {
  const std::string err = params.check();
  if (err.empty()) return;
  std::string where = origin;
  const char* joint = " with ";
  for (const auto& [path, o] : overrides) {
    const auto at = err.find(path);
    const auto end = at + path.size();
    // The whole key: "world.near_range", not the start of "world.near_range_x".
    if (at == std::string::npos || (end < err.size() && (std::isalnum(static_cast<unsigned char>(err[end])) ||
                                                          err[end] == '_'))) {
      continue;
    }
    where += joint + o.origin;
    joint = ", ";
  }
  throw ConfigError(where + ": " + err);
}

}  // namespace

std::string LaunchParams::check() const {
  if (mode != "distributed" && mode != "inprocess") {
    return "run.mode = \"" + mode + "\": expected distributed or inprocess";
  }
  if (qtable_dir.empty()) return "run.qtable_dir must not be empty";
  return "";
}

uint64_t fnv1a64(const void* data, std::size_t size, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::vector<Override> as_sets(const std::vector<std::string>& sets) { return {sets.begin(), sets.end()}; }

ExperimentConfig parse_config(const std::string& text, const std::string& origin,
                              const std::vector<Override>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw ConfigError(origin + ":" + std::to_string(e.source().begin.line) + ": " +
                      std::string(e.description()));
  }
  // The file's own links, before --set adds to them: a link error names whichever wrote the link.
  std::optional<toml::table> file_links;
  if (const toml::table* links = root.at_path("faults.links").as_table()) file_links = *links;
  std::set<std::string> file_sections;
  for (const auto& [k, v] : root) file_sections.insert(std::string(k.str()));
  Overrides applied;
  for (const Override& o : overrides) apply_override(root, o, &applied, origin);

  static const std::set<std::string> kSections{"world", "chaser", "escapee", "bus", "faults", "run", "security"};
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (!kSections.count(key)) {
      throw ConfigError(origin_of_table(&applied, key, origin, file_sections.count(key) > 0) + ": unknown section [" +
                        key + "]" +
                        did_you_mean(key, std::vector<std::string>(kSections.begin(), kSections.end())));
    }
  }

  ExperimentConfig c;
  std::set<std::string> seen;
  read_section(root, "world", c.world, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("world"), "world", seen, origin, applied);
  seen.clear();
  read_section(root, "chaser", c.chaser, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("chaser"), "chaser", seen, origin, applied);
  seen.clear();
  read_section(root, "escapee", c.escapee, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("escapee"), "escapee", seen, origin, applied);
  seen.clear();
  read_section(root, "bus", c.bus, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("bus"), "bus", seen, origin, applied);
  seen.clear();
  read_section(root, "run", c.run, origin, &seen, applied);
  read_section(root, "run", c.launch, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("run"), "run", seen, origin, applied);
  std::vector<std::string> link_origins;
  read_faults(root, c.faults, origin, applied, file_links ? &*file_links : nullptr, &link_origins);
  seen.clear();
  read_section(root, "security", c.security, origin, &seen, applied);
  check_unknown(root.get_as<toml::table>("security"), "security", seen, origin, applied);

  check_params(c.world, origin, applied);
  check_params(c.chaser, origin, applied);
  check_params(c.escapee, origin, applied);
  check_params(c.bus, origin, applied);
  check_params(c.run, origin, applied);
  check_params(c.launch, origin, applied);
  check_params(c.security, origin, applied);
  // A link names robots of this experiment (escapee -1, world 0, chasers 1..n): one to a robot
  // that does not exist would inject nothing, silently.
  for (std::size_t n = 0; n < c.faults.links.size(); ++n) {
    const bus::LinkFault& link = c.faults.links[n];
    for (const int32_t id : {link.sender, link.receiver}) {
      if (id < bus::kEscapeeId || id > c.world.chasers) {
        throw ConfigError(link_origins[n] + ": faults.links: robot " + std::to_string(id) +
                          " is not in this experiment (escapee -1, world 0, chasers 1.." +
                          std::to_string(c.world.chasers) + ")");
      }
    }
  }
  c.run.faults = c.faults;
  c.run.escapee_strategy = c.escapee.strategy;  // one key, escapee.strategy, sets the initial strategy
  // Facts of the world some readings of the chaser need (not keys of [chaser]).
  c.chaser.own_speed = c.world.chaser_speed;
  c.chaser.max_cycles = c.world.max_cycles;
  c.chaser.arena_width = c.world.arena_width;
  c.chaser.arena_height = c.world.arena_height;
  c.escapee.arena_width = c.world.arena_width;
  c.escapee.arena_height = c.world.arena_height;
  if (c.chaser.exploration_schedule == "run") {
    c.chaser.temperature_rounds = c.run.rounds;
    c.chaser.epsilon_rounds = c.run.rounds;
  }
  check_config_size(c, origin);
  return c;
}

void check_config_size(const ExperimentConfig& config, const std::string& origin) {
  // Every robot receives the canonical text in one pursuit/experiment sample of bounded size.
  const std::size_t bytes = to_toml(config).size();
  if (bytes > bus::kMaxConfigText) {
    throw ConfigError(origin + ": the effective config is " + std::to_string(bytes) +
                      " bytes in canonical form, more than the limit of " +
                      std::to_string(bus::kMaxConfigText) + " bytes (fewer [faults.links] entries?)");
  }
}

ExperimentConfig load_config(const std::string& path, const std::vector<Override>& overrides) {
  if (path.empty()) return parse_config("", "defaults", overrides);
  if (is_profile(path)) {
    return parse_config(profile_text(path.substr(std::string(kProfilePrefix).size())), path, overrides);
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw ConfigError(path + ": not a regular file (--config needs a TOML file or profile:NAME)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path, overrides);
}

std::string to_toml(const ExperimentConfig& config) {
  ExperimentConfig c = config;  // visit() takes non-const references
  std::ostringstream out;
  out << "# Pursuit experiment (effective config: every key, canonical form)\n\n";
  write_section(out, "world", c.world);
  write_section(out, "chaser", c.chaser);
  write_section(out, "escapee", c.escapee);
  write_section(out, "bus", c.bus);
  out << "[run]\n";
  Writer w(out);
  c.run.visit(w);
  c.launch.visit(w);
  out << "\n[faults]\n";
  FaultSeed seed{c.faults.seed};
  seed.visit(w);
  out << "\n";
  for (const FaultKind& k : kFaultKinds) {
    out << "[faults." << k.name << "]\n";
    RuleParams rule{c.faults.*(k.rule)};
    rule.visit(w);
    out << "\n";
  }
  for (bus::LinkFault& link : c.faults.links) {
    out << "[faults.links.\"" << link_key(link) << "\"]\n";
    RuleParams rule{link.rule};
    rule.visit(w);
    out << "\n";
  }
  return out.str();
}

uint64_t experiment_id(const std::string& canonical_text) {
  const uint64_t h = fnv1a64(canonical_text.data(), canonical_text.size());
  return h == 0 ? 1 : h;  // 0 means "any experiment" on the control topic
}

std::string describe_keys() {
  ExperimentConfig c;
  std::ostringstream out;
  out << "# Defaults below are the literal reading (profile:literal, examples/base.toml); pursuit run\n"
         "# starts from profile:paper (examples/paper.toml), which sets chaser.hunting = intercept,\n"
         "# chaser.formation = own and escapee.wall_slide = false: `pursuit config` prints it all.\n";
  describe_section(out, "world", c.world);
  describe_section(out, "chaser", c.chaser);
  describe_section(out, "escapee", c.escapee);
  describe_section(out, "bus", c.bus);
  describe_section(out, "run", c.run);
  describe_section(out, "run", c.launch);
  FaultSeed seed{c.faults.seed};
  describe_section(out, "faults", seed);
  RuleParams rule{c.faults.report};
  describe_section(out, "faults.<obs|report|action|state>", rule);
  describe_section(out, "security", c.security);
  out << "  faults.links.\"<kind>:<from>-><to>\".<loss|delay_cycles|delay|duplicate>  per-link override\n";
  return out.str();
}

std::vector<Override> fault_flag_overrides(const std::vector<std::string>& loss,
                                           const std::vector<std::string>& delay,
                                           const std::vector<std::string>& dup) {
  std::vector<Override> out;
  auto convert = [&](const std::vector<std::string>& flags, const char* flag, const char* field) {
    for (const std::string& f : flags) {
      const auto eq = f.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == f.size()) {
        throw ConfigError(std::string("--") + flag + " " + f + ": expected KIND=VALUE or KIND:FROM-TO=VALUE");
      }
      std::string target = f.substr(0, eq);
      const std::string value = f.substr(eq + 1);
      std::string key;
      const auto colon = target.find(':');
      if (colon == std::string::npos) {
        key = "faults." + target;
      } else {
        // KIND:FROM-TO (a dash between two ids; ids may be negative: report:1-2, obs:0--1)
        const std::string ids = target.substr(colon + 1);
        const auto dash = ids.find('-', ids[0] == '-' ? 1 : 0);
        if (dash == std::string::npos) {
          throw ConfigError(std::string("--") + flag + " " + f + ": expected KIND:FROM-TO=VALUE");
        }
        key = "faults.links." + target.substr(0, colon) + ":" + ids.substr(0, dash) + "->" + ids.substr(dash + 1);
      }
      bool known = false;
      for (const FaultKind& k : kFaultKinds) known |= target.substr(0, colon) == k.name;
      if (!known) {
        throw ConfigError(std::string("--") + flag + " " + f + ": unknown kind (obs, report, action, state)");
      }
      out.emplace_back(key + "." + field + "=" + value, std::string("--") + flag + " " + f);
    }
  };
  convert(loss, "loss", "loss");
  convert(delay, "delay", "delay_cycles");
  convert(dup, "dup", "duplicate");
  return out;
}

}  // namespace pursuit::tools
