//! Reading a unit's `shape`: the primitives, `points` rings (checked to be simple, holes
//! inside), and `svg` references.

use super::{Reader, Result, child, present};
use crate::hints::Texture;
use crate::hints::{HintsError, MAX_RING_VERTICES, MAX_VERTICES};
use crate::shape::{Shape, ring};
use crate::vocab::{ImageOutline, Kind, Pattern, Profile, Vocabulary};
use glam::DVec2;
use serde_json::Value;
use std::path::PathBuf;

impl Reader<'_> {
    pub(super) fn shape(&self, v: &Value, p: &str) -> Result<Shape> {
        let choices = [
            "circle", "rect", "polygon", "star", "points", "svg", "image",
        ];
        let map = self.object(v, p, "a shape object such as {\"circle\": {...}}", &choices)?;
        let (name, body, bp) = self.choice(map, p, &choices)?;
        let field = |key: &str| child(&bp, key);
        match name {
            "circle" => {
                let m = self.object(body, &bp, "a circle object", &["diameter"])?;
                let d = self.required(m, &bp, "diameter", "the circle's diameter")?;
                Ok(Shape::Circle {
                    diameter: self.positive(d, &field("diameter"))?,
                })
            }
            "rect" => self.rect(body, &bp),
            "polygon" => {
                let m = self.object(body, &bp, "a polygon object", &["sides", "diameter"])?;
                let s = self.required(m, &bp, "sides", "the number of sides, 3 or more")?;
                let d = self.required(m, &bp, "diameter", "the circumscribed diameter")?;
                Ok(Shape::Polygon {
                    sides: self.integer(s, &field("sides"), 3, MAX_VERTICES)? as u32,
                    diameter: self.positive(d, &field("diameter"))?,
                })
            }
            "star" => self.star(body, &bp),
            "points" => self.points(body, &bp),
            "image" => self.image(body, &bp),
            _ => {
                let m = self.object(body, &bp, "an svg object", &["file", "width"])?;
                let f = self.required(m, &bp, "file", "the SVG file, relative to this file")?;
                let w = self.required(m, &bp, "width", "the drawing's width, a length > 0")?;
                let file = self.string(f, &field("file"), "a file name")?;
                if file.is_empty() {
                    return Err(self.out_of_range(f, &field("file"), "a non-empty file name"));
                }
                Ok(Shape::Svg {
                    file: PathBuf::from(file),
                    width: self.positive(w, &field("width"))?,
                })
            }
        }
    }

    /// A `rect`: width, height and a corner radius of at most half the shorter side.
    fn rect(&self, body: &Value, bp: &str) -> Result<Shape> {
        let field = |key: &str| child(bp, key);
        let m = self.object(
            body,
            bp,
            "a rect object",
            &["width", "height", "corner_radius"],
        )?;
        let w = self.required(m, bp, "width", "the width, a length > 0")?;
        let h = self.required(m, bp, "height", "the height, a length > 0")?;
        let width = self.positive(w, &field("width"))?;
        let height = self.positive(h, &field("height"))?;
        let corner_radius = match present(m, "corner_radius") {
            Some(r) => {
                let x = self.non_negative(r, &field("corner_radius"))?;
                if x > width.min(height) / 2.0 {
                    return Err(self.out_of_range(
                        r,
                        &field("corner_radius"),
                        "a radius of at most half the shorter side",
                    ));
                }
                x
            }
            None => 0.0,
        };
        Ok(Shape::Rect {
            width,
            height,
            corner_radius,
        })
    }

    /// A `star`: its points and an inner diameter smaller than the outer.
    fn star(&self, body: &Value, bp: &str) -> Result<Shape> {
        let field = |key: &str| child(bp, key);
        let m = self.object(body, bp, "a star object", &["points", "outer", "inner"])?;
        let n = self.required(m, bp, "points", "the number of points, 3 or more")?;
        let o = self.required(m, bp, "outer", "the outer circumscribed diameter")?;
        let i = self.required(m, bp, "inner", "the inner circumscribed diameter")?;
        let points = self.integer(n, &field("points"), 3, MAX_VERTICES / 2)? as u32;
        let outer = self.positive(o, &field("outer"))?;
        let inner = self.positive(i, &field("inner"))?;
        if inner >= outer {
            return Err(self.out_of_range(
                i,
                &field("inner"),
                "an inner diameter smaller than the outer one",
            ));
        }
        Ok(Shape::Star {
            points,
            outer,
            inner,
        })
    }

    fn image(&self, body: &Value, bp: &str) -> Result<Shape> {
        let keys = ["file", "width", "height", "outline", "fade"];
        let m = self.object(body, bp, "an image object", &keys)?;
        let field = |key: &str| child(bp, key);
        let f = self.required(m, bp, "file", "the PNG file, relative to this file")?;
        let w = self.required(m, bp, "width", "the image's width, a length > 0")?;
        let file = self.string(f, &field("file"), "a file name")?;
        if file.is_empty() {
            return Err(self.out_of_range(f, &field("file"), "a non-empty file name"));
        }
        let height = match present(m, "height") {
            Some(h) => Some(self.positive(h, &field("height"))?),
            None => None,
        };
        let outline = match present(m, "outline") {
            Some(o) => self.name::<ImageOutline>(o, &field("outline"))?,
            None => ImageOutline::default(),
        };
        let fade = match present(m, "fade") {
            Some(f) => Some(self.positive(f, &field("fade"))?),
            None => None,
        };
        Ok(Shape::Image {
            file: PathBuf::from(file),
            width: self.positive(w, &field("width"))?,
            height,
            outline,
            fade,
        })
    }

    /// An image unit is raised or sunk by its gray levels: a hole or a profile is a conflict.
    pub(super) fn image_element(&self, t: &Texture, p: &str) -> Result<()> {
        let image = matches!(t.element.shape, Shape::Image { .. });
        if t.pattern == Pattern::Fill && !image {
            return Err(HintsError::Conflict {
                at: self.at(&child(p, "pattern")),
                reason: format!(
                    "pattern \"{}\" tiles a height map over the region: it needs an \"image\" shape",
                    Pattern::Fill
                ),
            });
        }
        if t.pattern != Pattern::Fill
            && matches!(t.element.shape, Shape::Image { fade: Some(_), .. })
        {
            return Err(HintsError::Conflict {
                at: self.at(&child(
                    &child(&child(&child(p, "element"), "shape"), "image"),
                    "fade",
                )),
                reason: format!(
                    "\"fade\" is the width over which a fill meets its region's border; it needs pattern \"{}\"",
                    Pattern::Fill
                ),
            });
        }
        if t.pattern == Pattern::Fill && t.count.is_some() {
            return Err(HintsError::Conflict {
                at: self.at(&child(p, "count")),
                reason: format!(
                    "pattern \"{}\" covers the whole region; remove \"count\"",
                    Pattern::Fill
                ),
            });
        }
        if t.pattern == Pattern::Fill && t.demonstration.len() > 2 {
            return Err(HintsError::Conflict {
                at: self.at(&child(p, "demonstration")),
                reason: format!(
                    "pattern \"{}\" takes one demonstrated tile (its place) or two (also its size and angle), not {}",
                    Pattern::Fill,
                    t.demonstration.len()
                ),
            });
        }
        if image {
            let element = |key: &str| HintsError::Conflict {
                at: self.at(&child(&child(p, "element"), key)),
                reason: format!(
                    "an image unit is raised (\"{}\") or sunk (\"{}\") by its gray levels; {key} \"{}\" does not apply to it",
                    Kind::Bump,
                    Kind::Emboss,
                    if key == "kind" {
                        t.element.kind.name()
                    } else {
                        t.element.profile.name()
                    }
                ),
            };
            if t.element.kind == Kind::Hole {
                return Err(element("kind"));
            }
            if t.element.profile != Profile::Flat {
                return Err(element("profile"));
            }
        }
        Ok(())
    }

    fn points(&self, body: &Value, bp: &str) -> Result<Shape> {
        let m = self.object(body, bp, "a points object", &["outer", "holes"])?;
        let max = MAX_RING_VERTICES;
        let ring_of = |v: &Value, p: &str| -> Result<Vec<DVec2>> {
            let items = self.array(v, p, "ring vertices [x, y]", 3, max)?;
            items
                .iter()
                .enumerate()
                .map(|(i, q)| self.point2(q, &child(p, i)))
                .collect()
        };
        let op = child(bp, "outer");
        let o = self.required(m, bp, "outer", "the outer ring, a list of [x, y]")?;
        let outer = ring_of(o, &op)?;
        let hp = child(bp, "holes");
        let holes = match present(m, "holes") {
            Some(h) => self
                .array(h, &hp, "a list of rings", 0, max)?
                .iter()
                .enumerate()
                .map(|(i, r)| ring_of(r, &child(&hp, i)))
                .collect::<Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        let total = outer.len() + holes.iter().map(Vec::len).sum::<usize>();
        if total > max {
            return Err(HintsError::Length {
                at: self.at(bp),
                found: total,
                expected: format!("at most {max} vertices in all rings"),
            });
        }
        let invalid = |p: &str, reason: String| HintsError::InvalidPolygon {
            at: self.at(p),
            reason,
        };
        if let Err(e) = ring::check_simple(&outer) {
            return Err(invalid(&op, e.to_string()));
        }
        for (i, h) in holes.iter().enumerate() {
            let p = child(&hp, i);
            if let Err(e) = ring::check_simple(h) {
                return Err(invalid(&p, e.to_string()));
            }
            if !ring::ring_inside(h, &outer) {
                return Err(invalid(&p, "a hole must lie inside the outer ring".into()));
            }
            for (j, g) in holes.iter().enumerate().take(i) {
                if ring::rings_touch(h, g) {
                    return Err(invalid(
                        &p,
                        format!("holes {j} and {i} overlap; holes must be disjoint"),
                    ));
                }
            }
        }
        Ok(Shape::Points { outer, holes })
    }
}
