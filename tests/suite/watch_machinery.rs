//! The daemon's machinery (limits, retries, the ledger, pairing, take-over, drain and abort),
//! driven through `tabby::watch::run` with a stand-in for `tabby apply`: a shell script
//! whose behaviour the model's first word chooses, so each case is fast and exact.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tabby::watch::{self, Control, DoneAction, Folders, Runner, Summary, WatchOptions};

/// The stand-in: `sh apply.sh apply MODEL --hints H -o OUT --report R --json --quiet`.
/// It logs each run as `MODEL HINTS` to `runs.log` beside itself.
const SCRIPT: &str = r#"
model="$2"; hints="$4"; out="$6"; report="$8"
echo "$(basename "$model") $(basename "$hints")" >> "$(dirname "$0")/runs.log"
mode=$(head -n 1 "$model")
case "$mode" in
  ok) printf '{"ok": true}' > "$report"; printf 'model' > "$out" ;;
  slow) sleep 1; printf '{"ok": true}' > "$report"; printf 'model' > "$out" ;;
  hang) sleep 30 ;;
  bad) echo "{\"error\": {\"kind\": \"hints\", \"message\": \"$hints: line 1: no\", \"file\": \"$hints\", \"line\": 1}}" >&2; exit 2 ;;
  full) echo '{"error": {"kind": "environment", "message": "No space left on device"}}' >&2; exit 3 ;;
  crash) kill -SEGV $$ ;;
  limits) printf '{"address_space_kib": "%s"}' "$(ulimit -v)" > "$report"; printf 'model' > "$out" ;;
esac
"#;

struct Setup {
    _dir: tempfile::TempDir,
    input: PathBuf,
    out: PathBuf,
    runner: Runner,
    log: PathBuf,
}

fn setup() -> Setup {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    fs::create_dir(&input).unwrap();
    let script = dir.path().join("apply.sh");
    fs::write(&script, SCRIPT).unwrap();
    let mut runner = Runner::new("/bin/sh");
    runner.args.push(script.into_os_string());
    Setup {
        out: input.join("out"),
        log: dir.path().join("runs.log"),
        input,
        runner,
        _dir: dir,
    }
}

fn options() -> WatchOptions {
    WatchOptions {
        settle: Duration::from_millis(100),
        pair_grace: Duration::from_millis(200),
        workers: 2,
        once: true,
        poll: Some(Duration::from_millis(50)),
        ..WatchOptions::DEFAULT
    }
}

impl Setup {
    fn drop_model(&self, name: &str, mode: &str, sidecar: bool) {
        if sidecar {
            fs::write(self.input.join(format!("{name}.tabby.json")), "{}").unwrap();
        }
        fs::write(self.input.join(format!("{name}.stl")), format!("{mode}\n")).unwrap();
    }

    fn run(&self, options: &WatchOptions) -> Summary {
        let folders = Folders::new(&self.input, None);
        watch::run(&folders, &self.runner, options, &Control::new()).unwrap()
    }

    fn error(&self, name: &str) -> serde_json::Value {
        let path = self.out.join(format!("{name}.error.json"));
        serde_json::from_slice(&fs::read(&path).unwrap()).unwrap()
    }

    fn runs(&self) -> Vec<String> {
        fs::read_to_string(&self.log)
            .unwrap_or_default()
            .lines()
            .map(str::to_owned)
            .collect()
    }
}

fn no_staging(out: &Path) {
    assert!(!out.join(".tabby-staging").exists(), "staging left behind");
}

#[test]
fn outputs_and_errors_land_and_inputs_move() {
    let s = setup();
    s.drop_model("a", "ok", true);
    s.drop_model("b", "bad", true);
    let summary = s.run(&options());
    assert_eq!((summary.done, summary.failed), (1, 1));
    assert_eq!(fs::read(s.out.join("a.3mf")).unwrap(), b"model");
    assert!(s.out.join("a.report.json").is_file());
    assert!(!s.out.join("a.error.json").exists());
    assert!(s.input.join("done/a.stl").is_file() && s.input.join("done/a.tabby.json").is_file());
    let e = s.error("b");
    assert_eq!(e["error"]["kind"], "hints");
    assert_eq!(e["exit_code"], 2);
    assert_eq!(
        e["error"]["file"],
        s.input.join("b.tabby.json").display().to_string()
    );
    assert!(!s.out.join("b.3mf").exists() && !s.out.join("b.report.json").exists());
    assert!(
        s.input.join("failed/b.stl").is_file() && s.input.join("failed/b.tabby.json").is_file()
    );
    no_staging(&s.out);
}

#[test]
fn a_job_over_its_time_limit_fails_and_the_others_go_on() {
    let s = setup();
    s.drop_model("hangs", "hang", true);
    s.drop_model("fine", "ok", true);
    let started = Instant::now();
    let summary = s.run(&WatchOptions {
        time_limit: Some(Duration::from_secs(2)),
        ..options()
    });
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "killed, not left to end its 30 s"
    );
    assert_eq!((summary.done, summary.failed), (1, 1));
    assert_eq!(s.error("hangs")["error"]["kind"], "time_limit");
    assert!(s.input.join("failed/hangs.stl").is_file());
    no_staging(&s.out);
}

#[test]
fn a_slow_job_does_not_hold_up_the_quick_ones() {
    let s = setup();
    s.drop_model("a-slow", "slow", true);
    for i in 0..5 {
        s.drop_model(&format!("quick{i}"), "ok", true);
    }
    let summary = s.run(&options());
    assert_eq!(summary.done, 6);
    let finished = |name: &str| {
        fs::metadata(s.out.join(format!("{name}.3mf")))
            .unwrap()
            .modified()
            .unwrap()
    };
    for i in 0..5 {
        assert!(
            finished(&format!("quick{i}")) < finished("a-slow"),
            "quick{i} waited for the slow job"
        );
    }
}

#[test]
fn a_crash_is_an_error_file() {
    let s = setup();
    s.drop_model("c", "crash", true);
    let summary = s.run(&options());
    assert_eq!(summary.failed, 1);
    let e = s.error("c");
    assert_eq!(e["error"]["kind"], "crashed");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("signal 11")
    );
}

#[test]
fn the_memory_cap_is_the_jobs_address_space_limit() {
    let s = setup();
    s.drop_model("capped", "limits", true);
    let summary = s.run(&WatchOptions {
        memory_limit: Some(256 << 20),
        ..options()
    });
    assert_eq!(summary.done, 1);
    let report: serde_json::Value =
        serde_json::from_slice(&fs::read(s.out.join("capped.report.json")).unwrap()).unwrap();
    assert_eq!(report["address_space_kib"], (256 << 10).to_string());
}

#[test]
fn an_environment_failure_puts_the_model_back_and_a_later_run_retries_it() {
    let s = setup();
    s.drop_model("disk", "full", true);
    let summary = s.run(&options());
    assert_eq!((summary.retrying, summary.failed), (1, 0));
    assert!(
        s.input.join("disk.stl").is_file(),
        "the model is back for a retry"
    );
    assert!(s.input.join("disk.tabby.json").is_file());
    assert_eq!(s.error("disk")["retry"], true);
    // Space again: the retry succeeds and the stale error file goes.
    s.drop_model("disk", "ok", false);
    let summary = s.run(&options());
    assert_eq!(summary.done, 1);
    assert!(s.out.join("disk.3mf").is_file() && !s.out.join("disk.error.json").exists());
}

#[test]
fn a_model_without_a_sidecar_takes_the_folder_default_or_fails() {
    let s = setup();
    s.drop_model("lonely", "ok", false);
    let summary = s.run(&options());
    assert_eq!(summary.failed, 1);
    let e = s.error("lonely");
    assert_eq!(e["error"]["kind"], "no_hints");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("lonely.tabby.json")
    );
    assert!(s.runs().is_empty(), "no job ran without hints");
    fs::write(s.input.join(".tabby.json"), "{}").unwrap();
    s.drop_model("lonely", "ok", false);
    assert_eq!(s.run(&options()).done, 1);
    assert_eq!(s.runs(), vec!["lonely.stl .tabby.json"]);
    assert!(!s.out.join("lonely.error.json").exists());
    assert!(
        s.input.join(".tabby.json").is_file(),
        "the folder default stays"
    );
}

#[test]
fn a_sidecar_that_arrives_within_the_grace_period_is_used() {
    let s = setup();
    fs::write(s.input.join(".tabby.json"), "{}").unwrap();
    s.drop_model("late", "ok", false);
    let input = s.input.clone();
    let writer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(150));
        fs::write(input.join("late.tabby.json"), "{}").unwrap();
    });
    let summary = s.run(&WatchOptions {
        pair_grace: Duration::from_secs(5),
        ..options()
    });
    writer.join().unwrap();
    assert_eq!(summary.done, 1);
    assert_eq!(s.runs(), vec!["late.stl late.tabby.json"]);
}

#[test]
fn kept_inputs_are_not_redone_until_they_change() {
    let s = setup();
    s.drop_model("kept", "ok", true);
    let keep = WatchOptions {
        done: DoneAction::Keep,
        ..options()
    };
    assert_eq!(s.run(&keep).done, 1);
    assert!(s.input.join("kept.stl").is_file() && s.input.join("kept.tabby.json").is_file());
    let again = s.run(&keep);
    assert_eq!((again.done, again.skipped), (0, 1));
    assert_eq!(s.runs().len(), 1, "the skipped job did not run");
    fs::write(s.input.join("kept.stl"), "ok\nchanged\n").unwrap();
    assert_eq!(s.run(&keep).done, 1);
    assert_eq!(s.runs().len(), 2);
}

#[test]
fn a_side_file_changed_under_the_same_name_makes_the_job_run_again() {
    let s = setup();
    s.drop_model("leafy", "ok", false);
    let hints = r#"{"version": 1, "textures": [{"element": {"shape": {"svg": {"file": "leaf.svg", "width": 5}}, "kind": "bump", "depth": 1}, "demonstration": [{"at": [0, 0, 0]}]}]}"#;
    fs::write(s.input.join("leafy.tabby.json"), hints).unwrap();
    fs::write(s.input.join("leaf.svg"), "<svg/>").unwrap();
    let keep = WatchOptions {
        done: DoneAction::Keep,
        ..options()
    };
    assert_eq!(s.run(&keep).done, 1);
    let again = s.run(&keep);
    assert_eq!(
        (again.done, again.skipped),
        (0, 1),
        "same model, hints and SVG"
    );
    fs::write(s.input.join("leaf.svg"), "<svg><!-- another leaf --></svg>").unwrap();
    let changed = s.run(&keep);
    assert_eq!((changed.done, changed.skipped), (1, 0), "the SVG changed");
    assert_eq!(s.runs().len(), 2);
}

#[test]
fn deleted_inputs_are_gone_and_hidden_or_partial_files_are_ignored() {
    let s = setup();
    s.drop_model("gone", "ok", true);
    for ignored in [".hidden.stl", "copy.stl.part", "draft.stl~", "notes.txt"] {
        fs::write(s.input.join(ignored), "ok\n").unwrap();
    }
    let summary = s.run(&WatchOptions {
        done: DoneAction::Delete,
        ..options()
    });
    assert_eq!((summary.done, summary.failed), (1, 0));
    assert!(!s.input.join("gone.stl").exists() && !s.input.join("gone.tabby.json").exists());
    assert_eq!(s.runs(), vec!["gone.stl gone.tabby.json"]);
}

#[test]
fn a_dead_daemons_claim_is_taken_over() {
    let s = setup();
    // What a daemon killed mid-job leaves: a claim folder with an unlocked lock and the model.
    let claim = s.input.join(".tabby-watch/claims/c-1-1-0");
    fs::create_dir_all(&claim).unwrap();
    fs::write(claim.join("lock"), "").unwrap();
    fs::write(claim.join("orphan.stl"), "ok\n").unwrap();
    fs::write(s.input.join("orphan.tabby.json"), "{}").unwrap();
    let staging = s.out.join(".tabby-staging/c-1-1-0");
    fs::create_dir_all(&staging).unwrap();
    fs::write(staging.join("orphan.report.json"), "half").unwrap();
    let summary = s.run(&options());
    assert_eq!(summary.done, 1);
    assert!(s.out.join("orphan.3mf").is_file());
    assert!(!claim.exists());
    no_staging(&s.out);
}

/// Runs the daemon on a thread until the test stops it.
fn run_in_background(s: &Setup, control: Arc<Control>) -> std::thread::JoinHandle<Summary> {
    let folders = Folders::new(&s.input, None);
    let runner = s.runner.clone();
    std::thread::spawn(move || {
        let options = WatchOptions {
            once: false,
            ..options()
        };
        watch::run(&folders, &runner, &options, &control).unwrap()
    })
}

fn wait_until(what: &str, cond: impl Fn() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !cond() {
        assert!(Instant::now() < deadline, "timed out waiting until {what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_first_stop_drains_the_running_job() {
    let s = setup();
    let control = Arc::new(Control::new());
    let daemon = run_in_background(&s, Arc::clone(&control));
    s.drop_model("slowly", "slow", true);
    wait_until("the job runs", || s.log.is_file());
    control.stop();
    let summary = daemon.join().unwrap();
    assert_eq!(summary.done, 1, "the running job finished");
    assert!(!summary.aborted);
    assert!(s.out.join("slowly.3mf").is_file());
}

#[test]
fn a_second_stop_aborts_and_leaves_no_partial_file() {
    let s = setup();
    let control = Arc::new(Control::new());
    let daemon = run_in_background(&s, Arc::clone(&control));
    s.drop_model("stuck", "hang", true);
    wait_until("the job runs", || s.log.is_file());
    let status = watch::read_status(&s.input).unwrap();
    assert_eq!(status.daemons.len(), 1);
    control.stop();
    control.stop();
    let started = Instant::now();
    let summary = daemon.join().unwrap();
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "aborted, not drained for its 30 s"
    );
    assert!(summary.aborted);
    assert!(s.input.join("stuck.stl").is_file(), "the input is put back");
    assert_eq!(fs::read_dir(&s.out).unwrap().count(), 0, "nothing in OUT");
    assert!(watch::read_status(&s.input).unwrap().daemons.is_empty());
}

#[test]
fn the_status_says_what_is_running_and_what_finished() {
    let s = setup();
    let control = Arc::new(Control::new());
    let daemon = run_in_background(&s, Arc::clone(&control));
    s.drop_model("quick", "ok", true);
    s.drop_model("long", "hang", true);
    wait_until("one is done and one runs", || {
        watch::read_status(&s.input).is_ok_and(|st| {
            st.daemons
                .first()
                .is_some_and(|d| d.done == 1 && d.running.iter().any(|r| r.name == "long"))
        })
    });
    let text = watch::read_status(&s.input).unwrap().to_string();
    assert!(text.contains("running long"), "{text}");
    assert!(text.contains("done    quick"), "{text}");
    control.stop();
    control.stop();
    daemon.join().unwrap();
}

#[test]
fn the_output_folder_must_not_be_the_watched_one() {
    let s = setup();
    let folders = Folders::new(&s.input, Some(s.input.clone()));
    let e = watch::run(&folders, &s.runner, &options(), &Control::new()).unwrap_err();
    assert!(matches!(e, watch::WatchError::OutputIsInput { .. }), "{e}");
    let missing = Folders::new(s.input.join("nope"), None);
    let e = watch::run(&missing, &s.runner, &options(), &Control::new()).unwrap_err();
    assert!(matches!(e, watch::WatchError::NotAFolder { .. }), "{e}");
}
