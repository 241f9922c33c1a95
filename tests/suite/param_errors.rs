//! Every kind of region `param::chart` refuses, each with the error that says where.

use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{ChartError, ChartOptions, chart};

/// A flat `n` × `n` grid of unit squares, two triangles each, counter-clockwise seen from +z.
fn grid(n: u32) -> Mesh {
    crate::common::flat_grid(n, n, 1.0)
}

fn all(mesh: &Mesh) -> Vec<u32> {
    (0..mesh.triangles.len() as u32).collect()
}

fn run(mesh: &Mesh, region: &[u32]) -> ChartError {
    chart(mesh, region, &ChartOptions::DEFAULT).expect_err("the region must be refused")
}

#[test]
fn empty_region() {
    assert_eq!(run(&grid(2), &[]), ChartError::EmptyRegion);
}

#[test]
fn face_out_of_range() {
    assert_eq!(
        run(&grid(2), &[0, 1, 8]),
        ChartError::FaceOutOfRange {
            position: 2,
            face: 8,
            faces: 8
        }
    );
}

#[test]
fn duplicate_face() {
    assert_eq!(
        run(&grid(2), &[0, 1, 0]),
        ChartError::DuplicateFace { face: 0 }
    );
}

#[test]
fn repeated_vertex() {
    let mut mesh = grid(2);
    mesh.triangles[3] = [1, 1, 4];
    assert_eq!(
        run(&mesh, &all(&mesh)),
        ChartError::RepeatedVertex { face: 3 }
    );
}

#[test]
fn not_edge_connected() {
    // Faces 0 and 7 of a 2 × 2 grid are opposite corners: they share no edge (nor a vertex).
    let err = run(&grid(2), &[0, 7]);
    assert_eq!(
        err,
        ChartError::NotConnected {
            first: 0,
            face: 7,
            components: 2
        }
    );
    assert!(err.to_string().contains("face 7"));
}

#[test]
fn non_manifold_edge() {
    let mut mesh = grid(1);
    mesh.positions.push(Vec3::new(0.5, 0.5, 1.0));
    // A fin on the diagonal 0–3, which both grid triangles already use.
    mesh.triangles.push([0, 3, 4]);
    assert_eq!(
        run(&mesh, &all(&mesh)),
        ChartError::NonManifoldEdge {
            a: 0,
            b: 3,
            faces: 3
        }
    );
}

#[test]
fn inconsistent_winding() {
    let mut mesh = grid(1);
    // Triangle 0 is [0, 1, 3] and runs 3 -> 0; [0, 2, 3] runs 3 -> 0 as well.
    mesh.triangles[1] = [0, 2, 3];
    assert_eq!(
        run(&mesh, &all(&mesh)),
        ChartError::InconsistentWinding {
            f: 0,
            g: 1,
            a: 0,
            b: 3
        }
    );
}

#[test]
fn no_area() {
    // Three collinear points, twice.
    let mesh = Mesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        ],
        vec![[0, 1, 2], [2, 1, 3]],
    );
    assert_eq!(run(&mesh, &all(&mesh)), ChartError::NoArea { faces: 2 });
}

#[test]
fn a_closed_primitive_is_not_an_error() {
    // Control case for the closed branch: a cube is cut open through its corners.
    let mesh = primitives::cube(10.0);
    assert!(chart(&mesh, &all(&mesh), &ChartOptions::DEFAULT).is_ok());
}
