//! A raised relief as two solids that touch face to face: the base, and the texture on it.
//!
//! [`separate`] takes a [`Relief`] made with a positive depth (bumps) and gives
//!
//! - the **base**: [`Relief::base`], the input surface cut along the units' boundaries with
//!   nothing raised, closed and oriented whenever the input is;
//! - the **texture**: every raised patch of the relief closed by its footprint. Its faces are
//!   the relief's moved faces and walls, and a copy of the base's footprint faces (the faces
//!   inside a unit) wound the other way: the cap each bump stands on.
//!
//! A multi-material slicer can then print the texture in another colour: the two solids are
//! parts of one object, and their union is the relief's textured solid.
//!
//! # Why the texture is closed
//!
//! Notation: `P` is the set of footprint faces of the base, `∂P` its boundary loops (the
//! relief's [`Relief::boundary_loops`]), `v′` the moved copy of a vertex `v`.
//!
//! - Flat profile: the relief duplicates every vertex of `∂P`; the walls are `(a, b, b′)` and
//!   `(a, b′, a′)` for each boundary edge `(a, b)`, with `a`, `b` the base's own vertices. In
//!   the textured mesh the walls' bottom edges `a → b` pair with the outside faces; here they
//!   pair with the reversed cap, which runs `b → a` along `∂P`. Inside `P` the moved faces pair
//!   with each other as the footprint's faces did, and so do the cap's.
//! - Other profiles: the vertices of `∂P` do not move, so the moved faces' boundary edges
//!   `a → b` pair with the reversed cap's `b → a` directly.
//!
//! Every other vertex of `P` is moved in the relief, so the cap takes a vertex of its own at
//! the vertex's base position; the vertices of `∂P` are shared by the cap and the raised
//! faces. A face of `P` whose three corners lie on `∂P` does not move under a profile that is
//! zero on the boundary; raised, it would coincide with its own reversed copy in the cap (three
//! faces on its inner edges). Both copies are left out: across each of its edges the raised
//! neighbour and the cap neighbour then pair with each other, which keeps the texture closed
//! and oriented. Each connected patch is a closed, oriented solid; the texture is all of them. The
//! cap lies exactly on the base's footprint faces, so the base's volume plus the texture's is
//! the relief's.
//!
//! # Preconditions
//!
//! `relief` was made by [`relief`](super::relief()): its fields describe the same imprint.
//!
//! # Complexity
//!
//! Linear in the size of the relief.
//!
//! # Errors
//!
//! [`SeparateError::NotRaised`] for a relief whose depth is not positive: an emboss removes
//! material from the base, so there is no texture solid to give.

use super::relief::Relief;
use crate::index::OptIndex;
use crate::mesh::{Mesh, Vec3};
use thiserror::Error;

/// A relief as two solids; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct Separated {
    /// The imprinted surface with nothing raised.
    pub base: Mesh,
    /// The raised patches, each closed by its footprint.
    pub texture: Mesh,
    /// Per face of `base`: the input face it is part of.
    pub base_origin: Vec<u32>,
    /// Per face of `base`: whether the texture stands on it.
    pub footprint: Vec<bool>,
}

/// Why a relief cannot be separated.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SeparateError {
    /// The relief was sunk (emboss) or not moved at all.
    #[error(
        "a relief of depth {depth} adds no material, so there is no texture solid to separate \
         from the base; only bumps (a positive depth) can be separated"
    )]
    NotRaised {
        /// The relief's signed depth.
        depth: f64,
    },
}

/// Where a vertex of the texture comes from.
#[derive(Clone, Copy)]
enum Source {
    /// A vertex of the relief's mesh.
    Raised(u32),
    /// A vertex of the base, for the cap.
    Cap(u32),
}

/// Splits `relief` into its base and its texture; see the [module documentation](self).
///
/// # Errors
///
/// See [`SeparateError`].
pub fn separate(relief: Relief) -> Result<Separated, SeparateError> {
    if relief.depth.is_nan() || relief.depth <= 0.0 {
        return Err(SeparateError::NotRaised {
            depth: relief.depth,
        });
    }
    let base = relief.base;
    let raised = &relief.mesh;
    let n = base.triangles.len();
    let mut on_boundary = vec![false; base.positions.len()];
    for lp in &relief.boundary_loops {
        for &v in lp {
            on_boundary[v as usize] = true;
            debug_assert_eq!(
                raised.positions[v as usize], base.positions[v as usize],
                "a boundary vertex keeps its place in the relief"
            );
        }
    }
    let mut raised_index = vec![OptIndex::NONE; raised.positions.len()];
    let mut cap_index = vec![OptIndex::NONE; base.positions.len()];
    let mut positions: Vec<Vec3> = Vec::new();
    let mut take = |s: Source| -> u32 {
        let (slot, p) = match s {
            Source::Raised(v) => (&mut raised_index[v as usize], raised.positions[v as usize]),
            Source::Cap(v) => (&mut cap_index[v as usize], base.positions[v as usize]),
        };
        match slot.get() {
            Some(index) => index,
            None => {
                let index = positions.len() as u32;
                *slot = OptIndex::some(index);
                positions.push(p);
                index
            }
        }
    };
    // A footprint face whose corners all lie on the boundary does not move under a profile
    // that is zero there: raised, it would coincide with its own cap. Both are left out; the
    // raised faces and the cap faces around it then meet along its edges instead.
    let kept: Vec<bool> = (0..n)
        .map(|f| {
            let t = base.triangles[f];
            relief.base_inside[f]
                && !(raised.triangles[f] == t && t.iter().all(|&v| on_boundary[v as usize]))
        })
        .collect();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for f in (0..n).filter(|&f| kept[f]) {
        triangles.push(raised.triangles[f].map(|v| take(Source::Raised(v))));
    }
    // The flat profile's walls follow the imprint's faces; the other profiles add none.
    for t in &raised.triangles[n..] {
        triangles.push(t.map(|v| take(Source::Raised(v))));
    }
    for (f, t) in base.triangles.iter().enumerate() {
        if !kept[f] {
            continue;
        }
        let corner = |v: u32| {
            if on_boundary[v as usize] {
                Source::Raised(v)
            } else {
                Source::Cap(v)
            }
        };
        triangles.push([take(corner(t[0])), take(corner(t[2])), take(corner(t[1]))]);
    }
    Ok(Separated {
        texture: Mesh::new(positions, triangles),
        base,
        base_origin: relief.base_origin,
        footprint: relief.base_inside,
    })
}
