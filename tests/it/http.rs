//! The team's command line over real HTTP: against a plain static server
//! (`python3 -m http.server`), against `aqmaps serve`, and against a
//! fault-injecting server written here (refuses, hangs, 500, closes
//! mid-body, garbage). Each fault gives its documented error and exit code
//! and leaves no files.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{aqmaps, code, files, run_in, stderr, webserver};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn wait_for_port(port: u16) {
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(20), "server on {port} did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
}

struct Killed(Child);
impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Flies `days` with the spec form on `port` and with `fly --data` and
/// asserts both write identical bytes.
fn spec_form_matches_fly_data(port: u16, data_args: &[&str], days: &[(&str, &str, &str)]) {
    for &(dd, mm, yyyy) in days {
        let a = tempfile::tempdir().unwrap();
        let b = tempfile::tempdir().unwrap();
        let out =
            run_in(a.path(), &[dd, mm, yyyy, "55.9444", "-3.1878", "5678", &port.to_string()]);
        assert_eq!(code(&out), 0, "{dd}/{mm}/{yyyy}: {}", stderr(&out));
        let date = format!("{yyyy}-{mm}-{dd}");
        let mut args = vec!["fly", "--date", &date, "--start", "55.9444,-3.1878", "--seed", "5678"];
        args.extend_from_slice(data_args);
        let out = run_in(b.path(), &args);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        assert_eq!(files(a.path()), files(b.path()));
        for f in files(a.path()) {
            let x = std::fs::read(a.path().join(&f)).unwrap();
            let y = std::fs::read(b.path().join(&f)).unwrap();
            assert!(x == y, "{f}: spec form over HTTP differs from fly");
        }
    }
}

const DAYS: [(&str, &str, &str); 3] =
    [("15", "06", "2021"), ("01", "01", "2020"), ("29", "02", "2020")];

#[test]
fn spec_form_against_a_plain_static_server() {
    let Some(web) = webserver() else { return };
    let port = free_port();
    let child = Command::new("python3")
        .args(["-m", "http.server", &port.to_string(), "--bind", "127.0.0.1"])
        .current_dir(&web)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("python3 runs");
    let _guard = Killed(child);
    wait_for_port(port);
    spec_form_matches_fly_data(port, &["--data", web.to_str().unwrap()], &DAYS);
}

fn start_serve(args: &[&str]) -> (Killed, u16) {
    let mut child = aqmaps()
        .arg("serve")
        .args(args)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut line = Vec::new();
    let mut byte = [0u8; 1];
    while stdout.read(&mut byte).unwrap() == 1 && byte[0] != b'\n' {
        line.push(byte[0]);
    }
    let line = String::from_utf8(line).unwrap();
    let port: u16 =
        line.rsplit(':').next().unwrap().trim().parse().unwrap_or_else(|_| panic!("{line}"));
    (Killed(child), port)
}

#[test]
fn spec_form_against_aqmaps_serve_real_data() {
    let Some(web) = webserver() else { return };
    let (_guard, port) = start_serve(&[web.to_str().unwrap()]);
    wait_for_port(port);
    spec_form_matches_fly_data(port, &["--data", web.to_str().unwrap()], &DAYS);
}

#[test]
fn spec_form_against_aqmaps_serve_sample() {
    let (_guard, port) = start_serve(&["--sample"]);
    wait_for_port(port);
    spec_form_matches_fly_data(port, &["--sample"], &DAYS);
}

/// What the fault server does with every connection.
#[derive(Clone, Copy)]
enum Fault {
    Hang,
    Status500,
    CloseMidBody,
    Garbage,
    WrongShape,
}

fn fault_server(fault: Fault) -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for stream in listener.incoming().take(64) {
            let Ok(mut s) = stream else { continue };
            std::thread::spawn(move || {
                let mut buf = [0u8; 4096];
                let _ = s.read(&mut buf);
                let reply: Vec<u8> = match fault {
                    Fault::Hang => {
                        std::thread::sleep(Duration::from_secs(30));
                        return;
                    }
                    Fault::Status500 => b"HTTP/1.1 500 Internal Server Error\r\nContent-Length: 0\r\nConnection: close\r\n\r\n".to_vec(),
                    Fault::CloseMidBody => b"HTTP/1.1 200 OK\r\nContent-Length: 1000\r\nConnection: close\r\n\r\n{\"type\": \"Feat".to_vec(),
                    Fault::Garbage => b"HTTP/1.1 200 OK\r\nContent-Length: 12\r\nConnection: close\r\n\r\n<html>oops</".to_vec(),
                    Fault::WrongShape => b"HTTP/1.1 200 OK\r\nContent-Length: 12\r\nConnection: close\r\n\r\n{\"type\": 42}".to_vec(),
                };
                let _ = s.write_all(&reply);
            });
        }
    });
    port
}

#[track_caller]
fn check_fault(fault: Fault, message: &str, max_secs: u64) {
    let port = fault_server(fault);
    let dir = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let out = aqmaps()
        .args(["15", "06", "2021", "55.9444", "-3.1878", "5678", &port.to_string()])
        .env("AQMAPS_HTTP_TIMEOUT", "1")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(code(&out), 3, "{err}");
    assert!(err.contains(message), "expected {message:?} in {err:?}");
    assert!(
        err.contains(&format!("http://localhost:{port}/buildings/no-fly-zones.geojson")),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(files(dir.path()).is_empty());
    assert!(t0.elapsed() < Duration::from_secs(max_secs), "took {:?}", t0.elapsed());
}

#[test]
fn a_hanging_server_times_out() {
    check_fault(Fault::Hang, "timed out", 15);
}

#[test]
fn a_failing_server_is_retried_then_reported() {
    check_fault(Fault::Status500, "HTTP 500 (after 3 attempts)", 15);
}

#[test]
fn a_body_cut_short_is_reported() {
    check_fault(Fault::CloseMidBody, "truncated", 15);
}

#[test]
fn garbage_and_wrong_shapes_are_reported() {
    check_fault(Fault::Garbage, "invalid GeoJSON", 15);
    check_fault(Fault::WrongShape, "invalid GeoJSON", 15);
}

#[test]
fn existing_reports_are_left_alone_when_a_run_fails() {
    // A failed run must not leave a half-written or stale-looking report:
    // files from an earlier run stay exactly as they were.
    let dir = tempfile::tempdir().unwrap();
    let old = dir.path().join("flightpath-15-06-2021.txt");
    std::fs::write(&old, b"old").unwrap();
    let port = fault_server(Fault::CloseMidBody);
    let out = aqmaps()
        .args(["15", "06", "2021", "55.9444", "-3.1878", "5678", &port.to_string()])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(code(&out), 3);
    assert_eq!(std::fs::read(&old).unwrap(), b"old");
    assert_eq!(files(dir.path()), ["flightpath-15-06-2021.txt"]);
    let _ = Path::new("");
}
