//! What `apply`, `suggest` and the watch daemon read: regular files only, of bounded size, side
//! files confined to the hints file's folder, SVG units that load nothing and stay small, and
//! a memory cap for one-off runs. Every refusal exits 2 with one line, writes nothing and
//! leaves the inputs as they were.

use super::watch_daemon::watch;
use crate::common;

use serde_json::{Value, json};
use std::fs;
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};
use tabby::io::stl;
use tabby::mesh::primitives;

/// A folder with `in/` holding a cylinder `tube.stl` (r 15, h 40) and `in/unit.svg`, and a
/// `secret.svg` beside `in/`.
struct Folder {
    dir: tempfile::TempDir,
}

const CIRCLE_SVG: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><circle cx="5" cy="5" r="4"/></svg>"#;

impl Folder {
    fn new() -> Folder {
        let dir = tempfile::tempdir().expect("temp dir");
        fs::create_dir(dir.path().join("in")).expect("in");
        let mesh = primitives::cylinder(15.0, 40.0, 96, 16);
        fs::write(
            dir.path().join("in/tube.stl"),
            stl::write_binary(&mesh, "tube"),
        )
        .expect("stl");
        fs::write(dir.path().join("in/unit.svg"), CIRCLE_SVG).expect("svg");
        fs::write(dir.path().join("secret.svg"), CIRCLE_SVG).expect("svg");
        Folder { dir }
    }

    fn input(&self) -> PathBuf {
        self.dir.path().join("in")
    }

    fn model(&self) -> PathBuf {
        self.input().join("tube.stl")
    }

    /// Writes the sidecar of `tube.stl`, with an SVG unit named `file`.
    fn hints(&self, file: &str) -> PathBuf {
        let path = self.input().join("tube.tabby.json");
        fs::write(&path, svg_hints(file).to_string()).expect("hints");
        path
    }

    /// Every file below the folder with its contents, to show that nothing changed.
    fn snapshot(&self) -> Vec<(PathBuf, Option<Vec<u8>>)> {
        let mut out = Vec::new();
        let mut stack = vec![self.dir.path().to_owned()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(&d).expect("list").flatten() {
                let t = e.file_type().expect("type");
                if t.is_dir() {
                    stack.push(e.path());
                }
                let bytes = t.is_file().then(|| fs::read(e.path()).expect("read"));
                out.push((e.path(), bytes));
            }
        }
        out.sort();
        out
    }
}

/// Three circles' worth of an SVG unit on the cylinder's side.
fn svg_hints(file: &str) -> Value {
    json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "svg": { "file": file, "width": 4 } }, "kind": "bump", "depth": 0.6 },
            "demonstration": [ { "at": [15.2, 0, 12] }, { "at": [0, 15, 20] } ],
            "pattern": "single",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    })
}

/// Makes a FIFO at `path`.
fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).expect("path");
    // SAFETY: a valid NUL-terminated path; mkfifo only creates a file.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

/// Runs the binary, killing it if it has not ended within a minute (a refusal must never
/// hang: a FIFO read would block forever).
fn run(mut command: Command) -> Output {
    let mut child: Child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let limit = Instant::now() + Duration::from_secs(60);
    while child.try_wait().expect("waits").is_none() {
        if Instant::now() > limit {
            let _ = child.kill();
            panic!("the run hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn apply(model: &Path, extra: &[&str]) -> Output {
    let mut c = common::tabby();
    c.arg("apply").arg(model).args(extra);
    run(c)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts a refusal: exit 2, one line on stderr holding every one of `words`, no output
/// written, and the folder as it was.
fn assert_refused(
    folder: &Folder,
    before: &[(PathBuf, Option<Vec<u8>>)],
    out: &Output,
    words: &[&str],
) {
    let text = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{text}");
    assert_eq!(text.trim_end().lines().count(), 1, "one line: {text}");
    for w in words {
        assert!(text.contains(w), "{w:?} not in {text}");
    }
    assert_eq!(
        folder.snapshot(),
        before,
        "nothing written, nothing changed"
    );
}

/// Applies `model` with `extra` arguments and asserts a refusal that names every one of `words`
/// (see [`assert_refused`]).
fn assert_apply_refused(folder: &Folder, model: &Path, extra: &[&str], words: &[&str]) {
    let before = folder.snapshot();
    let out = apply(model, extra);
    assert_refused(folder, &before, &out, words);
}

/// The largest resident size of any child this test process has waited for, in bytes.
fn children_peak_rss() -> u64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    assert_eq!(
        unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) },
        0
    );
    usage.ru_maxrss as u64 * 1024
}

#[test]
fn an_svg_image_pointing_at_dev_zero_is_never_read() {
    let folder = Folder::new();
    fs::write(
        folder.input().join("unit.svg"),
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 10 10">
  <image xlink:href="/dev/zero" width="10" height="10"/>
  <image href="data:image/png;base64,iVBORw0KGgo=" width="10" height="10"/>
  <circle cx="5" cy="5" r="4"/>
</svg>"#,
    )
    .expect("svg");
    folder.hints("unit.svg");
    let out = apply(&folder.model(), &["--memory-limit", "4096", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: Value = serde_json::from_slice(&out.stdout).expect("report");
    let warnings = report["warnings"].to_string();
    assert!(
        warnings.contains("2 <image> elements not loaded") && warnings.contains("/dev/zero"),
        "{warnings}"
    );
    assert_eq!(report["textures"][0]["pattern"]["units"], 2);
    let peak = children_peak_rss();
    assert!(peak < 1 << 30, "peak resident size {peak} bytes");
}

#[test]
fn side_files_outside_the_hints_folder_are_refused_unless_allowed() {
    let folder = Folder::new();
    let secret = folder.dir.path().join("secret.svg");
    symlink(&secret, folder.input().join("link.svg")).expect("link");
    for name in [secret.to_str().expect("utf-8"), "../secret.svg", "link.svg"] {
        folder.hints(name);
        assert_apply_refused(
            &folder,
            &folder.model(),
            &[],
            &["outside the hints file's folder", "secret.svg"],
        );
        let allowed = apply(&folder.model(), &["--allow-outside"]);
        assert_eq!(
            allowed.status.code(),
            Some(0),
            "{name}: {}",
            stderr(&allowed)
        );
        fs::remove_file(folder.input().join("tube.textured.3mf")).expect("output");
        fs::remove_file(folder.input().join("tube.textured.report.json")).expect("report");
    }
    // A link that stays inside the folder is fine.
    symlink(
        folder.input().join("unit.svg"),
        folder.input().join("inside.svg"),
    )
    .expect("link");
    folder.hints("inside.svg");
    let out = apply(&folder.model(), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn fifos_devices_and_folders_are_refused_at_once() {
    let folder = Folder::new();
    // A FIFO model.
    let hints = folder.hints("unit.svg");
    let fifo = folder.input().join("pipe.stl");
    mkfifo(&fifo);
    assert_apply_refused(
        &folder,
        &fifo,
        &["--hints", hints.to_str().expect("utf-8")],
        &["pipe.stl", "not a regular file but a FIFO"],
    );
    // A FIFO SVG, a device SVG, a folder as hints.
    mkfifo(&folder.input().join("pipe.svg"));
    folder.hints("pipe.svg");
    assert_apply_refused(&folder, &folder.model(), &[], &["pipe.svg", "a FIFO"]);
    folder.hints("/dev/zero");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &["--allow-outside"],
        &["/dev/zero", "a device"],
    );
    assert_apply_refused(
        &folder,
        &folder.model(),
        &["--hints", folder.input().to_str().expect("utf-8")],
        &["a directory"],
    );
}

#[test]
fn oversize_svg_and_hints_files_are_refused() {
    let folder = Folder::new();
    let big = fs::File::create(folder.input().join("big.svg")).expect("big");
    big.set_len(17 << 20).expect("sparse");
    folder.hints("big.svg");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &[],
        &["big.svg", "larger than the limit of 16 MiB"],
    );

    let mut hints = svg_hints("unit.svg");
    hints["x-padding"] = json!("x".repeat(1 << 20));
    let path = folder.input().join("tube.tabby.json");
    fs::write(&path, hints.to_string()).expect("hints");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &[],
        &["tube.tabby.json", "larger than the limit of 1 MiB"],
    );

    folder.hints("unit.svg");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &["--max-model-size", "0"],
        &["tube.stl", "larger than the limit of 0 bytes for a model"],
    );
}

#[test]
fn an_svg_of_two_hundred_thousand_specks_is_refused_by_name() {
    let folder = Folder::new();
    let mut svg =
        String::from(r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">"#);
    for k in 0..200_000 {
        let (x, y) = (k % 1000, k / 1000);
        svg.push_str(&format!(
            r#"<circle id="c{k}" cx="{x}.5" cy="{}.5" r="0.2"/>"#,
            y % 1000
        ));
    }
    svg.push_str("</svg>");
    fs::write(folder.input().join("specks.svg"), svg).expect("svg");
    folder.hints("specks.svg");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &[],
        &[
            "specks.svg",
            "more than 10000 filled shapes",
            "id \"c10000\"",
        ],
    );
    // A few specks far below the flattening tolerance at the unit's width collapse.
    fs::write(
        folder.input().join("specks.svg"),
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 10"><rect x="0" y="0" width="1000" height="10"/><circle id="speck" cx="500" cy="20" r="0.001"/></svg>"#,
    )
    .expect("svg");
    assert_apply_refused(
        &folder,
        &folder.model(),
        &[],
        &["specks.svg", "id \"speck\"", "collapses"],
    );
}

#[test]
fn a_one_off_run_over_its_memory_limit_ends_with_exit_3_and_says_so() {
    let folder = Folder::new();
    folder.hints("unit.svg");
    let before = folder.snapshot();
    let out = apply(&folder.model(), &["--memory-limit", "24"]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{text}");
    assert!(text.contains("--memory-limit of 24 MiB"), "{text}");
    assert_eq!(folder.snapshot(), before, "nothing written");
}

#[test]
fn the_daemon_refuses_side_files_outside_and_never_touches_links_or_fifos() {
    let folder = Folder::new();
    let input = folder.input();
    folder.hints("../secret.svg");
    // A model linked out of the folder, and a FIFO under a model's name.
    fs::write(
        folder.dir.path().join("elsewhere.stl"),
        fs::read(folder.model()).expect("stl"),
    )
    .expect("stl");
    symlink(
        folder.dir.path().join("elsewhere.stl"),
        input.join("linked.stl"),
    )
    .expect("link");
    fs::copy(
        input.join("tube.tabby.json"),
        input.join("linked.tabby.json"),
    )
    .expect("hints");
    mkfifo(&input.join("pipe.stl"));

    let out = run(watch(&input, &["--once"]));
    let log = stderr(&out);
    // The model whose SVG leaves the folder fails with an error that says so.
    let error: Value = serde_json::from_str(
        &fs::read_to_string(input.join("out/tube.error.json")).expect("error file"),
    )
    .expect("json");
    let message = error["error"]["message"].as_str().unwrap_or_default();
    assert!(
        message.contains("outside the hints file's folder"),
        "{error}"
    );
    assert!(input.join("failed/tube.stl").is_file());
    // The link and the FIFO are reported once each and left where they are.
    for name in ["linked.stl", "pipe.stl"] {
        let lines = log
            .lines()
            .filter(|l| l.contains(name) && l.contains("left where it is"))
            .count();
        assert_eq!(lines, 1, "{name} reported once: {log}");
        assert!(
            fs::symlink_metadata(input.join(name)).is_ok(),
            "{name} left in place"
        );
        assert!(
            !input
                .join("out")
                .join(name.replace(".stl", ".error.json"))
                .exists()
        );
        assert!(!input.join("failed").join(name).exists());
    }
    assert!(
        fs::symlink_metadata(input.join("linked.stl"))
            .expect("link")
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        fs::read(folder.dir.path().join("elsewhere.stl")).expect("target"),
        fs::read(input.join("failed/tube.stl")).expect("stl")
    );
}

#[test]
fn the_daemon_status_lists_what_it_refuses() {
    let folder = Folder::new();
    let input = folder.input();
    fs::remove_file(folder.model()).expect("no model");
    symlink("/etc/hostname", input.join("host.stl")).expect("link");
    let mut daemon = watch(&input, &["--poll", "0.2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts");
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut refused = Value::Null;
    while Instant::now() < deadline {
        let out = run({
            let mut c = common::tabby();
            c.args(["watch", "--status", "--json"]).arg(&input);
            c
        });
        if let Ok(status) = serde_json::from_slice::<Value>(&out.stdout)
            && let Some(r) = status["daemons"][0].get("refused")
            && r.as_array().is_some_and(|a| !a.is_empty())
        {
            refused = r.clone();
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    // SAFETY: sends SIGTERM to the child we started.
    unsafe { libc::kill(daemon.id() as i32, libc::SIGTERM) };
    let _ = daemon.wait();
    assert_eq!(
        refused,
        json!([{ "name": "host.stl", "reason": "a symbolic link" }])
    );
    assert!(
        fs::symlink_metadata(input.join("host.stl"))
            .expect("kept")
            .file_type()
            .is_symlink()
    );
}

#[test]
fn the_daemon_takes_side_files_from_in_and_moves_them_with_their_job() {
    let folder = Folder::new();
    let input = folder.input();
    fs::create_dir(input.join("art")).expect("art");
    fs::write(input.join("art/leaf.svg"), CIRCLE_SVG).expect("svg");
    folder.hints("art/leaf.svg");
    // Two more jobs share unit.svg; one fails (its sidecar asks for a second SVG that is not
    // there), one is done.
    let model = fs::read(folder.model()).expect("stl");
    for name in ["one", "two"] {
        fs::write(input.join(format!("{name}.stl")), &model).expect("stl");
    }
    fs::write(
        input.join("one.tabby.json"),
        svg_hints("unit.svg").to_string(),
    )
    .expect("hints");
    let mut missing = svg_hints("unit.svg");
    let mut second = missing["textures"][0].clone();
    second["element"]["shape"]["svg"]["file"] = "gone.svg".into();
    missing["textures"]
        .as_array_mut()
        .expect("textures")
        .push(second);
    fs::write(input.join("two.tabby.json"), missing.to_string()).expect("hints");

    let out = run(watch(&input, &["--once"]));
    assert_eq!(
        out.status.code(),
        Some(1),
        "one job failed: {}",
        stderr(&out)
    );
    assert!(input.join("out/tube.3mf").is_file() && input.join("out/one.3mf").is_file());
    assert!(input.join("out/two.error.json").is_file());
    // The tube's SVG went with it, under its own folder; unit.svg went with the last of the
    // two jobs that named it, and nothing is left in IN.
    assert!(input.join("done/art/leaf.svg").is_file());
    assert!(!input.join("art/leaf.svg").exists());
    let unit_went = [input.join("done/unit.svg"), input.join("failed/unit.svg")]
        .iter()
        .filter(|p| p.is_file())
        .count();
    assert_eq!(unit_went, 1, "{}", stderr(&out));
    assert!(!input.join("unit.svg").exists());
    assert!(input.join("failed/two.tabby.json").is_file());
}
