//! `tabby convert` of every closed model of the paper's demo to 3MF, checked by programs we
//! did not write: lib3mf's strict reader (no warnings, every mesh manifold and oriented) and
//! `prusa-slicer --info` (manifold, the same facet count, the same volume within 0.1%).

use crate::common;

use std::path::PathBuf;
use tabby::io;
use tabby::mesh::weld::{WeldOptions, weld};

/// The closed paper models, converted into `dir`: (input, output, welded triangle count,
/// volume).
fn convert_closed_models(dir: &std::path::Path) -> Vec<(PathBuf, PathBuf, usize, f64)> {
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(common::paper(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj" || e == "stl"))
        .collect();
    inputs.sort();
    let mut out = Vec::new();
    for input in inputs {
        let model = io::read_path(&input).unwrap();
        let welded = weld(&model.merged(), &WeldOptions::DEFAULT).mesh;
        let report = tabby::mesh::validate::validate(&welded, &Default::default());
        if !report.is_printable() {
            // bunny.obj is open at its base.
            continue;
        }
        let name = input.file_stem().unwrap().to_string_lossy().into_owned();
        let output = dir.join(format!("{name}.3mf"));
        let status = common::tabby()
            .arg("convert")
            .arg(&input)
            .arg(&output)
            .status()
            .unwrap();
        assert!(status.success(), "{}", input.display());
        out.push((
            input,
            output,
            welded.triangles.len(),
            welded.signed_volume(),
        ));
    }
    assert!(
        out.len() >= 18,
        "expected the closed paper models, got {}",
        out.len()
    );
    out
}

#[test]
fn lib3mf_strict_accepts_every_converted_paper_model() {
    let dir = tempfile::tempdir().unwrap();
    let converted = convert_closed_models(dir.path());
    let files: Vec<PathBuf> = converted.iter().map(|c| c.1.clone()).collect();
    let Some(verdicts) = common::lib3mf_strict(&files) else {
        return;
    };
    for ((input, ..), v) in converted.iter().zip(verdicts) {
        let name = input.display();
        assert_eq!(v.error, None, "{name}");
        assert!(v.warnings.is_empty(), "{name}: {:?}", v.warnings);
        assert_eq!(v.meshes, 1, "{name}");
        assert!(v.manifold_and_oriented, "{name}");
    }
}

#[test]
fn prusa_slicer_accepts_every_converted_paper_model() {
    let dir = tempfile::tempdir().unwrap();
    for (input, output, triangles, volume) in convert_closed_models(dir.path()) {
        let name = input.display();
        let Some(info) = common::prusa_info(&output) else {
            return;
        };
        assert_eq!(common::info_value(&info, "manifold"), "yes", "{name}");
        assert_eq!(
            common::info_value(&info, "number_of_facets"),
            triangles.to_string(),
            "{name}"
        );
        let theirs: f64 = common::info_value(&info, "volume").parse().unwrap();
        assert!(
            (theirs - volume).abs() <= 1e-3 * volume,
            "{name}: PrusaSlicer's volume {theirs} vs {volume}"
        );
    }
}
