//! `--separate-volume`: what it can write (checked before any work), the names of an object's
//! two parts, and the parts in the report. Each
//! object's texture part grows as its textures are applied (`ObjectJob::texture_part`).
//!
//! Every texture on an object stands on the object's base: a later texture's region is found
//! on the base (with the earlier footprints imprinted), not on the earlier bumps, and its bumps
//! join the one texture part. A later footprint that overlaps an earlier one would put one
//! bump inside another; [`super::overlap`] refuses it, in either mode.

use super::model::{self, Target};
use super::report::{PartReport, Verification};
use super::{HintsText, MeshVerdict, PipelineError};
use crate::hints::{self, TexturePointer};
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
            PartsPlacement::PrusaVolumes {
                first_volume,
                triangles,
            } => {
                part.prusa_volume = Some(first_volume + i);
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

/// Refuses, before any work, what `--separate-volume` cannot write: a texture that is not a
/// bump, and a 3MF object whose package cannot hold its parts.
pub fn check_separable(
    hints: &hints::Hints,
    source: &model::Source,
    targets: &[model::Target],
    assignment: &[usize],
    located: &HintsText,
) -> Result<(), PipelineError> {
    for (i, t) in hints.textures.iter().enumerate() {
        if t.element.kind != hints::Kind::Bump {
            let kind = if t.element.kind == hints::Kind::Hole {
                "a hole"
            } else {
                "an emboss"
            };
            return Err(PipelineError::SeparateVolume {
                at: Some(located.at(i, TexturePointer::Kind)),
                message: format!(
                    "texture {i} is {kind}, which removes material from the object instead of \
                     adding it, so there is no texture part to write; only bumps can be a part \
                     of their own"
                ),
            });
        }
    }
    if let model::Source::ThreeMf(package) = source {
        for &k in assignment {
            if let Some(id) = targets[k].id {
                package
                    .parts_layout(id)
                    .map_err(|e| PipelineError::SeparateVolume {
                        at: None,
                        message: format!("object {}: {e}", targets[k].label),
                    })?;
            }
        }
    }
    Ok(())
}

/// Refuses, before any work, a texture extruder that the output cannot carry: without
/// `--separate-volume` there is no texture part, and only a slicer project has settings per
/// part.
pub fn check_extruder_holdable(
    extruder: std::num::NonZeroU32,
    separate_volume: bool,
    source: &model::Source,
    targets: &[model::Target],
    assignment: &[usize],
) -> Result<(), PipelineError> {
    let refuse = |message: String| Err(PipelineError::SeparateVolume { at: None, message });
    if !separate_volume {
        return refuse(format!(
            "texture extruder {extruder} was asked for without --separate-volume, so there is \
             no texture part for it to print"
        ));
    }
    let model::Source::ThreeMf(package) = source else {
        return refuse(format!(
            "texture extruder {extruder}: an STL or OBJ model becomes a plain 3MF, which has no \
             slicer settings to say which extruder prints a part; load the model in the slicer, \
             save it as a project (3MF) and texture that, or leave the extruder out and assign \
             it in the slicer"
        ));
    };
    for &k in assignment {
        let Some(id) = targets[k].id else { continue };
        let layout = package
            .parts_layout(id)
            .map_err(|e| PipelineError::SeparateVolume {
                at: None,
                message: format!("object {}: {e}", targets[k].label),
            })?;
        if !layout.holds_extruders() {
            return refuse(format!(
                "texture extruder {extruder}: object {} is in a plain 3MF, which has no slicer \
                 settings to say which extruder prints a part; save the model as a project \
                 from the slicer and texture that, or leave the extruder out",
                targets[k].label
            ));
        }
    }
    Ok(())
}
