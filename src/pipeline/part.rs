//! Which part of an object the textures go on.
//!
//! A slicer project's object may be made of parts: model parts, modifiers, negative volumes,
//! support blockers and enforcers ([`crate::io::threemf::PartKind`]). A texture goes on one
//! model part: the one the hints' `part` names (its name, or its index from 0 among the
//! object's parts), or the object's only model part. Every texture on one object goes on the
//! same part; the other parts are written back as they were.
//!
//! # Errors
//!
//! [`PipelineError::Object`] at the texture's `part` (or the texture) for a part that does not
//! exist, a name two parts share, a part that is not a model part, no `part` where the object
//! has several model parts (the message lists every part), and two textures on one object
//! naming different parts.

use super::model::{Source, Target};
use super::{HintsText, PipelineError};
use crate::hints::{PartRef, TexturePointer};
use crate::io::threemf::PartKind;

/// The parts of `target` as a message lists them: `0 "name" (normal_part), …`.
fn list(target: &Target) -> String {
    target
        .parts
        .iter()
        .enumerate()
        .map(|(k, p)| match &p.name {
            Some(n) => format!("{k} {n:?} ({})", p.kind.spelling()),
            None => format!("{k} ({})", p.kind.spelling()),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The index of the part of `target` that texture `texture` (asking for `wanted`) goes on.
pub fn pick_part(
    target: &Target,
    wanted: Option<&PartRef>,
    located: &HintsText,
    texture: usize,
) -> Result<usize, PipelineError> {
    if target.parts.len() <= 1 && wanted.is_none() {
        return Ok(0);
    }
    let label = &target.label;
    let found = match wanted {
        None => the_model_part(target),
        Some(PartRef::Index(k)) if *k >= target.parts.len().max(1) => Err((
            TexturePointer::Part,
            format!(
                "object {label} has no part {k}; it has {}",
                parts_or_one(target)
            ),
        )),
        Some(PartRef::Index(k)) => Ok(*k),
        Some(PartRef::Name(name)) => the_part_named(target, name),
    };
    let found = found.and_then(|k| match target.parts.get(k) {
        Some(p) if p.kind != PartKind::Model => Err((
            TexturePointer::Part,
            format!(
                "part {k} of object {label} is a {}, which is not printed; only a model part \
                 (normal_part) can be textured. Its parts: {}",
                p.kind.spelling(),
                list(target)
            ),
        )),
        _ => Ok(k),
    });
    found.map_err(|(pointer, message)| PipelineError::Object {
        at: located.at(texture, pointer),
        message,
    })
}

/// Where a part choice went wrong in the hints, and what to say.
type PartMiss = (TexturePointer, String);

/// The only model part of `target`, when no part is named.
fn the_model_part(target: &Target) -> Result<usize, PartMiss> {
    let models: Vec<usize> = (0..target.parts.len())
        .filter(|&k| target.parts[k].kind == PartKind::Model)
        .collect();
    match models[..] {
        [k] => Ok(k),
        _ => Err((
            TexturePointer::Texture,
            format!(
                "object {} has {} model parts; say which with \"part\" (its name or index): {}",
                target.label,
                models.len(),
                list(target)
            ),
        )),
    }
}

/// The one part of `target` called `name`.
fn the_part_named(target: &Target, name: &str) -> Result<usize, PartMiss> {
    let label = &target.label;
    let named: Vec<usize> = (0..target.parts.len())
        .filter(|&k| target.parts[k].name.as_deref() == Some(name))
        .collect();
    match named[..] {
        [k] => Ok(k),
        [] => Err((
            TexturePointer::Part,
            format!(
                "object {label} has no part named {name:?}; it has {}",
                parts_or_one(target)
            ),
        )),
        _ => Err((
            TexturePointer::Part,
            format!(
                "object {label} has {} parts named {name:?}; name it by its index: {}",
                named.len(),
                list(target)
            ),
        )),
    }
}

/// The parts of `target` for a message, or "one part" when it is not made of parts.
fn parts_or_one(target: &Target) -> String {
    if target.parts.len() > 1 {
        list(target)
    } else {
        "one part, 0".to_owned()
    }
}

/// Refuses a texture whose part differs from the one an earlier texture on the same object
/// chose.
pub fn same_part(
    target: &Target,
    earlier: usize,
    now: usize,
    located: &HintsText,
    texture: usize,
) -> Result<(), PipelineError> {
    if earlier == now {
        return Ok(());
    }
    Err(PipelineError::Object {
        at: located.at(texture, TexturePointer::Part),
        message: format!(
            "texture {texture} goes on part {now} of object {}, an earlier texture on part \
             {earlier}; every texture on one object goes on the same part",
            target.label
        ),
    })
}

/// Refuses, before any work, a part of `target` that its package cannot write back alone (a
/// PrusaSlicer object whose volumes do not cover its triangles in order, say).
pub fn check_writable(
    source: &Source,
    target: &Target,
    located: &HintsText,
    texture: usize,
) -> Result<(), PipelineError> {
    let (Source::ThreeMf(package), Some(id)) = (source, target.id) else {
        return Ok(());
    };
    if target.parts.len() < 2 {
        return Ok(());
    }
    package
        .parts_layout(id)
        .map(|_| ())
        .map_err(|e| PipelineError::Unsupported {
            at: located.at(texture, TexturePointer::Texture),
            message: format!(
                "object {} is made of {} parts, and one of them cannot be textured alone: {e}",
                target.label,
                target.parts.len()
            ),
        })
}

/// Makes each object made of parts that a texture goes on hold the chosen part's mesh.
pub fn take_parts(targets: &mut [Target]) {
    for target in targets.iter_mut() {
        if let (Some(k), 2..) = (target.part, target.parts.len())
            && let Some(p) = target.parts.get(k)
        {
            target.mesh = p.mesh.clone();
        }
    }
}
