//! `tabby edit` in a real browser: headless Chromium (software WebGL, SwiftShader) driven by
//! Selenium through the scripts in `tests/browser/` ([`drive_page`] starts the editor and a
//! script against it).
//!
//! On the grip example without its hints (`edit_grip.py`), the page places the grip's three demonstrated units through `window.tabby.placeAt`, moves
//! the third with `window.tabby.moveTo`, saves and applies; the saved sidecar must give `tabby suggest` the unit count the page
//! showed, and the applied 3MF must pass `tabby check`, lib3mf's strict reader and trimesh.
//! Screenshots of each step are kept in `target/tmp/edit_browser/`; the edit-to-suggestion
//! latencies and orbit frame times the page measured are printed (not asserted). On a
//! cylinder (`edit_paint.py`), the keys turn and scale a unit, the brush paints an exclude
//! band with real pointer events and the units under it go (in the page, in `tabby suggest`
//! and in the applied 3MF), and an SVG unit is uploaded and saved; `measure_view.py` times a
//! 100k-triangle model's load, a unit moved on it (from the edit to the drawn pattern, stage by
//! stage) and its orbit frames, and a 1M-triangle model's load and orbit frames.

use crate::common::editor::EditorProcess;
use crate::common::{self, root};
use serde_json::Value;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// Where the screenshots go.
fn shots() -> PathBuf {
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("edit_browser");
    std::fs::create_dir_all(&shots).unwrap();
    shots
}

/// Starts `tabby edit MODEL` and runs `tests/browser/SCRIPT URL ARGS...` against it (the
/// page in headless Chromium through Selenium); returns the JSON object the script printed.
/// `None` (said as a skip) when Chromium, its driver or Selenium is missing.
fn drive_page(model: &Path, script: &str, args: &[OsString]) -> Option<Value> {
    common::program("chromium")?;
    common::program("chromedriver")?;
    let python = common::python_with(&["selenium"])?;
    let stderr_file = model.with_extension("edit-stderr.txt");
    let editor = EditorProcess::start(model, &[], &stderr_file);
    let run = std::process::Command::new(python)
        .arg(root().join("tests/browser").join(script))
        .arg(&editor.url)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    if run.status.code() == Some(3) {
        return common::missing(&format!("the browser test's tools ({})", stderr.trim()));
    }
    assert!(
        run.status.success(),
        "{script}: {stderr}\nthe editor said: {}",
        std::fs::read_to_string(&stderr_file).unwrap_or_default()
    );
    Some(serde_json::from_slice(&run.stdout).unwrap())
}

/// Arguments from anything printable or a path.
fn args<const N: usize>(values: [&dyn AsRef<std::ffi::OsStr>; N]) -> Vec<OsString> {
    values.iter().map(|v| v.as_ref().to_owned()).collect()
}

#[test]
fn the_page_places_three_units_on_the_grip_saves_and_applies_them() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("grip.stl");
    std::fs::copy(root().join("examples/grip/grip.stl"), &model).unwrap();
    let shots = shots();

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
    let (points_arg, move_arg) = (
        Value::from(points.clone()).to_string(),
        serde_json::json!([2, moved_to]).to_string(),
    );
    let Some(page) = drive_page(
        &model,
        "edit_grip.py",
        &args([&shots, &points_arg, &move_arg]),
    ) else {
        return;
    };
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
    let suggested = common::suggest_json(&model, None);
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
    common::assert_checked(&textured);
    // `tabby apply` on the saved sidecar makes the same textured mesh from the same hints.
    let again = dir.path().join("again.3mf");
    let report = common::apply_ok(&model, &again, &[]);
    assert_eq!(report["hints"]["sha256"], page["applied"]["hints_sha256"]);
    assert_eq!(
        report["textures"][0]["pattern"]["units"].as_u64(),
        Some(units)
    );
    let (ours, theirs) = (
        tabby::io::read_path(&textured).unwrap().merged(),
        tabby::io::read_path(&again).unwrap().merged(),
    );
    assert_eq!(
        (&ours.positions, &ours.triangles),
        (&theirs.positions, &theirs.triangles)
    );
    assert_screenshots(
        &shots,
        &[
            "edit-0-loaded.png",
            "edit-3-placed.png",
            "edit-4-moved.png",
            "edit-5-applied.png",
        ],
    );
}

#[test]
fn a_unit_moved_on_a_100k_triangle_model_redraws_the_pattern_and_times_it() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = tabby::mesh::primitives::cylinder(15.0, 40.0, 400, 125);
    let model = dir.path().join("cylinder.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&mesh, "cylinder")).unwrap();
    // The side of the cylinder, a `smooth` region from the first unit: moving a later unit
    // keeps the region and its chart, so the page's latency is the plan's and the drawing's.
    let around = |z: f64, degrees: f64| {
        let phi = f64::to_radians(degrees);
        [15.0 * phi.cos(), 15.0 * phi.sin(), z]
    };
    let hints = serde_json::json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "bump", "depth": 0.6 },
            "demonstration": [{ "at": around(12.0, -40.0) }],
            "region": { "smooth": { "max_angle": 30 } },
        }]
    });
    std::fs::write(model.with_extension("tabby.json"), hints.to_string()).unwrap();
    let points = serde_json::json!([around(16.0, -40.0), around(14.0, -25.0)]).to_string();
    let moves: Vec<Value> = [-24.0, -23.0, -22.0, -21.0]
        .iter()
        .map(|&d| serde_json::json!([2, around(14.0, d)]))
        .collect();
    let moves = Value::from(moves).to_string();
    let Some(page) = drive_page(&model, "measure_view.py", &args([&points, &moves])) else {
        return;
    };
    assert_eq!(
        page["triangles"].as_u64(),
        Some(mesh.triangles.len() as u64)
    );
    println!(
        "{} triangles in headless Chromium (software WebGL): ready {} ms after navigation, orbit frame {} ms ({} ms with the units drawn)",
        page["triangles"],
        page["load_ms"],
        page["orbit_frame_ms"],
        page["orbit_frame_with_units_ms"]
    );
    let moved = page["moves"].as_array().unwrap();
    assert_eq!(moved.len(), 4);
    for m in moved {
        println!(
            "moved unit {}: {} units drawn {:.0} ms after the edit; stages (ms): {}",
            m["unit"],
            m["units"],
            m["latency_ms"].as_f64().unwrap(),
            m["stages"]
        );
        // Each move kept the region and the chart, and drew a lattice.
        assert!(m["units"].as_u64().unwrap() > 50, "{m}");
    }
    // The last move's suggestion is what `tabby suggest` makes of the page's hints.
    let state = &page["state"];
    let moved_path = dir.path().join("moved.tabby.json");
    std::fs::write(&moved_path, state["hints"].to_string()).unwrap();
    let suggested = common::suggest_json(&model, Some(&moved_path));
    assert_eq!(
        suggested["textures"][0]["pattern"]["units"].as_u64(),
        state["units"].as_u64()
    );
}

#[test]
fn the_page_shows_a_1m_triangle_model_and_times_its_frames() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = tabby::mesh::primitives::cylinder(15.0, 40.0, 1264, 395);
    let model = dir.path().join("cylinder.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&mesh, "cylinder")).unwrap();
    let Some(page) = drive_page(&model, "measure_view.py", &[]) else {
        return;
    };
    assert_eq!(
        page["triangles"].as_u64(),
        Some(mesh.triangles.len() as u64)
    );
    println!(
        "{} triangles in headless Chromium (software WebGL): ready {} ms after navigation, orbit frame {} ms",
        page["triangles"], page["load_ms"], page["orbit_frame_ms"]
    );
}

/// The distance from `p` to the polyline `points`, in 3D.
fn from_polyline(p: glam::DVec3, points: &[glam::DVec3]) -> f64 {
    let segments: Vec<(glam::DVec3, glam::DVec3)> = match points {
        [only] => vec![(*only, *only)],
        _ => points.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    (segments.into_iter())
        .map(|(a, b)| {
            let d = b - a;
            let t = if d.length_squared() > 0.0 {
                ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a + d * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_brush_paints_out_a_band_of_the_pattern_with_pointer_events() {
    let dir = tempfile::tempdir().unwrap();
    // The grip's facets run its whole height (a stroke would take a whole facet): a cylinder
    // of 1 mm bands instead (96 slices, radius 15, height 40).
    let model = common::write_cylinder(dir.path(), "side", 40);
    let shots = shots();
    let on_side = |degrees: f64, z: f64| {
        let phi = degrees.to_radians();
        [15.0 * phi.cos(), 15.0 * phi.sin(), z]
    };
    // Three units on the side the page's view faces, and a band across the grid they make.
    let units = [
        on_side(-45.0, 10.0),
        on_side(-45.0, 15.0),
        on_side(-26.0, 10.0),
    ];
    let band: Vec<[f64; 3]> = (-18..=-2).map(|k| on_side(5.0 * k as f64, 24.0)).collect();
    let radius = 3.0;
    // A star, uploaded as the unit at the end.
    let svg = dir.path().join("star.svg");
    std::fs::write(
        &svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 20 20"><path d="M10 0 L12.9 6 L19.5 6.9 L14.7 11.5 L15.9 18.1 L10 15 L4.1 18.1 L5.3 11.5 L0.5 6.9 L7.1 6 Z"/></svg>"#,
    )
    .unwrap();
    let (units_arg, band_arg, radius_arg) = (
        serde_json::json!(units).to_string(),
        serde_json::json!(band).to_string(),
        radius.to_string(),
    );
    let Some(page) = drive_page(
        &model,
        "edit_paint.py",
        &args([&shots, &units_arg, &band_arg, &radius_arg, &svg]),
    ) else {
        return;
    };
    println!(
        "brush: units {} before the stroke, {} after, {} after undo, {} after redo; from the \
         stroke's release to the drawn plan {} ms, to the drawn dropped units {} ms",
        page["units_before"],
        page["units_after"],
        page["units_after_undo"],
        page["units_after_redo"],
        page["state"]["latency_ms"],
        page["state"]["geometry_latency_ms"]
    );

    // `r` and `+` turned the last unit by 15° and scaled it by 1.25; undo took both back.
    let last = &page["turned"][2];
    assert_eq!(
        (last["rotation"].as_f64(), last["scale"].as_f64()),
        (Some(15.0), Some(1.25))
    );
    let undone = &page["turned_undone"][2];
    assert!(
        undone.get("rotation").is_none() && undone.get("scale").is_none(),
        "{undone}"
    );

    // The stroke went into the hints as an exclude on the page's region.
    let painted = &page["state"]["hints"];
    let painted_path = dir.path().join("painted.tabby.json");
    std::fs::write(&painted_path, painted.to_string()).unwrap();
    let paint = &painted["textures"][0]["region"]["paint"];
    assert_eq!(paint["base"], "auto", "{paint}");
    let strokes = paint["exclude"].as_array().unwrap();
    assert_eq!(strokes.len(), 1, "{paint}");
    assert_eq!(strokes[0]["radius"].as_f64(), Some(radius));
    let stroke: Vec<glam::DVec3> = (strokes[0]["points"].as_array().unwrap().iter())
        .map(|p| glam::DVec3::from(serde_json::from_value::<[f64; 3]>(p.clone()).unwrap()))
        .collect();
    assert!(stroke.len() >= 3, "the drag left {} points", stroke.len());
    for p in &stroke {
        // Each point is where the pointer hit the outer wall, near the band drawn.
        assert!((p.truncate().length() - 15.0).abs() < 0.05, "{p}");
        assert!((p.z - 24.0).abs() < 1.0, "{p}");
    }

    // Fewer units, as many again after undo, and `tabby suggest` agrees with the page.
    let (before, after) = (
        page["units_before"].as_u64().unwrap(),
        page["units_after"].as_u64().unwrap(),
    );
    assert!(
        after < before,
        "{after} units after the stroke, {before} before"
    );
    assert_eq!(page["units_after_undo"].as_u64(), Some(before));
    assert_eq!(page["region_after_undo"], "auto");
    assert_eq!(page["units_after_redo"].as_u64(), Some(after));
    let suggested = common::suggest_json(&model, Some(&painted_path));
    assert_eq!(
        suggested["textures"][0]["pattern"]["units"].as_u64(),
        Some(after)
    );

    // Applied: no bump left within the brush of the stroke, and the 3MF is sound.
    assert_eq!(page["applied"]["ok"], true);
    assert_eq!(page["applied"]["units"].as_u64(), Some(after));
    let textured = model.with_extension("textured.3mf");
    let mesh = tabby::io::read_path(&textured).unwrap().merged();
    let raised: Vec<glam::DVec3> = (mesh.positions.iter().copied())
        .filter(|p| p.z > 0.5 && p.z < 39.5 && p.truncate().length() > 15.3)
        .collect();
    assert!(!raised.is_empty());
    for p in &raised {
        let d = from_polyline(*p, &stroke);
        assert!(d > radius, "a bump's vertex at {p} is {d} from the stroke");
    }
    common::assert_checked(&textured);

    // The uploaded star: saved beside the sidecar as side.unit.svg, and what `tabby suggest`
    // makes of the saved hints is what the page showed.
    let svg_hints = &page["svg_state"]["hints"];
    let saved: Value =
        serde_json::from_slice(&std::fs::read(model.with_extension("tabby.json")).unwrap())
            .unwrap();
    assert_eq!(&saved, svg_hints);
    assert_eq!(
        svg_hints["textures"][0]["element"]["shape"]["svg"]["file"],
        "side.unit.svg"
    );
    let written = page["svg_saved"].as_array().unwrap();
    assert!(
        written[0].as_str().unwrap().ends_with("side.unit.svg"),
        "{written:?}"
    );
    assert_eq!(
        std::fs::read(model.with_file_name("side.unit.svg")).unwrap(),
        std::fs::read(&svg).unwrap()
    );
    let suggested = common::suggest_json(&model, None);
    assert_eq!(
        suggested["textures"][0]["pattern"]["units"],
        page["svg_state"]["units"]
    );
    assert_screenshots(
        &shots,
        &[
            "paint-1-placed.png",
            "paint-2-excluded.png",
            "paint-3-applied.png",
            "paint-4-svg.png",
        ],
    );
}

#[test]
fn the_handles_turn_and_scale_a_unit_and_save_writes_it() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "side", 40);
    let shots = shots();
    let on_side = |degrees: f64, z: f64| {
        let phi = degrees.to_radians();
        [15.0 * phi.cos(), 15.0 * phi.sin(), z]
    };
    let units = serde_json::json!([
        on_side(-45.0, 10.0),
        on_side(-45.0, 16.0),
        on_side(-26.0, 10.0)
    ])
    .to_string();
    let (degrees, factor) = (90.0, 1.5);
    let Some(page) = drive_page(
        &model,
        "edit_handles.py",
        &args([
            &shots,
            &units,
            &"1",
            &degrees.to_string(),
            &factor.to_string(),
        ]),
    ) else {
        return;
    };
    // The drags turned unit 1 by about 90° and then scaled it by about 1.5 (the pointer lands
    // on whole pixels), and changed nothing else.
    let demonstration = |state: &Value| state["hints"]["textures"][0]["demonstration"].clone();
    let turned = demonstration(&page["turned"]);
    let rotation = turned[1]["rotation"].as_f64().unwrap();
    assert!((rotation - degrees).abs() < 4.0, "{turned}");
    assert!(turned[1].get("scale").is_none(), "{turned}");
    let scaled = demonstration(&page["scaled"]);
    assert_eq!(scaled[1]["rotation"].as_f64(), Some(rotation));
    let scale = scaled[1]["scale"].as_f64().unwrap();
    assert!((scale - factor).abs() < 0.1, "{scaled}");
    for k in [0, 2] {
        assert!(
            scaled[k].get("rotation").is_none() && scaled[k].get("scale").is_none(),
            "{scaled}"
        );
    }
    // Save wrote those hints, and `tabby suggest` on them shows the page's units.
    let saved: Value =
        serde_json::from_slice(&std::fs::read(model.with_extension("tabby.json")).unwrap())
            .unwrap();
    assert_eq!(saved, page["scaled"]["hints"]);
    let suggested = common::suggest_json(&model, None);
    let report = &suggested["textures"][0];
    assert_eq!(report["pattern"]["units"], page["scaled"]["units"]);
    let unit = (report["units"].as_array().unwrap().iter())
        .find(|u| u["demonstrated"] == 1)
        .unwrap();
    assert_eq!(unit["scale"].as_f64(), Some(scale), "{unit}");
    assert_screenshots(
        &shots,
        &[
            "handles-1-selected.png",
            "handles-2-turned.png",
            "handles-3-scaled.png",
        ],
    );
}

/// Asserts that the page saved each of `names` in `shots` as a PNG.
fn assert_screenshots(shots: &Path, names: &[&str]) {
    for shot in names {
        let bytes = std::fs::read(shots.join(shot)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{shot}");
    }
}
