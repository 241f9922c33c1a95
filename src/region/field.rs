//! The harmonic fields of `region: auto` and their cuts ([`super::auto`] has the method).
//!
//! Each field is harmonic on the faces' dual graph, 1 on its terminal group and 0 on the
//! others and on the demonstration; all share one fixed set, so one Cholesky factorisation
//! serves them all. A field is cut along its most crease-like isoline.
//!
//! # Complexity
//!
//! One sparse factorisation over the faces (over clusters of them above [`CLUSTER_TARGET`]
//! faces), one back-substitution per two fields, a pass over the edges per cut.

use super::RegionError;
use super::features::Features;
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use crate::param::linear::{System, Term};
use std::collections::HashMap;

/// A cut along an isoline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldCut {
    /// The isoline level cut along.
    pub level: f64,
    /// The length-weighted mean crease strength of the cut's edges, 0…1.
    pub crease_support: f64,
}

/// The harmonic fields over the faces' dual graph: field `k` is 1 on group `k`, 0 on the other
/// groups and on `seed`, harmonic elsewhere, over `piece` (the faces connected to `seed`);
/// the other faces get 1.
///
/// On a large mesh the dual graph is first coarsened into clusters of about
/// `faces / CLUSTER_TARGET` faces grown across non-crease edges (so creases stay exact), each
/// of one kind (free, the seed, or one group); conductances between clusters add up.
pub fn solve_fields(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    strength: &[f64],
    seed: u32,
    piece: &[u32],
    groups: &[Vec<u32>],
) -> Result<Vec<Vec<f64>>, RegionError> {
    let faces = mesh.triangles.len();
    let mut kind = vec![FaceKind::Outside; faces];
    for &f in piece {
        kind[f as usize] = FaceKind::Free;
    }
    kind[seed as usize] = FaceKind::Seed;
    for (k, group) in groups.iter().enumerate() {
        for &f in group {
            kind[f as usize] = FaceKind::Group(k);
        }
    }
    let (cluster, clusters) = clusters(adjacency, strength, &kind, faces.div_ceil(CLUSTER_TARGET));
    let mut cluster_kind = vec![FaceKind::Free; clusters];
    for f in 0..faces {
        cluster_kind[cluster[f] as usize] = kind[f];
    }
    let mut weights: HashMap<(u32, u32), f64> = HashMap::new();
    for (e, &s) in strength.iter().enumerate() {
        let [a, b] = adjacency.edge_sides(e as u32) else {
            continue;
        };
        let (f, g) = (a.face() as usize, b.face() as usize);
        let (cf, cg) = (cluster[f], cluster[g]);
        if cf == cg || kind[f] == FaceKind::Outside {
            continue;
        }
        let length = features.length[e];
        let width = (features.centroids[f] - features.centroids[g]).length();
        let base = length / width.max(1e-9 * length);
        let drop = if s < 0.5 {
            1.0
        } else {
            let k = if features.dihedral[e] < 0.0 { 3e4 } else { 1e4 };
            1.0 / (1.0 + k * s * s)
        };
        *weights.entry((cf.min(cg), cf.max(cg))).or_default() += base * drop;
    }
    // Never quite zero, so that every cluster stays tied to a fixed one.
    let terms: Vec<Term> = weights
        .into_iter()
        .map(|((a, b), w)| Term::edge(a, b, 0, 0, w + 1e-12))
        .collect();
    let fixed: Vec<bool> = cluster_kind.iter().map(|&k| k != FaceKind::Free).collect();
    let system =
        System::new(clusters, &fixed, &terms, "region field").map_err(|e| RegionError::Solver {
            reason: e.to_string(),
        })?;
    let targets = vec![[0.0; 2]; terms.len()];
    let mut out = Vec::with_capacity(groups.len());
    for first in (0..groups.len()).step_by(2) {
        let value = |k: FaceKind, col: usize| match k {
            FaceKind::Outside => 1.0,
            FaceKind::Group(k) if k == first + col => 1.0,
            _ => 0.0,
        };
        let values: Vec<[f64; 2]> = cluster_kind
            .iter()
            .map(|&k| [value(k, 0), value(k, 1)])
            .collect();
        let z = system.solve(&terms, &targets, &values);
        for col in (0..2).take(groups.len() - first) {
            out.push(cluster.iter().map(|&c| z[c as usize][col]).collect());
        }
    }
    Ok(out)
}

/// What a face is to the field: fixed at 1 outside the seed's piece and in the group being
/// solved for, at 0 on the seed and the other groups, free elsewhere.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum FaceKind {
    /// Outside the seed's piece.
    Outside,
    /// In the piece, neither the seed nor a group's.
    Free,
    /// The seed face.
    Seed,
    /// A face of group `k`.
    Group(usize),
}

/// Faces per cluster target: meshes up to this many faces are solved face by face.
pub const CLUSTER_TARGET: usize = 10_000;

/// Clusters of at most `size` faces of one kind, grown breadth first across manifold edges
/// that are not creases; returns each face's cluster and the number of clusters.
fn clusters(
    adjacency: &Adjacency,
    strength: &[f64],
    kind: &[FaceKind],
    size: usize,
) -> (Vec<u32>, usize) {
    let faces = kind.len();
    let mut cluster: Vec<Option<u32>> = vec![None; faces];
    let mut count = 0u32;
    let mut queue = std::collections::VecDeque::new();
    for start in 0..faces {
        if cluster[start].is_some() {
            continue;
        }
        cluster[start] = Some(count);
        queue.clear();
        queue.push_back(start as u32);
        let mut taken = 1;
        while let Some(f) = queue.pop_front() {
            if taken >= size {
                break;
            }
            let edges = adjacency.face_edges(f);
            for (k, g) in adjacency.neighbours(f).into_iter().enumerate() {
                if taken >= size {
                    break;
                }
                if g == crate::mesh::adjacency::NO_FACE
                    || cluster[g as usize].is_some()
                    || kind[g as usize] != kind[start]
                    || strength[edges[k] as usize] >= 1.0
                {
                    continue;
                }
                cluster[g as usize] = Some(count);
                taken += 1;
                queue.push_back(g);
            }
        }
        count += 1;
    }
    (cluster.into_iter().flatten().collect(), count as usize)
}

/// The best isoline of `field`: the level whose cut edges are most crease-like.
pub fn best_cut(
    adjacency: &Adjacency,
    features: &Features,
    strength: &[f64],
    field: &[f64],
) -> FieldCut {
    const LEVELS: usize = 49;
    let level = |i: usize| (i + 1) as f64 / (LEVELS + 1) as f64;
    let mut length = [0.0f64; LEVELS];
    let mut crease = [0.0f64; LEVELS];
    for (e, &strength) in strength.iter().enumerate() {
        let [s, t] = adjacency.edge_sides(e as u32) else {
            continue;
        };
        let (a, b) = (field[s.face() as usize], field[t.face() as usize]);
        let (lo, hi) = (a.min(b), a.max(b));
        // Level i cuts the edge when lo < level(i) <= hi.
        let first = ((lo * (LEVELS + 1) as f64).floor() as usize).min(LEVELS);
        let last = ((hi * (LEVELS + 1) as f64).floor() as usize).min(LEVELS);
        for i in first..last {
            if lo < level(i) && level(i) <= hi {
                length[i] += features.length[e];
                crease[i] += features.length[e] * strength.min(1.0);
            }
        }
    }
    let support = |i: usize| {
        if length[i] > 0.0 {
            crease[i] / length[i]
        } else {
            0.0
        }
    };
    let best = (0..LEVELS).map(support).fold(0.0, f64::max);
    if best < 0.5 {
        return FieldCut {
            level: 0.5,
            crease_support: best,
        };
    }
    let i = (0..LEVELS)
        .rev()
        .find(|&i| support(i) >= best - 0.02)
        .unwrap_or(0);
    FieldCut {
        level: level(i),
        crease_support: support(i),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;
    use crate::mesh::primitives::{cylinder, grid_box};
    use crate::region::features::Features;
    use crate::region::tests::{centre, welded};

    #[test]
    fn clusters_keep_to_one_kind_and_never_cross_a_crease() {
        let (m, a) = welded(&cylinder(10.0, 20.0, 64, 16));
        let f = Features::new(&m, &a);
        let strength: Vec<f64> = f.dihedral.iter().map(|d| d.abs() / 0.5).collect();
        let kind: Vec<FaceKind> = (0..m.triangles.len() as u32)
            .map(|t| {
                if centre(&m, t).x > 0.0 {
                    FaceKind::Seed
                } else {
                    FaceKind::Free
                }
            })
            .collect();
        let (cluster, count) = clusters(&a, &strength, &kind, 7);
        let mut size = vec![0; count];
        for &c in &cluster {
            size[c as usize] += 1;
        }
        assert!(size.iter().all(|&s| (1..=7).contains(&s)));
        for e in 0..a.edge_count() as u32 {
            if let [s, t] = a.edge_sides(e) {
                let (p, q) = (s.face() as usize, t.face() as usize);
                if cluster[p] == cluster[q] {
                    assert!(strength[e as usize] < 1.0, "a cluster crosses crease {e}");
                    assert_eq!(kind[p], kind[q]);
                }
            }
        }
        // Size one leaves every face alone.
        assert_eq!(clusters(&a, &strength, &kind, 1).1, m.triangles.len());
    }

    #[test]
    fn the_best_cut_follows_the_crease() {
        // On a box's top the field rises gently along x, and it is 0.9 on the other faces:
        // the best level cuts along the top's creased border, not across the top.
        let (m, a) = welded(&grid_box(4, Vec3::new(10.0, 10.0, 10.0)));
        let f = Features::new(&m, &a);
        let top: Vec<u32> = (0..m.triangles.len() as u32)
            .filter(|&t| m.face_cross(t as usize).normalize().z > 0.99)
            .collect();
        let field: Vec<f64> = (0..m.triangles.len() as u32)
            .map(|t| {
                if top.contains(&t) {
                    0.1 + 0.01 * centre(&m, t).x
                } else {
                    0.9
                }
            })
            .collect();
        let strength: Vec<f64> = f.dihedral.iter().map(|d| d.abs()).collect();
        let cut = best_cut(&a, &f, &strength, &field);
        assert!(cut.crease_support >= 0.99, "{cut:?}");
        assert!(cut.level > 0.1 + 0.01 * 10.0 && cut.level <= 0.9, "{cut:?}");
    }
}
