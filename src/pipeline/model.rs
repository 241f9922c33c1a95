//! The model side of a run: reading the objects to texture, and writing the result back.

use super::parts::part_names;
use super::{HintsText, ObjectJob, PipelineError};
use crate::hints::{Hints, ObjectRef, TexturePointer};
use crate::io::threemf::{self, ObjectPart, Package, PartSettings, PartsPlacement, WriteOptions};
use crate::io::{self, Format, Model, Object, ReadError, Unit};
use crate::mesh::Mesh;
use crate::mesh::weld::{WeldOptions, weld};
use std::path::Path;

/// One object of the model, as the hints can name it.
pub struct Target {
    /// Its name, or `#id`, or `#index`.
    pub label: String,
    /// Its name in the file.
    pub name: Option<String>,
    /// Its 3MF id.
    pub id: Option<u32>,
    /// Its mesh as the file stores it, in its own frame: once a part is chosen, that part's.
    pub mesh: Mesh,
    /// Its parts as its slicer lists them, when it is a 3MF object (one for an object that is
    /// not made of parts); empty for an STL or OBJ object.
    pub parts: Vec<ObjectPart>,
    /// The part the textures go on, once chosen (an index into `parts`).
    pub part: Option<usize>,
    /// Where the build plate holds it: each build item's map from its frame to the plate's
    /// (one identity for an STL or OBJ, whose frame is the plate's).
    pub placements: Vec<glam::DAffine3>,
}

/// The model as read.
pub enum Source {
    /// A 3MF package, written back with its meshes replaced.
    ThreeMf(Box<Package>),
    /// An STL or OBJ model, written as a new 3MF.
    Plain(Model),
}

/// Reads the model (a regular file of at most `limit` bytes): its objects (each in its own
/// frame) and its unit.
pub fn load(
    path: &Path,
    format: Format,
    hints: &Hints,
    limit: u64,
) -> Result<(Source, Vec<Target>, Unit), PipelineError> {
    let (source, targets, stored) = read(path, format, limit)?;
    let unit = hints.model_unit(format, stored)?;
    Ok((source, targets, unit))
}

/// Reads the model (a regular file of at most `limit` bytes): its objects (each in its own
/// frame) and the unit the file states ([`Hints::model_unit`] decides the one in force).
pub fn read(
    path: &Path,
    format: Format,
    limit: u64,
) -> Result<(Source, Vec<Target>, Unit), PipelineError> {
    if format == Format::ThreeMf {
        let bytes = io::read_bytes(path, limit)?;
        let package = threemf::read(&bytes).map_err(|source| ReadError::ThreeMf {
            path: path.to_owned(),
            source,
        })?;
        let unit = package.unit();
        let model = package.to_model();
        let mut targets: Vec<Target> = Vec::new();
        for o in &model.objects {
            let Some(id) = o.id else { continue };
            if targets.iter().any(|t| t.id == Some(id)) {
                continue;
            }
            let Some(mesh) = package.object_mesh(id) else {
                continue;
            };
            targets.push(Target {
                label: o.name.clone().unwrap_or_else(|| format!("#{id}")),
                name: o.name.clone(),
                id: Some(id),
                placements: package.placements(id),
                parts: package.slicer_parts(id).unwrap_or_default(),
                part: None,
                mesh,
            });
        }
        Ok((Source::ThreeMf(Box::new(package)), targets, unit))
    } else {
        let model = io::read_path_limited(path, limit)?;
        let unit = model.unit;
        let targets = model
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| Target {
                label: o.name.clone().unwrap_or_else(|| format!("#{}", i + 1)),
                name: o.name.clone(),
                id: None,
                mesh: o.mesh.clone(),
                placements: vec![glam::DAffine3::IDENTITY],
                parts: Vec::new(),
                part: None,
            })
            .collect();
        Ok((Source::Plain(model), targets, unit))
    }
}

/// The object a texture names (or the only one).
pub fn pick_object(
    targets: &[Target],
    wanted: Option<&ObjectRef>,
    located: &HintsText,
    texture: usize,
) -> Result<usize, PipelineError> {
    let list = || {
        targets
            .iter()
            .map(|t| match (t.id, &t.name) {
                (Some(id), Some(n)) => format!("{n:?} (id {id})"),
                (Some(id), None) => format!("id {id}"),
                (None, Some(n)) => format!("{n:?}"),
                (None, None) => t.label.clone(),
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let found = match wanted {
        None if targets.len() == 1 => return Ok(0),
        None => {
            return Err(PipelineError::Object {
                at: located.at(texture, TexturePointer::Texture),
                message: format!(
                    "the model has {} objects; say which with \"object\": {}",
                    targets.len(),
                    list()
                ),
            });
        }
        Some(ObjectRef::Name(n)) => targets.iter().position(|t| t.name.as_deref() == Some(n)),
        Some(ObjectRef::Id(id)) => targets.iter().position(|t| t.id == Some(*id)),
    };
    found.ok_or_else(|| PipelineError::Object {
        at: located.at(texture, TexturePointer::Object),
        message: format!("the model has no such object; it has {}", list()),
    })
}

/// The output 3MF: the package written back with the objects' textured meshes (taken out of
/// `objects`), or a new package. An object with a texture part is written as two parts named
/// by [`part_names`], the base (its mesh) and the texture; where they went is recorded in
/// [`ObjectJob::placement`]. The texture part is printed by `texture_extruder` where one is
/// given (the caller has checked that the package can say so).
pub fn encode(
    source: Source,
    objects: &mut [ObjectJob],
    unit: Unit,
    metadata: Vec<(String, String)>,
    texture_extruder: Option<std::num::NonZeroU32>,
) -> Result<Vec<u8>, PipelineError> {
    match source {
        Source::ThreeMf(mut package) => {
            package
                .set_metadata(&metadata)
                .map_err(PipelineError::Encode)?;
            for object in objects.iter_mut() {
                let (Some(mesh), Some(id)) = (object.mesh.take(), object.target.id) else {
                    continue;
                };
                // The part the textures went on, when the object is made of parts.
                let part = (object.target.parts.len() > 1).then(|| object.target.part.unwrap_or(0));
                match object.texture_part.take() {
                    Some(texture) => {
                        let parts = two_parts(&object.target, mesh, texture);
                        let settings = [
                            PartSettings::DEFAULT,
                            PartSettings {
                                extruder: texture_extruder,
                            },
                        ];
                        let placed = package
                            .replace_part_with_parts(id, part.unwrap_or(0), &parts, &settings)
                            .map_err(|e| PipelineError::SeparateVolume {
                                at: None,
                                message: format!("object {}: {e}", object.target.label),
                            })?;
                        object.placement = Some(placed);
                    }
                    None => match part {
                        Some(k) => package.replace_part_mesh(id, k, &mesh),
                        None => package.replace_mesh(id, &mesh),
                    }
                    .map_err(PipelineError::Encode)?,
                }
            }
            package.write().map_err(PipelineError::Encode)
        }
        Source::Plain(model) => encode_plain(model, objects, unit, metadata),
    }
}

/// A new package for an STL or OBJ model: every object (welded, and textured where a texture
/// went on it), in the model's order.
fn encode_plain(
    model: Model,
    objects: &mut [ObjectJob],
    unit: Unit,
    metadata: Vec<(String, String)>,
) -> Result<Vec<u8>, PipelineError> {
    let mut split: Vec<Vec<Object>> = Vec::with_capacity(model.objects.len());
    let mut written = Vec::with_capacity(model.objects.len());
    for (o, object) in model.objects.into_iter().zip(objects.iter_mut()) {
        let mesh =
            (object.mesh.take()).unwrap_or_else(|| weld(&o.mesh, &WeldOptions::DEFAULT).mesh);
        match object.texture_part.take() {
            Some(texture) => {
                split.push(two_parts(&object.target, mesh, texture));
                written.push(Object {
                    mesh: Mesh::default(),
                    ..o
                });
            }
            None => {
                split.push(Vec::new());
                written.push(Object { mesh, ..o });
            }
        }
    }
    let out = Model {
        unit,
        objects: written,
        warnings: Vec::new(),
    };
    let (bytes, ids) = threemf::write_model_parts(
        &out,
        &split,
        &WriteOptions {
            metadata,
            ..WriteOptions::DEFAULT
        },
    )
    .map_err(PipelineError::Encode)?;
    for (ids, object) in ids.into_iter().zip(objects.iter_mut()) {
        if !ids.is_empty() {
            object.placement = Some(PartsPlacement::Components { ids });
        }
    }
    Ok(bytes)
}

/// An object's base and texture part, named by [`part_names`].
fn two_parts(target: &Target, base: Mesh, texture: Mesh) -> Vec<Object> {
    [base, texture]
        .into_iter()
        .zip(part_names(target))
        .map(|(mesh, name)| Object {
            name: Some(name),
            id: None,
            mesh,
        })
        .collect()
}
