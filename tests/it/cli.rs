//! The command line as a user meets it: both fly forms, bad arguments,
//! exit codes, determinism, and no files on failure.

use crate::util::{code, files, run_in, stderr, webserver};

const START: &str = "55.944425,-3.188396";

#[test]
fn fly_on_the_sample_world_writes_both_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["fly", "--date", "2020-01-01", "--start", START]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(files(dir.path()), ["flightpath-01-01-2020.txt", "readings-01-01-2020.geojson"]);
    let err = stderr(&out);
    assert!(err.contains("33/33 sensors read, returned"), "{err}");
    assert!(err.contains("lower bound"), "{err}");
}

#[test]
fn same_inputs_and_seed_give_identical_bytes() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for d in [&a, &b] {
        let out =
            run_in(d.path(), &["fly", "--date", "2021-03-04", "--start", START, "--seed", "42"]);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
    }
    for f in ["flightpath-04-03-2021.txt", "readings-04-03-2021.geojson"] {
        let x = std::fs::read(a.path().join(f)).unwrap();
        let y = std::fs::read(b.path().join(f)).unwrap();
        assert!(x == y, "{f} differs between two identical runs");
    }
}

#[test]
fn fly_json_lists_low_batteries() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["fly", "--date", "2020-01-01", "--start", START, "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["sensors_read"], 33);
    assert!(v["lower_bound"].as_u64().unwrap() <= v["moves"].as_u64().unwrap());
    let low = v["low_battery"].as_array().unwrap();
    assert!(!low.is_empty(), "the sample day has low batteries");
    assert!(low.iter().all(|s| s["battery"].as_f64().unwrap() < 10.0));
}

#[test]
fn fly_bound_strong_reports_the_stronger_proof() {
    // Same day, same flight: the strong bound is at least the pairwise one
    // and still below the moves, in the summary and in --json.
    let fly = |bound: &str| {
        let dir = tempfile::tempdir().unwrap();
        let args = ["fly", "--date", "2020-01-01", "--start", START, "--json", "--bound", bound];
        let out = run_in(dir.path(), &args);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let (b, m) = (v["lower_bound"].as_u64().unwrap(), v["moves"].as_u64().unwrap());
        assert!(
            stderr(&out).contains(&format!("(lower bound {b}, gap {})", m - b)),
            "{}",
            stderr(&out)
        );
        (b, m)
    };
    let (pairwise, moves) = fly("pairwise");
    let (strong, same) = fly("strong");
    assert_eq!(moves, same);
    assert!(
        pairwise < strong && strong <= moves,
        "pairwise {pairwise}, strong {strong}, moves {moves}"
    );
}

#[track_caller]
fn check_refused(args: &[&str], code_expected: i32, message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), args);
    let err = stderr(&out);
    assert_eq!(code(&out), code_expected, "{args:?}: {err}");
    assert!(err.contains(message), "{args:?}: expected {message:?} in {err:?}");
    assert!(files(dir.path()).is_empty(), "{args:?} left files behind");
    assert!(err.lines().count() <= 3 || code_expected == 2, "{args:?}: message too long: {err}");
}

#[test]
fn spec_form_bad_arguments_are_refused_clearly() {
    check_refused(&["15", "06", "2021", "55.9444", "-3.1878", "5678"], 2, "PORT");
    check_refused(&["31", "02", "2021", "55.9444", "-3.1878", "5678", "80"], 2, "not a valid date");
    check_refused(&["15", "06", "2021", "55.9444", "-3.1878", "5678", "http"], 2, "invalid value");
    check_refused(&["15", "06", "2021", "abc", "-3.1878", "5678", "80"], 2, "invalid value");
    check_refused(
        &["15", "06", "2021", "55.9444", "-3.1878", "5678", "80", "extra"],
        2,
        "unexpected argument",
    );
}

#[test]
fn server_not_running_is_a_clear_data_error() {
    // Bind a port and close it again: nothing listens there.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let p = port.to_string();
    check_refused(&["15", "06", "2021", "55.9444", "-3.1878", "5678", &p], 3, "connection refused");
    check_refused(
        &["15", "06", "2021", "55.9444", "-3.1878", "5678", &p],
        3,
        &format!("http://localhost:{p}/"),
    );
}

#[test]
fn bad_starts_are_refused() {
    // Outside the area (latitude too far north) and on its edge.
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", "55.95,-3.188"],
        2,
        "confinement area",
    );
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", "55.946233,-3.188"],
        2,
        "confinement area",
    );
    // Inside the sample world's "Glass Cube" building.
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", "55.9442,-3.1871"],
        2,
        "no-fly zone Glass Cube",
    );
    check_refused(&["fly", "--date", "2020-01-01", "--start", "55.9442"], 2, "LAT,LON");
}

#[test]
fn bad_dates_and_sources_are_refused() {
    check_refused(&["fly", "--date", "2021-02-31", "--start", START], 2, "YYYY-MM-DD");
    check_refused(
        &["fly", "--date", "2023-01-01", "--start", START],
        3,
        "sample world has no such file",
    );
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", START, "--data", "/no/such/dir"],
        3,
        "not a directory",
    );
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", START, "--sample", "--data", "/tmp"],
        2,
        "cannot be used with",
    );
}

#[test]
fn a_broken_data_directory_names_the_file() {
    let data = tempfile::tempdir().unwrap();
    let sample = aqmaps::source::SampleSource::new();
    let zones = aqmaps::source::ZONES_PATH;
    std::fs::create_dir_all(data.path().join("buildings")).unwrap();
    std::fs::write(data.path().join(zones), sample.file(zones).unwrap()).unwrap();
    let day = data.path().join("maps/2020/01/01");
    std::fs::create_dir_all(&day).unwrap();
    std::fs::write(day.join("air-quality-data.json"), b"[{\"location\": \"a.b.c\", ").unwrap();
    let d = data.path().to_str().unwrap();
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", START, "--data", d],
        3,
        "truncated JSON",
    );
    std::fs::write(
        day.join("air-quality-data.json"),
        br#"[{"location":"no.such.words","battery":50,"reading":"1"}]"#,
    )
    .unwrap();
    check_refused(
        &["fly", "--date", "2020-01-01", "--start", START, "--data", d],
        3,
        "words/no/such/words/details.json: no such file",
    );
}

#[test]
fn help_explains_every_fly_flag() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["fly", "--help"]);
    assert_eq!(code(&out), 0);
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in
        ["--date", "--start", "--seed", "--server", "--data", "--sample", "--out", "--effort"]
    {
        assert!(text.contains(flag), "fly --help does not mention {flag}");
    }
}

#[test]
fn check_subcommand_accepts_our_flight_and_rejects_a_broken_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["fly", "--date", "2020-05-05", "--start", START]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let fp = "flightpath-05-05-2020.txt";
    let rd = "readings-05-05-2020.geojson";
    let ok = run_in(dir.path(), &["check", "--date", "2020-05-05", "--start", START, fp, rd]);
    assert_eq!(code(&ok), 0, "{}", String::from_utf8_lossy(&ok.stdout));
    // Break line 3's heading and check again, as JSON.
    let text = std::fs::read_to_string(dir.path().join(fp)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut f: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    f[3] = "360".into();
    lines[2] = f.join(",");
    std::fs::write(dir.path().join(fp), lines.join("\n") + "\n").unwrap();
    let bad =
        run_in(dir.path(), &["check", "--date", "2020-05-05", "--start", START, fp, rd, "--json"]);
    assert_eq!(code(&bad), 1);
    let v: serde_json::Value = serde_json::from_slice(&bad.stdout).unwrap();
    assert_eq!(v["valid"], false);
    let rules: Vec<&str> =
        v["violations"].as_array().unwrap().iter().map(|x| x["rule"].as_str().unwrap()).collect();
    assert!(rules.contains(&"angle"), "{rules:?}");
}

#[test]
fn batch_on_the_sample_world_summarises_and_writes() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "batch",
            "--from",
            "2020-01-01",
            "--to",
            "2020-01-03",
            "--start",
            START,
            "--json",
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "flights",
        "legal",
        "complete",
        "mean_moves",
        "median_moves",
        "p95_moves",
        "max_moves",
        "mean_plan_seconds",
        "max_plan_seconds",
        "wall_seconds",
        "failures",
        "mean_gap",
        "mean_bound_seconds",
        "bound_above_moves",
    ] {
        assert!(v.get(key).is_some(), "batch --json lacks {key}");
    }
    assert_eq!(v["flights"], 3);
    assert_eq!(v["complete"], 3);
    // batch reports the strong bound by default, and it holds.
    assert_eq!(v["bound_above_moves"], 0);
    assert!(v["mean_bound_seconds"].as_f64().unwrap() > 0.0);
    assert_eq!(files(&dir.path().join("o")).len(), 6);
}

#[test]
fn batch_starts_file_allows_comments() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("starts.txt"),
        "# two starts\n55.944425,-3.188396\n\n55.9430,-3.1900 # south-west\n",
    )
    .unwrap();
    let out = run_in(
        dir.path(),
        &[
            "batch",
            "--from",
            "2020-02-01",
            "--to",
            "2020-02-01",
            "--starts",
            "starts.txt",
            "--json",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["flights"], 2);
}

#[test]
fn fly_from_the_real_data_directory() {
    let Some(web) = webserver() else { return };
    let dir = tempfile::tempdir().unwrap();
    let w = web.to_str().unwrap();
    let out = run_in(dir.path(), &["fly", "--date", "2020-01-01", "--start", START, "--data", w]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("33/33 sensors read, returned"));
}
