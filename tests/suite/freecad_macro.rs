//! The FreeCAD macro (`integrations/freecad/`), three ways:
//! - its logic in plain Python: `tests/scripts/freecad_logic.py` builds hints from picked
//!   points and writes the pair into a folder atomically; the pair must then go through
//!   `tabby apply` as the daemon runs it;
//! - the macro file in real FreeCAD, headless: `freecadcmd` runs
//!   `tests/scripts/freecad_export.py`, which builds a filleted Part box in a moved container
//!   and a placed Mesh tube, hands the macro a stand-in for the GUI's selection (the object
//!   and its picked points, and the observer it installs fed with clicks), and checks the
//!   pairs from inside FreeCAD;
//! - the macro in FreeCAD's GUI under a virtual display (`xvfb-run -a freecad
//!   tests/scripts/freecad_gui.py`), clicking through the real `FreeCADGui.Selection`, which
//!   keeps one point per face: the macro's observer must collect three on one face.
//!
//! After each FreeCAD run, `tabby watch --once` textures the folder the macro wrote to, and
//! each 3MF must pass the external checkers. `freecadcmd` and `freecad` come from Debian's
//! `freecad` (0.20.2: 254 MB to download, 1.2 GB installed, about a minute to install) and
//! `xvfb-run` from `xvfb`, which `.ci/run` installs: these tests skip with a `SKIPPED:` line
//! where they are missing, and fail in CI.

use crate::common;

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

/// Textures the pairs in `watch` with `tabby watch --once`, and checks each named job's
/// pattern, its unit count, its inputs moved to `done/` and its 3MF.
fn watch_and_check(watch: &Path, expected: &[(&str, &str, u64)]) {
    let output = tempfile::tempdir().unwrap();
    let run = common::tabby()
        .arg("watch")
        .arg(watch)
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
    for &(name, pattern, units) in expected {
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
        assert!(watch.join("done").join(format!("{name}.stl")).is_file());
        outputs.push(output.path().join(format!("{name}.3mf")));
    }
    common::assert_valid_3mf(&outputs);
}

/// Everything a process printed, for failure messages.
fn printed(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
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
    let said = printed(&out);
    assert!(out.status.success(), "freecadcmd failed: {said}");
    // Its progress bars share lines with what the script prints.
    assert!(
        said.contains("tabby-freecad: ok\n"),
        "the script did not finish: {said}"
    );
    for name in ["Rounded_box", "Tube"] {
        let sidecar = watch.path().join(format!("{name}.tabby.json"));
        let text = std::fs::read_to_string(&sidecar).unwrap();
        tabby::hints::parse(&text, &sidecar).unwrap();
    }
    // The tube's two units, 30 degrees apart, close a ring of twelve across the chart's seam.
    watch_and_check(
        watch.path(),
        &[("Rounded_box", "grid", 20), ("Tube", "line", 12)],
    );
}

#[test]
fn the_macro_in_freecads_gui_collects_three_clicks_on_one_face() {
    let Some(xvfb_run) = common::program("xvfb-run") else {
        return;
    };
    let Some(freecad) = common::program("freecad") else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let home = tempfile::tempdir().unwrap();
    let watch = tempfile::tempdir().unwrap();
    let result = home.path().join("result.txt");
    // `timeout` ends a GUI that hangs. The Start page's web view refuses to run as root
    // unless its sandbox is off.
    let out = Command::new("timeout")
        .args(["-k", "10", "180"])
        .arg(xvfb_run)
        .arg("-a")
        .arg(freecad)
        .arg(root.join("tests/scripts/freecad_gui.py"))
        .env("HOME", home.path())
        .env("QTWEBENGINE_CHROMIUM_FLAGS", "--no-sandbox")
        .env("TABBY_INTEGRATION", root.join("integrations/freecad"))
        .env("TABBY_WATCH", watch.path())
        .env("TABBY_RESULT", &result)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let said = printed(&out);
    let verdict = std::fs::read_to_string(&result).unwrap_or_else(|e| {
        panic!(
            "FreeCAD wrote no result ({e}), exit {:?}: {said}",
            out.status
        )
    });
    assert_eq!(verdict, "ok\n", "{said}");
    assert!(out.status.success(), "{said}");
    watch_and_check(watch.path(), &[("Gui_box", "grid", 20)]);
}
