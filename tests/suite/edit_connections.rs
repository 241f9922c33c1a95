//! `tabby edit`'s HTTP server under a browser's way of connecting: several connections kept
//! open between requests (keep-alive), new ones opened while those sit idle, requests in a row
//! on one connection, and a client that closes. Named after what broke: with tiny_http's
//! worker pool, a connection accepted while the workers sat on idle keep-alive connections
//! could wait forever for its request to be read, and headless Chromium's page load stalled.
//!
//! A read that waits longer than a minute fails the test (a stall, not a slow answer).

use crate::common::editor::EditorProcess;
use crate::common::root;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// A kept-alive connection to the editor.
struct Connection {
    reader: BufReader<TcpStream>,
    host: String,
    token: String,
}

/// One answer: its status, headers (names in lower case) and body.
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        (self.headers.iter())
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

impl Connection {
    fn open(editor: &EditorProcess) -> Connection {
        let stream = TcpStream::connect(editor.addr).expect("connect to the editor");
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        Connection {
            reader: BufReader::new(stream),
            host: editor.addr.to_string(),
            token: editor.token.clone(),
        }
    }

    /// Sends `GET /TOKEN/route` without waiting for the answer.
    fn send_get(&mut self, route: &str) {
        let head = format!(
            "GET /{}/{route} HTTP/1.1\r\nHost: {}\r\nConnection: keep-alive\r\n\r\n",
            self.token, self.host
        );
        self.reader.get_mut().write_all(head.as_bytes()).unwrap();
    }

    /// Reads one answer, by its `Content-Length`.
    fn read_answer(&mut self) -> Answer {
        let mut status_line = String::new();
        (self.reader.read_line(&mut status_line))
            .unwrap_or_else(|e| panic!("no answer (a stalled connection?): {e}"));
        let status = (status_line.split_whitespace().nth(1))
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("not a status line: {status_line:?}"));
        let mut headers = Vec::new();
        loop {
            let mut line = String::new();
            self.reader.read_line(&mut line).unwrap();
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            let (k, v) = line.split_once(':').expect("a header line");
            headers.push((k.trim().to_ascii_lowercase(), v.trim().to_owned()));
        }
        let length: usize = (headers.iter())
            .find(|(k, _)| k == "content-length")
            .map(|(_, v)| v.parse().expect("a length"))
            .expect("every answer has a Content-Length");
        let mut body = vec![0; length];
        self.reader.read_exact(&mut body).unwrap();
        Answer {
            status,
            headers,
            body,
        }
    }

    fn get(&mut self, route: &str) -> Answer {
        self.send_get(route);
        self.read_answer()
    }
}

#[test]
fn new_connections_are_answered_while_others_sit_idle_kept_alive() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("grip.stl");
    std::fs::copy(root().join("examples/grip/grip.stl"), &model).unwrap();
    let editor = EditorProcess::start(&model, &[], &dir.path().join("edit-stderr.txt"));

    // Three connections used once and then left open and idle, as a browser keeps them...
    let mut idle: Vec<Connection> = (0..3).map(|_| Connection::open(&editor)).collect();
    for c in &mut idle {
        let a = c.get("session");
        assert_eq!(a.status, 200);
        assert_eq!(a.header("connection"), Some("keep-alive"));
    }
    // ...then bursts of new ones opened at once, each sending before any answer is read (a
    // page's module imports): every one is answered, with the file it asked for.
    let pages = ["editor.js", "paint.js", "wire.js", "shape.js"];
    for _ in 0..10 {
        let mut fresh: Vec<Connection> = (0..4).map(|_| Connection::open(&editor)).collect();
        for (c, page) in fresh.iter_mut().zip(pages) {
            c.send_get(page);
        }
        for (c, page) in fresh.iter_mut().zip(pages) {
            let a = c.read_answer();
            assert_eq!(a.status, 200, "{page}");
            assert_eq!(
                a.header("content-type"),
                Some("text/javascript; charset=utf-8")
            );
            let expected = std::fs::read(root().join("src/edit/web").join(page)).unwrap();
            assert_eq!(a.body, expected, "{page}");
        }
    }
    // The idle ones still answer, several requests in a row each (the mesh is binary, and
    // long: its length must be right for the next answer to be read).
    for c in &mut idle {
        let mesh = c.get("mesh");
        assert_eq!(mesh.status, 200);
        assert!(mesh.body.starts_with(b"TABBYMSH"));
        assert_eq!(c.get("session").status, 200);
        assert_eq!(c.get("no-such-page").status, 404);
    }
    // A client that asks to close gets `Connection: close` and then the end of the stream.
    let mut closing = Connection::open(&editor);
    let head = format!(
        "GET /{}/session HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
        editor.token, editor.addr
    );
    closing.reader.get_mut().write_all(head.as_bytes()).unwrap();
    let a = closing.read_answer();
    assert_eq!(a.status, 200);
    assert_eq!(a.header("connection"), Some("close"));
    let mut rest = Vec::new();
    closing.reader.read_to_end(&mut rest).unwrap();
    assert!(rest.is_empty());
}

#[test]
fn malformed_requests_are_answered_and_closed() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("grip.stl");
    std::fs::copy(root().join("examples/grip/grip.stl"), &model).unwrap();
    let editor = EditorProcess::start(&model, &[], &dir.path().join("edit-stderr.txt"));
    let huge_header = format!("X-Long: {}\r\n", "a".repeat(20_000));
    let chunked = "Transfer-Encoding: chunked\r\n";
    for (extra, status) in [
        (huge_header.as_str(), 431),
        (chunked, 501),
        ("Content-Length: many\r\n", 400),
        ("no colon here\r\n", 400),
    ] {
        let mut c = Connection::open(&editor);
        let head = format!(
            "POST /{}/suggest HTTP/1.1\r\nHost: {}\r\n{extra}\r\n",
            editor.token, editor.addr
        );
        // A server that refuses early may close before the whole head is sent.
        let _ = c.reader.get_mut().write_all(head.as_bytes());
        let a = c.read_answer();
        assert_eq!(a.status, status, "{extra:.40}");
        assert_eq!(a.header("connection"), Some("close"), "{extra:.40}");
    }
    // The server still answers.
    assert_eq!(Connection::open(&editor).get("session").status, 200);
}
