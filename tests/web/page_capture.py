#!/usr/bin/python3
"""Loads a live web view in Debian's headless Chromium (Selenium, chromium-driver), waits with a bound
until the page shows a running experiment with all its robots, then saves a screenshot and the page's
DOM for the caller's assertions (WebViewLiveTest.HeadlessBrowserDrawsThePage).

The page is read in real time through the driver: the command-line `chromium --screenshot
--virtual-time-budget` it replaces waited on virtual time, which hung for 90 s in CI against a page
that polls its server.

Usage: page_capture.py URL ROBOTS PNG DOM [TIMEOUT_S]; exit 0 saved, 1 timed out or failed,
77 Selenium or the driver missing (tools/setup installs them).
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from browser_test import browser, missing_browser, wait_for  # noqa: E402


def main():
    if len(sys.argv) not in (5, 6):
        print(__doc__.strip().splitlines()[-3], file=sys.stderr)
        return 2
    url, robots, png, dom = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    timeout = float(sys.argv[5]) if len(sys.argv) == 6 else 60
    why = missing_browser()
    if why:
        print("SKIP: " + why)
        return 77
    driver = browser()
    try:
        driver.set_page_load_timeout(timeout)
        driver.get(url)
        # Drawn: the canvas has every robot, the data area a round, and the badge says running.
        wait_for(lambda: driver.execute_script(
            "const d = window.pursuitDrawn; const r = document.getElementById('env-round').textContent;"
            "return !!d && d.robots.length === arguments[0] && /^[0-9]+$/.test(r) &&"
            " document.getElementById('run-state').textContent === 'running' &&"
            " document.getElementById('hunter-rows').rows.length === arguments[0] - 1;", robots),
            timeout, "the page to draw %d robots of a running experiment" % robots)
        driver.save_screenshot(png)
        with open(dom, "w") as f:
            f.write(driver.page_source)
        return 0
    except Exception as e:  # the caller prints this with its own context
        print("page_capture: %s" % e, file=sys.stderr)
        return 1
    finally:
        driver.quit()


if __name__ == "__main__":
    sys.exit(main())
