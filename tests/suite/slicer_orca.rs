//! OrcaSlicer's newest project layout through `tabby apply` and `tabby check`: the start part
//! holds only components objects and every mesh object lives in its object's own file
//! `3D/Objects/NAME_K.model`, all of them `type="model"` (modifiers and negative volumes
//! too: only `Metadata/model_settings.config` says what a part is). The project, made in the
//! test as OrcaSlicer's exporter lays it out (`common::bambu`, `Writer::Orca`), holds two
//! objects: a grip (a tube, a modifier and a negative volume) and a cap. The grip's tube is
//! textured as a part of its own printed by extruder 2; the cap's file and every other part
//! keep their bytes; our reader and lib3mf read it back, and `tabby check` checks the model
//! parts only.

use super::apply_separate::{texture, write_hints};
use super::slicer_bambu::{element, entry_text};
use crate::common::{self, bambu};

use glam::DVec3;
use serde_json::Value;
use std::path::{Path, PathBuf};
use tabby::io::threemf::{self, PartKind};
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, primitives};

const CONFIG: &str = "Metadata/model_settings.config";

/// The grip's id (after its three parts) and the cap's (after its one part, id 5).
const GRIP: u32 = 4;
const CAP: u32 = 6;

/// The two-object project in `dir/desk.3mf`, and the meshes of the tube, the modifier, the
/// negative volume and the cap.
fn orca_project(dir: &Path) -> (PathBuf, [Mesh; 4]) {
    orca_project_by(dir, bambu::Writer::Orca)
}

fn orca_project_by(dir: &Path, writer: bambu::Writer) -> (PathBuf, [Mesh; 4]) {
    orca_project_painted(dir, writer, None)
}

/// The project with the tube's every face painted with `paint`, when given.
fn orca_project_painted(
    dir: &Path,
    writer: bambu::Writer,
    paint: Option<&str>,
) -> (PathBuf, [Mesh; 4]) {
    let meshes = [
        primitives::cylinder(15.0, 40.0, 96, 16),
        primitives::cube(10.0),
        primitives::cube(4.0),
        primitives::cube(6.0),
    ];
    let part = |name, subtype, mesh, offset, extruder| bambu::Part {
        name,
        subtype,
        mesh,
        offset,
        extruder,
        paint: None,
    };
    let grip = [
        bambu::Part {
            paint,
            ..part("tube", "normal_part", &meshes[0], DVec3::ZERO, None)
        },
        part(
            "infill modifier",
            "modifier_part",
            &meshes[1],
            DVec3::new(-5.0, -5.0, 30.0),
            Some(3),
        ),
        part(
            "negative",
            "negative_part",
            &meshes[2],
            DVec3::new(-2.0, -2.0, 2.0),
            None,
        ),
    ];
    let cap = [part("cap", "normal_part", &meshes[3], DVec3::ZERO, None)];
    let objects = [
        bambu::Object {
            name: "grip",
            parts: &grip,
            at: DVec3::new(100.0, 128.0, 0.0),
        },
        bambu::Object {
            name: "cap",
            parts: &cap,
            at: DVec3::new(160.0, 128.0, 0.0),
        },
    ];
    assert_eq!(bambu::ids(&objects)[0].1, GRIP);
    assert_eq!(bambu::ids(&objects)[1].1, CAP);
    let path = dir.join("desk.3mf");
    std::fs::write(&path, bambu::package(&objects, writer)).unwrap();
    (path, meshes)
}

fn check_text(file: &Path) -> String {
    let out = common::tabby().arg("check").arg(file).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    common::assert_checked_without_warnings(file);
    String::from_utf8(out.stdout).unwrap()
}

fn volume(mesh: &Mesh) -> f64 {
    validate(mesh, &ValidateOptions::DEFAULT).volume
}

#[test]
fn the_newest_orca_layout_is_textured_as_a_part_and_written_back() {
    let dir = tempfile::tempdir().unwrap();
    let (project, meshes) = orca_project(dir.path());
    let grip_file = bambu::object_file(bambu::Writer::Orca, "grip", 1);
    let cap_file = bambu::object_file(bambu::Writer::Orca, "cap", 2);

    // `tabby check` on the input: two objects, the modifier and the negative volume listed
    // but not counted in the volume.
    let text = check_text(&project);
    assert!(text.contains(": 2 objects, "), "{text}");
    let printed = volume(&meshes[0]) + volume(&meshes[3]);
    let said = common::check_volume(&text);
    assert!(
        (said - printed).abs() < 0.01,
        "only the tube and the cap count ({printed:.6}; the modifier alone is 1000 mm³): {text}"
    );
    assert!(
        text.contains("grip / infill modifier: modifier_part, not printed, not checked"),
        "{text}"
    );
    assert!(
        text.contains("grip / negative: negative_part, not printed, not checked"),
        "{text}"
    );

    let mut t = texture("bump", "flat", 12.0);
    t["object"] = Value::from("grip");
    write_hints(&project, vec![t]);
    let output = dir.path().join("desk.textured.3mf");
    let r = common::apply_ok(
        &project,
        &output,
        &["--json", "--separate-volume", "--texture-extruder", "2"],
    );
    let v = &r["verification"][0];
    assert_eq!(v["layout"], "bambu_parts");
    let parts = v["parts"].as_array().unwrap();
    assert_eq!(parts[0]["object_id"], 1);
    assert_eq!(parts[1]["object_id"], 7, "a new id above every other");
    assert_eq!(parts[1]["extruder"], 2);

    // Our reader: the grip's parts in order; the cap as it was.
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let before = threemf::read(&std::fs::read(&project).unwrap()).unwrap();
    let got = package.slicer_parts(GRIP).unwrap();
    let summary: Vec<(Option<&str>, PartKind)> =
        got.iter().map(|p| (p.name.as_deref(), p.kind)).collect();
    assert_eq!(
        summary,
        vec![
            (Some("tube base"), PartKind::Model),
            (Some("tube texture"), PartKind::Model),
            (Some("infill modifier"), PartKind::Modifier),
            (Some("negative"), PartKind::Negative),
        ]
    );
    let was = before.slicer_parts(GRIP).unwrap();
    for k in [2, 3] {
        assert_eq!(got[k].mesh, was[k - 1].mesh, "part {k}");
    }
    let cap = package.slicer_parts(CAP).unwrap();
    assert_eq!(cap.len(), 1);
    assert_eq!(cap[0].mesh, before.slicer_parts(CAP).unwrap()[0].mesh);

    // The bytes: the cap's file is untouched; in the grip's, the new mesh object is
    // `type="model"` as OrcaSlicer writes every one, and the other parts are as they were.
    assert_eq!(
        entry_text(&project, &cap_file),
        entry_text(&output, &cap_file)
    );
    let (was, now) = (
        entry_text(&project, &grip_file),
        entry_text(&output, &grip_file),
    );
    for id in [2, 3] {
        let start = format!("<object id=\"{id}\"");
        assert_eq!(
            element(&was, &start, "</object>"),
            element(&now, &start, "</object>")
        );
    }
    let new_object = element(&now, "<object id=\"7\"", "</object>");
    assert!(new_object.contains("type=\"model\""), "{new_object}");
    let root = entry_text(&output, "3D/3dmodel.model");
    assert!(!root.contains("<mesh"), "the root holds only components");
    let grip_components = element(&root, "<object id=\"4\"", "</object>");
    assert!(
        grip_components.contains(&format!("p:path=\"/{grip_file}\" objectid=\"7\"")),
        "{grip_components}"
    );
    let (was, now) = (entry_text(&project, CONFIG), entry_text(&output, CONFIG));
    assert_eq!(
        element(&was, "<object id=\"6\"", "</object>"),
        element(&now, "<object id=\"6\"", "</object>")
    );
    let texture_part = element(&now, "<part id=\"7\"", "</part>");
    assert!(texture_part.contains("<metadata key=\"extruder\" value=\"2\"/>"));

    // `tabby check` on the output: the base and the texture of the grip and the cap.
    let text = check_text(&output);
    assert!(text.contains(": 2 objects, 3 parts, "), "{text}");

    // lib3mf's strict reader: input and output, every mesh object closed.
    if let Some(v) = common::lib3mf_strict(&[project.clone(), output.clone()]) {
        assert_eq!(v[0].error, None, "the input: {:?}", v[0].warnings);
        assert_eq!(v[1].error, None, "{:?}", v[1].warnings);
        assert!(v[1].manifold_and_oriented);
    }
}

#[test]
fn the_newest_orca_layout_is_textured_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let (project, _) = orca_project(dir.path());
    let mut t = texture("bump", "flat", 12.0);
    t["object"] = Value::from("grip");
    write_hints(&project, vec![t]);
    let output = dir.path().join("out.3mf");
    common::apply_ok(&project, &output, &["--json"]);
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let before = threemf::read(&std::fs::read(&project).unwrap()).unwrap();
    let (got, was) = (
        package.slicer_parts(GRIP).unwrap(),
        before.slicer_parts(GRIP).unwrap(),
    );
    assert_eq!(got.len(), 3);
    assert!(got[0].mesh.triangles.len() > was[0].mesh.triangles.len());
    for k in 1..3 {
        assert_eq!(got[k].mesh, was[k].mesh, "part {k}");
        assert_eq!(got[k].kind, was[k].kind);
    }
    let text = check_text(&output);
    assert!(text.contains(": 2 objects, "), "{text}");
    if let Some(v) = common::lib3mf_strict(std::slice::from_ref(&output)) {
        assert_eq!(v[0].error, None, "{:?}", v[0].warnings);
    }
}

#[test]
fn the_build_item_flags_orca_writes_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let (project, _) = orca_project_by(dir.path(), bambu::Writer::OrcaExact);
    let text = check_text(&project);
    assert!(text.contains(": 2 objects, "), "{text}");
    assert!(text.contains("grip / tube: "), "{text}");
    let mut t = texture("bump", "flat", 12.0);
    t["object"] = Value::from("grip");
    write_hints(&project, vec![t]);
    let output = dir.path().join("out.3mf");
    common::apply_ok(&project, &output, &["--json", "--separate-volume"]);
    let root = entry_text(&output, "3D/3dmodel.model");
    assert!(
        root.contains(" printable=\"1\" auto_drop=\"0\""),
        "kept: {root}"
    );
}

/// The corners of each `<triangle>` of `object` in `text` (a model file), in order, and
/// whether it carries `paint`.
fn triangles_of(text: &str, object: &str, paint: &str) -> Vec<([[u64; 3]; 3], bool)> {
    let element = element(text, object, "</object>");
    let number = |tag: &str, name: &str| -> String {
        let start = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[start..start + tag[start..].find('"').unwrap()].to_owned()
    };
    let vertices: Vec<[u64; 3]> = element
        .split("<vertex ")
        .skip(1)
        .map(|t| {
            let tag = format!(" {t}");
            ["x", "y", "z"].map(|c| number(&tag, c).parse::<f64>().unwrap().to_bits())
        })
        .collect();
    element
        .split("<triangle ")
        .skip(1)
        .map(|t| {
            let tag = &t[..t.find("/>").unwrap()];
            let tag = format!(" {tag}");
            let corners =
                ["v1", "v2", "v3"].map(|v| vertices[number(&tag, v).parse::<usize>().unwrap()]);
            (corners, tag.contains(paint))
        })
        .collect()
}

#[test]
fn the_paint_of_faces_the_texture_left_alone_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let paint = "paint_color=\"8\"";
    let (project, _) = orca_project_painted(dir.path(), bambu::Writer::Orca, Some(paint));
    let mut t = texture("bump", "flat", 12.0);
    t["object"] = Value::from("grip");
    write_hints(&project, vec![t]);
    let output = dir.path().join("out.3mf");
    common::apply_ok(&project, &output, &["--json", "--separate-volume"]);
    let file = bambu::object_file(bambu::Writer::Orca, "grip", 1);
    let was = triangles_of(&entry_text(&project, &file), "<object id=\"1\"", paint);
    let now = triangles_of(&entry_text(&output, &file), "<object id=\"1\"", paint);
    assert!(was.iter().all(|(_, painted)| *painted));
    let old: std::collections::HashSet<[[u64; 3]; 3]> = was.iter().map(|(c, _)| *c).collect();
    // A face is painted exactly when it is one of the input's, corners in the same order.
    for (corners, painted) in &now {
        assert_eq!(*painted, old.contains(corners), "{corners:?}");
    }
    let kept = now.iter().filter(|(_, p)| *p).count();
    assert!(
        kept > was.len() * 9 / 10 && kept < was.len(),
        "three bumps cut a few faces of {}: {kept} kept",
        was.len()
    );
    // The texture part is new: none of its faces is painted.
    let texture_part = triangles_of(&entry_text(&output, &file), "<object id=\"7\"", paint);
    assert!(!texture_part.is_empty() && texture_part.iter().all(|(_, p)| !p));
    // lib3mf's strict reader refuses OrcaSlicer's paint attributes (they have no namespace),
    // in the input as in the output: it says the same of both.
    if let Some(v) = common::lib3mf_strict(&[project.clone(), output.clone()]) {
        assert!(v[0].error.is_some(), "the input's paint");
        assert_eq!(v[0].error, v[1].error);
    }
}
