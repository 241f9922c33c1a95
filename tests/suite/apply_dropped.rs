//! A job that survives one bad unit: generated units that would collide with a handle beside
//! the textured wall are dropped and reported, the rest are made; a demonstrated unit that
//! collides, or any with `"strict": true`, fails the job naming it.

use crate::common;

use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use tabby::io::{self, stl};
use tabby::mesh::primitives;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};

/// The cylinder's radius and height.
const R: f64 = 15.0;
const H: f64 = 40.0;

/// A cylinder about z with a box (the "handle") 0.3 mm off its side at +x, z 15–25: a bump
/// 1 mm high on the side facing it runs into it. Written as `dir/mug.stl`.
fn mug(dir: &Path) -> PathBuf {
    let mut mesh = primitives::cylinder(R, H, 96, 16);
    let handle = primitives::cube(1.0).transformed(
        |p| glam::DVec3::new(R + 0.3, -4.0, 15.0) + p * glam::DVec3::new(6.0, 8.0, 10.0),
        false,
    );
    mesh.append(&handle);
    let path = dir.join("mug.stl");
    std::fs::write(&path, stl::write_binary(&mesh, "mug")).unwrap();
    path
}

/// A ring of 12-gons around the side at z = 20 from two demonstrated units at `degrees`
/// (two angles, from +x towards +y), 1 mm high.
fn ring(degrees: [f64; 2], strict: Option<bool>) -> Value {
    let at = |d: f64| {
        let a = d.to_radians();
        json!({ "at": [R * a.cos(), R * a.sin(), 20.0] })
    };
    let mut texture = json!({
        "element": { "shape": { "polygon": { "sides": 12, "diameter": 3 } }, "kind": "bump", "depth": 1.0 },
        "demonstration": [at(degrees[0]), at(degrees[1])],
        "pattern": "line",
        "region": { "smooth": { "max_angle": 20 } }
    });
    if let Some(strict) = strict {
        texture["strict"] = json!(strict);
    }
    json!({ "version": 1, "textures": [texture] })
}

fn apply(model: &Path, hints: &Value) -> std::process::Output {
    let path = tabby::hints::sidecar_path(model);
    std::fs::write(&path, serde_json::to_string_pretty(hints).unwrap()).unwrap();
    common::tabby().arg("apply").arg(model).output().unwrap()
}

#[test]
fn generated_units_by_a_handle_are_dropped_and_listed_and_the_rest_are_made() {
    let dir = tempfile::tempdir().unwrap();
    let model = mug(dir.path());
    let out = apply(&model, &ring([180.0, 195.0], None));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("mug.textured.report.json")).unwrap(),
    )
    .unwrap();
    let texture = &report["textures"][0];
    let units = texture["units"].as_array().unwrap();
    let dropped = texture["dropped"].as_array().unwrap();
    assert!(!dropped.is_empty(), "no unit dropped: {texture}");
    assert!(dropped.len() < units.len() / 2, "{dropped:?}");
    for d in dropped {
        let unit = d["unit"].as_u64().unwrap() as usize;
        assert!(units[unit]["demonstrated"].is_null(), "{d}");
        let c: Vec<f64> = (0..3).map(|k| d["center"][k].as_f64().unwrap()).collect();
        // On the side, facing the handle (which spans y −4..4, z 15..25).
        assert!(((c[0].hypot(c[1])) - R).abs() < 0.1, "{c:?}");
        assert!(
            c[0] > 10.0 && c[1].abs() < 8.0 && (c[2] - 20.0).abs() < 1.0,
            "{c:?}"
        );
        let reason = d["reason"].as_str().unwrap();
        assert!(reason.contains(&format!("unit {unit} ")), "{reason}");
    }
    // Every unit not dropped has its footprint.
    let made: usize = texture["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["units"].as_array().unwrap().len())
        .sum();
    assert_eq!(made, units.len() - dropped.len());
    // The output is a valid solid by our validator.
    let output = io::read_path(&dir.path().join("mug.textured.3mf")).unwrap();
    let mesh = weld(&output.merged(), &WeldOptions::DEFAULT).mesh;
    let check = validate(&mesh, &ValidateOptions::DEFAULT);
    assert!(check.is_strictly_clean(), "{:?}", check.errors());
    assert_eq!(check.self_intersections.map_or(0, |f| f.count), 0);
}

#[test]
fn with_strict_a_generated_unit_that_collides_fails_the_job_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let model = mug(dir.path());
    let out = apply(&model, &ring([180.0, 195.0], Some(true)));
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("makes the solid intersect itself"),
        "{stderr}"
    );
    assert!(!dir.path().join("mug.textured.3mf").exists());
}

#[test]
fn a_demonstrated_unit_that_collides_fails_the_job_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let model = mug(dir.path());
    let out = apply(&model, &ring([0.0, 15.0], Some(false)));
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Units 0 and 1, both demonstrated, face the handle; the generated ones beside them
    // are dropped first, so the error names one of the two.
    assert!(
        ["unit 0 makes", "unit 1 makes"]
            .iter()
            .any(|m| stderr.contains(m)),
        "{stderr}"
    );
}

#[test]
fn suggest_lists_the_units_apply_would_drop() {
    let dir = tempfile::tempdir().unwrap();
    let model = mug(dir.path());
    let hints = ring([180.0, 195.0], None);
    let path = tabby::hints::sidecar_path(&model);
    std::fs::write(&path, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
    let suggestion =
        tabby::pipeline::suggest(&model, &path, &tabby::pipeline::RunOptions::DEFAULT, 64, 48)
            .unwrap();
    let out = apply(&model, &hints);
    assert!(out.status.success());
    let report: Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("mug.textured.report.json")).unwrap(),
    )
    .unwrap();
    let from_suggest: Vec<usize> = suggestion.report.textures[0]
        .dropped
        .iter()
        .map(|d| d.unit)
        .collect();
    let from_apply: Vec<usize> = report["textures"][0]["dropped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["unit"].as_u64().unwrap() as usize)
        .collect();
    assert!(!from_suggest.is_empty());
    assert_eq!(from_suggest, from_apply);
}
