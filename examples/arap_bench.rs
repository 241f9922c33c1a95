//! Times the chart pipeline on two regions of about 100 000 triangles: a cap of a bumpy
//! sphere (a disk) and the side of a cylinder (a seamless annulus).
//!
//! Run with `cargo run --release --example arap_bench`.

use std::time::Instant;
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{ChartOptions, arap, cut, init, region};

fn bumpy_sphere_cap() -> (Mesh, Vec<u32>) {
    let sphere = primitives::uv_sphere(50.0, 200, 300);
    let mesh = sphere.transformed(
        |p| {
            let (theta, phi) = ((p.z / 50.0).clamp(-1.0, 1.0).acos(), p.y.atan2(p.x));
            p * (1.0 + 0.03 * (5.0 * theta).sin() * (4.0 * phi).sin())
        },
        false,
    );
    let region = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            let [a, b, c] = mesh.corners(f as usize);
            (a + b + c).z / 3.0 > -25.0
        })
        .collect();
    (mesh, region)
}

fn cylinder_side() -> (Mesh, Vec<u32>) {
    let mesh = primitives::cylinder(20.0, 60.0, 400, 125);
    let region = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect();
    (mesh, region)
}

fn bench(name: &str, mesh: &Mesh, faces: &[u32]) {
    let options = ChartOptions::DEFAULT;
    let t0 = Instant::now();
    let Ok(local) = region::Region::new(mesh, faces) else {
        eprintln!("{name}: region refused");
        return;
    };
    let t1 = Instant::now();
    let Ok(plan) = cut::plan(&local, &options) else {
        eprintln!("{name}: no plan");
        return;
    };
    let t2 = Instant::now();
    let Ok(start) = init::initial_map(&local, &plan) else {
        eprintln!("{name}: no initial map");
        return;
    };
    let t3 = Instant::now();
    let Ok(outcome) = arap::solve(&local, &plan.layout, &start, &options) else {
        eprintln!("{name}: ARAP failed");
        return;
    };
    let t4 = Instant::now();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    println!(
        "{name}: {} triangles, {} unknowns{}",
        faces.len(),
        plan.layout.unknowns(),
        if plan.layout.periodic {
            " + period"
        } else {
            ""
        }
    );
    println!("  topology       {:8.1} ms", ms(t0, t1));
    println!("  cuts           {:8.1} ms", ms(t1, t2));
    println!("  initial map    {:8.1} ms", ms(t2, t3));
    println!("  ARAP factor    {:8.1} ms", outcome.factor_seconds * 1e3);
    println!(
        "  ARAP iteration {:8.1} ms x {} ({:?})",
        outcome.iteration_seconds * 1e3,
        outcome.iterations,
        outcome.stop
    );
    println!("  ARAP total     {:8.1} ms", ms(t3, t4));
    println!("  all            {:8.1} ms", ms(t0, t4));
    println!(
        "  energy {:.3e} -> {:.3e}, flipped {}, residual {:.1e}, period {:?}",
        outcome.initial_energy,
        outcome.energy,
        outcome.flipped,
        outcome.residual,
        outcome.period.map(|p| p.length())
    );
}

fn main() {
    if std::env::args().any(|a| a == "--sequential") {
        faer::set_global_parallelism(faer::Par::Seq);
    }
    let (mesh, region) = bumpy_sphere_cap();
    bench("bumpy sphere cap", &mesh, &region);
    let (mesh, region) = cylinder_side();
    bench("cylinder side", &mesh, &region);
    let _ = Vec3::ZERO;
}
