//! Project round-trip: a package read by [`read`](super::read) written back with meshes
//! replaced and everything else as it was.
//!
//! The model XML is not re-serialised: the new `<mesh>` element is spliced into the byte range
//! the old one took, so every other object, attribute, unknown element, comment and whitespace
//! stays byte for byte. Every other zip entry is copied raw from the original archive: its
//! compressed bytes, CRC, compression method, timestamp and extra fields are the original
//! ones. The rewritten entries (spliced model parts, updated slicer configs) keep their
//! compression method and timestamp.
//!
//! Slicer metadata that counts the replaced mesh's triangles is updated:
//! - PrusaSlicer, `Metadata/Slic3r_PE_model.config`: `<object id>` → `<volume firstid lastid>`
//!   ranges into the object's triangles. An object with one volume gets `0..n-1`; in an
//!   object of several volumes one volume is replaced and the others keep their triangles'
//!   text, each range moved to where its triangles now are (`parts::volumes`).
//! - OrcaSlicer / Bambu Studio, `Metadata/model_settings.config`: the object's
//!   `<metadata face_count>` and its part's `<mesh_stat face_count>`.
//!
//! Not updated: per-triangle paint data (`slic3rpe:mmu_segmentation`, `paint_color`…) goes
//! with the old triangles; Bambu's cached per-plate data (`Metadata/plate_*.json`, G-code) keeps
//! its old contents, as the slicer recomputes it.

use super::flatten;
use super::model::Content;
use super::paint::{self, Paint};
use super::parts::bambu::{self, BAMBU_CONFIG};
use super::parts::{
    NewObject, Separation, Volume, components_edits, element_ranges, mesh_text, split_volumes,
};
use super::stamp;
use super::writer::{self, entry_options};
use super::xml;
use super::{Package, ThreeMfError};
use crate::mesh::Mesh;
use quick_xml::events::Event;
use std::collections::BTreeMap;
use std::io::Write as _;

pub(crate) const PRUSA_CONFIG: &str = "Metadata/Slic3r_PE_model.config";

impl Package {
    /// Replaces the geometry of object `object_id` of the start part by `mesh`, given in that
    /// object's own frame (as [`Package::object_mesh`] returns it) and the start part's unit.
    ///
    /// An object with components is replaced through its one mesh object (the layout of
    /// OrcaSlicer and Bambu Studio, where that mesh lives in `/3D/Objects/*.model`): the new mesh
    /// is mapped back through the component transform. A mesh object used by several objects
    /// changes in all of them.
    ///
    /// # Errors
    /// [`ThreeMfError::CannotReplace`] when the object does not exist, holds no mesh or more
    /// than one, sits under a singular transform, or is a PrusaSlicer object of several
    /// volumes (see [`Package::replace_part_mesh`]);
    /// [`ThreeMfError::UnwritableMesh`] when `mesh` is not a valid 3MF mesh.
    pub fn replace_mesh(&mut self, object_id: u32, mesh: &Mesh) -> Result<(), ThreeMfError> {
        self.replace_leaf(object_id, None, mesh)
    }

    /// [`Package::replace_mesh`] for part `part` (an index into [`Package::slicer_parts`]) of
    /// an object made of parts: an OrcaSlicer / Bambu Studio object of several mesh objects
    /// (that part's mesh object is replaced), or a PrusaSlicer object of several volumes (that
    /// volume's triangles are replaced, and every volume's triangle range in
    /// `Metadata/Slic3r_PE_model.config` follows). Every other part stays as it was.
    ///
    /// # Errors
    /// Those of [`Package::replace_mesh`], and [`ThreeMfError::CannotReplace`] when there is
    /// no such part.
    pub fn replace_part_mesh(
        &mut self,
        object_id: u32,
        part: usize,
        mesh: &Mesh,
    ) -> Result<(), ThreeMfError> {
        self.replace_leaf(object_id, Some(part), mesh)
    }

    /// Replaces mesh object `part` under object `object_id`, or its only one.
    fn replace_leaf(
        &mut self,
        object_id: u32,
        part: Option<usize>,
        mesh: &Mesh,
    ) -> Result<(), ThreeMfError> {
        let cannot = |reason: String| ThreeMfError::CannotReplace {
            object: object_id,
            reason,
        };
        let start = self.start.clone();
        if self
            .models
            .get(&start)
            .and_then(|m| m.object(object_id))
            .is_none()
        {
            return Err(cannot(format!("{start} has no such object")));
        }
        if self.separated.contains_key(&object_id) {
            return Err(cannot("it was replaced by parts already".into()));
        }
        writer::check_mesh(mesh, object_id)?;
        let leaves = flatten::leaves(self, &start, object_id);
        let leaf = match part {
            None if leaves.len() == 1 => leaves.first(),
            None => None,
            Some(k) => leaves.get(k),
        };
        let Some((key, to_frame)) = leaf else {
            return Err(cannot(match part {
                None => format!("it is made of {} meshes, not exactly one", leaves.len()),
                Some(k) => format!("it has {} parts, no part {k}", leaves.len()),
            }));
        };
        let det = to_frame.matrix3.determinant();
        if det.is_nan() || det.abs() <= 1e-12 {
            return Err(cannot("its component transform is singular".into()));
        }
        if key.0 == start
            && let Some(config) = self.entry(PRUSA_CONFIG)
        {
            let volumes = prusa_volumes(config, key.1)?;
            if volumes > 1 {
                let Some(k) = part else {
                    return Err(cannot(format!(
                        "its PrusaSlicer object has {volumes} volumes; say which one is replaced"
                    )));
                };
                self.edit_volumes(object_id, k, vec![mesh.clone()], vec![(None, None)])?;
                return Ok(());
            }
        }
        let inverse = to_frame.inverse();
        let local = mesh.transformed(|p| inverse.transform_point3(p), det < 0.0);
        self.replaced.insert(key.clone(), local);
        self.replaced_roots.insert(object_id, key.clone());
        Ok(())
    }

    /// Sets tabby's metadata for write-back: the start part's `tabby:*` entries become the
    /// tool's version followed by `entries` (`key`, `value`; keys must be NCNames).
    ///
    /// # Errors
    /// [`ThreeMfError::InvalidMetadataKey`] for a key that is not an NCName.
    pub fn set_metadata(&mut self, entries: &[(String, String)]) -> Result<(), ThreeMfError> {
        if let Some((key, _)) = entries.iter().find(|(k, _)| !xml::is_ncname(k)) {
            return Err(ThreeMfError::InvalidMetadataKey { key: key.clone() });
        }
        self.stamped =
            std::iter::once(("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()))
                .chain(entries.iter().cloned())
                .collect();
        Ok(())
    }

    /// The package as a 3MF file: replaced meshes spliced into their model parts and slicer
    /// metadata updated, those entries deflated at level 3 (stored ones stay stored); every
    /// other entry is copied from the original archive as it was, compressed bytes, CRC and
    /// header fields included.
    ///
    /// # Errors
    /// [`ThreeMfError::ZipWrite`] if the zip writer fails; XML errors if a slicer config that
    /// must be updated is malformed.
    pub fn write(&self) -> Result<Vec<u8>, ThreeMfError> {
        let mut changed = self.spliced_models()?;
        self.stamp_start(&mut changed)?;
        self.update_prusa_config(&mut changed)?;
        self.update_bambu_config(&mut changed)?;
        self.zip(&changed)
    }

    /// The model parts with replaced meshes (or new components) spliced in, by lower-case entry
    /// name.
    fn spliced_models(&self) -> Result<BTreeMap<String, Vec<u8>>, ThreeMfError> {
        let mut changed: BTreeMap<String, Vec<u8>> = BTreeMap::new();
        let mut by_part: BTreeMap<&str, Vec<(u32, &Mesh)>> = BTreeMap::new();
        for ((part, id), mesh) in &self.replaced {
            by_part.entry(part).or_default().push((*id, mesh));
        }
        let components: Vec<(u32, &[NewObject])> = self
            .separated
            .iter()
            .filter_map(|(&id, s)| match s {
                Separation::Components(parts) => Some((id, parts.as_slice())),
                _ => None,
            })
            .collect();
        let bambu: Vec<(u32, &bambu::BambuSeparation)> = self
            .separated
            .iter()
            .filter_map(|(&id, s)| match s {
                Separation::BambuParts(b) => Some((id, b)),
                _ => None,
            })
            .collect();
        if !components.is_empty() || !bambu.is_empty() {
            by_part.entry(self.start.as_str()).or_default();
        }
        for (_, b) in &bambu {
            by_part.entry(b.part.as_str()).or_default();
        }
        for (part, meshes) in by_part {
            let Some(model) = self.models.get(part) else {
                continue;
            };
            let entry = part.trim_start_matches('/');
            let Some(bytes) = self.entry_ci(entry) else {
                continue;
            };
            let xt = xml::utf8(part, bytes)?;
            let text = xt.text;
            let mut edits: Vec<(std::ops::Range<usize>, Vec<u8>)> = meshes
                .iter()
                .filter_map(|&(id, mesh)| match &model.object(id)?.content {
                    Content::Mesh(old, span) => {
                        Some(self.mesh_edit(part, text, id, mesh, old, span.clone()))
                    }
                    Content::Components(_) => None,
                })
                .collect::<Result<_, _>>()?;
            if part == self.start {
                for &(id, parts) in &components {
                    if let Some(def) = model.object(id) {
                        edits.extend(components_edits(text, def, parts));
                    }
                }
                for &(id, b) in &bambu {
                    if let Some(def) = model.object(id) {
                        edits.extend(bambu::component_edits(part, text, def, b)?);
                    }
                }
            }
            for &(_, b) in bambu.iter().filter(|(_, b)| b.part == part) {
                edits.extend(bambu::object_edits(part, text, model, b)?);
            }
            changed.insert(entry.to_ascii_lowercase(), xml::splice(bytes, &xt, edits));
        }
        Ok(changed)
    }

    /// The edit that replaces object `id`'s mesh `old`, written at `span` of `part`'s `text`,
    /// by `mesh`: PrusaSlicer volumes are rewritten with their config; otherwise the faces that
    /// are the old mesh's own keep their paint.
    fn mesh_edit(
        &self,
        part: &str,
        text: &str,
        id: u32,
        mesh: &Mesh,
        old: &Mesh,
        span: std::ops::Range<usize>,
    ) -> Result<(std::ops::Range<usize>, Vec<u8>), ThreeMfError> {
        if part == self.start
            && let Some(Separation::PrusaVolumes(edit)) = self.separated.get(&id)
        {
            return mesh_text(part, text, span.clone(), old, edit).map(|m| (span, m));
        }
        let line_start = text[..span.start].rfind('\n').map_or(0, |i| i + 1);
        let indent: String = text[line_start..span.start]
            .chars()
            .take_while(|c| c.is_whitespace())
            .collect();
        let (_, triangle_at) = element_ranges(part, text, span.clone())?;
        let paint = Paint::of(text, &triangle_at, old, 0..old.triangles.len());
        let written = if paint.is_empty() {
            writer::mesh_xml(mesh, 1.0, &indent)
        } else {
            paint::mesh_xml(mesh, &indent, &paint)
        };
        Ok((span, written))
    }

    /// The start part with the tool's metadata stamped in, if there is metadata to stamp.
    fn stamp_start(&self, changed: &mut BTreeMap<String, Vec<u8>>) -> Result<(), ThreeMfError> {
        if !self.stamped.is_empty() {
            let entry = self.start.trim_start_matches('/').to_ascii_lowercase();
            let current = match changed.get(&entry) {
                Some(bytes) => bytes.as_slice(),
                None => self.entry_ci(&entry).unwrap_or(&[]),
            };
            let xt = xml::utf8(&self.start, current)?;
            let mut out = current[..xt.bom].to_vec();
            out.extend_from_slice(stamp::stamp(&self.start, xt.text, &self.stamped)?.as_bytes());
            changed.insert(entry, out);
        }
        Ok(())
    }

    /// PrusaSlicer's config with each replaced volume's triangle range, and the volumes of
    /// separated objects split.
    fn update_prusa_config(
        &self,
        changed: &mut BTreeMap<String, Vec<u8>>,
    ) -> Result<(), ThreeMfError> {
        if let Some(config) = self.entry(PRUSA_CONFIG) {
            let leaves: Vec<(u32, usize)> = self
                .replaced_roots
                .values()
                .filter(|k| k.0 == self.start && !self.separated.contains_key(&k.1))
                .filter_map(|k| Some((k.1, self.replaced.get(k)?.triangles.len())))
                .collect();
            let updated = edit_config(PRUSA_CONFIG, config, |stack, local| {
                let [.., (parent, Some(id))] = stack else {
                    return Vec::new();
                };
                if local != "volume" || parent != "object" {
                    return Vec::new();
                }
                match leaves.iter().find(|(leaf, _)| leaf.to_string() == *id) {
                    Some(&(_, n)) => vec![
                        ("firstid", "0".to_owned()),
                        ("lastid", (n.saturating_sub(1)).to_string()),
                    ],
                    None => Vec::new(),
                }
            })?;
            let volumes: Vec<(u32, Vec<Vec<Volume>>)> = self
                .separated
                .iter()
                .filter_map(|(&id, s)| match s {
                    Separation::PrusaVolumes(edit) => Some((id, edit.plan())),
                    _ => None,
                })
                .collect();
            let updated = if volumes.is_empty() {
                updated
            } else {
                split_volumes(&updated, &volumes)?
            };
            if updated != config {
                changed.insert(PRUSA_CONFIG.to_ascii_lowercase(), updated);
            }
        }
        Ok(())
    }

    /// Bambu Studio's config with each replaced object's and part's face count, and the new
    /// parts of separated objects.
    fn update_bambu_config(
        &self,
        changed: &mut BTreeMap<String, Vec<u8>>,
    ) -> Result<(), ThreeMfError> {
        // (object, its replaced mesh object, that mesh's triangles, the object's triangles).
        let counts: Vec<(u32, u32, usize, usize)> = self
            .replaced_roots
            .iter()
            .filter_map(|(&root, key)| {
                let n = self.replaced.get(key)?.triangles.len();
                let others: usize = flatten::leaves(self, &self.start, root)
                    .iter()
                    .filter(|(leaf, _)| leaf != key)
                    .filter_map(|(leaf, _)| {
                        match &self.models.get(&leaf.0)?.object(leaf.1)?.content {
                            Content::Mesh(m, _) => Some(m.triangles.len()),
                            Content::Components(_) => None,
                        }
                    })
                    .sum();
                let added: usize = match self.separated.get(&root) {
                    Some(Separation::BambuParts(b)) => b
                        .parts
                        .iter()
                        .filter_map(|p| Some(p.mesh.as_ref()?.triangles.len()))
                        .sum(),
                    _ => 0,
                };
                Some((root, key.1, n, n + others + added))
            })
            .collect();
        if let Some(config) = self.entry(BAMBU_CONFIG) {
            let updated = edit_config(BAMBU_CONFIG, config, |stack, local| {
                let face_count = |n: usize| vec![("face_count", n.to_string())];
                match (stack, local) {
                    ([.., (o, Some(id))], "metadata") if o == "object" => counts
                        .iter()
                        .find(|(root, ..)| root.to_string() == *id)
                        .map_or_else(Vec::new, |&(.., total)| face_count(total)),
                    ([.., (o, Some(oid)), (p, Some(pid))], "mesh_stat")
                        if o == "object" && p == "part" =>
                    {
                        counts
                            .iter()
                            .find(|(root, leaf, ..)| {
                                root.to_string() == *oid && leaf.to_string() == *pid
                            })
                            .map_or_else(Vec::new, |&(_, _, n, _)| face_count(n))
                    }
                    _ => Vec::new(),
                }
            })?;
            let mut updated = updated;
            for (&root, s) in &self.separated {
                let Separation::BambuParts(b) = s else {
                    continue;
                };
                let faces: Vec<usize> = b
                    .parts
                    .iter()
                    .map(|p| match &p.mesh {
                        Some(m) => m.triangles.len(),
                        None => counts
                            .iter()
                            .find(|c| c.0 == root)
                            .map_or(0, |&(_, _, n, _)| n),
                    })
                    .collect();
                updated = bambu::config_with_parts(&updated, root, b, &faces)?;
            }
            if updated != config {
                changed.insert(BAMBU_CONFIG.to_ascii_lowercase(), updated);
            }
        }
        Ok(())
    }

    /// The archive: `changed` entries written anew, every other entry copied as it was.
    fn zip(&self, changed: &BTreeMap<String, Vec<u8>>) -> Result<Vec<u8>, ThreeMfError> {
        let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let err = |e: &dyn std::fmt::Display| ThreeMfError::ZipWrite {
            reason: e.to_string(),
        };
        let mut source = None;
        for p in &self.parts {
            let Some(data) = changed.get(&p.entry.to_ascii_lowercase()) else {
                // Untouched: its compressed bytes, CRC and headers are copied as they are.
                if source.is_none() {
                    let archive = zip::ZipArchive::new(std::io::Cursor::new(&self.source[..]))
                        .map_err(|e| err(&e))?;
                    source = Some(archive);
                }
                let Some(archive) = source.as_mut() else {
                    continue;
                };
                let file = archive.by_index_raw(p.index).map_err(|e| err(&e))?;
                w.raw_copy_file(file).map_err(|e| err(&e))?;
                continue;
            };
            let level = if p.stored { 0 } else { 3 };
            w.start_file(
                p.entry.as_str(),
                entry_options(level, p.modified, data.len()),
            )
            .map_err(|e| err(&e))?;
            w.write_all(data).map_err(|e| err(&e))?;
        }
        Ok(w.finish().map_err(|e| err(&e))?.into_inner())
    }

    /// An entry's bytes by case-insensitive name.
    fn entry_ci(&self, name: &str) -> Option<&[u8]> {
        self.parts
            .iter()
            .find(|p| p.entry.eq_ignore_ascii_case(name))
            .map(|p| p.data.as_slice())
    }
}

/// How many `<volume>` elements PrusaSlicer's config gives object `id`.
pub(crate) fn prusa_volumes(config: &[u8], id: u32) -> Result<usize, ThreeMfError> {
    let mut n = 0;
    let want = id.to_string();
    edit_config(PRUSA_CONFIG, config, |stack, local| {
        if let [.., (parent, Some(oid))] = stack
            && parent == "object"
            && local == "volume"
            && *oid == want
        {
            n += 1;
        }
        Vec::new()
    })?;
    Ok(n)
}

/// The element stack as `(local name, id attribute)`, outermost first.
type Stack = [(String, Option<String>)];

/// Rewrites attributes of a slicer config's elements: `edit(stack, local name)` returns the
/// `(attribute, new value)` pairs for each element (the stack holds its ancestors). Only
/// attributes that are present are changed; everything else keeps its bytes.
fn edit_config(
    part: &str,
    bytes: &[u8],
    mut edit: impl FnMut(&Stack, &str) -> Vec<(&'static str, String)>,
) -> Result<Vec<u8>, ThreeMfError> {
    let xt = xml::utf8(part, bytes)?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    let mut stack: Vec<(String, Option<String>)> = Vec::new();
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, part, text)?;
        match event {
            Event::DocType(_) => {
                return Err(ThreeMfError::Doctype {
                    part: part.to_owned(),
                    at: xml::pos(text, before as u64),
                });
            }
            Event::Start(ref e) | Event::Empty(ref e) => {
                let local = e.local_name().as_ref().to_owned();
                let changes = edit(&stack, &local);
                if !changes.is_empty() {
                    let mut tag = text[before..after].to_owned();
                    for (name, value) in changes {
                        if let Some(t) = set_attribute(&tag, name, &xml::escape(&value)) {
                            tag = t;
                        }
                    }
                    edits.push((before..after, tag));
                }
                if matches!(event, Event::Start(_)) {
                    let id = e
                        .attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == "id")
                        .map(|a| a.value.trim().to_owned());
                    stack.push((local, id));
                }
            }
            Event::End(_) => {
                stack.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(xml::splice(bytes, &xt, edits))
}

/// Where unprefixed attribute `name` is in `tag` (a start tag's text): the start of its name
/// and the range of its value between the quotes; `None` when the tag has no such attribute.
pub(crate) fn find_attribute(tag: &str, name: &str) -> Option<(usize, std::ops::Range<usize>)> {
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
        let quote = *b.get(j)?;
        if quote != b'"' && quote != b'\'' {
            return None;
        }
        let end = tag[j + 1..].find(quote as char)? + j + 1;
        return Some((i, j + 1..end));
    }
    None
}

/// `tag` (a start tag's text) with attribute `name` set to `value` (already escaped), or
/// `None` when the tag has no such attribute.
pub(crate) fn set_attribute(tag: &str, name: &str, value: &str) -> Option<String> {
    let (_, v) = find_attribute(tag, name)?;
    Some(format!("{}{}{}", &tag[..v.start], value, &tag[v.end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_attribute_changes_only_the_value() {
        let tag = r#"<volume firstid="0" lastid = '11'>"#;
        let t = set_attribute(tag, "lastid", "99").unwrap();
        assert_eq!(t, r#"<volume firstid="0" lastid = '99'>"#);
        assert_eq!(set_attribute(tag, "id", "1"), None);
    }
}
