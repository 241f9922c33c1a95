//! Cut a charted surface region along unit polygons, watertight by construction.
//!
//! [`imprint`] takes a mesh, a region of it with one UV triangle per face ([`UvRegion`]) and
//! unit polygons placed in UV ([`Placed`]), and returns the whole mesh with the region's faces
//! split along the units' boundaries, each output face labelled inside or outside a unit
//! ([`Imprint`]). There is no general polygon clipping; everything happens inside one convex
//! triangle at a time:
//!
//! 1. The units are unioned in 2D ([`super::union`]), so overlapping units merge, and their
//!    rings are oriented with the inside on the left.
//! 2. Per region face (`classify`): the unit vertices inside it, the points where a ring edge
//!    crosses one of its sides, and the pieces of ring between them. A crossing is a parameter
//!    `t` on the *undirected* mesh edge, computed from that edge's two UVs in its canonical
//!    direction (lower vertex index first), so both faces of the edge compute the same `t`. A
//!    point within ε of a mesh vertex snaps to it; a unit vertex within ε of a side moves onto
//!    it. ε is `ImprintOptions::epsilon` times the diagonal of the region's UV box, and at least
//!    `ImprintOptions::weld_margin` times the weld tolerance in UV, so that no two output
//!    vertices are close enough for a weld to merge them.
//! 3. Per mesh edge: the first region face (in region order) to see crossings on it creates
//!    their vertices, at the linear blend of the edge's ends in 3D; every other face of the edge
//!    reuses them, and must see the same number (across an annulus seam the two faces see the
//!    same crossings through two shifted copies of a unit, in two UV frames).
//! 4. Per cut face (`triangulate`): a spade CDT of its corners, its side points in order and
//!    its interior unit vertices, constrained by its split sides and the ring pieces; triangles
//!    outside the loop are dropped, and a split that lands on a side is asserted against (it
//!    would be a crack). Points are lifted to 3D by barycentric coordinates in the face's own UV
//!    triangle. Faces outside the region that share a cut edge are split at the same points.
//! 5. Labels: a small triangle that holds a ring piece as one of its edges is inside when the
//!    piece runs counter-clockwise around it. The rest are filled in by a flood fill that does
//!    not cross ring edges; a component that touches no ring is tested with an exact
//!    winding-number test (`robust::orient2d`).
//!
//! Parts of a unit outside the region are simply never met by a region face: the unit is cut at
//! the region's border.
//!
//! # Preconditions
//!
//! The mesh satisfies [`Mesh::sanity_check`]. Every region face that a unit boundary touches has
//! a counter-clockwise UV triangle (the chart preserves orientation there).
//!
//! # Complexity
//!
//! Candidate segments are found through a uniform grid over the region's UV box with about one
//! cell per face, so the work is linear in the number of faces plus the number of (face,
//! segment) contacts; steps 2 and 4 run in parallel over faces.
//!
//! # Errors
//!
//! See [`ImprintError`]: each variant names the face, unit or edge at fault.
//!
//! # References
//!
//! - J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
//!   Predicates", Discrete & Computational Geometry 18(3), 1997.
//! - L. P. Chew, "Constrained Delaunay triangulations", Algorithmica 4, 1989.

mod classify;
mod label;
mod steps;
mod triangulate;

pub(crate) use label::{loops as boundary_loops, winding};

pub(crate) use steps::imprint_rings;

use super::union;
use crate::mesh::Mesh;
use crate::shape::Placed;
use glam::{DVec2, DVec3};
use thiserror::Error;

/// The largest UV coordinate accepted: products of three must stay finite for the exact
/// orientation predicates (Shewchuk 1997), and spade refuses larger values too.
pub const MAX_COORDINATE: f64 = 1e100;

/// A charted region: its faces and, per face, the UV of its three corners in the order of
/// `mesh.triangles[face]`. UVs are per face so that a seam can give one vertex two UVs.
#[derive(Clone, Copy, Debug)]
pub struct UvRegion<'a> {
    /// The region's faces (indices into `mesh.triangles`), each at most once.
    pub faces: &'a [u32],
    /// `corner_uv[i]` is the UV of the corners of `faces[i]`.
    pub corner_uv: &'a [[DVec2; 3]],
}

/// How [`imprint`] snaps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImprintOptions {
    /// The snapping distance ε as a fraction of the diagonal of the region's UV box: crossings
    /// and unit vertices within ε of a mesh vertex become it, unit vertices within ε of a side
    /// move onto it. Default: 1e-9.
    pub epsilon: f64,
    /// ε is at least this many times the weld tolerance ([`WeldOptions::DEFAULT`] of the
    /// mesh's bounding box diagonal), measured in UV at the region's mean scale: a unit vertex
    /// that close to a side or a corner becomes a point of it, so that no two output vertices
    /// lie within the weld tolerance of each other (welding them would leave zero-area
    /// slivers). The margin covers the chart's stretch. Default: 4.
    ///
    /// [`WeldOptions::DEFAULT`]: crate::mesh::weld::WeldOptions::DEFAULT
    pub weld_margin: f64,
}

impl ImprintOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: ImprintOptions = ImprintOptions {
        epsilon: 1e-9,
        weld_margin: 4.0,
    };
}

impl Default for ImprintOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where an output vertex comes from, for lifting and for blending normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VertexOrigin {
    /// An input vertex, kept with its index.
    Vertex(u32),
    /// A point on the input edge `a < b`: `(1 − t) a + t b`.
    Edge {
        /// The lower vertex.
        a: u32,
        /// The higher vertex.
        b: u32,
        /// The parameter from `a` to `b`.
        t: f64,
    },
    /// A point inside an input face, by barycentric coordinates of its corners.
    Face {
        /// The input face.
        face: u32,
        /// Its three corners (input vertex indices).
        corners: [u32; 3],
        /// The weights of its three corners.
        barycentric: DVec3,
    },
}

/// The imprinted mesh.
#[derive(Clone, Debug)]
pub struct Imprint {
    /// The whole mesh: input vertices keep their indices and positions, new vertices follow.
    pub mesh: Mesh,
    /// Per output face: inside a unit.
    pub inside: Vec<bool>,
    /// Per output face: how many nested rings surround it, 0 outside every unit (so `inside`
    /// is `level > 0`). [`imprint`] gives levels 0 and 1; extra rings given to
    /// [`imprint_nested`] (the insets of a profile) add one level each.
    pub level: Vec<u32>,
    /// Per output face: part of the region.
    pub in_region: Vec<bool>,
    /// Per output face: the input face it is part of.
    pub face_origin: Vec<u32>,
    /// Per output face in the region: the UV of its corners (in its input face's frame).
    pub face_uv: Vec<Option<[DVec2; 3]>>,
    /// Per output vertex: where it comes from.
    pub vertex_origin: Vec<VertexOrigin>,
    /// The boundaries of the inside patches as vertex cycles, each running with the inside on
    /// its left (as the inside faces traverse their edges).
    pub boundary_loops: Vec<Vec<u32>>,
}

/// Why an imprint failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ImprintError {
    /// `faces` and `corner_uv` differ in length.
    #[error("the region lists {faces} faces but {uvs} UV triangles")]
    RegionLength {
        /// `faces.len()`.
        faces: usize,
        /// `corner_uv.len()`.
        uvs: usize,
    },
    /// A region entry names a face the mesh does not have.
    #[error("region entry {index} names face {face}, but the mesh has {count} faces")]
    FaceOutOfRange {
        /// The entry.
        index: usize,
        /// The face it names.
        face: u32,
        /// How many faces the mesh has.
        count: usize,
    },
    /// A face is in the region twice.
    #[error("face {face} is listed twice in the region (entries {first} and {second})")]
    DuplicateFace {
        /// The face.
        face: u32,
        /// Its first entry.
        first: usize,
        /// Its second entry.
        second: usize,
    },
    /// A UV is NaN or infinite.
    #[error("the UV of region face {face} is not finite")]
    NonFiniteUv {
        /// The face.
        face: u32,
    },
    /// A face that a unit boundary cuts has a flipped or zero-area UV triangle.
    #[error("region face {face} is cut by a unit, but its UV triangle is flipped or degenerate")]
    InvertedUv {
        /// The face.
        face: u32,
    },
    /// A UV beyond ±[`MAX_COORDINATE`], or a cut point too close to zero for the triangulation.
    #[error("region face {face} has a UV out of the supported range (|u|, |v| ≤ 1e100)")]
    UvOutOfRange {
        /// The face.
        face: u32,
    },
    /// Two distinct cut points of a face have the same UV (units touching closer than
    /// floating point resolves).
    #[error("two cut points of region face {face} have the same UV")]
    CoincidentPoints {
        /// The face.
        face: u32,
    },
    /// A polygon coordinate is NaN or infinite.
    #[error("unit {unit}, ring {ring} (0 = outer), vertex {vertex} is not finite")]
    NonFinitePolygon {
        /// Index into the units.
        unit: usize,
        /// 0 for the outer ring, 1 + i for hole i.
        ring: usize,
        /// Index in the ring.
        vertex: usize,
    },
    /// A ring with fewer than three distinct points or no area.
    #[error("unit {unit}, ring {ring} (0 = outer) has fewer than three distinct points or no area")]
    DegeneratePolygon {
        /// Index into the units.
        unit: usize,
        /// 0 for the outer ring, 1 + i for hole i.
        ring: usize,
    },
    /// The faces on one mesh edge disagree on how many unit crossings it has: across a seam,
    /// the caller placed a unit on one side without its shifted copy on the other.
    #[error(
        "mesh edge {edge:?} has {first} unit crossings seen from face {first_face} but {other} \
         from face {other_face} ({})",
        match units.as_slice() {
            [] => "a unit crosses a seam without its shifted copy?".to_owned(),
            [unit] => format!(
                "unit {unit} crosses a cut of the region's chart there, and its surroundings \
                 cannot be laid flat on both sides of it"
            ),
            units => format!(
                "units {units:?} cross a cut of the region's chart there, and their \
                 surroundings cannot be laid flat on both sides of it"
            ),
        }
    )]
    SeamMismatch {
        /// The edge's vertices.
        edge: [u32; 2],
        /// The face that created the crossings.
        first_face: u32,
        /// How many it saw.
        first: usize,
        /// The face that disagrees.
        other_face: u32,
        /// How many it saw.
        other: usize,
        /// The imprint's ε in UV: unit vertices that near a side were moved onto it.
        snap: f64,
        /// The units ([`Placed::unit`]) whose polygons cross the edge in either face's UV.
        units: Vec<u32>,
    },
}

/// A unit boundary piece endpoint within one face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Ref {
    /// Corner `j` of the face.
    Corner(u8),
    /// Merged event `i` (ascending canonical `t`) of side `k`.
    Side(u8, u32),
    /// Interior unit vertex `i` of the face.
    Interior(u32),
}

/// The unioned rings as points and directed segments (inside on the left), with the level on
/// the left of each segment.
pub(crate) struct SegmentSet {
    pub points: Vec<DVec2>,
    pub segments: Vec<[u32; 2]>,
    pub levels: Vec<u32>,
    pub rings: Vec<Vec<DVec2>>,
}

/// A uniform grid of segment ids over a UV box.
struct Grid(crate::cells::Grid);

impl Grid {
    /// The segments of `set` over `[lo, hi]`, in about `cells` cells (at most 4096 a side).
    fn new(set: &SegmentSet, lo: DVec2, hi: DVec2, cells: usize) -> Grid {
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let cell = (size.x * size.y / cells.max(1) as f64).sqrt();
        let boxes = set.segments.iter().map(|&[a, b]| {
            let (p, q) = (set.points[a as usize], set.points[b as usize]);
            (p.min(q), p.max(q))
        });
        Grid(crate::cells::Grid::new(lo, hi, cell, 4096, boxes))
    }

    /// The segments whose boxes share a cell with the box `[lo, hi]`, each once, into `out`.
    fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        if let Some(range) = self.0.range(lo, hi) {
            out.extend(self.0.items_in(range));
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// Cuts `region` of `mesh` along the union of `units`. See the module documentation.
pub fn imprint(
    mesh: &Mesh,
    region: &UvRegion,
    units: &[Placed],
    options: &ImprintOptions,
) -> Result<Imprint, ImprintError> {
    imprint_nested(mesh, region, units, &[], options)
}

/// Cuts `region` of `mesh` along the union of `units` and along `inner` rings nested in it:
/// each `inner` ring has its filled side on its left (outer rings counter-clockwise, holes
/// clockwise) and lies strictly inside the union, and the rings of one inset level strictly
/// inside those of the level before. [`Imprint::level`] counts the rings around each face.
/// The rings are taken as they are (no union); rings that cross one another give levels that
/// are plain winding numbers.
///
/// # Errors
///
/// As [`imprint`]; a non-finite or degenerate inner ring is
/// [`ImprintError::NonFinitePolygon`] or [`ImprintError::DegeneratePolygon`] with `unit` equal
/// to `units.len()` plus its index in `inner`.
pub fn imprint_nested(
    mesh: &Mesh,
    region: &UvRegion,
    units: &[Placed],
    inner: &[(Vec<DVec2>, u32)],
    options: &ImprintOptions,
) -> Result<Imprint, ImprintError> {
    let mut rings: Vec<(Vec<DVec2>, u32)> =
        union::union(units)?.into_iter().map(|r| (r, 1)).collect();
    for (i, (ring, level)) in inner.iter().enumerate() {
        union::check_ring(units.len() + i, ring)?;
        rings.push((ring.clone(), *level));
    }
    imprint_rings(mesh, region, rings, options).map_err(|e| naming_units(e, mesh, region, units))
}

/// `error`, with the units a [`ImprintError::SeamMismatch`] is about filled in: those of
/// `units` (the polygons the rings were made from) that cross its edge.
pub(crate) fn naming_units(
    error: ImprintError,
    mesh: &Mesh,
    region: &UvRegion,
    units: &[Placed],
) -> ImprintError {
    let mut error = error;
    if let ImprintError::SeamMismatch {
        edge,
        first_face,
        other_face,
        snap,
        units: named,
        ..
    } = &mut error
    {
        *named = units_across(
            mesh,
            region,
            units,
            *edge,
            [*first_face, *other_face],
            *snap,
        );
    }
    error
}

/// The distance between two segments that do not cross: the least of their ends' distances
/// to the other segment.
fn segment_distance([a, b]: [DVec2; 2], [c, d]: [DVec2; 2]) -> f64 {
    let to = |p: DVec2, [s, t]: [DVec2; 2]| {
        let st = t - s;
        let k = ((p - s).dot(st) / st.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        p.distance(s + st * k)
    };
    to(a, [c, d])
        .min(to(b, [c, d]))
        .min(to(c, [a, b]))
        .min(to(d, [a, b]))
}

/// The units whose polygons cross mesh edge `edge` as one of `faces` (region faces) sees it
/// in UV, or come within the imprint's snapping distance of it, in ascending order.
fn units_across(
    mesh: &Mesh,
    region: &UvRegion,
    units: &[Placed],
    edge: [u32; 2],
    faces: [u32; 2],
    snap: f64,
) -> Vec<u32> {
    let sides: Vec<[DVec2; 2]> = (faces.iter())
        .filter_map(|&f| {
            let entry = region.faces.iter().position(|&g| g == f)?;
            let tri = mesh.triangles[f as usize];
            let uv = |v: u32| {
                tri.iter()
                    .position(|&w| w == v)
                    .map(|k| region.corner_uv[entry][k])
            };
            Some([uv(edge[0])?, uv(edge[1])?])
        })
        .collect();
    // A unit vertex within the imprint's ε of a side was moved onto it, so a unit that only
    // comes that near the edge can make the mismatch too: it counts as crossing.
    let crosses = |ring: &[DVec2]| {
        (0..ring.len()).any(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            (sides.iter()).any(|&[c, d]| {
                crate::shape::ring::segments_intersect(a, b, c, d)
                    || segment_distance([a, b], [c, d]) <= snap
            })
        })
    };
    let mut out: Vec<u32> = (units.iter())
        .filter(|p| crosses(&p.outer) || p.holes.iter().any(|h| crosses(h)))
        .map(|p| p.unit)
        .collect();
    if out.is_empty() {
        // No polygon crosses or touches the edge as either face sees it (the face that saw
        // more crossings may see a unit's copy from across a cut): the unit nearest the edge
        // made them.
        let distance = |ring: &[DVec2]| {
            (0..ring.len())
                .flat_map(|i| {
                    let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                    sides
                        .iter()
                        .map(move |&side| segment_distance([a, b], side))
                })
                .fold(f64::INFINITY, f64::min)
        };
        out.extend(
            (units.iter())
                .map(|p| (distance(&p.outer), p.unit))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .filter(|(d, _)| d.is_finite())
                .map(|(_, unit)| unit),
        );
    }
    out.sort_unstable();
    out.dedup();
    out
}
