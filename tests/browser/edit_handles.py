"""Turns and scales a unit with the page's on-screen handles, with real pointer events.

Usage: edit_handles.py URL OUT_DIR POINTS_JSON UNIT DEGREES FACTOR

Places POINTS_JSON (model-frame points) through `window.tabby.placeAt`, selects demonstrated
unit UNIT (`window.tabby.select`), then drags its rotate knob along its ring by DEGREES and its
scale knob out to FACTOR times its distance (W3C pointer actions through Selenium, at the
pixels `window.tabby.handles` gives), and saves. Screenshots go to OUT_DIR. Prints one JSON
object: the page's state after each drag and what save() answered.

Needs what edit_grip.py needs; exits 3 when it is missing.
"""

import json
import os
import sys

from edit_grip import browser, call
from edit_paint import drag, settled_state, wait_ready


def wait_for(driver, condition):
    """Waits until the JavaScript expression `condition` on `d` (the unit's hints) holds."""
    done = call(
        driver,
        "new Promise((ok, no) => { const t0 = performance.now(); (function wait() {"
        f" const d = window.tabby.state().hints.textures[0].demonstration[{UNIT}];"
        f" if ({condition}) ok(true);"
        " else if (performance.now() - t0 > 60000) no('the drag did not reach the hints');"
        " else setTimeout(wait, 20); })(); })",
    )
    if "error" in done:
        raise RuntimeError(done["error"])


UNIT = 0


def main():
    global UNIT
    url, out, points = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    UNIT, degrees, factor = int(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
    driver = browser()
    result = {}
    try:
        driver.set_script_timeout(600)
        driver.get(url)
        wait_ready(driver)
        for p in points:
            placed = call(driver, f"window.tabby.placeAt({json.dumps(p)})")
            if "error" in placed:
                raise RuntimeError(placed["error"])
        settled_state(driver)
        if not driver.execute_script(f"return window.tabby.select({UNIT});"):
            raise RuntimeError(f"no handles on unit {UNIT}")
        shown = driver.execute_script(f"return window.tabby.handles({degrees}, {factor});")
        result["handles"] = shown
        driver.save_screenshot(os.path.join(out, "handles-1-selected.png"))

        drag(driver, [shown["rotate"]] + shown["rotate_path"])
        wait_for(driver, "d.rotation !== undefined")
        result["turned"] = settled_state(driver)
        driver.save_screenshot(os.path.join(out, "handles-2-turned.png"))

        shown = driver.execute_script(f"return window.tabby.handles({degrees}, {factor});")
        scale, to = shown["scale"], shown["scale_to"]
        path = [[scale[0] + (to[0] - scale[0]) * i / 5, scale[1] + (to[1] - scale[1]) * i / 5]
                for i in range(6)]
        drag(driver, path)
        wait_for(driver, "d.scale !== undefined")
        result["scaled"] = settled_state(driver)
        driver.save_screenshot(os.path.join(out, "handles-3-scaled.png"))

        saved = call(driver, "window.tabby.save()")
        if "error" in saved:
            raise RuntimeError(saved["error"])
        result["saved"] = saved["ok"]["written"]
    finally:
        driver.quit()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
