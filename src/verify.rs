//! Whether a textured mesh is a clean manifold solid, by more than one judge.
//!
//! [`verify`] runs every checker on a mesh and gathers their verdicts in a [`ManifoldReport`]:
//!
//! | checker | what it is | how it judges |
//! |---|---|---|
//! | [`Checker::Tabby`] | [`crate::mesh::validate`] | closed, edge-manifold, consistently oriented, positive volume, no self-intersections, no two vertices within the weld tolerance ([`near_vertices`]) |
//! | [`Checker::ManifoldRust`] | the crate `manifold-rust`, a pure-Rust port of Manifold 3.5 | import status, vertices split on import, signed volume, Manifold's own self-intersection test |
//! | [`Checker::ManifoldCpp`] | the C++ Manifold 3.0 through `manifold-rs` (cargo feature `manifold-cpp`) | empty on import, vertices split on import, signed volume, overlap of components by a boolean union |
//!
//! A mesh passes when every checker that ran passes ([`ManifoldReport::is_ok`]); the pipeline
//! refuses to write a file that fails. Each failure is a [`Failure`] with a reason, counts and
//! the first elements at fault.
//!
//! # How the Manifold checkers are read
//!
//! Manifold's import only says whether the halfedges pair up (`NotManifold`), and the C++
//! binding says not even that: a mesh it refuses is just empty. The rest is inferred here:
//!
//! - *Inside out*: Manifold accepts a mesh wound inward and reports its volume without sign.
//!   The signed volume is computed here from the mesh Manifold hands back (so it follows
//!   Manifold's own triangles), and must be positive.
//! - *Non-manifold edges and vertices*: Manifold pairs the halfedges of an edge with four faces
//!   as if they were two edges and then splits the vertices that have become pinched, so two
//!   cubes sharing one edge are accepted. The checker compares the vertex count Manifold ends
//!   with to the vertices the input's triangles use: more means Manifold had to split the input
//!   ([`Failure::SplitVertices`]).
//! - *Self-intersections*: the Rust port exposes Manifold's `IsSelfIntersecting` test. For the
//!   C++ library, the mesh's connected components are imported one by one and unioned; a union
//!   smaller than the sum of its parts means that components overlap. Cavities (components of
//!   negative volume) are unioned among themselves the same way. This cannot see a component
//!   that crosses itself or a cavity that crosses its shell; the other checkers can.
//!
//! # Genus
//!
//! Every checker reports `genus` as Manifold defines it for the whole mesh, `1 − χ/2` with
//! `χ = V − E + F` (over used vertices): the genus of a single closed surface, and `1 − n` for
//! `n` spheres.
//!
//! # Complexity
//!
//! Each checker is about linear in the mesh size (see [`crate::mesh::validate`]); Manifold's
//! import sorts the halfedges, `O(n log n)`. The C++ overlap test is one boolean union per
//! component.
//!
//! # Preconditions
//!
//! The mesh satisfies [`Mesh::sanity_check`] and is welded (coincident vertices merged), or the
//! Manifold checkers see every triangle as its own island.
//!
//! # Errors
//!
//! None: a mesh that no checker can read is reported as failing, with the reason.
//!
//! # References
//!
//! - J. Lin (E. Alish) et al., Manifold, <https://github.com/elalish/manifold>, and its Rust
//!   port `manifold-rust`; the booleans follow J. Smith and N. Dodgson, "A topologically
//!   robust algorithm for Boolean operations on polyhedral shapes using approximate
//!   arithmetic", Computer-Aided Design 39(2), 2007.

#[cfg(feature = "manifold-cpp")]
pub mod manifold_cpp;
pub mod manifold_rust;

use crate::mesh::Mesh;
use crate::mesh::validate::{Findings, ValidateOptions, validate};
use crate::mesh::weld::{WeldOptions, near_pairs};
use serde::Serialize;
use std::time::Instant;

/// Which checkers [`verify`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VerifyOptions {
    /// The options of tabby's own validator. Default: [`ValidateOptions::DEFAULT`].
    pub validate: ValidateOptions,
    /// Whether to ask `manifold-rust`. Default: true.
    pub manifold_rust: bool,
    /// Whether to ask the C++ Manifold, when the crate was built with the `manifold-cpp`
    /// feature (otherwise it is never asked). Default: true.
    pub manifold_cpp: bool,
}

impl VerifyOptions {
    /// The documented defaults.
    pub const DEFAULT: VerifyOptions = VerifyOptions {
        validate: ValidateOptions::DEFAULT,
        manifold_rust: true,
        manifold_cpp: true,
    };
}

impl Default for VerifyOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A checker of [`verify`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Checker {
    /// tabby's own validator, [`crate::mesh::validate`].
    Tabby,
    /// The pure-Rust port of Manifold.
    ManifoldRust,
    /// The C++ Manifold through `manifold-rs`.
    ManifoldCpp,
}

impl Checker {
    /// Whether this build can run the checker.
    pub fn is_available(self) -> bool {
        match self {
            Checker::Tabby | Checker::ManifoldRust => true,
            Checker::ManifoldCpp => cfg!(feature = "manifold-cpp"),
        }
    }
}

/// Pass or fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// A clean manifold solid.
    Pass,
    /// At least one [`Failure`].
    Fail,
}

/// One reason a checker fails a mesh.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Failure {
    /// The mesh has no triangles.
    Empty,
    /// Edges with one face: the mesh is open (tabby).
    Open {
        /// The edges, as `[lo, hi]` vertex pairs.
        edges: Findings<[u32; 2]>,
    },
    /// Edges with more than two faces (tabby).
    NonManifoldEdges {
        /// The edges.
        edges: Findings<[u32; 2]>,
    },
    /// Edges whose two faces run the same way (tabby).
    InconsistentOrientation {
        /// The edges.
        edges: Findings<[u32; 2]>,
    },
    /// The signed volume is not positive: the mesh is inside out or flat (every checker).
    InsideOut {
        /// The signed volume.
        volume: f64,
    },
    /// Faces that cross each other (tabby, manifold-rust).
    SelfIntersecting {
        /// Pairs of faces that meet beyond what they share; empty where the checker only says
        /// yes or no (manifold-rust), with a count of 1.
        pairs: Findings<[u32; 2]>,
    },
    /// Connected components that overlap: their boolean union has less volume than they have
    /// together (the C++ Manifold).
    OverlappingComponents {
        /// The sum of the components' volumes.
        sum: f64,
        /// The volume of their union.
        union: f64,
    },
    /// Distinct vertices within the weld tolerance of each other (tabby): a reader that welds
    /// (as `tabby check` and most slicers do) merges them and drops the triangles between
    /// them as zero-area slivers.
    NearVertices {
        /// The pairs, as `[lo, hi]` vertex indices.
        pairs: Findings<[u32; 2]>,
        /// The tolerance: [`WeldOptions::DEFAULT`] of the mesh's bounding box diagonal.
        tolerance: f64,
    },
    /// Manifold refused the mesh: its import status (manifold-rust), or `Empty` (C++).
    Rejected {
        /// Manifold's status, e.g. `NotManifold`.
        status: String,
    },
    /// Manifold accepted the mesh only by splitting vertices (non-manifold edges or vertices
    /// in the input).
    SplitVertices {
        /// The vertices the input's triangles use.
        input: usize,
        /// The vertices Manifold ends with.
        manifold: usize,
    },
}

/// What one checker says.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckerReport {
    /// Which checker.
    pub checker: Checker,
    /// Its name, as a person would look it up.
    pub name: &'static str,
    /// Its version.
    pub version: &'static str,
    /// Pass when `failures` is empty.
    pub verdict: Verdict,
    /// Why it fails.
    pub failures: Vec<Failure>,
    /// The signed volume, where the checker could read the mesh.
    pub volume: Option<f64>,
    /// `1 − χ/2` over the whole mesh (see the [module documentation](self)), where the checker
    /// could read the mesh.
    pub genus: Option<i64>,
    /// How long the check took, in seconds.
    pub seconds: f64,
}

impl CheckerReport {
    /// A report with the verdict that `failures` implies.
    pub fn new(
        checker: Checker,
        name: &'static str,
        version: &'static str,
        failures: Vec<Failure>,
        volume: Option<f64>,
        genus: Option<i64>,
        seconds: f64,
    ) -> CheckerReport {
        CheckerReport {
            checker,
            name,
            version,
            verdict: if failures.is_empty() {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            failures,
            volume,
            genus,
            seconds,
        }
    }

    /// Whether the checker passes the mesh.
    pub fn is_ok(&self) -> bool {
        self.verdict == Verdict::Pass
    }
}

/// Every checker's verdict on one mesh.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ManifoldReport {
    /// Whether every checker passed.
    pub ok: bool,
    /// One report per checker that ran, in the order of [`Checker`].
    pub checkers: Vec<CheckerReport>,
}

impl ManifoldReport {
    /// Whether every checker passed.
    pub fn is_ok(&self) -> bool {
        self.ok
    }

    /// The report of one checker, if it ran.
    pub fn checker(&self, checker: Checker) -> Option<&CheckerReport> {
        self.checkers.iter().find(|c| c.checker == checker)
    }

    /// What failed, one sentence per failure, prefixed by the checker's name.
    pub fn errors(&self) -> Vec<String> {
        self.checkers
            .iter()
            .flat_map(|c| c.failures.iter().map(move |f| format!("{}: {}", c.name, f)))
            .collect()
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pairs = |p: &[[u32; 2]]| {
            p.iter()
                .map(|[a, b]| format!("({a}, {b})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Failure::Empty => write!(f, "the mesh has no triangles"),
            Failure::Open { edges } => write!(
                f,
                "{} boundary edges (the mesh is open), first {}",
                edges.count,
                pairs(&edges.first)
            ),
            Failure::NonManifoldEdges { edges } => write!(
                f,
                "{} edges with more than two faces, first {}",
                edges.count,
                pairs(&edges.first)
            ),
            Failure::InconsistentOrientation { edges } => write!(
                f,
                "{} edges whose faces are wound inconsistently, first {}",
                edges.count,
                pairs(&edges.first)
            ),
            Failure::InsideOut { volume } => write!(
                f,
                "the signed volume is {volume} (the mesh is inside out or flat)"
            ),
            Failure::SelfIntersecting { pairs: p } if p.first.is_empty() => {
                write!(f, "the mesh intersects itself")
            }
            Failure::SelfIntersecting { pairs: p } => write!(
                f,
                "{} pairs of intersecting faces, first {}",
                p.count,
                pairs(&p.first)
            ),
            Failure::OverlappingComponents { sum, union } => write!(
                f,
                "components overlap: their union has volume {union}, their sum {sum}"
            ),
            Failure::NearVertices {
                pairs: p,
                tolerance,
            } => write!(
                f,
                "{} pairs of distinct vertices within the weld tolerance {tolerance:e} of each \
                 other (a weld would leave zero-area slivers), first {}",
                p.count,
                pairs(&p.first)
            ),
            Failure::Rejected { status } => write!(f, "Manifold refuses the mesh ({status})"),
            Failure::SplitVertices { input, manifold } => write!(
                f,
                "Manifold splits vertices to accept the mesh ({input} used vertices, {manifold} \
                 after import: non-manifold edges or vertices)"
            ),
        }
    }
}

/// The number of vertices that triangles use.
pub fn used_vertices(mesh: &Mesh) -> usize {
    let mut used = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    used.iter().filter(|&&u| u).count()
}

/// `1 − χ/2` for `χ = V − E + F` (Manifold's genus of a whole mesh).
pub fn genus_of(vertices: usize, edges: usize, triangles: usize) -> i64 {
    let chi = vertices as i64 - edges as i64 + triangles as i64;
    1 - chi.div_euclid(2)
}

/// [`Failure::NearVertices`] when two distinct vertices that triangles use lie within the weld
/// tolerance ([`WeldOptions::DEFAULT`] of the bounding box diagonal) of each other, listing at
/// most `max_listed` pairs.
pub fn near_vertices(mesh: &Mesh, max_listed: usize) -> Option<Failure> {
    let tolerance = WeldOptions::DEFAULT.relative_tolerance * mesh.bounds().diagonal();
    let pairs = near_pairs(mesh, tolerance);
    (!pairs.is_empty()).then(|| Failure::NearVertices {
        pairs: Findings::collect(pairs, max_listed),
        tolerance,
    })
}

/// tabby's own checker: [`validate`], with self-intersections counted as failures, and
/// [`near_vertices`].
pub fn check_tabby(mesh: &Mesh, options: &ValidateOptions) -> CheckerReport {
    let clock = Instant::now();
    let r = validate(mesh, options);
    let mut failures = Vec::new();
    if r.triangles == 0 {
        failures.push(Failure::Empty);
    }
    if !r.boundary_edges.is_empty() {
        failures.push(Failure::Open {
            edges: r.boundary_edges.clone(),
        });
    }
    if !r.non_manifold_edges.is_empty() {
        failures.push(Failure::NonManifoldEdges {
            edges: r.non_manifold_edges.clone(),
        });
    }
    if !r.inconsistent_edges.is_empty() {
        failures.push(Failure::InconsistentOrientation {
            edges: r.inconsistent_edges.clone(),
        });
    }
    if r.triangles > 0 && (r.volume.is_nan() || r.volume <= 0.0) {
        failures.push(Failure::InsideOut { volume: r.volume });
    }
    if let Some(pairs) = &r.self_intersections
        && !pairs.is_empty()
    {
        failures.push(Failure::SelfIntersecting {
            pairs: pairs.clone(),
        });
    }
    failures.extend(near_vertices(mesh, options.max_listed));
    let genus = genus_of(used_vertices(mesh), r.edges, r.triangles);
    CheckerReport::new(
        Checker::Tabby,
        "tabby mesh::validate",
        env!("CARGO_PKG_VERSION"),
        failures,
        Some(r.volume),
        Some(genus),
        clock.elapsed().as_secs_f64(),
    )
}

/// Runs every checker that `options` asks for and this build has. See the
/// [module documentation](self).
pub fn verify(mesh: &Mesh, options: &VerifyOptions) -> ManifoldReport {
    mesh.sanity_check();
    let mut checkers = vec![check_tabby(mesh, &options.validate)];
    if options.manifold_rust {
        checkers.push(manifold_rust::check(mesh));
    }
    #[cfg(feature = "manifold-cpp")]
    if options.manifold_cpp {
        checkers.push(manifold_cpp::check(mesh));
    }
    ManifoldReport {
        ok: checkers.iter().all(CheckerReport::is_ok),
        checkers,
    }
}
