//! OpenSCAD models as tabby inputs: run `openscad` headless on a `.scad` file that uses
//! `integrations/openscad/tabby.scad`, and turn the `ECHO: "tabby", …` records it prints into
//! a hints file (version 1, see `tabby schema`).
//!
//! The records are those of `tabby.scad`, one an echo line:
//!
//! | record | arguments |
//! |---|---|
//! | `units` | a unit name |
//! | `element` | shape (`["circle", d]`, `["rect", w, h, r]`, `["polygon", n, d]`, `["star", n, d1, d2]`, `["points", outer, holes]`, `["svg", file, width]`), kind, depth, profile, rotation |
//! | `object` | a name or an id |
//! | `demo` | `[x, y, z]`, rotation, scale |
//! | `stroke` | `[[x, y, z], …]` |
//! | `pattern` | a name, then `undef` or a count `[n]` / `[n, m]` |
//! | `region` | `"auto"`, `"all"`, `"within", [x, y, z], r`, `"smooth", deg`, `"faces", [i, …]` |
//! | `edge` | `"whole"` or `"clip"` |
//!
//! A texture starts at `element`; the records after it belong to it. Points are world
//! coordinates: OpenSCAD 2021.01 cannot tell a module its transform. Values are OpenSCAD's
//! echo syntax (numbers, strings, `undef`, `true`/`false`, nested vectors); strings are not
//! escaped by OpenSCAD 2021.01, so a string ends at the next double quote.
//!
//! The hints are built as JSON and then read back with the strict reader
//! ([`crate::hints::parse`]), so whatever is written is what `tabby apply` accepts.
//! Relative `svg` files are made absolute against the `.scad` file's folder.
//!
//! Complexity: linear in the length of OpenSCAD's output.
//!
//! # Errors
//! [`ScadError`]: openscad missing or failing, no tabby records, a malformed record (with its
//! line number in OpenSCAD's output), or hints the strict reader refuses.

use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What can go wrong between a `.scad` file and its hints.
#[derive(Debug, thiserror::Error)]
pub enum ScadError {
    /// The openscad program could not be started.
    #[error("cannot run {}: {source}", program.display())]
    Missing {
        /// The program tried.
        program: PathBuf,
        /// Why it could not start.
        source: std::io::Error,
    },
    /// openscad ran and failed.
    #[error("openscad failed on {} ({status}):\n{stderr}", file.display())]
    Failed {
        /// The `.scad` file.
        file: PathBuf,
        /// Its exit status.
        status: String,
        /// What it printed on stderr.
        stderr: String,
    },
    /// No `ECHO: "tabby", …` record in the output.
    #[error(
        "{}: no tabby records; include tabby.scad and call tabby_element(...) and tabby_demo([x, y, z]) (at least one) at the top level",
        file.display()
    )]
    NoRecords {
        /// The `.scad` file.
        file: PathBuf,
    },
    /// A record that cannot be read.
    #[error("{}: openscad output line {line}: {message}: {text}", file.display())]
    Malformed {
        /// The `.scad` file.
        file: PathBuf,
        /// The line of OpenSCAD's output, from 1.
        line: usize,
        /// The line itself.
        text: String,
        /// What is wrong with it.
        message: String,
    },
    /// The hints built from the records are refused by the strict reader.
    #[error("{}: the tabby records make invalid hints: {source}", file.display())]
    Hints {
        /// The `.scad` file.
        file: PathBuf,
        /// The reader's error.
        source: Box<crate::hints::HintsError>,
    },
}

/// Runs `openscad -o stl file` and returns what it printed on stderr (where its echo lines go).
///
/// # Errors
/// [`ScadError::Missing`] if the program cannot be started, [`ScadError::Failed`] if it exits
/// with an error or writes no mesh.
pub fn run_openscad(openscad: &Path, file: &Path, stl: &Path) -> Result<String, ScadError> {
    let out = Command::new(openscad)
        .arg("-o")
        .arg(stl)
        .arg(file)
        .output()
        .map_err(|source| ScadError::Missing {
            program: openscad.to_path_buf(),
            source,
        })?;
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() || !stl.is_file() {
        return Err(ScadError::Failed {
            file: file.to_path_buf(),
            status: out.status.to_string(),
            stderr,
        });
    }
    Ok(stderr)
}

/// The hints file (pretty JSON text) that the tabby records in `output` describe.
/// `file` is the `.scad` file: it names errors and anchors relative SVG paths.
///
/// # Errors
/// [`ScadError::NoRecords`], [`ScadError::Malformed`] or [`ScadError::Hints`].
pub fn hints_from_echoes(output: &str, file: &Path) -> Result<String, ScadError> {
    let mut top = Map::new();
    top.insert("version".into(), json!(1));
    let mut textures: Vec<Map<String, Value>> = Vec::new();
    let mut any = false;
    for (i, raw) in output.lines().enumerate() {
        let Some(rest) = raw.trim_start().strip_prefix("ECHO:") else {
            continue;
        };
        let bad = |message: String| ScadError::Malformed {
            file: file.to_path_buf(),
            line: i + 1,
            text: raw.to_owned(),
            message,
        };
        let values = parse_values(rest).map_err(|m| bad(m.to_owned()))?;
        if values.first() != Some(&Scad::Str("tabby".into())) {
            continue;
        }
        any = true;
        record(&values[1..], &mut top, &mut textures, file).map_err(bad)?;
    }
    if !any {
        return Err(ScadError::NoRecords {
            file: file.to_path_buf(),
        });
    }
    if textures.is_empty() {
        return Err(ScadError::NoRecords {
            file: file.to_path_buf(),
        });
    }
    top.insert(
        "textures".into(),
        Value::Array(textures.into_iter().map(Value::Object).collect()),
    );
    let text = serde_json::to_string_pretty(&Value::Object(top)).expect("JSON values serialize");
    let sidecar = file.with_extension("tabby.json");
    crate::hints::parse(&text, &sidecar).map_err(|e| ScadError::Hints {
        file: file.to_path_buf(),
        source: Box::new(e),
    })?;
    Ok(text)
}

/// Applies one record (the values after `"tabby"`).
fn record(
    v: &[Scad],
    top: &mut Map<String, Value>,
    textures: &mut Vec<Map<String, Value>>,
    file: &Path,
) -> Result<(), String> {
    let kind = str_at(v, 0, "the record kind")?;
    if kind == "units" {
        top.insert("units".into(), json!(str_at(v, 1, "the unit")?));
        return Ok(());
    }
    if kind == "element" {
        textures.push(element_record(v, file)?);
        return Ok(());
    }
    let Some(texture) = textures.last_mut() else {
        return Err(format!(
            "a {kind:?} record before any tabby_element(...); call tabby_element first"
        ));
    };
    match kind {
        "object" => {
            let object = match v.get(1) {
                Some(Scad::Str(s)) => json!(s),
                Some(Scad::Num(n)) if n.fract() == 0.0 && *n >= 0.0 => json!(*n as u64),
                _ => return Err("the object must be a name or an id".into()),
            };
            texture.insert("object".into(), object);
        }
        "demo" => {
            let mut demo = Map::new();
            demo.insert("at".into(), point(v.get(1), "the demonstration point")?);
            demo.insert("rotation".into(), json!(num_at(v, 2, "the rotation")?));
            demo.insert("scale".into(), json!(num_at(v, 3, "the scale")?));
            if let Some(Value::Array(d)) = texture.get_mut("demonstration") {
                d.push(Value::Object(demo));
            }
        }
        "stroke" => {
            let Some(Scad::List(points)) = v.get(1) else {
                return Err("the stroke must be a list of [x, y, z] points".into());
            };
            let points = points
                .iter()
                .map(|p| point(Some(p), "a stroke point"))
                .collect::<Result<Vec<_>, _>>()?;
            texture.insert("stroke".into(), Value::Array(points));
        }
        "pattern" => {
            let name = str_at(v, 1, "the pattern")?;
            let count = match v.get(2) {
                None | Some(Scad::Undef) => None,
                Some(Scad::List(c)) => {
                    Some(whole_numbers(c, 1.0, "a count must be whole numbers ≥ 1")?)
                }
                Some(_) => return Err("the count must be undef, [n] or [n, m]".into()),
            };
            texture.insert("pattern".into(), json!(name));
            if let Some(count) = count {
                texture.insert("count".into(), Value::Array(count));
            }
        }
        "region" => {
            texture.insert("region".into(), region_record(v)?);
        }
        "edge" => {
            texture.insert("edge".into(), json!(str_at(v, 1, "the edge")?));
        }
        other => return Err(format!("unknown tabby record {other:?}")),
    }
    Ok(())
}

/// A new texture from an `element` record: its element, and no demonstration yet.
fn element_record(v: &[Scad], file: &Path) -> Result<Map<String, Value>, String> {
    let mut element = Map::new();
    element.insert("shape".into(), shape(v.get(1), file)?);
    element.insert("kind".into(), json!(str_at(v, 2, "the kind")?));
    element.insert("depth".into(), json!(num_at(v, 3, "the depth")?));
    element.insert("profile".into(), json!(str_at(v, 4, "the profile")?));
    element.insert("rotation".into(), json!(num_at(v, 5, "the rotation")?));
    let mut texture = Map::new();
    texture.insert("element".into(), Value::Object(element));
    texture.insert("demonstration".into(), json!([]));
    Ok(texture)
}

/// The hints `region` of a `region` record.
fn region_record(v: &[Scad]) -> Result<Value, String> {
    Ok(match str_at(v, 1, "the region")? {
        "within" => json!({ "within": {
            "center": point(v.get(2), "the region centre")?,
            "radius": num_at(v, 3, "the radius")?,
        }}),
        "smooth" => json!({ "smooth": { "max_angle": num_at(v, 2, "max_angle")? } }),
        "faces" => {
            let Some(Scad::List(faces)) = v.get(2) else {
                return Err("faces must be a list of face indices".into());
            };
            let faces = whole_numbers(faces, 0.0, "a face index must be a whole number ≥ 0")?;
            json!({ "faces": faces })
        }
        other => json!(other),
    })
}

/// The numbers of `list` as JSON integers, each whole and at least `min`; else `error`.
fn whole_numbers(list: &[Scad], min: f64, error: &str) -> Result<Vec<Value>, String> {
    list.iter()
        .map(|n| match n {
            Scad::Num(n) if n.fract() == 0.0 && *n >= min => Ok(json!(*n as u64)),
            _ => Err(error.to_owned()),
        })
        .collect()
}

/// The hints `shape` of a `tabby_circle(...)`-style list.
fn shape(v: Option<&Scad>, file: &Path) -> Result<Value, String> {
    let Some(Scad::List(s)) = v else {
        return Err("the shape must come from tabby_circle, tabby_rect, tabby_polygon, tabby_star, tabby_points or tabby_svg".into());
    };
    let name = str_at(s, 0, "the shape's name")?;
    Ok(match name {
        "circle" => json!({ "circle": { "diameter": num_at(s, 1, "the diameter")? } }),
        "rect" => json!({ "rect": {
            "width": num_at(s, 1, "the width")?,
            "height": num_at(s, 2, "the height")?,
            "corner_radius": num_at(s, 3, "the corner radius")?,
        }}),
        "polygon" => json!({ "polygon": {
            "sides": whole_at(s, 1, "the sides")?,
            "diameter": num_at(s, 2, "the diameter")?,
        }}),
        "star" => json!({ "star": {
            "points": whole_at(s, 1, "the points")?,
            "outer": num_at(s, 2, "the outer diameter")?,
            "inner": num_at(s, 3, "the inner diameter")?,
        }}),
        "points" => {
            let outer = ring(s.get(1))?;
            let holes = match s.get(2) {
                None | Some(Scad::Undef) => Vec::new(),
                Some(Scad::List(h)) => h.iter().map(|r| ring(Some(r))).collect::<Result<_, _>>()?,
                Some(_) => return Err("holes must be a list of rings".into()),
            };
            json!({ "points": { "outer": outer, "holes": holes } })
        }
        "svg" => {
            let name = str_at(s, 1, "the SVG file")?;
            let path = Path::new(name);
            let path = if path.is_absolute() {
                path.to_path_buf()
            } else {
                let dir = file.parent().unwrap_or(Path::new("."));
                std::path::absolute(dir.join(path)).unwrap_or_else(|_| dir.join(path))
            };
            json!({ "svg": { "file": path.display().to_string(), "width": num_at(s, 2, "the width")? } })
        }
        other => return Err(format!("unknown shape {other:?}")),
    })
}

fn ring(v: Option<&Scad>) -> Result<Value, String> {
    let Some(Scad::List(points)) = v else {
        return Err("a ring must be a list of [x, y] points".into());
    };
    points
        .iter()
        .map(|p| match p {
            Scad::List(xy) if xy.len() == 2 => {
                Ok(json!([num_at(xy, 0, "x")?, num_at(xy, 1, "y")?]))
            }
            _ => Err("a ring point must be [x, y]".to_owned()),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Value::Array)
}

fn point(v: Option<&Scad>, what: &str) -> Result<Value, String> {
    match v {
        Some(Scad::List(p)) if p.len() == 3 => Ok(json!([
            num_at(p, 0, what)?,
            num_at(p, 1, what)?,
            num_at(p, 2, what)?
        ])),
        _ => Err(format!("{what} must be [x, y, z] numbers")),
    }
}

fn str_at<'a>(v: &'a [Scad], i: usize, what: &str) -> Result<&'a str, String> {
    match v.get(i) {
        Some(Scad::Str(s)) => Ok(s),
        _ => Err(format!("{what} must be a string")),
    }
}

fn num_at(v: &[Scad], i: usize, what: &str) -> Result<f64, String> {
    match v.get(i) {
        Some(Scad::Num(n)) if n.is_finite() => Ok(*n),
        _ => Err(format!("{what} must be a finite number")),
    }
}

fn whole_at(v: &[Scad], i: usize, what: &str) -> Result<u64, String> {
    match num_at(v, i, what)? {
        n if n.fract() == 0.0 && n >= 0.0 => Ok(n as u64),
        _ => Err(format!("{what} must be a whole number")),
    }
}

/// One value of OpenSCAD's echo syntax.
#[derive(Clone, Debug, PartialEq)]
pub enum Scad {
    /// A number (OpenSCAD prints `inf`, `nan` too).
    Num(f64),
    /// A string, as printed (OpenSCAD 2021.01 does not escape quotes).
    Str(String),
    /// `true` or `false`.
    Bool(bool),
    /// `undef`.
    Undef,
    /// A vector.
    List(Vec<Scad>),
    /// Anything else OpenSCAD prints (ranges, functions), kept as text.
    Other(String),
}

/// The comma-separated values of one echo line (after `ECHO:`).
///
/// # Errors
/// What is wrong, for an unterminated string or vector or an unreadable token.
pub fn parse_values(text: &str) -> Result<Vec<Scad>, &'static str> {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    let mut out = Vec::new();
    p.ws();
    if p.i == p.s.len() {
        return Ok(out);
    }
    loop {
        out.push(p.value(0)?);
        p.ws();
        match p.s.get(p.i) {
            None => return Ok(out),
            Some(b',') => p.i += 1,
            Some(_) => return Err("expected a comma between values"),
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(u8::is_ascii_whitespace) {
            self.i += 1;
        }
    }

    fn value(&mut self, depth: usize) -> Result<Scad, &'static str> {
        if depth > 64 {
            return Err("vectors nested too deeply");
        }
        self.ws();
        match self.s.get(self.i) {
            None => Err("a value is missing"),
            Some(b'"') => {
                let start = self.i + 1;
                let len = self.s[start..]
                    .iter()
                    .position(|&b| b == b'"')
                    .ok_or("an unterminated string")?;
                self.i = start + len + 1;
                Ok(Scad::Str(
                    String::from_utf8_lossy(&self.s[start..start + len]).into_owned(),
                ))
            }
            Some(b'[') => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b']') {
                    self.i += 1;
                    return Ok(Scad::List(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    self.ws();
                    match self.s.get(self.i) {
                        Some(b',') => self.i += 1,
                        Some(b']') => {
                            self.i += 1;
                            return Ok(Scad::List(items));
                        }
                        _ => return Err("an unterminated vector"),
                    }
                }
            }
            Some(_) => {
                let start = self.i;
                while self
                    .s
                    .get(self.i)
                    .is_some_and(|&b| b != b',' && b != b']' && b != b'[' && b != b'"')
                {
                    self.i += 1;
                }
                let token = String::from_utf8_lossy(&self.s[start..self.i])
                    .trim()
                    .to_owned();
                Ok(match token.as_str() {
                    "" => return Err("a value is missing"),
                    "undef" => Scad::Undef,
                    "true" => Scad::Bool(true),
                    "false" => Scad::Bool(false),
                    t => t
                        .parse::<f64>()
                        .map(Scad::Num)
                        .unwrap_or_else(|_| Scad::Other(token.clone())),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echo_values_parse() {
        let v =
            parse_values(r#" "tabby", "demo", [1.5, -2, 3e-7], 0, 1, undef, true, [] "#).unwrap();
        assert_eq!(v[0], Scad::Str("tabby".into()));
        assert_eq!(
            v[2],
            Scad::List(vec![Scad::Num(1.5), Scad::Num(-2.0), Scad::Num(3e-7)])
        );
        assert_eq!(v[5], Scad::Undef);
        assert_eq!(v[6], Scad::Bool(true));
        assert_eq!(v[7], Scad::List(vec![]));
        assert!(parse_values(r#""open"#).is_err());
        assert!(parse_values("[1, 2").is_err());
        // A token OpenSCAD would not print as a number is kept as text, not guessed.
        assert_eq!(parse_values("1 2").unwrap(), [Scad::Other("1 2".into())]);
        assert!(parse_values("1 [2]").is_err());
    }

    #[test]
    fn records_make_hints_the_strict_reader_accepts() {
        let out = r#"WARNING: something
ECHO: "tabby", "element", ["circle", 4], "bump", 0.8, "dome", 0
ECHO: "tabby", "demo", [15, 0, 12], 0, 1
ECHO: "tabby", "demo", [0, 15, 20], 15, 1.1
ECHO: "tabby", "demo", [-15, 0, 20], 30, 1.2
ECHO: "tabby", "pattern", "grid", [3, 2]
ECHO: "tabby", "region", "within", [15, 0, 12], 20
ECHO: "not tabby"
"#;
        let text = hints_from_echoes(out, Path::new("part.scad")).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        let t = &v["textures"][0];
        assert_eq!(t["element"]["shape"]["circle"]["diameter"], json!(4.0));
        assert_eq!(t["demonstration"][1]["rotation"], json!(15.0));
        assert_eq!(t["count"], json!([3, 2]));
        assert_eq!(t["region"]["within"]["radius"], json!(20.0));
    }

    #[test]
    fn bad_records_name_their_line() {
        let out = "ECHO: \"tabby\", \"demo\", [1, 2, 3], 0, 1\n";
        match hints_from_echoes(out, Path::new("p.scad")) {
            Err(ScadError::Malformed { line: 1, .. }) => {}
            other => panic!("{other:?}"),
        }
        let out = "x\nECHO: \"tabby\", \"element\", [\"circle\", 4], \"bump\", 1, \"flat\", 0\nECHO: \"tabby\", \"demo\", [1, 2], 0, 1\n";
        match hints_from_echoes(out, Path::new("p.scad")) {
            Err(ScadError::Malformed {
                line: 3, message, ..
            }) => {
                assert!(message.contains("[x, y, z]"), "{message}")
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            hints_from_echoes("ECHO: 1\n", Path::new("p.scad")),
            Err(ScadError::NoRecords { .. })
        ));
        // A record the reader refuses: a negative depth.
        let out = "ECHO: \"tabby\", \"element\", [\"circle\", 4], \"bump\", -1, \"flat\", 0\nECHO: \"tabby\", \"demo\", [1, 2, 3], 0, 1\n";
        assert!(matches!(
            hints_from_echoes(out, Path::new("p.scad")),
            Err(ScadError::Hints { .. })
        ));
    }
}
