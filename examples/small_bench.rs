//! Small jobs as a user runs them: the whole `tabby apply` process (start, hints, chart,
//! relief, both checkers, 3MF), on two generated models, beside OpenSCAD + BOSL2's textured
//! cylinder when they are at hand.
//!
//! - `domes`: a cylinder r 15, h 40, 48 slices and 3 bands (384 triangles) with a dome
//!   lattice from three demonstrated units on its side (189 units);
//! - `holes`: a tube r 20, wall 1.5, h 40, 200 slices and 50 bands (40,800 triangles) with a
//!   lattice of round holes through its wall (about a hundred).
//!
//! Each model and its hints are written to a temporary folder and `tabby apply` (the release
//! binary beside this example) runs on them `--runs N` times (5 unless given) as a child
//! process. The table gives the best and the median wall time, the median processor time, the
//! child's peak memory and, from the report of the median run, each phase's time; "process"
//! is what the wall time holds beyond the phases (start, reading the hints, writing the
//! report, exit). Then OpenSCAD + BOSL2's `cyl(r=15, h=40, texture="dots")` at the domes'
//! spacing runs once, and the ratio of its wall time to tabby's median is printed.
//!
//! ```sh
//! cargo build --release --features manifold-cpp --bin tabby
//! cargo run --release --features manifold-cpp --example small_bench -- \
//!     [--runs N] [--only domes|holes] [--bosl2 DIR] [--keep DIR]
//! ```
//!
//! `--keep DIR` writes the models, hints, outputs and reports into `DIR` and leaves them there.
//!
//! `--bosl2` is a folder holding the `BOSL2` library folder (what `OPENSCADPATH` names); the
//! environment's `TABBY_BOSL2` stands in for it. Without it, or without `openscad` on the
//! `PATH`, the comparison is skipped with a line saying why.

use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;
use tabby::mesh::{Mesh, primitives};

#[path = "support/lattice.rs"]
mod lattice;
#[path = "support/peak.rs"]
#[allow(dead_code)]
mod peak;
#[path = "support/timed.rs"]
#[allow(dead_code)]
mod timed;

/// The domes' cylinder.
const RADIUS: f64 = 15.0;
const HEIGHT: f64 = 40.0;
/// The domes' diameter and their lattice's steps, up and around (an arc on the side).
const DOME: f64 = 3.0;
const STEP_UP: f64 = 4.15;
const STEP_AROUND: f64 = 4.5;

/// One generated model with its hints.
struct Case {
    name: &'static str,
    mesh: Mesh,
    hints: Value,
}

/// What the command line asked for.
struct Args {
    runs: usize,
    only: Option<String>,
    bosl2: Option<PathBuf>,
    keep: Option<PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        runs: 5,
        only: None,
        bosl2: std::env::var_os("TABBY_BOSL2").map(PathBuf::from),
        keep: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--runs" => {
                args.runs = value()?
                    .parse()
                    .ok()
                    .filter(|n: &usize| (1..=1000).contains(n))
                    .ok_or("--runs takes a whole number from 1 to 1000")?
            }
            "--only" => args.only = Some(value()?),
            "--bosl2" => args.bosl2 = Some(value()?.into()),
            "--keep" => args.keep = Some(value()?.into()),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(args)
}

/// A lattice of `element` from three units on a cylinder of radius `r` about z
/// ([`lattice::on_cylinder`]), in the smooth region around them.
fn cylinder_lattice(element: Value, r: f64, z: f64, up: f64, around: f64) -> Value {
    let smooth = json!({ "smooth": { "max_angle": 30 } });
    lattice::lattice_hints(element, lattice::on_cylinder(r, z, up, around), smooth)
}

fn cases() -> Vec<Case> {
    let dome = json!({
        "shape": { "circle": { "diameter": DOME } },
        "kind": "bump",
        "depth": 0.4 * DOME / 2.0,
        "profile": "dome"
    });
    let hole = json!({ "shape": { "circle": { "diameter": 3.0 } }, "kind": "hole" });
    vec![
        Case {
            name: "domes",
            mesh: primitives::cylinder(RADIUS, HEIGHT, 48, 3),
            hints: cylinder_lattice(dome, RADIUS, HEIGHT / 2.0, STEP_UP, STEP_AROUND),
        },
        Case {
            name: "holes",
            mesh: primitives::tube(20.0, 1.5, 40.0, 200, 50),
            hints: cylinder_lattice(hole, 20.0, 20.0, 6.6, 5.7),
        },
    ]
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("small_bench: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&args) {
        eprintln!("small_bench: {e}");
        std::process::exit(1);
    }
}

/// The release `tabby` binary beside this example (`target/release/examples/..`).
fn tabby_binary() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let bin = exe
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("tabby"))
        .filter(|b| b.is_file())
        .ok_or("no tabby binary beside this example: cargo build --release --features manifold-cpp --bin tabby")?;
    Ok(bin)
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

fn run(args: &Args) -> Result<(), String> {
    let tabby = tabby_binary()?;
    let temporary = tempfile::tempdir().map_err(|e| format!("a temporary folder: {e}"))?;
    let dir = match &args.keep {
        Some(keep) => {
            std::fs::create_dir_all(keep).map_err(|e| format!("{}: {e}", keep.display()))?;
            keep.as_path()
        }
        None => temporary.path(),
    };
    let mut domes_median = None;
    for case in cases() {
        if args.only.as_deref().is_some_and(|o| o != case.name) {
            continue;
        }
        let median = bench_case(&tabby, dir, &case, args.runs)?;
        if case.name == "domes" {
            domes_median = Some(median);
        }
    }
    if let Some(ours) = domes_median {
        match &args.bosl2 {
            Some(lib) => match bosl2(lib, dir) {
                Ok(cost) => println!(
                    "OpenSCAD + BOSL2 cyl(r={RADIUS}, h={HEIGHT}, texture=\"dots\"): {:.2} s \
                     (cpu {:.2} s, {:.0} MiB); tabby is {:.1}× faster",
                    cost.seconds,
                    cost.cpu_seconds,
                    cost.peak_mib,
                    cost.seconds / ours
                ),
                Err(e) => println!("OpenSCAD + BOSL2 skipped: {e}"),
            },
            None => println!("OpenSCAD + BOSL2 skipped: no --bosl2 DIR (or TABBY_BOSL2)"),
        }
    }
    Ok(())
}

/// One run of `tabby apply`: what it cost and its report.
struct Run {
    cost: timed::ChildCost,
    report: Value,
}

/// Runs `tabby apply` on `case` `runs` times and prints its figures; returns the median wall
/// time in seconds.
fn bench_case(tabby: &Path, dir: &Path, case: &Case, runs: usize) -> Result<f64, String> {
    let model = dir.join(format!("{}.stl", case.name));
    write(&model, &tabby::io::stl::write_binary(&case.mesh, case.name))?;
    let hints = dir.join(format!("{}.tabby.json", case.name));
    write(&hints, case.hints.to_string().as_bytes())?;
    let output = dir.join(format!("{}.textured.3mf", case.name));
    let report = dir.join(format!("{}.report.json", case.name));
    let mut done = Vec::with_capacity(runs);
    for _ in 0..runs {
        let mut command = Command::new(tabby);
        command
            .arg("apply")
            .arg(&model)
            .arg("--quiet")
            .arg("-o")
            .arg(&output)
            .arg("--report")
            .arg(&report);
        let cost = timed::timed(command, "tabby apply")?;
        let text = std::fs::read_to_string(&report).map_err(|e| e.to_string())?;
        let report = serde_json::from_str(&text).map_err(|e| e.to_string())?;
        done.push(Run { cost, report });
    }
    done.sort_by(|a, b| a.cost.seconds.total_cmp(&b.cost.seconds));
    let best = done[0].cost.seconds;
    let median = &done[done.len() / 2];
    let units: u64 = median.report["textures"]
        .as_array()
        .map_or(0, |t| t.iter().filter_map(|t| t["units"].as_u64()).sum());
    let triangles: u64 = median.report["verification"].as_array().map_or(0, |v| {
        v.iter().filter_map(|v| v["triangles"].as_u64()).sum()
    });
    println!(
        "{}: {} triangles in, {units} units, {triangles} triangles out; {runs} runs of tabby apply",
        case.name,
        case.mesh.triangles.len()
    );
    println!(
        "  wall: best {:.3} s, median {:.3} s; cpu (median run) {:.3} s; peak {:.1} MiB",
        best, median.cost.seconds, median.cost.cpu_seconds, median.cost.peak_mib
    );
    let timings = &median.report["timings"];
    let mut phases = 0.0;
    let mut line = String::from("  phases (median run):");
    for phase in [
        "load",
        "region",
        "chart",
        "pattern",
        "true_size",
        "texture",
        "verify",
        "write",
    ] {
        let seconds = timings[phase].as_f64().unwrap_or(0.0);
        phases += seconds;
        line.push_str(&format!(" {phase} {:.1} ms,", seconds * 1e3));
    }
    line.push_str(&format!(
        " process {:.1} ms",
        (median.cost.seconds - phases) * 1e3
    ));
    println!("{line}");
    Ok(median.cost.seconds)
}

/// OpenSCAD with BOSL2's dotted cylinder of the domes' size and spacing.
fn bosl2(lib: &Path, dir: &Path) -> Result<timed::ChildCost, String> {
    if !lib.join("BOSL2").join("std.scad").is_file() {
        return Err(format!("{} holds no BOSL2/std.scad", lib.display()));
    }
    let scad = dir.join("bosl2.scad");
    let stl = dir.join("bosl2.stl");
    write(
        &scad,
        format!(
            "include <BOSL2/std.scad>\ncyl(r={RADIUS}, h={HEIGHT}, texture=\"dots\", \
             tex_size=[{STEP_AROUND}, {STEP_UP}], tex_depth={}, $fn=48, anchor=BOT);\n",
            0.4 * DOME / 2.0
        )
        .as_bytes(),
    )?;
    let mut command = Command::new("openscad");
    command
        .env("OPENSCADPATH", lib)
        .args(["--export-format", "binstl", "-o"])
        .arg(&stl)
        .arg(&scad);
    timed::timed(command, "openscad")
}
