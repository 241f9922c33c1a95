//! Helpers shared by the integration tests: where the shared data lives, how to find the
//! external programs that check our output (skipped locally when missing, required in CI),
//! and the fixtures more than one area builds.

#![allow(dead_code)]

pub mod bambu;
pub mod demos;
pub mod editor;
mod requirements;
pub mod slicer;
pub mod texture;
pub mod tube;

pub use requirements::{in_ci, missing};

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root folder.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shared test data folder (`../shared/data` beside the repository).
pub fn shared_data() -> PathBuf {
    root().join("../shared/data")
}

/// A file of the paper's demo models and units.
pub fn paper(name: &str) -> PathBuf {
    shared_data().join("paper").join(name)
}

/// The path of `program` if it is on PATH.
pub fn program(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| p.is_file())
        .or_else(|| missing(program))
}

/// A Python interpreter that can import every module in `modules`: `TABBY_PYTHON`, else the
/// repository's `.venv` (which `.ci/run` makes), else `python3`.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let venv = root().join(".venv/bin/python");
    let candidates = std::env::var_os("TABBY_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([venv, PathBuf::from("python3")]);
    let import = if modules.is_empty() {
        "pass".to_owned()
    } else {
        format!("import {}", modules.join(", "))
    };
    for python in candidates {
        let ok = Command::new(&python)
            .args(["-c", &import])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(python);
        }
    }
    missing(&format!("a Python with [{}]", modules.join(", ")))
}

/// The radius of the cylinder that [`write_cylinder`] writes.
pub const CYLINDER_RADIUS: f64 = 15.0;
/// The height of the cylinder that [`write_cylinder`] writes.
pub const CYLINDER_HEIGHT: f64 = 40.0;

/// A closed cylinder about the z axis ([`CYLINDER_RADIUS`] × [`CYLINDER_HEIGHT`], base at
/// z = 0) of 96 slices and `stacks` bands, written as binary STL to `dir/NAME.stl`.
pub fn write_cylinder(dir: &Path, name: &str, stacks: u32) -> PathBuf {
    let path = dir.join(format!("{name}.stl"));
    let mesh = tabby::mesh::primitives::cylinder(CYLINDER_RADIUS, CYLINDER_HEIGHT, 96, stacks);
    std::fs::write(&path, tabby::io::stl::write_binary(&mesh, name)).expect("write the STL");
    path
}

/// The `tabby` binary that cargo built for these tests.
pub fn tabby() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tabby"))
}

/// Runs `tabby apply MODEL -o OUT --quiet` with the model's sidecar, asserts that it succeeds,
/// and returns the report written beside `out` (`NAME.report.json`).
pub fn apply_report(model: &Path, out: &Path) -> serde_json::Value {
    apply_ok(model, out, &["--quiet"])
}

/// Runs `tabby apply FLAGS MODEL -o OUT`, asserts that it succeeds, and returns the report
/// written beside `out` (`NAME.report.json`).
pub fn apply_ok(model: &Path, out: &Path, flags: &[&str]) -> serde_json::Value {
    let run = tabby()
        .arg("apply")
        .args(flags)
        .arg(model)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run tabby apply");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report = std::fs::read(out.with_extension("report.json")).expect("read the report");
    serde_json::from_slice(&report).expect("the report is JSON")
}

/// Asserts that `tabby check FILE` passes without a warning (no zero-area slivers left by its
/// weld, nothing else) and that the file is valid for every other checker
/// ([`assert_valid_3mf`]).
pub fn assert_checked(file: &Path) {
    assert_checked_without_warnings(file);
    assert_valid_3mf(std::slice::from_ref(&file.to_path_buf()));
}

/// Asserts that `tabby check --strict FILE` passes and warns about nothing, neither for the file
/// nor for any of its objects; returns its JSON report.
pub fn assert_checked_without_warnings(file: &Path) -> serde_json::Value {
    let check = tabby()
        .args(["check", "--strict", "--json"])
        .arg(file)
        .output()
        .expect("run tabby check");
    let report: serde_json::Value =
        serde_json::from_slice(&check.stdout).expect("the check report is JSON");
    assert!(check.status.success(), "{}: {report:#}", file.display());
    for f in report["files"].as_array().expect("the checked files") {
        assert_eq!(
            f["warnings"],
            serde_json::json!([]),
            "tabby check warns about {}",
            file.display()
        );
    }
    report
}

/// Asserts that `tabby check --strict OUTPUT` passes and warns about nothing that it does not
/// also warn about for `INPUT` (a slicer's own export may carry a warning of its own, such as a
/// thumbnail it names but did not write).
pub fn assert_checked_without_new_warnings(output: &Path, input: &Path) {
    let warnings = |file: &Path, strict: bool| -> Vec<serde_json::Value> {
        let mut command = tabby();
        command.args(["check", "--json"]);
        if strict {
            command.arg("--strict");
        }
        let check = command.arg(file).output().expect("run tabby check");
        let report: serde_json::Value =
            serde_json::from_slice(&check.stdout).expect("the check report is JSON");
        assert!(
            !strict || check.status.success(),
            "{}: {report:#}",
            file.display()
        );
        let files = report["files"].as_array().expect("the checked files");
        files
            .iter()
            .flat_map(|f| f["warnings"].as_array().cloned().unwrap_or_default())
            .collect()
    };
    let had = warnings(input, false);
    for warning in warnings(output, true) {
        assert!(
            had.contains(&warning),
            "tabby check warns about {}: {warning} (not about its input)",
            output.display()
        );
    }
}

/// Runs `tabby suggest --json MODEL` (with `--hints HINTS` when given), asserts that it
/// succeeds, and returns its report.
pub fn suggest_json(model: &Path, hints: Option<&Path>) -> serde_json::Value {
    let mut command = tabby();
    command.args(["suggest", "--json"]);
    if let Some(hints) = hints {
        command.arg("--hints").arg(hints);
    }
    let out = command.arg(model).output().expect("run tabby suggest");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the report is JSON")
}

/// What lib3mf's strict reader says of one file.
#[derive(Debug)]
pub struct Lib3mfVerdict {
    /// The reader's error, if it refused the file.
    pub error: Option<String>,
    /// Its warnings.
    pub warnings: Vec<String>,
    /// How many mesh objects it found.
    pub meshes: u64,
    /// Whether every mesh object is manifold and oriented.
    pub manifold_and_oriented: bool,
}

/// Runs `tests/scripts/SCRIPT` with a Python that has `modules` on `files`, and parses the one
/// JSON object it prints per file; `None` (after saying so) where Python or a module is missing
/// outside CI.
pub fn python_json_lines(
    script: &str,
    modules: &[&str],
    files: &[PathBuf],
) -> Option<Vec<serde_json::Value>> {
    let python = python_with(modules)?;
    let script = root().join("tests/scripts").join(script);
    let out = Command::new(python)
        .arg(&script)
        .args(files)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|line| serde_json::from_str(line).expect("one JSON object a line"))
        .collect();
    assert_eq!(lines.len(), files.len(), "one line per file");
    Some(lines)
}

/// Reads each file with lib3mf in strict mode (`tests/scripts/lib3mf_strict.py`), or `None`
/// (after saying so) where lib3mf is missing outside CI.
pub fn lib3mf_strict(files: &[PathBuf]) -> Option<Vec<Lib3mfVerdict>> {
    let lines = python_json_lines("lib3mf_strict.py", &["lib3mf"], files)?;
    Some(
        lines
            .iter()
            .map(|v| Lib3mfVerdict {
                error: v["error"].as_str().map(str::to_owned),
                warnings: v["warnings"]
                    .as_array()
                    .map(|w| {
                        w.iter()
                            .filter_map(|s| s.as_str())
                            .map(str::to_owned)
                            .collect()
                    })
                    .unwrap_or_default(),
                meshes: v["meshes"].as_u64().unwrap_or(0),
                manifold_and_oriented: v["manifold_and_oriented"].as_bool().unwrap_or(false),
            })
            .collect(),
    )
}

/// What trimesh says of one file: watertight, and consistently wound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrimeshVerdict {
    /// `is_watertight`.
    pub watertight: bool,
    /// `is_winding_consistent`.
    pub winding_consistent: bool,
}

/// trimesh's verdict on each file (`tests/scripts/trimesh_verdict.py`), or `None` (after
/// saying so) where trimesh is missing outside CI.
pub fn trimesh_verdicts(files: &[PathBuf]) -> Option<Vec<TrimeshVerdict>> {
    let lines = python_json_lines("trimesh_verdict.py", &["trimesh", "lxml"], files)?;
    Some(
        lines
            .iter()
            .map(|v| TrimeshVerdict {
                watertight: v["watertight"].as_bool().expect("watertight is a bool"),
                winding_consistent: v["winding_consistent"]
                    .as_bool()
                    .expect("winding_consistent is a bool"),
            })
            .collect(),
    )
}

/// `prusa-slicer --info FILE` as `key = value` pairs (it exits 0 even on broken meshes, so
/// its report is all there is to read), or `None` where PrusaSlicer is missing outside CI.
pub fn prusa_info(file: &Path) -> Option<Vec<(String, String)>> {
    let prusa = program("prusa-slicer")?;
    let out = Command::new(prusa)
        .arg("--info")
        .arg(file)
        .output()
        .expect("run prusa-slicer");
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_once(" = "))
            .map(|(k, v)| (k.trim().to_owned(), v.trim().to_owned()))
            .collect(),
    )
}

/// Runs `prusa-slicer --export-3mf` on `input`, writing the project `output`, which it must.
pub fn prusa_export_3mf(prusa: &Path, input: &Path, output: &Path) {
    let run = Command::new(prusa)
        .arg("--export-3mf")
        .arg("-o")
        .arg(output)
        .arg(input)
        .output()
        .expect("run prusa-slicer");
    assert!(
        output.is_file(),
        "prusa-slicer wrote no project: {}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// The value of `key` in `prusa-slicer --info`'s report.
pub fn info_value<'a>(info: &'a [(String, String)], key: &str) -> &'a str {
    info.iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {key} in {info:?}"))
}

/// Asserts that every 3MF in `outputs` passes lib3mf's strict reader (manifold and oriented),
/// trimesh (watertight, consistently wound) and `prusa-slicer --info` (manifold = yes), each
/// where installed (always in CI).
pub fn assert_valid_3mf(outputs: &[PathBuf]) {
    if let Some(verdicts) = lib3mf_strict(outputs) {
        for (o, v) in outputs.iter().zip(verdicts) {
            assert_eq!(v.error, None, "{o:?}: lib3mf");
            assert!(v.manifold_and_oriented, "{o:?}: lib3mf manifold");
        }
    }
    if let Some(verdicts) = trimesh_verdicts(outputs) {
        for (o, v) in outputs.iter().zip(verdicts) {
            assert!(v.watertight && v.winding_consistent, "{o:?}: trimesh {v:?}");
        }
    }
    for o in outputs {
        if let Some(info) = prusa_info(o) {
            assert_eq!(info_value(&info, "manifold"), "yes", "{o:?}: PrusaSlicer");
        }
    }
}

/// PrusaSlicer's gallery shape `name`, or `None` (after saying so) where it is not installed.
pub fn prusa_shape(name: &str) -> Option<PathBuf> {
    let path = Path::new("/usr/share/PrusaSlicer/shapes").join(format!("{name}.stl"));
    if path.is_file() {
        Some(path)
    } else {
        missing(&format!("PrusaSlicer's {name}.stl"))
    }
}

/// Runs `tabby apply` on a copy of PrusaSlicer's gallery shape `name` with hints of one
/// `texture` (in millimetres), checks the output with [`assert_valid_3mf`], and returns the
/// texture's report; `None` (after saying so) where the shape is not installed.
pub fn textured_gallery_shape(name: &str, texture: serde_json::Value) -> Option<serde_json::Value> {
    let shape = prusa_shape(name)?;
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join(format!("{name}.stl"));
    std::fs::copy(&shape, &model).unwrap();
    let hints = serde_json::json!({ "version": 1, "units": "mm", "textures": [texture] });
    std::fs::write(
        dir.path().join(format!("{name}.tabby.json")),
        serde_json::to_vec_pretty(&hints).unwrap(),
    )
    .unwrap();
    let output = dir.path().join(format!("{name}.3mf"));
    let report = apply_report(&model, &output);
    assert_valid_3mf(&[output]);
    Some(report["textures"][0].clone())
}

/// A flat grid of `nx` × `ny` squares of side `h` in the z = 0 plane from the origin, two
/// triangles each, counter-clockwise seen from +z.
pub fn flat_grid(nx: u32, ny: u32, h: f64) -> tabby::mesh::Mesh {
    let positions = (0..=ny)
        .flat_map(|j| {
            (0..=nx).map(move |i| tabby::mesh::Vec3::new(h * i as f64, h * j as f64, 0.0))
        })
        .collect();
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    tabby::mesh::Mesh::new(positions, triangles)
}

/// A closed surface of revolution about the z axis: `profile` runs from a point on the axis
/// to another, as (radius, z) pairs; both ends are fanned to the axis point.
pub fn revolve(profile: &[(f64, f64)], segments: u32) -> tabby::mesh::Mesh {
    let ring = &profile[1..profile.len() - 1];
    let mut positions = vec![tabby::mesh::Vec3::new(0.0, 0.0, profile[0].1)];
    for &(r, z) in ring {
        for s in 0..segments {
            let phi = std::f64::consts::TAU * s as f64 / segments as f64;
            positions.push(tabby::mesh::Vec3::new(r * phi.cos(), r * phi.sin(), z));
        }
    }
    let top = positions.len() as u32;
    positions.push(tabby::mesh::Vec3::new(
        0.0,
        0.0,
        profile[profile.len() - 1].1,
    ));
    let at = |k: usize, s: u32| 1 + k as u32 * segments + s % segments;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, at(0, s + 1), at(0, s)]);
        for k in 0..ring.len() - 1 {
            let (a, b, c, d) = (at(k, s), at(k, s + 1), at(k + 1, s), at(k + 1, s + 1));
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
        triangles.push([top, at(ring.len() - 1, s), at(ring.len() - 1, s + 1)]);
    }
    tabby::mesh::Mesh::new(positions, triangles)
}

/// A torus around z with `n` × `m` quads.
pub fn torus(big: f64, small: f64, n: u32, m: u32) -> tabby::mesh::Mesh {
    let mut positions = Vec::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        for j in 0..m {
            let b = std::f64::consts::TAU * j as f64 / m as f64;
            let r = big + small * b.cos();
            positions.push(tabby::mesh::Vec3::new(
                r * a.cos(),
                r * a.sin(),
                small * b.sin(),
            ));
        }
    }
    let at = |i: u32, j: u32| (i % n) * m + j % m;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    tabby::mesh::Mesh::new(positions, triangles)
}

/// The volume a `tabby check` summary line gives (`…, volume 1234.5 mm³`).
pub fn check_volume(summary: &str) -> f64 {
    summary
        .split("volume ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no volume in {summary}"))
}
