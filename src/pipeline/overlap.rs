//! The rule that footprints of different textures must not overlap: per object, which texture
//! each face of its current mesh belongs to, carried from one texture to the next.
//!
//! After each texture, every face of the object's new mesh is either the texture's own (a
//! moved face or a wall of a relief, or a footprint on the base with `--separate-volume`) or
//! a piece of a face of the mesh before (its origin). A face of the new texture whose origin
//! belonged to an earlier texture means a unit stands on, or cuts into, an earlier one: an
//! error that names both. Holes do not say where their faces come from, so after a hole the
//! object's faces are no longer attributed and later textures on it are not checked.

use super::PipelineError;
use super::stage::TextureJob;
use crate::hints::TexturePointer;
use crate::index::OptIndex;

/// One object's: per face of its current mesh, the texture it belongs to.
#[derive(Clone, Debug, Default)]
pub struct Footprints {
    /// `None` before the first texture on the object, or after a hole.
    owner: Option<Vec<OptIndex>>,
    /// Whether a texture has been applied to the object.
    textured: bool,
}

/// Where the faces of a texture's output mesh come from.
pub struct FaceOrigin {
    /// Per face: the face of the mesh before it is part of, or none for a new face.
    pub origin: Vec<OptIndex>,
    /// Per face: whether it is the texture's own.
    pub mine: Vec<bool>,
}

impl Footprints {
    /// Whether a texture has been applied to the object.
    pub fn textured(&self) -> bool {
        self.textured
    }

    /// Per face of the object's current mesh, the texture it belongs to (if any), or `None`
    /// when nothing is attributed.
    pub fn owner(&self) -> Option<&[OptIndex]> {
        self.owner.as_deref()
    }

    /// Records `job`'s texture, whose output faces come from `faces` (`None` for a hole).
    ///
    /// # Errors
    /// [`PipelineError::Overlap`] when one of its faces comes from an earlier texture's.
    pub fn add(
        &mut self,
        job: &TextureJob,
        faces: Option<&FaceOrigin>,
    ) -> Result<(), PipelineError> {
        let first = !self.textured;
        self.textured = true;
        let before = self.owner.take();
        let Some(faces) = faces else {
            return Ok(());
        };
        if !first && before.is_none() {
            // After a hole nothing is attributed any more.
            return Ok(());
        }
        let earlier = |o: OptIndex| match (&before, o.index()) {
            (Some(list), Some(o)) => list[o],
            _ => OptIndex::NONE,
        };
        let mut owner = Vec::with_capacity(faces.origin.len());
        for (&o, &mine) in faces.origin.iter().zip(&faces.mine) {
            let old = earlier(o);
            if mine {
                if let Some(old) = old.get() {
                    return Err(PipelineError::Overlap {
                        at: job.located.at(job.index, TexturePointer::Demonstration),
                        message: format!(
                            "on object {}, the units of texture {} overlap the footprints of texture {old}",
                            job.label, job.index
                        ),
                    });
                }
                owner.push(OptIndex::some(job.index as u32));
            } else {
                owner.push(old);
            }
        }
        self.owner = Some(owner);
        Ok(())
    }
}
