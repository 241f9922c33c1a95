//! `tabby apply --separate-volume` end to end: the bumps come out as a part of their own
//! beside the base, each part a closed solid by our validator and by programs we did not
//! write; an emboss, a hole, an object made of components and overlapping textures are
//! usage errors that write nothing.

use crate::common;

use serde_json::{Value, json};
use std::path::Path;
use std::process::Output;
use tabby::io::threemf;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, primitives};

/// One texture of three circles of diameter 4 on the cylinder's side, `kind`, 0.8 deep.
pub(crate) fn texture(kind: &str, profile: &str, z: f64) -> Value {
    json!({
        "element": {
            "shape": { "circle": { "diameter": 4 } },
            "kind": kind,
            "depth": 0.8,
            "profile": profile
        },
        "demonstration": [
            { "at": [15.2, 0, z] },
            { "at": [0, 15, z + 8.0] },
            { "at": [-15, 0.3, z + 16.0] }
        ],
        "pattern": "single",
        "region": { "smooth": { "max_angle": 30 } }
    })
}

pub(crate) fn write_hints(model: &Path, textures: Vec<Value>) {
    let hints = json!({ "version": 1, "textures": textures });
    std::fs::write(
        tabby::hints::sidecar_path(model),
        serde_json::to_string_pretty(&hints).unwrap(),
    )
    .unwrap();
}

fn apply_separate(model: &Path, output: &Path) -> Output {
    common::tabby()
        .args(["apply", "--separate-volume", "--json"])
        .arg(model)
        .arg("-o")
        .arg(output)
        .output()
        .unwrap()
}

pub(crate) fn report(output: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(output.with_extension("report.json")).unwrap()).unwrap()
}

/// Our validator's verdict on one part: (volume, components); panics unless it is clean.
fn solid(mesh: &Mesh, what: &str) -> (f64, usize) {
    let r = validate(mesh, &ValidateOptions::DEFAULT);
    assert!(
        r.is_strictly_clean(),
        "{what}: {:?} {:?}",
        r.errors(),
        r.warnings()
    );
    (r.volume, r.component_count)
}

/// `prusa-slicer --info`'s blocks, one per object it loaded: `(manifold, volume)`.
fn prusa_objects(file: &Path) -> Option<Vec<(String, f64)>> {
    let info = common::prusa_info(file)?;
    let mut out = Vec::new();
    let mut manifold = String::new();
    for (k, v) in info {
        match k.as_str() {
            "manifold" => manifold = v,
            "volume" => out.push((manifold.clone(), v.parse().unwrap())),
            _ => {}
        }
    }
    Some(out)
}

#[test]
fn bumps_become_a_texture_part_beside_the_base() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let input_volume = primitives::cylinder(15.0, 40.0, 96, 16).signed_volume();
    for profile in ["flat", "dome"] {
        write_hints(&model, vec![texture("bump", profile, 12.0)]);
        let output = dir.path().join(format!("tube-{profile}.3mf"));
        let out = apply_separate(&model, &output);
        assert!(
            out.status.success(),
            "{profile}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r = report(&output);
        let v = &r["verification"][0];
        assert_eq!(v["layout"], "components");
        let parts = v["parts"].as_array().unwrap();
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0]["role"], "base");
        // An STL's object has no name: the parts are called what they are.
        assert_eq!(parts[0]["name"], "base");
        assert_eq!(parts[1]["role"], "texture");
        assert_eq!(parts[1]["name"], "texture");
        assert_eq!(parts[1]["components"], 3, "one solid per bump");
        let part_volume = |k: usize| parts[k]["volume"].as_f64().unwrap();
        assert!(
            (v["volume_after"].as_f64().unwrap() - part_volume(0) - part_volume(1)).abs() < 1e-9
        );
        assert!((part_volume(0) - input_volume).abs() < 1e-6 * input_volume);

        // The 3MF: the object is a components object of the two parts, at the reported ids.
        let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
        let built = package.to_model();
        assert_eq!(built.objects.len(), 1, "one build item");
        let object = built.objects[0].id.unwrap();
        let got = package.object_parts(object).unwrap();
        assert_eq!(got.len(), 2);
        for (k, part) in got.iter().enumerate() {
            assert_eq!(part.id.map(u64::from), parts[k]["object_id"].as_u64());
            assert_eq!(part.name.as_deref(), parts[k]["name"].as_str());
        }
        let (base, _) = solid(&got[0].mesh, "base");
        let (bumps, components) = solid(&got[1].mesh, "texture");
        assert_eq!(components, 3);
        assert!((base - part_volume(0)).abs() < 1e-9 * base);
        // A circle's footprint on the 96-gon is within a per cent of its area.
        let disc = std::f64::consts::PI * 4.0 * 0.8;
        let expected = 3.0
            * if profile == "flat" {
                disc
            } else {
                disc * 2.0 / 3.0
            };
        assert!(
            (bumps - expected).abs() < 0.05 * expected,
            "{profile}: texture volume {bumps}, expected {expected}"
        );

        // Checkers we did not write: lib3mf reads two manifold meshes; PrusaSlicer (which
        // loads the components of an object as objects of their own) finds both manifold.
        if let Some(v) = common::lib3mf_strict(std::slice::from_ref(&output)) {
            assert_eq!(v[0].error, None);
            assert_eq!(v[0].meshes, 2);
            assert!(v[0].manifold_and_oriented);
        }
        if let Some(objects) = prusa_objects(&output) {
            assert_eq!(objects.len(), 2, "{objects:?}");
            assert!(objects.iter().all(|(m, _)| m == "yes"), "{objects:?}");
            let total: f64 = objects.iter().map(|o| o.1).sum();
            assert!((total - base - bumps).abs() < 1e-3 * total, "{objects:?}");
        }
        // trimesh, part by part: the base one watertight body, the texture three.
        if let Some(lines) = common::python_json_lines(
            "trimesh_parts.py",
            &["trimesh", "lxml", "networkx"],
            std::slice::from_ref(&output),
        ) {
            let got = lines[0]["parts"].as_array().unwrap();
            assert_eq!(got.len(), 2, "{got:?}");
            for p in got {
                assert_eq!(p["watertight"], true, "{p}");
                assert_eq!(p["winding_consistent"], true, "{p}");
            }
            let bodies: Vec<u64> = got.iter().map(|p| p["bodies"].as_u64().unwrap()).collect();
            assert_eq!(bodies, vec![1, 3], "{got:?}");
            let volumes: f64 = got.iter().map(|p| p["volume"].as_f64().unwrap()).sum();
            assert!((volumes - base - bumps).abs() < 1e-6 * volumes);
        }
        // `tabby check` checks the parts one by one.
        let check = common::tabby().arg("check").arg(&output).output().unwrap();
        let text = String::from_utf8_lossy(&check.stdout);
        assert!(check.status.success(), "{text}");
        assert!(text.contains(": 1 object, 2 parts, "), "{text}");
        common::assert_checked_without_warnings(&output);
    }
}

#[test]
fn an_emboss_or_a_hole_cannot_be_separated() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    for kind in ["emboss", "hole"] {
        write_hints(
            &model,
            vec![texture("bump", "flat", 6.0), texture(kind, "flat", 10.0)],
        );
        let output = dir.path().join("out.3mf");
        let out = apply_separate(&model, &output);
        assert_eq!(out.status.code(), Some(2), "{kind}");
        let err: Value = serde_json::from_slice(&out.stderr).unwrap();
        assert_eq!(err["error"]["kind"], "separate_volume");
        assert_eq!(err["error"]["pointer"], "/textures/1/element/kind");
        let message = err["error"]["message"].as_str().unwrap();
        assert!(
            message.contains("removes material") && message.contains(kind),
            "{message}"
        );
        assert!(!output.exists() && !output.with_extension("report.json").exists());
    }
}

#[test]
fn textures_on_one_object_join_one_part_and_may_not_overlap_in_either_mode() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let output = dir.path().join("two.3mf");
    // Apart: six bumps in one texture part.
    write_hints(
        &model,
        vec![texture("bump", "flat", 6.0), texture("bump", "cone", 20.0)],
    );
    let out = apply_separate(&model, &output);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    assert_eq!(r["verification"][0]["parts"][1]["components"], 6);
    // The second texture's first unit on the first one's.
    let mut second = texture("bump", "flat", 14.0);
    second["demonstration"][0]["at"] = json!([15.2, 1.0, 6.0]);
    write_hints(&model, vec![texture("bump", "flat", 6.0), second]);
    std::fs::remove_file(&output).unwrap();
    let out = apply_separate(&model, &output);
    assert_eq!(out.status.code(), Some(2));
    let err: Value = serde_json::from_slice(&out.stderr).unwrap();
    let expect_overlap = |err: &Value| {
        assert_eq!(err["error"]["kind"], "overlap");
        // The unit shown on the first texture's bump is named.
        assert_eq!(err["error"]["pointer"], "/textures/1/demonstration/0/at");
        let message = err["error"]["message"].as_str().unwrap();
        assert!(
            message.contains("unit 0 of texture 1 stands on the footprints of texture 0"),
            "{message}"
        );
    };
    expect_overlap(&err);
    assert!(!output.exists());
    // Without --separate-volume the second bump would stand on the first: the same error.
    let out = common::tabby()
        .args(["apply", "--json", "-o"])
        .arg(&output)
        .arg(&model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    expect_overlap(&serde_json::from_slice(&out.stderr).unwrap());
    assert!(!output.exists());
}

#[test]
fn an_object_made_of_components_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    write_hints(&model, vec![texture("bump", "flat", 12.0)]);
    let first = dir.path().join("tube-parts.3mf");
    assert!(apply_separate(&model, &first).status.success());
    // Its output holds the tube as components: texturing it again as parts is refused.
    let hints = tabby::hints::sidecar_path(&model);
    std::fs::copy(&hints, tabby::hints::sidecar_path(&first)).unwrap();
    let again = dir.path().join("again.3mf");
    let out = apply_separate(&first, &again);
    assert_eq!(out.status.code(), Some(2));
    let err: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(err["error"]["kind"], "separate_volume");
    assert!(
        err["error"]["message"]
            .as_str()
            .unwrap()
            .contains("components"),
        "{err}"
    );
    assert!(!again.exists());
}

#[test]
fn a_plain_3mf_keeps_its_other_object_and_gets_parts() {
    let dir = tempfile::tempdir().unwrap();
    let cube = primitives::cube(10.0).transformed(|p| p + glam::DVec3::new(40.0, 0.0, 0.0), false);
    let model = tabby::io::Model {
        unit: tabby::io::Unit::Millimeter,
        objects: vec![
            tabby::io::Object {
                name: Some("block".into()),
                id: None,
                mesh: cube.clone(),
            },
            tabby::io::Object {
                name: Some("tube".into()),
                id: None,
                mesh: primitives::cylinder(15.0, 40.0, 96, 16),
            },
        ],
        warnings: vec![],
    };
    let path = dir.path().join("pair.3mf");
    std::fs::write(
        &path,
        threemf::write_model(&model, &Default::default()).unwrap(),
    )
    .unwrap();
    let mut t = texture("bump", "chamfer", 12.0);
    t["object"] = json!("tube");
    write_hints(&path, vec![t]);
    let output = dir.path().join("pair-parts.3mf");
    let out = apply_separate(&path, &output);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    let parts = r["verification"][0]["parts"].as_array().unwrap();
    // Objects 1 and 2 were there: the parts take the next ids.
    assert_eq!(parts[0]["object_id"], 3);
    assert_eq!(parts[1]["object_id"], 4);
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    assert_eq!(package.object_mesh(1).unwrap(), cube);
    let got = package.object_parts(2).unwrap();
    assert_eq!(got.len(), 2);
    solid(&got[0].mesh, "base");
    assert_eq!(solid(&got[1].mesh, "texture").1, 3);
    if let Some(v) = common::lib3mf_strict(std::slice::from_ref(&output)) {
        assert_eq!(v[0].error, None);
        assert_eq!(v[0].meshes, 3);
        assert!(v[0].manifold_and_oriented);
    }
}

#[test]
fn a_prusa_project_gets_two_volumes_of_one_object() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let project = dir.path().join("project.3mf");
    common::prusa_export_3mf(&prusa, &model, &project);
    // Demonstrations in the object's own frame, as the project stores it.
    let package = threemf::read(&std::fs::read(&project).unwrap()).unwrap();
    let (id, _, _) = package.objects()[0];
    let b = package.object_mesh(id).unwrap().bounds();
    let mut t = texture("bump", "dome", b.min.z + 12.0);
    let c = (b.min + b.max) * 0.5;
    for d in t["demonstration"].as_array_mut().unwrap() {
        let at = d["at"].as_array().unwrap();
        d["at"] = json!([
            at[0].as_f64().unwrap() + c.x,
            at[1].as_f64().unwrap() + c.y,
            at[2].as_f64().unwrap()
        ]);
    }
    write_hints(&project, vec![t]);
    let output = dir.path().join("textured.3mf");
    let out = apply_separate(&project, &output);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    let v = &r["verification"][0];
    assert_eq!(v["layout"], "prusa_volumes");
    let parts = v["parts"].as_array().unwrap();
    let n = v["triangles"].as_u64().unwrap();
    let first_texture = parts[0]["triangles"].as_u64().unwrap();
    assert_eq!(parts[0]["triangle_range"], json!([0, first_texture - 1]));
    assert_eq!(parts[1]["triangle_range"], json!([first_texture, n - 1]));
    assert_eq!(parts[1]["prusa_volume"], 1);

    // PrusaSlicer loads one object of two volumes (its own export of it says so), manifold.
    let again = dir.path().join("again.3mf");
    common::prusa_export_3mf(&prusa, &output, &again);
    let reread = threemf::read(&std::fs::read(&again).unwrap()).unwrap();
    let config =
        std::str::from_utf8(reread.entry("Metadata/Slic3r_PE_model.config").unwrap()).unwrap();
    assert_eq!(config.matches("<object ").count(), 1, "{config}");
    assert_eq!(config.matches("<volume ").count(), 2, "{config}");
    assert!(
        config.contains(&format!("lastid=\"{}\"", n - 1)),
        "{config}"
    );
    let objects = prusa_objects(&output).unwrap();
    assert_eq!(objects.len(), 1);
    assert_eq!(objects[0].0, "yes");
    // Our check splits the object by its volumes and passes both.
    let check = common::tabby().arg("check").arg(&output).output().unwrap();
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{text}");
    assert!(text.contains("/ texture"), "{text}");
    assert!(text.contains(": 1 object, 2 parts, "), "{text}");
    common::assert_checked_without_new_warnings(&output, &project);
}
