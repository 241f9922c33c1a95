//! Write-back of an object as several parts (a textured base and its texture, say), in the
//! layout the package's own slicer reads as parts of one object.
//!
//! - **Components** (3MF core §4.2): the object keeps its id, name and build items, and its
//!   `<mesh>` becomes `<components>` that place one new mesh object per part, inserted just
//!   before it (a component may only refer to an object defined earlier). The new objects take
//!   the object's `type` and its `pid`/`pindex` (which a components object may not carry), and
//!   ids above every resource id of the start part. This is how Bambu Studio and OrcaSlicer
//!   store the parts of one object, and what core readers such as lib3mf see as one object.
//! - **PrusaSlicer volumes**: in a PrusaSlicer project (a start part with
//!   `Metadata/Slic3r_PE_model.config`) the object stays one mesh holding every part's
//!   triangles in turn, and the `<volume>` replaced (its only one, or the one chosen of an
//!   object of several, [`volumes`]) becomes one `<volume>` per part with its
//!   `firstid`/`lastid` and its `name`; the object's other volumes keep their triangles and
//!   settings, their ranges moved. The first keeps every other setting of the old
//!   volume; the others copy them too (its matrix, type and extruder) except the `source_*`
//!   entries, which tie a volume to the file it was loaded from. PrusaSlicer (2.5) reads a
//!   components object as separate objects, each dropped to the bed on its own, so in its
//!   projects this layout is the one that keeps the parts together.
//!
//! - **OrcaSlicer / Bambu Studio parts** ([`bambu`]): in their projects an object is a
//!   components object placing one mesh object of `3D/Objects/*.model` per part, listed as
//!   `<part>`s in `Metadata/model_settings.config`. An object of one part keeps it as the
//!   base, and each new part is a copy of it: a mesh object beside the base's, a component
//!   beside its component, and a `normal_part` beside its `<part>` with its settings.
//!
//! A part may carry [`PartSettings`]: its extruder is written where the layout can hold one,
//! the volume config key `extruder` of a PrusaSlicer project or the part metadata `extruder`
//! of an OrcaSlicer / Bambu Studio one (the part it was copied from keeps its own). A plain
//! package has no slicer config to say it in, and refuses one.
//!
//! Any other object whose geometry lives in components is refused: which settings a new part
//! should get there is not known.

use super::flatten;
use super::model::{Content, ObjectDef};
use super::project::PRUSA_CONFIG;
use super::writer;
use super::xml;
use super::{ObjectType, Package, ThreeMfError};
use crate::io::Object;
use crate::mesh::Mesh;
use std::num::NonZeroU32;
use std::ops::Range;

pub(crate) mod bambu;
mod list;
mod prusa;
mod volumes;

pub use list::{ObjectPart, PartKind};

use bambu::BambuSeparation;
pub(crate) use prusa::split_volumes;
use prusa::{PrusaVolume, prusa_volume_ranges};
pub(crate) use volumes::{VolumeEdit, element_ranges, mesh_text};

/// How [`Package::replace_with_parts`] writes an object's parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartsLayout {
    /// A components object placing one new mesh object per part.
    Components,
    /// One mesh with one PrusaSlicer volume per part.
    PrusaVolumes,
    /// OrcaSlicer / Bambu Studio parts: a mesh object per part placed by the object's
    /// components, each listed in `Metadata/model_settings.config`.
    BambuParts,
}

impl PartsLayout {
    /// Whether a part written in this layout can be given its own extruder.
    pub fn holds_extruders(self) -> bool {
        match self {
            PartsLayout::Components => false,
            PartsLayout::PrusaVolumes | PartsLayout::BambuParts => true,
        }
    }
}

/// The slicer settings of one new part, written where its layout can hold them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PartSettings {
    /// The extruder that prints it, counted from 1 as slicers show them; `None` leaves it as
    /// the part it was copied from has it (for the first part, as the object had it).
    /// Default: `None`.
    pub extruder: Option<NonZeroU32>,
}

impl PartSettings {
    /// The defaults, as documented on each field.
    pub const DEFAULT: PartSettings = PartSettings { extruder: None };
}

/// Where [`Package::replace_with_parts`] put each part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PartsPlacement {
    /// The ids of the parts' new mesh objects, in the parts' order.
    Components {
        /// One id per part.
        ids: Vec<u32>,
    },
    /// The first and last triangle of each part's volume in the object's mesh.
    PrusaVolumes {
        /// The index of the first part's volume among the object's volumes; the others
        /// follow it.
        first_volume: usize,
        /// One range per part.
        triangles: Vec<[usize; 2]>,
    },
    /// The ids of the parts' mesh objects in OrcaSlicer / Bambu Studio's layout (the base's
    /// first), which are also their `<part>` ids in the model settings.
    BambuParts {
        /// One id per part.
        ids: Vec<u32>,
    },
}

/// A part written as a mesh object of its own.
#[derive(Clone, Debug)]
pub(crate) struct NewObject {
    /// Its new id in the start part.
    pub id: u32,
    /// Its name.
    pub name: Option<String>,
    /// Its mesh, in the frame of the object it is a part of.
    pub mesh: Mesh,
}

/// A part written as a PrusaSlicer volume: its name, first and last triangle, extruder.
#[derive(Clone, Debug)]
pub(crate) struct Volume {
    /// Its name; `None` keeps the one of the volume it was made from.
    pub name: Option<String>,
    /// Its first triangle in the object's mesh.
    pub first: usize,
    /// Its last triangle.
    pub last: usize,
    /// Its extruder, when set; otherwise the one of the volume it copies.
    pub extruder: Option<NonZeroU32>,
}

/// A start-part object replaced by parts, for write-back.
#[derive(Clone, Debug)]
pub(crate) enum Separation {
    /// New mesh objects, placed by the object's components.
    Components(Vec<NewObject>),
    /// A volume of a PrusaSlicer object replaced by volumes (the object's joined mesh kept in
    /// `replaced`).
    PrusaVolumes(VolumeEdit),
    /// OrcaSlicer / Bambu Studio parts beside the base (whose mesh is kept in `replaced`).
    BambuParts(BambuSeparation),
}

impl Package {
    /// How object `object_id` of the start part would be written as parts: as components
    /// placing new mesh objects, or, in a PrusaSlicer project (which loads components as
    /// separate objects), as volumes of its one mesh in `Metadata/Slic3r_PE_model.config`.
    ///
    /// # Errors
    /// [`ThreeMfError::CannotReplace`] when there is no such object, when its geometry lives in
    /// components without OrcaSlicer / Bambu Studio parts, or when it is a PrusaSlicer object
    /// whose volumes do not cover its triangles in order.
    pub fn parts_layout(&self, object_id: u32) -> Result<PartsLayout, ThreeMfError> {
        let cannot = |reason: String| ThreeMfError::CannotReplace {
            object: object_id,
            reason,
        };
        let start = &self.start;
        let Some(def) = self.models.get(start).and_then(|m| m.object(object_id)) else {
            return Err(cannot(format!("{start} has no such object")));
        };
        if let Content::Components(_) = def.content {
            return self.bambu_layout(object_id).map_err(cannot);
        }
        let Some(config) = self.entry(PRUSA_CONFIG) else {
            return Ok(PartsLayout::Components);
        };
        let Content::Mesh(mesh, _) = &def.content else {
            return Err(cannot("its geometry lives in components".into()));
        };
        volumes::volumes_of(config, object_id, mesh.triangles.len())?.map_err(cannot)?;
        Ok(PartsLayout::PrusaVolumes)
    }

    /// Replaces the geometry of object `object_id` of the start part by `parts` (each given
    /// in that object's own frame and the start part's unit, named by its `name`), in the
    /// layout [`Package::parts_layout`] gives. `settings[k]` are part `k`'s slicer settings
    /// (missing ones are [`PartSettings::DEFAULT`]).
    ///
    /// # Errors
    /// See [`Package::replace_part_with_parts`].
    pub fn replace_with_parts(
        &mut self,
        object_id: u32,
        parts: &[Object],
        settings: &[PartSettings],
    ) -> Result<PartsPlacement, ThreeMfError> {
        self.replace_part_with_parts(object_id, 0, parts, settings)
    }

    /// [`Package::replace_with_parts`] for the object's part `part` (an index into
    /// [`Package::slicer_parts`]): the first of `parts` replaces it, the others go beside it,
    /// and every other part of the object stays as it was. An OrcaSlicer / Bambu Studio
    /// object or a PrusaSlicer object of several volumes can have several parts here; any
    /// other object has one, part 0.
    ///
    /// # Errors
    /// Those of [`Package::parts_layout`]; [`ThreeMfError::UnwritableMesh`] for a part that is
    /// not a valid 3MF mesh; [`ThreeMfError::CannotReplace`] for no parts, more settings than
    /// parts, an extruder in a layout that cannot hold one, no such part, or an object already
    /// replaced.
    pub fn replace_part_with_parts(
        &mut self,
        object_id: u32,
        part: usize,
        parts: &[Object],
        settings: &[PartSettings],
    ) -> Result<PartsPlacement, ThreeMfError> {
        let layout = self.parts_layout(object_id)?;
        let cannot = |reason: &str| ThreeMfError::CannotReplace {
            object: object_id,
            reason: reason.to_owned(),
        };
        if parts.is_empty() {
            return Err(cannot("no parts were given"));
        }
        if settings.len() > parts.len() {
            return Err(cannot("more part settings were given than parts"));
        }
        if !layout.holds_extruders() && settings.iter().any(|s| s.extruder.is_some()) {
            return Err(cannot(
                "a plain 3MF has no slicer config to say which extruder prints a part; \
                 export the model as a project from the slicer first",
            ));
        }
        if layout == PartsLayout::Components && part != 0 {
            return Err(cannot("it has one part, part 0"));
        }
        let setting = |k: usize| settings.get(k).copied().unwrap_or_default();
        let key = (self.start.clone(), object_id);
        if self.separated.contains_key(&object_id)
            || self.replaced.contains_key(&key)
            || self.replaced_roots.contains_key(&object_id)
        {
            return Err(cannot("it was replaced already"));
        }
        for p in parts {
            writer::check_mesh(&p.mesh, object_id)?;
        }
        match layout {
            PartsLayout::Components => {
                let made: Vec<NewObject> = (self.next_id()..)
                    .zip(parts)
                    .map(|(id, p)| NewObject {
                        id,
                        name: p.name.clone(),
                        mesh: p.mesh.clone(),
                    })
                    .collect();
                let ids = made.iter().map(|m| m.id).collect();
                self.separated
                    .insert(object_id, Separation::Components(made));
                Ok(PartsPlacement::Components { ids })
            }
            PartsLayout::PrusaVolumes => {
                let volume_settings = parts
                    .iter()
                    .enumerate()
                    .map(|(k, p)| {
                        let name = p.name.clone().unwrap_or_else(|| format!("part {}", k + 1));
                        (Some(name), setting(k).extruder)
                    })
                    .collect();
                let meshes = parts.iter().map(|p| p.mesh.clone()).collect();
                let triangles = self.edit_volumes(object_id, part, meshes, volume_settings)?;
                Ok(PartsPlacement::PrusaVolumes {
                    first_volume: part,
                    triangles,
                })
            }
            PartsLayout::BambuParts => self.add_bambu_parts(object_id, part, parts, settings),
        }
    }

    /// The lowest id above every resource of every model part and every part made so far
    /// (OrcaSlicer / Bambu Studio number their objects across the model parts).
    fn next_id(&self) -> u32 {
        let taken = self
            .models
            .values()
            .filter_map(|m| m.resource_ids.iter().max().copied())
            .max()
            .unwrap_or(0);
        let made = self
            .separated
            .values()
            .filter_map(|s| match s {
                Separation::Components(parts) => parts.iter().map(|p| p.id).max(),
                Separation::PrusaVolumes(_) => None,
                Separation::BambuParts(b) => b.parts.iter().map(|p| p.id).max(),
            })
            .max()
            .unwrap_or(0);
        taken.max(made) + 1
    }

    /// The volumes PrusaSlicer's config gives object `id` (none without the config), as
    /// they will be written: after the edit of its volumes, if there is one.
    pub(crate) fn prusa_volumes(&self, id: u32) -> Vec<PrusaVolume> {
        match (self.separated.get(&id), self.entry(PRUSA_CONFIG)) {
            (Some(Separation::PrusaVolumes(edit)), _) => edit.volumes_after(),
            (_, Some(config)) => prusa_volume_ranges(config, id).unwrap_or_default(),
            _ => Vec::new(),
        }
    }

    /// Object `id` of the start part as the parts a slicer sees: each mesh object under it,
    /// or, for a mesh object that PrusaSlicer's config splits into several volumes, each
    /// volume's triangles. Each is in the object's frame and the start part's unit, with its
    /// own name and (for mesh objects) id. `None` if there is no such object.
    pub fn object_parts(&self, id: u32) -> Option<Vec<Object>> {
        let parts = flatten::object_parts(self, id)?;
        let volumes = match &parts[..] {
            [one] if one.id == Some(id) => self.prusa_volumes(id),
            _ => Vec::new(),
        };
        if volumes.len() < 2 {
            return Some(parts);
        }
        let mesh = &parts[0].mesh;
        let n = mesh.triangles.len();
        if volumes.iter().any(|v| v.first > v.last || v.last >= n) {
            return Some(parts);
        }
        Some(
            volumes
                .into_iter()
                .map(
                    |PrusaVolume {
                         name, first, last, ..
                     }| {
                        Object {
                            name,
                            id: None,
                            mesh: mesh.sub_mesh(first..=last).0,
                        }
                    },
                )
                .collect(),
        )
    }
}

/// The whitespace before byte `at` on its line, if only whitespace precedes it there.
pub(crate) fn indent_at(text: &str, at: usize) -> &str {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    if before.chars().all(char::is_whitespace) {
        before
    } else {
        ""
    }
}

/// What the `<metadata>` children of a part's settings become (PrusaSlicer's `<volume>`,
/// Bambu Studio's `<part>`).
pub(crate) struct Settings<'a> {
    /// The part's name (metadata `name`), or `None` to keep the one it has.
    pub name: Option<&'a str>,
    /// Its extruder (metadata `extruder`), when set.
    pub extruder: Option<NonZeroU32>,
    /// Whether the settings are a copy for a new part: the `source_*` metadata, which tie a
    /// part to the file it was loaded from, are then dropped.
    pub copy: bool,
    /// The attributes an added `<metadata>` starts with (`type="volume" ` in PrusaSlicer's
    /// config, nothing in Bambu Studio's).
    pub type_attribute: &'a str,
}

/// A part's children (`body`, the text between its start and end tags) with its `name`
/// metadata set to the part's name and its `extruder` metadata to the part's extruder when it
/// has one (each added when missing), and the `source_*` metadata dropped from a copy.
pub(crate) fn settings_body(body: &str, settings: &Settings, indent: &str) -> String {
    let mut wanted: Vec<(&str, String)> = Vec::new();
    if let Some(name) = settings.name {
        wanted.push(("name", xml::escape(name)));
    }
    if let Some(e) = settings.extruder {
        wanted.push(("extruder", e.to_string()));
    }
    // Added entries are indented as the first one there, or one space deeper than the part.
    let child_indent = match body.find("<metadata").map(|i| indent_at(body, i)) {
        Some(child) if !child.is_empty() => child.to_owned(),
        _ => format!("{indent} "),
    };
    let mut found = vec![false; wanted.len()];
    let mut out = String::with_capacity(body.len());
    let mut rest = body;
    while let Some(i) = rest.find("<metadata") {
        let Some(len) = rest[i..].find('>').map(|e| e + 1) else {
            break;
        };
        let tag = &rest[i..i + len];
        let key = attribute_value(tag, "key");
        let mut keep = tag.to_owned();
        if let Some(w) = wanted.iter().position(|(k, _)| key.as_deref() == Some(*k)) {
            found[w] = true;
            keep = super::project::set_attribute(tag, "value", &wanted[w].1).unwrap_or(keep);
        }
        if settings.copy && key.as_deref().is_some_and(|k| k.starts_with("source_")) {
            // Drop the tag and the line it stood on.
            let line = rest[..i].trim_end_matches([' ', '\t']);
            out.push_str(line.strip_suffix('\n').unwrap_or(line));
        } else {
            out.push_str(&rest[..i]);
            out.push_str(&keep);
        }
        rest = &rest[i + len..];
    }
    out.push_str(rest);
    let added: String = wanted
        .iter()
        .zip(&found)
        .filter(|(_, found)| !**found)
        .map(|((key, value), _)| {
            format!(
                "\n{child_indent}<metadata {}key=\"{key}\" value=\"{value}\"/>",
                settings.type_attribute
            )
        })
        .collect();
    format!("{added}{out}")
}

/// The value of attribute `name` in a start tag's text.
pub(crate) fn attribute_value(tag: &str, name: &str) -> Option<String> {
    let (_, value) = super::project::find_attribute(tag, name)?;
    xml::unescape(&tag[value])
}

/// `tag` without its unprefixed attribute `name`, and that attribute's text (` name="…"`).
pub(crate) fn take_attribute(tag: &str, name: &str) -> (String, Option<String>) {
    let Some((i, value)) = super::project::find_attribute(tag, name) else {
        return (tag.to_owned(), None);
    };
    // Through the closing quote, and from the whitespace before the name.
    let end = value.end + 1;
    let start = tag[..i].trim_end().len();
    let attribute = format!(" {}", &tag[i..end]);
    (format!("{}{}", &tag[..start], &tag[end..]), Some(attribute))
}

fn type_name(kind: ObjectType) -> &'static str {
    match kind {
        ObjectType::Model => "model",
        ObjectType::Support => "support",
        ObjectType::SolidSupport => "solidsupport",
        ObjectType::Surface => "surface",
        ObjectType::Other => "other",
    }
}

/// The edits to the start part's text that turn object `def` into components placing `parts`:
/// the new mesh objects inserted before it, its start tag without `pid`/`pindex`, and its
/// `<mesh>` replaced by `<components>`.
pub(crate) fn components_edits(
    text: &str,
    def: &ObjectDef,
    parts: &[NewObject],
) -> Vec<(Range<usize>, Vec<u8>)> {
    let Content::Mesh(_, span) = &def.content else {
        return Vec::new();
    };
    let tag = &text[def.tag.clone()];
    let (tag, pid) = take_attribute(tag, "pid");
    let (tag, pindex) = take_attribute(&tag, "pindex");
    let properties = format!("{}{}", pid.unwrap_or_default(), pindex.unwrap_or_default());
    let indent = indent_at(text, def.tag.start);
    let inner = format!("{indent} ");
    let mut objects = Vec::new();
    for NewObject { id, name, mesh } in parts {
        let name = name
            .as_ref()
            .map(|n| format!(" name=\"{}\"", xml::escape(n)))
            .unwrap_or_default();
        objects.extend_from_slice(
            format!(
                "<object id=\"{id}\" type=\"{}\"{name}{properties}>\n{inner}",
                type_name(def.kind)
            )
            .as_bytes(),
        );
        objects.extend_from_slice(&writer::mesh_xml(mesh, 1.0, &inner));
        objects.extend_from_slice(format!("\n{indent}</object>\n{indent}").as_bytes());
    }
    let mesh_indent = indent_at(text, span.start);
    let mut components = String::from("<components>\n");
    for NewObject { id, .. } in parts {
        components.push_str(&format!("{mesh_indent} <component objectid=\"{id}\"/>\n"));
    }
    components.push_str(&format!("{mesh_indent}</components>"));
    vec![
        (def.tag.start..def.tag.start, objects),
        (def.tag.clone(), tag.into_bytes()),
        (span.clone(), components.into_bytes()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn take_attribute_removes_it_with_its_space() {
        let (t, a) = take_attribute(r#"<object id="3" pid = '7' pindex="0">"#, "pid");
        assert_eq!(t, r#"<object id="3" pindex="0">"#);
        assert_eq!(a.as_deref(), Some(" pid = '7'"));
        let (t, a) = take_attribute(r#"<object id="3">"#, "pid");
        assert_eq!((t.as_str(), a), (r#"<object id="3">"#, None));
    }
}
