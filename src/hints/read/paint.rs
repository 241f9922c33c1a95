//! Reading a `paint` region: its `base` region and its `include` and `exclude` strokes.

use super::{Reader, Result, child, present};
use crate::hints::{HintsError, PaintRegion, PaintStroke, Region};
use crate::region::paint::PaintSide;
use crate::vocab::{RegionMethod, Vocabulary};
use serde_json::Value;

/// The most strokes a list may hold, and points a stroke: a bound on the work a file asks for.
pub const MAX_PAINT_POINTS: usize = 100_000;

impl Reader<'_> {
    pub(super) fn paint(&self, v: &Value, p: &str) -> Result<PaintRegion> {
        let keys = ["base", PaintSide::Include.name(), PaintSide::Exclude.name()];
        let m = self.object(v, p, "a paint object", &keys)?;
        let base = match present(m, "base") {
            Some(b) => {
                let bp = child(p, "base");
                let region = self.region(b, &bp)?;
                if matches!(region, Region::Paint(_)) {
                    return Err(HintsError::Conflict {
                        at: self.at(&bp),
                        reason: format!(
                            "a \"{}\" region cannot be the base of another; give its strokes to \
                             this one",
                            RegionMethod::Paint
                        ),
                    });
                }
                Some(Box::new(region))
            }
            None => None,
        };
        let strokes = |side: PaintSide| -> Result<Vec<PaintStroke>> {
            let Some(list) = present(m, side.name()) else {
                return Ok(Vec::new());
            };
            let lp = child(p, side.name());
            let items = self.array(list, &lp, "brush strokes", 0, MAX_PAINT_POINTS)?;
            (items.iter().enumerate())
                .map(|(k, s)| self.paint_stroke(s, &child(&lp, k)))
                .collect()
        };
        let include = strokes(PaintSide::Include)?;
        let exclude = strokes(PaintSide::Exclude)?;
        if base.is_none() && include.is_empty() {
            return Err(HintsError::MissingKey {
                at: self.at(p),
                key: "include",
                expected: "at least one include stroke, or a \"base\" region that the strokes \
                           modify"
                    .to_owned(),
            });
        }
        Ok(PaintRegion {
            base,
            include,
            exclude,
        })
    }

    fn paint_stroke(&self, v: &Value, p: &str) -> Result<PaintStroke> {
        let what = "a brush stroke {\"points\": [[x, y, z], ...], \"radius\": r}";
        let m = self.object(v, p, what, &["points", "radius"])?;
        let points = self.required(m, p, "points", "the brush's path, [[x, y, z], ...]")?;
        let radius = self.required(m, p, "radius", "the brush's radius, a length > 0")?;
        let pp = child(p, "points");
        let items = self.array(points, &pp, "points [x, y, z]", 1, MAX_PAINT_POINTS)?;
        Ok(PaintStroke {
            points: (items.iter().enumerate())
                .map(|(k, x)| self.point3(x, &child(&pp, k)))
                .collect::<Result<_>>()?,
            radius: self.positive(radius, &child(p, "radius"))?,
        })
    }
}
