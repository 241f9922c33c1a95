//! Welding: merging vertices that lie at the same position.
//!
//! Placeholder: the API is fixed, the body is being written.

use super::Mesh;

/// How [`weld`] decides that two vertices are one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeldOptions {
    /// Vertices closer than this fraction of the bounding box's diagonal merge.
    /// Default: 1e-7.
    pub relative_tolerance: f64,
}

impl WeldOptions {
    /// The documented defaults.
    pub const DEFAULT: WeldOptions = WeldOptions {
        relative_tolerance: 1e-7,
    };
}

impl Default for WeldOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A welded mesh and what welding did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Welded {
    /// The welded mesh: no two vertices within the tolerance, no unreferenced vertex, and no
    /// triangle that uses one vertex twice.
    pub mesh: Mesh,
    /// For each triangle of `mesh`, the index of the input triangle it came from.
    pub face_origin: Vec<u32>,
    /// How many input vertices merged into others.
    pub merged_vertices: usize,
    /// Input triangles removed because two of their corners welded into one (zero-area
    /// slivers), in input order.
    pub removed_slivers: Vec<u32>,
}

/// Merges vertices of `mesh` that lie within the tolerance of each other.
pub fn weld(mesh: &Mesh, _options: &WeldOptions) -> Welded {
    Welded {
        mesh: mesh.clone(),
        face_origin: (0..mesh.triangles.len() as u32).collect(),
        merged_vertices: 0,
        removed_slivers: Vec::new(),
    }
}
