//! Times the texture stages on about 1,000 units over a region of about 100k triangles (the
//! side of a finely divided cylinder, r = 20, h = 60): the chart (`param::chart`, ARAP, a
//! seamless annulus), the imprint, the flat extrusion, the self-intersection check that
//! `relief` adds, and a profiled relief; then, for comparison, the naive approach: a Manifold
//! union of the base solid with one small prism per unit.
//!
//! Run with `cargo run --release --example texture_bench` (add `-- --quick` to leave out the
//! Manifold union, which takes minutes).

use glam::DVec2;
use manifold_rust::manifold::Manifold;
use manifold_rust::types::{MeshGL64, OpType};
use std::f64::consts::TAU;
use std::time::Instant;
use tabby::hints::Profile;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{ChartOptions, chart};
use tabby::texture::{
    ExtrudeOptions, ImprintOptions, Placed, ReliefOptions, UvRegion, extrude, imprint, relief,
};

fn ms(t: std::time::Duration) -> f64 {
    t.as_secs_f64() * 1e3
}

/// A closed prism: the polygon `ring` (counter-clockwise seen from outside) on the plane
/// through `o` with axes `x`, `y` and outward normal `n`, from `−below` to `+above` along `n`.
fn prism(ring: &[DVec2], o: Vec3, x: Vec3, y: Vec3, n: Vec3, below: f64, above: f64) -> Mesh {
    let k = ring.len() as u32;
    let mut positions = Vec::new();
    for h in [-below, above] {
        positions.extend(ring.iter().map(|p| o + p.x * x + p.y * y + h * n));
    }
    let mut triangles = Vec::new();
    for i in 1..k - 1 {
        triangles.push([0, i + 1, i]);
        triangles.push([k, k + i, k + i + 1]);
    }
    for i in 0..k {
        let j = (i + 1) % k;
        triangles.push([i, j, k + j]);
        triangles.push([i, k + j, k + i]);
    }
    Mesh::new(positions, triangles)
}

fn to_manifold(mesh: &Mesh) -> Manifold {
    let gl = MeshGL64 {
        num_prop: 3,
        vert_properties: mesh
            .positions
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect(),
        tri_verts: mesh
            .triangles
            .iter()
            .flat_map(|t| t.map(u64::from))
            .collect(),
        ..MeshGL64::default()
    };
    Manifold::from_mesh_gl64(&gl)
}

fn main() {
    let (r, h) = (20.0, 60.0);
    let mesh = primitives::cylinder(r, h, 500, 100);
    let side: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect();
    let t0 = Instant::now();
    let c = chart(&mesh, &side, &ChartOptions::DEFAULT).expect("chart");
    let chart_time = t0.elapsed();
    let period = c.period.expect("a seamless annulus").x;
    println!(
        "mesh: {} triangles, region: {} faces; chart {:.1} ms ({} iterations, stop {:?}), \
         period {:.4} (2πr = {:.4})",
        mesh.triangles.len(),
        side.len(),
        ms(chart_time),
        c.report.iterations,
        c.report.stop,
        period,
        TAU * r
    );
    let (lo, hi) = c.corner_uv.iter().flatten().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    // 40 × 25 units (12-gons of radius 1.2), spaced to wrap the seam evenly; a unit near
    // either end of the chart gets its shifted copy.
    let (nu, nv, radius) = (40, 25, 1.2);
    let height = hi.y - lo.y;
    let mut units = Vec::new();
    let mut centres = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let c = DVec2::new(
                lo.x + period * (i as f64 + 0.5 * (j % 2) as f64) / nu as f64,
                lo.y + height * (j as f64 + 0.5) / nv as f64,
            );
            let id = (i * nv + j) as u32;
            centres.push(c);
            let ring: Vec<DVec2> = (0..12)
                .map(|k| c + radius * DVec2::from_angle(TAU * k as f64 / 12.0 + 0.1))
                .collect();
            for shift in [-period, 0.0, period] {
                let moved: Vec<DVec2> = ring.iter().map(|p| *p + DVec2::new(shift, 0.0)).collect();
                if moved
                    .iter()
                    .any(|p| p.x >= lo.x - radius && p.x <= hi.x + radius)
                {
                    units.push(Placed {
                        unit: id,
                        outer: moved,
                        holes: vec![],
                    });
                }
            }
        }
    }
    println!("units: {} ({} placed polygons)", nu * nv, units.len());
    let region = UvRegion {
        faces: &c.faces,
        corner_uv: &c.corner_uv,
    };
    let depth = 0.6;
    let mut textured = None;
    for round in 0..3 {
        let t0 = Instant::now();
        let im = imprint(&mesh, &region, &units, &ImprintOptions::DEFAULT).expect("imprint");
        let t1 = Instant::now();
        let out = extrude(&im, &ExtrudeOptions { depth }).expect("extrude");
        let t2 = Instant::now();
        let checked = relief(
            &mesh,
            &region,
            &units,
            &ReliefOptions {
                depth,
                ..ReliefOptions::DEFAULT
            },
        )
        .expect("relief");
        let t3 = Instant::now();
        relief(
            &mesh,
            &region,
            &units,
            &ReliefOptions {
                depth,
                check_intersections: false,
                ..ReliefOptions::DEFAULT
            },
        )
        .expect("relief");
        let t4 = Instant::now();
        println!(
            "round {round}: imprint {:.1} ms ({} triangles, {} loops), extrude {:.1} ms, \
             imprint + extrude {:.1} ms; relief {:.1} ms with checks, {:.1} ms without",
            ms(t1 - t0),
            im.mesh.triangles.len(),
            im.boundary_loops.len(),
            ms(t2 - t1),
            ms(t2 - t0),
            ms(t3 - t2),
            ms(t4 - t3),
        );
        assert_eq!(checked.mesh.triangles.len(), out.triangles.len());
        textured = Some((ms(t2 - t0), out));
    }
    let (ours, out) = textured.expect("three rounds");
    let report = validate(&out, &ValidateOptions::DEFAULT);
    println!(
        "extruded: printable {}, errors {:?}, warnings {:?}, validate {:.1} ms",
        report.is_printable(),
        report.errors(),
        report.warnings(),
        ms(report.times.total())
    );
    for profile in [Profile::Chamfer, Profile::Dome] {
        let t0 = Instant::now();
        let out = relief(
            &mesh,
            &region,
            &units,
            &ReliefOptions {
                depth,
                profile,
                ..ReliefOptions::DEFAULT
            },
        )
        .expect("relief");
        println!(
            "relief {profile:?}: {:.1} ms, {} triangles, {} rings per unit",
            ms(t0.elapsed()),
            out.mesh.triangles.len(),
            out.shapes[0].rings
        );
    }

    if std::env::args().any(|a| a == "--quick") {
        return;
    }
    // The naive approach: the base solid united with one prism per unit, on the surface.
    let t0 = Instant::now();
    let mut parts = vec![to_manifold(&mesh)];
    for c in &centres {
        let angle = c.x / r;
        let n = Vec3::new(angle.cos(), angle.sin(), 0.0);
        let x = Vec3::new(-angle.sin(), angle.cos(), 0.0);
        let z = c.y - lo.y;
        let ring: Vec<DVec2> = (0..12)
            .map(|k| radius * DVec2::from_angle(TAU * k as f64 / 12.0 + 0.1))
            .collect();
        parts.push(to_manifold(&prism(
            &ring,
            Vec3::new(0.0, 0.0, z) + r * n,
            x,
            Vec3::Z,
            n,
            0.3,
            depth,
        )));
    }
    let t1 = Instant::now();
    let united = Manifold::batch_boolean(&parts, OpType::Add);
    let tri = united.num_tri();
    let t2 = Instant::now();
    println!(
        "manifold-rust union of the base and {} prisms: build {:.1} ms, union {:.1} ms \
         ({} triangles, status {:?}); ratio union / (imprint + extrude) = {:.1}",
        centres.len(),
        ms(t1 - t0),
        ms(t2 - t1),
        tri,
        united.status(),
        ms(t2 - t1) / ours
    );
}
