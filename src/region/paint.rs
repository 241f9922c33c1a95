//! Painted regions: brush strokes on the surface turned into faces, include ∪ base minus
//! exclude.
//!
//! A painted region is stored as the strokes the user brushed (points in the model's frame and
//! a radius), not as face indices, so that one hints file works on a re-exported or remeshed
//! model. This module turns strokes into faces of the mesh at hand.
//!
//! # Method
//!
//! A stroke is a polyline `p₀ … pₙ` (one point is a dab) with a radius `r`. Its faces are:
//!
//! 1. every point is projected to its closest surface point (BVH); a point farther than
//!    `r + reach` from the surface is an error that names the stroke and the point;
//! 2. the *tube* of the projected polyline: faces whose closest distance in 3D to one of its
//!    segments (or to the lone point) is at most `r` (the triangle–segment distance: the
//!    segment's ends against the triangle, the triangle's sides against the segment, and zero
//!    where the segment passes through the triangle). Candidates come from a BVH box query
//!    around each segment grown by `r`;
//! 3. of the tube, only the faces reached across edges from the faces the points project onto
//!    (a flood fill inside the tube).
//!
//! The distance is measured in 3D, not along the surface: it is what the page's round brush
//! shows, it does not depend on how the surface is triangulated (a remeshed model gives the
//! same area, up to one face's size at the border), and it costs one box query per segment
//! instead of a geodesic solve per stroke. Step 3 brings back what a geodesic measure is for:
//! the far side of a wall thinner than `r` is in the tube but is not reached along the surface
//! within it, so it is not painted. A face counts when any part of it lies within `r`: an
//! excluded stroke then leaves no remaining face that touches the brushed band, so no unit
//! kept whole inside the region stands in it.
//!
//! The region is then `(base ∪ include) \ exclude` ([`paint`]); `base` is the faces of another
//! region method (or none). Of what is left, the edge-connected piece that holds the first
//! demonstrated unit is the region (a chart needs one piece); where that piece's faces around
//! a vertex form two fans (a pinch, which no chart can flatten), the faces around that vertex
//! leave it, until none is left. Leaving rather than filling keeps an exclusion exact.
//!
//! # Complexity
//!
//! Per stroke of `s` segments: `s` BVH box queries, each O(log n + k) for the k faces near it,
//! a constant-time distance per candidate and segment, and a flood fill over the tube's faces.
//! Combining is linear in the mesh.
//!
//! # Preconditions
//!
//! The mesh is welded, `adjacency` and `bvh` were built from it, and strokes are in its frame
//! and unit.
//!
//! # Errors
//!
//! [`PaintError`]: a stroke point off the surface (naming the stroke and the point), a first
//! unit outside the painted region.

use super::connected;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::{Bvh, closest_point_on_triangle};
use crate::mesh::{Aabb, Mesh, Vec3};
use crate::vocab::Vocabulary;

/// Which list a stroke is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaintSide {
    /// Its faces join the region.
    Include,
    /// Its faces leave the region.
    Exclude,
}

impl Vocabulary for PaintSide {
    const ALL: &'static [(PaintSide, &'static str)] = &[
        (PaintSide::Include, "include"),
        (PaintSide::Exclude, "exclude"),
    ];
}

impl std::fmt::Display for PaintSide {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One brush stroke, in the mesh's frame and unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Brush {
    /// The polyline the brush's centre followed, at least one point.
    pub points: Vec<Vec3>,
    /// The brush's radius, > 0.
    pub radius: f64,
}

/// A painted region's inputs.
#[derive(Clone, Copy, Debug)]
pub struct Paint<'a> {
    /// The faces of the region method the paint modifies; none: only the included faces.
    pub base: Option<&'a [u32]>,
    /// Strokes whose faces join the region.
    pub include: &'a [Brush],
    /// Strokes whose faces leave it.
    pub exclude: &'a [Brush],
    /// How much farther than its radius a stroke point may be from the surface.
    pub reach: f64,
}

/// A painted region.
#[derive(Clone, Debug, PartialEq)]
pub struct Painted {
    /// The region's faces, sorted.
    pub faces: Vec<u32>,
    /// How many faces the include strokes cover.
    pub included: usize,
    /// How many faces the exclude strokes cover.
    pub excluded: usize,
}

/// Why a painted region cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PaintError {
    /// A stroke point is too far from the surface.
    #[error(
        "point {point} of {side} stroke {stroke} is {distance:.3} from the surface, farther than \
         {limit:.3} (its radius plus the allowed offset)"
    )]
    OffSurface {
        /// Which list the stroke is in.
        side: PaintSide,
        /// The stroke's index in its list, from 0.
        stroke: usize,
        /// The point's index in the stroke, from 0.
        point: usize,
        /// Its distance from the surface.
        distance: f64,
        /// The largest distance allowed.
        limit: f64,
    },
    /// The first demonstrated unit is not on the painted region.
    #[error(
        "the first demonstrated unit stands on face {face}, which is {why}: paint it in, or \
         demonstrate on the painted region"
    )]
    FirstUnitOutside {
        /// The face it stands on.
        face: u32,
        /// "excluded by a stroke" or "neither included nor in the base region".
        why: &'static str,
    },
}

/// The faces brushed by `brush`, as a membership mask over the mesh's faces.
///
/// # Errors
/// The index and distance of the first point farther than `radius + reach` from the surface.
pub fn brushed(
    mesh: &Mesh,
    adjacency: &Adjacency,
    bvh: &Bvh,
    brush: &Brush,
    reach: f64,
) -> Result<Vec<bool>, (usize, f64)> {
    let limit = brush.radius + reach;
    let mut on_surface = Vec::with_capacity(brush.points.len());
    let mut seeds = Vec::with_capacity(brush.points.len());
    for (k, &p) in brush.points.iter().enumerate() {
        match bvh.closest_point(mesh, p) {
            Some(c) if c.distance <= limit => {
                on_surface.push(c.point);
                seeds.push(c.face);
            }
            Some(c) => return Err((k, c.distance)),
            None => return Err((k, f64::INFINITY)),
        }
    }
    let segments: Vec<(Vec3, Vec3)> = match on_surface.as_slice() {
        [only] => vec![(*only, *only)],
        points => points.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    let mut in_tube = vec![false; mesh.triangles.len()];
    let grow = Vec3::splat(brush.radius);
    for &(a, b) in &segments {
        let query = Aabb {
            min: a.min(b) - grow,
            max: a.max(b) + grow,
        };
        bvh.for_each_in_box(&query, |f| {
            if !in_tube[f as usize] {
                let [p, q, r] = mesh.corners(f as usize);
                in_tube[f as usize] = segment_triangle_distance(a, b, p, q, r) <= brush.radius;
            }
        });
    }
    let mut painted = vec![false; mesh.triangles.len()];
    let mut stack = Vec::new();
    for &s in &seeds {
        if !painted[s as usize] {
            painted[s as usize] = true;
            stack.push(s);
        }
    }
    while let Some(f) = stack.pop() {
        for k in 0..3 {
            if let Some(g) = adjacency.neighbour(f, k)
                && in_tube[g as usize]
                && !painted[g as usize]
            {
                painted[g as usize] = true;
                stack.push(g);
            }
        }
    }
    Ok(painted)
}

/// The painted region around face `seed` (the first demonstrated unit's).
///
/// # Errors
/// [`PaintError::OffSurface`] for a stroke point off the surface;
/// [`PaintError::FirstUnitOutside`] when `seed` is not in `(base ∪ include) \ exclude`.
pub fn paint(
    mesh: &Mesh,
    adjacency: &Adjacency,
    bvh: &Bvh,
    paint: Paint,
    seed: u32,
) -> Result<Painted, PaintError> {
    let n = mesh.triangles.len();
    let strokes = |side: PaintSide, brushes: &[Brush]| -> Result<Vec<bool>, PaintError> {
        let mut mask = vec![false; n];
        for (stroke, brush) in brushes.iter().enumerate() {
            let one = brushed(mesh, adjacency, bvh, brush, paint.reach).map_err(
                |(point, distance)| PaintError::OffSurface {
                    side,
                    stroke,
                    point,
                    distance,
                    limit: brush.radius + paint.reach,
                },
            )?;
            mask.iter_mut().zip(one).for_each(|(m, o)| *m |= o);
        }
        Ok(mask)
    };
    let include = strokes(PaintSide::Include, paint.include)?;
    let exclude = strokes(PaintSide::Exclude, paint.exclude)?;
    let mut member = include.clone();
    for &f in paint.base.unwrap_or_default() {
        member[f as usize] = true;
    }
    let why = if exclude[seed as usize] {
        Some("excluded by a stroke")
    } else if !member[seed as usize] {
        Some("neither included nor in the base region")
    } else {
        None
    };
    if let Some(why) = why {
        return Err(PaintError::FirstUnitOutside { face: seed, why });
    }
    member.iter_mut().zip(&exclude).for_each(|(m, x)| *m &= !x);
    let faces = open_pinches(mesh, adjacency, seed, member)?;
    Ok(Painted {
        faces,
        included: include.iter().filter(|&&m| m).count(),
        excluded: exclude.iter().filter(|&&m| m).count(),
    })
}

/// The edge-connected piece of `member` holding `seed`, with the faces around every vertex
/// where that piece forms more than one fan taken out, until none is left.
fn open_pinches(
    mesh: &Mesh,
    adjacency: &Adjacency,
    seed: u32,
    mut member: Vec<bool>,
) -> Result<Vec<u32>, PaintError> {
    loop {
        let piece = connected(adjacency, seed, &member);
        member.iter_mut().for_each(|m| *m = false);
        piece.iter().for_each(|&f| member[f as usize] = true);
        let mut corners: Vec<u32> = piece
            .iter()
            .flat_map(|&f| mesh.triangles[f as usize])
            .collect();
        corners.sort_unstable();
        corners.dedup();
        let pinched: Vec<u32> = (corners.into_iter())
            .filter(|&v| super::fans(mesh, adjacency, v, &member) > 1)
            .collect();
        if pinched.is_empty() {
            return Ok(piece);
        }
        for v in pinched {
            adjacency
                .vertex_faces(v)
                .iter()
                .for_each(|&f| member[f as usize] = false);
        }
        if !member[seed as usize] {
            return Err(PaintError::FirstUnitOutside {
                face: seed,
                why: "at a pinch of the painted region (two areas touching at a corner)",
            });
        }
    }
}

/// The closest distance between segment `ab` and triangle `pqr` in 3D.
pub fn segment_triangle_distance(a: Vec3, b: Vec3, p: Vec3, q: Vec3, r: Vec3) -> f64 {
    let normal = (q - p).cross(r - p);
    let (da, db) = (normal.dot(a - p), normal.dot(b - p));
    if da * db < 0.0 {
        // The segment crosses the triangle's plane: zero when the crossing is inside.
        let x = a + (b - a) * (da / (da - db));
        let (c, _) = closest_point_on_triangle(x, p, q, r);
        if (c - x).length() <= 1e-12 * (1.0 + x.length()) {
            return 0.0;
        }
    }
    let ends = [a, b].map(|e| (closest_point_on_triangle(e, p, q, r).0 - e).length());
    let sides = [(p, q), (q, r), (r, p)].map(|(s, t)| segment_segment_distance(a, b, s, t));
    ends.into_iter().chain(sides).fold(f64::INFINITY, f64::min)
}

/// The closest distance between segments `ab` and `cd` in 3D (Ericson, "Real-Time Collision
/// Detection", §5.1.9: the clamped minimum of the squared distance over both parameters).
pub fn segment_segment_distance(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> f64 {
    let (u, v, w) = (b - a, d - c, a - c);
    let (uu, vv, uv, uw, vw) = (u.dot(u), v.dot(v), u.dot(v), u.dot(w), v.dot(w));
    let tiny = 1e-300;
    let (s, t) = if uu <= tiny && vv <= tiny {
        (0.0, 0.0)
    } else if uu <= tiny {
        (0.0, (vw / vv).clamp(0.0, 1.0))
    } else if vv <= tiny {
        ((-uw / uu).clamp(0.0, 1.0), 0.0)
    } else {
        let denominator = uu * vv - uv * uv;
        let mut s = if denominator > tiny {
            ((uv * vw - vv * uw) / denominator).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut t = (uv * s + vw) / vv;
        if t < 0.0 {
            t = 0.0;
            s = (-uw / uu).clamp(0.0, 1.0);
        } else if t > 1.0 {
            t = 1.0;
            s = ((uv - uw) / uu).clamp(0.0, 1.0);
        }
        (s, t)
    };
    ((a + u * s) - (c + v * t)).length()
}

#[cfg(test)]
#[path = "paint/tests.rs"]
mod tests;
