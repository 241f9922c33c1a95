//! tabby puts 3D-printable textures on existing models by autocompletion.
//!
//! This crate is the library behind the `tabby` command. Its modules follow the data as it
//! flows through the tool:
//!
//! - [`mesh`]: the indexed triangle mesh, welding, adjacency, normals, the BVH and validation;
//! - [`param`]: charts, near-isometric UV coordinates of a surface region (ARAP);
//! - [`io`]: readers for STL, OBJ and 3MF and writers for 3MF and STL, with errors that say where.
//!
//! See `ARCHITECTURE.md` for the module graph and the invariants each stage relies on.

pub mod io;
pub mod mesh;
pub mod param;
