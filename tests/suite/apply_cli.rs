//! `tabby apply` end to end: the binary on models made here, its outputs checked by our
//! validator and by programs we did not write, and every documented failure.

use crate::common;

use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Output;
use tabby::io::{self, stl};
use tabby::mesh::primitives;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};

fn write_hints(model: &Path, hints: &Value) -> PathBuf {
    let path = tabby::hints::sidecar_path(model);
    std::fs::write(&path, serde_json::to_string_pretty(hints).unwrap()).unwrap();
    path
}

/// Three circles of diameter 4 on the cylinder's side, 0.8 deep.
fn three_bumps(kind: &str) -> Value {
    json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 4 } }, "kind": kind, "depth": 0.8 },
            "demonstration": [
                { "at": [15.2, 0, 12] },
                { "at": [0, 15, 20] },
                { "at": [-15, 0.3, 28] }
            ],
            "pattern": "single",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    })
}

fn apply(args: &[&Path]) -> Output {
    common::tabby().arg("apply").args(args).output().unwrap()
}

fn volume(path: &Path) -> f64 {
    let model = io::read_path(path).unwrap();
    let mesh = weld(&model.merged(), &WeldOptions::DEFAULT).mesh;
    let report = validate(&mesh, &ValidateOptions::DEFAULT);
    assert!(
        report.is_strictly_clean(),
        "{path:?}: {:?}",
        report.errors()
    );
    report.volume
}

#[test]
fn bumps_and_embosses_change_the_volume_by_area_times_depth() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let before = volume(&model);
    // The cylinder's polygon has 96 sides; a circle's 3D footprint on it matches its 2D area
    // to well under 1%, so the volume change is 3 · π · 2² · 0.8 within a few per cent.
    let expected = 3.0 * std::f64::consts::PI * 4.0 * 0.8;
    for (kind, sign) in [("bump", 1.0), ("emboss", -1.0)] {
        write_hints(&model, &three_bumps(kind));
        let out = apply(&[&model]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let output = dir.path().join("tube.textured.3mf");
        let change = volume(&output) - before;
        assert!(
            (change - sign * expected).abs() < 0.05 * expected,
            "{kind}: volume change {change}, expected {}",
            sign * expected
        );
        let report: Value = serde_json::from_slice(
            &std::fs::read(dir.path().join("tube.textured.report.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(report["textures"][0]["pattern"]["units"], 3);
        assert_eq!(report["textures"][0]["chart"]["topology"], "annulus");
        assert_eq!(report["verification"][0]["ok"], true);
        let offsets = report["textures"][0]["demonstration_offsets"]
            .as_array()
            .unwrap();
        assert!(
            (offsets[0].as_f64().unwrap() - 0.2).abs() < 0.01,
            "{offsets:?}"
        );
        if let Some(verdicts) = common::lib3mf_strict(std::slice::from_ref(&output)) {
            assert_eq!(verdicts[0].error, None);
            assert!(verdicts[0].manifold_and_oriented);
        }
        if let Some(info) = common::prusa_info(&output) {
            assert_eq!(common::info_value(&info, "manifold"), "yes");
        }
    }
}

#[test]
fn the_3mf_records_the_version_and_the_hints_hash() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let hints = write_hints(&model, &three_bumps("bump"));
    let output = dir.path().join("custom.3mf");
    let out = apply(&[&model, Path::new("-o"), &output]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let package = tabby::io::threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let meta = package.metadata();
    let text = std::fs::read_to_string(&hints).unwrap();
    assert!(
        meta.iter()
            .any(|(k, v)| k == "tabby:hints_sha256" && *v == tabby::hints::hash(&text)),
        "{meta:?}"
    );
    assert!(
        meta.iter()
            .any(|(k, v)| k == "tabby:version" && v == env!("CARGO_PKG_VERSION"))
    );
    assert!(dir.path().join("custom.report.json").exists());
}

#[test]
fn a_point_far_from_the_surface_is_an_error_with_its_location() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let mut hints = three_bumps("bump");
    hints["textures"][0]["demonstration"][1]["at"] = json!([0, 60, 20]);
    write_hints(&model, &hints);
    let out = common::tabby()
        .args(["apply", "--json"])
        .arg(&model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(err["error"]["kind"], "point");
    assert_eq!(err["error"]["pointer"], "/textures/0/demonstration/1/at");
    assert!(err["error"]["line"].as_u64().unwrap() > 1);
    assert!(
        err["error"]["message"]
            .as_str()
            .unwrap()
            .contains("demonstrated unit 1 at [0.0, 60.0, 20.0] mm is 45.0 mm from the surface"),
        "{err}"
    );
    assert!(!dir.path().join("tube.textured.3mf").exists());
    assert!(!dir.path().join("tube.textured.report.json").exists());
}

#[test]
fn an_open_model_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("open.stl");
    let mut mesh = primitives::cylinder(15.0, 40.0, 48, 4);
    mesh.triangles.pop();
    std::fs::write(&path, stl::write_binary(&mesh, "open")).unwrap();
    write_hints(&path, &three_bumps("bump"));
    let out = apply(&[&path]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("not a closed solid") && stderr.contains("boundary edges"),
        "{stderr}"
    );
    assert!(!dir.path().join("open.textured.3mf").exists());
}

#[test]
fn missing_hints_and_overwriting_the_input_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let out = apply(&[&model]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("tube.tabby.json"));

    write_hints(&model, &three_bumps("bump"));
    let threemf = dir.path().join("tube.3mf");
    let converted = common::tabby()
        .arg("convert")
        .arg(&model)
        .arg(&threemf)
        .status()
        .unwrap();
    assert!(converted.success());
    std::fs::copy(
        tabby::hints::sidecar_path(&model),
        tabby::hints::sidecar_path(&threemf),
    )
    .unwrap();
    let before = std::fs::read(&threemf).unwrap();
    let out = apply(&[&threemf, Path::new("-o"), &threemf]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        std::fs::read(&threemf).unwrap(),
        before,
        "the input is untouched"
    );
    let out = apply(&[&model, Path::new("-o"), &dir.path().join("x.stl")]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_3mf_keeps_its_other_objects_and_the_named_one_is_textured() {
    let dir = tempfile::tempdir().unwrap();
    // Two objects: a cube named "base" and the cylinder named "tube".
    let tube = primitives::cylinder(15.0, 40.0, 96, 16);
    let mut cube = primitives::cube(10.0);
    cube = cube.transformed(|p| p + glam::DVec3::new(40.0, 0.0, 0.0), false);
    let model = tabby::io::Model {
        unit: tabby::io::Unit::Millimeter,
        objects: vec![
            tabby::io::Object {
                name: Some("base".into()),
                id: None,
                mesh: cube.clone(),
            },
            tabby::io::Object {
                name: Some("tube".into()),
                id: None,
                mesh: tube,
            },
        ],
        warnings: vec![],
    };
    let path = dir.path().join("pair.3mf");
    let bytes = tabby::io::threemf::write_model(&model, &Default::default()).unwrap();
    std::fs::write(&path, bytes).unwrap();
    let mut hints = three_bumps("bump");
    write_hints(&path, &hints);
    let out = apply(&[&path]);
    assert_eq!(out.status.code(), Some(2), "two objects and none named");
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"tube\""));

    hints["textures"][0]["object"] = json!("tube");
    write_hints(&path, &hints);
    let out = apply(&[&path]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result = io::read_path(&dir.path().join("pair.textured.3mf")).unwrap();
    assert_eq!(result.objects.len(), 2);
    let base = result
        .objects
        .iter()
        .find(|o| o.name.as_deref() == Some("base"))
        .unwrap();
    assert_eq!(base.mesh.triangles.len(), cube.triangles.len());
    let textured = result
        .objects
        .iter()
        .find(|o| o.name.as_deref() == Some("tube"))
        .unwrap();
    assert!(textured.mesh.triangles.len() > 96 * 16 * 2 + 2 * 96);
}

/// A unit demonstrated exactly on the seam of a periodic chart used to be refused as not
/// fitting: its centre fell between the two copies of the seam edge by a rounding error.
#[test]
fn a_unit_demonstrated_exactly_on_the_seam_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let grip = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/grip/grip.stl");
    let model = dir.path().join("grip.stl");
    std::fs::copy(&grip, &model).unwrap();
    // The grip's chart has its seam along the vertex column at +x.
    for at in [[16.0, 0.0, 15.0], [16.0, 0.0, 60.0]] {
        let hints = json!({
            "version": 1,
            "textures": [{
                "element": { "shape": { "circle": { "diameter": 4 } }, "depth": 0.8 },
                "demonstration": [ { "at": at } ],
                "pattern": "single",
                "region": { "smooth": { "max_angle": 30 } }
            }]
        });
        write_hints(&model, &hints);
        let out = apply(&[&model]);
        assert!(
            out.status.success(),
            "{at:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: Value = serde_json::from_slice(
            &std::fs::read(dir.path().join("grip.textured.report.json")).unwrap(),
        )
        .unwrap();
        let footprints = report["textures"][0]["footprints"].as_array().unwrap();
        assert_eq!(footprints.len(), 1, "one unit, whole across the seam");
    }
}

/// Replaces the first build item of a 3MF's model part with `items`.
fn place_item(path: &Path, items: &str) {
    use std::io::{Read, Write};
    let bytes = std::fs::read(path).unwrap();
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut writer = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).unwrap();
        let name = entry.name().unwrap().into_owned();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        if name.ends_with(".model") {
            let text = String::from_utf8(data).unwrap();
            let start = text.find("<item ").expect("a build item");
            let end = start + text[start..].find("/>").unwrap() + 2;
            data = format!("{}{items}{}", &text[..start], &text[end..]).into_bytes();
        }
        writer
            .start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        writer.write_all(&data).unwrap();
    }
    std::fs::write(path, writer.finish().unwrap().into_inner()).unwrap();
}

#[test]
fn build_space_points_are_mapped_through_the_placement() {
    // The tube, turned 90° about z and moved to (100, 50, 0) on the plate: the same units
    // demonstrated in plate coordinates give the same textured object as in its own frame.
    let dir = tempfile::tempdir().unwrap();
    let stl = common::write_cylinder(dir.path(), "tube", 16);
    let model = dir.path().join("placed.3mf");
    let out = common::tabby()
        .args(["convert"])
        .arg(&stl)
        .arg(&model)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    place_item(
        &model,
        r#"<item objectid="1" transform="0 1 0 -1 0 0 0 0 1 100 50 0"/>"#,
    );
    let object_points = [[15.0, 0.0, 12.0], [0.0, 15.0, 20.0], [-15.0, 0.0, 28.0]];
    let plate = |p: [f64; 3]| [100.0 - p[1], 50.0 + p[0], p[2]];
    let run = |space: &str, points: Vec<[f64; 3]>| -> Value {
        let mut hints = three_bumps("bump");
        hints["textures"][0]["space"] = json!(space);
        hints["textures"][0]["demonstration"] = json!(
            points
                .iter()
                .map(|p| json!({ "at": p }))
                .collect::<Vec<_>>()
        );
        write_hints(&model, &hints);
        let out = apply(&[&model]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(
            &std::fs::read(dir.path().join("placed.textured.report.json")).unwrap(),
        )
        .unwrap()
    };
    let own = run("object", object_points.to_vec());
    let placed = run("build", object_points.iter().map(|&p| plate(p)).collect());
    let centres = |r: &Value| -> Vec<Vec<f64>> {
        r["textures"][0]["footprints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                f["center"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    let (a, b) = (centres(&own), centres(&placed));
    assert_eq!(a.len(), 3);
    for (p, q) in a.iter().zip(&b) {
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() < 1e-6, "{p:?} vs {q:?}");
        }
    }
    // Placed twice, the plate's points could mean either copy: an error at `space`.
    place_item(
        &model,
        r#"<item objectid="1"/><item objectid="1" transform="1 0 0 0 1 0 0 0 1 60 0 0"/>"#,
    );
    let mut hints = three_bumps("bump");
    hints["textures"][0]["space"] = json!("build");
    write_hints(&model, &hints);
    let out = common::tabby()
        .args(["apply", "--json"])
        .arg(&model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(err["error"]["pointer"], "/textures/0/space", "{err}");
    assert!(
        err["error"]["message"]
            .as_str()
            .unwrap()
            .contains("placed 2 times")
    );
}

#[test]
fn generated_units_over_an_earlier_texture_are_an_overlap_error() {
    // Texture 0: one bump at 0°. Texture 1: a line shown at 20° and 30° in a region measured
    // along the surface (so it takes the first bump in), whose generated units reach over the
    // first bump although neither demonstrated point is on it.
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let at = |deg: f64| {
        let a = deg.to_radians();
        json!([15.0 * a.cos(), 15.0 * a.sin(), 20.0])
    };
    let bump =
        |d: f64| json!({ "shape": { "circle": { "diameter": d } }, "kind": "bump", "depth": 0.5 });
    write_hints(
        &model,
        &json!({
            "version": 1,
            "textures": [
                { "element": bump(4.0), "demonstration": [{ "at": at(0.0) }], "pattern": "single",
                  "region": { "smooth": { "max_angle": 30 } } },
                { "element": bump(2.0), "demonstration": [{ "at": at(20.0) }, { "at": at(30.0) }],
                  "region": { "within": { "center": at(20.0), "radius": 12 } } }
            ]
        }),
    );
    let out = common::tabby()
        .args(["apply", "--json"])
        .arg(&model)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(err["error"]["kind"], "overlap", "{err}");
    assert_eq!(err["error"]["pointer"], "/textures/1/demonstration");
    assert!(
        err["error"]["message"]
            .as_str()
            .unwrap()
            .contains("the units of texture 1 overlap the footprints of texture 0")
    );
    assert!(!model.with_extension("textured.3mf").exists());
}

#[test]
fn the_chordal_tolerance_sets_the_triangles_per_dome_and_the_report_counts_them() {
    let dir = tempfile::tempdir().unwrap();
    let grip = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/grip/grip.stl");
    let hints = grip.with_extension("tabby.json");
    let run = |tolerance: &str| {
        let output = dir.path().join(format!("grip-{tolerance}.3mf"));
        let out = common::tabby()
            .args(["apply", "--quiet", "--tolerance", tolerance])
            .arg(&grip)
            .arg("--hints")
            .arg(&hints)
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: Value =
            serde_json::from_slice(&std::fs::read(output.with_extension("report.json")).unwrap())
                .unwrap();
        let size = std::fs::metadata(&output).unwrap().len();
        assert_eq!(report["bytes"].as_u64(), Some(size));
        let v = &report["verification"][0];
        let (after, before) = (
            v["triangles"].as_u64().unwrap(),
            v["triangles_before"].as_u64(),
        );
        assert_eq!(before, Some(1152));
        let units = report["textures"][0]["pattern"]["units"].as_u64().unwrap();
        let per_unit = v["triangles_per_unit"].as_f64().unwrap();
        assert!((per_unit - (after - 1152) as f64 / units as f64).abs() < 1e-9);
        common::assert_checked_without_warnings(&output);
        per_unit
    };
    // A 4 mm dome 0.8 high on the grip's facets (each ring crosses several facet edges): a
    // few hundred triangles at the default 0.01 mm, fewer when coarser, more when finer.
    let default = run("0.01");
    assert!(
        (200.0..500.0).contains(&default),
        "{default} triangles per dome"
    );
    let coarse = run("0.05");
    let fine = run("0.005");
    assert!(
        coarse < default && default < fine,
        "{coarse} {default} {fine}"
    );
}

#[test]
fn a_models_own_pinched_vertex_is_not_blamed_on_the_texture() {
    // Two cubes that share one corner: a vertex where two fans of faces meet, which Manifold
    // splits on import (as in CGAL's cow). The texture, far from it, must still be accepted.
    let dir = tempfile::tempdir().unwrap();
    let mut mesh = primitives::cube(20.0);
    mesh.append(&primitives::cube(20.0).transformed(|p| p + 20.0, false));
    let model = dir.path().join("pinched.stl");
    std::fs::write(&model, stl::write_binary(&mesh, "pinched")).unwrap();
    write_hints(
        &model,
        &json!({
            "version": 1,
            "textures": [{
                "element": { "shape": { "circle": { "diameter": 4 } }, "depth": 0.8 },
                "demonstration": [{ "at": [0, 8, 8] }],
                "pattern": "single",
                "region": { "smooth": { "max_angle": 30 } }
            }]
        }),
    );
    let report = common::apply_report(&model, &dir.path().join("pinched.3mf"));
    let warnings = report["warnings"].to_string();
    assert!(
        warnings.contains("1 vertices where separate fans"),
        "{warnings}"
    );
    assert_eq!(report["verification"][0]["ok"], true);
}

#[test]
fn a_bump_on_the_face_the_part_rests_on_warns_and_an_emboss_there_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("block.stl");
    std::fs::write(&model, stl::write_binary(&primitives::cube(20.0), "block")).unwrap();
    for (kind, warns) in [("bump", true), ("emboss", false)] {
        write_hints(
            &model,
            &json!({
                "version": 1,
                "textures": [{
                    "element": { "shape": { "circle": { "diameter": 4 } }, "kind": kind, "depth": 0.6 },
                    "demonstration": [{ "at": [10, 10, 0] }],
                    "pattern": "single",
                    "region": { "smooth": { "max_angle": 30 } }
                }]
            }),
        );
        let report = common::apply_report(&model, &dir.path().join(format!("{kind}.3mf")));
        let warnings = report["warnings"].to_string();
        assert_eq!(
            warnings.contains("on the face the part rests on"),
            warns,
            "{kind}: {warnings}"
        );
    }
}
