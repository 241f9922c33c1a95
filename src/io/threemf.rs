//! 3MF: the core specification, with the production extension's multi-file layout.
//!
//! A 3MF file is an OPC package (a zip archive): `[Content_Types].xml` names each part's
//! content type, `_rels/.rels` points at the *start part* (the 3D model), and the model part is
//! XML holding resources (objects with a mesh or with components) and a build (the items to
//! print, each an object placed by a 3×4 transform).
//!
//! - [`read`] / [`read_with`] parse a package into a [`Package`]: every zip part is kept, every
//!   model part reachable from the start part (through the production extension's `p:path`)
//!   is parsed and checked. [`Package::to_model`] flattens the build into one
//!   [`Object`](super::Object) per build item.
//! - [`write_model`] writes a new, minimal, deterministic package from a [`Model`].
//! - [`Package::replace_mesh`] and [`Package::write`] write a project back with one object's
//!   mesh replaced and every other part as it was (see the `project` submodule).
//!
//! Markup from known namespaces other than the core one is ignored unless the model lists it
//! in `requiredextensions`; the only extension tabby supports there is the production
//! extension (its `p:path` is how OrcaSlicer and Bambu Studio store each object in
//! `/3D/Objects/*.model`). Its other markup (`p:UUID`) is ignored.
//!
//! Markup compatibility (ECMA-376 Part 3, as core §2.3 uses it): an element or attribute
//! from a namespace the reader does not know is an error
//! ([`ThreeMfError::UnknownNamespace`]) unless `mc:Ignorable` on it or an ancestor lists its
//! prefix; then it is skipped, an element with all its content. `mc:MustUnderstand` naming an
//! unknown namespace is the same error; `mc:AlternateContent` is not supported
//! ([`ThreeMfError::UnsupportedMarkup`]). The known namespaces:
//! - core `http://schemas.microsoft.com/3dmanufacturing/core/2015/02`;
//! - 3MF Consortium extensions under `http://schemas.microsoft.com/3dmanufacturing/`:
//!   materials `material/2015/02`, production `production/2015/06`, slice `slice/2015/07`,
//!   beam lattice `beamlattice/2017/02` and its balls `beamlattice/balls/2020/07`, secure
//!   content `securecontent/2019/04`, triangle sets `trianglesets/2021/07`, mirroring
//!   `mirroring/2021/07`, and volumetric `volumetric/2022/01` (the host its XSD names);
//! - extensions under `http://schemas.3mf.io/3dmanufacturing/`: volumetric
//!   `volumetric/2022/01`, implicit `implicit/2023/12`, boolean operations
//!   `booleanoperations/2023/07`, displacement `displacement/2023/10`;
//! - slicers: PrusaSlicer, SuperSlicer and OrcaSlicer `http://schemas.slic3r.org/3mf/2017/06`
//!   (`slic3rpe:`), Slic3r 1.x `http://link_to_Slic3r_schema.com/2017/06`, Bambu Studio and
//!   OrcaSlicer `http://schemas.bambulab.com/package/2021`, Cura
//!   `http://software.ultimaker.com/xml/cura/3mf/2015/10`, and tabby's own
//!   [`METADATA_NAMESPACE`];
//! - the XML namespace and markup compatibility itself.
//!
//! Unprefixed attributes are in no namespace and are not subject to this rule (Bambu Studio's
//! `paint_color`, `printable`).
//!
//! Where the conformance suite contradicts itself, the reader follows the consumer rules of the
//! specification: unprefixed metadata names that are not well known are ignored with a warning
//! (§3.4.1: "Consumers SHOULD ignore any metadata with a name they do not recognize"). Object
//! ids may be referenced before they are defined (lenient; a cycle is still refused).
//!
//! # References
//! - 3MF Consortium, *3MF Core Specification* 1.3 (chapters 2–6, appendix B schema).
//! - 3MF Consortium, *3MF Production Extension* 1.1 (`p:path`, multi-part models).
//! - ECMA-376 Part 2, *Open Packaging Conventions* (content types, relationships).
//! - ECMA-376 Part 3, *Markup Compatibility and Extensibility* (`mc:Ignorable`,
//!   `mc:MustUnderstand`).
//!
//! # Errors
//! Every malformed input is a [`ThreeMfError`] variant that names the zip entry and, inside
//! XML, the line and column, and the object id, vertex or triangle index where that applies.
//! Sizes are guarded by [`ReadOptions`]: per-entry and total uncompressed bytes (counted on the
//! bytes actually inflated, not the headers), and the triangle count of the flattened build
//! (a component graph can multiply a small file into a huge mesh).

mod flatten;
mod model;
mod opc;
mod paint;
mod parts;
mod project;
mod stamp;
mod writer;
mod xml;

pub use parts::{ObjectPart, PartKind, PartSettings, PartsLayout, PartsPlacement};
pub use writer::{
    METADATA_NAMESPACE, METADATA_PREFIX, WriteOptions, write_model, write_model_parts,
};

use super::{Model, Unit};
use crate::mesh::Mesh;
use std::collections::BTreeMap;
use std::fmt;

/// A place in an XML part: 1-based line and column (in bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct XmlPos {
    /// The line, from 1.
    pub line: u32,
    /// The column, from 1, counted in bytes.
    pub column: u32,
}

impl fmt::Display for XmlPos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// What is wrong with a 3MF file, and where.
///
/// `part` fields are OPC part names (`/3D/3dmodel.model`); `at` is the place inside that part.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThreeMfError {
    /// The bytes are not a readable zip archive.
    #[error("not a zip archive: {reason}")]
    NotZip {
        /// What the zip reader said.
        reason: String,
    },
    /// A zip entry cannot be read (unsupported compression, encryption, bad checksum).
    #[error("zip entry {entry}: {reason}")]
    ZipEntry {
        /// The entry's name.
        entry: String,
        /// What the zip reader said.
        reason: String,
    },
    /// Two zip entries name the same part (OPC part names compare case-insensitively).
    #[error("zip entry {entry} appears twice")]
    DuplicateEntry {
        /// The entry's name.
        entry: String,
    },
    /// An entry inflates to more than the per-entry limit.
    #[error("zip entry {entry} inflates to more than {limit} bytes")]
    EntryTooLarge {
        /// The entry's name.
        entry: String,
        /// The limit, [`ReadOptions::max_entry_bytes`].
        limit: u64,
    },
    /// The entries together inflate to more than the total limit.
    #[error("the package inflates to more than {limit} bytes (at entry {entry})")]
    PackageTooLarge {
        /// The entry being read when the limit was passed.
        entry: String,
        /// The limit, [`ReadOptions::max_total_bytes`].
        limit: u64,
    },
    /// A part the package needs is not there.
    #[error("missing part {part} ({referenced_by})")]
    MissingPart {
        /// The part name.
        part: String,
        /// Who needs it.
        referenced_by: String,
    },
    /// `[Content_Types].xml` does not say what a needed part is.
    #[error("{part}: no content type is declared for it")]
    MissingContentType {
        /// The part name.
        part: String,
    },
    /// A part has a content type other than its role requires.
    #[error("{part}: content type {found:?}, expected {expected}")]
    WrongContentType {
        /// The part name.
        part: String,
        /// The content type its role requires.
        expected: &'static str,
        /// The declared content type.
        found: String,
    },
    /// A part's bytes are not what its content type claims (a "PNG" that is not one).
    #[error("{part}: declared {claimed} but its bytes are not")]
    ContentMismatch {
        /// The part name.
        part: String,
        /// The declared content type.
        claimed: String,
    },
    /// The package root has no relationship to a 3D model part.
    #[error("_rels/.rels has no 3D model relationship (start part)")]
    NoStartPart,
    /// The package root has more than one 3D model relationship.
    #[error("_rels/.rels has more than one 3D model relationship: {first} and {second}")]
    MultipleStartParts {
        /// The first start part.
        first: String,
        /// The second.
        second: String,
    },
    /// A relationship points outside the package (`TargetMode="External"`, a URI scheme or drive).
    #[error("{rels} relationship {id:?}: target {target:?} is outside the package")]
    ExternalTarget {
        /// The relationships part.
        rels: String,
        /// The relationship's `Id`.
        id: String,
        /// Its `Target`.
        target: String,
    },
    /// A model part has more than one PrintTicket relationship (core §2.1.4).
    #[error("{rels}: more than one PrintTicket relationship")]
    MultiplePrintTickets {
        /// The relationships part.
        rels: String,
    },
    /// An XML part is not valid UTF-8 (core §2.3.2 requires UTF-8).
    #[error("{part}: not UTF-8 at byte {offset}")]
    InvalidUtf8 {
        /// The part name.
        part: String,
        /// The byte offset of the first bad sequence.
        offset: usize,
    },
    /// An XML declaration names an encoding other than UTF-8 (core §2.3.2).
    #[error("{part}: declares encoding {encoding:?}; 3MF requires UTF-8")]
    NotUtf8Encoding {
        /// The part name.
        part: String,
        /// The declared encoding.
        encoding: String,
    },
    /// An XML part has a document type declaration, refused against entity expansion (core §2.3.2).
    #[error("{part}:{at}: DOCTYPE is not allowed in 3MF")]
    Doctype {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
    },
    /// An XML part is not well-formed.
    #[error("{part}:{at}: malformed XML: {reason}")]
    Xml {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// What the parser said.
        reason: String,
    },
    /// A namespace prefix is used but never declared.
    #[error("{part}:{at}: undeclared namespace prefix {prefix:?}")]
    UndeclaredPrefix {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The prefix.
        prefix: String,
    },
    /// An element or attribute from a namespace tabby does not know, not declared ignorable by
    /// `mc:Ignorable` on it or an ancestor (core §2.3; ECMA-376 Part 3 §10.1). Also a namespace
    /// listed in `mc:MustUnderstand` that tabby does not know.
    #[error(
        "{part}:{at}: {} is in namespace {namespace:?}, which tabby does not know and no mc:Ignorable covers",
        markup_name(.element, .attribute.as_deref())
    )]
    UnknownNamespace {
        /// The part name.
        part: String,
        /// Where the element starts.
        at: XmlPos,
        /// The element, as written (`vertices`, `v2:extra`).
        element: String,
        /// The attribute as written, when the attribute (not the element) is unknown.
        attribute: Option<Box<str>>,
        /// The unknown namespace.
        namespace: Box<str>,
    },
    /// Markup compatibility markup tabby does not implement: an `mc:` element
    /// (`mc:AlternateContent`) or an `mc:` attribute other than `Ignorable`, `MustUnderstand`,
    /// `ProcessContent`, `PreserveElements` and `PreserveAttributes`.
    #[error("{part}:{at}: markup compatibility {name} is not supported")]
    UnsupportedMarkup {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The element or attribute as written.
        name: String,
    },
    /// An attribute the specification forbids: `xml:space` (core §2.3.4) or any `xsi:` one (§2.3.2).
    #[error("{part}:{at}: attribute {name} is not allowed in 3MF")]
    ForbiddenAttribute {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The attribute as written.
        name: String,
    },
    /// A core element where the schema does not allow it, or a second root element.
    #[error("{part}:{at}: element <{name}> is not allowed inside <{parent}>")]
    UnexpectedElement {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The element.
        name: String,
        /// Its parent (`document` for the root).
        parent: String,
    },
    /// A required element is missing.
    #[error("{part}: <{parent}> has no <{element}>")]
    MissingElement {
        /// The part name.
        part: String,
        /// The missing element.
        element: &'static str,
        /// Where it should have been.
        parent: &'static str,
    },
    /// A required attribute is missing.
    #[error("{part}:{at}: <{element}> has no {attribute} attribute")]
    MissingAttribute {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The element.
        element: &'static str,
        /// The attribute.
        attribute: &'static str,
    },
    /// An attribute's value is not of its type (a number, an id, a unit, an object type...).
    #[error("{part}:{at}: <{element} {attribute}={value:?}>: expected {expected}")]
    InvalidAttribute {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The element.
        element: &'static str,
        /// The attribute.
        attribute: &'static str,
        /// The value as written.
        value: Box<str>,
        /// What was expected.
        expected: &'static str,
    },
    /// A vertex coordinate is NaN or infinite (or overflows a double).
    #[error("{part}:{at}: object {object} vertex {vertex}: coordinate {value:?} is not finite")]
    NonFiniteCoordinate {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The object id.
        object: u32,
        /// The vertex index.
        vertex: usize,
        /// The value as written.
        value: String,
    },
    /// `requiredextensions` names an extension tabby does not implement.
    #[error("{part}: required extension {prefix}={namespace} is not supported")]
    UnsupportedExtension {
        /// The part name.
        part: String,
        /// The prefix listed.
        prefix: String,
        /// The namespace it stands for.
        namespace: String,
    },
    /// Two resources in one model part share an id (core §3.4.2).
    #[error("{part}:{at}: resource id {id} is used twice")]
    DuplicateResourceId {
        /// The part name.
        part: String,
        /// Where the second one is.
        at: XmlPos,
        /// The id.
        id: u32,
    },
    /// Two metadata elements share a name (core §3.4.1).
    #[error("{part}:{at}: metadata {name:?} appears twice")]
    DuplicateMetadata {
        /// The part name.
        part: String,
        /// Where the second one is.
        at: XmlPos,
        /// The name.
        name: String,
    },
    /// A triangle indexes a vertex that does not exist.
    #[error(
        "{part}: object {object} triangle {triangle}: vertex index {index} out of range ({vertices} vertices)"
    )]
    IndexOutOfRange {
        /// The part name.
        part: String,
        /// The object id.
        object: u32,
        /// The triangle index.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// How many vertices the mesh has.
        vertices: usize,
    },
    /// A triangle uses one vertex twice (core §4.1.4.1: v1, v2, v3 MUST be distinct).
    #[error("{part}: object {object} triangle {triangle}: vertex indices are not distinct")]
    DegenerateTriangle {
        /// The part name.
        part: String,
        /// The object id.
        object: u32,
        /// The triangle index.
        triangle: usize,
    },
    /// An object's mesh has too few vertices or triangles (3 and 1; 4 triangles for type model).
    #[error(
        "{part}: object {object}: mesh with {vertices} vertices and {triangles} triangles is empty"
    )]
    EmptyMesh {
        /// The part name.
        part: String,
        /// The object id.
        object: u32,
        /// Its vertex count.
        vertices: usize,
        /// Its triangle count.
        triangles: usize,
    },
    /// An object, component or build item refers to an object or property that does not exist.
    #[error("{part}:{at}: {what} refers to missing id {id} in {target_part}")]
    MissingReference {
        /// The part name of the reference.
        part: String,
        /// Where the reference is.
        at: XmlPos,
        /// What refers (`build item`, `component`, `object pid`, `triangle pid`).
        what: &'static str,
        /// The id.
        id: u32,
        /// The part the id was looked up in.
        target_part: String,
    },
    /// An object has `pindex` but no `pid` (core §4).
    #[error("{part}:{at}: object {object} has pindex but no pid")]
    PindexWithoutPid {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The object id.
        object: u32,
    },
    /// A property index is past the end of its base materials group.
    #[error(
        "{part}:{at}: property index {index} out of range for base materials {pid} ({count} entries)"
    )]
    PropertyIndexOutOfRange {
        /// The part name.
        part: String,
        /// Where.
        at: XmlPos,
        /// The base materials id.
        pid: u32,
        /// The bad index.
        index: u32,
        /// How many base materials the group has.
        count: usize,
    },
    /// Components refer to each other in a loop.
    #[error("{part}: object {object} contains itself through its components")]
    ComponentCycle {
        /// The part name.
        part: String,
        /// An object on the cycle.
        object: u32,
    },
    /// A build item refers to an object of type `other` (one placed by the components of a
    /// `model` object is allowed, and not printed).
    #[error("{part}:{at}: build item refers to object {object} of type other")]
    BuildItemOther {
        /// The part name.
        part: String,
        /// Where the item is.
        at: XmlPos,
        /// The object of type other.
        object: u32,
    },
    /// The flattened build would hold more triangles than allowed.
    #[error("the build flattens to {count} triangles, more than {limit}")]
    TooManyTriangles {
        /// The count (saturating).
        count: u64,
        /// The limit, [`ReadOptions::max_triangles`].
        limit: u64,
    },
    /// A mesh given to the writer cannot be written as valid 3MF.
    #[error("object {object}: cannot write mesh: {reason}")]
    UnwritableMesh {
        /// The object's index in the model (writer) or its id (project).
        object: u32,
        /// What is wrong.
        reason: String,
    },
    /// A caller-supplied metadata key is not an XML name.
    #[error("metadata key {key:?} is not an XML NCName")]
    InvalidMetadataKey {
        /// The key.
        key: String,
    },
    /// [`Package::replace_mesh`] cannot decide what to replace.
    #[error("object {object}: cannot replace its mesh: {reason}")]
    CannotReplace {
        /// The object id in the start part.
        object: u32,
        /// Why.
        reason: String,
    },
    /// The zip writer failed.
    #[error("writing the zip archive failed: {reason}")]
    ZipWrite {
        /// What the zip writer said.
        reason: String,
    },
}

/// `<element>` or `<element attribute>`, for [`ThreeMfError::UnknownNamespace`].
fn markup_name(element: &str, attribute: Option<&str>) -> String {
    match attribute {
        Some(a) => format!("attribute {a} of <{element}>"),
        None => format!("element <{element}>"),
    }
}

/// Limits for [`read_with`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadOptions {
    /// The most bytes one zip entry may inflate to. Default: 1 GiB.
    pub max_entry_bytes: u64,
    /// The most bytes all entries together may inflate to. Default: 2 GiB.
    pub max_total_bytes: u64,
    /// The most triangles the build may flatten to (components can repeat an object many
    /// times). Default: 100 000 000.
    pub max_triangles: u64,
}

impl ReadOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: ReadOptions = ReadOptions {
        max_entry_bytes: 1 << 30,
        max_total_bytes: 2 << 30,
        max_triangles: 100_000_000,
    };
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions::DEFAULT
    }
}

/// What an object is for (core §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectType {
    /// A part to print.
    Model,
    /// Support that the printer may replace.
    Support,
    /// Support printed solid.
    SolidSupport,
    /// An open surface.
    Surface,
    /// Not printable; may not be referenced by the build.
    Other,
}

/// One zip entry, kept as read.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    /// Its index in the source archive.
    pub index: usize,
    /// The zip entry name (the part name without its leading `/`).
    pub entry: String,
    /// The inflated bytes.
    pub data: Vec<u8>,
    /// Whether the entry was stored uncompressed.
    pub stored: bool,
    /// The entry's timestamp, kept on write-back.
    pub modified: Option<zip::DateTime>,
}

/// A 3MF package as read, kept whole so that it can be written back with one mesh replaced.
#[derive(Clone, Debug, Default)]
pub struct Package {
    /// The archive's bytes as read, from which untouched entries are copied on write-back.
    pub(crate) source: std::sync::Arc<[u8]>,
    /// Every zip entry, in archive order.
    pub(crate) parts: Vec<Part>,
    /// The start part's name (`/3D/3dmodel.model`).
    pub(crate) start: String,
    /// Every parsed model part, by part name.
    pub(crate) models: BTreeMap<String, model::ModelPart>,
    /// Warnings gathered while reading.
    pub(crate) warnings: Vec<String>,
    /// Meshes replaced since reading, by (part name, object id), in that object's own frame.
    pub(crate) replaced: BTreeMap<(String, u32), Mesh>,
    /// For each replaced start-part object, the mesh object that holds its geometry.
    pub(crate) replaced_roots: BTreeMap<u32, (String, u32)>,
    /// tabby metadata to write into the start part on write-back, `(key, value)`.
    pub(crate) stamped: Vec<(String, String)>,
    /// Start-part objects replaced by parts since reading, by object id.
    pub(crate) separated: BTreeMap<u32, parts::Separation>,
}

impl Package {
    /// The model's build: one object per build item, flattened into the build's frame.
    pub fn to_model(&self) -> Model {
        flatten::to_model(self)
    }

    /// The unit of the start part's coordinates.
    pub fn unit(&self) -> Unit {
        self.models
            .get(&self.start)
            .map(|m| m.unit)
            .unwrap_or_default()
    }

    /// The start part's name, e.g. `/3D/3dmodel.model`.
    pub fn start_part(&self) -> &str {
        &self.start
    }

    /// Every zip entry's name, in archive order.
    pub fn entries(&self) -> impl Iterator<Item = &str> {
        self.parts.iter().map(|p| p.entry.as_str())
    }

    /// The inflated bytes of a zip entry (`Metadata/thumbnail.png`), as read.
    pub fn entry(&self, name: &str) -> Option<&[u8]> {
        self.parts
            .iter()
            .find(|p| p.entry == name)
            .map(|p| p.data.as_slice())
    }

    /// The start part's model-level metadata, in file order.
    pub fn metadata(&self) -> &[(String, String)] {
        self.models
            .get(&self.start)
            .map(|m| m.metadata.as_slice())
            .unwrap_or(&[])
    }

    /// Warnings gathered while reading (also copied into [`Model::warnings`]).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The ids of the start part's objects, in file order, with their names and types.
    pub fn objects(&self) -> Vec<(u32, Option<&str>, ObjectType)> {
        self.models
            .get(&self.start)
            .map(|m| {
                m.objects
                    .iter()
                    .map(|o| (o.id, o.name.as_deref(), o.kind))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// Object `id` of the start part as one mesh in its own frame (before any build item's
    /// transform), its components flattened, in the start part's unit. `None` if there is no
    /// such object.
    pub fn object_mesh(&self, id: u32) -> Option<Mesh> {
        flatten::object_mesh(self, id)
    }

    /// The transforms of the start part's build items that place object `id` of the start
    /// part on the build plate, in file order.
    pub fn placements(&self, id: u32) -> Vec<glam::DAffine3> {
        self.models.get(&self.start).map_or_else(Vec::new, |start| {
            start
                .build
                .iter()
                .filter(|item| {
                    item.object == id && item.path.as_deref().is_none_or(|p| p == self.start)
                })
                .map(|item| item.transform)
                .collect()
        })
    }
}

/// Reads a 3MF file's bytes with [`ReadOptions::DEFAULT`].
///
/// # Errors
/// [`ThreeMfError`] when the bytes are not a valid 3MF package.
pub fn read(bytes: &[u8]) -> Result<Package, ThreeMfError> {
    read_with(bytes, &ReadOptions::DEFAULT)
}

/// Reads a 3MF file's bytes within the given limits.
///
/// # Errors
/// [`ThreeMfError`] when the bytes are not a valid 3MF package or pass a limit.
pub fn read_with(bytes: &[u8], options: &ReadOptions) -> Result<Package, ThreeMfError> {
    let mut package = opc::read_package(bytes, options)?;
    flatten::check(&package, options)?;
    package.warnings.sort();
    package.warnings.dedup();
    Ok(package)
}
