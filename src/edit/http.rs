//! The editor's HTTP/1.1 server: a thread per connection that reads requests, and one
//! consumer (the editor's session) that answers them one at a time.
//!
//! # Why not a pooled server
//! A browser opens up to six connections to a page's host and keeps them open between
//! requests (keep-alive), and a page made of ES modules sends its imports over several of
//! them at once. A server whose worker pool hands connections to idle threads must never let
//! a connection wait for a worker while every worker sits on an idle keep-alive connection:
//! such a connection's request is never read, and the page's load never ends. (tiny_http
//! 0.12, which this server replaces, counts idle workers before a woken worker has taken its
//! task, so two connections accepted together can both be queued for one worker; with four
//! workers held by Chromium's idle connections the fifth connection's request was never read,
//! and headless Chromium's page load stalled in about half the runs.) Here every accepted
//! connection gets its own thread at once, so each request is read when it arrives.
//!
//! # Method
//! 1. [`Server::bind`] binds the listener and starts the accept thread.
//! 2. The accept thread starts one reader thread per connection, up to
//!    [`HttpOptions::max_connections`] at once (beyond that the connection is answered 503
//!    and closed).
//! 3. A reader thread reads a request's head (the request line and headers, at most
//!    [`HttpOptions::max_head`] bytes) and its body (by `Content-Length`, at most
//!    [`HttpOptions::max_body`] bytes; a larger body is not read, and the request carries
//!    [`Body::TooLarge`] for the consumer to refuse), hands it to the consumer with a channel
//!    for the answer, waits for the answer and writes it with its `Content-Length`.
//! 4. The connection stays open for the next request unless the client asked to close it
//!    (`Connection: close`, or HTTP/1.0), the body was not read, or it stays idle longer
//!    than [`HttpOptions::idle_timeout`].
//!
//! Requests with a chunked body are refused (501): browsers send `fetch` bodies of text with
//! a length. There is no pipelining beyond what keep-alive implies: a connection's next
//! request is read after its previous answer is written.
//!
//! # References
//! RFC 9112 (HTTP/1.1: message syntax, `Content-Length`, persistence); RFC 9110 (status codes).
//!
//! # Complexity
//! One thread and one buffer of at most `max_head + max_body` bytes per open connection.
//!
//! # Errors
//! [`Server::bind`] fails as [`std::net::TcpListener::bind`] does. A malformed request is
//! answered 400 (431 for a head over the limit, 501 for a chunked body) and its connection
//! closed; a client that goes away is nobody's failure.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How the server reads requests.
#[derive(Clone, Copy, Debug)]
pub struct HttpOptions {
    /// The largest request head (request line and headers), in bytes. Default: 16 KiB.
    pub max_head: usize,
    /// The largest request body read, in bytes. Default: 1 MiB.
    pub max_body: u64,
    /// How long a connection may wait for its next request (or a request for its next
    /// bytes) before it is closed. Default: 30 s.
    pub idle_timeout: Duration,
    /// The most connections open at once. Default: 64.
    pub max_connections: usize,
}

impl HttpOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: HttpOptions = HttpOptions {
        max_head: 16 << 10,
        max_body: 1 << 20,
        idle_timeout: Duration::from_secs(30),
        max_connections: 64,
    };
}

impl Default for HttpOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A request's body.
#[derive(Debug)]
pub enum Body {
    /// The body as sent (empty when there is none).
    Read(Vec<u8>),
    /// A body longer than [`HttpOptions::max_body`], left unread.
    TooLarge {
        /// The length the request declared.
        declared: u64,
    },
}

/// One request, as read from its connection.
#[derive(Debug)]
pub struct Request {
    /// The method, as sent (`GET`, `POST`, ...).
    pub method: String,
    /// The request target: the path and the query.
    pub target: String,
    /// The headers in the order sent, names as sent.
    pub headers: Vec<(String, String)>,
    /// The body.
    pub body: Body,
    /// Whether the client keeps the connection open after this request (HTTP/1.1 unless it
    /// sends `Connection: close`; HTTP/1.0 only with `Connection: keep-alive`).
    pub keep_alive: bool,
}

impl Request {
    /// The first header named `name` (compared without case).
    pub fn header(&self, name: &str) -> Option<&str> {
        (self.headers.iter())
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

/// An answer.
#[derive(Debug)]
pub struct Response {
    /// The status code.
    pub status: u16,
    /// Headers besides `Content-Length` and `Connection`, which the server writes.
    pub headers: Vec<(&'static str, String)>,
    /// The body.
    pub body: Vec<u8>,
}

/// A request waiting for its answer.
pub struct Exchange {
    /// The request.
    pub request: Request,
    answer: mpsc::SyncSender<Response>,
}

impl Exchange {
    /// Sends the answer to the request's connection (a client that went away is ignored).
    pub fn respond(self, response: Response) {
        let _ = self.answer.send(response);
    }
}

/// A bound server: its address and the requests it reads.
pub struct Server {
    addr: SocketAddr,
    requests: mpsc::Receiver<Exchange>,
}

impl Server {
    /// Binds `addr` and starts accepting connections.
    ///
    /// # Errors
    /// As [`TcpListener::bind`].
    pub fn bind(addr: SocketAddr, options: HttpOptions) -> std::io::Result<Server> {
        let listener = TcpListener::bind(addr)?;
        let addr = listener.local_addr()?;
        let (sender, requests) = mpsc::channel();
        std::thread::Builder::new()
            .name("edit-accept".into())
            .spawn(move || accept_loop(&listener, &sender, options))?;
        Ok(Server { addr, requests })
    }

    /// The address bound (with the port chosen when `addr` asked for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The requests, in the order their reading finished; blocks for the next.
    pub fn incoming(&self) -> impl Iterator<Item = Exchange> + '_ {
        self.requests.iter()
    }
}

/// Accepts connections and starts a reader thread for each.
fn accept_loop(listener: &TcpListener, sender: &mpsc::Sender<Exchange>, options: HttpOptions) {
    let open = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        // A connection that failed between the handshake and accept is the client's.
        let Ok(stream) = stream else { continue };
        if open.load(Ordering::Acquire) >= options.max_connections {
            let mut stream = stream;
            let busy = plain(503, "too many connections to the editor at once");
            let _ = write_response(&mut stream, &busy, false);
            continue;
        }
        open.fetch_add(1, Ordering::AcqRel);
        let (open_here, sender) = (open.clone(), sender.clone());
        let started = std::thread::Builder::new()
            .name("edit-connection".into())
            .spawn(move || {
                serve_connection(stream, &sender, options);
                open_here.fetch_sub(1, Ordering::AcqRel);
            });
        if started.is_err() {
            // No thread to read it: the connection closes as it is dropped.
            open.fetch_sub(1, Ordering::AcqRel);
        }
    }
}

/// A short plain-text answer from the server itself.
fn plain(status: u16, text: &str) -> Response {
    Response {
        status,
        headers: vec![("Content-Type", "text/plain; charset=utf-8".into())],
        body: text.as_bytes().to_vec(),
    }
}

/// Reads requests from one connection until it closes, handing each to the consumer.
fn serve_connection(stream: TcpStream, sender: &mpsc::Sender<Exchange>, options: HttpOptions) {
    let _ = stream.set_nodelay(true);
    if (stream.set_read_timeout(Some(options.idle_timeout)))
        .and_then(|()| stream.set_write_timeout(Some(options.idle_timeout)))
        .is_err()
    {
        return;
    }
    let Ok(mut writer) = stream.try_clone() else {
        return;
    };
    let mut reader = BufReader::new(stream);
    loop {
        let request = match read_request(&mut reader, &options) {
            Ok(Some(request)) => request,
            // Closed, idle too long, or gone.
            Ok(None) | Err(Malformed::Io) => return,
            Err(Malformed::Request { status, message }) => {
                let _ = write_response(&mut writer, &plain(status, &message), false);
                close(&mut reader, MALFORMED_DRAIN);
                return;
            }
        };
        let unread = match request.body {
            Body::TooLarge { declared } => Some(declared),
            Body::Read(_) => None,
        };
        let keep_alive = unread.is_none() && request.keep_alive;
        let (answer, answered) = mpsc::sync_channel(1);
        if sender.send(Exchange { request, answer }).is_err() {
            return;
        }
        let Ok(response) = answered.recv() else {
            return;
        };
        if write_response(&mut writer, &response, keep_alive).is_err() || !keep_alive {
            close(&mut reader, unread.unwrap_or(0));
            return;
        }
    }
}

/// How much of a malformed request's rest is read and discarded before its connection
/// closes.
const MALFORMED_DRAIN: u64 = 64 << 10;

/// Ends the connection after its last answer: stops writing, then reads and discards up to
/// `unread` bytes the client may still send (a refused body, the rest of a malformed head;
/// at most 16 MiB, waiting at most 2 s for each read), so that closing does not reset the
/// connection before the client has read the answer.
fn close(reader: &mut BufReader<TcpStream>, unread: u64) {
    let stream = reader.get_ref();
    let _ = stream.shutdown(Shutdown::Write);
    if unread > 0
        && stream
            .set_read_timeout(Some(Duration::from_secs(2)))
            .is_ok()
    {
        let _ = std::io::copy(&mut reader.take(unread.min(16 << 20)), &mut std::io::sink());
    }
}

/// What is wrong with a request.
enum Malformed {
    /// The connection failed or timed out mid-request: nobody to answer.
    Io,
    /// A request the server answers with `status` and closes.
    Request { status: u16, message: String },
}

impl Malformed {
    fn bad(message: impl Into<String>) -> Malformed {
        Malformed::Request {
            status: 400,
            message: message.into(),
        }
    }
}

/// Reads one request; `None` when the connection closes (or stays idle) before one starts.
fn read_request(
    reader: &mut BufReader<TcpStream>,
    options: &HttpOptions,
) -> Result<Option<Request>, Malformed> {
    let mut budget = options.max_head;
    let Some(line) = read_request_line(reader, &mut budget)? else {
        return Ok(None);
    };
    let mut request = Request {
        method: line.method,
        target: line.target,
        headers: read_headers(reader, &mut budget)?,
        body: Body::Read(Vec::new()),
        keep_alive: false,
    };
    request.body = read_body(reader, &request, options.max_body)?;
    let connection = request.header("Connection").unwrap_or_default();
    let says = |token: &str| (connection.split(',')).any(|t| t.trim().eq_ignore_ascii_case(token));
    request.keep_alive = if line.version == "HTTP/1.0" {
        says("keep-alive")
    } else {
        !says("close")
    };
    Ok(Some(request))
}

/// A request's first line.
struct RequestLine {
    method: String,
    target: String,
    version: String,
}

/// Reads the request line, after any empty lines (RFC 9112 §2.2); `None` when the connection
/// closes (or stays idle) before it.
fn read_request_line(
    reader: &mut BufReader<TcpStream>,
    budget: &mut usize,
) -> Result<Option<RequestLine>, Malformed> {
    let mut first = String::new();
    while first.trim().is_empty() {
        first.clear();
        match read_line(reader, budget, &mut first) {
            Ok(0) | Err(Malformed::Io) => return Ok(None),
            Ok(_) => {}
            Err(e) => return Err(e),
        }
    }
    let mut words = first.split_whitespace();
    let (Some(method), Some(target), Some(version), None) =
        (words.next(), words.next(), words.next(), words.next())
    else {
        return Err(Malformed::bad(format!(
            "not a request line: {:?}",
            first.trim()
        )));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(Malformed::Request {
            status: 505,
            message: format!("{version} is not served: HTTP/1.1 only"),
        });
    }
    Ok(Some(RequestLine {
        method: method.to_owned(),
        target: target.to_owned(),
        version: version.to_owned(),
    }))
}

/// Reads the header lines up to the empty line that ends the head.
fn read_headers(
    reader: &mut BufReader<TcpStream>,
    budget: &mut usize,
) -> Result<Vec<(String, String)>, Malformed> {
    let mut headers = Vec::new();
    loop {
        let mut line = String::new();
        if read_line(reader, budget, &mut line)? == 0 {
            return Err(Malformed::Io);
        }
        let line = line.trim_end_matches(['\r', '\n']);
        if line.is_empty() {
            return Ok(headers);
        }
        let Some((name, value)) = line.split_once(':') else {
            return Err(Malformed::bad(format!("not a header line: {line:?}")));
        };
        headers.push((name.trim().to_owned(), value.trim().to_owned()));
    }
}

/// Reads the body that `request`'s head declares, or notes that it is larger than
/// `max_body` (then it is not read).
fn read_body(
    reader: &mut BufReader<TcpStream>,
    request: &Request,
    max_body: u64,
) -> Result<Body, Malformed> {
    if request.header("Transfer-Encoding").is_some() {
        return Err(Malformed::Request {
            status: 501,
            message: "a chunked request body is not read: send its Content-Length".into(),
        });
    }
    let declared = match request.header("Content-Length") {
        None => 0,
        Some(text) => (text.parse::<u64>())
            .map_err(|_| Malformed::bad(format!("Content-Length {text:?} is not a length")))?,
    };
    if declared > max_body {
        return Ok(Body::TooLarge { declared });
    }
    let mut bytes = Vec::with_capacity(declared as usize);
    if declared > 0 {
        (reader.take(declared))
            .read_to_end(&mut bytes)
            .map_err(|_| Malformed::Io)?;
        if (bytes.len() as u64) < declared {
            return Err(Malformed::Io);
        }
    }
    Ok(Body::Read(bytes))
}

/// Reads one line of the head into `line`, within what is left of the head's `budget`.
fn read_line(
    reader: &mut BufReader<TcpStream>,
    budget: &mut usize,
    line: &mut String,
) -> Result<usize, Malformed> {
    let mut bytes = Vec::new();
    let n = (reader.take(*budget as u64 + 1))
        .read_until(b'\n', &mut bytes)
        .map_err(|_| Malformed::Io)?;
    if n > *budget {
        return Err(Malformed::Request {
            status: 431,
            message: "the request's head is larger than the editor reads".into(),
        });
    }
    *budget -= n;
    let text = String::from_utf8(bytes)
        .map_err(|_| Malformed::bad("the request's head is not UTF-8 text"))?;
    line.push_str(&text);
    Ok(n)
}

/// Writes `response` with its length and whether the connection stays open.
fn write_response(
    stream: &mut TcpStream,
    response: &Response,
    keep_alive: bool,
) -> std::io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Length: {}\r\nConnection: {}\r\n",
        response.status,
        reason(response.status),
        response.body.len(),
        if keep_alive { "keep-alive" } else { "close" },
    );
    for (name, value) in &response.headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    stream.write_all(&response.body)?;
    stream.flush()
}

/// The reason phrase of the statuses the editor answers with.
fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        308 => "Permanent Redirect",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        413 => "Content Too Large",
        422 => "Unprocessable Content",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Status",
    }
}
