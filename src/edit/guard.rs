//! Who may talk to the editor: the token, the `Host` and the `Origin` of every request.
//!
//! The server may share a machine with other users, and a web page from elsewhere may try to
//! reach it through the user's browser. So every request must carry the URL's random token as
//! the first segment of its path (`/TOKEN/mesh`: the page's relative links and its scripts'
//! relative imports keep it), compared in constant time; its `Host` must name this server (a DNS-rebinding page's
//! `Host` names the attacker's domain); and an `Origin`, which browsers send with
//! cross-origin and POST requests, must be this server's own.
//!
//! # Errors
//! [`Refusal`]: which check failed; the server answers 403 with its text.

use std::io::Read;
use std::net::SocketAddr;

/// Why a request is refused.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// No token in the path.
    #[error("the request has no token: open the URL that `tabby edit` printed")]
    NoToken,
    /// A token that is not this server's.
    #[error("the request's token is not this editor's")]
    WrongToken,
    /// A `Host` that does not name this server.
    #[error("the request's Host {0:?} is not this editor's address")]
    ForeignHost(String),
    /// An `Origin` that is not this server's.
    #[error("the request comes from another site ({0:?})")]
    ForeignOrigin(String),
}

/// The checks of one server.
pub struct Guard<'a> {
    /// The token every request must carry.
    pub token: &'a str,
    /// The address the server listens on.
    pub addr: SocketAddr,
}

impl Guard<'_> {
    /// Checks a request's token (the first segment of its path), `Host` and `Origin`.
    ///
    /// # Errors
    /// The first [`Refusal`] that applies.
    pub fn check(
        &self,
        token: Option<&str>,
        host: Option<&str>,
        origin: Option<&str>,
    ) -> Result<(), Refusal> {
        let host = host.unwrap_or_default();
        if !self.is_own_host(host) {
            return Err(Refusal::ForeignHost(host.to_owned()));
        }
        if let Some(origin) = origin
            && origin != format!("http://{host}")
        {
            return Err(Refusal::ForeignOrigin(origin.to_owned()));
        }
        let given = token.filter(|t| !t.is_empty()).ok_or(Refusal::NoToken)?;
        if !same_secret(given.as_bytes(), self.token.as_bytes()) {
            return Err(Refusal::WrongToken);
        }
        Ok(())
    }

    /// Whether `host` (a `Host` header: name or address, and port) names this server: its
    /// port, and a loopback name or address, or the address it listens on; any name when it
    /// listens on every address (`--listen 0.0.0.0:PORT`, where the token alone guards it).
    fn is_own_host(&self, host: &str) -> bool {
        let Some((name, port)) = host.rsplit_once(':') else {
            return false;
        };
        if port.parse::<u16>().ok() != Some(self.addr.port()) {
            return false;
        }
        let name = name.trim_start_matches('[').trim_end_matches(']');
        if name.eq_ignore_ascii_case("localhost") || self.addr.ip().is_unspecified() {
            return true;
        }
        name.parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback() || ip == self.addr.ip())
    }
}

/// Whether two secrets are equal, in a time that does not depend on where they differ.
fn same_secret(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// 128 random bits from `/dev/urandom`, as 32 lowercase hex digits.
///
/// # Errors
/// When the random source cannot be read.
pub fn random_token() -> std::io::Result<String> {
    let mut bytes = [0u8; 16];
    std::fs::File::open("/dev/urandom")?.read_exact(&mut bytes)?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard(addr: &str) -> Guard<'static> {
        Guard {
            token: "0123456789abcdef",
            addr: addr.parse().unwrap(),
        }
    }

    #[test]
    fn only_this_servers_token_host_and_origin_pass() {
        let g = guard("127.0.0.1:8123");
        let token = Some("0123456789abcdef");
        let host = Some("127.0.0.1:8123");
        assert_eq!(g.check(token, host, None), Ok(()));
        assert_eq!(g.check(token, Some("localhost:8123"), None), Ok(()));
        let own = Some("http://127.0.0.1:8123");
        assert_eq!(g.check(token, host, own), Ok(()));
        assert_eq!(g.check(None, host, None), Err(Refusal::NoToken));
        assert_eq!(g.check(Some(""), host, None), Err(Refusal::NoToken));
        assert_eq!(
            g.check(Some("0123456789abcdeX"), host, None),
            Err(Refusal::WrongToken)
        );
        assert_eq!(g.check(Some("0123"), host, None), Err(Refusal::WrongToken));
        assert!(matches!(
            g.check(token, Some("evil.example:8123"), None),
            Err(Refusal::ForeignHost(_))
        ));
        assert!(matches!(
            g.check(token, Some("127.0.0.1:8124"), None),
            Err(Refusal::ForeignHost(_))
        ));
        assert!(matches!(
            g.check(token, None, None),
            Err(Refusal::ForeignHost(_))
        ));
        assert!(matches!(
            g.check(token, host, Some("http://evil.example")),
            Err(Refusal::ForeignOrigin(_))
        ));
    }

    #[test]
    fn a_server_on_every_address_takes_any_host_name_but_still_the_token() {
        let g = guard("0.0.0.0:9000");
        let token = Some("0123456789abcdef");
        assert_eq!(g.check(token, Some("printer.lan:9000"), None), Ok(()));
        assert_eq!(
            g.check(None, Some("printer.lan:9000"), None),
            Err(Refusal::NoToken)
        );
    }

    #[test]
    fn tokens_are_random_and_long() {
        let (a, b) = (random_token().unwrap(), random_token().unwrap());
        assert_eq!(a.len(), 32);
        assert_ne!(a, b);
    }
}
