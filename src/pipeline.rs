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
//! # Errors
//!
//! [`PipelineError`]: each variant says what was wrong and where (the hints file's line,
//! column and JSON pointer where the problem is in the hints), and which exit class it is
//! ([`PipelineError::class`]).

pub mod measure;
pub mod place;
pub mod report;
pub mod surface;

use crate::hints::{self, Hints, HintsError, Kind, Location, ObjectRef, Pattern, Profile, Region};
use crate::io::threemf::{self, Package, ThreeMfError, WriteOptions};
use crate::io::{self, Format, Model, Object, ReadError, Unit};
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::Bvh;
use crate::mesh::validate::{ValidateOptions, validate};
use crate::mesh::weld::{WeldOptions, weld};
use crate::param::{self, ChartError, ChartOptions};
use crate::region::{self, RegionError};
use crate::shape::{self, ShapeError};
use crate::texture::{self, ExtrudeError, ExtrudeOptions, ImprintError, ImprintOptions, UvRegion};
use place::Placement;
use report::{HintsSource, PatternSummary, Report, TextureReport, Timings, Tool, Verification};
use std::path::{Path, PathBuf};
use std::time::Instant;
use surface::ChartIndex;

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
    /// The tolerance to which curved unit outlines are flattened, in millimetres.
    /// Default: 0.01.
    pub flatten_tolerance_mm: f64,
}

impl RunOptions<'_> {
    /// The defaults, as documented on each field.
    pub const DEFAULT: RunOptions<'static> = RunOptions {
        progress: &|_| {},
        max_offset_units: 3.0,
        flatten_tolerance_mm: 0.01,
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

/// Which kind of failure, for the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorClass {
    /// The result failed verification.
    Failed,
    /// The model or the hints are wrong.
    BadInput,
    /// The environment: a file that cannot be read for lack of permission, say.
    Environment,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The model cannot be read.
    #[error(transparent)]
    Model(#[from] ReadError),
    /// The hints cannot be read or are invalid.
    #[error(transparent)]
    Hints(#[from] HintsError),
    /// The hints name an object the model does not have, or none when it has several.
    #[error("{at}: {message}")]
    Object {
        /// The texture's `object` (or the texture, when it names none).
        at: Location,
        /// What is wrong, with the objects there are.
        message: String,
    },
    /// An object to texture is not a closed, oriented solid.
    #[error("{}: object {object} is not a closed solid, so it cannot be textured: {reason}", path.display())]
    NotSolid {
        /// The model file.
        path: PathBuf,
        /// The object.
        object: String,
        /// What the validator found.
        reason: String,
    },
    /// A demonstrated point (or a region centre) is too far from the surface, or off the
    /// region.
    #[error("{at}: {message}")]
    Point {
        /// The point in the hints.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// The region cannot be selected.
    #[error("{at}: {source}")]
    Region {
        /// The texture's `region`.
        at: Location,
        /// Why.
        source: RegionError,
    },
    /// The region cannot be flattened.
    #[error("{at}: the region cannot be charted: {source}")]
    Chart {
        /// The texture's `region`.
        at: Location,
        /// Why.
        source: ChartError,
    },
    /// The unit's shape cannot be made.
    #[error("{at}: {source}")]
    Shape {
        /// The texture's `element.shape`.
        at: Location,
        /// Why.
        source: ShapeError,
    },
    /// What the hints ask for is not supported.
    #[error("{at}: {message}")]
    Unsupported {
        /// The option.
        at: Location,
        /// What is not supported.
        message: String,
    },
    /// The imprint failed.
    #[error("texture {texture}: the imprint failed: {source}")]
    Imprint {
        /// The texture's index.
        texture: usize,
        /// Why.
        source: ImprintError,
    },
    /// The extrusion failed.
    #[error("texture {texture}: {source}")]
    Extrude {
        /// The texture's index.
        texture: usize,
        /// Why.
        source: ExtrudeError,
    },
    /// The result is not a clean solid; nothing was written.
    #[error("object {object}: the textured mesh failed verification: {}", errors.join("; "))]
    Verification {
        /// The object.
        object: String,
        /// What is wrong.
        errors: Vec<String>,
    },
    /// The output cannot be encoded.
    #[error("cannot write the 3MF: {0}")]
    Encode(ThreeMfError),
}

impl PipelineError {
    /// The exit class of the error.
    pub fn class(&self) -> ErrorClass {
        match self {
            PipelineError::Model(ReadError::Io { source, .. })
            | PipelineError::Hints(HintsError::Io { source, .. })
                if source.kind() != std::io::ErrorKind::NotFound =>
            {
                ErrorClass::Environment
            }
            PipelineError::Imprint { .. }
            | PipelineError::Extrude { .. }
            | PipelineError::Verification { .. }
            | PipelineError::Encode(_) => ErrorClass::Failed,
            _ => ErrorClass::BadInput,
        }
    }

    /// A short machine-readable name of the variant.
    pub fn kind(&self) -> &'static str {
        match self {
            PipelineError::Model(_) => "model",
            PipelineError::Hints(_) => "hints",
            PipelineError::Object { .. } => "object",
            PipelineError::NotSolid { .. } => "not_solid",
            PipelineError::Point { .. } => "point",
            PipelineError::Region { .. } => "region",
            PipelineError::Chart { .. } => "chart",
            PipelineError::Shape { .. } => "shape",
            PipelineError::Unsupported { .. } => "unsupported",
            PipelineError::Imprint { .. } => "imprint",
            PipelineError::Extrude { .. } => "extrude",
            PipelineError::Verification { .. } => "verification",
            PipelineError::Encode(_) => "encode",
        }
    }

    /// Where in the hints file the problem is, when it is there.
    pub fn location(&self) -> Option<&Location> {
        match self {
            PipelineError::Hints(e) => e.location(),
            PipelineError::Object { at, .. }
            | PipelineError::Point { at, .. }
            | PipelineError::Region { at, .. }
            | PipelineError::Chart { at, .. }
            | PipelineError::Shape { at, .. }
            | PipelineError::Unsupported { at, .. } => Some(at),
            _ => None,
        }
    }

    /// What the user can do about it, when there is something to say.
    pub fn hint(&self) -> Option<&'static str> {
        match self {
            PipelineError::NotSolid { .. } => Some(
                "repair the model in its CAD program or a mesh repair tool; `tabby check` lists the problems",
            ),
            PipelineError::Point { .. } => {
                Some("put demonstrated points on (or just above) the surface to texture")
            }
            PipelineError::Chart { .. } => Some(
                "choose a smaller region, e.g. {\"within\": {\"center\": [...], \"radius\": r}}",
            ),
            PipelineError::Verification { .. } => {
                Some("try a smaller depth, or units further apart or further from sharp edges")
            }
            _ => None,
        }
    }
}

/// One object of the model, as the hints can name it.
struct Target {
    /// Its name, or `#id`, or `#index`.
    label: String,
    name: Option<String>,
    id: Option<u32>,
    mesh: Mesh,
}

/// The model as read.
enum Source {
    ThreeMf(Box<Package>),
    Plain(Model),
}

/// Everything needed to report an error at a hints pointer.
struct HintsText<'a> {
    text: &'a str,
    path: &'a Path,
}

impl HintsText<'_> {
    fn at(&self, pointer: String) -> Location {
        hints::locate(self.text, self.path, &pointer)
    }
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
    let text = std::fs::read_to_string(hints_path).map_err(|source| HintsError::Io {
        path: hints_path.to_owned(),
        source,
    })?;
    let hints_file = hints::parse(&text, hints_path)?;
    let located = HintsText {
        text: &text,
        path: hints_path,
    };
    let format = Format::from_path(model_path).ok_or_else(|| ReadError::UnknownFormat {
        path: model_path.to_owned(),
    })?;
    let (source, targets, unit) = load(model_path, format, &hints_file)?;
    let hints = hints_file.in_unit(unit);
    let tolerance = options.flatten_tolerance_mm / unit.in_mm();

    // Which object each texture goes on.
    let mut assignment = Vec::with_capacity(hints.textures.len());
    for (i, t) in hints.textures.iter().enumerate() {
        assignment.push(pick_object(&targets, t.object.as_ref(), &located, i)?);
    }
    let mut current: Vec<Option<Mesh>> = vec![None; targets.len()];
    let mut before: Vec<Option<(f64, usize)>> = vec![None; targets.len()];
    for &k in &assignment {
        if current[k].is_some() {
            continue;
        }
        let welded = weld(&targets[k].mesh, &WeldOptions::DEFAULT).mesh;
        let check = validate(&welded, &ValidateOptions::DEFAULT);
        if !check.is_printable() {
            return Err(PipelineError::NotSolid {
                path: model_path.to_owned(),
                object: targets[k].label.clone(),
                reason: check.errors().join("; "),
            });
        }
        let crossings = check.self_intersections.as_ref().map_or(0, |f| f.count);
        before[k] = Some((check.volume, crossings));
        current[k] = Some(welded);
    }
    timings.load = started.elapsed().as_secs_f64();

    let mut reports = Vec::new();
    let mut warnings = Vec::new();
    let mut textured_before = vec![false; targets.len()];
    for (i, texture) in hints.textures.iter().enumerate() {
        let k = assignment[i];
        let mesh = current[k].take().expect("every assigned object was loaded");
        if textured_before[k] && matches!(texture.region, Region::Faces(_)) {
            return Err(PipelineError::Unsupported {
                at: located.at(format!("/textures/{i}/region")),
                message: "a `faces` region is only valid for the first texture on an object".into(),
            });
        }
        let file_faces = targets[k].mesh.triangles.len();
        let (mesh, report) = apply_texture(
            mesh,
            &TextureJob {
                index: i,
                texture,
                label: &targets[k].label,
                base_dir: hints_path.parent().unwrap_or(Path::new(".")),
                tolerance,
                per_mm: 1.0 / unit.in_mm(),
                file_faces,
                original: &targets[k].mesh,
                located: &located,
            },
            options,
            &mut timings,
            &mut warnings,
        )?;
        textured_before[k] = true;
        current[k] = Some(mesh);
        reports.push(report);
    }

    (options.progress)("verifying the result");
    let t = Instant::now();
    let mut verification = Vec::new();
    for (k, mesh) in current.iter().enumerate() {
        let (Some(mesh), Some((volume_before, crossings_before))) = (mesh, before[k]) else {
            continue;
        };
        let check = validate(mesh, &ValidateOptions::DEFAULT);
        let crossings = check.self_intersections.as_ref().map_or(0, |f| f.count);
        let mut errors = check.errors();
        if crossings > crossings_before {
            errors.push(format!(
                "{crossings} intersecting face pairs, the input had {crossings_before}"
            ));
        }
        if !errors.is_empty() {
            return Err(PipelineError::Verification {
                object: targets[k].label.clone(),
                errors,
            });
        }
        if crossings_before > 0 {
            warnings.push(format!(
                "object {}: the input already had {crossings_before} intersecting face pairs",
                targets[k].label
            ));
        }
        verification.push(Verification {
            object: targets[k].label.clone(),
            checker: "tabby validate",
            ok: true,
            triangles: mesh.triangles.len(),
            volume_before,
            volume_after: check.volume,
            self_intersections_before: crossings_before,
            self_intersections_after: crossings,
            errors,
        });
    }
    timings.verify = t.elapsed().as_secs_f64();

    (options.progress)("writing the 3MF");
    let t = Instant::now();
    // The writer adds `tabby:version` itself.
    let metadata = vec![("hints_sha256".to_owned(), hints_file.hash.clone())];
    let model = encode(source, &targets, current, unit, metadata)?;
    timings.write = t.elapsed().as_secs_f64();
    Ok(Outcome {
        model,
        report: Report {
            tool: Tool::THIS,
            model: model_path.display().to_string(),
            hints: HintsSource {
                path: hints_path.display().to_string(),
                sha256: hints_file.hash,
            },
            textures: reports,
            verification,
            warnings,
            timings,
        },
    })
}

/// Reads the model: its objects (each in its own frame) and its unit.
fn load(
    path: &Path,
    format: Format,
    hints: &Hints,
) -> Result<(Source, Vec<Target>, Unit), PipelineError> {
    if format == Format::ThreeMf {
        let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
            path: path.to_owned(),
            source,
        })?;
        let package = threemf::read(&bytes).map_err(|source| ReadError::ThreeMf {
            path: path.to_owned(),
            source,
        })?;
        let unit = hints.model_unit(format, package.unit())?;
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
                mesh,
            });
        }
        Ok((Source::ThreeMf(Box::new(package)), targets, unit))
    } else {
        let model = io::read_path(path)?;
        let unit = hints.model_unit(format, model.unit)?;
        let targets = model
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| Target {
                label: o.name.clone().unwrap_or_else(|| format!("#{}", i + 1)),
                name: o.name.clone(),
                id: None,
                mesh: o.mesh.clone(),
            })
            .collect();
        Ok((Source::Plain(model), targets, unit))
    }
}

/// The object a texture names (or the only one).
fn pick_object(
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
                at: located.at(format!("/textures/{texture}")),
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
        at: located.at(format!("/textures/{texture}/object")),
        message: format!("the model has no such object; it has {}", list()),
    })
}

/// One texture's inputs.
struct TextureJob<'a> {
    index: usize,
    texture: &'a hints::Texture,
    label: &'a str,
    base_dir: &'a Path,
    tolerance: f64,
    /// Model units per millimetre.
    per_mm: f64,
    /// The object's triangle count in the file, for `faces` regions.
    file_faces: usize,
    /// The object as the file stores it, for mapping `faces` through the weld.
    original: &'a Mesh,
    located: &'a HintsText<'a>,
}

/// Applies one texture to `mesh`, returning the new mesh and the texture's report.
fn apply_texture(
    mesh: Mesh,
    job: &TextureJob,
    options: &RunOptions,
    timings: &mut Timings,
    warnings: &mut Vec<String>,
) -> Result<(Mesh, TextureReport), PipelineError> {
    let i = job.index;
    let texture = job.texture;
    let at = |p: &str| job.located.at(format!("/textures/{i}{p}"));
    let element = &texture.element;
    if texture.space == hints::Space::Build {
        return Err(PipelineError::Unsupported {
            at: at("/space"),
            message: "\"space\": \"build\" is not supported yet; give points in the object's frame"
                .into(),
        });
    }
    let pattern = match texture.pattern {
        Pattern::Single | Pattern::Auto if texture.stroke.is_none() => Pattern::Single,
        other => {
            return Err(PipelineError::Unsupported {
                at: at("/pattern"),
                message: format!(
                    "pattern {other:?} is not supported yet; use \"single\" and list every unit"
                ),
            });
        }
    };
    let shape = shape::polygons(&element.shape, job.base_dir, job.tolerance).map_err(|source| {
        PipelineError::Shape {
            at: at("/element/shape"),
            source,
        }
    })?;
    let (lo, hi) = shape::bounds(&shape).unwrap_or_default();
    let unit_size = (hi - lo).max_element();

    // Project the demonstration.
    let t = Instant::now();
    (options.progress)("selecting the region");
    let bvh = Bvh::new(&mesh);
    let adjacency = Adjacency::new(&mesh);
    let mut points = Vec::with_capacity(texture.demonstration.len());
    for (k, d) in texture.demonstration.iter().enumerate() {
        let scale = d.scale.max(1.0);
        let Some(p) = surface::project(&bvh, &mesh, d.at) else {
            unreachable!("a validated solid has faces")
        };
        if p.distance > options.max_offset_units * unit_size * scale {
            return Err(PipelineError::Point {
                at: at(&format!("/demonstration/{k}/at")),
                message: format!(
                    "demonstrated unit {} is {:.3} from the surface, more than {} unit sizes ({:.3}); the nearest surface point is [{:.3}, {:.3}, {:.3}]",
                    k + 1,
                    p.distance,
                    options.max_offset_units,
                    options.max_offset_units * unit_size * scale,
                    p.point.x,
                    p.point.y,
                    p.point.z
                ),
            });
        }
        points.push(p);
    }
    let seed = points[0].face;
    let (faces, method) = match &texture.region {
        Region::All => (region::all(&mesh), "all".to_owned()),
        Region::Faces(list) => {
            let welded = weld(job.original, &WeldOptions::DEFAULT);
            let faces =
                region::faces(list, &welded.face_origin, job.file_faces).map_err(|source| {
                    PipelineError::Region {
                        at: at("/region"),
                        source,
                    }
                })?;
            (faces, "faces".to_owned())
        }
        Region::Within { center, radius } => {
            let Some(c) = surface::project(&bvh, &mesh, *center) else {
                unreachable!("a validated solid has faces")
            };
            if c.distance > *radius + options.max_offset_units * unit_size {
                return Err(PipelineError::Point {
                    at: at("/region/within/center"),
                    message: format!(
                        "the region's centre is {:.3} from the surface, farther than its radius",
                        c.distance
                    ),
                });
            }
            let faces = region::within(&mesh, &adjacency, c.face, c.point, *radius);
            (
                region::fill_pinches(&mesh, &adjacency, &faces),
                "within".to_owned(),
            )
        }
        Region::Smooth { max_angle } => (
            region::smooth(&mesh, &adjacency, seed, *max_angle),
            "smooth".to_owned(),
        ),
        Region::Auto { .. } => (
            region::smooth(&mesh, &adjacency, seed, 30.0),
            "smooth (auto: dihedral angle under 30°)".to_owned(),
        ),
    };
    let region_report = region::report(&mesh, &adjacency, &faces, method);
    timings.region += t.elapsed().as_secs_f64();

    (options.progress)(&format!("charting the region ({} faces)", faces.len()));
    let t = Instant::now();
    let chart = param::chart(&mesh, &faces, &ChartOptions::DEFAULT).map_err(|source| {
        PipelineError::Chart {
            at: at("/region"),
            source,
        }
    })?;
    timings.chart += t.elapsed().as_secs_f64();
    let index = ChartIndex::new(&chart, mesh.triangles.len());
    let mut uv = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let Some(entry) = index.entry(p.face) else {
            return Err(PipelineError::Point {
                at: at(&format!("/demonstration/{k}/at")),
                message: format!(
                    "demonstrated unit {} lies on face {}, outside the region",
                    k + 1,
                    p.face
                ),
            });
        };
        uv.push((entry, surface::uv_of(&chart, entry, p)));
    }

    let axis = if uv.len() >= 2 && (uv[1].1 - uv[0].1).length() > 0.0 {
        (uv[1].1 - uv[0].1).normalize()
    } else {
        surface::default_axis(&mesh, &chart, uv[0].0)
    };
    let base_angle = axis.y.atan2(axis.x).to_degrees();
    debug_assert_eq!(pattern, Pattern::Single);
    let placements: Vec<Placement> = texture
        .demonstration
        .iter()
        .zip(&uv)
        .map(|(d, (_, c))| Placement {
            center: *c,
            angle: base_angle + element.rotation + d.rotation,
            scale: d.scale,
        })
        .collect();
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
    let placed = place::placed(&placements, &shape, &chart);

    (options.progress)(&format!("imprinting {} units", placements.len()));
    let t = Instant::now();
    let region_uv = UvRegion {
        faces: &chart.faces,
        corner_uv: &chart.corner_uv,
    };
    let depth = match element.kind {
        Kind::Bump => element.depth,
        Kind::Emboss => -element.depth,
        Kind::Hole => {
            return Err(PipelineError::Unsupported {
                at: at("/element/kind"),
                message: "\"hole\" is not supported yet".into(),
            });
        }
    };
    if element.profile != Profile::Flat {
        return Err(PipelineError::Unsupported {
            at: at("/element/profile"),
            message: "only the \"flat\" profile is supported yet".into(),
        });
    }
    let imprinted = texture::imprint(&mesh, &region_uv, &placed, &ImprintOptions::DEFAULT)
        .map_err(|source| PipelineError::Imprint { texture: i, source })?;
    let footprints = measure::footprints(&imprinted);
    let out = texture::extrude(&imprinted, &ExtrudeOptions { depth })
        .map_err(|source| PipelineError::Extrude { texture: i, source })?;
    timings.texture += t.elapsed().as_secs_f64();

    let report = TextureReport {
        index: i,
        object: job.label.to_owned(),
        kind: kind_name(element.kind),
        profile: profile_name(element.profile),
        depth: element.depth,
        pattern: PatternSummary {
            kind: "single",
            units: placements.len(),
            dropped: 0,
        },
        region: region_report,
        chart: chart.report,
        demonstration_offsets: points.iter().map(|p| p.distance).collect(),
        footprints,
    };
    Ok((out, report))
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Bump => "bump",
        Kind::Emboss => "emboss",
        Kind::Hole => "hole",
    }
}

fn profile_name(p: Profile) -> &'static str {
    match p {
        Profile::Flat => "flat",
        Profile::Dome => "dome",
        Profile::Cone => "cone",
        Profile::Chamfer => "chamfer",
    }
}

/// The output 3MF: the package written back with textured meshes, or a new package.
fn encode(
    source: Source,
    targets: &[Target],
    textured: Vec<Option<Mesh>>,
    unit: Unit,
    metadata: Vec<(String, String)>,
) -> Result<Vec<u8>, PipelineError> {
    match source {
        Source::ThreeMf(mut package) => {
            for (t, mesh) in targets.iter().zip(&textured) {
                if let (Some(mesh), Some(id)) = (mesh, t.id) {
                    package
                        .replace_mesh(id, mesh)
                        .map_err(PipelineError::Encode)?;
                }
            }
            package.write().map_err(PipelineError::Encode)
        }
        Source::Plain(model) => {
            let objects = model
                .objects
                .into_iter()
                .zip(textured)
                .map(|(o, mesh)| Object {
                    mesh: mesh.unwrap_or_else(|| weld(&o.mesh, &WeldOptions::DEFAULT).mesh),
                    ..o
                })
                .collect();
            let out = Model {
                unit,
                objects,
                warnings: Vec::new(),
            };
            threemf::write_model(
                &out,
                &WriteOptions {
                    metadata,
                    ..WriteOptions::DEFAULT
                },
            )
            .map_err(PipelineError::Encode)
        }
    }
}
