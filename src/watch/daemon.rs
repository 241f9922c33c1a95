//! The daemon's loop: scan, settle, pair, claim, dispatch to a bounded set of job threads,
//! collect outcomes, write the status; drain or abort on request.
//!
//! One thread owns all the state; each running job has a thread that waits for its child
//! and sends its [`Outcome`] back on a channel, which also carries the watcher's wake-ups.

use super::claim::{Claim, claim_dirs, remove_debris};
use super::files::{Kind, Settler, Signature, classify, job_name};
use super::job::{HintsSource, Job, JobContext, Outcome, execute};
use super::ledger::Ledger;
use super::status::{DaemonStatus, Recent, Refused, Running, StatusFile};
use super::{
    Control, DoneAction, FOLDER_HINTS, Folders, Runner, STAGING_DIR, Summary, WatchError,
    WatchOptions, folder_error,
};
use crate::hints::sidecar_path;
use crate::io::file::not_regular;
use std::collections::{HashMap, HashSet, VecDeque};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant, SystemTime};

/// How often the loop wakes when nothing happens.
const TICK: Duration = Duration::from_millis(100);
/// How often models that have not settled are looked at again.
const RESCAN_PENDING: Duration = Duration::from_millis(200);
/// How often the folder is listed in inotify mode even without events (missed events).
const RESCAN_IDLE: Duration = Duration::from_secs(10);
/// How often claims of dead daemons are looked for.
const TAKEOVER_EVERY: Duration = Duration::from_secs(5);
/// How many finished jobs the status lists.
const RECENT: usize = 20;

pub(super) enum Msg {
    Fs,
    Finished {
        name: String,
        original: PathBuf,
        outcome: Outcome,
    },
}

/// Watches `folders.input` and runs a job for every model that arrives, until `control` asks
/// it to stop (or, with [`WatchOptions::once`], until what was there is processed).
///
/// # Errors
/// [`WatchError`] if a folder cannot be made or read, `OUT` is `IN`, or the watcher cannot
/// start (with advice on inotify's limits).
pub fn run(
    folders: &Folders,
    runner: &Runner,
    options: &WatchOptions,
    control: &Control,
) -> Result<Summary, WatchError> {
    let (input, output) = (&folders.input, &folders.output);
    let state = folders.state();
    let claims = prepare_folders(folders)?;
    let status_file = StatusFile::create(input)?;
    let (tx, rx) = mpsc::channel();
    let _watcher = match options.poll {
        Some(_) => None,
        None => Some(super::events::start_watcher(
            input,
            options.debounce,
            tx.clone(),
        )?),
    };
    let workers = match options.workers {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let ctx = Arc::new(JobContext {
        folders: folders.clone(),
        runner: runner.clone(),
        time_limit: options.time_limit,
        memory_limit: options.memory_limit,
        done: options.done,
        unfinished_wait: options.unfinished_wait,
        ledger: Ledger::new(state.join("ledger")),
        abort: Arc::new(AtomicBool::new(false)),
    });
    tracing::info!(
        folder = %input.display(),
        output = %output.display(),
        workers,
        mode = if options.poll.is_some() { "poll" } else { "inotify" },
        "watching"
    );
    let mut daemon = Daemon {
        folders,
        options,
        claims,
        workers,
        ctx,
        tx,
        rx,
        settler: Settler::default(),
        settled_at: HashMap::new(),
        pending: Vec::new(),
        ready: VecDeque::new(),
        taken: VecDeque::new(),
        in_flight: HashSet::new(),
        running: HashMap::new(),
        retry_at: HashMap::new(),
        unfinished: HashMap::new(),
        known_done: HashMap::new(),
        summary: Summary::default(),
        recent: VecDeque::new(),
        started: unix_now(),
        refused: HashMap::new(),
    };
    let summary = daemon.run_loop(control, &status_file);
    status_file.remove();
    tracing::info!(
        done = summary.done,
        failed = summary.failed,
        skipped = summary.skipped,
        retrying = summary.retrying,
        aborted = summary.aborted,
        "stopped"
    );
    Ok(summary)
}

/// Checks the folders, makes the output and state folders, and clears what a killed daemon
/// left there; returns the claims folder.
fn prepare_folders(folders: &Folders) -> Result<PathBuf, WatchError> {
    let (input, output) = (&folders.input, &folders.output);
    if !input.is_dir() {
        return Err(WatchError::NotAFolder {
            path: input.clone(),
        });
    }
    fs::create_dir_all(output).map_err(folder_error(output))?;
    let same = fs::canonicalize(input).ok() == fs::canonicalize(output).ok();
    if same {
        return Err(WatchError::OutputIsInput {
            path: output.clone(),
        });
    }
    let state = folders.state();
    let claims = state.join("claims");
    for dir in [&claims, &state.join("ledger")] {
        fs::create_dir_all(dir).map_err(folder_error(dir))?;
    }
    fs::read_dir(input).map_err(folder_error(input))?;
    remove_dead_staging(output, &claims);
    // Files a killed daemon was writing (ledger entries, error files); `StatusFile::create`
    // removes its status.
    for dir in [&state.join("ledger"), output] {
        crate::io::atomic::remove_abandoned(dir);
    }
    Ok(claims)
}

struct Daemon<'a> {
    folders: &'a Folders,
    options: &'a WatchOptions,
    claims: PathBuf,
    workers: usize,
    ctx: Arc<JobContext>,
    tx: Sender<Msg>,
    rx: Receiver<Msg>,
    settler: Settler,
    /// When each settled model was first seen settled (the pairing grace runs from then).
    settled_at: HashMap<PathBuf, Instant>,
    /// Models seen in the last scan that are waiting to settle or pair.
    pending: Vec<String>,
    /// Models settled and paired, not claimed yet.
    ready: VecDeque<(PathBuf, HintsSource)>,
    /// Claims of dead daemons that we took over, waiting for a worker.
    taken: VecDeque<Job>,
    in_flight: HashSet<PathBuf>,
    running: HashMap<String, (PathBuf, Instant)>,
    retry_at: HashMap<PathBuf, Instant>,
    /// Models that could not be read while they were still changing: their signature when
    /// they were put back, and when. They wait until they change or the wait is over.
    unfinished: HashMap<PathBuf, (Signature, Instant)>,
    /// Kept inputs already done (their signature), so they are not claimed again.
    known_done: HashMap<PathBuf, Signature>,
    summary: Summary,
    recent: VecDeque<Recent>,
    started: u64,
    /// Links and special files in the folder under a model's or a sidecar's name, reported
    /// once each and never touched, with what they are.
    refused: HashMap<PathBuf, &'static str>,
}

impl Daemon<'_> {
    fn run_loop(&mut self, control: &Control, status: &StatusFile) -> Summary {
        let mut need_scan = true;
        let mut last_scan: Option<Instant> = None;
        let mut last_takeover: Option<Instant> = None;
        let mut draining = false;
        let mut dirty = true;
        let mut last_status: Option<Instant> = None;
        loop {
            let now = Instant::now();
            let level = control.level();
            if level >= 2 && !self.ctx.abort.load(Ordering::SeqCst) {
                tracing::warn!(running = self.running.len(), "aborting: stopping the jobs");
                self.ctx.abort.store(true, Ordering::SeqCst);
                self.summary.aborted = true;
            }
            if level >= 1 && !draining {
                draining = true;
                dirty = true;
                self.start_draining();
            }
            if draining && self.running.is_empty() {
                break;
            }
            if !draining {
                let since_scan = last_scan.map(|t| now.duration_since(t));
                let due = match (since_scan, self.options.poll) {
                    (None, _) => true,
                    (Some(d), _) if !self.pending.is_empty() && d >= RESCAN_PENDING => true,
                    (Some(d), Some(poll)) => d >= poll,
                    (Some(d), None) => d >= RESCAN_IDLE,
                };
                if need_scan || due {
                    self.scan(now);
                    need_scan = false;
                    last_scan = Some(now);
                    dirty = true;
                }
                if last_takeover.is_none_or(|t| now.duration_since(t) >= TAKEOVER_EVERY) {
                    self.take_over_dead_claims();
                    last_takeover = Some(now);
                }
                dirty |= self.dispatch();
                let idle = self.pending.is_empty()
                    && self.ready.is_empty()
                    && self.taken.is_empty()
                    && self.running.is_empty();
                if self.options.once && idle && last_scan.is_some() {
                    // A last look for claims that a killed daemon left, then done.
                    self.take_over_dead_claims();
                    if self.taken.is_empty() {
                        break;
                    }
                }
            }
            if dirty && last_status.is_none_or(|t| t.elapsed() >= Duration::from_millis(200)) {
                status.write(&self.status(draining));
                last_status = Some(Instant::now());
                dirty = false;
            }
            match self.rx.recv_timeout(TICK) {
                Ok(msg) => {
                    dirty = true;
                    need_scan |= self.handle(msg);
                    while let Ok(msg) = self.rx.try_recv() {
                        need_scan |= self.handle(msg);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        status.write(&self.status(true));
        self.summary.clone()
    }

    /// Stops taking jobs: what is queued is dropped and what is taken but not started is put
    /// back; the running jobs finish.
    fn start_draining(&mut self) {
        tracing::info!(
            running = self.running.len(),
            "draining: finishing the running jobs"
        );
        self.ready.clear();
        for job in self.taken.drain(..) {
            let _ = job.claim.restore();
        }
    }

    /// Handles a message; returns whether the folder should be scanned.
    fn handle(&mut self, msg: Msg) -> bool {
        match msg {
            Msg::Fs => true,
            Msg::Finished {
                name,
                original,
                outcome,
            } => {
                self.running.remove(&name);
                self.in_flight.remove(&original);
                self.settler.forget(&original);
                self.settled_at.remove(&original);
                let word = match &outcome {
                    Outcome::Done => {
                        self.summary.done += 1;
                        "done".to_owned()
                    }
                    Outcome::Skipped => {
                        self.summary.skipped += 1;
                        "skipped".to_owned()
                    }
                    Outcome::Failed(kind) => {
                        self.summary.failed += 1;
                        format!("failed: {kind}")
                    }
                    Outcome::Retry(_) => {
                        self.summary.retrying += 1;
                        let later = if self.options.once {
                            Duration::from_secs(365 * 24 * 3600)
                        } else {
                            self.options.retry_after
                        };
                        self.retry_at
                            .insert(original.clone(), Instant::now() + later);
                        "retry".to_owned()
                    }
                    Outcome::Aborted => "aborted".to_owned(),
                    Outcome::Unfinished => {
                        if let Ok(meta) = fs::metadata(&original) {
                            self.unfinished
                                .insert(original.clone(), (Signature::of(&meta), Instant::now()));
                        }
                        "waiting for the rest of the file".to_owned()
                    }
                };
                if outcome != Outcome::Unfinished {
                    self.unfinished.remove(&original);
                }
                if self.options.done == DoneAction::Keep
                    && matches!(outcome, Outcome::Done | Outcome::Skipped)
                    && let Ok(meta) = fs::metadata(&original)
                {
                    self.known_done.insert(original, Signature::of(&meta));
                }
                self.recent.push_back(Recent {
                    name,
                    outcome: word,
                    at: unix_now(),
                });
                while self.recent.len() > RECENT {
                    self.recent.pop_front();
                }
                true
            }
        }
    }

    /// Lists the folder: settles models and sidecars, pairs settled models.
    fn scan(&mut self, now: Instant) {
        let input = &self.folders.input;
        let entries = match fs::read_dir(input) {
            Ok(e) => e,
            Err(e) => {
                tracing::error!(folder = %input.display(), "cannot list the folder: {e}");
                return;
            }
        };
        let settle = self.options.settle;
        let mut models = Vec::new();
        let mut sidecars = HashSet::new();
        let mut refused = Vec::new();
        let mut waiting = Vec::new();
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let kind = classify(&name);
            if kind == Kind::Ignored {
                continue;
            }
            let path = entry.path();
            let Ok(meta) = fs::symlink_metadata(&path) else {
                continue;
            };
            // Regular files only: a link or a special file is never read, whatever it points at.
            if let Some(what) = not_regular(&meta) {
                refused.push(path.clone());
                self.refused.entry(path).or_insert_with_key(|path| {
                    tracing::warn!(file = %path.display(), "{what}: not read and left where it is");
                    what
                });
                continue;
            }
            let signature = Signature::of(&meta);
            if kind == Kind::Model {
                if let Some(settled) = self.observe_model(&path, signature, now, &mut waiting) {
                    models.push((path, settled));
                }
            } else if self
                .settler
                .observe(&path, signature, now, settle)
                .is_some()
            {
                sidecars.insert(path);
            }
        }
        self.refused.retain(|p, _| refused.contains(p));
        self.unfinished.retain(|p, _| p.exists());
        self.settler.forget_older(now);
        self.settled_at
            .retain(|p, _| models.iter().any(|(m, _)| m == p));
        models.sort();
        self.pending = waiting;
        self.pair(models, &sidecars, now);
    }

    /// Looks at a model of the folder with `signature`: `None` when it is not to be looked at
    /// now (in flight, waiting for a retry, done with these contents, or held as unfinished,
    /// then pushed to `waiting`), else since when it has settled, if it has.
    fn observe_model(
        &mut self,
        path: &Path,
        signature: Signature,
        now: Instant,
        waiting: &mut Vec<String>,
    ) -> Option<Option<Instant>> {
        if self.in_flight.contains(path)
            || self.retry_at.get(path).is_some_and(|t| *t > now)
            || self.known_done.get(path) == Some(&signature)
        {
            return None;
        }
        self.known_done.remove(path);
        self.retry_at.remove(path);
        match self.unfinished.get(path) {
            // It changed: more of it arrived, so it may wait again.
            Some((held, _)) if *held != signature => {
                self.unfinished.remove(path);
            }
            Some((_, since)) if now.duration_since(*since) < self.options.unfinished_wait => {
                waiting.push(job_name(path));
                return None;
            }
            _ => {}
        }
        Some(
            self.settler
                .observe(path, signature, now, self.options.settle),
        )
    }

    /// Queues each settled model of `models` (sorted) with its hints: its settled sidecar, or
    /// after the pairing grace the folder's default hints (or none); the others are pending.
    fn pair(
        &mut self,
        models: Vec<(PathBuf, Option<Instant>)>,
        sidecars: &HashSet<PathBuf>,
        now: Instant,
    ) {
        self.ready.clear();
        let folder_hints = self.folders.input.join(FOLDER_HINTS);
        for (model, settled) in models {
            if settled.is_none() {
                self.settled_at.remove(&model);
                self.pending.push(job_name(&model));
                continue;
            }
            let first_settled = *self.settled_at.entry(model.clone()).or_insert(now);
            let sidecar = sidecar_path(&model);
            let hints = if sidecar.exists() {
                sidecars
                    .contains(&sidecar)
                    .then_some(HintsSource::Sidecar(sidecar))
            } else if now.duration_since(first_settled) >= self.options.pair_grace {
                Some(if is_regular(&folder_hints) {
                    HintsSource::Folder(folder_hints.clone())
                } else {
                    HintsSource::Missing
                })
            } else {
                None
            };
            match hints {
                Some(h) => self.ready.push_back((model, h)),
                None => self.pending.push(job_name(&model)),
            }
        }
    }

    /// Takes over the claims of dead daemons.
    fn take_over_dead_claims(&mut self) {
        remove_debris(&self.claims);
        let dirs = match claim_dirs(&self.claims) {
            Ok(d) => d,
            Err(e) => {
                tracing::error!(folder = %self.claims.display(), "cannot list the claims: {e}");
                return;
            }
        };
        for dir in dirs {
            match Claim::take_over(&dir, &self.folders.input) {
                Ok(Some(claim)) => {
                    let name = job_name(&claim.original);
                    tracing::info!(job = name, claim = %dir.display(), "taking over the claim of a daemon that died");
                    let hints = self.hints_now(&claim.original);
                    self.in_flight.insert(claim.original.clone());
                    self.taken.push_back(Job {
                        name,
                        claim,
                        hints,
                        may_wait: true,
                    });
                }
                Ok(None) => {}
                Err(e) => tracing::warn!(claim = %dir.display(), "cannot take over: {e}"),
            }
        }
    }

    /// The hints for a model, without waiting.
    fn hints_now(&self, model: &Path) -> HintsSource {
        let sidecar = sidecar_path(model);
        let folder = self.folders.input.join(FOLDER_HINTS);
        if is_regular(&sidecar) {
            HintsSource::Sidecar(sidecar)
        } else if is_regular(&folder) {
            HintsSource::Folder(folder)
        } else {
            HintsSource::Missing
        }
    }

    /// Starts jobs while workers are free; returns whether any started.
    fn dispatch(&mut self) -> bool {
        let mut started = false;
        while self.running.len() < self.workers {
            let job = if let Some(job) = self.taken.pop_front() {
                job
            } else if let Some((model, hints)) = self.ready.pop_front() {
                let name = job_name(&model);
                if self.running.contains_key(&name) {
                    continue; // one job per name at a time (part.stl and part.obj)
                }
                let may_wait = !self.unfinished.contains_key(&model);
                match Claim::take(&self.claims, &model) {
                    Ok(Some(claim)) => Job {
                        name,
                        claim,
                        hints,
                        may_wait,
                    },
                    Ok(None) => {
                        tracing::debug!(job = name, "taken by another daemon");
                        continue;
                    }
                    Err(e) => {
                        tracing::warn!(job = name, "cannot claim, will retry: {e}");
                        let later = Instant::now() + self.options.retry_after;
                        self.retry_at.insert(model, later);
                        continue;
                    }
                }
            } else {
                break;
            };
            self.start(job);
            started = true;
        }
        started
    }

    fn start(&mut self, job: Job) {
        let name = job.name.clone();
        let original = job.claim.original.clone();
        tracing::info!(job = name, hints = ?job.hints, "started");
        self.in_flight.insert(original.clone());
        self.settler.forget(&original);
        self.running
            .insert(name.clone(), (original.clone(), Instant::now()));
        let ctx = Arc::clone(&self.ctx);
        let tx = self.tx.clone();
        let spawned = std::thread::Builder::new()
            .name(format!("job {name}"))
            .spawn(move || {
                let outcome = execute(job, &ctx);
                let _ = tx.send(Msg::Finished {
                    name,
                    original,
                    outcome,
                });
            });
        if let Err(e) = spawned {
            // The job (and its claim) went down with the closure: the claim's lock is
            // released, so the model is taken over on the next round.
            tracing::error!("cannot start a job thread: {e}");
        }
    }

    fn status(&self, draining: bool) -> DaemonStatus {
        let now = Instant::now();
        let mut queued = self.pending.clone();
        queued.extend(self.ready.iter().map(|(m, _)| job_name(m)));
        queued.extend(self.taken.iter().map(|j| j.name.clone()));
        let mut running: Vec<Running> = self
            .running
            .iter()
            .map(|(name, (_, since))| Running {
                name: name.clone(),
                seconds: now.duration_since(*since).as_secs_f64(),
            })
            .collect();
        running.sort_by(|a, b| a.name.cmp(&b.name));
        let mut retrying: Vec<String> = self
            .retry_at
            .iter()
            .filter(|(_, t)| **t > now)
            .map(|(p, _)| job_name(p))
            .collect();
        retrying.sort();
        let mut refused: Vec<Refused> = self
            .refused
            .iter()
            .map(|(p, what)| Refused {
                name: p
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                reason: (*what).to_owned(),
            })
            .collect();
        refused.sort_by(|a, b| a.name.cmp(&b.name));
        DaemonStatus {
            pid: std::process::id(),
            started: self.started,
            updated: unix_now(),
            draining,
            queued,
            running,
            retrying,
            done: self.summary.done,
            failed: self.summary.failed,
            skipped: self.summary.skipped,
            recent: self.recent.iter().cloned().collect(),
            refused,
        }
    }
}

/// Whether `path` is a regular file itself (not a link to one).
fn is_regular(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_file())
}

fn unix_now() -> u64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Removes staging folders whose claim is gone or dead (a crash mid-job left them).
fn remove_dead_staging(output: &Path, claims: &Path) {
    let staging = output.join(STAGING_DIR);
    let Ok(entries) = fs::read_dir(&staging) else {
        return;
    };
    for e in entries.flatten() {
        let lock = claims.join(e.file_name()).join("lock");
        let alive = fs::File::open(&lock).is_ok_and(|f| f.try_lock().is_err());
        if !alive {
            let _ = fs::remove_dir_all(e.path());
        }
    }
    let _ = fs::remove_dir(&staging);
}
