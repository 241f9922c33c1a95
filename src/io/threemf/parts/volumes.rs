//! PrusaSlicer objects of several volumes: one volume replaced by one new volume or more, every
//! other volume (model parts, modifiers, negative volumes, support blockers and enforcers)
//! written back as it was.
//!
//! PrusaSlicer stores an object of several volumes as one `<mesh>` whose triangles are its
//! volumes' in turn, and lists the volumes in `Metadata/Slic3r_PE_model.config` as
//! `<volume firstid lastid>` ranges of those triangles, each with its settings as
//! `<metadata type="volume">` entries (`name`, `volume_type`, `matrix`, config keys such as
//! `fill_density`). Its exporter writes each volume's vertices and then its triangles in turn,
//! mapped by the volume's `matrix` into the object's frame, and its reader maps them back by
//! the matrix's inverse; so a volume is its triangle range, in the object's frame.
//!
//! # Method
//!
//! 1. [`volumes_of`]: the object's volumes from the config, which must cover its triangles
//!    in order, each range starting where the one before ended.
//! 2. [`VolumeEdit::plan`]: the volumes after the edit, one list per volume of the config:
//!    a kept volume is itself with its triangle range moved by what the replaced volume
//!    gained or lost; the replaced one becomes one volume per new part.
//! 3. [`mesh_text`]: the new `<mesh>` element, the old one scanned once for the byte ranges
//!    of its `<vertex>` and `<triangle>` elements. Volume by volume: a kept volume's vertices
//!    (those its triangles use, in file order) are copied byte for byte and its triangles
//!    copied with only `v1`, `v2` and `v3` renumbered, so that their other attributes
//!    (PrusaSlicer's painted supports, seams and colours) stay; the new parts are written as
//!    new lines in the writer's format, their faces that are the replaced volume's own with
//!    its paint ([`crate::io::threemf::paint`]).
//! 4. The config is rewritten by [`super::prusa::split_volumes`] with the plan: a kept volume
//!    changes only its `firstid` and `lastid`.
//!
//! # Complexity
//!
//! Linear in the `<mesh>` element's size and the new parts' sizes.
//!
//! # Errors
//!
//! [`volumes_of`] returns why the volumes cannot be rewritten (no volumes, ranges that leave a
//! gap, overlap or run past the mesh), which the caller puts into a
//! [`ThreeMfError::CannotReplace`]; [`mesh_text`] returns XML errors of the model part.

use super::prusa::{PrusaVolume, prusa_volume_ranges};
use super::{Separation, Volume};
use crate::io::threemf::model::Content;
use crate::io::threemf::paint::{self, Paint};
use crate::io::threemf::project::{PRUSA_CONFIG, set_attribute};
use crate::io::threemf::writer::mesh::push_vertices;
use crate::io::threemf::xml;
use crate::io::threemf::{Package, ThreeMfError};
use crate::mesh::Mesh;
use quick_xml::events::Event;
use std::num::NonZeroU32;
use std::ops::Range;

/// One volume of a PrusaSlicer object replaced by new volumes.
#[derive(Clone, Debug)]
pub(crate) struct VolumeEdit {
    /// The object's volumes as the config gives them, in order.
    pub volumes: Vec<PrusaVolume>,
    /// The index of the volume replaced.
    pub volume: usize,
    /// The meshes it becomes, in the object's frame, each a volume of its own.
    pub parts: Vec<Mesh>,
    /// Each new volume's name (`None`: the replaced volume's) and extruder (`None`: as the
    /// volume it copies has it).
    pub settings: Vec<(Option<String>, Option<NonZeroU32>)>,
}

impl VolumeEdit {
    /// Every volume after the edit, one list per volume of the config (a kept volume's list
    /// is itself), with its new triangle range.
    pub fn plan(&self) -> Vec<Vec<Volume>> {
        let mut next = 0usize;
        let mut range = |n: usize| {
            let first = next;
            next += n;
            (first, next.saturating_sub(1))
        };
        self.volumes
            .iter()
            .enumerate()
            .map(|(j, v)| {
                if j != self.volume {
                    let (first, last) = range(v.last + 1 - v.first);
                    return vec![Volume {
                        name: None,
                        first,
                        last,
                        extruder: None,
                    }];
                }
                self.parts
                    .iter()
                    .enumerate()
                    .map(|(k, p)| {
                        let (first, last) = range(p.triangles.len());
                        let (name, extruder) = self.settings.get(k).cloned().unwrap_or_default();
                        Volume {
                            name,
                            first,
                            last,
                            extruder,
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// Every volume after the edit as the config will give it: its name, triangle range and
    /// type (a new volume's those of the volume it replaced).
    pub fn volumes_after(&self) -> Vec<PrusaVolume> {
        self.plan()
            .into_iter()
            .zip(&self.volumes)
            .flat_map(|(made, was)| {
                made.into_iter().map(|v| PrusaVolume {
                    name: v.name.or_else(|| was.name.clone()),
                    first: v.first,
                    last: v.last,
                    volume_type: was.volume_type.clone(),
                })
            })
            .collect()
    }

    /// The new parts' triangle ranges, in the parts' order.
    pub fn part_ranges(&self) -> Vec<[usize; 2]> {
        self.plan()
            .get(self.volume)
            .map(|vs| vs.iter().map(|v| [v.first, v.last]).collect())
            .unwrap_or_default()
    }

    /// The object's mesh after the edit: every volume's triangles in turn.
    pub fn joined(&self, mesh: &Mesh) -> Mesh {
        let mut out = Mesh::default();
        for (j, v) in self.volumes.iter().enumerate() {
            if j == self.volume {
                for p in &self.parts {
                    out.append(p);
                }
            } else {
                out.append(&volume_mesh(mesh, v.first..v.last + 1));
            }
        }
        out
    }
}

impl Package {
    /// Replaces volume `volume` of PrusaSlicer object `object_id` (a mesh object of the start
    /// part) by one volume per mesh of `parts`, with `settings` (see
    /// [`VolumeEdit::settings`]); the other volumes stay. Returns the new volumes' triangle
    /// ranges.
    ///
    /// # Errors
    /// [`ThreeMfError::CannotReplace`] when the object is not such a mesh object, its volumes
    /// do not cover its triangles in order, or it has no volume `volume`; XML errors of the
    /// config.
    pub(crate) fn edit_volumes(
        &mut self,
        object_id: u32,
        volume: usize,
        parts: Vec<Mesh>,
        settings: Vec<(Option<String>, Option<NonZeroU32>)>,
    ) -> Result<Vec<[usize; 2]>, ThreeMfError> {
        let cannot = |reason: String| ThreeMfError::CannotReplace {
            object: object_id,
            reason,
        };
        let def = self
            .models
            .get(&self.start)
            .and_then(|m| m.object(object_id));
        let Some(Content::Mesh(mesh, _)) = def.map(|d| &d.content) else {
            return Err(cannot("it is not a mesh object of the start part".into()));
        };
        let config = self.entry(PRUSA_CONFIG).unwrap_or_default();
        let volumes = volumes_of(config, object_id, mesh.triangles.len())?.map_err(cannot)?;
        if volume >= volumes.len() {
            return Err(cannot(format!(
                "it has {} PrusaSlicer volumes, no volume {volume}",
                volumes.len()
            )));
        }
        let edit = VolumeEdit {
            volumes,
            volume,
            parts,
            settings,
        };
        let joined = edit.joined(mesh);
        let ranges = edit.part_ranges();
        let key = (self.start.clone(), object_id);
        self.replaced.insert(key.clone(), joined);
        self.replaced_roots.insert(object_id, key);
        self.separated
            .insert(object_id, Separation::PrusaVolumes(edit));
        Ok(ranges)
    }
}

/// The volumes PrusaSlicer's `config` gives object `id`, whose mesh has `triangles`
/// triangles, when they cover them in order.
///
/// # Errors
/// The reason they cannot be rewritten, for [`ThreeMfError::CannotReplace`]; XML errors of
/// the config.
pub(crate) fn volumes_of(
    config: &[u8],
    id: u32,
    triangles: usize,
) -> Result<Result<Vec<PrusaVolume>, String>, ThreeMfError> {
    let volumes = prusa_volume_ranges(config, id)?;
    if volumes.is_empty() {
        return Ok(Err(format!("{PRUSA_CONFIG} lists no volume of it")));
    }
    let mut next = 0;
    for (k, v) in volumes.iter().enumerate() {
        if v.first != next || v.last < v.first {
            return Ok(Err(format!(
                "its PrusaSlicer volume {k} covers triangles {}..={} where triangle {next} \
                 was expected to start it; its volumes must cover its triangles in order",
                v.first, v.last
            )));
        }
        next = v.last + 1;
    }
    if next != triangles {
        return Ok(Err(format!(
            "its PrusaSlicer volumes cover {next} triangles, its mesh has {triangles}"
        )));
    }
    Ok(Ok(volumes))
}

/// The triangles `range` of `mesh` as a mesh of their own (the vertices they use, in order).
pub(crate) fn volume_mesh(mesh: &Mesh, range: Range<usize>) -> Mesh {
    let (used, triangles) = renumbered(&mesh.triangles[range], mesh.positions.len());
    Mesh {
        positions: used.iter().map(|&v| mesh.positions[v as usize]).collect(),
        triangles,
    }
}

/// The vertices `triangles` use (ascending) and the triangles in that numbering.
fn renumbered(triangles: &[[u32; 3]], vertices: usize) -> (Vec<u32>, Vec<[u32; 3]>) {
    let mut index: Vec<Option<u32>> = vec![None; vertices];
    for t in triangles {
        for &v in t {
            if let Some(slot) = index.get_mut(v as usize) {
                *slot = Some(0);
            }
        }
    }
    let mut used = Vec::new();
    for (v, slot) in index.iter_mut().enumerate() {
        if slot.is_some() {
            *slot = Some(used.len() as u32);
            used.push(v as u32);
        }
    }
    let triangles = triangles
        .iter()
        .map(|t| t.map(|v| index.get(v as usize).copied().flatten().unwrap_or(0)))
        .collect();
    (used, triangles)
}

/// Byte ranges of elements in a part's text, in order.
type Spans = Vec<Range<usize>>;

/// The byte ranges, in `text`, of the `<vertex>` and `<triangle>` elements of the `<mesh>`
/// element at `span`.
pub(crate) fn element_ranges(
    part: &str,
    text: &str,
    span: Range<usize>,
) -> Result<(Spans, Spans), ThreeMfError> {
    let element = &text[span.clone()];
    let mut reader = xml::reader(element);
    let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, part, element)?;
        let range = span.start + before..span.start + after;
        match event {
            Event::Empty(ref e) | Event::Start(ref e) => match e.local_name().as_ref() {
                "vertex" => vertices.push(range),
                "triangle" => triangles.push(range),
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    Ok((vertices, triangles))
}

/// The text of the `<mesh>` element at `span` of `text` (model part `part`, whose parsed
/// mesh is `mesh`) after `edit`, indented as the old one; see the module docs.
///
/// # Errors
/// XML errors of the model part.
pub(crate) fn mesh_text(
    part: &str,
    text: &str,
    span: Range<usize>,
    mesh: &Mesh,
    edit: &VolumeEdit,
) -> Result<Vec<u8>, ThreeMfError> {
    let (vertex_at, triangle_at) = element_ranges(part, text, span.clone())?;
    let ind = super::indent_at(text, span.start).as_bytes();
    // The parser makes one vertex and one triangle of each element, so the ranges and the
    // mesh line up; a mesh read otherwise is written anew.
    let copied =
        vertex_at.len() == mesh.positions.len() && triangle_at.len() == mesh.triangles.len();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut count = 0u32;
    let line = |out: &mut Vec<u8>, range: &Range<usize>| {
        out.extend_from_slice(super::indent_at(text, range.start).as_bytes());
        out.extend_from_slice(&text.as_bytes()[range.clone()]);
        out.push(b'\n');
    };
    for (j, v) in edit.volumes.iter().enumerate() {
        if j == edit.volume || !copied {
            let written: Vec<Mesh> = if j == edit.volume {
                edit.parts.clone()
            } else {
                vec![volume_mesh(mesh, v.first..v.last + 1)]
            };
            // The replaced volume's faces that are its own keep their paint.
            let paint = match (j == edit.volume, copied) {
                (true, true) => Paint::of(
                    text,
                    &triangle_at[v.first..=v.last],
                    mesh,
                    v.first..v.last + 1,
                ),
                _ => Paint::default(),
            };
            for p in &written {
                push_vertices(&mut vertices, &p.positions, 1.0, ind);
                paint::push_triangles(&mut triangles, p, count, ind, &paint);
                count += p.positions.len() as u32;
            }
            continue;
        }
        let (used, renumbered) =
            renumbered(&mesh.triangles[v.first..=v.last], mesh.positions.len());
        for &u in &used {
            line(&mut vertices, &vertex_at[u as usize]);
        }
        for (t, range) in renumbered.iter().zip(&triangle_at[v.first..=v.last]) {
            let mut tag = text[range.clone()].to_owned();
            for (name, index) in ["v1", "v2", "v3"].into_iter().zip(t) {
                if let Some(changed) = set_attribute(&tag, name, &(index + count).to_string()) {
                    tag = changed;
                }
            }
            triangles.extend_from_slice(super::indent_at(text, range.start).as_bytes());
            triangles.extend_from_slice(tag.as_bytes());
            triangles.push(b'\n');
        }
        count += used.len() as u32;
    }
    Ok(super::super::writer::mesh::mesh_element(
        ind, &vertices, &triangles,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;

    fn tetra(shift: f64) -> Mesh {
        let p = |x: f64, y: f64, z: f64| Vec3::new(x + shift, y, z);
        Mesh {
            positions: vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.), p(0., 0., 1.)],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        }
    }

    fn volume(first: usize, last: usize) -> PrusaVolume {
        PrusaVolume {
            first,
            last,
            ..PrusaVolume::default()
        }
    }

    #[test]
    fn kept_volumes_keep_their_elements_and_the_ranges_follow_the_new_part() {
        let (a, b) = (tetra(0.0), tetra(5.0));
        let mut both = a.clone();
        both.append(&b);
        let mut element = String::from("<mesh>\n   <vertices>\n");
        for p in &both.positions {
            element += &format!("    <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n", p.x, p.y, p.z);
        }
        element += "   </vertices>\n   <triangles>\n";
        for [x, y, z] in &both.triangles {
            element += &format!("    <triangle v1=\"{x}\" v2=\"{y}\" v3=\"{z}\" paint=\"4\"/>\n");
        }
        element += "   </triangles>\n  </mesh>";
        let text = format!("  {element}\n");
        let span = 2..2 + element.len();
        // Volume 0 becomes a tetrahedron of two; volume 1 follows it.
        let mut big = tetra(-3.0);
        big.append(&tetra(-6.0));
        let edit = VolumeEdit {
            volumes: vec![volume(0, 3), volume(4, 7)],
            volume: 0,
            parts: vec![big.clone()],
            settings: vec![(None, None)],
        };
        let out = String::from_utf8(mesh_text("/m", &text, span, &both, &edit).unwrap()).unwrap();
        let plan = edit.plan();
        assert_eq!((plan[0][0].first, plan[0][0].last), (0, 7));
        assert_eq!((plan[1][0].first, plan[1][0].last), (8, 11));
        assert_eq!(edit.part_ranges(), vec![[0, 7]]);
        // The kept volume's lines, renumbered past the new part's 8 vertices.
        assert!(
            out.contains("    <vertex x=\"5\" y=\"0\" z=\"0\"/>\n"),
            "{out}"
        );
        assert!(
            out.contains("    <triangle v1=\"8\" v2=\"10\" v3=\"9\" paint=\"4\"/>\n"),
            "{out}"
        );
        assert_eq!(out.matches("paint=").count(), 4, "only the kept volume's");
        assert_eq!(edit.joined(&both).triangles.len(), 12);
        let joined = edit.joined(&both);
        assert_eq!(volume_mesh(&joined, 8..12), b);

        // A new part that keeps the replaced volume's own faces keeps their paint too.
        let mut grown = a.clone();
        grown.append(&tetra(-6.0));
        let edit = VolumeEdit {
            parts: vec![grown],
            ..edit
        };
        let span = 2..2 + element.len();
        let out = String::from_utf8(mesh_text("/m", &text, span, &both, &edit).unwrap()).unwrap();
        assert_eq!(out.matches("paint=").count(), 8, "{out}");
        assert!(
            out.contains("    <triangle v1=\"0\" v2=\"2\" v3=\"1\" paint=\"4\"/>\n"),
            "{out}"
        );
        assert!(
            out.contains("    <triangle v1=\"4\" v2=\"6\" v3=\"5\"/>\n"),
            "the new faces are unpainted: {out}"
        );
    }

    #[test]
    fn volumes_must_cover_the_mesh_in_order() {
        let config = |ranges: &str| {
            format!("<config><object id=\"1\">{ranges}</object></config>").into_bytes()
        };
        let ok = config("<volume firstid=\"0\" lastid=\"3\"/><volume firstid=\"4\" lastid=\"7\"/>");
        assert_eq!(volumes_of(&ok, 1, 8).unwrap().unwrap().len(), 2);
        assert!(
            volumes_of(&ok, 1, 9)
                .unwrap()
                .unwrap_err()
                .contains("cover 8")
        );
        let gap =
            config("<volume firstid=\"0\" lastid=\"3\"/><volume firstid=\"5\" lastid=\"7\"/>");
        let e = volumes_of(&gap, 1, 8).unwrap().unwrap_err();
        assert!(e.contains("volume 1") && e.contains("triangle 4"), "{e}");
        assert!(volumes_of(&ok, 2, 8).unwrap().is_err());
    }
}
