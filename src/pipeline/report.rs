//! The report written beside every output (hints.md, "What comes back").

use super::measure::Footprint;
use crate::param::DistortionReport;
use crate::pattern::PatternReport;
use crate::region::RegionReport;
use crate::texture::hole::Hole;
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
    pub kind: &'static str,
    /// `flat`, `dome`, `cone` or `chamfer`.
    pub profile: &'static str,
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
    /// Each unit's footprint on the surface (overlapping units share one).
    pub footprints: Vec<Footprint>,
    /// For `hole`: each hole's wall thickness and depth.
    pub holes: Vec<Hole>,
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
    /// Imprint and extrusion.
    pub texture: f64,
    /// Verification.
    pub verify: f64,
    /// Encoding the output.
    pub write: f64,
}
