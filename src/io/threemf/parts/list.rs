//! The parts of an object as its slicer lists them, so that a texture can go on one part of a
//! multi-part object and the others stay as they are.
//!
//! - **OrcaSlicer / Bambu Studio** (an object whose components the package's
//!   `Metadata/model_settings.config` lists as `<part>`s): each mesh object under the
//!   object's components, in their order, is one part; the `<part>` whose `id` is that mesh
//!   object's id gives its kind (`subtype`) and its name (metadata `name`), as Bambu Studio's
//!   reader (`_generate_volumes_new` in `bbs_3mf.cpp`) takes them. A mesh object without a
//!   `<part>` is a model part, as there.
//! - **PrusaSlicer** (an object of several volumes in `Metadata/Slic3r_PE_model.config`):
//!   each volume's triangles are one part, its kind its `volume_type`.
//! - **Otherwise**: each mesh object under the object (one, for a mesh object) is a model
//!   part named by its `name` attribute.
//!
//! Each part's mesh is in the object's own frame and the start part's unit.

use super::bambu::{self, BAMBU_CONFIG};
use crate::io::threemf::Package;
use crate::io::threemf::model::Content;
use crate::mesh::Mesh;

/// What a part is to the slicer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKind {
    /// A part that is printed.
    Model,
    /// A modifier: a volume with its own settings for what it overlaps, not printed.
    Modifier,
    /// A negative volume, subtracted from the model parts.
    Negative,
    /// A volume where no support is made.
    SupportBlocker,
    /// A volume where support is made.
    SupportEnforcer,
}

impl PartKind {
    /// Each kind with its OrcaSlicer / Bambu Studio `subtype` and its PrusaSlicer
    /// `volume_type`.
    pub const ALL: [(PartKind, &'static str, &'static str); 5] = [
        (PartKind::Model, "normal_part", "ModelPart"),
        (PartKind::Modifier, "modifier_part", "ParameterModifier"),
        (PartKind::Negative, "negative_part", "NegativeVolume"),
        (
            PartKind::SupportBlocker,
            "support_blocker",
            "SupportBlocker",
        ),
        (
            PartKind::SupportEnforcer,
            "support_enforcer",
            "SupportEnforcer",
        ),
    ];

    /// The kind of an OrcaSlicer / Bambu Studio `subtype` or a PrusaSlicer `volume_type`
    /// (a model part when it is missing or unknown, as both readers take it).
    pub fn from_spelling(spelled: Option<&str>) -> PartKind {
        Self::ALL
            .iter()
            .find(|(_, bambu, prusa)| spelled == Some(*bambu) || spelled == Some(*prusa))
            .map_or(PartKind::Model, |k| k.0)
    }

    /// Its OrcaSlicer / Bambu Studio spelling, which messages quote.
    pub fn spelling(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|k| k.0 == self)
            .map_or("normal_part", |k| k.1)
    }
}

/// One part of an object.
#[derive(Clone, Debug)]
pub struct ObjectPart {
    /// Its name, if it has one.
    pub name: Option<String>,
    /// What it is to the slicer.
    pub kind: PartKind,
    /// Its mesh, in the object's frame.
    pub mesh: Mesh,
}

impl Package {
    /// Object `id` of the start part as the parts its slicer lists, `None` if there is no
    /// such object: in an OrcaSlicer / Bambu Studio project each mesh object under its
    /// components, with the kind and name of the `<part>` of that id in
    /// `Metadata/model_settings.config`; in a PrusaSlicer project each volume of its mesh,
    /// of its `volume_type`; otherwise each mesh object under it, a model part. Each mesh is in
    /// the object's frame.
    pub fn slicer_parts(&self, id: u32) -> Option<Vec<ObjectPart>> {
        let def = self.models.get(&self.start)?.object(id)?;
        let parts = self.object_parts(id)?;
        let bambu = match (&def.content, self.entry(BAMBU_CONFIG)) {
            (Content::Components(_), Some(config)) => {
                bambu::part_settings(config, id).unwrap_or_default()
            }
            _ => Vec::new(),
        };
        let prusa: Vec<Option<String>> = match &def.content {
            Content::Mesh(..) if parts.len() > 1 => self
                .prusa_volumes(id)
                .into_iter()
                .map(|v| v.volume_type)
                .collect(),
            _ => Vec::new(),
        };
        Some(
            parts
                .into_iter()
                .enumerate()
                .map(|(k, p)| {
                    let listed = p.id.and_then(|leaf| bambu.iter().find(|s| s.id == leaf));
                    let (name, kind) = match listed {
                        Some(s) => (
                            s.name.clone().or(p.name),
                            PartKind::from_spelling(Some(&s.subtype)),
                        ),
                        None => (
                            p.name,
                            PartKind::from_spelling(prusa.get(k).and_then(|t| t.as_deref())),
                        ),
                    };
                    ObjectPart {
                        name,
                        kind,
                        mesh: p.mesh,
                    }
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_are_read_in_either_spelling_and_default_to_a_model_part() {
        for (kind, bambu, prusa) in PartKind::ALL {
            assert_eq!(PartKind::from_spelling(Some(bambu)), kind);
            assert_eq!(PartKind::from_spelling(Some(prusa)), kind);
            assert_eq!(kind.spelling(), bambu);
        }
        assert_eq!(PartKind::from_spelling(None), PartKind::Model);
        assert_eq!(PartKind::from_spelling(Some("x")), PartKind::Model);
    }
}
