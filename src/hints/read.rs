//! The typed reader: walks a [`Value`] with the JSON pointer of where it is, and turns every
//! departure from the format into a [`HintsError`] located by [`Locations`].

use super::locate::{Locations, escape_token};
use super::*;
use crate::vocab::RegionMethod;
use serde_json::Map;

mod paint;
mod shape;

type Result<T> = std::result::Result<T, HintsError>;

pub(super) fn parse(text: &str, path: &Path) -> Result<Hints> {
    let value: Value = serde_json::from_str(text).map_err(|e| HintsError::Syntax {
        at: Location {
            path: path.to_owned(),
            pointer: String::new(),
            line: e.line(),
            column: e.column(),
        },
        message: e.to_string(),
    })?;
    let locations = Locations::scan(text);
    let r = Reader { path, locations };
    if let Some((pointer, at)) = r.locations.duplicate() {
        let key = pointer.rsplit('/').next().unwrap_or_default();
        let key = key.replace("~1", "/").replace("~0", "~");
        return Err(HintsError::DuplicateKey {
            at: Location {
                path: path.to_owned(),
                pointer,
                line: at.line,
                column: at.column,
            },
            key,
        });
    }
    r.hints(&value, hash(text))
}

struct Reader<'a> {
    path: &'a Path,
    locations: Locations,
}

/// A JSON pointer being built while walking.
fn child(pointer: &str, token: impl std::fmt::Display) -> String {
    format!("{pointer}/{}", escape_token(&token.to_string()))
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn is_extension(key: &str) -> bool {
    key == "$schema" || key.starts_with("x-")
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads a value that is absent or null as `None`.
fn present<'v>(map: &'v Map<String, Value>, key: &str) -> Option<&'v Value> {
    map.get(key).filter(|v| !v.is_null())
}

impl Reader<'_> {
    fn at(&self, pointer: &str) -> Location {
        let p = self.locations.value(pointer);
        Location {
            path: self.path.to_owned(),
            pointer: pointer.to_owned(),
            line: p.line,
            column: p.column,
        }
    }

    fn at_key(&self, pointer: &str) -> Location {
        let p = self.locations.key(pointer);
        Location {
            path: self.path.to_owned(),
            pointer: pointer.to_owned(),
            line: p.line,
            column: p.column,
        }
    }

    fn wrong_type(&self, v: &Value, pointer: &str, expected: &str) -> HintsError {
        HintsError::WrongType {
            at: self.at(pointer),
            expected: expected.to_owned(),
            found: type_name(v),
        }
    }

    fn out_of_range(&self, v: &Value, pointer: &str, expected: &str) -> HintsError {
        HintsError::OutOfRange {
            at: self.at(pointer),
            value: v.to_string(),
            expected: expected.to_owned(),
        }
    }

    /// An object whose keys are all in `allowed` (or are extensions).
    fn object<'v>(
        &self,
        v: &'v Value,
        pointer: &str,
        what: &str,
        allowed: &[&str],
    ) -> Result<&'v Map<String, Value>> {
        let Value::Object(map) = v else {
            return Err(self.wrong_type(v, pointer, what));
        };
        if let Some(key) = map
            .keys()
            .find(|k| !is_extension(k) && !allowed.contains(&k.as_str()))
        {
            return Err(HintsError::UnknownKey {
                at: self.at_key(&child(pointer, key)),
                key: key.clone(),
                expected: quoted(allowed),
            });
        }
        Ok(map)
    }

    fn required<'v>(
        &self,
        map: &'v Map<String, Value>,
        pointer: &str,
        key: &'static str,
        expected: &str,
    ) -> Result<&'v Value> {
        present(map, key).ok_or_else(|| HintsError::MissingKey {
            at: self.at(pointer),
            key,
            expected: expected.to_owned(),
        })
    }

    /// A finite number of magnitude at most [`MAX_MAGNITUDE`].
    fn number(&self, v: &Value, pointer: &str) -> Result<f64> {
        let Some(x) = v.as_f64() else {
            return Err(self.wrong_type(v, pointer, "a number"));
        };
        if !x.is_finite() || x.abs() > MAX_MAGNITUDE {
            return Err(self.out_of_range(v, pointer, "a number of magnitude at most 1e9"));
        }
        Ok(x)
    }

    /// A length > 0.
    fn positive(&self, v: &Value, pointer: &str) -> Result<f64> {
        let x = self.number(v, pointer)?;
        if x <= 0.0 {
            return Err(self.out_of_range(v, pointer, "a length greater than 0"));
        }
        Ok(x)
    }

    /// A length ≥ 0.
    fn non_negative(&self, v: &Value, pointer: &str) -> Result<f64> {
        let x = self.number(v, pointer)?;
        if x < 0.0 {
            return Err(self.out_of_range(v, pointer, "a length of 0 or more"));
        }
        Ok(x)
    }

    /// An integer in `[min, max]`.
    fn integer(&self, v: &Value, pointer: &str, min: u64, max: u64) -> Result<u64> {
        let expected = format!("an integer from {min} to {max}");
        match v.as_u64() {
            Some(n) if (min..=max).contains(&n) => Ok(n),
            Some(_) => Err(self.out_of_range(v, pointer, &expected)),
            None if v.is_number() => Err(self.out_of_range(v, pointer, &expected)),
            None => Err(self.wrong_type(v, pointer, &expected)),
        }
    }

    fn string<'v>(&self, v: &'v Value, pointer: &str, what: &str) -> Result<&'v str> {
        v.as_str().ok_or_else(|| self.wrong_type(v, pointer, what))
    }

    /// The value of a [`Vocabulary`] that `v` spells, by its spelling table.
    fn name<T: Vocabulary>(&self, v: &Value, pointer: &str) -> Result<T> {
        self.spelled(v, pointer, T::ALL)
    }

    /// The value of `choices` (value, spelling) that `v` spells.
    fn spelled<T: Copy>(&self, v: &Value, pointer: &str, choices: &[(T, &str)]) -> Result<T> {
        let names: Vec<&str> = choices.iter().map(|(_, n)| *n).collect();
        let s = self.string(v, pointer, &format!("one of {}", quoted(&names)))?;
        choices
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(t, _)| *t)
            .ok_or_else(|| HintsError::UnknownName {
                at: self.at(pointer),
                found: s.to_owned(),
                expected: quoted(&names),
            })
    }

    fn array<'v>(
        &self,
        v: &'v Value,
        pointer: &str,
        what: &str,
        min: usize,
        max: usize,
    ) -> Result<&'v [Value]> {
        let Value::Array(items) = v else {
            return Err(self.wrong_type(v, pointer, what));
        };
        if items.len() < min || items.len() > max {
            let expected = if min == max {
                format!("exactly {min}")
            } else if max == usize::MAX {
                format!("at least {min}")
            } else {
                format!("{min} to {max}")
            };
            return Err(HintsError::Length {
                at: self.at(pointer),
                found: items.len(),
                expected: format!("{expected} ({what})"),
            });
        }
        Ok(items)
    }

    fn point3(&self, v: &Value, pointer: &str) -> Result<DVec3> {
        let items = self.array(v, pointer, "a point [x, y, z]", 3, 3)?;
        let c = |i: usize| self.number(&items[i], &child(pointer, i));
        Ok(DVec3::new(c(0)?, c(1)?, c(2)?))
    }

    fn point2(&self, v: &Value, pointer: &str) -> Result<DVec2> {
        let items = self.array(v, pointer, "a point [x, y]", 2, 2)?;
        let c = |i: usize| self.number(&items[i], &child(pointer, i));
        Ok(DVec2::new(c(0)?, c(1)?))
    }

    /// An object with exactly one non-extension key among `choices`; returns the key, its
    /// value and its pointer.
    fn choice<'v>(
        &self,
        map: &'v Map<String, Value>,
        pointer: &str,
        choices: &[&str],
    ) -> Result<(&'v str, &'v Value, String)> {
        let keys: Vec<&String> = map.keys().filter(|k| !is_extension(k)).collect();
        let [key] = keys.as_slice() else {
            return Err(HintsError::NotOneOf {
                at: self.at(pointer),
                expected: quoted(choices),
                found: if keys.is_empty() {
                    "an object with no key".to_owned()
                } else {
                    format!("{} keys", keys.len())
                },
            });
        };
        let v = &map[key.as_str()];
        Ok((key.as_str(), v, child(pointer, key)))
    }

    fn hints(&self, v: &Value, hash: String) -> Result<Hints> {
        let keys = ["version", "units", "model_units", "textures"];
        let map = self.object(v, "", "a hints object", &keys)?;
        let version = self.required(map, "", "version", "the hints version, 1")?;
        if version.as_u64() != Some(VERSION) {
            if !version.is_number() {
                return Err(self.wrong_type(version, "/version", "the number 1"));
            }
            return Err(HintsError::Version {
                at: self.at("/version"),
                found: version.to_string(),
            });
        }
        let units = match present(map, "units") {
            Some(u) => self.name(u, "/units")?,
            None => LengthUnit::default(),
        };
        let (model_units, model_units_at) = match present(map, "model_units") {
            Some(u) => (
                Some(self.name(u, "/model_units")?),
                Some(self.at_key("/model_units")),
            ),
            None => (None, None),
        };
        let list = self.required(map, "", "textures", "a list of at least one texture")?;
        let items = self.array(list, "/textures", "textures", 1, usize::MAX)?;
        let textures = items
            .iter()
            .enumerate()
            .map(|(i, t)| self.texture(t, &child("/textures", i)))
            .collect::<Result<Vec<_>>>()?;
        let extensions = map
            .iter()
            .filter(|(k, _)| is_extension(k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(Hints {
            path: self.path.to_owned(),
            units,
            model_units,
            model_units_at,
            textures,
            extensions,
            hash,
        })
    }

    fn texture(&self, v: &Value, p: &str) -> Result<Texture> {
        let keys = [
            "object",
            "part",
            "element",
            "demonstration",
            "space",
            "stroke",
            "pattern",
            "count",
            "region",
            "edge",
            "strict",
        ];
        let map = self.object(v, p, "a texture object", &keys)?;
        let object = match present(map, "object") {
            None => None,
            Some(o) => Some(self.object_ref(o, &child(p, "object"))?),
        };
        let part = match present(map, "part") {
            None => None,
            Some(o) => Some(self.part_ref(o, &child(p, "part"))?),
        };
        let element_v = self.required(map, p, "element", "the unit's shape and kind")?;
        let element = self.element(element_v, &child(p, "element"))?;
        let demo_v = self.required(map, p, "demonstration", "the units the user placed")?;
        let demo_p = child(p, "demonstration");
        let demonstration = self
            .array(demo_v, &demo_p, "demonstrated units", 1, usize::MAX)?
            .iter()
            .enumerate()
            .map(|(i, u)| self.unit(u, &child(&demo_p, i)))
            .collect::<Result<Vec<_>>>()?;
        let space = match present(map, "space") {
            Some(s) => self.name(s, &child(p, "space"))?,
            None => Space::default(),
        };
        let stroke = match present(map, "stroke") {
            Some(s) => Some(self.polyline(s, &child(p, "stroke"))?),
            None => None,
        };
        let pattern = match present(map, "pattern") {
            Some(s) => self.name(s, &child(p, "pattern"))?,
            None => Pattern::default(),
        };
        let count = match present(map, "count") {
            Some(c) => Some(self.count(c, &child(p, "count"))?),
            None => None,
        };
        let region = match present(map, "region") {
            Some(r) => self.region(r, &child(p, "region"))?,
            None => Region::Auto { radius: None },
        };
        let edge = match present(map, "edge") {
            Some(s) => self.name(s, &child(p, "edge"))?,
            None => Edge::default(),
        };
        let strict = match present(map, "strict") {
            Some(Value::Bool(b)) => *b,
            Some(other) => {
                return Err(self.wrong_type(other, &child(p, "strict"), "true or false"));
            }
            None => false,
        };
        let texture = Texture {
            object,
            part,
            element,
            demonstration,
            space,
            stroke,
            pattern,
            count,
            region,
            edge,
            strict,
        };
        self.consistent(&texture, p)?;
        Ok(texture)
    }

    /// A texture's `part`: a name (a non-empty string) or an index from 0.
    fn part_ref(&self, o: &Value, p: &str) -> Result<PartRef> {
        let what = "a part's name (a non-empty string) or index from 0 (a number)";
        Ok(match self.name_or_integer(o, p, what)? {
            Ok(name) => PartRef::Name(name),
            Err(k) => PartRef::Index(usize::try_from(k).unwrap_or(usize::MAX)),
        })
    }

    /// A texture's `object`: a name (a non-empty string) or a 3MF id.
    fn object_ref(&self, o: &Value, p: &str) -> Result<ObjectRef> {
        let what = "an object's name (a non-empty string) or id (a number)";
        Ok(match self.name_or_integer(o, p, what)? {
            Ok(name) => ObjectRef::Name(name),
            Err(id) => ObjectRef::Id(u32::try_from(id).unwrap_or(u32::MAX)),
        })
    }

    /// A non-empty string (`Ok`) or an integer from 0 to `u32::MAX` (`Err`), described as
    /// `what` in errors.
    fn name_or_integer(
        &self,
        o: &Value,
        p: &str,
        what: &str,
    ) -> Result<std::result::Result<String, u64>> {
        match o {
            Value::String(s) if !s.is_empty() => Ok(Ok(s.clone())),
            o if o.is_number() => Ok(Err(self.integer(o, p, 0, u64::from(u32::MAX))?)),
            o => Err(match o {
                Value::String(_) => self.out_of_range(o, p, what),
                _ => self.wrong_type(o, p, what),
            }),
        }
    }

    /// A polyline of at least two 3D points (a texture's `stroke`).
    fn polyline(&self, s: &Value, p: &str) -> Result<Vec<DVec3>> {
        self.array(s, p, "polyline points", 2, MAX_VERTICES as usize)?
            .iter()
            .enumerate()
            .map(|(i, q)| self.point3(q, &child(p, i)))
            .collect()
    }

    /// Options that are valid alone but not together.
    fn consistent(&self, t: &Texture, p: &str) -> Result<()> {
        let conflict = |key: &str, reason: &str| HintsError::Conflict {
            at: self.at(&child(p, key)),
            reason: reason.to_owned(),
        };
        self.image_element(t, p)?;
        let n = t.demonstration.len();
        match t.pattern {
            Pattern::Stroke if t.stroke.is_none() => {
                return Err(conflict(
                    "pattern",
                    &format!(
                        "pattern \"{}\" needs a \"stroke\": give the polyline the units follow",
                        Pattern::Stroke
                    ),
                ));
            }
            Pattern::Line | Pattern::Stroke if n < 2 => {
                return Err(conflict(
                    "pattern",
                    "this pattern needs at least two demonstrated units: their distance is the spacing",
                ));
            }
            Pattern::Grid if n < 3 => {
                return Err(conflict(
                    "pattern",
                    &format!(
                        "pattern \"{}\" needs at least three demonstrated units: they span the lattice",
                        Pattern::Grid
                    ),
                ));
            }
            _ => {}
        }
        match (t.count, t.pattern) {
            (Some(_), Pattern::Single) => Err(conflict(
                "count",
                &format!(
                    "pattern \"{}\" places only the demonstrated units; remove \"count\"",
                    Pattern::Single
                ),
            )),
            (Some(Count::Grid(..)), Pattern::Line | Pattern::Stroke | Pattern::Scatter) => {
                Err(conflict(
                    "count",
                    "a count of two numbers [n, m] is for a grid; this pattern takes [n]",
                ))
            }
            _ => Ok(()),
        }
    }

    fn element(&self, v: &Value, p: &str) -> Result<Element> {
        let keys = ["shape", "kind", "depth", "profile", "rotation"];
        let map = self.object(v, p, "an element object", &keys)?;
        let shape_v = self.required(map, p, "shape", "the unit's outline")?;
        let shape = self.shape(shape_v, &child(p, "shape"))?;
        let kind = match present(map, "kind") {
            Some(k) => self.name(k, &child(p, "kind"))?,
            None => Kind::default(),
        };
        let depth = match (present(map, "depth"), kind) {
            (Some(d), _) => self.positive(d, &child(p, "depth"))?,
            (None, Kind::Hole) => 0.0,
            (None, _) => {
                return Err(HintsError::MissingKey {
                    at: self.at(p),
                    key: "depth",
                    expected: "how far a bump is raised or an emboss sunk, a length > 0".to_owned(),
                });
            }
        };
        let profile = match present(map, "profile") {
            Some(k) => self.name(k, &child(p, "profile"))?,
            None => Profile::default(),
        };
        let rotation = match present(map, "rotation") {
            Some(r) => self.number(r, &child(p, "rotation"))?,
            None => 0.0,
        };
        Ok(Element {
            shape,
            kind,
            depth,
            profile,
            rotation,
        })
    }

    fn unit(&self, v: &Value, p: &str) -> Result<DemonstratedUnit> {
        let map = self.object(
            v,
            p,
            "a demonstrated unit {\"at\": [x, y, z]}",
            &["at", "rotation", "scale"],
        )?;
        let at = self.required(map, p, "at", "the unit's position [x, y, z]")?;
        let rotation = match present(map, "rotation") {
            Some(r) => self.number(r, &child(p, "rotation"))?,
            None => 0.0,
        };
        let scale = match present(map, "scale") {
            Some(s) => {
                let x = self.number(s, &child(p, "scale"))?;
                if x <= 0.0 {
                    return Err(self.out_of_range(s, &child(p, "scale"), "a scale greater than 0"));
                }
                x
            }
            None => 1.0,
        };
        Ok(DemonstratedUnit {
            at: self.point3(at, &child(p, "at"))?,
            rotation,
            scale,
        })
    }

    fn count(&self, v: &Value, p: &str) -> Result<Count> {
        let items = self.array(v, p, "[n] or [n, m]", 1, 2)?;
        let max = u64::from(u32::MAX);
        let n = self.integer(&items[0], &child(p, 0), 1, max)? as u32;
        match items.get(1) {
            Some(m) => Ok(Count::Grid(
                n,
                self.integer(m, &child(p, 1), 1, max)? as u32,
            )),
            None => Ok(Count::Along(n)),
        }
    }

    pub(super) fn region(&self, v: &Value, p: &str) -> Result<Region> {
        use RegionMethod as M;
        if v.is_string() {
            let named = [M::Auto, M::All].map(|m| (m, m.name()));
            return Ok(match self.spelled(v, p, &named)? {
                M::All => Region::All,
                _ => Region::Auto { radius: None },
            });
        }
        let choices = [M::Auto, M::Faces, M::Within, M::Smooth, M::Paint].map(M::name);
        let what = format!(
            "\"{}\", \"{}\", or an object such as {{\"{}\": {{...}}}}",
            M::Auto,
            M::All,
            M::Smooth
        );
        let map = self.object(v, p, &what, &choices)?;
        let (name, body, bp) = self.choice(map, p, &choices)?;
        match M::from_name(name) {
            Some(M::Auto) => {
                let m = self.object(body, &bp, "an auto-region object", &["radius"])?;
                let radius = match present(m, "radius") {
                    Some(r) => Some(self.positive(r, &child(&bp, "radius"))?),
                    None => None,
                };
                Ok(Region::Auto { radius })
            }
            Some(M::Faces) => {
                let items = self.array(body, &bp, "triangle indices", 1, usize::MAX)?;
                let max = u64::from(u32::MAX);
                items
                    .iter()
                    .enumerate()
                    .map(|(i, f)| Ok(self.integer(f, &child(&bp, i), 0, max)? as u32))
                    .collect::<Result<Vec<_>>>()
                    .map(Region::Faces)
            }
            Some(M::Within) => {
                let m = self.object(body, &bp, "a within object", &["center", "radius"])?;
                let c = self.required(m, &bp, "center", "a point [x, y, z]")?;
                let r = self.required(m, &bp, "radius", "a distance along the surface")?;
                Ok(Region::Within {
                    center: self.point3(c, &child(&bp, "center"))?,
                    radius: self.non_negative(r, &child(&bp, "radius"))?,
                })
            }
            Some(M::Paint) => self.paint(body, &bp).map(Region::Paint),
            _ => {
                let m = self.object(body, &bp, "a smooth object", &["max_angle"])?;
                let max_angle = match present(m, "max_angle") {
                    Some(a) => {
                        let ap = child(&bp, "max_angle");
                        let x = self.number(a, &ap)?;
                        if !(0.0..=180.0).contains(&x) {
                            return Err(self.out_of_range(
                                a,
                                &ap,
                                "an angle from 0 to 180 degrees",
                            ));
                        }
                        x
                    }
                    None => 30.0,
                };
                Ok(Region::Smooth { max_angle })
            }
        }
    }
}
