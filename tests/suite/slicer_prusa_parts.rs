//! PrusaSlicer objects of several volumes through `tabby apply`: a tube (a model part), an
//! infill modifier with its own `fill_density` and a negative volume, in a project that
//! PrusaSlicer itself wrote. PrusaSlicer's command line cannot add a modifier, so the project
//! is made in two steps: `prusa-slicer --export-3mf` of an STL holding the three shells, that
//! project's one volume split into three in its `Metadata/Slic3r_PE_model.config`, and
//! `prusa-slicer --export-3mf` of the edited project, which PrusaSlicer loads and writes
//! anew with its own volumes, matrices and settings.
//!
//! The tube is textured; the modifier and the negative volume come back with the same vertex
//! and triangle lines (their indices moved past the tube's new vertices) and the same
//! `<volume>` elements but for their triangle ranges. PrusaSlicer reads the result (`--info`,
//! and its own re-export keeps the three volumes and their types) and slices it. With
//! `--separate-volume --texture-extruder 2` the texture is one more volume, printed by `T1`.

use super::apply_separate::{report, texture, write_hints};
use super::slicer_extruder::{config, quoted_after, volume_value, volumes};
use crate::common::{self, slicer};

use glam::DVec3;
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::io::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};
use tabby::io::threemf::{self, PartKind};
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, primitives};

const PRUSA_CONFIG: &str = "Metadata/Slic3r_PE_model.config";
const MODEL: &str = "3D/3dmodel.model";

/// The three volumes: name, `volume_type`, extra settings, mesh.
fn shells() -> Vec<(&'static str, &'static str, &'static str, Mesh)> {
    let moved = |m: Mesh, d: DVec3| m.transformed(|p| p + d, false);
    vec![
        (
            "tube",
            "ModelPart",
            "",
            primitives::cylinder(15.0, 40.0, 96, 16),
        ),
        (
            "infill modifier",
            "ParameterModifier",
            "<metadata type=\"volume\" key=\"fill_density\" value=\"60%\"/>",
            moved(primitives::cube(10.0), DVec3::new(-5.0, -5.0, 28.0)),
        ),
        (
            "hole",
            "NegativeVolume",
            "",
            moved(primitives::cube(4.0), DVec3::new(-2.0, -2.0, 2.0)),
        ),
    ]
}

/// `config` (PrusaSlicer's, of one object of one volume) with that volume split into one
/// volume per shell: consecutive triangle ranges, each named and of its `volume_type`.
fn split_config(config: &str, shells: &[(&str, &str, &str, Mesh)]) -> String {
    let [one]: [Range<usize>; 1] = volumes(config).try_into().expect("one volume");
    let volume = &config[one.clone()];
    let first = quoted_after(volume, "firstid=\"").unwrap();
    let last = quoted_after(volume, "lastid=\"").unwrap();
    let name = volume_value(volume, "name").unwrap();
    let kind = volume_value(volume, "volume_type").unwrap();
    let mut next = 0;
    let mut split = Vec::new();
    for (shell, volume_type, extra, mesh) in shells {
        let n = mesh.triangles.len();
        let text = volume
            .replacen(
                &format!("firstid=\"{first}\" lastid=\"{last}\""),
                &format!("firstid=\"{next}\" lastid=\"{}\"", next + n - 1),
                1,
            )
            .replacen(
                &format!("key=\"name\" value=\"{name}\""),
                &format!("key=\"name\" value=\"{shell}\""),
                1,
            )
            .replacen(
                &format!("key=\"volume_type\" value=\"{kind}\""),
                &format!("key=\"volume_type\" value=\"{volume_type}\""),
                1,
            )
            .replacen("<mesh ", &format!("{extra}<mesh "), 1);
        split.push(text);
        next += n;
    }
    format!(
        "{}{}{}",
        &config[..one.start],
        split.join("\n  "),
        &config[one.end..]
    )
}

/// A package's entries with `entry` replaced by `data`.
fn with_entry(package: &threemf::Package, entry: &str, data: &[u8]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for name in package.entries() {
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        let bytes = if name == entry {
            data
        } else {
            package.entry(name).unwrap()
        };
        w.write_all(bytes).unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn read(file: &Path) -> threemf::Package {
    threemf::read(&std::fs::read(file).unwrap()).unwrap()
}

fn entry_text(file: &Path, entry: &str) -> String {
    String::from_utf8(read(file).entry(entry).unwrap().to_vec()).unwrap()
}

/// The project PrusaSlicer writes for the tube with its modifier and negative volume, in
/// `dir/parts.3mf`; see the module docs.
fn prusa_parts_project(prusa: &Path, dir: &Path) -> PathBuf {
    let shells = shells();
    let mut joined = Mesh::default();
    for (.., m) in &shells {
        joined.append(m);
    }
    let stl = dir.join("shells.stl");
    std::fs::write(&stl, tabby::io::stl::write_binary(&joined, "shells")).unwrap();
    let exported = dir.join("shells.3mf");
    common::prusa_export_3mf(prusa, &stl, &exported);
    let package = read(&exported);
    let text = std::str::from_utf8(package.entry(PRUSA_CONFIG).unwrap()).unwrap();
    let edited = dir.join("edited.3mf");
    let bytes = with_entry(
        &package,
        PRUSA_CONFIG,
        split_config(text, &shells).as_bytes(),
    );
    std::fs::write(&edited, bytes).unwrap();
    let project = dir.join("parts.3mf");
    common::prusa_export_3mf(prusa, &edited, &project);
    // PrusaSlicer kept the volumes, their types and the modifier's setting, and the shells'
    // triangles in order.
    let package = read(&project);
    let (id, _, _) = package.objects()[0];
    let parts = package.slicer_parts(id).unwrap();
    let kinds: Vec<PartKind> = parts.iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds,
        [PartKind::Model, PartKind::Modifier, PartKind::Negative]
    );
    for (p, (name, .., m)) in parts.iter().zip(&shells) {
        assert_eq!(p.name.as_deref(), Some(*name));
        assert_eq!(p.mesh.triangles.len(), m.triangles.len());
        let (a, b) = (p.mesh.bounds(), m.bounds());
        assert!(((a.max - a.min) - (b.max - b.min)).abs().max_element() < 1e-4);
    }
    assert!(entry_text(&project, PRUSA_CONFIG).contains("key=\"fill_density\" value=\"60%\""));
    project
}

/// Writes hints beside `project` for three bumps on the tube's side (the points moved into the
/// project's frame, where PrusaSlicer put the tube), with `extra` keys on the texture.
fn write_tube_hints(project: &Path, extra: Value) {
    let package = read(project);
    let (id, _, _) = package.objects()[0];
    let tube = package.slicer_parts(id).unwrap()[0].mesh.bounds();
    let shift = tube.min - DVec3::new(-15.0, -15.0, 0.0);
    let mut t = texture("bump", "flat", 12.0);
    for unit in t["demonstration"].as_array_mut().unwrap() {
        let p: Vec<f64> = unit["at"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect();
        unit["at"] = json!([p[0] + shift.x, p[1] + shift.y, p[2] + shift.z]);
    }
    if let (Some(t), Some(extra)) = (t.as_object_mut(), extra.as_object()) {
        t.extend(extra.clone());
    }
    write_hints(project, vec![t]);
}

fn apply(project: &Path, output: &Path, extra: &[&str]) -> std::process::Output {
    common::tabby()
        .args(["apply", "--json"])
        .args(extra)
        .arg(project)
        .arg("-o")
        .arg(output)
        .output()
        .unwrap()
}

/// The lines of `text` that start (after their indentation) with `start`.
fn lines_starting<'a>(text: &'a str, start: &str) -> Vec<&'a str> {
    text.lines()
        .filter(|l| l.trim_start().starts_with(start))
        .collect()
}

/// A `<triangle>` line with its `v1`, `v2` and `v3` raised by `by`.
fn shifted(line: &str, by: usize) -> String {
    let mut out = line.to_owned();
    for name in ["v1", "v2", "v3"] {
        let prefix = format!("{name}=\"");
        let at = out.find(&prefix).unwrap() + prefix.len();
        let end = at + out[at..].find('"').unwrap();
        let index: usize = out[at..end].parse().unwrap();
        out = format!("{}{}{}", &out[..at], index + by, &out[end..]);
    }
    out
}

/// The `<volume>` element's text with its triangle range taken out.
fn without_range(volume: &str) -> String {
    let mut out = volume.to_owned();
    for name in ["firstid", "lastid"] {
        let value = quoted_after(&out, &format!("{name}=\""))
            .unwrap()
            .to_owned();
        out = out.replacen(&format!("{name}=\"{value}\""), &format!("{name}=\"\""), 1);
    }
    out
}

/// Asserts that the volumes `kept` of `was` (a project) come back in `now` as they were: their
/// vertex lines, their triangle lines (indices moved by what the volumes before them
/// gained), and their `<volume>` elements but for the triangle ranges. `now_index[k]` is the
/// index in `now` of `was`'s volume `kept[k]`.
fn assert_kept(was: &Path, now: &Path, kept: &[usize], now_index: &[usize]) {
    let (a, b) = (read(was), read(now));
    let (id, _, _) = a.objects()[0];
    let (pa, pb) = (a.object_parts(id).unwrap(), b.object_parts(id).unwrap());
    let count = |parts: &[tabby::io::Object], upto: usize| -> (usize, usize) {
        parts[..upto].iter().fold((0, 0), |(v, t), p| {
            (v + p.mesh.positions.len(), t + p.mesh.triangles.len())
        })
    };
    let (ma, mb) = (entry_text(was, MODEL), entry_text(now, MODEL));
    let (va, vb) = (
        lines_starting(&ma, "<vertex "),
        lines_starting(&mb, "<vertex "),
    );
    let (ta, tb) = (
        lines_starting(&ma, "<triangle "),
        lines_starting(&mb, "<triangle "),
    );
    let (ca, cb) = (config(was), config(now));
    let (vola, volb) = (volumes(&ca), volumes(&cb));
    assert_eq!(volb.len(), pb.len(), "{cb}");
    for (&j, &k) in kept.iter().zip(now_index) {
        let ((v0, t0), (v1, t1)) = (count(&pa, j), count(&pb, k));
        let (nv, nt) = (pa[j].mesh.positions.len(), pa[j].mesh.triangles.len());
        assert_eq!(pb[k].mesh, pa[j].mesh, "volume {j}'s mesh");
        assert_eq!(
            &vb[v1..v1 + nv],
            &va[v0..v0 + nv],
            "volume {j}'s vertex lines"
        );
        let moved: Vec<String> = ta[t0..t0 + nt]
            .iter()
            .map(|l| shifted(l, v1 - v0))
            .collect();
        assert_eq!(&tb[t1..t1 + nt], &moved[..], "volume {j}'s triangle lines");
        assert_eq!(
            without_range(&cb[volb[k].clone()]),
            without_range(&ca[vola[j].clone()]),
            "volume {j}'s settings"
        );
        assert_eq!(
            quoted_after(&cb[volb[k].clone()], "firstid=\""),
            Some(t1.to_string().as_str())
        );
    }
    assert_eq!(
        &ca[..vola[0].start],
        &cb[..volb[0].start],
        "the config before the volumes"
    );
    assert_eq!(
        &ca[vola[vola.len() - 1].end..],
        &cb[volb[volb.len() - 1].end..],
        "the config after them"
    );
}

/// PrusaSlicer's re-export of `file`: the volume types it kept.
fn reexported_types(prusa: &Path, file: &Path, dir: &Path) -> Vec<String> {
    let again = dir.join("again.3mf");
    common::prusa_export_3mf(prusa, file, &again);
    let text = config(&again);
    volumes(&text)
        .into_iter()
        .map(|r| {
            volume_value(&text[r], "volume_type")
                .unwrap_or("")
                .to_owned()
        })
        .collect()
}

#[test]
fn a_prusa_tube_with_a_modifier_and_a_negative_volume_is_textured_and_keeps_them() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let project = prusa_parts_project(&prusa, dir.path());
    // No "part": the only model part, the tube.
    write_tube_hints(&project, json!({}));
    let output = dir.path().join("textured.3mf");
    let out = apply(&project, &output, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    assert_eq!(r["textures"][0]["units"].as_array().map(Vec::len), Some(3));

    let package = read(&output);
    let (id, _, _) = package.objects()[0];
    let parts = package.slicer_parts(id).unwrap();
    let names: Vec<(Option<&str>, PartKind)> =
        parts.iter().map(|p| (p.name.as_deref(), p.kind)).collect();
    assert_eq!(
        names,
        [
            (Some("tube"), PartKind::Model),
            (Some("infill modifier"), PartKind::Modifier),
            (Some("hole"), PartKind::Negative)
        ]
    );
    let tube = validate(&parts[0].mesh, &ValidateOptions::DEFAULT);
    assert!(tube.is_printable(), "{:?}", tube.errors());
    let before = read(&project).slicer_parts(id).unwrap()[0].mesh.clone();
    assert!(parts[0].mesh.triangles.len() > before.triangles.len());
    assert!(tube.volume > validate(&before, &ValidateOptions::DEFAULT).volume);
    assert_kept(&project, &output, &[1, 2], &[1, 2]);
    // `tabby check` checks the tube only: the modifier and the negative volume are not
    // printed, and their volume does not count.
    let check = common::tabby().arg("check").arg(&output).output().unwrap();
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{text}");
    assert!(text.contains(": 1 object, "), "{text}");
    common::assert_checked_without_new_warnings(&output, &project);
    assert!(
        (common::check_volume(&text) - tube.volume).abs() < 0.01,
        "the tube's volume, {}: {text}",
        tube.volume
    );
    for (name, kind) in [
        ("infill modifier", "modifier_part"),
        ("hole", "negative_part"),
    ] {
        assert!(
            text.contains(&format!("{name}: {kind}, not printed, not checked")),
            "{text}"
        );
    }
    // The tube's volume changes only its last triangle.
    let (ca, cb) = (config(&project), config(&output));
    assert_eq!(
        without_range(&cb[volumes(&cb)[0].clone()]),
        without_range(&ca[volumes(&ca)[0].clone()])
    );

    // PrusaSlicer reads it: the model part is the textured tube, a manifold, and its own
    // export keeps the three volumes.
    let info = common::prusa_info(&output).unwrap();
    assert_eq!(common::info_value(&info, "manifold"), "yes");
    assert_eq!(
        common::info_value(&info, "number_of_facets"),
        parts[0].mesh.triangles.len().to_string()
    );
    assert_eq!(
        reexported_types(&prusa, &output, dir.path()),
        ["ModelPart", "ParameterModifier", "NegativeVolume"]
    );
    // And slices it: one tool, on every layer of the tube's 40 mm.
    let layers = slicer::slice_two_extruders(&prusa, &output, dir.path());
    assert_eq!(layers.len(), (40.0 / slicer::LAYER_HEIGHT).round() as usize);
    assert!(layers.iter().all(|l| l.tools == BTreeSet::from([0])));
}

#[test]
fn a_separated_texture_is_one_more_prusa_volume_printed_by_its_extruder() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let project = prusa_parts_project(&prusa, dir.path());
    write_tube_hints(&project, json!({ "part": "tube" }));
    let output = dir.path().join("separated.3mf");
    let separate = ["--separate-volume", "--texture-extruder", "2"];
    let out = apply(&project, &output, &separate);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    let v = &r["verification"][0];
    assert_eq!(v["layout"], "prusa_volumes");
    let parts = v["parts"].as_array().unwrap();
    assert_eq!(
        (
            parts[0]["prusa_volume"].as_u64(),
            parts[1]["prusa_volume"].as_u64()
        ),
        (Some(0), Some(1))
    );
    assert_eq!(parts[1]["extruder"], 2);

    let package = read(&output);
    let (id, _, _) = package.objects()[0];
    let got = package.slicer_parts(id).unwrap();
    let names: Vec<(Option<&str>, PartKind)> =
        got.iter().map(|p| (p.name.as_deref(), p.kind)).collect();
    assert_eq!(
        names,
        [
            (Some("tube base"), PartKind::Model),
            (Some("tube texture"), PartKind::Model),
            (Some("infill modifier"), PartKind::Modifier),
            (Some("hole"), PartKind::Negative)
        ]
    );
    assert_eq!(
        validate(&got[1].mesh, &ValidateOptions::DEFAULT).component_count,
        3,
        "one solid per bump"
    );
    assert_kept(&project, &output, &[1, 2], &[2, 3]);
    let text = config(&output);
    let texture_volume = &text[volumes(&text)[1].clone()];
    assert_eq!(volume_value(texture_volume, "extruder"), Some("2"));
    assert!(!texture_volume.contains("source_"), "{texture_volume}");
    assert_eq!(
        reexported_types(&prusa, &output, dir.path()),
        [
            "ModelPart",
            "ModelPart",
            "ParameterModifier",
            "NegativeVolume"
        ]
    );
    // Sliced for two extruders: the tube with T0 on every layer, the bumps with T1 on layers
    // they cross.
    let layers = slicer::slice_two_extruders(&prusa, &output, dir.path());
    assert_eq!(layers.len(), (40.0 / slicer::LAYER_HEIGHT).round() as usize);
    assert!(layers.iter().all(|l| l.tools.contains(&0)));
    let placement = package.placements(id)[0];
    let on_plate = |m: &Mesh| m.transformed(|q| placement.transform_point3(q), false);
    let floor = on_plate(&got[0].mesh).bounds().min.z;
    let taken = slicer::layers_cut(&on_plate(&got[1].mesh), floor, &layers);
    let printed: BTreeSet<usize> = (0..layers.len())
        .filter(|&k| layers[k].tools.contains(&1))
        .collect();
    // A layer whose mid-plane meets the bumps' mesh only at a vertex counts as next to it.
    let near: BTreeSet<usize> = taken
        .iter()
        .flat_map(|&k| [k.saturating_sub(1), k, k + 1])
        .collect();
    assert!(
        printed.len() * 10 >= taken.len() * 9 && printed.is_subset(&near),
        "T1 on {printed:?}, the bumps cross {taken:?}"
    );
}

#[test]
fn a_prusa_part_that_is_not_printed_or_not_named_is_an_error_listing_the_parts() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let project = prusa_parts_project(&prusa, dir.path());
    let output = dir.path().join("out.3mf");
    let listing = "0 \"tube\" (normal_part), 1 \"infill modifier\" (modifier_part), 2 \"hole\" (negative_part)";
    for (part, expected) in [
        (json!("hole"), "negative_part, which is not printed"),
        (json!(7), "has no part 7"),
    ] {
        write_tube_hints(&project, json!({ "part": part }));
        let out = apply(&project, &output, &[]);
        assert_eq!(out.status.code(), Some(2));
        let err: Value = serde_json::from_slice(&out.stderr).unwrap();
        let message = err["error"]["message"].as_str().unwrap();
        assert!(
            message.contains(expected) && message.contains(listing),
            "{message}"
        );
        assert!(!output.exists());
    }
}
