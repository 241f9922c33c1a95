//! One texture's geometry: its plan ([`super::plan`]) imprinted and raised, sunk or cut.

use super::dropped::{self, Rule, make_dropping};
use super::measure::Footprint;
use super::overlap::FaceOrigin;
use super::plan::{Plan, plan_texture};
use super::report::{TextureReport, Timings};
use super::surface;
use super::{HintsText, PipelineError, RunOptions};
use crate::hints::{self, Location, TexturePointer};
use crate::index::OptIndex;
use crate::io::file::SideFiles;
use crate::mesh::Mesh;
use crate::mesh::bvh::Bvh;
use crate::mesh::validate::ValidateOptions;
use crate::texture::height::{self, FillOptions, HeightOptions, ImageFill, ImageUnits};
use crate::texture::hole::{self, HoleError, HoleOptions};
use crate::texture::relief::{ReliefError, ReliefOptions, ReliefShape};
use crate::texture::{self, Imprint, ImprintError, ImprintOptions, UvRegion};
use crate::verify::VerifyOptions;
use crate::vocab::{Kind, Pattern};
use glam::DVec2;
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
    /// The chordal tolerance in model units: outlines flattened, profile rings placed.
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
    pub owner: Option<&'a [OptIndex]>,
    pub located: &'a HintsText<'a>,
}

impl TextureJob<'_> {
    /// The hints' location of `value` within this texture.
    pub fn at(&self, value: TexturePointer) -> Location {
        self.located.at(self.index, value)
    }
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
    (options.progress)(&format!("imprinting {} units", plan.report.pattern.units));
    let t = Instant::now();
    let done = make(&mesh, job, &plan, options)?;
    timings.texture += t.elapsed().as_secs_f64();
    printability(&mesh, &done.report, job, warnings);
    Ok(done)
}

/// The geometry of a plan: its units raised, sunk or cut, the generated units that cannot be
/// made dropped ([`super::dropped`]) and listed in the report.
///
/// # Errors
/// [`PipelineError::Unit`] for a demonstrated unit that cannot be made (or any, with the
/// texture's `strict`), [`PipelineError::Texture`] and [`PipelineError::SeparateVolume`].
pub fn make(
    mesh: &Mesh,
    job: &TextureJob,
    plan: &Plan,
    options: &RunOptions,
) -> Result<Textured, PipelineError> {
    match job.texture.element.kind {
        Kind::Bump | Kind::Emboss => raise(mesh, job, plan, options),
        Kind::Hole => holes(mesh, job, plan),
    }
}

/// The rule for dropping units of `plan` ([`super::dropped`]).
fn rule<'a>(job: &TextureJob, plan: &'a Plan) -> Rule<'a> {
    Rule {
        units: &plan.report.units,
        strict: job.texture.strict,
    }
}

/// A bump or an emboss: the units raised or sunk by the element's depth and profile.
fn raise(
    mesh: &Mesh,
    job: &TextureJob,
    plan: &Plan,
    options: &RunOptions,
) -> Result<Textured, PipelineError> {
    let element = &job.texture.element;
    let sign = if element.kind == Kind::Bump {
        1.0
    } else {
        -1.0
    };
    let region = UvRegion {
        faces: &plan.chart.faces,
        corner_uv: &plan.chart.corner_uv,
    };
    let relief_options = ReliefOptions {
        depth: sign * element.depth,
        profile: element.profile,
        tolerance: job.tolerance,
        ..ReliefOptions::DEFAULT
    };
    let height_options = HeightOptions {
        depth: sign * element.depth,
        tolerance: options.height_tolerance_mm * job.per_mm,
        simplify: options.height_simplify,
        ..HeightOptions::DEFAULT
    };
    let made = match (&plan.image, job.texture.pattern) {
        (Some(units), Pattern::Fill) => {
            image_fill(mesh, &region, plan, units, &height_options, job, options)
                .map(|relief| (relief, Vec::new()))
        }
        _ => make_dropping(
            &plan.placed,
            &rule(job, plan),
            |placed| match &plan.image {
                Some(units) => height::relief(mesh, &region, placed, units, &height_options),
                None => texture::relief(mesh, &region, placed, &relief_options),
            },
            |e| relief_units(e).to_vec(),
        ),
    };
    let (relief, dropped) = made.map_err(|source| {
        let named = relief_units(&source).to_vec();
        unit_error(&named, source.to_string(), TexturePointer::Depth, job, plan)
    })?;
    let mut report = plan.report.clone();
    report.footprints = merged_footprints(&relief.shapes);
    report.dropped = dropped::report(mesh, &plan.chart, &plan.report.units, dropped);
    textured(relief, report, options.separate_volume, job)
}

/// The textured mesh of `relief` with `report`: in place, with each face's origin in the
/// input, or (`separate`) split into the base and the texture's part.
fn textured(
    relief: texture::Relief,
    report: TextureReport,
    separate: bool,
    job: &TextureJob,
) -> Result<Textured, PipelineError> {
    if !separate {
        let base = relief.base.triangles.len();
        let faces = FaceOrigin {
            origin: (0..relief.mesh.triangles.len())
                .map(|f| relief.base_origin.get(f).copied().into())
                .collect(),
            mine: (0..relief.mesh.triangles.len())
                .map(|f| f >= base || relief.face_shape[f].is_some())
                .collect(),
        };
        return Ok(Textured {
            mesh: relief.mesh,
            report,
            part: None,
            faces: Some(faces),
        });
    }
    let parts = texture::separate(relief).map_err(|e| PipelineError::SeparateVolume {
        at: Some(job.at(TexturePointer::Kind)),
        message: e.to_string(),
    })?;
    Ok(Textured {
        mesh: parts.base,
        report,
        part: Some(TexturePart {
            mesh: parts.texture,
        }),
        faces: Some(FaceOrigin {
            origin: parts.base_origin.into_iter().map(OptIndex::some).collect(),
            mine: parts.footprint,
        }),
    })
}

/// An image fill ([`height::fill`]): the plan's tiles' lattice (the pattern's snapped steps
/// from the first tile's centre) over the whole region, faded at its border over the image's
/// `fade` (in the model's unit), else [`RunOptions::fill_fade_mm`].
fn image_fill(
    mesh: &Mesh,
    region: &UvRegion,
    plan: &Plan,
    units: &ImageUnits,
    options: &HeightOptions,
    job: &TextureJob,
    run: &RunOptions,
) -> Result<crate::texture::Relief, ReliefError> {
    let steps = &plan.report.pattern.steps;
    let (Some(first), [a, b]) = (units.frames.first(), steps.as_slice()) else {
        return Err(ReliefError::from(height::HeightError::Option {
            what: "tile lattice",
            value: steps.len() as f64,
        }));
    };
    let fill = ImageFill {
        image: units.image.clone(),
        origin: first.center,
        steps: [DVec2::from_array(*a), DVec2::from_array(*b)],
        period: units.period,
    };
    let fade = match &job.texture.element.shape {
        crate::shape::Shape::Image { fade: Some(f), .. } => *f,
        _ => run.fill_fade_mm * job.per_mm,
    };
    let fill_options = FillOptions { fade };
    let tiles = (0..units.frames.len() as u32).collect();
    height::fill(mesh, region, &fill, tiles, options, &fill_options)
}

/// One footprint per set of units: a unit across a periodic chart's seam is imprinted as two
/// shifted copies, which come back as two shapes of the same units.
fn merged_footprints(shapes: &[ReliefShape]) -> Vec<Footprint> {
    let mut merged: Vec<(Vec<usize>, crate::mesh::Vec3, f64)> = Vec::new();
    for shape in shapes {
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
    merged
        .into_iter()
        .map(|(units, moment, area)| Footprint {
            units,
            center: (area > 0.0).then(|| (moment / area).to_array()),
            area,
        })
        .collect()
}

/// A hole through the wall under every connected union of units.
fn holes(mesh: &Mesh, job: &TextureJob, plan: &Plan) -> Result<Textured, PipelineError> {
    let region = UvRegion {
        faces: &plan.chart.faces,
        corner_uv: &plan.chart.corner_uv,
    };
    // The result is verified with every object (`verify_objects`): here only its topology,
    // not the self-intersection search and Manifold's imports a second time.
    let options = HoleOptions {
        verify: VerifyOptions {
            validate: ValidateOptions {
                self_intersections: false,
                ..ValidateOptions::DEFAULT
            },
            manifold_rust: false,
            manifold_cpp: false,
        },
        ..HoleOptions::DEFAULT
    };
    let (holes, dropped) = make_dropping(
        &plan.placed,
        &rule(job, plan),
        |placed| hole::cut_holes(mesh, &region, placed, &options),
        |e| hole_units(e).to_vec(),
    )
    .map_err(|source| {
        let named = hole_units(&source).to_vec();
        unit_error(&named, source.to_string(), TexturePointer::Kind, job, plan)
    })?;
    let mut report = plan.report.clone();
    report.dropped = dropped::report(mesh, &plan.chart, &plan.report.units, dropped);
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
    Ok(Textured {
        mesh: holes.mesh,
        report,
        part: None,
        faces: None,
    })
}

/// Warnings about where units sit: bumps on the face the part rests on (the lowest, downward
/// face), or units facing down by more than 45°, where their walls overhang.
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
    // A bump under the part lifts it off the bed; grooves or holes in the face it rests on
    // print as its first layers' outline (as text set into a part's underside does).
    if resting > 0 && job.texture.element.kind == Kind::Bump {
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

/// The units (placements) a relief error names.
fn relief_units(e: &ReliefError) -> &[u32] {
    match e {
        ReliefError::BorderWall { unit, .. } | ReliefError::SelfIntersection { unit, .. } => {
            std::slice::from_ref(unit)
        }
        ReliefError::Imprint(ImprintError::SeamMismatch { units, .. }) => units,
        _ => &[],
    }
}

/// The units (placements) of the patch a hole error is about.
fn hole_units(e: &HoleError) -> &[u32] {
    match e {
        HoleError::NoNormal { units, .. }
        | HoleError::NoInnerWall { units, .. }
        | HoleError::FarSurface { units, .. }
        | HoleError::BadCutter { units, .. }
        | HoleError::Imprint(ImprintError::SeamMismatch { units, .. }) => units,
        _ => &[],
    }
}

/// The error of the first of the units (placements) `named`, pointing at `option`, or of
/// the whole texture when none is named. A demonstrated unit is named as such (and by its
/// number in the pattern too, where that differs).
fn unit_error(
    named: &[u32],
    message: String,
    option: TexturePointer,
    job: &TextureJob,
    plan: &Plan,
) -> PipelineError {
    let Some(&unit) = named.first() else {
        return PipelineError::Texture {
            texture: job.index,
            message,
        };
    };
    let unit = unit as usize;
    let message = match plan.report.units.get(unit).and_then(|u| u.demonstrated) {
        Some(k) if k == unit => format!("demonstrated unit {k}: {message}"),
        Some(k) => format!("demonstrated unit {k} is unit {unit} of the pattern: {message}"),
        None => message,
    };
    PipelineError::Unit {
        at: job.at(option),
        unit,
        message,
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
