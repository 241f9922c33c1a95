//! The editor's routes: the page and its scripts, the model, and the suggest, save and apply
//! calls (see the table in [`super`]).
//!
//! One request at a time: [`answer`] checks it ([`super::guard`]), reads its body within the
//! size limit, runs its route and sends the reply. A route's failure is a JSON error record,
//! the one `tabby apply --json` prints for the same error, with an HTTP status from its exit
//! code (400 bad input, 422 failed verification, 500 environment).

use super::folders::Folders;
use super::guard::Guard;
use super::http::{Body, Request, Response};
use super::uploads::{Refusal, Uploads};
use super::wire;
use crate::failure::{ErrorKind, ErrorRecord, Exit};
use crate::hints;
use crate::io::atomic;
use crate::io::file::{self, FileError, FileLimits};
use crate::pipeline::session::{Detail, Session};
use crate::pipeline::{self, PipelineError, RunOptions};
use serde::Serialize;
use std::path::Path;

/// The page.
const INDEX_HTML: &str = include_str!("web/index.html");
/// The page's script.
const EDITOR_JS: &str = include_str!("web/editor.js");
/// The page's brush (painted regions).
const PAINT_JS: &str = include_str!("web/paint.js");
/// The page's reader of the binary mesh.
const WIRE_JS: &str = include_str!("web/wire.js");
/// The page's reader and drawing of binary suggestions.
const SUGGESTION_JS: &str = include_str!("web/suggestion.js");
/// The page's model, bed and applied result.
const VIEW_JS: &str = include_str!("web/view.js");
/// The page's rotate and scale handles.
const HANDLES_JS: &str = include_str!("web/handles.js");
/// The page's unit shapes and SVG upload.
const SHAPE_JS: &str = include_str!("web/shape.js");
/// three.js, as the pinned package builds it (see `web/vendor/MANIFEST`).
const THREE_MODULE: &str = include_str!("web/vendor/three.module.min.js");
const THREE_CORE: &str = include_str!("web/vendor/three.core.min.js");
const ORBIT_CONTROLS: &str = include_str!("web/vendor/OrbitControls.js");

/// The static files, by path after the token.
const STATIC: &[(&str, &str, &str)] = &[
    ("", "text/html; charset=utf-8", INDEX_HTML),
    ("editor.js", "text/javascript; charset=utf-8", EDITOR_JS),
    ("paint.js", "text/javascript; charset=utf-8", PAINT_JS),
    ("wire.js", "text/javascript; charset=utf-8", WIRE_JS),
    ("shape.js", "text/javascript; charset=utf-8", SHAPE_JS),
    (
        "suggestion.js",
        "text/javascript; charset=utf-8",
        SUGGESTION_JS,
    ),
    ("handles.js", "text/javascript; charset=utf-8", HANDLES_JS),
    ("view.js", "text/javascript; charset=utf-8", VIEW_JS),
    (
        "vendor/three.module.min.js",
        "text/javascript; charset=utf-8",
        THREE_MODULE,
    ),
    (
        "vendor/three.core.min.js",
        "text/javascript; charset=utf-8",
        THREE_CORE,
    ),
    (
        "vendor/OrbitControls.js",
        "text/javascript; charset=utf-8",
        ORBIT_CONTROLS,
    ),
];

/// What a route needs.
pub struct Context<'a> {
    /// The loaded model.
    pub session: &'a mut Session,
    /// Where it may read and write.
    pub folders: &'a Folders,
    /// The uploaded SVG unit.
    pub uploads: &'a mut Uploads,
    /// The largest request body.
    pub max_body: u64,
    /// The token, for redirecting `/TOKEN` to `/TOKEN/`.
    pub token: &'a str,
}

/// A reply.
struct Reply {
    status: u16,
    content_type: &'static str,
    body: Vec<u8>,
    /// A `Server-Timing` header: where the server's time went.
    timing: Option<String>,
}

impl Reply {
    fn json(value: &impl Serialize) -> Reply {
        Reply {
            status: 200,
            content_type: "application/json",
            body: serde_json::to_vec(value).expect("replies serialize"),
            timing: None,
        }
    }
}

/// A refused or failed request: its status and error record.
struct Failure {
    status: u16,
    record: Box<ErrorRecord>,
}

impl Failure {
    fn usage(status: u16, message: impl Into<String>) -> Failure {
        Failure {
            status,
            record: Box::new(ErrorRecord::new(ErrorKind::Usage, message)),
        }
    }

    fn pipeline(e: &PipelineError) -> Failure {
        Failure {
            status: status_of(e.exit()),
            record: Box::new(e.record()),
        }
    }

    fn file(e: &FileError) -> Failure {
        let (status, kind) = match e {
            FileError::Outside { .. } => (403, ErrorKind::Usage),
            _ => (500, ErrorKind::Environment),
        };
        Failure {
            status,
            record: Box::new(ErrorRecord::new(kind, e.to_string())),
        }
    }

    fn wire(e: &wire::WireError) -> Failure {
        Failure {
            status: 500,
            record: Box::new(ErrorRecord::new(ErrorKind::Encode, e.to_string())),
        }
    }

    fn refused(r: Refusal) -> Failure {
        Failure {
            status: r.status,
            record: r.record,
        }
    }

    fn io(path: &Path, e: &std::io::Error) -> Failure {
        Failure {
            status: 500,
            record: Box::new(ErrorRecord::new(
                ErrorKind::Environment,
                format!("{}: {e}", path.display()),
            )),
        }
    }
}

/// The HTTP status of an exit code.
fn status_of(exit: Exit) -> u16 {
    match exit {
        Exit::Ok => 200,
        Exit::Failed => 422,
        Exit::BadInput => 400,
        Exit::Environment => 500,
    }
}

/// Checks, routes and answers one request.
pub fn answer(request: &Request, guard: &Guard, context: Context) -> Response {
    let url = request.target.as_str();
    let path = url.split(['?', '#']).next().unwrap_or_default();
    let (token, rest) = match path.trim_start_matches('/').split_once('/') {
        Some((token, rest)) => (Some(token), Some(rest)),
        None => (Some(path.trim_start_matches('/')), None),
    };
    let reply = match guard.check(token, request.header("Host"), request.header("Origin")) {
        Err(refusal) => Err(Failure::usage(403, refusal.to_string())),
        Ok(()) => match rest {
            None => Ok(Reply {
                status: 308,
                content_type: "text/plain",
                body: format!("/{}/", context.token).into_bytes(),
                timing: None,
            }),
            Some(rest) => {
                let query = url.split_once('?').map_or("", |(_, q)| q);
                route(request, rest, query, context)
            }
        },
    };
    let (status, content_type, body, timing) = match reply {
        Ok(r) => (r.status, r.content_type, r.body, r.timing),
        Err(f) => (
            f.status,
            "application/json",
            serde_json::to_vec(&serde_json::json!({ "error": f.record }))
                .expect("records serialize"),
            None,
        ),
    };
    let mut headers: Vec<(&'static str, String)> = [
        ("Content-Type", content_type),
        ("Cache-Control", "no-store"),
        ("Referrer-Policy", "no-referrer"),
        ("X-Content-Type-Options", "nosniff"),
        ("X-Frame-Options", "DENY"),
        (
            "Content-Security-Policy",
            "default-src 'self'; script-src 'self' 'unsafe-inline'; style-src 'self' 'unsafe-inline'; img-src 'self' data:",
        ),
    ]
    .map(|(name, value)| (name, value.to_owned()))
    .into();
    if let Some(timing) = timing {
        headers.push(("Server-Timing", timing));
    }
    if status == 308 {
        headers.push(("Location", String::from_utf8_lossy(&body).into_owned()));
    }
    Response {
        status,
        headers,
        body,
    }
}

/// Runs the route `rest` (the path after the token).
fn route(request: &Request, rest: &str, query: &str, c: Context) -> Result<Reply, Failure> {
    let method = request.method.as_str();
    if let Some((_, content_type, text)) = STATIC.iter().find(|(p, _, _)| *p == rest) {
        return match method {
            "GET" => Ok(Reply {
                status: 200,
                content_type,
                body: text.as_bytes().to_vec(),
                timing: None,
            }),
            _ => Err(Failure::usage(405, format!("/{rest} is read with GET"))),
        };
    }
    match (rest, method) {
        ("session", "GET") => Ok(session_info(c.session, c.folders)),
        ("mesh", "GET") => Ok(Reply {
            status: 200,
            content_type: "application/octet-stream",
            body: wire::encode(c.session.objects()).map_err(|e| Failure::wire(&e))?,
            timing: None,
        }),
        ("hints", "GET") => read_hints(c.folders),
        ("result", "GET") => read_result(c.folders),
        ("suggest", "POST") => suggest(request, query, c),
        ("save", "POST") => {
            let text = body(request, c.max_body)?;
            let written = save(c.folders, c.uploads, &text)?;
            Ok(Reply::json(&serde_json::json!({ "written": written })))
        }
        ("apply", "POST") => {
            let text = body(request, c.max_body)?;
            apply(c.folders, c.uploads, &text)
        }
        ("svg", "POST") => {
            let text = body(request, c.max_body)?;
            let tolerance = RunOptions::DEFAULT.tolerance_mm;
            (c.uploads.add(c.folders, text.as_bytes(), tolerance)).map_err(Failure::refused)?;
            Ok(Reply::json(
                &serde_json::json!({ "file": c.uploads.file_name() }),
            ))
        }
        ("session" | "mesh" | "hints" | "result" | "suggest" | "save" | "apply" | "svg", _) => {
            Err(Failure::usage(405, format!("/{rest}: wrong method")))
        }
        _ => Err(Failure::usage(404, format!("/{rest}: no such page"))),
    }
}

/// `POST /suggest`: the suggestion for the hints in the body, the plan alone with `plan` in
/// the query, as JSON, or with `wire` in [`wire::suggestion`]'s binary form (`have=D1,D2`
/// names the regions the page holds). `Server-Timing` says how long the suggestion and its
/// encoding took.
fn suggest(request: &Request, query: &str, c: Context) -> Result<Reply, Failure> {
    let text = body(request, c.max_body)?;
    let flags: Vec<&str> = query.split('&').collect();
    let detail = if flags.contains(&"plan") {
        Detail::Plan
    } else {
        Detail::Geometry
    };
    let hints_path = (c.uploads.hints_path(c.folders, &text))
        .unwrap_or_else(|| c.session.hints_path().to_owned());
    let live = (c.session).suggest_as(&text, &hints_path, detail, &RunOptions::DEFAULT);
    let live = live.map_err(|e| Failure::pipeline(&e))?;
    let started = std::time::Instant::now();
    let mut reply = if flags.contains(&"wire") {
        let have: Vec<&str> = (flags.iter())
            .filter_map(|f| f.strip_prefix("have="))
            .flat_map(|list| list.split(','))
            .collect();
        Reply {
            status: 200,
            content_type: "application/octet-stream",
            body: wire::suggestion::encode(&live, &have).map_err(|e| Failure::wire(&e))?,
            timing: None,
        }
    } else {
        Reply::json(&live)
    };
    reply.timing = Some(format!(
        "suggest;dur={:.1}, encode;dur={:.1}",
        1e3 * live.seconds,
        1e3 * started.elapsed().as_secs_f64()
    ));
    Ok(reply)
}

/// A request's body as text (the server read it if it was within the limit).
fn body(request: &Request, limit: u64) -> Result<String, Failure> {
    match &request.body {
        Body::TooLarge { declared } => Err(Failure::usage(
            413,
            format!("the request ({declared} bytes) is larger than {limit} bytes"),
        )),
        Body::Read(bytes) => String::from_utf8(bytes.clone())
            .map_err(|_| Failure::usage(400, "the request is not UTF-8 text")),
    }
}

/// What the page needs to know about the model.
fn session_info(session: &Session, folders: &Folders) -> Reply {
    let objects: Vec<_> = (session.objects())
        .map(|o| serde_json::json!({ "label": o.label, "triangles": o.mesh.triangles.len() }))
        .collect();
    Reply::json(&serde_json::json!({
        "model": folders.model.file_name().map(|n| n.to_string_lossy()),
        "unit_mm": session.model_unit_mm(),
        "objects": objects,
        "sidecar": folders.sidecar().exists(),
        "to_folder": folders.to_folder.is_some(),
    }))
}

/// The sidecar's text.
fn read_hints(folders: &Folders) -> Result<Reply, Failure> {
    let sidecar = Folders::inside(&folders.model_folder, &folders.sidecar())
        .map_err(|e| Failure::file(&e))?;
    if !sidecar.exists() {
        return Err(Failure::usage(404, "the model has no sidecar hints yet"));
    }
    let text = hints::read_text(&sidecar, FileLimits::DEFAULT.hints)
        .map_err(|e| Failure::pipeline(&e.into()))?;
    Ok(Reply {
        status: 200,
        content_type: "application/json",
        body: text.into_bytes(),
        timing: None,
    })
}

/// The output of "Apply" (`part.textured.3mf` beside the model), read back through the
/// library's reader, in the binary form of [`wire`]: the objects as the plate holds them.
fn read_result(folders: &Folders) -> Result<Reply, Failure> {
    let output = Folders::inside(&folders.model_folder, &output_of(folders))
        .map_err(|e| Failure::file(&e))?;
    if !output.exists() {
        return Err(Failure::usage(404, "nothing applied yet"));
    }
    let model = crate::io::read_path(&output).map_err(|e| Failure::pipeline(&e.into()))?;
    let labels: Vec<String> = (model.objects.iter().enumerate())
        .map(|(i, o)| o.name.clone().unwrap_or_else(|| format!("#{}", i + 1)))
        .collect();
    let shown = (model.objects.iter().zip(&labels)).map(|(o, label)| {
        crate::pipeline::session::ShownObject {
            label,
            mesh: &o.mesh,
            placement: glam::DAffine3::IDENTITY,
        }
    });
    Ok(Reply {
        status: 200,
        content_type: "application/octet-stream",
        body: wire::encode(shown).map_err(|e| Failure::wire(&e))?,
        timing: None,
    })
}

/// Where "Apply" writes: `part.textured.3mf` beside the model, as `tabby apply` does.
fn output_of(folders: &Folders) -> std::path::PathBuf {
    folders.model.with_extension("textured.3mf")
}

/// Writes `path` (a file in `folder`) whole or not at all.
fn write_in(folder: &Path, path: &Path, bytes: &[u8]) -> Result<std::path::PathBuf, Failure> {
    let path = Folders::inside(folder, path).map_err(|e| Failure::file(&e))?;
    atomic::write(&path, bytes).map_err(|e| Failure::io(&path, &e))?;
    Ok(path)
}

/// Checks the hints `text` and writes it as the sidecar, or with `--to-folder` into that
/// folder followed by a copy of the model (the watch daemon pairs them); an uploaded SVG unit
/// they name goes first. Returns the paths written.
fn save(folders: &Folders, uploads: &mut Uploads, text: &str) -> Result<Vec<String>, Failure> {
    let sidecar = folders.sidecar();
    hints::parse(text, &sidecar).map_err(|e| Failure::pipeline(&e.into()))?;
    let folder = folders.to_folder.as_ref().unwrap_or(&folders.model_folder);
    let unit = (uploads.write_for(folders, folder, text)).map_err(Failure::refused)?;
    let mut written: Vec<String> = unit.iter().map(|p| p.display().to_string()).collect();
    let Some(dir) = &folders.to_folder else {
        let hints_written = write_in(&folders.model_folder, &sidecar, text.as_bytes())?;
        written.push(hints_written.display().to_string());
        return Ok(written);
    };
    let stem = folders.stem();
    let model_name = folders.model.file_name().unwrap_or_default();
    let model = file::read_regular(&folders.model, FileLimits::DEFAULT.model, "a model")
        .map_err(|e| Failure::file(&e))?;
    let hints_written = write_in(
        dir,
        &dir.join(format!("{stem}.tabby.json")),
        text.as_bytes(),
    )?;
    let model_written = write_in(dir, &dir.join(model_name), &model)?;
    written.extend([hints_written, model_written].map(|p| p.display().to_string()));
    Ok(written)
}

/// Saves the hints (and the uploaded SVG unit they name) beside the model, and applies them
/// as `tabby apply` does:
/// the report, then the 3MF, beside the model, each atomically (a report is removed again if
/// the 3MF cannot be written).
fn apply(folders: &Folders, uploads: &mut Uploads, text: &str) -> Result<Reply, Failure> {
    let sidecar = folders.sidecar();
    hints::parse(text, &sidecar).map_err(|e| Failure::pipeline(&e.into()))?;
    (uploads.write_for(folders, &folders.model_folder, text)).map_err(Failure::refused)?;
    write_in(&folders.model_folder, &sidecar, text.as_bytes())?;
    let outcome = pipeline::run(&folders.model, &sidecar, &RunOptions::DEFAULT)
        .map_err(|e| Failure::pipeline(&e))?;
    let output = output_of(folders);
    let report_path = output.with_extension("report.json");
    let report = serde_json::to_vec_pretty(&outcome.report).expect("reports serialize");
    write_in(&folders.model_folder, &report_path, &report)?;
    if let Err(e) = write_in(&folders.model_folder, &output, &outcome.model) {
        let _ = std::fs::remove_file(&report_path);
        return Err(e);
    }
    Ok(Reply::json(&serde_json::json!({
        "output": output.display().to_string(),
        "report_file": report_path.display().to_string(),
        "report": outcome.report,
    })))
}
