//! `--texture-extruder N` end to end: in a PrusaSlicer project (made by `prusa-slicer
//! --export-3mf` from the grip example) the texture part gets extruder N and the base volume
//! keeps its settings; PrusaSlicer slices the result for a two-extruder printer made in the
//! test, and its G-code prints the texture with `T1` on the layers the texture part takes,
//! the base with `T0` on every layer. Asking for an extruder where the output cannot say it
//! is a usage error that writes nothing.

use super::apply_separate::{report, texture, write_hints};
use crate::common::{self, slicer};

use serde_json::Value;
use std::collections::BTreeSet;
use std::ops::Range;
use std::path::Path;
use tabby::io::threemf;
use tabby::mesh::Mesh;

const PRUSA_CONFIG: &str = "Metadata/Slic3r_PE_model.config";

pub(crate) fn config(file: &Path) -> String {
    let package = threemf::read(&std::fs::read(file).unwrap()).unwrap();
    String::from_utf8(package.entry(PRUSA_CONFIG).unwrap().to_vec()).unwrap()
}

/// The byte ranges of the `<volume>` elements of a PrusaSlicer config.
pub(crate) fn volumes(config: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(start) = config[from..].find("<volume ").map(|i| i + from) {
        let end = config[start..].find("</volume>").unwrap() + start + "</volume>".len();
        out.push(start..end);
        from = end;
    }
    out
}

/// The value of the volume metadata `key` in a `<volume>` element's text.
pub(crate) fn volume_value<'a>(volume: &'a str, key: &str) -> Option<&'a str> {
    quoted_after(volume, &format!("key=\"{key}\" value=\""))
}

/// The text between `prefix` (which ends with a quote) and the next quote.
pub(crate) fn quoted_after<'a>(text: &'a str, prefix: &str) -> Option<&'a str> {
    let at = text.find(prefix)? + prefix.len();
    Some(&text[at..at + text[at..].find('"')?])
}

fn apply_with_extruder(model: &Path, output: &Path, extra: &[&str]) -> std::process::Output {
    common::tabby()
        .args(["apply", "--json"])
        .args(extra)
        .arg(model)
        .arg("-o")
        .arg(output)
        .output()
        .unwrap()
}

#[test]
fn the_grip_texture_is_printed_by_the_second_extruder() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let example = common::root().join("examples/grip");
    let hints: Value =
        serde_json::from_slice(&std::fs::read(example.join("grip.tabby.json")).unwrap()).unwrap();
    let project = slicer::prusa_project(
        &prusa,
        &example.join("grip.stl"),
        &hints,
        dir.path(),
        "grip",
    );
    let output = dir.path().join("grip-two.3mf");
    let separate = ["--separate-volume", "--texture-extruder", "2"];
    let out = apply_with_extruder(&project, &output, &separate);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&output);
    let parts = r["verification"][0]["parts"].as_array().unwrap();
    assert_eq!(parts[0].get("extruder"), None, "the base keeps its own");
    assert_eq!(parts[1]["extruder"], 2);

    // The config: the base volume as it was but for its last triangle and its name; the
    // texture volume its copy, named, printed by extruder 2, without the source file's
    // entries; everything around them as it was.
    let was = config(&project);
    let now = config(&output);
    let [old]: [Range<usize>; 1] = volumes(&was)
        .try_into()
        .unwrap_or_else(|v| panic!("{v:?}: {was}"));
    let [base, tex]: [Range<usize>; 2] = volumes(&now)
        .try_into()
        .unwrap_or_else(|v| panic!("{v:?}: {now}"));
    assert_eq!(&was[..old.start], &now[..base.start]);
    assert_eq!(&was[old.end..], &now[tex.end..]);
    let (old, base, tex) = (&was[old], &now[base], &now[tex]);
    let last = parts[0]["triangle_range"][1].as_u64().unwrap();
    let old_last = quoted_after(old, "lastid=\"").unwrap();
    let old_name = volume_value(old, "name").unwrap();
    let expected_base = old
        .replacen(
            &format!("lastid=\"{old_last}\""),
            &format!("lastid=\"{last}\""),
            1,
        )
        .replacen(
            &format!("value=\"{old_name}\""),
            &format!("value=\"{}\"", parts[0]["name"].as_str().unwrap()),
            1,
        );
    assert_eq!(base, expected_base);
    assert_eq!(volume_value(tex, "extruder"), Some("2"), "{tex}");
    assert_eq!(volume_value(tex, "name"), parts[1]["name"].as_str());
    for key in ["volume_type", "matrix"] {
        assert_eq!(volume_value(tex, key), volume_value(base, key), "{key}");
    }
    assert!(!tex.contains("source_"), "{tex}");
    // PrusaSlicer reads the setting: its own export of the output keeps it.
    let again = dir.path().join("again.3mf");
    common::prusa_export_3mf(&prusa, &output, &again);
    let reexported = config(&again);
    let [_, tex_again]: [Range<usize>; 2] = volumes(&reexported)
        .try_into()
        .unwrap_or_else(|v| panic!("{v:?}: {reexported}"));
    assert_eq!(
        volume_value(&reexported[tex_again], "extruder"),
        Some("2"),
        "{reexported}"
    );

    // Sliced: the base on every layer with T0, the texture with T1 on the layers it takes.
    let layers = slicer::slice_two_extruders(&prusa, &output, dir.path());
    let package = threemf::read(&std::fs::read(&output).unwrap()).unwrap();
    let (id, _, _) = package.objects()[0];
    let placement = package.placements(id)[0];
    let on_plate: Vec<Mesh> = package
        .object_parts(id)
        .unwrap()
        .into_iter()
        .map(|p| p.mesh.transformed(|q| placement.transform_point3(q), false))
        .collect();
    let floor = on_plate
        .iter()
        .map(|m| m.bounds().min.z)
        .fold(f64::INFINITY, f64::min);
    let top = on_plate
        .iter()
        .map(|m| m.bounds().max.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let expected_layers = ((top - floor) / slicer::LAYER_HEIGHT).round() as usize;
    assert_eq!(layers.len(), expected_layers, "{} mm tall", top - floor);
    assert!(
        layers.iter().all(|l| l.tools.contains(&0)),
        "the base is on every layer"
    );
    let printed: BTreeSet<usize> = (0..layers.len())
        .filter(|&k| layers[k].tools.contains(&1))
        .collect();
    let taken = slicer::layers_cut(&on_plate[1], floor, &layers);
    assert!(
        layers.iter().all(|l| l.tools.is_subset(&[0, 1].into())),
        "no third tool"
    );
    assert!(
        printed.is_subset(&taken),
        "T1 only where the texture is: {printed:?} vs {taken:?}"
    );
    let missed = taken.difference(&printed).count();
    eprintln!(
        "{} layers; the texture part crosses {} of them, T1 prints on {}",
        layers.len(),
        taken.len(),
        printed.len()
    );
    assert!(
        missed * 100 <= taken.len(),
        "T1 misses {missed} of the {} layers the texture takes: {printed:?} vs {taken:?}",
        taken.len()
    );
}

#[test]
fn a_texture_extruder_needs_a_slicer_project_and_a_texture_part() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    write_hints(&model, vec![texture("bump", "flat", 12.0)]);
    let output = dir.path().join("out.3mf");
    let refused = |model: &Path, extra: &[&str]| {
        let out = apply_with_extruder(model, &output, extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(!output.exists() && !output.with_extension("report.json").exists());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let separate = ["--separate-volume", "--texture-extruder", "2"];
    // An STL becomes a plain 3MF, which has nowhere to say it.
    let err: Value = serde_json::from_str(&refused(&model, &separate)).unwrap();
    assert_eq!(err["error"]["kind"], "separate_volume");
    let message = err["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("texture extruder 2") && message.contains("project"),
        "{message}"
    );
    // So has a plain 3MF.
    let plain = dir.path().join("plain.3mf");
    let mesh = tabby::mesh::primitives::cylinder(15.0, 40.0, 96, 16);
    let written = tabby::io::Model {
        unit: tabby::io::Unit::Millimeter,
        objects: vec![tabby::io::Object {
            name: Some("tube".into()),
            id: None,
            mesh,
        }],
        warnings: vec![],
    };
    std::fs::write(
        &plain,
        threemf::write_model(&written, &Default::default()).unwrap(),
    )
    .unwrap();
    std::fs::copy(
        tabby::hints::sidecar_path(&model),
        tabby::hints::sidecar_path(&plain),
    )
    .unwrap();
    let err: Value = serde_json::from_str(&refused(&plain, &separate)).unwrap();
    let message = err["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("object tube is in a plain 3MF"),
        "{message}"
    );
    // Without a texture part, or extruder 0 (slicers count from 1): usage errors.
    let text = refused(&model, &["--texture-extruder", "2"]);
    assert!(text.contains("--separate-volume"), "{text}");
    let text = refused(&model, &["--separate-volume", "--texture-extruder", "0"]);
    assert!(text.contains("--texture-extruder"), "{text}");
}
