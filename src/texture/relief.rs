//! Relief: the units of a charted region raised (bump) or sunk (emboss) with a profile, and
//! checked for the self-intersections an extrusion can cause. This is the entry point the
//! pipeline calls; [`imprint()`](super::imprint()) and [`extrude()`](super::extrude()) are its
//! steps for the flat profile.
//!
//! # Profiles
//!
//! Let `d(p)` be the UV distance from a point inside a unit to the unit's boundary (the
//! boundary of the union of overlapping units), `r` the shape's inradius (the largest `d`),
//! and `h` the signed depth. A vertex of the patch moves by `H(d) · n(p)`, with `n` the blended
//! normal of [`extrude`](super::extrude()):
//!
//! | profile   | `H(d)`                          | walls                                  |
//! |-----------|---------------------------------|----------------------------------------|
//! | `flat`    | `h`                             | vertical quads along the boundary      |
//! | `chamfer` | `sign(h) · min(d, |h|)`         | sloped at 45°, plateau at `|h|`        |
//! | `cone`    | `h · d / r`                     | straight to a point or ridge at `r`    |
//! | `dome`    | `h · sqrt(1 − (1 − d / r)²)`    | a quarter ellipse, flat top at `r`     |
//!
//! `flat` is exactly [`extrude`](super::extrude()). The others are zero on the boundary, so the
//! boundary stays where it is and the mesh keeps the imprint's topology: it is closed and
//! oriented whenever the imprint is. To give the profile vertices where it bends, inset rings
//! of each shape (curves `d = d_k`, see [`inset`]) are imprinted as nested constraint rings
//! ([`imprint_nested`](super::imprint::imprint_nested)): for `chamfer` rings evenly spaced up
//! to `|h|` (the plateau's edge; when `|h| ≥ r` it is a cone of slope 1) and for `cone` rings
//! evenly spaced in `d`, their number `ceil(max(r, |h|) / ring_spacing)` clamped to
//! `3..=max_rings`, and one more just short of the cone's top (`d = r (1 − 1/4n)`); for `dome`
//! rings at angles of the quarter ellipse (`d_k = r (1 − cos θ_k)`), as few as keep its chords
//! within the chordal tolerance `ε` ([`ReliefOptions::tolerance`]; see `dome_insets`), at
//! least 6, and one
//! more where the flat top inside it is within `ε` of the apex. An inset that vanishes (a thin
//! unit) adds no ring. Each inset ring's polygon is then simplified (Douglas–Peucker,
//! [`inset::simplify_rings`]) by `ε / sin α` where the profile's slope there is `α` (a corner
//! moved along a flat top leaves the surface by little; at most `4 ε`), and by no more than a
//! third of the gap to the neighbouring rings, so rings never cross: a 4 mm dome keeps about
//! 30 corners on its outline and fewer on each ring towards its top. Every vertex gets
//! `H(d)` from its own distance `d`, so mesh vertices between rings follow the profile too.
//! The rings are imprinted with the mesh, and each footprint is then triangulated by itself
//! (`relief::footprint`): its boundary (with its crossings of the mesh's edges, shared with the
//! outside faces), the input's vertices under it and its rings' corners, constrained by the
//! boundary and ring edges, so that the mesh's edges under a unit cut no ring (a 4 mm dome on a
//! coarse cylinder costs about 330 triangles, a unit on long slivers no longer holds their
//! pieces between every pair of rings). A footprint across a chart's seam keeps the imprint's
//! faces.
//! An interior edge whose two ends lie on the boundary (a chord across a neck where two units
//! barely overlap, or across a unit thinner than its first inset) would stay on the surface
//! while its faces rise, pinching the bump to zero thickness; each is split at its midpoint
//! first (`chord`), so that the profile raises it.
//!
//! # Checks
//!
//! - **Border walls** (flat profile): a unit cut at the region's border gets a wall on the
//!   border edge. Seen across that edge, the wall must leave into the material (emboss) or into
//!   the air (bump) *before* it reaches the neighbouring face outside the region; where the
//!   neighbour bends back within [`BORDER_ANGLE_TOLERANCE`] of the wall (an emboss at a cube's
//!   edge, a bump in a right-angled inner corner) the wall would lie on or cross the neighbour:
//!   [`ReliefError::BorderWall`] names the unit and the edge.
//! - **Self-intersections** ([`ReliefOptions::check_intersections`]): every face that moved is
//!   tested against the faces whose boxes it overlaps (a BVH of the result, exact
//!   triangle–triangle tests); the first hit is [`ReliefError::SelfIntersection`], which names
//!   the unit: an emboss deeper than the wall under it, bumps colliding in a tight concave spot.
//!
//! # Limitations
//!
//! The distance `d` is measured to the unit's own boundary only, not to the region's border:
//! a profiled unit cut at the border drops from `H(d)` to zero across the border faces.
//!
//! # Complexity
//!
//! The imprint's, plus one nearest-boundary query per patch vertex (a uniform grid of the
//! boundary segments) and the BVH pair search of the check, O(n log n).
//!
//! # Errors
//!
//! [`ReliefError`]: the imprint's and the extrusion's errors, a bad option, and the two checks.

mod checks;
mod chord;
mod footprint;
pub mod inset;
pub(crate) mod nearest;
mod profile;

pub(crate) use checks::check_intersections;
pub use profile::profile_height;

use super::extrude::{
    ExtrudeError, ExtrudeOptions, blended, extrude, input_region_normals, region_normals,
};
use super::imprint::{
    Imprint, ImprintError, ImprintOptions, UvRegion, imprint_rings, naming_units,
};
use super::union::{UnionShape, union_shapes};
use crate::index::OptIndex;
use crate::mesh::weld::WeldOptions;
use crate::mesh::{Mesh, Vec3};
use crate::shape::Placed;
use crate::vocab::Profile;
use glam::DVec2;
use inset::InsetCache;
use nearest::Nearest;
use profile::schedule;
use rayon::prelude::*;
use thiserror::Error;

/// How close (radians) a border wall may come to the neighbouring face before
/// [`ReliefError::BorderWall`]: 1°.
pub const BORDER_ANGLE_TOLERANCE: f64 = std::f64::consts::PI / 180.0;

/// What [`relief`] builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReliefOptions {
    /// The signed height: positive raises a bump, negative sinks an emboss (model units).
    /// Default: 0.5.
    pub depth: f64,
    /// The profile of the walls and the top. Default: [`Profile::Flat`].
    pub profile: Profile,
    /// The target distance between inset rings of the `dome` and `cone` profiles (model
    /// units). Default: 0.2 (half a 0.4 mm nozzle).
    pub ring_spacing: f64,
    /// The most inset rings per unit. Default: 12.
    pub max_rings: u32,
    /// The chordal tolerance (model units): the `dome` profile's rings are placed, and every
    /// inset ring's polygon simplified, so that the surface stays within it of the ideal
    /// profile. Default: 0.01 (mm).
    pub tolerance: f64,
    /// Whether to test the result for self-intersections at the moved faces. Default: true.
    pub check_intersections: bool,
    /// How the imprint snaps. Default: [`ImprintOptions::DEFAULT`].
    pub imprint: ImprintOptions,
}

impl ReliefOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: ReliefOptions = ReliefOptions {
        depth: 0.5,
        profile: Profile::Flat,
        ring_spacing: 0.2,
        max_rings: 12,
        tolerance: 0.01,
        check_intersections: true,
        imprint: ImprintOptions::DEFAULT,
    };
}

impl Default for ReliefOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One patch of the relief: a unit, or several overlapping units merged.
#[derive(Clone, Debug, PartialEq)]
pub struct ReliefShape {
    /// The [`Placed::unit`] ids of the placed polygons it is made of, ascending, no repeats.
    pub units: Vec<u32>,
    /// The area of its polygon in UV (outer ring minus holes), also the part outside the region.
    pub uv_area: f64,
    /// The inradius of its polygon in UV (0 for the flat profile, which does not need it).
    pub inradius: f64,
    /// How many inset rings were imprinted for it.
    pub rings: u32,
    /// The 3D area of its imprinted patch on the surface, before moving.
    pub footprint_area: f64,
    /// The 3D area of its moved faces (the top cap for `flat`).
    pub top_area: f64,
    /// The area-weighted centroid of its imprinted patch, before moving (just under a convex
    /// surface).
    pub footprint_center: Vec3,
}

/// The result of [`relief`].
#[derive(Clone, Debug)]
pub struct Relief {
    /// The textured mesh: closed and oriented when the input is.
    pub mesh: Mesh,
    /// The patches, in the order of the union.
    pub shapes: Vec<ReliefShape>,
    /// Per face of `mesh`: the index in `shapes` of the patch it belongs to (moved faces and
    /// walls), or none.
    pub face_shape: Vec<OptIndex>,
    /// The imprinted surface before anything moved: the input cut along the units'
    /// boundaries, closed and oriented when the input is. Its faces are the first faces of
    /// `mesh`, in the same order, and its vertices keep their indices in `mesh`; a vertex on a
    /// patch boundary also keeps its position there.
    pub base: Mesh,
    /// Per face of `base`: the input face it is part of.
    pub base_origin: Vec<u32>,
    /// Per face of `base`: inside a unit (the faces that moved).
    pub base_inside: Vec<bool>,
    /// The boundaries of the inside patches of `base` as vertex cycles, each with the inside
    /// on its left ([`Imprint::boundary_loops`]).
    pub boundary_loops: Vec<Vec<u32>>,
    /// The signed depth it was made with ([`ReliefOptions::depth`]).
    pub depth: f64,
}

/// Why a relief failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ReliefError {
    /// The imprint failed.
    #[error(transparent)]
    Imprint(#[from] ImprintError),
    /// The extrusion failed (non-finite depth, a vanishing normal).
    #[error(transparent)]
    Extrude(#[from] ExtrudeError),
    /// `ring_spacing` is not a positive finite number.
    #[error("the ring spacing {spacing} is not a positive number")]
    RingSpacing {
        /// The spacing given.
        spacing: f64,
    },
    /// `tolerance` is not a positive finite number.
    #[error("the chordal tolerance {tolerance} is not a positive number")]
    Tolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// A wall at the region's border would lie on or cross the neighbouring face.
    #[error(
        "unit {unit} is cut at the region's border at edge {edge:?}, where its wall would lie \
         on the neighbouring face outside the region; keep the unit inside the region or \
         choose a region that includes that face"
    )]
    BorderWall {
        /// The unit ([`Placed::unit`]).
        unit: u32,
        /// The border edge (output vertices of the imprint).
        edge: [u32; 2],
    },
    /// An image unit's surface could not be refined within its limits ([`super::height`]).
    #[error(transparent)]
    Height(#[from] super::height::HeightError),
    /// The extruded unit intersects the rest of the solid.
    #[error(
        "unit {unit} makes the solid intersect itself (face {face} meets face {other}): it is \
         deeper than the wall under it, or it collides with its surroundings; reduce the depth"
    )]
    SelfIntersection {
        /// The unit ([`Placed::unit`]).
        unit: u32,
        /// A moved face of the output.
        face: u32,
        /// The face it meets.
        other: u32,
    },
}

/// Raises or sinks `placed` on `region` of `mesh` with `options.profile`; see the
/// [module documentation](self).
///
/// # Errors
///
/// See [`ReliefError`].
pub fn relief(
    mesh: &Mesh,
    region: &UvRegion,
    placed: &[Placed],
    options: &ReliefOptions,
) -> Result<Relief, ReliefError> {
    relief_counted(mesh, region, placed, options).map(|(relief, _)| relief)
}

/// [`relief`], with how its footprints were made.
///
/// # Errors
///
/// See [`ReliefError`].
pub fn relief_counted(
    mesh: &Mesh,
    region: &UvRegion,
    placed: &[Placed],
    options: &ReliefOptions,
) -> Result<(Relief, FootprintCounts), ReliefError> {
    check_options(options)?;
    // A profile whose footprints, triangulated by themselves, fail a check is made again
    // with every ring imprinted with the mesh, which follows the surface more closely.
    relief_with(mesh, region, placed, options, true).or_else(|e| match options.profile {
        Profile::Flat => Err(e),
        _ => relief_with(mesh, region, placed, options, false).map(|(relief, counts)| {
            let retried = FootprintCounts {
                retried: true,
                ..counts
            };
            (relief, retried)
        }),
    })
}

/// [`relief`], with the footprints triangulated by themselves when `footprints` is set.
fn relief_with(
    mesh: &Mesh,
    region: &UvRegion,
    placed: &[Placed],
    options: &ReliefOptions,
    footprints: bool,
) -> Result<(Relief, FootprintCounts), ReliefError> {
    let depth = options.depth;
    let union = union_shapes(placed)?;
    let mut rings = RingSet::new(&union, options);
    let outlines_and_insets = std::mem::take(&mut rings.rings);
    let (mut im, counts) =
        imprint_footprints(mesh, region, outlines_and_insets, options, footprints)
            .map_err(|e| naming_units(e, mesh, region, placed))?;
    if options.profile != Profile::Flat {
        chord::split_chords(&mut im, mesh);
    }
    let nearest = Nearest::new(union.iter().map(|s| s.rings.as_slice()));
    let unit_of = |s: OptIndex| -> u32 {
        s.index()
            .and_then(|s| union.get(s))
            .and_then(|shape: &UnionShape| shape.units.first())
            .map_or(0, |&u| placed[u].unit)
    };
    // The shape of every inside face, from the boundary nearest its UV centroid.
    let face_shape_in: Vec<OptIndex> = (0..im.mesh.triangles.len())
        .into_par_iter()
        .map(|f| match (im.inside[f], im.face_uv[f]) {
            (true, Some(uv)) => nearest
                .nearest((uv[0] + uv[1] + uv[2]) / 3.0)
                .map_or(OptIndex::NONE, |(_, s)| OptIndex::some(s)),
            _ => OptIndex::NONE,
        })
        .collect();
    let normals = if options.profile == Profile::Flat {
        region_normals(&im)
    } else {
        input_region_normals(mesh, region.faces)
    };
    let (mut out, face_shape) = if options.profile == Profile::Flat {
        checks::check_border_walls(&im, &normals, depth, &face_shape_in, &unit_of)?;
        flat(&im, &face_shape_in, depth)?
    } else {
        let out = displace(&im, &normals, &nearest, &rings.inradius, options)?;
        (out, face_shape_in.clone())
    };
    let mut shapes = relief_shapes(&union, placed, &rings);
    measure_patches(&mut shapes, &face_shape_in, &im.mesh, &out);
    if options.check_intersections {
        check_intersections(&out, &face_shape, &unit_of)?;
    }
    if options.profile != Profile::Flat {
        drop_unused_vertices(&mut im, &mut out);
    }
    let relief = Relief {
        mesh: out,
        shapes,
        face_shape,
        base: im.mesh,
        base_origin: im.face_origin,
        base_inside: im.inside,
        boundary_loops: im.boundary_loops,
        depth,
    };
    Ok((relief, counts))
}

/// Drops the vertices that no face of `out` uses (the input's vertices under a footprint that
/// its own triangulation left out), from `out` and from the imprint, whose mesh has the same
/// vertices; the others keep their order.
fn drop_unused_vertices(im: &mut Imprint, out: &mut Mesh) {
    let n = out.positions.len();
    let mut used = vec![false; n];
    for t in &out.triangles {
        t.iter().for_each(|&v| used[v as usize] = true);
    }
    if used.iter().all(|&u| u) {
        return;
    }
    let mut index: Vec<Option<u32>> = vec![None; n];
    let mut next = 0u32;
    for v in 0..n {
        if used[v] {
            index[v] = Some(next);
            out.positions[next as usize] = out.positions[v];
            im.mesh.positions[next as usize] = im.mesh.positions[v];
            im.vertex_origin[next as usize] = im.vertex_origin[v];
            next += 1;
        }
    }
    for positions in [&mut out.positions, &mut im.mesh.positions] {
        positions.truncate(next as usize);
    }
    im.vertex_origin.truncate(next as usize);
    // Every face's vertices and every loop's are used.
    let renumber = |v: &mut u32| *v = index[*v as usize].unwrap_or(*v);
    for t in out.triangles.iter_mut().chain(im.mesh.triangles.iter_mut()) {
        t.iter_mut().for_each(renumber);
    }
    im.boundary_loops.iter_mut().flatten().for_each(renumber);
}

/// [`ReliefError`] for a non-finite depth, ring spacing or tolerance.
fn check_options(options: &ReliefOptions) -> Result<(), ReliefError> {
    let depth = options.depth;
    if !depth.is_finite() {
        return Err(ExtrudeError::NonFiniteDepth { depth }.into());
    }
    if !(options.ring_spacing.is_finite() && options.ring_spacing > 0.0) {
        return Err(ReliefError::RingSpacing {
            spacing: options.ring_spacing,
        });
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(ReliefError::Tolerance {
            tolerance: options.tolerance,
        });
    }
    Ok(())
}

/// The rings to imprint: every shape's outline (level 1) and, for a profile, its inset rings
/// (levels 2, 3, …), with each shape's inradius and number of insets.
struct RingSet {
    rings: Vec<(Vec<DVec2>, u32)>,
    inradius: Vec<f64>,
    ring_count: Vec<u32>,
}

impl RingSet {
    fn new(union: &[UnionShape], options: &ReliefOptions) -> RingSet {
        let mut set = RingSet {
            rings: Vec::new(),
            inradius: vec![0.0; union.len()],
            ring_count: vec![0; union.len()],
        };
        for shape in union {
            set.rings.extend(shape.rings.iter().map(|r| (r.clone(), 1)));
        }
        if options.profile != Profile::Flat {
            let shapes: Vec<&[Vec<DVec2>]> = union.iter().map(|s| s.rings.as_slice()).collect();
            let all = InsetCache::default()
                .insets_all(&shapes, options.tolerance / 8.0, |r| schedule(options, r));
            for (s, (r, insets)) in all.into_iter().enumerate() {
                set.inradius[s] = r;
                set.ring_count[s] = insets.len() as u32;
                for (k, (_, inset)) in insets.into_iter().enumerate() {
                    set.rings
                        .extend(inset.into_iter().map(|ring| (ring, 2 + k as u32)));
                }
            }
        }
        set
    }
}

/// How the footprints of a relief were made ([`relief_counted`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FootprintCounts {
    /// Patches triangulated by themselves from their outline and inset rings.
    pub by_outline: usize,
    /// Patches whose inset rings were imprinted with the mesh (the old path), because their
    /// own triangulation failed, or they straddle a seam or the region's border.
    pub imprinted: usize,
    /// Whether the whole relief was made again with every ring imprinted, because the first
    /// attempt failed a check.
    pub retried: bool,
}

/// The imprint of the outlines, each footprint then triangulated by itself with its inset
/// rings ([`footprint`]); the rings of the footprints that cannot be are imprinted with the
/// mesh in a second imprint. Without `footprints` (or without rings), every ring is imprinted.
fn imprint_footprints(
    mesh: &Mesh,
    region: &UvRegion,
    rings: Vec<(Vec<DVec2>, u32)>,
    options: &ReliefOptions,
    footprints: bool,
) -> Result<(Imprint, FootprintCounts), ImprintError> {
    let (outlines, insets): (Vec<_>, Vec<_>) =
        rings.into_iter().partition(|(_, level)| *level <= 1);
    if insets.is_empty() || !footprints {
        let all = outlines.into_iter().chain(insets).collect();
        return Ok((
            imprint_rings(mesh, region, all, &options.imprint)?,
            FootprintCounts::default(),
        ));
    }
    let eps = options.imprint.weld_margin
        * WeldOptions::DEFAULT.relative_tolerance
        * mesh.bounds().diagonal();
    let inset_rings: Vec<&[DVec2]> = insets.iter().map(|(r, _)| r.as_slice()).collect();
    let first = imprint_rings(mesh, region, outlines.clone(), &options.imprint)?;
    let made = footprint::retriangulate(&first, mesh, &inset_rings, eps, options.tolerance);
    drop(first);
    if made.left.is_empty() {
        let counts = FootprintCounts {
            by_outline: made.done,
            imprinted: made.kept,
            retried: false,
        };
        return Ok((made.imprint, counts));
    }
    // The rings that no footprint of its own holds, imprinted with the mesh.
    let left = made.left;
    drop(made.imprint);
    let mut with_left = outlines.clone();
    with_left.extend(left.iter().map(|&r| insets[r].clone()));
    let second = imprint_rings(mesh, region, with_left, &options.imprint)?;
    let made = footprint::retriangulate(&second, mesh, &inset_rings, eps, options.tolerance);
    if made.left.iter().any(|r| left.binary_search(r).is_err()) {
        // A footprint made in the first round failed in the second: every ring imprinted.
        let all = outlines.into_iter().chain(insets).collect();
        return Ok((
            imprint_rings(mesh, region, all, &options.imprint)?,
            FootprintCounts::default(),
        ));
    }
    let counts = FootprintCounts {
        by_outline: made.done,
        imprinted: made.kept,
        retried: false,
    };
    Ok((made.imprint, counts))
}

/// The flat profile: the imprint extruded by `depth`, with the patch of every face (the walls
/// take the patch of their first vertex).
fn flat(
    im: &Imprint,
    face_shape_in: &[OptIndex],
    depth: f64,
) -> Result<(Mesh, Vec<OptIndex>), ReliefError> {
    let out = extrude(im, &ExtrudeOptions { depth })?;
    let mut face_shape = face_shape_in.to_vec();
    let mut vertex_shape = vec![OptIndex::NONE; im.mesh.positions.len()];
    for (t, &s) in im.mesh.triangles.iter().zip(face_shape_in) {
        if s.is_some() {
            t.iter().for_each(|&v| vertex_shape[v as usize] = s);
        }
    }
    for t in &out.triangles[im.mesh.triangles.len()..] {
        face_shape.push(vertex_shape[t[0] as usize]);
    }
    Ok((out, face_shape))
}

/// One [`ReliefShape`] per shape of the union, not yet measured.
fn relief_shapes(union: &[UnionShape], placed: &[Placed], rings: &RingSet) -> Vec<ReliefShape> {
    union
        .iter()
        .enumerate()
        .map(|(s, shape)| {
            let mut units: Vec<u32> = shape.units.iter().map(|&u| placed[u].unit).collect();
            units.sort_unstable();
            units.dedup();
            ReliefShape {
                units,
                uv_area: inset::shape_area(&shape.rings),
                inradius: rings.inradius[s],
                rings: rings.ring_count[s],
                footprint_area: 0.0,
                top_area: 0.0,
                footprint_center: Vec3::ZERO,
            }
        })
        .collect()
}

/// Each patch's footprint area and area-weighted centre on `base`, and its moved area on
/// `out`, from the patch of every face of `base`.
pub(crate) fn measure_patches(
    shapes: &mut [ReliefShape],
    face_shape: &[OptIndex],
    base: &Mesh,
    out: &Mesh,
) {
    for (f, s) in face_shape.iter().enumerate() {
        if let Some(s) = s.index() {
            let area = 0.5 * base.face_cross(f).length();
            let [a, b, c] = base.corners(f);
            let shape = &mut shapes[s];
            shape.footprint_area += area;
            shape.footprint_center += (a + b + c) * (area / 3.0);
            shape.top_area += 0.5 * out.face_cross(f).length();
        }
    }
    for shape in shapes {
        if shape.footprint_area > 0.0 {
            shape.footprint_center /= shape.footprint_area;
        }
    }
}

/// The profiled patch: every inside vertex off the boundary moves by `H(d) · n`.
fn displace(
    im: &Imprint,
    normals: &[Vec3],
    nearest: &Nearest,
    inradius: &[f64],
    options: &ReliefOptions,
) -> Result<Mesh, ReliefError> {
    let nv = im.mesh.positions.len();
    let mut uv: Vec<Option<DVec2>> = vec![None; nv];
    for (f, t) in im.mesh.triangles.iter().enumerate() {
        if let (true, Some(c)) = (im.inside[f], im.face_uv[f]) {
            for k in 0..3 {
                uv[t[k] as usize].get_or_insert(c[k]);
            }
        }
    }
    for lp in &im.boundary_loops {
        for &v in lp {
            uv[v as usize] = None;
        }
    }
    let positions: Vec<Vec3> = (0..nv)
        .into_par_iter()
        .map(|v| {
            let base = im.mesh.positions[v];
            let Some((d, s)) = uv[v].and_then(|p| nearest.nearest(p)) else {
                return Ok(base);
            };
            let n = blended(im, normals, v as u32);
            if n == Vec3::ZERO {
                return Err(ExtrudeError::NoNormal { vertex: v as u32 });
            }
            let h = profile_height(options.profile, options.depth, d, inradius[s as usize]);
            Ok(base + h * n)
        })
        .collect::<Result<_, _>>()?;
    Ok(Mesh::new(positions, im.mesh.triangles.clone()))
}
