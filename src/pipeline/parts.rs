//! `--separate-volume`: each object's texture part as its textures are applied, the check
//! that the footprints of different textures do not overlap, and the parts in the report.
//!
//! Every texture on an object stands on the object's base: a later texture's region is found
//! on the base (with the earlier footprints imprinted), not on the earlier bumps, and its bumps
//! join the one texture part. A later footprint that overlaps an earlier one would put one
//! bump inside another, so it is an error that names both textures.

use super::MeshVerdict;
use super::PipelineError;
use super::model::Target;
use super::report::{PartReport, Verification};
use super::stage::{TextureJob, TexturePart};
use crate::io::threemf::PartsPlacement;
use crate::mesh::Mesh;

/// No texture's footprint.
const NONE: u32 = u32::MAX;

/// The texture parts made so far.
pub struct Separated {
    /// Per object: its bumps so far, every texture's together.
    pub textures: Vec<Option<Mesh>>,
    /// Per object: per face of its current base, the texture whose footprint it is, or
    /// [`NONE`]; `None` before the first texture.
    footprint_of: Vec<Option<Vec<u32>>>,
}

impl Separated {
    /// Nothing separated yet, for a model of `objects` objects.
    pub fn new(objects: usize) -> Separated {
        Separated {
            textures: vec![None; objects],
            footprint_of: vec![None; objects],
        }
    }

    /// Adds the bumps of `job`'s texture, standing on `base` (its object's new base).
    ///
    /// # Errors
    /// [`PipelineError::SeparateVolume`] when its footprints overlap an earlier texture's.
    pub fn add(
        &mut self,
        job: &TextureJob,
        part: TexturePart,
        base: &Mesh,
    ) -> Result<(), PipelineError> {
        let k = job.object;
        debug_assert_eq!(part.base_origin.len(), base.triangles.len());
        let before = self.footprint_of[k].take();
        let earlier = |f: usize| {
            before
                .as_ref()
                .map_or(NONE, |l| l[part.base_origin[f] as usize])
        };
        let mut labels = Vec::with_capacity(base.triangles.len());
        for f in 0..base.triangles.len() {
            let old = earlier(f);
            if part.footprint[f] {
                if old != NONE {
                    return Err(PipelineError::SeparateVolume {
                        at: Some(
                            job.located
                                .at(format!("/textures/{}/demonstration", job.index)),
                        ),
                        message: format!(
                            "on object {}, the units of texture {} overlap the footprints of \
                             texture {old}; every texture stands on the base, so their \
                             footprints must not overlap",
                            job.label, job.index
                        ),
                    });
                }
                labels.push(job.index as u32);
            } else {
                labels.push(old);
            }
        }
        self.footprint_of[k] = Some(labels);
        match &mut self.textures[k] {
            Some(m) => m.append(&part.mesh),
            none => *none = Some(part.mesh),
        }
        Ok(())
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
