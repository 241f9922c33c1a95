//! `tabby edit MODEL [--listen ADDR] [--open] [--to-folder DIR]`: the demonstrate-and-suggest
//! page (see `tabby::edit`). Prints the page's URL, with its token, on standard output, and
//! serves until interrupted.

use super::{CliError, Exit};
use clap::Args;
use std::net::SocketAddr;
use std::path::PathBuf;
use tabby::edit::{EditError, EditOptions, Editor};

/// Arguments of `tabby edit`.
#[derive(Args)]
pub struct EditArgs {
    /// The model (.stl, .obj or .3mf). Its sidecar hints (`part.tabby.json`), if any, are
    /// loaded into the page; "Save" writes them there.
    model: PathBuf,
    /// Listen on this address instead of 127.0.0.1 on a free port (e.g. a print server's
    /// `0.0.0.0:8080`). The URL's token is still required.
    #[arg(long, value_name = "ADDR")]
    listen: Option<SocketAddr>,
    /// Open the page in the desktop's browser (`xdg-open`).
    #[arg(long)]
    open: bool,
    /// "Save" drops the model and its hints into this watch folder instead of writing the
    /// sidecar beside the model.
    #[arg(long, value_name = "DIR")]
    to_folder: Option<PathBuf>,
}

/// Runs `tabby edit`.
pub fn run(args: &EditArgs) -> Result<Exit, CliError> {
    let options = EditOptions {
        listen: args.listen.unwrap_or(EditOptions::DEFAULT.listen),
        to_folder: args.to_folder.clone(),
        ..EditOptions::DEFAULT
    };
    let editor = Editor::bind(&args.model, &options).map_err(|e| match &e {
        EditError::Model(p) => super::apply::pipeline_failure(false, p),
        EditError::Random(_) => CliError {
            code: Exit::Environment,
            message: e.to_string(),
        },
        EditError::Bind { .. } | EditError::Folder { .. } => CliError::bad_input(e.to_string()),
    })?;
    let url = editor.url();
    if editor.is_exposed() {
        eprintln!(
            "tabby: warning: listening on {}, beyond this machine: anyone who can reach it and \
             learns the URL's token can read the model and write beside it",
            editor.addr()
        );
    }
    eprintln!(
        "tabby: editing {}; open the URL below (Ctrl-C ends)",
        args.model.display()
    );
    outln!("{url}");
    if args.open
        && let Err(e) = std::process::Command::new("xdg-open").arg(&url).spawn()
    {
        eprintln!("tabby: warning: cannot open a browser (xdg-open: {e}); open the URL yourself");
    }
    editor.serve();
    Ok(Exit::Ok)
}
