//! The whole job: a model and its hints in, a textured, verified 3MF and a report out.
//!
//! [`run`] is what `tabby apply` (and the watch daemon, through it) does:
//!
//! 1. **Load**: the hints are read strictly; the model is read, and each object to texture is
//!    welded (a 3MF object in its own frame, so the result goes back into the same package with
//!    its other objects and project settings). The hints' lengths are converted to the model's
//!    unit. An object that is not a closed, oriented solid is refused: texturing it could only
//!    give a broken file.
//! 2. Per texture, in order, on the current mesh of its object:
//!    - every demonstrated point is projected to the surface (closest point, BVH); one farther
//!      than [`RunOptions::max_offset_units`] unit sizes is an error that names it;
//!    - the region is selected ([`crate::region`]) and charted ([`crate::param::chart`]);
//!    - the demonstrated points are mapped into the chart, and every unit placed there;
//!    - the units are imprinted on the region and raised or sunk ([`crate::texture`]).
//! 3. **Verify**: each textured object must be closed, edge-manifold, consistently oriented, of
//!    positive volume, and have no more intersecting face pairs than its input had (a model
//!    with its own self-intersections is not blamed for them). A result that fails is an error,
//!    and nothing is written.
//! 4. **Encode**: a 3MF input is written back with the textured meshes spliced in; an STL or OBJ
//!    input becomes a new 3MF, in millimetres, with the tool's version and the hints' hash in
//!    its metadata.
//!
//! Several textures on one object are applied one after another; each later texture's region is
//! found on the mesh the earlier ones left (a `faces` region is only valid for the first).
//!
//! With [`RunOptions::separate_volume`] every texture must be a bump, and a 3MF object must hold
//! its own mesh; both are checked before any work. Each relief is then split
//! ([`crate::texture::separate()`]): the object's mesh stays the base, with the footprints
//! imprinted, and the bumps (each closed by its footprint) gather in the object's texture part,
//! so a later texture stands on the base too and may not overlap an earlier one's footprints.
//! The base and the texture are verified one by one, and written as two parts of one object.
//!
//! # Errors
//!
//! [`PipelineError`]: each variant says what was wrong and where (the hints file's line,
//! column and JSON pointer where the problem is in the hints), and which exit code it means
//! ([`PipelineError::exit`]).

mod dropped;
mod error;
pub mod measure;
mod model;
mod overlap;
mod part;
mod parts;
mod plan;
pub mod report;
mod ring;
pub mod session;
mod stage;
pub mod suggest;
pub mod surface;
mod true_size;

pub use error::PipelineError;
pub use suggest::{Suggestion, suggest};

use crate::hints::{self, Location, TexturePointer};
use crate::index::OptIndex;
use crate::io::file::{FileLimits, SideFiles};
use crate::io::threemf::PartsPlacement;
use crate::io::{Format, ReadError};
use crate::mesh::Mesh;
use crate::mesh::validate::changed::changed_faces;
use crate::mesh::validate::{ValidateOptions, validate, validate_changed};
use crate::mesh::weld::{WeldOptions, near_pairs, weld};
use crate::verify::{self, manifold_rust::SelfIntersections};
use model::{encode, load, pick_object};
use overlap::Footprints;
use report::{HintsSource, Report, TextureReport, Timings, Tool, Verification};
use stage::{TextureJob, TexturePart, Textured, apply_texture};
use std::path::Path;
use std::time::Instant;

/// The nozzle width that printability warnings assume, in millimetres.
pub const NOZZLE_MM: f64 = 0.4;

/// How [`run`] behaves.
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Called with a short sentence as each stage starts. Default: does nothing.
    pub progress: &'a dyn Fn(&str),
    /// How far from the surface a demonstrated point may be, in unit sizes (the larger side of
    /// the unit's box). Default: 3.
    pub max_offset_units: f64,
    /// The chordal tolerance, in millimetres: curved unit outlines are flattened, and the dome
    /// profile's rings placed and every profile ring simplified, so that the texture stays
    /// within it of its ideal shape. Default: 0.01.
    pub tolerance_mm: f64,
    /// Write each textured object as two parts of one object, the base and the texture (the
    /// bumps, each closed by its footprint on the base), so that a multi-material printer can
    /// print the texture in another colour; see [`separate`](crate::texture::separate()).
    /// Only bumps can be separated. Default: false.
    pub separate_volume: bool,
    /// With [`RunOptions::separate_volume`], the extruder (counted from 1) that prints the
    /// texture part, written into the slicer project's settings of that part; the base keeps
    /// its own. Only a slicer project can say it (a PrusaSlicer project's volume config key
    /// `extruder`): for an STL, OBJ or plain 3MF input it is a usage error. Default: `None`
    /// (the texture part takes the base's settings).
    pub texture_extruder: Option<std::num::NonZeroU32>,
    /// Let the hints name side files (SVG units) outside the hints file's folder: absolute
    /// paths, `..` and links that leave it (see [`crate::io::file`]). For a user's own files
    /// on the command line; never for a watch folder. Default: false.
    pub allow_outside: bool,
    /// The largest model, hints and side files read. Default: [`FileLimits::DEFAULT`].
    pub limits: FileLimits,
    /// How far an image unit's surface may depart from the image's bilinear height, in
    /// millimetres ([`crate::texture::height`]). Default: 0.02.
    pub height_tolerance_mm: f64,
    /// Whether an image unit's refined faces are collapsed back where the image allows
    /// ([`crate::texture::height::HeightOptions::simplify`]). Default: true.
    pub height_simplify: bool,
    /// The width over which an image fill fades to zero height at its region's border, in
    /// millimetres ([`crate::texture::height::FillOptions::fade`]). Default: 1.0.
    pub fill_fade_mm: f64,
}

impl RunOptions<'_> {
    /// The defaults, as documented on each field.
    pub const DEFAULT: RunOptions<'static> = RunOptions {
        progress: &|_| {},
        max_offset_units: 3.0,
        tolerance_mm: 0.01,
        separate_volume: false,
        texture_extruder: None,
        allow_outside: false,
        limits: FileLimits::DEFAULT,
        height_tolerance_mm: 0.02,
        height_simplify: true,
        fill_fade_mm: 1.0,
    };
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions::DEFAULT
    }
}

/// A finished run: the 3MF's bytes and the report, neither written yet.
pub struct Outcome {
    /// The textured model as a 3MF file.
    pub model: Vec<u8>,
    /// What was done.
    pub report: Report,
}

/// Everything needed to report an error at a hints pointer.
struct HintsText<'a> {
    text: &'a str,
    path: &'a Path,
}

impl HintsText<'_> {
    fn at(&self, texture: usize, value: TexturePointer) -> Location {
        hints::locate(self.text, self.path, &value.pointer(texture))
    }
}

/// A model and its hints, read and checked, with every object to texture welded.
struct Loaded {
    text: String,
    hints_file: hints::Hints,
    /// The hints in the model's unit.
    hints: hints::Hints,
    source: model::Source,
    /// The model's objects, in the file's order.
    objects: Vec<ObjectJob>,
    unit: crate::io::Unit,
    /// The object of each texture.
    assignment: Vec<usize>,
}

/// One object of the model through a run: as the file holds it, and what the run has made of
/// it so far.
struct ObjectJob {
    /// The object as read.
    target: model::Target,
    /// Its welded mesh if a texture goes on it: the textured mesh once its textures are applied
    /// (taken while one works on it).
    mesh: Option<Mesh>,
    /// Before texturing, for an object a texture goes on.
    before: Option<Before>,
    /// Which texture each face of its mesh belongs to.
    footprints: Footprints,
    /// With [`RunOptions::separate_volume`], its bumps so far, every texture's together.
    texture_part: Option<Mesh>,
    /// Its verdict, once verified.
    verification: Option<Verification>,
    /// Where its parts went in the 3MF, once written as a base and a texture part.
    placement: Option<PartsPlacement>,
}

/// A textured object's input, to compare the result with.
#[derive(Clone, Copy, Debug)]
struct Before {
    volume: f64,
    /// Intersecting face pairs.
    crossings: usize,
    /// Vertices whose faces form more than one fan (a pinched vertex), which Manifold splits.
    pinched: usize,
}

impl ObjectJob {
    /// `target`, before any work.
    fn new(target: model::Target) -> ObjectJob {
        ObjectJob {
            target,
            mesh: None,
            before: None,
            footprints: Footprints::default(),
            texture_part: None,
            verification: None,
            placement: None,
        }
    }

    /// Welds the object's mesh for texturing and records its volume and crossings.
    ///
    /// # Errors
    /// [`PipelineError::NotSolid`] when the welded mesh is not a closed, oriented solid.
    fn weld(&mut self, model_path: &Path) -> Result<(), PipelineError> {
        let (welded, before) = weld_solid(&self.target, model_path)?;
        self.before = Some(before);
        self.mesh = Some(welded);
        Ok(())
    }

    /// Adds the bumps of one texture to the object's texture part.
    fn add_part(&mut self, part: TexturePart) {
        match &mut self.texture_part {
            Some(m) => m.append(&part.mesh),
            none => *none = Some(part.mesh),
        }
    }
}

/// The welded mesh of `target`, and its volume and crossings.
///
/// # Errors
/// [`PipelineError::NotSolid`] when the welded mesh is not a closed, oriented solid.
fn weld_solid(target: &model::Target, model_path: &Path) -> Result<(Mesh, Before), PipelineError> {
    let welded = weld(&target.mesh, &WeldOptions::DEFAULT).mesh;
    let check = validate(&welded, &ValidateOptions::DEFAULT);
    if !check.is_printable() {
        return Err(PipelineError::NotSolid {
            path: model_path.to_owned(),
            object: target.label.clone(),
            reason: check.errors().join("; "),
        });
    }
    let before = Before {
        volume: check.volume,
        crossings: check.self_intersections.as_ref().map_or(0, |f| f.count),
        pinched: check.non_manifold_vertices.count,
    };
    Ok((welded, before))
}

fn load_all(
    model_path: &Path,
    hints_path: &Path,
    options: &RunOptions,
) -> Result<Loaded, PipelineError> {
    let separate_volume = options.separate_volume;
    let text = hints::read_text(hints_path, options.limits.hints)?;
    let hints_file = hints::parse(&text, hints_path)?;
    let format = Format::from_path(model_path).ok_or_else(|| ReadError::UnknownFormat {
        path: model_path.to_owned(),
    })?;
    let (source, mut targets, unit) = load(model_path, format, &hints_file, options.limits.model)?;
    let hints = hints_file.in_unit(unit);
    let located = HintsText {
        text: &text,
        path: hints_path,
    };
    let mut assignment = Vec::with_capacity(hints.textures.len());
    for (i, t) in hints.textures.iter().enumerate() {
        assignment.push(pick_object(&targets, t.object.as_ref(), &located, i)?);
    }
    if separate_volume {
        parts::check_separable(&hints, &source, &targets, &assignment, &located)?;
    }
    if let Some(extruder) = options.texture_extruder {
        parts::check_extruder_holdable(extruder, separate_volume, &source, &targets, &assignment)?;
    }
    for (i, t) in hints.textures.iter().enumerate() {
        let k = assignment[i];
        part::check_writable(&source, &targets[k], &located, i)?;
        let chosen = part::pick_part(&targets[k], t.part.as_ref(), &located, i)?;
        match targets[k].part {
            Some(earlier) => part::same_part(&targets[k], earlier, chosen, &located, i)?,
            None => targets[k].part = Some(chosen),
        }
    }
    part::take_parts(&mut targets);
    let mut objects: Vec<ObjectJob> = targets.into_iter().map(ObjectJob::new).collect();
    for &k in &assignment {
        if objects[k].mesh.is_none() {
            objects[k].weld(model_path)?;
        }
    }
    Ok(Loaded {
        text,
        hints_file,
        hints,
        source,
        objects,
        unit,
        assignment,
    })
}

/// The signature of one texture's work: the object's current mesh in, its next mesh out.
type TextureStep<'s> = dyn FnMut(Mesh, &TextureJob, &mut Timings, &mut Vec<String>) -> Result<Textured, PipelineError>
    + 's;

/// Runs `step` on every texture in order, each on the mesh its object has by then.
fn each_texture(
    loaded: &mut Loaded,
    hints_path: &Path,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
    step: &mut TextureStep,
) -> Result<Vec<TextureReport>, PipelineError> {
    let located = HintsText {
        text: &loaded.text,
        path: hints_path,
    };
    let tolerance = options.tolerance_mm / loaded.unit.in_mm();
    let mut reports = Vec::new();
    for (i, texture) in loaded.hints.textures.iter().enumerate() {
        let object = &mut loaded.objects[loaded.assignment[i]];
        let mesh = object
            .mesh
            .take()
            .expect("every assigned object was loaded");
        if object.footprints.textured() && texture.region.names_file_faces() {
            return Err(PipelineError::Unsupported {
                at: located.at(i, TexturePointer::Region),
                message: "a `faces` region (or a `paint` region on a `faces` base) is only valid \
                          for the first texture on an object"
                    .into(),
            });
        }
        let target = &object.target;
        let owner = object.footprints.owner().map(<[OptIndex]>::to_vec);
        let job = TextureJob {
            index: i,
            object: loaded.assignment[i],
            texture,
            label: &target.label,
            side_files: SideFiles {
                folder: hints_path
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new(".")),
                confined: !options.allow_outside,
                limit: options.limits.side,
            },
            tolerance,
            per_mm: 1.0 / loaded.unit.in_mm(),
            file_faces: target.mesh.triangles.len(),
            original: &target.mesh,
            placements: &target.placements,
            owner: owner.as_deref(),
            located: &located,
        };
        let done = step(mesh, &job, timings, warnings)?;
        object.footprints.add(&job, done.faces.as_ref())?;
        if let Some(part) = done.part {
            object.add_part(part);
        }
        object.mesh = Some(done.mesh);
        reports.push(done.report);
    }
    Ok(reports)
}

/// One mesh's verdict: ours and Manifold's.
struct MeshVerdict {
    /// What is wrong; empty when it passes.
    errors: Vec<String>,
    /// The checkers that looked at it, with their versions.
    checkers: Vec<String>,
    triangles: usize,
    volume: f64,
    /// Intersecting face pairs.
    crossings: usize,
    components: usize,
}

/// Verifies `mesh`: closed, edge-manifold, oriented, of positive volume by our validator and
/// by Manifold, with at most `crossings_allowed` intersecting face pairs (those of the input).
/// When the `input` it was made from had none, only the faces not byte-identical to the
/// input's are searched for intersections (against every face near them).
fn verify_mesh(mesh: &Mesh, before: Option<&Before>, input: Option<&Mesh>) -> MeshVerdict {
    let crossings_allowed = before.map_or(0, |b| b.crossings);
    let pinched = before.map_or(0, |b| b.pinched);
    // Our search and Manifold's imports are independent: run them side by side.
    let (check, checkers) = rayon::join(
        || match input.filter(|_| crossings_allowed == 0) {
            Some(input) => {
                validate_changed(mesh, &changed_faces(input, mesh), &ValidateOptions::DEFAULT)
            }
            None => validate(mesh, &ValidateOptions::DEFAULT),
        },
        || manifold_checks(mesh),
    );
    let crossings = check.self_intersections.as_ref().map_or(0, |f| f.count);
    let mut errors = check.errors();
    // What a welding reader (`tabby check`, a slicer) would merge into zero-area slivers, beyond
    // the pairs the input had at the same tolerance.
    if let Some(near) = verify::near_vertices(mesh, ValidateOptions::DEFAULT.max_listed)
        && let verify::Failure::NearVertices { pairs, tolerance } = &near
        && pairs.count > input.map_or(0, |i| near_pairs(i, *tolerance).len())
    {
        errors.push(format!("tabby: {near}"));
    }
    if crossings > crossings_allowed {
        errors.push(format!(
            "{crossings} intersecting face pairs, the input had {crossings_allowed}"
        ));
    }
    for c in &checkers {
        // Manifold splits the input's own pinched vertices too: only more is the texture's.
        let own = |f: &&verify::Failure| {
            matches!(f, verify::Failure::SplitVertices { input, manifold }
                if manifold.saturating_sub(*input) <= pinched)
        };
        errors.extend(
            c.failures
                .iter()
                .filter(|f| !own(f))
                .map(|f| format!("{}: {f}", c.name)),
        );
    }
    MeshVerdict {
        errors,
        checkers: std::iter::once(format!(
            "tabby validate (self-intersections of {} of {} faces)",
            check.faces_checked, check.triangles
        ))
        .chain(checkers.iter().map(|c| match c.checker {
            verify::Checker::ManifoldCpp => format!(
                "{} {} (import, orientation, volume, overlapping components)",
                c.name, c.version
            ),
            _ => format!("{} {} (import, orientation, volume)", c.name, c.version),
        }))
        .collect(),
        triangles: mesh.triangles.len(),
        volume: check.volume,
        crossings,
        components: check.component_count,
    }
}

/// Manifold's verdicts on the whole mesh, without its self-intersection test: crossings are
/// judged by our search, which knows the ones the input already had, so that a model's own
/// intersections are not blamed on the texture.
fn manifold_checks(mesh: &Mesh) -> Vec<verify::CheckerReport> {
    let rust = || verify::manifold_rust::check_with(mesh, SelfIntersections::Skip);
    #[cfg(feature = "manifold-cpp")]
    {
        let (rust, cpp) = rayon::join(rust, || verify::manifold_cpp::check(mesh));
        vec![rust, cpp]
    }
    #[cfg(not(feature = "manifold-cpp"))]
    vec![rust()]
}

/// Verifies every textured object, its base and its texture part one by one, and records the
/// verdict in it.
///
/// # Errors
/// [`PipelineError::Verification`] for the first object that fails.
fn verify_objects(
    objects: &mut [ObjectJob],
    warnings: &mut Vec<String>,
) -> Result<(), PipelineError> {
    for object in objects {
        let (Some(mesh), Some(before)) = (&object.mesh, object.before) else {
            continue;
        };
        let label = &object.target.label;
        let base = verify_mesh(mesh, Some(&before), Some(&object.target.mesh));
        let texture = object
            .texture_part
            .as_ref()
            .map(|m| verify_mesh(m, None, None));
        let mut errors = base.errors.clone();
        if let Some(t) = &texture {
            for e in &mut errors {
                *e = format!("base part: {e}");
            }
            errors.extend(t.errors.iter().map(|e| format!("texture part: {e}")));
        }
        if !errors.is_empty() {
            return Err(PipelineError::Verification {
                object: label.clone(),
                errors,
            });
        }
        if before.crossings > 0 {
            warnings.push(format!(
                "object {label}: the input already had {} intersecting face pairs",
                before.crossings
            ));
        }
        if before.pinched > 0 {
            warnings.push(format!(
                "object {label}: the input already had {} vertices where separate fans of \
                 faces meet (pinched), which slicers may read as separate shells",
                before.pinched
            ));
        }
        let both = std::iter::once(&base).chain(&texture);
        object.verification = Some(Verification {
            object: label.clone(),
            checkers: base.checkers.clone(),
            ok: true,
            triangles: both.clone().map(|v| v.triangles).sum(),
            triangles_before: object.target.mesh.triangles.len(),
            triangles_per_unit: None,
            volume_before: before.volume,
            volume_after: both.clone().map(|v| v.volume).sum(),
            self_intersections_before: before.crossings,
            self_intersections_after: both.clone().map(|v| v.crossings).sum(),
            errors,
            layout: None,
            parts: match &texture {
                Some(t) => vec![
                    parts::part_report("base", &base),
                    parts::part_report("texture", t),
                ],
                None => Vec::new(),
            },
        });
    }
    Ok(())
}

/// Each verified object's verdict for the report, with where its parts went and its triangles
/// per unit made (the units of `reports` on it that were not dropped).
fn verdicts(
    objects: Vec<ObjectJob>,
    reports: &[TextureReport],
    texture_extruder: Option<std::num::NonZeroU32>,
) -> Vec<Verification> {
    let mut verification = Vec::new();
    for object in objects {
        let Some(mut v) = object.verification else {
            continue;
        };
        if let Some(placement) = &object.placement {
            parts::place(
                &mut v,
                placement,
                &parts::part_names(&object.target),
                texture_extruder,
            );
        }
        let units: usize = reports
            .iter()
            .filter(|r| r.object == v.object)
            .map(|r| r.units.len().saturating_sub(r.dropped.len()))
            .sum();
        if units > 0 {
            v.triangles_per_unit =
                Some(v.triangles.saturating_sub(v.triangles_before) as f64 / units as f64);
        }
        verification.push(v);
    }
    verification
}

/// Runs the whole job on the model at `model_path` with the hints at `hints_path`.
///
/// # Errors
/// See [`PipelineError`].
pub fn run(
    model_path: &Path,
    hints_path: &Path,
    options: &RunOptions,
) -> Result<Outcome, PipelineError> {
    let mut timings = Timings::default();
    let started = Instant::now();
    (options.progress)("reading the hints and the model");
    let mut loaded = load_all(model_path, hints_path, options)?;
    timings.load = started.elapsed().as_secs_f64();
    let mut warnings = Vec::new();
    let reports = each_texture(
        &mut loaded,
        hints_path,
        options,
        &mut timings,
        &mut warnings,
        &mut |mesh, job, timings, warnings| apply_texture(mesh, job, options, timings, warnings),
    )?;
    let Loaded {
        hints_file,
        source,
        mut objects,
        unit,
        ..
    } = loaded;

    (options.progress)("verifying the result");
    let t = Instant::now();
    verify_objects(&mut objects, &mut warnings)?;
    timings.verify = t.elapsed().as_secs_f64();

    (options.progress)("writing the 3MF");
    let t = Instant::now();
    // The writer adds `tabby:version` itself.
    let metadata = vec![("hints_sha256".to_owned(), hints_file.hash.clone())];
    let model = encode(
        source,
        &mut objects,
        unit,
        metadata,
        options.texture_extruder,
    )?;
    let verification = verdicts(objects, &reports, options.texture_extruder);
    timings.write = t.elapsed().as_secs_f64();
    let bytes = model.len();
    Ok(Outcome {
        model,
        report: Report {
            tool: Tool::THIS,
            model: model_path.display().to_string(),
            hints: HintsSource {
                path: hints_path.display().to_string(),
                sha256: hints_file.hash,
            },
            bytes,
            textures: reports,
            verification,
            warnings,
            timings,
        },
    })
}
