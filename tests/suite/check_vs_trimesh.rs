//! `tabby check` agrees with trimesh, a checker we did not write, on whether each model is
//! watertight and consistently wound: on every model of the paper's demo, and on broken
//! variants made here.

use crate::common;

use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Models where welding removes zero-area slivers that trimesh keeps, so that tabby calls
/// them closed and trimesh does not.
const SLIVER_DIFFERENCES: [&str; 2] = ["lamp-2.obj", "simple-vase.obj"];

use common::TrimeshVerdict as Verdict;

fn trimesh_verdicts(files: &[PathBuf]) -> Option<BTreeMap<PathBuf, Verdict>> {
    let verdicts = common::trimesh_verdicts(files)?;
    Some(files.iter().cloned().zip(verdicts).collect())
}

fn tabby_verdict(file: &Path) -> (Verdict, Value) {
    let out = common::tabby()
        .args(["check", "--json"])
        .arg(file)
        .output()
        .expect("run tabby");
    let report: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let f = &report["files"][0];
    let verdict = Verdict {
        watertight: f["closed"].as_bool().unwrap() && f["edge_manifold"].as_bool().unwrap(),
        winding_consistent: f["oriented"].as_bool().unwrap(),
    };
    let printable = f["printable"].as_bool().unwrap();
    assert_eq!(
        out.status.code(),
        Some(if printable { 0 } else { 1 }),
        "{}",
        file.display()
    );
    (verdict, report)
}

fn compare(files: &[PathBuf], exceptions: &[&str]) {
    let Some(theirs) = trimesh_verdicts(files) else {
        return;
    };
    let mut table = String::new();
    let mut disagreements = Vec::new();
    for file in files {
        let (ours, _) = tabby_verdict(file);
        let t = &theirs[file];
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        writeln!(table, "{name:32} tabby {ours:?}  trimesh {t:?}").unwrap();
        if exceptions.contains(&name.as_str()) {
            assert!(
                ours.watertight && !t.watertight,
                "{name}: expected the sliver difference"
            );
        } else if ours != *t {
            disagreements.push(name);
        }
    }
    eprintln!("{table}");
    assert!(
        disagreements.is_empty(),
        "disagree on {disagreements:?}\n{table}"
    );
}

#[test]
fn agrees_with_trimesh_on_the_paper_models() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::paper(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj" || e == "stl"))
        .collect();
    files.sort();
    assert!(files.len() >= 19, "paper models missing: {files:?}");
    compare(&files, &SLIVER_DIFFERENCES);
}

/// An OBJ file of the given positions and triangles (1-based in the file).
fn obj(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> String {
    let mut s = String::new();
    for p in positions {
        writeln!(s, "v {} {} {}", p[0], p[1], p[2]).unwrap();
    }
    for t in triangles {
        writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    s
}

fn cube(offset: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let m = tabby::mesh::primitives::cube(1.0);
    let p = m
        .positions
        .iter()
        .map(|p| [p.x + offset[0], p.y + offset[1], p.z + offset[2]])
        .collect();
    (p, m.triangles)
}

fn two_cubes(offset: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let (mut p, mut t) = cube([0.0; 3]);
    let (q, u) = cube(offset);
    let base = p.len() as u32;
    p.extend(q);
    t.extend(u.iter().map(|t| t.map(|v| v + base)));
    (p, t)
}

#[test]
fn agrees_with_trimesh_on_broken_variants() {
    let dir = tempfile::tempdir().unwrap();
    let (p, t) = cube([0.0; 3]);
    let mut cases: Vec<(&str, String)> = vec![("whole-cube", obj(&p, &t))];
    cases.push(("one-triangle-removed", obj(&p, &t[1..])));
    let mut flipped = t.clone();
    flipped[3] = [flipped[3][0], flipped[3][2], flipped[3][1]];
    cases.push(("one-triangle-flipped", obj(&p, &flipped)));
    let (p2, t2) = two_cubes([1.0, 1.0, 0.0]);
    cases.push(("two-cubes-sharing-an-edge", obj(&p2, &t2)));
    let (p3, t3) = two_cubes([1.0, 1.0, 1.0]);
    cases.push(("two-cubes-sharing-a-vertex", obj(&p3, &t3)));
    let files: Vec<PathBuf> = cases
        .iter()
        .map(|(name, text)| {
            let path = dir.path().join(format!("{name}.obj"));
            std::fs::write(&path, text).unwrap();
            path
        })
        .collect();
    compare(&files, &[]);

    // The vertex shared by two cubes is a warning, not a failure, unless --strict.
    let shared_vertex = &files[4];
    let (_, report) = tabby_verdict(shared_vertex);
    assert_eq!(report["files"][0]["printable"], Value::Bool(true));
    let strict = common::tabby()
        .args(["check", "--strict"])
        .arg(shared_vertex)
        .status()
        .unwrap();
    assert_eq!(strict.code(), Some(1));
}
