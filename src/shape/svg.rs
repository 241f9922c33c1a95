//! An SVG drawing's filled area as polygons with holes.
//!
//! 1. usvg parses the file and normalises it: basic shapes (`circle`, `rect`, `polygon`, …)
//!    become paths, CSS and `transform`s are resolved, every path carries its absolute
//!    transform and its fill (or none).
//! 2. Every visible path with a fill of non-zero opacity is flattened: lines as they are,
//!    quadratic and cubic Béziers by uniform subdivision into n pieces, n chosen from the
//!    bound on the second derivative so that the distance between curve and chord is at most
//!    the tolerance (for a cubic, |B''| ≤ 6·max(|P₀ − 2P₁ + P₂|, |P₁ − 2P₂ + P₃|), and the
//!    chord error of a piece of parameter length 1/n is at most |B''|max / (8n²)). The y axis
//!    is flipped, so that the drawing's up is the unit's +Y.
//! 3. Each path's contours are resolved under its own fill rule (non-zero or even-odd) with
//!    i_overlay, then all paths are unioned (non-zero over the resolved shapes, whose outers
//!    are counter-clockwise and holes clockwise). Strokes are ignored: a unit is its fill.
//! 4. The result is scaled uniformly so that its bounding box is `width` wide (its height
//!    follows the aspect ratio) and moved so that the box's centre is the origin. The
//!    drawing's canvas (`width`, `height`, `viewBox`) plays no part: margins around the art
//!    do not shift the unit.
//!
//! The final scale is known only once the filled area is, so the drawing is flattened twice:
//! once coarsely to measure it, then at the tolerance mapped back into drawing units.
//!
//! # What is never read
//! An outline needs no raster and no other file: `<image>` elements are never resolved, whether
//! their `href` names a file, a URL or inline data (usvg's resolvers are replaced by ones that
//! refuse everything), and their hrefs are returned in [`Svg::ignored`] so the report can say
//! so. usvg expands no external entities, loads no fonts (text is left out of this build) and
//! follows `href`s only to elements of the same file.
//!
//! # Limits
//! A unit's outline is bounded, so a drawing of a million specks fails at once with a message
//! that names the element, not late in the imprint: at most [`MAX_SHAPES`] filled shapes, at
//! most [`MAX_VERTICES`] vertices after flattening, at most [`MAX_RINGS`] rings (outers and
//! holes) after the union, and no shape whose contours collapse (fewer than three distinct
//! points, or an area under the square of the tolerance) once scaled to the unit's width.
//!
//! # References
//! The flattening bound: e.g. J. Lane, R. Riesenfeld, "A Theoretical Development for the
//! Computer Generation and Display of Piecewise Polynomial Surfaces", IEEE TPAMI 2 (1980).
//!
//! # Errors
//! [`ShapeError::SvgIo`], [`ShapeError::SvgFile`], [`ShapeError::SvgParse`],
//! [`ShapeError::SvgEmpty`], [`ShapeError::SvgTooComplex`], [`ShapeError::SvgCollapsed`].

use super::{PolygonWithHoles, ShapeError, bounds};
use crate::io::file::{FileLimits, read_regular};
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;
use std::path::Path;
use std::sync::Mutex;
use usvg::tiny_skia_path::{PathSegment, Point};

/// The most filled shapes (paths, circles, rects, … with a visible fill) a drawing may have.
pub const MAX_SHAPES: usize = 10_000;

/// The most vertices a flattened drawing may have.
pub const MAX_VERTICES: usize = 100_000;

/// The most rings (outers and holes) a drawing's filled area may have.
pub const MAX_RINGS: usize = 2_000;

/// The most pieces one curve segment is cut into.
const MAX_PIECES: usize = 4096;

/// A path's contours in drawing units (y up), with its fill rule.
struct FilledPath {
    contours: Vec<Vec<[f64; 2]>>,
    rule: FillRule,
}

/// One filled shape of the drawing: its outline with the absolute transform applied, its
/// fill rule, and how errors name it.
struct Filled {
    data: usvg::tiny_skia_path::Path,
    rule: FillRule,
    element: Element,
}

/// How an SVG element is named in errors: by its `id`, or by its place among the drawing's
/// filled shapes in document order, counted from 0.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Element {
    /// The element's `id` attribute.
    Id(String),
    /// The element's index among the filled shapes.
    Index(usize),
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Element::Id(id) => write!(f, "the element with id \"{id}\""),
            Element::Index(i) => write!(f, "filled shape {i} (from 0, in document order)"),
        }
    }
}

/// A drawing's filled area, and what was left out of it.
#[derive(Clone, Debug, Default)]
pub struct Svg {
    /// The filled area, `width` wide, centred on the origin.
    pub polygons: Vec<PolygonWithHoles>,
    /// The `href` of every `<image>` that was not loaded (data URLs shortened to their type).
    pub ignored: Vec<String>,
}

/// Reads `path` (a regular file of at most [`FileLimits::DEFAULT`]'s side-file size) and
/// returns its filled area, `width` wide, centred on the origin, flattened to `tolerance` (in
/// the same length units as `width`).
///
/// # Errors
/// See the module docs.
pub fn polygons(
    path: &Path,
    width: f64,
    tolerance: f64,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    let data = read_regular(path, FileLimits::DEFAULT.side, "an SVG unit")
        .map_err(|e| ShapeError::svg_file(path, e))?;
    from_data(&data, path, width, tolerance)
}

/// As [`polygons`], from the file's bytes; `path` names it in errors.
///
/// # Errors
/// See the module docs.
pub fn from_data(
    data: &[u8],
    path: &Path,
    width: f64,
    tolerance: f64,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    Ok(drawing(data, path, width, tolerance)?.polygons)
}

/// As [`from_data`], with the `<image>` elements that were not loaded.
///
/// # Errors
/// See the module docs.
pub fn drawing(data: &[u8], path: &Path, width: f64, tolerance: f64) -> Result<Svg, ShapeError> {
    let ignored = Mutex::new(Vec::new());
    let tree = parse(data, &ignored).map_err(|e| ShapeError::SvgParse {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    let mut paths = Vec::new();
    collect(tree.root(), &mut paths);
    if paths.len() > MAX_SHAPES {
        return Err(ShapeError::SvgTooComplex {
            path: path.to_owned(),
            what: "filled shapes",
            limit: MAX_SHAPES,
            element: paths[MAX_SHAPES].element.to_string(),
        });
    }
    let polygons = outline(&paths, path, width, tolerance)?;
    let ignored = ignored.into_inner().unwrap_or_else(|p| p.into_inner());
    Ok(Svg { polygons, ignored })
}

/// Parses `data` with every image href refused and noted in `ignored`.
fn parse(data: &[u8], ignored: &Mutex<Vec<String>>) -> Result<usvg::Tree, usvg::Error> {
    let note = |href: String| {
        if let Ok(mut list) = ignored.lock() {
            list.push(href.chars().take(200).collect());
        }
    };
    let options = usvg::Options {
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(move |mime: &str, _, _: &usvg::Options| {
                note(format!("data:{mime}"));
                None
            }),
            resolve_string: Box::new(move |href: &str, _: &usvg::Options| {
                note(href.to_owned());
                None
            }),
        },
        ..usvg::Options::default()
    };
    usvg::Tree::from_data(data, &options)
}

/// The filled area of `paths`, `width` wide, centred on the origin.
fn outline(
    paths: &[Filled],
    path: &Path,
    width: f64,
    tolerance: f64,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    let empty = || ShapeError::SvgEmpty {
        path: path.to_owned(),
    };
    // Pass 1: measure the filled area coarsely, relative to the outlines' extent.
    let extent = outline_extent(paths).ok_or_else(empty)?;
    let coarse = fill(paths, extent * 1e-4, path, None)?;
    let (lo, hi) = bounds(&coarse).ok_or_else(empty)?;
    let measured = hi.x - lo.x;
    if !(measured > 0.0 && measured.is_finite()) {
        return Err(empty());
    }
    // Pass 2: flatten at the tolerance in drawing units. The coarse width is within the
    // coarse tolerance of the true one; half the tolerance leaves room for that.
    let drawing_tolerance = 0.5 * tolerance * measured / width;
    let at_width = Collapse {
        scale: width / measured,
        tolerance,
    };
    let mut polys = fill(
        paths,
        drawing_tolerance.min(extent * 1e-4),
        path,
        Some(at_width),
    )?;
    let rings: usize = polys.iter().map(|p| 1 + p.holes.len()).sum();
    if rings > MAX_RINGS {
        return Err(ShapeError::SvgTooComplex {
            path: path.to_owned(),
            what: "rings (outers and holes) in its filled area",
            limit: MAX_RINGS,
            element: format!("{rings} rings in all"),
        });
    }
    let (lo, hi) = bounds(&polys).ok_or_else(empty)?;
    let scale = width / (hi.x - lo.x);
    let centre = (lo + hi) / 2.0;
    for p in &mut polys {
        p.map(|q| (q - centre) * scale);
    }
    if polys.iter().map(PolygonWithHoles::area).sum::<f64>() <= 0.0 {
        return Err(empty());
    }
    Ok(polys)
}

/// Every visible, filled path below `group`, with its absolute transform applied.
fn collect(group: &usvg::Group, out: &mut Vec<Filled>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => collect(g, out),
            usvg::Node::Path(p) => {
                if out.len() > MAX_SHAPES {
                    return;
                }
                let Some(fill) = p.fill() else { continue };
                if !p.is_visible() || fill.opacity().get() <= 0.0 {
                    continue;
                }
                let rule = match fill.rule() {
                    usvg::FillRule::NonZero => FillRule::NonZero,
                    usvg::FillRule::EvenOdd => FillRule::EvenOdd,
                };
                let data = p.data().clone();
                if let Some(data) = data.transform(p.abs_transform()) {
                    let element = if p.id().is_empty() {
                        Element::Index(out.len())
                    } else {
                        Element::Id(p.id().to_owned())
                    };
                    out.push(Filled {
                        data,
                        rule,
                        element,
                    });
                }
            }
            // Images have no outline; text needs fonts, which this build leaves out.
            usvg::Node::Image(_) | usvg::Node::Text(_) => {}
        }
    }
}

/// The larger side of the box around all path points (control points included).
fn outline_extent(paths: &[Filled]) -> Option<f64> {
    let mut it = paths.iter().flat_map(|p| p.data.points().iter().copied());
    let first = it.next()?;
    let (lo, hi) = it.fold((first, first), |(lo, hi), q| {
        (
            Point::from_xy(lo.x.min(q.x), lo.y.min(q.y)),
            Point::from_xy(hi.x.max(q.x), hi.y.max(q.y)),
        )
    });
    let e = f64::from((hi.x - lo.x).max(hi.y - lo.y));
    (e > 0.0 && e.is_finite()).then_some(e)
}

/// Flattens every path at `tolerance` (drawing units), resolves each one's fill rule, and
/// unions the results.
fn fill(
    paths: &[Filled],
    tolerance: f64,
    file: &Path,
    collapse: Option<Collapse>,
) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    let mut budget = MAX_VERTICES;
    let mut resolved: Vec<Vec<[f64; 2]>> = Vec::new();
    for path in paths {
        let filled = flatten(&path.data, path.rule, tolerance, &mut budget).ok_or_else(|| {
            ShapeError::SvgTooComplex {
                path: file.to_owned(),
                what: "vertices after flattening",
                limit: MAX_VERTICES,
                element: path.element.to_string(),
            }
        })?;
        if let Some(c) = collapse
            && c.collapses(&filled.contours)
        {
            return Err(ShapeError::SvgCollapsed {
                path: file.to_owned(),
                element: path.element.to_string(),
                tolerance: c.tolerance,
            });
        }
        for shape in filled.contours.simplify_shape(filled.rule) {
            resolved.extend(shape);
        }
    }
    let union = resolved.simplify_shape(FillRule::NonZero);
    Ok(super::from_overlay(union))
}

/// When a shape counts as collapsed: once the drawing is `scale` times its size, none of its
/// contours has three distinct points and an area of at least `tolerance²` (unit lengths).
#[derive(Clone, Copy)]
struct Collapse {
    scale: f64,
    tolerance: f64,
}

impl Collapse {
    fn collapses(self, contours: &[Vec<[f64; 2]>]) -> bool {
        let area = |c: &Vec<[f64; 2]>| {
            let n = c.len();
            let twice: f64 = (0..n)
                .map(|i| {
                    let (a, b) = (c[i], c[(i + 1) % n]);
                    a[0] * b[1] - a[1] * b[0]
                })
                .sum();
            (twice / 2.0).abs() * self.scale * self.scale
        };
        let distinct = |c: &Vec<[f64; 2]>| {
            let mut q: Vec<[u64; 2]> = c.iter().map(|p| p.map(f64::to_bits)).collect();
            q.sort_unstable();
            q.dedup();
            q.len()
        };
        !contours
            .iter()
            .any(|c| distinct(c) >= 3 && area(c) >= self.tolerance * self.tolerance)
    }
}

/// One path's contours, flattened; `None` if it would exceed the vertex budget.
fn flatten(
    data: &usvg::tiny_skia_path::Path,
    rule: FillRule,
    tolerance: f64,
    budget: &mut usize,
) -> Option<FilledPath> {
    let mut contours: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    let mut last = DVec2::ZERO;
    let mut start = DVec2::ZERO;
    let p = |q: Point| DVec2::new(f64::from(q.x), -f64::from(q.y));
    let push = |current: &mut Vec<[f64; 2]>, q: DVec2, budget: &mut usize| -> Option<()> {
        *budget = budget.checked_sub(1)?;
        current.push([q.x, q.y]);
        Some(())
    };
    let finish = |current: &mut Vec<[f64; 2]>, contours: &mut Vec<Vec<[f64; 2]>>| {
        if current.len() >= 3 {
            contours.push(std::mem::take(current));
        } else {
            current.clear();
        }
    };
    for segment in data.segments() {
        let draws = !matches!(segment, PathSegment::MoveTo(_) | PathSegment::Close);
        if draws && current.is_empty() {
            // A segment right after a close starts where that subpath started.
            push(&mut current, start, budget)?;
        }
        match segment {
            PathSegment::MoveTo(q) => {
                finish(&mut current, &mut contours);
                last = p(q);
                start = last;
                push(&mut current, last, budget)?;
            }
            PathSegment::LineTo(q) => {
                last = p(q);
                push(&mut current, last, budget)?;
            }
            PathSegment::QuadTo(c, q) => {
                let q = p(q);
                for b in quad_points(last, p(c), q, tolerance) {
                    push(&mut current, b, budget)?;
                }
                last = q;
            }
            PathSegment::CubicTo(c1, c2, q) => {
                let q = p(q);
                for b in cubic_points(last, p(c1), p(c2), q, tolerance) {
                    push(&mut current, b, budget)?;
                }
                last = q;
            }
            PathSegment::Close => {
                finish(&mut current, &mut contours);
                last = start;
            }
        }
    }
    finish(&mut current, &mut contours);
    Some(FilledPath { contours, rule })
}

/// The points after `from` of the quadratic Bézier curve from `from` by `c` to `to`, in as
/// many equal steps of the parameter as keep the chords within `tolerance` of the curve.
fn quad_points(from: DVec2, c: DVec2, to: DVec2, tolerance: f64) -> impl Iterator<Item = DVec2> {
    let d = (from - 2.0 * c + to).length();
    let n = pieces((d / (4.0 * tolerance)).sqrt());
    (1..=n).map(move |k| {
        let t = k as f64 / n as f64;
        let s = 1.0 - t;
        from * s * s + c * 2.0 * s * t + to * t * t
    })
}

/// The points after `from` of the cubic Bézier curve from `from` by `c1` and `c2` to `to`, as
/// [`quad_points`] does.
fn cubic_points(
    from: DVec2,
    c1: DVec2,
    c2: DVec2,
    to: DVec2,
    tolerance: f64,
) -> impl Iterator<Item = DVec2> {
    let d = (from - 2.0 * c1 + c2)
        .length()
        .max((c1 - 2.0 * c2 + to).length());
    let n = pieces((0.75 * d / tolerance).sqrt());
    (1..=n).map(move |k| {
        let t = k as f64 / n as f64;
        let s = 1.0 - t;
        from * s * s * s + c1 * 3.0 * s * s * t + c2 * 3.0 * s * t * t + to * t * t * t
    })
}

/// A piece count from its real-valued bound: at least 1, at most [`MAX_PIECES`].
fn pieces(bound: f64) -> usize {
    if bound.is_finite() {
        (bound.ceil() as usize).clamp(1, MAX_PIECES)
    } else {
        MAX_PIECES
    }
}
