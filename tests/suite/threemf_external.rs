//! The 3MF writer checked by programs we did not write: lib3mf in strict mode (no warnings,
//! every mesh manifold and oriented) and `prusa-slicer --info` (manifold, same volume).

use crate::common;

use std::path::Path;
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

#[test]
fn lib3mf_strict_reads_our_files() {
    let dir = tempfile::tempdir().unwrap();
    let paths: Vec<_> = models()
        .iter()
        .map(|(n, m)| write(dir.path(), n, m))
        .collect();
    let Some(verdicts) = common::lib3mf_strict(&paths) else {
        return;
    };
    for (path, v) in paths.iter().zip(verdicts) {
        let name = path.display();
        assert_eq!(v.error, None, "{name}");
        assert!(
            v.warnings.is_empty(),
            "lib3mf warnings on {name}: {:?}",
            v.warnings
        );
        assert!(v.manifold_and_oriented, "not manifold and oriented: {name}");
    }
}

#[test]
fn prusa_slicer_sees_manifold_solids_of_the_same_volume() {
    let dir = tempfile::tempdir().unwrap();
    for (name, mesh) in models() {
        let path = write(dir.path(), name, &mesh);
        let Some(info) = common::prusa_info(&path) else {
            return;
        };
        assert_eq!(
            common::info_value(&info, "manifold"),
            "yes",
            "{name}: {info:?}"
        );
        let volume: f64 = common::info_value(&info, "volume").parse().unwrap();
        let expected = mesh.signed_volume();
        assert!(
            (volume - expected).abs() <= 1e-3 * expected,
            "{name}: {volume} vs {expected}"
        );
        assert_eq!(
            common::info_value(&info, "number_of_facets"),
            mesh.triangles.len().to_string(),
            "{name}"
        );
    }
}
