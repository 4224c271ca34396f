//! `aqmaps::serve` over real sockets: traversal attempts, methods, content
//! types, the sample root, slow and stuck clients, and a real day.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use aqmaps::serve::{ServeConfig, ServeRoot, Server};
use aqmaps::source::{self, DataSource, DirSource, HttpSource, SampleSource};

const SECRET: &str = "TOP-SECRET-aqmaps-7f3c91";
const DAY_PATH: &str = "maps/2021/06/15/air-quality-data.json";
const DAY_BODY: &str = "[{\"location\": \"a.b.c\", \"battery\": 50, \"reading\": \"12.5\"}]\n";
const ZONES_BODY: &str = "{\"type\": \"FeatureCollection\", \"features\": []}\n";

fn config(root: ServeRoot) -> ServeConfig {
    let mut config = ServeConfig::new(root);
    config.port = 0;
    config.log = false;
    config
}

fn start(root: ServeRoot) -> Server {
    Server::start(config(root)).expect("server starts")
}

/// A temporary tree: `base/secret.*` outside the served `base/root`, which
/// holds a day file, a zones file, and symlinks leading out of it.
struct Tree {
    _dir: tempfile::TempDir,
    base: PathBuf,
    root: PathBuf,
}

fn tree() -> Tree {
    // No dot in the name, so that the secret's absolute path is a plain path.
    let dir = tempfile::Builder::new().prefix("aqmaps-serve-").tempdir().unwrap();
    let base = dir.path().canonicalize().unwrap();
    let root = base.join("root");
    std::fs::create_dir_all(root.join("maps/2021/06/15")).unwrap();
    std::fs::create_dir_all(root.join("buildings")).unwrap();
    std::fs::write(root.join(DAY_PATH), DAY_BODY).unwrap();
    std::fs::write(root.join("buildings/no-fly-zones.geojson"), ZONES_BODY).unwrap();
    for name in ["secret.json", "secret.txt", "secret"] {
        std::fs::write(base.join(name), SECRET).unwrap();
    }
    let link = |target: &Path, name: &str| std::os::unix::fs::symlink(target, root.join(name));
    link(Path::new("../secret.json"), "escape.json").unwrap();
    link(&base.join("secret.json"), "abs.json").unwrap();
    link(Path::new(".."), "up").unwrap();
    link(&base, "base").unwrap();
    link(Path::new("/etc"), "etc").unwrap();
    // A symlink that stays inside the root is fine.
    link(Path::new(DAY_PATH), "inside.json").unwrap();
    Tree { _dir: dir, base, root }
}

/// A raw HTTP/1.1 exchange on a fresh connection: (status, head, body).
/// Status 0 means the server closed the connection without an answer.
fn raw(addr: SocketAddr, request: &[u8]) -> (u16, String, Vec<u8>) {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    stream.write_all(request).unwrap();
    let mut answer = Vec::new();
    let _ = stream.read_to_end(&mut answer);
    let split = answer.windows(4).position(|w| w == b"\r\n\r\n").map_or(answer.len(), |i| i + 4);
    let head = String::from_utf8_lossy(&answer[..split]).into_owned();
    let body = answer[split..].to_vec();
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    (status, head, body)
}

fn get(addr: SocketAddr, method: &str, target: &str) -> (u16, String, Vec<u8>) {
    let request =
        format!("{method} {target} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
    raw(addr, request.as_bytes())
}

fn header<'a>(head: &'a str, name: &str) -> Option<&'a str> {
    head.lines().find_map(|line| {
        let (key, value) = line.split_once(':')?;
        key.eq_ignore_ascii_case(name).then(|| value.trim())
    })
}

/// Every request target in the list is refused (400 or 404) and nothing of
/// the secret file outside the root comes back.
#[test]
fn traversal_attempts_are_refused_without_content() {
    let t = tree();
    let server = start(ServeRoot::Dir(t.root.clone()));
    let addr = server.addr();
    let base = t.base.display().to_string();
    let base_encoded = base.replace('/', "%2f");
    let mut targets: Vec<String> = [
        // Plain `..` segments.
        "/../secret.json",
        "/../../secret.json",
        "/maps/../../secret.json",
        "/maps/2021/../../../secret.json",
        "/./../secret.json",
        "/maps/./../../secret.txt",
        "/..",
        // Percent-encoded dots.
        "/%2e%2e/secret.json",
        "/%2E%2E/secret.json",
        "/.%2e/secret.json",
        "/%2e./secret.json",
        "/maps/%2e%2e/%2e%2e/secret.json",
        // Encoded slashes and backslashes.
        "/..%2fsecret.json",
        "/..%2Fsecret.json",
        "/%2e%2e%2fsecret.json",
        "/maps%2f..%2f..%2fsecret.json",
        "/..%5csecret.json",
        "/..%5Csecret.json",
        "/maps%5c..%5c..%5csecret.json",
        // Raw backslashes.
        "/..\\secret.json",
        "/maps\\..\\..\\secret.json",
        "/\\..\\secret.json",
        // Absolute paths.
        "//etc/passwd",
        "///etc/passwd",
        "/%2fetc%2fpasswd",
        "/%2Fetc/passwd",
        "/etc/passwd",
        "/etc/hostname",
        // Absolute-form request targets.
        "http://localhost/../secret.json",
        "http://localhost/%2e%2e/secret.json",
        "http://localhost//etc/passwd",
        // NUL bytes.
        "/secret.json%00",
        "/escape.json%00",
        "/escape.json%00.json",
        "/%00/../secret.json",
        "/maps%00/../../secret.json",
        "/up%00/secret.json",
        // Symlinks that lead outside the root.
        "/escape.json",
        "/abs.json",
        "/up/secret.json",
        "/up/secret.txt",
        "/up/root/escape.json",
        "/base/secret.json",
        "/etc/passwd",
        "/up",
        // Double encoding, overlong UTF-8 and look-alike dots.
        "/%252e%252e/secret.json",
        "/%252e%252e%252fsecret.json",
        "/%c0%ae%c0%ae/secret.json",
        "/%c0%af..%c0%afsecret.json",
        "/%ef%bc%8e%ef%bc%8e/secret.json",
        // Odd forms.
        "/..;/secret.json",
        "/maps/..;/..;/secret.json",
        "/?/../secret.json",
        "/maps/2021/06/15/air-quality-data.json/../../../../../../secret.json",
        "../secret.json",
        "secret.json",
        "*",
        "/.hidden",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // The secret's own absolute path, plain and encoded.
    targets.push(format!("{base}/secret.json"));
    targets.push(format!("/{base_encoded}%2fsecret.json"));
    targets.push(format!("/{}/secret.json", base_encoded.trim_start_matches("%2f")));
    // Overlong paths (> 1024 bytes), with and without traversal.
    targets.push(format!("/{}", "a".repeat(2000)));
    targets.push(format!("/{}../secret.json", "a/".repeat(600)));
    targets.push(format!("/{}secret.json", "%2e%2e/".repeat(200)));
    targets.push(format!("/{}secret.json", "../".repeat(400)));

    let mut refused = 0;
    for target in &targets {
        for method in ["GET", "HEAD"] {
            let (status, head, body) = get(addr, method, target);
            let all = format!("{head}{}", String::from_utf8_lossy(&body));
            assert!(
                status == 400 || status == 404,
                "{method} {target:?} gave status {status}: {head}"
            );
            assert!(!all.contains(SECRET), "{method} {target:?} leaked the secret");
            assert!(!all.contains("root:"), "{method} {target:?} leaked /etc/passwd");
            refused += 1;
        }
    }
    println!("{refused} traversal requests ({} targets x GET/HEAD) refused", targets.len());

    // Controls: the layout is served, a symlink that stays inside is fine,
    // and a server rooted one level up does serve the secret (so the
    // checks above are not vacuous).
    let (status, _, body) = get(addr, "GET", &format!("/{DAY_PATH}"));
    assert_eq!((status, body.as_slice()), (200, DAY_BODY.as_bytes()));
    let (status, _, body) = get(addr, "GET", "/inside.json");
    assert_eq!((status, body.as_slice()), (200, DAY_BODY.as_bytes()));
    let (status, _, body) = get(addr, "GET", "/maps/2021/06/15/air%2Dquality%2Ddata.json");
    assert_eq!((status, body.as_slice()), (200, DAY_BODY.as_bytes()));
    let above = start(ServeRoot::Dir(t.base.clone()));
    let (status, _, body) = get(above.addr(), "GET", "/secret.json");
    assert_eq!((status, body.as_slice()), (200, SECRET.as_bytes()));
    above.shutdown();
    server.shutdown();
}

#[test]
fn get_and_head_are_served_and_other_methods_get_405() {
    let t = tree();
    let server = start(ServeRoot::Dir(t.root.clone()));
    let url = format!("http://{}/{DAY_PATH}", server.addr());

    let response = ureq::get(&url).call().unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.content_type(), "application/json");
    assert_eq!(response.into_string().unwrap(), DAY_BODY);

    let response = ureq::head(&url).call().unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.header("Content-Length"), Some(DAY_BODY.len().to_string().as_str()));
    assert_eq!(response.content_type(), "application/json");
    let mut body = Vec::new();
    response.into_reader().read_to_end(&mut body).unwrap();
    assert!(body.is_empty());

    for method in ["POST", "PUT", "DELETE", "PATCH", "OPTIONS"] {
        match ureq::request(method, &url).send_string("x") {
            Err(ureq::Error::Status(405, response)) => {
                assert_eq!(response.header("Allow"), Some("GET, HEAD"), "{method}");
                assert!(!response.into_string().unwrap().contains("battery"), "{method}");
            }
            other => panic!("{method} gave {other:?}"),
        }
    }
    // An unknown method and TRACE too, over a raw socket.
    for method in ["TRACE", "BREW", "CONNECT"] {
        let target = if method == "CONNECT" { "localhost:80" } else { "/maps" };
        let (status, head, _) = get(server.addr(), method, target);
        assert!(status == 405 || status == 400, "{method} gave {status}: {head}");
    }
    server.shutdown();
}

#[test]
fn content_types_and_404s() {
    let t = tree();
    let server = start(ServeRoot::Dir(t.root.clone()));
    let base = format!("http://{}", server.addr());

    let zones = ureq::get(&format!("{base}/buildings/no-fly-zones.geojson")).call().unwrap();
    assert_eq!(zones.header("Content-Type"), Some("application/geo+json"));
    assert_eq!(zones.into_string().unwrap(), ZONES_BODY);
    let day = ureq::get(&format!("{base}/{DAY_PATH}")).call().unwrap();
    assert_eq!(day.header("Content-Type"), Some("application/json"));

    for missing in [
        "/maps/2021/06/16/air-quality-data.json",
        "/words/a/b/c/details.json",
        "/maps",
        "/maps/2021",
        "/",
    ] {
        match ureq::get(&format!("{base}{missing}")).call() {
            Err(ureq::Error::Status(404, _)) => {}
            other => panic!("{missing} gave {other:?}"),
        }
    }
    server.shutdown();
}

#[test]
fn the_sample_root_serves_exactly_the_sample_world() {
    let server = start(ServeRoot::Sample);
    let base = format!("http://{}", server.addr());
    let sample = SampleSource::new();
    let day = "maps/2021/06/15/air-quality-data.json";
    let mut paths = vec![source::ZONES_PATH.to_string(), day.to_string()];
    let records: Vec<serde_json::Value> =
        serde_json::from_slice(&sample.file(day).unwrap()).unwrap();
    paths.extend(records.iter().map(|r| source::words_path(r["location"].as_str().unwrap())));
    paths.push("maps/2020/02/29/air-quality-data.json".into());
    for path in &paths {
        let response = ureq::get(&format!("{base}/{path}")).call().unwrap();
        let expected =
            if path.ends_with(".geojson") { "application/geo+json" } else { "application/json" };
        assert_eq!(response.header("Content-Type"), Some(expected), "{path}");
        let mut bytes = Vec::new();
        response.into_reader().read_to_end(&mut bytes).unwrap();
        assert_eq!(Some(bytes), sample.file(path), "{path}");
    }
    for missing in
        ["maps/2022/01/01/air-quality-data.json", "words/no/such/name/details.json", "maps"]
    {
        match ureq::get(&format!("{base}/{missing}")).call() {
            Err(ureq::Error::Status(404, _)) => {}
            other => panic!("{missing} gave {other:?}"),
        }
    }
    let (status, _, body) =
        get(server.addr(), "GET", "/maps/%2e%2e/buildings/no-fly-zones.geojson");
    assert_eq!(status, 400);
    assert!(body.len() < 100);
    // The whole day loads over HTTP into the same world as from the sample.
    let date = chrono::NaiveDate::from_ymd_opt(2021, 6, 15).unwrap();
    let over_http = source::load_day(&HttpSource::new(&base), date).unwrap();
    let direct = source::load_day(&sample, date).unwrap();
    assert_eq!(over_http.world.sensors(), direct.world.sensors());
    assert_eq!(over_http.world.zones(), direct.world.zones());
    server.shutdown();
}

/// Slow clients trickle header bytes (reconnecting whenever the server
/// drops them) while another client keeps making requests; its requests are
/// not delayed by more than 100 ms. `AQMAPS_SLOWLORIS_SECS` sets the length
/// (3 s by default), `AQMAPS_SLOWLORIS_CLIENTS` the number of slow clients
/// (4; 0 measures the machine's own jitter for comparison).
#[test]
fn slow_clients_do_not_delay_others() {
    let secs: u64 =
        std::env::var("AQMAPS_SLOWLORIS_SECS").ok().and_then(|s| s.parse().ok()).unwrap_or(3);
    let header_timeout = Duration::from_secs(1);
    let t = tree();
    let mut config = config(ServeRoot::Dir(t.root.clone()));
    config.header_timeout = header_timeout;
    config.max_connections = 16;
    let server = Server::start(config).unwrap();
    let addr = server.addr();
    let target = format!("/{DAY_PATH}");
    let timed = |target: &str| {
        let start = Instant::now();
        let (status, _, body) = get(addr, "GET", target);
        assert_eq!((status, body.as_slice()), (200, DAY_BODY.as_bytes()));
        start.elapsed()
    };

    let mut baseline: Vec<Duration> = (0..50).map(|_| timed(&target)).collect();
    baseline.sort();
    let baseline_median = baseline[baseline.len() / 2];

    let slow_clients: usize =
        std::env::var("AQMAPS_SLOWLORIS_CLIENTS").ok().and_then(|s| s.parse().ok()).unwrap_or(4);
    let deadline = Instant::now() + Duration::from_secs(secs);
    let slow: Vec<_> = (0..slow_clients)
        .map(|_| {
            std::thread::spawn(move || {
                // (connections made, longest time the server kept one open)
                let mut connections = 0;
                let mut longest = Duration::ZERO;
                while Instant::now() < deadline {
                    let Ok(mut stream) = TcpStream::connect(addr) else { continue };
                    connections += 1;
                    let opened = Instant::now();
                    let _ = stream.write_all(
                        b"GET /maps/2021/06/15/air-quality-data.json HTTP/1.1\r\nHost: x\r\n",
                    );
                    stream.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
                    let mut closed = false;
                    while Instant::now() < deadline {
                        if stream.write_all(b"X").is_err() {
                            closed = true;
                            break;
                        }
                        let mut buf = [0u8; 512];
                        match stream.read(&mut buf) {
                            Ok(0) => {
                                closed = true;
                                break;
                            }
                            Ok(_) => {
                                // The server answered (e.g. 408) before closing.
                            }
                            Err(e)
                                if e.kind() == std::io::ErrorKind::WouldBlock
                                    || e.kind() == std::io::ErrorKind::TimedOut => {}
                            Err(_) => {
                                closed = true;
                                break;
                            }
                        }
                    }
                    if closed {
                        longest = longest.max(opened.elapsed());
                    }
                }
                (connections, longest)
            })
        })
        .collect();

    let mut during = Vec::new();
    while Instant::now() < deadline {
        during.push(timed(&target));
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut connections = 0;
    let mut longest = Duration::ZERO;
    for handle in slow {
        let (c, l) = handle.join().unwrap();
        connections += c;
        longest = longest.max(l);
    }
    during.sort();
    let worst = *during.last().unwrap();
    let delay = worst.saturating_sub(baseline_median);
    println!(
        "slowloris {secs} s, {slow_clients} slow clients, {connections} slow connections (longest \
         kept {:.0} ms, header timeout {} ms); other client: {} requests, baseline median {:.2} ms, \
         median {:.2} ms, p99 {:.2} ms, worst {:.2} ms, worst delay {:.2} ms",
        longest.as_secs_f64() * 1e3,
        header_timeout.as_millis(),
        during.len(),
        baseline_median.as_secs_f64() * 1e3,
        during[during.len() / 2].as_secs_f64() * 1e3,
        during[during.len() * 99 / 100].as_secs_f64() * 1e3,
        worst.as_secs_f64() * 1e3,
        delay.as_secs_f64() * 1e3,
    );
    assert!(delay < Duration::from_millis(100), "delay {delay:?}");
    assert!(during.len() > 10);
    if secs >= 2 && slow_clients > 0 {
        // The header timeout dropped the slow connections.
        assert!(connections > slow_clients, "slow connections were never dropped");
        assert!(longest < header_timeout + Duration::from_millis(800), "kept {longest:?}");
    }
    server.shutdown();
}

/// With every connection slot held by a client that sends nothing, a new
/// request waits (bounded concurrency) until the header timeout evicts the
/// stuck clients, then succeeds.
#[test]
fn stuck_clients_are_evicted_and_concurrency_is_bounded() {
    let t = tree();
    let mut config = config(ServeRoot::Dir(t.root.clone()));
    config.header_timeout = Duration::from_secs(1);
    config.max_connections = 2;
    let server = Server::start(config).unwrap();
    let addr = server.addr();
    let stuck: Vec<TcpStream> = (0..2).map(|_| TcpStream::connect(addr).unwrap()).collect();
    std::thread::sleep(Duration::from_millis(200));
    let start = Instant::now();
    let (status, _, body) = get(addr, "GET", &format!("/{DAY_PATH}"));
    let waited = start.elapsed();
    assert_eq!((status, body.as_slice()), (200, DAY_BODY.as_bytes()));
    assert!(waited > Duration::from_millis(500), "the limit did not hold: {waited:?}");
    assert!(waited < Duration::from_secs(3), "stuck clients were not evicted: {waited:?}");
    for mut stream in stuck {
        stream.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        let mut buf = [0u8; 64];
        match stream.read(&mut buf) {
            Err(e)
                if e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::TimedOut =>
            {
                panic!("a stuck connection is still open")
            }
            _ => {} // closed (possibly after a short error answer)
        }
    }
    println!("third client waited {:.0} ms for a slot", waited.as_secs_f64() * 1e3);
    server.shutdown();
}

#[test]
fn shutdown_is_prompt_and_closes_the_port() {
    let t = tree();
    let server = start(ServeRoot::Dir(t.root.clone()));
    let addr = server.addr();
    let idle = TcpStream::connect(addr).unwrap();
    let (status, _, _) = get(addr, "GET", &format!("/{DAY_PATH}"));
    assert_eq!(status, 200);
    let start = Instant::now();
    server.shutdown();
    assert!(start.elapsed() < Duration::from_secs(3), "shutdown took {:?}", start.elapsed());
    assert!(TcpStream::connect(addr).is_err(), "still listening after shutdown");
    drop(idle);
}

#[test]
fn start_errors_are_usage_errors_with_hints() {
    let server = start(ServeRoot::Sample);
    let mut clash = config(ServeRoot::Sample);
    clash.port = server.addr().port();
    match Server::start(clash) {
        Err(e @ aqmaps::Error::Usage(_)) => {
            let text = e.to_string();
            assert!(text.contains("--port") && text.contains("in use"), "{text}");
        }
        other => panic!("binding a used port gave {other:?}"),
    }
    let missing = config(ServeRoot::Dir(PathBuf::from("/no/such/aqmaps/dir")));
    match Server::start(missing) {
        Err(e @ aqmaps::Error::Usage(_)) => assert!(e.to_string().contains("/no/such/aqmaps/dir")),
        other => panic!("a missing root gave {other:?}"),
    }
    let file = tempfile::NamedTempFile::new().unwrap();
    match Server::start(config(ServeRoot::Dir(file.path().to_path_buf()))) {
        Err(e @ aqmaps::Error::Usage(_)) => assert!(e.to_string().contains("not a directory")),
        other => panic!("a file as root gave {other:?}"),
    }
    server.shutdown();
}

/// The real server content beside the project, served over HTTP, loads into
/// exactly the same worlds as read from the directory, byte for byte.
#[test]
fn serves_real_days_from_the_shared_webserver() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/webserver");
    if !dir.is_dir() {
        assert!(std::env::var_os("CI").is_none(), "{} is missing on CI", dir.display());
        println!("note: {} is missing; skipping the real-data serve test", dir.display());
        return;
    }
    let server = start(ServeRoot::Dir(dir.clone()));
    let base = format!("http://{}", server.addr());
    let http = HttpSource::new(&base);
    let local = DirSource::new(&dir).unwrap();
    for (y, m, d) in [(2020, 1, 1), (2021, 6, 15), (2021, 12, 31)] {
        let date = chrono::NaiveDate::from_ymd_opt(y, m, d).unwrap();
        let day_path = source::maps_path(date);
        assert_eq!(http.fetch(&day_path).unwrap(), std::fs::read(dir.join(&day_path)).unwrap());
        let over_http = source::load_day(&http, date).unwrap();
        let direct = source::load_day(&local, date).unwrap();
        assert_eq!(over_http.world.sensors().len(), 33);
        assert_eq!(over_http.world.sensors(), direct.world.sensors());
        assert_eq!(over_http.world.zones(), direct.world.zones());
        for sensor in over_http.world.sensors() {
            let path = source::words_path(&sensor.location);
            let response = ureq::get(&format!("{base}/{path}")).call().unwrap();
            assert_eq!(response.header("Content-Type"), Some("application/json"));
        }
    }
    let zones = ureq::get(&format!("{base}/{}", source::ZONES_PATH)).call().unwrap();
    assert_eq!(zones.header("Content-Type"), Some("application/geo+json"));
    let mut bytes = Vec::new();
    zones.into_reader().read_to_end(&mut bytes).unwrap();
    assert_eq!(bytes, std::fs::read(dir.join(source::ZONES_PATH)).unwrap());
    server.shutdown();
}

#[test]
fn head_sends_headers_only_on_a_raw_socket() {
    let server = start(ServeRoot::Sample);
    let (status, head, body) = get(server.addr(), "HEAD", "/buildings/no-fly-zones.geojson");
    assert_eq!(status, 200);
    assert!(body.is_empty());
    let expected = SampleSource::new().file(source::ZONES_PATH).unwrap().len();
    assert_eq!(header(&head, "content-length"), Some(expected.to_string().as_str()));
    assert_eq!(header(&head, "content-type"), Some("application/geo+json"));
    server.shutdown();
}
