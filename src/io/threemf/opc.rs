//! The OPC layer (ECMA-376 Part 2, as 3MF core chapter 2 uses it): the zip archive read within
//! size limits, `[Content_Types].xml`, relationship parts, the start part, thumbnails and
//! PrintTickets; then every model part reachable from the start part is parsed.

use super::model::{self, Content};
use super::xml;
use super::{Package, Part, ReadOptions, ThreeMfError};
use quick_xml::events::Event;
use std::collections::HashMap;
use std::io::{Cursor, Read};

/// The content type of 3D model parts.
pub const MODEL_TYPE: &str = "application/vnd.ms-package.3dmanufacturing-3dmodel+xml";
/// The content type of relationship parts.
pub const RELS_TYPE: &str = "application/vnd.openxmlformats-package.relationships+xml";
/// The relationship type of the start part (and of production-extension model parts).
pub const START_REL: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
/// The relationship type of thumbnails.
pub const THUMBNAIL_REL: &str =
    "http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail";
/// The relationship type of PrintTickets.
pub const PRINT_TICKET_REL: &str =
    "http://schemas.microsoft.com/3dmanufacturing/2013/01/printticket";
const CONTENT_TYPES_NS: &str = "http://schemas.openxmlformats.org/package/2006/content-types";
const RELS_NS: &str = "http://schemas.openxmlformats.org/package/2006/relationships";

/// One `<Relationship>`.
#[derive(Clone, Debug)]
pub struct Relationship {
    /// Its `Id`.
    pub id: String,
    /// Its `Type`.
    pub kind: String,
    /// Its target, resolved to an absolute part name.
    pub target: String,
}

/// `[Content_Types].xml`: defaults by extension and overrides by part name (both lowercased).
#[derive(Default)]
struct ContentTypes {
    defaults: HashMap<String, String>,
    overrides: HashMap<String, String>,
}

impl ContentTypes {
    fn of(&self, part: &str) -> Option<&str> {
        let lower = part.to_ascii_lowercase();
        if let Some(t) = self.overrides.get(&lower) {
            return Some(t);
        }
        let ext = lower.rsplit('/').next()?.rsplit_once('.')?.1;
        self.defaults.get(ext).map(String::as_str)
    }
}

/// Reads the archive and every part the model needs.
pub fn read_package(bytes: &[u8], options: &ReadOptions) -> Result<Package, ThreeMfError> {
    let (parts, by_name) = read_entries(bytes, options)?;
    let mut loader = Loader {
        parts,
        by_name,
        types: ContentTypes::default(),
        warnings: Vec::new(),
    };
    loader.types = loader.content_types()?;
    let root_rels = loader.relationships("/", "/_rels/.rels", true)?;
    let mut starts = root_rels.iter().filter(|r| r.kind == START_REL);
    let start = match (starts.next(), starts.next()) {
        (None, _) => return Err(ThreeMfError::NoStartPart),
        (Some(a), Some(b)) => {
            return Err(ThreeMfError::MultipleStartParts {
                first: a.target.clone(),
                second: b.target.clone(),
            });
        }
        (Some(a), None) => a.target.clone(),
    };
    loader.check_targets("/_rels/.rels", &root_rels)?;
    let models = loader.models(&start)?;
    Ok(Package {
        source: bytes.into(),
        parts: loader.parts,
        start,
        models,
        warnings: loader.warnings,
        replaced: Default::default(),
        replaced_roots: Default::default(),
        stamped: Vec::new(),
        separated: Default::default(),
    })
}

/// Every entry of the archive, within the size limits, and the index of each by lower-case name
/// without the leading slash.
fn read_entries(
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<(Vec<Part>, HashMap<String, usize>), ThreeMfError> {
    let mut archive =
        zip::ZipArchive::new(Cursor::new(bytes)).map_err(|e| ThreeMfError::NotZip {
            reason: e.to_string(),
        })?;
    let mut parts = Vec::with_capacity(archive.len());
    let mut by_name: HashMap<String, usize> = HashMap::new();
    let mut total: u64 = 0;
    for i in 0..archive.len() {
        let mut file = archive.by_index(i).map_err(|e| ThreeMfError::ZipEntry {
            entry: format!("#{i}"),
            reason: e.to_string(),
        })?;
        let entry = String::from_utf8_lossy(file.name_raw()).into_owned();
        let zip_err = |e: &dyn std::fmt::Display| ThreeMfError::ZipEntry {
            entry: entry.clone(),
            reason: e.to_string(),
        };
        let is_dir = file.is_dir();
        let stored = file.compression() == zip::CompressionMethod::Stored;
        let modified = file.last_modified();
        let limit = options.max_entry_bytes.min(options.max_total_bytes - total);
        let mut data = Vec::with_capacity(file.size().min(limit).min(1 << 26) as usize);
        (&mut file)
            .take(limit + 1)
            .read_to_end(&mut data)
            .map_err(|e| zip_err(&e))?;
        if data.len() as u64 > limit {
            return Err(if limit == options.max_entry_bytes {
                ThreeMfError::EntryTooLarge {
                    entry,
                    limit: options.max_entry_bytes,
                }
            } else {
                ThreeMfError::PackageTooLarge {
                    entry,
                    limit: options.max_total_bytes,
                }
            });
        }
        total += data.len() as u64;
        if !is_dir
            && by_name
                .insert(
                    entry.trim_start_matches('/').to_ascii_lowercase(),
                    parts.len(),
                )
                .is_some()
        {
            return Err(ThreeMfError::DuplicateEntry { entry });
        }
        parts.push(Part {
            index: i,
            entry,
            data,
            stored,
            modified,
        });
    }
    Ok((parts, by_name))
}

impl Loader {
    /// The start part and every model part it references, parsed, by name.
    fn models(
        &mut self,
        start: &str,
    ) -> Result<std::collections::BTreeMap<String, model::ModelPart>, ThreeMfError> {
        let loader = self;
        let mut models = std::collections::BTreeMap::new();
        let mut queue = vec![(start.to_owned(), "_rels/.rels".to_owned())];
        while let Some((name, referenced_by)) = queue.pop() {
            if models.contains_key(&name) {
                continue;
            }
            let idx = loader.part(&name, &referenced_by)?;
            loader.expect_type(&name, MODEL_TYPE)?;
            let rels_name = rels_part_of(&name);
            if loader.find(&rels_name).is_some() {
                let rels = loader.relationships(&name, &rels_name, false)?;
                if rels.iter().filter(|r| r.kind == PRINT_TICKET_REL).count() > 1 {
                    return Err(ThreeMfError::MultiplePrintTickets { rels: rels_name });
                }
                loader.check_targets(&rels_name, &rels)?;
            }
            let parsed = model::parse(&name, &loader.parts[idx].data, &mut loader.warnings)?;
            for o in &parsed.objects {
                if let Content::Components(cs) = &o.content {
                    for c in cs {
                        if let Some(p) = &c.path {
                            queue.push((p.clone(), format!("{name} object {}", o.id)));
                        }
                    }
                }
            }
            for item in &parsed.build {
                if let Some(p) = &item.path {
                    queue.push((p.clone(), format!("{name} build item")));
                }
            }
            models.insert(name, parsed);
        }
        Ok(models)
    }
}

/// The relationships part of `part`: `/3D/3dmodel.model` → `/3D/_rels/3dmodel.model.rels`.
pub fn rels_part_of(part: &str) -> String {
    let (dir, file) = part.rsplit_once('/').unwrap_or(("", part));
    format!("{dir}/_rels/{file}.rels")
}

struct Loader {
    parts: Vec<Part>,
    by_name: HashMap<String, usize>,
    types: ContentTypes,
    warnings: Vec<String>,
}

impl Loader {
    fn find(&self, part: &str) -> Option<usize> {
        self.by_name
            .get(&part.trim_start_matches('/').to_ascii_lowercase())
            .copied()
    }

    fn part(&self, part: &str, referenced_by: &str) -> Result<usize, ThreeMfError> {
        self.find(part).ok_or_else(|| ThreeMfError::MissingPart {
            part: part.to_owned(),
            referenced_by: referenced_by.to_owned(),
        })
    }

    fn expect_type(&self, part: &str, expected: &'static str) -> Result<(), ThreeMfError> {
        match self.types.of(part) {
            None => Err(ThreeMfError::MissingContentType {
                part: part.to_owned(),
            }),
            Some(t) if t.trim().eq_ignore_ascii_case(expected) => Ok(()),
            Some(t) => Err(ThreeMfError::WrongContentType {
                part: part.to_owned(),
                expected,
                found: t.to_owned(),
            }),
        }
    }

    fn content_types(&self) -> Result<ContentTypes, ThreeMfError> {
        let name = "/[Content_Types].xml";
        let idx = self.part(name, "every OPC package")?;
        let mut out = ContentTypes::default();
        for_each_element(name, &self.parts[idx].data, |ns, local, attrs, depth| {
            let ok = ns == CONTENT_TYPES_NS
                && match (depth, local) {
                    (0, "Types") => true,
                    (1, "Default") => {
                        let (Some(ext), Some(t)) =
                            (get(attrs, "Extension"), get(attrs, "ContentType"))
                        else {
                            return Err("a Default needs Extension and ContentType");
                        };
                        out.defaults.insert(ext.to_ascii_lowercase(), t.to_owned());
                        true
                    }
                    (1, "Override") => {
                        let (Some(p), Some(t)) =
                            (get(attrs, "PartName"), get(attrs, "ContentType"))
                        else {
                            return Err("an Override needs PartName and ContentType");
                        };
                        out.overrides.insert(p.to_ascii_lowercase(), t.to_owned());
                        true
                    }
                    _ => false,
                };
            if ok {
                Ok(())
            } else {
                Err("not a content types element")
            }
        })?;
        Ok(out)
    }

    /// The relationships in `rels`, whose source part is `source`.
    fn relationships(
        &self,
        source: &str,
        rels: &str,
        required: bool,
    ) -> Result<Vec<Relationship>, ThreeMfError> {
        let idx = match self.find(rels) {
            Some(i) => i,
            None if required => return Err(self.part(rels, "every OPC package").unwrap_err()),
            None => return Ok(Vec::new()),
        };
        self.expect_type(rels, RELS_TYPE)?;
        let mut out = Vec::new();
        let mut external = None;
        for_each_element(rels, &self.parts[idx].data, |ns, local, attrs, depth| {
            if ns != RELS_NS {
                return Err("not a relationships element");
            }
            match (depth, local) {
                (0, "Relationships") => Ok(()),
                (1, "Relationship") => {
                    let (Some(id), Some(kind), Some(target)) =
                        (get(attrs, "Id"), get(attrs, "Type"), get(attrs, "Target"))
                    else {
                        return Err("a Relationship needs Id, Type and Target");
                    };
                    let is_external = get(attrs, "TargetMode").is_some_and(|m| m == "External")
                        || has_scheme(target);
                    if is_external && external.is_none() {
                        external = Some((id.to_owned(), target.to_owned()));
                    }
                    out.push(Relationship {
                        id: id.to_owned(),
                        kind: kind.trim().to_owned(),
                        target: resolve(source, target),
                    });
                    Ok(())
                }
                _ => Err("not a relationships element"),
            }
        })?;
        if let Some((id, target)) = external {
            return Err(ThreeMfError::ExternalTarget {
                rels: rels.to_owned(),
                id,
                target,
            });
        }
        Ok(out)
    }

    /// Checks that each relationship's target exists, and that thumbnails are images.
    /// A missing thumbnail is a warning: PrusaSlicer names one it does not always write.
    fn check_targets(&mut self, rels: &str, list: &[Relationship]) -> Result<(), ThreeMfError> {
        for r in list {
            let Some(idx) = self.find(&r.target) else {
                if r.kind == THUMBNAIL_REL {
                    self.warnings.push(format!(
                        "{rels}: thumbnail {} is missing from the package",
                        r.target
                    ));
                    continue;
                }
                return Err(ThreeMfError::MissingPart {
                    part: r.target.clone(),
                    referenced_by: format!("{rels} relationship {}", r.id),
                });
            };
            if r.kind == THUMBNAIL_REL {
                let claimed = self.types.of(&r.target).unwrap_or("").to_ascii_lowercase();
                let data = &self.parts[idx].data;
                let ok = match claimed.as_str() {
                    "image/png" => data.starts_with(b"\x89PNG\r\n\x1a\n"),
                    "image/jpeg" => data.starts_with(&[0xFF, 0xD8, 0xFF]),
                    _ => {
                        return Err(ThreeMfError::WrongContentType {
                            part: r.target.clone(),
                            expected: "image/png or image/jpeg",
                            found: claimed,
                        });
                    }
                };
                if !ok {
                    return Err(ThreeMfError::ContentMismatch {
                        part: r.target.clone(),
                        claimed,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Whether a relationship target names a URI scheme or a drive (`http:`, `C:`), i.e. points
/// outside the package.
fn has_scheme(target: &str) -> bool {
    match target.find(':') {
        Some(i) => {
            let head = &target[..i];
            !head.contains('/') && !head.is_empty()
        }
        None => false,
    }
}

/// Resolves a relationship target against its source part into an absolute part name.
fn resolve(source: &str, target: &str) -> String {
    let target = target.trim();
    let joined = if target.starts_with('/') {
        target.to_owned()
    } else {
        let dir = source.rsplit_once('/').map_or("", |(d, _)| d);
        format!("{dir}/{target}")
    };
    let mut segments: Vec<&str> = Vec::new();
    for s in joined.split('/') {
        match s {
            "" | "." => {}
            ".." => {
                segments.pop();
            }
            s => segments.push(s),
        }
    }
    format!("/{}", segments.join("/"))
}

/// The value of unprefixed attribute `name`.
fn get<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

/// Calls `f(namespace, local name, attributes, depth)` for each element of an OPC XML part,
/// after the UTF-8 and DOCTYPE checks.
fn for_each_element(
    part: &str,
    bytes: &[u8],
    mut f: impl FnMut(&str, &str, &[(String, String)], usize) -> Result<(), &'static str>,
) -> Result<(), ThreeMfError> {
    let text = xml::utf8(part, bytes)?.text;
    let mut reader = xml::reader(text);
    let mut depth = 0usize;
    let mut roots = 0;
    loop {
        let before = reader.buffer_position();
        let (ns, event) = match reader.read_resolved_event() {
            Ok((quick_xml::name::ResolveResult::Bound(n), event)) => (n.0.to_owned(), event),
            Ok((_, event)) => (String::new(), event),
            Err(e) => return Err(xml::xml_error(part, text, reader.error_position(), e)),
        };
        match event {
            Event::Decl(d) => xml::check_decl(part, text, before, &d)?,
            Event::DocType(_) => {
                return Err(ThreeMfError::Doctype {
                    part: part.to_owned(),
                    at: xml::pos(text, before),
                });
            }
            Event::Start(ref e) | Event::Empty(ref e) => {
                if depth == 0 {
                    roots += 1;
                }
                let mut attrs = Vec::new();
                for a in e.attributes() {
                    let a = a.map_err(|err| xml::xml_error(part, text, before, err))?;
                    let value = xml::unescape(&a.value)
                        .ok_or_else(|| xml::xml_error(part, text, before, "unknown entity"))?;
                    attrs.push((a.key.as_ref().to_owned(), value));
                }
                let local = e.local_name().as_ref().to_owned();
                let result = if roots > 1 {
                    Err("a second root element")
                } else {
                    f(&ns, &local, &attrs, depth)
                };
                result.map_err(|reason| ThreeMfError::Xml {
                    part: part.to_owned(),
                    at: xml::pos(text, before),
                    reason: format!("<{local}>: {reason}"),
                })?;
                if matches!(event, Event::Start(_)) {
                    depth += 1;
                }
            }
            Event::End(_) => depth = depth.saturating_sub(1),
            Event::Eof => break,
            _ => {}
        }
    }
    if roots == 0 {
        return Err(ThreeMfError::Xml {
            part: part.to_owned(),
            at: xml::pos(text, text.len() as u64),
            reason: "no root element".to_owned(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_resolve_against_their_source() {
        assert_eq!(resolve("/", "/3D/3dmodel.model"), "/3D/3dmodel.model");
        assert_eq!(
            resolve("/3D/3dmodel.model", "Textures/a.png"),
            "/3D/Textures/a.png"
        );
        assert_eq!(
            resolve("/3D/3dmodel.model", "../Metadata/t.png"),
            "/Metadata/t.png"
        );
        assert_eq!(
            rels_part_of("/3D/3dmodel.model"),
            "/3D/_rels/3dmodel.model.rels"
        );
    }

    #[test]
    fn schemes_and_drives_are_external() {
        assert!(has_scheme("C:/Metadata/thumbnail.png"));
        assert!(has_scheme("http://example.com/a.png"));
        assert!(!has_scheme("/3D/a:b.png"));
        assert!(!has_scheme("Textures/a.png"));
    }
}
