//! The `tabby` binary's documented behaviour: exit codes, JSON output, and that `convert`
//! never overwrites its input or leaves a partial file.

use crate::common;

use serde_json::Value;
use std::path::Path;
use tabby::io::stl;
use tabby::mesh::primitives;

fn write_cube(path: &Path, drop_last_triangle: bool) {
    let mut m = primitives::cube(10.0);
    if drop_last_triangle {
        m.triangles.pop();
    }
    std::fs::write(path, stl::write_binary(&m, "cube")).unwrap();
}

#[test]
fn check_exit_codes_follow_the_documentation() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.stl");
    let open = dir.path().join("open.stl");
    let broken = dir.path().join("broken.stl");
    write_cube(&good, false);
    write_cube(&open, true);
    std::fs::write(&broken, b"solid x\nfacet normal 0 0 1\n").unwrap();

    let code = |args: &[&Path]| {
        common::tabby()
            .arg("check")
            .args(args)
            .status()
            .unwrap()
            .code()
    };
    assert_eq!(code(&[&good]), Some(0));
    assert_eq!(code(&[&open]), Some(1));
    assert_eq!(code(&[&broken]), Some(2));
    assert_eq!(code(&[&dir.path().join("missing.stl")]), Some(2));
    // The worst outcome wins, and every file is still reported.
    let out = common::tabby()
        .args(["check", "--json"])
        .args([&good, &open, &broken])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let files = report["files"].as_array().unwrap();
    assert_eq!(files.len(), 3);
    assert_eq!(files[0]["printable"], true);
    assert_eq!(files[1]["closed"], false);
    assert!(
        files[1]["errors"][0]
            .as_str()
            .unwrap()
            .contains("boundary edges")
    );
    assert!(files[2]["error"].as_str().unwrap().contains("broken.stl"));
    assert_eq!(report["passed"], false);
    // Usage errors are exit 2 too.
    let usage = common::tabby().args(["check"]).status().unwrap();
    assert_eq!(usage.code(), Some(2));
}

#[test]
fn help_documents_the_exit_codes() {
    let out = common::tabby().args(["apply", "--help"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    for line in [
        "0  done",
        "1  the result failed verification",
        "2  bad input",
        "3  an environment",
    ] {
        assert!(text.contains(line), "{line:?} missing from:\n{text}");
    }
}

#[test]
fn convert_round_trips_through_3mf_and_stl() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cube.stl");
    write_cube(&input, false);
    let threemf = dir.path().join("cube.3mf");
    let back = dir.path().join("back.stl");
    for (from, to) in [(&input, &threemf), (&threemf, &back)] {
        let status = common::tabby()
            .arg("convert")
            .arg(from)
            .arg(to)
            .status()
            .unwrap();
        assert!(status.success());
    }
    let model = tabby::io::read_path(&back).unwrap();
    assert_eq!(model.objects[0].mesh.triangles.len(), 12);
    assert!((model.merged().signed_volume() - 1000.0).abs() < 1e-9);
    let check = common::tabby().arg("check").arg(&threemf).status().unwrap();
    assert_eq!(check.code(), Some(0));
}

#[test]
fn convert_never_overwrites_its_input_nor_leaves_partial_files() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cube.stl");
    write_cube(&input, false);
    let before = std::fs::read(&input).unwrap();

    let same = common::tabby()
        .arg("convert")
        .arg(&input)
        .arg(&input)
        .output()
        .unwrap();
    assert_eq!(same.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&same.stderr).contains("overwrite the input"));
    // The same file by another spelling of its path.
    let other = dir.path().join(".").join("cube.stl");
    let same = common::tabby()
        .arg("convert")
        .arg(&input)
        .arg(&other)
        .status()
        .unwrap();
    assert_eq!(same.code(), Some(2));
    assert_eq!(std::fs::read(&input).unwrap(), before);

    let wrong = common::tabby()
        .arg("convert")
        .arg(&input)
        .arg(dir.path().join("cube.obj"))
        .status()
        .unwrap();
    assert_eq!(wrong.code(), Some(2));

    let nowhere = dir.path().join("no-such-folder").join("cube.3mf");
    let out = common::tabby()
        .arg("convert")
        .arg(&input)
        .arg(&nowhere)
        .status()
        .unwrap();
    assert_eq!(out.code(), Some(2));
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("cube.stl")]);
}

/// Output into a pipe that nobody reads any more (`tabby check *.stl | head -0`): every command
/// that prints ends quietly with exit code 0, after writing its files.
#[test]
fn a_closed_stdout_is_a_quiet_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let cube = dir.path().join("cube.stl");
    write_cube(&cube, false);
    let watched = dir.path().join("in");
    std::fs::create_dir(&watched).unwrap();
    let grip = common::root().join("examples/grip/grip.stl");
    let output = dir.path().join("grip.3mf");
    let runs: [(&str, Vec<std::ffi::OsString>); 6] = [
        ("schema", vec!["schema".into()]),
        ("check", vec!["check".into(), cube.clone().into()]),
        (
            "check --json",
            vec!["check".into(), "--json".into(), cube.into()],
        ),
        (
            "watch --status",
            vec!["watch".into(), watched.into(), "--status".into()],
        ),
        ("suggest", vec!["suggest".into(), grip.clone().into()]),
        (
            "apply --json",
            vec![
                "apply".into(),
                grip.into(),
                "-o".into(),
                output.clone().into(),
                "--json".into(),
                "--quiet".into(),
            ],
        ),
    ];
    for (what, args) in runs {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let run = common::tabby().args(&args).stdout(writer).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(0), "{what}: {stderr}");
        assert!(stderr.is_empty(), "{what} said: {stderr}");
    }
    assert!(output.is_file(), "apply wrote its model before printing");
}

/// Each subcommand's `--help` lists the exit codes it can end with, and only those.
#[test]
fn each_help_lists_its_own_exit_codes() {
    let help = |command: &str| {
        let run = common::tabby().args([command, "--help"]).output().unwrap();
        assert!(run.status.success());
        let text = String::from_utf8(run.stdout).unwrap();
        let section = text
            .split("Exit codes:")
            .nth(1)
            .unwrap_or_default()
            .to_owned();
        section
            .lines()
            .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
            .collect::<Vec<_>>()
    };
    assert_eq!(help("schema"), ["0", "3"]);
    assert_eq!(help("check"), ["0", "1", "2", "3"]);
    assert_eq!(help("apply"), ["0", "1", "2", "3"]);
    assert_eq!(help("watch"), ["0", "1", "2", "3"]);
    assert_eq!(help("suggest"), ["0", "1", "2", "3"]);
    assert_eq!(help("convert"), ["0", "1", "2", "3"]);
    assert_eq!(help("scad"), ["0", "1", "2", "3"]);
    assert_eq!(
        help("edit"),
        ["0", "2", "3"],
        "a server has no result to fail"
    );
}

/// `tabby apply nope.stl` in a folder without it: the model is what is missing, not its hints.
#[test]
fn applying_a_missing_model_names_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let run = common::tabby()
        .current_dir(dir.path())
        .args(["apply", "nope.stl"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("nope.stl: no such model file"), "{stderr}");
    assert!(!stderr.contains("tabby.json"), "not the hints: {stderr}");
    let json = common::tabby()
        .current_dir(dir.path())
        .args(["apply", "--json", "nope.stl"])
        .output()
        .unwrap();
    let record: Value = serde_json::from_slice(&json.stderr).unwrap();
    assert_eq!(record["error"]["kind"], "usage", "{record}");
    assert!(
        record["error"]["message"]
            .as_str()
            .unwrap()
            .contains("nope.stl")
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

/// The README's hints section names every shape and every pattern the schema has, each
/// spelled as in a hints file.
#[test]
fn the_readme_hints_section_lists_every_shape_and_pattern() {
    let schema = common::tabby().arg("schema").output().unwrap();
    let schema: Value = serde_json::from_slice(&schema.stdout).unwrap();
    let defs = &schema["$defs"];
    let shapes: Vec<&str> = defs["ShapeFile"]["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["required"][0].as_str().unwrap())
        .collect();
    let patterns: Vec<&str> = defs["PatternName"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        shapes.len() >= 7 && patterns.len() >= 7,
        "{shapes:?} {patterns:?}"
    );
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let start = readme.find("\n## Hints\n").expect("a Hints section");
    let rest = &readme[start + 1..];
    let section = &rest[..rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3)];
    for name in shapes.iter().chain(&patterns) {
        assert!(
            section.contains(&format!("`{name}`")),
            "the README's hints section does not name `{name}`"
        );
    }
}
