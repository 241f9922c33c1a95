//! The 3MF writer: a golden file for a tiny model (regenerate with `TEST_GENERATE=1`),
//! determinism, reading back what was written, and the errors for unwritable input.

use crate::common;

use std::path::Path;
use tabby::io::threemf::{self, ThreeMfError, WriteOptions};
use tabby::io::{Model, Object, Unit};
use tabby::mesh::{Mesh, Vec3, primitives};

fn one(mesh: Mesh, name: &str) -> Model {
    Model {
        unit: Unit::Millimeter,
        objects: vec![Object {
            name: Some(name.into()),
            id: None,
            mesh,
        }],
        warnings: Vec::new(),
    }
}

fn options() -> WriteOptions {
    WriteOptions {
        metadata: vec![("hints".into(), "sha256:0123".into())],
        ..WriteOptions::DEFAULT
    }
}

#[test]
fn golden_cube() {
    let bytes =
        threemf::write_model(&one(primitives::cube(10.0), "cube & co"), &options()).unwrap();
    // Compare the parts' text, with the version masked, so a version bump does not break it.
    let package = threemf::read(&bytes).unwrap();
    let mut text = String::new();
    for entry in package.entries() {
        text += &format!("==> {entry}\n");
        text += std::str::from_utf8(package.entry(entry).unwrap()).unwrap();
    }
    let text = text.replace(env!("CARGO_PKG_VERSION"), "VERSION");
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/cube.3mf.txt");
    if std::env::var_os("TEST_GENERATE").is_some() {
        std::fs::write(&golden, &text).unwrap();
    }
    let expected = std::fs::read_to_string(&golden).expect("golden file; run with TEST_GENERATE=1");
    assert_eq!(text, expected);
}

#[test]
fn output_is_deterministic_and_reads_back() {
    let sphere = primitives::uv_sphere(7.5, 12, 24);
    let model = one(sphere.clone(), "sphere");
    let a = threemf::write_model(&model, &options()).unwrap();
    let b = threemf::write_model(&model, &options()).unwrap();
    assert_eq!(a, b);
    let back = threemf::read(&a).unwrap();
    assert!(back.warnings().is_empty(), "{:?}", back.warnings());
    let m = back.to_model();
    assert_eq!(m.unit, Unit::Millimeter);
    assert_eq!(
        m.objects[0].mesh, sphere,
        "shortest round-trip floats read back exactly"
    );
    let meta = back.metadata();
    assert!(
        meta.iter()
            .any(|(k, v)| k == "tabby:version" && v == env!("CARGO_PKG_VERSION"))
    );
    assert!(
        meta.iter()
            .any(|(k, v)| k == "tabby:hints" && v == "sha256:0123")
    );
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    // Enough vertices and triangles for many formatting chunks.
    let sphere = primitives::uv_sphere(7.5, 150, 300);
    assert!(sphere.triangles.len() > 80_000);
    let model = one(sphere.clone(), "sphere");
    let write = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| threemf::write_model(&model, &options()).unwrap())
    };
    let one_thread = write(1);
    assert_eq!(one_thread, write(2));
    assert_eq!(one_thread, write(5));
    let back = threemf::read(&one_thread).unwrap().to_model();
    assert_eq!(back.objects[0].mesh, sphere);
}

#[test]
fn parts_become_mesh_objects_placed_by_components() {
    let cube = primitives::cube(10.0);
    let base = primitives::uv_sphere(5.0, 8, 16);
    let bump = primitives::cube(2.0).transformed(|p| p + Vec3::new(0.0, 0.0, 5.0), false);
    let model = Model {
        unit: Unit::Millimeter,
        objects: vec![
            Object {
                name: Some("plain".into()),
                id: None,
                mesh: cube.clone(),
            },
            Object {
                name: Some("ball".into()),
                id: None,
                mesh: Mesh::default(),
            },
        ],
        warnings: Vec::new(),
    };
    let part = |name: &str, mesh: &Mesh| Object {
        name: Some(name.into()),
        id: None,
        mesh: mesh.clone(),
    };
    let parts = vec![
        Vec::new(),
        vec![part("ball base", &base), part("ball texture", &bump)],
    ];
    let (bytes, ids) = threemf::write_model_parts(&model, &parts, &options()).unwrap();
    assert_eq!(ids, vec![vec![], vec![2, 3]]);
    assert_eq!(
        bytes,
        threemf::write_model_parts(&model, &parts, &options())
            .unwrap()
            .0
    );
    let back = threemf::read(&bytes).unwrap();
    let objects: Vec<(u32, Option<String>)> = back
        .objects()
        .into_iter()
        .map(|(id, name, _)| (id, name.map(str::to_owned)))
        .collect();
    assert_eq!(
        objects,
        vec![
            (1, Some("plain".into())),
            (2, Some("ball base".into())),
            (3, Some("ball texture".into())),
            (4, Some("ball".into())),
        ]
    );
    let built = back.to_model();
    assert_eq!(built.objects.len(), 2, "one build item per object");
    assert_eq!(built.objects[0].mesh, cube);
    let ball = back.object_parts(4).unwrap();
    assert_eq!(ball.len(), 2);
    assert_eq!((ball[0].id, &ball[0].mesh), (Some(2), &base));
    assert_eq!((ball[1].id, &ball[1].mesh), (Some(3), &bump));
    assert_eq!(ball[1].name.as_deref(), Some("ball texture"));
    // A part that cannot be written is named by the id it would have had.
    let bad = vec![Vec::new(), vec![part("empty", &Mesh::default())]];
    let e = threemf::write_model_parts(&model, &bad, &options()).unwrap_err();
    assert!(
        matches!(e, ThreeMfError::UnwritableMesh { object: 2, .. }),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("parts.3mf");
    std::fs::write(&path, &bytes).unwrap();
    if let Some(v) = common::lib3mf_strict(std::slice::from_ref(&path)) {
        assert_eq!(v[0].error, None);
        assert_eq!(v[0].meshes, 3);
        assert!(v[0].manifold_and_oriented);
    }
}

#[test]
fn other_units_are_written_in_millimetres() {
    let mut model = one(primitives::cube(1.0), "inch cube");
    model.unit = Unit::Inch;
    let back =
        threemf::read(&threemf::write_model(&model, &WriteOptions::DEFAULT).unwrap()).unwrap();
    let m = back.to_model();
    assert_eq!(m.unit, Unit::Millimeter);
    assert!((m.objects[0].mesh.signed_volume() - 25.4f64.powi(3)).abs() < 1e-6);
}

#[test]
fn unwritable_meshes_are_refused() {
    let mut bad = primitives::cube(1.0);
    bad.positions[3] = Vec3::new(f64::NAN, 0.0, 0.0);
    let e = threemf::write_model(&one(bad, "nan"), &WriteOptions::DEFAULT).unwrap_err();
    assert!(
        matches!(e, ThreeMfError::UnwritableMesh { object: 1, .. }),
        "{e}"
    );
    let mut bad = primitives::cube(1.0);
    bad.triangles[2] = [0, 0, 1];
    let e = threemf::write_model(&one(bad, "degenerate"), &WriteOptions::DEFAULT).unwrap_err();
    assert!(matches!(e, ThreeMfError::UnwritableMesh { .. }), "{e}");
    let e =
        threemf::write_model(&one(Mesh::default(), "empty"), &WriteOptions::DEFAULT).unwrap_err();
    assert!(matches!(e, ThreeMfError::UnwritableMesh { .. }), "{e}");
}

#[test]
fn invalid_metadata_key() {
    let opts = WriteOptions {
        metadata: vec![("not a name".into(), "x".into())],
        ..WriteOptions::DEFAULT
    };
    let e = threemf::write_model(&one(primitives::cube(1.0), "c"), &opts).unwrap_err();
    assert!(matches!(e, ThreeMfError::InvalidMetadataKey { .. }));
}

/// Writer time on a million-triangle mesh: formatting alone (level 0, stored) and each deflate
/// level, best of three (run with `cargo test --release --test threemf_write -- --ignored
/// --nocapture`).
#[test]
#[ignore = "a measurement, not a check; takes a few seconds"]
fn measure_writer() {
    let mesh = primitives::uv_sphere(50.0, 708, 708);
    eprintln!("{} triangles", mesh.triangles.len());
    let model = one(mesh, "big");
    for level in [0u8, 1, 2, 3, 6] {
        let opts = WriteOptions {
            compression_level: level,
            ..WriteOptions::DEFAULT
        };
        let mut best = f64::INFINITY;
        let mut size = 0;
        for _ in 0..3 {
            let t = std::time::Instant::now();
            size = threemf::write_model(&model, &opts).unwrap().len();
            best = best.min(t.elapsed().as_secs_f64());
        }
        eprintln!("level {level}: {best:.3} s, {:.1} MB", size as f64 / 1e6);
    }
}
