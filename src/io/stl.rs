//! STL, binary and ASCII: reading both, writing binary.
//!
//! An STL file is a list of triangles, each with its own three corners and a stored facet normal.
//! [`read`] returns the triangles as the file stores them: every triangle gets its own three
//! vertices, so weld ([`crate::mesh::weld`]) before anything that needs adjacency. Coordinates
//! are taken to be millimetres ([`Unit::Millimeter`]); STL carries no unit.
//!
//! The stored facet normal is ignored (it is parsed in ASCII files, but never checked or kept):
//! exporters often write zeros or stale normals, and the winding of the corners is what
//! tabby trusts. The 16-bit attribute of a binary triangle (some exporters store a colour
//! there) is ignored too.
//!
//! # Binary or ASCII
//! The first five bytes do not decide: binary files whose 80-byte header begins with `solid`
//! exist (several CAD exporters write them). The rule, applied in order:
//!
//! 1. The file has at least 84 bytes and `84 + 50·n` equals its size, where `n` is the
//!    little-endian `u32` at bytes 80..84: **binary**. An ASCII file cannot pass this test
//!    unless it is larger than about 7.5 GB: bytes 80..84 of a text file are printable
//!    characters or whitespace, all at least `0x09`, so `n ≥ 0x0900_0000` and `84 + 50·n`
//!    exceeds 7.5·10⁹.
//! 2. Otherwise, the file begins with `solid` (after optional whitespace, in any case) and holds
//!    no NUL byte: **ASCII**, and it must parse as ASCII STL. A binary file with at least one
//!    triangle almost always has a NUL byte (the attribute is usually 0, and so are the padding
//!    of the header and the high bytes of the count), so a damaged binary file that happens to
//!    begin with `solid` is still read as binary below.
//! 3. Otherwise: **binary**, whose count disagrees with the size, or which is shorter than its
//!    84-byte header: an error that states both numbers.
//!
//! Trailing bytes after the last binary triangle are not tolerated: a size that disagrees with
//! the count means the file was cut or padded by something that did not know the format, and
//! reading it anyway would either drop or invent triangles without a word.
//!
//! # Allocation
//! Memory is bounded by the input size: a binary file is only parsed after its count has been
//! checked against its size, and ASCII triangles are only allocated as their text is read.
//!
//! # References
//! The format as 3D Systems' *StereoLithography Interface Specification* (1989) describes
//! it, and as exporters write it in practice (binary headers beginning with `solid`,
//! keywords in upper case, several solids in one ASCII file).
//!
//! # Errors
//! [`StlError`]: every kind of malformed input has its own variant, carrying where it is
//! (triangle and corner for binary files, line and column for ASCII ones).

use super::{Model, Object, Unit};
use crate::mesh::{Mesh, Vec3};

/// Bytes of a binary STL header (80 bytes of free text and a 4-byte triangle count).
const HEADER_LEN: usize = 84;
/// Bytes of one binary STL triangle: normal, three corners (12 `f32`) and a 16-bit attribute.
const TRIANGLE_LEN: usize = 50;
/// The longest piece of offending text an error message quotes.
const QUOTE_LEN: usize = 40;

/// What is wrong with an STL file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StlError {
    /// The file holds no triangle at all.
    #[error("the STL file holds no triangles")]
    Empty,
    /// The file is too short for a binary header and does not begin with `solid`.
    #[error(
        "the file has {len} bytes, fewer than the 84 of a binary STL header, and does not begin \
         with `solid`"
    )]
    TooShort {
        /// The file's size in bytes.
        len: usize,
    },
    /// The binary header's triangle count disagrees with the file's size.
    #[error(
        "the binary STL header says {count} triangles, which take 84 + 50 × {count} = {expected} \
         bytes, but the file has {len} bytes ({})",
        if len < expected { "truncated" } else { "trailing bytes" }
    )]
    CountMismatch {
        /// The triangle count in the header.
        count: u32,
        /// The size the count implies, in bytes.
        expected: u64,
        /// The file's size in bytes.
        len: u64,
    },
    /// A binary triangle has a NaN or infinite coordinate.
    #[error("triangle {triangle}, corner {corner}: coordinate is not finite ({value})")]
    NonFiniteVertex {
        /// The triangle, counting from 0 in file order.
        triangle: usize,
        /// The corner, 0, 1 or 2.
        corner: usize,
        /// The offending value.
        value: f32,
    },
    /// An ASCII file is not valid UTF-8.
    #[error("byte {offset}: the ASCII STL file is not valid UTF-8")]
    InvalidUtf8 {
        /// Offset of the first invalid byte.
        offset: usize,
    },
    /// An ASCII file has an unexpected word where a keyword or number belongs.
    #[error("line {line}, column {column}: expected {expected}, found `{found}`")]
    Unexpected {
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// What the grammar allows here.
        expected: &'static str,
        /// What the file has (cut to 40 characters).
        found: String,
    },
    /// An ASCII file ends in the middle of a solid.
    #[error("line {line}, column {column}: the file ends where {expected} was expected")]
    UnexpectedEnd {
        /// 1-based line of the end of the file.
        line: usize,
        /// 1-based column of the end of the file.
        column: usize,
        /// What the grammar needed next.
        expected: &'static str,
    },
    /// An ASCII number does not parse.
    #[error("line {line}, column {column}: `{text}` is not a number")]
    BadNumber {
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// The text (cut to 40 characters).
        text: String,
    },
    /// An ASCII vertex has a NaN or infinite coordinate.
    #[error(
        "line {line}, column {column}: triangle {triangle}, corner {corner}: coordinate is not \
         finite"
    )]
    NonFiniteNumber {
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// The triangle, counting from 0 across the whole file.
        triangle: usize,
        /// The corner, 0, 1 or 2.
        corner: usize,
    },
}

/// Reads an STL file's bytes, binary or ASCII (see the module docs for how it decides).
/// Every triangle gets its own three vertices: weld before use.
///
/// A binary file gives one unnamed object; an ASCII file gives one object per `solid`, named by
/// the text after `solid` (none if that is empty). ASCII solids without facets are dropped with
/// a warning.
///
/// # Errors
/// [`StlError`] when the bytes are not a valid STL file, or hold no triangle.
pub fn read(bytes: &[u8]) -> Result<Model, StlError> {
    if let Some(count) = binary_count(bytes)
        && expected_len(count) == bytes.len() as u64
    {
        return read_binary(bytes, count);
    }
    if looks_ascii(bytes) {
        return read_ascii(bytes);
    }
    match binary_count(bytes) {
        Some(count) => Err(StlError::CountMismatch {
            count,
            expected: expected_len(count),
            len: bytes.len() as u64,
        }),
        None => Err(StlError::TooShort { len: bytes.len() }),
    }
}

/// Writes `mesh` as a binary STL whose 80-byte header holds `header` (cut to fit at a character
/// boundary, padded with zeros).
///
/// Each triangle's normal is computed from its corners (unit length, or zero for a degenerate
/// triangle); coordinates are rounded to `f32` (one beyond `f32`'s range, about 3.4·10³⁸ mm,
/// becomes infinite, which [`read`] then refuses); the attribute is 0. A header that begins with
/// `solid` is written as given, although naive readers then take the file for ASCII. A mesh of
/// more than `u32::MAX` triangles (which would not fit in memory as a [`Mesh`] anyway) is cut
/// to that many.
pub fn write_binary(mesh: &Mesh, header: &str) -> Vec<u8> {
    let count = u32::try_from(mesh.triangles.len()).unwrap_or(u32::MAX);
    let mut out = Vec::with_capacity(HEADER_LEN + TRIANGLE_LEN * count as usize);
    let mut cut = header.len().min(80);
    while !header.is_char_boundary(cut) {
        cut -= 1;
    }
    out.extend_from_slice(&header.as_bytes()[..cut]);
    out.resize(80, 0);
    out.extend_from_slice(&count.to_le_bytes());
    for t in 0..count as usize {
        let corners = mesh.corners(t);
        let normal = mesh.face_cross(t).normalize_or_zero();
        for v in std::iter::once(normal).chain(corners) {
            for c in v.to_array() {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

/// The triangle count of a binary header, if the file is long enough to have one.
fn binary_count(bytes: &[u8]) -> Option<u32> {
    let raw: [u8; 4] = bytes.get(80..HEADER_LEN)?.try_into().ok()?;
    Some(u32::from_le_bytes(raw))
}

/// The size of a binary STL file with `count` triangles.
fn expected_len(count: u32) -> u64 {
    HEADER_LEN as u64 + TRIANGLE_LEN as u64 * u64::from(count)
}

/// Whether the bytes begin with `solid` (after whitespace, in any case) and hold no NUL byte.
fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    bytes
        .get(start..start + 5)
        .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
        && !bytes.contains(&0)
}

/// Reads a binary file whose size has been checked against `count`.
fn read_binary(bytes: &[u8], count: u32) -> Result<Model, StlError> {
    if count == 0 {
        return Err(StlError::Empty);
    }
    let n = count as usize;
    let mut positions = Vec::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    for (t, record) in bytes[HEADER_LEN..].chunks_exact(TRIANGLE_LEN).enumerate() {
        // Skip the stored normal (12 bytes); the corners follow.
        for corner in 0..3 {
            let mut xyz = [0.0f32; 3];
            for (k, c) in xyz.iter_mut().enumerate() {
                let at = 12 + 12 * corner + 4 * k;
                let raw = [record[at], record[at + 1], record[at + 2], record[at + 3]];
                *c = f32::from_le_bytes(raw);
                if !c.is_finite() {
                    return Err(StlError::NonFiniteVertex {
                        triangle: t,
                        corner,
                        value: *c,
                    });
                }
            }
            positions.push(Vec3::new(xyz[0].into(), xyz[1].into(), xyz[2].into()));
        }
        let base = (3 * t) as u32;
        triangles.push([base, base + 1, base + 2]);
    }
    Ok(Model {
        unit: Unit::Millimeter,
        objects: vec![Object {
            name: None,
            id: None,
            mesh: Mesh::new(positions, triangles),
        }],
        warnings: Vec::new(),
    })
}

/// Reads an ASCII file: one or more `solid … endsolid` blocks.
fn read_ascii(bytes: &[u8]) -> Result<Model, StlError> {
    let text = std::str::from_utf8(bytes).map_err(|e| StlError::InvalidUtf8 {
        offset: e.valid_up_to(),
    })?;
    let mut cursor = Cursor { text, pos: 0 };
    let mut objects = Vec::new();
    let mut warnings = Vec::new();
    let mut triangle = 0usize;
    while let Some(word) = cursor.word() {
        if !word.text.eq_ignore_ascii_case("solid") {
            return Err(cursor.unexpected(word, "`solid`"));
        }
        let name = cursor.rest_of_line().trim();
        let name = (!name.is_empty()).then(|| name.to_owned());
        let mut mesh = Mesh::default();
        loop {
            let word = cursor.expect("`facet` or `endsolid`")?;
            if word.text.eq_ignore_ascii_case("endsolid") {
                cursor.rest_of_line();
                break;
            }
            if !word.text.eq_ignore_ascii_case("facet") {
                return Err(cursor.unexpected(word, "`facet` or `endsolid`"));
            }
            cursor.keyword("normal", "`normal`")?;
            for _ in 0..3 {
                // The stored normal is parsed for syntax only, never used.
                cursor.number()?;
            }
            cursor.keyword("outer", "`outer`")?;
            cursor.keyword("loop", "`loop`")?;
            let base = mesh.positions.len() as u32;
            for corner in 0..3 {
                cursor.keyword("vertex", "`vertex`")?;
                let mut xyz = [0.0f64; 3];
                for c in &mut xyz {
                    let (value, word) = cursor.number()?;
                    if !value.is_finite() {
                        let (line, column) = cursor.line_column(word.offset);
                        return Err(StlError::NonFiniteNumber {
                            line,
                            column,
                            triangle,
                            corner,
                        });
                    }
                    *c = value;
                }
                mesh.positions.push(Vec3::from_array(xyz));
            }
            cursor.keyword("endloop", "`endloop`")?;
            cursor.keyword("endfacet", "`endfacet`")?;
            mesh.triangles.push([base, base + 1, base + 2]);
            triangle += 1;
        }
        if mesh.triangles.is_empty() {
            let shown = name.as_deref().unwrap_or("(unnamed)");
            warnings.push(format!("solid {shown} has no facets and was dropped"));
        } else {
            objects.push(Object {
                name,
                id: None,
                mesh,
            });
        }
    }
    if objects.is_empty() {
        return Err(StlError::Empty);
    }
    Ok(Model {
        unit: Unit::Millimeter,
        objects,
        warnings,
    })
}

/// A whitespace-separated word of an ASCII file and its byte offset.
#[derive(Clone, Copy)]
struct Word<'a> {
    text: &'a str,
    offset: usize,
}

/// A position in the text of an ASCII file.
struct Cursor<'a> {
    text: &'a str,
    pos: usize,
}

impl<'a> Cursor<'a> {
    /// The next word, or `None` at the end.
    fn word(&mut self) -> Option<Word<'a>> {
        let rest = &self.text[self.pos..];
        let start = self.pos + (rest.len() - rest.trim_start().len());
        let rest = &self.text[start..];
        let len = rest.find(|c: char| c.is_whitespace()).unwrap_or(rest.len());
        self.pos = start + len;
        (len > 0).then(|| Word {
            text: &rest[..len],
            offset: start,
        })
    }

    /// The next word, which must exist.
    fn expect(&mut self, expected: &'static str) -> Result<Word<'a>, StlError> {
        self.word().ok_or_else(|| {
            let (line, column) = self.line_column(self.text.len());
            StlError::UnexpectedEnd {
                line,
                column,
                expected,
            }
        })
    }

    /// The next word, which must be `keyword` in any case.
    fn keyword(&mut self, keyword: &str, expected: &'static str) -> Result<(), StlError> {
        let word = self.expect(expected)?;
        if word.text.eq_ignore_ascii_case(keyword) {
            Ok(())
        } else {
            Err(self.unexpected(word, expected))
        }
    }

    /// The next word as a number, in any syntax Rust's `f64` parser accepts (exponents,
    /// a leading `+`, `inf` and `nan` included; the caller rejects what is not finite).
    fn number(&mut self) -> Result<(f64, Word<'a>), StlError> {
        let word = self.expect("a number")?;
        word.text.parse::<f64>().map(|v| (v, word)).map_err(|_| {
            let (line, column) = self.line_column(word.offset);
            StlError::BadNumber {
                line,
                column,
                text: quote(word.text),
            }
        })
    }

    /// The rest of the current line, consumed.
    fn rest_of_line(&mut self) -> &'a str {
        let rest = &self.text[self.pos..];
        let len = rest.find('\n').unwrap_or(rest.len());
        self.pos += len;
        &rest[..len]
    }

    /// The error for `word` where `expected` belongs.
    fn unexpected(&self, word: Word<'_>, expected: &'static str) -> StlError {
        let (line, column) = self.line_column(word.offset);
        StlError::Unexpected {
            line,
            column,
            expected,
            found: quote(word.text),
        }
    }

    /// The 1-based line and column (in characters) of a byte offset.
    fn line_column(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset];
        let line = 1 + before.matches('\n').count();
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        (line, 1 + before[line_start..].chars().count())
    }
}

/// `text` cut to [`QUOTE_LEN`] characters for an error message.
fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE_LEN) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_owned(),
    }
}

#[cfg(test)]
#[path = "stl/tests.rs"]
mod tests;
