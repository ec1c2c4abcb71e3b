// pursuit ctl, human, view, config: the paper's control area (Run, Stop, Pause, Resume, Save, the
// escapee's algorithm, Sleep Time), its human control of the escapee, and its 2-D view, over DDS.

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bus/dds/dds_bus.hpp"
#include "bus/geometry.hpp"
#include "bus/sample_checks.hpp"
#include "tools/app.hpp"
#include "tools/commands.hpp"
#include "tools/dds_state_source.hpp"
#include "tools/launcher.hpp"
#include "tools/profiles.hpp"
#include "tools/web_view.hpp"

namespace pursuit::tools {
namespace {

constexpr int32_t kCtlId = bus::kFirstToolId;
constexpr int32_t kHumanId = bus::kFirstToolId + 1;
constexpr int32_t kViewId = bus::kFirstToolId + 2;
constexpr int32_t kWebViewId = bus::kFirstToolId + 3;

// Every DDS tool finds the experiment as the robots do, but must be told the domain.
struct Where : JoinFlags {
  void add(CLI::App& sub) { JoinFlags::add(sub, true); }
};

// Spins until `done()` or `ms` passed; returns done().
bool spin_for(bus::DdsBus& dds, uint32_t ms, const std::function<bool()>& done) {
  bool expired = false;
  const bus::TimerId t = dds.set_timer(static_cast<bus::Nanos>(ms) * bus::kMillis, [&] { expired = true; });
  dds.spin([&] { return expired || done(); });
  dds.cancel_timer(t);
  return done();
}

// The terminal in raw mode for as long as this lives.
class RawTerminal {
 public:
  RawTerminal() {
    active_ = isatty(STDIN_FILENO) && tcgetattr(STDIN_FILENO, &saved_) == 0;
    if (!active_) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  bool active() const { return active_; }
  // Keys read now (non-blocking): plain characters, and arrows as 'U' 'D' 'L' 'R' prefixed by 0x1b.
  std::vector<int> read_keys() const {
    std::vector<int> keys;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    while (poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) {
      unsigned char buf[64];
      const ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) break;
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] == 0x1b && i + 2 < n && buf[i + 1] == '[') {
          const char a = static_cast<char>(buf[i + 2]);
          keys.push_back(a == 'A' ? 0x100 : a == 'B' ? 0x101 : a == 'D' ? 0x102 : a == 'C' ? 0x103 : 0);
          i += 2;
        } else {
          keys.push_back(buf[i]);
        }
      }
    }
    return keys;
  }

 private:
  termios saved_{};
  bool active_ = false;
};

constexpr int kUp = 0x100, kDown = 0x101, kLeft = 0x102, kRight = 0x103;

// ---------- ctl ----------

struct CtlFlags {
  Where where;
  std::vector<std::string> words;
  uint32_t timeout_ms = 5000;
};

int run_ctl(const CtlFlags& f) {
  if (f.words.empty()) throw ConfigError("pursuit ctl: expected a command: run|stop|pause|resume|step|save|strategy S|sleep MS");
  bus::Control c;
  c.sender = kCtlId;
  c.experiment_id = parse_experiment_id(f.where.experiment);
  c.sequence = static_cast<uint32_t>(getpid());
  const std::string& w = f.words[0];
  auto need_arg = [&](const char* what) -> const std::string& {
    if (f.words.size() != 2) throw ConfigError("pursuit ctl " + w + ": expected one argument (" + what + ")");
    return f.words[1];
  };
  if (!bus::parse_command(w, &c.command)) {
    throw ConfigError("pursuit ctl " + w + ": unknown command (run|stop|pause|resume|step|save|strategy S|sleep MS)");
  }
  if (c.command == bus::Command::kEscapeeStrategy) {
    if (!bus::parse_escapee_strategy(need_arg("back|random|human"), &c.strategy)) {
      throw ConfigError("pursuit ctl strategy " + f.words[1] + ": expected back, random or human");
    }
  } else if (c.command == bus::Command::kSleepTime) {
    const std::string& ms = need_arg("milliseconds");
    char* end = nullptr;
    const unsigned long v = std::strtoul(ms.c_str(), &end, 10);
    if (ms.empty() || *end != '\0' || v > 60000) throw ConfigError("pursuit ctl sleep " + ms + ": expected 0..60000 ms");
    c.sleep_ms = static_cast<uint32_t>(v);
  }
  if (c.command != bus::Command::kEscapeeStrategy && c.command != bus::Command::kSleepTime && f.words.size() > 1) {
    throw ConfigError("pursuit ctl " + w + ": takes no argument");
  }

  const bus::DdsOptions options = f.where.options(kCtlId);
  const DomainShmSweep sweep(options.domain);  // it outlives the run it stopped
  bus::DdsBus dds(options);
  stop_on_signals(&dds);
  const auto joined = join_experiment(dds, c.experiment_id, f.timeout_ms);
  if (!joined) {
    spdlog::error("no experiment on domain {} within {} ms", f.where.domain, f.timeout_ms);
    return EXIT_FAILURE;
  }
  c.experiment_id = joined->id;
  // Confirmation: the world's state reflects pause/resume/strategy/sleep; save and stop are seen on
  // the status and round topics. These readers are made first, and the command goes out only once
  // the world's writer has matched them: the world's answer is volatile, and a stopped world
  // sends its last result and leaves within milliseconds.
  bool confirmed = false;
  bool running = false;  // a step seen to find the world running: it does nothing there
  dds.subscribe(bus::Handler<bus::WorldState>([&](const bus::WorldState& s) {
    if (s.experiment_id != c.experiment_id) return;
    if (!bus::content_ok(dds.counters(), bus::Topic::kState, bus::kWorldId, s)) return;
    switch (c.command) {
      case bus::Command::kPause: confirmed |= s.paused; break;
      // A paused world publishes its state only on a change: this is the stepped cycle.
      case bus::Command::kStep:
        confirmed |= s.paused;
        running |= !s.paused;
        break;
      case bus::Command::kResume:
      case bus::Command::kRun: confirmed |= !s.paused; break;
      case bus::Command::kEscapeeStrategy: confirmed |= s.escapee_strategy == static_cast<uint8_t>(c.strategy); break;
      case bus::Command::kSleepTime: confirmed |= s.sleep_ms == c.sleep_ms; break;
      default: break;
    }
  }));
  // A save is answered by each chaser: saved or failed, each of this experiment's chasers once.
  std::set<int32_t> saved, save_failed;
  const int chasers = joined->config.world.chasers;
  dds.subscribe(bus::Handler<bus::RobotStatus>([&](const bus::RobotStatus& s) {
    if (!bus::content_ok(dds.counters(), bus::Topic::kStatus, s.robot_id, s)) return;
    if (c.command != bus::Command::kSave || s.experiment_id != c.experiment_id) return;
    if (s.robot_id < 1 || s.robot_id > chasers) return;
    if (s.kind == bus::StatusKind::kSaved) saved.insert(s.robot_id);
    if (s.kind == bus::StatusKind::kSaveFailed) save_failed.insert(s.robot_id);
    confirmed = static_cast<int>(saved.size() + save_failed.size()) >= chasers;
  }));
  dds.subscribe(bus::Handler<bus::RoundResult>([&](const bus::RoundResult& r) {
    if (r.experiment_id == c.experiment_id && c.command == bus::Command::kStop && r.last) confirmed = true;
  }));
  const bus::Topic answer = c.command == bus::Command::kStop   ? bus::Topic::kRound
                            : c.command == bus::Command::kSave ? bus::Topic::kStatus
                                                               : bus::Topic::kState;
  // The world answers on the round and state topics; a save, the robots on their status writers.
  // The command goes out once an answer writer and a reader of pursuit/control are matched. That
  // reader may be a robot's, not the world's (a command written before the world's reader matched
  // is lost: volatile), so it goes out again every kResendMs until it is seen done; the world obeys
  // a repeat (same writer, same sequence) once. Waiting instead for every reader of the topic
  // failed whenever a robot was lost, and on a secured domain about one time in twenty.
  if (c.command == bus::Command::kSave) {
    // Every robot answers a save on its own status writer, once: wait for them all to be matched
    // (bounded by half the timeout, so that a lost robot does not stop the save of the others).
    const int robots = joined->config.world.chasers + 1;
    spin_for(dds, f.timeout_ms / 2, [&] { return dds.matched_writers(answer) >= robots; });
  }
  if (!spin_for(dds, f.timeout_ms, [&] {
        return dds.matched_readers(bus::Topic::kControl) >= 1 && dds.matched_writers(answer) >= 1;
      })) {
    spdlog::error("no reader of pursuit/control or no writer of the answer ({}) matched within {} ms",
                  bus::topic_name(answer, 0), f.timeout_ms);
    return EXIT_FAILURE;
  }
  // A stop is also confirmed by the world leaving (its writers unmatched): its last result may
  // have gone out just before the command arrived, when the run ended on its own.
  const auto world_gone = [&] { return c.command == bus::Command::kStop && dds.matched_writers(answer) == 0; };
  constexpr bus::Nanos kResendMs = 250;
  bus::Nanos next_send = dds.now();
  spin_for(dds, f.timeout_ms, [&] {
    if (confirmed || running || world_gone()) return true;
    if (dds.now() >= next_send) {
      dds.publish(c);
      next_send = dds.now() + kResendMs * bus::kMillis;
    }
    return false;
  });
  auto names = [](const std::set<int32_t>& ids) {
    std::string out;
    for (int32_t id : ids) out += (out.empty() ? "" : ", ") + std::to_string(id);
    return out;
  };
  if (c.command == bus::Command::kSave && !save_failed.empty()) {
    std::printf("%s: failed for chaser%s %s (their logs say why)%s\n", w.c_str(), save_failed.size() > 1 ? "s" : "",
                names(save_failed).c_str(), saved.empty() ? "" : ("; saved by " + names(saved)).c_str());
    return EXIT_FAILURE;
  }
  if (c.command == bus::Command::kSave && !confirmed && !saved.empty()) {
    std::printf("%s: saved by chaser%s %s; the others did not answer within %u ms\n", w.c_str(),
                saved.size() > 1 ? "s" : "", names(saved).c_str(), f.timeout_ms);
    return EXIT_FAILURE;
  }
  if (confirmed || world_gone()) {
    std::printf("%s: done%s\n", w.c_str(), confirmed ? "" : " (the world has left)");
    return EXIT_SUCCESS;
  }
  if (running) {
    std::printf("%s: the world is running; only a paused world steps (pursuit ctl pause)\n", w.c_str());
    return EXIT_FAILURE;
  }
  // Not confirmed is not done: a script must not go on as if it were (a pause of a world already
  // paused is confirmed by its state, which it publishes on the control).
  std::printf("%s: sent, not confirmed within %u ms\n", w.c_str(), f.timeout_ms);
  return EXIT_FAILURE;
}

// ---------- human ----------

struct HumanFlags {
  Where where;
  uint32_t hold_ms = 250;
  uint32_t rate_hz = 20;
};

int run_human(const HumanFlags& f) {
  RawTerminal term;
  if (!term.active()) throw ConfigError("pursuit human: needs a terminal on standard input");
  const bus::DdsOptions options = f.where.options(kHumanId);
  const DomainShmSweep sweep(options.domain);
  bus::DdsBus dds(options);
  stop_on_signals(&dds);
  // Joining puts the keys into the experiment's partition, where its escapee reads them.
  const auto joined = join_experiment(dds, parse_experiment_id(f.where.experiment), 10000);
  if (!joined) {
    spdlog::error("no experiment on domain {} within 10 s", f.where.domain);
    return EXIT_FAILURE;
  }
  const uint64_t experiment = joined->id;
  std::fprintf(stderr, "arrow keys steer the escapee (set its strategy with: pursuit ctl strategy human); q quits\n");
  // A terminal reports presses (with auto-repeat), not releases: a key counts as held for hold_ms.
  std::array<bus::Nanos, 4> last{-1, -1, -1, -1};
  uint32_t seq = 0;
  bool quit = false;
  std::function<void()> tick = [&] {
    for (int k : term.read_keys()) {
      if (k == 'q' || k == 3) quit = true;
      if (k >= kUp && k <= kRight) last[static_cast<std::size_t>(k - kUp)] = dds.now();
    }
    bus::HumanInput in;
    in.experiment_id = experiment;
    in.sequence = ++seq;
    const bus::Nanos hold = static_cast<bus::Nanos>(f.hold_ms) * bus::kMillis;
    const uint8_t bits[4] = {bus::kKeyUp, bus::kKeyDown, bus::kKeyLeft, bus::kKeyRight};
    for (int i = 0; i < 4; ++i) {
      if (last[static_cast<std::size_t>(i)] >= 0 && dds.now() - last[static_cast<std::size_t>(i)] < hold) in.keys |= bits[i];
    }
    dds.publish(in);
    std::fprintf(stderr, "\rkeys: %s%s%s%s    ", in.keys & bus::kKeyUp ? "up " : "", in.keys & bus::kKeyDown ? "down " : "",
                 in.keys & bus::kKeyLeft ? "left " : "", in.keys & bus::kKeyRight ? "right " : "");
    if (!quit) dds.set_timer(1000 * bus::kMillis / std::max<uint32_t>(1, f.rate_hz), tick);
  };
  tick();
  dds.spin([&] { return quit; });
  std::fprintf(stderr, "\n");
  return EXIT_SUCCESS;
}

// ---------- view ----------

struct ViewFlags {
  Where where;
  bool tty = false;
  int port = -1;  // -1: 8080 if free, else any free port; 0: any free port
  bool until_end = false;
  bool open = false;  // open the page with xdg-open
  int width = 72;
  int height = 30;
  uint32_t frames = 0;  // 0 = until q
  double arena_width = 600;
  double arena_height = 600;
};

std::string render(const bus::WorldState& s, const ViewFlags& f) {
  std::vector<std::string> grid(static_cast<std::size_t>(f.height), std::string(static_cast<std::size_t>(f.width), ' '));
  auto cell = [&](double x, double y, char c) {
    const int col = static_cast<int>(x / f.arena_width * (f.width - 2)) + 1;
    const int row = f.height - 2 - static_cast<int>(y / f.arena_height * (f.height - 2));
    if (col >= 1 && col < f.width - 1 && row >= 1 && row < f.height - 1) {
      grid[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)] = c;
    }
  };
  for (int c = 0; c < f.width; ++c) grid[0][static_cast<std::size_t>(c)] = grid[static_cast<std::size_t>(f.height - 1)][static_cast<std::size_t>(c)] = '-';
  for (int r = 0; r < f.height; ++r) grid[static_cast<std::size_t>(r)][0] = grid[static_cast<std::size_t>(r)][static_cast<std::size_t>(f.width - 1)] = '|';
  const char arrows[8] = {'>', '/', '^', '\\', '<', '/', 'v', '\\'};
  for (int i = 0; i < s.robot_count && i < bus::kMaxRobots; ++i) {
    const bus::RobotPose& r = s.robots[static_cast<std::size_t>(i)];
    // The heading as a mark one cell ahead, then the robot (-1 is drawn as E, chasers as digits).
    const double step_x = f.arena_width / (f.width - 2), step_y = f.arena_height / (f.height - 2);
    const int octant = static_cast<int>(std::lround(bus::wrap_angle(r.pose.heading) / (bus::kPi / 4) + 8)) % 8;
    cell(r.pose.x + std::cos(r.pose.heading) * step_x, r.pose.y + std::sin(r.pose.heading) * step_y, arrows[octant]);
    cell(r.pose.x, r.pose.y, r.id == bus::kEscapeeId ? 'E' : static_cast<char>('0' + r.id % 10));
  }
  std::string out;
  for (const std::string& line : grid) out += line + "\n";
  char stats[256];
  const double rate = s.rounds_done ? 100.0 * s.captures / s.rounds_done : 0.0;
  std::snprintf(stats, sizeof stats,
                "Round %u  cycle %u  Caught %u  Rate %.1f%%  Used Steps %u  Sleep Time %u ms  escapee %s%s\n",
                s.round, s.cycle, s.captures, rate, s.last_capture_cycles, s.sleep_ms,
                bus::escapee_strategy_name(static_cast<bus::EscapeeStrategy>(s.escapee_strategy)), s.paused ? "  [paused]" : "");
  out += stats;
  for (int i = 0; i < s.robot_count && i < bus::kMaxRobots; ++i) {
    const bus::RobotPose& r = s.robots[static_cast<std::size_t>(i)];
    char line[96];
    std::snprintf(line, sizeof line, "  %s %2d  x %6.1f  y %6.1f  heading %6.1f deg\n",
                  r.id == bus::kEscapeeId ? "runner" : "hunter", r.id, r.pose.x, r.pose.y,
                  r.pose.heading * 180.0 / bus::kPi);
    out += line;
  }
  return out;
}

// The web page: a viewer participant on the domain and the HTTP server on 127.0.0.1.
int run_web_view(const ViewFlags& f) {
  const bus::DdsOptions options = f.where.options(kWebViewId);
  // A viewer outlives the run's processes and re-creates their port files by writing to them.
  const DomainShmSweep sweep(options.domain);
  {
    DdsStateSource source(options, parse_experiment_id(f.where.experiment));
    stop_on_signals(&source.bus());
    WebView web(source);
    web.start(f.port);
    // One line on stdout, the first: scripts and `pursuit run --view` read the URL from it.
    std::printf("pursuit view: %s  (domain %d; Ctrl-C stops)\n", web.url().c_str(), options.domain);
    std::fflush(stdout);
    if (f.open) open_in_browser(web.url());
    source.run([&] { return f.until_end && source.finished(); });
    web.stop();
    stop_on_signals(nullptr);
  }
  return EXIT_SUCCESS;  // Ctrl-C is how a view normally ends
}

int run_view(ViewFlags f) {
  if (!f.tty) return run_web_view(f);
  RawTerminal term;
  const bus::DdsOptions options = f.where.options(kViewId);
  const DomainShmSweep sweep(options.domain);
  bus::DdsBus dds(options);
  stop_on_signals(&dds);
  const uint64_t experiment = parse_experiment_id(f.where.experiment);
  // The arena's size comes from the experiment's config.
  const auto joined = join_experiment(dds, experiment, 10000);
  if (!joined) {
    spdlog::error("no experiment on domain {} within 10 s", f.where.domain);
    return EXIT_FAILURE;
  }
  f.arena_width = joined->config.world.arena_width;
  f.arena_height = joined->config.world.arena_height;
  std::optional<bus::WorldState> latest;
  bool finished = false;
  uint32_t drawn = 0;
  dds.subscribe(bus::Handler<bus::WorldState>([&](const bus::WorldState& s) {
    if (s.experiment_id == joined->id && bus::content_ok(dds.counters(), bus::Topic::kState, bus::kWorldId, s)) latest = s;
  }));
  dds.subscribe(bus::Handler<bus::RoundResult>([&](const bus::RoundResult& r) {
    if (r.experiment_id == joined->id && r.last) finished = true;
  }));
  bus::Control c;
  c.sender = kViewId;
  c.experiment_id = joined->id;
  uint32_t sleep_ms = 0;
  std::function<void()> frame = [&] {
    for (int k : term.read_keys()) {
      bool send = true;
      switch (k) {
        case 'r': c.command = bus::Command::kRun; break;
        case 's': c.command = bus::Command::kStop; break;
        case 'p': c.command = bus::Command::kPause; break;
        case 'c': c.command = bus::Command::kResume; break;
        case 't': c.command = bus::Command::kStep; break;
        case 'w': c.command = bus::Command::kSave; break;
        case 'b': c.command = bus::Command::kEscapeeStrategy; c.strategy = bus::EscapeeStrategy::kBack; break;
        case 'n': c.command = bus::Command::kEscapeeStrategy; c.strategy = bus::EscapeeStrategy::kRandom; break;
        case 'h': c.command = bus::Command::kEscapeeStrategy; c.strategy = bus::EscapeeStrategy::kHuman; break;
        case '+': c.command = bus::Command::kSleepTime; sleep_ms = std::min<uint32_t>(sleep_ms + 10, 1000); c.sleep_ms = sleep_ms; break;
        case '-': c.command = bus::Command::kSleepTime; sleep_ms = sleep_ms >= 10 ? sleep_ms - 10 : 0; c.sleep_ms = sleep_ms; break;
        case 'q': finished = true; send = false; break;
        default: send = false;
      }
      if (send) {
        c.sequence++;
        dds.publish(c);
      }
    }
    if (latest) {
      sleep_ms = latest->sleep_ms;
      if (term.active()) std::fputs("\x1b[H\x1b[2J", stdout);
      std::fputs(render(*latest, f).c_str(), stdout);
      if (term.active()) std::fputs("keys: r run  s stop  p pause  c resume  t step  w save  b/n/h escapee back/random/human  +/- sleep  q quit\n", stdout);
      std::fflush(stdout);
      drawn++;
      latest.reset();
    }
    if (f.frames && drawn >= f.frames) finished = true;
    if (!finished) dds.set_timer(50 * bus::kMillis, frame);
  };
  frame();
  dds.spin([&] { return finished; });
  return EXIT_SUCCESS;
}

}  // namespace

Command add_ctl_command(CLI::App& sub) {
  auto f = std::make_shared<CtlFlags>();
  f->where.add(sub);
  sub.add_option("command", f->words, "run | stop | pause | resume | save | strategy back|random|human | sleep MS")->required();
  sub.add_option("--timeout-ms", f->timeout_ms, "wait this long for the world and for confirmation");
  return [f] { return run_ctl(*f); };
}

Command add_human_command(CLI::App& sub) {
  auto f = std::make_shared<HumanFlags>();
  f->where.add(sub);
  sub.add_option("--hold-ms", f->hold_ms, "a key counts as held this long after its last press (auto-repeat)");
  sub.add_option("--rate", f->rate_hz, "inputs published per second");
  return [f] { return run_human(*f); };
}

Command add_view_command(CLI::App& sub) {
  auto f = std::make_shared<ViewFlags>();
  f->where.add(sub);
  sub.add_option("--width", f->width, "--tty: columns of the arena drawing")->check(CLI::Range(10, 400));
  sub.add_option("--height", f->height, "--tty: rows of the arena drawing")->check(CLI::Range(5, 200));
  sub.add_flag("--tty", f->tty, "the text view in this terminal instead of the web page");
  sub.add_option("--port", f->port, "web page port on 127.0.0.1 (-1: 8080 if free, else any; 0: any free)")
      ->check(CLI::Range(-1, 65535));
  sub.add_flag("--open", f->open, "web view: open the page in the desktop's browser (xdg-open)");
  sub.add_flag("--until-end", f->until_end, "web view: exit when the experiment ends (default: serve until Ctrl-C)");
  sub.add_option("--frames", f->frames, "--tty: draw this many frames and exit (0 = until q or the end)");
  return [f] { return run_view(*f); };
}

Command add_config_command(CLI::App& sub) {
  auto path = std::make_shared<std::string>(kDefaultProfile);
  auto sets = std::make_shared<std::vector<std::string>>();
  auto keys = std::make_shared<bool>(false);
  sub.add_option("--config", *path,
                 "experiment file (TOML) or profile:paper (default, what pursuit run runs) / "
                 "profile:literal");
  sub.add_option("--set", *sets, "KEY=VALUE override (any key)");
  sub.add_flag("--keys", *keys, "list every key with its default, range and help");
  return [=] {
    if (*keys) {
      std::fputs(describe_keys().c_str(), stdout);
      return EXIT_SUCCESS;
    }
    const ExperimentConfig c = load_config(*path, as_sets(*sets));
    const std::string text = to_toml(c);
    std::printf("# experiment id %s\n%s", format_experiment_id(experiment_id(text)).c_str(), text.c_str());
    return EXIT_SUCCESS;
  };
}

}  // namespace pursuit::tools
