//! The `paint` region of hints v1: brush strokes included in and excluded from another
//! region method's faces.
//!
//! ```json
//! "region": {"paint": {
//!     "base": "auto",
//!     "include": [{"points": [[x, y, z], ...], "radius": 3}],
//!     "exclude": [{"points": [[x, y, z]], "radius": 1.5}]
//! }}
//! ```
//!
//! Strokes are stored as the brush's path on the surface (points in the texture's `space`, in
//! the file's `units`, and a radius), not as face indices, so the same file works on a
//! re-exported mesh. `base` is any other region (`auto`, `all`, `faces`, `within`, `smooth`;
//! not `paint`); without it the region is only what the include strokes cover. The region is
//! `(base ∪ include) \ exclude`, the piece holding the first demonstrated unit
//! ([`crate::region::paint`] says how strokes become faces).

use super::Region;
use glam::DVec3;

/// A painted region.
#[derive(Clone, Debug, PartialEq)]
pub struct PaintRegion {
    /// The region the strokes modify. Default: none, only the included faces.
    pub base: Option<Box<Region>>,
    /// Strokes whose faces join the region. Default: none.
    pub include: Vec<PaintStroke>,
    /// Strokes whose faces leave it. Default: none.
    pub exclude: Vec<PaintStroke>,
}

/// One brush stroke.
#[derive(Clone, Debug, PartialEq)]
pub struct PaintStroke {
    /// The path of the brush's centre, at least one point, in the texture's `space`.
    pub points: Vec<DVec3>,
    /// The brush's radius, a length > 0.
    pub radius: f64,
}

impl PaintRegion {
    /// Every length and point multiplied by `k` (a unit conversion).
    pub fn scale(&mut self, k: f64) {
        for stroke in self.include.iter_mut().chain(&mut self.exclude) {
            stroke.points.iter_mut().for_each(|p| *p *= k);
            stroke.radius *= k;
        }
    }
}

impl Region {
    /// Whether the region names faces by their index in the model file (`faces`, or a
    /// `paint` region on a `faces` base). Such indices mean something only to the first
    /// texture on an object: a texture before it changes the object's triangles.
    pub fn names_file_faces(&self) -> bool {
        match self {
            Region::Faces(_) => true,
            Region::Paint(paint) => (paint.base.as_deref()).is_some_and(Region::names_file_faces),
            _ => false,
        }
    }
}
