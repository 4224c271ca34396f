//! `aqmaps archive`: add, re-add, kill, concurrent adds, refusals, and the
//! outputs (coverage, export, plots, page), with GDAL as the independent
//! judge of the GeoPackage (`validate_gpkg.py --extra --warning-as-error`
//! and `ogrinfo`'s row counts).
//!
//! GDAL comes from Debian's `gdal-bin` and `python3-gdal`
//! (`.ci/install-gdal.sh`); in CI a missing GDAL fails these tests, and
//! elsewhere they skip the GDAL part with a note.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use aqmaps::archive::{verify, Archive};

use crate::util::{aqmaps, code, run_in, stderr};

const START: &str = "55.944425,-3.188396";

/// `validate_gpkg.py` and `ogrinfo`, when installed. In CI a missing one
/// is a failure.
pub struct Gdal {
    python: PathBuf,
    validate: PathBuf,
}

pub fn gdal() -> Option<Gdal> {
    let validate = [
        "/usr/lib/python3/dist-packages/osgeo_utils/samples/validate_gpkg.py",
        "/usr/local/lib/python3/dist-packages/osgeo_utils/samples/validate_gpkg.py",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.is_file());
    let ogrinfo =
        Command::new("ogrinfo").arg("--version").output().is_ok_and(|o| o.status.success());
    match (validate, ogrinfo) {
        (Some(validate), true) => {
            Some(Gdal { python: PathBuf::from("/usr/bin/python3"), validate })
        }
        _ => {
            assert!(
                std::env::var_os("CI").is_none(),
                "GDAL is missing (ogrinfo, osgeo_utils/samples/validate_gpkg.py): run .ci/install-gdal.sh"
            );
            eprintln!("note: GDAL not installed (apt-get install gdal-bin python3-gdal); skipping its checks");
            None
        }
    }
}

impl Gdal {
    /// `validate_gpkg.py --extra --warning-as-error` passes.
    pub fn validate(&self, archive: &Path) {
        let out = Command::new(&self.python)
            .arg(&self.validate)
            .args(["--extra", "--warning-as-error"])
            .arg(archive)
            .output()
            .expect("python3 runs");
        assert!(
            out.status.success(),
            "validate_gpkg.py refused {}: {}{}",
            archive.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }

    /// The feature count `ogrinfo` gives for `layer`.
    pub fn count(&self, archive: &Path, layer: &str) -> usize {
        let out = Command::new("ogrinfo")
            .args(["-ro", "-so"])
            .arg(archive)
            .arg(layer)
            .output()
            .expect("ogrinfo runs");
        assert!(out.status.success(), "ogrinfo failed: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        text.lines()
            .find_map(|l| l.strip_prefix("Feature Count: "))
            .unwrap_or_else(|| panic!("no feature count in {text}"))
            .trim()
            .parse()
            .unwrap()
    }
}

fn dump(path: &Path) -> String {
    verify::dump(&Archive::open_read(path).unwrap()).unwrap()
}

/// A batch of sample days in `dir/name`.
fn sample_batch(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let out = run_in(
        dir,
        &[
            "batch", "--from", from, "--to", to, "--start", START, "--sample", "--bound",
            "pairwise", "--effort", "fast", "--out", name,
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    dir.join(name)
}

#[test]
fn a_batch_directory_is_archived_once_gdal_reads_it_and_re_adding_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let b = sample_batch(tmp.path(), "b", "2020-03-01", "2020-03-06");
    // The flights' files do not hold the readings: the data must be named.
    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert_eq!(stderr(&out).lines().count(), 1, "{}", stderr(&out));
    assert!(stderr(&out).contains("--data DIR, --server URL or --sample"), "{}", stderr(&out));
    assert!(!tmp.path().join("a.gpkg").exists());

    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("6 days added, 0 replaced, 0 unchanged"), "{}", stderr(&out));
    let a = tmp.path().join("a.gpkg");
    let first = dump(&a);
    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", b.to_str().unwrap(), "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("0 days added, 0 replaced, 6 unchanged"), "{}", stderr(&out));
    assert_eq!(dump(&a), first);

    let out = run_in(tmp.path(), &["archive", "check", "a.gpkg"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ok: 6 days, 198 readings, 6 flights"));

    if let Some(g) = gdal() {
        g.validate(&a);
        assert_eq!(g.count(&a, "readings"), 6 * 33);
        assert_eq!(g.count(&a, "flights"), 6);
        assert_eq!(g.count(&a, "days"), 6);
        let sensors: usize = Archive::open_read(&a)
            .unwrap()
            .conn()
            .query_row("SELECT count(*) FROM sensors", [], |r| r.get::<_, i64>(0))
            .unwrap() as usize;
        assert_eq!(g.count(&a, "sensors"), sensors);
    }
}

#[test]
fn the_outputs_work_coverage_export_plots_and_page() {
    let tmp = tempfile::tempdir().unwrap();
    sample_batch(tmp.path(), "b", "2020-05-01", "2020-05-04");
    // A day missing in the middle: the 3rd is not archived.
    std::fs::remove_file(tmp.path().join("b/readings-03-05-2020.geojson")).unwrap();
    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));

    let out = run_in(tmp.path(), &["archive", "coverage", "a.gpkg", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let cov: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(cov["days"], 3);
    assert_eq!(cov["absent_days"], 1);
    assert_eq!(cov["absent"][0]["from"], "2020-05-03");
    let sensors = cov["sensors"].as_array().unwrap();
    let expected: u64 = sensors.iter().map(|s| s["expected"].as_u64().unwrap()).sum();
    assert_eq!(expected, 3 * 33);
    let location = sensors[0]["location"].as_str().unwrap().to_string();

    let out =
        run_in(tmp.path(), &["archive", "export", "a.gpkg", "--format", "csv", "-o", "r.csv"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let csv = std::fs::read_to_string(tmp.path().join("r.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), aqmaps::archive::export::CSV_HEADER);
    assert_eq!(lines.count(), 3 * 33);
    assert!(csv.contains(",valid,") && csv.contains(",low-battery,"));
    let out = run_in(
        tmp.path(),
        &[
            "archive",
            "export",
            "a.gpkg",
            "--format",
            "geojson",
            "--from",
            "2020-05-02",
            "--location",
            &location,
            "-o",
            "-",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let gj: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let features = gj["features"].as_array().unwrap();
    assert!(features.iter().all(|f| f["properties"]["location"] == location.as_str()));
    assert!(features.iter().all(|f| f["properties"]["day"].as_str().unwrap() >= "2020-05-02"));

    for kind in ["calendar", "series", "capture", "map"] {
        for ext in ["svg", "png"] {
            let file = format!("{kind}.{ext}");
            let mut args = vec!["archive", "plot", kind, "a.gpkg", "--out", &file];
            if kind == "series" {
                args.extend(["--location", &location]);
            }
            let out = run_in(tmp.path(), &args);
            assert_eq!(code(&out), 0, "{kind}: {}", stderr(&out));
            let bytes = std::fs::read(tmp.path().join(&file)).unwrap();
            if ext == "png" {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{file}");
                assert!(bytes.len() > 10_000, "{file}: {} bytes", bytes.len());
            } else {
                let svg = String::from_utf8(bytes).unwrap();
                roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{file}: {e}"));
                assert!(svg.contains("<text"), "{file} has titles and labels");
            }
        }
    }
    let out = run_in(tmp.path(), &["archive", "plot", "series", "a.gpkg", "--out", "s.svg"]);
    assert_eq!(code(&out), 2, "series needs a sensor: {}", stderr(&out));
    let out = run_in(
        tmp.path(),
        &["archive", "plot", "series", "a.gpkg", "--out", "s.svg", "--location", "no.such.place"],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(!tmp.path().join("s.svg").exists());

    let out = run_in(tmp.path(), &["archive", "view", "a.gpkg", "--out", "v.html"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let html = std::fs::read_to_string(tmp.path().join("v.html")).unwrap();
    assert!(html.contains("data-day=\"2020-05-04\"") && !html.contains("data-day=\"2020-05-03\""));
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"), "no network");
    assert!(!html.contains("<script src") && !html.contains("<link"), "self-contained");
}

#[test]
fn bad_input_is_one_line_exit_2_and_the_archive_is_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    sample_batch(tmp.path(), "b", "2020-06-01", "2020-06-02");
    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let before = std::fs::read(tmp.path().join("a.gpkg")).unwrap();
    std::fs::write(tmp.path().join("junk.gpkg"), "not a database").unwrap();
    std::fs::write(tmp.path().join("readings-07-06-2020.geojson"), "{\"type\": \"Point\"}")
        .unwrap();
    std::fs::copy(
        tmp.path().join("b/flightpath-01-06-2020.txt"),
        tmp.path().join("flightpath-07-06-2020.txt"),
    )
    .unwrap();
    let cases: &[&[&str]] = &[
        &["archive", "add", "junk.gpkg", "b", "--sample"],
        &["archive", "add", "a.gpkg", "junk.gpkg"],
        &["archive", "add", "a.gpkg", "readings-07-06-2020.geojson", "--sample"],
        &[
            "archive",
            "add",
            "a.gpkg",
            "b/readings-01-06-2020.geojson",
            "--sample",
            "--date",
            "2020-13-01",
        ],
        &[
            "archive",
            "add",
            "a.gpkg",
            "b/readings-01-06-2020.geojson",
            "--sample",
            "--date",
            "2020-06-05",
        ],
        &["archive", "add", "a.gpkg", "missing-dir"],
        &["archive", "check", "junk.gpkg"],
        &["archive", "coverage", "missing.gpkg"],
        &["archive", "export", "a.gpkg", "--format", "csv", "--from", "yesterday"],
    ];
    for args in cases {
        let out = run_in(tmp.path(), args);
        assert_eq!(code(&out), 2, "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.trim_end().ends_with('.'), "{args:?}: {err}");
        assert_eq!(std::fs::read(tmp.path().join("a.gpkg")).unwrap(), before, "{args:?}");
    }
    assert_eq!(std::fs::read(tmp.path().join("junk.gpkg")).unwrap(), b"not a database");
}

/// Starts `aqmaps archive add` holding its transaction open (the test
/// hook), and returns once it says so.
fn add_holding(dir: &Path, args: &[&str], hold_s: u32) -> std::process::Child {
    let mut child = aqmaps()
        .args(args)
        .current_dir(dir)
        .env("AQMAPS_ARCHIVE_HOLD", hold_s.to_string())
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut line = String::new();
    loop {
        line.clear();
        assert!(err.read_line(&mut line).unwrap() > 0, "the add ended before holding");
        if line.contains("holding the transaction") {
            break;
        }
        assert!(Instant::now() < deadline);
    }
    // Keep draining stderr so the child never blocks on it.
    std::thread::spawn(move || {
        let mut s = String::new();
        while err.read_line(&mut s).unwrap_or(0) > 0 {}
    });
    child
}

#[test]
fn a_killed_add_leaves_the_archive_as_it_was() {
    let tmp = tempfile::tempdir().unwrap();
    sample_batch(tmp.path(), "b1", "2020-07-01", "2020-07-02");
    sample_batch(tmp.path(), "b2", "2020-07-03", "2020-07-06");
    // Killed while creating: no archive at all.
    let mut child = add_holding(tmp.path(), &["archive", "add", "new.gpkg", "b1", "--sample"], 60);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!tmp.path().join("new.gpkg").exists());

    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b1", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let before = dump(&tmp.path().join("a.gpkg"));
    // Killed after writing four days' rows, before the commit.
    let mut child = add_holding(tmp.path(), &["archive", "add", "a.gpkg", "b2", "--sample"], 60);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert_eq!(dump(&tmp.path().join("a.gpkg")), before, "the killed add left no trace");
    let out = run_in(tmp.path(), &["archive", "check", "a.gpkg"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stdout));
    if let Some(g) = gdal() {
        g.validate(&tmp.path().join("a.gpkg"));
        assert_eq!(g.count(&tmp.path().join("a.gpkg"), "readings"), 2 * 33);
    }
    // And the add, run again, goes through.
    let out = run_in(tmp.path(), &["archive", "add", "a.gpkg", "b2", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("4 days added"), "{}", stderr(&out));
}

#[test]
fn two_adds_at_once_lose_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    sample_batch(tmp.path(), "b1", "2020-08-01", "2020-08-03");
    sample_batch(tmp.path(), "b2", "2020-08-04", "2020-08-05");
    for target in ["new.gpkg", "old.gpkg"] {
        if target == "old.gpkg" {
            let out = run_in(
                tmp.path(),
                &["archive", "add", "old.gpkg", "b1/readings-01-08-2020.geojson", "--sample"],
            );
            assert_eq!(code(&out), 0, "{}", stderr(&out));
        }
        // The first holds its transaction for 3 s; the second must wait.
        let first = add_holding(tmp.path(), &["archive", "add", target, "b1", "--sample"], 3);
        let second = run_in(tmp.path(), &["archive", "add", target, "b2", "--sample"]);
        assert_eq!(code(&second), 0, "{}", stderr(&second));
        let status = first.wait_with_output().unwrap();
        assert!(status.status.success());
        let path = tmp.path().join(target);
        let a = Archive::open_read(&path).unwrap();
        let days: Vec<String> = a.days().unwrap().iter().map(|d| d.date.to_string()).collect();
        assert_eq!(
            days,
            ["2020-08-01", "2020-08-02", "2020-08-03", "2020-08-04", "2020-08-05"],
            "{target}"
        );
        assert!(verify::check(&a).unwrap().ok());
    }
    let names = crate::util::files(tmp.path());
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn batch_and_fleet_add_as_they_go() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(
        tmp.path(),
        &[
            "batch",
            "--from",
            "2020-09-01",
            "--to",
            "2020-09-03",
            "--start",
            START,
            "--sample",
            "--bound",
            "pairwise",
            "--effort",
            "fast",
            "--out",
            "b",
            "--archive",
            "batch.gpkg",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    // The same as adding the directory afterwards.
    let out = run_in(tmp.path(), &["archive", "add", "after.gpkg", "b", "--sample"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(dump(&tmp.path().join("batch.gpkg")), dump(&tmp.path().join("after.gpkg")));

    // A campus day as a fleet world: one sortie from the depot.
    let out = run_in(
        tmp.path(),
        &["world", "--date", "2020-09-04", "--start", START, "--sample", "-o", "w.geojson"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let out = run_in(
        tmp.path(),
        &[
            "fleet",
            "--world",
            "w.geojson",
            "--out",
            "plan",
            "--effort",
            "fast",
            "--archive",
            "batch.gpkg",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let out = run_in(tmp.path(), &["archive", "add", "after.gpkg", "plan", "--world", "w.geojson"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("1 day added"), "{}", stderr(&out));
    assert_eq!(dump(&tmp.path().join("batch.gpkg")), dump(&tmp.path().join("after.gpkg")));
    let a = Archive::open_read(&tmp.path().join("after.gpkg")).unwrap();
    let fleet_day = a.days().unwrap().pop().unwrap();
    assert_eq!(fleet_day.kind, aqmaps::archive::DayKind::Fleet);
    assert!(fleet_day
        .readings
        .iter()
        .filter(|r| r.sortie.is_some())
        .all(|r| r.depot.as_deref() == Some("start")));
    // A plan directory without its world is refused.
    let out = run_in(tmp.path(), &["archive", "add", "after.gpkg", "plan"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(stderr(&out).contains("--world"), "{}", stderr(&out));
    if let Some(g) = gdal() {
        g.validate(&tmp.path().join("batch.gpkg"));
        assert_eq!(g.count(&tmp.path().join("batch.gpkg"), "readings"), 4 * 33);
    }
}

/// The real-data suite's archive step (`real_data.rs`): every flight of
/// `dir` (written from the real data `web`) into an archive, judged by
/// GDAL, re-added without change, and the outputs made from it.
pub fn archive_real_flights(web: &Path, dir: &Path, days: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("real.gpkg");
    let t = Instant::now();
    let out = aqmaps()
        .args([
            "archive",
            "add",
            a.to_str().unwrap(),
            dir.to_str().unwrap(),
            "--data",
            web.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    eprintln!(
        "archive add of {days} real days: {:.2} s (the bar is 10 s in release)",
        t.elapsed().as_secs_f64()
    );
    assert!(stderr(&out).contains(&format!("{days} days added")), "{}", stderr(&out));
    let before = dump(&a);
    let out = aqmaps()
        .args([
            "archive",
            "add",
            a.to_str().unwrap(),
            dir.to_str().unwrap(),
            "--data",
            web.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        stderr(&out).contains(&format!("0 days added, 0 replaced, {days} unchanged")),
        "{}",
        stderr(&out)
    );
    assert_eq!(dump(&a), before);
    if let Some(g) = gdal() {
        g.validate(&a);
        assert_eq!(g.count(&a, "readings"), days * 33);
        assert_eq!(g.count(&a, "days"), days);
        assert_eq!(g.count(&a, "flights"), days);
    }
    let run = |args: &[&str]| {
        let out = aqmaps().args(args).current_dir(tmp.path()).output().unwrap();
        assert_eq!(code(&out), 0, "{args:?}: {}", stderr(&out));
        out
    };
    run(&["archive", "check", "real.gpkg"]);
    let cov: serde_json::Value =
        serde_json::from_slice(&run(&["archive", "coverage", "real.gpkg", "--json"]).stdout)
            .unwrap();
    assert_eq!(cov["days"], days);
    let sensor = cov["sensors"][0]["location"].as_str().unwrap().to_string();
    run(&["archive", "export", "real.gpkg", "--format", "csv", "-o", "real.csv"]);
    let csv = std::fs::read_to_string(tmp.path().join("real.csv")).unwrap();
    assert_eq!(csv.lines().count(), days * 33 + 1);
    for kind in ["calendar", "series", "capture", "map"] {
        run(&[
            "archive",
            "plot",
            kind,
            "real.gpkg",
            "--out",
            &format!("{kind}.png"),
            "--location",
            &sensor,
        ]);
    }
    run(&["archive", "view", "real.gpkg", "--out", "real.html"]);
}
