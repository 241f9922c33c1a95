//! Seeded random demonstrations on real meshes, as a new user would try them: the meshes and
//! the demonstrations are those of `tests/common/demos.rs` (CGAL's sample meshes from Debian's
//! `libcgal-demo`, PrusaSlicer's shape gallery; three dome units 1/30 of the model's size,
//! region and pattern `auto`), shared with the `random_demos` test.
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

#[path = "../tests/common/demos.rs"]
mod demos;

use demos::{Demo, demonstration, hints, prepare};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tabby::io;
use tabby::pipeline::{self, RunOptions};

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
    let (meshes, missing) = prepare(dir);
    for package in missing {
        eprintln!("some meshes are missing: apt-get install {package}");
    }
    for (name, model) in meshes {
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
