// The web view on a live distributed run: `pursuit view --domain D` joins the run's random domain,
// /api/state shows every robot inside the arena, Pause from the page holds the cycle, Step advances
// it by one, and Resume goes on (both confirmed by the world's state), and headless Chromium draws the page to a PNG
// with the data area filled. Each test starts its own run, stops it, and leaves nothing in /dev/shm.
// The same page on an in-process run (`pursuit run --mode inprocess --view 0`): Pause holds, Step
// advances one cycle, Resume goes on, Stop ends the run; and watching leaves rounds.csv unchanged.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "tests/dds/process.hpp"
#include "tests/support/files.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/domains.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using pursuit::bus::testing::Child;
using pursuit::testing::http_get;
using pursuit::testing::http_post;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

// Polls `done` every 50 ms until it holds or `timeout_ms` passed; returns done().
bool wait_for(const std::function<bool()>& done, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling, not ordering
  }
  return true;
}

using StateFn = std::function<json()>;

// For `ms` milliseconds, polling, not one cycle may pass: the world is holding at `held`.
void expect_held(const StateFn& state, const json& held, int ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < until) {
    const json now = state();
    ASSERT_EQ(now["round"], held["round"]);
    ASSERT_EQ(now["cycle"], held["cycle"]) << "the cycle advanced while paused";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling interval
  }
}

// Pauses from the page, waits for the world to confirm it and for the cycle to settle, checks
// that it holds for half a second, and returns the held state in `*held`.
void pause_and_hold(int port, const StateFn& state, json* held) {
  ASSERT_EQ(http_post(port, "/api/control", R"({"command": "pause"})").status, 200);
  ASSERT_TRUE(wait_for([&] { return state()["paused"] == true; }, 10000)) << "the world never confirmed the pause";
  // A pause that landed mid-cycle lets that cycle finish: hold once two reads agree.
  ASSERT_TRUE(wait_for([&] {
    const json before = state();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // polling interval
    *held = state();
    return before["cycle"] == (*held)["cycle"] && before["round"] == (*held)["round"];
  }, 10000)) << "the cycle kept advancing after the pause was confirmed";
  expect_held(state, *held, 500);
}

// Steps from the page while paused at `held`: exactly one cycle (or the start of the next round),
// then paused again, holding there; the new state in `*stepped`.
void step_once(int port, const StateFn& state, const json& held, json* stepped) {
  ASSERT_EQ(http_post(port, "/api/control", R"({"command": "step"})").status, 200);
  ASSERT_TRUE(wait_for([&] {
    *stepped = state();
    return (*stepped)["cycle"] != held["cycle"] || (*stepped)["round"] != held["round"];
  }, 10000)) << "Step did not advance the cycle";
  EXPECT_EQ((*stepped)["paused"], true);
  if ((*stepped)["round"] == held["round"]) {
    EXPECT_EQ((*stepped)["cycle"].get<int>(), held["cycle"].get<int>() + 1) << stepped->dump();
  }
  expect_held(state, *stepped, 300);  // a second cycle after the step would show
}

class WebViewLiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = pursuit::testing::lease_domain();
    shm_before_ = pursuit::tools::domain_port_files(domain_);
    dir_ = fs::temp_directory_path() / ("pursuit-web-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string bin = PURSUIT_BIN_DIR;
    // Paced (2 ms a cycle) so that the run leaves the shared machine some CPU.
    run_ = std::make_unique<Child>(std::vector<std::string>{
        bin + "/pursuit", "run", "--rounds", "100000", "--seed", "5", "--eval-rounds", "0", "--domain",
        std::to_string(domain_), "--out", (dir_ / "run").string(), "--qtable-dir", (dir_ / "q").string(),
        "--no-progress", "--no-plot", "--set", "world.max_cycles=200", "--set", "run.sleep_ms=2"});
    view_ = std::make_unique<Child>(std::vector<std::string>{bin + "/pursuit", "view", "--domain",
                                                             std::to_string(domain_), "--port", "0"});
    const std::string line = view_->read_line(20000);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)/"))) << "view said: " << line;
    port_ = std::stoi(m[1]);
    url_ = "http://127.0.0.1:" + std::to_string(port_) + "/";
  }

  void TearDown() override {
    // Stop the run through the page, as a user would; bounded, then the guards kill what is left.
    if (port_ > 0) http_post(port_, "/api/control", R"({"command": "stop"})");
    if (run_ && run_->wait_exit(30000) == -1) ADD_FAILURE() << "pursuit run did not stop within 30 s of Stop";
    run_.reset();
    view_.reset();
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) {
      EXPECT_TRUE(shm_before_.count(f)) << "left in /dev/shm: " << f;
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  json state() {
    const auto r = http_get(port_, "/api/state");
    if (r.status != 200) return json();
    return json::parse(r.body, nullptr, false);
  }
  // Waits until the page sees every robot of the run.
  void wait_for_robots() {
    json s;
    ASSERT_TRUE(wait_for([&] { s = state(); return s.is_object() && s["robots"].size() == 4; }, 60000))
        << "no robots on /api/state within 60 s: " << s.dump() << "\n" << read(dir_ / "run" / "world.log");
  }

  int domain_ = 0;
  std::set<std::string> shm_before_;
  fs::path dir_;
  std::unique_ptr<Child> run_;
  std::unique_ptr<Child> view_;
  int port_ = 0;
  std::string url_;
};

TEST_F(WebViewLiveTest, StateShowsTheRobotsAndPauseHoldsTheCycle) {
  wait_for_robots();
  const json s = state();
  const json scene = json::parse(http_get(port_, "/api/scene").body);
  EXPECT_EQ(scene["chasers"], 3);
  const double w = scene["arena"]["width"], h = scene["arena"]["height"];
  int escapees = 0;
  for (const json& r : s["robots"]) {
    escapees += r["id"] == -1;
    EXPECT_GE(r["x"].get<double>(), 0.0) << r.dump();
    EXPECT_LE(r["x"].get<double>(), w) << r.dump();
    EXPECT_GE(r["y"].get<double>(), 0.0) << r.dump();
    EXPECT_LE(r["y"].get<double>(), h) << r.dump();
  }
  EXPECT_EQ(escapees, 1);

  const StateFn get = [this] { return state(); };
  json held;
  ASSERT_NO_FATAL_FAILURE(pause_and_hold(port_, get, &held));
  // A strategy change while paused is confirmed from the world's state too.
  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "strategy", "strategy": "random"})").status, 200);
  EXPECT_TRUE(wait_for([&] { return state()["escapee_strategy"] == "random"; }, 10000));

  // Step over DDS: one cycle (or the next round's start), still paused.
  json stepped;
  ASSERT_NO_FATAL_FAILURE(step_once(port_, get, held, &stepped));

  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "resume"})").status, 200);
  EXPECT_TRUE(wait_for([&] {
    const json now = state();
    return now["paused"] == false && (now["cycle"] != stepped["cycle"] || now["round"] != stepped["round"]);
  }, 10000)) << "the run did not go on after Resume";
}

TEST_F(WebViewLiveTest, HeadlessBrowserDrawsThePage) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "chromium is not installed (tools/setup installs it): no browser test";
  }
  wait_for_robots();
  const fs::path png = fs::current_path() / "web_view_screenshot.png";
  fs::remove(png);
  const fs::path dom = dir_ / "dom.html";
  const std::string log = (dir_ / "browser.log").string();
  // Selenium reads the page in real time and waits for the drawing with a bound (page_capture.py);
  // the 120 s outer bound only guards a driver that hangs.
  const std::string capture = std::string("timeout 120 /usr/bin/python3 ") + PURSUIT_SOURCE_DIR +
                              "/tests/web/page_capture.py " + url_ + " 4 " + png.string() + " " + dom.string() +
                              " 60 > " + log + " 2>&1";
  const int rc = std::system(capture.c_str());
  if (WIFEXITED(rc) && WEXITSTATUS(rc) == 77) GTEST_SKIP() << read(log);
  ASSERT_EQ(rc, 0) << read(log);
  ASSERT_TRUE(fs::exists(png)) << read(log);
  const std::string bytes = read(png);
  EXPECT_EQ(bytes.substr(0, 4), "\x89PNG");
  // A blank page compresses to a few kB; the arena with robots and fields is far more.
  EXPECT_GT(bytes.size(), 20000u) << "the screenshot looks empty: " << png;
  RecordProperty("screenshot", png.string());

  const std::string html = read(dom);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, std::regex("id=\"env-round\">([0-9]+)<"))) << "no round in the data area:\n" << html;
  EXPECT_GE(std::stoi(m[1]), 1);
  EXPECT_NE(html.find("class=\"badge running\""), std::string::npos) << "the page does not show the run as running";
  // The Hunter area lists the three chasers, the Runner area the escapee.
  const auto hunters = html.find("id=\"hunter-rows\"");
  const auto runner = html.find("id=\"runner-rows\"");
  ASSERT_NE(hunters, std::string::npos);
  ASSERT_NE(runner, std::string::npos);
  const std::string hunter_rows = html.substr(hunters, runner - hunters);
  const std::size_t rows = pursuit::testing::occurrences(hunter_rows, "<tr><td>");
  EXPECT_EQ(rows, 3u) << "the Hunter area must list the three chasers";
  EXPECT_NE(html.find("<tr><td>-1</td>", runner), std::string::npos) << "the Runner area must list the escapee";
}

}  // namespace

namespace {

// `pursuit run --mode inprocess --view 0`: the same page, fed from the run's LocalBus, with the
// same controls. No DDS is opened, so no domain and no /dev/shm files to clean up.
class WebViewInprocessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-web-inproc-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::vector<std::string> run_argv(const std::string& out, int64_t rounds, int sleep_ms) const {
    const std::string bin = PURSUIT_BIN_DIR;
    return {bin + "/pursuit", "run", "--mode", "inprocess", "--rounds", std::to_string(rounds), "--seed", "5",
            "--eval-rounds", "0", "--out", (dir_ / out).string(), "--qtable-dir", (dir_ / (out + "-q")).string(),
            "--no-progress", "--no-plot", "--set", "world.max_cycles=200", "--set",
            "run.sleep_ms=" + std::to_string(sleep_ms)};
  }
  // Starts a run with --view 0 (and `extra`) and reads the port it prints.
  std::unique_ptr<Child> start_watched(const std::string& out, int64_t rounds, int sleep_ms,
                                       const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = run_argv(out, rounds, sleep_ms);
    argv.insert(argv.end(), extra.begin(), extra.end());
    argv.push_back("--view");
    argv.push_back("0");
    auto run = std::make_unique<Child>(argv);
    const std::string line = run->read_line(20000);
    std::smatch m;
    if (!std::regex_search(line, m, std::regex("pursuit view: http://127\\.0\\.0\\.1:([0-9]+)/"))) {
      ADD_FAILURE() << "the run did not print its view's URL, it said: " << line;
      return run;
    }
    port_ = std::stoi(m[1]);
    return run;
  }
  json state() {
    const auto r = http_get(port_, "/api/state");
    if (r.status != 200) return json();
    return json::parse(r.body, nullptr, false);
  }

  fs::path dir_;
  int port_ = 0;
};

TEST_F(WebViewInprocessTest, PauseStepResumeAndStopFromThePage) {
  auto run = start_watched("run", 100000, 5);
  ASSERT_GT(port_, 0);
  json s;
  ASSERT_TRUE(wait_for([&] { s = state(); return s.is_object() && s["robots"].size() == 4; }, 30000))
      << "no robots on /api/state within 30 s: " << s.dump();
  EXPECT_EQ(s["source"], "in-process run");
  EXPECT_EQ(s["controllable"], true);

  const StateFn get = [this] { return state(); };
  json held;
  ASSERT_NO_FATAL_FAILURE(pause_and_hold(port_, get, &held));
  json stepped;
  ASSERT_NO_FATAL_FAILURE(step_once(port_, get, held, &stepped));

  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "sleep", "sleep_ms": 2})").status, 200);
  EXPECT_TRUE(wait_for([&] { return state()["sleep_ms"] == 2; }, 10000)) << "Sleep Time not confirmed while paused";
  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "resume"})").status, 200);
  EXPECT_TRUE(wait_for([&] {
    const json now = state();
    return now["paused"] == false && (now["cycle"] != stepped["cycle"] || now["round"] != stepped["round"]);
  }, 10000)) << "the run did not go on after Resume";

  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "stop"})").status, 200);
  EXPECT_EQ(run->wait_exit(30000), 0) << "pursuit run did not end cleanly within 30 s of Stop";
  EXPECT_TRUE(fs::exists(dir_ / "run" / "summary.json"));
}

// The paper's window starts on Run: started paused, the run shows the arena held before round 1,
// and Run on the page plays the rounds an unpaused run plays.
TEST_F(WebViewInprocessTest, AStartPausedRunBeginsOnRunFromThePage) {
  Child plain(run_argv("plain", 15, 0));
  ASSERT_EQ(plain.wait_exit(120000), 0);
  auto run = start_watched("paused", 15, 0, {"--set", "run.start_paused=true"});
  ASSERT_GT(port_, 0);
  json s;
  ASSERT_TRUE(wait_for([&] { s = state(); return s.is_object() && s["paused"] == true; }, 30000))
      << "the page never showed the run held: " << s.dump();
  EXPECT_EQ(s["round"], 0) << s.dump();
  EXPECT_FALSE(fs::exists(dir_ / "paused" / "summary.json"));
  ASSERT_EQ(http_post(port_, "/api/control", R"({"command": "run"})").status, 200);
  ASSERT_EQ(run->wait_exit(120000), 0) << "the run did not play to its end after Run";
  EXPECT_EQ(read(dir_ / "paused" / "rounds.csv"), read(dir_ / "plain" / "rounds.csv"))
      << "a run started paused plays other rounds";
}

TEST_F(WebViewInprocessTest, WatchingDoesNotChangeTheResults) {
  Child plain(run_argv("plain", 15, 0));
  ASSERT_EQ(plain.wait_exit(120000), 0);
  auto watched = start_watched("watched", 15, 0);
  ASSERT_GT(port_, 0);
  ASSERT_EQ(watched->wait_exit(120000), 0);
  const std::string a = read(dir_ / "plain" / "rounds.csv");
  const std::string b = read(dir_ / "watched" / "rounds.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "rounds.csv changed because a view watched the run";
}

}  // namespace
