// The web view's server and its state JSON, over a fake state source: every page and endpoint
// answers, bad input (huge headers, bad methods, unknown paths, malformed or oversized bodies)
// gets a clear 4xx and never ends the server, and the board keeps trails and captures right.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "tests/support/http_client.hpp"
#include "tools/state_source.hpp"
#include "tools/web_view.hpp"

namespace pursuit::tools {
namespace {

using nlohmann::json;
using pursuit::testing::http_get;
using pursuit::testing::http_post;
using pursuit::testing::http_raw;

constexpr uint64_t kExperiment = 0x1234;

ViewScene scene() {
  ViewScene s;
  s.experiment_id = kExperiment;
  s.obstacles.push_back(bus::Rect{270, 270, 60, 60});
  s.chasers = 3;
  s.far_range = 200;
  s.near_range = 50;
  return s;
}

bus::WorldState state(uint32_t round, uint32_t cycle) {
  bus::WorldState s;
  s.experiment_id = kExperiment;
  s.round = round;
  s.cycle = cycle;
  s.robot_count = 4;
  for (int i = 0; i < 4; ++i) {
    s.robots[static_cast<std::size_t>(i)] = bus::RobotPose{i == 0 ? bus::kEscapeeId : i, bus::Pose{100.0 * (i + 1), 50.0 + cycle, 0.5}};
  }
  s.rounds_done = round - 1;
  s.captures = 1;
  return s;
}

// A state source that shows a fixed snapshot and records what the page sent.
class FakeSource : public StateSource {
 public:
  ViewSnapshot snapshot() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return view;
  }
  bool send(const bus::Control& c, std::string* why) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!view.joined) {
      *why = "not joined";
      return false;
    }
    controls.push_back(c);
    return true;
  }
  bool send(const bus::HumanInput& in, std::string* why) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!view.joined) {
      *why = "not joined";
      return false;
    }
    inputs.push_back(in);
    return true;
  }
  ViewSnapshot view;
  std::vector<bus::Control> controls;
  std::vector<bus::HumanInput> inputs;

 private:
  mutable std::mutex mutex_;
};

class WebViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ViewBoard board("domain 7");
    board.join(scene());
    board.on_state(state(3, 10));
    source_.view = board.snapshot();
    source_.view.controllable = true;
    port_ = web_.start(0);
    ASSERT_GT(port_, 0);
  }
  // The server still answers after whatever a test sent it.
  void expect_alive() {
    const auto r = http_get(port_, "/api/state");
    ASSERT_EQ(r.status, 200) << "the server stopped answering";
    EXPECT_EQ(json::parse(r.body)["round"], 3);
  }
  FakeSource source_;
  WebView web_{source_};
  int port_ = 0;
};

TEST_F(WebViewTest, ServesThePageFromTheBinary) {
  const auto page = http_get(port_, "/");
  ASSERT_EQ(page.status, 200);
  EXPECT_NE(page.headers.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("<canvas id=\"arena\""), std::string::npos);
  EXPECT_NE(page.body.find("env-round"), std::string::npos);
  EXPECT_EQ(page.body.find("http://"), std::string::npos) << "the page must load nothing from the network";
  const auto js = http_get(port_, "/view.js");
  ASSERT_EQ(js.status, 200);
  EXPECT_NE(js.headers.find("text/javascript"), std::string::npos);
  EXPECT_NE(js.body.find("/api/state"), std::string::npos);
  EXPECT_EQ(http_get(port_, "/view.css").status, 200);
}

TEST_F(WebViewTest, StateAndSceneAreJson) {
  const json s = json::parse(http_get(port_, "/api/state").body);
  EXPECT_EQ(s["round"], 3);
  EXPECT_EQ(s["cycle"], 10);
  EXPECT_EQ(s["paused"], false);
  ASSERT_EQ(s["robots"].size(), 4u);
  EXPECT_EQ(s["robots"][0]["id"], -1);
  EXPECT_EQ(s["robots"][0]["role"], "escapee");
  EXPECT_DOUBLE_EQ(s["robots"][2]["x"].get<double>(), 300.0);
  EXPECT_EQ(s["trails"].size(), 4u);
  const json c = json::parse(http_get(port_, "/api/scene").body);
  EXPECT_EQ(c["arena"]["width"], 600.0);
  ASSERT_EQ(c["obstacles"].size(), 1u);
  EXPECT_EQ(c["obstacles"][0]["width"], 60.0);
  EXPECT_EQ(c["far_range"], 200.0);
}

TEST_F(WebViewTest, ControlsReachTheSource) {
  EXPECT_EQ(http_post(port_, "/api/control", R"({"command": "pause"})").status, 200);
  EXPECT_EQ(http_post(port_, "/api/control", R"({"command": "strategy", "strategy": "human"})").status, 200);
  EXPECT_EQ(http_post(port_, "/api/control", R"({"command": "sleep", "sleep_ms": 40})").status, 200);
  EXPECT_EQ(http_post(port_, "/api/human", R"({"keys": ["up", "left"]})").status, 200);
  ASSERT_EQ(source_.controls.size(), 3u);
  EXPECT_EQ(source_.controls[0].command, bus::Command::kPause);
  EXPECT_EQ(source_.controls[1].strategy, bus::EscapeeStrategy::kHuman);
  EXPECT_EQ(source_.controls[2].sleep_ms, 40u);
  ASSERT_EQ(source_.inputs.size(), 1u);
  EXPECT_EQ(source_.inputs[0].keys, bus::kKeyUp | bus::kKeyLeft);
}

TEST_F(WebViewTest, UnknownPathIs404) {
  EXPECT_EQ(http_get(port_, "/nope").status, 404);
  EXPECT_EQ(http_get(port_, "/../../etc/passwd").status, 404);
  EXPECT_EQ(http_get(port_, "/api/nope").status, 404);
  EXPECT_EQ(http_post(port_, "/api/state", "{}").status, 404);
  EXPECT_NE(http_get(port_, "/nope").body.find("not found"), std::string::npos);
  expect_alive();
}

TEST_F(WebViewTest, BadMethodOrRequestLineIsRejected) {
  for (const std::string raw : {"BREW / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
                                "DELETE /api/state HTTP/1.1\r\nConnection: close\r\n\r\n",
                                "GET\r\n\r\n", "\x01\x02\x03\xff\r\n\r\n", "GET / HTTP/9.9\r\n\r\n"}) {
    const auto r = http_raw(port_, raw, 3000);
    EXPECT_TRUE(r.status == 0 || (r.status >= 400 && r.status < 500)) << "status " << r.status << " for " << raw;
  }
  expect_alive();
}

TEST_F(WebViewTest, HugeHeadersAreRejected) {
  const std::string huge(200'000, 'a');
  auto r = http_raw(port_, "GET /api/state HTTP/1.1\r\nX-Big: " + huge + "\r\n\r\n", 5000);
  EXPECT_TRUE(r.status == 0 || r.status >= 400) << r.status;
  std::string many = "GET /api/state HTTP/1.1\r\n";
  for (int i = 0; i < 5000; ++i) many += "X-" + std::to_string(i) + ": v\r\n";
  r = http_raw(port_, many + "\r\n", 5000);
  EXPECT_TRUE(r.status == 0 || r.status >= 400) << r.status;
  r = http_raw(port_, "GET /" + huge + " HTTP/1.1\r\n\r\n", 5000);
  EXPECT_TRUE(r.status == 0 || r.status >= 400) << r.status;
  expect_alive();
}

// Bytes that are not UTF-8 in a path or a command word are an answer, not an abort of the server
// (and with it of an in-process run): nlohmann's dump() threw on them in the error handler.
TEST_F(WebViewTest, NonUtf8PathsAndWordsAreAnsweredAndTheServerLives) {
  EXPECT_EQ(http_get(port_, "/%FF").status, 404);
  std::string accents = "/";
  for (int i = 0; i < 45; ++i) accents += "\xc3\xa9";  // cut mid-character by the 80-byte limit
  EXPECT_EQ(http_get(port_, accents).status, 404);
  const int bare = http_raw(port_, "GET %FF HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", 3000).status;
  EXPECT_TRUE(bare == 400 || bare == 404) << bare;
  std::string word = "{\"command\": \"";
  for (int i = 0; i < 30; ++i) word += "\xc3\xa9";
  EXPECT_EQ(http_post(port_, "/api/control", word + "\"}").status, 400);
  expect_alive();
}

// Only this machine's page may read or steer: a rebound DNS name (Host), a cross-site form or
// no-cors fetch (a POST that is not application/json, or another Origin) are refused, and the
// run's controls never see them.
TEST_F(WebViewTest, RequestsFromOtherSitesAreRefused) {
  auto post = [&](const std::string& headers) {
    const std::string body = R"({"command": "stop"})";
    return http_raw(port_, "POST /api/control HTTP/1.1\r\n" + headers + "Content-Length: " +
                               std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body,
                    3000);
  };
  EXPECT_EQ(post("Host: 127.0.0.1\r\nContent-Type: text/plain;charset=UTF-8\r\n").status, 415);
  EXPECT_EQ(post("Host: 127.0.0.1\r\n").status, 415);
  EXPECT_EQ(post("Host: 127.0.0.1\r\nContent-Type: application/json\r\nOrigin: http://evil.example\r\n").status, 403);
  EXPECT_EQ(post("Host: evil.example:8080\r\nContent-Type: application/json\r\n").status, 403);
  EXPECT_EQ(http_raw(port_, "GET /api/state HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n", 3000).status,
            403);
  EXPECT_TRUE(source_.controls.empty());
  // This machine's page, by either name.
  EXPECT_EQ(post("Host: localhost:" + std::to_string(port_) + "\r\nContent-Type: application/json\r\nOrigin: http://"
                 "localhost:" + std::to_string(port_) + "\r\n").status,
            200);
  EXPECT_EQ(post("Host: 127.0.0.1:" + std::to_string(port_) + "\r\nContent-Type: application/json; charset=utf-8\r\n"
                 "Origin: http://127.0.0.1:" + std::to_string(port_) + "\r\n").status,
            200);
  EXPECT_EQ(source_.controls.size(), 2u);
  expect_alive();
}

TEST(RequestRefusalTest, NamesWhatIsRefused) {
  EXPECT_EQ(request_refusal("GET", "127.0.0.1:5", "", ""), "");
  EXPECT_EQ(request_refusal("GET", "", "", ""), "");  // HTTP/1.0 without Host
  EXPECT_EQ(request_refusal("GET", "[::1]:5", "", ""), "");
  EXPECT_EQ(request_refusal("GET", "LocalHost", "", ""), "");
  EXPECT_EQ(request_refusal("GET", "localhost.evil.example", "", ""),
            "Host localhost.evil.example: this page answers only as 127.0.0.1 or localhost");
  EXPECT_EQ(request_refusal("POST", "127.0.0.1", "", "text/plain"), "a POST body must be Content-Type: application/json");
  EXPECT_EQ(request_refusal("POST", "127.0.0.1", "null", "application/json"),
            "Origin null: controls are taken only from this machine's page");
  EXPECT_EQ(request_refusal("POST", "127.0.0.1", "https://127.0.0.1.evil.example", "application/json"),
            "Origin https://127.0.0.1.evil.example: controls are taken only from this machine's page");
  EXPECT_EQ(request_refusal("POST", "127.0.0.1", "http://127.0.0.1:9", "Application/JSON"), "");
}

TEST_F(WebViewTest, MalformedPostIs400) {
  for (const std::string body : {"", "garbage", "[]", "{\"command\": 5}", "{\"command\": \"fly\"}",
                                 "{\"command\": \"strategy\"}", "{\"command\": \"strategy\", \"strategy\": \"fast\"}",
                                 "{\"command\": \"sleep\", \"sleep_ms\": -1}", "{\"command\": \"sleep\", \"sleep_ms\": 60001}",
                                 "{\"command\": \"sleep\", \"sleep_ms\": 1.5}", "{\"command\": \"sleep\", \"sleep_ms\": \"9\"}",
                                 "{\"command\": \"pause\"", "\xff\xfe"}) {
    const auto r = http_post(port_, "/api/control", body);
    EXPECT_EQ(r.status, 400) << body;
    EXPECT_NE(r.body.find("\"error\""), std::string::npos) << body;
  }
  for (const std::string body : {"", "{}", "{\"keys\": \"up\"}", "{\"keys\": [\"jump\"]}", "{\"keys\": [1]}"}) {
    EXPECT_EQ(http_post(port_, "/api/human", body).status, 400) << body;
  }
  EXPECT_TRUE(source_.controls.empty());
  EXPECT_TRUE(source_.inputs.empty());
  expect_alive();
}

TEST_F(WebViewTest, OversizedOrShortBodyIsRejected) {
  const std::string big = "{\"command\": \"pause\", \"pad\": \"" + std::string(kMaxBody * 4, 'x') + "\"}";
  EXPECT_EQ(http_post(port_, "/api/control", big).status, 413);
  // A Content-Length larger than what is sent: the server times the client out, never hangs.
  const auto r = http_raw(port_, "POST /api/control HTTP/1.1\r\nContent-Length: 100\r\n\r\n{\"comm", 3000);
  EXPECT_TRUE(r.status == 0 || r.status >= 400) << r.status;
  EXPECT_TRUE(http_raw(port_, "POST /api/control HTTP/1.1\r\nContent-Length: -5\r\n\r\n", 3000).status != 200);
  EXPECT_TRUE(source_.controls.empty());
  expect_alive();
}

TEST_F(WebViewTest, ControlsBeforeJoiningAre409) {
  source_.view.joined = false;
  const auto r = http_post(port_, "/api/control", R"({"command": "pause"})");
  EXPECT_EQ(r.status, 409);
  EXPECT_NE(r.body.find("not joined"), std::string::npos);
}

TEST(WebViewPortTest, APortInUseIsAClearError) {
  FakeSource source;
  WebView first(source);
  const int port = first.start(0);
  WebView second(source);
  try {
    second.start(port);
    FAIL() << "two views on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(port)), std::string::npos) << e.what();
  }
}

TEST(StateJsonTest, NoStateYetAndBadNumbers) {
  ViewSnapshot v;
  v.source = "domain 3";
  json j = json::parse(state_json(v));
  EXPECT_EQ(j["joined"], false);
  EXPECT_EQ(j["round"], 0);
  EXPECT_TRUE(j["robots"].empty());
  // A NaN pose from the wire becomes null, never invalid JSON.
  bus::WorldState s = state(1, 0);
  s.robots[1].pose.x = std::numeric_limits<double>::quiet_NaN();
  s.robots[2].pose.y = std::numeric_limits<double>::infinity();
  s.robot_count = 200;  // more than the array holds: clamped
  v.state = s;
  j = json::parse(state_json(v));
  EXPECT_EQ(j["robots"].size(), static_cast<std::size_t>(bus::kMaxRobots));
  EXPECT_TRUE(j["robots"][1]["x"].is_null());
  EXPECT_TRUE(j["robots"][2]["y"].is_null());
}

TEST(ViewBoardTest, KeepsOnlyItsExperimentTrailsAndCaptures) {
  ViewBoard board("domain 1");
  board.on_state(state(1, 0));
  EXPECT_FALSE(board.snapshot().state) << "nothing counts before the experiment is known";
  board.join(scene());
  bus::WorldState other = state(1, 0);
  other.experiment_id = kExperiment + 1;
  board.on_state(other);
  EXPECT_FALSE(board.snapshot().state) << "another experiment's state was taken";
  for (uint32_t c = 0; c < ViewBoard::kTrailLength + 20; ++c) board.on_state(state(1, c));
  ViewSnapshot v = board.snapshot();
  ASSERT_EQ(v.trails.size(), 4u);
  EXPECT_EQ(v.trails[0].size(), ViewBoard::kTrailLength);
  EXPECT_DOUBLE_EQ(v.trails[0].back().second, 50.0 + ViewBoard::kTrailLength + 19);
  board.on_state(state(2, 0));
  EXPECT_EQ(board.snapshot().trails[0].size(), 1u) << "a new round starts new trails";
  bus::RoundResult r;
  r.experiment_id = kExperiment;
  r.round = 2;
  r.captured = true;
  r.captor = 3;
  board.on_round(r);
  v = board.snapshot();
  ASSERT_TRUE(v.last_capture);
  EXPECT_EQ(v.last_capture->captor, 3);
  EXPECT_DOUBLE_EQ(v.last_capture->x, 100.0) << "the mark is at the escapee";
  EXPECT_FALSE(v.finished);
  r.last = true;
  board.on_round(r);
  EXPECT_TRUE(board.finished());
  bus::WorldState bad = state(2, 1);
  bad.robot_count = 250;
  board.on_state(bad);
  EXPECT_EQ(board.snapshot().state->cycle, 0u) << "a state with too many robots was taken";
}

TEST(ParseControlTest, EveryCommandOfPursuitCtl) {
  bus::Control c;
  std::string why;
  const std::pair<const char*, bus::Command> cases[] = {
      {"run", bus::Command::kRun}, {"stop", bus::Command::kStop}, {"pause", bus::Command::kPause},
      {"resume", bus::Command::kResume}, {"save", bus::Command::kSave}, {"step", bus::Command::kStep}};
  for (const auto& [name, command] : cases) {
    ASSERT_TRUE(parse_control_request(json{{"command", name}}.dump(), &c, &why)) << name << ": " << why;
    EXPECT_EQ(c.command, command);
  }
  ASSERT_TRUE(parse_control_request(R"({"command": "strategy", "strategy": "random"})", &c, &why));
  EXPECT_EQ(c.command, bus::Command::kEscapeeStrategy);
  EXPECT_EQ(c.strategy, bus::EscapeeStrategy::kRandom);
  ASSERT_TRUE(parse_control_request(R"({"command": "sleep", "sleep_ms": 0})", &c, &why));
  EXPECT_EQ(c.sleep_ms, 0u);
  EXPECT_FALSE(parse_control_request(R"({"command": ")" + std::string(100000, 'z') + "\"}", &c, &why));
  EXPECT_LT(why.size(), 200u) << "the error must stay one short line";
}

}  // namespace
}  // namespace pursuit::tools
