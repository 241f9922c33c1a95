//! One texture's stages: demonstration, region, chart, placement, imprint and extrusion.

use super::measure::Footprint;
use super::overlap::FaceOrigin;
use super::report::{TextureReport, Timings, UnitReport};
use super::surface::{self, ChartIndex};
use super::{HintsText, NOZZLE_MM, PipelineError, RunOptions};
use crate::hints::{self, Location, Region, TexturePointer};
use crate::io::file::SideFiles;
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::Bvh;
use crate::mesh::bvh::ClosestPoint;
use crate::mesh::weld::{WeldOptions, weld};
use crate::param::Chart;
use crate::param::{self, ChartOptions};
use crate::pattern::{self, Demonstrated, PatternError, PatternInput, PatternOptions};
use crate::region;
use crate::shape;
use crate::texture::hole::{self, HoleError, HoleOptions};
use crate::texture::relief::{ReliefError, ReliefOptions};
use crate::texture::{self, Imprint, ImprintOptions, Placed, UvRegion};
use crate::vocab::{Kind, RegionMethod, Vocabulary};
use std::time::Instant;

/// One texture's inputs.
pub struct TextureJob<'a> {
    pub index: usize,
    /// The object's index among the model's objects.
    pub object: usize,
    pub texture: &'a hints::Texture,
    pub label: &'a str,
    /// Where the side files the hints name (an SVG) are read, and whether they are confined.
    pub side_files: SideFiles<'a>,
    pub tolerance: f64,
    /// Model units per millimetre.
    pub per_mm: f64,
    /// The object's triangle count in the file, for `faces` regions.
    pub file_faces: usize,
    /// The object as the file stores it, for mapping `faces` through the weld.
    pub original: &'a Mesh,
    /// The build items that place the object, for `"space": "build"`.
    pub placements: &'a [glam::DAffine3],
    /// Per face of the mesh, the earlier texture it belongs to ([`super::overlap`]).
    pub owner: Option<&'a [u32]>,
    pub located: &'a HintsText<'a>,
}

/// Where one texture's units go, before any geometry is made.
pub struct Plan {
    /// The region's chart.
    pub chart: Chart,
    /// The unit polygons in the chart, seam copies included; `unit` is the placement's index.
    pub placed: Vec<Placed>,
    /// The surface point of the first demonstrated unit.
    pub first: ClosestPoint,
    /// The report, without footprints yet.
    pub report: TextureReport,
}

/// The bumps of one texture as a solid of their own ([`RunOptions::separate_volume`]).
pub struct TexturePart {
    /// The bumps, each closed by its footprint.
    pub mesh: Mesh,
}

/// What one texture made.
pub struct Textured {
    /// The textured mesh; with [`RunOptions::separate_volume`], the base the bumps stand on.
    pub mesh: Mesh,
    /// The texture's report.
    pub report: TextureReport,
    /// With [`RunOptions::separate_volume`], the bumps.
    pub part: Option<TexturePart>,
    /// Where the faces of `mesh` come from (`None` for holes).
    pub faces: Option<FaceOrigin>,
}

/// Applies one texture to `mesh`, returning the new mesh and the texture's report.
pub fn apply_texture(
    mesh: Mesh,
    job: &TextureJob,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<Textured, PipelineError> {
    let plan = plan_texture(&mesh, job, options, timings, warnings)?;
    let i = job.index;
    let element = &job.texture.element;
    let at = |p: TexturePointer| job.located.at(i, p);
    (options.progress)(&format!("imprinting {} units", plan.report.pattern.units));
    let t = Instant::now();
    let region = UvRegion {
        faces: &plan.chart.faces,
        corner_uv: &plan.chart.corner_uv,
    };
    let mut report = plan.report;
    let mut part = None;
    let mut faces = None;
    let out = match element.kind {
        Kind::Bump | Kind::Emboss => {
            let sign = if element.kind == Kind::Bump {
                1.0
            } else {
                -1.0
            };
            let relief = texture::relief(
                &mesh,
                &region,
                &plan.placed,
                &ReliefOptions {
                    depth: sign * element.depth,
                    profile: element.profile,
                    ..ReliefOptions::DEFAULT
                },
            )
            .map_err(|source| relief_error(source, i, &at))?;
            // A unit across a periodic chart's seam is imprinted as two shifted copies, which
            // come back as two shapes of the same units: one footprint on the surface.
            let mut merged: Vec<(Vec<usize>, crate::mesh::Vec3, f64)> = Vec::new();
            for shape in &relief.shapes {
                let key = units(&shape.units);
                let moment = shape.footprint_center * shape.footprint_area;
                match merged.iter_mut().find(|(k, _, _)| *k == key) {
                    Some((_, m, a)) => {
                        *m += moment;
                        *a += shape.footprint_area;
                    }
                    None => merged.push((key, moment, shape.footprint_area)),
                }
            }
            report.footprints = merged
                .into_iter()
                .map(|(units, moment, area)| Footprint {
                    units,
                    center: (area > 0.0).then(|| (moment / area).to_array()),
                    area,
                })
                .collect();
            if options.separate_volume {
                let parts =
                    texture::separate(relief).map_err(|e| PipelineError::SeparateVolume {
                        at: Some(at(TexturePointer::Kind)),
                        message: e.to_string(),
                    })?;
                part = Some(TexturePart {
                    mesh: parts.texture,
                });
                faces = Some(FaceOrigin {
                    origin: parts.base_origin,
                    mine: parts.footprint,
                });
                parts.base
            } else {
                let base = relief.base.triangles.len();
                faces = Some(FaceOrigin {
                    origin: (0..relief.mesh.triangles.len())
                        .map(|f| relief.base_origin.get(f).copied().unwrap_or(u32::MAX))
                        .collect(),
                    mine: (0..relief.mesh.triangles.len())
                        .map(|f| f >= base || relief.face_shape[f] != u32::MAX)
                        .collect(),
                });
                relief.mesh
            }
        }
        Kind::Hole => {
            let holes = hole::cut_holes(&mesh, &region, &plan.placed, &HoleOptions::DEFAULT)
                .map_err(|source| hole_error(source, i, &at))?;
            report.footprints = holes
                .holes
                .iter()
                .map(|h| Footprint {
                    units: units(&h.units),
                    center: None,
                    area: h.area,
                })
                .collect();
            report.holes = holes.holes;
            holes.mesh
        }
    };
    timings.texture += t.elapsed().as_secs_f64();
    printability(&mesh, &report, job, warnings);
    Ok(Textured {
        mesh: out,
        report,
        part,
        faces,
    })
}

/// Warnings about where units sit: on the face the part rests on (the lowest, downward face),
/// or facing down by more than 45°, where their walls overhang.
fn printability(mesh: &Mesh, report: &TextureReport, job: &TextureJob, warnings: &mut Vec<String>) {
    let bvh = Bvh::new(mesh);
    let floor = mesh.bounds().min.z;
    let tolerance = 0.05 * job.per_mm;
    let (mut resting, mut overhanging) = (0, 0);
    for f in &report.footprints {
        let Some(c) = f.center else { continue };
        let Some(at) = surface::project(&bvh, mesh, glam::DVec3::from_array(c)) else {
            continue;
        };
        let n = mesh.face_cross(at.face as usize).normalize_or_zero();
        if n.z < -0.99 && at.point.z - floor < tolerance {
            resting += 1;
        } else if n.z < -std::f64::consts::FRAC_1_SQRT_2 {
            overhanging += 1;
        }
    }
    let i = job.index;
    if resting > 0 {
        warnings.push(format!(
            "texture {i}: {resting} unit(s) on the face the part rests on (z = {floor:.2}); turn the part or move them"
        ));
    }
    if overhanging > 0 {
        warnings.push(format!(
            "texture {i}: {overhanging} unit(s) face down by more than 45°; their walls overhang and may need support"
        ));
    }
}

/// Placement indices as a sorted list without repeats.
fn units(units: &[u32]) -> Vec<usize> {
    let mut out: Vec<usize> = units.iter().map(|&u| u as usize).collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// A relief error, naming the unit (placement) at fault when there is one.
fn relief_error(
    source: ReliefError,
    texture: usize,
    at: &dyn Fn(TexturePointer) -> Location,
) -> PipelineError {
    let unit = match &source {
        ReliefError::BorderWall { unit, .. } | ReliefError::SelfIntersection { unit, .. } => {
            Some(*unit as usize)
        }
        _ => None,
    };
    match unit {
        Some(unit) => PipelineError::Unit {
            at: at(TexturePointer::Depth),
            unit,
            message: source.to_string(),
        },
        None => PipelineError::Texture {
            texture,
            message: source.to_string(),
        },
    }
}

/// A hole error, naming the first unit at fault when there is one.
fn hole_error(
    source: HoleError,
    texture: usize,
    at: &dyn Fn(TexturePointer) -> Location,
) -> PipelineError {
    let units = match &source {
        HoleError::NoNormal { units: u, .. }
        | HoleError::NoInnerWall { units: u, .. }
        | HoleError::FarSurface { units: u, .. }
        | HoleError::BadCutter { units: u, .. } => units(u),
        _ => Vec::new(),
    };
    match units.first() {
        Some(&unit) => PipelineError::Unit {
            at: at(TexturePointer::Kind),
            unit,
            message: source.to_string(),
        },
        None => PipelineError::Texture {
            texture,
            message: source.to_string(),
        },
    }
}

/// The imprint of a plan's units on `mesh`.
pub fn imprint(mesh: &Mesh, plan: &Plan, texture: usize) -> Result<Imprint, PipelineError> {
    let region = UvRegion {
        faces: &plan.chart.faces,
        corner_uv: &plan.chart.corner_uv,
    };
    texture::imprint(mesh, &region, &plan.placed, &ImprintOptions::DEFAULT)
        .map_err(|source| PipelineError::Imprint { texture, source })
}

/// Projects the demonstration, selects and charts the region, and places the units.
pub fn plan_texture(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<Plan, PipelineError> {
    let i = job.index;
    let texture = job.texture;
    let at = |p: TexturePointer| job.located.at(i, p);
    let element = &texture.element;
    let to_object = to_object_frame(texture.space, job.placements, &at)?;
    let shape = shape::polygons_in(&element.shape, &job.side_files, job.tolerance, warnings)
        .map_err(|source| PipelineError::Shape {
            at: at(TexturePointer::Shape),
            source: Box::new(source),
        })?;
    let (lo, hi) = shape::bounds(&shape).unwrap_or_default();
    let unit_size = (hi - lo).max_element();

    // Project the demonstration.
    let t = Instant::now();
    (options.progress)("selecting the region");
    let bvh = Bvh::new(mesh);
    let adjacency = Adjacency::new(mesh);
    let mut points = Vec::with_capacity(texture.demonstration.len());
    for (k, d) in texture.demonstration.iter().enumerate() {
        let scale = d.scale.max(1.0);
        let Some(p) = surface::project(&bvh, mesh, to_object(d.at)) else {
            unreachable!("a validated solid has faces")
        };
        if p.distance > options.max_offset_units * unit_size * scale {
            return Err(PipelineError::Point {
                at: at(TexturePointer::UnitAt(k)),
                message: format!(
                    "demonstrated unit {} is {:.3} from the surface, more than {} unit sizes ({:.3}); the nearest surface point is [{:.3}, {:.3}, {:.3}]",
                    k,
                    p.distance,
                    options.max_offset_units,
                    options.max_offset_units * unit_size * scale,
                    p.point.x,
                    p.point.y,
                    p.point.z
                ),
            });
        }
        if let Some(&earlier) = job.owner.and_then(|o| o.get(p.face as usize))
            && earlier != super::overlap::NONE
        {
            return Err(PipelineError::Overlap {
                at: at(TexturePointer::UnitAt(k)),
                message: format!(
                    "on object {}, demonstrated unit {k} of texture {i} stands on the footprints of texture {earlier}",
                    job.label
                ),
            });
        }
        points.push(p);
    }
    let seed = points[0].face;
    let mut auto_report = None;
    let (faces, method) = match &texture.region {
        Region::All => (region::all(mesh), RegionMethod::All.name().to_owned()),
        Region::Faces(list) => {
            let welded = weld(job.original, &WeldOptions::DEFAULT);
            let faces =
                region::faces(list, &welded.face_origin, job.file_faces).map_err(|source| {
                    PipelineError::Region {
                        at: at(TexturePointer::Region),
                        source,
                    }
                })?;
            (faces, RegionMethod::Faces.name().to_owned())
        }
        Region::Within { center, radius } => {
            let Some(c) = surface::project(&bvh, mesh, to_object(*center)) else {
                unreachable!("a validated solid has faces")
            };
            if c.distance > *radius + options.max_offset_units * unit_size {
                return Err(PipelineError::Point {
                    at: at(TexturePointer::WithinCenter),
                    message: format!(
                        "the region's centre is {:.3} from the surface, farther than its radius",
                        c.distance
                    ),
                });
            }
            let faces = region::within(mesh, &adjacency, c.face, c.point, *radius);
            (
                region::fill_pinches(mesh, &adjacency, &faces),
                RegionMethod::Within.name().to_owned(),
            )
        }
        Region::Smooth { max_angle } => (
            region::smooth(mesh, &adjacency, seed, *max_angle),
            RegionMethod::Smooth.name().to_owned(),
        ),
        Region::Auto { radius } => {
            let radius = radius.unwrap_or_else(|| {
                region::auto::default_radius(
                    &points.iter().map(|p| p.point).collect::<Vec<_>>(),
                    unit_size,
                )
            });
            let reach = 0.5 * (hi - lo).length();
            let units: Vec<_> = (points.iter().zip(&texture.demonstration))
                .map(|(p, d)| region::auto::DemonstratedUnit {
                    face: p.face,
                    point: p.point,
                    reach: reach * d.scale,
                })
                .collect();
            let found =
                region::auto::auto_for(mesh, &adjacency, &units, radius).map_err(|source| {
                    PipelineError::Region {
                        at: at(TexturePointer::Region),
                        source,
                    }
                })?;
            let method = found.report.describe();
            auto_report = Some(found.report);
            (found.faces, method)
        }
    };
    let mut region_report = region::report(mesh, &adjacency, &faces, method);
    region_report.auto = auto_report;
    timings.region += t.elapsed().as_secs_f64();

    (options.progress)(&format!("charting the region ({} faces)", faces.len()));
    let t = Instant::now();
    let chart_options = ChartOptions {
        avoid: Some(points[0].point),
        ..ChartOptions::DEFAULT
    };
    let chart =
        param::chart(mesh, &faces, &chart_options).map_err(|source| PipelineError::Chart {
            at: at(TexturePointer::Region),
            source,
        })?;
    timings.chart += t.elapsed().as_secs_f64();
    let index = ChartIndex::new(&chart, mesh.triangles.len());
    let mut uv = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let Some(entry) = index.entry(p.face) else {
            return Err(PipelineError::Point {
                at: at(TexturePointer::UnitAt(k)),
                message: format!(
                    "demonstrated unit {} lies on face {}, outside the region",
                    k, p.face
                ),
            });
        };
        uv.push((entry, surface::uv_of(&chart, entry, p)));
    }

    let first_axis = surface::default_axis(mesh, &chart, uv[0].0);
    let demonstrated: Vec<Demonstrated> = texture
        .demonstration
        .iter()
        .zip(&uv)
        .map(|(d, (_, c))| Demonstrated {
            uv: *c,
            rotation: element.rotation + d.rotation,
            scale: d.scale,
        })
        .collect();
    let stroke = match &texture.stroke {
        None => None,
        Some(points) => {
            let points: Vec<_> = points.iter().map(|&p| to_object(p)).collect();
            Some(stroke_uv(mesh, &bvh, &chart, &index, &points, &at)?)
        }
    };
    let layout = pattern::infer(&PatternInput {
        pattern: texture.pattern,
        count: texture.count,
        edge: texture.edge,
        demonstrated: &demonstrated,
        stroke: stroke.as_deref(),
        first_axis,
        shape: &shape,
        chart: &chart,
        seed: SCATTER_SEED,
        mesh,
        options: PatternOptions::DEFAULT,
    })
    .map_err(|source| pattern_error(source, &at))?;
    let placements = &layout.placements;
    let narrowest = (hi - lo).min_element()
        * placements
            .iter()
            .map(|p| p.scale)
            .fold(f64::INFINITY, f64::min);
    if narrowest < NOZZLE_MM * job.per_mm {
        warnings.push(format!(
            "texture {i}: units {:.2} mm across are narrower than a {NOZZLE_MM} mm nozzle",
            narrowest / job.per_mm
        ));
    }
    let placed = pattern::placed(&layout, &shape, &chart);
    let axis = layout
        .report
        .steps
        .first()
        .copied()
        .unwrap_or(layout.report.first_axis);
    let axis_angle = axis[1].atan2(axis[0]).to_degrees();
    let unit_reports = placements
        .iter()
        .map(|p| UnitReport {
            uv: p.center.to_array(),
            rotation: p.rotation - axis_angle,
            scale: p.scale,
            demonstrated: p.demonstrated,
        })
        .collect();

    let report = TextureReport {
        index: i,
        object: job.label.to_owned(),
        kind: element.kind,
        profile: element.profile,
        depth: element.depth,
        pattern: layout.report,
        region: region_report,
        chart: chart.report.clone(),
        demonstration_offsets: points.iter().map(|p| p.distance).collect(),
        units: unit_reports,
        footprints: Vec::new(),
        holes: Vec::new(),
    };
    Ok(Plan {
        first: points[0],
        placed,
        report,
        chart,
    })
}

/// The seed of `scatter` patterns: fixed, so that a hints file always gives the same units.
const SCATTER_SEED: u64 = 0x0074_6162_6279; // "tabby" in ASCII

/// The map from the hints' points to the object's frame: the identity for `"space":
/// "object"`; for `"build"`, the inverse of the one rigid build item that places the object.
fn to_object_frame(
    space: hints::Space,
    placements: &[glam::DAffine3],
    at: &dyn Fn(TexturePointer) -> Location,
) -> Result<impl Fn(crate::mesh::Vec3) -> crate::mesh::Vec3, PipelineError> {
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
    Ok(move |p| inverse.transform_point3(p))
}

/// A stroke's points projected to the surface and mapped into the chart.
fn stroke_uv(
    mesh: &Mesh,
    bvh: &Bvh,
    chart: &Chart,
    index: &ChartIndex,
    points: &[crate::mesh::Vec3],
    at: &dyn Fn(TexturePointer) -> Location,
) -> Result<Vec<glam::DVec2>, PipelineError> {
    let mut out = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let Some(c) = surface::project(bvh, mesh, *p) else {
            unreachable!("a validated solid has faces")
        };
        let Some(entry) = index.entry(c.face) else {
            return Err(PipelineError::Point {
                at: at(TexturePointer::StrokePoint(k)),
                message: format!(
                    "stroke point {} lies on face {}, outside the region",
                    k, c.face
                ),
            });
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
