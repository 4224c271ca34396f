//! Load test for `aqmaps serve` on loopback.
//!
//! Starts the server in-process on 127.0.0.1 (a free port) over
//! `../shared/webserver`, or over the built-in sample world when that
//! directory is missing, then runs 8 client threads × 500 GET requests for
//! random day and words files (seeded, so runs repeat), checking each body's
//! length against the file. It runs two rounds: keep-alive clients (one
//! connection per thread, like `HttpSource`) and a new connection per
//! request. It prints requests/s, p50/p90/p99/max latency and the error
//! count, and exits 1 if any request failed or the time bound (60 s a
//! round) was hit.
//!
//! Run: `cargo bench --bench serve_load`

use std::io::Read;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use aqmaps::serve::{ServeConfig, ServeRoot, Server};
use aqmaps::source::SampleSource;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const THREADS: usize = 8;
const REQUESTS_PER_THREAD: usize = 500;
const ROUND_TIME_LIMIT: Duration = Duration::from_secs(60);

/// Request paths with their expected sizes, split into day and words files.
struct Corpus {
    days: Vec<(String, u64)>,
    words: Vec<(String, u64)>,
}

fn files_below(root: &Path, dir: &Path, out: &mut Vec<(String, u64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_below(root, &path, out);
        } else if let Ok(meta) = path.metadata() {
            let relative = path.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            out.push((relative, meta.len()));
        }
    }
}

fn real_corpus(dir: &Path) -> Corpus {
    let mut days = Vec::new();
    let mut words = Vec::new();
    files_below(dir, &dir.join("maps"), &mut days);
    files_below(dir, &dir.join("words"), &mut words);
    days.sort();
    words.sort();
    Corpus { days, words }
}

fn sample_corpus() -> Corpus {
    let sample = SampleSource::new();
    let mut days = Vec::new();
    let mut date = chrono::NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    while SampleSource::has_day(date) {
        let path = aqmaps::source::maps_path(date);
        let len = sample.file(&path).unwrap().len() as u64;
        days.push((path, len));
        date = date.succ_opt().unwrap();
    }
    let words = sample
        .pool()
        .iter()
        .map(|s| {
            let path = aqmaps::source::words_path(&s.location);
            let len = sample.file(&path).unwrap().len() as u64;
            (path, len)
        })
        .collect();
    Corpus { days, words }
}

struct Round {
    latencies: Vec<Duration>,
    errors: usize,
    not_run: usize,
    elapsed: Duration,
}

fn round(addr: SocketAddr, corpus: &Corpus, keep_alive: bool, seed: u64) -> Round {
    let start = Instant::now();
    let deadline = start + ROUND_TIME_LIMIT;
    let results: Vec<(Vec<Duration>, usize, usize)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|thread| {
                scope.spawn(move || {
                    let mut rng = ChaCha8Rng::seed_from_u64(seed + thread as u64);
                    let agent = ureq::AgentBuilder::new()
                        .timeout_connect(Duration::from_secs(5))
                        .timeout(Duration::from_secs(10))
                        .max_idle_connections_per_host(if keep_alive { 1 } else { 0 })
                        .build();
                    let mut latencies = Vec::with_capacity(REQUESTS_PER_THREAD);
                    let mut errors = 0;
                    for done in 0..REQUESTS_PER_THREAD {
                        if Instant::now() >= deadline {
                            return (latencies, errors, REQUESTS_PER_THREAD - done);
                        }
                        let pool = if rng.gen_bool(0.5) { &corpus.days } else { &corpus.words };
                        let (path, len) = pool.choose(&mut rng).unwrap();
                        let url = format!("http://{addr}/{path}");
                        let sent = Instant::now();
                        let ok = match agent.get(&url).call() {
                            Ok(response) => {
                                let mut body = Vec::new();
                                response.into_reader().read_to_end(&mut body).is_ok()
                                    && body.len() as u64 == *len
                            }
                            Err(_) => false,
                        };
                        latencies.push(sent.elapsed());
                        if !ok {
                            errors += 1;
                            if errors <= 3 {
                                eprintln!("error: GET {url} failed");
                            }
                        }
                    }
                    (latencies, errors, 0)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let elapsed = start.elapsed();
    let mut latencies = Vec::new();
    let (mut errors, mut not_run) = (0, 0);
    for (l, e, n) in results {
        latencies.extend(l);
        errors += e;
        not_run += n;
    }
    latencies.sort();
    Round { latencies, errors, not_run, elapsed }
}

fn percentile(sorted: &[Duration], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let index = ((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[index].as_secs_f64() * 1e3
}

fn main() {
    let dir: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/webserver");
    let (root, corpus, what) = if dir.is_dir() {
        (ServeRoot::Dir(dir.clone()), real_corpus(&dir), dir.display().to_string())
    } else {
        eprintln!("note: {} is missing; load-testing the sample root", dir.display());
        (ServeRoot::Sample, sample_corpus(), "the sample world".to_string())
    };
    assert!(!corpus.days.is_empty() && !corpus.words.is_empty(), "no files to request");
    let mut config = ServeConfig::new(root);
    config.bind = IpAddr::V4(Ipv4Addr::LOCALHOST);
    config.port = 0;
    config.log = false;
    config.max_connections = 64;
    let server = Server::start(config).expect("the server starts");
    let addr = server.addr();
    println!(
        "serve_load: {what} on {addr}: {} day files, {} words files; {THREADS} threads x \
         {REQUESTS_PER_THREAD} requests per round",
        corpus.days.len(),
        corpus.words.len()
    );
    let mut failed = false;
    for (name, keep_alive, seed) in
        [("keep-alive", true, 1), ("new connection per request", false, 1001)]
    {
        let r = round(addr, &corpus, keep_alive, seed);
        let done = r.latencies.len();
        println!(
            "{name:>27}: {done} requests in {:.2} s = {:.0} requests/s; latency p50 {:.3} ms, \
             p90 {:.3} ms, p99 {:.3} ms, max {:.3} ms; errors {}, not run {}",
            r.elapsed.as_secs_f64(),
            done as f64 / r.elapsed.as_secs_f64(),
            percentile(&r.latencies, 0.50),
            percentile(&r.latencies, 0.90),
            percentile(&r.latencies, 0.99),
            percentile(&r.latencies, 1.0),
            r.errors,
            r.not_run,
        );
        failed |= r.errors > 0 || r.not_run > 0;
    }
    server.shutdown();
    if failed {
        eprintln!("serve_load: FAILED (errors or time limit)");
        std::process::exit(1);
    }
}
