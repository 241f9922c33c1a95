//! The JSON Schema of hints v1, as `tabby schema` prints it.
//!
//! The schema is derived (schemars) from the types below, which mirror the *file's* structure
//! one to one; they are used for nothing else, so the library's own types stay free to be
//! convenient. The names of the vocabulary (units, kinds, profiles, spaces, patterns, edges)
//! come from their spelling tables ([`Vocabulary::ALL`]), the same the reader parses with. Every object schema is closed (`additionalProperties: false`) and then opened
//! to `$schema` and keys matching `^x-` by [`json_schema`], exactly as the reader is.
//! The tests check the two agree: every example file the tests read is valid under the
//! schema, and files the reader refuses for an unknown key are refused by the schema too.
//!
//! The schema cannot say everything the reader checks: relations between values (a star's
//! `inner` below its `outer`, a rect's `corner_radius` at most half its shorter side, holes
//! inside their outer ring, `pattern: "stroke"` needing a `stroke`) are checked by the reader
//! only.

#![allow(dead_code)] // The mirror types are only ever described, never built.

use super::{Edge, Kind, LengthUnit, Pattern, Profile, Space};
use crate::vocab::{ImageOutline, Vocabulary};
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde_json::{Value, json};
use std::borrow::Cow;

/// Declares `$mirror`, whose schema is a string spelled as one of `$vocab`'s table, named
/// `$mirror` in the schema's `$defs`, with an optional description.
macro_rules! spelled_by {
    ($mirror:ident, $vocab:ty $(, $doc:literal)?) => {
        struct $mirror;

        impl JsonSchema for $mirror {
            fn schema_name() -> Cow<'static, str> {
                stringify!($mirror).into()
            }

            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                names_schema(<$vocab>::ALL, None $(.or(Some($doc)))?)
            }
        }
    };
}

/// A string schema whose values are the spellings of `table`.
fn names_schema<T>(table: &[(T, &str)], description: Option<&str>) -> Schema {
    let names: Vec<&str> = table.iter().map(|(_, n)| *n).collect();
    let mut schema = serde_json::Map::new();
    schema.insert("type".into(), json!("string"));
    schema.insert("enum".into(), json!(names));
    if let Some(d) = description {
        schema.insert("description".into(), json!(d));
    }
    Schema::from(schema)
}

spelled_by!(UnitName, LengthUnit, "A length unit.");
spelled_by!(KindName, Kind);
spelled_by!(ProfileName, Profile);
spelled_by!(SpaceName, Space);
spelled_by!(PatternName, Pattern);
spelled_by!(EdgeName, Edge);
spelled_by!(
    OutlineName,
    ImageOutline,
    "An image unit's outline: \"auto\" (the pixels with non-zero alpha, else the non-black ones) or \"rect\" (the whole image)."
);

/// Hints for tabby: how a texture unit looks and where the user demonstrated it.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "tabby hints, version 1")]
struct HintsFile {
    /// The format version: 1.
    #[schemars(range(min = 1, max = 1))]
    version: u32,
    /// Units of every length and point in this file. Default: "mm".
    units: Option<UnitName>,
    /// The unit of an STL or OBJ model (a 3MF states its own; giving this for a 3MF is an
    /// error). Default: "mm".
    model_units: Option<UnitName>,
    /// The textures, applied in order.
    #[schemars(length(min = 1))]
    textures: Vec<TextureFile>,
}

/// One texture.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
struct TextureFile {
    /// Which object of a multi-object model: its name, or its 3MF id. Default: the only one.
    object: Option<ObjectName>,
    /// Which part of an object made of parts (a slicer project's object with a modifier,
    /// say): its name, or its index from 0. Default: the object's only model part.
    part: Option<PartName>,
    /// What one unit looks like.
    element: ElementFile,
    /// The units the user placed, at least one.
    #[schemars(length(min = 1))]
    demonstration: Vec<UnitFile>,
    /// The frame of `at`, `stroke` and `within.center`: the object's own, or the build
    /// plate's. Default: "object".
    space: Option<SpaceName>,
    /// A polyline the units follow.
    #[schemars(length(min = 2))]
    stroke: Option<Vec<[f64; 3]>>,
    /// How the demonstration continues. Default: "auto".
    pattern: Option<PatternName>,
    /// At most how many units along the first axis (and the second, for a grid), counting
    /// the demonstrated ones. Default: fill the region.
    #[schemars(length(min = 1, max = 2))]
    count: Option<Vec<Positive>>,
    /// Which faces the texture covers. Default: "auto".
    region: Option<RegionFile>,
    /// What happens at the region's border. Default: "whole".
    edge: Option<EdgeName>,
    /// Fail the job when a generated unit cannot be made (it would collide with the
    /// surroundings, cross a wall at the region's border, or break the solid) instead of
    /// dropping it and listing it in the report. Default: false.
    strict: Option<bool>,
}

/// An integer ≥ 1.
#[derive(JsonSchema)]
#[schemars(transparent)]
struct Positive(#[schemars(range(min = 1))] u32);

/// An object's name or id.
#[derive(JsonSchema)]
#[serde(untagged)]
enum ObjectName {
    Name(#[schemars(length(min = 1))] String),
    Id(u32),
}

/// A part's name or index.
#[derive(JsonSchema)]
#[serde(untagged)]
enum PartName {
    Name(#[schemars(length(min = 1))] String),
    Index(u32),
}

/// The unit's shape and how it meets the surface.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
struct ElementFile {
    /// The outline.
    shape: ShapeFile,
    /// Raised, sunk, or cut through. Default: "bump".
    kind: Option<KindName>,
    /// How far it is raised or sunk, > 0. Required for "bump" and "emboss".
    #[schemars(extend("exclusiveMinimum" = 0))]
    depth: Option<f64>,
    /// The walls. Default: "flat".
    profile: Option<ProfileName>,
    /// Degrees counter-clockwise about the normal, from the pattern's first axis. Default: 0.
    rotation: Option<f64>,
}

/// A unit outline, in length units around its origin.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum ShapeFile {
    /// A disc.
    Circle {
        #[schemars(extend("exclusiveMinimum" = 0))]
        diameter: f64,
    },
    /// A rectangle, optionally with rounded corners.
    Rect {
        #[schemars(extend("exclusiveMinimum" = 0))]
        width: f64,
        #[schemars(extend("exclusiveMinimum" = 0))]
        height: f64,
        /// At most half the shorter side. Default: 0.
        #[schemars(range(min = 0))]
        corner_radius: Option<f64>,
    },
    /// A regular polygon; `diameter` is circumscribed, a vertex lies on the first axis.
    Polygon {
        #[schemars(range(min = 3, max = 100000))]
        sides: u32,
        #[schemars(extend("exclusiveMinimum" = 0))]
        diameter: f64,
    },
    /// A star; `outer` and `inner` are circumscribed diameters, `inner` < `outer`.
    Star {
        #[schemars(range(min = 3, max = 50000))]
        points: u32,
        #[schemars(extend("exclusiveMinimum" = 0))]
        outer: f64,
        #[schemars(extend("exclusiveMinimum" = 0))]
        inner: f64,
    },
    /// A simple polygon, outer ring counter-clockwise, with optional holes.
    Points {
        #[schemars(length(min = 3))]
        outer: Vec<[f64; 2]>,
        holes: Option<Vec<Ring>>,
    },
    /// The filled area of an SVG drawing, scaled to `width`.
    Svg {
        /// Relative to the hints file.
        #[schemars(length(min = 1))]
        file: String,
        #[schemars(extend("exclusiveMinimum" = 0))]
        width: f64,
    },
    /// A gray PNG height map (8 or 16 bits, optionally with alpha, at most 4096 pixels a
    /// side): its gray level times `depth` is the height (`bump` raises, `emboss` sinks),
    /// interpolated bilinearly between pixel centres. The image's centre is the unit's
    /// origin, its columns run along the first axis and its top row lies towards the second,
    /// seen from outside the surface. Its outline is where the height can be non-zero: the
    /// pixels with a non-zero alpha, else the non-black ones, or every pixel with
    /// `"outline": "rect"`; the height falls to zero half a pixel beyond them.
    Image {
        /// Relative to the hints file.
        #[schemars(length(min = 1))]
        file: String,
        /// The image's width once placed.
        #[schemars(extend("exclusiveMinimum" = 0))]
        width: f64,
        /// Its height once placed. Default: from the aspect ratio.
        #[schemars(extend("exclusiveMinimum" = 0))]
        height: Option<f64>,
        /// Which pixels make the outline. Default: "auto".
        outline: Option<OutlineName>,
        /// With `"pattern": "fill"` only: the width over which the height fades from zero at
        /// the region's border to the image's (a smoothstep), so the border never moves.
        /// Default: 1 mm.
        #[schemars(extend("exclusiveMinimum" = 0))]
        fade: Option<f64>,
    },
}

/// A ring of at least three points.
#[derive(JsonSchema)]
#[schemars(transparent)]
struct Ring(#[schemars(length(min = 3))] Vec<[f64; 2]>);

/// A demonstrated unit.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
struct UnitFile {
    /// Where, in the model's axes and origin.
    at: [f64; 3],
    /// Its own rotation, degrees, added to the element's. Default: 0.
    rotation: Option<f64>,
    /// Its own scale, > 0. Default: 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    scale: Option<f64>,
}

/// A region: "auto", "all", or one of the objects.
#[derive(JsonSchema)]
#[serde(untagged)]
enum RegionFile {
    Named(RegionName),
    Detailed(RegionDetailed),
}

#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
enum RegionName {
    /// The semantic region around the first unit.
    Auto,
    /// Every face.
    All,
}

#[derive(JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum RegionDetailed {
    /// The semantic region, with a segmentation radius.
    Auto {
        #[schemars(extend("exclusiveMinimum" = 0))]
        radius: Option<f64>,
    },
    /// Triangle indices in file order.
    Faces(#[schemars(length(min = 1))] Vec<u32>),
    /// Faces within `radius` along the surface of the point nearest `center`.
    Within {
        center: [f64; 3],
        #[schemars(range(min = 0))]
        radius: f64,
    },
    /// Grown across edges whose dihedral angle stays under `max_angle` degrees.
    Smooth {
        /// Default: 30.
        #[schemars(range(min = 0, max = 180))]
        max_angle: Option<f64>,
    },
    /// Brush strokes on the surface: `(base ∪ include) \ exclude`, the piece holding the first
    /// demonstrated unit. A face is painted when any part of it lies within a stroke's radius
    /// (in 3D) of the stroke's path, reached along the surface from the path.
    Paint {
        /// The region the strokes modify, any but "paint". Default: none, only the included
        /// faces (then at least one include stroke is required).
        base: Option<Box<RegionFile>>,
        /// Strokes whose faces join the region. Default: none.
        include: Option<Vec<PaintStrokeFile>>,
        /// Strokes whose faces leave the region. Default: none.
        exclude: Option<Vec<PaintStrokeFile>>,
    },
}

/// One brush stroke: the path of the brush's centre (in the texture's `space` and the file's
/// `units`; points are projected to the nearest surface point) and its radius.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
struct PaintStrokeFile {
    #[schemars(length(min = 1))]
    points: Vec<[f64; 3]>,
    #[schemars(extend("exclusiveMinimum" = 0))]
    radius: f64,
}

/// The JSON Schema (draft 2020-12) of hints v1.
pub fn json_schema() -> Value {
    let mut schema = schemars::schema_for!(HintsFile).to_value();
    open_to_extensions(&mut schema);
    schema
}

/// Lets every closed object schema hold `$schema` and `x-` keys, as the reader does.
fn open_to_extensions(v: &mut Value) {
    match v {
        Value::Object(map) => {
            if map.get("additionalProperties") == Some(&Value::Bool(false)) {
                map.insert("patternProperties".into(), json!({ "^x-": {} }));
                let props = map
                    .entry("properties")
                    .or_insert_with(|| Value::Object(Default::default()));
                if let Value::Object(props) = props {
                    props.insert("$schema".into(), json!({ "type": "string" }));
                }
            }
            map.values_mut().for_each(open_to_extensions);
        }
        Value::Array(items) => items.iter_mut().for_each(open_to_extensions),
        _ => {}
    }
}
