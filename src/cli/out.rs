//! Standard output for every command.
//!
//! Output piped into a reader that stops early (`tabby check *.stl | head -1`) is a closed
//! pipe: writing to it fails with `BrokenPipe`, which `println!` would turn into a panic. The
//! reader has what it wanted, so the command ends at once, quietly, with exit code 0. Any other
//! failure to write (a full disk behind a redirection) is an environment error, exit code 3.
//! Outputs are written (atomically) before anything is printed, so ending here loses nothing.

use std::fmt::Arguments;
use std::io::{self, Write};
use tabby::failure::Exit;

/// Writes `text` and a newline to standard output; see the [module documentation](self).
pub fn line(text: Arguments<'_>) {
    let mut out = io::stdout().lock();
    let written = out
        .write_fmt(text)
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    if let Err(e) = written {
        end_on(&e);
    }
}

/// Writes `text` as it is to standard output; see the [module documentation](self).
pub fn text(text: &str) {
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        end_on(&e);
    }
}

/// Ends the process after a failed write to standard output.
fn end_on(e: &io::Error) -> ! {
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(i32::from(Exit::Ok.code()));
    }
    eprintln!("tabby: cannot write to standard output: {e}");
    std::process::exit(i32::from(Exit::Environment.code()));
}
