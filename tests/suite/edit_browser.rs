//! `tabby edit` in a real browser: headless Chromium (software WebGL, SwiftShader) driven by
//! Selenium through `tests/browser/edit_grip.py`, on the grip example without its hints.
//!
//! The page places the grip's three demonstrated units through `window.tabby.placeAt`, moves
//! the third with `window.tabby.moveTo`, saves and applies; the saved sidecar must give `tabby suggest` the unit count the page
//! showed, and the applied 3MF must pass `tabby check`, lib3mf's strict reader and trimesh.
//! Screenshots of each step are kept in `target/tmp/edit_browser/`; the edit-to-suggestion
//! latencies and orbit frame times the page measured are printed (not asserted).

use crate::common::editor::EditorProcess;
use crate::common::{self, root};
use serde_json::Value;

#[test]
fn the_page_places_three_units_on_the_grip_saves_and_applies_them() {
    let (Some(_), Some(_)) = (common::program("chromium"), common::program("chromedriver")) else {
        return;
    };
    let Some(python) = common::python_with(&["selenium"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("grip.stl");
    std::fs::copy(root().join("examples/grip/grip.stl"), &model).unwrap();
    let shots = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("edit_browser");
    std::fs::create_dir_all(&shots).unwrap();
    let editor = EditorProcess::start(&model, &[], &dir.path().join("edit-stderr.txt"));

    // The grip's own demonstration (examples/grip/grip.tabby.json): on its outer wall.
    let example: Value = serde_json::from_slice(
        &std::fs::read(root().join("examples/grip/grip.tabby.json")).unwrap(),
    )
    .unwrap();
    let points: Vec<Value> = (example["textures"][0]["demonstration"].as_array().unwrap())
        .iter()
        .map(|d| d["at"].clone())
        .collect();
    assert_eq!(points.len(), 3);
    // Then the third unit dragged a little further round the grip (radius 16, see grip.scad).
    let angle: f64 = 0.45;
    let moved_to = [16.0 * angle.cos(), 16.0 * angle.sin(), 19.0];
    let run = std::process::Command::new(python)
        .arg(root().join("tests/browser/edit_grip.py"))
        .arg(&editor.url)
        .arg(&shots)
        .arg(Value::from(points.clone()).to_string())
        .arg(serde_json::json!([2, moved_to]).to_string())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    if run.status.code() == Some(3) {
        common::missing::<()>(&format!("the browser test's tools ({})", stderr.trim()));
        return;
    }
    assert!(run.status.success(), "{stderr}");
    let page: Value = serde_json::from_slice(&run.stdout).unwrap();
    println!(
        "browser: {}; edit-to-suggestion latency per placement (ms, to the drawn plan and to the drawn dropped units): {}; after the move: {}; orbit frame (ms): {}",
        page["renderer"], page["latencies_ms"], page["move_latency_ms"], page["orbit_frame_ms"]
    );

    // The page's hints hold the three points as placed, and are what it saved.
    let state = &page["state"];
    let sidecar = model.with_extension("tabby.json");
    let saved: Value = serde_json::from_slice(&std::fs::read(&sidecar).unwrap()).unwrap();
    assert_eq!(saved, state["hints"]);
    let coordinates = |v: &Value| -> Vec<f64> { serde_json::from_value(v.clone()).unwrap() };
    let placed: Vec<Vec<f64>> = (saved["textures"][0]["demonstration"].as_array().unwrap())
        .iter()
        .map(|d| coordinates(&d["at"]))
        .collect();
    let mut expected: Vec<Vec<f64>> = points.iter().map(coordinates).collect();
    expected[2] = moved_to.map(|x| (x * 1e4).round() / 1e4).to_vec();
    assert_eq!(placed, expected);

    // `tabby suggest` on the saved sidecar: the unit count the page showed.
    let out = common::tabby()
        .args(["suggest", "--json"])
        .arg(&model)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let suggested: Value = serde_json::from_slice(&out.stdout).unwrap();
    let units = suggested["textures"][0]["pattern"]["units"]
        .as_u64()
        .unwrap();
    assert!(
        units > 3,
        "three demonstrated units make a lattice: {units}"
    );
    assert_eq!(state["units"].as_u64(), Some(units));
    assert_eq!(
        state["dropped"].as_u64(),
        Some(
            suggested["textures"][0]["dropped"]
                .as_array()
                .unwrap()
                .len() as u64
        )
    );
    // Before the move, the page showed what `tabby suggest` shows for the three placed points.
    let mut before: Value = saved.clone();
    before["textures"][0]["demonstration"][2]["at"] = points[2].clone();
    let before_path = dir.path().join("before.tabby.json");
    std::fs::write(&before_path, before.to_string()).unwrap();
    let out = common::tabby()
        .args(["suggest", "--json", "--hints"])
        .arg(&before_path)
        .arg(&model)
        .output()
        .unwrap();
    let before_units =
        serde_json::from_slice::<Value>(&out.stdout).unwrap()["textures"][0]["pattern"]["units"]
            .clone();
    assert_eq!(page["unit_counts"][2], before_units);
    assert_eq!(page["placed_state"]["units"], before_units);
    assert_eq!(state["geometry"], true);

    // The page's "Apply" ran `apply` on those hints: the 3MF is sound.
    assert_eq!(page["applied"]["ok"], true);
    assert_eq!(page["applied"]["units"].as_u64(), Some(units));
    let textured = model.with_extension("textured.3mf");
    let check = common::tabby()
        .arg("check")
        .arg(&textured)
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    common::assert_valid_3mf(std::slice::from_ref(&textured));
    for shot in [
        "edit-0-loaded.png",
        "edit-3-placed.png",
        "edit-4-moved.png",
        "edit-5-applied.png",
    ] {
        let bytes = std::fs::read(shots.join(shot)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{shot}");
    }
}

#[test]
fn the_page_shows_a_100k_triangle_model_and_times_its_frames() {
    let (Some(_), Some(_)) = (common::program("chromium"), common::program("chromedriver")) else {
        return;
    };
    let Some(python) = common::python_with(&["selenium"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mesh = tabby::mesh::primitives::cylinder(15.0, 40.0, 400, 125);
    let model = dir.path().join("cylinder.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&mesh, "cylinder")).unwrap();
    let editor = EditorProcess::start(&model, &[], &dir.path().join("edit-stderr.txt"));
    let run = std::process::Command::new(python)
        .arg(root().join("tests/browser/measure_view.py"))
        .arg(&editor.url)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    if run.status.code() == Some(3) {
        common::missing::<()>(&format!("the browser test's tools ({})", stderr.trim()));
        return;
    }
    assert!(run.status.success(), "{stderr}");
    let page: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(
        page["triangles"].as_u64(),
        Some(mesh.triangles.len() as u64)
    );
    println!(
        "{} triangles in headless Chromium (software WebGL): ready {} ms after navigation, orbit frame {} ms",
        page["triangles"], page["load_ms"], page["orbit_frame_ms"]
    );
}
