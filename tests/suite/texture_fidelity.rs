//! The paper-level claims about the texture geometry, on charted primitives: circles of 3 mm
//! raised by 0.8 mm on a flat plate, a cylinder side (r = 15), a sphere cap (r = 20) and a
//! cone side. Each unit's footprint on the surface has its 2D area (±5 %), flat walls stand
//! normal to the surface (±10°), the volume grows by Σ area × depth (±5 %), and the chamfer,
//! cone and dome profiles add the volume of their analytic solids.
//!
//! Tolerances: the chart is near-isometric, not exact, on the sphere: a cap cannot be flattened
//! without stretching its rim or shrinking its centre, and ARAP does both (a cap of 45° from
//! the pole shrinks by about 8 % in area at its centre; the cap of 32° used here by a few
//! percent). And a bump of height h on a surface of
//! radius R has a top larger than its foot by about h / R (5.3 % on the cylinder, 4 % on the
//! sphere), half of which shows in the volume (h / 2R). The profiles are sampled at inset rings
//! and interpolated linearly: a cone or a chamfer is linear between rings (the rings of a
//! convex polygon are parallel to it) and loses only the tip above its last ring (1/(4n) of
//! the inradius, under 0.1 % of the volume); a dome sampled at n ≥ 6 angles of its quarter
//! ellipse loses the segments between chords, about (π/2)² / (6 n²) ≈ 1.7 % of its volume at
//! n = 6. Hence 2 % (cone, chamfer) and 3 % (dome) on the plate, plus h / 2R when curved.

use crate::common;

use common::texture::{area2, circle};
use glam::DVec2;
use tabby::hints::Profile;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{ChartOptions, chart};
use tabby::texture::{
    ExtrudeOptions, ImprintOptions, Placed, ReliefOptions, UvRegion, extrude, imprint, relief,
};

const DIAMETER: f64 = 3.0;
const DEPTH: f64 = 0.8;
const SIDES: usize = 96;

/// ARAP run closer to convergence than the default 50 steps: from Tutte's start a sphere cap
/// is still compressed at its centre after 50 (by about 10 % in area).
const CHART: ChartOptions = ChartOptions {
    max_iterations: 500,
    tolerance: 1e-9,
    ..ChartOptions::DEFAULT
};

/// A closed box `w × w × t` whose faces are `n × n` grids, vertices shared.
fn grid_plate(n: u32, w: f64, t: f64) -> Mesh {
    primitives::grid_box(n, Vec3::new(w, w, t))
}

/// A test surface: the mesh, its region, and the surface's smallest radius of curvature.
struct Surface {
    name: &'static str,
    mesh: Mesh,
    region: Vec<u32>,
    radius: f64,
}

fn surfaces() -> Vec<Surface> {
    let normal_z = |m: &Mesh, f: u32| m.face_cross(f as usize).normalize().z;
    let plate = grid_plate(16, 30.0, 5.0);
    let top: Vec<u32> = (0..plate.triangles.len() as u32)
        .filter(|&f| normal_z(&plate, f) > 0.999)
        .collect();
    let cylinder = primitives::cylinder(15.0, 30.0, 128, 24);
    let side: Vec<u32> = (0..cylinder.triangles.len() as u32)
        .filter(|&f| normal_z(&cylinder, f).abs() < 1e-9)
        .collect();
    let sphere = primitives::uv_sphere(20.0, 64, 128);
    let cap: Vec<u32> = (0..sphere.triangles.len() as u32)
        .filter(|&f| {
            let t = sphere.triangles[f as usize];
            t.iter().all(|&v| sphere.positions[v as usize].z > 17.0)
        })
        .collect();
    // A frustum around z: radius 20 at z = 0, 8 at z = 30.
    let (r0, r1, h) = (20.0, 8.0, 30.0);
    let cone = primitives::cylinder(1.0, h, 128, 24).transformed(
        |p| {
            let r = r0 + (r1 - r0) * p.z / h;
            Vec3::new(p.x * r, p.y * r, p.z)
        },
        false,
    );
    let slope: Vec<u32> = (0..cone.triangles.len() as u32)
        .filter(|&f| normal_z(&cone, f).abs() < 0.9)
        .collect();
    vec![
        Surface {
            name: "plate",
            mesh: plate,
            region: top,
            radius: f64::INFINITY,
        },
        Surface {
            name: "cylinder",
            mesh: cylinder,
            region: side,
            radius: 15.0,
        },
        Surface {
            name: "sphere",
            mesh: sphere,
            region: cap,
            radius: 20.0,
        },
        Surface {
            name: "cone",
            mesh: cone,
            region: slope,
            // The smallest radius of curvature across the slope, at the top (r1 / cos of the
            // half-angle, about 8).
            radius: 8.0,
        },
    ]
}

/// Five circles around the middle of the chart, 5 mm apart.
fn units(uv: &[[DVec2; 3]]) -> Vec<Placed> {
    let (lo, hi) = uv.iter().flatten().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let mid = 0.5 * (lo + hi);
    [(0.0, 0.0), (5.0, 0.0), (-5.0, 0.0), (0.0, 5.0), (0.0, -5.0)]
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| Placed {
            unit: i as u32,
            outer: circle(mid + DVec2::new(x, y), DIAMETER / 2.0, SIDES),
            holes: vec![],
        })
        .collect()
}

fn curvature_term(s: &Surface) -> f64 {
    DEPTH / (2.0 * s.radius)
}

#[test]
fn footprints_keep_their_area_and_the_volume_grows_by_area_times_depth() {
    for s in surfaces() {
        let c = chart(&s.mesh, &s.region, &CHART).expect(s.name);
        let region = UvRegion {
            faces: &c.faces,
            corner_uv: &c.corner_uv,
        };
        let placed = units(&c.corner_uv);
        let options = ReliefOptions {
            depth: DEPTH,
            ..ReliefOptions::DEFAULT
        };
        let out = relief(&s.mesh, &region, &placed, &options).expect(s.name);
        assert_eq!(out.shapes.len(), placed.len(), "{}", s.name);
        let mut footprint = 0.0;
        for shape in &out.shapes {
            let ratio = shape.footprint_area / shape.uv_area;
            assert!(
                (ratio - 1.0).abs() < 0.05,
                "{}: unit {:?} footprint {} vs {}",
                s.name,
                shape.units,
                shape.footprint_area,
                shape.uv_area
            );
            footprint += shape.footprint_area;
        }
        let dv = out.mesh.signed_volume() - s.mesh.signed_volume();
        let expected = footprint * DEPTH;
        assert!(
            (dv / expected - 1.0).abs() < 0.05,
            "{}: volume change {dv} vs {expected}",
            s.name
        );
    }
}

#[test]
fn flat_walls_stand_normal_to_the_surface() {
    for s in surfaces() {
        let c = chart(&s.mesh, &s.region, &CHART).expect(s.name);
        let region = UvRegion {
            faces: &c.faces,
            corner_uv: &c.corner_uv,
        };
        let im = imprint(
            &s.mesh,
            &region,
            &units(&c.corner_uv),
            &ImprintOptions::DEFAULT,
        )
        .expect(s.name);
        let out = extrude(&im, &ExtrudeOptions { depth: DEPTH }).expect(s.name);
        let bvh = Bvh::new(&s.mesh);
        let mut worst: f64 = 0.0;
        let walls = &out.triangles[im.mesh.triangles.len()..];
        assert!(!walls.is_empty());
        for t in walls {
            let [a, b, c2] = t.map(|v| out.positions[v as usize]);
            let n_wall = (b - a).cross(c2 - a).normalize();
            // The surface normal under the wall's base edge (its first two corners lie on it).
            let foot = bvh.closest_point(&s.mesh, 0.5 * (a + b)).expect("closest");
            let n_surface = s.mesh.face_cross(foot.face as usize).normalize();
            // A wall normal to the surface contains the surface normal.
            let tilt = n_wall.dot(n_surface).abs().asin().to_degrees();
            worst = worst.max(tilt);
        }
        assert!(worst < 10.0, "{}: a wall leans {worst:.2}°", s.name);
    }
}

#[test]
fn profiles_add_the_volume_of_their_solids() {
    let r = DIAMETER / 2.0;
    // The 96-gon's apothem, from which the profiles measure d.
    let ri = r * (std::f64::consts::PI / SIDES as f64).cos();
    let area = area2(&circle(DVec2::ZERO, r, SIDES)) / 2.0;
    // The volume under min(d, h) over a polygon whose insets are similar to it (area
    // A (1 − d / ri)²): ∫₀ʰ A (1 − t / ri)² dt; the cone's and the dome's follow the same way,
    // A h / 3 and 2 A h / 3, as for a disc.
    let frustum = area * ri / 3.0 * (1.0 - (1.0 - DEPTH / ri).powi(3));
    for s in surfaces() {
        let c = chart(&s.mesh, &s.region, &CHART).expect(s.name);
        let region = UvRegion {
            faces: &c.faces,
            corner_uv: &c.corner_uv,
        };
        let placed = units(&c.corner_uv);
        let n = placed.len() as f64;
        for (profile, per_unit, sampling) in [
            (Profile::Chamfer, frustum, 0.02),
            (Profile::Cone, area * DEPTH / 3.0, 0.02),
            (Profile::Dome, 2.0 * area * DEPTH / 3.0, 0.03),
        ] {
            let options = ReliefOptions {
                depth: DEPTH,
                profile,
                ..ReliefOptions::DEFAULT
            };
            let out = relief(&s.mesh, &region, &placed, &options).expect(s.name);
            let dv = out.mesh.signed_volume() - s.mesh.signed_volume();
            // The analytic volume over the 2D footprint, scaled to the footprint's area on
            // the surface (the chart's own area error, checked above, is not the profile's).
            let scale: f64 = out
                .shapes
                .iter()
                .map(|u| u.footprint_area / u.uv_area)
                .sum::<f64>()
                / n;
            let expected = n * per_unit * scale;
            let tol = sampling + curvature_term(&s);
            assert!(
                (dv / expected - 1.0).abs() < tol,
                "{} {profile:?}: volume change {dv} vs {expected} (tolerance {tol})",
                s.name
            );
        }
    }
}
