//! Every example in `examples/` runs as its README says, and its output passes our validator,
//! lib3mf's strict reader, trimesh and `prusa-slicer --info` (all in CI).

use crate::common;

use serde_json::Value;
use std::path::{Path, PathBuf};

/// (example, its kind of texture, at least this many units)
const EXAMPLES: [(&str, &str, u64); 6] = [
    ("grip", "bump", 200),
    ("lampshade", "hole", 150),
    ("phone-case", "emboss", 100),
    ("turtle", "bump", 20),
    ("knurled-knob", "bump", 10),
    ("brick-pot", "bump", 12),
];

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .join(format!("{name}.stl"))
}

#[test]
fn every_example_applies_and_its_output_is_valid() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for (name, kind, at_least) in EXAMPLES {
        let output = dir.path().join(format!("{name}.3mf"));
        let out = common::tabby()
            .args(["apply", "--quiet"])
            .arg(example(name))
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: Value = serde_json::from_slice(
            &std::fs::read(dir.path().join(format!("{name}.report.json"))).unwrap(),
        )
        .unwrap();
        let t = &report["textures"][0];
        assert_eq!(t["kind"], kind, "{name}");
        // The README's own examples run without warnings (in the report or on stderr).
        assert_eq!(report["warnings"], serde_json::json!([]), "{name}");
        assert!(
            out.stderr.is_empty(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let units = t["pattern"]["units"].as_u64().unwrap();
        assert!(units >= at_least, "{name}: {units} units");
        // `tabby check` passes and warns about nothing: no vertices that its weld merges.
        common::assert_checked_without_warnings(&output);
        outputs.push(output);
    }
    common::assert_valid_3mf(&outputs);
}

#[test]
fn the_examples_scad_sources_sit_beside_their_models() {
    for (name, _, _) in EXAMPLES {
        let stl = example(name);
        assert!(stl.with_extension("scad").exists(), "{name}.scad");
        assert!(
            tabby::hints::sidecar_path(&stl).exists(),
            "{name}.tabby.json"
        );
    }
}
