//! `region: auto`: the surface the user meant, found from the first demonstrated unit.
//!
//! The paper's segmentation, adapted to whole faces:
//!
//! 1. **Features** ([`super::features`]): signed dihedral angles and normal curvatures across
//!    edges, angle deficits at vertices, geodesic distances from the demonstration.
//! 2. **Creases**: an edge is a crease when its dihedral angle is large, or when the surface's
//!    curvature across it leaves the range seen around the demonstration (a fillet beside a
//!    flat back, a rim beside a cylinder wall). This is the extrinsic term: the angle deficit
//!    cannot see a straight fold.
//! 3. **Distortion** (Sheffer & Hart): at vertices sampled within `3R` of the demonstration
//!    (one per cell of `R / 2`),
//!    `D(i) = max over r ≤ R of |Σ K(j) over the disc of radius r| / 2π`, counting only vertices
//!    off the creases. A sample with `D ≥` [`DISTORTION_LIMIT`] at least `R` away from the
//!    demonstration is a cut candidate: a chart that reached past it would stretch.
//! 4. **Terminals**: the face holding the demonstration is fixed at 0; the far face of every
//!    crease (the one farther from the demonstration) and the faces around every distortion
//!    candidate are fixed at 1. They fall into groups (connected pieces, the largest
//!    [`MAX_FIELDS`] − 1 kept apart and the rest merged).
//! 5. **Harmonic fields** (Zheng & Tai 2010): one field per group, each 1 on its group and 0 on
//!    the others and on the demonstration, on the faces' dual graph. An edge's conductance is
//!    the cotangent-like ratio of its length to the distance between its faces' centroids,
//!    divided down where the edge is a crease, and more where it is concave. All fields share
//!    the same fixed set, so one Cholesky factorisation serves them all.
//! 6. **Cuts**: each field is cut along its best isoline: of the levels 0.02…0.98, the one
//!    whose cut edges are most crease-like on average (length-weighted), the highest level
//!    among near ties. A field with no crease-like cut (under 0.5) is cut at 0.5.
//! 7. **Region**: the faces below every field's level, connected to the demonstration, with
//!    pinches filled. When no field found a crease, or the region is the whole mesh, it falls
//!    back to a geodesic disc whose radius is where the disc's own distortion reaches the
//!    limit (at least `R`).
//!
//! # References
//! - A. Sheffer, J. C. Hart, "Seamster: inconspicuous low-distortion texture seam layout",
//!   IEEE Visualization 2002.
//! - Y. Zheng, C.-L. Tai, "Mesh decomposition with cross-boundary brushes", Computer Graphics
//!   Forum 29(2), 2010.
//!
//! # Complexity
//!
//! One geodesic distance pass and one sparse factorisation over the faces, a bounded Dijkstra
//! per distortion sample, one back-substitution per two fields.

use super::features::{Features, face_distances, vertex_distances};
use super::{Entry, RegionError, fill_pinches};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use crate::param::linear::{System, Term};
use serde::Serialize;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::f64::consts::TAU;

/// The distortion at which a disc stops being chartable without visible stretch.
pub const DISTORTION_LIMIT: f64 = 0.15;

/// How crease-like a cut must be (its length-weighted mean crease strength) for the region
/// to be bounded by it rather than fall back to a disc.
pub const SUPPORTED: f64 = 0.75;

/// The most harmonic fields solved.
pub const MAX_FIELDS: usize = 6;

/// A dihedral angle that is a crease on a smooth surface, in radians (15°); on a coarse one
/// the limit is 1.5 times the angle most edges around the demonstration turn by.
const CREASE_ANGLE: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Edges bent more than this (60°) are left out of the reference around the demonstration.
const REFERENCE_ANGLE: f64 = 60.0 * std::f64::consts::PI / 180.0;

/// The `q`-quantile of `values` (0 when empty); sorts them.
fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[((values.len() - 1) as f64 * q).round() as usize]
}

/// How the automatic region was found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AutoReport {
    /// The segmentation radius used.
    pub radius: f64,
    /// `harmonic field` or `geodesic disc`.
    pub method: &'static str,
    /// The number of crease edges found.
    pub creases: usize,
    /// The number of distortion candidates that became terminals.
    pub distortion_candidates: usize,
    /// The number of harmonic fields solved (one per terminal group).
    pub fields: usize,
    /// The number of terminal faces fixed at 1.
    pub terminals: usize,
    /// The isoline level cut along.
    pub level: f64,
    /// The length-weighted mean crease strength of the cut's edges, 0…1.
    pub crease_support: f64,
    /// For a geodesic disc: its radius along the surface.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disc_radius: Option<f64>,
}

/// A cut along an isoline.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FieldCut {
    /// The isoline level cut along.
    level: f64,
    /// The length-weighted mean crease strength of the cut's edges, 0…1.
    crease_support: f64,
}

/// A region found by [`auto`].
pub struct AutoRegion {
    /// Sorted face indices.
    pub faces: Vec<u32>,
    /// How.
    pub report: AutoReport,
}

/// The region around `point` on face `seed`, with segmentation radius `radius` (> 0).
///
/// # Errors
/// [`RegionError::Solver`] when the field cannot be factored (a degenerate mesh).
pub fn auto(
    mesh: &Mesh,
    adjacency: &Adjacency,
    seed: u32,
    point: Vec3,
    radius: f64,
) -> Result<AutoRegion, RegionError> {
    let features = Features::new(mesh, adjacency);
    let (face_dist, entry) = face_distances(mesh, adjacency, seed, point, f64::INFINITY, |_| false);
    let vertex_dist = vertex_distances(mesh, &face_dist, &entry);
    let strength = crease_strengths(adjacency, &features, &vertex_dist, radius);
    let creases = strength.iter().filter(|&&s| s >= 1.0).count();
    // Which side of a crease is far: the one farther when no crease may be crossed.
    let (blocked_dist, _) = face_distances(mesh, adjacency, seed, point, f64::INFINITY, |e| {
        strength[e as usize] >= 1.0
    });

    // Terminals: the far face of every crease, and the faces around distortion candidates.
    let faces = mesh.triangles.len();
    let mut terminal = vec![false; faces];
    for (e, &s) in strength.iter().enumerate() {
        if s < 1.0 {
            continue;
        }
        if let [s, t] = adjacency.edge_sides(e as u32) {
            let (f, g) = (s.face() as usize, t.face() as usize);
            let far = if blocked_dist[f] >= blocked_dist[g] {
                f
            } else {
                g
            };
            terminal[far] = true;
        }
    }
    let candidates =
        distortion_candidates(mesh, adjacency, &features, &strength, &vertex_dist, radius);
    for &v in &candidates {
        for &f in adjacency.vertex_faces(v) {
            terminal[f as usize] = true;
        }
    }
    terminal[seed as usize] = false;
    let groups = terminal_groups(adjacency, &terminal);

    let mut member: Vec<bool> = vec![true; faces];
    let mut cut = FieldCut {
        level: 1.0,
        crease_support: 0.0,
    };
    if !groups.is_empty() {
        let fields = solve_fields(mesh, adjacency, &features, &strength, seed, &groups)?;
        // The chance of reaching some terminal before the demonstration, cut along its best
        // isoline.
        let total: Vec<f64> = (0..faces)
            .map(|f| fields.iter().map(|field| field[f]).sum())
            .collect();
        cut = best_cut(adjacency, &features, &strength, &total);
        for f in 0..faces {
            if total[f] >= cut.level {
                member[f] = false;
            }
        }
        // Each field cut along its own best isoline too, where that isoline follows creases.
        for field in &fields {
            let own = best_cut(adjacency, &features, &strength, field);
            if own.crease_support >= 0.5 {
                for f in 0..faces {
                    if field[f] >= own.level {
                        member[f] = false;
                    }
                }
            }
        }
    }
    for (f, m) in member.iter_mut().enumerate() {
        *m &= !terminal[f];
    }
    let region = connected(adjacency, seed, &member);
    let supported = cut.crease_support >= SUPPORTED;
    // A sliver is no region: at least the area of a disc of half the radius.
    let area: f64 = region
        .iter()
        .map(|&f| mesh.face_cross(f as usize).length() / 2.0)
        .sum();
    let sliver = area < std::f64::consts::PI * (radius / 2.0).powi(2)
        && region.len() < connected(adjacency, seed, &vec![true; faces]).len();
    if supported && !sliver && region.len() < faces {
        let region = fill_pinches(mesh, adjacency, &region);
        return Ok(AutoRegion {
            faces: region,
            report: AutoReport {
                radius,
                method: "harmonic field",
                creases,
                distortion_candidates: candidates.len(),
                fields: groups.len(),
                terminals: groups.iter().map(Vec::len).sum(),
                level: cut.level,
                crease_support: cut.crease_support,
                disc_radius: None,
            },
        });
    }

    // No crease bounds the demonstration: a geodesic disc, as large as its distortion allows.
    let r = disc_radius(mesh, &features, &vertex_dist, radius);
    let within: Vec<bool> = face_dist.iter().map(|&d| d <= r).collect();
    let disc = connected(adjacency, seed, &within);
    Ok(AutoRegion {
        faces: fill_pinches(mesh, adjacency, &disc),
        report: AutoReport {
            radius,
            method: "geodesic disc",
            creases,
            distortion_candidates: candidates.len(),
            fields: groups.len(),
            terminals: groups.iter().map(Vec::len).sum(),
            level: cut.level,
            crease_support: cut.crease_support,
            disc_radius: Some(r),
        },
    })
}

/// Per edge, how much of a crease it is: 1 or more is a crease.
///
/// The reference is the surface around the demonstration: the edges of the faces within
/// `radius / 6` of it (at least the seed face's), leaving out those over the crease angle.
/// An edge is measured against the largest dihedral angle and the range of curvatures seen
/// there, so a coarse cylinder's facets are not creases on a cylinder, but a fillet's are on
/// a flat face.
fn crease_strengths(
    adjacency: &Adjacency,
    features: &Features,
    vertex_dist: &[f64],
    radius: f64,
) -> Vec<f64> {
    // Curvature across an edge, over a width of at least a tenth of the radius: a sliver's
    // tiny width would turn a small angle into a sharp bend.
    let curvature = |e: usize| features.dihedral[e] / features.width[e].max(radius / 10.0);
    let near: Vec<u32> = (0..adjacency.edge_count() as u32)
        .filter(|&e| {
            let [a, b] = adjacency.edge(e);
            vertex_dist[a as usize] + vertex_dist[b as usize] <= radius
                && features.dihedral[e as usize].abs() < REFERENCE_ANGLE
        })
        .collect();
    let mut angles: Vec<f64> = near
        .iter()
        .map(|&e| features.dihedral[e as usize].abs())
        .collect();
    let mut bends: Vec<f64> = near.iter().map(|&e| curvature(e as usize)).collect();
    let theta_max = percentile(&mut angles, 0.85);
    let (lo, hi) = (percentile(&mut bends, 0.05), percentile(&mut bends, 0.95));
    let angle_limit = CREASE_ANGLE.max(1.5 * theta_max);
    let margin = ((hi - lo) / 2.0).max(1.0 / radius);
    (0..adjacency.edge_count())
        .map(|e| {
            let d = features.dihedral[e];
            if d == 0.0 {
                return 0.0;
            }
            let k = curvature(e);
            let excess = (k - hi).max(lo - k).max(0.0);
            // Below two degrees the curvature estimate is noise.
            let bend = if d.abs() >= 2f64.to_radians() {
                excess / margin
            } else {
                0.0
            };
            (d.abs() / angle_limit).max(bend)
        })
        .collect()
}

/// Vertices sampled within `3 radius` of the demonstration, at least `radius` away, whose
/// Sheffer–Hart distortion reaches [`DISTORTION_LIMIT`].
fn distortion_candidates(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    strength: &[f64],
    vertex_dist: &[f64],
    radius: f64,
) -> Vec<u32> {
    let neighbours = VertexGraph::new(mesh, adjacency);
    let on_crease = crease_vertices(mesh, adjacency, strength);
    let cell = radius / 2.0;
    let mut taken: HashSet<[i64; 3]> = HashSet::new();
    let mut out = Vec::new();
    let mut scratch = Scratch::new(mesh.positions.len());
    for (v, &d) in vertex_dist.iter().enumerate() {
        if !(radius..=3.0 * radius).contains(&d) || on_crease[v] {
            continue;
        }
        let p = mesh.positions[v] / cell;
        let key = [p.x.floor() as i64, p.y.floor() as i64, p.z.floor() as i64];
        if !taken.insert(key) {
            continue;
        }
        let mut sum = 0.0f64;
        let mut worst = 0.0f64;
        neighbours.grow(mesh, v as u32, radius, &mut scratch, |u, _| {
            if !on_crease[u as usize] {
                sum += features.deficit[u as usize];
                worst = worst.max(sum.abs());
            }
        });
        if worst / TAU >= DISTORTION_LIMIT {
            out.push(v as u32);
        }
    }
    out
}

/// Whether each vertex lies on a crease edge.
fn crease_vertices(mesh: &Mesh, adjacency: &Adjacency, strength: &[f64]) -> Vec<bool> {
    let mut on = vec![false; mesh.positions.len()];
    for (e, &s) in strength.iter().enumerate() {
        if s >= 1.0 {
            for v in adjacency.edge(e as u32) {
                on[v as usize] = true;
            }
        }
    }
    on
}

/// The radius of the fallback disc: the distance at which the disc around the demonstration
/// gathers a total angle deficit of [`DISTORTION_LIMIT`] · 2π, at least `radius`, and at most
/// half the farthest distance (so that it is never the whole mesh).
fn disc_radius(mesh: &Mesh, features: &Features, vertex_dist: &[f64], radius: f64) -> f64 {
    let mut order: Vec<u32> = (0..mesh.positions.len() as u32)
        .filter(|&v| vertex_dist[v as usize].is_finite())
        .collect();
    order.sort_by(|&a, &b| vertex_dist[a as usize].total_cmp(&vertex_dist[b as usize]));
    let farthest = order.last().map_or(0.0, |&v| vertex_dist[v as usize]);
    let mut sum = 0.0;
    let mut limit = farthest / 2.0;
    for &v in &order {
        sum += features.deficit[v as usize];
        if sum.abs() / TAU >= DISTORTION_LIMIT {
            limit = vertex_dist[v as usize];
            break;
        }
    }
    limit.max(radius).min(farthest / 2.0)
}

/// The terminal faces in edge-connected groups: the largest [`MAX_FIELDS`] − 1 apart, the
/// rest merged into one.
fn terminal_groups(adjacency: &Adjacency, terminal: &[bool]) -> Vec<Vec<u32>> {
    let mut seen = vec![false; terminal.len()];
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for start in 0..terminal.len() {
        if !terminal[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut group = vec![start as u32];
        let mut k = 0;
        while k < group.len() {
            for g in adjacency.neighbours(group[k]) {
                if let Some(g) = (g != crate::mesh::adjacency::NO_FACE).then_some(g)
                    && terminal[g as usize]
                    && !seen[g as usize]
                {
                    seen[g as usize] = true;
                    group.push(g);
                }
            }
            k += 1;
        }
        groups.push(group);
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.len()));
    if groups.len() > MAX_FIELDS {
        let rest: Vec<u32> = groups.drain(MAX_FIELDS - 1..).flatten().collect();
        groups.push(rest);
    }
    groups
}

/// The harmonic fields over the faces' dual graph: field `k` is 1 on group `k`, 0 on the other
/// groups and on `seed`, harmonic elsewhere. Faces the fixed set does not reach get 1.
///
/// On a large mesh the dual graph is first coarsened into clusters of about
/// `faces / CLUSTER_TARGET` faces grown across non-crease edges (so creases stay exact), each
/// of one kind (free, the seed, or one group); conductances between clusters add up.
fn solve_fields(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    strength: &[f64],
    seed: u32,
    groups: &[Vec<u32>],
) -> Result<Vec<Vec<f64>>, RegionError> {
    let faces = mesh.triangles.len();
    // Kinds: 0 free, 1 the seed, 2 + k group k, u32::MAX outside the seed's piece.
    const OUTSIDE: u32 = u32::MAX;
    let mut kind = vec![OUTSIDE; faces];
    for f in connected(adjacency, seed, &vec![true; faces]) {
        kind[f as usize] = 0;
    }
    kind[seed as usize] = 1;
    for (k, group) in groups.iter().enumerate() {
        for &f in group {
            kind[f as usize] = 2 + k as u32;
        }
    }
    let (cluster, clusters) = clusters(adjacency, strength, &kind, faces.div_ceil(CLUSTER_TARGET));
    let mut cluster_kind = vec![0u32; clusters];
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
        if cf == cg || kind[f] == OUTSIDE {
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
    let fixed: Vec<bool> = cluster_kind.iter().map(|&k| k != 0).collect();
    let system =
        System::new(clusters, &fixed, &terms, "region field").map_err(|e| RegionError::Solver {
            reason: e.to_string(),
        })?;
    let targets = vec![[0.0; 2]; terms.len()];
    let mut out = Vec::with_capacity(groups.len());
    for first in (0..groups.len()).step_by(2) {
        let value = |k: u32, col: usize| match k {
            OUTSIDE => 1.0,
            k if k >= 2 && (k - 2) as usize == first + col => 1.0,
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

/// Faces per cluster target: meshes up to this many faces are solved face by face.
const CLUSTER_TARGET: usize = 10_000;

/// Clusters of at most `size` faces of one kind, grown breadth first across manifold edges
/// that are not creases; returns each face's cluster and the number of clusters.
fn clusters(
    adjacency: &Adjacency,
    strength: &[f64],
    kind: &[u32],
    size: usize,
) -> (Vec<u32>, usize) {
    let faces = kind.len();
    let mut cluster = vec![u32::MAX; faces];
    let mut count = 0u32;
    let mut queue = std::collections::VecDeque::new();
    for start in 0..faces {
        if cluster[start] != u32::MAX {
            continue;
        }
        cluster[start] = count;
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
                    || cluster[g as usize] != u32::MAX
                    || kind[g as usize] != kind[start]
                    || strength[edges[k] as usize] >= 1.0
                {
                    continue;
                }
                cluster[g as usize] = count;
                taken += 1;
                queue.push_back(g);
            }
        }
        count += 1;
    }
    (cluster, count as usize)
}

/// The best isoline of `field`: the level whose cut edges are most crease-like.
fn best_cut(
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

/// The faces with `member` reached from `seed` across manifold edges, sorted; the seed alone
/// when it is not a member.
fn connected(adjacency: &Adjacency, seed: u32, member: &[bool]) -> Vec<u32> {
    if !member[seed as usize] {
        return vec![seed];
    }
    let mut taken = vec![false; member.len()];
    taken[seed as usize] = true;
    let mut stack = vec![seed];
    while let Some(f) = stack.pop() {
        for k in 0..3 {
            if let Some(g) = adjacency.neighbour(f, k)
                && member[g as usize]
                && !taken[g as usize]
            {
                taken[g as usize] = true;
                stack.push(g);
            }
        }
    }
    (0..member.len() as u32)
        .filter(|&f| taken[f as usize])
        .collect()
}

/// Vertex neighbours in compressed rows, for bounded Dijkstra.
struct VertexGraph {
    start: Vec<u32>,
    next: Vec<u32>,
}

/// Reusable Dijkstra state.
struct Scratch {
    dist: Vec<f64>,
    touched: Vec<u32>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch {
            dist: vec![f64::INFINITY; n],
            touched: Vec::new(),
        }
    }
}

impl VertexGraph {
    fn new(mesh: &Mesh, adjacency: &Adjacency) -> VertexGraph {
        let n = mesh.positions.len();
        let mut count = vec![0u32; n + 1];
        for &[a, b] in adjacency.edges() {
            count[a as usize + 1] += 1;
            count[b as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut next = vec![0u32; count[n] as usize];
        for &[a, b] in adjacency.edges() {
            next[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            next[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        VertexGraph { start: count, next }
    }

    /// Visits every vertex within `limit` of `from` along edges, nearest first, with its
    /// distance.
    fn grow(
        &self,
        mesh: &Mesh,
        from: u32,
        limit: f64,
        scratch: &mut Scratch,
        mut visit: impl FnMut(u32, f64),
    ) {
        for &v in &scratch.touched {
            scratch.dist[v as usize] = f64::INFINITY;
        }
        scratch.touched.clear();
        let mut heap = BinaryHeap::new();
        scratch.dist[from as usize] = 0.0;
        scratch.touched.push(from);
        heap.push(Entry(0.0, from));
        while let Some(Entry(d, v)) = heap.pop() {
            if d > scratch.dist[v as usize] {
                continue;
            }
            visit(v, d);
            let p = mesh.positions[v as usize];
            for &u in
                &self.next[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
            {
                let nd = d + (mesh.positions[u as usize] - p).length();
                if nd <= limit && nd < scratch.dist[u as usize] {
                    if scratch.dist[u as usize].is_infinite() {
                        scratch.touched.push(u);
                    }
                    scratch.dist[u as usize] = nd;
                    heap.push(Entry(nd, u));
                }
            }
        }
    }
}

/// The default segmentation radius: three times the demonstrated spacing (the distance from
/// the first unit to the nearest other one), or six unit sizes with one unit. It does not
/// change when only the unit is resized and there are two units or more.
pub fn default_radius(points: &[Vec3], unit_size: f64) -> f64 {
    let spacing = points[1..]
        .iter()
        .map(|p| (*p - points[0]).length())
        .filter(|&d| d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if spacing.is_finite() {
        3.0 * spacing
    } else {
        6.0 * unit_size
    }
}

impl AutoReport {
    /// One line for the region report's `method`.
    pub fn describe(&self) -> String {
        match self.disc_radius {
            Some(r) => format!(
                "auto: geodesic disc of radius {r:.3} (no crease bounds the demonstration; segmentation radius {:.3})",
                self.radius
            ),
            None => format!(
                "auto: harmonic field, {} field{} cut along {} crease edge{} (segmentation radius {:.3})",
                self.fields,
                if self.fields == 1 { "" } else { "s" },
                self.creases,
                if self.creases == 1 { "" } else { "s" },
                self.radius
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{cylinder, grid_box};
    use crate::mesh::weld::{WeldOptions, weld};

    fn welded(mesh: &Mesh) -> (Mesh, Adjacency) {
        let m = weld(mesh, &WeldOptions::DEFAULT).mesh;
        let a = Adjacency::new(&m);
        (m, a)
    }

    fn centre(m: &Mesh, f: u32) -> Vec3 {
        m.corners(f as usize).iter().sum::<Vec3>() / 3.0
    }

    #[test]
    fn the_default_radius_follows_the_spacing_not_the_unit() {
        let points = [
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        assert_eq!(default_radius(&points, 1.0), 9.0);
        assert_eq!(default_radius(&points, 5.0), 9.0);
        assert_eq!(default_radius(&points[..1], 2.0), 12.0);
    }

    #[test]
    fn a_box_face_is_its_own_region() {
        let (m, a) = welded(&grid_box(6, Vec3::new(20.0, 20.0, 20.0)));
        let top = (0..m.triangles.len() as u32)
            .find(|&f| m.face_cross(f as usize).normalize().z > 0.99)
            .unwrap();
        let found = auto(&m, &a, top, centre(&m, top), 10.0).unwrap();
        assert!(
            found
                .faces
                .iter()
                .all(|&f| m.face_cross(f as usize).normalize().z > 0.99)
        );
        assert_eq!(found.faces.len(), 6 * 6 * 2);
        assert_eq!(found.report.method, "harmonic field");
        assert!(found.report.crease_support >= SUPPORTED);
    }

    #[test]
    fn clusters_keep_to_one_kind_and_never_cross_a_crease() {
        let (m, a) = welded(&cylinder(10.0, 20.0, 64, 16));
        let f = Features::new(&m, &a);
        let strength: Vec<f64> = f.dihedral.iter().map(|d| d.abs() / 0.5).collect();
        let kind: Vec<u32> = (0..m.triangles.len() as u32)
            .map(|t| u32::from(centre(&m, t).x > 0.0))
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

    #[test]
    fn the_region_holds_the_seed_in_one_piece() {
        let (m, a) = welded(&cylinder(8.0, 30.0, 48, 12));
        for seed in (0..m.triangles.len() as u32).step_by(97) {
            let found = auto(&m, &a, seed, centre(&m, seed), 6.0).unwrap();
            assert!(found.faces.binary_search(&seed).is_ok());
            let mut member = vec![false; m.triangles.len()];
            for &f in &found.faces {
                member[f as usize] = true;
            }
            assert_eq!(connected(&a, seed, &member).len(), found.faces.len());
            assert!(found.faces.len() < m.triangles.len());
        }
    }
}
