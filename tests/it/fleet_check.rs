//! The fleet checker, `aqmaps::check::check_plan` and `aqmaps check --world
//! FILE --dir DIR`, on the committed fleet fixtures (`tests/fixtures/fleet`,
//! written by `examples/make_fleet_fixtures.rs`): every case fires exactly
//! the rules its `cases.tsv` row names, the CLI exits accordingly, and the
//! checker agrees with the independent referee
//! `../shared/tools/validate_fleet.py` on every case (legal, complete, the
//! counts and each issue's and warning's file, line and rule id). Also a
//! generated plan big enough to use the zone and edge indices (checked
//! against the referee too, and timed), and a campus day flown by `aqmaps
//! fly` as a one-sortie plan of the campus world `aqmaps world` writes.
//!
//! Without Python or the referee the agreement tests are skipped, except
//! under CI (the `CI` variable is set), where they fail; so does the campus
//! test without `../shared/webserver`.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use aqmaps::check::{check_plan, Issue, PlanFiles, PlanReport};
use aqmaps::geometry::Point;
use aqmaps::source::{parse_world, read_dir_files};
use serde_json::{json, Value};

use crate::util::{aqmaps, code, stderr, webserver};

/// Every rule id of `validate_fleet.py`.
const RULES: [&str; 29] = [
    "missing-file",
    "stray-file",
    "format",
    "blank-line",
    "sequence",
    "continuity",
    "angle",
    "start",
    "endpoint",
    "too-many-moves",
    "confinement",
    "no-fly-zone",
    "w3w",
    "read-range",
    "read-before-move",
    "return",
    "read-twice",
    "readings-json",
    "readings-structure",
    "extra-feature",
    "marker-count",
    "marker-location",
    "marker-coordinates",
    "marker-color",
    "marker-symbol",
    "linestring",
    "plan-json",
    "incomplete",
    // Warnings.
    "borderline",
];

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fleet")
}

fn world_file() -> PathBuf {
    fixture_dir().join("world.geojson")
}

/// One row of `cases.tsv`.
struct Case {
    name: String,
    rules: BTreeSet<String>,
    warnings: BTreeSet<String>,
    legal: bool,
    complete: bool,
}

impl Case {
    fn dir(&self) -> PathBuf {
        fixture_dir().join(&self.name)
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
            assert_eq!(f.len(), 5, "cases.tsv: {l}");
            Case {
                name: f[0].to_string(),
                rules: set(f[1]),
                warnings: set(f[2]),
                legal: f[3] == "yes",
                complete: f[4] == "yes",
            }
        })
        .collect()
}

/// A plan directory read as the CLI reads it.
fn plan_files(dir: &Path) -> PlanFiles {
    let mut files = PlanFiles::new();
    for (name, contents) in read_dir_files(dir, PlanFiles::is_relevant).unwrap() {
        files.insert(name, contents.unwrap());
    }
    files
}

fn ours(world: &aqmaps::world::World, dir: &Path) -> PlanReport {
    check_plan(&plan_files(dir), world)
}

fn fixture_world() -> aqmaps::world::World {
    parse_world(&std::fs::read_to_string(world_file()).unwrap()).unwrap()
}

fn rule_set(issues: &[Issue]) -> BTreeSet<String> {
    issues.iter().map(|i| i.rule.to_string()).collect()
}

#[test]
fn every_fleet_fixture_fires_exactly_its_rules() {
    let world = fixture_world();
    let mut failures = Vec::new();
    for case in cases() {
        let r = ours(&world, &case.dir());
        let (rules, warnings) = (rule_set(&r.issues), rule_set(&r.warnings));
        if rules != case.rules
            || warnings != case.warnings
            || (r.legal(), r.complete()) != (case.legal, case.complete)
        {
            failures.push(format!(
                "{}: rules {rules:?} (want {:?}), warnings {warnings:?} (want {:?}), legal {} \
                 complete {}",
                case.name,
                case.rules,
                case.warnings,
                r.legal(),
                r.complete()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_fleet_fixtures_cover_every_rule() {
    let cases = cases();
    assert!(cases.iter().any(|c| c.name == "valid" && c.rules.is_empty() && c.complete));
    let covered: BTreeSet<&str> =
        cases.iter().flat_map(|c| c.rules.iter().chain(&c.warnings)).map(String::as_str).collect();
    let missing: Vec<&str> = RULES.iter().copied().filter(|r| !covered.contains(r)).collect();
    assert!(missing.is_empty(), "no fixture fires {missing:?}");
    // Most cases break exactly one rule.
    let single = cases.iter().filter(|c| c.rules.len() == 1).count();
    assert!(single >= 30, "only {single} cases break exactly one rule");
}

/// The fleet referee, or why it cannot run here (a failure under CI).
fn referee() -> Option<PathBuf> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/tools/validate_fleet.py");
    let reason = if !script.is_file() {
        format!("{} not found", script.display())
    } else {
        match Command::new("python3").arg("--version").output() {
            Ok(out) if out.status.success() => return Some(script),
            _ => "python3 does not run".into(),
        }
    };
    assert!(std::env::var_os("CI").is_none(), "the fleet referee must run under CI: {reason}");
    eprintln!("skipping the comparison with validate_fleet.py: {reason}");
    None
}

/// Starts the referee on a plan directory.
fn spawn_referee(script: &Path, world: &Path, dir: &Path) -> std::process::Child {
    Command::new("python3")
        .arg(script)
        .arg("--world")
        .arg(world)
        .arg("--dir")
        .arg(dir)
        .arg("--json")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 starts")
}

/// (file, line, rule) of every issue, sorted.
fn keys(list: &Value) -> Vec<(String, Option<u64>, String)> {
    let mut keys: Vec<_> = list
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

/// The differences between our report and the referee's `--json` output.
fn disagreements(name: &str, ours: &Value, theirs: &Value) -> Vec<String> {
    let mut out = Vec::new();
    for key in [
        "legal",
        "complete",
        "sorties",
        "total_moves",
        "max_sortie_moves",
        "sensors",
        "sensors_read",
        "unreachable",
    ] {
        if ours[key] != theirs[key] {
            out.push(format!(
                "{name}: {key}: ours {}, validate_fleet.py {}",
                ours[key], theirs[key]
            ));
        }
    }
    for key in ["issues", "warnings"] {
        let (a, b) = (keys(&ours[key]), keys(&theirs[key]));
        if a != b {
            out.push(format!("{name}: {key}: ours {a:?}, validate_fleet.py {b:?}"));
        }
    }
    out
}

fn referee_json(child: std::process::Child, what: &str) -> Value {
    let out = child.wait_with_output().unwrap();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{what}: validate_fleet.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn fleet_fixtures_agree_with_validate_fleet_py() {
    let Some(script) = referee() else { return };
    let cases = cases();
    let world = fixture_world();
    let mut problems = Vec::new();
    // A few referee runs at a time (the machine may have two cores).
    for chunk in cases.chunks(8) {
        let children: Vec<_> =
            chunk.iter().map(|c| spawn_referee(&script, &world_file(), &c.dir())).collect();
        for (case, child) in chunk.iter().zip(children) {
            let theirs = referee_json(child, &case.name);
            let mine = ours(&world, &case.dir()).to_json();
            problems.extend(disagreements(&case.name, &mine, &theirs));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn cli_exit_codes_and_output_follow_the_verdict() {
    let world = world_file();
    let library = fixture_world();
    for case in cases() {
        let out = aqmaps()
            .args(["check", "--world"])
            .arg(&world)
            .arg("--dir")
            .arg(case.dir())
            .arg("--json")
            .output()
            .unwrap();
        let want = if case.legal && case.complete { 0 } else { 1 };
        assert_eq!(code(&out), want, "{}: {}", case.name, stderr(&out));
        let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(printed, ours(&library, &case.dir()).to_json(), "{}", case.name);
    }
    // Human output: the issues, the warnings, then the summary line.
    let out = aqmaps()
        .args(["check", "--world"])
        .arg(&world)
        .arg("--dir")
        .arg(fixture_dir().join("angle"))
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("sortie-") && lines[0].contains(" [angle] "), "{text}");
    assert!(lines[lines.len() - 2].starts_with("warning readings.geojson [bad-data]"), "{text}");
    assert!(
        lines[lines.len() - 1].starts_with("SUMMARY sorties=4 total_moves=")
            && lines[lines.len() - 1].contains(" legal=no complete=yes "),
        "{text}"
    );
}

#[test]
fn cli_refuses_bad_worlds_and_directories_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.geojson");
    std::fs::write(&bad, r#"{"type":"FeatureCollection","features":[]}"#).unwrap();
    let valid = fixture_dir().join("valid");
    let run = |world: &Path, dir: &Path| {
        aqmaps().args(["check", "--world"]).arg(world).arg("--dir").arg(dir).output().unwrap()
    };
    for (world, dir, message) in [
        (bad.as_path(), valid.as_path(), "no area"),
        (tmp.path().join("none.geojson").as_path(), valid.as_path(), "cannot read the world file"),
        (world_file().as_path(), tmp.path().join("none").as_path(), "not a directory"),
        (world_file().as_path(), bad.as_path(), "not a directory"),
    ] {
        let out = run(world, dir);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{err}");
        assert!(err.contains(message) && err.lines().count() == 1, "{err}");
        assert!(out.stdout.is_empty());
    }
    // --world belongs to neither the single-flight arguments nor the sources.
    for extra in [&["--date", "2020-01-01"][..], &["--sample"], &["x.txt"]] {
        let out = aqmaps()
            .args(["check", "--world"])
            .arg(world_file())
            .arg("--dir")
            .arg(&valid)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(code(&out), 2, "{extra:?}: {}", stderr(&out));
    }
    // A directory where a sortie file should be is unreadable: missing-file.
    let dir = tmp.path().join("plan");
    std::fs::create_dir(&dir).unwrap();
    for entry in std::fs::read_dir(&valid).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
    }
    std::fs::remove_file(dir.join("sortie-2.txt")).unwrap();
    std::fs::create_dir(dir.join("sortie-2.txt")).unwrap();
    let out = aqmaps()
        .args(["check", "--world"])
        .arg(world_file())
        .arg("--dir")
        .arg(&dir)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(code(&out), 1);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let issue = &v["issues"][0];
    assert_eq!(
        (issue["rule"].as_str(), issue["file"].as_str()),
        (Some("missing-file"), Some("sortie-2.txt"))
    );
    assert!(issue["message"].as_str().unwrap().contains("not a regular file"), "{issue}");
}

// ---------------------------------------------------------------------------------------------
// A generated plan: many sorties, zones (indexed) and area edges (indexed)
// ---------------------------------------------------------------------------------------------

/// The campus move length, the generated world's (it sets no rules).
const U: f64 = 0.0003;

/// One line of a generated sortie: from, heading, to, location read.
type Move = (Point, i64, Point, Option<String>);

/// A world and a legal, complete plan for it: depots on a grid, each
/// sortie flying straight out `leg` moves and straight back (150 moves for
/// `leg` = 75), reading sensors placed half a move beside its path, with
/// small zones a move beside it; the area has a saw-tooth bottom edge of
/// `teeth` teeth and a notch; two more sensors are unreachable (one inside
/// a zone, one in the notch). Returns the world's text and the files.
fn generated_plan(
    depots: (usize, usize),
    sorties_per_depot: usize,
    leg: usize,
    sensors_per_sortie: usize,
    zones_per_sortie: usize,
    teeth: usize,
) -> (String, PlanFiles) {
    let origin = (-3.19, 55.94);
    let at = |x: f64, y: f64| Point::new(origin.0 + x * U, origin.1 + y * U);
    let pos = |p: Point| json!([p.x, p.y]);
    let spacing = (2 * leg + 17) as f64;
    let mut features = Vec::new();
    let mut sensors: Vec<(String, Point)> = Vec::new();
    let mut depot_list = Vec::new();
    let mut sorties: Vec<(String, Vec<Move>)> = Vec::new();
    for i in 0..depots.0 {
        for j in 0..depots.1 {
            let name = format!("d{i}_{j}");
            let centre = at(i as f64 * spacing, j as f64 * spacing);
            depot_list.push((name.clone(), centre));
            for s in 0..sorties_per_depot {
                let heading =
                    (10 * ((s * 36) as f64 / sorties_per_depot as f64).round() as i64) % 360;
                let mut lines = Vec::new();
                let mut here = centre;
                for n in 0..2 * leg {
                    let angle = if n < leg { heading } else { (heading + 180) % 360 };
                    let t = (angle as f64).to_radians();
                    let end = Point::new(here.x + U * t.cos(), here.y + U * t.sin());
                    lines.push((here, angle, end, None));
                    here = end;
                }
                let t = (heading as f64).to_radians();
                let normal = (-t.sin(), t.cos());
                for r in 0..sensors_per_sortie {
                    let k = r * lines.len() / sensors_per_sortie;
                    let side = if k < leg { 0.5 } else { -0.5 };
                    let end = lines[k].2;
                    let location = format!("s{}", sensors.len());
                    let p = Point::new(end.x + side * U * normal.0, end.y + side * U * normal.1);
                    sensors.push((location.clone(), p));
                    lines[k].3 = Some(location);
                }
                for z in 0..zones_per_sortie {
                    let k = 15 + z * (leg - 20) / zones_per_sortie.max(1);
                    let side = if z % 2 == 1 { 1.0 } else { -1.0 };
                    let end = lines[k].2;
                    let c = (end.x + side * U * normal.0, end.y + side * U * normal.1);
                    let h = 0.2 * U;
                    let ring = [(-h, -h), (h, -h), (h, h), (-h, h), (-h, -h)]
                        .map(|(dx, dy)| json!([c.0 + dx, c.1 + dy]));
                    features.push(json!({"type": "Feature",
                        "properties": {"kind": "no-fly", "name": format!("z{}", features.len())},
                        "geometry": {"type": "Polygon", "coordinates": [ring]}}));
                }
                sorties.push((name.clone(), lines));
            }
        }
    }
    let (x0, x1) = (-(leg as f64) - 5.0, (depots.0 - 1) as f64 * spacing + leg as f64 + 5.0);
    let (y0, y1) = (-(leg as f64) - 5.0, (depots.1 - 1) as f64 * spacing + leg as f64 + 5.0);
    let mut ring = vec![pos(at(x0, y1)), pos(at(x0, y0))];
    let tooth = (x1 - x0) / teeth as f64;
    for t in 1..=teeth {
        let x = x0 + tooth * t as f64;
        ring.push(pos(at(x - tooth / 2.0, y0 - 2.0)));
        ring.push(pos(at(x, y0)));
    }
    let notch = if depots.0 > 1 { leg as f64 + 8.0 } else { x1 - 3.0 };
    for (x, y) in [
        (x1, y1),
        (notch + 2.0, y1),
        (notch + 2.0, y0 + 10.0),
        (notch, y0 + 10.0),
        (notch, y1),
        (x0, y1),
    ] {
        ring.push(pos(at(x, y)));
    }
    let zone0 = features[0]["geometry"]["coordinates"][0].clone();
    let centre =
        |c: &Value, k: usize| (c[0][k].as_f64().unwrap() + c[2][k].as_f64().unwrap()) / 2.0;
    let unreachable = [
        ("u0".to_string(), Point::new(centre(&zone0, 0), centre(&zone0, 1))),
        ("u1".to_string(), at(notch + 1.0, y0 + 20.0)),
    ];
    features.insert(
        0,
        json!({"type": "Feature", "properties": {"kind": "area"},
        "geometry": {"type": "Polygon", "coordinates": [ring]}}),
    );
    let readings = ["1", "40", "200", "null"];
    for (k, (location, p)) in sensors.iter().chain(&unreachable).enumerate() {
        let reading = readings[k % 4];
        let battery = if reading == "null" { 5 } else { 50 };
        features.push(json!({"type": "Feature",
            "properties": {"kind": "sensor", "location": location, "battery": battery, "reading": reading},
            "geometry": {"type": "Point", "coordinates": pos(*p)}}));
    }
    for (name, centre) in &depot_list {
        features.push(json!({"type": "Feature", "properties": {"kind": "depot", "name": name},
            "geometry": {"type": "Point", "coordinates": pos(*centre)}}));
    }
    let world_text = json!({"type": "FeatureCollection", "features": features}).to_string();
    let world = parse_world(&world_text).unwrap();

    // The plan directory.
    let mut files = PlanFiles::new();
    let mut map = Vec::new();
    let mut entries = Vec::new();
    for (k, (depot, lines)) in sorties.iter().enumerate() {
        let mut text = String::new();
        for (n, (from, angle, to, read)) in lines.iter().enumerate() {
            let read = read.as_deref().unwrap_or("null");
            writeln!(text, "{},{},{},{angle},{},{},{read}", n + 1, from.x, from.y, to.x, to.y)
                .unwrap();
        }
        files.insert(format!("sortie-{}.txt", k + 1), text);
        let mut line = vec![pos(lines[0].0)];
        line.extend(lines.iter().map(|l| pos(l.2)));
        map.push(json!({"type": "Feature", "properties": {"sortie": k + 1, "depot": depot},
            "geometry": {"type": "LineString", "coordinates": line}}));
        let named: Vec<&str> = lines.iter().filter_map(|l| l.3.as_deref()).collect();
        entries.push(json!({"file": format!("sortie-{}.txt", k + 1), "depot": depot,
            "moves": lines.len(), "sensors": named}));
    }
    for s in world.sensors() {
        let m = s.marker(!s.location.starts_with('u'));
        let mut properties =
            json!({"location": s.location, "rgb-string": m.colour(), "marker-color": m.colour()});
        if let Some(symbol) = m.symbol() {
            properties["marker-symbol"] = symbol.into();
        }
        map.push(json!({"type": "Feature", "properties": properties,
            "geometry": {"type": "Point", "coordinates": pos(s.position)}}));
    }
    files.insert(
        "readings.geojson",
        json!({"type": "FeatureCollection", "features": map}).to_string(),
    );
    let total: usize = sorties.iter().map(|(_, l)| l.len()).sum();
    let summary = json!({"sorties": entries, "total_moves": total, "sensors": world.sensors().len(),
        "sensors_read": sensors.len(), "unreachable": ["u0", "u1"], "lower_bound": null});
    files.insert("plan.json", summary.to_string());
    (world_text, files)
}

/// Writes a world and its plan files into `dir` (`world.geojson`, `plan/`).
fn write_plan(dir: &Path, world_text: &str, files: &PlanFiles) -> (PathBuf, PathBuf) {
    let world = dir.join("world.geojson");
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(&world, world_text).unwrap();
    let plan = dir.join("plan");
    std::fs::create_dir_all(&plan).unwrap();
    for name in files.names() {
        std::fs::write(plan.join(name), files.get(name).unwrap().unwrap()).unwrap();
    }
    (world, plan)
}

#[test]
fn a_generated_plan_with_indexed_zones_and_area_agrees_with_the_referee() {
    // 12 sorties, 480 sensors, 72 zones (indexed), an area of 400+ edges
    // (indexed); legal and complete.
    let (world_text, files) = generated_plan((2, 1), 6, 75, 40, 6, 200);
    let world = parse_world(&world_text).unwrap();
    assert!(world.zones().len() > 16 && world.area().polygon_part().unwrap().vertices().len() > 32);
    let r = check_plan(&files, &world);
    assert!(r.issues.is_empty(), "{:#?}", &r.issues[..r.issues.len().min(5)]);
    assert_eq!(
        (r.sorties.len(), r.total_moves(), r.sensors_read, r.unreachable),
        (12, 1800, 480, 2)
    );

    // One move of sortie 3 clipped into a zone, one of sortie 5 into the
    // saw teeth: the referee must see the same.
    let mut broken = files.clone();
    let text = String::from_utf8(files.get("sortie-1.txt").unwrap().unwrap().to_vec()).unwrap();
    let zone = world.zones()[0].polygon.vertices()[0];
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let fields: Vec<String> = lines[15].split(',').map(str::to_string).collect();
    lines[15] = format!(
        "{},{},{},{},{},{},{}",
        fields[0], fields[1], fields[2], fields[3], zone.x, zone.y, fields[6]
    );
    broken.insert("sortie-1.txt", lines.join("\n") + "\n");
    let r = check_plan(&broken, &world);
    let sortie1: BTreeSet<&str> =
        r.issues.iter().filter(|i| i.file.to_string() == "sortie-1.txt").map(|i| i.rule).collect();
    assert!(sortie1.contains("no-fly-zone") && sortie1.contains("endpoint"), "{sortie1:?}");

    let Some(script) = referee() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (name, files) in [("valid", &files), ("broken", &broken)] {
        let dir = tmp.path().join(name);
        let (world_path, plan) = write_plan(&dir, &world_text, files);
        let theirs = referee_json(spawn_referee(&script, &world_path, &plan), name);
        let mine = check_plan(files, &world).to_json();
        let problems = disagreements(name, &mine, &theirs);
        assert!(problems.is_empty(), "{}", problems.join("\n"));
    }
}

#[test]
fn a_city_sized_plan_checks_quickly() {
    // 10,000 sensors (plus two unreachable), 200 sorties of 150 moves,
    // 2,000 zones, an area of 1,000+ edges.
    let (world_text, files) = generated_plan((10, 2), 10, 75, 50, 10, 500);
    let world = parse_world(&world_text).unwrap();
    let began = Instant::now();
    let r = check_plan(&files, &world);
    let seconds = began.elapsed().as_secs_f64();
    eprintln!(
        "checked {} sorties, {} sensors, {} zones in {seconds:.3} s",
        r.sorties.len(),
        r.sensors,
        world.zones().len()
    );
    assert!(r.issues.is_empty(), "{:#?}", &r.issues[..r.issues.len().min(5)]);
    assert_eq!((r.sorties.len(), r.total_moves(), r.sensors_read), (200, 30_000, 10_000));
    // Well under a second on a quiet machine; generous for a busy one.
    assert!(seconds < 10.0, "{seconds} s");
}

// ---------------------------------------------------------------------------------------------
// A campus day as a one-sortie plan
// ---------------------------------------------------------------------------------------------

/// `aqmaps world` writes the campus day as a world with one depot,
/// `start`; `aqmaps fly` flies it; its flightpath as `sortie-1.txt`, its
/// map with the LineString labelled, and a summary make a plan directory
/// that both checkers call legal and complete.
#[test]
fn a_campus_flight_is_a_legal_complete_one_sortie_plan() {
    let Some(web) = webserver() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let script = referee();
    for (date, start) in [("2020-01-01", "55.9444,-3.1878"), ("2021-06-15", "55.944425,-3.188396")]
    {
        let dir = tmp.path().join(date);
        let (fly_dir, plan) = (dir.join("fly"), dir.join("plan"));
        std::fs::create_dir_all(&fly_dir).unwrap();
        std::fs::create_dir_all(&plan).unwrap();
        let world = dir.join("world.geojson");
        let args = ["--date", date, "--start", start, "--data"];
        let out =
            aqmaps().arg("world").args(args).arg(&web).arg("-o").arg(&world).output().unwrap();
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let out =
            aqmaps().arg("fly").args(args).arg(&web).arg("--out").arg(&fly_dir).output().unwrap();
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let stamp: String = {
            let p: Vec<&str> = date.split('-').collect();
            format!("{}-{}-{}", p[2], p[1], p[0])
        };
        let flightpath =
            std::fs::read_to_string(fly_dir.join(format!("flightpath-{stamp}.txt"))).unwrap();
        std::fs::write(plan.join("sortie-1.txt"), &flightpath).unwrap();
        let mut map: Value = serde_json::from_str(
            &std::fs::read_to_string(fly_dir.join(format!("readings-{stamp}.geojson"))).unwrap(),
        )
        .unwrap();
        for f in map["features"].as_array_mut().unwrap() {
            if f["geometry"]["type"] == "LineString" {
                f["properties"] = json!({"sortie": 1, "depot": "start"});
            }
        }
        std::fs::write(plan.join("readings.geojson"), map.to_string()).unwrap();
        let named: Vec<&str> = flightpath
            .lines()
            .map(|l| l.rsplit(',').next().unwrap())
            .filter(|&l| l != "null")
            .collect();
        let moves = flightpath.lines().count();
        let summary = json!({
            "sorties": [{"file": "sortie-1.txt", "depot": "start", "moves": moves, "sensors": named}],
            "total_moves": moves, "sensors": 33, "sensors_read": named.len(), "unreachable": [],
            "lower_bound": null,
        });
        std::fs::write(plan.join("plan.json"), summary.to_string()).unwrap();

        let out = aqmaps()
            .args(["check", "--world"])
            .arg(&world)
            .arg("--dir")
            .arg(&plan)
            .arg("--json")
            .output()
            .unwrap();
        let mine: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(code(&out), 0, "{date}: {mine}");
        assert_eq!(
            (mine["sensors_read"].as_u64(), mine["total_moves"].as_u64()),
            (Some(33), Some(moves as u64))
        );
        if let Some(script) = &script {
            let theirs = referee_json(spawn_referee(script, &world, &plan), date);
            assert_eq!(
                (theirs["legal"].as_bool(), theirs["complete"].as_bool()),
                (Some(true), Some(true)),
                "{theirs}"
            );
            let problems = disagreements(date, &mine, &theirs);
            assert!(problems.is_empty(), "{}", problems.join("\n"));
        }
    }
}
