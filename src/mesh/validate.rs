//! Whether a welded mesh is a printable solid, and what is wrong with it if not.
//!
//! [`validate`] checks a mesh for every defect that stops a slicer or a boolean engine, and
//! returns a [`ValidationReport`] that counts each kind and names its first few elements:
//!
//! | check | failing elements | kind |
//! |---|---|---|
//! | closed | edges with one face | error |
//! | edge-manifold | edges with more than two faces | error |
//! | consistently oriented | manifold edges whose two faces run the same way | error |
//! | outward | total signed volume ≤ 0 | error |
//! | vertex-manifold | vertices whose faces form more than one fan | warning |
//! | self-intersections | pairs of faces that meet beyond what they share | warning |
//! | degenerate triangles | faces of exactly zero area | warning |
//! | duplicate triangles | faces on the same three vertices as an earlier face | warning |
//!
//! plus the connected components with their size, volume and genus ([`Component`]). The
//! definitions of fans, components and genus are in [`topology`]; the intersection cases in
//! [`intersect`].
//!
//! Degenerate triangles are found by an exact test: all three corners collinear, decided with
//! exact 2D orientation predicates on the three coordinate projections. There is no tolerance,
//! so a sliver of tiny but non-zero area is not degenerate here.
//!
//! # Preconditions
//!
//! The mesh satisfies [`Mesh::sanity_check`] and its coordinates are small enough that their
//! products of three do not overflow (|x| < 10¹⁰⁰), which the exact predicates need. It need
//! not be welded well, closed, manifold or oriented.
//!
//! # Complexity
//!
//! Linear in practice: the adjacency is built by sorting small buckets, the component and fan
//! searches are union–find, and the self-intersection search ([`search`]) decides the pairs of
//! faces on a shared side from the adjacency, one test per edge, and the others from the pairs
//! of pieces whose boxes overlap ([`SplitBvh`], which cuts slivers lying diagonally in their
//! boxes so that their candidates stay few): a pair sharing a vertex only where a far side
//! may pass, a pair sharing nothing where both may, each then decided once by an exact test;
//! pairs within one certified patch ([`patches`], a region that is one-to-one in a projection)
//! are skipped where the faces were cut into more than [`PATCH_PIECES_PER_FACE`] pieces each.
//! [`validate_changed`] pays the search only for the changed faces and the faces near them.
//! See `examples/validate_bench.rs` and `examples/scale.rs` for measurements.
//!
//! # References
//!
//! - J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
//!   Predicates", Discrete & Computational Geometry 18(3), 1997.

pub mod apart;
pub mod changed;
pub mod intersect;
pub mod patches;

/// Above this many split pieces per face (long slivers), the search first grows patches and
/// skips the pairs within each.
pub const PATCH_PIECES_PER_FACE: usize = 2;
pub mod search;
pub mod topology;

pub use topology::Component;

use super::Mesh;
use super::adjacency::Adjacency;
use super::bvh::split::{SplitBvh, SplitOptions};
use rayon::prelude::*;
use serde::Serialize;
use std::time::{Duration, Instant};

/// What [`validate`] checks and how much it lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ValidateOptions {
    /// How many elements of each kind of problem to list (all are counted). Default: 10.
    pub max_listed: usize,
    /// How many components to describe (all are counted). Default: 100.
    pub max_components: usize,
    /// Whether to search for self-intersections, the slowest check. Default: true.
    pub self_intersections: bool,
}

impl ValidateOptions {
    /// The documented defaults.
    pub const DEFAULT: ValidateOptions = ValidateOptions {
        max_listed: 10,
        max_components: 100,
        self_intersections: true,
    };
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// How many elements have one kind of problem, and the first few of them.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Findings<T> {
    /// How many there are.
    pub count: usize,
    /// The first ones, in increasing order, at most [`ValidateOptions::max_listed`].
    pub first: Vec<T>,
}

impl<T> Findings<T> {
    /// Counts `items` and keeps the first `limit`.
    pub fn collect(items: impl IntoIterator<Item = T>, limit: usize) -> Findings<T> {
        let mut f = Findings {
            count: 0,
            first: Vec::new(),
        };
        for item in items {
            if f.count < limit {
                f.first.push(item);
            }
            f.count += 1;
        }
        f
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

/// Wall-clock time of each phase of [`validate`], for benchmarks; not serialized.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Building the [`Adjacency`] and the edge checks.
    pub adjacency: Duration,
    /// Vertex fans, components, volumes and genus.
    pub components: Duration,
    /// Degenerate and duplicate triangles.
    pub faces: Duration,
    /// The pairs of faces on a shared side, from the adjacency ([`search::side_pairs`]).
    pub side_pairs: Duration,
    /// Growing and certifying the patches whose pairs the search skips ([`patches`]).
    pub patches: Duration,
    /// Building the [`SplitBvh`] over the faces' pieces.
    pub bvh: Duration,
    /// The self-intersection search on the built tree ([`search::spatial_pairs`]).
    pub self_intersections: Duration,
}

impl PhaseTimes {
    /// The sum of all phases.
    pub fn total(&self) -> Duration {
        self.adjacency
            + self.components
            + self.faces
            + self.side_pairs
            + self.patches
            + self.bvh
            + self.self_intersections
    }
}

/// What [`validate`] found. Edges are `[lo, hi]` vertex pairs, faces and vertices indices.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ValidationReport {
    /// Vertices in the mesh (used or not).
    pub vertices: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    /// Edges with one face: the mesh is open there.
    pub boundary_edges: Findings<[u32; 2]>,
    /// Edges with more than two faces.
    pub non_manifold_edges: Findings<[u32; 2]>,
    /// Manifold edges whose two faces traverse them in the same direction.
    pub inconsistent_edges: Findings<[u32; 2]>,
    /// Vertices whose faces form more than one fan across manifold edges.
    pub non_manifold_vertices: Findings<u32>,
    /// Faces whose corners are exactly collinear.
    pub degenerate_triangles: Findings<u32>,
    /// `[first, later]`: face `later` uses the same three vertices as face `first`.
    pub duplicate_triangles: Findings<[u32; 2]>,
    /// Pairs `[f, g]` of non-degenerate faces that meet beyond their shared vertices and
    /// sides; `None` when the search was skipped.
    pub self_intersections: Option<Findings<[u32; 2]>>,
    /// The total signed volume: positive for a closed mesh wound outward.
    pub volume: f64,
    /// How many connected components (faces joined across edges).
    pub component_count: usize,
    /// The first [`ValidateOptions::max_components`] components, by lowest face.
    pub components: Vec<Component>,
    /// Components with a negative volume (cavities, or shells wound inward), by index.
    pub inverted_components: Findings<u32>,
    /// How many faces the self-intersection search took as members of the pairs it tests:
    /// every face for [`validate`], the changed ones for [`validate_changed`] (each tested
    /// against every face near it); 0 when the search was skipped.
    pub faces_checked: usize,
    /// The time each phase took.
    #[serde(skip)]
    pub times: PhaseTimes,
    /// What the self-intersection search looked at (zero when it was skipped).
    #[serde(skip)]
    pub search: search::SearchCounts,
}

impl ValidationReport {
    /// Whether a slicer can print the mesh as a solid: closed, edge-manifold, consistently
    /// oriented and of positive volume. Warnings do not count.
    pub fn is_printable(&self) -> bool {
        self.errors().is_empty()
    }

    /// Whether the mesh is printable and has no warnings either (a skipped self-intersection
    /// search counts as clean).
    pub fn is_strictly_clean(&self) -> bool {
        self.is_printable() && self.warnings().is_empty()
    }

    /// Why the mesh is not printable, one sentence each; empty when it is.
    pub fn errors(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut say = |f: &Findings<[u32; 2]>, what: &str| {
            if !f.is_empty() {
                out.push(format!("{} {what}, first {}", f.count, edge_list(&f.first)));
            }
        };
        say(&self.boundary_edges, "boundary edges (the mesh is open)");
        say(&self.non_manifold_edges, "edges with more than two faces");
        say(
            &self.inconsistent_edges,
            "edges whose faces are wound inconsistently",
        );
        if self.triangles == 0 {
            out.push("the mesh has no triangles".into());
        } else if self.volume.is_nan() || self.volume <= 0.0 {
            out.push(format!(
                "the signed volume is {} (the mesh is inside out or flat)",
                self.volume
            ));
        }
        out
    }

    /// What is suspect but printable, one sentence each.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let list = |xs: &[u32]| {
            xs.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if !self.non_manifold_vertices.is_empty() {
            let f = &self.non_manifold_vertices;
            out.push(format!(
                "{} vertices with more than one fan of faces, first {}",
                f.count,
                list(&f.first)
            ));
        }
        if let Some(f) = &self.self_intersections
            && !f.is_empty()
        {
            out.push(format!(
                "{} pairs of intersecting faces, first {}",
                f.count,
                edge_list(&f.first)
            ));
        }
        if !self.degenerate_triangles.is_empty() {
            let f = &self.degenerate_triangles;
            out.push(format!(
                "{} zero-area faces, first {}",
                f.count,
                list(&f.first)
            ));
        }
        if !self.duplicate_triangles.is_empty() {
            let f = &self.duplicate_triangles;
            out.push(format!(
                "{} duplicate faces, first {}",
                f.count,
                edge_list(&f.first)
            ));
        }
        out
    }
}

fn edge_list(pairs: &[[u32; 2]]) -> String {
    pairs
        .iter()
        .map(|[a, b]| format!("({a}, {b})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Per face, whether it is degenerate (collinear corners, exactly), in parallel.
fn degenerate_faces(mesh: &Mesh) -> Vec<bool> {
    (0..mesh.triangles.len())
        .into_par_iter()
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            intersect::is_degenerate(a, b, c)
        })
        .collect()
}

/// The boundary, non-manifold and inconsistently wound edges, in that order.
fn edge_findings(adj: &Adjacency, limit: usize) -> [Findings<[u32; 2]>; 3] {
    let edges = adj.edges();
    let valence = |e: usize| adj.edge_valence(e as u32);
    let find = |keep: &dyn Fn(usize) -> bool| {
        Findings::collect(
            (0..edges.len()).filter(|&e| keep(e)).map(|e| edges[e]),
            limit,
        )
    };
    [
        find(&|e| valence(e) == 1),
        find(&|e| valence(e) > 2),
        find(&|e| valence(e) == 2 && !adj.is_consistent(e as u32)),
    ]
}

/// The self-intersection search of one mesh: what it needs, borrowed.
struct Search<'a> {
    mesh: &'a Mesh,
    adj: &'a Adjacency,
    degenerate: &'a [bool],
    changed: Option<&'a [bool]>,
}

impl Search<'_> {
    /// Every intersecting pair, sorted: pairs of faces around shared edges and vertices, then
    /// pairs the split BVH finds (grouped into patches where long slivers were cut into many
    /// pieces), timing each phase into `times` and counting into `counts`.
    fn pairs(&self, times: &mut PhaseTimes, counts: &mut search::SearchCounts) -> Vec<[u32; 2]> {
        let mesh = self.mesh;
        let clock = Instant::now();
        let (mut pairs, tested) = search::side_pairs(mesh, self.adj, self.degenerate, self.changed);
        counts.side_pairs = tested;
        times.side_pairs = clock.elapsed();

        let clock = Instant::now();
        let mut tree = SplitBvh::new(mesh, self.degenerate, self.changed, &SplitOptions::DEFAULT);
        counts.pieces = tree.pieces();
        times.bvh = clock.elapsed();
        // Patches pay where long slivers were cut into many pieces each (a fine CAD export);
        // on well-shaped faces growing them costs more than the pairs they save.
        if tree.pieces() > PATCH_PIECES_PER_FACE * mesh.triangles.len() {
            let clock = Instant::now();
            let found = patches::patches(
                mesh,
                self.adj,
                self.degenerate,
                &patches::PatchOptions::DEFAULT,
            );
            counts.patches = found.count;
            counts.patch_faces = found.faces;
            counts.failed_patches = found.failed;
            tree = tree.with_groups(found.patch);
            times.patches = clock.elapsed();
        }
        let clock = Instant::now();
        let (more, spatial) = search::spatial_pairs(mesh, &tree);
        counts.spatial = spatial;
        pairs.extend(more);
        pairs.sort_unstable();
        times.self_intersections = clock.elapsed();
        pairs
    }
}

/// Checks `mesh`; see the [module documentation](self) for what and how.
pub fn validate(mesh: &Mesh, options: &ValidateOptions) -> ValidationReport {
    validate_marked(mesh, None, options)
}

/// Checks `mesh` as [`validate`] does, but counts only the self-intersections that involve a
/// face with `changed[f]` set, one flag per face: for a mesh whose other faces are those of a
/// mesh already checked (see [`changed::changed_faces`]), this is every intersection the
/// change can have made, found at the cost of the changed faces and their neighbours. All
/// other checks cover the whole mesh.
///
/// # Panics
/// When `changed` has not one flag per face.
pub fn validate_changed(
    mesh: &Mesh,
    changed: &[bool],
    options: &ValidateOptions,
) -> ValidationReport {
    assert_eq!(changed.len(), mesh.triangles.len(), "one flag per face");
    validate_marked(mesh, Some(changed), options)
}

fn validate_marked(
    mesh: &Mesh,
    changed: Option<&[bool]>,
    options: &ValidateOptions,
) -> ValidationReport {
    let limit = options.max_listed;
    let mut times = PhaseTimes::default();

    let clock = Instant::now();
    let adj = Adjacency::new(mesh);
    let [boundary_edges, non_manifold_edges, inconsistent_edges] = edge_findings(&adj, limit);
    times.adjacency = clock.elapsed();

    let clock = Instant::now();
    let fans = topology::vertex_fans(mesh, &adj);
    let non_manifold_vertices = Findings::collect(
        (0..fans.len() as u32).filter(|&v| fans[v as usize] > 1),
        limit,
    );
    let (_, comps) = topology::components(mesh, &adj, &fans);
    let volume = comps.iter().map(|c| c.volume).sum();
    let inverted_components = Findings::collect(
        (0..comps.len() as u32).filter(|&c| comps[c as usize].volume < 0.0),
        limit,
    );
    times.components = clock.elapsed();

    let clock = Instant::now();
    let degenerate = degenerate_faces(mesh);
    let degenerate_triangles = Findings::collect(
        (0..degenerate.len() as u32).filter(|&t| degenerate[t as usize]),
        limit,
    );
    let duplicate_triangles = Findings::collect(topology::duplicate_triangles(mesh, &adj), limit);
    times.faces = clock.elapsed();
    let edge_count = adj.edge_count();
    let mut counts = search::SearchCounts::default();
    let self_intersections = options.self_intersections.then(|| {
        let search = Search {
            mesh,
            adj: &adj,
            degenerate: &degenerate,
            changed,
        };
        Findings::collect(search.pairs(&mut times, &mut counts), limit)
    });
    drop(adj);

    let faces_checked = match (options.self_intersections, changed) {
        (false, _) => 0,
        (true, Some(c)) => c.iter().filter(|&&x| x).count(),
        (true, None) => mesh.triangles.len(),
    };
    let component_count = comps.len();
    let mut components = comps;
    components.truncate(options.max_components);
    ValidationReport {
        vertices: mesh.positions.len(),
        triangles: mesh.triangles.len(),
        edges: edge_count,
        boundary_edges,
        non_manifold_edges,
        inconsistent_edges,
        non_manifold_vertices,
        degenerate_triangles,
        duplicate_triangles,
        self_intersections,
        volume,
        component_count,
        components,
        inverted_components,
        faces_checked,
        times,
        search: counts,
    }
}
