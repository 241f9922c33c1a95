//! `--separate-volume`: each object's texture part as its textures are applied, and the parts
//! in the report.
//!
//! Every texture on an object stands on the object's base: a later texture's region is found
//! on the base (with the earlier footprints imprinted), not on the earlier bumps, and its bumps
//! join the one texture part. A later footprint that overlaps an earlier one would put one
//! bump inside another; [`super::overlap`] refuses it, in either mode.

use super::MeshVerdict;
use super::model::Target;
use super::report::{PartReport, Verification};
use super::stage::{TextureJob, TexturePart};
use crate::io::threemf::PartsPlacement;
use crate::mesh::Mesh;

/// The texture parts made so far.
pub struct Separated {
    /// Per object: its bumps so far, every texture's together.
    pub textures: Vec<Option<Mesh>>,
}

impl Separated {
    /// Nothing separated yet, for a model of `objects` objects.
    pub fn new(objects: usize) -> Separated {
        Separated {
            textures: vec![None; objects],
        }
    }

    /// Adds the bumps of `job`'s texture.
    pub fn add(&mut self, job: &TextureJob, part: TexturePart) {
        match &mut self.textures[job.object] {
            Some(m) => m.append(&part.mesh),
            none => *none = Some(part.mesh),
        }
    }
}

/// The names of an object's two parts in the 3MF: `<name> base` and `<name> texture`.
pub fn part_names(target: &Target) -> [String; 2] {
    match &target.name {
        Some(n) => [format!("{n} base"), format!("{n} texture")],
        None => ["base".to_owned(), "texture".to_owned()],
    }
}

/// A part's entry in the report, before it has a place in the 3MF.
pub fn part_report(role: &'static str, verdict: &MeshVerdict) -> PartReport {
    PartReport {
        role,
        name: String::new(),
        object_id: None,
        prusa_volume: None,
        triangle_range: None,
        triangles: verdict.triangles,
        volume: verdict.volume,
        components: verdict.components,
    }
}

/// Records where the parts of `v`'s object went.
pub fn place(v: &mut Verification, placement: &PartsPlacement, names: &[String; 2]) {
    for (i, (part, name)) in v.parts.iter_mut().zip(names).enumerate() {
        part.name = name.clone();
        match placement {
            PartsPlacement::Components { ids } => part.object_id = ids.get(i).copied(),
            PartsPlacement::PrusaVolumes { triangles } => {
                part.prusa_volume = Some(i);
                part.triangle_range = triangles.get(i).copied();
            }
        }
    }
    v.layout = Some(match placement {
        PartsPlacement::Components { .. } => "components",
        PartsPlacement::PrusaVolumes { .. } => "prusa_volumes",
    });
}
