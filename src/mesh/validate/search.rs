//! The self-intersection search: which pairs of faces are tested, and what decides each.
//!
//! Most pairs of faces near each other share a vertex or a side, and a fine mesh has many of
//! them around every vertex (a cylinder's cap has one vertex with a thousand faces). Such
//! pairs can meet beyond what they share only in few ways, which this module uses to keep the
//! search near-linear whatever the triangles' shape.
//!
//! # Notation
//!
//! `T1 = (a, b, c)` and `T2` are two faces; the *far side* of `T1` from its corner `a` is `bc`.
//! `X` is the box where a piece of `T1` and a piece of `T2` overlap ([`SplitBvh::search`]).
//!
//! # Method
//!
//! 1. **Pairs sharing a side** (two vertex indices) meet beyond it only when one is folded flat
//!    onto the other ([`super::intersect::meet_beyond_side`]: one exact orientation and one 2D sign).
//!    They are read from the adjacency, each edge's faces pairwise: `O(E)` tests, one per
//!    manifold edge, and the spatial search skips them.
//! 2. **Pairs sharing one vertex** `a`, `T2 = (a, d, e)`: they meet beyond `a` iff the far side
//!    `bc` meets `T2` or `de` meets `T1` (when they are not coplanar the set where they meet is a
//!    segment from `a` along the line where their planes cross, which ends on `bc` or on `de`;
//!    when they are, a ray from `a` through both wedges leaves the nearer triangle through its
//!    far side, inside the other). So a witness point lies on a far side and in both triangles,
//!    and the pair of pieces whose boxes hold it has a far side meeting `X`: the search keeps a
//!    pair of pieces only when a far side may meet `X` ([`segment_may_meet_box`]) and both
//!    triangles may meet `X` ([`triangle_may_meet_box`]). Around a vertex of high valence,
//!    where every piece box holds `a`, the far sides are away from `a` and almost every pair
//!    is dropped here, before any exact test.
//! 3. **Pairs sharing nothing** meet at a point in some `X` that both triangles meet: kept when
//!    both may meet `X`. Pairs of faces in one certified patch ([`super::patches`]) meet in
//!    neither way and are skipped before any box test, whole subtrees at a time.
//! 4. Kept pairs are deduplicated in batches and decided once each ([`faces_cross`]): first
//!    by a floating-point certificate that the two triangles are apart (for a shared vertex:
//!    that each far side is apart from the other triangle), whose error bound makes it exact
//!    ([`super::apart`]); what it cannot certify, by the exact test of [`faces_intersect`]
//!    (every decision an exact orientation sign). On a flat or gently curved surface the
//!    certificate settles nearly every pair, where an exact orientation of nearly coplanar
//!    points would cost a microsecond each. Pairs sharing three vertices (duplicate faces)
//!    never intersect: they are reported as duplicates.
//!
//! # Complexity
//!
//! Step 1 is `O(E)`; steps 2–4 are the cost of [`SplitBvh::search`]: linear in the pieces and
//! in the pairs of overlapping pieces, plus an exact test per pair that both triangle–box tests
//! pass (a few per face on a clean mesh).
//!
//! # Preconditions
//!
//! The faces with `skip` set (degenerate ones, for which no case above is defined) are left
//! out; the tree was built over the others of the same mesh.

use super::apart::{segment_apart, triangles_apart};
use super::intersect::faces_intersect;
use super::patches::{PatchOptions, patches};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::split::{
    PairCounts, SplitBvh, SplitOptions, segment_may_meet_box, triangle_may_meet_box,
};
use crate::mesh::{Aabb, Mesh, Vec3};
use rayon::prelude::*;

/// What the search looked at, for benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SearchCounts {
    /// Pieces in the tree.
    pub pieces: usize,
    /// Certified patches of two or more faces ([`super::patches`]), whose pairs are skipped.
    pub patches: usize,
    /// Faces in those patches.
    pub patch_faces: usize,
    /// Grown patches that failed the certificate.
    pub failed_patches: usize,
    /// Pairs of faces on a shared side, decided from the adjacency.
    pub side_pairs: u64,
    /// The spatial search over the pieces.
    pub spatial: PairCounts,
}

/// How many vertex indices faces `s` and `t` share, and for one shared vertex its corner in
/// each.
fn shared(s: [u32; 3], t: [u32; 3]) -> (usize, usize, usize) {
    let mut n = 0;
    let mut at = (0, 0);
    for (i, v) in s.iter().enumerate() {
        if let Some(j) = t.iter().position(|w| w == v) {
            n += 1;
            at = (i, j);
        }
    }
    (n, at.0, at.1)
}

/// Whether faces `f` and `g` of `mesh` may meet, beyond what they share, at a point of the box
/// `x` where two of their pieces overlap: steps 1–3 of the [module documentation](self).
pub fn may_meet_in(mesh: &Mesh, f: u32, g: u32, x: &Aabb) -> bool {
    let (s, t) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
    let (cs, ct) = (mesh.corners(f as usize), mesh.corners(g as usize));
    let both = || triangle_may_meet_box(cs, x) && triangle_may_meet_box(ct, x);
    match shared(s, t) {
        (0, _, _) => both(),
        (1, i, j) => {
            let far = |c: [_; 3], k: usize| segment_may_meet_box(c[(k + 1) % 3], c[(k + 2) % 3], x);
            (far(cs, i) || far(ct, j)) && both()
        }
        _ => false,
    }
}

/// Whether faces `f` and `g` of `mesh` (both non-degenerate) intersect beyond what they
/// share: [`faces_intersect`], after the certificates of [`super::apart`] (step 4 of the
/// [module documentation](self)).
pub fn faces_cross(mesh: &Mesh, f: u32, g: u32) -> bool {
    let (s, t) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
    let (cs, ct) = (mesh.corners(f as usize), mesh.corners(g as usize));
    let apart = match shared(s, t) {
        (0, _, _) => triangles_apart(cs, ct),
        (1, i, j) => {
            let far = |c: [Vec3; 3], k: usize| (c[(k + 1) % 3], c[(k + 2) % 3]);
            let ((a, b), (d, e)) = (far(cs, i), far(ct, j));
            segment_apart(a, b, ct) && segment_apart(d, e, cs)
        }
        _ => false,
    };
    !apart && faces_intersect(mesh, f, g)
}

/// The pairs `[f, g]` (`f < g`) of faces that share a side and meet beyond it, among the faces
/// without `skip`, restricted to pairs with a `marked` face when given; and how many pairs it
/// tested.
pub fn side_pairs(
    mesh: &Mesh,
    adj: &Adjacency,
    skip: &[bool],
    marked: Option<&[bool]>,
) -> (Vec<[u32; 2]>, u64) {
    let wanted = |f: u32| !skip[f as usize];
    let marks = |f: u32, g: u32| marked.is_none_or(|m| m[f as usize] || m[g as usize]);
    (0..adj.edge_count() as u32)
        .into_par_iter()
        .filter(|&e| adj.edge_valence(e) > 1)
        .fold(
            || (Vec::new(), 0u64),
            |(mut found, mut tested), e| {
                let sides = adj.edge_sides(e);
                for (k, a) in sides.iter().enumerate() {
                    for b in &sides[k + 1..] {
                        let (f, g) = (a.face().min(b.face()), a.face().max(b.face()));
                        let (s, t) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
                        // Three shared vertices: a duplicate face, which never intersects.
                        if f == g || !wanted(f) || !wanted(g) || !marks(f, g) || shared(s, t).0 != 2
                        {
                            continue;
                        }
                        tested += 1;
                        if faces_intersect(mesh, f, g) {
                            found.push([f, g]);
                        }
                    }
                }
                (found, tested)
            },
        )
        .reduce(
            || (Vec::new(), 0),
            |(mut x, n), (mut y, m)| {
                x.append(&mut y);
                (x, n + m)
            },
        )
}

/// The pairs of faces sharing at most one vertex that intersect beyond it, among the faces the
/// tree holds (and with a marked face when it has marks): steps 2–4 of the
/// [module documentation](self).
pub fn spatial_pairs(mesh: &Mesh, tree: &SplitBvh) -> (Vec<[u32; 2]>, PairCounts) {
    let found = tree.search(
        |f, g, x| may_meet_in(mesh, f, g, x),
        |f, g| faces_cross(mesh, f, g),
    );
    (found.pairs, found.counts)
}

/// Every pair `[f, g]` (`f < g`) of faces without `skip` that intersect beyond what they share,
/// sorted, restricted to pairs with a `marked` face when given, with what the search cost.
/// Builds what it needs; [`super::validate`] does the same with its own adjacency.
pub fn self_intersections(
    mesh: &Mesh,
    skip: &[bool],
    marked: Option<&[bool]>,
) -> (Vec<[u32; 2]>, SearchCounts) {
    let adj = Adjacency::new(mesh);
    let (mut pairs, side_pairs) = side_pairs(mesh, &adj, skip, marked);
    let found = patches(mesh, &adj, skip, &PatchOptions::DEFAULT);
    drop(adj);
    let tree = SplitBvh::new(mesh, skip, marked, &SplitOptions::DEFAULT).with_groups(found.patch);
    let (more, spatial) = spatial_pairs(mesh, &tree);
    pairs.extend(more);
    pairs.sort_unstable();
    let counts = SearchCounts {
        pieces: tree.pieces(),
        patches: found.count,
        patch_faces: found.faces,
        failed_patches: found.failed,
        side_pairs,
        spatial,
    };
    (pairs, counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn shared_counts_vertices_and_finds_the_corner() {
        assert_eq!(shared([0, 1, 2], [3, 4, 5]).0, 0);
        assert_eq!(shared([0, 1, 2], [5, 2, 4]), (1, 2, 1));
        assert_eq!(shared([0, 1, 2], [2, 1, 4]).0, 2);
        assert_eq!(shared([0, 1, 2], [2, 0, 1]).0, 3);
    }

    #[test]
    fn a_fan_around_a_vertex_is_dropped_near_the_vertex_but_not_where_it_folds() {
        // Two faces sharing the vertex 0 at the origin, in different planes.
        let mesh = Mesh::new(
            vec![
                Vec3::ZERO,
                v(10.0, 0.0, 0.0),
                v(10.0, 0.1, 0.0),
                v(10.0, 0.0, 0.1),
                v(10.0, -0.1, 0.1),
                // A face through the first one's far side.
                v(5.0, 0.04, -1.0),
                v(5.0, 0.04, 1.0),
            ],
            vec![[0, 1, 2], [0, 3, 4], [0, 5, 6]],
        );
        let near = Aabb {
            min: Vec3::splat(-0.01),
            max: Vec3::splat(0.01),
        };
        // Near the shared vertex neither far side passes: nothing to test there.
        assert!(!may_meet_in(&mesh, 0, 1, &near));
        assert!(!may_meet_in(&mesh, 0, 2, &near));
        // Where face 2's far side crosses face 0, the box of that point keeps the pair.
        let at = Aabb {
            min: v(4.9, 0.0, -0.1),
            max: v(5.1, 0.1, 0.1),
        };
        assert!(may_meet_in(&mesh, 0, 2, &at));
        assert!(faces_intersect(&mesh, 0, 2));
        assert!(!faces_intersect(&mesh, 0, 1));
        // Faces on one side are never handed to the spatial search.
        let side = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, v(1.0, 1.0, 0.0)],
            vec![[0, 1, 2], [2, 1, 3]],
        );
        let all = Aabb {
            min: Vec3::splat(-2.0),
            max: Vec3::splat(2.0),
        };
        assert!(!may_meet_in(&side, 0, 1, &all));
    }

    #[test]
    fn side_pairs_are_decided_once_from_the_adjacency() {
        // Face 1 folded flat onto face 0 across their side 0–1; face 2 a proper neighbour across
        // side 1–2; face 3 a duplicate of face 0.
        let mesh = Mesh::new(
            vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
                v(0.3, 0.3, 0.0),
                v(1.0, 1.0, 0.5),
            ],
            vec![[0, 1, 2], [1, 0, 3], [2, 1, 4], [0, 1, 2]],
        );
        let skip = vec![false; 4];
        let adj = Adjacency::new(&mesh);
        let (found, tested) = side_pairs(&mesh, &adj, &skip, None);
        assert_eq!(found, vec![[0, 1], [1, 3]]);
        // 0–1, 1–3 (side 0–1), 0–2, 2–3 (side 1–2); 0–3 share three vertices.
        assert_eq!(tested, 4);
        let marked = [false, false, true, false];
        let (found, tested) = side_pairs(&mesh, &adj, &skip, Some(&marked));
        assert!(found.is_empty());
        assert_eq!(tested, 2);
    }
}
