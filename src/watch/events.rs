//! File-system events: a notify watcher on the watched folder with a trailing-edge debounce,
//! whose every batch of events wakes the daemon's loop for a scan; and notify's errors turned
//! into [`WatchError`], with advice when inotify's limits are reached.
//!
//! # Errors
//! [`start_watcher`] fails with [`WatchError::WatchLimit`] (inotify's watch or instance limit)
//! or [`WatchError::Watcher`].

use super::WatchError;
use super::daemon::Msg;
use notify_debouncer_full::{Debouncer, RecommendedCache};
use std::path::Path;
use std::sync::mpsc::Sender;
use std::time::Duration;

/// Watches `input` (not its subfolders) and sends [`Msg::Fs`] after each debounced batch.
pub(super) fn start_watcher(
    input: &Path,
    debounce: Duration,
    tx: Sender<Msg>,
) -> Result<Debouncer<notify::RecommendedWatcher, RecommendedCache>, WatchError> {
    use notify::RecursiveMode;
    use notify_debouncer_full::{DebounceEventResult, new_debouncer};
    let handler = move |result: DebounceEventResult| {
        if let Err(errors) = &result {
            for e in errors {
                tracing::warn!("watcher: {e}");
            }
        }
        let _ = tx.send(Msg::Fs);
    };
    let mut debouncer =
        new_debouncer(debounce, None, handler).map_err(|e| watch_error(input, e))?;
    debouncer
        .watch(input, RecursiveMode::NonRecursive)
        .map_err(|e| watch_error(input, e))?;
    Ok(debouncer)
}

/// Turns notify's error into ours, with advice for inotify's limits.
fn watch_error(path: &Path, e: notify::Error) -> WatchError {
    let os = match &e.kind {
        notify::ErrorKind::MaxFilesWatch => Some(libc::ENOSPC),
        notify::ErrorKind::Io(io) => io.raw_os_error(),
        _ => None,
    };
    match os {
        Some(libc::ENOSPC) => WatchError::WatchLimit {
            path: path.to_owned(),
            what: "max_user_watches",
        },
        Some(libc::EMFILE) => WatchError::WatchLimit {
            path: path.to_owned(),
            what: "max_user_instances",
        },
        _ => WatchError::Watcher {
            path: path.to_owned(),
            message: e.to_string(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inotify_limits_explain_the_sysctl() {
        let e = watch_error(
            Path::new("/in"),
            notify::Error::new(notify::ErrorKind::MaxFilesWatch),
        );
        let text = e.to_string();
        assert!(text.contains("fs.inotify.max_user_watches"), "{text}");
        assert!(e.is_environment());
        let io = std::io::Error::from_raw_os_error(libc::EMFILE);
        let e = watch_error(Path::new("/in"), notify::Error::io(io));
        assert!(e.to_string().contains("max_user_instances"));
    }
}
