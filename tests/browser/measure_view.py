"""Measures the page of `tabby edit` on a model in headless Chromium (software WebGL).

Usage: measure_view.py URL [POINTS_JSON MOVES_JSON]

Prints one JSON object: the triangles shown, the time from the navigation's start to the
page being ready (mesh fetched, decoded and drawn, the first suggestion answered), and the
mean frame time of 20 orbit frames. With POINTS_JSON (model-frame points placed one after
another through `window.tabby.placeAt`) and MOVES_JSON (a list of `[k, point]`, demonstrated
unit k moved there through `window.tabby.moveTo`), also each move's time from the edit to the
drawn plan with the page's and the server's stages, and the orbit frame time with the units
drawn. Exits 3 when Chromium, its driver or Selenium is missing.
"""

import json
import sys

from edit_grip import browser, call


def main():
    url = sys.argv[1]
    points = json.loads(sys.argv[2]) if len(sys.argv) > 2 else []
    moves = json.loads(sys.argv[3]) if len(sys.argv) > 3 else []
    driver = browser()
    try:
        driver.set_script_timeout(600)
        driver.get(url)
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
        for p in points:
            placed = call(driver, f"window.tabby.placeAt({json.dumps(p)})")
            if "error" in placed:
                raise RuntimeError(placed["error"])
            call(driver, "window.tabby.idle()")
        result["moves"] = []
        for k, p in moves:
            moved = call(driver, f"window.tabby.moveTo({k}, {json.dumps(p)})")
            if "error" in moved:
                raise RuntimeError(moved["error"])
            state = driver.execute_script("return window.tabby.state();")
            if state["error"]:
                raise RuntimeError(json.dumps(state["error"]))
            result["moves"].append(
                {
                    "unit": k,
                    "units": state["units"],
                    "latency_ms": state["latency_ms"],
                    "stages": state["stages"],
                }
            )
            call(driver, "window.tabby.idle()")
        if points or moves:
            result["state"] = driver.execute_script("return window.tabby.state();")
            result["orbit_frame_with_units_ms"] = call(
                driver, "window.tabby.orbitFrames(20)"
            )["ok"]
    finally:
        driver.quit()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
