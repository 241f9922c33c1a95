//! `tabby watch --once` with its output folder on a real, full filesystem: a 1 MiB tmpfs
//! mounted over `OUT` and filled to the last byte.
//!
//! What must hold on a full disk: nothing half-written lands in `OUT` (no partial 3MF, no
//! temp or staging files), no input is lost or moved to `IN/failed/` as a bad input (a full
//! disk is the environment's problem), the run exits 3, and once there is space again a
//! rerun produces the output. With a little space (enough for an error record, not for the
//! 3MF) the good job leaves a `retry` record, and a job whose hints are bad fails as it
//! should.
//!
//! Mounting needs root (`CAP_SYS_ADMIN`): outside CI the test skips with a `SKIPPED:` line
//! when it is not root or the mount fails; in CI (which runs as root to install its packages)
//! either fails it, like every other missing requirement. The tmpfs is unmounted when the
//! test ends (also when it fails); only a test killed outright leaves it mounted in its
//! temporary folder.

use crate::common;

use std::ffi::CString;
use std::fs;
use std::io::Write;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use tabby::io::stl;
use tabby::mesh::primitives;

/// A tmpfs mounted on a folder, unmounted on drop.
struct Mounted {
    dir: PathBuf,
}

impl Mounted {
    /// Mounts a tmpfs of `size` bytes on `dir`, or says why not.
    fn tmpfs(dir: &Path, size: u64) -> Result<Mounted, String> {
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .stdin(Stdio::null())
            .output()
            .map_err(|e| format!("cannot run mount: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "mount failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(Mounted {
            dir: dir.to_owned(),
        })
    }
}

impl Drop for Mounted {
    fn drop(&mut self) {
        let plain = Command::new("umount").arg(&self.dir).status();
        if !plain.is_ok_and(|s| s.success()) {
            let _ = Command::new("umount").arg("-l").arg(&self.dir).status();
        }
    }
}

/// Bytes a non-privileged writer may still use on the filesystem holding `dir`.
fn free_bytes(dir: &Path) -> u64 {
    let path = CString::new(dir.as_os_str().as_bytes()).unwrap();
    // SAFETY: statvfs fills the zeroed struct it is given; the path is NUL-terminated.
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(path.as_ptr(), &mut stat) };
    assert_eq!(rc, 0, "statvfs {}", dir.display());
    stat.f_bavail as u64 * stat.f_frsize as u64
}

/// Writes `path` until the filesystem refuses more; returns its size.
fn fill(path: &Path) -> u64 {
    let mut file = fs::File::create(path).unwrap();
    let chunk = vec![0u8; 4096];
    let mut written = 0u64;
    loop {
        match file.write(&chunk) {
            Ok(0) => break,
            Ok(n) => written += n as u64,
            Err(e) if e.raw_os_error() == Some(libc::ENOSPC) => break,
            Err(e) => panic!("filling {}: {e}", path.display()),
        }
    }
    let _ = file.sync_all();
    written
}

/// Hints for one 3 mm bump on the sphere's north pole.
const GOOD_HINTS: &str = r#"{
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
"#;

fn drop_inputs(input: &Path) {
    let model = stl::write_binary(&primitives::uv_sphere(10.0, 16, 32), "sphere");
    fs::write(input.join("ball.tabby.json"), GOOD_HINTS).unwrap();
    fs::write(input.join("ball.stl"), &model).unwrap();
    let bad = GOOD_HINTS.replace("\"pattern\"", "\"colour\": 1, \"pattern\"");
    fs::write(input.join("broken.tabby.json"), bad).unwrap();
    fs::write(input.join("broken.stl"), &model).unwrap();
}

fn watch_once(input: &Path, out: &Path) -> Output {
    common::tabby()
        .arg("watch")
        .arg(input)
        .arg("--out")
        .arg(out)
        .args(["--once", "--settle", "0.1", "--pair-grace", "0.2"])
        .args(["--log-format", "json"])
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// The names in `dir`, sorted, hidden ones included.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn logs(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_full_output_disk_loses_nothing_writes_nothing_partial_and_is_retried() {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        common::missing::<()>("root, to mount a small filesystem");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    let out = dir.path().join("out");
    fs::create_dir(&input).unwrap();
    fs::create_dir(&out).unwrap();
    let _mounted = match Mounted::tmpfs(&out, 1 << 20) {
        Ok(m) => m,
        Err(why) => {
            common::missing::<()>(&format!("a tmpfs on the output folder ({why})"));
            return;
        }
    };
    drop_inputs(&input);
    let filler = out.join("filler");

    // 1. Not a byte free.
    fill(&filler);
    assert_eq!(free_bytes(&out), 0);
    let run = watch_once(&input, &out);
    let log = logs(&run);
    assert_eq!(run.status.code(), Some(3), "jobs left to retry: {log}");
    assert_eq!(names(&out), ["filler"], "nothing else in OUT: {log}");
    assert_eq!(
        names(&input),
        [
            ".tabby-watch",
            "ball.stl",
            "ball.tabby.json",
            "broken.stl",
            "broken.tabby.json"
        ],
        "every input is back in IN, none in failed/: {log}"
    );
    assert!(names(&input.join(".tabby-watch/claims")).is_empty());
    // The child's own word, with the output's path: its stderr is not on the full disk.
    let cause = format!(
        "{}: No space left on device",
        out.join("ball.report.json").display()
    );
    assert!(log.contains(&cause), "the cause is logged: {log}");

    // 2. Room for an error record but not for the 3MF: the good job says it will be retried,
    // the bad one fails as a bad input now that its error file can be written.
    fs::remove_file(&filler).unwrap();
    fill(&filler);
    let room = 16 << 10;
    let size = fs::metadata(&filler).unwrap().len();
    fs::OpenOptions::new()
        .write(true)
        .open(&filler)
        .unwrap()
        .set_len(size - room)
        .unwrap();
    let free = free_bytes(&out);
    assert!((room..2 * room).contains(&free), "{free} bytes free");
    let run = watch_once(&input, &out);
    let log = logs(&run);
    assert_eq!(run.status.code(), Some(3), "{log}");
    assert_eq!(
        names(&out),
        ["ball.error.json", "broken.error.json", "filler"],
        "{log}"
    );
    let retry: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("ball.error.json")).unwrap()).unwrap();
    assert_eq!(retry["retry"], true, "{retry}");
    assert_eq!(retry["error"]["kind"], "environment", "{retry}");
    let message = retry["error"]["message"].as_str().unwrap();
    assert!(message.contains("No space left on device"), "{message}");
    assert!(
        !message.contains(".tabby-staging"),
        "the message names the output, not the staging folder: {message}"
    );
    let failed: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("broken.error.json")).unwrap()).unwrap();
    assert_eq!(failed["exit_code"], 2, "{failed}");
    assert_eq!(
        names(&input),
        [".tabby-watch", "ball.stl", "ball.tabby.json", "failed"]
    );
    assert_eq!(
        names(&input.join("failed")),
        ["broken.stl", "broken.tabby.json"]
    );

    // 3. Space again: the rerun makes the output and removes the retry record.
    fs::remove_file(&filler).unwrap();
    let run = watch_once(&input, &out);
    let log = logs(&run);
    assert_eq!(run.status.code(), Some(0), "{log}");
    assert_eq!(
        names(&out),
        ["ball.3mf", "ball.report.json", "broken.error.json"],
        "{log}"
    );
    assert_eq!(names(&input.join("done")), ["ball.stl", "ball.tabby.json"]);
    let written = fs::metadata(out.join("ball.3mf")).unwrap().len()
        + fs::metadata(out.join("ball.report.json")).unwrap().len();
    assert!(
        written > free,
        "the outputs ({written} bytes) could not have fitted in step 2's {free} bytes"
    );
    let report: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("ball.report.json")).unwrap()).unwrap();
    assert_eq!(report["textures"][0]["pattern"]["units"], 1, "{report}");
    common::assert_valid_3mf(&[out.join("ball.3mf")]);
}
