//! The mesh elements (core §4.1): vertices, triangles, and the checks on a finished mesh
//! (enough vertices and triangles, indices in range) and on property references.

use super::super::xml::Attr;
use super::xml::{self, NumberError};
use super::{El, ObjectDef, ObjectType, OpenObject, Parser, ThreeMfError};
use crate::mesh::{Mesh, Vec3};

impl Parser<'_> {
    pub(super) fn vertex(&mut self, attrs: &[Attr<'_>], offset: u64) -> Result<(), ThreeMfError> {
        let mut xyz = [0.0; 3];
        for (i, name) in ["x", "y", "z"].into_iter().enumerate() {
            let raw = self.required(attrs, El::Vertex, name, offset)?;
            xyz[i] = match xml::number(raw) {
                Ok(v) => v,
                Err(NumberError::Invalid) => {
                    return Err(self.invalid(offset, "vertex", name, raw, "a decimal number"));
                }
                Err(NumberError::NonFinite) => {
                    let (object, vertex) = match &self.object {
                        Some(OpenObject {
                            def,
                            mesh: Some((m, _)),
                            ..
                        }) => (def.id, m.positions.len()),
                        _ => (0, 0),
                    };
                    return Err(ThreeMfError::NonFiniteCoordinate {
                        part: self.part.clone(),
                        at: self.at(offset),
                        object,
                        vertex,
                        value: raw.to_owned(),
                    });
                }
            };
        }
        if let Some(OpenObject {
            mesh: Some((m, _)), ..
        }) = &mut self.object
        {
            m.positions.push(Vec3::from_array(xyz));
        }
        Ok(())
    }

    pub(super) fn triangle(&mut self, attrs: &[Attr<'_>], offset: u64) -> Result<(), ThreeMfError> {
        let mut v = [0u32; 3];
        for (i, name) in ["v1", "v2", "v3"].into_iter().enumerate() {
            let raw = self.required(attrs, El::Triangle, name, offset)?;
            v[i] = xml::index(raw)
                .ok_or_else(|| self.invalid(offset, "triangle", name, raw, "a vertex index"))?;
        }
        let pid = self.opt_index(attrs, El::Triangle, "pid", offset)?;
        let p1 = self.opt_index(attrs, El::Triangle, "p1", offset)?;
        let object_has_pid = self.object.as_ref().is_some_and(|o| o.has_pid);
        if let Some(pid) = pid {
            self.out.property_refs.push((pid, p1, self.at(offset)));
        } else if p1.is_some() && !object_has_pid {
            let object = self.object.as_ref().map_or(0, |o| o.def.id);
            return Err(ThreeMfError::PindexWithoutPid {
                part: self.part.clone(),
                at: self.at(offset),
                object,
            });
        }
        if let Some(OpenObject {
            def,
            mesh: Some((m, _)),
            ..
        }) = &mut self.object
        {
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
                return Err(ThreeMfError::DegenerateTriangle {
                    part: self.part.clone(),
                    object: def.id,
                    triangle: m.triangles.len(),
                });
            }
            m.triangles.push(v);
        }
        Ok(())
    }

    pub(super) fn check_mesh(&self, def: &ObjectDef, mesh: &Mesh) -> Result<(), ThreeMfError> {
        let min_triangles = if def.kind == ObjectType::Model { 4 } else { 1 };
        if mesh.positions.len() < 3 || mesh.triangles.len() < min_triangles {
            return Err(ThreeMfError::EmptyMesh {
                part: self.part.clone(),
                object: def.id,
                vertices: mesh.positions.len(),
                triangles: mesh.triangles.len(),
            });
        }
        let n = mesh.positions.len();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(ThreeMfError::IndexOutOfRange {
                    part: self.part.clone(),
                    object: def.id,
                    triangle: t,
                    index,
                    vertices: n,
                });
            }
        }
        Ok(())
    }

    /// Checks `pid` references against the resources, and base material indices.
    pub(super) fn check_properties(&self) -> Result<(), ThreeMfError> {
        for &(pid, pindex, at) in &self.out.property_refs {
            if !self.out.resource_ids.contains(&pid) {
                return Err(ThreeMfError::MissingReference {
                    part: self.part.clone(),
                    at,
                    what: "pid",
                    id: pid,
                    target_part: self.part.clone(),
                });
            }
            if let (Some(&count), Some(index)) = (self.out.base_materials.get(&pid), pindex)
                && index as usize >= count
            {
                return Err(ThreeMfError::PropertyIndexOutOfRange {
                    part: self.part.clone(),
                    at,
                    pid,
                    index,
                    count,
                });
            }
        }
        Ok(())
    }
}
