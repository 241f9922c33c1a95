//! Wavefront OBJ: vertices, faces and the objects they belong to.
//!
//! [`read`] keeps what tabby needs to texture a model and nothing else:
//!
//! - `v x y z` gives a vertex. A fourth value (the rational weight `w`) or three more (the
//!   `r g b` colour some exporters append) are accepted and ignored: 3 to 7 values in all.
//! - `f` gives a face of three or more corners, each written `v`, `v/vt`, `v//vn` or `v/vt/vn`.
//!   Only the vertex index is used; the texture and normal indices must be integers but are not
//!   looked up, and nothing about `vt` or `vn` is recorded. Indices count from 1; a negative
//!   index counts back from the last vertex defined so far (`-1` is the latest). An index must
//!   refer to a vertex defined on an earlier line, as the format requires.
//! - A face of `n > 3` corners is fanned from its first corner into the `n − 2` triangles
//!   `(c₀, c₁, c₂), (c₀, c₂, c₃), …`, in that order. That is right for convex faces (and for any
//!   face that is star-shaped from its first corner); a concave face that is not gives folded
//!   triangles, as most readers do. Exporters of triangle meshes, the input tabby expects,
//!   write triangles or convex quads.
//! - `o name` starts a named object. When the file has no `o` line at all, `g name` starts one
//!   instead (many exporters write only groups). When the file has `o` lines, `g` lines are
//!   ignored: groups inside an object stay part of that object, so a hints file's `object`
//!   always names an `o` when there is one. Faces before the first `o` (or `g`) form an
//!   unnamed object; objects without faces are dropped.
//! - `vt`, `vn`, `vp`, `s`, `mtllib`, `usemtl`, `l`, `p` and comments (`#` to the end of the line)
//!   are ignored; other statements are ignored with one warning per keyword (for the first 16
//!   such keywords).
//! - A line ending in `\` continues on the next line.
//!
//! Each object holds only the vertices its faces use, renumbered from 0 in the order of the
//! file's `v` lines, and its triangles in file order. No vertex is welded. Coordinates are taken
//! to be millimetres ([`Unit::Millimeter`]); OBJ carries no unit.
//!
//! Time and memory are linear in the input (plus a sort of each object's vertex indices).
//!
//! # References
//! Wavefront Technologies, *Advanced Visualizer* manual, Appendix B1: "Object Files (.obj)".
//!
//! # Errors
//! [`ObjError`]: one variant per kind of malformed input, each with its line (the line a
//! continued statement starts on) and, where it helps, its column (in characters, counted in
//! the statement with continuations joined by a space).

use super::{Model, Object, Unit};
use crate::mesh::{Mesh, Vec3};
use std::borrow::Cow;

/// The longest piece of offending text an error message quotes.
const QUOTE_LEN: usize = 40;

/// How many distinct unknown keywords get a warning; the rest are ignored silently.
const MAX_UNKNOWN: usize = 16;

/// Statements that are read and ignored without a warning.
const IGNORED: [&str; 8] = ["vt", "vn", "vp", "s", "mtllib", "usemtl", "l", "p"];

/// What is wrong with an OBJ file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjError {
    /// The file is not valid UTF-8.
    #[error("line {line} (byte {offset}): the OBJ file is not valid UTF-8")]
    InvalidUtf8 {
        /// 1-based line of the first invalid byte.
        line: usize,
        /// Offset of the first invalid byte.
        offset: usize,
    },
    /// A vertex value does not parse as a number.
    #[error("line {line}, column {column}: `{text}` is not a number")]
    BadNumber {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The text (cut to 40 characters).
        text: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("line {line}, column {column}: vertex coordinate is not finite")]
    NonFinite {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A `v` line has fewer than three coordinates.
    #[error("line {line}: a vertex needs x, y and z, but this one has {found} values")]
    MissingCoordinates {
        /// 1-based line.
        line: usize,
        /// How many values the line has.
        found: usize,
    },
    /// A `v` line has more than seven values (x y z, then w or r g b, or w r g b).
    #[error("line {line}, column {column}: a vertex has at most 7 values (x y z w r g b)")]
    TooManyValues {
        /// 1-based line.
        line: usize,
        /// 1-based column of the eighth value.
        column: usize,
    },
    /// A face corner is not of the form `v`, `v/vt`, `v//vn` or `v/vt/vn` with integers.
    #[error(
        "line {line}, column {column}: `{text}` is not a face corner (v, v/vt, v//vn, v/vt/vn)"
    )]
    BadIndex {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The text (cut to 40 characters).
        text: String,
    },
    /// A face refers to vertex 0; OBJ counts from 1.
    #[error("line {line}, column {column}: vertex index 0 is invalid (OBJ counts from 1)")]
    IndexZero {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A face refers to a vertex that has not been defined.
    #[error(
        "line {line}, column {column}: vertex index {index} is out of range: {defined} vertices \
         are defined before this line"
    )]
    IndexOutOfRange {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The index as written.
        index: i64,
        /// How many vertices precede the face.
        defined: usize,
    },
    /// A face has fewer than three corners.
    #[error("line {line}: a face needs at least 3 corners, but this one has {corners}")]
    FaceTooSmall {
        /// 1-based line.
        line: usize,
        /// How many corners it has.
        corners: usize,
    },
    /// The file has no faces at all.
    #[error("the OBJ file has no faces")]
    NoFaces,
}

/// Reads an OBJ file's bytes: one [`Object`] per `o` (or, without `o` lines, per `g`), each with
/// the vertices its faces use and its faces fanned into triangles, in file order. See the
/// module docs for the rules.
///
/// # Errors
/// [`ObjError`] when the bytes are not a valid OBJ file, or hold no face.
pub fn read(bytes: &[u8]) -> Result<Model, ObjError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let offset = e.valid_up_to();
        ObjError::InvalidUtf8 {
            line: 1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count(),
            offset,
        }
    })?;
    let mut reader = Reader::default();
    let mut lines = text.split('\n').enumerate();
    while let Some((i, raw)) = lines.next() {
        let mut line = Cow::Borrowed(strip_cr(raw));
        while line.ends_with('\\') {
            let mut joined = line.into_owned();
            joined.pop();
            let next = lines.next();
            if let Some((_, raw)) = next {
                joined.push(' ');
                joined.push_str(strip_cr(raw));
            }
            line = Cow::Owned(joined);
            if next.is_none() {
                break;
            }
        }
        reader.statement(i + 1, &line)?;
    }
    reader.finish()
}

/// `raw` without a trailing carriage return.
fn strip_cr(raw: &str) -> &str {
    raw.strip_suffix('\r').unwrap_or(raw)
}

/// Where a new object starts: its first triangle and its name.
struct Start {
    first: usize,
    name: Option<String>,
}

/// What has been read so far.
#[derive(Default)]
struct Reader {
    positions: Vec<Vec3>,
    /// All triangles in file order, indexing `positions`.
    triangles: Vec<[u32; 3]>,
    /// Where `o` lines start objects.
    objects: Vec<Start>,
    /// Where `g` lines start groups.
    groups: Vec<Start>,
    /// The vertex indices of the face being read (kept to reuse its allocation).
    corners: Vec<u32>,
    /// The unknown keywords seen, with the line each first appears on.
    unknown: Vec<(String, usize)>,
}

impl Reader {
    /// Reads one statement (a line, with continuations joined).
    fn statement(&mut self, line: usize, text: &str) -> Result<(), ObjError> {
        let text = text.find('#').map_or(text, |cut| &text[..cut]);
        let mut words = text.split_whitespace();
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        let column = |word: &str| column_of(text, word);
        let rest = || {
            let name = text[offset_of(text, keyword) + keyword.len()..].trim();
            (!name.is_empty()).then(|| name.to_owned())
        };
        match keyword {
            "v" => {
                let mut xyz = [0.0f64; 3];
                let mut found = 0;
                for word in words {
                    if found == 7 {
                        return Err(ObjError::TooManyValues {
                            line,
                            column: column(word),
                        });
                    }
                    let value: f64 = word.parse().map_err(|_| ObjError::BadNumber {
                        line,
                        column: column(word),
                        text: quote(word),
                    })?;
                    if found < 3 {
                        if !value.is_finite() {
                            return Err(ObjError::NonFinite {
                                line,
                                column: column(word),
                            });
                        }
                        xyz[found] = value;
                    }
                    found += 1;
                }
                if found < 3 {
                    return Err(ObjError::MissingCoordinates { line, found });
                }
                self.positions.push(Vec3::from_array(xyz));
            }
            "f" => {
                self.corners.clear();
                for word in words {
                    let v = self.corner(text, word, line)?;
                    self.corners.push(v);
                }
                if self.corners.len() < 3 {
                    return Err(ObjError::FaceTooSmall {
                        line,
                        corners: self.corners.len(),
                    });
                }
                let first = self.corners[0];
                for pair in self.corners[1..].windows(2) {
                    self.triangles.push([first, pair[0], pair[1]]);
                }
            }
            "o" => self.objects.push(Start {
                first: self.triangles.len(),
                name: rest(),
            }),
            "g" => self.groups.push(Start {
                first: self.triangles.len(),
                name: rest(),
            }),
            _ if IGNORED.contains(&keyword) => {}
            _ => {
                if self.unknown.len() < MAX_UNKNOWN
                    && !self.unknown.iter().any(|(k, _)| k == keyword)
                {
                    self.unknown.push((quote(keyword), line));
                }
            }
        }
        Ok(())
    }

    /// The 0-based vertex index of a face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`.
    /// `word` lies in the statement `text`, which gives its column for errors.
    fn corner(&self, text: &str, word: &str, line: usize) -> Result<u32, ObjError> {
        let bad = || ObjError::BadIndex {
            line,
            column: column_of(text, word),
            text: quote(word),
        };
        let mut parts = word.split('/');
        let v: i64 = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
        let mut others = 0;
        for part in parts {
            others += 1;
            if others > 2 || (!part.is_empty() && part.parse::<i64>().is_err()) {
                return Err(bad());
            }
        }
        let defined = self.positions.len();
        let column = || column_of(text, word);
        let resolved = match v {
            0 => {
                return Err(ObjError::IndexZero {
                    line,
                    column: column(),
                });
            }
            v if v > 0 => usize::try_from(v - 1).ok(),
            v => usize::try_from(v.unsigned_abs())
                .ok()
                .and_then(|back| defined.checked_sub(back)),
        };
        resolved
            .filter(|&i| i < defined)
            .and_then(|i| u32::try_from(i).ok())
            .ok_or_else(|| ObjError::IndexOutOfRange {
                line,
                column: column(),
                index: v,
                defined,
            })
    }

    /// Splits the triangles into objects and renumbers each object's vertices.
    fn finish(self) -> Result<Model, ObjError> {
        if self.triangles.is_empty() {
            return Err(ObjError::NoFaces);
        }
        let starts = if self.objects.is_empty() {
            self.groups
        } else {
            self.objects
        };
        let mut starts = std::iter::once(Start {
            first: 0,
            name: None,
        })
        .chain(starts)
        .peekable();
        let mut local = vec![0u32; self.positions.len()];
        let mut objects = Vec::new();
        while let Some(start) = starts.next() {
            let end = starts.peek().map_or(self.triangles.len(), |s| s.first);
            let triangles = &self.triangles[start.first..end];
            if triangles.is_empty() {
                continue;
            }
            let mut used: Vec<u32> = triangles.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            for (i, &v) in used.iter().enumerate() {
                local[v as usize] = i as u32;
            }
            let mesh = Mesh::new(
                used.iter().map(|&v| self.positions[v as usize]).collect(),
                triangles
                    .iter()
                    .map(|t| t.map(|v| local[v as usize]))
                    .collect(),
            );
            objects.push(Object {
                name: start.name,
                id: None,
                mesh,
            });
        }
        let warnings = self
            .unknown
            .into_iter()
            .map(|(k, line)| {
                format!("line {line}: OBJ statement `{k}` is not supported and was ignored")
            })
            .collect();
        Ok(Model {
            unit: Unit::Millimeter,
            objects,
            warnings,
        })
    }
}

/// The byte offset of `word`, a slice of `text`, in `text`.
fn offset_of(text: &str, word: &str) -> usize {
    word.as_ptr() as usize - text.as_ptr() as usize
}

/// The 1-based column, in characters, of `word`, a slice of `text`.
fn column_of(text: &str, word: &str) -> usize {
    1 + text[..offset_of(text, word)].chars().count()
}

/// `text` cut to [`QUOTE_LEN`] characters for an error message.
fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE_LEN) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_owned(),
    }
}

#[cfg(test)]
#[path = "obj/tests.rs"]
mod tests;
