//! The 3MF writer checked by programs we did not write: lib3mf in strict mode (no warnings,
//! every mesh manifold and oriented) and `prusa-slicer --info` (manifold, same volume).

mod common;

use std::path::Path;
use std::process::Command;
use tabby::io::threemf::{self, WriteOptions};
use tabby::io::{Model, Object, Unit};
use tabby::mesh::{Mesh, primitives};

fn models() -> Vec<(&'static str, Mesh)> {
    vec![
        ("cube", primitives::cube(20.0)),
        ("sphere", primitives::uv_sphere(15.0, 16, 32)),
        ("cylinder", primitives::cylinder(8.0, 30.0, 24, 3)),
    ]
}

fn write(dir: &Path, name: &str, mesh: &Mesh) -> std::path::PathBuf {
    let model = Model {
        unit: Unit::Millimeter,
        objects: vec![Object {
            name: Some(name.into()),
            id: None,
            mesh: mesh.clone(),
        }],
        warnings: Vec::new(),
    };
    let path = dir.join(format!("{name}.3mf"));
    std::fs::write(
        &path,
        threemf::write_model(&model, &WriteOptions::DEFAULT).unwrap(),
    )
    .unwrap();
    path
}

const LIB3MF_CHECK: &str = r#"
import sys, lib3mf
w = lib3mf.get_wrapper()
for path in sys.argv[1:]:
    m = w.CreateModel()
    r = m.QueryReader("3mf")
    r.SetStrictModeActive(True)
    r.ReadFromFile(path)
    n = r.GetWarningCount()
    warnings = [r.GetWarning(i)[1] for i in range(n)]
    it = m.GetMeshObjects()
    ok = []
    while it.MoveNext():
        ok.append(it.GetCurrentMeshObject().IsManifoldAndOriented())
    print(path, n, all(ok) and len(ok) > 0, warnings)
"#;

#[test]
fn lib3mf_strict_reads_our_files() {
    let Some(python) = common::python_with(&["lib3mf"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let paths: Vec<_> = models()
        .iter()
        .map(|(n, m)| write(dir.path(), n, m))
        .collect();
    let out = Command::new(python)
        .arg("-c")
        .arg(LIB3MF_CHECK)
        .args(&paths)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "lib3mf failed: {}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<_> = stdout.lines().collect();
    assert_eq!(lines.len(), paths.len(), "{stdout}");
    for line in lines {
        let f: Vec<_> = line.split_whitespace().collect();
        assert_eq!(f[1], "0", "lib3mf warnings: {line}");
        assert_eq!(f[2], "True", "not manifold and oriented: {line}");
    }
}

/// `prusa-slicer --info`'s `key = value` lines.
fn prusa_info(prusa: &Path, file: &Path) -> Vec<(String, String)> {
    let out = Command::new(prusa)
        .arg("--info")
        .arg(file)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once(" = "))
        .map(|(k, v)| (k.trim().to_owned(), v.trim().to_owned()))
        .collect()
}

fn value<'a>(info: &'a [(String, String)], key: &str) -> &'a str {
    info.iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {key} in {info:?}"))
}

#[test]
fn prusa_slicer_sees_manifold_solids_of_the_same_volume() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (name, mesh) in models() {
        let path = write(dir.path(), name, &mesh);
        let info = prusa_info(&prusa, &path);
        assert_eq!(value(&info, "manifold"), "yes", "{name}: {info:?}");
        let volume: f64 = value(&info, "volume").parse().unwrap();
        let expected = mesh.signed_volume();
        assert!(
            (volume - expected).abs() <= 1e-3 * expected,
            "{name}: {volume} vs {expected}"
        );
        assert_eq!(
            value(&info, "number_of_facets"),
            mesh.triangles.len().to_string(),
            "{name}"
        );
    }
}
