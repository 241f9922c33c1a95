//! `fill`: the tiles of an image element laid edge to edge over the whole region.
//!
//! The tile is the shape's bounding box (for an image element, the pipeline gives the image's
//! rectangle as the shape). With one demonstrated unit the tile keeps its size times the
//! unit's scale and turns by the unit's rotation from the first axis; with two, the step from
//! the first to the second is the tile's first side (its direction the tiles' angle, its length
//! their width, the height following the image's aspect ratio). The tiles are the lattice
//! `uv₀ + i·a + j·b` with `b` the first side turned a quarter counter-clockwise and scaled to
//! the tile's height, made by [`super::lattice::generate`], so on a periodic chart the period is
//! snapped to a whole number of tiles as rings are. Every tile that overlaps the region is
//! kept ([`super::keep`] treats a fill as `edge: clip`); the geometry covers the region
//! whatever the tiles' count.
//!
//! # Errors
//! [`PatternError::EmptyShape`] for a shape without area, [`PatternError::CoincidentUnits`]
//! for two demonstrated units at one point, and the lattice's errors.

use super::PatternError;
use super::generator::{Context, Generation};
use super::lattice::{Spec, generate, progression};
use glam::DVec2;

/// The fill's tiles; see the module docs.
pub(super) fn tiles(cx: &Context) -> Result<Generation, PatternError> {
    let (lo, hi) = cx
        .input
        .shape
        .iter()
        .flat_map(|p| p.outer.iter())
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &q| {
            (lo.min(q), hi.max(q))
        });
    let size = hi - lo;
    if !(size.is_finite() && size.min_element() > 0.0) {
        return Err(PatternError::EmptyShape);
    }
    let first = cx.steps.units[0];
    let (a, scale) = if cx.steps.units.len() >= 2 {
        let a = cx.steps.step(1)?;
        (a, a.length() / size.x)
    } else {
        let turn = DVec2::from_angle((cx.axis_angle + first.rotation).to_radians());
        (turn * size.x * first.scale, first.scale)
    };
    let b = a.perp().normalize() * size.y * scale;
    let spec = Spec {
        origin: first.uv,
        a,
        b: Some(b),
        rotation: [0.0; 3],
        scale: [scale, 1.0, 1.0],
        count: [None, None],
    };
    let margin = 0.5 * (size * scale).length();
    let g = generate(
        &spec,
        cx.domain,
        margin,
        cx.input.options.max_units,
        |_, _| true,
    )?;
    let mut report = progression(&spec).with_steps(g.steps.0, g.steps.1);
    if let Some(s) = &g.snap {
        report.units_around = (s.period_in_steps[1] == 0).then_some(s.period_in_steps[0].abs());
    }
    report.snap = g.snap;
    Ok(Generation {
        candidates: g.candidates,
        report,
    })
}
