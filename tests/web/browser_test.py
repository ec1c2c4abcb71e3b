#!/usr/bin/python3
"""The web view in a real browser: Debian's headless Chromium driven by Selenium (python3-selenium,
chromium-driver). Each test starts its own pursuit process, waits for conditions with bounds (never
sleeps for ordering), and leaves its screenshots in the working folder (build/*/tests/web).

  WebBrowserTest.InprocessPageDrawsAndObeysTheButtons  an in-process run with --view: the canvas draws
      every robot of /api/state where it is; Pause, Step, Resume clicked on the page; the escapee
      switched to human and turned with the arrow key; Stop ends the run with exit code 0.
  WebBrowserTest.ReplayPagePlaysStepsScrubsAndJumps    pursuit replay on a recorded run: the replay
      bar replaces the controls; Step, Back, the scrub bar, Play, Pause, next capture, another round.
  WebBrowserTest.GifExportDecodesToTheRecordedRound    pursuit replay --export: a GIF that Pillow
      decodes to one frame per recorded cycle, each robot drawn in its colour where it was.

Usage: browser_test.py BIN_DIR [TestClass.test_name]
"""

import atexit
import json
import math
import os
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

BIN = None


def wait_for(cond, timeout, what):
    """Polls cond() every 50 ms until it is truthy; fails naming `what` after `timeout` s."""
    end = time.monotonic() + timeout
    while True:
        v = cond()
        if v:
            return v
        if time.monotonic() > end:
            raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))
        time.sleep(0.05)  # polling interval, not ordering


def settled(read, timeout, what):
    """Waits until two reads 200 ms apart agree (a paused cycle has stopped moving); returns it."""
    def agree():
        a = read()
        time.sleep(0.2)  # the interval between the two reads, polled by wait_for
        b = read()
        return b if a == b else None
    return wait_for(agree, timeout, what)


def get_json(port, path):
    with urllib.request.urlopen("http://127.0.0.1:%d%s" % (port, path), timeout=5) as r:
        return json.loads(r.read())


def post_json(port, path, body):
    req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), data=json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"}, method="POST")
    with urllib.request.urlopen(req, timeout=5) as r:
        return json.loads(r.read())


def start(argv, log):
    """Starts argv with stdout to a pipe, returns (process, port) once it printed its URL."""
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=open(log, "w"), text=True)
    line = p.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:([0-9]+)/", line)
    if not m:
        p.kill()
        raise AssertionError("%s printed no URL: %r (see %s)" % (argv[1], line, log))
    return p, int(m.group(1))


def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    # A profile of its own, removed when this process ends: left to the driver, every session left
    # a /tmp/org.chromium.Chromium.* folder behind.
    profile = tempfile.mkdtemp(prefix="pursuit-chromium-")
    atexit.register(shutil.rmtree, profile, True)
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,900",
              "--disable-dev-shm-usage", "--user-data-dir=" + profile):
        opts.add_argument(a)
    # The driver from Debian's chromium-driver: nothing is downloaded.
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def missing_browser(modules=("selenium",)):
    """Why the browser tests cannot run here (a Python module or the driver missing), or None."""
    import importlib
    for m in modules:
        try:
            importlib.import_module(m)
        except ImportError as e:
            return "%s (tools/setup installs python3-selenium, python3-pil, chromium-driver)" % e
    if not os.path.exists("/usr/bin/chromedriver"):
        return "no /usr/bin/chromedriver (tools/setup installs chromium-driver)"
    return None


def hex_rgb(h):
    h = h.lstrip("#")
    return tuple(int(h[i:i + 2], 16) for i in (0, 2, 4))


# Samples the canvas on a ring inside each drawn robot and returns, per robot, how many of the 12
# samples have the robot's colour (the centre holds its id, the heading line crosses the rim).
RING_JS = """
const c = document.getElementById('arena').getContext('2d');
return window.pursuitDrawn.robots.map((r) => {
  let hits = 0;
  for (let k = 0; k < 12; k++) {
    const a = 2 * Math.PI * k / 12;
    const d = c.getImageData(Math.round(r.canvasX + Math.cos(a) * r.radius * 0.7),
                             Math.round(r.canvasY + Math.sin(a) * r.radius * 0.7), 1, 1).data;
    const want = [1, 3, 5].map((i) => parseInt(r.colour.substr(i, 2), 16));
    if (Math.abs(d[0] - want[0]) + Math.abs(d[1] - want[1]) + Math.abs(d[2] - want[2]) < 12) hits++;
  }
  return {id: r.id, x: r.x, y: r.y, hits: hits};
});
"""


# Installed before the page's own script: every poll's reply (GET /api/state) is held 400 ms after
# the server answered it, and every draw's cycle is kept in order, so a test can seek while a poll
# holds an older frame and see whether the page ever draws that frame after the seek's.
HELD_POLLS_JS = """
window.pursuitDrawnCycles = [];
let drawnNow = null;
Object.defineProperty(window, 'pursuitDrawn', { configurable: true, get: () => drawnNow,
  set: (v) => { drawnNow = v; window.pursuitDrawnCycles.push(v.cycle); } });
window.pollsHeld = 0;
window.pollsAnswered = 0;
const realFetch = window.fetch.bind(window);
window.fetch = async (url, opts) => {
  if (String(url) !== '/api/state') return realFetch(url, opts);
  const res = await realFetch(url, opts);
  const body = await res.text();
  window.pollsHeld++;
  await new Promise((done) => setTimeout(done, 400));
  window.pollsHeld--;
  window.pollsAnswered++;
  return new Response(body, { status: res.status, headers: res.headers });
};
"""


class WebBrowserTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pursuit-browser-")
        self.procs = []
        self.driver = None

    def tearDown(self):
        if self.driver:
            self.driver.quit()
        for p in self.procs:
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        ok = all(e is None for _, e in getattr(self._outcome, "errors", [])) if hasattr(self._outcome, "errors") else True
        if ok:
            shutil.rmtree(self.dir, ignore_errors=True)

    def run_args(self, name, rounds, *extra):
        out = os.path.join(self.dir, name)
        return [BIN + "/pursuit", "run", "--mode", "inprocess", "--rounds", str(rounds), "--seed", "5",
                "--eval-rounds", "0", "--out", out, "--qtable-dir", out + "-q", "--no-progress", "--no-plot",
                *extra]

    def expect_drawn_as_state(self, port):
        """Paused (or replay-held): the canvas shows exactly /api/state's robots, each in its colour."""
        s = get_json(port, "/api/state")
        drawn = wait_for(lambda: (lambda d: d if d and d["cycle"] == s["cycle"] and d["round"] == s["round"] else None)(
            self.driver.execute_script("return window.pursuitDrawn || null;")), 10, "the page to draw the held cycle")
        self.assertEqual(len(drawn["robots"]), len(s["robots"]))
        rings = self.driver.execute_script(RING_JS)
        by_id = {r["id"]: r for r in s["robots"]}
        for r in rings:
            self.assertIn(r["id"], by_id)
            self.assertAlmostEqual(r["x"], by_id[r["id"]]["x"], places=6)
            self.assertAlmostEqual(r["y"], by_id[r["id"]]["y"], places=6)
            self.assertGreaterEqual(r["hits"], 7, "robot %d is not drawn where /api/state has it: %r" % (r["id"], r))

    def click(self, css):
        from selenium.webdriver.common.by import By
        self.driver.find_element(By.CSS_SELECTOR, css).click()

    def text(self, element_id):
        from selenium.webdriver.common.by import By
        return self.driver.find_element(By.ID, element_id).text

    def test_inprocess_page_draws_and_obeys_the_buttons(self):
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.keys import Keys
        from selenium.webdriver.support.ui import Select
        from selenium.webdriver.common.by import By
        p, port = start(self.run_args("run", 100000, "--set", "world.max_cycles=1000", "--set", "run.sleep_ms=5",
                                      "--record", "none", "--view", "0"), os.path.join(self.dir, "run.log"))
        self.procs.append(p)
        self.driver = browser()
        self.driver.get("http://127.0.0.1:%d/" % port)
        wait_for(lambda: self.driver.execute_script(
            "return window.pursuitDrawn && window.pursuitDrawn.robots.length === 4"), 30, "four robots on the canvas")
        self.assertFalse(self.driver.find_element(By.ID, "replay-bar").is_displayed(), "a live run has no replay bar")
        self.assertTrue(self.driver.find_element(By.ID, "controls").is_displayed())

        # Pause from the page: confirmed by the world, and the cycle holds.
        self.click('button[data-command="pause"]')
        wait_for(lambda: self.text("run-state") == "paused", 10, "the badge to say paused")
        def round_cycle():
            s = get_json(port, "/api/state")
            return {"round": s["round"], "cycle": s["cycle"]}
        held = settled(round_cycle, 10, "the cycle to hold")
        self.expect_drawn_as_state(port)
        self.driver.save_screenshot("browser_inprocess_paused.png")

        # Step: exactly one cycle (or the next round's start), still paused, shown on the page.
        self.click('button[data-command="step"]')
        stepped = wait_for(lambda: (lambda s: s if (s["cycle"], s["round"]) != (held["cycle"], held["round"]) else None)(
            get_json(port, "/api/state")), 10, "Step to advance the cycle")
        if stepped["round"] == held["round"]:
            self.assertEqual(stepped["cycle"], held["cycle"] + 1)
        self.assertTrue(stepped["paused"])
        wait_for(lambda: self.text("env-cycle") == str(stepped["cycle"]), 10, "the page to show the stepped cycle")

        # Resume: the run goes on.
        self.click('button[data-command="resume"]')
        wait_for(lambda: (lambda s: not s["paused"] and s["cycle"] != stepped["cycle"])(get_json(port, "/api/state")),
                 10, "the run to go on after Resume")

        # The escapee under human control, steered with the arrow keys in the browser.
        Select(self.driver.find_element(By.ID, "strategy")).select_by_value("human")
        wait_for(lambda: get_json(port, "/api/state")["escapee_strategy"] == "human", 10, "the world to confirm human")
        # The page sends keys only once its own state shows human control.
        wait_for(lambda: self.text("env-strategy") == "human", 10, "the page to show human control")
        body = self.driver.find_element(By.TAG_NAME, "body")

        def escapee(s):
            return next(r for r in s["robots"] if r["id"] == -1)

        # ArrowLeft turns it in place, which shows even against a wall (ArrowUp there moves nothing).
        moved = False
        tries = []
        for _ in range(3):  # a round may end (a capture) while the key is held: try again
            before = get_json(port, "/api/state")
            ActionChains(self.driver).key_down(Keys.ARROW_LEFT, body).perform()
            try:
                after = wait_for(lambda: (lambda s: s if s["round"] != before["round"] or abs(math.remainder(
                    escapee(s)["heading"] - escapee(before)["heading"], 2 * math.pi)) > 0.3 else None)(
                    get_json(port, "/api/state")), 15, "the escapee to turn on ArrowLeft")
            finally:
                ActionChains(self.driver).key_up(Keys.ARROW_LEFT, body).perform()
            tries.append((before["round"], before["cycle"], escapee(before)["heading"], after["round"], after["cycle"],
                          escapee(after)["heading"]))
            if after["round"] == before["round"]:
                e0, e1 = escapee(before), escapee(after)
                self.assertAlmostEqual(e1["x"], e0["x"], delta=1e-6, msg="turning in place does not move it")
                moved = True
                break
        self.assertTrue(moved, "the escapee never turned under the arrow key within one round: %r" % tries)
        self.driver.save_screenshot("browser_inprocess_human.png")

        # Stop from the page ends the run cleanly.
        self.click('button[data-command="stop"]')
        self.assertEqual(p.wait(timeout=60), 0)

    def recorded_run(self, rounds=4):
        out = os.path.join(self.dir, "rec")
        r = subprocess.run(self.run_args("rec", rounds, "--record", "all", "--set", "world.max_cycles=300"),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        return out

    def test_replay_page_never_draws_an_older_frame_after_a_seek(self):
        out = self.recorded_run(2)
        p, port = start([BIN + "/pursuit", "replay", out, "--port", "0"], os.path.join(self.dir, "replay.log"))
        self.procs.append(p)
        self.driver = browser()
        self.driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": HELD_POLLS_JS})
        self.driver.get("http://127.0.0.1:%d/" % port)
        wait_for(lambda: self.driver.execute_script("return window.pursuitDrawn && window.pursuitDrawn.cycle === 0;"),
                 20, "the page to draw frame 0")
        # Seek while a poll holds frame 0 (answered by the server, not yet seen by the page).
        answered = wait_for(lambda: self.driver.execute_script(
            "if (window.pollsHeld === 0) return null;"
            "const s = document.getElementById('replay-scrub'); s.value = 50; s.dispatchEvent(new Event('input'));"
            "return {answered: window.pollsAnswered, drawn: window.pursuitDrawnCycles.length};"), 10,
            "a poll to be held")
        self.assertEqual(get_json(port, "/api/state")["replay"]["frame"], 50)
        # The held poll and one sent after the seek have both come back.
        wait_for(lambda: self.driver.execute_script("return window.pollsAnswered;") >= answered["answered"] + 2, 10,
                 "two polls to come back after the seek")
        after = self.driver.execute_script("return window.pursuitDrawnCycles;")[answered["drawn"]:]
        self.assertIn(50, after, "the seek was drawn")
        first = after.index(50)
        self.assertEqual(after[first:], [50] * (len(after) - first),
                         "after drawing the seek's frame the page drew another: %r" % after)
        self.expect_drawn_as_state(port)

    def test_replay_page_plays_steps_scrubs_and_jumps(self):
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import Select
        out = self.recorded_run(6)
        db = sqlite3.connect(os.path.join(out, "recording.sqlite"))
        rounds = db.execute("SELECT round, captured, cycles FROM rounds ORDER BY round").fetchall()
        self.assertEqual(len(rounds), 6)
        p, port = start([BIN + "/pursuit", "replay", out, "--port", "0"], os.path.join(self.dir, "replay.log"))
        self.procs.append(p)
        self.driver = browser()
        self.driver.get("http://127.0.0.1:%d/" % port)
        wait_for(lambda: self.driver.find_element(By.ID, "replay-bar").is_displayed(), 10, "the replay bar")
        self.assertFalse(self.driver.find_element(By.ID, "controls").is_displayed(), "a replay shows no run controls")
        self.expect_drawn_as_state(port)

        def frame():
            return get_json(port, "/api/state")["replay"]["frame"]

        self.click("#replay-step")
        wait_for(lambda: frame() == 1, 5, "Step to show frame 1")
        self.click("#replay-back")
        wait_for(lambda: frame() == 0, 5, "Back to show frame 0")
        # Scrub to cycle 50 as a user drags the bar.
        self.driver.execute_script(
            "const s = document.getElementById('replay-scrub'); s.value = 50; s.dispatchEvent(new Event('input'));")
        wait_for(lambda: frame() == 50, 5, "the scrub bar to seek frame 50")
        self.assertEqual(get_json(port, "/api/state")["cycle"], 50)
        self.expect_drawn_as_state(port)
        self.driver.save_screenshot("browser_replay_frame50.png")
        # Play goes on with the clock; Pause holds.
        self.click("#replay-play")
        wait_for(lambda: frame() > 55, 10, "Play to advance")
        self.click("#replay-pause")
        a = frame()
        b = settled(frame, 5, "Pause to hold")
        self.assertGreaterEqual(b, a)
        self.assertFalse(get_json(port, "/api/state")["replay"]["playing"], "Pause stops the playhead")
        self.assertEqual(frame(), b, "a paused replay holds its frame")
        # The next capture: the final frame of the first captured round from here.
        captured = [r for r in rounds if r[1]]
        if captured:
            self.click("#replay-capture")
            want = captured[0]
            wait_for(lambda: (lambda s: s["round"] == want[0] and s["replay"]["frame"] == want[2])(get_json(port, "/api/state")),
                     5, "next capture to show round %d's capture" % want[0])
            s = get_json(port, "/api/state")
            self.assertEqual(s["last_capture"]["round"], want[0])
        # Another round from the list.
        last = rounds[-1][0]
        Select(self.driver.find_element(By.ID, "replay-round")).select_by_value(str(last))
        wait_for(lambda: get_json(port, "/api/state")["round"] == last, 5, "the round list to switch rounds")
        self.assertEqual(get_json(port, "/api/state")["replay"]["frames"], rounds[-1][2] + 1)
        self.driver.save_screenshot("browser_replay.png")

    def test_gif_export_decodes_to_the_recorded_round(self):
        from PIL import Image
        out = self.recorded_run(2)
        db = sqlite3.connect(os.path.join(out, "recording.sqlite"))
        rnd, cycles = db.execute("SELECT round, cycles FROM rounds ORDER BY round LIMIT 1").fetchone()
        gif = os.path.join(self.dir, "round.gif")
        r = subprocess.run([BIN + "/pursuit", "replay", out, "--round", str(rnd), "--export", gif, "--width", "480"],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        shutil.copy(gif, "replay_export.gif")
        im = Image.open(gif)
        self.assertEqual(im.format, "GIF")
        self.assertEqual(im.n_frames, cycles + 1, "one frame per recorded cycle, the final one included")
        config = dict(db.execute("SELECT key, value FROM meta"))["config"]
        aw = float(re.search(r"arena_width = ([0-9.]+)", config).group(1))
        ah = float(re.search(r"arena_height = ([0-9.]+)", config).group(1))
        radius = float(re.search(r"robot_radius = ([0-9.]+)", config).group(1))
        s = (480 - 12) / aw
        self.assertEqual(im.size, (480, round(ah * s) + 12 + 16))
        palette = {-1: (198, 40, 40), 1: (21, 101, 192), 2: (46, 125, 50), 3: (106, 27, 154)}
        for k in (0, cycles // 2, cycles):
            im.seek(k)
            rgb = im.convert("RGB")
            for robot, x, y in db.execute("SELECT robot, x, y FROM robots WHERE round = ? AND cycle = ?", (rnd, k)):
                cx, cy = 6 + x * s, 16 + 6 + (ah - y) * s
                rad = max(3.0, radius * s)
                hits = 0
                for j in range(12):
                    a = 2 * math.pi * j / 12
                    px = rgb.getpixel((int(round(cx + math.cos(a) * rad * 0.7)), int(round(cy + math.sin(a) * rad * 0.7))))
                    hits += px == palette[robot]
                # Robots may overlap at a capture; most of the ring is still its colour.
                self.assertGreaterEqual(hits, 5, "frame %d: robot %d is not where the recording has it" % (k, robot))


class ExportTest(unittest.TestCase):
    """pursuit replay --export round.mp4: Debian's ffmpeg encodes the frames (ffprobe counts them)."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pursuit-mp4-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_mp4_export_has_one_frame_per_recorded_cycle(self):
        if not os.path.exists("/usr/bin/ffprobe"):
            self.skipTest("no ffmpeg (tools/setup installs it)")
        out = os.path.join(self.dir, "rec")
        r = subprocess.run([BIN + "/pursuit", "run", "--mode", "inprocess", "--rounds", "1", "--seed", "5", "--eval-rounds",
                            "0", "--out", out, "--qtable-dir", out + "-q", "--no-progress", "--no-plot", "--record", "all",
                            "--set", "world.max_cycles=120"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        cycles = sqlite3.connect(os.path.join(out, "recording.sqlite")).execute("SELECT cycles FROM rounds").fetchone()[0]
        mp4 = os.path.join(self.dir, "round.mp4")
        r = subprocess.run([BIN + "/pursuit", "replay", out, "--export", mp4], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        probe = json.loads(subprocess.run(["/usr/bin/ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                           "-show_entries", "stream=nb_read_frames,width,height,codec_name", "-of", "json",
                                           mp4], capture_output=True, text=True, timeout=60).stdout)
        s = probe["streams"][0]
        self.assertEqual(s["codec_name"], "h264")
        self.assertEqual(int(s["nb_read_frames"]), cycles + 1)
        self.assertEqual(s["width"] % 2, 0)
        self.assertEqual(s["height"] % 2, 0)


def main():
    global BIN
    BIN = sys.argv[1]
    names = sys.argv[2:]
    camel = {"WebBrowserTest.InprocessPageDrawsAndObeysTheButtons": "test_inprocess_page_draws_and_obeys_the_buttons",
             "WebBrowserTest.ReplayPagePlaysStepsScrubsAndJumps": "test_replay_page_plays_steps_scrubs_and_jumps",
             "WebBrowserTest.ReplayPageNeverDrawsAnOlderFrameAfterASeek":
                 "test_replay_page_never_draws_an_older_frame_after_a_seek",
             "WebBrowserTest.GifExportDecodesToTheRecordedRound": "test_gif_export_decodes_to_the_recorded_round"}
    why = missing_browser(("selenium", "PIL"))
    if why:
        print("SKIP: " + why)
        return 77
    suite = unittest.TestSuite()
    if names == ["ExportTest.Mp4ExportHasOneFramePerRecordedCycle"]:
        suite.addTest(ExportTest("test_mp4_export_has_one_frame_per_recorded_cycle"))
        names = []
    else:
        for n in names or camel:
            suite.addTest(WebBrowserTest(camel.get(n, n)))
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
