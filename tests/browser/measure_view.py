"""Measures the page of `tabby edit` on a model in headless Chromium (software WebGL).

Usage: measure_view.py URL

Prints one JSON object: the triangles shown, the time from the navigation's start to the
page being ready (mesh fetched, decoded and drawn, the first suggestion answered), and the
mean frame time of 20 orbit frames. Exits 3 when Chromium, its driver or Selenium is missing.
"""

import json
import sys

from edit_grip import browser, call


def main():
    driver = browser()
    try:
        driver.set_script_timeout(600)
        driver.get(sys.argv[1])
        ready = call(
            driver,
            "new Promise((ok, no) => { (function wait() {"
            " if (window.tabby && window.tabby.ready) ok(true);"
            " else if (performance.now() > 300000) no(document.getElementById('status').textContent);"
            " else setTimeout(wait, 20); })(); })",
        )
        if "error" in ready:
            raise RuntimeError(ready["error"])
        result = driver.execute_script(
            "return {triangles: window.tabby.triangles, load_ms: window.tabby.loaded_ms};"
        )
        call(driver, "window.tabby.orbitFrames(3)")
        result["orbit_frame_ms"] = call(driver, "window.tabby.orbitFrames(20)")["ok"]
    finally:
        driver.quit()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
