//! Shared helpers for the integration tests: the binary, temp dirs and the
//! shared real data.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `aqmaps` binary under test.
pub fn aqmaps() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aqmaps"))
}

/// Runs `aqmaps args...` in `dir`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    aqmaps().args(args).current_dir(dir).output().expect("the binary runs")
}

/// The exit code (panics on a signal).
pub fn code(out: &Output) -> i32 {
    out.status.code().expect("exited normally")
}

/// Standard error as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// True when the slow suites must run (in CI, or when asked).
pub fn slow_tests_enabled() -> bool {
    std::env::var_os("CI").is_some() || std::env::var_os("AQMAPS_SLOW_TESTS").is_some()
}

/// `../shared/<rel>` beside the crate. Under CI a missing directory is a
/// failure, elsewhere `None` (the caller skips with a note).
pub fn shared(rel: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("shared").join(rel);
    if p.exists() {
        return Some(p);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is missing, but CI needs it for the real-data tests",
        p.display()
    );
    eprintln!("note: {} not found; skipping", p.display());
    None
}

/// The real web-server content.
pub fn webserver() -> Option<PathBuf> {
    shared("webserver")
}

/// Files in `dir`, sorted.
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
