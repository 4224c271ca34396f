//! `aqmaps serve`: a small, read-only HTTP server for the data layout of
//! the team's web server (`maps/…`, `words/…`, `buildings/…`).
//!
//! It owns the listening socket, a tokio runtime on one background thread,
//! the HTTP handling (hyper for the protocol, axum for routing and
//! middleware, tower-http for streaming files and request timeouts), the
//! mapping of request paths to files, and the access log. It serves either
//! a directory ([`ServeRoot::Dir`]) or the built-in sample world
//! ([`ServeRoot::Sample`], byte-identical to what `--sample` flies, from
//! [`SampleSource::file`]).
//!
//! It does not parse the files it serves, does not parse the command line
//! (the CLI builds a [`ServeConfig`]), and has no HTTP client side (that is
//! `source::HttpSource`).
//!
//! Safety rules, all enforced before any file is touched:
//! - only `GET` and `HEAD` (others get 405 with `Allow: GET, HEAD`);
//! - a path longer than [`MAX_PATH_BYTES`], a backslash, an empty segment
//!   (`//etc`), a percent-decoded segment that is not UTF-8 or holds anything
//!   but letters, digits, `-`, `_` and `.` (so no encoded `/`, `\` or NUL), a
//!   segment `.`/`..` or any segment starting with `.` give 400;
//! - in a directory root the file is canonicalized (resolving symlinks) and
//!   must still lie below the canonical root, be a regular file and be at
//!   most [`MAX_FILE_BYTES`], else 404. Files are streamed, not loaded.
//!   (The root itself is trusted: someone who can swap symlinks inside it
//!   between the check and the open is not defended against.)
//!
//! Slow clients: request headers must arrive within
//! [`ServeConfig::header_timeout`] (this also closes idle keep-alive
//! connections), at most [`ServeConfig::max_connections`] connections are
//! served at once (further ones wait in the kernel's accept queue), every
//! response must be ready within [`REQUEST_TIMEOUT`], and a connection is
//! asked to close after [`MAX_CONNECTION_LIFE`] and dropped if it has not
//! finished [`DRAIN_TIME`] later (bounding slow readers).

use std::io;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{header, HeaderValue, Method, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::sync::{oneshot, watch, Semaphore};
use tower::ServiceExt;

use crate::error::Error;
use crate::source::{SampleSource, MAX_FILE_BYTES};

/// The longest request path (in bytes, still percent-encoded) that is
/// looked at; longer ones get 400.
pub const MAX_PATH_BYTES: usize = 1024;

/// The default port (the team's old server's).
pub const DEFAULT_PORT: u16 = 80;

/// The default bound on connections served at once.
pub const DEFAULT_MAX_CONNECTIONS: usize = 256;

/// The default time a client has to send a request's headers.
pub const DEFAULT_HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// The time a response may take to be ready (not counting the body
/// transfer); past it the client gets 408.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(30);

/// After this long a connection is asked to close once its current request
/// is answered.
pub const MAX_CONNECTION_LIFE: Duration = Duration::from_secs(120);

/// How long a connection that was asked to close (at shutdown or at the end
/// of its life) may take to finish before it is dropped.
pub const DRAIN_TIME: Duration = Duration::from_secs(5);

/// What the server serves.
#[derive(Clone, Debug)]
pub enum ServeRoot {
    /// The files below a directory with the web server's layout.
    Dir(PathBuf),
    /// The built-in sample world, generated on request.
    Sample,
}

/// How to run the server.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// What to serve.
    pub root: ServeRoot,
    /// The address to listen on (127.0.0.1 by default).
    pub bind: IpAddr,
    /// The port; 0 picks a free one (see [`Server::addr`]).
    pub port: u16,
    /// How many connections are served at once; further connections wait.
    pub max_connections: usize,
    /// How long a client may take to send a request's headers, and how long
    /// an idle keep-alive connection is kept.
    pub header_timeout: Duration,
    /// Whether to print one access-log line per request on stderr.
    pub log: bool,
}

impl ServeConfig {
    /// The defaults for `root`: 127.0.0.1, port 80, 256 connections, a 10 s
    /// header timeout, logging on.
    pub fn new(root: ServeRoot) -> ServeConfig {
        ServeConfig {
            root,
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: DEFAULT_PORT,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            header_timeout: DEFAULT_HEADER_TIMEOUT,
            log: true,
        }
    }
}

/// A running server. Dropping it shuts it down like [`Server::shutdown`].
#[derive(Debug)]
pub struct Server {
    addr: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// Where files come from, shared by all requests.
#[derive(Clone)]
enum Content {
    /// The canonical root directory.
    Dir(Arc<PathBuf>),
    Sample(Arc<SampleSource>),
}

impl Server {
    /// Binds the socket (port 0 = a free port), starts serving on a
    /// background thread and returns at once.
    ///
    /// Errors are [`Error::Usage`]: a root that is not a directory, a port
    /// that cannot be bound (with a hint to use `--port`), no connections
    /// allowed.
    pub fn start(config: ServeConfig) -> Result<Server, Error> {
        if config.max_connections == 0 {
            return Err(Error::Usage("the server must allow at least one connection".into()));
        }
        let content = match &config.root {
            ServeRoot::Sample => Content::Sample(Arc::new(SampleSource::new())),
            ServeRoot::Dir(dir) => Content::Dir(Arc::new(canonical_root(dir)?)),
        };
        let addr = SocketAddr::new(config.bind, config.port);
        let listener = std::net::TcpListener::bind(addr).map_err(|e| bind_error(addr, &e))?;
        let addr = listener.local_addr().map_err(|e| bind_error(addr, &e))?;
        listener.set_nonblocking(true).map_err(|e| bind_error(addr, &e))?;
        let workers = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(2, 4));
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(workers)
            .thread_name("aqmaps-serve-worker")
            .enable_all()
            .build()
            .map_err(|e| Error::Usage(format!("cannot start the server: {e}")))?;
        let (stop, stopped) = oneshot::channel();
        let app = router(content, config.log);
        let thread = std::thread::Builder::new()
            .name("aqmaps-serve".into())
            .spawn(move || {
                runtime.block_on(run(listener, app, config, stopped));
                runtime.shutdown_timeout(Duration::from_secs(1));
            })
            .map_err(|e| Error::Usage(format!("cannot start the server: {e}")))?;
        Ok(Server { addr, stop: Some(stop), thread: Some(thread) })
    }

    /// The address the server listens on (with the real port when 0 was
    /// asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops accepting, lets open connections finish their current request
    /// (for at most [`DRAIN_TIME`]) and joins the server thread.
    pub fn shutdown(self) {
        drop(self);
    }

    /// Blocks for as long as the server runs (for the CLI: forever).
    pub fn wait(mut self) {
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn canonical_root(dir: &Path) -> Result<PathBuf, Error> {
    let fail = |reason: String| Error::Usage(format!("cannot serve {}: {reason}", dir.display()));
    let canonical = std::fs::canonicalize(dir).map_err(|e| {
        if e.kind() == io::ErrorKind::NotFound {
            fail("no such directory".into())
        } else {
            fail(e.to_string())
        }
    })?;
    if !canonical.is_dir() {
        return Err(fail("not a directory".into()));
    }
    Ok(canonical)
}

/// The error for a socket that cannot be bound, with a hint for the user.
fn bind_error(addr: SocketAddr, e: &io::Error) -> Error {
    let message = match e.kind() {
        io::ErrorKind::PermissionDenied => {
            format!("cannot bind {addr}: permission denied; try --port 8080 or --port 0")
        }
        io::ErrorKind::AddrInUse => format!(
            "cannot bind {addr}: address already in use; try another --port, or --port 0 for a \
             free one"
        ),
        io::ErrorKind::AddrNotAvailable => {
            format!("cannot bind {addr}: no such address on this machine; check --bind")
        }
        _ => format!("cannot bind {addr}: {e}; try --port 8080 or --port 0"),
    };
    Error::Usage(message)
}

fn router(content: Content, log: bool) -> Router {
    let app = Router::new().fallback(handle).with_state(content).layer(
        tower_http::timeout::TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            REQUEST_TIMEOUT,
        ),
    );
    if log {
        app.layer(axum::middleware::from_fn(access_log))
    } else {
        app
    }
}

/// The accept loop: one task per connection, at most `max_connections` at
/// once, until `stopped` fires; then a bounded drain.
async fn run(
    listener: std::net::TcpListener,
    app: Router,
    config: ServeConfig,
    mut stopped: oneshot::Receiver<()>,
) {
    let listener = match tokio::net::TcpListener::from_std(listener) {
        Ok(listener) => listener,
        Err(e) => {
            eprintln!("aqmaps serve: cannot listen: {e}");
            return;
        }
    };
    let max_connections =
        config.max_connections.clamp(1, u32::MAX as usize).min(Semaphore::MAX_PERMITS);
    let permits = Arc::new(Semaphore::new(max_connections));
    let (closing, closing_rx) = watch::channel(false);
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new()).header_read_timeout(config.header_timeout);
    loop {
        let permit = tokio::select! {
            _ = &mut stopped => break,
            permit = permits.clone().acquire_owned() => match permit {
                Ok(permit) => permit,
                Err(_) => break,
            },
        };
        let stream = tokio::select! {
            _ = &mut stopped => break,
            accepted = listener.accept() => match accepted {
                Ok((stream, _peer)) => stream,
                Err(e) => {
                    // Out of file descriptors and the like: back off a little.
                    if config.log {
                        eprintln!("{} accept failed: {e}", now_rfc3339());
                    }
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
        };
        let _ = stream.set_nodelay(true);
        let connection =
            http.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()));
        let mut closing_rx = closing_rx.clone();
        tokio::spawn(async move {
            let _permit = permit;
            tokio::pin!(connection);
            tokio::select! {
                _ = connection.as_mut() => return,
                _ = closing_rx.wait_for(|closing| *closing) => {}
                _ = tokio::time::sleep(MAX_CONNECTION_LIFE) => {}
            }
            connection.as_mut().graceful_shutdown();
            let _ = tokio::time::timeout(DRAIN_TIME, connection).await;
        });
    }
    drop(listener);
    let _ = closing.send(true);
    // Every connection holds a permit: having them all back means all are done.
    let all = u32::try_from(max_connections).unwrap_or(u32::MAX);
    let _ =
        tokio::time::timeout(DRAIN_TIME + Duration::from_secs(1), permits.acquire_many(all)).await;
}

/// Why a request path is refused before any file is looked at.
#[derive(Debug, PartialEq, Eq)]
enum Refusal {
    /// 400: the path is malformed or tries to leave the root.
    BadRequest,
    /// 404: a well-formed path that names no file (for example `/`).
    NotFound,
}

/// The segments of a request path (as sent, percent-encoded), checked so
/// that joining them below a root cannot leave it.
fn safe_segments(raw: &str) -> Result<Vec<String>, Refusal> {
    if raw.len() > MAX_PATH_BYTES || raw.contains('\\') {
        return Err(Refusal::BadRequest);
    }
    let Some(rest) = raw.strip_prefix('/') else {
        return Err(Refusal::BadRequest);
    };
    if rest.is_empty() {
        return Err(Refusal::NotFound);
    }
    rest.split('/')
        .map(|segment| {
            let decoded = percent_encoding::percent_decode_str(segment)
                .decode_utf8()
                .map_err(|_| Refusal::BadRequest)?;
            let allowed = |c: char| c.is_alphanumeric() || c == '-' || c == '_' || c == '.';
            if decoded.is_empty() || decoded.starts_with('.') || !decoded.chars().all(allowed) {
                return Err(Refusal::BadRequest);
            }
            Ok(decoded.into_owned())
        })
        .collect()
}

/// The Content-Type for a file name.
fn content_type(name: &str) -> &'static str {
    if name.ends_with(".geojson") {
        "application/geo+json"
    } else if name.ends_with(".json") {
        "application/json"
    } else {
        "application/octet-stream"
    }
}

fn plain(status: StatusCode, text: &'static str) -> Response {
    (status, [(header::CONTENT_TYPE, "text/plain; charset=utf-8")], text).into_response()
}

fn not_found() -> Response {
    plain(StatusCode::NOT_FOUND, "not found\n")
}

async fn handle(State(content): State<Content>, request: Request) -> Response {
    if request.method() != Method::GET && request.method() != Method::HEAD {
        let mut response = plain(StatusCode::METHOD_NOT_ALLOWED, "method not allowed\n");
        response.headers_mut().insert(header::ALLOW, HeaderValue::from_static("GET, HEAD"));
        return response;
    }
    let segments = match safe_segments(request.uri().path()) {
        Ok(segments) => segments,
        Err(Refusal::BadRequest) => return plain(StatusCode::BAD_REQUEST, "bad request\n"),
        Err(Refusal::NotFound) => return not_found(),
    };
    let mime = content_type(segments.last().map_or("", String::as_str));
    match content {
        Content::Sample(sample) => match sample.file(&segments.join("/")) {
            Some(bytes) => {
                let length = bytes.len();
                let body = if request.method() == Method::HEAD {
                    Body::empty()
                } else {
                    Body::from(bytes)
                };
                let mut response = Response::new(body);
                let headers = response.headers_mut();
                headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
                headers.insert(header::CONTENT_LENGTH, HeaderValue::from(length));
                response
            }
            None => not_found(),
        },
        Content::Dir(root) => {
            let mut path = PathBuf::from(root.as_path());
            path.extend(&segments);
            let Ok(canonical) = tokio::fs::canonicalize(&path).await else {
                return not_found();
            };
            if !canonical.starts_with(root.as_path()) {
                return not_found();
            }
            match tokio::fs::metadata(&canonical).await {
                Ok(meta) if meta.is_file() && meta.len() <= MAX_FILE_BYTES => {}
                _ => return not_found(),
            }
            let mime: mime::Mime = mime.parse().expect("the content types are valid");
            let service = tower_http::services::ServeFile::new_with_mime(&canonical, &mime);
            match service.oneshot(request).await {
                Ok(response) => response.map(Body::new),
                Err(never) => match never {},
            }
        }
    }
}

/// The current time as RFC 3339 in UTC with milliseconds.
fn now_rfc3339() -> String {
    chrono::DateTime::<chrono::Utc>::from(SystemTime::now())
        .to_rfc3339_opts(chrono::SecondsFormat::Millis, true)
}

/// One access-log line (without the newline).
fn log_line(
    time: &str,
    method: &Method,
    path: &str,
    status: StatusCode,
    bytes: Option<u64>,
    elapsed: Duration,
) -> String {
    const SHOWN: usize = 200;
    let path = if path.len() > SHOWN {
        let mut cut = SHOWN;
        while !path.is_char_boundary(cut) {
            cut -= 1;
        }
        format!("{}...({} bytes)", &path[..cut], path.len())
    } else {
        path.to_string()
    };
    let path: String = path.chars().map(|c| if c.is_control() { '?' } else { c }).collect();
    let bytes = bytes.map_or_else(|| "-".to_string(), |n| n.to_string());
    format!(
        "{time} {method} {path} {} {bytes} {:.1}ms",
        status.as_u16(),
        elapsed.as_secs_f64() * 1000.0
    )
}

async fn access_log(request: Request, next: axum::middleware::Next) -> Response {
    let start = Instant::now();
    let time = now_rfc3339();
    let method = request.method().clone();
    let path = request.uri().path_and_query().map_or("", |p| p.as_str()).to_string();
    let response = next.run(request).await;
    let bytes = if method == Method::HEAD {
        Some(0)
    } else {
        response
            .headers()
            .get(header::CONTENT_LENGTH)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.parse().ok())
            .or_else(|| axum::body::HttpBody::size_hint(response.body()).exact())
    };
    eprintln!("{}", log_line(&time, &method, &path, response.status(), bytes, start.elapsed()));
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_that_could_leave_the_root_are_refused() {
        use Refusal::*;
        let cases = [
            ("/", NotFound),
            ("", BadRequest),
            ("*", BadRequest),
            ("maps/x.json", BadRequest),
            ("/..", BadRequest),
            ("/../x", BadRequest),
            ("/a/../../x", BadRequest),
            ("/./x", BadRequest),
            ("/%2e%2e/x", BadRequest),
            ("/%2E%2E/x", BadRequest),
            ("/.%2e/x", BadRequest),
            ("/a%2f..%2f..%2fx", BadRequest),
            ("/a%2F..%2F..%2Fx", BadRequest),
            ("/..%5cx", BadRequest),
            ("/a\\..\\x", BadRequest),
            ("//etc/passwd", BadRequest),
            ("/%2fetc%2fpasswd", BadRequest),
            ("/x%00.json", BadRequest),
            ("/%ff", BadRequest),
            ("/%252e%252e/x", BadRequest),
            ("/.hidden", BadRequest),
            ("/a//b", BadRequest),
            ("/maps/", BadRequest),
            ("/c:/x", BadRequest),
        ];
        for (raw, expected) in cases {
            assert_eq!(safe_segments(raw), Err(expected), "{raw:?}");
        }
        let long = format!("/{}", "a/".repeat(MAX_PATH_BYTES / 2));
        assert_eq!(safe_segments(&long), Err(BadRequest));
    }

    #[test]
    fn layout_paths_are_accepted() {
        assert_eq!(
            safe_segments("/maps/2020/01/01/air-quality-data.json").unwrap(),
            ["maps", "2020", "01", "01", "air-quality-data.json"]
        );
        assert_eq!(
            safe_segments("/words/slips/mile/%C3%A9t%C3%A9/details.json").unwrap(),
            ["words", "slips", "mile", "été", "details.json"]
        );
        assert_eq!(
            safe_segments("/buildings/no-fly-zones.geojson").unwrap(),
            ["buildings", "no-fly-zones.geojson"]
        );
    }

    #[test]
    fn content_types() {
        assert_eq!(content_type("air-quality-data.json"), "application/json");
        assert_eq!(content_type("no-fly-zones.geojson"), "application/geo+json");
        assert_eq!(content_type("README"), "application/octet-stream");
    }

    #[test]
    fn bind_errors_suggest_a_port() {
        let addr: SocketAddr = "127.0.0.1:80".parse().unwrap();
        let e = bind_error(addr, &io::Error::from(io::ErrorKind::PermissionDenied));
        assert!(matches!(e, Error::Usage(_)));
        assert_eq!(
            e.to_string(),
            "cannot bind 127.0.0.1:80: permission denied; try --port 8080 or --port 0"
        );
        let e = bind_error(addr, &io::Error::from(io::ErrorKind::AddrInUse));
        assert!(e.to_string().contains("--port"), "{e}");
    }

    #[test]
    fn log_lines_have_time_method_path_status_bytes_and_duration() {
        let line = log_line(
            "2021-06-15T10:00:00.000Z",
            &Method::GET,
            "/maps/2021/06/15/air-quality-data.json",
            StatusCode::OK,
            Some(4321),
            Duration::from_micros(1500),
        );
        assert_eq!(
            line,
            "2021-06-15T10:00:00.000Z GET /maps/2021/06/15/air-quality-data.json 200 4321 1.5ms"
        );
        let long = format!("/{}", "a".repeat(5000));
        let line =
            log_line("t", &Method::HEAD, &long, StatusCode::BAD_REQUEST, None, Duration::ZERO);
        assert!(line.len() < 300 && line.contains(" 400 - 0.0ms"), "{line}");
        let time = now_rfc3339();
        assert!(time.ends_with('Z') && time.len() == 24, "{time}");
    }
}
