//! The watch-folder daemon behind `tabby watch IN [--out OUT]`.
//!
//! A designer (or OpenSCAD, FreeCAD, a slicer) drops `part.stl` and its sidecar
//! `part.tabby.json` into `IN`; the daemon applies the texture and writes `OUT/part.3mf` and
//! `OUT/part.report.json`, or `OUT/part.error.json` when the job fails. It runs unattended,
//! so it must never lose, duplicate or half-write a file.
//!
//! # How a file becomes a job
//! 1. **Noticing.** inotify (through `notify`, with a trailing-edge debounce of
//!    [`WatchOptions::debounce`]) or, with [`WatchOptions::poll`], a plain re-scan wakes the
//!    loop, which lists `IN`. Hidden files (`.x`), editor and download leftovers (`x~`,
//!    `x.tmp`, `x.part`, …) and anything that is not `.stl`, `.obj` or `.3mf` are ignored.
//! 2. **Settling.** A file counts only once its size, mtime and inode have held still for
//!    [`WatchOptions::settle`], judged by this process's own clock (so a network share's
//!    skewed mtimes do not matter). A model whose writer paused for longer, so that it cannot
//!    be read, is put back while it is younger than [`WatchOptions::unfinished_wait`]; it is
//!    taken again when it changes, or when it has not changed for that long, and fails only then.
//! 3. **Pairing.** A settled model takes its settled sidecar (`hints::sidecar_path`). Without
//!    one it waits [`WatchOptions::pair_grace`], then takes the folder default `IN/.tabby.json`,
//!    or fails with an error file that says what is missing.
//! 4. **Claiming.** A job is claimed when a worker is free: a claim folder
//!    `IN/.tabby-watch/claims/c-…` is made, its `lock` file is locked (`flock`, which the kernel
//!    releases when the process dies, however it dies), and the model is renamed into it. The
//!    rename is atomic, so of two daemons only one gets the file. A claim whose lock is free
//!    but which still holds a model belonged to a dead daemon, and is taken over.
//! 5. **Running.** The job runs as a child process, `tabby apply MODEL --hints H -o … --report
//!    … --json --quiet`, under a time limit (a kill) and a memory cap (`RLIMIT_AS`), and dies
//!    with the daemon (`PR_SET_PDEATHSIG`). A panic or runaway job cannot take the daemon down.
//! 6. **Output.** The child writes into a hidden staging folder in `OUT`; the daemon then
//!    renames the report and, last, the 3MF into place, so a 3MF's presence means the job is
//!    done. A failure writes only `OUT/NAME.error.json` (and removes an older output of that
//!    name); the inputs move to `IN/failed/`. Done inputs move to `IN/done/`, stay, or are
//!    deleted ([`DoneAction`]); the side files a sidecar names (SVG and PNG units, found in
//!    `IN` beside it) go with them unless another sidecar in `IN` still names them
//!    (`watch::sides`). A ledger of content hashes (`IN/.tabby-watch/ledger/`) makes a
//!    job whose output exists and whose inputs did not change a no-op.
//! 7. **Trouble.** An environment failure (a full disk, no permission) puts the model back and
//!    retries it after [`WatchOptions::retry_after`]. A crash mid-job leaves a claim that the
//!    next start takes over and redoes. [`Control::stop`] once drains (running jobs finish);
//!    twice kills the children, removes their staging files and puts their inputs back.
//!
//! The daemon writes its status to `IN/.tabby-watch/daemons/ID.status.json`;
//! [`read_status`] gathers those of the live daemons.
//!
//! # Complexity
//! Each wake-up lists `IN` once: O(files in `IN`) system calls, plus one `stat` per file. A job
//! reads its inputs once to hash them (SHA-256).
//!
//! # Preconditions
//! `IN` and `OUT` are on filesystems with atomic `rename` and working `flock` (local
//! filesystems, and NFS, where Linux maps `flock` to byte-range locks). `OUT` must not be `IN`.
//! Linux: the memory cap and the parent-death signal use Linux system calls.
//!
//! # Errors
//! [`run`] returns a [`WatchError`] only for problems with the folders or the watcher; a job's
//! failure is its error file, never an error of the daemon.

mod claim;
mod daemon;
mod events;
mod files;
mod job;
mod ledger;
mod sides;
mod status;

pub use daemon::run;
pub use status::{DaemonStatus, FolderStatus, Recent, Running, read_status};

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The daemon's private folder inside `IN`.
pub const STATE_DIR: &str = ".tabby-watch";
/// The folder-wide default hints file inside `IN`.
pub const FOLDER_HINTS: &str = ".tabby.json";
/// The hidden folder of `OUT` where jobs write before their outputs are renamed into place.
pub const STAGING_DIR: &str = ".tabby-staging";

/// What happens to a job's inputs (model and sidecar) once it is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DoneAction {
    /// Move them to `IN/done/`.
    #[default]
    Move,
    /// Leave them in `IN`; the hash ledger keeps them from being redone.
    Keep,
    /// Delete them.
    Delete,
}

/// The daemon's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct WatchOptions {
    /// How long a file's size, mtime and inode must hold still before it is taken.
    /// Default: 3 s, which covers the pauses of a copy over a network share; a writer that
    /// pauses longer is caught by [`WatchOptions::unfinished_wait`].
    pub settle: Duration,
    /// The trailing-edge debounce of file-system events. Default: 100 ms.
    pub debounce: Duration,
    /// How long a model without a sidecar waits for one before the folder default (or an
    /// error) is used. Default: 3 s.
    pub pair_grace: Duration,
    /// How many jobs run at once; 0 means one per available core. Default: 0.
    pub workers: usize,
    /// The time limit of one job, or none. Default: 10 min.
    pub time_limit: Option<Duration>,
    /// The address-space cap of one job in bytes, or none. Default: 8 GiB.
    pub memory_limit: Option<u64>,
    /// What becomes of done inputs. Default: [`DoneAction::Move`].
    pub done: DoneAction,
    /// Re-scan at this interval instead of using inotify (for network shares), or `None` for
    /// inotify. Default: `None`.
    pub poll: Option<Duration>,
    /// Process what is there, wait for the jobs, and return. Default: false.
    pub once: bool,
    /// How long a job that failed for an environment reason (full disk, permissions) waits
    /// before it is tried again. Default: 60 s.
    pub retry_after: Duration,
    /// A model that cannot be read and was modified less than this ago is put back to wait
    /// for the rest of its copy; it is tried again when it changes, or once more when it has
    /// not changed for this long, and only then fails. Default: 60 s.
    pub unfinished_wait: Duration,
}

impl WatchOptions {
    /// The documented defaults.
    pub const DEFAULT: WatchOptions = WatchOptions {
        settle: Duration::from_secs(3),
        debounce: Duration::from_millis(100),
        pair_grace: Duration::from_secs(3),
        workers: 0,
        time_limit: Some(Duration::from_secs(600)),
        memory_limit: Some(8 << 30),
        done: DoneAction::Move,
        poll: None,
        once: false,
        retry_after: Duration::from_secs(60),
        unfinished_wait: Duration::from_secs(60),
    };
}

impl Default for WatchOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The watched folder and where outputs go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Folders {
    /// The watched folder, `IN`.
    pub input: PathBuf,
    /// The output folder, `OUT` (default `IN/out`).
    pub output: PathBuf,
}

impl Folders {
    /// `input`, and `output` or else `input/out`.
    pub fn new(input: impl Into<PathBuf>, output: Option<PathBuf>) -> Folders {
        let input = input.into();
        let output = output.unwrap_or_else(|| input.join("out"));
        Folders { input, output }
    }

    pub(crate) fn state(&self) -> PathBuf {
        self.input.join(STATE_DIR)
    }
}

/// The command that applies a hints file to a model. The daemon appends
/// `apply MODEL --hints HINTS -o OUT.3mf --report OUT.report.json --json --quiet`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Runner {
    /// The program: normally this executable (`std::env::current_exe()`).
    pub program: PathBuf,
    /// Arguments before `apply`.
    pub args: Vec<OsString>,
}

impl Runner {
    /// Runs `program apply …`.
    pub fn new(program: impl Into<PathBuf>) -> Runner {
        Runner {
            program: program.into(),
            args: Vec::new(),
        }
    }
}

/// How a running daemon is asked to stop: once drains, twice aborts. Shared with signal
/// handlers, which call [`Control::stop`] from any thread.
#[derive(Debug, Default)]
pub struct Control {
    requests: AtomicUsize,
}

impl Control {
    /// A control that has not been asked to stop.
    pub const fn new() -> Control {
        Control {
            requests: AtomicUsize::new(0),
        }
    }

    /// Asks the daemon to stop: the first call drains (no new jobs, running ones finish), the
    /// second aborts (children killed, their staging files removed, their inputs put back).
    pub fn stop(&self) {
        self.requests.fetch_add(1, Ordering::SeqCst);
    }

    /// The counter that [`Control::stop`] raises, for signal handlers that can only store.
    pub fn requests(&self) -> &AtomicUsize {
        &self.requests
    }

    pub(crate) fn level(&self) -> usize {
        self.requests.load(Ordering::SeqCst)
    }
}

/// What a run of the daemon did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Jobs done: a 3MF and its report written.
    pub done: usize,
    /// Jobs failed: an error file written, inputs in `IN/failed/`.
    pub failed: usize,
    /// Jobs whose output already existed for the same inputs.
    pub skipped: usize,
    /// Jobs put back to be retried (environment failures).
    pub retrying: usize,
    /// Whether the run ended by an abort (a second stop request).
    pub aborted: bool,
}

/// A problem with the folders or the watcher (never with a job: that is its error file).
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    /// A folder could not be made or read.
    #[error("{}: {source}", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// `IN` is not a folder.
    #[error("{}: not a folder", path.display())]
    NotAFolder {
        /// The path given.
        path: PathBuf,
    },
    /// `OUT` is `IN`, so outputs would be taken as inputs.
    #[error("{}: the output folder must not be the watched folder", path.display())]
    OutputIsInput {
        /// The folder.
        path: PathBuf,
    },
    /// inotify's limit on watches or instances is reached.
    #[error(
        "{}: the inotify limit is reached ({what}); raise it with `sysctl fs.inotify.{what}=524288` \
         (and in /etc/sysctl.d/ to keep it), or watch with --poll",
        path.display()
    )]
    WatchLimit {
        /// The folder.
        path: PathBuf,
        /// `max_user_watches` or `max_user_instances`.
        what: &'static str,
    },
    /// The watcher failed otherwise.
    #[error("{}: cannot watch: {message}; try --poll", path.display())]
    Watcher {
        /// The folder.
        path: PathBuf,
        /// What notify said.
        message: String,
    },
}

impl WatchError {
    /// Whether the error is the environment's (exit code 3) rather than the user's (2).
    pub fn is_environment(&self) -> bool {
        match self {
            WatchError::Folder { source, .. } => source.kind() != std::io::ErrorKind::NotFound,
            WatchError::NotAFolder { .. } | WatchError::OutputIsInput { .. } => false,
            WatchError::WatchLimit { .. } | WatchError::Watcher { .. } => true,
        }
    }
}

pub(crate) fn folder_error(path: &Path) -> impl FnOnce(std::io::Error) -> WatchError + '_ {
    move |source| WatchError::Folder {
        path: path.to_owned(),
        source,
    }
}
