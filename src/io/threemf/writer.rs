//! The writer for new 3MF files: one model part at `/3D/3dmodel.model`, one object and one
//! build item per [`Model`] object, coordinates in millimetres.
//!
//! An object may instead be written as parts ([`write_model_parts`]): each part a mesh object
//! of its own, and the object a components object that places them all (3MF core §4.2, the
//! way Bambu Studio and OrcaSlicer store the parts of one object). Objects are numbered from 1
//! in file order, each part just before the object it belongs to, since a component may only
//! refer to an object defined before it.
//!
//! Output is deterministic: the same model and options give the same bytes, whatever the
//! number of threads formatting the meshes (see the `mesh` submodule). Parts are written in a
//! fixed order with the zip epoch (1980-01-01 00:00) as their time and mode 0644; coordinates
//! use the shortest representation that reads back to the same `f64`, as Rust's `Display`
//! writes it (never an exponent; `-0` is written `0`); metadata is written in the order given.
//!
//! Metadata: the well-known `Application` (`tabby <version>`), then tabby's own keys under the
//! prefix [`METADATA_PREFIX`] bound to [`METADATA_NAMESPACE`]: `tabby:version` (the crate
//! version) and each caller-supplied pair as `tabby:<key>`.
//!
//! # Errors
//! [`ThreeMfError::UnwritableMesh`] for a mesh the core specification does not allow (no
//! triangles, an index out of range, a repeated index in a triangle, a non-finite coordinate);
//! [`ThreeMfError::InvalidMetadataKey`] for a key that is not an NCName.

use super::ThreeMfError;
use super::model::CORE_NS;
use super::opc::{MODEL_TYPE, RELS_TYPE, START_REL};
use super::xml;
use crate::io::{Model, Object};
use crate::mesh::Mesh;
use std::fmt::Write as _;
use std::io::Write as _;

pub(crate) mod mesh;

/// The namespace of tabby's own metadata names.
pub const METADATA_NAMESPACE: &str = "urn:tabby:3mf:2026";
/// The prefix tabby's metadata names use.
pub const METADATA_PREFIX: &str = "tabby";

/// Options for [`write_model`].
#[derive(Clone, Debug, PartialEq)]
pub struct WriteOptions {
    /// The deflate level, 0 (stored) to 9. On a million-triangle sphere (94 MB of XML, the
    /// `measure_writer` test, best of three on the 2-core build machine under a load of about
    /// 6), the whole write took 0.39 s stored, 0.75 s at level 1 (19.8 MB), 0.85 s at level 2
    /// (12.8 MB), 1.04 s at level 3 (11.0 MB) and 2.15 s at level 6 (10.5 MB); level 9 is
    /// about 10.3 MB at over twice the time of 6. Deflate is most of the time at every level.
    /// Default: 3.
    pub compression_level: u8,
    /// Extra metadata, written as `tabby:<key>` in this order. Keys must be NCNames.
    /// Default: none.
    pub metadata: Vec<(String, String)>,
    /// The `Title` metadata. Default: none.
    pub title: Option<String>,
    /// A `CreationDate` value (e.g. `2026-01-31`); none by default, so that output depends only
    /// on its input. Default: none.
    pub creation_date: Option<String>,
}

impl WriteOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: WriteOptions = WriteOptions {
        compression_level: 3,
        metadata: Vec::new(),
        title: None,
        creation_date: None,
    };
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions::DEFAULT
    }
}

/// `[Content_Types].xml` of a package holding only rels and model parts.
pub const CONTENT_TYPES: &str = concat!(
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
    "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n",
    " <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n",
    " <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n",
    "</Types>\n"
);

/// Writes a new 3MF package holding `model`.
///
/// # Errors
/// See the module docs.
pub fn write_model(model: &Model, options: &WriteOptions) -> Result<Vec<u8>, ThreeMfError> {
    write_model_parts(model, &[], options).map(|(bytes, _)| bytes)
}

/// Writes a new 3MF package holding `model`, where `parts[i]`, when given and not empty,
/// replaces the mesh of object `i` by parts: one mesh object per part (named by its `name`),
/// placed by a components object that keeps the object's name. Returns the package and, per
/// object, the ids of its parts' mesh objects (empty for an object written as one mesh).
///
/// # Errors
/// See the module docs.
pub fn write_model_parts(
    model: &Model,
    parts: &[Vec<Object>],
    options: &WriteOptions,
) -> Result<(Vec<u8>, Vec<Vec<u32>>), ThreeMfError> {
    debug_assert!(CONTENT_TYPES.contains(RELS_TYPE) && CONTENT_TYPES.contains(MODEL_TYPE));
    for (key, _) in &options.metadata {
        if !xml::is_ncname(key) {
            return Err(ThreeMfError::InvalidMetadataKey { key: key.clone() });
        }
    }
    let scale = model.unit.in_mm();
    let parts_of = |i: usize| parts.get(i).map_or(&[][..], Vec::as_slice);
    let ids = object_ids((0..model.objects.len()).map(|i| parts_of(i).len()));
    for (i, o) in model.objects.iter().enumerate() {
        if parts_of(i).is_empty() {
            check_mesh(&o.mesh, ids[i].1)?;
        }
        for (p, &id) in parts_of(i).iter().zip(&ids[i].0) {
            check_mesh(&p.mesh, id)?;
        }
    }
    let estimate = size_estimate(model, &parts_of);
    let level = options.compression_level;
    let capacity = if level == 0 { estimate } else { estimate / 4 };
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::with_capacity(capacity)))
        .set_auto_large_file();
    let rels = root_rels("/3D/3dmodel.model");
    for (name, data) in [
        ("[Content_Types].xml", CONTENT_TYPES.as_bytes()),
        ("_rels/.rels", rels.as_bytes()),
    ] {
        w.start_file(name, entry_options(level, None, data.len()))
            .map_err(|e| zip_error(&e))?;
        w.write_all(data).map_err(|e| zip_error(&e))?;
    }
    w.start_file("3D/3dmodel.model", entry_options(level, None, estimate))
        .map_err(|e| zip_error(&e))?;
    let mut s = model_header(options);
    s.push_str(" <resources>\n");
    for (i, o) in model.objects.iter().enumerate() {
        let (part_ids, id) = &ids[i];
        let meshes: Vec<(u32, Option<&String>, &Mesh)> = if part_ids.is_empty() {
            vec![(*id, o.name.as_ref(), &o.mesh)]
        } else {
            parts_of(i)
                .iter()
                .zip(part_ids)
                .map(|(p, &pid)| (pid, p.name.as_ref(), &p.mesh))
                .collect()
        };
        for (mesh_id, name, m) in meshes {
            object_tag(&mut s, mesh_id, name);
            s.push_str("   ");
            w.write_all(std::mem::take(&mut s).as_bytes())
                .map_err(|e| zip_error(&e))?;
            mesh::write_mesh(m, scale, "   ", &mut |piece: &[u8]| w.write_all(piece))
                .map_err(|e| zip_error(&e))?;
            s.push_str("\n  </object>\n");
        }
        if !part_ids.is_empty() {
            object_tag(&mut s, *id, o.name.as_ref());
            s.push_str("   <components>\n");
            for pid in part_ids {
                let _ = writeln!(s, "    <component objectid=\"{pid}\"/>");
            }
            s.push_str("   </components>\n  </object>\n");
        }
    }
    s.push_str(" </resources>\n <build>\n");
    for (_, id) in &ids {
        let _ = writeln!(s, "  <item objectid=\"{id}\"/>");
    }
    s.push_str(" </build>\n</model>\n");
    w.write_all(s.as_bytes()).map_err(|e| zip_error(&e))?;
    let bytes = w.finish().map_err(|e| zip_error(&e))?.into_inner();
    Ok((bytes, ids.into_iter().map(|(p, _)| p).collect()))
}

/// About the size of the model part in bytes: every mesh written, whole or as parts.
fn size_estimate<'a>(model: &'a Model, parts_of: &dyn Fn(usize) -> &'a [Object]) -> usize {
    4096 + model
        .objects
        .iter()
        .enumerate()
        .flat_map(|(i, o)| {
            let own = parts_of(i).is_empty().then_some(&o.mesh);
            own.into_iter().chain(parts_of(i).iter().map(|p| &p.mesh))
        })
        .map(|m| m.positions.len() * 70 + m.triangles.len() * 45)
        .sum::<usize>()
}

/// Appends an `<object>` start tag of `id` and `name`, and a newline.
fn object_tag(s: &mut String, id: u32, name: Option<&String>) {
    let _ = write!(s, "  <object id=\"{id}\" type=\"model\"");
    if let Some(n) = name {
        let _ = write!(s, " name=\"{}\"", xml::escape(n));
    }
    s.push_str(">\n");
}

/// Ids in file order, per object: its parts' mesh objects (`parts` of them), then its own.
fn object_ids(parts: impl Iterator<Item = usize>) -> Vec<(Vec<u32>, u32)> {
    let mut ids: Vec<(Vec<u32>, u32)> = Vec::new();
    let mut next = 1u32;
    for n in parts {
        let part_ids: Vec<u32> = (next..next + n as u32).collect();
        next += part_ids.len() as u32;
        ids.push((part_ids, next));
        next += 1;
    }
    ids
}

/// The model part up to its resources: the XML declaration, the `<model>` tag and the
/// metadata (the application, title, creation date, the tool's version and `options.metadata`).
fn model_header(options: &WriteOptions) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"{CORE_NS}\" xmlns:{METADATA_PREFIX}=\"{METADATA_NAMESPACE}\">"
    );
    let version = env!("CARGO_PKG_VERSION");
    let mut meta = |name: &str, value: &str| {
        let _ = writeln!(
            s,
            " <metadata name=\"{}\">{}</metadata>",
            xml::escape(name),
            xml::escape(value)
        );
    };
    meta("Application", &format!("tabby {version}"));
    if let Some(t) = &options.title {
        meta("Title", t);
    }
    if let Some(d) = &options.creation_date {
        meta("CreationDate", d);
    }
    meta(&format!("{METADATA_PREFIX}:version"), version);
    for (k, v) in &options.metadata {
        meta(&format!("{METADATA_PREFIX}:{k}"), v);
    }
    s
}

fn zip_error(e: &dyn std::fmt::Display) -> ThreeMfError {
    ThreeMfError::ZipWrite {
        reason: e.to_string(),
    }
}

/// `_rels/.rels` pointing at `start`.
fn root_rels(start: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n <Relationship Target=\"{start}\" Id=\"rel0\" Type=\"{START_REL}\"/>\n</Relationships>\n"
    )
}

/// Checks that `mesh` is writable as a core mesh; `object` names it in the error.
pub fn check_mesh(mesh: &Mesh, object: u32) -> Result<(), ThreeMfError> {
    let bad = |reason: String| Err(ThreeMfError::UnwritableMesh { object, reason });
    if mesh.triangles.is_empty() || mesh.positions.len() < 3 {
        return bad("the mesh is empty".into());
    }
    if mesh.positions.len() >= 1 << 31 || mesh.triangles.len() >= 1 << 31 {
        return bad("more than 2^31 vertices or triangles".into());
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return bad(format!("vertex {i} is not finite"));
    }
    let n = mesh.positions.len();
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        if [a, b, c].iter().any(|&v| v as usize >= n) {
            return bad(format!("triangle {t} indexes past {n} vertices"));
        }
        if a == b || b == c || a == c {
            return bad(format!("triangle {t} repeats a vertex"));
        }
    }
    Ok(())
}

/// `<mesh>…</mesh>` for `mesh`, coordinates multiplied by `scale`, each line after the first
/// indented by `indent`; no newline after the closing tag.
pub fn mesh_xml(mesh: &Mesh, scale: f64, indent: &str) -> Vec<u8> {
    mesh::mesh_bytes(mesh, scale, indent)
}

/// The zip options of one entry: stored at level 0, else deflated at `level` (at most 9).
pub fn entry_options(
    level: u8,
    modified: Option<zip::DateTime>,
    len: usize,
) -> zip::write::SimpleFileOptions {
    let base = zip::write::SimpleFileOptions::default()
        .last_modified_time(modified.unwrap_or_default())
        .unix_permissions(0o644)
        .large_file(len as u64 >= u32::MAX as u64);
    if level == 0 {
        base.compression_method(zip::CompressionMethod::Stored)
    } else {
        base.compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(i64::from(level.min(9))))
    }
}
