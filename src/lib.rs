//! tabby puts 3D-printable textures on existing models by autocompletion.
//!
//! This crate is the library behind the `tabby` command. Its modules follow the data as it
//! flows through the tool:
//!
//! - [`mesh`]: the indexed triangle mesh, welding, adjacency, normals, the BVH and validation;
//! - [`io`]: readers for STL, OBJ and 3MF and writers for 3MF and STL, with errors that say where;
//! - [`vocab`]: the texture vocabulary (kind, profile, pattern, edge, region method), one
//!   spelling table each;
//! - [`hints`]: the hints file (the user's demonstration), read strictly, and its JSON Schema;
//! - [`shape`]: texture-unit shapes (primitives and SVG) as 2D polygons with holes;
//! - [`param`]: charts, near-isometric UV coordinates of a surface region (ARAP);
//! - [`pattern`]: pattern inference, from a few demonstrated units to every unit in the chart;
//! - [`texture`]: the imprint of unit polygons into a charted region, and its extrusion;
//! - [`region`]: which faces a texture covers;
//! - [`pipeline`]: the whole job of `tabby apply` and `tabby suggest`, and its report;
//! - [`render`]: the preview rasterizer;
//! - [`watch`]: the watch-folder daemon;
//! - [`failure`]: the exit codes and error records the command and the daemon share.
//!
//! # Example
//! Read a model, weld it and check that it is a printable solid:
//! ```
//! use tabby::io::stl;
//! use tabby::mesh::{primitives, validate, weld};
//!
//! let bytes = stl::write_binary(&primitives::cube(10.0), "cube");
//! let model = stl::read(&bytes)?;
//! let welded = weld::weld(&model.objects[0].mesh, &weld::WeldOptions::DEFAULT);
//! assert_eq!(welded.mesh.positions.len(), 8);
//! let report = validate::validate(&welded.mesh, &validate::ValidateOptions::DEFAULT);
//! assert!(report.is_printable());
//! assert!((report.volume - 1000.0).abs() < 1e-9);
//! # Ok::<(), tabby::io::stl::StlError>(())
//! ```
//!
//! See `ARCHITECTURE.md` for the module graph and the invariants each stage relies on.

pub(crate) mod cells;
pub mod edit;
pub mod failure;
pub mod hints;
pub mod index;
pub mod io;
pub mod mesh;
pub mod param;
pub mod pattern;
pub mod pipeline;
pub mod region;
pub mod render;
pub mod scad;
pub mod shape;
pub mod texture;
pub mod verify;
pub mod vocab;
pub mod watch;
