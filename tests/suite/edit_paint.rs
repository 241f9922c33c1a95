//! Painted include and exclude regions (`"region": {"paint": ...}`, the strokes `tabby edit`'s
//! brush writes) through the binary: read, applied, and the output checked by geometry and by
//! programs we did not write.

use crate::common::{self, CYLINDER_RADIUS};
use serde_json::{Value, json};
use std::path::Path;
use tabby::mesh::Vec3;

/// The band the exclude stroke paints: a third of the way round the side at z = 20.
const BAND_Z: f64 = 20.0;
const BAND_RADIUS: f64 = 2.0;

/// A point on the cylinder's side at `degrees` about z and height `z`.
fn on_side(degrees: f64, z: f64) -> [f64; 3] {
    let phi = degrees.to_radians();
    [CYLINDER_RADIUS * phi.cos(), CYLINDER_RADIUS * phi.sin(), z]
}

/// The exclude stroke: the band at z = [`BAND_Z`] from −60° to 60°, a point every 5°.
fn band() -> Vec<[f64; 3]> {
    (-12..=12)
        .map(|k| on_side(5.0 * k as f64, BAND_Z))
        .collect()
}

/// Circles of diameter 3 in a grid demonstrated below the band, on a painted region: an
/// include stroke up the side at 0° (radius 10: about ±39° round and z 2..38), minus `exclude`.
fn painted_hints(exclude: &[Vec<[f64; 3]>]) -> Value {
    let exclude: Vec<Value> = (exclude.iter())
        .map(|points| json!({ "points": points, "radius": BAND_RADIUS }))
        .collect();
    json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "bump", "depth": 0.6 },
            "demonstration": [
                { "at": on_side(0.0, 10.0) },
                { "at": on_side(0.0, 14.5) },
                { "at": on_side(17.0, 10.0) }
            ],
            "pattern": "grid",
            "region": { "paint": {
                "include": [{ "points": [on_side(0.0, 12.0), on_side(0.0, 28.0)], "radius": 10 }],
                "exclude": exclude
            } }
        }]
    })
}

/// Applies `hints` to the cylinder in `dir`; returns the output and its report.
fn apply(dir: &Path, hints: &Value) -> (std::path::PathBuf, Value) {
    let model = common::write_cylinder(dir, "side", 40);
    std::fs::write(
        tabby::hints::sidecar_path(&model),
        serde_json::to_string_pretty(hints).unwrap(),
    )
    .unwrap();
    let output = dir.join("side.textured.3mf");
    let report = common::apply_report(&model, &output);
    (output, report)
}

/// The vertices of the output that the bumps raised off the cylinder's side.
fn raised(output: &Path) -> Vec<Vec3> {
    let model = tabby::io::read_path(output).unwrap();
    let mesh = model.merged();
    (mesh.positions.iter().copied())
        .filter(|p| p.z > 0.01 && p.z < 39.99)
        .filter(|p| p.truncate().length() > CYLINDER_RADIUS + 0.3)
        .collect()
}

/// The distance from `p` to the band's polyline, in 3D.
fn from_band(p: Vec3) -> f64 {
    let points: Vec<Vec3> = band().iter().map(|&q| Vec3::from(q)).collect();
    (points.windows(2))
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            (a + (b - a) * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn an_excluded_band_has_no_unit_and_the_output_is_valid() {
    let dir = tempfile::tempdir().unwrap();
    // Without the band the grid runs through it ...
    let (output, report) = apply(dir.path(), &painted_hints(&[]));
    let texture = &report["textures"][0];
    assert_eq!(texture["region"]["method"], "paint", "{texture}");
    let before = raised(&output);
    assert!(
        before.iter().any(|&p| from_band(p) < BAND_RADIUS),
        "the unpainted grid has no unit in the band: the test would show nothing"
    );
    let units_without_band = texture["pattern"]["units"].as_u64().unwrap();

    // ... and with it excluded, no raised vertex is left in the band.
    let (output, report) = apply(dir.path(), &painted_hints(&[band()]));
    let texture = &report["textures"][0];
    let units = texture["pattern"]["units"].as_u64().unwrap();
    assert!(
        units >= 3 && units < units_without_band,
        "{units} of {units_without_band}"
    );
    let after = raised(&output);
    assert!(!after.is_empty());
    for p in &after {
        assert!(
            from_band(*p) > BAND_RADIUS,
            "a raised vertex at {p} is {} from the excluded band",
            from_band(*p)
        );
        assert!(
            p.z < BAND_Z,
            "the piece above the band holds no demonstrated unit: {p}"
        );
    }
    let check = common::tabby().arg("check").arg(&output).output().unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    common::assert_valid_3mf(&[output]);
}

#[test]
fn paint_on_a_base_region_and_its_errors_through_the_binary() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "side", 40);
    // A base: the smooth side (an annulus), cut open by a band down its far side.
    let mut hints = painted_hints(&[]);
    hints["textures"][0]["region"] = json!({ "paint": {
        "base": { "smooth": { "max_angle": 30 } },
        "exclude": [{ "points": [on_side(180.0, 1.0), on_side(180.0, 39.0)], "radius": 3 }]
    } });
    let (_, report) = apply(dir.path(), &hints);
    let region = &report["textures"][0]["region"];
    assert_eq!(region["method"], "paint on smooth", "{region}");
    // The band is about 6 mm of the side's 94 mm round, plus the faces it touches.
    let side_faces = 96 * 40 * 2;
    let faces = region["faces"].as_u64().unwrap();
    assert!(
        faces < side_faces * 95 / 100 && faces > side_faces * 85 / 100,
        "{faces}"
    );

    // A stroke point far off the surface is named by its pointer.
    hints["textures"][0]["region"]["paint"]["exclude"][0]["points"] =
        json!([on_side(180.0, 20.0), [60.0, 0.0, 20.0]]);
    let sidecar = tabby::hints::sidecar_path(&model);
    std::fs::write(&sidecar, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
    let out = common::tabby().arg("apply").arg(&model).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("/textures/0/region/paint/exclude/0/points/1")
            && stderr.contains("point 1 of exclude stroke 0"),
        "{stderr}"
    );
    // A first unit on excluded paint is an error at the region.
    hints["textures"][0]["region"]["paint"]["exclude"][0]["points"] = json!([on_side(0.0, 10.0)]);
    std::fs::write(&sidecar, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
    let out = common::tabby().arg("apply").arg(&model).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("excluded by a stroke"), "{stderr}");
}

#[test]
fn the_paint_region_is_read_strictly() {
    let path = Path::new("part.tabby.json");
    let with = |region: Value| {
        let mut hints = painted_hints(&[]);
        hints["textures"][0]["region"] = region;
        tabby::hints::parse(&hints.to_string(), path)
    };
    let read = with(json!({ "paint": {
        "base": "auto",
        "exclude": [{ "points": [[1, 2, 3], [4, 5, 6]], "radius": 1.5 }]
    } }))
    .unwrap();
    let tabby::hints::Region::Paint(paint) = &read.textures[0].region else {
        panic!("{:?}", read.textures[0].region);
    };
    assert_eq!(
        paint.base.as_deref(),
        Some(&tabby::hints::Region::Auto { radius: None })
    );
    assert!(paint.include.is_empty());
    assert_eq!(paint.exclude[0].points[1], glam::DVec3::new(4.0, 5.0, 6.0));
    // Lengths convert with the file's units.
    let mut cm = painted_hints(&[band()]);
    cm["units"] = json!("cm");
    let read = tabby::hints::parse(&cm.to_string(), path).unwrap();
    let read = read.in_unit(tabby::io::Unit::Millimeter);
    let tabby::hints::Region::Paint(paint) = &read.textures[0].region else {
        panic!();
    };
    assert_eq!(paint.include[0].radius, 100.0);
    assert_eq!(paint.exclude[0].points[12].x, 10.0 * CYLINDER_RADIUS);

    let cases = [
        (
            json!({ "paint": { "exclude": [] } }),
            "/textures/0/region/paint",
            "include",
        ),
        (
            json!({ "paint": { "base": { "paint": {
                "include": [{ "points": [[0, 0, 0]], "radius": 1 }]
            } } } }),
            "/textures/0/region/paint/base",
            "cannot be the base",
        ),
        (
            json!({ "paint": { "include": [{ "points": [], "radius": 1 }] } }),
            "/textures/0/region/paint/include/0/points",
            "expected 1 to",
        ),
        (
            json!({ "paint": { "include": [{ "points": [[0, 0, 0]], "radius": 0 }] } }),
            "/textures/0/region/paint/include/0/radius",
            "greater than 0",
        ),
        (
            json!({ "paint": { "include": [{ "points": [[0, 0]], "radius": 1 }] } }),
            "/textures/0/region/paint/include/0/points/0",
            "exactly 3",
        ),
        (
            json!({ "paint": { "inclde": [] } }),
            "/textures/0/region/paint/inclde",
            "\"include\"",
        ),
    ];
    for (region, pointer, words) in cases {
        let err = with(region.clone()).unwrap_err();
        let message = err.to_string();
        assert!(
            message.contains(pointer) && message.contains(words),
            "{region}: {message}"
        );
    }
}

#[test]
fn the_schema_documents_the_paint_region() {
    let schema = tabby::hints::json_schema().to_string();
    for words in [
        "\"paint\"",
        "\"include\"",
        "\"exclude\"",
        "\"base\"",
        "\"radius\"",
    ] {
        assert!(schema.contains(words), "{words} is not in the schema");
    }
}

#[test]
fn faces_as_a_paint_base_are_refused_on_a_second_texture_as_plain_faces_are() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "side", 40);
    // A first texture on the painted side, then a second on faces given by file index.
    let mut hints = painted_hints(&[band()]);
    let mut second = hints["textures"][0].clone();
    for (k, at) in [
        on_side(180.0, 10.0),
        on_side(180.0, 14.5),
        on_side(197.0, 10.0),
    ]
    .into_iter()
    .enumerate()
    {
        second["demonstration"][k]["at"] = json!(at);
    }
    let sidecar = tabby::hints::sidecar_path(&model);
    // The side's faces from 135° to 225° (the cylinder's triangles run slice by slice: its
    // 80 side faces, then one of each cap), a disc round the second texture's units.
    let faces: Vec<u32> = (0..96 * 82)
        .filter(|i| i % 82 < 80 && (36..60).contains(&(i / 82)))
        .collect();
    for (region, what) in [
        (json!({ "faces": faces }), "plain"),
        (
            json!({ "paint": { "base": { "faces": faces }, "exclude": [
                { "points": [on_side(135.0, 30.0)], "radius": 2 }
            ] } }),
            "paint on faces",
        ),
    ] {
        second["region"] = region;
        hints["textures"] = json!([hints["textures"][0].clone(), second.clone()]);
        std::fs::write(&sidecar, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
        let out = common::tabby()
            .args(["apply", "--json"])
            .arg(&model)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{what}");
        let stderr: Value = serde_json::from_slice(&out.stderr)
            .unwrap_or_else(|e| panic!("{what}: {e}: {}", String::from_utf8_lossy(&out.stderr)));
        let record = &stderr["error"];
        assert_eq!(record["kind"], "unsupported", "{what}: {record}");
        assert_eq!(record["pointer"], "/textures/1/region", "{what}: {record}");
        assert!(
            (record["message"].as_str().unwrap()).contains("only valid for the first texture"),
            "{what}: {record}"
        );
        assert!(!dir.path().join("side.textured.3mf").exists(), "{what}");
    }
    // As the first texture, faces are a paint base like any other.
    hints["textures"] = json!([second]);
    std::fs::write(&sidecar, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
    let (_, report) = apply(dir.path(), &hints);
    assert_eq!(
        report["textures"][0]["region"]["method"], "paint on faces",
        "{}",
        report["textures"][0]["region"]
    );
}
