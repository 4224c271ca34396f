//! `aqmaps world`: synthetic cities (`--generate`) and campus days written as
//! world files, read back by our reader and accepted as worlds by the
//! independent Python referee `../shared/tools/validate_fleet.py`.

use std::path::Path;
use std::process::Command;

use aqmaps::source::{parse_world, world_to_geojson};

use crate::util::{code, files, run_in, shared, stderr};

const START: &str = "55.944425,-3.188396";

/// Runs `aqmaps world --generate ARGS -o FILE` in `dir`; the file's text.
fn generate(dir: &Path, args: &[&str], file: &str) -> String {
    let mut all = vec!["world", "--generate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", file]);
    let out = run_in(dir, &all);
    assert_eq!(code(&out), 0, "{all:?}: {}", stderr(&out));
    std::fs::read_to_string(dir.join(file)).unwrap()
}

#[test]
fn generated_world_files_are_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let a = generate(dir.path(), &["--sensors", "300", "--seed", "4"], "a.geojson");
    let b = generate(dir.path(), &["--sensors", "300", "--seed", "4"], "b.geojson");
    assert!(a == b, "the same seed gave two different files");
    let c = generate(dir.path(), &["--sensors", "300", "--seed", "5"], "c.geojson");
    assert!(a != c, "two seeds gave the same file");
    // The default seed is 1.
    let d = generate(dir.path(), &["--sensors", "300"], "d.geojson");
    let e = generate(dir.path(), &["--sensors", "300", "--seed", "1"], "e.geojson");
    assert!(d == e);
}

#[test]
fn generated_worlds_are_accepted_by_our_reader_and_the_python_referee() {
    let Some(referee) = shared("tools/validate_fleet.py") else { return };
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty-plan");
    std::fs::create_dir(&empty).unwrap();
    for n in [1, 50, 300, 1000] {
        let file = format!("city-{n}.geojson");
        let text = generate(dir.path(), &["--sensors", &n.to_string(), "--seed", "2"], &file);
        let world = parse_world(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(world.sensors().len(), n);
        assert!(!world.depots().is_empty());
        let out = Command::new("python3")
            .arg(&referee)
            .arg("--world")
            .arg(dir.path().join(&file))
            .arg("--dir")
            .arg(&empty)
            .output()
            .expect("python3 runs");
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!text.contains("bad world"), "{file}: {text}");
        assert_eq!(out.status.code(), Some(1), "{file}: the empty plan is incomplete: {text}");
        assert!(text.contains(&format!("SUMMARY sorties=0 total_moves=0 sensors={n} ")), "{text}");
    }
}

#[test]
fn generate_writes_the_requested_city_with_one_summary_line() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["world", "--generate", "--sensors", "200", "--seed", "3", "-o", "x.geojson"];
    let out = run_in(dir.path(), &args);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(files(dir.path()), ["x.geojson"], "nothing else, no temporary file left");
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["x.geojson", "city-200-s3", "200 sensors", "no-fly zones", "2 depots", "moves"] {
        assert!(err.contains(part), "{err:?} should mention {part:?}");
    }
    let world = parse_world(&std::fs::read_to_string(dir.path().join("x.geojson")).unwrap())
        .expect("a valid world");
    assert_eq!((world.sensors().len(), world.depots().len()), (200, 2));
    assert_eq!(world.name(), Some("city-200-s3"));

    let args = ["world", "--generate", "--sensors", "200", "--depots", "5", "-o", "y.geojson"];
    let out = run_in(dir.path(), &args);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let world = parse_world(&std::fs::read_to_string(dir.path().join("y.geojson")).unwrap())
        .expect("a valid world");
    let names: Vec<&str> = world.depots().iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["depot-01", "depot-02", "depot-03", "depot-04", "depot-05"]);
}

#[test]
fn generate_refuses_bad_combinations_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad: [&[&str]; 9] = [
        &["--generate", "--sensors", "5", "--date", "2020-01-01"],
        &["--generate", "--sensors", "5", "--start", START],
        &["--generate", "--sensors", "5", "--sample"],
        &["--generate", "--sensors", "5", "--data", "."],
        &["--generate"],
        &["--generate", "--sensors", "0"],
        &["--generate", "--sensors", "5", "--depots", "0"],
        &["--sensors", "5"],
        &["--seed", "3", "--date", "2020-01-01", "--start", START],
    ];
    for args in bad {
        let mut all = vec!["world"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["-o", "x.geojson"]);
        let out = run_in(dir.path(), &all);
        assert_eq!(code(&out), 2, "{all:?}: {}", stderr(&out));
    }
    let out = run_in(dir.path(), &["world", "-o", "x.geojson"]);
    assert_eq!(code(&out), 2, "--date and --start are needed without --generate");
    assert!(files(dir.path()).is_empty(), "nothing written");
}

#[test]
fn a_campus_day_is_still_written_as_a_world() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["world", "--date", "2020-01-01", "--start", START, "--sample", "-o", "c.geojson"];
    let out = run_in(dir.path(), &args);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let world = parse_world(&std::fs::read_to_string(dir.path().join("c.geojson")).unwrap())
        .expect("a valid world");
    assert_eq!(world.sensors().len(), 33);
    assert_eq!(world.depots()[0].name, "start");
}

#[test]
fn the_example_city_keeps_its_multipolygon_through_a_round_trip() {
    let Some(path) = shared("worlds/city-400.geojson") else { return };
    let world = parse_world(&std::fs::read_to_string(path).unwrap()).expect("the example city");
    let text = world_to_geojson(&world);
    assert_eq!(text.matches("\"MultiPolygon\"").count(), 1);
    let again = parse_world(&text).unwrap();
    assert_eq!(again.zones(), world.zones());
    assert_eq!(again.sensors(), world.sensors());
    assert_eq!(again.depots(), world.depots());
}
