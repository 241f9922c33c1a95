//! Sheffer–Hart distortion for `region: auto`: where a disc around a vertex gathers so much
//! Gaussian curvature (angle deficit) that no chart reaching past it could stay isometric.
//!
//! # Complexity
//!
//! A bounded Dijkstra over the vertex graph per sample, one sample per cell of `R / 2`.

use super::Entry;
use super::features::Features;
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use std::collections::{BinaryHeap, HashSet};
use std::f64::consts::TAU;

/// The distortion at which a disc stops being chartable without visible stretch.
pub const DISTORTION_LIMIT: f64 = 0.15;

/// Vertices sampled within `3 radius` of the demonstration, at least `radius` away, whose
/// Sheffer–Hart distortion reaches [`DISTORTION_LIMIT`].
pub fn distortion_candidates(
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
pub fn disc_radius(mesh: &Mesh, features: &Features, vertex_dist: &[f64], radius: f64) -> f64 {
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
