//! Seeded random demonstrations on meshes no one here made (`common::demos`: CGAL's sample
//! meshes and PrusaSlicer's shape gallery), through the binary as a user runs it: every run
//! ends in a valid 3MF or in a refusal that names a demonstrated unit; none panics or runs
//! out of time; and at least 90% are textured.

use crate::common::{self, demos};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// Seeds per mesh.
const RUNS: u64 = 4;

/// The most a run may take (the dev profile on a loaded 2-core machine).
const LIMIT: Duration = Duration::from_secs(180);

/// Runs at once.
const AT_ONCE: usize = 2;

/// What one run ended in.
#[derive(Debug)]
enum Outcome {
    Textured(PathBuf),
    /// The message of a refusal that names a demonstrated unit.
    Refused(String),
    /// Anything else: a panic, a timeout, a refusal that names no demonstrated unit.
    Wrong(String),
}

/// Starts `tabby apply` on one run's model and hints.
fn start(model: &Path, hints: &Path, out: &Path) -> Child {
    common::tabby()
        .arg("apply")
        .arg(model)
        .arg("--hints")
        .arg(hints)
        .arg("-o")
        .arg(out)
        .arg("--json")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run tabby apply")
}

/// Waits for `child` up to [`LIMIT`] from `began`, and reads what it ended in.
fn finish(mut child: Child, began: Instant, out: &Path) -> Outcome {
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for tabby") {
            break status;
        }
        if began.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Outcome::Wrong(format!("no end within {} s", LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stderr = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut pipe, &mut stderr);
    }
    if status.success() {
        return Outcome::Textured(out.to_path_buf());
    }
    // `--json`: the error record is the last JSON line of stderr.
    let message = (stderr.lines().rev())
        .find_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .and_then(|r| r["error"]["message"].as_str().map(str::to_owned));
    match message {
        Some(m) if status.code() != Some(101) && m.contains("demonstrated unit") => {
            Outcome::Refused(m)
        }
        Some(m) => Outcome::Wrong(format!("exit {status}: {m}")),
        None => Outcome::Wrong(format!("exit {status}: {stderr}")),
    }
}

#[test]
fn random_demonstrations_on_real_meshes_are_textured_or_name_their_unit() {
    let dir = tempfile::tempdir().unwrap();
    let (meshes, missing) = demos::prepare(dir.path());
    for package in missing {
        if common::missing::<()>(&format!("Debian's {package} (its sample meshes)")).is_none() {
            return;
        }
    }
    let demo = demos::Demo {
        units: 3,
        profile: "dome".to_owned(),
    };
    let mut runs: Vec<(String, PathBuf, PathBuf, PathBuf)> = Vec::new();
    for (name, model) in &meshes {
        let read = tabby::io::read_path(model).unwrap();
        let mesh = &read.objects[0].mesh;
        let b = mesh.bounds();
        let size = (b.max - b.min).max_element() / 30.0;
        for seed in 0..RUNS {
            let points = demos::demonstration(mesh, seed, 1.7 * size);
            let hints = dir.path().join(format!("{name}-{seed}.tabby.json"));
            std::fs::write(&hints, demos::hints(size, &points, &demo)).unwrap();
            let out = dir.path().join(format!("{name}-{seed}.3mf"));
            runs.push((format!("{name} seed {seed}"), model.clone(), hints, out));
        }
    }
    assert!(
        meshes.len() >= 10 && runs.len() >= 60,
        "{} meshes, {} runs",
        meshes.len(),
        runs.len()
    );

    let mut outcomes: Vec<(String, Outcome)> = Vec::new();
    for batch in runs.chunks(AT_ONCE) {
        let started: Vec<_> = (batch.iter())
            .map(|(run, model, hints, out)| (run, start(model, hints, out), Instant::now(), out))
            .collect();
        for (run, child, began, out) in started {
            outcomes.push((run.clone(), finish(child, began, out)));
        }
    }

    let mut tally: BTreeMap<String, usize> = BTreeMap::new();
    for (run, outcome) in &outcomes {
        let class = match outcome {
            Outcome::Textured(_) => "textured".to_owned(),
            Outcome::Refused(m) => {
                eprintln!("{run}: refused: {m}");
                // The message's words after its location, numbers masked.
                let words = m.split_once("): ").map_or(m.as_str(), |(_, w)| w);
                let masked: Vec<&str> = (words.split_whitespace().take(6))
                    .map(|w| {
                        if w.contains(|c: char| c.is_ascii_digit()) {
                            "N"
                        } else {
                            w
                        }
                    })
                    .collect();
                format!("refused: {}", masked.join(" "))
            }
            Outcome::Wrong(m) => format!("wrong: {run}: {m}"),
        };
        *tally.entry(class).or_default() += 1;
    }
    eprintln!("outcomes of {} runs: {tally:#?}", outcomes.len());
    let wrong: Vec<_> = (outcomes.iter())
        .filter(|(_, o)| matches!(o, Outcome::Wrong(_)))
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
    let textured: Vec<PathBuf> = (outcomes.iter())
        .filter_map(|(_, o)| match o {
            Outcome::Textured(out) => Some(out.clone()),
            _ => None,
        })
        .collect();
    assert!(
        textured.len() * 10 >= outcomes.len() * 9,
        "{} of {} runs textured: {tally:#?}",
        textured.len(),
        outcomes.len()
    );
    common::assert_valid_3mf(&textured);
}
