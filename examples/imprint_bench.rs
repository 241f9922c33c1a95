//! Times `texture::imprint` and `texture::extrude`: 1,000 units on a region of about 100k
//! triangles (the side of a finely divided cylinder, unrolled by hand, seam included).
//!
//! Run with `cargo run --release --example imprint_bench`.

use glam::DVec2;
use std::f64::consts::TAU;
use std::time::Instant;
use tabby::mesh::primitives;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::texture::{ExtrudeOptions, ImprintOptions, Placed, UvRegion, extrude, imprint};

fn main() {
    let (r, h) = (20.0, 60.0);
    let mesh = primitives::cylinder(r, h, 500, 100);
    let mut faces = Vec::new();
    let mut uvs = Vec::new();
    for (f, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|v| mesh.positions[v as usize]);
        if p.iter().any(|q| q.x * q.x + q.y * q.y < 0.5 * r * r) {
            continue;
        }
        let mut uv = p.map(|q| DVec2::new(r * q.y.atan2(q.x).rem_euclid(TAU), q.z));
        let max = uv.iter().map(|q| q.x).fold(0.0, f64::max);
        for q in &mut uv {
            if max - q.x > r * std::f64::consts::PI {
                q.x += TAU * r;
            }
        }
        faces.push(f as u32);
        uvs.push(uv);
    }
    // 40 × 25 hexagon-ish units (12-gons), spaced to wrap the seam evenly.
    let period = TAU * r;
    let (nu, nv) = (40, 25);
    let mut units = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let c = DVec2::new(
                period * (i as f64 + 0.5 * (j % 2) as f64) / nu as f64,
                h * (j as f64 + 0.5) / nv as f64,
            );
            let ring: Vec<DVec2> = (0..12)
                .map(|k| c + 1.2 * DVec2::from_angle(TAU * k as f64 / 12.0 + 0.1))
                .collect();
            // Units that cross the seam get their shifted copy.
            if c.x + 1.2 > period {
                units.push(Placed {
                    unit: 0,
                    outer: ring.iter().map(|p| *p - DVec2::new(period, 0.0)).collect(),
                    holes: vec![],
                });
            }
            if c.x - 1.2 < 0.0 {
                units.push(Placed {
                    unit: 0,
                    outer: ring.iter().map(|p| *p + DVec2::new(period, 0.0)).collect(),
                    holes: vec![],
                });
            }
            units.push(Placed {
                unit: 0,
                outer: ring,
                holes: vec![],
            });
        }
    }
    println!(
        "mesh: {} triangles, region: {} faces, units placed: {}",
        mesh.triangles.len(),
        faces.len(),
        units.len()
    );
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    for round in 0..3 {
        let t0 = Instant::now();
        let im = imprint(&mesh, &region, &units, &ImprintOptions::DEFAULT).expect("imprint");
        let t1 = Instant::now();
        let out = extrude(&im, &ExtrudeOptions { depth: 0.6 }).expect("extrude");
        let t2 = Instant::now();
        println!(
            "round {round}: imprint {:.1} ms ({} triangles, {} loops), extrude {:.1} ms, total {:.1} ms",
            (t1 - t0).as_secs_f64() * 1e3,
            im.mesh.triangles.len(),
            im.boundary_loops.len(),
            (t2 - t1).as_secs_f64() * 1e3,
            (t2 - t0).as_secs_f64() * 1e3,
        );
        if round == 0 {
            let report = validate(&out, &ValidateOptions::DEFAULT);
            println!(
                "extruded: printable {}, errors {:?}, warnings {:?}, validate {:.1} ms",
                report.is_printable(),
                report.errors(),
                report.warnings(),
                report.times.total().as_secs_f64() * 1e3
            );
        }
    }
}
