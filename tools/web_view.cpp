#include "tools/web_view.hpp"
#include "tools/json_text.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <thread>

#include "tools/app.hpp"
#include "tools/web_assets.hpp"

extern char** environ;

namespace pursuit::tools {
namespace {

using nlohmann::json;

constexpr int kDefaultPort = 8080;
constexpr std::size_t kServerThreads = 16;  // a few idle or slow clients must not lock the page
constexpr std::size_t kMaxHeaders = 64;

// JSON has no NaN or infinity: a bad number from the wire is sent as null, never as garbage.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

const char* command_name(bus::Command c) {
  switch (c) {
    case bus::Command::kRun: return "run";
    case bus::Command::kStop: return "stop";
    case bus::Command::kPause: return "pause";
    case bus::Command::kResume: return "resume";
    case bus::Command::kSave: return "save";
    case bus::Command::kEscapeeStrategy: return "strategy";
    case bus::Command::kSleepTime: return "sleep";
    case bus::Command::kStep: return "step";
    case bus::Command::kLeave: return "leave";
  }
  return "unknown";
}

void reply_error(httplib::Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_content(json_text(json{{"error", why}}) + "\n", "application/json");
}

// The only socket option: no SO_REUSEPORT (httplib's default), so two views never share a port.
void reuse_address_only(socket_t sock) {
  int yes = 1;
  setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
}

}  // namespace

std::string state_json(const ViewSnapshot& v) {
  json j;
  j["source"] = v.source;
  j["joined"] = v.joined;
  j["experiment"] = v.joined ? format_experiment_id(v.scene.experiment_id) : "";
  j["finished"] = v.finished;
  j["controllable"] = v.controllable;
  j["states_received"] = v.states_received;
  j["controls_sent"] = v.controls_sent;
  j["saves_confirmed"] = v.saves_confirmed;
  j["saves_failed"] = v.saves_failed;
  json robots = json::array();
  json trails = json::array();
  if (v.state) {
    const bus::WorldState& s = *v.state;
    j["round"] = s.round;
    j["cycle"] = s.cycle;
    j["paused"] = s.paused;
    j["rounds_done"] = s.rounds_done;
    j["captures"] = s.captures;
    j["rate"] = s.rounds_done ? static_cast<double>(s.captures) / s.rounds_done : 0.0;
    j["used_steps"] = s.last_capture_cycles;
    j["sleep_ms"] = s.sleep_ms;
    j["escapee_strategy"] = bus::escapee_strategy_name(static_cast<bus::EscapeeStrategy>(s.escapee_strategy));
    j["cycle_latency_us"] = s.cycle_latency_us;
    const int n = std::min<int>(s.robot_count, bus::kMaxRobots);
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bus::RobotPose& r = s.robots[k];
      json robot{{"id", r.id},
                 {"role", r.id == bus::kEscapeeId ? "escapee" : "chaser"},
                 {"x", number(r.pose.x)},
                 {"y", number(r.pose.y)},
                 {"heading", number(r.pose.heading)}};
      // Whom it sensed at its last observation: ids, from the sight mask.
      json sees = json::array();
      for (int m = 0; m < n; ++m) {
        const int32_t other = s.robots[static_cast<std::size_t>(m)].id;
        if (m != i && (s.sees[k] & bus::sight_bit(other))) sees.push_back(other);
      }
      robot["sees"] = sees;
      // What it knew when it chose its last move (chasers whose action for that cycle arrived).
      if (r.id != bus::kEscapeeId && (s.acted & (1u << i))) {
        const bus::Trace& t = s.traces[k];
        robot["reward"] = number(t.reward);
        robot["estimate"] = t.estimate_known ? json{{"x", number(t.estimate_x)}, {"y", number(t.estimate_y)}} : json(nullptr);
        robot["mate"] = t.mate != 0 ? json{{"id", t.mate}, {"x", number(t.mate_x)}, {"y", number(t.mate_y)},
                                           {"forecast", t.mate_forecast}}
                                    : json(nullptr);
        json reports = json::array();
        json lost = json::array();
        for (int c = 1; c <= bus::kMaxChasers; ++c) {
          if (t.reports & (1u << (c - 1))) reports.push_back(c);
          if (t.reports_lost & (1u << (c - 1))) lost.push_back(c);
        }
        robot["reports"] = reports;
        robot["reports_lost"] = lost;
      }
      robots.push_back(robot);
    }
  } else {
    j["round"] = 0;
    j["cycle"] = 0;
    j["paused"] = false;
  }
  for (const auto& t : v.trails) {
    json points = json::array();
    // Trails are for drawing: a hundredth of a unit is plenty, and keeps the reply small.
    for (const auto& [x, y] : t) points.push_back({number(std::round(x * 100) / 100), number(std::round(y * 100) / 100)});
    trails.push_back(points);
  }
  j["robots"] = robots;
  j["trails"] = trails;
  json links = json::array();
  for (const LinkStats& l : v.network.links) {
    links.push_back({{"from", l.sender}, {"to", l.receiver}, {"received", l.received}, {"lost", l.lost}, {"late", l.late}});
  }
  json sent = json::array();
  for (const auto& [id, count] : v.network.reports_sent) sent.push_back({{"id", id}, {"sent", count}});
  j["network"] = {{"links", links},
                  {"reports_sent", sent},
                  {"cycles_counted", v.network.cycles_counted},
                  {"cycles_per_second", number(v.network.cycles_per_second)},
                  {"last_latency_us", v.network.last_latency_us},
                  {"mean_latency_us", number(v.network.mean_latency_us)}};
  if (v.replay) {
    const ReplayInfo& r = *v.replay;
    json rounds = json::array();
    for (const RecordedRoundInfo& x : r.rounds) {
      rounds.push_back({{"round", x.round}, {"training_round", x.training_round}, {"evaluation", x.evaluation},
                        {"captured", x.captured}, {"captor", x.captor}, {"cycles", x.cycles}});
    }
    j["replay"] = {{"path", r.path}, {"rounds", rounds}, {"round", r.round}, {"frame", r.frame},
                   {"frames", r.frames}, {"playing", r.playing}, {"speed", number(r.speed)},
                   {"captures_known", r.captures_known}};
    if (!r.captures_known && j.contains("captures")) {
      j["captures"] = nullptr;  // the page says unknown: the state's 0 would pass for a count
      j["rate"] = nullptr;
    }
  } else {
    j["replay"] = nullptr;
  }
  if (v.last_capture) {
    j["last_capture"] = {{"round", v.last_capture->round},
                         {"captor", v.last_capture->captor},
                         {"x", number(v.last_capture->x)},
                         {"y", number(v.last_capture->y)}};
  } else {
    j["last_capture"] = nullptr;
  }
  return json_text(j) + "\n";
}

std::string scene_json(const ViewSnapshot& v) {
  const ViewScene& s = v.scene;
  json obstacles = json::array();
  for (const bus::Rect& r : s.obstacles) {
    obstacles.push_back({{"x", number(r.x)}, {"y", number(r.y)}, {"width", number(r.width)}, {"height", number(r.height)}});
  }
  json j{{"source", v.source},
         {"joined", v.joined},
         {"experiment", v.joined ? format_experiment_id(s.experiment_id) : ""},
         {"arena", {{"width", number(s.arena_width)}, {"height", number(s.arena_height)}}},
         {"obstacles", obstacles},
         {"chasers", s.chasers},
         {"robot_radius", number(s.robot_radius)},
         {"far_range", number(s.far_range)},
         {"far_half_angle", number(s.far_half_angle)},
         {"near_range", number(s.near_range)},
         {"capture_distance", number(s.capture_distance)},
         {"max_cycles", s.max_cycles},
         {"rounds", s.rounds}};
  return json_text(j) + "\n";
}

namespace {

// The front of every command body: a JSON object with a string "command". Its word in `*word`
// and the object in `*j`; false with `*why` (naming `example` and the `kinds` it may be).
bool read_command(const std::string& body, const char* example, const char* kinds, json* j, std::string* word,
                  std::string* why) {
  *j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j->is_discarded() || !j->is_object()) {
    *why = std::string("expected a JSON object such as {\"command\": \"") + example + "\"}";
    return false;
  }
  const auto cmd = j->find("command");
  if (cmd == j->end() || !cmd->is_string()) {
    *why = std::string("\"command\": expected one of ") + kinds;
    return false;
  }
  *word = cmd->get<std::string>();
  return true;
}

}  // namespace

bool parse_control_request(const std::string& body, bus::Control* out, std::string* why) {
  const char* kinds = "run, stop, pause, resume, step, save, strategy, sleep";
  json j;
  std::string w;
  if (!read_command(body, "pause", kinds, &j, &w, why)) return false;
  bus::Control c;
  if (!bus::parse_command(w, &c.command)) {
    *why = "\"command\" " + w.substr(0, 40) + ": expected one of " + kinds;
    return false;
  }
  if (c.command == bus::Command::kEscapeeStrategy) {
    const auto s = j.find("strategy");
    if (s == j.end() || !s->is_string() || !bus::parse_escapee_strategy(s->get<std::string>(), &c.strategy)) {
      *why = "\"strategy\": expected back, random or human";
      return false;
    }
  } else if (c.command == bus::Command::kSleepTime) {
    const auto ms = j.find("sleep_ms");
    if (ms == j.end() || !ms->is_number_integer() || ms->get<int64_t>() < 0 || ms->get<int64_t>() > 60000) {
      *why = "\"sleep_ms\": expected an integer 0..60000";
      return false;
    }
    c.sleep_ms = static_cast<uint32_t>(ms->get<int64_t>());
  }
  *out = c;
  return true;
}

bool parse_human_request(const std::string& body, bus::HumanInput* out, std::string* why) {
  const json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  const auto keys = j.is_object() ? j.find("keys") : j.end();
  if (j.is_discarded() || !j.is_object() || keys == j.end() || !keys->is_array()) {
    *why = "expected {\"keys\": [...]} with up, down, left, right";
    return false;
  }
  bus::HumanInput in;
  for (const json& k : *keys) {
    const std::string name = k.is_string() ? k.get<std::string>() : "";
    if (name == "up") in.keys |= bus::kKeyUp;
    else if (name == "down") in.keys |= bus::kKeyDown;
    else if (name == "left") in.keys |= bus::kKeyLeft;
    else if (name == "right") in.keys |= bus::kKeyRight;
    else {
      *why = "\"keys\": expected up, down, left or right";
      return false;
    }
  }
  *out = in;
  return true;
}

bool parse_replay_request(const std::string& body, ReplayCommand* out, std::string* why) {
  const char* kinds = "play, pause, step, back, seek, round, speed, next_capture";
  json j;
  std::string w;
  if (!read_command(body, "play", kinds, &j, &w, why)) return false;
  ReplayCommand c;
  const auto whole = [&](const char* key, uint32_t* v) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number_integer() || it->get<int64_t>() < 0 || it->get<int64_t>() > 0xFFFFFFFFll) {
      *why = std::string("\"") + key + "\": expected a whole number >= 0";
      return false;
    }
    *v = static_cast<uint32_t>(it->get<int64_t>());
    return true;
  };
  if (w == "play") c.kind = ReplayCommand::Kind::kPlay;
  else if (w == "pause") c.kind = ReplayCommand::Kind::kPause;
  else if (w == "step") c.kind = ReplayCommand::Kind::kStep;
  else if (w == "back") c.kind = ReplayCommand::Kind::kBack;
  else if (w == "next_capture") c.kind = ReplayCommand::Kind::kNextCapture;
  else if (w == "seek") {
    c.kind = ReplayCommand::Kind::kSeek;
    if (!whole("frame", &c.value)) return false;
  } else if (w == "round") {
    c.kind = ReplayCommand::Kind::kRound;
    if (!whole("round", &c.value)) return false;
  } else if (w == "speed") {
    c.kind = ReplayCommand::Kind::kSpeed;
    const auto it = j.find("speed");
    if (it == j.end() || !it->is_number() || !(it->get<double>() >= 0.05 && it->get<double>() <= 100.0)) {
      *why = "\"speed\": expected a number 0.05..100";
      return false;
    }
    c.speed = it->get<double>();
  } else {
    *why = "\"command\" " + w.substr(0, 40) + ": expected one of " + kinds;
    return false;
  }
  *out = c;
  return true;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "127.0.0.1:8080" -> "127.0.0.1", "[::1]:80" -> "[::1]", "localhost" -> "localhost".
std::string host_name(const std::string& host) {
  if (!host.empty() && host[0] == '[') return lower(host.substr(0, host.find(']') + 1));
  return lower(host.substr(0, host.find(':')));
}

bool this_machine(const std::string& name) { return name == "127.0.0.1" || name == "localhost" || name == "[::1]"; }

}  // namespace

bool port_free(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return true;  // cannot tell: the server's own bind will say
  reuse_address_only(fd);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

std::string request_refusal(const std::string& method, const std::string& host, const std::string& origin,
                            const std::string& content_type) {
  if (!host.empty() && !this_machine(host_name(host))) {
    return "Host " + host.substr(0, 80) + ": this page answers only as 127.0.0.1 or localhost";
  }
  if (method != "POST") return "";
  if (lower(content_type).rfind("application/json", 0) != 0) {
    return "a POST body must be Content-Type: application/json";
  }
  if (!origin.empty()) {
    const std::string o = lower(origin);
    const std::string scheme = "http://";
    if (o.rfind(scheme, 0) != 0 || !this_machine(host_name(o.substr(scheme.size())))) {
      return "Origin " + origin.substr(0, 80) + ": controls are taken only from this machine's page";
    }
  }
  return "";
}

struct WebView::Impl {
  explicit Impl(StateSource& s) : source(s) {}
  StateSource& source;
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> listening_done{false};
  std::atomic<bool> serving{true};  // false once stop() began: handlers no longer touch the source
  int port = 0;
};

WebView::WebView(StateSource& source) : impl_(std::make_unique<Impl>(source)) {
  httplib::Server& s = impl_->server;
  s.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
  s.set_socket_options(reuse_address_only);
  s.set_payload_max_length(kMaxBody);
  s.set_read_timeout(5, 0);
  s.set_write_timeout(5, 0);
  s.set_keep_alive_timeout(2);  // bounds how long stop() waits for an idle browser connection
  StateSource& src = impl_->source;

  // Every handler catches: nothing a client sends may end the server.
  Impl* impl = impl_.get();
  auto guarded = [impl](auto f) {
    return [f, impl](const httplib::Request& req, httplib::Response& res) {
      if (!impl->serving) return reply_error(res, 503, "the view is closing");
      try {
        f(req, res);
      } catch (const std::exception& e) {
        spdlog::error("web view: {} {}: {}", req.method, req.path, e.what());
        reply_error(res, 500, e.what());
      }
    };
  };
  s.Get("/api/state", guarded([&src](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(state_json(src.snapshot()), "application/json");
  }));
  s.Get("/api/scene", guarded([&src](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(scene_json(src.snapshot()), "application/json");
  }));
  s.Post("/api/control", guarded([&src](const httplib::Request& req, httplib::Response& res) {
    bus::Control c;
    std::string why;
    if (!parse_control_request(req.body, &c, &why)) return reply_error(res, 400, why);
    if (!src.send(c, &why)) return reply_error(res, 409, why);
    res.set_content(json_text(json{{"sent", command_name(c.command)}}) + "\n", "application/json");
  }));
  s.Post("/api/replay", guarded([&src](const httplib::Request& req, httplib::Response& res) {
    ReplayCommand c;
    std::string why;
    if (!parse_replay_request(req.body, &c, &why)) return reply_error(res, 400, why);
    if (!src.replay(c, &why)) return reply_error(res, 409, why);
    res.set_content(state_json(src.snapshot()), "application/json");
  }));
  s.Post("/api/human", guarded([&src](const httplib::Request& req, httplib::Response& res) {
    bus::HumanInput in;
    std::string why;
    if (!parse_human_request(req.body, &in, &why)) return reply_error(res, 400, why);
    if (!src.send(in, &why)) return reply_error(res, 409, why);
    res.set_content(json_text(json{{"keys", in.keys}}) + "\n", "application/json");
  }));
  s.Get(R"(/[A-Za-z0-9_.\-]*)", guarded([](const httplib::Request& req, httplib::Response& res) {
    const WebAsset* a = find_web_asset(req.path == "/" ? "/index.html" : req.path);
    if (a == nullptr) return reply_error(res, 404, req.path.substr(0, 80) + ": not found");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(reinterpret_cast<const char*>(a->data), a->size, a->content_type);
  }));
  // httplib bounds each header line, not their number: bound that too.
  s.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.headers.size() > kMaxHeaders) {
      reply_error(res, 431, "more than " + std::to_string(kMaxHeaders) + " header fields");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string why = request_refusal(req.method, req.get_header_value("Host"), req.get_header_value("Origin"),
                                            req.get_header_value("Content-Type"));
    if (why.empty()) return httplib::Server::HandlerResponse::Unhandled;
    reply_error(res, why.rfind("a POST", 0) == 0 ? 415 : 403, why);
    return httplib::Server::HandlerResponse::Handled;
  });
  // Unknown paths and methods: one JSON line, whatever httplib found wrong.
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 404   ? req.path.substr(0, 80) + ": not found"
                            : res.status == 413 ? "request body over " + std::to_string(kMaxBody) + " bytes"
                                                : "bad request";
    res.set_content(json_text(json{{"error", why}}) + "\n", "application/json");
  });
}

WebView::~WebView() { stop(); }

int WebView::start(int port, const std::string& flag) {
  httplib::Server& s = impl_->server;
  const std::string host = "127.0.0.1";
  int bound = -1;
  if (port < 0) {
    bound = s.bind_to_port(host, kDefaultPort) ? kDefaultPort : s.bind_to_any_port(host);
  } else if (port == 0) {
    bound = s.bind_to_any_port(host);
  } else {
    bound = s.bind_to_port(host, port) ? port : -1;
  }
  if (bound <= 0) {
    throw std::runtime_error(flag + " " + std::to_string(port) + ": cannot listen on " + host +
                             (port > 0 ? ":" + std::to_string(port) + " (in use?)" : ""));
  }
  impl_->port = bound;
  Impl* impl = impl_.get();  // the thread may outlive this WebView: see stop()
  impl_->thread = std::thread([impl] {
    if (!impl->server.listen_after_bind()) spdlog::error("web view: the server on port {} stopped", impl->port);
    impl->listening_done = true;
  });
  // stop() only stops a server that is running: wait (bounded) until it is.
  for (int i = 0; i < 2000 && !s.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return bound;
}

void WebView::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->serving = false;
  impl_->server.stop();
  // The server's threads finish the requests they serve first, and a client that sends a byte
  // every few seconds keeps one going: wait a bounded time, then leave the server to the process's
  // end (its threads, and the state they read, are never freed: the program is ending).
  for (int i = 0; i < 300 && !impl_->listening_done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (impl_->listening_done) {
    impl_->thread.join();
    return;
  }
  spdlog::warn("web view: a client still holds a connection; not waiting for it");
  impl_->thread.detach();
  (void)impl_.release();  // deliberately leaked: a detached thread still uses it
}

void open_in_browser(const std::string& url) {
  std::string arg = url;
  char* argv[] = {const_cast<char*>("xdg-open"), arg.data(), nullptr};
  pid_t pid = 0;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  const int rc = posix_spawnp(&pid, "xdg-open", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    std::fprintf(stderr, "--open: no xdg-open here (%s); open %s in a browser\n", std::strerror(rc), url.c_str());
    return;
  }
  std::thread([pid] {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "--open: xdg-open could not open the page (no desktop?); open it in a browser\n");
    }
  }).detach();
}

std::string WebView::url() const { return "http://127.0.0.1:" + std::to_string(impl_->port) + "/"; }

}  // namespace pursuit::tools
