//! Where one texture's units go, before any geometry is made: a chain of named values.
//!
//! [`plan_texture`] runs five stages, each a function from one value to the next:
//!
//! 1. [`Unit::new`]: the unit's outline in the texture's frame, and the map from the hints'
//!    points to the object's frame ([`to_object_frame`]).
//! 2. [`project`] → [`Projected`]: every demonstrated point projected to the surface (closest
//!    point, BVH); one farther than [`RunOptions::max_offset_units`] unit sizes, or on an
//!    earlier texture's footprint, is an error that names it.
//! 3. [`select`] → [`Selected`]: the region's faces by the hints' method ([`crate::region`]),
//!    with its report.
//! 4. [`chart`] → [`Charted`]: the region charted ([`crate::param::chart`]) and the
//!    demonstrated points (and the stroke) mapped into it.
//! 5. [`arrange`] → [`Arranged`]: every unit placed ([`crate::pattern::infer`]) and its
//!    polygons in the chart; then [`Plan`] gathers the report.
//!
//! # Errors
//!
//! [`PipelineError`] at the hints value at fault: the shape, the space, a demonstrated point
//! or stroke point, the region, the chart or the pattern.

use super::error::outside_region;
mod select;

pub use select::{Selected, select};

use super::report::{TextureReport, Timings, UnitReport};
use super::ring;
use super::session::{self, ChartCache, Reuse};
use super::stage::TextureJob;
use super::surface::{self, ChartLookup};
use super::true_size::Surroundings;
use super::{NOZZLE_MM, PipelineError, RunOptions};
use crate::hints::{self, Location, TexturePointer};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::{Bvh, ClosestPoint};
use crate::mesh::{Mesh, Vec3};
use crate::param::{self, Chart, ChartIndex, ChartOptions};
use crate::pattern::{self, Demonstrated, Layout, PatternError, PatternInput, PatternOptions};
use crate::shape::Placed;
use crate::shape::image::HeightImage;
use crate::shape::{self, PolygonWithHoles};
use crate::texture::height::{ImageUnits, UnitFrame};
use glam::{DAffine3, DVec2};
use std::sync::Arc;
use std::time::Instant;

/// Where one texture's units go, before any geometry is made.
pub struct Plan {
    /// The region's chart.
    pub chart: Chart,
    /// The unit polygons in the chart, seam copies included; `unit` is the placement's index.
    pub placed: Vec<Placed>,
    /// The chart's face index and UV grid.
    pub lookup: Arc<ChartLookup>,
    /// The surface point of the first demonstrated unit.
    pub first: ClosestPoint,
    /// For an image unit, its height map and every unit's frame in the chart.
    pub image: Option<ImageUnits>,
    /// The report, without footprints yet.
    pub report: TextureReport,
}

/// Projects the demonstration, selects and charts the region, and places the units.
pub fn plan_texture(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<Plan, PipelineError> {
    plan_texture_reusing(mesh, None, job, options, timings, warnings)
}

/// As [`plan_texture`], taking the mesh's BVH and adjacency, and any chart already made of the
/// same region from the same first point, from `reuse` (an editing [`Session`](super::session::Session)
/// keeps them between suggestions).
pub fn plan_texture_reusing(
    mesh: &Mesh,
    reuse: Option<Reuse>,
    job: &TextureJob,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<Plan, PipelineError> {
    let unit = Unit::new(job, warnings)?;
    let t = Instant::now();
    (options.progress)("selecting the region");
    let (surface, charts, regions) = match reuse {
        Some(r) => (Some((r.bvh, r.adjacency)), Some(r.charts), Some(r.regions)),
        None => (None, None, None),
    };
    let projected = project(mesh, job, options, &unit, surface)?;
    let selected = select(mesh, job, options, &unit, projected, regions)?;
    timings.region += t.elapsed().as_secs_f64();
    (options.progress)(&format!(
        "charting the region ({} faces)",
        selected.faces.len()
    ));
    let charted = chart(mesh, job, &unit, selected, charts, timings)?;
    let charted = ring::round_a_closed_shape(mesh, job, &unit, charted, timings)?;
    let arranged = arrange(mesh, job, &unit, &charted, timings, warnings)?;
    Ok(Plan::new(job, charted, arranged, unit.image))
}

/// The texture's unit: its outline and the frame its points are given in.
pub struct Unit {
    /// The hints' frame to the object's.
    pub to_object: DAffine3,
    /// The outline at scale 1, rotation 0, origin at its centre.
    pub shape: Vec<PolygonWithHoles>,
    /// The outline's box.
    pub lo: DVec2,
    pub hi: DVec2,
    /// An image unit's height map.
    pub image: Option<Arc<HeightImage>>,
}

impl Unit {
    /// The unit of `job`'s texture.
    ///
    /// # Errors
    /// [`PipelineError::Unsupported`] for a `build` space that does not apply,
    /// [`PipelineError::Shape`] for a shape that cannot be read.
    pub fn new(job: &TextureJob, warnings: &mut Vec<String>) -> Result<Unit, PipelineError> {
        let texture = job.texture;
        let at = |p: TexturePointer| job.at(p);
        let to_object = to_object_frame(texture.space, job.placements, &at)?;
        let shape_error = |source| PipelineError::Shape {
            at: at(TexturePointer::Shape),
            source: Box::new(source),
        };
        let image = shape::height_image(&texture.element.shape, &job.side_files)
            .map_err(shape_error)?
            .map(Arc::new);
        let shape = match (&image, &texture.element.shape) {
            // A fill's units are its tiles: the image's whole rectangle.
            (Some(img), _) if texture.pattern == crate::vocab::Pattern::Fill => vec![img.tile()],
            (Some(img), shape::Shape::Image { file, .. }) => img
                .outline(&job.side_files.folder.join(file))
                .map_err(|e| shape_error(e.into()))?,
            _ => shape::polygons_in(
                &texture.element.shape,
                &job.side_files,
                job.tolerance,
                warnings,
            )
            .map_err(shape_error)?,
        };
        let (lo, hi) = shape::bounds(&shape).unwrap_or_default();
        Ok(Unit {
            to_object,
            shape,
            lo,
            hi,
            image,
        })
    }

    /// The larger side of the outline's box.
    pub fn size(&self) -> f64 {
        (self.hi - self.lo).max_element()
    }

    /// A point of the hints in the object's frame.
    pub fn object_point(&self, p: Vec3) -> Vec3 {
        self.to_object.transform_point3(p)
    }
}

/// Stage 2: the demonstration on the surface.
pub struct Projected {
    /// The mesh's BVH.
    pub bvh: Bvh,
    /// The mesh's adjacency.
    pub adjacency: Adjacency,
    /// Per demonstrated unit, its closest surface point.
    pub points: Vec<ClosestPoint>,
}

/// Projects every demonstrated point to the surface, with `surface`'s BVH and adjacency of
/// `mesh` when given (else they are built).
///
/// # Errors
/// [`PipelineError::Point`] for a point too far from the surface, [`PipelineError::Overlap`]
/// for one on an earlier texture's footprint.
pub fn project(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    surface: Option<(&Bvh, &Adjacency)>,
) -> Result<Projected, PipelineError> {
    let (bvh, adjacency) = match surface {
        Some((bvh, adjacency)) => (bvh.clone(), adjacency.clone()),
        None => (Bvh::new(mesh), Adjacency::new(mesh)),
    };
    let demonstration = &job.texture.demonstration;
    let mut points = Vec::with_capacity(demonstration.len());
    for (k, d) in demonstration.iter().enumerate() {
        let scale = d.scale.max(1.0);
        let Some(p) = surface::project(&bvh, mesh, unit.object_point(d.at)) else {
            unreachable!("a validated solid has faces")
        };
        let limit = options.max_offset_units * unit.size() * scale;
        if p.distance > limit {
            let mm = |q: Vec3| {
                let q = q / job.per_mm;
                format!("[{:.1}, {:.1}, {:.1}] mm", q.x, q.y, q.z)
            };
            return Err(PipelineError::Point {
                at: job.at(TexturePointer::UnitAt(k)),
                message: format!(
                    "demonstrated unit {k} at {} is {:.1} mm from the surface, more than {} unit \
                     sizes ({:.1} mm); the nearest surface point is {}",
                    mm(unit.object_point(d.at)),
                    p.distance / job.per_mm,
                    options.max_offset_units,
                    limit / job.per_mm,
                    mm(p.point)
                ),
            });
        }
        if let Some(earlier) = job
            .owner
            .and_then(|o| o.get(p.face as usize))
            .and_then(|o| o.get())
        {
            return Err(PipelineError::Overlap {
                at: job.at(TexturePointer::UnitAt(k)),
                message: format!(
                    "on object {}, demonstrated unit {k} of texture {} stands on the footprints of texture {earlier}",
                    job.label, job.index
                ),
            });
        }
        points.push(p);
    }
    Ok(Projected {
        bvh,
        adjacency,
        points,
    })
}

/// Stage 4: the region charted, the demonstration (and the stroke) in it.
pub struct Charted {
    /// The region.
    pub selected: Selected,
    /// Its chart.
    pub chart: Chart,
    /// The chart's face index and UV grid.
    pub lookup: Arc<ChartLookup>,
    /// Per demonstrated unit, its chart entry and UV.
    pub uv: Vec<(usize, DVec2)>,
    /// The stroke in UV.
    pub stroke: Option<Vec<DVec2>>,
}

/// Charts the region (or takes its chart from `charts`) and maps the demonstration and the
/// stroke into it.
///
/// # Errors
/// [`PipelineError::Chart`] for a region that cannot be charted, [`PipelineError::Point`] for
/// a demonstrated or stroke point outside the region.
pub fn chart(
    mesh: &Mesh,
    job: &TextureJob,
    unit: &Unit,
    selected: Selected,
    charts: Option<&mut ChartCache>,
    timings: &mut Timings,
) -> Result<Charted, PipelineError> {
    let t = Instant::now();
    let points = &selected.projected.points;
    let chart_options = ChartOptions {
        avoid: Some(points[0].point),
        ..ChartOptions::DEFAULT
    };
    let make = || param::chart(mesh, &selected.faces, &chart_options);
    let faces = mesh.triangles.len();
    let (chart, lookup) = match charts {
        Some(cache) => cache.get_or_make(&selected.faces, points[0].point, faces, make),
        None => make().map(|chart| {
            let lookup = Arc::new(ChartLookup::new(&chart, faces));
            (chart, lookup)
        }),
    }
    .map_err(|source| PipelineError::Chart {
        at: job.at(TexturePointer::Region),
        source,
    })?;
    timings.chart += t.elapsed().as_secs_f64();
    map_into(mesh, job, unit, selected, chart, lookup)
}

/// The demonstration (and the stroke) mapped into `chart`, the chart of `selected`, whose
/// lookup is `lookup`.
///
/// # Errors
/// [`PipelineError::Point`] for a demonstrated or stroke point outside the region.
pub(super) fn map_into(
    mesh: &Mesh,
    job: &TextureJob,
    unit: &Unit,
    selected: Selected,
    chart: Chart,
    lookup: Arc<ChartLookup>,
) -> Result<Charted, PipelineError> {
    let points = &selected.projected.points;
    let index = &lookup.index;
    let mut uv = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let Some(entry) = index.entry(p.face) else {
            let at = job.at(TexturePointer::UnitAt(k));
            let what = format!("demonstrated unit {k}");
            let faces = &selected.faces;
            return Err(outside_region(at, &what, mesh, p, faces, job.per_mm));
        };
        uv.push((entry, surface::uv_of(&chart, entry, p)));
    }
    let stroke = match &job.texture.stroke {
        None => None,
        Some(points) => {
            let points: Vec<Vec3> = points.iter().map(|&p| unit.object_point(p)).collect();
            let bvh = &selected.projected.bvh;
            let on = (&selected.faces[..], job.per_mm);
            Some(stroke_uv(mesh, bvh, &chart, index, &points, on, &|p| {
                job.at(p)
            })?)
        }
    };
    Ok(Charted {
        selected,
        chart,
        lookup,
        uv,
        stroke,
    })
}

/// Stage 5: every unit placed.
pub struct Arranged {
    /// The pattern's units and report.
    pub layout: Layout,
    /// The unit polygons in the chart, seam copies included.
    pub placed: Vec<Placed>,
}

/// Places every unit of the pattern, with a warning when units are narrower than the nozzle.
///
/// # Errors
/// [`PipelineError::Pattern`] at the hints value the pattern error is about.
pub fn arrange(
    mesh: &Mesh,
    job: &TextureJob,
    unit: &Unit,
    charted: &Charted,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<Arranged, PipelineError> {
    let t = Instant::now();
    let texture = job.texture;
    let element = &texture.element;
    let chart = &charted.chart;
    let first_axis = surface::default_axis(mesh, chart, charted.uv[0].0);
    let demonstrated: Vec<Demonstrated> = texture
        .demonstration
        .iter()
        .zip(&charted.uv)
        .map(|(d, (_, c))| Demonstrated {
            uv: *c,
            rotation: element.rotation + d.rotation,
            scale: d.scale,
        })
        .collect();
    let domain = (charted.lookup.domain.get_or_build(mesh, chart))
        .map_err(|face| pattern_error(PatternError::ChartMismatch { face }, &|p| job.at(p)))?;
    let layout = pattern::infer_in(
        &PatternInput {
            pattern: texture.pattern,
            count: texture.count,
            edge: texture.edge,
            demonstrated: &demonstrated,
            stroke: charted.stroke.as_deref(),
            first_axis,
            shape: &unit.shape,
            chart,
            seed: SCATTER_SEED,
            mesh,
            options: PatternOptions::DEFAULT,
        },
        domain,
    )
    .map_err(|source| pattern_error(source, &|p| job.at(p)))?;
    warnings.extend(nozzle_warning(job, unit, &layout));
    let outlines = pattern::outlines(&layout, &unit.shape);
    timings.pattern += t.elapsed().as_secs_f64();
    let t = Instant::now();
    let outlines = match unit.image {
        // An image unit's heights follow its frame in the chart; its outline must too.
        Some(_) => outlines,
        None => {
            let (laid, kept) = session::laid::lay(
                Surroundings {
                    mesh,
                    adjacency: &charted.selected.projected.adjacency,
                    chart,
                    index: &charted.lookup.index,
                    locator: &charted.lookup.locator,
                },
                &layout,
                outlines,
                charted.lookup.laid.as_ref(),
            );
            if kept > 0 {
                warnings.push(format!(
                    "texture {}: {kept} of {} units are laid by the region's chart, not at their true size: their surroundings fold when unfolded (a bend tighter than the unit) or a cut of the chart runs through them",
                    job.index,
                    layout.placements.len()
                ));
            }
            laid
        }
    };
    let placed = pattern::seam_copies(outlines, chart);
    timings.true_size += t.elapsed().as_secs_f64();
    Ok(Arranged { layout, placed })
}

/// A warning when the narrowest of `layout`'s units is narrower than a nozzle.
fn nozzle_warning(job: &TextureJob, unit: &Unit, layout: &Layout) -> Option<String> {
    let smallest = layout
        .placements
        .iter()
        .map(|p| p.scale)
        .fold(f64::INFINITY, f64::min);
    let narrowest = (unit.hi - unit.lo).min_element() * smallest;
    (narrowest < NOZZLE_MM * job.per_mm).then(|| {
        format!(
            "texture {}: units {:.2} mm across are narrower than a {NOZZLE_MM} mm nozzle",
            job.index,
            narrowest / job.per_mm
        )
    })
}

impl Plan {
    /// The plan and its report from the last two stages.
    fn new(
        job: &TextureJob,
        charted: Charted,
        arranged: Arranged,
        image: Option<Arc<HeightImage>>,
    ) -> Plan {
        let element = &job.texture.element;
        let Arranged { layout, placed } = arranged;
        let axis = layout
            .report
            .steps
            .first()
            .copied()
            .unwrap_or(layout.report.first_axis);
        let axis_angle = axis[1].atan2(axis[0]).to_degrees();
        let units = layout
            .placements
            .iter()
            .map(|p| UnitReport {
                uv: p.center.to_array(),
                rotation: p.rotation - axis_angle,
                scale: p.scale,
                demonstrated: p.demonstrated,
            })
            .collect();
        let Charted {
            selected,
            chart,
            lookup,
            ..
        } = charted;
        let image = image.map(|image| ImageUnits {
            image,
            frames: layout
                .placements
                .iter()
                .map(|p| UnitFrame {
                    center: p.center,
                    rotation: p.rotation,
                    scale: p.scale,
                })
                .collect(),
            period: chart.period,
        });
        let points = selected.projected.points;
        let report = TextureReport {
            index: job.index,
            object: job.label.to_owned(),
            kind: element.kind,
            profile: element.profile,
            depth: element.depth,
            pattern: layout.report,
            region: selected.report,
            chart: chart.report.clone(),
            demonstration_offsets: points.iter().map(|p| p.distance).collect(),
            units,
            footprints: Vec::new(),
            holes: Vec::new(),
            dropped: Vec::new(),
        };
        Plan {
            lookup,
            first: points[0],
            image,
            placed,
            report,
            chart,
        }
    }
}

/// The seed of `scatter` patterns: fixed, so that a hints file always gives the same units.
const SCATTER_SEED: u64 = 0x0074_6162_6279; // "tabby" in ASCII

/// The map from the hints' points to the object's frame: the identity for `"space":
/// "object"`; for `"build"`, the inverse of the one rigid build item that places the object.
fn to_object_frame(
    space: hints::Space,
    placements: &[glam::DAffine3],
    at: &dyn Fn(TexturePointer) -> Location,
) -> Result<DAffine3, PipelineError> {
    let unsupported = |message: String| PipelineError::Unsupported {
        at: at(TexturePointer::Space),
        message,
    };
    let inverse = match (space, placements) {
        (hints::Space::Object, _) => glam::DAffine3::IDENTITY,
        (hints::Space::Build, []) => {
            return Err(unsupported(
                "\"space\": \"build\" needs the object on the build plate, and no build item places it; give points in the object's frame".into(),
            ));
        }
        (hints::Space::Build, [t]) => {
            let m = t.matrix3;
            let rigid = (m.transpose() * m - glam::DMat3::IDENTITY)
                .to_cols_array()
                .iter()
                .all(|x| x.abs() < 1e-6);
            if !rigid || m.determinant() <= 0.0 {
                return Err(unsupported(
                    "\"space\": \"build\" needs a placement that only turns and moves the object (this one scales, shears or mirrors it); give points in the object's frame".into(),
                ));
            }
            t.inverse()
        }
        (hints::Space::Build, many) => {
            return Err(unsupported(format!(
                "\"space\": \"build\" is ambiguous: the object is placed {} times on the build plate; give points in the object's frame",
                many.len()
            )));
        }
    };
    Ok(inverse)
}

/// A stroke's points projected to the surface and mapped into the chart (`region`: the
/// region's faces and the model units per millimetre, for the error of a point outside it).
fn stroke_uv(
    mesh: &Mesh,
    bvh: &Bvh,
    chart: &Chart,
    index: &ChartIndex,
    points: &[crate::mesh::Vec3],
    region: (&[u32], f64),
    at: &dyn Fn(TexturePointer) -> Location,
) -> Result<Vec<glam::DVec2>, PipelineError> {
    let mut out = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let Some(c) = surface::project(bvh, mesh, *p) else {
            unreachable!("a validated solid has faces")
        };
        let Some(entry) = index.entry(c.face) else {
            let what = format!("stroke point {k}");
            let here = at(TexturePointer::StrokePoint(k));
            return Err(outside_region(here, &what, mesh, &c, region.0, region.1));
        };
        out.push(surface::uv_of(chart, entry, &c));
    }
    Ok(out)
}

/// A pattern error at the hints value it is about.
fn pattern_error(source: PatternError, at: &dyn Fn(TexturePointer) -> Location) -> PipelineError {
    let pointer = match &source {
        PatternError::DemonstratedOutside { unit, .. } => TexturePointer::UnitAt(*unit),
        PatternError::NoStroke | PatternError::NonFiniteStroke { .. } => TexturePointer::Stroke,
        PatternError::CountBelowDemonstrated { .. } | PatternError::CountNotApplicable { .. } => {
            TexturePointer::Count
        }
        PatternError::EmptyShape => TexturePointer::Shape,
        _ => TexturePointer::Pattern,
    };
    PipelineError::Pattern {
        at: at(pointer),
        source,
    }
}
