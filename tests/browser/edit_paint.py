"""Paints an exclude stroke on a model in the page of `tabby edit` with real pointer events.

Usage: edit_paint.py URL OUT_DIR POINTS_JSON STROKE_JSON RADIUS SVG_FILE

Places POINTS_JSON (model-frame points) through `window.tabby.placeAt`, then chooses the
brush's `exclude` mode and RADIUS in the page's controls, and drags the mouse (W3C pointer
actions through Selenium) along STROKE_JSON, a list of model-frame points turned into
client pixels by `window.tabby.screenOf`. Then undoes and redoes the stroke, saves and applies.
Before painting it presses `r` and `+` (turn and scale the last unit) and undoes both; after
applying it uploads SVG_FILE as the unit through `window.tabby.uploadSvg` and saves again.
Screenshots go to OUT_DIR. Prints one JSON object: the unit counts before, after, after undo
and after redo, the demonstration after the keys and after their undo, the page's state after
the stroke, and what apply() answered.

Needs what edit_grip.py needs; exits 3 when it is missing.
"""

import json
import os
import sys

from edit_grip import browser, call


def wait_ready(driver):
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


def settled_state(driver):
    """The page's state once the last edit's suggestion, geometry included, is drawn."""
    done = call(driver, "window.tabby.idle()")
    if "error" in done:
        raise RuntimeError(done["error"])
    state = driver.execute_script("return window.tabby.state();")
    if state["error"]:
        raise RuntimeError(json.dumps(state["error"]))
    return state


def drag(driver, pixels):
    """Presses the mouse at the first pixel, moves through the others, and releases it."""
    from selenium.webdriver.common.actions import interaction
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.actions.pointer_input import PointerInput

    mouse = PointerInput(interaction.POINTER_MOUSE, "mouse")
    actions = ActionBuilder(driver, mouse=mouse, duration=50)
    actions.pointer_action.move_to_location(round(pixels[0][0]), round(pixels[0][1]))
    actions.pointer_action.pointer_down()
    for x, y in pixels[1:]:
        actions.pointer_action.move_to_location(round(x), round(y))
    actions.pointer_action.pointer_up()
    actions.perform()


def main():
    url, out = sys.argv[1], sys.argv[2]
    points, stroke, radius = json.loads(sys.argv[3]), json.loads(sys.argv[4]), sys.argv[5]
    with open(sys.argv[6], encoding="utf-8") as f:
        svg = f.read()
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
        result["units_before"] = settled_state(driver)["units"]
        driver.save_screenshot(os.path.join(out, "paint-1-placed.png"))

        # Keys turn and scale the selected (last placed) unit; undo takes both back.
        from selenium.webdriver.common.action_chains import ActionChains

        ActionChains(driver).send_keys("r").send_keys("+").perform()
        call(
            driver,
            "new Promise((ok) => { (function wait() {"
            " const d = window.tabby.state().hints.textures[0].demonstration;"
            " if (d[d.length - 1].scale) ok(true); else setTimeout(wait, 20); })(); })",
        )
        result["turned"] = settled_state(driver)["hints"]["textures"][0]["demonstration"]
        call(driver, "window.tabby.undo()")
        call(driver, "window.tabby.undo()")
        result["turned_undone"] = settled_state(driver)["hints"]["textures"][0]["demonstration"]

        driver.execute_script(
            "document.getElementById('brush').value = 'exclude';"
            "const r = document.getElementById('brush-radius');"
            "r.value = arguments[0]; r.dispatchEvent(new Event('input'));",
            radius,
        )
        pixels = [driver.execute_script("return window.tabby.screenOf(arguments[0]);", p)
                  for p in stroke]
        result["pixels"] = pixels
        drag(driver, pixels)
        # The stroke is an edit once the pointer is released: wait for it in the hints.
        call(
            driver,
            "new Promise((ok) => { (function wait() {"
            " const r = window.tabby.state().hints.textures[0].region;"
            " if (r && r.paint) ok(true); else setTimeout(wait, 20); })(); })",
        )
        state = settled_state(driver)
        result["state"] = state
        result["units_after"] = state["units"]
        driver.save_screenshot(os.path.join(out, "paint-2-excluded.png"))

        call(driver, "window.tabby.undo()")
        state = settled_state(driver)
        result["units_after_undo"] = state["units"]
        result["region_after_undo"] = state["hints"]["textures"][0]["region"]
        call(driver, "window.tabby.redo()")
        result["units_after_redo"] = settled_state(driver)["units"]

        saved = call(driver, "window.tabby.save()")
        if "error" in saved:
            raise RuntimeError(saved["error"])
        applied = call(driver, "window.tabby.apply()")
        if "error" in applied:
            raise RuntimeError(applied["error"])
        report = applied["ok"]
        result["applied"] = {
            "units": sum(t["pattern"]["units"] for t in report["textures"]),
            "ok": all(v["ok"] for v in report["verification"]),
            "region": report["textures"][0]["region"]["method"],
        }
        driver.save_screenshot(os.path.join(out, "paint-3-applied.png"))

        uploaded = call(driver, f"window.tabby.uploadSvg({json.dumps(svg)})")
        if "error" in uploaded:
            raise RuntimeError(uploaded["error"])
        state = settled_state(driver)
        result["svg_state"] = {"hints": state["hints"], "units": state["units"]}
        saved = call(driver, "window.tabby.save()")
        if "error" in saved:
            raise RuntimeError(saved["error"])
        result["svg_saved"] = saved["ok"]["written"]
        driver.save_screenshot(os.path.join(out, "paint-4-svg.png"))
    finally:
        driver.quit()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
