//! Stage 3 of [`super::plan_texture`]: the region's faces by the hints' method
//! ([`crate::region`]), with its report.

use super::{Projected, Unit};
use crate::hints::{self, Region, TexturePointer};
use crate::mesh::weld::{WeldOptions, weld};
use crate::mesh::{Mesh, Vec3};
use crate::pipeline::session::{FoundRegion, RegionCache};
use crate::pipeline::stage::TextureJob;
use crate::pipeline::surface;
use crate::pipeline::{PipelineError, RunOptions};
use crate::region::{self, RegionReport};
use crate::vocab::{RegionMethod, Vocabulary};

/// Stage 3: the region.
pub struct Selected {
    /// The demonstration on the surface.
    pub projected: Projected,
    /// The region's faces.
    pub faces: Vec<u32>,
    /// How it was found.
    pub report: RegionReport,
}

/// Selects the region by the hints' method, or takes it from `regions` when the inputs its
/// method reads ([`region_key`]) are those of a region kept there.
///
/// # Errors
/// [`PipelineError::Region`] for a region that cannot be found, [`PipelineError::Point`] for
/// a `within` centre too far from the surface.
pub fn select(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    projected: Projected,
    regions: Option<&mut RegionCache>,
) -> Result<Selected, PipelineError> {
    let region = &job.texture.region;
    let find = || {
        let (faces, method, auto_report) =
            region_faces(mesh, job, options, unit, &projected, region)?;
        let mut report = region::report(mesh, &projected.adjacency, &faces, method);
        report.auto = auto_report;
        Ok::<_, PipelineError>(FoundRegion { faces, report })
    };
    let found = match regions {
        Some(cache) => cache.get_or_select(region_key(job, options, unit, &projected), find)?,
        None => find()?,
    };
    Ok(Selected {
        projected,
        faces: found.faces,
        report: found.report,
    })
}

/// Everything the texture's region method reads, bit for bit: the hints' region value, and
/// per method the demonstrated faces and points, the unit's size and frame it uses. Two
/// selections with equal keys on the same mesh find the same region.
pub fn region_key(
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    projected: &Projected,
) -> Vec<u64> {
    let region = &job.texture.region;
    let mut key: Vec<u64> = format!("{region:?}").bytes().map(u64::from).collect();
    key.push(u64::MAX);
    let points = &projected.points;
    let frame = || {
        let m = unit.to_object.to_cols_array();
        let sizes = [
            unit.lo.x,
            unit.lo.y,
            unit.hi.x,
            unit.hi.y,
            options.max_offset_units,
        ];
        m.into_iter()
            .chain(sizes)
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    let mut method = region;
    loop {
        match method {
            Region::All | Region::Faces(_) => break,
            Region::Smooth { .. } => {
                key.push(u64::from(points[0].face));
                break;
            }
            Region::Within { .. } => {
                key.extend(frame());
                break;
            }
            Region::Paint(paint) => {
                key.extend(frame());
                key.push(u64::from(points[0].face));
                match &paint.base {
                    Some(base) => method = base,
                    None => break,
                }
            }
            Region::Auto { .. } => {
                key.extend(frame());
                for (p, d) in points.iter().zip(&job.texture.demonstration) {
                    key.push(u64::from(p.face));
                    key.extend(p.point.to_array().map(f64::to_bits));
                    key.push(d.scale.to_bits());
                }
                break;
            }
        }
    }
    key
}

/// A region's faces, how they were found, and what `auto` found.
type Found = (Vec<u32>, String, Option<region::auto::AutoReport>);

/// The faces of `region` (the texture's, or a painted region's base).
fn region_faces(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    projected: &Projected,
    region: &Region,
) -> Result<Found, PipelineError> {
    let (adjacency, points) = (&projected.adjacency, &projected.points);
    let seed = points[0].face;
    let region_error = |source| PipelineError::Region {
        at: job.at(TexturePointer::Region),
        source,
    };
    let mut auto_report = None;
    let (faces, method) = match region {
        Region::All => (region::all(mesh), RegionMethod::All.name().to_owned()),
        Region::Faces(list) => {
            let welded = weld(job.original, &WeldOptions::DEFAULT);
            let faces =
                region::faces(list, &welded.face_origin, job.file_faces).map_err(region_error)?;
            (faces, RegionMethod::Faces.name().to_owned())
        }
        Region::Within { center, radius } => {
            let faces = within(mesh, job, options, unit, projected, *center, *radius)?;
            (faces, RegionMethod::Within.name().to_owned())
        }
        Region::Paint(paint) => {
            let base = match &paint.base {
                Some(base) => Some(region_faces(mesh, job, options, unit, projected, base)?),
                None => None,
            };
            let faces = painted(job, options, unit, projected, paint, base.as_ref(), mesh)?;
            let paint_name = RegionMethod::Paint.name();
            let method = match base {
                Some((_, base, found)) => {
                    auto_report = found;
                    format!("{paint_name} on {base}")
                }
                None => paint_name.to_owned(),
            };
            (faces, method)
        }
        Region::Smooth { max_angle } => (
            region::smooth(mesh, adjacency, seed, *max_angle),
            RegionMethod::Smooth.name().to_owned(),
        ),
        Region::Auto { radius } => {
            let radius = radius.unwrap_or_else(|| {
                region::auto::default_radius(
                    &points.iter().map(|p| p.point).collect::<Vec<_>>(),
                    unit.size(),
                )
            });
            let reach = 0.5 * (unit.hi - unit.lo).length();
            let units: Vec<_> = (points.iter().zip(&job.texture.demonstration))
                .map(|(p, d)| region::auto::DemonstratedUnit {
                    face: p.face,
                    point: p.point,
                    reach: reach * d.scale,
                })
                .collect();
            let found =
                region::auto::auto_for(mesh, adjacency, &units, radius).map_err(region_error)?;
            let method = found.report.describe();
            auto_report = Some(found.report);
            (found.faces, method)
        }
    };
    Ok((faces, method, auto_report))
}

/// A `paint` region: its strokes in the object's frame, on top of the base region's faces.
fn painted(
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    projected: &Projected,
    paint: &hints::PaintRegion,
    base: Option<&Found>,
    mesh: &Mesh,
) -> Result<Vec<u32>, PipelineError> {
    use region::paint::{self, Brush, PaintError};
    let brushes = |strokes: &[hints::PaintStroke]| -> Vec<Brush> {
        (strokes.iter())
            .map(|s| Brush {
                points: s.points.iter().map(|&p| unit.object_point(p)).collect(),
                radius: s.radius,
            })
            .collect()
    };
    let (include, exclude) = (brushes(&paint.include), brushes(&paint.exclude));
    let input = paint::Paint {
        base: base.map(|b| b.0.as_slice()),
        include: &include,
        exclude: &exclude,
        reach: options.max_offset_units * unit.size(),
    };
    let (adjacency, bvh) = (&projected.adjacency, &projected.bvh);
    paint::paint(mesh, adjacency, bvh, input, projected.points[0].face)
        .map(|p| p.faces)
        .map_err(|e| {
            let at = match &e {
                PaintError::OffSurface {
                    side,
                    stroke,
                    point,
                    ..
                } => TexturePointer::PaintPoint {
                    side: *side,
                    stroke: *stroke,
                    point: *point,
                },
                PaintError::FirstUnitOutside { .. } => TexturePointer::Region,
            };
            PipelineError::Region {
                at: job.at(at),
                source: e.into(),
            }
        })
}

/// A `within` region: the faces within `radius` of `center` on the surface, pinches filled.
fn within(
    mesh: &Mesh,
    job: &TextureJob,
    options: &RunOptions,
    unit: &Unit,
    projected: &Projected,
    center: Vec3,
    radius: f64,
) -> Result<Vec<u32>, PipelineError> {
    let Some(c) = surface::project(&projected.bvh, mesh, unit.object_point(center)) else {
        unreachable!("a validated solid has faces")
    };
    if c.distance > radius + options.max_offset_units * unit.size() {
        return Err(PipelineError::Point {
            at: job.at(TexturePointer::WithinCenter),
            message: format!(
                "the region's centre is {:.3} from the surface, farther than its radius",
                c.distance
            ),
        });
    }
    let adjacency = &projected.adjacency;
    let faces = region::within(mesh, adjacency, c.face, c.point, radius);
    Ok(region::fill_pinches(mesh, adjacency, &faces))
}
