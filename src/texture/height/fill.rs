//! Image fills: one height map tiled over a whole region through its chart, faded to zero at
//! the region's border.
//!
//! Notation: the tiles are the lattice `o + i·a + j·b` of the pattern (`fill`,
//! [`crate::pattern`]): a tile's centre is a lattice point, the image's +X runs along `a` and
//! its +Y along `b`, so the image at UV point `p` is read at
//! `(s·width, r·height)` in its frame, where `p − o = s·a + r·b`. `d(p)` is the UV distance
//! from `p` to the region's border, `w` the fade width.
//!
//! # Method
//! 1. The region's faces are the patch: every face of the region is inside, its border (the
//!    region's boundary loops) stays on the surface. No outline is imprinted.
//! 2. The field is `H(p) = depth · f(d(p)/w) · I(p)` with `I` the image repeated without gaps
//!    ([`HeightImage::sample_tiled`]: the bilinear interpolation wraps from the last pixel to
//!    the first) and `f(t) = 3t² − 2t³` for `t < 1`, else 1: the height is zero on the border,
//!    rises with a zero slope over the width `w` ([`FillOptions::fade`]) and is the image's
//!    beyond it. So the border's vertices never move and the part stays one clean solid.
//! 3. The patch is refined, simplified and displaced as an image unit's is (the
//!    [height relief](super), steps 2–5).
//!
//! On a periodic chart (a cylinder's side) the pattern has snapped the lattice so that the
//! period `T` is a whole number of tiles, `T = p·a + q·b`: then `I(p + T) = I(p)`, and the
//! border distance is taken over the border's copies shifted by `−T`, 0 and `T`, so `H` is
//! periodic and the two sides of the seam get the same height.
//!
//! # Complexity
//! The border's segments are bucketed in a hashed grid of cell `w`; a distance query looks at
//! one cell, and a face's sampled test gathers the segments of the cells under it once for all
//! its samples. Otherwise as the [height relief](super).
//!
//! # Errors
//! [`ReliefError`]: the region's ([`super::super::imprint::ImprintError`]), the options'
//! ([`super::HeightError`]), the refinement's and the self-intersection test's.

use super::departure::sampled;
use super::range::{RangePyramid, pixel_box, to_pixels};
use super::{
    Field, HeightOptions, PixelMap, check_options, displace, finish, refined, scaled_range,
};
use crate::index::OptIndex;
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use crate::shape::image::HeightImage;
use crate::texture::imprint::{Imprint, UvRegion, boundary_loops, imprint_rings};
use crate::texture::relief::{Relief, ReliefError, ReliefShape};
use glam::{DAffine2, DMat2, DVec2};
use rustc_hash::{FxHashMap, FxHashSet};
use std::sync::Arc;

/// How a fill meets the region's border.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FillOptions {
    /// The width over which the height rises from zero at the region's border to the image's
    /// (model units). Default: 1.0 (millimetres in a 3MF).
    pub fade: f64,
}

impl FillOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: FillOptions = FillOptions { fade: 1.0 };
}

impl Default for FillOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// An image tiled over a region: the tile lattice in the chart.
#[derive(Clone, Debug)]
pub struct ImageFill {
    /// The height map of one tile.
    pub image: Arc<HeightImage>,
    /// A tile's centre in UV.
    pub origin: DVec2,
    /// The lattice's steps `a` (along the image's +X) and `b` (along its +Y), in UV.
    pub steps: [DVec2; 2],
    /// The chart's period, if it is periodic.
    pub period: Option<DVec2>,
}

/// The distance to the region's border, bucketed by cells of the fade width.
struct BorderFade {
    width: f64,
    segments: Vec<[DVec2; 2]>,
    cells: FxHashMap<(i64, i64), Vec<u32>>,
}

impl BorderFade {
    /// The fade of `width` over the border `segments`, each also shifted by `±period`.
    fn new(segments: &[[DVec2; 2]], period: Option<DVec2>, width: f64) -> BorderFade {
        let shifts: Vec<DVec2> = match period {
            Some(t) => vec![-t, DVec2::ZERO, t],
            None => vec![DVec2::ZERO],
        };
        let all: Vec<[DVec2; 2]> = shifts
            .iter()
            .flat_map(|&d| segments.iter().map(move |s| [s[0] + d, s[1] + d]))
            .collect();
        let mut cells: FxHashMap<(i64, i64), Vec<u32>> = FxHashMap::default();
        let cell = |x: f64| (x / width).floor() as i64;
        for (k, s) in all.iter().enumerate() {
            let (lo, hi) = (s[0].min(s[1]) - width, s[0].max(s[1]) + width);
            for i in cell(lo.x)..=cell(hi.x) {
                for j in cell(lo.y)..=cell(hi.y) {
                    cells.entry((i, j)).or_default().push(k as u32);
                }
            }
        }
        BorderFade {
            width,
            segments: all,
            cells,
        }
    }

    /// The cell of `p`.
    fn key(&self, p: DVec2) -> (i64, i64) {
        (
            (p.x / self.width).floor() as i64,
            (p.y / self.width).floor() as i64,
        )
    }

    /// `f(d(p)/w)`: 0 on the border, 1 at the width and beyond.
    fn fade(&self, p: DVec2) -> f64 {
        smoothstep(self.distance(p) / self.width)
    }

    /// A range of the fade over the UV triangle `uv`: `[1, 1]` when no cell its box overlaps
    /// holds a segment (every point of it is farther than the width from the border), else
    /// from the distance at its centroid `c`, `d(c) ± r` with `r` the centroid's farthest
    /// corner (the distance is 1-Lipschitz).
    fn range(&self, uv: [DVec2; 3]) -> [f64; 2] {
        let lo = uv[0].min(uv[1]).min(uv[2]);
        let hi = uv[0].max(uv[1]).max(uv[2]);
        let (a, b) = (self.key(lo), self.key(hi));
        let cells = (b.0 - a.0 + 1).saturating_mul(b.1 - a.1 + 1);
        if (1..=64).contains(&cells) {
            let empty = (a.0..=b.0).all(|i| (a.1..=b.1).all(|j| !self.cells.contains_key(&(i, j))));
            if empty {
                return [1.0, 1.0];
            }
        }
        let c = (uv[0] + uv[1] + uv[2]) / 3.0;
        let r = uv.iter().map(|q| q.distance(c)).fold(0.0, f64::max);
        let d = self.distance(c);
        let upper = if d < self.width { d + r } else { f64::INFINITY };
        [
            smoothstep((d - r) / self.width),
            smoothstep(upper / self.width),
        ]
    }

    /// The segments listed in the cells the box of the UV triangle `uv` overlaps, each once:
    /// every segment within the width of a point of the face (a segment is listed in every
    /// cell its box grown by the width meets); `None` past 64 cells.
    fn near(&self, uv: [DVec2; 3]) -> Option<Vec<u32>> {
        let lo = uv[0].min(uv[1]).min(uv[2]);
        let hi = uv[0].max(uv[1]).max(uv[2]);
        let (a, b) = (self.key(lo), self.key(hi));
        let cells = (b.0 - a.0 + 1).saturating_mul(b.1 - a.1 + 1);
        if !(1..=64).contains(&cells) {
            return None;
        }
        let mut near: Vec<u32> = (a.0..=b.0)
            .flat_map(|i| (a.1..=b.1).map(move |j| (i, j)))
            .filter_map(|key| self.cells.get(&key))
            .flatten()
            .copied()
            .collect();
        near.sort_unstable();
        near.dedup();
        Some(near)
    }

    /// `d(p)` where it is under the width, else the width (the border is farther).
    fn distance(&self, p: DVec2) -> f64 {
        match self.cells.get(&self.key(p)) {
            Some(list) => self.distance_among(list, p),
            None => self.width,
        }
    }

    /// [`BorderFade::distance`] over the segments `list`, which must hold every segment within
    /// the width of `p` (as its cell's list or [`BorderFade::near`] does): the same value.
    fn distance_among(&self, list: &[u32], p: DVec2) -> f64 {
        list.iter()
            .map(|&k| {
                let [a, b] = self.segments[k as usize];
                let ab = b - a;
                let t = if ab.length_squared() > 0.0 {
                    ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                p.distance(a + t * ab)
            })
            .fold(self.width, f64::min)
    }
}

/// `f(t) = 3t² − 2t³` on `[0, 1]`, 0 below and 1 above (NaN is 0).
fn smoothstep(t: f64) -> f64 {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    t * t * (3.0 - 2.0 * t)
}

/// The image tiled over the chart, `depth · I(p)`, without the fade.
struct TiledImage<'a> {
    image: &'a HeightImage,
    pyramid: RangePyramid,
    depth: f64,
    origin: DVec2,
    /// Maps `p − o` to the lattice coordinates `(s, r)`.
    to_lattice: DMat2,
    pixel: f64,
}

impl TiledImage<'_> {
    /// `p` in the image's frame.
    fn local(&self, p: DVec2) -> DVec2 {
        self.to_lattice * (p - self.origin) * self.image.size
    }

    /// The image's range (in `[0, 1]`) over the UV triangle `uv`.
    fn image_range(&self, uv: [DVec2; 3]) -> Option<[f64; 2]> {
        let (a, b) = pixel_box(self.image, &uv.map(|p| self.local(p)));
        self.pyramid.range(self.image, a, b, true)
    }
}

impl Field for TiledImage<'_> {
    fn height(&self, p: DVec2) -> f64 {
        self.depth * self.image.sample_tiled(self.local(p))
    }

    fn pixel(&self) -> f64 {
        self.pixel
    }

    fn range(&self, uv: [DVec2; 3]) -> Option<[f64; 2]> {
        Some(scaled_range(self.depth, self.image_range(uv)?))
    }

    /// The tiled image everywhere: `p` maps to the image's frame by `size · L⁻¹ (p − o)`.
    fn pixels(&self, _uv: [DVec2; 3]) -> Option<PixelMap<'_>> {
        let m = DMat2::from_diagonal(self.image.size) * self.to_lattice;
        Some(PixelMap {
            image: self.image,
            to_pixel: to_pixels(self.image)
                * DAffine2::from_mat2_translation(m, -(m * self.origin)),
            scale: self.depth,
            tiled: true,
        })
    }
}

/// The fill's height field, the tiled image faded at the border; see the module docs.
struct FillField<'a> {
    tiled: TiledImage<'a>,
    fade: Option<BorderFade>,
}

impl Field for FillField<'_> {
    fn height(&self, p: DVec2) -> f64 {
        let fade = self.fade.as_ref().map_or(1.0, |f| f.fade(p));
        if fade == 0.0 {
            return 0.0;
        }
        fade * self.tiled.height(p)
    }

    fn pixel(&self) -> f64 {
        self.tiled.pixel
    }

    /// The fade's range times the image's over the face's box in the tiled image's pixels.
    fn range(&self, uv: [DVec2; 3]) -> Option<[f64; 2]> {
        let [i_lo, i_hi] = self.tiled.image_range(uv)?;
        let [f_lo, f_hi] = self.fade.as_ref().map_or([1.0, 1.0], |f| f.range(uv));
        Some(scaled_range(self.tiled.depth, [f_lo * i_lo, f_hi * i_hi]))
    }

    /// The tiled image alone over a face that lies wholly beyond the fade's width.
    fn unfaded(&self, uv: [DVec2; 3]) -> Option<&dyn Field> {
        match &self.fade {
            Some(f) if f.range(uv) != [1.0, 1.0] => None,
            _ => Some(&self.tiled),
        }
    }

    /// The samples' heights as [`FillField::height`] gives them, the border segments near the
    /// face found once for all of them instead of a cell lookup per sample.
    fn sampled(&self, uv: [DVec2; 3], z: [f64; 3], spacing: f64, tolerance: f64) -> Option<bool> {
        let Some((fade, near)) = self.fade.as_ref().and_then(|f| Some((f, f.near(uv)?))) else {
            return sampled(|p| self.height(p), uv, z, spacing, tolerance);
        };
        let height = |p: DVec2| {
            let f = smoothstep(fade.distance_among(&near, p) / fade.width);
            if f == 0.0 {
                return 0.0;
            }
            f * self.tiled.height(p)
        };
        sampled(height, uv, z, spacing, tolerance)
    }
}

/// Raises or sinks `fill` over all of `region` of `mesh`; `units` are the tiles' placement ids
/// (for the report). See the [module documentation](self).
///
/// # Errors
/// See [`ReliefError`]; a degenerate lattice is [`super::HeightError::Option`].
pub fn fill(
    mesh: &Mesh,
    region: &UvRegion,
    fill: &ImageFill,
    units: Vec<u32>,
    options: &HeightOptions,
    fill_options: &FillOptions,
) -> Result<Relief, ReliefError> {
    check_options(options)?;
    let lattice = checked_lattice(fill, fill_options)?;
    let im = whole_region_patch(mesh, region, options)?;
    let (segments, uv_area) = border_segments(&im);
    let image = fill.image.as_ref();
    let [a, b] = fill.steps;
    let columns = f64::from(image.pixels.columns.max(1));
    let rows = f64::from(image.pixels.rows.max(1));
    let field = FillField {
        tiled: TiledImage {
            image,
            pyramid: RangePyramid::new(image),
            depth: options.depth,
            origin: fill.origin,
            to_lattice: lattice.inverse(),
            pixel: (a.length() / columns).min(b.length() / rows),
        },
        fade: (!segments.is_empty()).then(|| {
            BorderFade::new(
                &segments,
                fill.period.filter(|t| t.is_finite() && t.length() > 0.0),
                fill_options.fade,
            )
        }),
    };
    let refined = refined(&im, &field, options)?;
    let (base, out) = displace(&refined)?;
    let face_shape: Vec<OptIndex> = refined
        .inside
        .iter()
        .map(|&i| if i { OptIndex::some(0) } else { OptIndex::NONE })
        .collect();
    let first = units.first().copied().unwrap_or(0);
    let shapes = vec![ReliefShape {
        units,
        uv_area,
        inradius: 0.0,
        rings: 0,
        footprint_area: 0.0,
        top_area: 0.0,
        footprint_center: crate::mesh::Vec3::ZERO,
    }];
    finish(
        refined,
        (base, out),
        shapes,
        face_shape,
        &|_| first,
        options,
    )
}

/// The tile lattice `[a b]` of `fill`, checked with the fade width.
///
/// # Errors
/// [`super::HeightError::Option`] for a lattice without area or a fade width that is not a
/// positive finite number.
fn checked_lattice(fill: &ImageFill, fill_options: &FillOptions) -> Result<DMat2, ReliefError> {
    let [a, b] = fill.steps;
    let lattice = DMat2::from_cols(a, b);
    let det = lattice.determinant();
    if !(det.is_finite() && det.abs() > 0.0) {
        return Err(super::HeightError::Option {
            what: "tile area",
            value: det,
        }
        .into());
    }
    if !(fill_options.fade.is_finite() && fill_options.fade > 0.0) {
        return Err(super::HeightError::Option {
            what: "fade width",
            value: fill_options.fade,
        }
        .into());
    }
    Ok(lattice)
}

/// Step 1: the region imprinted without outlines, every region face inside, its boundary
/// loops the region's border.
///
/// # Errors
/// The imprint's.
fn whole_region_patch(
    mesh: &Mesh,
    region: &UvRegion,
    options: &HeightOptions,
) -> Result<Imprint, ReliefError> {
    let mut im = imprint_rings(mesh, region, Vec::new(), &options.imprint)?;
    im.inside = im.in_region.clone();
    im.level = im.inside.iter().map(|&i| u32::from(i)).collect();
    im.boundary_loops = boundary_loops(&im.mesh, &Adjacency::new(&im.mesh), &im.inside);
    Ok(im)
}

/// The UV segments of the patch's border (its boundary loops' edges, in their inside faces'
/// frames) and the patch's UV area.
fn border_segments(im: &Imprint) -> (Vec<[DVec2; 2]>, f64) {
    let mut border: FxHashSet<(u32, u32)> = FxHashSet::default();
    for lp in &im.boundary_loops {
        for k in 0..lp.len() {
            border.insert((lp[k], lp[(k + 1) % lp.len()]));
        }
    }
    let mut segments = Vec::new();
    let mut uv_area = 0.0;
    for (f, t) in im.mesh.triangles.iter().enumerate() {
        let (true, Some(uv)) = (im.inside[f], im.face_uv[f]) else {
            continue;
        };
        uv_area += 0.5 * (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]);
        for k in 0..3 {
            let (x, y) = (t[k], t[(k + 1) % 3]);
            if border.contains(&(x, y)) || border.contains(&(y, x)) {
                segments.push([uv[k], uv[(k + 1) % 3]]);
            }
        }
    }
    (segments, uv_area)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A zigzag border and its copies one period over, as a fill on a cylinder has.
    fn zigzag() -> BorderFade {
        let segments: Vec<[DVec2; 2]> = (0..40)
            .map(|k| {
                let x = f64::from(k) * 0.7;
                let y = |k: i32| 0.3 * f64::from(k % 3);
                [DVec2::new(x, y(k)), DVec2::new(x + 0.7, y(k + 1))]
            })
            .collect();
        BorderFade::new(&segments, Some(DVec2::new(28.0, 0.0)), 1.3)
    }

    /// The segments gathered once for a face give every point of it the distance its own
    /// cell's lookup gives, bit for bit (the fill's sampled test relies on it).
    #[test]
    fn the_segments_near_a_face_give_each_point_its_distance() {
        let fade = zigzag();
        let mut checked = 0;
        for k in 0..200 {
            let c = DVec2::new(-3.0 + 0.17 * f64::from(k), -1.8 + 0.023 * f64::from(k));
            let uv = [c, c + DVec2::new(0.9, 0.2), c + DVec2::new(0.3, 1.1)];
            let Some(near) = fade.near(uv) else {
                continue;
            };
            for i in 0..=8 {
                for j in 0..=8 - i {
                    let (a, b) = (f64::from(i) / 8.0, f64::from(j) / 8.0);
                    let p = uv[0] * a + uv[1] * b + uv[2] * (1.0 - a - b);
                    let d = fade.distance_among(&near, p);
                    assert_eq!(d.to_bits(), fade.distance(p).to_bits(), "{p:?}");
                    checked += usize::from(d < fade.width);
                }
            }
        }
        assert!(checked > 1000, "only {checked} points near the border");
    }

    /// A face whose box covers more cells than a lookup takes has no list of its own.
    #[test]
    fn a_face_over_too_many_cells_has_no_list() {
        let fade = zigzag();
        let uv = [DVec2::ZERO, DVec2::new(20.0, 0.0), DVec2::new(0.0, 20.0)];
        assert_eq!(fade.near(uv), None);
    }
}
