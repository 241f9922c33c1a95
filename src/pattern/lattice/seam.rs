//! A lattice that does not wrap its periodic chart (its snap exceeded the limit) broken at the
//! seam: the units that would overlap their neighbours across it are left out.

use super::Candidate;
use crate::pattern::footprint;
use crate::shape::PolygonWithHoles;
use glam::DVec2;

/// `candidates` (one period's strip of a lattice that does not wrap the period `t`, footprints
/// of radius up to `margin`) without those whose footprint touches an earlier one's copy a
/// period away: the lattice breaks at the seam instead of overlapping itself there. The
/// first unit, listed first, is always kept.
pub(super) fn apart_across_the_seam(
    shape: &[PolygonWithHoles],
    candidates: Vec<Candidate>,
    t: DVec2,
    margin: f64,
) -> Vec<Candidate> {
    let mut kept: Vec<(Candidate, Vec<Vec<DVec2>>)> = Vec::with_capacity(candidates.len());
    for c in candidates {
        let rings = footprint(shape, c.centre, c.rotation, c.scale);
        let clashes = kept.iter().any(|(k, theirs)| {
            [-1.0, 1.0].iter().any(|&shift| {
                let offset = shift * t;
                (k.centre + offset).distance(c.centre) < 2.0 * margin
                    && theirs.iter().any(|p| {
                        let moved: Vec<DVec2> = p.iter().map(|&q| q + offset).collect();
                        (rings.iter()).any(|r| crate::shape::ring::rings_touch(&moved, r))
                    })
            })
        });
        if !clashes {
            kept.push((c, rings));
        }
    }
    kept.into_iter().map(|(c, _)| c).collect()
}
