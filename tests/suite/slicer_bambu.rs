//! OrcaSlicer / Bambu Studio projects through `tabby apply`, on a project made in the test as
//! their exporter lays it out (`common::bambu`): an object of a model part, a modifier and a
//! negative volume. `--separate-volume --texture-extruder 2` adds the texture as a
//! `normal_part` of the same object printed by extruder 2; the base keeps its settings, and
//! every other part (its mesh object, component and `<part>` entry) keeps its bytes. Our reader
//! and lib3mf read the result back. The hints' `part` names the part to texture; a part that
//! does not exist or is not a model part is an error that lists the parts.

use super::apply_separate::{texture, write_hints};
use crate::common::{self, bambu};

use glam::DVec3;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use tabby::io::threemf::{self, PartKind};
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, primitives};

const CONFIG: &str = "Metadata/model_settings.config";
const OBJECTS: &str = "3D/Objects/object_1.model";

/// The tube (a model part, in the object's frame as stored), a modifier cube above it and a
/// negative cube inside it, written to `dir/grip.3mf`; `extra` adds parts.
fn grip_project(dir: &Path, extra: &[bambu::Part]) -> (PathBuf, Vec<Mesh>) {
    let tube = primitives::cylinder(15.0, 40.0, 96, 16);
    let modifier = primitives::cube(10.0);
    let negative = primitives::cube(4.0);
    let mut parts = vec![
        bambu::Part {
            name: "tube",
            subtype: "normal_part",
            mesh: &tube,
            offset: DVec3::ZERO,
            extruder: None,
            paint: None,
        },
        bambu::Part {
            name: "infill modifier",
            subtype: "modifier_part",
            mesh: &modifier,
            offset: DVec3::new(-5.0, -5.0, 30.0),
            extruder: Some(3),
            paint: None,
        },
        bambu::Part {
            name: "negative",
            subtype: "negative_part",
            mesh: &negative,
            offset: DVec3::new(-2.0, -2.0, 2.0),
            extruder: None,
            paint: None,
        },
    ];
    let meshes = vec![tube.clone(), modifier.clone(), negative.clone()];
    parts.extend_from_slice(extra);
    let path = dir.join("grip.3mf");
    let bytes = bambu::project("grip", &parts, DVec3::new(128.0, 128.0, 0.0));
    std::fs::write(&path, bytes).unwrap();
    (path, meshes)
}

/// The text of the package entry `name` of the 3MF `file`.
pub(crate) fn entry_text(file: &Path, name: &str) -> String {
    let package = threemf::read(&std::fs::read(file).unwrap()).unwrap();
    String::from_utf8(package.entry(name).unwrap().to_vec()).unwrap()
}

/// The text of the element that starts with `start` in `text`, through `end`.
pub(crate) fn element<'a>(text: &'a str, start: &str, end: &str) -> &'a str {
    let i = text
        .find(start)
        .unwrap_or_else(|| panic!("no {start} in {text}"));
    let j = text[i..].find(end).unwrap() + i + end.len();
    &text[i..j]
}

fn solid(mesh: &Mesh) -> usize {
    let r = validate(mesh, &ValidateOptions::DEFAULT);
    assert!(r.is_printable(), "{:?}", r.errors());
    r.component_count
}

#[test]
fn a_bambu_object_gets_its_texture_as_a_normal_part_printed_by_its_own_extruder() {
    let dir = tempfile::tempdir().unwrap();
    let (project, meshes) = grip_project(dir.path(), &[]);
    write_hints(&project, vec![texture("bump", "flat", 12.0)]);
    let output = dir.path().join("textured.3mf");
    let r = common::apply_ok(
        &project,
        &output,
        &["--json", "--separate-volume", "--texture-extruder", "2"],
    );
    let v = &r["verification"][0];
    assert_eq!(v["layout"], "bambu_parts");
    let parts = v["parts"].as_array().unwrap();
    assert_eq!(
        parts[0]["object_id"], 1,
        "the tube's mesh object is the base"
    );
    assert_eq!(parts[0]["name"], "tube base");
    assert_eq!(parts[1]["object_id"], 5, "a new id above the object's 4");
    assert_eq!(parts[1]["name"], "tube texture");
    assert_eq!(parts[1]["extruder"], 2);

    // Our reader: the object's parts in order, the texture beside the base, the modifier and
    // the negative volume as they were.
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let got = package.slicer_parts(4).unwrap();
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
    assert_eq!(solid(&got[0].mesh), 1);
    assert_eq!(solid(&got[1].mesh), 3, "one solid per bump");
    let moved = |m: &Mesh, d: DVec3| m.transformed(|p| p + d, false);
    for (k, (m, d)) in [
        (&meshes[1], DVec3::new(-5.0, -5.0, 30.0)),
        (&meshes[2], DVec3::new(-2.0, -2.0, 2.0)),
    ]
    .into_iter()
    .enumerate()
    {
        assert_eq!(got[k + 2].mesh, moved(m, d), "part {}", k + 2);
    }

    // The bytes: the other parts' mesh objects, components and settings are as they were.
    let (was, now) = (entry_text(&project, OBJECTS), entry_text(&output, OBJECTS));
    for id in [2, 3] {
        let start = format!("<object id=\"{id}\"");
        assert_eq!(
            element(&was, &start, "</object>"),
            element(&now, &start, "</object>")
        );
    }
    let new_object = element(&now, "<object id=\"5\"", "</object>");
    assert!(new_object.contains("type=\"model\""), "{new_object}");
    assert!(
        new_object.contains("p:UUID=\"")
            && !new_object.contains("00010000-81cb-4c03-9d28-80fed5dfa1dc"),
        "a UUID of its own: {new_object}"
    );
    let (was, now) = (entry_text(&project, CONFIG), entry_text(&output, CONFIG));
    for id in [2, 3] {
        let start = format!("<part id=\"{id}\"");
        assert_eq!(
            element(&was, &start, "</part>"),
            element(&now, &start, "</part>")
        );
    }
    let texture_part = element(&now, "<part id=\"5\"", "</part>");
    let n = got[1].mesh.triangles.len();
    for wanted in [
        "subtype=\"normal_part\"".to_owned(),
        "<metadata key=\"name\" value=\"tube texture\"/>".to_owned(),
        "<metadata key=\"extruder\" value=\"2\"/>".to_owned(),
        "<metadata key=\"matrix\" value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>".to_owned(),
        format!("<mesh_stat face_count=\"{n}\""),
    ] {
        assert!(texture_part.contains(&wanted), "{wanted}: {texture_part}");
    }
    assert!(!texture_part.contains("source_file"), "{texture_part}");
    let base_part = element(&now, "<part id=\"1\"", "</part>");
    assert!(
        !base_part.contains("extruder"),
        "the base keeps its own: {base_part}"
    );
    let total: usize = got.iter().map(|p| p.mesh.triangles.len()).sum();
    assert!(
        now.contains(&format!("<metadata face_count=\"{total}\"/>")),
        "{now}"
    );
    let root = entry_text(&output, "3D/3dmodel.model");
    let components = element(&root, "<components>", "</components>");
    let ids: Vec<&str> = components
        .match_indices("objectid=\"")
        .map(|(i, _)| &components[i + 10..i + 11])
        .collect();
    assert_eq!(ids, vec!["1", "5", "2", "3"], "{components}");

    // lib3mf's strict reader: the production layout, five mesh objects, each closed.
    // The project made in the test passes it too.
    if let Some(v) = common::lib3mf_strict(&[project.clone(), output.clone()]) {
        assert_eq!(v[0].error, None, "the input: {:?}", v[0].warnings);
        assert_eq!(v[1].error, None, "{:?}", v[1].warnings);
        assert_eq!(v[1].meshes, 4);
        assert!(v[1].manifold_and_oriented);
    }
}

#[test]
fn the_hints_name_the_part_and_a_wrong_one_is_an_error_listing_the_parts() {
    let dir = tempfile::tempdir().unwrap();
    let cap = primitives::cube(6.0);
    let second = bambu::Part {
        name: "cap",
        subtype: "normal_part",
        mesh: &cap,
        offset: DVec3::new(-3.0, -3.0, 40.0),
        extruder: None,
        paint: None,
    };
    let (project, _) = grip_project(dir.path(), &[second]);
    let output = dir.path().join("out.3mf");
    let apply = |part: Option<Value>| {
        let mut t = texture("bump", "flat", 12.0);
        if let Some(p) = part {
            t["part"] = p;
        }
        write_hints(&project, vec![t]);
        let _ = std::fs::remove_file(&output);
        common::tabby()
            .args(["apply", "--json"])
            .arg(&project)
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap()
    };
    let refused = |part: Option<Value>, pointer: &str, wanted: &[&str]| {
        let out = apply(part);
        assert_eq!(out.status.code(), Some(2));
        let err: Value = serde_json::from_slice(&out.stderr).unwrap();
        assert_eq!(err["error"]["pointer"], pointer, "{err}");
        let message = err["error"]["message"].as_str().unwrap();
        for w in wanted {
            assert!(message.contains(w), "{w}: {message}");
        }
        assert!(!output.exists());
    };
    let listing = "0 \"tube\" (normal_part), 1 \"infill modifier\" (modifier_part), \
                   2 \"negative\" (negative_part), 3 \"cap\" (normal_part)";
    refused(None, "/textures/0", &["2 model parts", listing]);
    refused(
        Some(json!(1)),
        "/textures/0/part",
        &["modifier_part", listing],
    );
    refused(Some(json!(7)), "/textures/0/part", &["no part 7", listing]);
    refused(
        Some(json!("lid")),
        "/textures/0/part",
        &["no part named \"lid\""],
    );

    // By name, without --separate-volume: the tube is textured in place, the rest kept.
    let out = apply(Some(json!("tube")));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let before = threemf::read(&std::fs::read(&project).unwrap()).unwrap();
    let (got, was) = (
        package.slicer_parts(5).unwrap(),
        before.slicer_parts(5).unwrap(),
    );
    assert_eq!(got.len(), 4);
    assert!(got[0].mesh.triangles.len() > was[0].mesh.triangles.len());
    for k in 1..4 {
        assert_eq!(got[k].mesh, was[k].mesh, "part {k}");
        assert_eq!(got[k].name, was[k].name);
    }
    let config = entry_text(&output, CONFIG);
    let total: usize = got.iter().map(|p| p.mesh.triangles.len()).sum();
    assert!(
        config.contains(&format!("<metadata face_count=\"{total}\"/>")),
        "{config}"
    );
}
