//! Verification by every checker: clean solids pass, and each broken mesh fails in each
//! checker with the reason that fits it. Run with `--features manifold-cpp` to include the
//! C++ Manifold.

use crate::common::tube;

use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::verify::{Checker, Failure, ManifoldReport, Verdict, VerifyOptions, verify};

/// The checkers this build runs.
fn checkers() -> Vec<Checker> {
    [Checker::Tabby, Checker::ManifoldRust, Checker::ManifoldCpp]
        .into_iter()
        .filter(|c| c.is_available())
        .collect()
}

/// The reasons (as serialized) one checker gives.
fn reasons(report: &ManifoldReport, checker: Checker) -> Vec<String> {
    let c = report
        .checker(checker)
        .unwrap_or_else(|| panic!("{checker:?} did not run"));
    c.failures
        .iter()
        .map(|f| {
            serde_json::to_value(f).unwrap()["reason"]
                .as_str()
                .unwrap()
                .to_owned()
        })
        .collect()
}

/// Asserts that every available checker fails `mesh` with exactly the reasons `expect` gives.
fn assert_fails(mesh: &Mesh, expect: impl Fn(Checker) -> Vec<&'static str>) {
    let report = verify(mesh, &VerifyOptions::DEFAULT);
    assert!(!report.is_ok());
    assert_eq!(report.checkers.len(), checkers().len());
    for checker in checkers() {
        let got = reasons(&report, checker);
        assert_eq!(got, expect(checker), "{checker:?}: {:?}", report.errors());
        assert_eq!(report.checker(checker).unwrap().verdict, Verdict::Fail);
    }
}

fn welded(mesh: &Mesh) -> Mesh {
    weld(mesh, &WeldOptions::DEFAULT).mesh
}

#[test]
fn clean_primitives_pass_every_checker_with_their_volume_and_genus() {
    let cases = [
        (primitives::cube(10.0), 1000.0, 0),
        (primitives::uv_sphere(5.0, 24, 48), 523.6, 0),
        (primitives::cylinder(3.0, 10.0, 64, 4), 282.7, 0),
        (
            tube::tube(10.0, 2.0, 20.0, 96, 2),
            std::f64::consts::PI * 36.0 * 20.0,
            1,
        ),
    ];
    for (mesh, volume, genus) in cases {
        let report = verify(&mesh, &VerifyOptions::DEFAULT);
        assert!(report.is_ok(), "{:?}", report.errors());
        assert_eq!(report.checkers.len(), checkers().len());
        for c in &report.checkers {
            assert_eq!(c.verdict, Verdict::Pass);
            let v = c.volume.expect("volume");
            assert!(
                (v - volume).abs() < 0.01 * volume,
                "{:?}: {v} vs {volume}",
                c.checker
            );
            assert_eq!(c.genus, Some(genus), "{:?}", c.checker);
        }
    }
}

#[test]
fn a_mesh_with_a_hole_is_open_and_refused() {
    let mut cube = primitives::cube(1.0);
    cube.triangles.remove(3);
    assert_fails(&cube, |c| match c {
        Checker::Tabby => vec!["open"],
        _ => vec!["rejected"],
    });
    let report = verify(&cube, &VerifyOptions::DEFAULT);
    let tabby = report.checker(Checker::Tabby).unwrap();
    match &tabby.failures[0] {
        Failure::Open { edges } => assert_eq!(edges.count, 3),
        f => panic!("{f:?}"),
    }
    let rust = report.checker(Checker::ManifoldRust).unwrap();
    assert_eq!(
        rust.failures,
        vec![Failure::Rejected {
            status: "NotManifold".into()
        }]
    );
}

#[test]
fn a_flipped_face_is_inconsistent_and_refused() {
    let mut cube = primitives::cube(1.0);
    let [a, b, c] = cube.triangles[5];
    cube.triangles[5] = [a, c, b];
    assert_fails(&cube, |c| match c {
        Checker::Tabby => vec!["inconsistent_orientation"],
        _ => vec!["rejected"],
    });
}

#[test]
fn two_cubes_sharing_an_edge_are_not_manifold() {
    let mut mesh = primitives::cube(1.0);
    mesh.append(&primitives::cube(1.0).transformed(|p| p + Vec3::new(1.0, 1.0, 0.0), false));
    let mesh = welded(&mesh);
    assert_eq!(mesh.positions.len(), 14);
    assert_fails(&mesh, |c| match c {
        Checker::Tabby => vec!["non_manifold_edges"],
        _ => vec!["split_vertices"],
    });
}

#[test]
fn an_inside_out_cube_has_negative_volume() {
    let cube = primitives::cube(2.0).transformed(|p| p, true);
    assert_fails(&cube, |_| vec!["inside_out"]);
    let report = verify(&cube, &VerifyOptions::DEFAULT);
    for c in &report.checkers {
        assert!((c.volume.unwrap() + 8.0).abs() < 1e-5, "{c:?}");
    }
}

#[test]
fn overlapping_cubes_intersect() {
    let mut mesh = primitives::cube(1.0);
    mesh.append(&primitives::cube(1.0).transformed(|p| p + Vec3::splat(0.5), false));
    assert_fails(&mesh, |c| match c {
        Checker::Tabby | Checker::ManifoldRust => vec!["self_intersecting"],
        Checker::ManifoldCpp => vec!["overlapping_components"],
    });
    // Apart, they are two clean solids: genus 1 − χ/2 = −1 for two spheres.
    let mut apart = primitives::cube(1.0);
    apart.append(&primitives::cube(1.0).transformed(|p| p + Vec3::splat(2.0), false));
    let report = verify(&apart, &VerifyOptions::DEFAULT);
    assert!(report.is_ok(), "{:?}", report.errors());
    assert!(report.checkers.iter().all(|c| c.genus == Some(-1)));
}

#[test]
fn an_empty_mesh_fails_every_checker() {
    assert_fails(&Mesh::default(), |_| vec!["empty"]);
}

#[test]
fn checkers_can_be_left_out_and_the_report_serializes() {
    let options = VerifyOptions {
        manifold_rust: false,
        manifold_cpp: false,
        ..VerifyOptions::DEFAULT
    };
    let report = verify(&primitives::cube(1.0), &options);
    assert_eq!(report.checkers.len(), 1);
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["ok"], true);
    assert_eq!(json["checkers"][0]["checker"], "tabby");
    assert_eq!(json["checkers"][0]["verdict"], "pass");

    let mut open = primitives::cube(1.0);
    open.triangles.pop();
    let json = serde_json::to_value(verify(&open, &VerifyOptions::DEFAULT)).unwrap();
    assert_eq!(json["ok"], false);
    assert_eq!(json["checkers"][1]["name"], "manifold-rust");
    assert_eq!(json["checkers"][1]["failures"][0]["reason"], "rejected");
    assert_eq!(json["checkers"][1]["failures"][0]["status"], "NotManifold");
    assert_eq!(json["checkers"][0]["failures"][0]["edges"]["count"], 3);
}

/// The version each report names is the one `Cargo.lock` pins.
#[test]
fn checker_versions_match_the_lock_file() {
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.lock")).unwrap();
    let locked = |name: &str| {
        let needle = format!("name = \"{name}\"\nversion = \"");
        let start = lock
            .find(&needle)
            .unwrap_or_else(|| panic!("{name} not in Cargo.lock"));
        let rest = &lock[start + needle.len()..];
        rest[..rest.find('"').unwrap()].to_owned()
    };
    assert_eq!(
        tabby::verify::manifold_rust::VERSION,
        locked("manifold-rust")
    );
    #[cfg(feature = "manifold-cpp")]
    assert!(
        tabby::verify::manifold_cpp::VERSION.starts_with(&format!("{} ", locked("manifold-rs")))
    );
}
