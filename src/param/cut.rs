//! Where a region is cut open, and the unknowns of the chart that results.
//!
//! The cut graph is grown as a tree of shortest edge paths (Dijkstra on edge lengths), each
//! from a new source to the set of vertices already on the border:
//!
//! - a disk: from every cone point (an interior vertex with |2π − Σθ| above the threshold) to
//!   the boundary or an earlier cut, largest deficit first;
//! - an annulus: its seam is the shortest path from the first loop to the second; cone points
//!   are cut to either loop;
//! - closed: the first cone point seeds the border, and the others are cut to it; without cone
//!   points, the cut is the shortest path between two far vertices (the farthest vertex from
//!   vertex 0, and the farthest from that);
//! - three or more loops: every loop after the first is joined to the border by a path;
//! - handles (genus above 0, any number of loops): the edges that a spanning tree of the
//!   faces' dual graph does not cross, with dangling branches glued back, which joins every
//!   loop and opens every handle (the initial cut of Gu, Gortler and Hoppe, "Geometry
//!   images", SIGGRAPH 2002, §3.1).
//!
//! Cutting along a tree attached to the border keeps a disk a disk, so Tutte's theorem
//! applies to the result. Corners of one vertex are one unknown unless a cut separates them
//! (`region::corner_classes`). An annulus's seam does not split unknowns: corners on its far
//! side get sheet 1, meaning "this vertex's UV plus the period".

use super::region::{Region, boundary_loops, corner_classes};
use super::{ChartError, ChartOptions, TopologyKind};
use crate::mesh::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The unknowns of a chart: which unknown each corner's UV is, and on which sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// For each corner `3f + k`, its unknown.
    pub corner_unknown: Vec<u32>,
    /// For each unknown, its local vertex.
    pub unknown_vertex: Vec<u32>,
    /// For each corner, 1 when its UV is its unknown's plus the period, else 0.
    pub corner_sheet: Vec<u8>,
    /// Whether there is a period unknown.
    pub periodic: bool,
}

impl Layout {
    /// The number of vertex unknowns (the period not counted).
    pub fn unknowns(&self) -> usize {
        self.unknown_vertex.len()
    }
}

/// How the initial map is built.
#[derive(Clone, Debug, PartialEq)]
pub enum InitPlan {
    /// Tutte's embedding of a disk, with this boundary loop of unknowns on a circle.
    Disk {
        /// The loop, in the direction the faces traverse it.
        boundary: Vec<u32>,
    },
    /// The harmonic annulus map on `periodic`, which has a period unknown. When the plan's
    /// layout is not periodic (a tapered annulus), `split_from[u]` says which unknown of
    /// `periodic`, on which sheet, the layout's unknown `u` starts from.
    Annulus {
        /// The periodic layout.
        periodic: Layout,
        /// For a tapered annulus, the origin of each unknown of the plan's layout.
        split_from: Option<Vec<(u32, u8)>>,
    },
}

/// Everything the chart needs to know about its cuts.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The unknowns ARAP solves for.
    pub layout: Layout,
    /// The initial map.
    pub init: InitPlan,
    /// The local edges cut open (cones, closed and multiply connected cuts, and the seam).
    pub cut_edges: Vec<u32>,
    /// The local edges of an annulus's seam.
    pub seam_edges: Vec<u32>,
    /// The local vertices cut as cone points.
    pub cones: Vec<u32>,
    /// For an annulus, the taper: half the difference of the loops' total geodesic curvature.
    pub taper: Option<f64>,
}

/// For each local vertex, the sum of its corner angles in the region.
pub fn angle_sums(region: &Region) -> Vec<f64> {
    let mut sums = vec![0.0; region.vertex_count()];
    for (f, tri) in region.mesh.triangles.iter().enumerate() {
        let p = region.mesh.corners(f);
        for k in 0..3 {
            let (a, b) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            sums[tri[k] as usize] += a.cross(b).length().atan2(a.dot(b));
        }
    }
    sums
}

/// A Dijkstra queue entry: a distance and a vertex or face, nearest first.
#[derive(PartialEq)]
struct Item(f64, u32);

impl Eq for Item {}

impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The vertex graph of a region: neighbours with edge lengths, in compressed rows.
struct Graph {
    start: Vec<usize>,
    next: Vec<(u32, f64)>,
}

impl Graph {
    fn new(region: &Region) -> Graph {
        let n = region.vertex_count();
        let mut start = vec![0usize; n + 1];
        for &[a, b] in region.adjacency.edges() {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut next = vec![(0u32, 0.0); start[n]];
        for &[a, b] in region.adjacency.edges() {
            let d = region.mesh.positions[a as usize].distance(region.mesh.positions[b as usize]);
            next[fill[a as usize]] = (b, d);
            fill[a as usize] += 1;
            next[fill[b as usize]] = (a, d);
            fill[b as usize] += 1;
        }
        Graph { start, next }
    }

    /// Dijkstra from `sources` until a vertex with `target` is settled (or all are). Returns
    /// the distances, predecessors and the target reached.
    fn search(&self, sources: &[u32], target: impl Fn(u32) -> bool) -> Search {
        let n = self.start.len() - 1;
        let mut dist = vec![f64::INFINITY; n];
        let mut pred = vec![None; n];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            dist[s as usize] = 0.0;
            heap.push(Item(0.0, s));
        }
        while let Some(Item(d, v)) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            if target(v) {
                return Search {
                    dist,
                    pred,
                    reached: Some(v),
                };
            }
            for &(w, len) in &self.next[self.start[v as usize]..self.start[v as usize + 1]] {
                let dw = d + len;
                if dw < dist[w as usize] {
                    dist[w as usize] = dw;
                    pred[w as usize] = Some(v);
                    heap.push(Item(dw, w));
                }
            }
        }
        Search {
            dist,
            pred,
            reached: None,
        }
    }
}

struct Search {
    dist: Vec<f64>,
    pred: Vec<Option<u32>>,
    reached: Option<u32>,
}

impl Search {
    /// The vertices from a source to `end`.
    fn path_to(&self, end: u32) -> Vec<u32> {
        let mut path = vec![end];
        let mut v = end;
        while let Some(p) = self.pred[v as usize] {
            v = p;
            path.push(v);
        }
        path.reverse();
        path
    }
}

/// Marks the edges of a vertex path in `cut` and its vertices in `border`.
fn mark_path(region: &Region, path: &[u32], cut: &mut [bool], border: &mut [bool]) -> Vec<u32> {
    let mut edges = Vec::new();
    for w in path.windows(2) {
        if let Some(e) = region.adjacency.find_edge(w[0], w[1]) {
            cut[e as usize] = true;
            edges.push(e);
        }
    }
    for &v in path {
        border[v as usize] = true;
    }
    edges
}

fn unsupported(region: &Region) -> ChartError {
    ChartError::UnsupportedTopology {
        loops: region.loops.len(),
        euler: region.euler,
        genus: (2 - region.euler - region.loops.len() as i64) / 2,
    }
}

/// Total geodesic curvature of a boundary loop: Σ (π − Σθ) over its vertices.
fn turning(sums: &[f64], ring: &[u32]) -> f64 {
    ring.iter()
        .map(|&v| std::f64::consts::PI - sums[v as usize])
        .sum()
}

/// Cuts a region with handles (and any number of boundary loops) to a disk.
///
/// The faces joined along a spanning tree of the dual graph form a disk. The tree is grown by
/// Dijkstra between face centroids from the face nearest `avoid` (or face 0), so that the cuts
/// fall far from it. Every interior edge the tree does not cross is a cut candidate; a
/// candidate with an end that no other candidate or boundary edge meets is glued back, until
/// none is left: gluing a dangling edge keeps a disk a disk. What remains joins every loop and
/// cuts every handle open. Marks the cut in `cut` and its vertices in `border`; returns its
/// edges.
fn cut_handles(
    region: &Region,
    avoid: Option<Vec3>,
    cut: &mut [bool],
    border: &mut [bool],
) -> Vec<u32> {
    let mesh = &region.mesh;
    let adjacency = &region.adjacency;
    let faces = mesh.triangles.len();
    let centroid = |f: usize| mesh.corners(f).iter().sum::<Vec3>() / 3.0;
    let root = avoid
        .and_then(|p| {
            (0..faces).min_by(|&f, &g| {
                centroid(f)
                    .distance_squared(p)
                    .total_cmp(&centroid(g).distance_squared(p))
            })
        })
        .unwrap_or(0);
    let mut tree = vec![false; adjacency.edge_count()];
    let mut dist = vec![f64::INFINITY; faces];
    let mut parent: Vec<Option<u32>> = vec![None; faces];
    let mut heap = BinaryHeap::new();
    dist[root] = 0.0;
    heap.push(Item(0.0, root as u32));
    while let Some(Item(d, f)) = heap.pop() {
        if d > dist[f as usize] {
            continue;
        }
        if let Some(edge) = parent[f as usize] {
            tree[edge as usize] = true;
        }
        for k in 0..3 {
            let Some(g) = adjacency.neighbour(f, k) else {
                continue;
            };
            let nd = d + centroid(f as usize).distance(centroid(g as usize));
            if nd < dist[g as usize] {
                dist[g as usize] = nd;
                parent[g as usize] = Some(adjacency.face_edges(f)[k]);
                heap.push(Item(nd, g));
            }
        }
    }
    let n = region.vertex_count();
    let mut keep: Vec<bool> = (0..adjacency.edge_count() as u32)
        .map(|e| adjacency.edge_valence(e) == 2 && !tree[e as usize])
        .collect();
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut degree = vec![0usize; n];
    for (e, &[a, b]) in adjacency.edges().iter().enumerate() {
        if keep[e] || adjacency.edge_valence(e as u32) == 1 {
            for v in [a, b] {
                incident[v as usize].push(e as u32);
                degree[v as usize] += 1;
            }
        }
    }
    let mut dangling: Vec<u32> = (0..n as u32).filter(|&v| degree[v as usize] == 1).collect();
    while let Some(v) = dangling.pop() {
        if degree[v as usize] != 1 {
            continue;
        }
        let Some(&e) = incident[v as usize].iter().find(|&&e| keep[e as usize]) else {
            continue;
        };
        keep[e as usize] = false;
        for w in adjacency.edge(e) {
            degree[w as usize] -= 1;
            if degree[w as usize] == 1 {
                dangling.push(w);
            }
        }
    }
    let mut edges = Vec::new();
    for (e, &k) in keep.iter().enumerate() {
        if k {
            cut[e] = true;
            for v in adjacency.edge(e as u32) {
                border[v as usize] = true;
            }
            edges.push(e as u32);
        }
    }
    edges
}

/// Chooses the cuts of `region` and the unknowns of its chart.
pub fn plan(region: &Region, options: &ChartOptions) -> Result<Plan, ChartError> {
    let graph = Graph::new(region);
    let sums = angle_sums(region);
    let cones = cones(region, &sums, options);
    let mut cuts = Cuts {
        cut: vec![false; region.adjacency.edge_count()],
        border: region.on_boundary.clone(),
        cut_edges: Vec::new(),
        seam: vec![false; region.adjacency.edge_count()],
        seam_path: Vec::new(),
        taper: None,
    };
    match region.kind {
        TopologyKind::Disk => {}
        TopologyKind::Annulus => cuts.annulus_seam(region, &graph, &sums, options)?,
        TopologyKind::Closed => cuts.open_closed(region, &graph, &cones)?,
        TopologyKind::MultiplyConnected { .. } => cuts.join_loops(region, &graph)?,
        TopologyKind::Handles { .. } => {
            let edges = cut_handles(region, options.avoid, &mut cuts.cut, &mut cuts.border);
            cuts.cut_edges.extend(edges);
        }
    }
    let cut_cones = cuts.cut_cones(region, &graph, &cones)?;
    if region.kind == TopologyKind::Annulus {
        Ok(annulus_plan(region, cuts, cut_cones, options))
    } else {
        disk_plan(region, cuts, cut_cones)
    }
}

/// The interior vertices whose angle deficit exceeds [`ChartOptions::cone_deficit`], the
/// largest deficit first.
fn cones(region: &Region, sums: &[f64], options: &ChartOptions) -> Vec<u32> {
    let deficit = |v: u32| (std::f64::consts::TAU - sums[v as usize]).abs();
    let mut cones: Vec<u32> = (0..region.vertex_count() as u32)
        .filter(|&v| !region.on_boundary[v as usize] && deficit(v) > options.cone_deficit)
        .collect();
    cones.sort_by(|&a, &b| deficit(b).total_cmp(&deficit(a)).then(a.cmp(&b)));
    cones
}

/// The cuts chosen so far.
struct Cuts {
    /// Per edge, whether it is cut.
    cut: Vec<bool>,
    /// Per vertex, whether it is on the border (the boundary or a cut).
    border: Vec<bool>,
    /// The cut edges, in the order they were cut.
    cut_edges: Vec<u32>,
    /// An annulus: per edge, whether it is on the seam.
    seam: Vec<bool>,
    /// An annulus: the seam's vertices from one loop to the other.
    seam_path: Vec<u32>,
    /// An annulus: half the difference of its loops' turning.
    taper: Option<f64>,
}

impl Cuts {
    /// An annulus's seam, from the first loop to the second. A tapered annulus's seam is a
    /// real cut that no unit may cross: it starts from the first loop's vertex farthest from
    /// the point to avoid.
    fn annulus_seam(
        &mut self,
        region: &Region,
        graph: &Graph,
        sums: &[f64],
        options: &ChartOptions,
    ) -> Result<(), ChartError> {
        let (a, b) = (
            turning(sums, &region.loops[0]),
            turning(sums, &region.loops[1]),
        );
        let t = 0.5 * (a - b);
        self.taper = Some(t);
        let far = options
            .avoid
            .filter(|_| t.abs() > options.taper_angle)
            .and_then(|p| {
                region.loops[0].iter().copied().max_by(|&u, &v| {
                    let d = |w: u32| region.mesh.positions[w as usize].distance_squared(p);
                    d(u).total_cmp(&d(v)).then(v.cmp(&u))
                })
            });
        let sources = match far {
            Some(v) => vec![v],
            None => region.loops[0].clone(),
        };
        let search = graph.search(&sources, |v| {
            region.on_boundary[v as usize] && !region.loops[0].contains(&v)
        });
        let end = search.reached.ok_or_else(|| unsupported(region))?;
        self.seam_path = search.path_to(end);
        let mut unused = vec![false; region.vertex_count()];
        mark_path(region, &self.seam_path, &mut self.seam, &mut unused);
        Ok(())
    }

    /// A closed surface: opened at the largest cone when there are two or more, else cut
    /// along a path between two far vertices.
    fn open_closed(
        &mut self,
        region: &Region,
        graph: &Graph,
        cones: &[u32],
    ) -> Result<(), ChartError> {
        if cones.len() >= 2 {
            self.border[cones[0] as usize] = true;
            return Ok(());
        }
        let far = |s: &Search| {
            (0..region.vertex_count() as u32)
                .filter(|&v| s.dist[v as usize].is_finite())
                .max_by(|&a, &b| s.dist[a as usize].total_cmp(&s.dist[b as usize]))
                .unwrap_or(0)
        };
        let a = far(&graph.search(&[0], |_| false));
        let from_a = graph.search(&[a], |_| false);
        let b = far(&from_a);
        if a == b {
            return Err(unsupported(region));
        }
        let path = from_a.path_to(b);
        self.mark(region, &path);
        Ok(())
    }

    /// A multiply connected region: every inner loop joined to the border by a cut.
    fn join_loops(&mut self, region: &Region, graph: &Graph) -> Result<(), ChartError> {
        self.border.fill(false);
        for &v in &region.loops[0] {
            self.border[v as usize] = true;
        }
        for ring in &region.loops[1..] {
            let search = graph.search(ring, |v| self.border[v as usize]);
            let end = search.reached.ok_or_else(|| unsupported(region))?;
            let path = search.path_to(end);
            self.mark(region, &path);
            for &v in ring {
                self.border[v as usize] = true;
            }
        }
        Ok(())
    }

    /// Every cone not on the border cut to it; the cones cut (on a closed surface, the one it
    /// was opened at first).
    fn cut_cones(
        &mut self,
        region: &Region,
        graph: &Graph,
        cones: &[u32],
    ) -> Result<Vec<u32>, ChartError> {
        let mut cut_cones = Vec::new();
        for &cone in cones {
            if self.border[cone as usize] {
                if region.kind == TopologyKind::Closed && cut_cones.is_empty() {
                    cut_cones.push(cone);
                }
                continue;
            }
            let search = graph.search(&[cone], |v| self.border[v as usize]);
            let end = search.reached.ok_or_else(|| unsupported(region))?;
            let path = search.path_to(end);
            self.mark(region, &path);
            cut_cones.push(cone);
        }
        Ok(cut_cones)
    }

    /// Cuts along `path`.
    fn mark(&mut self, region: &Region, path: &[u32]) {
        let edges = mark_path(region, path, &mut self.cut, &mut self.border);
        self.cut_edges.extend(edges);
    }
}

/// Per class of `class` (a corner's class), the vertex its corners belong to.
fn vertex_of(region: &Region, class: &[u32], count: usize) -> Vec<u32> {
    let mut out = vec![0u32; count];
    for (c, &k) in class.iter().enumerate() {
        out[k as usize] = region.mesh.triangles[c / 3][c % 3];
    }
    out
}

/// The plan of a region cut to a disk: one boundary loop.
fn disk_plan(region: &Region, cuts: Cuts, cut_cones: Vec<u32>) -> Result<Plan, ChartError> {
    let (mesh, adjacency) = (&region.mesh, &region.adjacency);
    let cut = &cuts.cut;
    let (base, base_count) = corner_classes(mesh, adjacency, |e| cut[e as usize]);
    let loops = boundary_loops(adjacency, &base, base_count, |e| cut[e as usize])
        .ok_or_else(|| unsupported(region))?;
    let [boundary]: [Vec<u32>; 1] = loops.try_into().map_err(|_| unsupported(region))?;
    Ok(Plan {
        layout: Layout {
            corner_sheet: vec![0; base.len()],
            unknown_vertex: vertex_of(region, &base, base_count),
            corner_unknown: base,
            periodic: false,
        },
        init: InitPlan::Disk { boundary },
        cut_edges: cuts.cut_edges,
        seam_edges: Vec::new(),
        cones: cut_cones,
        taper: None,
    })
}

/// The plan of an annulus: periodic across its seam, corners on the far side of the seam on
/// sheet 1; a tapered one is also laid out cut along the seam.
fn annulus_plan(region: &Region, cuts: Cuts, cut_cones: Vec<u32>, options: &ChartOptions) -> Plan {
    let (mesh, adjacency) = (&region.mesh, &region.adjacency);
    let Cuts {
        cut,
        mut cut_edges,
        seam,
        seam_path,
        taper,
        ..
    } = cuts;
    let (base, base_count) = corner_classes(mesh, adjacency, |e| cut[e as usize]);
    let (full, full_count) =
        corner_classes(mesh, adjacency, |e| cut[e as usize] || seam[e as usize]);
    let mut far = vec![false; full_count];
    let mut seam_edges = Vec::new();
    for w in seam_path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let Some(e) = adjacency.find_edge(a, b) else {
            continue;
        };
        seam_edges.push(e);
        for s in adjacency.edge_sides(e) {
            let (f, k) = (s.face() as usize, s.side());
            let tri = mesh.triangles[f];
            if tri[k] == b && tri[(k + 1) % 3] == a {
                far[full[3 * f + k] as usize] = true;
                far[full[3 * f + (k + 1) % 3] as usize] = true;
            }
        }
    }
    let corner_sheet: Vec<u8> = full.iter().map(|&c| far[c as usize] as u8).collect();
    let periodic = Layout {
        unknown_vertex: vertex_of(region, &base, base_count),
        corner_unknown: base,
        corner_sheet,
        periodic: true,
    };
    cut_edges.extend_from_slice(&seam_edges);
    let tapered = taper.is_some_and(|t: f64| t.abs() > options.taper_angle);
    let (layout, split_from) = if tapered {
        let mut from = vec![(0u32, 0u8); full_count];
        for (c, &k) in full.iter().enumerate() {
            from[k as usize] = (periodic.corner_unknown[c], periodic.corner_sheet[c]);
        }
        let layout = Layout {
            unknown_vertex: vertex_of(region, &full, full_count),
            corner_sheet: vec![0; full.len()],
            corner_unknown: full,
            periodic: false,
        };
        (layout, Some(from))
    } else {
        (periodic.clone(), None)
    };
    Plan {
        layout,
        init: InitPlan::Annulus {
            periodic,
            split_from,
        },
        cut_edges,
        seam_edges,
        cones: cut_cones,
        taper,
    }
}
