//! Parts of an OrcaSlicer / Bambu Studio object, written as their writer lays them out.
//!
//! # The layout
//!
//! Bambu Studio's exporter (`_BBS_3MF_Exporter` in `src/libslic3r/Format/bbs_3mf.cpp`, which
//! OrcaSlicer shares) writes each object of a project as
//!
//! - in the start part, a components object (`_add_object_components_to_stream`) whose
//!   `<component p:path="/3D/Objects/….model" objectid=… transform=…>` children place one mesh
//!   object per part, each component's transform being that part's matrix;
//! - in `3D/Objects/*.model`, those mesh objects (`_add_mesh_to_object_stream`), `type="model"`
//!   for a model part and `"other"` otherwise, each with its own `p:UUID`;
//! - in `Metadata/model_settings.config` (`_add_model_config_file_to_archive`), an
//!   `<object id>` (the components object's id) with its settings as `<metadata key value>`,
//!   and per part a `<part id subtype>` (the mesh object's id; `normal_part`,
//!   `modifier_part`, `negative_part`, `support_blocker`, `support_enforcer`) holding its
//!   `name`, `matrix`, `source_*` and config keys (`extruder` among them) as metadata, and a
//!   `<mesh_stat>`.
//!
//! Its reader (`_BBS_3MF_Importer::_generate_current_object_list` and
//! `_generate_volumes_new`) walks the components object's components to their mesh objects,
//! makes one volume of each, placed by the component's transform, and takes its settings from
//! the `<part>` whose `id` is that mesh object's id (a mesh object without one becomes a model
//! part named after the object); every metadata key that is not a name, type, matrix or source
//! goes into the volume's config, so `extruder` chooses the filament that prints the part.
//!
//! # Method
//!
//! A new part beside an existing one (the base, the object's one mesh) copies it: a mesh
//! object inserted after the base's in the same model part, with the base's start tag (its
//! type, its name and `p:UUID` made its own); a component inserted after the base's, with its
//! transform; and a `<part>` inserted after the base's, with its subtype and settings, its own
//! name and extruder, its face count, and without the `source_*` entries. Everything else keeps
//! its bytes. New `p:UUID`s are derived from the new part's id and model part by SHA-256, so
//! the output is deterministic.
//!
//! Complexity: linear in the size of the edited parts.

use super::{PartSettings, PartsLayout, PartsPlacement, Separation, Settings};
use super::{attribute_value, indent_at, settings_body};
use crate::io::Object;
use crate::io::threemf::Package;
use crate::io::threemf::ThreeMfError;
use crate::io::threemf::flatten;
use crate::io::threemf::model::{Content, ModelPart, ObjectDef};
use crate::io::threemf::project::set_attribute;
use crate::io::threemf::writer;
use crate::io::threemf::xml;
use crate::mesh::Mesh;
use quick_xml::events::Event;
use sha2::{Digest, Sha256};
use std::num::NonZeroU32;
use std::ops::Range;

/// An edit of a part's text: the byte range replaced, and what replaces it.
pub(crate) type Edit = (Range<usize>, Vec<u8>);

/// OrcaSlicer's and Bambu Studio's model settings.
pub(crate) const BAMBU_CONFIG: &str = "Metadata/model_settings.config";

/// One part of an OrcaSlicer / Bambu Studio object written back as parts.
#[derive(Clone, Debug)]
pub(crate) struct BambuPart {
    /// Its mesh object's id.
    pub id: u32,
    /// Its name.
    pub name: String,
    /// Its extruder, when set; otherwise as the base part has it.
    pub extruder: Option<NonZeroU32>,
    /// Its mesh in the base mesh object's frame; `None` for the base, whose new mesh is among
    /// the package's replaced meshes.
    pub mesh: Option<Mesh>,
}

/// An OrcaSlicer / Bambu Studio object whose one part becomes several.
#[derive(Clone, Debug)]
pub(crate) struct BambuSeparation {
    /// The model part holding the base's mesh object.
    pub part: String,
    /// The base's mesh object id.
    pub leaf: u32,
    /// The index of the base's component among the object's components.
    pub component: usize,
    /// The base first, then the new parts.
    pub parts: Vec<BambuPart>,
}

impl Package {
    /// The layout of a components object: OrcaSlicer / Bambu Studio parts when their model
    /// settings list its parts, else why not.
    pub(crate) fn bambu_layout(&self, object_id: u32) -> Result<PartsLayout, String> {
        let Some(config) = self.entry(BAMBU_CONFIG) else {
            return Err("its geometry lives in components and the package has no \
                        OrcaSlicer / Bambu Studio model settings that name its parts; it can be \
                        written as parts only when it holds its mesh itself"
                .into());
        };
        let listed = config_parts(config, object_id).map_err(|e| e.to_string())?;
        if listed.is_empty() {
            return Err(format!("{BAMBU_CONFIG} lists no part of it"));
        }
        Ok(PartsLayout::BambuParts)
    }

    /// [`Package::replace_part_with_parts`] for an OrcaSlicer / Bambu Studio object: the first
    /// of `parts` replaces the mesh of its part `part`, the others become new parts beside it.
    pub(crate) fn add_bambu_parts(
        &mut self,
        object_id: u32,
        part: usize,
        parts: &[Object],
        settings: &[PartSettings],
    ) -> Result<PartsPlacement, ThreeMfError> {
        let cannot = |reason: &str| ThreeMfError::CannotReplace {
            object: object_id,
            reason: reason.to_owned(),
        };
        let start = self.start.clone();
        let leaves = flatten::leaves(self, &start, object_id);
        let Some((key, to_frame)) = leaves.get(part) else {
            return Err(cannot(&format!(
                "it has {} parts, no part {part}",
                leaves.len()
            )));
        };
        let det = to_frame.matrix3.determinant();
        if det.is_nan() || det.abs() <= 1e-12 {
            return Err(cannot("its component transform is singular"));
        }
        let component = match self.models.get(&start).and_then(|m| m.object(object_id)) {
            Some(ObjectDef {
                content: Content::Components(refs),
                ..
            }) => refs
                .iter()
                .position(|r| r.object == key.1 && r.path.as_deref().unwrap_or(&start) == key.0),
            _ => None,
        };
        let Some(component) = component else {
            return Err(cannot(
                "its one mesh is not placed by one of its own components",
            ));
        };
        let inverse = to_frame.inverse();
        let local = |m: &Mesh| m.transformed(|p| inverse.transform_point3(p), det < 0.0);
        let first = self.next_id();
        let made: Vec<BambuPart> = parts
            .iter()
            .enumerate()
            .map(|(k, p)| BambuPart {
                id: if k == 0 { key.1 } else { first + k as u32 - 1 },
                name: p.name.clone().unwrap_or_else(|| format!("part {}", k + 1)),
                extruder: settings.get(k).and_then(|s| s.extruder),
                mesh: (k > 0).then(|| local(&p.mesh)),
            })
            .collect();
        let ids = made.iter().map(|p| p.id).collect();
        self.replaced.insert(key.clone(), local(&parts[0].mesh));
        self.replaced_roots.insert(object_id, key.clone());
        self.separated.insert(
            object_id,
            Separation::BambuParts(BambuSeparation {
                part: key.0.clone(),
                leaf: key.1,
                component,
                parts: made,
            }),
        );
        Ok(PartsPlacement::BambuParts { ids })
    }
}

/// The element that starts at byte `start` of part `part`'s text (a start tag or an empty
/// element): where it ends, and the ranges of the `<component>` elements inside it.
fn scan_element(
    part: &str,
    text: &str,
    start: usize,
) -> Result<(usize, Vec<Range<usize>>), ThreeMfError> {
    let mut reader = xml::reader(text);
    // The depth inside the element, once it has started.
    let mut inside: Option<usize> = None;
    let mut components = Vec::new();
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, part, text)?;
        match (&event, inside) {
            (Event::Start(_), None) if before == start => inside = Some(1),
            (Event::Empty(_), None) if before == start => return Ok((after, components)),
            (Event::Start(e), Some(d)) => {
                if e.local_name().as_ref() == "component" {
                    components.push(before..usize::MAX);
                }
                inside = Some(d + 1);
            }
            (Event::Empty(e), Some(_)) if e.local_name().as_ref() == "component" => {
                components.push(before..after);
            }
            (Event::End(e), Some(d)) => {
                if e.local_name().as_ref() == "component"
                    && let Some(open) = components.last_mut().filter(|r| r.end == usize::MAX)
                {
                    open.end = after;
                }
                if d == 1 {
                    return Ok((after, components));
                }
                inside = Some(d - 1);
            }
            (Event::Eof, _) => {
                return Err(xml::xml_error(
                    part,
                    text,
                    start as u64,
                    "no element ends where one starts here",
                ));
            }
            _ => {}
        }
    }
}

/// A deterministic UUID (version 4 layout) for the new part `id` of model part `part`.
fn new_uuid(part: &str, id: u32, what: &str) -> String {
    let digest = Sha256::digest(format!("tabby {what} {part} {id}").as_bytes());
    let mut b: [u8; 16] = digest[..16].try_into().unwrap_or([0; 16]);
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// `tag` with its `p:UUID` (any prefix) set to `uuid`, when it has one.
fn with_uuid(tag: &str, uuid: &str) -> String {
    let prefixed = tag
        .match_indices(":UUID")
        .filter_map(|(i, _)| {
            let start = tag[..i].rfind(|c: char| c.is_whitespace())? + 1;
            Some(tag[start..i + 5].to_owned())
        })
        .next();
    match prefixed.and_then(|name| set_attribute(tag, &name, uuid)) {
        Some(t) => t,
        None => tag.to_owned(),
    }
}

/// The edits to the base's model part (`text`) that insert each new part's mesh object after
/// the base's.
pub(crate) fn object_edits(
    part: &str,
    text: &str,
    model: &ModelPart,
    s: &BambuSeparation,
) -> Result<Vec<Edit>, ThreeMfError> {
    let Some(def) = model.object(s.leaf) else {
        return Ok(Vec::new());
    };
    let Content::Mesh(_, span) = &def.content else {
        return Ok(Vec::new());
    };
    let (end, _) = scan_element(part, text, def.tag.start)?;
    let indent = indent_at(text, def.tag.start);
    let mesh_indent = indent_at(text, span.start);
    let mut out = Vec::new();
    for p in &s.parts {
        let Some(mesh) = &p.mesh else { continue };
        let mut tag = text[def.tag.clone()].to_owned();
        tag = set_attribute(&tag, "id", &p.id.to_string()).unwrap_or(tag);
        tag = with_uuid(&tag, &new_uuid(part, p.id, "object"));
        if let Some(t) = set_attribute(&tag, "name", &xml::escape(&p.name)) {
            tag = t;
        }
        out.extend_from_slice(format!("\n{indent}{tag}\n{mesh_indent}").as_bytes());
        out.extend_from_slice(&writer::mesh_xml(mesh, 1.0, mesh_indent));
        out.extend_from_slice(format!("\n{indent}</object>").as_bytes());
    }
    Ok(vec![(end..end, out)])
}

/// The edits to the start part (`text`) that insert, after the base's component in object
/// `def`, one copy of it per new part.
pub(crate) fn component_edits(
    part: &str,
    text: &str,
    def: &ObjectDef,
    s: &BambuSeparation,
) -> Result<Vec<Edit>, ThreeMfError> {
    let (_, ranges) = scan_element(part, text, def.tag.start)?;
    let Some(base) = ranges.get(s.component) else {
        return Err(ThreeMfError::CannotReplace {
            object: def.id,
            reason: format!("its component {} was not found in {part}", s.component),
        });
    };
    let element = &text[base.clone()];
    let indent = indent_at(text, base.start);
    let mut out = String::new();
    for p in s.parts.iter().filter(|p| p.mesh.is_some()) {
        let mut copy = set_attribute(element, "objectid", &p.id.to_string())
            .unwrap_or_else(|| element.to_owned());
        copy = with_uuid(&copy, &new_uuid(part, p.id, "component"));
        out.push_str(&format!("\n{indent}{copy}"));
    }
    Ok(vec![(base.end..base.end, out.into_bytes())])
}

/// The ids of the `<part>`s that Bambu Studio's config lists for object `id`.
pub(crate) fn config_parts(config: &[u8], id: u32) -> Result<Vec<u32>, ThreeMfError> {
    let mut out = Vec::new();
    for_each_part(config, id, |part_id, _| out.push(part_id))?;
    Ok(out)
}

/// A `<part>` of an object in Bambu Studio's config.
#[derive(Clone, Debug)]
pub(crate) struct PartSetting {
    /// Its id: the id of its mesh object.
    pub id: u32,
    /// Its `subtype` (`normal_part` when missing).
    pub subtype: String,
    /// Its metadata `name`.
    pub name: Option<String>,
}

/// The `<part>`s that Bambu Studio's config lists for object `id`, in order.
pub(crate) fn part_settings(config: &[u8], id: u32) -> Result<Vec<PartSetting>, ThreeMfError> {
    let xt = xml::utf8(BAMBU_CONFIG, config)?;
    let mut out = Vec::new();
    for_each_part(config, id, |part, range| {
        let element = &xt.text[range];
        let tag_end = element.find('>').map_or(element.len(), |i| i + 1);
        let name = element
            .match_indices("<metadata")
            .filter_map(|(i, _)| {
                let tag = &element[i..i + element[i..].find('>')? + 1];
                (attribute_value(tag, "key").as_deref() == Some("name"))
                    .then(|| attribute_value(tag, "value"))
                    .flatten()
            })
            .next();
        out.push(PartSetting {
            id: part,
            subtype: attribute_value(&element[..tag_end], "subtype")
                .unwrap_or_else(|| "normal_part".to_owned()),
            name,
        });
    })?;
    Ok(out)
}

/// The ids of the mesh objects that Bambu Studio's config lists as parts of object `id` that
/// are not printed (modifiers, negative volumes, support blockers and enforcers). OrcaSlicer
/// writes every mesh object as `type="model"` (core §3.4.3.1), so only the config tells them
/// apart; empty when the package has no such config or it cannot be read.
pub(crate) fn not_printed(package: &Package, id: u32) -> Vec<u32> {
    let Some(config) = package.entry(BAMBU_CONFIG) else {
        return Vec::new();
    };
    part_settings(config, id)
        .unwrap_or_default()
        .into_iter()
        .filter(|s| super::PartKind::from_spelling(Some(&s.subtype)) != super::PartKind::Model)
        .map(|s| s.id)
        .collect()
}

/// The name Bambu Studio's config gives object `id` (its `<object>`'s own metadata `name`,
/// not a part's): OrcaSlicer and Bambu Studio name objects there, not in the model.
pub(crate) fn object_name(config: &[u8], id: u32) -> Option<String> {
    let xt = xml::utf8(BAMBU_CONFIG, config).ok()?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    let mut depth = 0usize;
    let mut in_object: Option<usize> = None;
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, BAMBU_CONFIG, text).ok()?;
        match event {
            Event::Start(ref e) => {
                depth += 1;
                let id_here = attribute_value(&text[before..after], "id")
                    .and_then(|v| v.trim().parse::<u32>().ok());
                if e.local_name().as_ref() == "object" && in_object.is_none() && id_here == Some(id)
                {
                    in_object = Some(depth);
                }
            }
            Event::Empty(ref e)
                if in_object == Some(depth) && e.local_name().as_ref() == "metadata" =>
            {
                let tag = &text[before..after];
                if attribute_value(tag, "key").as_deref() == Some("name") {
                    return attribute_value(tag, "value");
                }
            }
            Event::End(_) => {
                if in_object == Some(depth) {
                    return None;
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => return None,
            _ => {}
        }
    }
}

/// Calls `found(part id, element range)` for each `<part>` of object `id` in the config.
fn for_each_part(
    config: &[u8],
    id: u32,
    mut found: impl FnMut(u32, Range<usize>),
) -> Result<(), ThreeMfError> {
    let xt = xml::utf8(BAMBU_CONFIG, config)?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    let mut depth = 0usize;
    let mut in_object: Option<usize> = None;
    let mut open: Option<(u32, usize)> = None;
    let id_of = |e: &quick_xml::events::BytesStart| {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == "id")
            .and_then(|a| a.value.trim().parse::<u32>().ok())
    };
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, BAMBU_CONFIG, text)?;
        match event {
            Event::Start(ref e) => {
                depth += 1;
                match e.local_name().as_ref() {
                    "object" if in_object.is_none() && id_of(e) == Some(id) => {
                        in_object = Some(depth);
                    }
                    "part" if in_object == Some(depth - 1) => {
                        open = id_of(e).map(|p| (p, before));
                    }
                    _ => {}
                }
            }
            Event::Empty(ref e)
                if e.local_name().as_ref() == "part" && in_object == Some(depth) =>
            {
                if let Some(p) = id_of(e) {
                    found(p, before..after);
                }
            }
            Event::End(ref e) => {
                match e.local_name().as_ref() {
                    "part" if in_object == Some(depth - 1) => {
                        if let Some((p, start)) = open.take() {
                            found(p, start..after);
                        }
                    }
                    "object" if in_object == Some(depth) => in_object = None,
                    _ => {}
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => return Ok(()),
            _ => {}
        }
    }
}

/// Bambu Studio's config with the base's `<part>` of object `object` renamed (and given its
/// extruder, if set), followed by one copy per new part, each with `face_counts[k]` (the
/// triangles of `s.parts[k]`) in its `<mesh_stat>`.
pub(crate) fn config_with_parts(
    config: &[u8],
    object: u32,
    s: &BambuSeparation,
    face_counts: &[usize],
) -> Result<Vec<u8>, ThreeMfError> {
    let mut base: Option<Range<usize>> = None;
    for_each_part(config, object, |id, range| {
        if id == s.leaf && base.is_none() {
            base = Some(range);
        }
    })?;
    let Some(base) = base else {
        return Err(ThreeMfError::CannotReplace {
            object,
            reason: format!("{BAMBU_CONFIG} lists no part {} of it", s.leaf),
        });
    };
    let xt = xml::utf8(BAMBU_CONFIG, config)?;
    let text = xt.text;
    let element = &text[base.clone()];
    let indent = indent_at(text, base.start);
    let tag_end = element.find('>').map_or(element.len(), |i| i + 1);
    let (open_tag, body) = match element[..tag_end].strip_suffix("/>") {
        Some(start) => (
            format!("{}>", start.trim_end()),
            format!("\n{indent}</part>"),
        ),
        None => (element[..tag_end].to_owned(), element[tag_end..].to_owned()),
    };
    let mut out = Vec::with_capacity(s.parts.len());
    for (k, p) in s.parts.iter().enumerate() {
        let tag = set_attribute(&open_tag, "id", &p.id.to_string()).unwrap_or(open_tag.clone());
        let settings = Settings {
            name: Some(&p.name),
            extruder: p.extruder,
            copy: p.mesh.is_some(),
            type_attribute: "",
        };
        let mut body = settings_body(&body, &settings, indent);
        if let Some(&n) = face_counts.get(k)
            && let Some(i) = body.find("<mesh_stat")
            && let Some(len) = body[i..].find('>')
            && let Some(t) = set_attribute(&body[i..=i + len], "face_count", &n.to_string())
        {
            body.replace_range(i..=i + len, &t);
        }
        out.push(format!("{tag}{body}"));
    }
    let joined = out.join(&format!("\n{indent}"));
    Ok(xml::splice(config, &xt, vec![(base, joined)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_uuid_is_a_version_4_layout_and_deterministic() {
        let a = new_uuid("/3D/Objects/object_1.model", 7, "object");
        assert_eq!(a, new_uuid("/3D/Objects/object_1.model", 7, "object"));
        assert_ne!(a, new_uuid("/3D/Objects/object_1.model", 8, "object"));
        assert_eq!(a.len(), 36);
        assert_eq!(&a[14..15], "4");
    }

    #[test]
    fn with_uuid_replaces_the_prefixed_attribute() {
        let tag = r#"<component p:path="/3D/Objects/o.model" objectid="1" p:UUID="x"/>"#;
        assert_eq!(
            with_uuid(tag, "y"),
            r#"<component p:path="/3D/Objects/o.model" objectid="1" p:UUID="y"/>"#
        );
        assert_eq!(with_uuid("<object id=\"1\">", "y"), "<object id=\"1\">");
    }

    #[test]
    fn the_base_part_is_renamed_and_copied_with_its_settings() {
        let config = "<config>\n  <object id=\"2\">\n    <metadata key=\"name\" value=\"cube\"/>\n    \
                      <part id=\"1\" subtype=\"normal_part\">\n      \
                      <metadata key=\"name\" value=\"cube.stl\"/>\n      \
                      <metadata key=\"matrix\" value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>\n      \
                      <metadata key=\"source_file\" value=\"cube.stl\"/>\n      \
                      <mesh_stat face_count=\"12\" edges_fixed=\"0\"/>\n    </part>\n  \
                      </object>\n</config>\n";
        let s = BambuSeparation {
            part: "/3D/Objects/object_1.model".into(),
            leaf: 1,
            component: 0,
            parts: vec![
                BambuPart {
                    id: 1,
                    name: "cube base".into(),
                    extruder: None,
                    mesh: None,
                },
                BambuPart {
                    id: 3,
                    name: "cube texture".into(),
                    extruder: NonZeroU32::new(2),
                    mesh: Some(Mesh::default()),
                },
            ],
        };
        let out = config_with_parts(config.as_bytes(), 2, &s, &[20, 8]).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "<config>\n  <object id=\"2\">\n    <metadata key=\"name\" value=\"cube\"/>\n    \
             <part id=\"1\" subtype=\"normal_part\">\n      \
             <metadata key=\"name\" value=\"cube base\"/>\n      \
             <metadata key=\"matrix\" value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>\n      \
             <metadata key=\"source_file\" value=\"cube.stl\"/>\n      \
             <mesh_stat face_count=\"20\" edges_fixed=\"0\"/>\n    </part>\n    \
             <part id=\"3\" subtype=\"normal_part\">\n      \
             <metadata key=\"extruder\" value=\"2\"/>\n      \
             <metadata key=\"name\" value=\"cube texture\"/>\n      \
             <metadata key=\"matrix\" value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>\n      \
             <mesh_stat face_count=\"8\" edges_fixed=\"0\"/>\n    </part>\n  \
             </object>\n</config>\n"
        );
        assert_eq!(config_parts(config.as_bytes(), 2).unwrap(), vec![1]);
        assert!(config_parts(config.as_bytes(), 1).unwrap().is_empty());
        assert_eq!(object_name(config.as_bytes(), 2).as_deref(), Some("cube"));
        assert_eq!(object_name(config.as_bytes(), 1), None);
    }
}
