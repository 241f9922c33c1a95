//! Textures as geometry: cut a surface region along unit polygons, then raise or sink them.
//!
//! - [`imprint()`] cuts the triangles of a charted region (a face set with UV coordinates) along
//!   the boundaries of placed unit polygons, so that the units become patches of the mesh. The
//!   cut is watertight by construction: every point where a unit boundary crosses a mesh edge is
//!   computed once for that edge and shared by all faces on it.
//! - [`extrude()`] turns the inside patches into bumps (+depth) or pockets (−depth), closed by
//!   wall strips along every patch boundary.
//! - [`relief()`] is the two together with a profile (flat, chamfer, cone, dome: inset rings
//!   imprinted as nested constraints, each vertex at the profile's height for its distance to
//!   the unit's boundary), and the checks that name a unit whose extrusion would make the
//!   solid intersect itself.
//! - [`height::relief`] is the relief of image units: the imprint refined where the image's
//!   bilinear height departs from the faces, then displaced by that height.
//! - [`separate()`] splits a raised relief into two solids that touch face to face: the base,
//!   and the texture standing on it, for printing the texture as a part of its own.
//!
//! The UV chart itself comes from the parameterization stage; these modules only read it, one
//! UV triangle per region face, so that an annulus chart whose seam gives one vertex two UVs is
//! handled like any other.

pub mod extrude;
pub mod height;
pub mod hole;
pub mod imprint;
pub mod relief;
pub mod separate;
pub mod union;

pub use crate::shape::Placed;
pub use extrude::{ExtrudeError, ExtrudeOptions, extrude};
pub use imprint::{
    Imprint, ImprintError, ImprintOptions, UvRegion, VertexOrigin, imprint, imprint_nested,
};
pub use relief::{Relief, ReliefError, ReliefOptions, ReliefShape, relief};
pub use separate::{SeparateError, Separated, separate};
