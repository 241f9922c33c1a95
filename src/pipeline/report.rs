//! The report written beside every output (hints.md, "What comes back").

use super::measure::Footprint;
use crate::param::DistortionReport;
use crate::pattern::PatternReport;
use crate::region::RegionReport;
use crate::texture::hole::Hole;
use crate::vocab::{Kind, Profile};
use serde::Serialize;

/// Everything a run tells its user.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// `tabby` and its version.
    pub tool: Tool,
    /// The model read.
    pub model: String,
    /// The hints file and the SHA-256 of its text.
    pub hints: HintsSource,
    /// One entry per texture, in the hints' order.
    pub textures: Vec<TextureReport>,
    /// One entry per object that was textured.
    pub verification: Vec<Verification>,
    /// The size of the 3MF written, in bytes.
    pub bytes: usize,
    /// Printability warnings and anything else worth a look.
    pub warnings: Vec<String>,
    /// Seconds spent per stage, summed over textures.
    pub timings: Timings,
}

/// The program that wrote the report.
#[derive(Clone, Debug, Serialize)]
pub struct Tool {
    /// `tabby`.
    pub name: &'static str,
    /// The crate version.
    pub version: &'static str,
}

impl Tool {
    /// This build.
    pub const THIS: Tool = Tool {
        name: "tabby",
        version: env!("CARGO_PKG_VERSION"),
    };
}

/// Where the hints came from.
#[derive(Clone, Debug, Serialize)]
pub struct HintsSource {
    /// The file.
    pub path: String,
    /// SHA-256 of its text, lowercase hex.
    pub sha256: String,
}

/// What one texture became.
#[derive(Clone, Debug, Serialize)]
pub struct TextureReport {
    /// Its index in the hints' `textures`.
    pub index: usize,
    /// The object it went on: its name, or its id.
    pub object: String,
    /// `bump`, `emboss` or `hole`.
    pub kind: Kind,
    /// `flat`, `dome`, `cone` or `chamfer`.
    pub profile: Profile,
    /// The depth used, in the model's unit.
    pub depth: f64,
    /// The inferred pattern: its kind and why, axes, spacing, snap, units placed and dropped.
    pub pattern: PatternReport,
    /// The region.
    pub region: RegionReport,
    /// How the region was flattened.
    pub chart: DistortionReport,
    /// How far each demonstrated point was from the surface, in the model's unit.
    pub demonstration_offsets: Vec<f64>,
    /// Every unit placed, in the pattern's order (the order `footprints` count units in).
    pub units: Vec<UnitReport>,
    /// Each unit's footprint on the surface (overlapping units share one).
    pub footprints: Vec<Footprint>,
    /// For `hole`: each hole's wall thickness and depth.
    pub holes: Vec<Hole>,
    /// The generated units that could not be made and were left out (a texture that is not
    /// `strict`), by their numbers in `units`.
    pub dropped: Vec<DroppedUnit>,
}

/// A generated unit left out because it could not be made (see `pipeline::dropped`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DroppedUnit {
    /// Its number in the texture's `units` (from 0).
    pub unit: usize,
    /// Its centre on the surface, in the object's frame and the model's unit.
    pub center: [f64; 3],
    /// Why it could not be made.
    pub reason: String,
}

/// One unit placed by the pattern.
#[derive(Clone, Debug, Serialize)]
pub struct UnitReport {
    /// Its centre in the region's chart (UV, in the model's unit: the chart is near-isometric).
    pub uv: [f64; 2],
    /// Its rotation in degrees, counter-clockwise seen from outside, from the pattern's first
    /// step (`pattern.steps[0]`, or `pattern.first_axis` when there are no steps): the
    /// element's rotation plus the unit's own and the progression's.
    pub rotation: f64,
    /// Its scale (the element's size times this).
    pub scale: f64,
    /// The demonstrated unit it is (from 0), if it is one.
    pub demonstrated: Option<usize>,
}

/// One part of an object written with `--separate-volume`.
#[derive(Clone, Debug, Serialize)]
pub struct PartReport {
    /// `base` (the object, the units' footprints imprinted on it) or `texture` (the bumps,
    /// each closed by its footprint on the base).
    pub role: &'static str,
    /// Its name in the 3MF.
    pub name: String,
    /// The id of its mesh object in the 3MF, when the object is written as components (also
    /// its `<part>` id in an OrcaSlicer / Bambu Studio project).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object_id: Option<u32>,
    /// Its index among the PrusaSlicer volumes of the object, when written as volumes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prusa_volume: Option<usize>,
    /// Its first and last triangle in the object's mesh, when written as volumes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangle_range: Option<[usize; 2]>,
    /// The extruder tabby assigned it in the slicer project (`--texture-extruder`); absent
    /// when the part keeps the settings it had or copied.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extruder: Option<std::num::NonZeroU32>,
    /// Its triangles.
    pub triangles: usize,
    /// Its enclosed volume, in the model's unit cubed.
    pub volume: f64,
    /// Its connected components (the texture: one per bump, or per merged group of bumps).
    pub components: usize,
}

/// The verdict on one output mesh.
#[derive(Clone, Debug, Serialize)]
pub struct Verification {
    /// The object.
    pub object: String,
    /// The checkers that passed it: ours, then Manifold's.
    pub checkers: Vec<String>,
    /// Closed, manifold, consistently oriented, no new self-intersection.
    pub ok: bool,
    /// Triangles in the result.
    pub triangles: usize,
    /// Triangles in the input object.
    pub triangles_before: usize,
    /// The triangles the texture added, per unit made on the object (none without units).
    pub triangles_per_unit: Option<f64>,
    /// The enclosed volume before and after, in the model's unit cubed.
    pub volume_before: f64,
    /// See `volume_before`.
    pub volume_after: f64,
    /// Intersecting face pairs before and after (the input's own are reported, not blamed).
    pub self_intersections_before: usize,
    /// See `self_intersections_before`.
    pub self_intersections_after: usize,
    /// What is wrong, if anything.
    pub errors: Vec<String>,
    /// With `--separate-volume`: how the parts are stored (`components`,
    /// `prusa_volumes` or `bambu_parts`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<&'static str>,
    /// With `--separate-volume`: the object's parts, each verified on its own; the figures
    /// above are their sums.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PartReport>,
}

/// Seconds per stage.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Reading and welding the model.
    pub load: f64,
    /// Finding regions.
    pub region: f64,
    /// Charting (ARAP).
    pub chart: f64,
    /// Placing the units in the chart (the pattern).
    pub pattern: f64,
    /// Laying each unit's outline at its true size (its own map of the surface).
    pub true_size: f64,
    /// Imprint and extrusion.
    pub texture: f64,
    /// Verification.
    pub verify: f64,
    /// Encoding the output.
    pub write: f64,
}
