//! The BVH's queries against brute force, and the exact intersection tests against their
//! symmetries, on random triangle soups.

use proptest::prelude::*;
use tabby::mesh::adjacency::Adjacency;
use tabby::mesh::bvh::split::{
    SplitBvh, SplitOptions, segment_may_meet_box, triangle_may_meet_box,
};
use tabby::mesh::bvh::{Bvh, closest_point_on_triangle};
use tabby::mesh::validate::intersect::{faces_intersect, is_degenerate, triangles_meet};
use tabby::mesh::validate::patches::{PatchOptions, patches};
use tabby::mesh::validate::search::{faces_cross, self_intersections};
use tabby::mesh::{Aabb, Mesh, Vec3};

fn point(range: f64) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Triangles of any shape scattered in a box, some small, some large.
fn soup() -> impl Strategy<Value = Mesh> {
    prop::collection::vec((point(10.0), point(3.0), point(3.0)), 1..80).prop_map(|tris| {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for (i, (a, d, e)) in tris.into_iter().enumerate() {
            let base = 3 * i as u32;
            positions.extend([a, a + d, a + e]);
            triangles.push([base, base + 1, base + 2]);
        }
        Mesh::new(positions, triangles)
    })
}

/// Long slivers in every direction, some through each other, some sharing corners with
/// earlier ones, with large triangles among them.
fn slivers() -> impl Strategy<Value = Mesh> {
    let sliver = (
        point(6.0),
        point(8.0),
        point(0.05),
        any::<bool>(),
        0usize..4,
    );
    prop::collection::vec(sliver, 1..60).prop_map(|tris| {
        let mut positions: Vec<Vec3> = Vec::new();
        let mut triangles = Vec::new();
        for (a, d, e, share, which) in tris {
            let base = positions.len() as u32;
            // Either a new corner or one of an earlier triangle.
            let first = if share && base > 0 {
                (which as u32 * 7) % base
            } else {
                base
            };
            let a = if first < base {
                positions[first as usize]
            } else {
                a
            };
            let fat = which == 0;
            let e = if fat {
                d.cross(Vec3::Z).normalize_or_zero() * 4.0 + e
            } else {
                e
            };
            positions.extend([a, a + d, a + d + e]);
            let first = if first < base { first } else { base };
            triangles.push([first, base + 1, base + 2]);
        }
        Mesh::new(positions, triangles)
    })
}

/// A sheet of grid squares, two faces each, with every vertex jittered far enough to fold
/// faces over their neighbours (flat in half the cases, so that folds are coplanar overlaps),
/// stretched along x into slivers in some, and a few faces across random vertices (sharing
/// sides and vertices with the sheet, sometimes duplicating a face).
fn folded_sheet() -> impl Strategy<Value = Mesh> {
    (
        2u32..7,
        2u32..7,
        prop::collection::vec(point(0.7), 49),
        prop::collection::vec((0u32..49, 0u32..49, 0u32..49), 0..10),
        any::<bool>(),
        prop_oneof![Just(1.0), 1.0..60.0],
    )
        .prop_map(|(nx, ny, jitter, extra, flat, stretch)| {
            let mut positions = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    let d = jitter[(j * nx + i) as usize];
                    let z = if flat { 0.0 } else { d.z };
                    positions.push(Vec3::new((i as f64 + d.x) * stretch, j as f64 + d.y, z));
                }
            }
            let at = |i: u32, j: u32| j * nx + i;
            let mut triangles = Vec::new();
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                    triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
            let n = nx * ny;
            for (a, b, c) in extra {
                let t = [a % n, b % n, c % n];
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    triangles.push(t);
                }
            }
            Mesh::new(positions, triangles)
        })
}

/// A strip of quads wound `turns` times around the z axis, widening as it goes, rising by
/// `rise` per turn (0: flat, so that its turns overlap in one plane), with every vertex
/// jittered: its projection along z overlaps itself, whether or not it meets itself.
fn wound_strip() -> impl Strategy<Value = Mesh> {
    (
        6u32..40,
        0.5..2.6f64,
        prop_oneof![Just(0.0), 0.0..0.3f64],
        prop::collection::vec(point(0.02), 80),
    )
        .prop_map(|(steps, turns, rise, jitter)| {
            let mut positions = Vec::new();
            for i in 0..=steps {
                let t = i as f64 / steps as f64;
                let a = std::f64::consts::TAU * turns * t;
                let r = 1.0 + 0.3 * t;
                let z = rise * turns * t;
                for (k, radius) in [r, 1.4 * r].into_iter().enumerate() {
                    let d = jitter[(2 * i as usize + k) % 80];
                    positions.push(Vec3::new(radius * a.cos(), radius * a.sin(), z) + d);
                }
            }
            let mut triangles = Vec::new();
            for i in 0..steps {
                let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
            Mesh::new(positions, triangles)
        })
}

/// No two faces of one patch meet beyond what they share.
fn assert_patches_hold_no_crossing(mesh: &Mesh) -> Result<(), TestCaseError> {
    let skip = degenerate(mesh);
    let found = patches(mesh, &Adjacency::new(mesh), &skip, &PatchOptions::DEFAULT);
    let n = mesh.triangles.len();
    for f in 0..n {
        for g in f + 1..n {
            if found.patch[f] == found.patch[g] && !skip[f] && !skip[g] {
                prop_assert!(
                    !faces_intersect(mesh, f as u32, g as u32),
                    "{} {} in one patch",
                    f,
                    g
                );
            }
        }
    }
    Ok(())
}

/// Every pair of non-degenerate faces that intersect, by testing all pairs.
fn brute_force(mesh: &Mesh, skip: &[bool]) -> Vec<[u32; 2]> {
    let n = mesh.triangles.len() as u32;
    let mut brute = Vec::new();
    for f in 0..n {
        for g in f + 1..n {
            if !skip[f as usize] && !skip[g as usize] && faces_intersect(mesh, f, g) {
                brute.push([f, g]);
            }
        }
    }
    brute
}

fn degenerate(mesh: &Mesh) -> Vec<bool> {
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            is_degenerate(a, b, c)
        })
        .collect()
}

fn triangle_box(mesh: &Mesh, t: usize) -> Aabb {
    Aabb::of_points(mesh.corners(t).iter())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn closest_point_matches_brute_force(mesh in soup(), queries in prop::collection::vec(point(15.0), 1..10)) {
        let bvh = Bvh::new(&mesh);
        bvh.sanity_check(&mesh);
        for p in queries {
            let hit = bvh.closest_point(&mesh, p).expect("a non-empty mesh");
            let brute = (0..mesh.triangles.len())
                .map(|t| {
                    let [a, b, c] = mesh.corners(t);
                    (closest_point_on_triangle(p, a, b, c).0 - p).length()
                })
                .fold(f64::INFINITY, f64::min);
            prop_assert!((hit.distance - brute).abs() <= 1e-9 * (1.0 + brute));
            let [a, b, c] = mesh.corners(hit.face as usize);
            let w = hit.barycentric;
            prop_assert!((w.x * a + w.y * b + w.z * c - hit.point).length() <= 1e-9 * (1.0 + brute));
            prop_assert!(w.min_element() >= -1e-12 && (w.element_sum() - 1.0).abs() < 1e-12);
            prop_assert!(((hit.point - p).length() - hit.distance).abs() < 1e-12 * (1.0 + brute));
        }
    }

    #[test]
    fn box_query_matches_brute_force(mesh in soup(), lo in point(12.0), size in point(6.0)) {
        let bvh = Bvh::new(&mesh);
        let query = Aabb { min: lo, max: lo + size.abs() };
        let brute: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&t| triangle_box(&mesh, t as usize).overlaps(&query))
            .collect();
        prop_assert_eq!(bvh.faces_in_box(&query), brute);
    }

    #[test]
    fn overlapping_pairs_match_brute_force(mesh in soup()) {
        let bvh = Bvh::new(&mesh);
        let n = mesh.triangles.len();
        let mut brute = Vec::new();
        for f in 0..n {
            for g in f + 1..n {
                if triangle_box(&mesh, f).overlaps(&triangle_box(&mesh, g)) {
                    brute.push([f as u32, g as u32]);
                }
            }
        }
        prop_assert_eq!(bvh.overlapping_pairs(), brute);
    }

    #[test]
    fn split_search_finds_every_intersecting_pair(mesh in slivers(), flat in any::<bool>()) {
        // Half the cases in one plane, where every pair is coplanar.
        let mesh = if flat { mesh.transformed(|p| Vec3::new(p.x, p.y, 0.0), false) } else { mesh };
        let skip = degenerate(&mesh);
        let tree = SplitBvh::new(&mesh, &skip, None, &SplitOptions::DEFAULT);
        tree.sanity_check(&mesh, &skip);
        let (found, _) = self_intersections(&mesh, &skip, None);
        prop_assert_eq!(found, brute_force(&mesh, &skip));
    }

    #[test]
    fn the_pair_logic_finds_every_fold_of_a_sheet(
        mesh in folded_sheet(),
        marks in prop::collection::vec(any::<bool>(), 80),
    ) {
        let skip = degenerate(&mesh);
        let brute = brute_force(&mesh, &skip);
        // The certificates in front of the exact test never change its verdict.
        let n = mesh.triangles.len() as u32;
        for f in (0..n).filter(|&f| !skip[f as usize]) {
            for g in (f + 1..n).filter(|&g| !skip[g as usize]) {
                prop_assert_eq!(faces_cross(&mesh, f, g), faces_intersect(&mesh, f, g), "{} {}", f, g);
            }
        }
        let (found, counts) = self_intersections(&mesh, &skip, None);
        prop_assert_eq!(&found, &brute);
        // Deduplication only removes: a pair is tested at most once per batch, and each rayon
        // split gathers its own batch, so no bound finer than the kept piece pairs holds.
        prop_assert!(counts.spatial.tested <= counts.spatial.kept);
        let n = n as u64;
        prop_assert!(counts.side_pairs <= n * (n - 1) / 2);
        // With marks, exactly the pairs with a marked face.
        let marked: Vec<bool> = (0..mesh.triangles.len()).map(|f| marks[f % 80]).collect();
        let (some, _) = self_intersections(&mesh, &skip, Some(&marked));
        let want: Vec<[u32; 2]> = brute
            .into_iter()
            .filter(|&[f, g]| marked[f as usize] || marked[g as usize])
            .collect();
        prop_assert_eq!(some, want);
    }

    #[test]
    fn no_patch_holds_two_faces_that_meet(sheet in folded_sheet(), strip in wound_strip()) {
        assert_patches_hold_no_crossing(&sheet)?;
        assert_patches_hold_no_crossing(&strip)?;
        // And the search with patches finds what brute force finds.
        let skip = degenerate(&strip);
        let (found, _) = self_intersections(&strip, &skip, None);
        prop_assert_eq!(found, brute_force(&strip, &skip));
    }

    #[test]
    fn a_segment_meeting_a_box_is_never_parted_from_it(
        p in point(5.0),
        q in point(5.0),
        along in 0.0..1.0,
        lo in point(2.0),
        hi in point(2.0),
    ) {
        let x = p + along * (q - p);
        let b = Aabb { min: x - lo.abs() * 0.1, max: x + hi.abs() * 0.1 };
        prop_assert!(segment_may_meet_box(p, q, &b));
        // A box beyond the segment's end along an axis is parted.
        let beyond = p.x.max(q.x) + 1.0;
        let far = Aabb { min: Vec3::new(beyond, -10.0, -10.0), max: Vec3::new(beyond + 1.0, 10.0, 10.0) };
        prop_assert!(!segment_may_meet_box(p, q, &far));
    }

    #[test]
    fn a_triangle_meeting_a_box_is_never_parted_from_it(
        t in (point(5.0), point(5.0), point(5.0)),
        lo in point(5.0),
        size in point(2.0),
        along in (0.0..1.0, 0.0..1.0),
    ) {
        // A point of the triangle, and a box around it.
        let t = [t.0, t.1, t.2];
        let (s, r) = along;
        let (s, r) = if s + r > 1.0 { (1.0 - s, 1.0 - r) } else { (s, r) };
        let p = t[0] + s * (t[1] - t[0]) + r * (t[2] - t[0]);
        let b = Aabb { min: p - size.abs(), max: p + lo.abs() * 0.1 };
        prop_assert!(triangle_may_meet_box(t, &b));
    }

    #[test]
    fn triangle_test_is_symmetric_and_ignores_corner_order(
        t in (point(2.0), point(2.0), point(2.0)),
        u in (point(2.0), point(2.0), point(2.0)),
        flat in any::<bool>(),
    ) {
        let t = [t.0, t.1, t.2];
        // Half the cases are coplanar, where the 2D code runs.
        let u = if flat { [u.0, u.1, u.2].map(|p| Vec3::new(p.x, p.y, 0.0)) } else { [u.0, u.1, u.2] };
        let t = if flat { t.map(|p| Vec3::new(p.x, p.y, 0.0)) } else { t };
        prop_assume!(!is_degenerate(t[0], t[1], t[2]) && !is_degenerate(u[0], u[1], u[2]));
        let meet = triangles_meet(t, u);
        prop_assert_eq!(meet, triangles_meet(u, t));
        prop_assert_eq!(meet, triangles_meet([t[1], t[2], t[0]], [u[2], u[1], u[0]]));
        // Far apart never meet; a shared corner always does.
        let far = u.map(|p| p + Vec3::splat(100.0));
        prop_assert!(!triangles_meet(t, far));
        prop_assert!(triangles_meet(t, [t[0], u[1], u[2]]) || is_degenerate(t[0], u[1], u[2]));
    }
}
