//! The hints file, version 1: the user's demonstration of a texture, read strictly.
//!
//! A hints file (`part.tabby.json` beside `part.stl`) says what the texture unit looks like,
//! where the user put the first few units, and optionally how the pattern and the region are
//! chosen. The project's `docs/hints.md` fixes the meaning of every key; [`json_schema`]
//! publishes the exact spelling (`tabby schema`).
//!
//! Reading is strict: an unknown key is an error (so that a typo is never silently ignored),
//! except `$schema` and keys starting with `x-`, which are accepted in any object and ignored
//! (the top level's are kept in [`Hints::extensions`]). Every value is checked for its type and
//! range, and every error carries the file, the JSON pointer of the offending value, and its
//! line and column.
//!
//! How positions are found: serde_json parses the text into a [`serde_json::Value`] (a syntax
//! error comes with serde_json's own line and column), then a small scanner (`hints/locate.rs`)
//! walks the same text once more and maps every JSON pointer to the position of its key and
//! value. The typed reader (`hints/read.rs`) walks the `Value`, keeping the pointer of where
//! it is, and looks the position up only when it has an error to report. Duplicate keys, which serde_json would resolve silently to the last, are an error.
//!
//! Spellings the format leaves to the implementation, fixed here (and in the schema):
//! - `space`, `stroke` and `count` are keys of the texture, beside `pattern`, and so is
//!   `strict` (a boolean, absent = false: a generated unit that cannot be made fails the job
//!   instead of being dropped);
//! - `null` for any key means the key is absent (the documentation's example writes
//!   `"stroke": null`); for a required key it is a missing key;
//! - `element.kind` defaults to `bump`; `element.depth` is required for `bump` and `emboss`
//!   and may be omitted for `hole`, which ignores it;
//! - `object` is a non-empty name or a non-negative integer id;
//! - a `points` ring may be given in either orientation (it is reoriented), but must be
//!   simple, and holes must lie strictly inside the outer ring and apart from each other;
//! - values must agree: `pattern: "stroke"` needs a `stroke`; `line` and `stroke` need two
//!   demonstrated units and `grid` three; `count` is refused with `single`, and its two-number
//!   form with `line`, `stroke` and `scatter`;
//! - the `paint` region (`{"paint": {"base": REGION, "include": [STROKE, ...], "exclude":
//!   [...]}}`, each stroke `{"points": [[x, y, z], ...], "radius": r}`) needs an include
//!   stroke or a `base`, and its `base` is any region but `paint`; stroke points are in the
//!   texture's `space`, like `at`;
//! - a rect's `corner_radius` is at most half its shorter side; a star has at least 3 points;
//!   every number's magnitude is at most [`MAX_MAGNITUDE`].
//!
//! Lengths and points are kept in the file's own [`Hints::units`]; [`Hints::in_unit`] converts
//! every one of them to the model's unit, which [`Hints::model_unit`] decides.
//!
//! # Errors
//! [`HintsError`], one variant per kind of bad input, each with a [`Location`] (file, pointer,
//! line, column) and a sentence on what is expected.

mod error;
mod locate;
mod paint;
mod pointer;
mod read;
mod schema;

pub use crate::shape::Shape;
pub use crate::vocab::{Edge, Kind, Pattern, Profile};
pub use error::{HintsError, Location};
pub use locate::Position;
pub use paint::{PaintRegion, PaintStroke};
pub use pointer::TexturePointer;
pub use schema::json_schema;

use crate::io::{Format, Unit};
use crate::vocab::Vocabulary;
use glam::{DVec2, DVec3};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The only hints version this build reads.
pub const VERSION: u64 = 1;

/// The largest magnitude a length or coordinate may have, in the file's units. It keeps every
/// value finite after any unit conversion (at most a factor of 10⁶, metres to microns).
pub const MAX_MAGNITUDE: f64 = 1e9;

/// The most vertices a `points` ring, or sides a polygon or points a star, may have.
pub const MAX_VERTICES: u64 = 100_000;

/// The most vertices all rings of one `points` shape may have together: their simplicity is
/// checked pairwise, in O(n²).
pub const MAX_RING_VERTICES: usize = 10_000;

/// A parsed, validated hints file.
#[derive(Clone, Debug, PartialEq)]
pub struct Hints {
    /// The file the hints came from; relative `svg` files are found beside it.
    pub path: PathBuf,
    /// Units of every length and point in the file. Default: millimetres.
    pub units: LengthUnit,
    /// The unit an STL or OBJ model is in; an error for a 3MF model (see
    /// [`Hints::model_unit`]). Default: none, which means millimetres.
    pub model_units: Option<LengthUnit>,
    /// Where `model_units` was written, for the error when the model is a 3MF.
    pub model_units_at: Option<Location>,
    /// The textures, applied in order; at least one.
    pub textures: Vec<Texture>,
    /// The top level's `$schema` and `x-` keys, kept as they were.
    pub extensions: BTreeMap<String, Value>,
    /// SHA-256 of the file's text, lowercase hex: recorded in the output's metadata.
    pub hash: String,
}

/// A length unit a hints file may name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LengthUnit {
    /// `micron`.
    Micron,
    /// `mm`, the default.
    #[default]
    Millimeter,
    /// `cm`.
    Centimeter,
    /// `m`.
    Meter,
    /// `inch`.
    Inch,
}

impl Vocabulary for LengthUnit {
    const ALL: &'static [(LengthUnit, &'static str)] = &[
        (LengthUnit::Millimeter, "mm"),
        (LengthUnit::Centimeter, "cm"),
        (LengthUnit::Meter, "m"),
        (LengthUnit::Inch, "inch"),
        (LengthUnit::Micron, "micron"),
    ];
}

impl LengthUnit {
    /// The model unit it is.
    pub fn unit(self) -> Unit {
        match self {
            LengthUnit::Micron => Unit::Micron,
            LengthUnit::Millimeter => Unit::Millimeter,
            LengthUnit::Centimeter => Unit::Centimeter,
            LengthUnit::Meter => Unit::Meter,
            LengthUnit::Inch => Unit::Inch,
        }
    }
}

/// One texture: a unit shape, where it was demonstrated, and how to continue it.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Which object of a multi-object model. Default: none, the only object.
    pub object: Option<ObjectRef>,
    /// Which part of an object made of parts (a slicer project's object with a modifier, say).
    /// Default: none, the object's only model part.
    pub part: Option<PartRef>,
    /// What one unit looks like.
    pub element: Element,
    /// The demonstrated units, at least one.
    pub demonstration: Vec<DemonstratedUnit>,
    /// The frame `at`, `stroke` and `within.center` are in. Default: [`Space::Object`].
    pub space: Space,
    /// A polyline the units follow, at least two points. Default: none.
    pub stroke: Option<Vec<DVec3>>,
    /// How the demonstration is continued. Default: [`Pattern::Auto`].
    pub pattern: Pattern,
    /// At most how many units along the first axis (and the second, for a grid), counting
    /// the demonstrated ones. Default: none, fill the region.
    pub count: Option<Count>,
    /// Which faces the pattern covers. Default: `Region::Auto { radius: None }`.
    pub region: Region,
    /// What happens to units at the region's border. Default: [`Edge::Whole`].
    pub edge: Edge,
    /// Whether a generated unit that cannot be made (it would collide with the surroundings,
    /// cross a wall at the region's border, or break the solid) fails the job instead of
    /// being dropped and reported. A demonstrated unit that cannot be made always fails it.
    /// Default: false.
    pub strict: bool,
}

/// An object named by a hints file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ObjectRef {
    /// The object's `name`.
    Name(String),
    /// The object's 3MF `id`.
    Id(u32),
}

/// A part of an object named by a hints file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PartRef {
    /// The part's name in the slicer project.
    Name(String),
    /// Its index among the object's parts, from 0, in the order the file stores them.
    Index(usize),
}

/// What one texture unit looks like.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Its outline.
    pub shape: Shape,
    /// Raised, sunk or cut through. Default: [`Kind::Bump`].
    pub kind: Kind,
    /// How far it is raised or sunk, > 0; required unless `kind` is `hole`, which ignores
    /// it (then 0 when not given).
    pub depth: f64,
    /// Its walls. Default: [`Profile::Flat`].
    pub profile: Profile,
    /// Degrees counter-clockwise about the surface normal, from the pattern's first axis.
    /// Default: 0.
    pub rotation: f64,
}

/// One unit the user placed.
#[derive(Clone, Debug, PartialEq)]
pub struct DemonstratedUnit {
    /// Where, in the model's axes and origin (in the file's units until converted).
    pub at: DVec3,
    /// Its own rotation in degrees, added to the element's. Default: 0.
    pub rotation: f64,
    /// Its own scale, > 0, multiplied with the others. Default: 1.
    pub scale: f64,
}

/// The frame demonstrated points are in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Space {
    /// The object's own frame (for a 3MF, before its build transform).
    #[default]
    Object,
    /// The build plate's frame.
    Build,
}

impl Vocabulary for Space {
    const ALL: &'static [(Space, &'static str)] =
        &[(Space::Object, "object"), (Space::Build, "build")];
}

/// A limit on repetitions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// `[n]`: along the first axis.
    Along(u32),
    /// `[n, m]`: along the first and the second axis.
    Grid(u32, u32),
}

/// Which faces a texture covers.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// The semantic region around the first unit; `radius` sets the segmentation radius.
    Auto {
        /// > 0. Default: none, scaled with the demonstrated spacing.
        radius: Option<f64>,
    },
    /// Every face.
    All,
    /// These triangles, by index in file order.
    Faces(Vec<u32>),
    /// The faces within a distance along the surface of the point nearest `center`.
    Within {
        /// A point near the surface.
        center: DVec3,
        /// ≥ 0.
        radius: f64,
    },
    /// Grown from the first unit across edges whose dihedral angle stays under `max_angle`.
    Smooth {
        /// Degrees in `[0, 180]`. Default: 30.
        max_angle: f64,
    },
    /// Brush strokes included in and excluded from a base region ([`PaintRegion`]).
    Paint(PaintRegion),
}

/// Parses and validates the text of a hints file; `path` is where it came from (for errors
/// and for finding `svg` files).
///
/// # Errors
/// Any [`HintsError`] but [`HintsError::Io`] and [`HintsError::ModelUnitsFor3mf`] (which
/// [`Hints::model_unit`] raises once the model's format is known).
pub fn parse(text: &str, path: &Path) -> Result<Hints, HintsError> {
    read::parse(text, path)
}

/// Reads and parses a hints file (a regular file of at most
/// [`FileLimits::DEFAULT`](crate::io::file::FileLimits)'s hints size).
///
/// # Errors
/// [`HintsError::Io`] if it cannot be read, [`HintsError::File`] if it is not a regular file
/// or is too large, else as [`parse`].
pub fn read_path(path: &Path) -> Result<Hints, HintsError> {
    parse(
        &read_text(path, crate::io::file::FileLimits::DEFAULT.hints)?,
        path,
    )
}

/// The text of the hints file at `path`, a regular file of at most `limit` bytes.
///
/// # Errors
/// [`HintsError::Io`] if it cannot be read or is not UTF-8, [`HintsError::File`] if it is not
/// a regular file or is too large.
pub fn read_text(path: &Path, limit: u64) -> Result<String, HintsError> {
    crate::io::file::read_text(path, limit, "a hints file").map_err(HintsError::file)
}

/// Where the value at JSON `pointer` is in the hints `text` read from `path` (the closest
/// enclosing value when the pointer is not in the text), for errors found after parsing; a
/// texture's values are named by [`TexturePointer::pointer`].
pub fn locate(text: &str, path: &Path, pointer: &str) -> Location {
    let position = locate::Locations::scan(text).value(pointer);
    Location {
        path: path.to_owned(),
        pointer: pointer.to_owned(),
        line: position.line,
        column: position.column,
    }
}

/// SHA-256 of a hints text, lowercase hex.
pub fn hash(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The hints file beside a model: `part.stl` → `part.tabby.json`.
pub fn sidecar_path(model: &Path) -> PathBuf {
    model.with_extension("tabby.json")
}

impl Hints {
    /// The unit a model is in: a 3MF's own `stored` unit, else `model_units`, else mm.
    ///
    /// # Errors
    /// [`HintsError::ModelUnitsFor3mf`] if `model_units` is given and the model is a 3MF.
    pub fn model_unit(&self, format: Format, stored: Unit) -> Result<Unit, HintsError> {
        match (format, &self.model_units_at) {
            (Format::ThreeMf, Some(at)) => Err(HintsError::ModelUnitsFor3mf { at: at.clone() }),
            (Format::ThreeMf, None) => Ok(stored),
            _ => Ok(self.model_units.unwrap_or_default().unit()),
        }
    }

    /// The factor that turns a length in the file's units into one in `target`.
    pub fn scale_to(&self, target: Unit) -> f64 {
        self.units.unit().in_mm() / target.in_mm()
    }

    /// These hints with every length and point converted to `target` (and `units` set to
    /// it when it is one a hints file can name). Angles, scales, counts and face indices are
    /// unchanged. Finite by construction: values are bounded by [`MAX_MAGNITUDE`].
    pub fn in_unit(&self, target: Unit) -> Hints {
        let k = self.scale_to(target);
        let mut out = self.clone();
        if let Some((u, _)) = LengthUnit::ALL.iter().find(|(u, _)| u.unit() == target) {
            out.units = *u;
        }
        for t in &mut out.textures {
            t.element.depth *= k;
            t.element.shape = t.element.shape.scaled(k);
            for d in &mut t.demonstration {
                d.at *= k;
            }
            if let Some(s) = &mut t.stroke {
                s.iter_mut().for_each(|p| *p *= k);
            }
            t.region.scale(k);
        }
        out
    }
}

impl Region {
    /// Every length and point multiplied by `k` (a unit conversion).
    fn scale(&mut self, k: f64) {
        match self {
            Region::Auto { radius: Some(r) } => *r *= k,
            Region::Within { center, radius } => {
                *center *= k;
                *radius *= k;
            }
            Region::Paint(paint) => {
                paint.scale(k);
                if let Some(base) = &mut paint.base {
                    base.scale(k);
                }
            }
            _ => {}
        }
    }
}
