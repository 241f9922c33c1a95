//! The 3D model part (core chapters 3–5): a streaming, forward-only parse of `<model>` into
//! objects, meshes, components, base materials and build items, checked against the schema's
//! structure as it goes. Each mesh remembers the byte range of its `<mesh>` element, so that
//! the project writer can splice a new mesh in and leave every other byte as it was.
//!
//! Complexity: linear in the part's size. Memory: the mesh arrays, bounded by the part size.

use super::xml::{self, Attr};
use super::{ObjectType, ThreeMfError, XmlPos};
use crate::io::Unit;
use crate::mesh::Mesh;
use glam::DAffine3;
use quick_xml::NsReader;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::{QName, ResolveResult};
use std::collections::{HashMap, HashSet};
use std::ops::Range;

pub use schema::{CORE_NS, PRODUCTION_NS};
use schema::{El, SUPPORTED_EXTENSIONS, WELL_KNOWN_METADATA, is_color};

mod compat;
mod mesh;
mod schema;

/// A parsed model part.
#[derive(Clone, Debug, Default)]
pub struct ModelPart {
    /// The unit of its coordinates.
    pub unit: Unit,
    /// Model-level metadata, in file order.
    pub metadata: Vec<(String, String)>,
    /// Objects, in file order.
    pub objects: Vec<ObjectDef>,
    /// Object index by id.
    pub index: HashMap<u32, usize>,
    /// Base materials groups: id → entry count.
    pub base_materials: HashMap<u32, usize>,
    /// Ids of every resource (objects, base materials, extension resources).
    pub resource_ids: HashSet<u32>,
    /// Build items, in file order.
    pub build: Vec<Reference>,
    /// Property references to check once all resources are known: (pid, pindex, where).
    pub property_refs: Vec<(u32, Option<u32>, XmlPos)>,
}

impl ModelPart {
    /// The object with `id`.
    pub fn object(&self, id: u32) -> Option<&ObjectDef> {
        self.index.get(&id).map(|&i| &self.objects[i])
    }
}

/// An `<object>`.
#[derive(Clone, Debug)]
pub struct ObjectDef {
    /// Its id.
    pub id: u32,
    /// Its `name`.
    pub name: Option<String>,
    /// Its `type`.
    pub kind: ObjectType,
    /// Its mesh or components.
    pub content: Content,
    /// The byte range of its start tag (`<object …>`) in the part's text.
    pub tag: Range<usize>,
}

/// What an object is made of.
#[derive(Clone, Debug)]
pub enum Content {
    /// A mesh, and the byte range of its `<mesh>` element in the part's text.
    Mesh(Mesh, Range<usize>),
    /// Components.
    Components(Vec<Reference>),
}

/// A component or a build item: an object placed by a transform.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The object id.
    pub object: u32,
    /// The part holding it (the production extension's `p:path`), or `None` for this part.
    pub path: Option<String>,
    /// The transform into the parent's frame.
    pub transform: DAffine3,
    /// Where the element is.
    pub at: XmlPos,
}

/// The object being parsed.
struct OpenObject {
    def: ObjectDef,
    has_pid: bool,
    mesh: Option<(Mesh, usize)>,
    mesh_span: Option<Range<usize>>,
    components: Option<Vec<Reference>>,
}

/// The parser's state for one part.
struct Parser<'t> {
    part: String,
    text: &'t str,
    out: ModelPart,
    seen_model: bool,
    seen_resources: bool,
    seen_build: bool,
    metadata_names: HashSet<String>,
    group_names: HashSet<String>,
    metadata_value: Option<(String, String, bool)>,
    object: Option<OpenObject>,
    base_count: Option<(u32, usize)>,
    warnings: Vec<String>,
    /// Namespaces declared ignorable (`mc:Ignorable`), with the depth of the declaring element.
    ignorable: Vec<(usize, String)>,
}

/// Parses model part `part` from its bytes; warnings are appended to `warnings`.
pub fn parse(
    part: &str,
    bytes: &[u8],
    warnings: &mut Vec<String>,
) -> Result<ModelPart, ThreeMfError> {
    let xt = xml::utf8(part, bytes)?;
    let text = xt.text;
    let mut p = Parser::new(part, text);
    let mut reader = xml::reader(text);
    let mut stack = vec![El::Document];
    loop {
        let before = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| xml::xml_error(part, text, reader.error_position(), e))?;
        let after = reader.buffer_position();
        match event {
            Event::Decl(d) => xml::check_decl(part, text, before, &d)?,
            Event::DocType(_) => {
                return Err(ThreeMfError::Doctype {
                    part: part.to_owned(),
                    at: xml::pos(text, before),
                });
            }
            Event::Start(e) => p.element(&reader, &mut stack, &e, false, before, after)?,
            Event::Empty(e) => p.element(&reader, &mut stack, &e, true, before, after)?,
            Event::End(_) => {
                let el = stack.pop().unwrap_or(El::Document);
                p.leave_scope(stack.len());
                let parent = *stack.last().unwrap_or(&El::Document);
                if !matches!(parent, El::Foreign | El::Ignored) {
                    p.close(el, after)?;
                }
            }
            Event::Text(t) => p.metadata_text(&stack, &t.xml10_content()),
            Event::CData(t) => p.metadata_text(&stack, &t.xml10_content()),
            Event::GeneralRef(r) => {
                let Some(c) = entity_char(&r) else {
                    return Err(xml::xml_error(
                        part,
                        text,
                        before,
                        format!("unknown entity &{};", r.xml10_content()),
                    ));
                };
                if let Some((_, value, _)) = &mut p.metadata_value {
                    value.push(c);
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::PI(_) => {}
        }
    }
    p.finish(warnings)
}

/// The character an entity or character reference stands for, if it is known.
fn entity_char(r: &quick_xml::events::BytesRef<'_>) -> Option<char> {
    match r.resolve_char_ref() {
        Ok(Some(c)) => Some(c),
        Ok(None) => xml::unescape(&format!("&{};", r.xml10_content()))?
            .chars()
            .next(),
        Err(_) => None,
    }
}

impl<'a> Parser<'a> {
    /// A parser of model part `part`, whose text is `text`.
    fn new(part: &str, text: &'a str) -> Parser<'a> {
        Parser {
            part: part.to_owned(),
            text,
            out: ModelPart::default(),
            seen_model: false,
            seen_resources: false,
            seen_build: false,
            metadata_names: HashSet::new(),
            group_names: HashSet::new(),
            metadata_value: None,
            object: None,
            base_count: None,
            warnings: Vec::new(),
            ignorable: Vec::new(),
        }
    }

    /// Text inside a `<metadata>` element is its value.
    fn metadata_text(&mut self, stack: &[El], text: &str) {
        if let Some((_, value, _)) = &mut self.metadata_value
            && stack.last() == Some(&El::Metadata)
        {
            value.push_str(text);
        }
    }

    /// The parsed part, once the document has ended: its required elements must have been
    /// seen and its properties must resolve. Warnings are appended to `warnings`.
    fn finish(mut self, warnings: &mut Vec<String>) -> Result<ModelPart, ThreeMfError> {
        if !self.seen_model {
            return Err(ThreeMfError::MissingElement {
                part: self.part.clone(),
                element: "model",
                parent: "document",
            });
        }
        if !self.seen_resources {
            return Err(self.missing("resources", "model"));
        }
        if !self.seen_build {
            return Err(self.missing("build", "model"));
        }
        self.check_properties()?;
        warnings.append(&mut self.warnings);
        Ok(self.out)
    }
}

impl Parser<'_> {
    /// Handles a start or empty-element tag.
    fn element(
        &mut self,
        reader: &NsReader<&[u8]>,
        stack: &mut Vec<El>,
        e: &BytesStart<'_>,
        empty: bool,
        before: u64,
        after: u64,
    ) -> Result<(), ThreeMfError> {
        let parent = *stack.last().unwrap_or(&El::Document);
        if parent == El::Ignored {
            if !empty {
                stack.push(El::Ignored);
            }
            return Ok(());
        }
        let depth = stack.len();
        let ns = match reader.resolver().resolve_element(e.name()).0 {
            ResolveResult::Bound(n) => Some(n.0),
            ResolveResult::Unbound => None,
            ResolveResult::Unknown(prefix) => {
                return Err(ThreeMfError::UndeclaredPrefix {
                    part: self.part.clone(),
                    at: self.at(before),
                    prefix,
                });
            }
        };
        let attrs = xml::attributes(&self.part, self.text, before, reader, e)?;
        self.compatibility(reader, e, &attrs, depth, before)?;
        if parent != El::Document && self.ignorable_element(ns, e, before)? {
            if empty {
                self.leave_scope(depth);
            } else {
                stack.push(El::Ignored);
            }
            return Ok(());
        }
        let el = self.classify(reader, e, parent, before)?;
        self.check_attribute_namespaces(reader, e, &attrs, before)?;
        if parent != El::Foreign {
            self.open(el, &attrs, before, after)?;
            match el {
                El::Foreign if parent == El::Resources => {
                    // An extension's resource (a colour group, a texture...): its id counts.
                    if let Some(id) = core_attr(&attrs, "id").and_then(xml::index) {
                        self.add_resource_id(id, before)?;
                    }
                }
                El::Model => self.required_extensions(reader, &attrs, before)?,
                El::Metadata => self.metadata_prefix(reader, before)?,
                _ => {}
            }
        }
        if empty {
            if parent != El::Foreign {
                self.close(el, after)?;
            }
            self.leave_scope(depth);
        } else {
            stack.push(if parent == El::Foreign {
                El::Foreign
            } else {
                el
            });
        }
        Ok(())
    }

    /// Refuses `requiredextensions` that name an unsupported namespace.
    fn required_extensions(
        &self,
        reader: &NsReader<&[u8]>,
        attrs: &[Attr<'_>],
        offset: u64,
    ) -> Result<(), ThreeMfError> {
        let Some(raw) = core_attr(attrs, "requiredextensions") else {
            return Ok(());
        };
        for prefix in raw.split_ascii_whitespace() {
            let ns = match prefix_namespace(reader, prefix) {
                Some(ns) => ns,
                None => {
                    return Err(ThreeMfError::UndeclaredPrefix {
                        part: self.part.clone(),
                        at: self.at(offset),
                        prefix: prefix.to_owned(),
                    });
                }
            };
            if !SUPPORTED_EXTENSIONS.contains(&ns.as_str()) {
                return Err(ThreeMfError::UnsupportedExtension {
                    part: self.part.clone(),
                    prefix: prefix.to_owned(),
                    namespace: ns,
                });
            }
        }
        Ok(())
    }

    /// Refuses a metadata name whose prefix is not declared (core §3.4.1).
    fn metadata_prefix(&self, reader: &NsReader<&[u8]>, offset: u64) -> Result<(), ThreeMfError> {
        let Some((name, _, _)) = &self.metadata_value else {
            return Ok(());
        };
        if let Some((prefix, _)) = name.split_once(':')
            && prefix_namespace(reader, prefix).is_none()
        {
            return Err(ThreeMfError::UndeclaredPrefix {
                part: self.part.clone(),
                at: self.at(offset),
                prefix: prefix.to_owned(),
            });
        }
        Ok(())
    }

    fn at(&self, offset: u64) -> XmlPos {
        xml::pos(self.text, offset)
    }

    fn missing(&self, element: &'static str, parent: &'static str) -> ThreeMfError {
        ThreeMfError::MissingElement {
            part: self.part.clone(),
            element,
            parent,
        }
    }

    /// Which element `e` is, checking its namespace and its place in the schema.
    fn classify(
        &self,
        reader: &quick_xml::NsReader<&[u8]>,
        e: &BytesStart<'_>,
        parent: El,
        offset: u64,
    ) -> Result<El, ThreeMfError> {
        let (ns, local) = reader.resolver().resolve_element(e.name());
        let core = match ns {
            ResolveResult::Bound(n) => n.0 == CORE_NS,
            ResolveResult::Unbound => false,
            ResolveResult::Unknown(prefix) => {
                return Err(ThreeMfError::UndeclaredPrefix {
                    part: self.part.clone(),
                    at: self.at(offset),
                    prefix,
                });
            }
        };
        if parent == El::Foreign || !core {
            if parent == El::Document {
                return Err(ThreeMfError::UnexpectedElement {
                    part: self.part.clone(),
                    at: self.at(offset),
                    name: e.name().as_ref().to_owned(),
                    parent: parent.name().to_owned(),
                });
            }
            return Ok(El::Foreign);
        }
        parent
            .child(local.as_ref())
            .ok_or_else(|| ThreeMfError::UnexpectedElement {
                part: self.part.clone(),
                at: self.at(offset),
                name: local.as_ref().to_owned(),
                parent: parent.name().to_owned(),
            })
    }

    fn unexpected(&self, el: El, parent: &str, offset: u64) -> ThreeMfError {
        ThreeMfError::UnexpectedElement {
            part: self.part.clone(),
            at: self.at(offset),
            name: el.name().to_owned(),
            parent: parent.to_owned(),
        }
    }

    fn invalid(
        &self,
        offset: u64,
        element: &'static str,
        attribute: &'static str,
        value: &str,
        expected: &'static str,
    ) -> ThreeMfError {
        ThreeMfError::InvalidAttribute {
            part: self.part.clone(),
            at: self.at(offset),
            element,
            attribute,
            value: value.into(),
            expected,
        }
    }

    fn required<'a>(
        &self,
        attrs: &'a [Attr<'a>],
        el: El,
        name: &'static str,
        offset: u64,
    ) -> Result<&'a str, ThreeMfError> {
        core_attr(attrs, name).ok_or_else(|| ThreeMfError::MissingAttribute {
            part: self.part.clone(),
            at: self.at(offset),
            element: el.name(),
            attribute: name,
        })
    }

    fn id_attr(
        &self,
        attrs: &[Attr<'_>],
        el: El,
        name: &'static str,
        offset: u64,
    ) -> Result<u32, ThreeMfError> {
        let raw = self.required(attrs, el, name, offset)?;
        xml::index(raw).ok_or_else(|| self.invalid(offset, el.name(), name, raw, "an integer id"))
    }

    fn opt_index(
        &self,
        attrs: &[Attr<'_>],
        el: El,
        name: &'static str,
        offset: u64,
    ) -> Result<Option<u32>, ThreeMfError> {
        core_attr(attrs, name)
            .map(|raw| {
                xml::index(raw)
                    .ok_or_else(|| self.invalid(offset, el.name(), name, raw, "an integer index"))
            })
            .transpose()
    }

    fn transform(&self, attrs: &[Attr<'_>], el: El, offset: u64) -> Result<DAffine3, ThreeMfError> {
        let Some(raw) = core_attr(attrs, "transform") else {
            return Ok(DAffine3::IDENTITY);
        };
        let bad = || self.invalid(offset, el.name(), "transform", raw, "12 finite numbers");
        let mut m = [0.0; 12];
        let mut n = 0;
        for word in raw.split_ascii_whitespace() {
            if n == 12 {
                return Err(bad());
            }
            m[n] = xml::number(word).map_err(|_| bad())?;
            n += 1;
        }
        if n != 12 {
            return Err(bad());
        }
        Ok(DAffine3::from_cols_array(&m))
    }

    fn add_resource_id(&mut self, id: u32, offset: u64) -> Result<(), ThreeMfError> {
        if !self.out.resource_ids.insert(id) {
            return Err(ThreeMfError::DuplicateResourceId {
                part: self.part.clone(),
                at: self.at(offset),
                id,
            });
        }
        Ok(())
    }

    /// Handles the start of element `el`.
    fn open(
        &mut self,
        el: El,
        attrs: &[Attr<'_>],
        offset: u64,
        end: u64,
    ) -> Result<(), ThreeMfError> {
        match el {
            El::Model => {
                if self.seen_model {
                    return Err(self.unexpected(el, "document", offset));
                }
                self.seen_model = true;
                if let Some(raw) = core_attr(attrs, "unit") {
                    self.out.unit = Unit::from_name(raw.trim()).ok_or_else(|| {
                        self.invalid(offset, "model", "unit", raw, "a 3MF unit name")
                    })?;
                }
            }
            El::Metadata => {
                let name = self.required(attrs, el, "name", offset)?.trim().to_owned();
                self.metadata_value = Some((name, String::new(), false));
            }
            El::Resources => {
                if self.seen_resources || self.seen_build {
                    return Err(self.unexpected(el, "model", offset));
                }
                self.seen_resources = true;
            }
            El::Build => {
                if self.seen_build || !self.seen_resources {
                    if !self.seen_resources {
                        return Err(self.missing("resources", "model"));
                    }
                    return Err(self.unexpected(el, "model", offset));
                }
                self.seen_build = true;
            }
            El::BaseMaterials => {
                let id = self.id_attr(attrs, el, "id", offset)?;
                self.add_resource_id(id, offset)?;
                self.base_count = Some((id, 0));
            }
            El::Base => self.open_base(el, attrs, offset)?,
            El::Object => self.open_object(attrs, offset, end)?,
            El::MetadataGroup => self.group_names.clear(),
            El::Mesh | El::Components => self.open_content(el, offset, end)?,
            El::Vertices | El::Triangles => {}
            El::Vertex => self.vertex(attrs, offset)?,
            El::Triangle => self.triangle(attrs, offset)?,
            El::Component | El::Item => self.open_reference(el, attrs, offset)?,
            El::Document | El::Foreign | El::Ignored => {}
        }
        Ok(())
    }

    /// Handles the start of a `<base>` material.
    fn open_base(&mut self, el: El, attrs: &[Attr<'_>], offset: u64) -> Result<(), ThreeMfError> {
        self.required(attrs, el, "name", offset)?;
        let color = self.required(attrs, el, "displaycolor", offset)?;
        if !is_color(color) {
            return Err(self.invalid(
                offset,
                "base",
                "displaycolor",
                color,
                "#RRGGBB or #RRGGBBAA",
            ));
        }
        if let Some((_, n)) = &mut self.base_count {
            *n += 1;
        }
        Ok(())
    }

    /// Handles the start of an object's `<mesh>` or `<components>`: an object holds one.
    fn open_content(&mut self, el: El, offset: u64, end: u64) -> Result<(), ThreeMfError> {
        if let Some(o) = &mut self.object {
            if o.mesh.is_some() || o.components.is_some() {
                return Err(self.unexpected(el, "object", offset));
            }
            if el == El::Mesh {
                o.mesh = Some((Mesh::default(), 0));
                o.mesh_span = Some(offset as usize..end as usize);
            } else {
                o.components = Some(Vec::new());
            }
        }
        Ok(())
    }

    /// Handles the start of an `<object>`.
    fn open_object(
        &mut self,
        attrs: &[Attr<'_>],
        offset: u64,
        end: u64,
    ) -> Result<(), ThreeMfError> {
        let el = El::Object;
        let id = self.id_attr(attrs, el, "id", offset)?;
        self.add_resource_id(id, offset)?;
        let kind = match core_attr(attrs, "type").map(str::trim) {
            None | Some("model") => ObjectType::Model,
            Some("support") => ObjectType::Support,
            Some("solidsupport") => ObjectType::SolidSupport,
            Some("surface") => ObjectType::Surface,
            Some("other") => ObjectType::Other,
            Some(v) => {
                return Err(self.invalid(
                    offset,
                    "object",
                    "type",
                    v,
                    "model, support, solidsupport, surface or other",
                ));
            }
        };
        let pid = self.opt_index(attrs, el, "pid", offset)?;
        let pindex = self.opt_index(attrs, el, "pindex", offset)?;
        if pindex.is_some() && pid.is_none() {
            return Err(ThreeMfError::PindexWithoutPid {
                part: self.part.clone(),
                at: self.at(offset),
                object: id,
            });
        }
        if let Some(pid) = pid {
            self.out.property_refs.push((pid, pindex, self.at(offset)));
        }
        let name = match core_attr(attrs, "name") {
            Some(raw) => Some(xml::unescape(raw).ok_or_else(|| {
                self.invalid(offset, "object", "name", raw, "text with valid entities")
            })?),
            None => None,
        };
        self.object = Some(OpenObject {
            def: ObjectDef {
                id,
                name,
                kind,
                content: Content::Components(Vec::new()),
                tag: offset as usize..end as usize,
            },
            has_pid: pid.is_some(),
            mesh: None,
            mesh_span: None,
            components: None,
        });
        Ok(())
    }

    /// Handles the start of a `<component>` or a build `<item>`.
    fn open_reference(
        &mut self,
        el: El,
        attrs: &[Attr<'_>],
        offset: u64,
    ) -> Result<(), ThreeMfError> {
        let object = self.id_attr(attrs, el, "objectid", offset)?;
        let transform = self.transform(attrs, el, offset)?;
        let path = attrs
            .iter()
            .find(|a| a.ns.as_deref() == Some(PRODUCTION_NS) && a.local == "path")
            .map(|a| {
                xml::unescape(&a.raw)
                    .ok_or_else(|| self.invalid(offset, el.name(), "p:path", &a.raw, "a part name"))
            })
            .transpose()?
            .map(|p| p.trim().to_owned())
            .filter(|p| !p.eq_ignore_ascii_case(&self.part));
        let r = Reference {
            object,
            path,
            transform,
            at: self.at(offset),
        };
        if el == El::Item {
            self.out.build.push(r);
        } else if let Some(OpenObject {
            components: Some(c),
            ..
        }) = &mut self.object
        {
            c.push(r);
        }
        Ok(())
    }

    /// Handles the end of element `el`; `end` is the byte offset just past it.
    fn close(&mut self, el: El, end: u64) -> Result<(), ThreeMfError> {
        match el {
            El::Metadata => {
                let Some((name, value, _)) = self.metadata_value.take() else {
                    return Ok(());
                };
                let in_group = self.object.is_some() || self.seen_build;
                let names = if in_group {
                    &mut self.group_names
                } else {
                    &mut self.metadata_names
                };
                if !names.insert(name.clone()) {
                    return Err(ThreeMfError::DuplicateMetadata {
                        part: self.part.clone(),
                        at: self.at(end),
                        name,
                    });
                }
                if !in_group {
                    if !name.contains(':') && !WELL_KNOWN_METADATA.contains(&name.as_str()) {
                        self.warnings.push(format!(
                            "{}: metadata {name:?} is neither well known nor namespaced; ignored",
                            self.part
                        ));
                    } else {
                        self.out.metadata.push((name, value));
                    }
                }
            }
            El::BaseMaterials => {
                if let Some((id, n)) = self.base_count.take() {
                    self.out.base_materials.insert(id, n);
                }
            }
            El::Mesh => {
                if let Some(o) = &mut self.object
                    && let Some(span) = &mut o.mesh_span
                {
                    span.end = end as usize;
                }
            }
            El::Object => {
                let Some(o) = self.object.take() else {
                    return Ok(());
                };
                let mut def = o.def;
                def.content = match (o.mesh, o.components) {
                    (Some((mesh, _)), None) => {
                        self.check_mesh(&def, &mesh)?;
                        Content::Mesh(mesh, o.mesh_span.unwrap_or(0..0))
                    }
                    (None, Some(c)) => Content::Components(c),
                    _ => return Err(self.missing("mesh", "object")),
                };
                self.out.index.insert(def.id, self.out.objects.len());
                self.out.objects.push(def);
            }
            _ => {}
        }
        Ok(())
    }
}

/// The value of unprefixed attribute `name`.
fn core_attr<'a>(attrs: &'a [Attr<'a>], name: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|a| a.ns.is_none() && a.local == name)
        .map(|a| a.raw.as_ref())
}

/// The namespace `prefix` is bound to where the reader stands.
fn prefix_namespace(reader: &NsReader<&[u8]>, prefix: &str) -> Option<String> {
    let qname = format!("{prefix}:x");
    match reader.resolver().resolve_attribute(QName(&qname)).0 {
        ResolveResult::Bound(n) => Some(n.0.to_owned()),
        _ => None,
    }
}
