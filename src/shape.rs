//! Texture-unit shapes as 2D polygons with holes.
//!
//! [`Shape`] describes a unit's outline as the hints format gives it (the hints reader builds
//! it); [`polygons`] turns it into polygons in length units, centred on the unit's origin,
//! with outer rings counter-clockwise and holes clockwise (positive signed area for outers,
//! negative for holes). The pattern's first axis is +X, its second +Y.
//!
//! Sizes are exactly those of the hints format:
//! - a circle of diameter d is a regular polygon (a vertex on +X) whose vertices lie just
//!   outside the circle and whose sides' midpoints just inside, each by r·tan²(π/2n), with as
//!   many sides as keep that at most the tolerance (at least 8 sides, at most
//!   [`MAX_ARC_SEGMENTS`]; see [`circle`]);
//! - a regular polygon's `diameter` and a star's `outer` and `inner` are circumscribed
//!   diameters; a vertex (an outer one, for a star) lies on +X; a star's inner vertices lie
//!   halfway between, angularly;
//! - a rect is centred, its width along X; rounded corners are quarter circles flattened as
//!   inscribed arcs (sagitta r·(1 − cos(π/n)) at most the tolerance), which meet the sides;
//! - `points` are taken as given, reoriented if needed;
//! - an SVG is flattened, its fill rule resolved, and scaled (see [`svg`]);
//! - an image (a gray PNG height map) is outlined where its heights can be non-zero (see
//!   [`image`]).
//!
//! # Errors
//! [`ShapeError`]: an unreadable SVG, one with no filled area, a tolerance that is not a
//! positive number, or (for shapes built in code rather than read from hints) invalid sizes
//! or rings.

pub mod heightmaps;
pub mod image;
pub mod ring;
pub mod svg;

use crate::io::file::{FileError, SideFiles};
use crate::vocab::ImageOutline;
use glam::DVec2;
pub use image::height_image;
use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

/// The default flattening tolerance, in length units (mm): well below print resolution.
pub const DEFAULT_TOLERANCE: f64 = 0.01;

/// The most segments a full circle is flattened into, whatever the tolerance.
pub const MAX_ARC_SEGMENTS: usize = 65_536;

/// A unit's outline, in length units around the unit's origin.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle {
        /// > 0.
        diameter: f64,
    },
    /// A rectangle, its sides along the axes, corners optionally rounded.
    Rect {
        /// Along the first axis, > 0.
        width: f64,
        /// Along the second axis, > 0.
        height: f64,
        /// In `[0, min(width, height) / 2]`. Default: 0.
        corner_radius: f64,
    },
    /// A regular polygon, with a vertex on the first axis.
    Polygon {
        /// At least 3.
        sides: u32,
        /// Circumscribed diameter, > 0.
        diameter: f64,
    },
    /// A star, with an outer vertex on the first axis.
    Star {
        /// Number of outer vertices, at least 3.
        points: u32,
        /// Circumscribed diameter of the outer vertices, > 0.
        outer: f64,
        /// Circumscribed diameter of the inner vertices, in (0, outer).
        inner: f64,
    },
    /// A simple polygon given by its vertices, with optional holes.
    Points {
        /// The outer ring, at least 3 vertices, without self-intersections.
        outer: Vec<DVec2>,
        /// Holes, each a ring inside `outer`. Default: none.
        holes: Vec<Vec<DVec2>>,
    },
    /// The filled area of an SVG drawing.
    Svg {
        /// The file, relative to the hints file (as written).
        file: PathBuf,
        /// The drawing's width once placed, > 0; its height follows the aspect ratio.
        width: f64,
    },
    /// A gray PNG height map ([`image`]).
    Image {
        /// The file, relative to the hints file (as written).
        file: PathBuf,
        /// The image's width once placed, > 0.
        width: f64,
        /// Its height once placed, > 0. Default (`None`): from the aspect ratio.
        height: Option<f64>,
        /// Which pixels make the outline. Default: [`ImageOutline::Auto`].
        outline: ImageOutline,
        /// For `pattern: fill` only: the width over which the fill's height fades to zero at
        /// the region's border, > 0. Default (`None`): the run's
        /// ([`crate::pipeline::RunOptions::fill_fade_mm`], 1 mm).
        fade: Option<f64>,
    },
}

impl Shape {
    /// The shape with every length multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Shape {
        match self {
            Shape::Circle { diameter } => Shape::Circle {
                diameter: diameter * k,
            },
            Shape::Rect {
                width,
                height,
                corner_radius,
            } => Shape::Rect {
                width: width * k,
                height: height * k,
                corner_radius: corner_radius * k,
            },
            Shape::Polygon { sides, diameter } => Shape::Polygon {
                sides: *sides,
                diameter: diameter * k,
            },
            Shape::Star {
                points,
                outer,
                inner,
            } => Shape::Star {
                points: *points,
                outer: outer * k,
                inner: inner * k,
            },
            Shape::Points { outer, holes } => Shape::Points {
                outer: outer.iter().map(|p| *p * k).collect(),
                holes: holes
                    .iter()
                    .map(|h| h.iter().map(|p| *p * k).collect())
                    .collect(),
            },
            Shape::Svg { file, width } => Shape::Svg {
                file: file.clone(),
                width: width * k,
            },
            Shape::Image {
                file,
                width,
                height,
                outline,
                fade,
            } => Shape::Image {
                file: file.clone(),
                width: width * k,
                height: height.map(|h| h * k),
                outline: *outline,
                fade: fade.map(|f| f * k),
            },
        }
    }
}

/// A polygon with holes: an outer ring counter-clockwise, holes clockwise, each ring listed
/// without repeating its first vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct PolygonWithHoles {
    /// The outer boundary, counter-clockwise.
    pub outer: Vec<DVec2>,
    /// The holes, each clockwise and inside `outer`.
    pub holes: Vec<Vec<DVec2>>,
}

/// One unit polygon placed in UV, as the pattern places it and the imprint takes it: an outer ring and holes, in either orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// The unit (element) it is a copy of; shifted copies across a seam share it.
    pub unit: u32,
    /// The outer ring, not closed (the last point is not a repeat of the first).
    pub outer: Vec<DVec2>,
    /// Holes, each a ring inside `outer`.
    pub holes: Vec<Vec<DVec2>>,
}

impl PolygonWithHoles {
    /// A polygon without holes.
    pub fn new(outer: Vec<DVec2>) -> PolygonWithHoles {
        PolygonWithHoles {
            outer,
            holes: Vec::new(),
        }
    }

    /// The enclosed area: the outer's minus the holes'.
    pub fn area(&self) -> f64 {
        ring::signed_area(&self.outer)
            + self.holes.iter().map(|h| ring::signed_area(h)).sum::<f64>()
    }

    /// Every vertex, outer first.
    pub fn vertices(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.outer
            .iter()
            .chain(self.holes.iter().flatten())
            .copied()
    }

    /// Applies `f` to every vertex (which must keep orientations, e.g. a similarity).
    pub fn map(&mut self, f: impl Fn(DVec2) -> DVec2) {
        for p in self.outer.iter_mut().chain(self.holes.iter_mut().flatten()) {
            *p = f(*p);
        }
    }
}

/// The total area of a set of disjoint polygons.
pub fn area(polygons: &[PolygonWithHoles]) -> f64 {
    polygons.iter().map(PolygonWithHoles::area).sum()
}

/// The bounding box (min, max) of a set of polygons, or `None` if it has no vertex.
pub fn bounds(polygons: &[PolygonWithHoles]) -> Option<(DVec2, DVec2)> {
    let mut it = polygons.iter().flat_map(|p| p.vertices());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

/// Why a shape could not be turned into polygons.
#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    /// The flattening tolerance is not a positive finite number.
    #[error("flattening tolerance {0} must be a positive number")]
    Tolerance(f64),
    /// A size that must be positive is not (only for shapes built in code).
    #[error("{what} is {value}; it must be a positive finite length")]
    Size {
        /// Which size.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A `points` ring is not simple (only for shapes built in code).
    #[error("ring {ring} (0 = outer, then the holes): {source}")]
    Ring {
        /// Which ring.
        ring: usize,
        /// What is wrong.
        source: ring::RingError,
    },
    /// A `points` hole that is not strictly inside the outer ring (only for shapes built in
    /// code).
    #[error("hole {hole} is not inside the outer ring")]
    HoleOutside {
        /// Which hole.
        hole: usize,
    },
    /// The image unit could not be read or outlined ([`image`]).
    #[error(transparent)]
    Image(#[from] image::ImageError),
    /// The SVG file could not be read.
    #[error("{}: cannot read the SVG file: {source}", path.display())]
    SvgIo {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The SVG file is not an SVG usvg can read.
    #[error("{}: not a readable SVG: {message}", path.display())]
    SvgParse {
        /// The file.
        path: PathBuf,
        /// usvg's message.
        message: String,
    },
    /// The SVG has no filled area (only strokes, transparent fills, or nothing).
    #[error(
        "{}: the drawing has no filled area; a unit is the SVG's filled paths (strokes are ignored), give its shapes a fill",
        path.display()
    )]
    SvgEmpty {
        /// The file.
        path: PathBuf,
    },
    /// The SVG file is not a regular file, is too large, or lies outside the hints file's
    /// folder.
    #[error("{source}")]
    SvgFile {
        /// Why it was not read.
        source: Box<FileError>,
    },
    /// The drawing has more shapes, vertices or rings than a unit may have.
    #[error("{}: the drawing has more than {limit} {what} (at {element}); simplify it", path.display())]
    SvgTooComplex {
        /// The file.
        path: PathBuf,
        /// What is counted.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// Where the count went over the limit.
        element: String,
    },
    /// A filled shape of the drawing is smaller than the flattening tolerance at the unit's
    /// size: it would vanish from the print and cannot be imprinted.
    #[error(
        "{}: {element} collapses at this width (no contour with three distinct points and an area of at least {tolerance}²); remove it or make the unit wider",
        path.display()
    )]
    SvgCollapsed {
        /// The file.
        path: PathBuf,
        /// Which element.
        element: String,
        /// The flattening tolerance, in the unit's lengths.
        tolerance: f64,
    },
}

impl ShapeError {
    /// The error of an SVG file that [`crate::io::file`] did not read.
    pub fn svg_file(path: &Path, e: FileError) -> ShapeError {
        match e {
            FileError::Io { source, .. } => ShapeError::SvgIo {
                path: path.to_owned(),
                source,
            },
            source => ShapeError::SvgFile {
                source: Box::new(source),
            },
        }
    }
}

/// The polygons of a unit shape, in the shape's length units, centred on the unit's origin.
/// `base_dir` is where a relative SVG file is looked up (the hints file's folder, which the
/// file must not leave, see [`SideFiles`]); `tolerance` bounds the distance between a curve and
/// its flattening.
///
/// # Errors
/// [`ShapeError`], see the module docs.
pub fn polygons(
    shape: &Shape,
    base_dir: &Path,
    tolerance: f64,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    polygons_in(
        shape,
        &SideFiles::confined(base_dir),
        tolerance,
        &mut Vec::new(),
    )
}

/// As [`polygons`], with side files (an SVG) looked up as `side` says; what was left out of
/// the unit (an SVG's `<image>` elements) is said in `notes`.
///
/// # Errors
/// [`ShapeError`], see the module docs.
pub fn polygons_in(
    shape: &Shape,
    side: &SideFiles,
    tolerance: f64,
    notes: &mut Vec<String>,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(ShapeError::Tolerance(tolerance));
    }
    let positive = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(ShapeError::Size { what, value })
        }
    };
    Ok(match shape {
        Shape::Circle { diameter } => {
            let r = positive("diameter", *diameter)? / 2.0;
            vec![PolygonWithHoles::new(circle(r, tolerance))]
        }
        Shape::Rect {
            width,
            height,
            corner_radius,
        } => {
            let (w, h) = (positive("width", *width)?, positive("height", *height)?);
            let r = *corner_radius;
            if !(r.is_finite() && (0.0..=w.min(h) / 2.0).contains(&r)) {
                return Err(ShapeError::Size {
                    what: "corner_radius (at most half the shorter side)",
                    value: r,
                });
            }
            vec![PolygonWithHoles::new(rect(w, h, r, tolerance))]
        }
        Shape::Polygon { sides, diameter } => {
            let r = positive("diameter", *diameter)? / 2.0;
            if *sides < 3 {
                return Err(ShapeError::Size {
                    what: "sides (at least 3)",
                    value: f64::from(*sides),
                });
            }
            vec![PolygonWithHoles::new(regular(*sides as usize, r))]
        }
        Shape::Star {
            points,
            outer,
            inner,
        } => {
            let ro = positive("outer", *outer)? / 2.0;
            let ri = positive("inner", *inner)? / 2.0;
            if *points < 3 || ri >= ro {
                return Err(ShapeError::Size {
                    what: "star points (at least 3, inner below outer)",
                    value: f64::from(*points),
                });
            }
            vec![PolygonWithHoles::new(star(*points as usize, ro, ri))]
        }
        Shape::Points { outer, holes } => vec![points(outer, holes)?],
        Shape::Svg { file, width } => {
            svg_polygons(file, positive("width", *width)?, side, tolerance, notes)?
        }
        Shape::Image { file, .. } => match height_image(shape, side)? {
            Some(img) => img.outline(&side.folder.join(file))?,
            None => Vec::new(),
        },
    })
}

/// An SVG unit's filled shapes, the drawing scaled to `width`; its `<image>` elements, which
/// are left out, are said in `notes`.
fn svg_polygons(
    file: &Path,
    width: f64,
    side: &SideFiles,
    tolerance: f64,
    notes: &mut Vec<String>,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    let path = side.folder.join(file);
    let data = side
        .read(file, "an SVG unit")
        .map_err(|e| ShapeError::svg_file(&path, e))?;
    let drawing = svg::drawing(&data, &path, width, tolerance)?;
    if !drawing.ignored.is_empty() {
        notes.push(format!(
            "{}: {} <image> element{} not loaded (a unit is the drawing's filled shapes): {}",
            path.display(),
            drawing.ignored.len(),
            if drawing.ignored.len() == 1 { "" } else { "s" },
            drawing.ignored.join(", ")
        ));
    }
    Ok(drawing.polygons)
}

/// How many segments flatten a full circle of radius `r` as a polygon whose sides stay within
/// `tolerance` of it on both sides ([`circle`]): the least `n` with `r · tan²(π / 2n)` at
/// most `tolerance`.
pub fn circle_segments(r: f64, tolerance: f64) -> usize {
    sides(r, tolerance, |x| 2.0 * x.sqrt().atan())
}

/// How many segments flatten a full circle of radius `r` as an inscribed polygon with sagitta
/// `r · (1 − cos(π / n))` at most `tolerance` (the rounded corners of a rect, whose arcs must
/// meet the straight sides).
fn inscribed_segments(r: f64, tolerance: f64) -> usize {
    sides(r, tolerance, |x| (1.0 - x).acos())
}

/// `π / angle(tolerance / r)` sides, rounded up, within `8..=MAX_ARC_SEGMENTS`: `angle` is
/// the half-angle of a side whose error is the tolerance (8 sides when it is `r` or more).
fn sides(r: f64, tolerance: f64, angle: impl Fn(f64) -> f64) -> usize {
    if tolerance >= r {
        return 8;
    }
    let n = (PI / angle(tolerance / r)).ceil();
    if n.is_finite() {
        (n as usize).clamp(8, MAX_ARC_SEGMENTS)
    } else {
        MAX_ARC_SEGMENTS
    }
}

/// A circle of radius `r` as a regular polygon of [`circle_segments`] sides, a vertex on +X,
/// its vertices just outside the circle and its sides' midpoints just inside, by the same
/// distance `r · tan²(π / 2n)` (the circumradius is `2r / (1 + cos(π / n))`): half the error
/// of an inscribed polygon with as many sides, so about 1/√2 as many sides for a tolerance.
pub fn circle(r: f64, tolerance: f64) -> Vec<DVec2> {
    let n = circle_segments(r, tolerance);
    regular(n, 2.0 * r / (1.0 + (PI / n as f64).cos()))
}

/// A regular polygon with `n` vertices on the circle of radius `r`, the first on +X,
/// counter-clockwise.
pub fn regular(n: usize, r: f64) -> Vec<DVec2> {
    (0..n)
        .map(|k| DVec2::from_angle(TAU * k as f64 / n as f64) * r)
        .collect()
}

/// A star with `n` outer vertices at radius `ro` (the first on +X) and inner ones at `ri`.
pub fn star(n: usize, ro: f64, ri: f64) -> Vec<DVec2> {
    (0..2 * n)
        .map(|k| {
            let r = if k % 2 == 0 { ro } else { ri };
            DVec2::from_angle(PI * k as f64 / n as f64) * r
        })
        .collect()
}

/// A centred `w` × `h` rectangle with corners rounded to radius `r`.
pub fn rect(w: f64, h: f64, r: f64, tolerance: f64) -> Vec<DVec2> {
    let half = DVec2::new(w, h) / 2.0;
    if r <= 0.0 {
        return vec![
            DVec2::new(-half.x, -half.y),
            DVec2::new(half.x, -half.y),
            half,
            DVec2::new(-half.x, half.y),
        ];
    }
    let quarter = inscribed_segments(r, tolerance).div_ceil(4).max(1);
    let inner = half - DVec2::splat(r);
    let corners = [
        (DVec2::new(inner.x, inner.y), 0.0),
        (DVec2::new(-inner.x, inner.y), PI / 2.0),
        (DVec2::new(-inner.x, -inner.y), PI),
        (DVec2::new(inner.x, -inner.y), 1.5 * PI),
    ];
    let mut out: Vec<DVec2> = Vec::with_capacity(4 * (quarter + 1));
    for (c, start) in corners {
        for k in 0..=quarter {
            let a = start + PI / 2.0 * k as f64 / quarter as f64;
            let p = c + DVec2::from_angle(a) * r;
            if out.last().is_none_or(|q| q.distance(p) > r * 1e-12) {
                out.push(p);
            }
        }
    }
    if out.len() > 1 && out[0].distance(out[out.len() - 1]) <= r * 1e-12 {
        out.pop();
    }
    out
}

/// `i_overlay`'s shapes (each its outer contour, then its holes) as polygons; a shape with no
/// contour is left out.
pub(crate) fn from_overlay(shapes: Vec<Vec<Vec<[f64; 2]>>>) -> Vec<PolygonWithHoles> {
    shapes
        .into_iter()
        .filter_map(|shape| {
            let mut rings = shape
                .into_iter()
                .map(|c| c.into_iter().map(|[x, y]| DVec2::new(x, y)).collect());
            let outer: Vec<DVec2> = rings.next()?;
            Some(PolygonWithHoles {
                outer,
                holes: rings.collect(),
            })
        })
        .collect()
}

/// A `points` shape: checked, outer made counter-clockwise and holes clockwise.
fn points(outer: &[DVec2], holes: &[Vec<DVec2>]) -> Result<PolygonWithHoles, ShapeError> {
    let oriented = |i: usize, r: &[DVec2], ccw: bool| -> Result<Vec<DVec2>, ShapeError> {
        ring::check_simple(r).map_err(|source| ShapeError::Ring { ring: i, source })?;
        let mut r = ring::dedup(r);
        if (ring::signed_area(&r) > 0.0) != ccw {
            r.reverse();
        }
        Ok(r)
    };
    let outer = oriented(0, outer, true)?;
    let holes = holes
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let h = oriented(i + 1, h, false)?;
            if !ring::ring_inside(&h, &outer) {
                return Err(ShapeError::HoleOutside { hole: i });
            }
            Ok(h)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(PolygonWithHoles { outer, holes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_chord_error_is_below_tolerance_on_both_sides() {
        for (r, tol) in [(1.5, 0.01), (10.0, 0.01), (0.2, 0.001), (100.0, 0.05)] {
            let c = circle(r, tol);
            let n = c.len();
            assert_eq!(n, circle_segments(r, tol));
            // Vertices outside, sides' midpoints inside, each within the tolerance.
            for (k, p) in c.iter().enumerate() {
                let m = 0.5 * (*p + c[(k + 1) % n]);
                assert!(
                    p.length() >= r && p.length() - r <= tol * (1.0 + 1e-12),
                    "r {r}"
                );
                assert!(
                    m.length() <= r && r - m.length() <= tol * (1.0 + 1e-12),
                    "r {r}"
                );
            }
            // And not needlessly fine: one side fewer would exceed it.
            if n > 8 {
                let t = (PI / (2 * (n - 1)) as f64).tan();
                assert!(r * t * t > tol, "r {r} tol {tol}");
            }
        }
    }

    #[test]
    fn rect_with_full_rounding_is_a_stadium() {
        let r = rect(4.0, 2.0, 1.0, 0.01);
        let want = 2.0 * 2.0 + PI; // a 2 × 2 square plus a full circle of radius 1
        let got = ring::signed_area(&r);
        assert!((got - want).abs() < 0.01 * 8.0, "{got} vs {want}");
        assert!(ring::check_simple(&r).is_ok());
    }

    #[test]
    fn star_vertex_on_first_axis() {
        let s = star(5, 2.0, 1.0);
        assert_eq!(s.len(), 10);
        assert_eq!(s[0], DVec2::new(2.0, 0.0));
        assert!((s[1].length() - 1.0).abs() < 1e-12);
        assert!(ring::signed_area(&s) > 0.0);
    }
}
