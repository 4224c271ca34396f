//! `aqmaps::check` on the broken fixtures (`tests/fixtures/broken`, written
//! by `examples/make_broken_fixtures.rs`): every case fires exactly the rules
//! its `cases.tsv` row names, and the checker agrees with the independent
//! referee `../shared/tools/validate.py` on every case: legality,
//! completeness, counts, the final distance and each issue's file, line and
//! rule id.
//!
//! The referee needs a data directory, so the sample world is dumped into a
//! temporary one. Without Python or the referee the agreement test is
//! skipped, except under CI (the `CI` variable is set), where it fails.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use aqmaps::check::{check_files, FileKind, Issue, Report};
use aqmaps::geometry::Point;
use aqmaps::report::{flightpath_name, readings_name};
use aqmaps::source::{load_day, maps_path, words_path, SampleSource, ZONES_PATH};
use chrono::NaiveDate;
use serde_json::Value;

/// Every rule id `validate.py` has, except `missing-file` (the checker
/// reads no files) and `bad-data` (the sample world has no visited sensor
/// with a good battery and no reading; the unit tests cover it).
const RULES: [&str; 21] = [
    "format",
    "blank-line",
    "sequence",
    "too-many-moves",
    "start",
    "continuity",
    "angle",
    "endpoint",
    "confinement",
    "no-fly-zone",
    "w3w",
    "read-range",
    "readings-json",
    "readings-structure",
    "extra-feature",
    "marker-count",
    "marker-location",
    "marker-coordinates",
    "marker-color",
    "marker-symbol",
    "linestring",
];

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/broken")
}

/// One row of `cases.tsv`.
struct Case {
    name: String,
    date: NaiveDate,
    lat: String,
    lng: String,
    has_readings: bool,
    rules: BTreeSet<String>,
    warnings: BTreeSet<String>,
    complete: bool,
}

impl Case {
    fn start(&self) -> Point {
        Point::new(self.lng.parse().unwrap(), self.lat.parse().unwrap())
    }

    fn flightpath(&self) -> PathBuf {
        fixture_dir().join(&self.name).join(flightpath_name(self.date))
    }

    fn readings(&self) -> Option<PathBuf> {
        self.has_readings.then(|| fixture_dir().join(&self.name).join(readings_name(self.date)))
    }
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(fixture_dir().join("cases.tsv")).unwrap();
    let set = |field: &str| -> BTreeSet<String> {
        if field == "-" {
            BTreeSet::new()
        } else {
            field.split(',').map(str::to_string).collect()
        }
    };
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 8, "cases.tsv: {l}");
            Case {
                name: f[0].to_string(),
                date: f[1].parse().unwrap(),
                lat: f[2].to_string(),
                lng: f[3].to_string(),
                has_readings: f[4] == "yes",
                rules: set(f[5]),
                warnings: set(f[6]),
                complete: f[7] == "yes",
            }
        })
        .collect()
}

fn ours(case: &Case) -> Report {
    let world = load_day(&SampleSource::new(), case.date).unwrap().world;
    let flightpath = std::fs::read_to_string(case.flightpath()).unwrap();
    let readings = case.readings().map(|p| std::fs::read_to_string(p).unwrap());
    check_files(&flightpath, readings.as_deref(), &world, case.start())
}

fn rule_set<'a>(issues: impl IntoIterator<Item = &'a Issue>) -> BTreeSet<String> {
    issues.into_iter().map(|i| i.rule.to_string()).collect()
}

#[test]
fn every_fixture_fires_exactly_its_rules() {
    let mut failures = Vec::new();
    for case in cases() {
        let r = ours(&case);
        let rules = rule_set(r.violations.iter().chain(&r.bad_data));
        let warnings = rule_set(&r.warnings);
        if rules != case.rules || warnings != case.warnings || r.complete() != case.complete {
            failures.push(format!(
                "{}: rules {rules:?} (want {:?}), warnings {warnings:?} (want {:?}), complete {} \
                 (want {})",
                case.name,
                case.rules,
                case.warnings,
                r.complete(),
                case.complete
            ));
        }
        assert_eq!(r.legal(), case.rules.is_empty(), "{}", case.name);
        assert_eq!(r.readings_checked, case.has_readings, "{}", case.name);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_fixtures_cover_every_rule() {
    let cases = cases();
    assert!(cases.iter().any(|c| c.name == "valid" && c.rules.is_empty() && c.complete));
    let broken = cases.iter().filter(|c| !c.rules.is_empty()).count();
    assert!(broken >= 22, "only {broken} broken cases");
    let covered: BTreeSet<&str> = cases.iter().flat_map(|c| &c.rules).map(String::as_str).collect();
    let missing: Vec<&str> = RULES.iter().copied().filter(|r| !covered.contains(r)).collect();
    assert!(missing.is_empty(), "no fixture breaks {missing:?}");
    for c in &cases {
        assert!(c.flightpath().is_file(), "{}", c.flightpath().display());
        assert!(c.readings().is_none_or(|p| p.is_file()), "{}", c.name);
    }
}

/// The referee, or `None` (with the reason) when it cannot run here.
fn referee() -> Result<PathBuf, String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/tools/validate.py");
    if !script.is_file() {
        return Err(format!("{} not found", script.display()));
    }
    match Command::new("python3").arg("--version").output() {
        Ok(out) if out.status.success() => Ok(script),
        _ => Err("python3 does not run".into()),
    }
}

/// Writes the sample world's files for `dates` in the server layout.
fn dump_sample_world(root: &Path, dates: &BTreeSet<NaiveDate>) {
    let source = SampleSource::new();
    let mut paths = vec![ZONES_PATH.to_string()];
    paths.extend(dates.iter().map(|&d| maps_path(d)));
    paths.extend(source.pool().iter().map(|s| words_path(&s.location)));
    for path in paths {
        let file = root.join(&path);
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(&file, source.file(&path).unwrap()).unwrap();
    }
}

/// (file, line, rule) of every issue in a list, sorted.
fn issue_keys(issues: &[Issue]) -> Vec<(String, Option<u64>, String)> {
    let mut keys: Vec<_> = issues
        .iter()
        .map(|i| {
            assert!(matches!(i.file, FileKind::Flightpath | FileKind::Readings), "{i}");
            (i.file.to_string(), i.line.map(|l| l as u64), i.rule.to_string())
        })
        .collect();
    keys.sort();
    keys
}

fn json_issue_keys(value: &Value) -> Vec<(String, Option<u64>, String)> {
    let mut keys: Vec<_> = value
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            let text = |k: &str| i[k].as_str().unwrap().to_string();
            (text("file"), i["line"].as_u64(), text("rule"))
        })
        .collect();
    keys.sort();
    keys
}

#[test]
fn fixtures_agree_with_validate_py() {
    let script = match referee() {
        Ok(script) => script,
        Err(reason) if std::env::var_os("CI").is_some() => {
            panic!("the referee must run under CI: {reason}")
        }
        Err(reason) => {
            eprintln!("skipping the comparison with validate.py: {reason}");
            return;
        }
    };
    let cases = cases();
    let data = tempfile::tempdir().unwrap();
    dump_sample_world(data.path(), &cases.iter().map(|c| c.date).collect());

    // Start every referee run first, then collect them.
    let children: Vec<_> = cases
        .iter()
        .map(|case| {
            let mut cmd = Command::new("python3");
            cmd.arg(&script)
                .arg("--data")
                .arg(data.path())
                .arg("--date")
                .arg(case.date.to_string())
                .arg("--start")
                .arg(format!("{},{}", case.lat, case.lng))
                .arg("--flightpath")
                .arg(case.flightpath())
                .arg("--json")
                .stdout(Stdio::piped())
                .stderr(Stdio::piped());
            if let Some(readings) = case.readings() {
                cmd.arg("--readings").arg(readings);
            }
            cmd.spawn().expect("python3 starts")
        })
        .collect();

    let mut disagreements = Vec::new();
    for (case, child) in cases.iter().zip(children) {
        let out = child.wait_with_output().unwrap();
        assert!(
            matches!(out.status.code(), Some(0 | 1)),
            "{}: validate.py failed: {}",
            case.name,
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
        let r = ours(case);
        let mine = r.to_json();
        let mut differ = |what: &str, a: String, b: String| {
            if a != b {
                disagreements.push(format!("{}: {what}: ours {a}, validate.py {b}", case.name));
            }
        };
        for key in ["valid", "complete", "moves", "sensors_read", "returned", "readings_checked"] {
            differ(key, mine[key].to_string(), theirs[key].to_string());
        }
        // Exact agreement on the final distance (both are the correctly
        // rounded square root of the correctly rounded squared distance).
        differ(
            "final_distance",
            format!("{:?}", r.final_distance),
            format!("{:?}", theirs["final_distance"].as_f64()),
        );
        for (key, list) in
            [("violations", &r.violations), ("bad_data", &r.bad_data), ("warnings", &r.warnings)]
        {
            differ(
                key,
                format!("{:?}", issue_keys(list)),
                format!("{:?}", json_issue_keys(&theirs[key])),
            );
        }
    }
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n"));
}
