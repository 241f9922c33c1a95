//! `suggest`: what `apply` would do, without making geometry — the report's pattern, region
//! and chart, and a preview in the manner of the paper's suggestion view: the model shaded,
//! the region tinted, and each unit's footprint drawn on the surface like a shadow.
//!
//! To tell which units `apply` would drop (see `pipeline::dropped`), each texture's geometry is
//! made once as `apply` makes it (without verification); a dropped unit is drawn outlined in
//! [`DROPPED_COLOR`]: its faces along its boundary in that colour, the rest in the region's.
//! A height map (image units or a fill) is previewed as that made geometry: its relief lit,
//! and each of its faces coloured from the region's colour at height zero to [`UNIT_COLOR`] at
//! the element's depth ([`render::height_fractions`]).

use super::overlap::FaceOrigin;
use super::plan::{Plan, plan_texture};
use super::report::{DroppedUnit, HintsSource, TextureReport, Timings, Tool};
use super::stage::{TextureJob, Textured, imprint, make};
use super::{ObjectJob, PipelineError, RunOptions, each_texture, load_all, measure};
use crate::index::OptIndex;
use crate::mesh::{Mesh, Vec3};
use crate::render::{self, Image, View};
use crate::shape::Placed;
use crate::shape::ring::point_inside;
use crate::texture::Imprint;
use serde::Serialize;
use std::path::Path;

/// The colour of faces outside every region.
pub const MODEL_COLOR: [u8; 3] = [196, 196, 190];
/// The tint of a region.
pub const REGION_COLOR: [u8; 3] = [120, 170, 230];
/// The colour of a unit's footprint.
pub const UNIT_COLOR: [u8; 3] = [60, 50, 70];
/// The outline of a unit that `apply` would drop, because it cannot be made.
pub const DROPPED_COLOR: [u8; 3] = [230, 110, 30];

/// What a suggestion tells.
#[derive(Clone, Debug, Serialize)]
pub struct SuggestReport {
    /// `tabby` and its version.
    pub tool: Tool,
    /// The model read.
    pub model: String,
    /// The hints file and its hash.
    pub hints: HintsSource,
    /// Each textured object's extent in the file's frame, where the hints' points lie.
    pub objects: Vec<ObjectExtent>,
    /// One entry per texture: pattern, region, chart and footprints.
    pub textures: Vec<TextureReport>,
    /// Printability warnings.
    pub warnings: Vec<String>,
    /// Seconds per stage.
    pub timings: Timings,
}

/// A textured object's bounding box in the model file's frame and length unit: the frame of
/// the hints' points (slicers re-centre a model on their bed, so coordinates read in a slicer
/// are not these).
#[derive(Clone, Debug, Serialize)]
pub struct ObjectExtent {
    /// The object, as the report names it.
    pub object: String,
    /// Its triangles, welded, before any texture.
    pub triangles: usize,
    /// The box's lowest corner.
    pub min: [f64; 3],
    /// The box's highest corner.
    pub max: [f64; 3],
}

/// The extents of the loaded objects, as read (before any texture).
pub(super) fn extents(objects: &[ObjectJob]) -> Vec<ObjectExtent> {
    objects
        .iter()
        .filter(|o| o.mesh.is_some())
        .map(|o| {
            let m = &o.target.mesh;
            let b = m.bounds();
            ObjectExtent {
                object: o.target.label.clone(),
                triangles: m.triangles.len(),
                min: b.min.to_array(),
                max: b.max.to_array(),
            }
        })
        .collect()
}

/// A suggestion: the report and the preview of the first texture's object.
pub struct Suggestion {
    /// What `apply` would do.
    pub report: SuggestReport,
    /// The preview.
    pub preview: Image,
}

/// Plans every texture of the hints on the model and renders a `width × height` preview,
/// looking at the first demonstrated unit from just above its surface normal.
///
/// # Errors
/// As [`super::run`], but for verification and encoding, which a suggestion does not do.
pub fn suggest(
    model_path: &Path,
    hints_path: &Path,
    options: &RunOptions,
    width: u32,
    height: u32,
) -> Result<Suggestion, PipelineError> {
    let mut timings = Timings::default();
    let mut warnings = Vec::new();
    let options = &RunOptions {
        separate_volume: false,
        ..*options
    };
    let mut loaded = load_all(model_path, hints_path, options)?;
    let mut paint = PreviewPaint::new(&loaded.objects);
    let textures = each_texture(
        &mut loaded,
        hints_path,
        options,
        &mut timings,
        &mut warnings,
        &mut |mesh, job, timings, warnings| paint.texture(mesh, job, options, timings, warnings),
    )?;
    let preview = paint.render(&loaded.objects, width, height);
    Ok(Suggestion {
        report: SuggestReport {
            tool: Tool::THIS,
            model: model_path.display().to_string(),
            hints: HintsSource {
                path: hints_path.display().to_string(),
                sha256: loaded.hints_file.hash.clone(),
            },
            objects: extents(&loaded.objects),
            textures,
            warnings,
            timings,
        },
        preview,
    })
}

/// What the preview is painted with, gathered texture by texture: per object, the colour of
/// each face of its mesh once it is loaded, and where the camera looks from (the first
/// texture's object, first unit and its normal).
struct PreviewPaint {
    colors: Vec<Option<Vec<[u8; 3]>>>,
    look: Option<(usize, Vec3, Vec3)>,
}

impl PreviewPaint {
    /// Every loaded object in the model's colour.
    fn new(objects: &[ObjectJob]) -> PreviewPaint {
        let colors = (objects.iter())
            .map(|o| (o.mesh.as_ref()).map(|m| vec![MODEL_COLOR; m.triangles.len()]))
            .collect();
        PreviewPaint { colors, look: None }
    }

    /// Plans one texture, makes its geometry to learn which units `apply` drops, and paints
    /// the result: the texture's step of `each_texture` for a suggestion.
    fn texture(
        &mut self,
        mesh: Mesh,
        job: &TextureJob,
        options: &RunOptions,
        timings: &mut Timings,
        warnings: &mut Vec<String>,
    ) -> Result<Textured, PipelineError> {
        let plan = plan_texture(&mesh, job, options, timings, warnings)?;
        let made = make(&mesh, job, &plan, options)?;
        let dropped = made.report.dropped.clone();
        let imprinted = imprint(&mesh, &plan, job.index)?;
        let old = self.colors[job.object]
            .take()
            .expect("every loaded object has colours");
        // A height map is shown as made, its relief shaded by its heights.
        let relief = match (&plan.image, made.faces) {
            (Some(_), Some(faces)) => Some((made.mesh, faces)),
            _ => None,
        };
        let depth = job.texture.element.depth;
        self.colors[job.object] = Some(match &relief {
            Some((raised, faces)) => height_colored(&mesh, raised, faces, &plan, &old, depth),
            None => recolored(&imprinted, &old, &left_out(&plan, &dropped)),
        });
        if self.look.is_none() {
            let face = plan.first.face as usize;
            let n = mesh.face_cross(face).normalize_or_zero();
            self.look = Some((job.object, plan.first.point, n));
        }
        let mut report = plan.report;
        report.footprints = measure::footprints(&imprinted);
        report.dropped = dropped;
        let (mesh, faces) = relief.unwrap_or_else(|| {
            let origin = imprinted.face_origin.into_iter().map(OptIndex::some);
            let faces = FaceOrigin {
                origin: origin.collect(),
                mine: imprinted.inside,
            };
            (imprinted.mesh, faces)
        });
        Ok(Textured {
            mesh,
            report,
            part: None,
            faces: Some(faces),
        })
    }

    /// The preview of the first texture's object, `width × height`, looking at its first
    /// unit from just above its normal.
    fn render(&self, objects: &[ObjectJob], width: u32, height: u32) -> Image {
        let (object, _, normal) = self.look.expect("hints have at least one texture");
        let mesh = (objects[object].mesh.as_ref()).expect("the textured object is loaded");
        let face_colors = self.colors[object].as_deref().unwrap_or(&[]);
        render::render(mesh, face_colors, &view_along(normal), width, height)
    }
}

/// The polygons of `plan` that belong to the `dropped` units.
fn left_out<'a>(plan: &'a Plan, dropped: &[DroppedUnit]) -> Vec<&'a Placed> {
    (plan.placed.iter())
        .filter(|p| dropped.iter().any(|d| d.unit == p.unit as usize))
        .collect()
}

/// The colours of an imprinted mesh's faces: units (the `dropped` ones outlined), the region,
/// and elsewhere the colour of the face each comes from (`old`, per face of the mesh before).
fn recolored(imprinted: &Imprint, old: &[[u8; 3]], dropped: &[&Placed]) -> Vec<[u8; 3]> {
    let mut on_boundary = vec![false; imprinted.mesh.positions.len()];
    for &v in imprinted.boundary_loops.iter().flatten() {
        on_boundary[v as usize] = true;
    }
    let left_out = |f: usize| {
        let Some(uv) = imprinted.face_uv[f] else {
            return false;
        };
        let c = (uv[0] + uv[1] + uv[2]) / 3.0;
        dropped
            .iter()
            .any(|p| point_inside(c, &p.outer) && !p.holes.iter().any(|h| point_inside(c, h)))
    };
    (0..imprinted.mesh.triangles.len())
        .map(|f| {
            let outline = || {
                imprinted.mesh.triangles[f]
                    .iter()
                    .any(|&v| on_boundary[v as usize])
            };
            if imprinted.inside[f] && left_out(f) {
                if outline() {
                    DROPPED_COLOR
                } else {
                    REGION_COLOR
                }
            } else if imprinted.inside[f] {
                UNIT_COLOR
            } else if imprinted.in_region[f] {
                REGION_COLOR
            } else {
                old[imprinted.face_origin[f] as usize]
            }
        })
        .collect()
}

/// The colours of a height map's relief `raised`, made on `mesh` by `plan`: its own faces from
/// the region's colour (height 0) to [`UNIT_COLOR`] (the full `depth`), the region's other
/// faces in the region's colour, and elsewhere the colour of the face each comes from (`old`).
fn height_colored(
    mesh: &Mesh,
    raised: &Mesh,
    faces: &FaceOrigin,
    plan: &Plan,
    old: &[[u8; 3]],
    depth: f64,
) -> Vec<[u8; 3]> {
    let mut in_region = vec![false; mesh.triangles.len()];
    for &f in &plan.chart.faces {
        if let Some(slot) = in_region.get_mut(f as usize) {
            *slot = true;
        }
    }
    let heights = render::height_fractions(raised, mesh, &faces.origin, depth);
    (0..raised.triangles.len())
        .map(|f| {
            let origin = faces.origin[f].index().unwrap_or(usize::MAX);
            match heights[f] {
                Some(t) if faces.mine[f] => render::blend(REGION_COLOR, UNIT_COLOR, t),
                _ if in_region.get(origin).copied().unwrap_or(false) => REGION_COLOR,
                _ => old.get(origin).copied().unwrap_or(MODEL_COLOR),
            }
        })
        .collect()
}

/// A view along −`normal`, tilted a little from above (model +Z, or +Y when the normal is
/// nearly vertical).
fn view_along(normal: Vec3) -> View {
    let up = if normal.z.abs() < 0.9 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let above = (up - normal * up.dot(normal)).normalize_or_zero();
    View {
        forward: (-normal - above * 0.5).normalize_or_zero(),
        up,
    }
}
