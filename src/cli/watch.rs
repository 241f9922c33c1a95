//! `tabby watch IN [--out OUT]`: the watch-folder daemon (see `tabby::watch`).
//!
//! Each job runs as a child process of this executable (`tabby apply … --json --quiet`).
//! SIGINT or SIGTERM once drains (running jobs finish, nothing new starts); a second one
//! stops the jobs at once, removes their unfinished files and puts their inputs back.
//!
//! Exit codes: 0 stopped as asked, or (`--once`) every job done; 1 (`--once`) some job failed
//! (its error file says why); 2 bad usage or a folder that does not exist; 3 an environment
//! problem (inotify limits, permissions, a job left to retry after a full disk).

use super::{CliError, Exit};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Duration;
use tabby::watch::{self, Control, DoneAction, Folders, Runner, WatchOptions};

/// Arguments of `tabby watch`.
#[derive(Args)]
pub struct WatchArgs {
    /// The folder to watch for models (.stl, .obj, .3mf) and their sidecars (NAME.tabby.json).
    input: PathBuf,
    /// Where outputs go: NAME.3mf, NAME.report.json, or NAME.error.json. Default: IN/out.
    #[arg(long, short = 'o', value_name = "OUT")]
    out: Option<PathBuf>,
    /// Seconds a file's size and mtime must hold still before it is taken.
    #[arg(long, value_name = "SECONDS", default_value = "3", value_parser = seconds)]
    settle: Duration,
    /// Seconds an unreadable model that changed more recently waits for the rest of its copy
    /// before it fails (it is tried again whenever it changes).
    #[arg(long, value_name = "SECONDS", default_value = "60", value_parser = seconds)]
    unfinished_wait: Duration,
    /// Seconds a model without a sidecar waits for one before IN/.tabby.json (or an error)
    /// is used.
    #[arg(long, value_name = "SECONDS", default_value = "3", value_parser = seconds)]
    pair_grace: Duration,
    /// Jobs run at once. 0: one per core.
    #[arg(long, short = 'j', value_name = "N", default_value_t = 0)]
    jobs: usize,
    /// Time limit of one job in seconds; 0 for none.
    #[arg(long, value_name = "SECONDS", default_value = "600", value_parser = seconds)]
    time_limit: Duration,
    /// Memory cap of one job in MiB (address space); 0 for none.
    #[arg(long, value_name = "MIB", default_value_t = 8192)]
    memory_limit: u64,
    /// What becomes of a done job's inputs (its model, its sidecar and the SVG or PNG units the sidecar names, unless another sidecar in IN names them too).
    #[arg(long, value_enum, default_value_t = Done::Move)]
    done: Done,
    /// Re-scan every SECONDS instead of using inotify (network shares). Default interval: 1.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "1", value_parser = seconds)]
    poll: Option<Duration>,
    /// Process what is in the folder, wait for the jobs, and exit (for cron and CI).
    #[arg(long)]
    once: bool,
    /// Seconds before a job that failed for an environment reason (full disk) is retried.
    #[arg(long, value_name = "SECONDS", default_value = "60", value_parser = seconds)]
    retry_after: Duration,
    /// Log format on stderr.
    #[arg(long, value_enum, default_value_t = LogFormat::Human)]
    log_format: LogFormat,
    /// Print what the daemons on IN have queued, running, done and failed, and exit.
    #[arg(long)]
    status: bool,
    /// With --status: print it as JSON.
    #[arg(long, requires = "status")]
    json: bool,
}

/// What becomes of done inputs.
#[derive(Clone, Copy, ValueEnum)]
enum Done {
    /// Move them to IN/done/.
    Move,
    /// Leave them in IN (a hash ledger keeps them from being redone).
    Keep,
    /// Delete them.
    Delete,
}

/// The log format.
#[derive(Clone, Copy, ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Human,
    /// One JSON object a line.
    Json,
}

fn seconds(text: &str) -> Result<Duration, String> {
    let s: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number of seconds"))?;
    Duration::try_from_secs_f64(s).map_err(|_| format!("{text:?}: seconds must be 0 or more"))
}

/// The stop requests of this process, raised by the signal thread.
static CONTROL: Control = Control::new();

/// Runs `tabby watch`.
pub fn run(args: &WatchArgs) -> Result<Exit, CliError> {
    if args.status {
        return status(args);
    }
    init_logs(args.log_format);
    let program = std::env::current_exe().map_err(|e| CliError {
        code: Exit::Environment,
        message: format!("cannot find this program to run jobs with: {e}"),
    })?;
    let options = WatchOptions {
        settle: args.settle,
        pair_grace: args.pair_grace,
        workers: args.jobs,
        time_limit: (!args.time_limit.is_zero()).then_some(args.time_limit),
        memory_limit: (args.memory_limit > 0).then(|| args.memory_limit.saturating_mul(1 << 20)),
        done: match args.done {
            Done::Move => DoneAction::Move,
            Done::Keep => DoneAction::Keep,
            Done::Delete => DoneAction::Delete,
        },
        poll: args.poll.map(|p| p.max(Duration::from_millis(50))),
        once: args.once,
        retry_after: args.retry_after,
        unfinished_wait: args.unfinished_wait,
        ..WatchOptions::DEFAULT
    };
    listen_for_signals()?;
    let folders = Folders::new(&args.input, args.out.clone());
    let summary =
        watch::run(&folders, &Runner::new(program), &options, &CONTROL).map_err(watch_failure)?;
    Ok(if !args.once {
        Exit::Ok
    } else if summary.retrying > 0 {
        Exit::Environment
    } else if summary.failed > 0 {
        Exit::Failed
    } else {
        Exit::Ok
    })
}

fn watch_failure(e: watch::WatchError) -> CliError {
    CliError {
        code: if e.is_environment() {
            Exit::Environment
        } else {
            Exit::BadInput
        },
        message: e.to_string(),
    }
}

fn status(args: &WatchArgs) -> Result<Exit, CliError> {
    let status = watch::read_status(&args.input).map_err(watch_failure)?;
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&status).unwrap_or_default()
        );
    } else {
        super::out::text(&status.to_string());
    }
    Ok(Exit::Ok)
}

/// SIGINT and SIGTERM raise the stop counter: once drains, twice aborts.
fn listen_for_signals() -> Result<(), CliError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals =
        signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(|e| CliError {
            code: Exit::Environment,
            message: format!("cannot listen for signals: {e}"),
        })?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            for signal in signals.forever() {
                CONTROL.stop();
                tracing::info!(signal, "stop requested");
            }
        })
        .map_err(|e| CliError {
            code: Exit::Environment,
            message: format!("cannot start the signal thread: {e}"),
        })?;
    Ok(())
}

fn init_logs(format: LogFormat) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    let _ = match format {
        LogFormat::Human => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}
