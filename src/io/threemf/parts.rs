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
//!   triangles in turn, and its one `<volume>` in the config becomes one `<volume>` per part
//!   with its `firstid`/`lastid` and its `name`. The first keeps every other setting of the old
//!   volume; the others copy them too (its matrix, type and extruder) except the `source_*`
//!   entries, which tie a volume to the file it was loaded from. PrusaSlicer (2.5) reads a
//!   components object as separate objects, each dropped to the bed on its own, so in its
//!   projects this layout is the one that keeps the parts together.
//!
//! An object whose geometry already lives in components (the layout of OrcaSlicer and Bambu
//! Studio projects, whose model settings list the parts too) is refused: which settings a new
//! part should get there is the slicer's to say.

use super::flatten;
use super::model::{Content, ObjectDef};
use super::project::{PRUSA_CONFIG, set_attribute};
use super::writer;
use super::xml;
use super::{ObjectType, Package, ThreeMfError};
use crate::io::Object;
use crate::mesh::Mesh;
use quick_xml::events::Event;
use std::ops::Range;

/// How [`Package::replace_with_parts`] writes an object's parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartsLayout {
    /// A components object placing one new mesh object per part.
    Components,
    /// One mesh with one PrusaSlicer volume per part.
    PrusaVolumes,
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
        /// One range per part.
        triangles: Vec<[usize; 2]>,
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

/// A part written as a PrusaSlicer volume: its name, first and last triangle.
#[derive(Clone, Debug)]
pub(crate) struct Volume {
    /// Its name.
    pub name: String,
    /// Its first triangle in the object's mesh.
    pub first: usize,
    /// Its last triangle.
    pub last: usize,
}

/// A start-part object replaced by parts, for write-back.
#[derive(Clone, Debug)]
pub(crate) enum Separation {
    /// New mesh objects, placed by the object's components.
    Components(Vec<NewObject>),
    /// Volumes of the object's joined mesh (kept in `replaced`).
    PrusaVolumes(Vec<Volume>),
}

impl Package {
    /// How object `object_id` of the start part would be written as parts: as components
    /// placing new mesh objects, or, in a PrusaSlicer project (which loads components as
    /// separate objects), as volumes of its one mesh in `Metadata/Slic3r_PE_model.config`.
    ///
    /// # Errors
    /// [`ThreeMfError::CannotReplace`] when there is no such object, when its geometry lives in
    /// components, or when it is a PrusaSlicer object without exactly one volume.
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
            return Err(cannot(
                "its geometry lives in components (as OrcaSlicer and Bambu Studio store objects); \
                 it can be written as parts only when it holds its mesh itself"
                    .into(),
            ));
        }
        let Some(config) = self.entry(PRUSA_CONFIG) else {
            return Ok(PartsLayout::Components);
        };
        match super::project::prusa_volumes(config, object_id)? {
            1 => Ok(PartsLayout::PrusaVolumes),
            0 => Err(cannot(format!("{PRUSA_CONFIG} lists no volume of it"))),
            n => Err(cannot(format!(
                "its PrusaSlicer object has {n} volumes; which new triangle is whose is unknown"
            ))),
        }
    }

    /// Replaces the geometry of object `object_id` of the start part by `parts` (each given
    /// in that object's own frame and the start part's unit, named by its `name`), in the
    /// layout [`Package::parts_layout`] gives.
    ///
    /// # Errors
    /// Those of [`Package::parts_layout`]; [`ThreeMfError::UnwritableMesh`] for a part that is
    /// not a valid 3MF mesh; [`ThreeMfError::CannotReplace`] for no parts, or an object
    /// already replaced.
    pub fn replace_with_parts(
        &mut self,
        object_id: u32,
        parts: &[Object],
    ) -> Result<PartsPlacement, ThreeMfError> {
        let layout = self.parts_layout(object_id)?;
        let cannot = |reason: &str| ThreeMfError::CannotReplace {
            object: object_id,
            reason: reason.to_owned(),
        };
        if parts.is_empty() {
            return Err(cannot("no parts were given"));
        }
        let key = (self.start.clone(), object_id);
        if self.separated.contains_key(&object_id) || self.replaced.contains_key(&key) {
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
                let mut joined = Mesh::default();
                let mut volumes = Vec::with_capacity(parts.len());
                for (k, p) in parts.iter().enumerate() {
                    let first = joined.triangles.len();
                    joined.append(&p.mesh);
                    volumes.push(Volume {
                        name: p.name.clone().unwrap_or_else(|| format!("part {}", k + 1)),
                        first,
                        last: joined.triangles.len() - 1,
                    });
                }
                let triangles = volumes.iter().map(|v| [v.first, v.last]).collect();
                self.replaced.insert(key.clone(), joined);
                self.replaced_roots.insert(object_id, key);
                self.separated
                    .insert(object_id, Separation::PrusaVolumes(volumes));
                Ok(PartsPlacement::PrusaVolumes { triangles })
            }
        }
    }

    /// The lowest id above every resource of the start part and every part made so far.
    fn next_id(&self) -> u32 {
        let taken = self
            .models
            .get(&self.start)
            .and_then(|m| m.resource_ids.iter().max().copied())
            .unwrap_or(0);
        let made = self
            .separated
            .values()
            .filter_map(|s| match s {
                Separation::Components(parts) => parts.iter().map(|p| p.id).max(),
                Separation::PrusaVolumes(_) => None,
            })
            .max()
            .unwrap_or(0);
        taken.max(made) + 1
    }

    /// Object `id` of the start part as the parts a slicer sees: each mesh object under it,
    /// or, for a mesh object that PrusaSlicer's config splits into several volumes, each
    /// volume's triangles. Each is in the object's frame and the start part's unit, with its
    /// own name and (for mesh objects) id. `None` if there is no such object.
    pub fn object_parts(&self, id: u32) -> Option<Vec<Object>> {
        let parts = flatten::object_parts(self, id)?;
        let volumes = match (&parts[..], self.entry(PRUSA_CONFIG)) {
            ([one], Some(config)) if one.id == Some(id) => {
                prusa_volume_ranges(config, id).unwrap_or_default()
            }
            _ => Vec::new(),
        };
        if volumes.len() < 2 {
            return Some(parts);
        }
        let mesh = &parts[0].mesh;
        let n = mesh.triangles.len();
        if volumes.iter().any(|v| v.1 > v.2 || v.2 >= n) {
            return Some(parts);
        }
        Some(
            volumes
                .into_iter()
                .map(|(name, first, last)| {
                    let mut index = vec![u32::MAX; mesh.positions.len()];
                    let mut part = Mesh::default();
                    for t in &mesh.triangles[first..=last] {
                        let t = t.map(|v| {
                            let slot = &mut index[v as usize];
                            if *slot == u32::MAX {
                                *slot = part.positions.len() as u32;
                                part.positions.push(mesh.positions[v as usize]);
                            }
                            *slot
                        });
                        part.triangles.push(t);
                    }
                    Object {
                        name,
                        id: None,
                        mesh: part,
                    }
                })
                .collect(),
        )
    }
}

/// The whitespace before byte `at` on its line, if only whitespace precedes it there.
fn indent_at(text: &str, at: usize) -> &str {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    if before.chars().all(char::is_whitespace) {
        before
    } else {
        ""
    }
}

/// `tag` without its unprefixed attribute `name`, and that attribute's text (` name="…"`).
fn take_attribute(tag: &str, name: &str) -> (String, Option<String>) {
    let b = tag.as_bytes();
    let mut from = 0;
    while let Some(i) = tag[from..].find(name).map(|i| i + from) {
        from = i + name.len();
        if i == 0 || !b[i - 1].is_ascii_whitespace() {
            continue;
        }
        let mut j = i + name.len();
        while j < b.len() && b[j].is_ascii_whitespace() {
            j += 1;
        }
        if b.get(j) != Some(&b'=') {
            continue;
        }
        j += 1;
        while j < b.len() && b[j].is_ascii_whitespace() {
            j += 1;
        }
        let Some(&quote) = b.get(j) else { break };
        if quote != b'"' && quote != b'\'' {
            break;
        }
        let Some(end) = tag[j + 1..].find(quote as char).map(|e| e + j + 2) else {
            break;
        };
        let mut start = i;
        while start > 0 && b[start - 1].is_ascii_whitespace() {
            start -= 1;
        }
        let attribute = format!(" {}", &tag[i..end]);
        return (format!("{}{}", &tag[..start], &tag[end..]), Some(attribute));
    }
    (tag.to_owned(), None)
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

/// PrusaSlicer's model config with the one `<volume>` of each object in `objects` (its id
/// and its parts' names, first and last triangles) made into one volume per part.
pub(crate) fn split_volumes(
    config: &[u8],
    objects: &[(u32, &[Volume])],
) -> Result<Vec<u8>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    let mut object: Option<u32> = None;
    let mut depth = 0usize;
    // The volume being read: its object, where it starts, and its depth.
    let mut open: Option<(u32, usize, usize)> = None;
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| xml::xml_error(PRUSA_CONFIG, text, reader.error_position(), e))?;
        let after = reader.buffer_position() as usize;
        let local = |e: &quick_xml::events::BytesStart| e.local_name().as_ref().to_owned();
        let id_of = |e: &quick_xml::events::BytesStart| {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == "id")
                .and_then(|a| a.value.trim().parse::<u32>().ok())
        };
        match event {
            Event::Start(ref e) => {
                depth += 1;
                if local(e) == "object" {
                    object = id_of(e);
                } else if local(e) == "volume"
                    && let Some(id) = object
                    && open.is_none()
                    && objects.iter().any(|(o, _)| *o == id)
                {
                    open = Some((id, before, depth));
                }
            }
            Event::Empty(ref e) => {
                if local(e) == "volume"
                    && let Some(id) = object
                    && open.is_none()
                    && let Some((_, parts)) = objects.iter().find(|(o, _)| *o == id)
                {
                    edits.push((before..after, volumes_text(text, before..after, parts)));
                }
            }
            Event::End(ref e) => {
                if let Some((id, start, d)) = open
                    && d == depth
                {
                    if let Some((_, parts)) = objects.iter().find(|(o, _)| *o == id) {
                        edits.push((start..after, volumes_text(text, start..after, parts)));
                    }
                    open = None;
                }
                if e.local_name().as_ref() == "object" {
                    object = None;
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut out = text.to_owned();
    for (range, replacement) in edits.into_iter().rev() {
        out.replace_range(range, &replacement);
    }
    let mut bytes = config[..xt.bom].to_vec();
    bytes.extend_from_slice(out.as_bytes());
    Ok(bytes)
}

/// The volumes PrusaSlicer's config gives object `id`: name, first and last triangle.
fn prusa_volume_ranges(
    config: &[u8],
    id: u32,
) -> Result<Vec<(Option<String>, usize, usize)>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let mut reader = xml::reader(xt.text);
    let mut in_object = false;
    let mut out: Vec<(Option<String>, usize, usize)> = Vec::new();
    let mut in_volume = false;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| xml::xml_error(PRUSA_CONFIG, xt.text, reader.error_position(), e))?;
        let attribute = |e: &quick_xml::events::BytesStart, name: &str| {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == name)
                .and_then(|a| xml::unescape(a.value.trim()))
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                match e.local_name().as_ref() {
                    "object" if !empty => {
                        in_object = attribute(e, "id").and_then(|v| v.parse().ok()) == Some(id);
                    }
                    "volume" if in_object => {
                        let at = |name| attribute(e, name).and_then(|v| v.parse::<usize>().ok());
                        if let (Some(first), Some(last)) = (at("firstid"), at("lastid")) {
                            out.push((None, first, last));
                            in_volume = !empty;
                        }
                    }
                    "metadata" if in_volume => {
                        if attribute(e, "key").as_deref() == Some("name")
                            && let Some(last) = out.last_mut()
                        {
                            last.0 = attribute(e, "value");
                        }
                    }
                    _ => {}
                }
            }
            Event::End(ref e) => match e.local_name().as_ref() {
                "volume" => in_volume = false,
                "object" => in_object = false,
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

/// The `<volume>` element at `range` of `text` repeated once per part.
fn volumes_text(text: &str, range: Range<usize>, parts: &[Volume]) -> String {
    let element = &text[range.clone()];
    let indent = indent_at(text, range.start);
    let tag_end = element.find('>').map_or(element.len(), |i| i + 1);
    let mut out = Vec::with_capacity(parts.len());
    for (k, Volume { name, first, last }) in parts.iter().enumerate() {
        let mut tag = element[..tag_end].to_owned();
        for (attribute, value) in [("firstid", first), ("lastid", last)] {
            if let Some(t) = set_attribute(&tag, attribute, &value.to_string()) {
                tag = t;
            }
        }
        let body = volume_body(&element[tag_end..], name, k > 0, indent);
        out.push(format!("{tag}{body}"));
    }
    out.join(&format!("\n{indent}"))
}

/// A volume's children with its `name` metadata set to `name` (added when missing), and the
/// `source_*` metadata dropped when `copy`.
fn volume_body(body: &str, name: &str, copy: bool, indent: &str) -> String {
    let escaped = xml::escape(name);
    let mut out = String::with_capacity(body.len());
    let mut named = false;
    let mut rest = body;
    while let Some(i) = rest.find("<metadata") {
        let Some(len) = rest[i..].find('>').map(|e| e + 1) else {
            break;
        };
        let tag = &rest[i..i + len];
        let key = attribute_value(tag, "key");
        let mut keep = tag.to_owned();
        if key.as_deref() == Some("name") {
            named = true;
            keep = set_attribute(tag, "value", &escaped).unwrap_or(keep);
        }
        if copy && key.as_deref().is_some_and(|k| k.starts_with("source_")) {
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
    if named || body.is_empty() {
        return out;
    }
    format!("\n{indent} <metadata type=\"volume\" key=\"name\" value=\"{escaped}\"/>{out}")
}

/// The value of attribute `name` in a start tag's text.
fn attribute_value(tag: &str, name: &str) -> Option<String> {
    let b = tag.as_bytes();
    let mut from = 0;
    while let Some(i) = tag[from..].find(name).map(|i| i + from) {
        from = i + name.len();
        if i == 0 || !b[i - 1].is_ascii_whitespace() {
            continue;
        }
        let rest = tag[i + name.len()..].trim_start();
        let Some(rest) = rest.strip_prefix('=') else {
            continue;
        };
        let rest = rest.trim_start();
        let quote = rest.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let end = rest[1..].find(quote)?;
        return xml::unescape(&rest[1..1 + end]);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn volume(name: &str, first: usize, last: usize) -> Volume {
        Volume {
            name: name.to_owned(),
            first,
            last,
        }
    }

    #[test]
    fn take_attribute_removes_it_with_its_space() {
        let (t, a) = take_attribute(r#"<object id="3" pid = '7' pindex="0">"#, "pid");
        assert_eq!(t, r#"<object id="3" pindex="0">"#);
        assert_eq!(a.as_deref(), Some(" pid = '7'"));
        let (t, a) = take_attribute(r#"<object id="3">"#, "pid");
        assert_eq!((t.as_str(), a), (r#"<object id="3">"#, None));
    }

    #[test]
    fn a_volume_becomes_one_per_part_and_copies_drop_their_source() {
        let config = "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"11\">\n   \
                      <metadata type=\"volume\" key=\"name\" value=\"cube\"/>\n   \
                      <metadata type=\"volume\" key=\"source_file\" value=\"cube.stl\"/>\n  \
                      </volume>\n </object>\n</config>\n";
        let parts = [volume("cube base", 0, 9), volume("cube texture", 10, 19)];
        let out = split_volumes(config.as_bytes(), &[(1, &parts)]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert_eq!(
            out,
            "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"9\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"cube base\"/>\n   \
             <metadata type=\"volume\" key=\"source_file\" value=\"cube.stl\"/>\n  \
             </volume>\n  <volume firstid=\"10\" lastid=\"19\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"cube texture\"/>\n  \
             </volume>\n </object>\n</config>\n"
        );
    }

    #[test]
    fn a_volume_without_a_name_gets_one() {
        let config = "<config><object id=\"2\"><volume firstid=\"0\" lastid=\"3\">\
                      <mesh edges_fixed=\"0\"/></volume></object></config>";
        let parts = [volume("a", 0, 1), volume("b", 2, 3)];
        let out = split_volumes(config.as_bytes(), &[(2, &parts)]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert!(out.contains("<volume firstid=\"2\" lastid=\"3\">\n <metadata type=\"volume\" key=\"name\" value=\"b\"/><mesh"), "{out}");
        assert_eq!(out.matches("<volume ").count(), 2);
    }
}
