#pragma once
// The web view: a small HTTP/1.1 server on 127.0.0.1 (cpp-httplib) that serves the page (files of
// tools/web/, built into the binary), the JSON of a StateSource, and takes the page's controls.
//   GET  /, /view.js, /view.css   the page
//   GET  /api/state               round, cycle, paused, robots [{id, x, y, heading}], Environment
//   GET  /api/scene               arena, obstacles, robot radius, far and near fields
//   POST /api/control             {"command": "pause"} | {"command": "strategy", "strategy": "human"}
//                                 | {"command": "sleep", "sleep_ms": 50}; run stop resume step save too
//   POST /api/human               {"keys": ["up", "left"]}: the escapee's arrow keys
//   POST /api/replay              a replay's bar: play pause step back next_capture, seek {frame},
//                                 round {round}, speed {speed}; replies with the new state
// Anything else is 404; a body over kMaxBody bytes is 413; a bad body is 400 with one line why.

#include <memory>
#include <string>

#include "bus/messages.hpp"
#include "tools/state_source.hpp"

namespace pursuit::tools {

/// Largest request body accepted, bytes.
constexpr std::size_t kMaxBody = 4096;

/// /api/state of a snapshot.
std::string state_json(const ViewSnapshot& view);
/// /api/scene of a snapshot.
std::string scene_json(const ViewSnapshot& view);
/// Reads a POST /api/control body into `out` (command, strategy, sleep_ms); false with `*why`.
bool parse_control_request(const std::string& body, bus::Control* out, std::string* why);
/// Reads a POST /api/replay body: {"command": "play" | "pause" | "step" | "back" | "next_capture"}
/// | {"command": "seek", "frame": N} | {"command": "round", "round": N} | {"command": "speed",
/// "speed": X} (0.05 .. 100); false with `*why`.
bool parse_replay_request(const std::string& body, ReplayCommand* out, std::string* why);
/// Reads a POST /api/human body into `out` (keys); false with `*why`.
bool parse_human_request(const std::string& body, bus::HumanInput* out, std::string* why);

/// Why the server refuses a request before routing it, or "" to serve it. The page is for this
/// machine only: a Host header must name it (127.0.0.1, localhost or [::1], any port), so a
/// rebound DNS name cannot read or steer a run; a POST must carry `Content-Type: application/json`
/// (a cross-site form or no-cors fetch cannot send that without the browser's preflight, which this
/// server never grants) and, when the browser gives an Origin, one of this machine's.
std::string request_refusal(const std::string& method, const std::string& host, const std::string& origin,
                            const std::string& content_type);

/// Whether 127.0.0.1:`port` can be listened on now (bound and let go at once): a run checks its
/// --view port before it writes anything.
bool port_free(int port);

/// Opens `url` in the desktop's browser with xdg-open, without waiting for it; says so on stderr
/// when there is no xdg-open (a headless machine) so the user opens it by hand.
void open_in_browser(const std::string& url);

/// The HTTP server of the web view over one state source.
class WebView {
 public:
  /// Serves `source`, which must outlive this.
  explicit WebView(StateSource& source);
  /// Stops the server and joins its thread.
  ~WebView();
  WebView(const WebView&) = delete;
  WebView& operator=(const WebView&) = delete;

  /// Binds 127.0.0.1:`port` and serves on a thread of its own. `port` -1: 8080 if free, else any
  /// free port; 0: any free port. Returns the port; throws std::runtime_error naming `flag` (the
  /// command-line flag the port came from) and the port.
  int start(int port, const std::string& flag = "--port");
  /// Stops serving (idempotent).
  void stop();
  /// The URL of the page ("http://127.0.0.1:8080/").
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pursuit::tools
