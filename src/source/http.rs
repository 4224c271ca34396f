//! The team's web server, over HTTP with `ureq`.
//!
//! Requests have connect and read timeouts. Connection refused, resets and
//! 5xx answers are retried a bounded number of times with backoff; nothing
//! else is. Bodies are read up to [`MAX_FILE_BYTES`].

use std::io::Read;
use std::time::Duration;

use super::layout::{DataSource, MAX_FILE_BYTES};
use crate::error::Error;

/// How many times a request is tried in all.
const ATTEMPTS: u32 = 3;

/// Fetches files from a web server such as `http://localhost:80`.
#[derive(Clone, Debug)]
pub struct HttpSource {
    base: String,
    agent: ureq::Agent,
    backoff: Duration,
}

impl HttpSource {
    /// A source for `base` (e.g. `http://localhost:8080`), with the default
    /// timeouts: 5 s to connect, 10 s per read.
    pub fn new(base: &str) -> HttpSource {
        HttpSource::with_timeouts(base, Duration::from_secs(5), Duration::from_secs(10))
    }

    /// A source with explicit connect and read timeouts.
    pub fn with_timeouts(base: &str, connect: Duration, read: Duration) -> HttpSource {
        let agent = ureq::AgentBuilder::new()
            .timeout_connect(connect)
            .timeout_read(read)
            .timeout_write(read)
            .redirects(0)
            .build();
        HttpSource {
            base: base.trim_end_matches('/').to_string(),
            agent,
            backoff: Duration::from_millis(200),
        }
    }

    fn once(&self, url: &str) -> Result<Vec<u8>, (bool, String)> {
        match self.agent.get(url).call() {
            Ok(response) => {
                let declared: Option<u64> =
                    response.header("Content-Length").and_then(|v| v.parse().ok());
                if declared.is_some_and(|n| n > MAX_FILE_BYTES) {
                    return Err((false, format!("larger than the {MAX_FILE_BYTES}-byte limit")));
                }
                let mut bytes = Vec::new();
                response
                    .into_reader()
                    .take(MAX_FILE_BYTES + 1)
                    .read_to_end(&mut bytes)
                    .map_err(|e| (is_transient_io(&e), format!("truncated body ({e})")))?;
                if bytes.len() as u64 > MAX_FILE_BYTES {
                    return Err((false, format!("larger than the {MAX_FILE_BYTES}-byte limit")));
                }
                if declared.is_some_and(|n| n != bytes.len() as u64) {
                    return Err((true, "truncated body".into()));
                }
                Ok(bytes)
            }
            Err(ureq::Error::Status(404, _)) => Err((false, "not found (HTTP 404)".into())),
            Err(ureq::Error::Status(code, _)) => Err((code >= 500, format!("HTTP {code}"))),
            Err(ureq::Error::Transport(t)) => {
                let text = t.to_string();
                let refused = text.contains("Connection refused") || text.contains("refused");
                let reset = text.contains("reset") || text.contains("closed");
                let reason = if refused {
                    "connection refused (is the server running?)".to_string()
                } else if text.contains("timed out") || text.contains("Timeout") {
                    "timed out".to_string()
                } else {
                    text
                };
                Err((refused || reset, reason))
            }
        }
    }
}

fn is_transient_io(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::ConnectionReset
            | std::io::ErrorKind::ConnectionAborted
            | std::io::ErrorKind::UnexpectedEof
    )
}

impl DataSource for HttpSource {
    fn locate(&self, path: &str) -> String {
        format!("{}/{}", self.base, path)
    }

    fn fetch(&self, path: &str) -> Result<Vec<u8>, Error> {
        let url = self.locate(path);
        let mut wait = self.backoff;
        let mut attempt = 1;
        loop {
            match self.once(&url) {
                Ok(bytes) => return Ok(bytes),
                Err((transient, reason)) if !transient || attempt >= ATTEMPTS => {
                    let reason = if attempt > 1 {
                        format!("{reason} (after {attempt} attempts)")
                    } else {
                        reason
                    };
                    return Err(Error::Fetch { location: url, reason });
                }
                Err(_) => {
                    std::thread::sleep(wait);
                    wait *= 2;
                    attempt += 1;
                }
            }
        }
    }
}
