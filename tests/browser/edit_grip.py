"""Drives the page of `tabby edit` in headless Chromium (software WebGL) through Selenium.

Usage: edit_grip.py URL OUT_DIR POINTS_JSON [MOVE_JSON]

URL is the one `tabby edit` printed; POINTS_JSON a list of model-frame points to place one
after another through `window.tabby.placeAt`; MOVE_JSON `[k, point]`, a demonstrated unit
to move through `window.tabby.moveTo` afterwards. Screenshots go to OUT_DIR. Prints one JSON
object on stdout: the page's state after the placements, the edit-to-suggestion latencies
measured in the page, what save() and apply() answered, and orbit frame times.

Needs Debian's `chromium` and `chromium-driver` (found at /usr/bin, or CHROMIUM and
CHROMEDRIVER) and PyPI's `selenium`. Exits 3 when they are missing.
"""

import json
import os
import shutil
import sys


def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        print("selenium is not installed", file=sys.stderr)
        sys.exit(3)
    chromium = os.environ.get("CHROMIUM") or shutil.which("chromium")
    driver = os.environ.get("CHROMEDRIVER") or shutil.which("chromedriver")
    if not chromium or not driver:
        print("chromium or chromedriver is missing", file=sys.stderr)
        sys.exit(3)
    # The browser and its driver are the system's: Selenium Manager must not fetch any.
    os.environ.setdefault("SE_OFFLINE", "true")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in [
        "--headless=new",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--ignore-gpu-blocklist",
        "--window-size=1024,768",
    ]:
        options.add_argument(flag)
    session = webdriver.Chrome(service=Service(executable_path=driver), options=options)
    # A page load that stalls fails the test within a minute instead of hanging it.
    session.set_page_load_timeout(60)
    return session


def call(driver, expression):
    """Evaluates a promise-valued JavaScript expression and returns what it resolves to."""
    return driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        f"Promise.resolve({expression}).then((v) => done({{ok: v === undefined ? null : v}}),"
        " (e) => done({error: String(e)}));"
    )


def main():
    url, out, points = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    move = json.loads(sys.argv[4]) if len(sys.argv) > 4 else None
    driver = browser()
    result = {}
    try:
        driver.set_script_timeout(600)
        driver.get(url)
        ready = call(
            driver,
            "new Promise((ok, no) => { const t0 = performance.now(); (function wait() {"
            " if (window.tabby && window.tabby.ready) ok(true);"
            " else if (performance.now() - t0 > 120000) no('the page did not load: '"
            " + document.getElementById('status').textContent);"
            " else setTimeout(wait, 50); })(); })",
        )
        if "error" in ready:
            raise RuntimeError(ready["error"])
        result["renderer"] = driver.execute_script(
            "const gl = document.querySelector('canvas').getContext('webgl2');"
            "const info = gl && gl.getExtension('WEBGL_debug_renderer_info');"
            "return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : null;"
        )
        driver.save_screenshot(os.path.join(out, "edit-0-loaded.png"))
        latencies = []
        counts = []
        for k, p in enumerate(points):
            placed = call(driver, f"window.tabby.placeAt({json.dumps(p)})")
            if "error" in placed:
                raise RuntimeError(placed["error"])
            call(driver, "window.tabby.idle()")
            state = driver.execute_script("return window.tabby.state();")
            if state["error"]:
                raise RuntimeError(json.dumps(state["error"]))
            latencies.append(
                {"plan": state["latency_ms"], "geometry": state["geometry_latency_ms"]}
            )
            counts.append(state["units"])
            driver.save_screenshot(os.path.join(out, f"edit-{k + 1}-placed.png"))
        result["placed_state"] = driver.execute_script("return window.tabby.state();")
        if move is not None:
            moved = call(driver, f"window.tabby.moveTo({move[0]}, {json.dumps(move[1])})")
            if "error" in moved:
                raise RuntimeError(moved["error"])
            call(driver, "window.tabby.idle()")
            state = driver.execute_script("return window.tabby.state();")
            result["move_latency_ms"] = {
                "plan": state["latency_ms"],
                "geometry": state["geometry_latency_ms"],
            }
            driver.save_screenshot(os.path.join(out, "edit-4-moved.png"))
        result["state"] = driver.execute_script("return window.tabby.state();")
        result["latencies_ms"] = latencies
        result["unit_counts"] = counts
        result["orbit_frame_ms"] = call(driver, "window.tabby.orbitFrames(20)")["ok"]
        saved = call(driver, "window.tabby.save()")
        if "error" in saved:
            raise RuntimeError(saved["error"])
        result["saved"] = saved["ok"]
        applied = call(driver, "window.tabby.apply()")
        if "error" in applied:
            raise RuntimeError(applied["error"])
        report = applied["ok"]
        result["applied"] = {
            "units": sum(t["pattern"]["units"] for t in report["textures"]),
            "ok": all(v["ok"] for v in report["verification"]),
            "hints_sha256": report["hints"]["sha256"],
        }
        driver.save_screenshot(os.path.join(out, "edit-5-applied.png"))
        result["status_line"] = driver.find_element("id", "status").text
    finally:
        result["console"] = [
            entry["message"] for entry in driver.get_log("browser")
        ] if hasattr(driver, "get_log") else []
        driver.quit()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
