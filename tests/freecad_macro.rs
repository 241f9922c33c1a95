//! The FreeCAD macro (`integrations/freecad/`), two ways:
//! - its logic in plain Python: `tests/scripts/freecad_logic.py` builds hints from picked
//!   points and writes the pair into a folder atomically; the pair must then go through
//!   `tabby apply` as the daemon runs it;
//! - the macro file in real FreeCAD, headless: `freecadcmd` runs
//!   `tests/scripts/freecad_export.py`, which builds a filleted Part box in a moved container
//!   and a placed Mesh tube, hands the macro a stand-in for the GUI's selection (the object
//!   and its picked points), and checks the pairs from inside FreeCAD; then `tabby watch
//!   --once` textures the folder and each 3MF must pass the external checkers.
//!
//! `freecadcmd` comes from Debian's `freecad` (0.20.2: 254 MB to download, 1.2 GB installed,
//! about a minute to install), which `.ci/run` installs: the headless test skips with a
//! `SKIPPED:` line where it is missing, and fails in CI.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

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

/// FreeCAD's console program: `freecadcmd` (Debian) or `FreeCADCmd` (upstream builds).
fn freecadcmd() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| [d.join("freecadcmd"), d.join("FreeCADCmd")])
        .find(|p| p.is_file())
        .or_else(|| common::missing("freecadcmd (Debian: apt-get install freecad)"))
}

#[test]
fn the_macro_in_headless_freecad_exports_pairs_that_the_daemon_textures() {
    let Some(freecad) = freecadcmd() else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let home = tempfile::tempdir().unwrap();
    let watch = tempfile::tempdir().unwrap();
    // FreeCAD keeps its settings under HOME; a fresh one keeps the user's out of the test.
    let out = Command::new(&freecad)
        .arg(root.join("tests/scripts/freecad_export.py"))
        .env("HOME", home.path())
        .env("TABBY_INTEGRATION", root.join("integrations/freecad"))
        .env("TABBY_WATCH", watch.path())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let said = format!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "freecadcmd failed: {said}");
    assert!(
        stdout.lines().any(|l| l.trim_end() == "tabby-freecad: ok"),
        "the script did not finish: {said}"
    );

    let names = ["Rounded_box", "Tube"];
    for name in names {
        let sidecar = watch.path().join(format!("{name}.tabby.json"));
        let text = std::fs::read_to_string(&sidecar).unwrap();
        tabby::hints::parse(&text, &sidecar).unwrap();
    }
    let output = tempfile::tempdir().unwrap();
    let run = common::tabby()
        .arg("watch")
        .arg(watch.path())
        .arg("--out")
        .arg(output.path())
        .args(["--once", "--settle", "0.1", "--pair-grace", "0.2"])
        .args(["--log-format", "json"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{log}");
    let mut outputs = Vec::new();
    for (name, pattern, units) in [("Rounded_box", "grid", 20), ("Tube", "line", 12)] {
        assert!(
            !output.path().join(format!("{name}.error.json")).exists(),
            "{name} failed: {log}"
        );
        let report: serde_json::Value = serde_json::from_slice(
            &std::fs::read(output.path().join(format!("{name}.report.json"))).unwrap(),
        )
        .unwrap();
        let found = &report["textures"][0]["pattern"];
        assert_eq!(found["pattern"], pattern, "{name}: {found}");
        assert_eq!(found["units"], units, "{name}: {found}");
        assert!(watch.path().join("done").join(format!("{name}.stl")).is_file());
        outputs.push(output.path().join(format!("{name}.3mf")));
    }
    // The tube's two units, 30 degrees apart, close a ring of twelve across the chart's seam.
    common::assert_valid_3mf(&outputs);
}
