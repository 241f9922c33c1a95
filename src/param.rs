//! Charts: near-isometric UV coordinates, in millimetres, for one region of a surface.
//!
//! [`chart`] takes a welded mesh and a region (a set of its faces, connected across edges) and
//! flattens the region with the as-rigid-as-possible (ARAP) local/global method, so that a
//! distance in the chart is a distance on the surface: UV units are millimetres when the mesh
//! is in millimetres.
//!
//! # Pipeline
//!
//! 1. **Topology** ([`region`]): the region becomes a local mesh; edges with more than two
//!    region faces and edges two faces traverse the same way are errors. A vertex whose faces
//!    form more than one fan (the region touches itself there) gets one copy per fan, which
//!    opens the region at that point. Its boundary loops and Euler characteristic χ = V − E + F
//!    classify it as a [`TopologyKind`]: a disk (one loop, χ = 1), an annulus (two loops,
//!    χ = 0), closed (no loop, genus 0), a sphere with three or more holes, or a surface with
//!    handles (genus above 0, any number of loops).
//! 2. **Cuts** ([`cut`]): interior vertices whose angle deficit |2π − Σθ| exceeds
//!    [`ChartOptions::cone_deficit`] (a cone's apex) are cut to the border along a shortest
//!    edge path, so the chart can open there. A closed region is cut along the shortest path
//!    between two far vertices (or through its cones, when it has some); a region with three or
//!    more loops is cut along shortest paths from every loop to the first, which makes a disk;
//!    a region with handles is cut along the edges a spanning tree of its faces leaves.
//! 3. **Initial map** ([`init`]): a disk gets Tutte's embedding with mean-value weights, its
//!    boundary on a circle by arc length, scaled to the region's area. An annulus gets a
//!    harmonic function that is 0 on one loop and 1 on the other, and an angle-like harmonic
//!    function with a jump of 1 across a seam (a shortest path between the loops), scaled by
//!    the mean loop length and the area over it.
//! 4. **ARAP** ([`arap`]): alternate the best rotation of every triangle (closed form) with
//!    one global least-squares solve, whose matrix is factored once (sparse Cholesky) and
//!    reused. One unknown is pinned, which makes the matrix positive definite (ARAP fixes the
//!    rotation through its targets). It stops when the energy changes by less than
//!    [`ChartOptions::tolerance`] relatively, or after [`ChartOptions::max_iterations`].
//! 5. **Seamless annulus**: the global solve has one unknown per mesh vertex, not per copy
//!    of a seam vertex, and a period vector `T` with 2 more unknowns: a corner on the far side
//!    of the seam sits at its vertex's UV plus `T`. The chart is exactly periodic: the UV
//!    difference along any edge is the same from both faces.
//! 6. **Checks**: every face's signed UV area must be positive. If the last iterate folds, the
//!    chart falls back to the last iterate that did not (the initial map at worst), and the
//!    report says so.
//!
//! # Tapered annuli
//!
//! A tapered annulus (a cone's or a vase's side) does not unroll to a strip with a translation
//! period but to a sector, whose period is a rotation. The total geodesic curvature of each
//! boundary loop measures the taper; when it exceeds [`ChartOptions::taper_angle`], the seam
//! is treated as an ordinary cut (the region as a disk), [`Chart::period`] is `None`, and the
//! report gives the rotation that maps one side of the seam to the other, fitted by least
//! squares. A chart with an exact rotation period is not built yet.
//!
//! # Degenerate triangles
//!
//! A triangle whose quality 4√3·area / Σ edge² is below [`SLIVER_QUALITY`] has unbounded
//! cotangent weights. Such slivers are skipped in the ARAP energy: they contribute only a
//! small uniform (graph-Laplacian) term, which keeps the matrix positive definite, and they
//! are left out of the flip check and the distortion statistics. The report counts them.
//!
//! # References
//!
//! - L. Liu, L. Zhang, Y. Xu, C. Gotsman, S. J. Gortler, "A Local/Global Approach to Mesh
//!   Parameterization", Computer Graphics Forum 27(5), 2008 (SGP).
//! - W. T. Tutte, "How to draw a graph", Proc. London Math. Soc. 13, 1963; M. S. Floater,
//!   "Mean value coordinates", Computer Aided Geometric Design 20(1), 2003.
//! - S. J. Gortler, C. Gotsman, D. Thurston, "Discrete one-forms on meshes and applications to
//!   3D mesh parameterization", Computer Aided Geometric Design 23(2), 2006 (the annulus map).
//!
//! # Complexity
//!
//! Linear in the region's size for the topology and the cuts (Dijkstra: O(n log n)); the
//! factorization is that of a 2D Laplacian (nested-dissection-like fill, in practice about
//! O(n^1.5)); each ARAP iteration is one pass over the faces and two triangular solves.
//!
//! # Errors
//!
//! [`ChartError`]: an empty region, a face index out of range or repeated, a region that is not
//! edge-connected, a non-manifold or inconsistently wound region, a region with no area, and
//! topology that is not supported (handles).

pub mod arap;
pub mod cut;
pub mod init;
pub(crate) mod linear;
pub mod region;
pub mod report;

pub use report::{AngleStats, DistortionReport};

use crate::mesh::Mesh;
use glam::DVec2;
use serde::Serialize;

/// A triangle with quality 4√3·area / Σ edge² below this is a sliver (see the
/// [module documentation](self)). An equilateral triangle has quality 1.
pub const SLIVER_QUALITY: f64 = 1e-6;

/// How [`chart`] flattens a region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartOptions {
    /// The most ARAP iterations (local and global step). Default: 50.
    pub max_iterations: usize,
    /// ARAP stops when the energy changes by less than this fraction of itself.
    /// Default: 1e-6.
    pub tolerance: f64,
    /// An interior vertex whose angle deficit |2π − Σθ| exceeds this (radians) is a cone point
    /// and is cut to the border. Default: π/3.
    pub cone_deficit: f64,
    /// An annulus whose boundary loops turn by more than this (radians of total geodesic
    /// curvature) is tapered: its seam becomes an ordinary cut. Default: 0.05 (about 3°).
    pub taper_angle: f64,
    /// A point a tapered annulus's cut keeps away from (the first demonstrated unit): the cut
    /// runs from the first boundary loop's vertex farthest from it. Default: none.
    pub avoid: Option<crate::mesh::Vec3>,
}

impl ChartOptions {
    /// The documented defaults.
    pub const DEFAULT: ChartOptions = ChartOptions {
        max_iterations: 50,
        tolerance: 1e-6,
        cone_deficit: std::f64::consts::FRAC_PI_3,
        taper_angle: 0.05,
        avoid: None,
    };
}

impl Default for ChartOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where each face of the mesh sits in a chart: `slot[face]` is its index in `chart.faces`.
pub struct ChartIndex {
    slot: Vec<Option<u32>>,
}

impl ChartIndex {
    /// The index of `chart` over a mesh of `faces` faces.
    pub fn new(chart: &Chart, faces: usize) -> ChartIndex {
        let mut slot = vec![None; faces];
        for (i, &f) in chart.faces.iter().enumerate() {
            slot[f as usize] = Some(i as u32);
        }
        ChartIndex { slot }
    }

    /// The entry of `face` in the chart, if it is charted.
    pub fn entry(&self, face: u32) -> Option<usize> {
        self.slot[face as usize].map(|i| i as usize)
    }
}

/// The topology of a region, as [`chart`] classified it before cutting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TopologyKind {
    /// One boundary loop, χ = 1.
    Disk,
    /// Two boundary loops, χ = 0: the side of a cylinder or a lampshade.
    Annulus,
    /// No boundary loop, genus 0: cut open before flattening.
    Closed,
    /// Genus 0 with three or more boundary loops: cut to a disk.
    MultiplyConnected {
        /// The number of boundary loops.
        loops: usize,
    },
    /// Genus above 0 (handles), with any number of boundary loops: cut to a disk.
    Handles {
        /// The number of boundary loops.
        loops: usize,
        /// The number of handles.
        genus: usize,
    },
}

/// Why ARAP stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The relative energy change fell below [`ChartOptions::tolerance`].
    Converged,
    /// The energy reached zero (to rounding): the region is developable and the chart exact.
    ZeroEnergy,
    /// [`ChartOptions::max_iterations`] ran out.
    IterationLimit,
}

/// A flattened region.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The region's faces (mesh face indices), in the order the region listed them.
    pub faces: Vec<u32>,
    /// For each entry of `faces`, the UV of its three corners, in the order of
    /// `mesh.triangles[face]`. Across a seam, the corners of one vertex differ by the period.
    pub corner_uv: Vec<[DVec2; 3]>,
    /// For each mesh vertex, the UV of its "home" copy: for a seam vertex the copy on the near
    /// side of the seam, for a cut vertex one of its copies; NaN for vertices outside the region.
    pub vertex_uv: Vec<DVec2>,
    /// The translation period of a seamless annulus: the surface point at `u` is also at
    /// `u + period`. The chart is turned so that the period runs along +u.
    pub period: Option<DVec2>,
    /// The mesh edges (vertex pairs, lower index first) that the chart cut open: cone cuts,
    /// the cut of a closed or multiply connected region, and the seam of an annulus.
    pub cut_edges: Vec<[u32; 2]>,
    /// The cut edges that are an annulus's seam, where the chart is periodic: the UV
    /// difference along any edge is the same from both of its faces.
    pub seam_edges: Vec<[u32; 2]>,
    /// How good the chart is.
    pub report: DistortionReport,
}

/// Why a region cannot be charted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ChartError {
    /// The region lists no face.
    #[error("the region has no face")]
    EmptyRegion,
    /// A face index is not below the mesh's triangle count.
    #[error("region entry {position} is face {face}, but the mesh has {faces} faces")]
    FaceOutOfRange {
        /// Where in the region list.
        position: usize,
        /// The face index.
        face: u32,
        /// The mesh's face count.
        faces: usize,
    },
    /// A face is listed twice.
    #[error("face {face} is listed twice in the region")]
    DuplicateFace {
        /// The face index.
        face: u32,
    },
    /// A face uses one vertex twice (the welder removes such faces).
    #[error("face {face} uses one vertex twice")]
    RepeatedVertex {
        /// The face index.
        face: u32,
    },
    /// The region falls apart into pieces that share no edge.
    #[error(
        "the region is not edge-connected: face {face} cannot be reached from face {first} \
         across edges ({components} pieces)"
    )]
    NotConnected {
        /// The region's first face.
        first: u32,
        /// A face in another piece.
        face: u32,
        /// The number of pieces.
        components: usize,
    },
    /// An edge has more than two faces of the region.
    #[error("edge {a}–{b} has {faces} faces of the region (a region must be manifold)")]
    NonManifoldEdge {
        /// The edge's lower vertex.
        a: u32,
        /// The edge's higher vertex.
        b: u32,
        /// How many region faces use it.
        faces: usize,
    },
    /// The faces around a vertex form more than one fan (a bow tie).
    #[error("vertex {vertex} joins {fans} separate fans of region faces (non-manifold vertex)")]
    NonManifoldVertex {
        /// The vertex.
        vertex: u32,
        /// How many fans meet there.
        fans: usize,
    },
    /// Two faces traverse their shared edge in the same direction.
    #[error("faces {f} and {g} are wound inconsistently across edge {a}–{b}")]
    InconsistentWinding {
        /// One face.
        f: u32,
        /// The other face.
        g: u32,
        /// The edge's lower vertex.
        a: u32,
        /// The edge's higher vertex.
        b: u32,
    },
    /// Every face of the region has (nearly) zero area.
    #[error("the region has no area: all its {faces} faces are degenerate")]
    NoArea {
        /// The region's face count.
        faces: usize,
    },
    /// The region's topology is not one [`chart`] can flatten.
    #[error(
        "unsupported topology: {loops} boundary loops and Euler characteristic {euler} \
         (genus {genus}); only genus 0 regions are charted"
    )]
    UnsupportedTopology {
        /// The number of boundary loops.
        loops: usize,
        /// V − E + F.
        euler: i64,
        /// The genus, (2 − χ − loops) / 2.
        genus: i64,
    },
    /// The sparse factorization failed: the system is not positive definite, which for a
    /// valid region means that its geometry is degenerate beyond what slivers explain.
    #[error("the {stage} system could not be factored: {reason}")]
    Solver {
        /// Which system.
        stage: &'static str,
        /// What the solver said.
        reason: String,
    },
}

/// Flattens `region` (face indices into `mesh`) into a chart; see the
/// [module documentation](self).
///
/// # Errors
///
/// See [`ChartError`]. The mesh must be welded ([`crate::mesh::weld`]) for its adjacency to
/// exist; an unwelded mesh gives a region that is not edge-connected.
pub fn chart(mesh: &Mesh, region: &[u32], options: &ChartOptions) -> Result<Chart, ChartError> {
    let local = region::Region::new(mesh, region)?;
    let plan = cut::plan(&local, options)?;
    let init = init::initial_map(&local, &plan)?;
    let outcome = arap::solve(&local, &plan.layout, &init, options)?;
    Ok(report::assemble(mesh, &local, &plan, outcome))
}
