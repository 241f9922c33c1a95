//! End-to-end tests of `tabby watch`: the real binary on real folders, jobs run by the real
//! `tabby apply`. Models are small spheres made by `tabby::mesh::primitives`, textured with one
//! bump circle in a `within` region.

use crate::common;

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tabby::io::stl;
use tabby::mesh::primitives;

/// A sphere model of radius 10 mm (about 900 triangles).
fn sphere_stl() -> Vec<u8> {
    stl::write_binary(&primitives::uv_sphere(10.0, 16, 32), "sphere")
}

/// Hints for one 3 mm bump on the sphere's north pole.
fn good_hints() -> String {
    r#"{
  "version": 1,
  "textures": [
    {
      "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "bump", "depth": 0.6 },
      "demonstration": [ { "at": [0, 0, 10] } ],
      "pattern": "single",
      "region": { "within": { "center": [0, 0, 10], "radius": 5 } }
    }
  ]
}
"#
    .to_owned()
}

/// What a job of the burst is, and how it should end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Case {
    Good,
    /// The hints file is not JSON.
    BadJson,
    /// The hints have a key the format does not know.
    UnknownKey,
    /// The STL is cut short.
    TruncatedModel,
    /// No sidecar and no folder default.
    NoHints,
}

impl Case {
    fn of(i: usize) -> Case {
        match i % 10 {
            3 => Case::BadJson,
            5 => Case::UnknownKey,
            7 => Case::TruncatedModel,
            9 if i < 20 => Case::NoHints,
            _ => Case::Good,
        }
    }
}

/// Writes model `name.stl` (and its sidecar) for `case` into `dir`.
fn drop_pair(dir: &Path, name: &str, case: Case) {
    let mut model = sphere_stl();
    if case == Case::TruncatedModel {
        model.truncate(200);
    }
    let hints = match case {
        Case::BadJson => Some("{ \"version\": 1, \"textures\": [ \n".to_owned()),
        Case::UnknownKey => Some(good_hints().replace("\"pattern\"", "\"colour\": 1, \"pattern\"")),
        Case::NoHints => None,
        _ => Some(good_hints()),
    };
    if let Some(h) = hints {
        fs::write(dir.join(format!("{name}.tabby.json")), h).unwrap();
    }
    fs::write(dir.join(format!("{name}.stl")), model).unwrap();
}

/// `tabby watch IN` with short settle, pairing and unfinished-copy times, JSON logs, and no
/// standard input.
pub(crate) fn watch(input: &Path, extra: &[&str]) -> Command {
    let mut c = common::tabby();
    c.arg("watch")
        .arg(input)
        .args([
            "--settle",
            "0.3",
            "--pair-grace",
            "0.5",
            "--unfinished-wait",
            "1",
            "--log-format",
            "json",
        ])
        .args(extra)
        .stdin(Stdio::null());
    c
}

/// Every name's outcome in `out`: which of `3mf`, `report`, `error` exist.
fn outcomes(out: &Path) -> BTreeMap<String, BTreeSet<&'static str>> {
    let mut map: BTreeMap<String, BTreeSet<&'static str>> = BTreeMap::new();
    for e in fs::read_dir(out).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let (stem, kind) = if let Some(s) = name.strip_suffix(".report.json") {
            (s, "report")
        } else if let Some(s) = name.strip_suffix(".error.json") {
            (s, "error")
        } else if let Some(s) = name.strip_suffix(".3mf") {
            (s, "3mf")
        } else {
            continue;
        };
        map.entry(stem.to_owned()).or_default().insert(kind);
    }
    map
}

/// Files anywhere under `dir` that look unfinished: hidden temp files, staging leftovers.
fn partial_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let path = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if e.file_type().unwrap().is_dir() {
                if name == ".tabby-staging" {
                    found.push(path.clone());
                }
                stack.push(path);
            } else if name.ends_with(".tmp") || (name.starts_with('.') && name != ".tabby.json") {
                found.push(path);
            }
        }
    }
    found
}

/// Names whose model is still in the watched folder or in a claim.
fn leftover_models(input: &Path) -> Vec<String> {
    let mut left = Vec::new();
    for dir in [input.to_owned()].into_iter().chain(claim_dirs(input)) {
        for e in fs::read_dir(dir).unwrap().flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if n.ends_with(".stl") {
                left.push(n);
            }
        }
    }
    left
}

fn claim_dirs(input: &Path) -> Vec<PathBuf> {
    fs::read_dir(input.join(".tabby-watch/claims"))
        .map(|r| r.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

fn wait_for(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("the daemon did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Checks each outcome: a valid 3MF with its report, or an error file naming the problem.
fn check_outcomes(out: &Path, names: &[(String, Case)]) {
    let map = outcomes(out);
    assert_eq!(map.len(), names.len(), "one outcome per job: {map:?}");
    let mut made = Vec::new();
    for (name, case) in names {
        let kinds = &map[name];
        if *case == Case::Good {
            assert_eq!(kinds, &BTreeSet::from(["3mf", "report"]), "{name}");
            made.push(out.join(format!("{name}.3mf")));
            let report: serde_json::Value =
                serde_json::from_slice(&fs::read(out.join(format!("{name}.report.json"))).unwrap())
                    .unwrap();
            assert!(report.is_object(), "{name}: the report is a JSON object");
        } else {
            assert_eq!(kinds, &BTreeSet::from(["error"]), "{name} ({case:?})");
            let text = fs::read_to_string(out.join(format!("{name}.error.json"))).unwrap();
            let e: serde_json::Value = serde_json::from_str(&text).unwrap();
            let error = &e["error"];
            let message = error["message"].as_str().unwrap();
            assert!(error["kind"].is_string(), "{name}: {text}");
            match case {
                Case::BadJson | Case::UnknownKey => {
                    let file = error["file"].as_str().unwrap_or(message);
                    assert!(
                        file.contains(&format!("{name}.tabby.json")),
                        "{name}: {text}"
                    );
                    if *case == Case::UnknownKey {
                        assert!(message.contains("colour"), "{name}: {text}");
                    }
                }
                Case::TruncatedModel => assert!(message.contains(&format!("{name}.stl")), "{text}"),
                Case::NoHints => {
                    assert_eq!(error["kind"], "no_hints", "{text}");
                    assert!(message.contains(&format!("{name}.tabby.json")), "{text}");
                }
                Case::Good => unreachable!(),
            }
            assert!(
                !message.contains(".tabby-watch"),
                "claim paths are not shown: {text}"
            );
        }
    }
    let Some(verdicts) = common::lib3mf_strict(&made) else {
        return;
    };
    for (file, v) in made.iter().zip(&verdicts) {
        assert!(v.error.is_none(), "{}: {:?}", file.display(), v.error);
        assert!(v.manifold_and_oriented, "{}", file.display());
    }
    if common::in_ci() {
        let Some(prusa) = common::program("prusa-slicer") else {
            return;
        };
        for file in made.iter().take(2) {
            let gcode = file.with_extension("gcode");
            let status = Command::new(&prusa)
                .arg("--export-gcode")
                .arg(file)
                .arg("--output")
                .arg(&gcode)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .unwrap();
            assert!(
                status.success() && gcode.is_file(),
                "{} slices",
                file.display()
            );
            fs::remove_file(&gcode).unwrap();
        }
    }
}

#[test]
fn fifty_pairs_dropped_at_once_give_fifty_outcomes() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    let names: Vec<(String, Case)> = (0..50)
        .map(|i| (format!("part{i:02}"), Case::of(i)))
        .collect();
    for (name, case) in &names {
        drop_pair(&input, name, *case);
    }
    let mut child = watch(&input, &["--once", "-j", "2"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let log = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap());
    let status = wait_for(&mut child, Duration::from_secs(300));
    let log = log.join().unwrap();
    assert_eq!(status.code(), Some(1), "some jobs failed: {log}");
    check_outcomes(&input.join("out"), &names);
    assert!(
        partial_files(dir.path()).is_empty(),
        "{:?}",
        partial_files(dir.path())
    );
    assert!(leftover_models(&input).is_empty());
    let good = names.iter().filter(|(_, c)| *c == Case::Good).count();
    let done = fs::read_dir(input.join("done")).unwrap().count();
    assert_eq!(
        done,
        2 * good,
        "models and sidecars of done jobs are in done/"
    );
    assert!(input.join("failed").join("part03.tabby.json").is_file());
}

#[test]
fn sigkill_mid_burst_and_restart_gives_each_outcome_once() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    let names: Vec<(String, Case)> = (0..24).map(|i| (format!("k{i:02}"), Case::of(i))).collect();
    for (name, case) in &names {
        drop_pair(&input, name, *case);
    }
    let out = input.join("out");
    let mut first = watch(&input, &["-j", "2"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once a few outcomes exist, with jobs in flight.
    let start = Instant::now();
    while outcomes_count(&out) < 4 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    first.kill().unwrap(); // SIGKILL
    first.wait().unwrap();
    let after_kill = outcomes_count(&out);
    assert!(
        after_kill < names.len(),
        "killed mid-burst ({after_kill} done)"
    );
    let mut second = watch(&input, &["--once", "-j", "2"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for(&mut second, Duration::from_secs(300));
    check_outcomes(&out, &names);
    assert!(
        partial_files(dir.path()).is_empty(),
        "{:?}",
        partial_files(dir.path())
    );
    assert!(
        leftover_models(&input).is_empty(),
        "{:?}",
        leftover_models(&input)
    );
    let claims = claim_dirs(&input);
    assert!(
        claims.is_empty(),
        "{:?}",
        claims
            .iter()
            .map(|c| fs::read_dir(c)
                .unwrap()
                .flatten()
                .map(|e| e.file_name())
                .collect::<Vec<_>>())
            .collect::<Vec<_>>()
    );
}

fn outcomes_count(out: &Path) -> usize {
    if !out.is_dir() {
        return 0;
    }
    outcomes(out)
        .values()
        .filter(|k| k.contains("3mf") || k.contains("error"))
        .count()
}

/// A writer that pauses 200 ms between chunks against a 2 s settle: a margin of ten, which holds
/// while other builds load the machine, and the whole write (4 s) still lasts twice the settle.
#[test]
fn a_model_written_slowly_is_not_taken_early() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    fs::write(input.join("slow.tabby.json"), good_hints()).unwrap();
    let mut daemon = common::tabby()
        .arg("watch")
        .arg(&input)
        .args(["--settle", "2", "--log-format", "json"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let model = sphere_stl();
    let path = input.join("slow.stl");
    let mut file = fs::File::create(&path).unwrap();
    let chunks = 20;
    let size = model.len().div_ceil(chunks);
    let start = Instant::now();
    for chunk in model.chunks(size) {
        use std::io::Write;
        file.write_all(chunk).unwrap();
        file.flush().unwrap();
        std::thread::sleep(Duration::from_millis(200));
        assert!(
            path.is_file(),
            "taken while being written, after {:?}",
            start.elapsed()
        );
    }
    drop(file);
    assert!(start.elapsed() >= Duration::from_secs(4));
    let out = input.join("out");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !out.join("slow.3mf").is_file() && !out.join("slow.error.json").is_file() {
        assert!(Instant::now() < deadline, "no outcome");
        std::thread::sleep(Duration::from_millis(50));
    }
    daemon.kill().unwrap();
    daemon.wait().unwrap();
    assert!(
        out.join("slow.3mf").is_file(),
        "the whole model was textured: {:?}",
        fs::read_to_string(out.join("slow.error.json"))
    );
}

/// A copy that pauses for longer than the settle (1.5 s against 0.3 s, as a network share
/// may): the model is taken while incomplete, cannot be read, and is put back to wait for the
/// rest, so the one outcome is the whole model textured.
#[test]
fn a_model_copied_with_long_pauses_is_waited_for() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    fs::write(input.join("paused.tabby.json"), good_hints()).unwrap();
    let mut daemon = common::tabby()
        .arg("watch")
        .arg(&input)
        .args(["--settle", "0.3", "--unfinished-wait", "30"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let model = sphere_stl();
    let mut file = fs::File::create(input.join("paused.stl")).unwrap();
    for chunk in model.chunks(model.len().div_ceil(3)) {
        file.write_all(chunk).unwrap();
        file.flush().unwrap();
        std::thread::sleep(Duration::from_millis(1500));
    }
    drop(file);
    let out = input.join("out");
    let deadline = Instant::now() + Duration::from_secs(120);
    while !out.join("paused.3mf").is_file() && !out.join("paused.error.json").is_file() {
        assert!(Instant::now() < deadline, "no outcome");
        std::thread::sleep(Duration::from_millis(50));
    }
    daemon.kill().unwrap();
    daemon.wait().unwrap();
    assert!(
        out.join("paused.3mf").is_file(),
        "the whole model was textured: {:?}",
        fs::read_to_string(out.join("paused.error.json"))
    );
    assert!(!input.join("failed").exists(), "nothing failed on the way");
}

/// A copy that stops half-way and never goes on fails, but only after the wait, with an error
/// file that says the copy seems to have stopped.
#[test]
fn a_copy_that_stops_half_way_fails_after_the_wait() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    fs::write(input.join("half.tabby.json"), good_hints()).unwrap();
    let model = sphere_stl();
    fs::write(input.join("half.stl"), &model[..model.len() / 2]).unwrap();
    let written = Instant::now();
    let mut daemon = watch(&input, &["--once"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status = wait_for(&mut daemon, Duration::from_secs(120));
    assert_eq!(status.code(), Some(1), "one job failed");
    assert!(
        written.elapsed() >= Duration::from_secs(1),
        "failed before the wait was over"
    );
    let error: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(input.join("out/half.error.json")).unwrap())
            .unwrap();
    assert_eq!(error["error"]["kind"], "model", "{error}");
    let hint = error["error"]["hint"].as_str().unwrap_or_default();
    assert!(hint.contains("stopped part-way"), "{error}");
    assert!(input.join("failed/half.stl").is_file());
}

#[test]
fn two_daemons_on_one_folder_do_no_job_twice() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    let names: Vec<(String, Case)> = (0..20).map(|i| (format!("t{i:02}"), Case::of(i))).collect();
    for (name, case) in &names {
        drop_pair(&input, name, *case);
    }
    let spawn = |extra: &[&str]| {
        let mut c = watch(&input, &["--once", "-j", "2"]);
        c.args(extra).stderr(Stdio::piped());
        let mut child = c.spawn().unwrap();
        let stderr = child.stderr.take().unwrap();
        (
            child,
            std::thread::spawn(move || std::io::read_to_string(stderr).unwrap()),
        )
    };
    let (mut a, log_a) = spawn(&[]);
    let (mut b, log_b) = spawn(&["--poll", "0.2"]);
    wait_for(&mut a, Duration::from_secs(300));
    wait_for(&mut b, Duration::from_secs(300));
    // Runs that ended the job: a truncated model's first runs end by putting it back to wait
    // for the rest of its copy, and a run that meets an environment problem (on a loaded
    // machine) puts its model back to be retried; neither counts.
    let mut started: BTreeMap<String, i64> = BTreeMap::new();
    let mut per_daemon = [0, 0];
    let logs = [log_a.join().unwrap(), log_b.join().unwrap()];
    for (i, log) in logs.iter().enumerate() {
        for line in log.lines() {
            let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
                continue;
            };
            let message = v["fields"]["message"].as_str().unwrap_or_default();
            if message == "started" {
                let job = v["fields"]["job"].as_str().unwrap().to_owned();
                *started.entry(job).or_default() += 1;
                per_daemon[i] += 1;
            } else if message.starts_with("cannot be read yet")
                || message.starts_with("environment problem, will retry")
            {
                let job = v["fields"]["job"].as_str().unwrap().to_owned();
                *started.entry(job).or_default() -= 1;
            }
        }
    }
    assert_eq!(started.len(), names.len(), "{started:?}");
    assert!(
        started.values().all(|n| *n == 1),
        "a job ran twice: {started:?}\n{}",
        logs.iter()
            .flat_map(|l| l.lines())
            .filter(|l| started
                .iter()
                .any(|(job, n)| *n != 1 && l.contains(job.as_str())))
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(
        per_daemon.iter().all(|n| *n > 0),
        "both daemons worked: {per_daemon:?}"
    );
    check_outcomes(&input.join("out"), &names);
    assert!(
        claim_dirs(&input).is_empty(),
        "a lost race leaves no claim folder"
    );
    assert!(
        partial_files(dir.path()).is_empty(),
        "{:?}",
        partial_files(dir.path())
    );
}

#[test]
fn a_job_over_its_memory_cap_fails_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    drop_pair(&input, "big", Case::Good);
    // 16 MiB of address space is less than the program itself needs to run.
    let status = watch(&input, &["--once", "--memory-limit", "16"])
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    let text = fs::read_to_string(input.join("out/big.error.json")).unwrap();
    let e: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(e["error"]["kind"], "memory_limit", "{text}");
    assert!(input.join("failed/big.stl").is_file());
}

#[test]
fn sigterm_stops_the_daemon_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    let mut daemon = watch(&input, &[]).stderr(Stdio::null()).spawn().unwrap();
    drop_pair(&input, "one", Case::Good);
    let out = input.join("out");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !out.join("one.3mf").is_file() {
        assert!(Instant::now() < deadline, "no outcome");
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = common::tabby()
        .args(["watch", "--status"])
        .arg(&input)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(text.contains(&format!("daemon {}", daemon.id())), "{text}");
    // SAFETY: kill(2) on our own child's pid.
    let pid = daemon.id() as libc::pid_t;
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let code = wait_for(&mut daemon, Duration::from_secs(60));
    assert_eq!(code.code(), Some(0));
    assert!(
        fs::read_dir(input.join(".tabby-watch/daemons"))
            .unwrap()
            .next()
            .is_none()
    );
    assert!(
        partial_files(dir.path()).is_empty(),
        "{:?}",
        partial_files(dir.path())
    );
}
