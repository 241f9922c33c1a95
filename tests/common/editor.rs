//! A `tabby edit` server run for a test, and a minimal HTTP/1.1 client over std's
//! `TcpStream` to talk to it (loopback only).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::{Child, Stdio};

/// A running `tabby edit`, ended when dropped.
pub struct EditorProcess {
    child: Child,
    /// The URL it printed, with the token: `http://ADDR/TOKEN/`.
    pub url: String,
    /// Its address.
    pub addr: SocketAddr,
    /// Its token.
    pub token: String,
    /// The file its standard error goes to.
    pub stderr: std::path::PathBuf,
}

impl EditorProcess {
    /// Starts `tabby edit MODEL ARGS...` and waits for its URL; its standard error goes to
    /// `stderr`.
    pub fn start(model: &Path, args: &[&str], stderr: &Path) -> EditorProcess {
        let mut child = super::tabby()
            .arg("edit")
            .arg(model)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(stderr).expect("create the stderr file"))
            .spawn()
            .expect("start tabby edit");
        let mut line = String::new();
        let stdout = child.stdout.take().expect("stdout is piped");
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("read the URL");
        let url = line.trim().to_owned();
        let rest = url.strip_prefix("http://").unwrap_or_else(|| {
            let _ = child.kill();
            panic!(
                "tabby edit printed {url:?}; stderr: {}",
                std::fs::read_to_string(stderr).unwrap_or_default()
            )
        });
        let (addr, token) = rest.split_once('/').expect("the URL has a path");
        EditorProcess {
            addr: addr.parse().expect("the URL's address"),
            token: token.trim_end_matches('/').to_owned(),
            url,
            child,
            stderr: stderr.to_owned(),
        }
    }

    /// `GET /TOKEN/route`.
    pub fn get(&self, route: &str) -> Reply {
        self.send("GET", &format!("/{}/{route}", self.token), &[], b"")
    }

    /// `POST /TOKEN/route` with `body`.
    pub fn post(&self, route: &str, body: &[u8]) -> Reply {
        self.send("POST", &format!("/{}/{route}", self.token), &[], body)
    }

    /// A request with the server's own `Host` unless `headers` name one.
    pub fn send(&self, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
        let host = self.addr.to_string();
        let mut all: Vec<(&str, &str)> = headers.to_vec();
        if !headers.iter().any(|(k, _)| k.eq_ignore_ascii_case("host")) {
            all.push(("Host", &host));
        }
        request(self.addr, method, path, &all, body)
    }
}

impl Drop for EditorProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An HTTP reply.
pub struct Reply {
    /// Its status code.
    pub status: u16,
    /// Its body.
    pub body: Vec<u8>,
}

impl Reply {
    /// The body's first 2000 characters, for messages.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body)
            .chars()
            .take(2000)
            .collect()
    }

    /// The body as JSON.
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&self.body)))
    }
}

/// One HTTP/1.1 request with `Connection: close`; the reply is read to the end.
pub fn request(
    addr: SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> Reply {
    let mut stream = TcpStream::connect(addr).expect("connect to the editor");
    let mut head = format!("{method} {path} HTTP/1.1\r\nConnection: close\r\n");
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str(&format!("Content-Length: {}\r\n\r\n", body.len()));
    stream.write_all(head.as_bytes()).expect("send the head");
    // A server that refuses early may close before the whole body is sent.
    let _ = stream.write_all(body);
    let mut bytes = Vec::new();
    let _ = stream.read_to_end(&mut bytes);
    let split = (bytes.windows(4))
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no reply head in {:?}", String::from_utf8_lossy(&bytes)));
    let head = String::from_utf8_lossy(&bytes[..split]).into_owned();
    let status = (head.split_whitespace().nth(1))
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no status in {head:?}"));
    let body = &bytes[split + 4..];
    let chunked = head
        .lines()
        .any(|l| l.to_ascii_lowercase().replace(' ', "") == "transfer-encoding:chunked");
    Reply {
        status,
        body: if chunked {
            unchunk(body)
        } else {
            body.to_vec()
        },
    }
}

/// The body of a `Transfer-Encoding: chunked` reply.
fn unchunk(mut bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let line_end = (bytes.windows(2))
            .position(|w| w == b"\r\n")
            .expect("a chunk size line");
        let size_text = String::from_utf8_lossy(&bytes[..line_end]);
        let size_text = size_text.split(';').next().unwrap_or_default().trim();
        let size = usize::from_str_radix(size_text, 16).expect("a hexadecimal chunk size");
        bytes = &bytes[line_end + 2..];
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&bytes[..size]);
        bytes = &bytes[size + 2..];
    }
}
