//! Seeded random demonstrations on real meshes, as a new user would try them.
//!
//! The meshes are CGAL's sample data (Debian's `libcgal-demo`, whose `data.tar.gz` holds OFF
//! files: armadillo, bunny, camel, a double torus, elephant, fandisk, a knot, …) and
//! PrusaSlicer's shape gallery (Debian's `prusa-slicer`, `shapes/*.stl`). An OFF mesh is read
//! here (a small reader: vertices, then polygons fanned into triangles), scaled so that its
//! largest side is 60 mm and written as binary STL to a temporary folder.
//!
//! Each run picks, from a fixed seed, a point on the surface (area-weighted) and a tangent
//! direction, and demonstrates three round dome units 1/30 of the model's largest side across,
//! 1.7 unit sizes apart along the surface: the second along the direction, the third either
//! beyond it (a line) or square to it (a grid), alternately. Region and pattern are `auto`.
//!
//! Every run is a child process (this program started again with `--one`) under a time limit
//! (120 s by default), so a panic or a hang is an outcome like any other. The child runs
//! [`tabby::pipeline::run`], what `tabby apply` does. The outcomes are printed per mesh and in
//! total: textured, refused (grouped by the message's first words, numbers masked), timeout,
//! panic; with the slowest run of each mesh, and for a timeout the stage it was in.
//!
//! Run with `cargo run --release --example random_demos`; `-- --runs N` runs per mesh (default
//! 4), `-- --only NAME` one mesh, `-- --timeout S` the limit in seconds, `-- --units 2` two
//! units instead of three, `-- --profile flat` another profile than `dome`, `-- --tabby PATH`
//! each run as `PATH apply --json` (a built binary, such as an earlier version's) instead of
//! this program's library; `-- --keep DIR` writes the models and hints into `DIR` and leaves
//! them there.

use serde_json::json;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tabby::io::{self, stl};
use tabby::mesh::bvh::Bvh;
use tabby::mesh::{Mesh, Vec3};
use tabby::pipeline::{self, RunOptions};

/// CGAL's sample meshes used, as paths inside its `data.tar.gz`.
const CGAL: [&str; 9] = [
    "data/meshes/armadillo.off",
    "data/meshes/bunny00.off",
    "data/meshes/camel.off",
    "data/meshes/double-torus-example.off",
    "data/meshes/elephant.off",
    "data/meshes/fandisk.off",
    "data/meshes/knot1.off",
    "data/meshes/eight.off",
    "data/meshes/cow.off",
];
const CGAL_DATA: &str = "/usr/share/doc/libcgal-dev/data.tar.gz";

/// PrusaSlicer's gallery shapes used.
const PRUSA: [&str; 10] = [
    "box",
    "bunny",
    "cone",
    "cylinder",
    "sphere",
    "torus",
    "pyramid",
    "M3_hex_nut",
    "M3x10_screw",
    "helper_disk",
];
const PRUSA_SHAPES: &str = "/usr/share/PrusaSlicer/shapes";

/// The largest side OFF meshes are scaled to, in millimetres.
const OFF_SIZE: f64 = 60.0;

/// A mesh from OFF text: `OFF`, counts, vertices, then polygons (fanned).
fn read_off(text: &str) -> Result<Mesh, String> {
    let mut words = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    if words.next() != Some("OFF") {
        return Err("no OFF header".into());
    }
    let mut number = || -> Result<f64, String> {
        let w = words.next().ok_or("the file ends early")?;
        w.parse::<f64>().map_err(|e| format!("{w}: {e}"))
    };
    let (nv, nf) = (number()? as usize, number()? as usize);
    number()?;
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        positions.push(Vec3::new(number()?, number()?, number()?));
    }
    let mut triangles = Vec::with_capacity(nf);
    for _ in 0..nf {
        let n = number()? as usize;
        let ring: Vec<u32> = (0..n)
            .map(|_| number().map(|i| i as u32))
            .collect::<Result<_, _>>()?;
        if ring.iter().any(|&i| i as usize >= nv) {
            return Err("an index is out of range".into());
        }
        for k in 1..n.saturating_sub(1) {
            triangles.push([ring[0], ring[k], ring[k + 1]]);
        }
    }
    Ok(Mesh::new(positions, triangles))
}

/// The meshes as STL files in `dir`, with their names.
fn prepare(dir: &Path) -> Vec<(String, PathBuf)> {
    let mut out = Vec::new();
    let listed = Command::new("tar")
        .args(["xzf", CGAL_DATA, "-C"])
        .arg(dir)
        .args(CGAL)
        .status();
    if !listed.is_ok_and(|s| s.success()) {
        eprintln!("CGAL's data is missing: apt-get install libcgal-demo");
    }
    for path in CGAL {
        let name = Path::new(path)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(path)
            .to_owned();
        let Ok(text) = std::fs::read_to_string(dir.join(path)) else {
            continue;
        };
        match read_off(&text) {
            Ok(mut mesh) => {
                let b = mesh.bounds();
                let scale = OFF_SIZE / (b.max - b.min).max_element();
                for p in &mut mesh.positions {
                    *p = (*p - b.min) * scale;
                }
                let file = dir.join(format!("{name}.stl"));
                std::fs::write(&file, stl::write_binary(&mesh, &name)).expect("a temp file");
                out.push((name, file));
            }
            Err(e) => eprintln!("{path}: {e}"),
        }
    }
    for name in PRUSA {
        let file = Path::new(PRUSA_SHAPES).join(format!("{name}.stl"));
        if file.exists() {
            out.push((format!("prusa-{name}"), file));
        } else {
            eprintln!(
                "{} is missing: apt-get install prusa-slicer",
                file.display()
            );
        }
    }
    out
}

/// SplitMix64: a small seeded generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Walks `distance` along the surface from `from` in tangent direction `dir`, in small steps
/// each projected back onto the mesh.
fn walk(mesh: &Mesh, bvh: &Bvh, from: Vec3, dir: Vec3, distance: f64) -> Vec3 {
    let steps = 16;
    let (mut q, mut t) = (from, dir);
    for _ in 0..steps {
        let Some(hit) = bvh.closest_point(mesh, q + t * (distance / steps as f64)) else {
            return q;
        };
        let n = mesh.face_cross(hit.face as usize).normalize_or_zero();
        t = (t - n * t.dot(n)).normalize_or(t);
        q = hit.point;
    }
    q
}

/// The three demonstrated points of run `seed` on `mesh`, `spacing` apart.
fn demonstration(mesh: &Mesh, seed: u64, spacing: f64) -> [Vec3; 3] {
    let mut rng = Rng(seed.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ mesh.triangles.len() as u64);
    let areas: Vec<f64> = (0..mesh.triangles.len())
        .map(|f| mesh.face_cross(f).length())
        .collect();
    let total: f64 = areas.iter().sum();
    let mut pick = rng.next() * total;
    let face = areas
        .iter()
        .position(|&a| {
            pick -= a;
            pick <= 0.0
        })
        .unwrap_or(areas.len() - 1);
    let (mut u, mut v) = (rng.next(), rng.next());
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    let [a, b, c] = mesh.corners(face);
    let p0 = a + (b - a) * u + (c - a) * v;
    let n = mesh.face_cross(face).normalize_or_zero();
    let angle = rng.next() * std::f64::consts::TAU;
    let e1 = (b - a).normalize_or_zero();
    let e2 = n.cross(e1);
    let t = e1 * angle.cos() + e2 * angle.sin();
    let bvh = Bvh::new(mesh);
    let p1 = walk(mesh, &bvh, p0, t, spacing);
    let p2 = if seed.is_multiple_of(2) {
        walk(mesh, &bvh, p0, t, 2.0 * spacing)
    } else {
        walk(mesh, &bvh, p0, n.cross(t), spacing)
    };
    [p0, p1, p2]
}

/// What every run demonstrates.
struct Demo {
    /// How many units (2 or 3).
    units: usize,
    /// The profile's name.
    profile: String,
}

/// The hints of a run: units `size` across at `points`, region and pattern `auto`.
fn hints(size: f64, points: &[Vec3], demo: &Demo) -> String {
    let value = json!({
        "version": 1,
        "units": "mm",
        "textures": [{
            "element": {
                "shape": { "circle": { "diameter": size } },
                "kind": "bump",
                "depth": 0.2 * size,
                "profile": demo.profile,
            },
            "demonstration": points[..demo.units].iter().map(|p| json!({ "at": p.to_array() })).collect::<Vec<_>>(),
        }]
    });
    serde_json::to_string_pretty(&value).expect("JSON")
}

/// The child: one job, its outcome on stdout as one line, its stages on stderr.
fn one(model: &Path, hints: &Path) {
    let start = Instant::now();
    let progress = |stage: &str| eprintln!("{:.2} s: {stage}", start.elapsed().as_secs_f64());
    let options = RunOptions {
        progress: &progress,
        ..RunOptions::DEFAULT
    };
    match pipeline::run(model, hints, &options) {
        Ok(outcome) => {
            let t = &outcome.report.timings;
            let units: usize = outcome
                .report
                .textures
                .iter()
                .map(|t| t.pattern.units)
                .sum();
            println!(
                "textured {units} units; region {:.2} s, chart {:.2} s, texture {:.2} s, verify {:.2} s",
                t.region, t.chart, t.texture, t.verify
            );
        }
        Err(e) => println!("refused {}", e.to_string().replace('\n', " ")),
    }
}

/// One run's outcome.
struct Outcome {
    /// `textured`, `refused: …`, `timeout (stage)` or `panic`.
    class: String,
    detail: String,
    seconds: f64,
}

/// Runs a child under `limit`: this program with `--one`, or `tabby apply` of `binary`.
fn run_child(model: &Path, hints: &Path, limit: Duration, binary: Option<&Path>) -> Outcome {
    let mut command = match binary {
        None => {
            let mut c = Command::new(std::env::current_exe().expect("this program's path"));
            c.arg("--one").arg(model).arg(hints);
            c
        }
        Some(tabby) => {
            let mut c = Command::new(tabby);
            c.arg("apply")
                .arg(model)
                .arg("--hints")
                .arg(hints)
                .arg("-o")
                .arg(hints.with_extension("3mf"))
                .arg("--json");
            c
        }
    };
    let start = Instant::now();
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("a child process");
    // Both pipes are drained while the child runs: a report larger than a pipe's buffer
    // would otherwise stop it.
    let drain = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_string(&mut text);
            }
            text
        })
    };
    let readers = (
        drain(
            child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
        ),
        drain(
            child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
        ),
    );
    let status = loop {
        if let Ok(Some(status)) = child.try_wait() {
            break Some(status);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let seconds = start.elapsed().as_secs_f64();
    let (out, err) = (
        readers.0.join().unwrap_or_default(),
        readers.1.join().unwrap_or_default(),
    );
    let (class, detail) = classify(status, &out, &err);
    Outcome {
        class,
        detail,
        seconds,
    }
}

/// The outcome's class and detail from a child's exit, stdout and stderr.
fn classify(status: Option<std::process::ExitStatus>, out: &str, err: &str) -> (String, String) {
    let last_stage = err
        .lines()
        .rev()
        .find(|l| l.contains(" s: ") || l.starts_with("tabby: "))
        .unwrap_or("");
    let panicked = err.lines().find(|l| l.contains("panicked"));
    match status {
        None => (format!("timeout ({last_stage})"), String::new()),
        Some(_) if panicked.is_some() => ("panic".to_owned(), panicked.unwrap_or("").to_owned()),
        // `tabby apply --json` prints the report.
        Some(s) if s.success() && (out.trim().is_empty() || out.starts_with('{')) => {
            ("textured".to_owned(), String::new())
        }
        Some(s) if s.success() => match out.trim().split_once(' ') {
            Some(("textured", rest)) => ("textured".to_owned(), rest.to_owned()),
            Some(("refused", rest)) => (format!("refused: {}", group(rest)), rest.to_owned()),
            _ => ("no outcome".to_owned(), out.to_owned()),
        },
        Some(_) => {
            // `tabby apply --json`: the error record is the last line of stderr.
            let record = err
                .lines()
                .rev()
                .find_map(|l| serde_json::from_str::<serde_json::Value>(l).ok());
            match record.as_ref().and_then(|r| r["error"]["message"].as_str()) {
                Some(m) => (format!("refused: {}", group(m)), m.to_owned()),
                None => (
                    "failed".to_owned(),
                    err.lines().last().unwrap_or("").to_owned(),
                ),
            }
        }
    }
}

/// A refusal's first words after its location, numbers masked, so like messages group.
fn group(message: &str) -> String {
    // Locations come first ("file:line:col (at pointer): "), then the message.
    let parts: Vec<&str> = message.split(": ").collect();
    let first = parts
        .iter()
        .position(|part| !part.contains(".tabby.json") && !part.contains(".stl"))
        .unwrap_or(0);
    parts[first..]
        .join(": ")
        .split_whitespace()
        .take(7)
        .map(|w| {
            if w.chars().any(|c| c.is_ascii_digit()) {
                "N"
            } else {
                w
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--one") && args.len() == 4 {
        one(Path::new(&args[2]), Path::new(&args[3]));
        return;
    }
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let runs: u64 = flag("--runs").and_then(|s| s.parse().ok()).unwrap_or(4);
    let limit = Duration::from_secs_f64(
        flag("--timeout")
            .and_then(|s| s.parse().ok())
            .unwrap_or(120.0),
    );
    let only = flag("--only");
    let binary = flag("--tabby").map(PathBuf::from);
    let demo = Demo {
        units: flag("--units")
            .and_then(|s| s.parse().ok())
            .unwrap_or(3)
            .clamp(1, 3),
        profile: flag("--profile").unwrap_or_else(|| "dome".to_owned()),
    };
    let temporary = tempfile::tempdir().expect("a temp folder");
    // `--keep DIR`: the models and hints are written there and left, to run `tabby` on them.
    let kept = flag("--keep").map(PathBuf::from);
    if let Some(k) = &kept {
        std::fs::create_dir_all(k).expect("the --keep folder");
    }
    let dir = kept.as_deref().unwrap_or(temporary.path());
    let mut total: BTreeMap<String, usize> = BTreeMap::new();
    let mut count = 0;
    for (name, model) in prepare(dir) {
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let mesh = match io::read_path(&model) {
            Ok(m) if !m.objects.is_empty() => m.objects[0].mesh.clone(),
            Ok(_) => continue,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        let b = mesh.bounds();
        let size = (b.max - b.min).max_element() / 30.0;
        let mut per: BTreeMap<String, usize> = BTreeMap::new();
        let mut slowest = 0.0f64;
        for seed in 0..runs {
            let points = demonstration(&mesh, seed, 1.7 * size);
            let hints_path = dir.join(format!("{name}-{seed}.tabby.json"));
            std::fs::write(&hints_path, hints(size, &points, &demo)).expect("a temp file");
            let outcome = run_child(&model, &hints_path, limit, binary.as_deref());
            slowest = slowest.max(outcome.seconds);
            println!(
                "  {name} seed {seed}: {} ({:.1} s) {}",
                outcome.class, outcome.seconds, outcome.detail
            );
            *per.entry(outcome.class.clone()).or_default() += 1;
            *total.entry(outcome.class).or_default() += 1;
            count += 1;
        }
        println!(
            "{name} ({} triangles, slowest {slowest:.1} s): {per:?}",
            mesh.triangles.len()
        );
    }
    let textured = total.get("textured").copied().unwrap_or(0);
    println!("\ntotal: {textured} of {count} textured");
    for (class, n) in &total {
        println!("  {n:3} × {class}");
    }
}
