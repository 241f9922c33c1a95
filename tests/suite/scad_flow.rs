//! `tabby scad` end to end with the real openscad: a `.scad` file made here that includes
//! `integrations/openscad/tabby.scad` becomes a textured, valid 3MF, or a pair of files in a
//! watch folder; every error class has its exit code and message.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("integrations/openscad/tabby.scad")
}

/// A cylinder r = 15, h = 40 with three bump demonstrations on its side.
fn write_scad(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!("include <{}>\n{body}", library().display());
    std::fs::write(&path, text).unwrap();
    path
}

const TUBE: &str = r#"
cylinder(r = 15, h = 40, $fn = 96);
tabby_element(tabby_circle(4), kind = "bump", depth = 0.8);
tabby_demo([15.2, 0, 12]);
tabby_demo([0, 15, 20]);
tabby_demo([-15, 0.3, 28]);
tabby_pattern("single");
tabby_region_smooth(30);
"#;

fn scad(args: &[&std::ffi::OsStr]) -> Output {
    common::tabby().arg("scad").args(args).output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_scad_file_becomes_a_textured_valid_3mf() {
    let Some(_) = common::program("openscad") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = write_scad(dir.path(), "tube.scad", TUBE);
    let output = dir.path().join("tube.3mf");
    let out = scad(&[file.as_os_str(), "-o".as_ref(), output.as_os_str()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(output.is_file());
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("tube.report.json")).unwrap())
            .unwrap();
    assert_eq!(report["textures"][0]["pattern"]["units"], 3, "{report}");
    let check = common::tabby()
        .args(["check", "--strict"])
        .arg(&output)
        .output()
        .unwrap();
    assert!(check.status.success(), "{}", stderr(&check));
    common::assert_checked_without_warnings(&output);
    if let Some(verdicts) = common::lib3mf_strict(std::slice::from_ref(&output)) {
        assert_eq!(verdicts[0].error, None);
        assert!(verdicts[0].manifold_and_oriented);
    }
    // Only the .scad, the 3MF and its report: no scratch files beside them.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["tube.3mf", "tube.report.json", "tube.scad"]);
}

#[test]
fn to_folder_leaves_exactly_the_model_and_its_sidecar() {
    let Some(_) = common::program("openscad") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let watch = tempfile::tempdir().unwrap();
    let file = write_scad(dir.path(), "tube.scad", TUBE);
    let out = scad(&[
        file.as_os_str(),
        "--to-folder".as_ref(),
        watch.path().as_os_str(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut names: Vec<String> = std::fs::read_dir(watch.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["tube.stl", "tube.tabby.json"]);
    let sidecar = watch.path().join("tube.tabby.json");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let hints = tabby::hints::parse(&text, &sidecar).unwrap();
    assert_eq!(hints.textures.len(), 1);
    assert_eq!(hints.textures[0].demonstration.len(), 3);
    // The pair is what `tabby apply` (and so the daemon) takes.
    let applied = common::tabby()
        .arg("apply")
        .arg(watch.path().join("tube.stl"))
        .arg("-o")
        .arg(dir.path().join("out.3mf"))
        .output()
        .unwrap();
    assert!(applied.status.success(), "{}", stderr(&applied));
}

#[test]
fn a_missing_openscad_is_an_environment_error_with_a_hint() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_scad(dir.path(), "tube.scad", TUBE);
    let out = scad(&[
        file.as_os_str(),
        "--openscad".as_ref(),
        dir.path().join("no-such-openscad").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("install OpenSCAD"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn openscad_failing_is_bad_input_with_its_stderr() {
    let Some(_) = common::program("openscad") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = write_scad(dir.path(), "broken.scad", "cylinder(r = 15, h = 40\n");
    let out = scad(&[
        file.as_os_str(),
        "-o".as_ref(),
        dir.path().join("b.3mf").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("openscad failed"), "{err}");
    assert!(err.contains("ERROR"), "openscad's own message: {err}");
    assert!(!dir.path().join("b.3mf").exists());
}

#[test]
fn no_records_says_which_modules_to_call() {
    let Some(_) = common::program("openscad") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = write_scad(dir.path(), "plain.scad", "cube(10);\n");
    let out = scad(&[file.as_os_str()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("tabby_element") && err.contains("tabby_demo"),
        "{err}"
    );
}

#[test]
fn a_malformed_record_names_the_line() {
    let Some(_) = common::program("openscad") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let body = "cube(10);\ntabby_element(tabby_circle(2));\ntabby_demo([1, 2]);\n";
    let file = write_scad(dir.path(), "bad.scad", body);
    let out = scad(&[file.as_os_str()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("output line 2"), "{err}");
    assert!(err.contains("[x, y, z]"), "{err}");
    // A demonstration before any element.
    let file = write_scad(
        dir.path(),
        "early.scad",
        "cube(10);\ntabby_demo([1, 2, 3]);\n",
    );
    let out = scad(&[file.as_os_str()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("before any tabby_element"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn the_library_produces_no_geometry() {
    let Some(openscad) = common::program("openscad") else {
        return;
    };
    // Only the library's modules, no geometry: openscad has nothing to export.
    let dir = tempfile::tempdir().unwrap();
    let file = write_scad(
        dir.path(),
        "only.scad",
        "tabby_element(tabby_star(5, 4, 2), kind = \"emboss\");\ntabby_demo([0, 0, 0]);\ntabby_region_within([0, 0, 0], 5);\ntabby_edge(\"clip\");\n",
    );
    let out = std::process::Command::new(openscad)
        .arg("-o")
        .arg(dir.path().join("only.stl"))
        .arg(&file)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert!(
        err.contains("ECHO: \"tabby\", \"element\", [\"star\", 5, 4, 2]"),
        "{err}"
    );
    assert!(err.contains("empty"), "{err}");
}
