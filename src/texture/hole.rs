//! Holes through a wall: cut every placed unit through to the opposite surface.
//!
//! [`cut_holes`] takes a closed mesh, a charted region of it and units placed in UV, and
//! returns the mesh with a hole through the wall under every connected union of units (a
//! lampshade's perforation, the openings of a phone case's back):
//!
//! 1. The units are imprinted on the region ([`super::imprint()`]); each connected set of
//!    inside faces is one patch, named by the units (`Placed::unit`) whose polygons hold its
//!    faces.
//! 2. Every patch vertex gets a direction `n`: the patch's area-weighted mean normal (a straight
//!    prism, [`HoleDirection::Straight`], the default), or the blended vertex normal of
//!    [`super::extrude()`] (vertex normals over the region's faces, blended along edges and
//!    inside faces; [`HoleDirection::Normals`]).
//! 3. Rays along `−n` from every patch vertex and face centroid, against the original mesh
//!    (the BVH), measure the wall: the first crossing is the wall's inner surface, the next
//!    one a farther surface (the opposite side of a lampshade). The cutter's depth is the
//!    largest wall thickness under the patch plus [`HoleOptions::margin`], one depth for the
//!    whole cutter so that its inner cap is even; every ray must reach no farther surface
//!    before the depth plus [`HoleOptions::clearance`].
//! 4. The cutter (`cutter`): the patch pushed out by the margin, the patch pushed in by the
//!    depth, and walls along `n` between them; it is checked to be a clean solid
//!    (a wall too thick for the surface's curvature would fold it).
//! 5. Manifold's boolean difference (`manifold-rust`) of the *original* mesh minus the union
//!    of the cutters: the imprinted mesh would put edges on the cutter's walls exactly.
//!    Cutters whose boxes are apart are composed without a boolean; only the few groups of
//!    them are unioned (`union_of`). The
//!    result is welded and verified by every checker of [`crate::verify`].
//!
//! # Preconditions
//!
//! The mesh is welded, closed and manifold (a solid), the region's UV chart preserves
//! orientation where units lie, and the units lie where the wall has an inside: a ray along
//! `−n` from every patch point leaves the solid.
//!
//! # Complexity
//!
//! The imprint is linear in the region (see [`super::imprint()`]); each ray visits `O(log F)`
//! nodes of the BVH plus the faces along it; the boolean is Manifold's, about
//! `O((F + C) log (F + C))` for `C` cutter faces.
//!
//! # Errors
//!
//! [`HoleError`]: bad options, an imprint error, and per patch (naming its units) a vanishing
//! normal, a wall with no inside, a cutter that would reach a farther surface or that folds;
//! an input Manifold refuses, and a result that fails verification.
//!
//! # References
//!
//! - T. Möller, B. Trumbore, "Fast, minimum storage ray-triangle intersection", Journal of
//!   Graphics Tools 2(1), 1997.
//! - Manifold's booleans: see [`crate::verify`].

mod cutter;

use super::extrude::region_normals;
use super::imprint::{Imprint, ImprintError, ImprintOptions, UvRegion, VertexOrigin, imprint};
use crate::index::OptIndex;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::Bvh;
use crate::mesh::validate::{ValidateOptions, validate};
use crate::mesh::weld::{WeldOptions, weld};
use crate::mesh::{Aabb, Mesh, Vec3};
use crate::shape::Placed;
use crate::verify::{self, ManifoldReport, VerifyOptions, manifold_rust};
use ::manifold_rust::manifold::Manifold;
use ::manifold_rust::types::{Error as Status, OpType};
use glam::DVec2;
use serde::Serialize;
use thiserror::Error;

/// Which way a cutter runs into the wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HoleDirection {
    /// One direction per cutter, the area-weighted mean normal of its patch: a prism with
    /// straight walls, as drilled. Robust on faceted or pleated surfaces, whose vertex normals
    /// tilt from facet to facet.
    Straight,
    /// Each patch vertex along its own blended normal: the walls follow the surface's normal,
    /// so the hole narrows on the inside of a convex wall.
    Normals,
}

/// How [`cut_holes`] cuts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoleOptions {
    /// Which way the cutters run. Default: [`HoleDirection::Straight`].
    pub direction: HoleDirection,
    /// How far the cutter's outer cap stands off the surface, and how far its inner cap
    /// reaches past the deepest point of the wall's inner surface (model units, millimetres
    /// in a 3MF). Default: 0.2.
    pub margin: f64,
    /// The least distance along the normal between the cutter's inner cap and any farther
    /// surface (model units). Default: 0.2.
    pub clearance: f64,
    /// How the units are imprinted to make the patches. Default: [`ImprintOptions::DEFAULT`].
    pub imprint: ImprintOptions,
    /// How the result is verified. Default: [`VerifyOptions::DEFAULT`].
    pub verify: VerifyOptions,
}

impl HoleOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: HoleOptions = HoleOptions {
        direction: HoleDirection::Straight,
        margin: 0.2,
        clearance: 0.2,
        imprint: ImprintOptions::DEFAULT,
        verify: VerifyOptions::DEFAULT,
    };
}

impl Default for HoleOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One hole: the cutter of one connected union of units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Hole {
    /// The units it cuts (`Placed::unit`), sorted, each once.
    pub units: Vec<u32>,
    /// The largest wall thickness under the units, measured along the normals.
    pub wall_thickness: f64,
    /// The thinnest wall under the units.
    pub min_wall_thickness: f64,
    /// The cutter's depth below the surface: `wall_thickness + margin`.
    pub depth: f64,
    /// The area of the patch on the outer surface.
    pub area: f64,
    /// How many triangles the cutter has.
    pub cutter_triangles: usize,
}

/// The mesh with its holes.
#[derive(Clone, Debug)]
pub struct Holes {
    /// The result, welded.
    pub mesh: Mesh,
    /// One entry per cutter, in order of the patches' first faces.
    pub holes: Vec<Hole>,
    /// Manifold's genus of the input and of the result (each hole through a wall adds one).
    pub genus: [i64; 2],
    /// The verification of `mesh`; it passed.
    pub report: ManifoldReport,
}

/// Why holes could not be cut.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum HoleError {
    /// An option is out of range.
    #[error("hole option {name} is {value}, but must be finite and positive")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The units could not be imprinted.
    #[error(transparent)]
    Imprint(#[from] ImprintError),
    /// The blended normal vanishes at a patch vertex (opposite normals across a knife edge).
    #[error("units {units:?}: no surface normal at imprinted vertex {vertex}")]
    NoNormal {
        /// The units of the patch.
        units: Vec<u32>,
        /// The imprinted vertex.
        vertex: u32,
    },
    /// A ray along −n from the patch never leaves the solid: no wall behind the units.
    #[error(
        "units {units:?}: the surface at {point:?} has no inner wall behind it (is the mesh \
         closed there?)"
    )]
    NoInnerWall {
        /// The units of the patch.
        units: Vec<u32>,
        /// The point whose ray found nothing.
        point: [f64; 3],
    },
    /// The cutter would reach a surface behind the wall.
    #[error(
        "units {units:?}: a hole {depth} deep would come within {clearance} of the surface \
         {distance} behind {point:?}"
    )]
    FarSurface {
        /// The units of the patch.
        units: Vec<u32>,
        /// The cutter's depth.
        depth: f64,
        /// The distance along −n from `point` to the farther surface.
        distance: f64,
        /// The required clearance.
        clearance: f64,
        /// The surface point whose ray met it.
        point: [f64; 3],
    },
    /// The cutter is not a clean solid (the wall is too thick for the surface's curvature
    /// under the units, so the inner cap folds).
    #[error("units {units:?}: the cutter is not a clean solid: {reason}")]
    BadCutter {
        /// The units of the patch.
        units: Vec<u32>,
        /// What is wrong with it.
        reason: String,
    },
    /// Manifold refuses the input mesh.
    #[error("the mesh is not a manifold solid, Manifold says {status}")]
    NotManifold {
        /// Manifold's status.
        status: String,
    },
    /// The result fails verification.
    #[error("the mesh with holes fails verification: {}", .report.errors().join("; "))]
    Verification {
        /// The report.
        report: Box<ManifoldReport>,
    },
}

/// The blended, normalized normal at imprinted vertex `v` (as [`super::extrude()`] computes it).
fn blended(origin: VertexOrigin, normals: &[Vec3]) -> Vec3 {
    let n = |i: u32| normals[i as usize];
    match origin {
        VertexOrigin::Vertex(i) => n(i),
        VertexOrigin::Edge { a, b, t } => n(a) * (1.0 - t) + n(b) * t,
        VertexOrigin::Face {
            corners,
            barycentric: w,
            ..
        } => n(corners[0]) * w.x + n(corners[1]) * w.y + n(corners[2]) * w.z,
    }
    .normalize_or_zero()
}

/// Whether `p` lies inside `unit` (outer ring minus holes), by crossing numbers.
fn unit_holds(unit: &Placed, p: DVec2) -> bool {
    let crosses = |ring: &[DVec2]| {
        let mut inside = false;
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    };
    crosses(&unit.outer) && !unit.holes.iter().any(|h| crosses(h))
}

/// The connected sets of inside faces of an imprint, by lowest face.
fn patches(mesh: &Mesh, inside: &[bool]) -> Vec<Vec<u32>> {
    let adj = Adjacency::new(mesh);
    let nf = mesh.triangles.len();
    let mut labelled = vec![false; nf];
    let mut out: Vec<Vec<u32>> = Vec::new();
    for start in 0..nf as u32 {
        if !inside[start as usize] || labelled[start as usize] {
            continue;
        }
        let mut faces = vec![start];
        labelled[start as usize] = true;
        let mut i = 0;
        while i < faces.len() {
            let f = faces[i];
            i += 1;
            for e in adj.face_edges(f) {
                for s in adj.edge_sides(e) {
                    let g = s.face();
                    if inside[g as usize] && !labelled[g as usize] {
                        labelled[g as usize] = true;
                        faces.push(g);
                    }
                }
            }
        }
        out.push(faces);
    }
    out
}

fn check_option(name: &'static str, value: f64) -> Result<(), HoleError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(HoleError::BadOption { name, value })
    }
}

/// Cuts a hole through the wall under every connected union of `placed` units in `region`.
/// See the [module documentation](self).
pub fn cut_holes(
    mesh: &Mesh,
    region: &UvRegion,
    placed: &[Placed],
    options: &HoleOptions,
) -> Result<Holes, HoleError> {
    check_option("margin", options.margin)?;
    check_option("clearance", options.clearance)?;
    let base = manifold_rust::to_manifold(mesh);
    if base.status() != Status::NoError || base.is_empty() {
        return Err(HoleError::NotManifold {
            status: manifold_rust::status_name(base.status()),
        });
    }
    let im = imprint(mesh, region, placed, &options.imprint)?;
    let vertex_normal = region_normals(&im);
    let normals: Vec<Vec3> = im
        .vertex_origin
        .iter()
        .map(|&o| blended(o, &vertex_normal))
        .collect();
    let walls = Walls {
        mesh,
        bvh: Bvh::new(mesh),
        im: &im,
        normals: &normals,
        placed,
        unit_boxes: placed
            .iter()
            .map(|u| super::union::bounds(&u.outer))
            .collect(),
        options,
        eps: 1e-7 * mesh.bounds().diagonal(),
    };
    let (patch_faces, loops) = patch_loops(&im);
    let mut holes = Vec::with_capacity(patch_faces.len());
    let mut cutters = Vec::with_capacity(patch_faces.len());
    for (faces, loops) in patch_faces.iter().zip(loops) {
        let (hole, cutter) = walls.cutter(faces, loops)?;
        holes.push(hole);
        cutters.push((manifold_rust::to_manifold(&cutter), cutter.bounds()));
    }
    let result = if cutters.is_empty() {
        base.clone()
    } else {
        base.difference(&union_of(cutters))
    };
    let genus = [base.genus() as i64, result.genus() as i64];
    let out = weld(&manifold_rust::to_mesh(&result), &WeldOptions::DEFAULT).mesh;
    let report = verify::verify(&out, &options.verify);
    if !report.is_ok() {
        return Err(HoleError::Verification {
            report: Box::new(report),
        });
    }
    Ok(Holes {
        mesh: out,
        holes,
        genus,
        report,
    })
}

/// The union of the cutters (with their boxes). Cutters whose boxes are apart cannot overlap,
/// so each group of such cutters is composed (Manifold's topological union, with no boolean);
/// the groups, as few as a greedy colouring of the box-overlap graph gives (a handful for a
/// perforated wall), are then unioned by booleans. Unioning a hundred small cutters one by one
/// costs a hundred booleans: 1.5 s of the 1.7 s of 121 holes through a 10,400-face tube.
fn union_of(cutters: Vec<(Manifold, Aabb)>) -> Manifold {
    let mut groups: Vec<(Vec<Manifold>, Vec<Aabb>)> = Vec::new();
    for (cutter, bounds) in cutters {
        let apart = |boxes: &Vec<Aabb>| boxes.iter().all(|b| !b.overlaps(&bounds));
        match groups.iter_mut().find(|(_, boxes)| apart(boxes)) {
            Some((members, boxes)) => {
                members.push(cutter);
                boxes.push(bounds);
            }
            None => groups.push((vec![cutter], vec![bounds])),
        }
    }
    let composed: Vec<Manifold> = groups
        .into_iter()
        .map(|(members, _)| Manifold::compose(&members))
        .collect();
    Manifold::batch_boolean(&composed, OpType::Add)
}

/// Step 1's patches of the imprint's inside faces, each with the boundary loops it traverses.
fn patch_loops(im: &Imprint) -> (Vec<Vec<u32>>, Vec<Vec<&[u32]>>) {
    let m = &im.mesh;
    let patch_faces = patches(m, &im.inside);
    let mut patch_of_face = vec![OptIndex::NONE; m.triangles.len()];
    for (i, faces) in patch_faces.iter().enumerate() {
        for &f in faces {
            patch_of_face[f as usize] = OptIndex::some(i as u32);
        }
    }
    // Which patch traverses each directed boundary edge, to hand the loops out.
    let mut directed = rustc_hash::FxHashMap::default();
    for (f, t) in m.triangles.iter().enumerate() {
        if let Some(patch) = patch_of_face[f].get() {
            for k in 0..3 {
                directed.insert((t[k], t[(k + 1) % 3]), patch);
            }
        }
    }
    let mut loops: Vec<Vec<&[u32]>> = vec![Vec::new(); patch_faces.len()];
    for lp in &im.boundary_loops {
        if lp.len() >= 2
            && let Some(&p) = directed.get(&(lp[0], lp[1]))
        {
            loops[p as usize].push(lp.as_slice());
        }
    }
    (patch_faces, loops)
}

/// What steps 2–4 need to measure the wall under a patch and build its cutter.
struct Walls<'a> {
    /// The original mesh.
    mesh: &'a Mesh,
    /// Its BVH.
    bvh: Bvh,
    /// The imprint.
    im: &'a Imprint,
    /// Per imprint vertex, its blended normal.
    normals: &'a [Vec3],
    placed: &'a [Placed],
    /// Per placed unit, the box of its outer ring in UV (lowest and highest corner).
    unit_boxes: Vec<(DVec2, DVec2)>,
    options: &'a HoleOptions,
    /// How far along a ray a crossing must be to count.
    eps: f64,
}

/// One ray's view of the wall: its first crossing (the wall's inner surface), the next one,
/// and where it starts.
type Wall = (f64, f64, Vec3);

impl Walls<'_> {
    /// The hole under the patch of `faces` (bounded by `loops`) and its cutter.
    ///
    /// # Errors
    /// [`HoleError::NoNormal`], [`HoleError::NoInnerWall`], [`HoleError::FarSurface`],
    /// [`HoleError::BadCutter`], each naming the patch's units.
    fn cutter(&self, faces: &[u32], loops: Vec<&[u32]>) -> Result<(Hole, Mesh), HoleError> {
        let (m, options) = (&self.im.mesh, self.options);
        let units = self.units(faces);
        let mean = self.mean_normal(faces, &units)?;
        let direction = |v: u32| match options.direction {
            HoleDirection::Straight => mean,
            HoleDirection::Normals => self.normals[v as usize],
        };
        let walls = self.walls(&self.samples(faces, &direction), &units)?;
        let thickness = walls.iter().map(|w| w.0).fold(0.0, f64::max);
        let thinnest = walls.iter().map(|w| w.0).fold(f64::INFINITY, f64::min);
        let depth = thickness + options.margin;
        if let Some(&(_, far, p)) = walls
            .iter()
            .filter(|w| w.1 < depth + options.clearance)
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            return Err(HoleError::FarSurface {
                units,
                depth,
                distance: far,
                clearance: options.clearance,
                point: p.to_array(),
            });
        }
        let patch = cutter::Patch {
            positions: &m.positions,
            direction: &direction,
            faces: faces.iter().map(|&f| m.triangles[f as usize]).collect(),
            loops,
        };
        let area: f64 = faces
            .iter()
            .map(|&f| 0.5 * m.face_cross(f as usize).length())
            .sum();
        let c = cutter::build(&patch, options.margin, depth);
        let report = validate(&c, &ValidateOptions::DEFAULT);
        if !report.is_strictly_clean() {
            let reason = [report.errors(), report.warnings()].concat().join("; ");
            return Err(HoleError::BadCutter { units, reason });
        }
        let hole = Hole {
            units,
            wall_thickness: thickness,
            min_wall_thickness: thinnest,
            depth,
            area,
            cutter_triangles: c.triangles.len(),
        };
        Ok((hole, c))
    }

    /// The units whose polygons hold a face of the patch (its centre in UV), sorted. Only the
    /// units whose boxes hold a face's centre are tested against their polygons: a hundred
    /// patches times a hundred units times every face was most of the time of a hundred holes.
    fn units(&self, faces: &[u32]) -> Vec<u32> {
        let face_uv = &self.im.face_uv;
        let centres: Vec<DVec2> = faces
            .iter()
            .filter_map(|&f| face_uv[f as usize].map(|uv| (uv[0] + uv[1] + uv[2]) / 3.0))
            .collect();
        let within = |p: DVec2, (lo, hi): (DVec2, DVec2)| p.cmpge(lo).all() && p.cmple(hi).all();
        let mut units: Vec<u32> = self
            .placed
            .iter()
            .zip(&self.unit_boxes)
            .filter(|&(u, &bounds)| {
                centres
                    .iter()
                    .any(|&c| within(c, bounds) && unit_holds(u, c))
            })
            .map(|(u, _)| u.unit)
            .collect();
        units.sort_unstable();
        units.dedup();
        units
    }

    /// The patch's area-weighted mean normal, after checking (for
    /// [`HoleDirection::Normals`]) that every patch vertex has a normal.
    ///
    /// # Errors
    /// [`HoleError::NoNormal`].
    fn mean_normal(&self, faces: &[u32], units: &[u32]) -> Result<Vec3, HoleError> {
        let m = &self.im.mesh;
        let no_normal = |vertex| HoleError::NoNormal {
            units: units.to_vec(),
            vertex,
        };
        if self.options.direction == HoleDirection::Normals {
            for &f in faces {
                for &v in &m.triangles[f as usize] {
                    if self.normals[v as usize] == Vec3::ZERO {
                        return Err(no_normal(v));
                    }
                }
            }
        }
        let mean = faces
            .iter()
            .map(|&f| m.face_cross(f as usize))
            .sum::<Vec3>()
            .normalize_or_zero();
        if mean == Vec3::ZERO {
            return Err(no_normal(m.triangles[faces[0] as usize][0]));
        }
        Ok(mean)
    }

    /// Rays from every patch vertex and face centroid, each with its direction.
    fn samples(&self, faces: &[u32], direction: &dyn Fn(u32) -> Vec3) -> Vec<(Vec3, Vec3)> {
        let m = &self.im.mesh;
        let mut samples: Vec<(Vec3, Vec3)> = Vec::new();
        let mut seen = rustc_hash::FxHashSet::default();
        for &f in faces {
            let t = m.triangles[f as usize];
            for &v in &t {
                if seen.insert(v) {
                    samples.push((m.positions[v as usize], direction(v)));
                }
            }
            let c = t.map(|v| m.positions[v as usize]);
            let n = t
                .iter()
                .map(|&v| direction(v))
                .sum::<Vec3>()
                .normalize_or_zero();
            if n != Vec3::ZERO {
                samples.push(((c[0] + c[1] + c[2]) / 3.0, n));
            }
        }
        samples
    }

    /// The wall seen along `−n` from each sample.
    ///
    /// # Errors
    /// [`HoleError::NoInnerWall`] when a ray leaves the solid nowhere.
    fn walls(&self, samples: &[(Vec3, Vec3)], units: &[u32]) -> Result<Vec<Wall>, HoleError> {
        let mut walls = Vec::with_capacity(samples.len());
        for &(p, n) in samples {
            let hits = cutter::ray_hits(self.mesh, &self.bvh, p, -n, self.eps);
            let Some(&inner) = hits.first() else {
                return Err(HoleError::NoInnerWall {
                    units: units.to_vec(),
                    point: p.to_array(),
                });
            };
            walls.push((inner, hits.get(1).copied().unwrap_or(f64::INFINITY), p));
        }
        Ok(walls)
    }
}
