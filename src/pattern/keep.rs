//! The last stage: mark the demonstrated units, test every footprint against the region, and
//! assemble the layout.

use super::domain::Domain;
use super::lattice::Candidate;
use super::{Layout, PatternError, PatternInput, PatternReport, Placement, footprint, shortest};
use crate::vocab::{Edge, Pattern};
use rayon::prelude::*;

/// Marks the demonstrated units, tests every footprint and assembles the layout.
pub(super) fn finish(
    input: &PatternInput,
    domain: &Domain,
    mut candidates: Vec<Candidate>,
    mut report: PatternReport,
    across_cuts: bool,
) -> Result<Layout, PatternError> {
    let marks = mark_demonstrated(input, domain, &mut candidates, &mut report);
    // A fill covers the region: its tiles at the border are clipped, whatever `edge` says.
    let whole = input.edge == Edge::Whole && input.pattern != Pattern::Fill;
    // A demonstrated unit may cross an edge that the chart cut open: it is laid on both sides
    // at its true size. A generated one may not, since a lattice laid in the chart does not go
    // on across a cut, and the units on its far side would overlap it, unless the pattern was
    // grown on the surface (`across_cuts`).
    let verdicts: Vec<(bool, bool)> = (candidates.par_iter().zip(&marks))
        .map(|(c, mark)| {
            let centre_in = domain.contains(c.centre);
            let rings = || footprint(input.shape, c.centre, c.rotation, c.scale);
            let keep = if whole {
                centre_in
                    && (domain.fits(&rings())
                        || (mark.is_some() || across_cuts)
                            && domain.fits_across_cuts(c.centre, &rings()))
            } else {
                centre_in || domain.overlaps(&rings())
            };
            (keep, centre_in)
        })
        .collect();
    let mut placements = Vec::new();
    for ((c, mark), (keep, centre_in)) in candidates.iter().zip(&marks).zip(&verdicts) {
        if !keep {
            if let Some(unit) = *mark {
                return Err(PatternError::DemonstratedOutside { unit, whole });
            }
            report.dropped_outside += (*centre_in && whole) as usize;
            continue;
        }
        placements.push(Placement {
            center: c.centre,
            rotation: c.rotation,
            scale: c.scale,
            demonstrated: *mark,
        });
    }
    report.units = placements.len();
    report.demonstrated = placements
        .iter()
        .filter(|p| p.demonstrated.is_some())
        .count();
    Ok(Layout { placements, report })
}

/// Per candidate, the demonstrated unit it is (the nearest within a quarter of the spacing);
/// a demonstrated unit that lies off the pattern is added as given, with a note.
fn mark_demonstrated(
    input: &PatternInput,
    domain: &Domain,
    candidates: &mut Vec<Candidate>,
    report: &mut PatternReport,
) -> Vec<Option<usize>> {
    let demo = input.demonstrated;
    let period = domain.period;
    let tolerance = if demo.len() >= 2 {
        0.25 * report
            .spacing
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .min(shortest(demo[1].uv - demo[0].uv, period).length())
    } else {
        0.0
    };
    let mut marks: Vec<Option<usize>> = vec![None; candidates.len()];
    if report.pattern == Pattern::Single {
        marks = (0..candidates.len()).map(Some).collect();
    } else {
        for (k, d) in demo.iter().enumerate() {
            let nearest = candidates
                .iter()
                .enumerate()
                .filter(|(i, _)| marks[*i].is_none())
                .map(|(i, c)| (i, shortest(c.centre - d.uv, period).length()))
                .min_by(|x, y| x.1.total_cmp(&y.1));
            match nearest {
                Some((i, dist)) if dist <= tolerance || k == 0 && dist <= 2.0 * tolerance => {
                    marks[i] = Some(k)
                }
                _ => {
                    candidates.push(Candidate {
                        centre: d.uv,
                        rotation: report.first_axis[1]
                            .atan2(report.first_axis[0])
                            .to_degrees()
                            + d.rotation,
                        scale: d.scale,
                        index: [i64::MIN, k as i64],
                    });
                    marks.push(Some(k));
                    report.notes.push(format!(
                        "demonstrated unit {k} lies off the pattern: placed as given"
                    ));
                }
            }
        }
    }
    marks
}
