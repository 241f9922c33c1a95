//! The options that bound what one `apply` or `suggest` run reads and uses: side files
//! confined to the hints file's folder unless `--allow-outside`, the largest model read, and
//! `--memory-limit`.
//!
//! # The memory limit
//! `--memory-limit MIB` sets `RLIMIT_AS` on this process, so that a script can cap a run as
//! the watch daemon caps its jobs. Rust ends a process whose allocation fails with an abort;
//! under a limit, [`Allocator`] ends it instead with one line on stderr that names the limit
//! (a JSON error object with `--json`) and exit code 3. Without a limit it changes nothing.

use super::{CliError, Exit};
use clap::Args;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::OnceLock;
use tabby::io::file::FileLimits;
use tabby::pipeline::RunOptions;

/// Arguments that bound a run.
#[derive(Args, Clone, Copy, Debug)]
pub struct LimitArgs {
    /// Let the hints name side files (SVG units) outside the hints file's folder: absolute
    /// paths, `..` and links that leave it. For your own files; a watch folder never allows it.
    #[arg(long)]
    pub allow_outside: bool,
    /// The largest model file read, in MiB.
    #[arg(long, value_name = "MIB", default_value_t = FileLimits::DEFAULT.model >> 20)]
    pub max_model_size: u64,
    /// Cap this run's memory (address space) at MIB; 0: no cap. A run over it ends with exit
    /// code 3 and a message.
    #[arg(long, value_name = "MIB", default_value_t = 0)]
    pub memory_limit: u64,
}

impl LimitArgs {
    /// `options` with these bounds.
    pub fn options<'a>(&self, options: RunOptions<'a>) -> RunOptions<'a> {
        RunOptions {
            allow_outside: self.allow_outside,
            limits: FileLimits {
                model: self.max_model_size.saturating_mul(1 << 20),
                ..options.limits
            },
            ..options
        }
    }

    /// Sets the memory limit, if one is asked for; `json` chooses how running out is said.
    ///
    /// # Errors
    /// Exit 3 if the system refuses the limit.
    pub fn limit_memory(&self, json: bool) -> Result<(), CliError> {
        if self.memory_limit == 0 {
            return Ok(());
        }
        let text = format!(
            "the run needed more memory than its --memory-limit of {} MiB",
            self.memory_limit
        );
        let hint = "raise --memory-limit, or use a smaller model or fewer units";
        let line = if json {
            serde_json::json!({"error": {"kind": "memory_limit", "message": text, "hint": hint}})
                .to_string()
        } else {
            format!("tabby: {text}\n  hint: {hint}")
        };
        let _ = OUT_OF_MEMORY.set(format!("{line}\n").into_bytes());
        // A thread or a mapping that cannot be had panics rather than failing an allocation.
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let text = info.to_string();
            if [
                "ThreadPoolBuildError",
                "failed to spawn thread",
                "Cannot allocate memory",
            ]
            .iter()
            .any(|s| text.contains(s))
            {
                Allocator::out_of_memory();
            }
            default(info);
        }));
        let bytes = self.memory_limit.saturating_mul(1 << 20) as libc::rlim_t;
        let limit = libc::rlimit {
            rlim_cur: bytes,
            rlim_max: bytes,
        };
        // SAFETY: setrlimit reads a valid struct; it changes only this process's limit.
        if unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) } != 0 {
            return Err(CliError {
                code: Exit::Environment,
                message: format!(
                    "cannot set --memory-limit: {}",
                    std::io::Error::last_os_error()
                ),
            });
        }
        Ok(())
    }
}

/// What to print when memory runs out under a limit; set only when a limit is.
static OUT_OF_MEMORY: OnceLock<Vec<u8>> = OnceLock::new();

/// The system allocator, with a clear end when memory runs out under `--memory-limit`.
pub struct Allocator;

impl Allocator {
    /// Called when the system gives no memory: under a limit, says so and exits 3 without
    /// allocating; otherwise returns, and Rust's own handler aborts as usual.
    fn out_of_memory() {
        if let Some(line) = OUT_OF_MEMORY.get() {
            // SAFETY: writes a live buffer to stderr and ends the process; neither allocates.
            unsafe {
                libc::write(2, line.as_ptr().cast(), line.len());
                libc::_exit(Exit::Environment as i32);
            }
        }
    }
}

// SAFETY: every call is forwarded to `System` unchanged; only a null result is looked at.
unsafe impl GlobalAlloc for Allocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller upholds `alloc`'s contract, which `System` shares.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            Allocator::out_of_memory();
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            Allocator::out_of_memory();
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `alloc`; `ptr` came from this allocator, which is `System`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            Allocator::out_of_memory();
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, which is `System`.
        unsafe { System.dealloc(ptr, layout) }
    }
}
