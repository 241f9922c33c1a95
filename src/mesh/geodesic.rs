//! Straightest geodesics: a path traced over a triangle mesh from a point in a direction,
//! straight on every face and unfolded across every edge.
//!
//! # Method
//!
//! On a face the path is a straight segment from where it entered to the side it leaves by.
//! Across that side the direction is unfolded into the next face: its component along the
//! shared edge is kept, and its component across the edge turns with the next face's plane
//! (Polthier & Schmies: on a polyhedral surface, away from vertices, straightest and locally
//! shortest geodesics agree, and the unfolding is exact). A path that would run through a
//! vertex is nudged onto the side next to it by a hair, so it goes on past the vertex on one
//! side of it.
//!
//! The trace stops at `max_length`, at a side with no neighbour (a border, a non-manifold
//! edge) or whose neighbour `stay` refuses (a region's border), and after a number of faces
//! that no path of that length over well-shaped faces needs ([`MAX_FACES_PER_TRACE`]).
//!
//! # Complexity
//!
//! O(1) per face crossed.
//!
//! # References
//!
//! - K. Polthier, M. Schmies, "Straightest geodesics on polyhedral surfaces", in Mathematical
//!   Visualization, Springer 1998.

use super::adjacency::Adjacency;
use super::{Mesh, Vec3};

/// The most faces one trace crosses.
pub const MAX_FACES_PER_TRACE: usize = 4_000_000;

/// A point where a trace runs, with the direction it runs in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// The face the path runs on from here.
    pub face: u32,
    /// The point, on that face.
    pub point: Vec3,
    /// The path's length from its start to here.
    pub length: f64,
    /// The direction it runs in from here: unit length, in the face's plane.
    pub direction: Vec3,
}

/// Why a trace stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// It reached its length.
    Length,
    /// It reached a side with no neighbour, or one that `stay` refused.
    Border,
    /// It crossed [`MAX_FACES_PER_TRACE`] faces, or met a degenerate face.
    Limit,
}

/// A traced path: its start, then every point where it enters a face, then its end.
#[derive(Clone, Debug)]
pub struct Trace {
    /// The stations in order; the last one's `direction` is the direction it ended with.
    pub stations: Vec<Station>,
    /// Why it stopped.
    pub stop: Stop,
}

impl Trace {
    /// The point at `length` along the path and the direction there, if the path is that long.
    pub fn at(&self, length: f64) -> Option<Station> {
        let k = self.stations.partition_point(|s| s.length <= length);
        let s = *self.stations.get(k.checked_sub(1)?)?;
        let next = self.stations.get(k);
        if next.is_none() && length > s.length + 1e-12 * (1.0 + length) {
            return None;
        }
        Some(Station {
            point: s.point + s.direction * (length - s.length),
            length,
            ..s
        })
    }
}

/// Traces the straightest geodesic from `point` on `face` in `direction` (projected onto the
/// face's plane) for up to `max_length`, crossing from a face `f` into its neighbour `g` only
/// where `stay(f, g)` is true.
pub fn trace(
    mesh: &Mesh,
    adjacency: &Adjacency,
    face: u32,
    point: Vec3,
    direction: Vec3,
    max_length: f64,
    stay: impl Fn(u32, u32) -> bool,
) -> Trace {
    let mut stations = Vec::new();
    let normal = |f: u32| mesh.face_cross(f as usize).normalize_or_zero();
    let n = normal(face);
    let d = (direction - n * direction.dot(n)).normalize_or_zero();
    if n == Vec3::ZERO || d == Vec3::ZERO {
        return Trace {
            stations,
            stop: Stop::Limit,
        };
    }
    let (mut face, mut point, mut d, mut length) = (face, point, d, 0.0);
    let mut entered_by: Option<usize> = None;
    for _ in 0..MAX_FACES_PER_TRACE {
        stations.push(Station {
            face,
            point,
            length,
            direction: d,
        });
        let corners = mesh.corners(face as usize);
        let Some((side, s, t)) = exit(corners, point, d, entered_by) else {
            return Trace {
                stations,
                stop: Stop::Limit,
            };
        };
        if length + s >= max_length {
            stations.push(Station {
                face,
                point: point + d * (max_length - length),
                length: max_length,
                direction: d,
            });
            return Trace {
                stations,
                stop: Stop::Length,
            };
        }
        let (a, b) = (corners[side], corners[(side + 1) % 3]);
        // Off a vertex by a hair: the path goes on beside it.
        let t = t.clamp(1e-9, 1.0 - 1e-9);
        let exit_point = a + (b - a) * t;
        let Some(next) = adjacency.neighbour(face, side).filter(|&g| stay(face, g)) else {
            stations.push(Station {
                face,
                point: exit_point,
                length: length + s,
                direction: d,
            });
            return Trace {
                stations,
                stop: Stop::Border,
            };
        };
        let Some((turned, side_in_next)) = unfold(mesh, face, side, next, d) else {
            return Trace {
                stations,
                stop: Stop::Limit,
            };
        };
        (d, entered_by) = (turned, side_in_next);
        length += s;
        point = exit_point;
        face = next;
    }
    Trace {
        stations,
        stop: Stop::Limit,
    }
}

/// The direction `d` of a path leaving `face` through its `side` turned into the plane of the
/// neighbour `next` (unfolded about the shared edge), and that edge's side number in `next`;
/// `None` if `next` is degenerate.
fn unfold(
    mesh: &Mesh,
    face: u32,
    side: usize,
    next: u32,
    d: Vec3,
) -> Option<(Vec3, Option<usize>)> {
    let normal = |f: u32| mesh.face_cross(f as usize).normalize_or_zero();
    let [a, b] = [side, (side + 1) % 3].map(|k| mesh.corners(face as usize)[k]);
    let e = (b - a).normalize_or_zero();
    let (nf, ng) = (normal(face), normal(next));
    if ng == Vec3::ZERO {
        return None;
    }
    let out_of_f = e.cross(nf);
    let into_g = e.cross(ng);
    let turned = (e * d.dot(e) + into_g * d.dot(out_of_f)).normalize_or_zero();
    let tri = mesh.triangles[next as usize];
    let (va, vb) = (
        mesh.triangles[face as usize][side],
        mesh.triangles[face as usize][(side + 1) % 3],
    );
    let entered_by = (0..3).find(|&k| {
        let (p, q) = (tri[k], tri[(k + 1) % 3]);
        (p == va && q == vb) || (p == vb && q == va)
    });
    Some((turned, entered_by))
}

/// Where the ray from `p` in direction `d` (in the plane of the triangle `corners`) leaves it:
/// the side (not `entered_by`, and one the ray runs outwards through), the distance and the
/// parameter along the side.
fn exit(
    corners: [Vec3; 3],
    p: Vec3,
    d: Vec3,
    entered_by: Option<usize>,
) -> Option<(usize, f64, f64)> {
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    let mut best: Option<(usize, f64, f64)> = None;
    for side in 0..3 {
        if Some(side) == entered_by {
            continue;
        }
        let (a, b) = (corners[side], corners[(side + 1) % 3]);
        let edge = b - a;
        // Only a side the ray runs out through (a point on a side, running inwards, does
        // not leave by it).
        if d.dot(edge.cross(n)) <= 0.0 {
            continue;
        }
        // Solve p + s·d = a + t·edge in the plane: cross both sides with n.
        let denom = d.cross(edge).dot(n);
        if denom == 0.0 {
            continue;
        }
        let ap = a - p;
        let s = ap.cross(edge).dot(n) / denom;
        let t = ap.cross(d).dot(n) / denom;
        if s >= 0.0 && (-1e-9..=1.0 + 1e-9).contains(&t) && best.is_none_or(|(_, bs, _)| s < bs) {
            best = Some((side, s, t));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn a_path_round_a_cylinder_comes_back_to_its_start() {
        // A faceted cylinder: the geodesic round it at mid-height is the polygon of its facets.
        let mesh = primitives::cylinder(10.0, 20.0, 64, 4);
        let adjacency = Adjacency::new(&mesh);
        let start = Vec3::new(10.0, 0.0, 10.0);
        let face = (0..mesh.triangles.len() as u32)
            .min_by(|&f, &g| {
                let c = |f: u32| {
                    let [a, b, c] = mesh.corners(f as usize);
                    ((a + b + c) / 3.0).distance(start)
                };
                c(f).total_cmp(&c(g))
            })
            .unwrap();
        let [a, b, c] = mesh.corners(face as usize);
        let point = (a + b + c) / 3.0;
        let perimeter = 64.0 * 2.0 * 10.0 * (std::f64::consts::PI / 64.0).sin();
        let trace = trace(
            &mesh,
            &adjacency,
            face,
            point,
            Vec3::Y,
            1.5 * perimeter,
            |_, _| true,
        );
        assert_eq!(trace.stop, Stop::Length);
        let back = trace.at(perimeter).unwrap();
        assert!(back.point.distance(point) < 1e-6, "{}", back.point);
        let ahead = trace.at(perimeter + 1.0).unwrap();
        assert!(ahead.point.distance(trace.at(1.0).unwrap().point) < 1e-6);
    }

    #[test]
    fn a_path_stops_at_a_refused_face() {
        let mesh = primitives::grid_box(4, Vec3::new(8.0, 8.0, 2.0));
        let adjacency = Adjacency::new(&mesh);
        let top: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&f| mesh.face_cross(f as usize).normalize().z > 0.99)
            .collect();
        let face = top[0];
        let [a, b, c] = mesh.corners(face as usize);
        let point = (a + b + c) / 3.0;
        let trace = trace(&mesh, &adjacency, face, point, Vec3::X, 100.0, |_, g| {
            top.contains(&g)
        });
        assert_eq!(trace.stop, Stop::Border);
        let end = trace.stations.last().unwrap();
        assert!((end.point.z - 2.0).abs() < 1e-9);
        assert!(end.length < 8.0);
    }
}
