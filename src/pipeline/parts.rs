//! `--separate-volume`: the names of an object's two parts, and the parts in the report. Each
//! object's texture part grows as its textures are applied (`ObjectJob::texture_part`).
//!
//! Every texture on an object stands on the object's base: a later texture's region is found
//! on the base (with the earlier footprints imprinted), not on the earlier bumps, and its bumps
//! join the one texture part. A later footprint that overlaps an earlier one would put one
//! bump inside another; [`super::overlap`] refuses it, in either mode.

use super::MeshVerdict;
use super::model::Target;
use super::report::{PartReport, Verification};
use crate::io::threemf::PartsPlacement;
use std::num::NonZeroU32;

/// The names of an object's two parts in the 3MF: `<name> base` and `<name> texture`, after
/// the name of the part textured when the object is made of parts, else the object's.
pub fn part_names(target: &Target) -> [String; 2] {
    let part = match (target.parts.len(), target.part) {
        (2.., Some(k)) => target.parts.get(k).and_then(|p| p.name.as_ref()),
        _ => None,
    };
    match part.or(target.name.as_ref()) {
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
        extruder: None,
        triangles: verdict.triangles,
        volume: verdict.volume,
        components: verdict.components,
    }
}

/// Records where the parts of `v`'s object went, and the texture part's extruder.
pub fn place(
    v: &mut Verification,
    placement: &PartsPlacement,
    names: &[String; 2],
    texture_extruder: Option<NonZeroU32>,
) {
    for (i, (part, name)) in v.parts.iter_mut().zip(names).enumerate() {
        part.name = name.clone();
        if part.role == "texture" {
            part.extruder = texture_extruder;
        }
        match placement {
            PartsPlacement::Components { ids } | PartsPlacement::BambuParts { ids } => {
                part.object_id = ids.get(i).copied();
            }
            PartsPlacement::PrusaVolumes { triangles } => {
                part.prusa_volume = Some(i);
                part.triangle_range = triangles.get(i).copied();
            }
        }
    }
    v.layout = Some(match placement {
        PartsPlacement::Components { .. } => "components",
        PartsPlacement::PrusaVolumes { .. } => "prusa_volumes",
        PartsPlacement::BambuParts { .. } => "bambu_parts",
    });
}
