//! `tabby edit`: the paper's demonstrate-and-suggest loop in a local web page.
//!
//! A small synchronous HTTP server ([`http`]: a thread per connection reads requests, one
//! consumer answers them) holds one [`Session`] (the model loaded once, its welded meshes,
//! BVHs and region charts kept between requests) and serves a page that draws the model and
//! sends edits of the demonstration. The page computes nothing of the
//! pipeline: every suggestion comes from [`Session::suggest`], the code of `tabby suggest`,
//! and "Apply" runs [`crate::pipeline::run`], the code of `tabby apply`.
//!
//! # Method
//! 1. [`Editor::bind`] loads the model, binds the address (127.0.0.1 on a free port by
//!    default) and draws a random token of 128 bits from the system's random source.
//! 2. [`Editor::serve`] answers one request at a time (an "Apply" holds the others until it
//!    is done), while [`http`] reads every connection's requests as they arrive. Every
//!    request passes [`guard`] first: it must carry the token (the first segment of its
//!    path), its `Host` must name this server, and an `Origin`, when sent, must be this
//!    server's own; else 403. Request bodies are read up to [`EditOptions::max_body`] (413
//!    beyond).
//! 3. The routes ([`api`]) read and write only the model's folder and the `--to-folder`
//!    ([`folders`]): the files they touch are named after the model, never by the request;
//!    a sidecar that is a link leading out of its folder is refused, and side files (SVG
//!    units) that the hints name stay confined to the hints' folder as in a watch folder.
//!
//! # The API
//! All answers are JSON but the page, its scripts and `GET /mesh`. Errors are
//! `{"error": {"kind", "message", "file", "line", "column", "pointer", "hint"}}`: the record
//! `tabby apply --json` prints, with status 400 for bad input, 422 for a result that fails
//! verification, 500 for an environment problem.
//!
//! Every path starts with the token, `/TOKEN/`.
//!
//! | route | answer |
//! | --- | --- |
//! | `GET /` | the page, and its scripts under `/vendor/` and `/editor.js` |
//! | `GET /session` | the model's name, unit and objects, and whether a sidecar exists |
//! | `GET /mesh` | the welded objects in the binary form of [`wire`] |
//! | `GET /hints` | the sidecar's text (404 when there is none) |
//! | `GET /result` | the last "Apply"'s 3MF read back, in the form of [`wire`] (404 before one), objects in the plate's frame |
//! | `POST /suggest` | hints text in, a [`LiveSuggestion`](crate::pipeline::session::LiveSuggestion) out; `?plan` for the plan alone ([`Detail::Plan`](crate::pipeline::session::Detail)), without the geometry that tells the dropped units |
//! | `POST /svg` | an SVG unit's text in, checked as `apply` checks one; kept aside as `part.unit.svg` until saved ([`uploads`]); `{"file"}` out |
//! | `POST /save` | hints text in; written as the sidecar (or into `--to-folder`, with the model), after the uploaded SVG unit they name |
//! | `POST /apply` | hints text in; saved as `/save` does, then applied: the 3MF and report beside the model; the report out |
//!
//! # Errors
//! [`EditError`] for what stops the server from starting: the model, the address, the
//! random source, the folders.

pub mod api;
pub mod folders;
pub mod guard;
pub mod http;
pub mod uploads;
pub mod wire;

use crate::pipeline::session::Session;
use crate::pipeline::{PipelineError, RunOptions};
use folders::Folders;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

/// How the editor's server behaves.
#[derive(Clone, Debug)]
pub struct EditOptions {
    /// The address to listen on. Default: 127.0.0.1 on a free port.
    pub listen: SocketAddr,
    /// A watch folder that "Save" writes the model and its hints into, instead of the
    /// sidecar beside the model. Default: none.
    pub to_folder: Option<PathBuf>,
    /// The largest request body, in bytes. Default: 1 MiB (the hints file limit).
    pub max_body: u64,
}

impl EditOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: EditOptions = EditOptions {
        listen: SocketAddr::new(std::net::IpAddr::V4(std::net::Ipv4Addr::LOCALHOST), 0),
        to_folder: None,
        max_body: crate::io::file::FileLimits::DEFAULT.hints,
    };
}

impl Default for EditOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why the editor cannot start.
#[derive(Debug, thiserror::Error)]
pub enum EditError {
    /// The model cannot be read.
    #[error(transparent)]
    Model(Box<PipelineError>),
    /// The address cannot be bound.
    #[error("cannot listen on {addr}: {message}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
    /// The system's random source cannot be read.
    #[error("cannot read a random token from /dev/urandom: {0}")]
    Random(std::io::Error),
    /// A folder the editor reads or writes is missing or cannot be resolved.
    #[error("{}: {message}", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// A bound editor: its session, folders, token and server.
pub struct Editor {
    session: Session,
    folders: Folders,
    token: String,
    server: http::Server,
    addr: SocketAddr,
    options: EditOptions,
    uploads: uploads::Uploads,
}

impl Editor {
    /// Loads the model at `model` and binds the server.
    ///
    /// # Errors
    /// See [`EditError`].
    pub fn bind(model: &Path, options: &EditOptions) -> Result<Editor, EditError> {
        let folders = Folders::new(model, options.to_folder.as_deref())?;
        let session = Session::open(model, &RunOptions::DEFAULT)
            .map_err(|e| EditError::Model(Box::new(e)))?;
        let token = guard::random_token().map_err(EditError::Random)?;
        let http_options = http::HttpOptions {
            max_body: options.max_body,
            ..http::HttpOptions::DEFAULT
        };
        let server =
            http::Server::bind(options.listen, http_options).map_err(|e| EditError::Bind {
                addr: options.listen,
                message: e.to_string(),
            })?;
        let addr = server.addr();
        Ok(Editor {
            session,
            uploads: uploads::Uploads::new(&folders),
            folders,
            token,
            server,
            addr,
            options: options.clone(),
        })
    }

    /// The address the server listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL, with the token.
    pub fn url(&self) -> String {
        let host = if self.addr.ip().is_unspecified() {
            SocketAddr::new(std::net::Ipv4Addr::LOCALHOST.into(), self.addr.port())
        } else {
            self.addr
        };
        format!("http://{host}/{}/", self.token)
    }

    /// Whether the server listens beyond this machine (then anyone who can reach it and
    /// learns the token can edit).
    pub fn is_exposed(&self) -> bool {
        !self.addr.ip().is_loopback()
    }

    /// Answers requests until the process ends.
    pub fn serve(mut self) {
        let guard = guard::Guard {
            token: &self.token,
            addr: self.addr,
        };
        for exchange in self.server.incoming() {
            let context = api::Context {
                session: &mut self.session,
                folders: &self.folders,
                uploads: &mut self.uploads,
                max_body: self.options.max_body,
                token: &self.token,
            };
            let response = api::answer(&exchange.request, &guard, context);
            exchange.respond(response);
        }
    }
}
