//! The FreeCAD macro's logic (`integrations/freecad/tabby_freecad.py`) in plain Python:
//! `tests/scripts/freecad_logic.py` builds hints from picked points and writes the pair into
//! a folder atomically; the pair must then go through `tabby apply` as the daemon runs it.
//! FreeCAD itself is not installed here (about 1.1 GB).

mod common;

use std::path::Path;

#[test]
fn the_macro_logic_writes_a_pair_that_tabby_applies() {
    let Some(python) = common::python_with(&[]) else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let watch = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(python)
        .arg(root.join("tests/scripts/freecad_logic.py"))
        .arg(root.join("integrations/freecad"))
        .arg(watch.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "ok");
    let sidecar = watch.path().join("cube.tabby.json");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let hints = tabby::hints::parse(&text, &sidecar).unwrap();
    assert_eq!(hints.textures[0].demonstration.len(), 3);
    let output = tempfile::tempdir().unwrap();
    let result = output.path().join("cube.3mf");
    let applied = common::tabby()
        .arg("apply")
        .arg(watch.path().join("cube.stl"))
        .arg("-o")
        .arg(&result)
        .output()
        .unwrap();
    assert!(
        applied.status.success(),
        "{}",
        String::from_utf8_lossy(&applied.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(output.path().join("cube.report.json")).unwrap())
            .unwrap();
    assert_eq!(report["textures"][0]["pattern"]["units"], 3, "{report}");
}
