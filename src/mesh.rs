//! The indexed triangle mesh every stage works on, in `f64`.
//!
//! A [`Mesh`] is a list of positions and a list of triangles that index into it, wound
//! counter-clockwise seen from outside. Readers produce meshes as the file stores them (an STL
//! gives every triangle its own three vertices); [`weld`] merges coincident vertices so that
//! adjacency exists, and [`validate`] says whether the result is a printable solid.

pub mod adjacency;
pub mod bvh;
pub mod geodesic;
pub mod normals;
pub mod primitives;
pub mod validate;
pub mod weld;

pub use glam::DVec3 as Vec3;

/// An indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f64::INFINITY),
        max: Vec3::splat(f64::NEG_INFINITY),
    };

    /// The box around a set of points.
    pub fn of_points<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
    }

    /// This box grown to hold `p`.
    pub fn grow(self, p: Vec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box holding both.
    pub fn union(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// The length of the diagonal, 0 for an empty box.
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            (self.max - self.min).length()
        }
    }

    /// Whether the two boxes share at least one point.
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
            && self.min.z <= other.max.z
            && other.min.z <= self.max.z
    }
}

impl Mesh {
    /// A mesh from its parts. Indices are not checked here: see [`Mesh::sanity_check`].
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh {
            positions,
            triangles,
        }
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|v| self.positions[v as usize])
    }

    /// The bounding box of the vertices that triangles use.
    pub fn bounds(&self) -> Aabb {
        Aabb::of_points(self.positions.iter())
    }

    /// The area-weighted normal of triangle `t`, twice its area long.
    pub fn face_cross(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.corners(t);
        (b - a).cross(c - a)
    }

    /// The total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| 0.5 * self.face_cross(t).length())
            .sum()
    }

    /// The signed volume enclosed (positive for a closed mesh wound outward).
    ///
    /// Each triangle adds the signed volume of the tetrahedron it spans with the centre of the
    /// bounding box, which keeps the terms small and the sum accurate far from the origin.
    pub fn signed_volume(&self) -> f64 {
        let b = self.bounds();
        let o = if b.is_empty() {
            Vec3::ZERO
        } else {
            0.5 * (b.min + b.max)
        };
        let sum: f64 = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| self.positions[v as usize] - o);
                a.dot(b.cross(c))
            })
            .sum();
        sum / 6.0
    }

    /// This mesh with every position mapped by `f`; when `f` mirrors (`flip` is true), the
    /// winding is reversed so that the result still faces outward.
    pub fn transformed(&self, f: impl Fn(Vec3) -> Vec3, flip: bool) -> Mesh {
        Mesh {
            positions: self.positions.iter().map(|&p| f(p)).collect(),
            triangles: if flip {
                self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
            } else {
                self.triangles.clone()
            },
        }
    }

    /// The faces `faces` (indices into `triangles`) as a mesh of their own, in that order, with
    /// the vertices they use in order of first use; and per vertex of that mesh, its vertex
    /// here. Linear in the faces, plus one table of this mesh's vertex count.
    pub fn sub_mesh(&self, faces: impl IntoIterator<Item = usize>) -> (Mesh, Vec<u32>) {
        let mut local: Vec<Option<u32>> = vec![None; self.positions.len()];
        let mut vertices = Vec::new();
        let mut sub = Mesh::default();
        for face in faces {
            sub.triangles.push(self.triangles[face].map(|v| {
                *local[v as usize].get_or_insert_with(|| {
                    vertices.push(v);
                    sub.positions.push(self.positions[v as usize]);
                    (vertices.len() - 1) as u32
                })
            }));
        }
        (sub, vertices)
    }

    /// Appends `other`, keeping its vertices apart from ours.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|v| v + base)));
    }

    /// Panics when an invariant is broken: an index out of range or a non-finite position.
    /// A broken invariant is a bug in tabby, never bad input: readers reject such input first.
    pub fn sanity_check(&self) {
        let n = self.positions.len();
        for (t, tri) in self.triangles.iter().enumerate() {
            for &v in tri {
                assert!((v as usize) < n, "triangle {t} indexes vertex {v} of {n}");
            }
        }
        for (i, p) in self.positions.iter().enumerate() {
            assert!(p.is_finite(), "vertex {i} is not finite: {p}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_volume_and_area() {
        let m = primitives::cube(1.0);
        m.sanity_check();
        assert!((m.signed_volume() - 1.0).abs() < 1e-12);
        assert!((m.area() - 6.0).abs() < 1e-12);
        let far = m.transformed(|p| p + Vec3::splat(1e6), false);
        assert!((far.signed_volume() - 1.0).abs() < 1e-9);
        let mirrored = m.transformed(|p| Vec3::new(-p.x, p.y, p.z), true);
        assert!((mirrored.signed_volume() - 1.0).abs() < 1e-12);
    }
}
