//! The build, flattened: references between objects checked (missing ids, cycles, build
//! items of type `other` (an `other` object under components is allowed and left out of the
//! printed mesh), the triangle count the component graph multiplies to), then each
//! build item's object tree turned into one mesh in the build's frame.
//!
//! Objects are keyed by (part name, id): ids are scoped to their model part, and the
//! production extension's `p:path` moves a reference into another part. A transform with a
//! negative determinant mirrors, so the triangles under it are re-wound to stay outward-facing
//! (core §3.3). A part whose `unit` differs from the start part's is scaled into the start
//! part's unit.
//!
//! Complexity: the checks are linear in objects plus references (memoised depth-first search);
//! flattening is linear in the output.

use super::model::{Content, ModelPart, Reference};
use super::{ObjectType, Package, ReadOptions, ThreeMfError};
use crate::io::{Model, Object};
use crate::mesh::Mesh;
use glam::DAffine3;
use std::collections::HashMap;

type Key = (String, u32);

/// The part a reference from `part` points into.
fn target_part<'a>(part: &'a str, r: &'a Reference) -> &'a str {
    r.path.as_deref().unwrap_or(part)
}

/// The part a component of `part` points into, and the frame it is placed in there: the
/// parent's frame, the component's transform, and the scale between the two parts' units.
fn component_frame<'a>(
    package: &Package,
    part: &'a str,
    c: &'a Reference,
    to_frame: DAffine3,
) -> (&'a str, DAffine3) {
    let tp = target_part(part, c);
    let scale = if tp == part {
        DAffine3::IDENTITY
    } else {
        DAffine3::from_scale(glam::DVec3::splat(
            unit_scale(package, tp) / unit_scale(package, part),
        ))
    };
    (tp, to_frame * c.transform * scale)
}

/// Per object: how many triangles it flattens to.
#[derive(Clone, Copy)]
struct Summary {
    triangles: u64,
}

/// Checks every reference of every model part; see the module docs.
pub fn check(package: &Package, options: &ReadOptions) -> Result<(), ThreeMfError> {
    let mut done: HashMap<Key, Summary> = HashMap::new();
    let mut on_path: Vec<Key> = Vec::new();
    for (name, part) in &package.models {
        for o in &part.objects {
            visit(package, name, o.id, &mut done, &mut on_path)?;
        }
    }
    let start = &package.models[&package.start];
    let mut total: u64 = 0;
    for item in &start.build {
        let tp = target_part(&package.start, item);
        resolve(package, &package.start, tp, item)?;
        let s = done[&(tp.to_owned(), item.object)];
        // Only the item's own object may not be `other` (core §3.4.3.1, as lib3mf reads
        // it): OrcaSlicer and Bambu Studio write modifiers and negative volumes as `other`
        // mesh objects placed by the components of a `model` object.
        let own = package.models.get(tp).and_then(|m| m.object(item.object));
        if own.is_some_and(|o| o.kind == ObjectType::Other) {
            return Err(ThreeMfError::BuildItemOther {
                part: package.start.clone(),
                at: item.at,
                object: item.object,
            });
        }
        total = total.saturating_add(s.triangles);
    }
    if total > options.max_triangles {
        return Err(ThreeMfError::TooManyTriangles {
            count: total,
            limit: options.max_triangles,
        });
    }
    Ok(())
}

/// Looks up the object `r` refers to from `part`.
fn resolve<'p>(
    package: &'p Package,
    part: &str,
    target: &str,
    r: &Reference,
) -> Result<&'p ModelPart, ThreeMfError> {
    let missing = || ThreeMfError::MissingReference {
        part: part.to_owned(),
        at: r.at,
        what: if part == target && r.path.is_none() {
            "object"
        } else {
            "p:path object"
        },
        id: r.object,
        target_part: target.to_owned(),
    };
    let tp = package.models.get(target).ok_or_else(missing)?;
    tp.object(r.object).ok_or_else(missing)?;
    Ok(tp)
}

fn visit(
    package: &Package,
    part: &str,
    id: u32,
    done: &mut HashMap<Key, Summary>,
    on_path: &mut Vec<Key>,
) -> Result<Summary, ThreeMfError> {
    let key = (part.to_owned(), id);
    if let Some(s) = done.get(&key) {
        return Ok(*s);
    }
    if on_path.contains(&key) {
        return Err(ThreeMfError::ComponentCycle {
            part: part.to_owned(),
            object: id,
        });
    }
    let mp = &package.models[part];
    let Some(o) = mp.object(id) else {
        return Ok(Summary { triangles: 0 });
    };
    let summary = match &o.content {
        Content::Mesh(m, _) => Summary {
            triangles: m.triangles.len() as u64,
        },
        Content::Components(cs) => {
            on_path.push(key.clone());
            let mut s = Summary { triangles: 0 };
            for c in cs {
                let tp = target_part(part, c);
                resolve(package, part, tp, c)?;
                let cs = visit(package, tp, c.object, done, on_path)?;
                s.triangles = s.triangles.saturating_add(cs.triangles);
            }
            on_path.pop();
            s
        }
    };
    done.insert(key, summary);
    Ok(summary)
}

/// The scale from `part`'s unit into the start part's.
fn unit_scale(package: &Package, part: &str) -> f64 {
    let from = package.models[part].unit.in_mm();
    from / package.unit().in_mm()
}

/// Appends object (`part`, `id`) to `out`, mapped by `to_frame`. Objects of type `other` under
/// its components (a slicer's modifiers and negative volumes) are not printed, and left out,
/// as are the mesh objects in `skip` (those OrcaSlicer's config says are not printed, which it
/// writes as `type="model"`).
fn append(
    package: &Package,
    part: &str,
    id: u32,
    to_frame: DAffine3,
    skip: &[u32],
    out: &mut Mesh,
) {
    let Some(o) = package.models[part].object(id) else {
        return;
    };
    match &o.content {
        Content::Mesh(m, _) => {
            let mesh = package.replaced.get(&(part.to_owned(), id)).unwrap_or(m);
            let flip = to_frame.matrix3.determinant() < 0.0;
            out.append(&mesh.transformed(|p| to_frame.transform_point3(p), flip));
        }
        Content::Components(cs) => {
            for c in cs {
                let (tp, frame) = component_frame(package, part, c, to_frame);
                let kind = package.models.get(tp).and_then(|m| m.object(c.object));
                if kind.is_some_and(|o| o.kind == ObjectType::Other) || skip.contains(&c.object) {
                    continue;
                }
                append(package, tp, c.object, frame, skip, out);
            }
        }
    }
}

/// One [`Object`] per build item of the start part.
pub fn to_model(package: &Package) -> Model {
    let Some(start) = package.models.get(&package.start) else {
        return Model::default();
    };
    let mut objects = Vec::with_capacity(start.build.len());
    for item in &start.build {
        let tp = target_part(&package.start, item);
        let Some(o) = package.models.get(tp).and_then(|m| m.object(item.object)) else {
            continue;
        };
        let scale = DAffine3::from_scale(glam::DVec3::splat(unit_scale(package, tp)));
        let mut mesh = Mesh::default();
        let skip = not_printed(package, tp, item.object);
        append(
            package,
            tp,
            item.object,
            item.transform * scale,
            &skip,
            &mut mesh,
        );
        let config_name = || {
            let config = package.entry(super::parts::bambu::BAMBU_CONFIG)?;
            super::parts::bambu::object_name(config, item.object)
        };
        objects.push(Object {
            name: o.name.clone().or_else(config_name),
            id: Some(item.object),
            mesh,
        });
    }
    Model {
        unit: start.unit,
        objects,
        warnings: package.warnings.clone(),
    }
}

/// Object `id` of the start part in its own frame.
pub fn object_mesh(package: &Package, id: u32) -> Option<Mesh> {
    package.models.get(&package.start)?.object(id)?;
    let mut mesh = Mesh::default();
    let skip = not_printed(package, &package.start, id);
    append(
        package,
        &package.start.clone(),
        id,
        DAffine3::IDENTITY,
        &skip,
        &mut mesh,
    );
    Some(mesh)
}

/// The mesh objects under object (`part`, `id`) that the slicer's config says are not
/// printed; only an object of the start part has them.
fn not_printed(package: &Package, part: &str, id: u32) -> Vec<u32> {
    if part == package.start {
        super::parts::bambu::not_printed(package, id)
    } else {
        Vec::new()
    }
}

/// The mesh objects under object (`part`, `id`), each with the map from its frame into the
/// frame of (`part`, `id`), in order.
pub fn leaves(package: &Package, part: &str, id: u32) -> Vec<(Key, DAffine3)> {
    let mut out = Vec::new();
    collect_leaves(package, part, id, DAffine3::IDENTITY, &mut out);
    out
}

fn collect_leaves(
    package: &Package,
    part: &str,
    id: u32,
    to_frame: DAffine3,
    out: &mut Vec<(Key, DAffine3)>,
) {
    let Some(o) = package.models.get(part).and_then(|m| m.object(id)) else {
        return;
    };
    match &o.content {
        Content::Mesh(..) => out.push(((part.to_owned(), id), to_frame)),
        Content::Components(cs) => {
            for c in cs {
                let (tp, frame) = component_frame(package, part, c, to_frame);
                collect_leaves(package, tp, c.object, frame, out);
            }
        }
    }
}

/// Object `id` of the start part as the mesh objects under it, each in the object's frame.
pub fn object_parts(package: &Package, id: u32) -> Option<Vec<Object>> {
    package.models.get(&package.start)?.object(id)?;
    let mut out = Vec::new();
    for ((part, leaf), to_frame) in leaves(package, &package.start, id) {
        let Some(o) = package.models.get(&part).and_then(|m| m.object(leaf)) else {
            continue;
        };
        let mut mesh = Mesh::default();
        append(package, &part, leaf, to_frame, &[], &mut mesh);
        out.push(Object {
            name: o.name.clone(),
            id: Some(leaf),
            mesh,
        });
    }
    Some(out)
}
