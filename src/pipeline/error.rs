//! Why a run fails, which exit code each failure gets, and its [`ErrorRecord`].

use crate::failure::{ErrorKind, ErrorRecord, Exit};
use crate::hints::{HintsError, Location};
use crate::io::ReadError;
use crate::io::threemf::ThreeMfError;
use crate::mesh::bvh::{ClosestPoint, closest_point_on_triangle};
use crate::mesh::{Mesh, Vec3};
use crate::param::ChartError;
use crate::pattern::PatternError;
use crate::region::RegionError;
use crate::shape::ShapeError;
use crate::texture::ImprintError;
use std::path::PathBuf;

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
    /// A demonstrated or stroke point lies on the surface, but outside the texture's region.
    #[error("{at}: {message}")]
    OutsideRegion {
        /// The point in the hints.
        at: Location,
        /// Where it landed, which way that surface faces, and how far from the region.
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
        source: Box<ShapeError>,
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
    /// The pattern cannot be inferred.
    #[error("{at}: {source}")]
    Pattern {
        /// The hints value it is about.
        at: Location,
        /// Why.
        source: PatternError,
    },
    /// A unit would break the solid (too deep for the wall under it, colliding with another
    /// part of the surface, a pocket at the region's border along a sharp edge).
    #[error("{at}: {message}")]
    Unit {
        /// The option to change (the depth, or the kind).
        at: Location,
        /// The unit, counted from 0 in the pattern's order (demonstrated units first), as
        /// the message names it.
        unit: usize,
        /// What is wrong, naming the unit.
        message: String,
    },
    /// Making the texture's geometry failed.
    #[error("texture {texture}: {message}")]
    Texture {
        /// The texture's index.
        texture: usize,
        /// Why.
        message: String,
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
    /// Units of a later texture stand on an earlier texture's footprints.
    #[error("{at}: {message}; footprints of different textures must not overlap")]
    Overlap {
        /// The later texture's demonstration.
        at: Location,
        /// Which textures, on which object.
        message: String,
    },
    /// The texture cannot be written as a part of its own (`--separate-volume`): it adds no
    /// material, it overlaps another texture's footprints, or the package cannot hold parts.
    #[error("{}--separate-volume: {message}", at.as_ref().map(|a| format!("{a}: ")).unwrap_or_default())]
    SeparateVolume {
        /// The hints value it is about, when it is in the hints.
        at: Option<Location>,
        /// What is wrong.
        message: String,
    },
}

impl PipelineError {
    /// The exit code the error deserves.
    pub fn exit(&self) -> Exit {
        match self {
            PipelineError::Model(ReadError::Io { source, .. })
            | PipelineError::Hints(HintsError::Io { source, .. })
                if source.kind() != std::io::ErrorKind::NotFound =>
            {
                Exit::Environment
            }
            PipelineError::Imprint { .. }
            | PipelineError::Unit { .. }
            | PipelineError::Texture { .. }
            | PipelineError::Verification { .. }
            | PipelineError::Encode(_) => Exit::Failed,
            _ => Exit::BadInput,
        }
    }

    /// The kind of the error, as `--json` and error files name it.
    pub fn kind(&self) -> ErrorKind {
        match self {
            PipelineError::Model(_) => ErrorKind::Model,
            PipelineError::Hints(_) => ErrorKind::Hints,
            PipelineError::Object { .. } => ErrorKind::Object,
            PipelineError::NotSolid { .. } => ErrorKind::NotSolid,
            PipelineError::Point { .. } | PipelineError::OutsideRegion { .. } => ErrorKind::Point,
            PipelineError::Region { .. } => ErrorKind::Region,
            PipelineError::Chart { .. } => ErrorKind::Chart,
            PipelineError::Shape { .. } => ErrorKind::Shape,
            PipelineError::Unsupported { .. } => ErrorKind::Unsupported,
            PipelineError::Imprint { .. } => ErrorKind::Imprint,
            PipelineError::Pattern { .. } => ErrorKind::Pattern,
            PipelineError::Unit { .. } => ErrorKind::Unit,
            PipelineError::Texture { .. } => ErrorKind::Texture,
            PipelineError::Verification { .. } => ErrorKind::Verification,
            PipelineError::Encode(_) => ErrorKind::Encode,
            PipelineError::SeparateVolume { .. } => ErrorKind::SeparateVolume,
            PipelineError::Overlap { .. } => ErrorKind::Overlap,
        }
    }

    /// The error as `--json` prints it: its kind, message, location and hint.
    pub fn record(&self) -> ErrorRecord {
        let mut record = ErrorRecord::new(self.kind(), self.to_string());
        if let Some(at) = self.location() {
            record.file = Some(at.path.display().to_string());
            record.line = Some(at.line);
            record.column = Some(at.column);
            record.pointer = Some(at.pointer.clone());
        }
        record.hint = self.hint().map(str::to_owned);
        record
    }

    /// Where in the hints file the problem is, when it is there.
    pub fn location(&self) -> Option<&Location> {
        match self {
            PipelineError::Hints(e) => e.location(),
            PipelineError::Object { at, .. }
            | PipelineError::Point { at, .. }
            | PipelineError::OutsideRegion { at, .. }
            | PipelineError::Region { at, .. }
            | PipelineError::Chart { at, .. }
            | PipelineError::Shape { at, .. }
            | PipelineError::Pattern { at, .. }
            | PipelineError::Unit { at, .. }
            | PipelineError::Unsupported { at, .. }
            | PipelineError::Overlap { at, .. } => Some(at),
            PipelineError::SeparateVolume { at, .. } => at.as_ref(),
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
            PipelineError::OutsideRegion { .. } => Some(
                "move the point onto the region (`tabby suggest --png` draws it), or choose a region that holds it",
            ),
            PipelineError::Chart { .. } => Some(
                "choose a smaller region, e.g. {\"within\": {\"center\": [...], \"radius\": r}}",
            ),
            PipelineError::Unit { .. } => {
                Some("make the depth smaller, or move the unit away from the edge or the wall")
            }
            PipelineError::Verification { .. } => {
                Some("try a smaller depth, or units further apart or further from sharp edges")
            }
            PipelineError::SeparateVolume { .. } => Some(
                "--separate-volume writes bumps as a part of their own, on objects that hold their own mesh; without it the texture is part of one solid",
            ),
            _ => None,
        }
    }
}

/// The error for `what` (e.g. "demonstrated unit 1") at `at`, which landed at `hit` on `mesh`
/// outside `region` (its faces): where it landed in millimetres (`per_mm` model units to the
/// millimetre), which way that surface faces, and how far it is from the region's nearest
/// point. A surface facing away from the region's there is the far side of a wall (a point
/// inside a thin wall lands on its nearer side); any other is beside the region.
///
/// Complexity: linear in the region's faces (it runs once, on the way out).
pub fn outside_region(
    at: Location,
    what: &str,
    mesh: &Mesh,
    hit: &ClosestPoint,
    region: &[u32],
    per_mm: f64,
) -> PipelineError {
    let mm = |p: Vec3| {
        let p = p / per_mm;
        format!("[{:.1}, {:.1}, {:.1}] mm", p.x, p.y, p.z)
    };
    let normal = |f: u32| mesh.face_cross(f as usize).normalize_or_zero();
    let nearest = region
        .iter()
        .map(|&f| {
            let [a, b, c] = mesh.corners(f as usize);
            (f, closest_point_on_triangle(hit.point, a, b, c).0)
        })
        .min_by(|x, y| {
            let d = |q: Vec3| q.distance_squared(hit.point);
            d(x.1).total_cmp(&d(y.1))
        });
    let facing = facing(normal(hit.face));
    let message = match nearest {
        None => format!(
            "{what} lands at {} on a surface facing {facing}, and the region is empty",
            mm(hit.point)
        ),
        Some((f, q)) => {
            let gap = q.distance(hit.point) / per_mm;
            if normal(hit.face).dot(normal(f)) < -0.5 {
                format!(
                    "{what} lands at {} on a surface facing {facing}, the other side of the wall \
                     from the region: {gap:.1} mm through it from the region's nearest point {}, \
                     so it is outside the region",
                    mm(hit.point),
                    mm(q)
                )
            } else {
                format!(
                    "{what} lands at {} on a surface facing {facing} beside the region, \
                     {gap:.1} mm from the region's nearest point {}, so it is outside the region",
                    mm(hit.point),
                    mm(q)
                )
            }
        }
    };
    PipelineError::OutsideRegion { at, message }
}

/// The axis direction nearest `n` (`+z`, `-x`, …), or "no direction" for a zero vector.
fn facing(n: Vec3) -> &'static str {
    let axes = [
        (Vec3::X, "+x"),
        (Vec3::NEG_X, "-x"),
        (Vec3::Y, "+y"),
        (Vec3::NEG_Y, "-y"),
        (Vec3::Z, "+z"),
        (Vec3::NEG_Z, "-z"),
    ];
    if n == Vec3::ZERO {
        return "no direction";
    }
    axes.iter()
        .max_by(|a, b| n.dot(a.0).total_cmp(&n.dot(b.0)))
        .map_or("no direction", |a| a.1)
}
