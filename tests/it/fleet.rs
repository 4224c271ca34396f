//! `aqmaps fleet`: plan directories that both checkers call legal and
//! complete, byte-identical reruns, the campus as a one-sortie world equal
//! to `fly`, bad worlds refused, and property tests on random small worlds
//! with several depots.

use std::path::{Path, PathBuf};

use aqmaps::check::{check_plan, PlanFiles};
use aqmaps::fleet::{plan_fleet, provably_unreachable, FleetConfig};
use aqmaps::generate::{generate_city, CityParams};
use aqmaps::plan::Effort;
use aqmaps::world::World;
use proptest::prelude::*;

use crate::util::{aqmaps, code, shared, slow_tests_enabled, stderr, webserver};

/// Writes `world` as a world file in `dir`.
fn world_file(dir: &Path, name: &str, world: &World) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, aqmaps::source::world_to_geojson(world)).unwrap();
    path
}

/// Runs `aqmaps fleet` and returns the exit code and stderr.
fn fleet(world: &Path, out: &Path, extra: &[&str]) -> (i32, String) {
    let o = aqmaps()
        .args(["fleet", "--world"])
        .arg(world)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    (code(&o), stderr(&o))
}

/// Every file of a plan directory, by name.
fn read_dir(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The Python referee's verdict: (legal, complete, total moves).
fn referee(world: &Path, dir: &Path) -> Option<(bool, bool, u64)> {
    let tool = shared("tools/validate_fleet.py")?;
    let o = std::process::Command::new("python3")
        .arg(tool)
        .arg("--world")
        .arg(world)
        .arg("--dir")
        .arg(dir)
        .arg("--json")
        .output()
        .expect("python3 runs");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("referee output: {e}: {}", String::from_utf8_lossy(&o.stderr)));
    Some((
        v["legal"].as_bool().unwrap(),
        v["complete"].as_bool().unwrap(),
        v["total_moves"].as_u64().unwrap(),
    ))
}

/// Our checker's verdict on a plan directory.
fn ours(world: &World, dir: &Path) -> aqmaps::check::PlanReport {
    let mut files = PlanFiles::new();
    for (name, bytes) in read_dir(dir) {
        files.insert(name, bytes);
    }
    check_plan(&files, world)
}

#[track_caller]
fn assert_good_plan(world: &World, path: &Path, dir: &Path) {
    let r = ours(world, dir);
    assert!(r.legal() && r.complete(), "ours: {:?}", r.issues.first().map(|i| i.to_string()));
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap();
    let total = plan["total_moves"].as_u64().unwrap();
    if let Some(b) = plan["lower_bound"].as_u64() {
        assert!(b <= total, "bound {b} > total {total}");
    }
    for s in plan["sorties"].as_array().unwrap() {
        assert!(s["moves"].as_u64().unwrap() <= world.rules().max_moves() as u64);
    }
    if let Some((legal, complete, moves)) = referee(path, dir) {
        assert!(legal && complete, "the referee disagrees on {}", dir.display());
        assert_eq!(moves, total);
    }
}

#[test]
fn a_small_generated_city_is_legal_complete_and_the_same_every_time() {
    let tmp = tempfile::tempdir().unwrap();
    let world = generate_city(&CityParams { depots: Some(3), ..CityParams::new(150, 7) });
    let path = world_file(tmp.path(), "city.geojson", &world);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let (c1, e1) = fleet(&path, &a, &["--effort", "fast"]);
    assert!(c1 == 0 || c1 == 4, "exit {c1}: {e1}");
    assert!(e1.contains("sorties from"), "{e1}");
    assert_good_plan(&world, &path, &a);
    let (c2, _) = fleet(&path, &b, &["--effort", "fast", "--jobs", "1"]);
    assert_eq!(c1, c2);
    assert_eq!(read_dir(&a), read_dir(&b), "same world and seed, different bytes");
    // A rerun into the same directory replaces the plan whole.
    let (c3, e3) = fleet(&path, &a, &["--effort", "fast", "--seed", "9"]);
    assert!(c3 == 0 || c3 == 4, "{e3}");
    assert_good_plan(&world, &path, &a);
}

#[test]
fn the_json_summary_matches_plan_json_and_has_timings() {
    let tmp = tempfile::tempdir().unwrap();
    let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(60, 3) });
    let path = world_file(tmp.path(), "city.geojson", &world);
    let out = tmp.path().join("plan");
    let o = aqmaps()
        .args(["fleet", "--effort", "fast", "--json", "--world"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    for key in ["sorties", "total_moves", "sensors", "sensors_read", "unreachable", "lower_bound"] {
        assert_eq!(j[key], plan[key], "{key}");
    }
    assert!(j["timings"]["plan_seconds"].as_f64().unwrap() > 0.0);
    assert_eq!(code(&o) == 4, !plan["unreachable"].as_array().unwrap().is_empty());
}

#[test]
fn bad_worlds_are_refused_with_one_line_and_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let good = aqmaps::source::world_to_geojson(&generate_city(&CityParams::new(20, 1)));
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        w.to_string()
    };
    let first = |w: &serde_json::Value, kind: &str| {
        w["features"]
            .as_array()
            .unwrap()
            .iter()
            .position(|f| f["properties"]["kind"] == kind)
            .unwrap()
    };
    let area = first(&v, "area");
    let sensor = first(&v, "sensor");
    let depot = first(&v, "depot");
    let cases: Vec<(String, &str)> = vec![
        (
            edit(&|w| {
                w["features"].as_array_mut().unwrap().remove(area);
            }),
            "no area",
        ),
        (
            edit(&|w| {
                let a = w["features"][area].clone();
                w["features"].as_array_mut().unwrap().push(a);
            }),
            "several areas",
        ),
        (
            edit(&|w| {
                w["features"][area]["geometry"]["coordinates"] =
                    serde_json::json!([[[0, 0], [1, 1], [1, 0], [0, 1], [0, 0]]]);
            }),
            "self-intersecting",
        ),
        (
            edit(&|w| {
                w["features"][area]["geometry"]["coordinates"] =
                    serde_json::json!([[[0, 0], [1, 1], [0, 0]]]);
            }),
            "degenerate",
        ),
        (
            edit(&|w| {
                w["features"][depot]["geometry"]["coordinates"] = serde_json::json!([100.0, 10.0]);
            }),
            "not strictly inside the area",
        ),
        (
            edit(&|w| {
                let s = w["features"][sensor].clone();
                w["features"].as_array_mut().unwrap().push(s);
            }),
            "duplicate location",
        ),
        (
            edit(&|w| {
                let d = w["features"][depot].clone();
                w["features"].as_array_mut().unwrap().push(d);
            }),
            "duplicate name",
        ),
        (
            edit(&|w| {
                w["features"][sensor]["properties"]["battery"] = serde_json::json!(150);
            }),
            "battery",
        ),
        (
            edit(&|w| {
                w["aqmaps"]["move_length"] = serde_json::json!(-1);
            }),
            "move_length",
        ),
        ("{\"type\": \"FeatureCollection\", \"features\": [".into(), "not valid JSON"),
    ];
    // A depot inside a zone: put it on a zone's first vertex.
    let zone = first(&v, "no-fly");
    let corner = v["features"][zone]["geometry"]["coordinates"][0][0].clone();
    let mut cases = cases;
    if corner.is_array() {
        cases.push((
            edit(&|w| w["features"][depot]["geometry"]["coordinates"] = corner.clone()),
            "no-fly zone",
        ));
    }
    for (k, (text, expected)) in cases.iter().enumerate() {
        let path = tmp.path().join(format!("bad-{k}.geojson"));
        std::fs::write(&path, text).unwrap();
        let out = tmp.path().join(format!("out-{k}"));
        let (c, e) = fleet(&path, &out, &[]);
        assert_eq!(c, 2, "case {k} ({expected}): {e}");
        assert_eq!(e.trim().lines().count(), 1, "case {k}: one line: {e}");
        assert!(e.contains(expected), "case {k}: {e:?} should say {expected:?}");
        assert!(e.contains("bad world"), "{e}");
        assert!(!out.exists(), "case {k}: an output directory was written");
    }
    // A missing world file, and an output directory that is not a plan.
    let (c, e) = fleet(&tmp.path().join("missing.geojson"), &tmp.path().join("o"), &[]);
    assert_eq!(c, 2, "{e}");
    let good_path = tmp.path().join("good.geojson");
    std::fs::write(&good_path, &good).unwrap();
    let busy = tmp.path().join("busy");
    std::fs::create_dir(&busy).unwrap();
    std::fs::write(busy.join("notes.txt"), "mine").unwrap();
    let (c, e) = fleet(&good_path, &busy, &["--effort", "fast"]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("not a plan directory"), "{e}");
    assert_eq!(std::fs::read_to_string(busy.join("notes.txt")).unwrap(), "mine");
}

/// The campus day as a world: one sortie, the same flight as `fly`.
#[test]
fn the_campus_as_a_world_is_one_sortie_equal_to_fly() {
    let Some(web) = webserver() else { return };
    if !slow_tests_enabled() {
        eprintln!("note: campus-as-world suite skipped (set AQMAPS_SLOW_TESTS=1)");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let days: Vec<String> = [2020, 2021]
        .iter()
        .flat_map(|y| (1..=12).map(move |m| format!("{y}-{m:02}-{m:02}")))
        .collect();
    use rayon::prelude::*;
    days.par_iter().for_each(|day| {
        let dir = tmp.path().join(day);
        std::fs::create_dir_all(&dir).unwrap();
        let world = dir.join("world.geojson");
        let start = "55.9444,-3.1878";
        let o = aqmaps()
            .args(["world", "--date", day, "--start", start, "--data"])
            .arg(&web)
            .arg("-o")
            .arg(&world)
            .output()
            .unwrap();
        assert_eq!(code(&o), 0, "{day}: {}", stderr(&o));
        let fly = dir.join("fly");
        std::fs::create_dir(&fly).unwrap();
        let o = aqmaps()
            .args(["fly", "--date", day, "--start", start, "--data"])
            .arg(&web)
            .arg("--out")
            .arg(&fly)
            .output()
            .unwrap();
        assert!(code(&o) == 0 || code(&o) == 4, "{day}: {}", stderr(&o));
        let plan = dir.join("plan");
        let (c, e) = fleet(&world, &plan, &[]);
        assert!(c == 0, "{day}: {e}");
        let sorties: Vec<String> =
            crate::util::files(&plan).into_iter().filter(|f| f.starts_with("sortie-")).collect();
        assert_eq!(sorties, ["sortie-1.txt"], "{day}");
        let (y, m, d) = (&day[0..4], &day[5..7], &day[8..10]);
        let flown =
            std::fs::read_to_string(fly.join(format!("flightpath-{d}-{m}-{y}.txt"))).unwrap();
        let sortie = std::fs::read_to_string(plan.join("sortie-1.txt")).unwrap();
        assert_eq!(sortie, flown, "{day}: the sortie is not fly's flight");
        let w = aqmaps::source::load_world_file(&world).unwrap();
        assert_good_plan(&w, &world, &plan);
    });
}

/// city-400 and a generated 1,000-sensor city at the default effort.
#[test]
fn the_example_city_and_a_generated_thousand_are_legal_and_complete() {
    if !slow_tests_enabled() {
        eprintln!("note: big fleet worlds skipped (set AQMAPS_SLOW_TESTS=1)");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    if let Some(city) = shared("worlds/city-400.geojson") {
        let world = aqmaps::source::load_world_file(&city).unwrap();
        let out = tmp.path().join("city-400");
        let (c, e) = fleet(&city, &out, &[]);
        assert_eq!(c, 0, "{e}");
        assert_good_plan(&world, &city, &out);
    }
    let world = generate_city(&CityParams::new(1000, 1));
    let path = world_file(tmp.path(), "city-1000.geojson", &world);
    let out = tmp.path().join("city-1000");
    let (c, e) = fleet(&path, &out, &["--effort", "fast"]);
    assert!(c == 0 || c == 4, "{e}");
    assert_good_plan(&world, &path, &out);
}

/// A sensor reading 30 with half its battery.
fn sensor_at(location: &str, x: f64, y: f64) -> aqmaps::world::Sensor {
    aqmaps::world::Sensor {
        location: location.into(),
        position: aqmaps::geometry::Point::new(x, y),
        battery: 50.0,
        reading: aqmaps::world::Reading::Value(30.0),
    }
}

/// Plans `world` with the command line, where no sortie can read the
/// sensor `left_out` and no other sensor is left out: exit 4, one warning
/// line for that sensor giving `why` and saying the referee will call the
/// plan incomplete, and the rest written (`plan.json` lists the sensor),
/// legal and incomplete by our checker and by the referee. Returns our
/// checker's report.
fn assert_written_without(world: &World, left_out: &str, why: &str) -> aqmaps::check::PlanReport {
    let tmp = tempfile::tempdir().unwrap();
    let path = world_file(tmp.path(), "world.geojson", world);
    let out = tmp.path().join("plan");
    let (code, err) = fleet(&path, &out, &[]);
    assert_eq!(code, 4, "{err}");
    // One warning for the sensor, saying both why and what the referee
    // will make of it.
    let about: Vec<&str> = err.lines().filter(|l| l.contains(left_out)).collect();
    assert_eq!(about.len(), 1, "{err}");
    assert!(about[0].contains(why), "{err}");
    assert!(about[0].contains("validate_fleet.py will call this plan incomplete"), "{err}");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["unreachable"], serde_json::json!([left_out]));
    assert_eq!(plan["sensors_read"].as_u64(), Some(world.sensors().len() as u64 - 1));
    let r = ours(world, &out);
    assert!(r.legal() && !r.complete());
    if let Some((legal, complete, _)) = referee(&path, &out) {
        assert!(legal && !complete, "the referee agrees: legal, and incomplete");
    }
    r
}

/// A sensor 76 moves out to read range and 75 back from the only depot
/// (151 in all) is within the referee's reach rule (half a sortie, 75.5
/// moves, plus the read range): no plan reads it, and none is complete by
/// the referee. The rest of the day is planned and written all the same,
/// the sensor listed unreachable with the move count in one warning that
/// also says the referee will call the plan incomplete, and the exit code
/// is 4 (a sensor left out); before, the final check refused the whole day
/// as an internal error and nothing was written.
#[test]
fn a_sensor_one_move_out_of_reach_gives_a_written_partial_plan() {
    use aqmaps::geometry::{Area, Point, Rect};
    use aqmaps::world::{Depot, Rules, WorldParts};
    let world = World::build(WorldParts {
        // 0.0228 from the depot: (0.0228 - 0.0002) / 0.0003 = 75.3 moves out
        // and (0.0228 - 0.0005) / 0.0003 = 74.3 back, so 76 + 75.
        sensors: vec![
            sensor_at("near.by.one", 0.003, 0.002),
            sensor_at("one.move.short", 0.0248, 0.002),
        ],
        zones: vec![],
        area: Area::rect(Rect { min_x: 0.0, min_y: 0.0, max_x: 0.03, max_y: 0.004 }),
        rules: Rules::campus(),
        depots: vec![Depot { name: "base".into(), position: Point::new(0.002, 0.002) }],
        name: None,
        date: None,
    })
    .unwrap();
    let r = assert_written_without(&world, "one.move.short", "needs at least 151 moves");
    assert_eq!(r.unproven, vec![1]);
}

/// A sensor 74 + 73 moves from its depot in a straight line, behind a
/// wall whose ends are more than half a sortie away round it: the planner
/// proves it out of reach before any flight and says why in one warning
/// (the referee, which measures straight lines, will call the plan
/// incomplete), and the rest is planned, written and legal.
#[test]
fn a_sensor_behind_a_wall_too_long_to_fly_round_is_set_aside_with_the_reason() {
    use aqmaps::geometry::{Area, Point, Polygon, Rect};
    use aqmaps::world::{Depot, NoFlyZone, Rules, WorldParts};
    let (x0, x1, y0, y1) = (0.0131, 0.0133, 0.006, 0.014);
    let wall = Polygon::new(&[
        Point::new(x0, y0),
        Point::new(x1, y0),
        Point::new(x1, y1),
        Point::new(x0, y1),
    ])
    .unwrap();
    let world = World::build(WorldParts {
        sensors: vec![
            sensor_at("near.by.one", 0.003, 0.01),
            sensor_at("behind.the.wall", 0.0242, 0.01),
        ],
        zones: vec![NoFlyZone { name: "wall".into(), polygon: wall }],
        area: Area::rect(Rect { min_x: 0.0, min_y: 0.0, max_x: 0.03, max_y: 0.02 }),
        rules: Rules::campus(),
        depots: vec![Depot { name: "base".into(), position: Point::new(0.002, 0.01) }],
        name: None,
        date: None,
    })
    .unwrap();
    let why =
        "every way round the no-fly zones from a depot to it and back needs at least 151 moves";
    assert_written_without(&world, "behind.the.wall", why);
}

fn cases() -> u32 {
    std::env::var("AQMAPS_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(12)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// Random small worlds with several depots and a short move limit (so
    /// days need several sorties): every plan passes the checker, every
    /// sensor is read once or provably unreachable, no sortie is over the
    /// limit, and the bound is below the total.
    #[test]
    fn random_small_worlds_give_legal_complete_plans(
        sensors in 1usize..40,
        seed in 0u64..10_000,
        depots in 1usize..4,
        limit in 30usize..150,
    ) {
        let world = generate_city(&CityParams { depots: Some(depots), ..CityParams::new(sensors, seed) })
            .with_max_moves(limit);
        let plan = plan_fleet(&world, &FleetConfig { seed, effort: Effort::Fast }, &|_, _| {}).unwrap();
        let files = aqmaps::run::day::render(&plan, &world).unwrap();
        let mut view = PlanFiles::new();
        for (name, bytes) in &files {
            view.insert(name.clone(), bytes.clone());
        }
        let r = check_plan(&view, &world);
        prop_assert!(r.legal(), "{:?}", r.issues.first().map(|i| i.to_string()));
        if limit == 150 {
            prop_assert!(r.complete(), "{:?}", r.issues.first().map(|i| i.to_string()));
        }
        let mut reads = vec![0usize; world.sensors().len()];
        for s in &plan.sorties {
            prop_assert!(s.flight.moves().len() <= limit);
            prop_assert!(s.flight.returned());
            for m in s.flight.moves() {
                if let Some(i) = m.read {
                    reads[i] += 1;
                }
            }
        }
        for (i, &n) in reads.iter().enumerate() {
            prop_assert!(n <= 1, "sensor {i} read {n} times");
            if n == 0 {
                // Unread: listed unreachable; the generator makes every
                // sensor readable with 150 moves, so with a shorter limit
                // a sensor may be too far, and then it must be listed.
                prop_assert!(plan.unreachable.iter().any(|(k, _)| *k == i), "sensor {i} neither read nor listed");
                if limit == 150 {
                    prop_assert!(provably_unreachable(&world, i).is_some(), "sensor {i} left out");
                }
            }
        }
        if let Some(b) = plan.lower_bound {
            prop_assert!(b <= plan.total_moves(), "bound {b} > {}", plan.total_moves());
        }
    }
}

/// Real building geometry (`tests/fixtures/real/helsinki-square.geojson`,
/// © OpenStreetMap contributors): the railway square of central Helsinki,
/// walled in by merged blocks with slits a line passes but 10° headings do
/// not. Every sensor is read, both checkers agree, and the plan is within
/// 1.6 × its proven lower bound (144 moves in one sortie against 97; 169
/// in 2 sorties before its sensor in a narrow street had an estimate, so
/// that no route took it; 204 in 3 when the test was written; before issue
/// 22's passage test the estimates sent flights into the slits and the day
/// flew 609 moves in 12 sorties, 11 of one sensor).
#[test]
fn a_real_city_square_reads_every_sensor_within_a_factor_of_its_bound() {
    if !slow_tests_enabled() {
        eprintln!("skipped: set AQMAPS_SLOW_TESTS=1 (a real-geometry fleet day, ~10 s)");
        return;
    }
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/real/helsinki-square.geojson");
    let world = aqmaps::source::load_world_file(&path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("plan");
    let (c, e) = fleet(&path, &out, &[]);
    assert_eq!(c, 0, "{e}");
    assert_good_plan(&world, &path, &out);
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["sensors_read"], plan["sensors"]);
    let total = plan["total_moves"].as_f64().unwrap();
    let bound = plan["lower_bound"].as_f64().unwrap();
    assert!(total <= 1.6 * bound, "{total} moves against a lower bound of {bound}");
    // No sortie reads a single sensor that another sortie could carry: for
    // each such sensor and every other sortie, one flight of both (flown
    // here by the single-flight planner, from that sortie's depot, in the
    // whole world) must not fit in the move limit within the two
    // sorties' moves.
    let index = |name: &str| world.sensors().iter().position(|s| s.location == name).unwrap();
    let sorties: Vec<(usize, Vec<usize>, usize)> = plan["sorties"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let depot = world.depots().iter().position(|d| d.name == s["depot"]).unwrap();
            let read = s["sensors"].as_array().unwrap();
            let read = read.iter().map(|v| index(v.as_str().unwrap())).collect();
            (depot, read, s["moves"].as_u64().unwrap() as usize)
        })
        .collect();
    let limit = world.rules().max_moves();
    let cfg = aqmaps::plan::PlanConfig { seed: 5678, effort: Effort::Default };
    let mut could_share = Vec::new();
    for (k, (_, single, alone)) in sorties.iter().enumerate().filter(|(_, s)| s.1.len() == 1) {
        for (h, (depot, read, moves)) in sorties.iter().enumerate().filter(|&(h, _)| h != k) {
            let mut both = read.clone();
            both.push(single[0]);
            both.sort_unstable();
            let sub = world.restricted(&both, None);
            let from = world.depots()[*depot].position;
            let flown = aqmaps::plan::plan_complete(&sub, from, &cfg).unwrap();
            if let Some(f) = flown.filter(|f| f.moves().len() <= limit.min(moves + alone)) {
                could_share.push(format!(
                    "sortie {} ({} moves) could carry sortie {}'s sensor in {} moves",
                    h + 1,
                    moves,
                    k + 1,
                    f.moves().len()
                ));
            }
        }
    }
    assert!(could_share.is_empty(), "{could_share:#?}");
}
