//! Image units as geometry: the imprint refined where the image needs it, then displaced by
//! the image's height along the surface normal.
//!
//! Notation: `H(p)` is the height field at a UV point `p` of the chart, `depth ·` the largest
//! [`HeightImage::sample`] of the units that cover `p` (so overlapping units merge as their
//! outlines do); `n(p)` the blended normal of [`extrude`](super::extrude()).
//!
//! # Steps
//! 1. The units' outlines are imprinted as for a flat relief ([`super::imprint()`]): the
//!    outline of an image unit runs where its height is zero ([`crate::shape::image`]), so the
//!    boundary loops stay where they are and only the patch inside them moves.
//! 2. `refine`: every inside face whose linear interpolation of its corners' heights departs
//!    from `H` by more than [`HeightOptions::tolerance`] (`departure`: exactly, from the pixel
//!    centres inside the face and the points where its sides cross the pixel lattice, where
//!    one image covers the face; else sampled on a barycentric lattice at half the smallest
//!    placed pixel) is split by Rivara's longest-edge bisection, along the
//!    longest-edge propagation path so that the mesh stays conforming. An edge on a boundary
//!    loop is split in the outside face too, at a vertex that stays on the surface (`H` is
//!    zero all along the loop). No face whose sides are all shorter than a quarter pixel
//!    ([`HeightOptions::min_edge_pixels`]) is split.
//! 3. `simplify` (unless [`HeightOptions::simplify`] is off): edge collapses take back the
//!    splits the image does not need (propagation paths, grading, nearly flat areas), each
//!    kept only if every new face still passes step 2's test, is no worse a sliver than the
//!    faces it replaces and does not flip; only vertices off the boundary loops whose faces
//!    are all inside and on one input face move, so the border and the faces outside stay.
//! 4. Every vertex of the patch off the boundary loops moves to `p + H(uv) · n(p)`; vertices
//!    on a loop stay (`H = 0` there). The topology is the refined imprint's, so the result is
//!    closed and oriented whenever the input is; a face outside the units is the imprint's
//!    own or a half of one on its own plane, and faces no unit touches are the input's, byte
//!    for byte.
//! 5. The moved faces are tested for self-intersections, as a relief's are.
//!
//! On a periodic chart a unit is evaluated at the copy of `p` nearest to it (shifted by whole
//! periods), so the two sides of a seam get the same height.
//!
//! # References
//! M.-C. Rivara, "Mesh refinement processes based on the generalized bisection of
//! simplices", SIAM J. Numer. Anal. 21(3), 1984; "New longest-edge algorithms for the
//! refinement and/or improvement of unstructured triangulations", IJNME 40, 1997 (LEPP).
//! M. Garland, P. Heckbert, "Fast Polygonal Approximation of Terrains and Height Fields",
//! CMU-CS-95-181, 1995 (refining a triangulation by the height field's error).
//!
//! # Complexity
//! Each error test costs O(face area / pixel area) lookups, capped at
//! [`MAX_PIXELS_PER_SIDE`]² for the exact test and [`MAX_SAMPLES_PER_SIDE`]² samples for the
//! sampled one (a larger face is split without a test); the refinement makes O(output faces)
//! such tests. Memory is linear in the output.
//!
//! # Errors
//! [`ReliefError`]: the imprint's, [`HeightError`] for bad options or a refinement that would
//! exceed [`HeightOptions::max_faces`], [`ReliefError::SelfIntersection`].

mod departure;
pub mod fill;
mod range;
mod refine;
mod simplify;

use departure::PixelMap;
pub use departure::{MAX_PIXELS_PER_SIDE, MAX_SAMPLES_PER_SIDE};
pub use fill::{FillOptions, ImageFill, fill};
use refine::Refined;

use super::extrude::{ExtrudeError, blend, region_normals};
use super::imprint::{
    Imprint, ImprintOptions, UvRegion, boundary_loops, imprint_rings, naming_units,
};
use super::relief::nearest::Nearest;
use super::relief::{Relief, ReliefError, ReliefShape, check_intersections};
use super::union::union_shapes;
use crate::cells::Grid;
use crate::index::OptIndex;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use crate::shape::Placed;
use crate::shape::image::HeightImage;
use glam::{DAffine2, DMat2, DVec2};
use rayon::prelude::*;
use std::sync::Arc;
use thiserror::Error;

/// A height field over the chart, the surface the refinement and the simplification follow.
pub(crate) trait Field: Sync {
    /// `H(p)` in model units.
    fn height(&self, p: DVec2) -> f64;
    /// The smallest pixel side the field shows, in UV: the scale of its detail.
    fn pixel(&self) -> f64;
    /// A range `[lo, hi]` that holds `H` all over the UV triangle `uv` (it may be wider than
    /// `H`'s own range there, never narrower), or `None` when it is not known.
    fn range(&self, uv: [DVec2; 3]) -> Option<[f64; 2]>;
    /// A cheaper field equal to this one all over the UV triangle `uv`, if there is one (a
    /// fill's image without its fade, far from the border). Default: none.
    fn unfaded(&self, _uv: [DVec2; 3]) -> Option<&dyn Field> {
        None
    }
    /// The field over the UV triangle `uv` as one image's bilinear interpolation in an affine
    /// frame, if it is that all over it (for the exact test of [`departure`]). Default: none.
    fn pixels(&self, _uv: [DVec2; 3]) -> Option<PixelMap<'_>> {
        None
    }
    /// The sampled test of [`departure`] (its step 3) over the UV triangle `uv` with corner
    /// heights `z`. Default: [`Field::height`] at every sample; a field may compute the same
    /// heights a cheaper way for one face (a fill finds the border segments near it once).
    fn sampled(&self, uv: [DVec2; 3], z: [f64; 3], spacing: f64, tolerance: f64) -> Option<bool> {
        departure::sampled(|p| self.height(p), uv, z, spacing, tolerance)
    }
}

/// `depth · [lo, hi]` as an ordered range (a negative depth turns it round).
fn scaled_range(depth: f64, [lo, hi]: [f64; 2]) -> [f64; 2] {
    let (a, b) = (depth * lo, depth * hi);
    [a.min(b), a.max(b)]
}

/// How an image relief is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightOptions {
    /// The signed height of gray level 1: positive raises (bump), negative sinks (emboss)
    /// (model units). Default: 0.5.
    pub depth: f64,
    /// The largest departure of the faces from the image's bilinear height that the
    /// refinement leaves (model units). Default: 0.02 (millimetres in a 3MF).
    pub tolerance: f64,
    /// No edge shorter than this many of the smallest placed pixels is split. Default: 0.25.
    pub min_edge_pixels: f64,
    /// The most faces the refined mesh may have. Default: 8 000 000.
    pub max_faces: usize,
    /// Whether to collapse the refined faces back where the image is flat enough
    /// (step 3 of the [module documentation](self)). Default: true.
    pub simplify: bool,
    /// Whether to test the moved faces for self-intersections. Default: true.
    pub check_intersections: bool,
    /// How the imprint snaps. Default: [`ImprintOptions::DEFAULT`].
    pub imprint: ImprintOptions,
}

impl HeightOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: HeightOptions = HeightOptions {
        depth: 0.5,
        tolerance: 0.02,
        min_edge_pixels: 0.25,
        max_faces: 8_000_000,
        simplify: true,
        check_intersections: true,
        imprint: ImprintOptions::DEFAULT,
    };
}

impl Default for HeightOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why an image relief could not be made (beside the imprint's and the checks' errors).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum HeightError {
    /// The depth, the tolerance or the minimum edge is not a positive finite number.
    #[error("the image relief's {what} is {value}; it must be a positive finite number")]
    Option {
        /// Which option.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The refinement would make more faces than allowed.
    #[error(
        "following the image within {tolerance} would take more than {limit} faces; raise the tolerance or use a smaller image"
    )]
    TooManyFaces {
        /// The tolerance asked for.
        tolerance: f64,
        /// [`HeightOptions::max_faces`].
        limit: usize,
    },
}

/// Where one unit's image lies in the chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitFrame {
    /// The image's centre in UV.
    pub center: DVec2,
    /// Degrees counter-clockwise from +u to the image's +X.
    pub rotation: f64,
    /// The unit's scale.
    pub scale: f64,
}

/// The image units of a texture: the image and every placement's frame, by unit number
/// ([`Placed::unit`]).
#[derive(Clone, Debug)]
pub struct ImageUnits {
    /// The height map.
    pub image: Arc<HeightImage>,
    /// Per placement, its frame.
    pub frames: Vec<UnitFrame>,
    /// The chart's period, if it is periodic.
    pub period: Option<DVec2>,
}

/// The height field of the units present in one relief: a uniform grid of their boxes.
pub struct HeightField<'a> {
    image: &'a HeightImage,
    depth: f64,
    /// Per present unit: its centre, and the inverse of its rotation and scale as a complex
    /// number (`rotate` by it maps UV offsets into the image's frame).
    units: Vec<(DVec2, DVec2)>,
    period: Option<DVec2>,
    /// The units, each in the cells its reach meets.
    grid: Grid,
    /// Half the image's diagonal, the most a unit reaches from its centre at scale 1.
    reach: f64,
    /// The smallest placed pixel side, in UV.
    pub pixel: f64,
    /// The image's min/max pyramid, for [`Field::range`].
    pyramid: range::RangePyramid,
}

impl<'a> HeightField<'a> {
    /// The field of the units of `units` that `placed` holds, `depth` high at gray level 1.
    pub fn new(units: &'a ImageUnits, placed: &[Placed], depth: f64) -> HeightField<'a> {
        let image = units.image.as_ref();
        let mut present: Vec<u32> = placed.iter().map(|p| p.unit).collect();
        present.sort_unstable();
        present.dedup();
        // The image reaches half a pixel beyond its rectangle.
        let reach = 0.5 * (image.size + image.pixel()).length();
        let frames: Vec<UnitFrame> = present
            .iter()
            .filter_map(|&u| units.frames.get(u as usize).copied())
            .filter(|f| f.scale > 0.0 && f.center.is_finite())
            .collect();
        let list: Vec<(DVec2, DVec2)> = frames
            .iter()
            .map(|f| {
                let r = DVec2::from_angle(-f.rotation.to_radians()) / f.scale;
                (f.center, r)
            })
            .collect();
        let radii: Vec<f64> = frames.iter().map(|f| reach * f.scale).collect();
        let pixel = frames
            .iter()
            .map(|f| image.pixel().min_element() * f.scale)
            .fold(f64::INFINITY, f64::min);
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for ((c, _), r) in list.iter().zip(&radii) {
            lo = lo.min(*c - DVec2::splat(*r));
            hi = hi.max(*c + DVec2::splat(*r));
        }
        if list.is_empty() {
            (lo, hi) = (DVec2::ZERO, DVec2::ONE);
        }
        let largest = radii
            .iter()
            .copied()
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let boxes = (list.iter().zip(&radii))
            .map(|((c, _), r)| (*c - DVec2::splat(*r), *c + DVec2::splat(*r)));
        let grid = Grid::new(lo, hi, largest, 1024, boxes);
        HeightField {
            image,
            depth,
            units: list,
            period: units.period.filter(|t| t.is_finite() && t.length() > 0.0),
            grid,
            reach,
            pixel,
            pyramid: range::RangePyramid::new(image),
        }
    }

    /// The cells of the grid that the UV box `lo..=hi` overlaps, as column and row ranges;
    /// `None` past [`MAX_RANGE_CELLS`] cells.
    fn cells(&self, lo: DVec2, hi: DVec2) -> Option<([usize; 2], [usize; 2])> {
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let Some([x0, x1, y0, y1]) = self.grid.range(lo, hi) else {
            return Some(([1, 0], [1, 0]));
        };
        ((x1 - x0 + 1) * (y1 - y0 + 1) <= MAX_RANGE_CELLS).then_some(([x0, x1], [y0, y1]))
    }
}

impl HeightField<'_> {
    /// Whether unit `u`'s image (the half pixel of zero height around it included) may meet
    /// the UV triangle `corners`: their boxes in the unit's frame overlap.
    fn may_reach(&self, u: u32, corners: [DVec2; 3]) -> bool {
        let (center, inverse) = self.units[u as usize];
        let local = corners.map(|q| inverse.rotate(q - center));
        let lo = local[0].min(local[1]).min(local[2]);
        let hi = local[0].max(local[1]).max(local[2]);
        let half = 0.5 * (self.image.size + self.image.pixel());
        lo.cmple(half).all() && hi.cmpge(-half).all()
    }

    /// Calls `visit(u, shift, corners)` for every unit listed in the grid cells under the face
    /// at `uv`, at each periodic shift (`corners` is `uv` moved back by the shift). `None` when
    /// the face's box leaves the grid or `visit` returns `None`.
    fn for_units_near(
        &self,
        uv: [DVec2; 3],
        mut visit: impl FnMut(u32, DVec2, [DVec2; 3]) -> Option<()>,
    ) -> Option<()> {
        let shifts: &[i32] = if self.period.is_some() {
            &[-2, -1, 0, 1, 2]
        } else {
            &[0]
        };
        for &k in shifts {
            let shift = self.period.map_or(DVec2::ZERO, |t| f64::from(k) * t);
            let corners = uv.map(|q| q - shift);
            let lo = corners[0].min(corners[1]).min(corners[2]);
            let hi = corners[0].max(corners[1]).max(corners[2]);
            let (xs, ys) = self.cells(lo, hi)?;
            for y in ys[0]..=ys[1] {
                for x in xs[0]..=xs[1] {
                    for &u in self.grid.items(x, y) {
                        visit(u, shift, corners)?;
                    }
                }
            }
        }
        Some(())
    }
}

/// The most grid cells a range query of [`HeightField`] looks at; a larger face has no range.
const MAX_RANGE_CELLS: usize = 64;

impl Field for HeightField<'_> {
    fn pixel(&self) -> f64 {
        self.pixel
    }

    /// `H(p)`: `depth` times the largest sample of the units around `p`.
    fn height(&self, p: DVec2) -> f64 {
        let mut best = 0.0f64;
        let mut look = |q: DVec2| {
            let Some((x, y)) = self.grid.cell_within(q) else {
                return;
            };
            for &u in self.grid.items(x, y) {
                let (center, inverse) = self.units[u as usize];
                let local = inverse.rotate(q - center);
                if local.length() <= self.reach {
                    best = best.max(self.image.sample(local));
                }
            }
        };
        match self.period {
            Some(t) => (-2..=2).for_each(|k| look(p - f64::from(k) * t)),
            None => look(p),
        }
        self.depth * best
    }

    /// The greatest of the ranges of the units that may reach the face (`H` is their
    /// greatest sample, and 0 where none reaches), each from the pyramid over the face's box
    /// in that unit's pixels.
    fn range(&self, uv: [DVec2; 3]) -> Option<[f64; 2]> {
        let mut best = [0.0f64, 0.0f64];
        self.for_units_near(uv, |u, _, corners| {
            let (center, inverse) = self.units[u as usize];
            let local = corners.map(|q| inverse.rotate(q - center));
            let (a, b) = range::pixel_box(self.image, &local);
            let [l, h] = self.pyramid.range(self.image, a, b, false)?;
            best = [best[0].max(l), best[1].max(h)];
            Some(())
        })?;
        Some(scaled_range(self.depth, best))
    }

    /// The one unit that may reach the face, if only one does (at one periodic shift): the
    /// field is then its image's interpolation in the unit's frame.
    fn pixels(&self, uv: [DVec2; 3]) -> Option<PixelMap<'_>> {
        let mut only: Option<(u32, DVec2)> = None;
        self.for_units_near(uv, |u, shift, corners| {
            if !self.may_reach(u, corners) {
                return Some(());
            }
            match only {
                Some(o) if o == (u, shift) => {}
                Some(_) => return None,
                None => only = Some((u, shift)),
            }
            Some(())
        })?;
        let (u, shift) = only?;
        let (center, r) = self.units[u as usize];
        let rotation = DMat2::from_cols(DVec2::new(r.x, r.y), DVec2::new(-r.y, r.x));
        let to_frame = DAffine2::from_mat2_translation(rotation, -(rotation * (shift + center)));
        Some(PixelMap {
            image: self.image,
            to_pixel: range::to_pixels(self.image) * to_frame,
            scale: self.depth,
            tiled: false,
        })
    }
}

/// Raises or sinks the image units `placed` of `units` on `region` of `mesh`; see the
/// [module documentation](self).
///
/// # Errors
/// See [`ReliefError`].
pub fn relief(
    mesh: &Mesh,
    region: &UvRegion,
    placed: &[Placed],
    units: &ImageUnits,
    options: &HeightOptions,
) -> Result<Relief, ReliefError> {
    check_options(options)?;
    let union = union_shapes(placed)?;
    let rings = union
        .iter()
        .flat_map(|s| s.rings.iter().map(|r| (r.clone(), 1)))
        .collect();
    let im = imprint_rings(mesh, region, rings, &options.imprint)
        .map_err(|e| naming_units(e, mesh, region, placed))?;
    let field = HeightField::new(units, placed, options.depth);
    let refined = refined(&im, &field, options)?;
    let (base, out) = displace(&refined)?;
    let nearest = Nearest::new(union.iter().map(|s| s.rings.as_slice()));
    let face_shape: Vec<OptIndex> = (0..refined.triangles.len())
        .into_par_iter()
        .map(|f| match (refined.inside[f], refined.face_uv[f]) {
            (true, Some(uv)) => nearest
                .nearest((uv[0] + uv[1] + uv[2]) / 3.0)
                .map_or(OptIndex::NONE, |(_, s)| OptIndex::some(s)),
            _ => OptIndex::NONE,
        })
        .collect();
    let shapes: Vec<ReliefShape> = union
        .iter()
        .map(|shape| {
            let mut units: Vec<u32> = shape.units.iter().map(|&u| placed[u].unit).collect();
            units.sort_unstable();
            units.dedup();
            ReliefShape {
                units,
                uv_area: super::relief::inset::shape_area(&shape.rings),
                inradius: 0.0,
                rings: 0,
                footprint_area: 0.0,
                top_area: 0.0,
                footprint_center: Vec3::ZERO,
            }
        })
        .collect();
    let unit_of = |s: OptIndex| -> u32 {
        s.index()
            .and_then(|s| union.get(s))
            .and_then(|shape| shape.units.first())
            .map_or(0, |&u| placed[u].unit)
    };
    finish(refined, (base, out), shapes, face_shape, &unit_of, options)
}

/// Checks the options every height relief takes.
///
/// # Errors
/// [`HeightError::Option`], [`ExtrudeError::NonFiniteDepth`].
fn check_options(options: &HeightOptions) -> Result<(), ReliefError> {
    let positive = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(HeightError::Option { what, value })
        }
    };
    if !options.depth.is_finite() {
        return Err(ExtrudeError::NonFiniteDepth {
            depth: options.depth,
        }
        .into());
    }
    positive("tolerance", options.tolerance)?;
    positive("minimum edge", options.min_edge_pixels)?;
    Ok(())
}

/// Steps 2 and 3: the imprint's inside faces refined to follow `field`, then simplified.
///
/// # Errors
/// [`HeightError::TooManyFaces`].
fn refined(
    im: &Imprint,
    field: &dyn Field,
    options: &HeightOptions,
) -> Result<Refined, HeightError> {
    let normals = region_normals(im);
    let blends: Vec<Vec3> = (0..im.mesh.positions.len() as u32)
        .map(|v| blend(im, &normals, v))
        .collect();
    let refined = refine::refine(im, blends, field, options)?;
    Ok(if options.simplify {
        simplify::simplify(refined, field, options.tolerance)
    } else {
        refined
    })
}

/// Step 4: the refined mesh before (the base) and after its vertices move by their heights.
///
/// # Errors
/// [`ExtrudeError::NoNormal`] for a vertex to move without a normal.
fn displace(refined: &Refined) -> Result<(Mesh, Mesh), ReliefError> {
    let base = Mesh::new(refined.positions.clone(), refined.triangles.clone());
    let positions: Vec<Vec3> = (0..refined.positions.len())
        .into_par_iter()
        .map(|v| {
            let p = refined.positions[v];
            if refined.pinned[v] || refined.height[v] == 0.0 {
                return Ok(p);
            }
            let n = refined.normal[v].normalize_or_zero();
            if n == Vec3::ZERO {
                return Err(ExtrudeError::NoNormal { vertex: v as u32 });
            }
            Ok(p + refined.height[v] * n)
        })
        .collect::<Result<_, ExtrudeError>>()?;
    let out = Mesh::new(positions, refined.triangles.clone());
    Ok((base, out))
}

/// Step 5 and the [`Relief`]: the patches measured, the moved faces tested.
///
/// # Errors
/// [`ReliefError::SelfIntersection`].
fn finish(
    refined: Refined,
    (base, out): (Mesh, Mesh),
    mut shapes: Vec<ReliefShape>,
    face_shape: Vec<OptIndex>,
    unit_of: &(impl Fn(OptIndex) -> u32 + Sync),
    options: &HeightOptions,
) -> Result<Relief, ReliefError> {
    super::relief::measure_patches(&mut shapes, &face_shape, &base, &out);
    if options.check_intersections {
        check_intersections(&out, &face_shape, unit_of)?;
    }
    let loops = boundary_loops(&base, &Adjacency::new(&base), &refined.inside);
    Ok(Relief {
        mesh: out,
        shapes,
        face_shape,
        base,
        base_origin: refined.origin,
        base_inside: refined.inside,
        boundary_loops: loops,
        depth: options.depth,
    })
}
