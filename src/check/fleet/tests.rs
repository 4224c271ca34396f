//! Unit tests for plan directories: the report's API, and the decisions
//! that the committed fixtures (`tests/fixtures/fleet`, compared with
//! `validate_fleet.py` in `tests/it/fleet_check.rs`) do not reach.

use serde_json::{json, Value};

use super::*;
use crate::flight::{Flight, FlightBuilder};
use crate::geometry::Heading;
use crate::geometry::Point;
use crate::source::parse_world;

/// A rectangle area (so a `Rect`), campus rules, sensors `a.b.c` 0.0004
/// north of the depots and `far.far.far` out of reach, and depots `one`
/// and `two` at the same point plus `three` elsewhere.
fn world() -> World {
    let text = json!({
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {"kind": "area"}, "geometry": {"type": "Polygon",
             "coordinates": [[[-3.2, 55.9], [-3.1, 55.9], [-3.1, 56.0], [-3.2, 56.0], [-3.2, 55.9]]]}},
            {"type": "Feature", "properties": {"kind": "sensor", "location": "a.b.c", "battery": 50,
             "reading": "10"}, "geometry": {"type": "Point", "coordinates": [-3.15, 55.9504]}},
            {"type": "Feature", "properties": {"kind": "sensor", "location": "far.far.far",
             "battery": 50, "reading": "10"}, "geometry": {"type": "Point",
             "coordinates": [-3.11, 55.99]}},
            {"type": "Feature", "properties": {"kind": "depot", "name": "one"},
             "geometry": {"type": "Point", "coordinates": [-3.15, 55.95]}},
            {"type": "Feature", "properties": {"kind": "depot", "name": "two"},
             "geometry": {"type": "Point", "coordinates": [-3.15, 55.95]}},
            {"type": "Feature", "properties": {"kind": "depot", "name": "three"},
             "geometry": {"type": "Point", "coordinates": [-3.16, 55.95]}},
        ],
    });
    parse_world(&text.to_string()).unwrap()
}

/// North and back from depot `depot`, reading `a.b.c` if `read`.
fn out_and_back(w: &World, depot: usize, read: bool) -> Flight {
    let mut b = FlightBuilder::new(w, w.depots()[depot].position).unwrap();
    b.step(Heading::new(90).unwrap(), read.then_some(0)).unwrap();
    b.step(Heading::new(270).unwrap(), None).unwrap();
    b.finish()
}

/// The plan directory of `sorties` (depot name, flight), with its map and
/// summary as a planner would write them.
fn plan_files(w: &World, sorties: &[(&str, &Flight)], unreachable: &[&str]) -> PlanFiles {
    let mut files = PlanFiles::new();
    let mut read = vec![false; w.sensors().len()];
    let mut features = Vec::new();
    let mut entries = Vec::new();
    for (k, (depot, flight)) in sorties.iter().enumerate() {
        let mut text = Vec::new();
        crate::report::write_flightpath(&mut text, flight, w).unwrap();
        files.insert(sortie_name(k + 1), text);
        let line: Vec<[f64; 2]> = flight.positions().iter().map(|p| [p.x, p.y]).collect();
        features.push(json!({"type": "Feature", "properties": {"sortie": k + 1, "depot": depot},
                             "geometry": {"type": "LineString", "coordinates": line}}));
        let named: Vec<&str> = flight
            .moves()
            .iter()
            .filter_map(|m| m.read)
            .map(|i| &*w.sensors()[i].location)
            .collect();
        for m in flight.moves() {
            if let Some(i) = m.read {
                read[i] = true;
            }
        }
        entries.push(json!({"file": sortie_name(k + 1), "depot": depot,
                            "moves": flight.moves().len(), "sensors": named}));
    }
    for (s, &r) in w.sensors().iter().zip(&read) {
        let m = s.marker(r);
        let mut properties = json!({"location": s.location, "rgb-string": m.colour(),
                                    "marker-color": m.colour()});
        if let Some(symbol) = m.symbol() {
            properties["marker-symbol"] = symbol.into();
        }
        features.push(json!({"type": "Feature", "properties": properties, "geometry":
                             {"type": "Point", "coordinates": [s.position.x, s.position.y]}}));
    }
    let map = json!({"type": "FeatureCollection", "features": features});
    files.insert(READINGS_FILE, map.to_string());
    let total: usize = sorties.iter().map(|(_, f)| f.moves().len()).sum();
    let summary = json!({"sorties": entries, "total_moves": total, "sensors": w.sensors().len(),
                         "sensors_read": read.iter().filter(|&&r| r).count(),
                         "unreachable": unreachable, "lower_bound": 2});
    files.insert(PLAN_FILE, summary.to_string());
    files
}

#[track_caller]
fn rules(report: &PlanReport, want: &[&str]) {
    let mut got: Vec<&str> = report.issues.iter().map(|i| i.rule).collect();
    got.sort_unstable();
    got.dedup();
    assert_eq!(got, want, "{:#?}", report.issues);
}

fn text(files: &PlanFiles, name: &str) -> String {
    String::from_utf8(files.get(name).unwrap().unwrap().to_vec()).unwrap()
}

#[test]
fn a_valid_plan_is_legal_and_complete_with_the_referees_keys() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let files = plan_files(&w, &[("one", &f)], &["far.far.far"]);
    let r = check_plan(&files, &w);
    rules(&r, &[]);
    assert!(r.legal() && r.complete() && r.warnings.is_empty());
    assert_eq!((r.sorties.len(), r.total_moves(), r.max_sortie_moves()), (1, 2, 2));
    assert_eq!((r.sensors, r.sensors_read, r.unreachable), (2, 1, 1));
    let s = &r.sorties[0];
    assert_eq!((s.number, s.present, s.depot.as_deref(), s.reads), (1, true, Some("one"), 1));
    assert_eq!(
        r.summary_line(),
        "SUMMARY sorties=1 total_moves=2 sensors=2 read=1 unreachable=1 legal=yes complete=yes \
         max_sortie_moves=2"
    );
    let json = r.to_json();
    let mut keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "complete",
            "issues",
            "legal",
            "max_sortie_moves",
            "sensors",
            "sensors_read",
            "sorties",
            "total_moves",
            "unreachable",
            "warnings"
        ]
    );
    assert_eq!(json["sorties"], 1);
}

#[test]
fn of_depots_sharing_a_point_the_one_plan_json_names_is_the_sortie_s() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    // Flown from the point of `one` and `two`: either name is right.
    for name in ["one", "two"] {
        let r = check_plan(&plan_files(&w, &[(name, &f)], &["far.far.far"]), &w);
        rules(&r, &[]);
        assert_eq!(r.sorties[0].depot.as_deref(), Some(name));
    }
    // Not `three`: plan.json and the LineString say so.
    let r = check_plan(&plan_files(&w, &[("three", &f)], &["far.far.far"]), &w);
    rules(&r, &["linestring", "plan-json"]);
    assert_eq!(r.sorties[0].depot.as_deref(), Some("one"), "the first depot at the point");
}

#[test]
fn issues_name_the_plan_files() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let mut files = plan_files(&w, &[("one", &f)], &["far.far.far"]);
    let first = text(&files, "sortie-1.txt");
    files.insert("sortie-1.txt", first.replacen(",null", ",x.y.z", 1));
    let r = check_plan(&files, &w);
    rules(&r, &["plan-json", "w3w"]);
    assert_eq!(r.issues[0].to_string().split(" [").next(), Some("sortie-1.txt:2"));
    assert!(r.issues[1].to_string().starts_with("plan.json [plan-json] sorties[0].sensors"));
    assert_eq!(r.to_json()["issues"][0]["file"], "sortie-1.txt");
}

#[test]
fn a_rectangle_area_holds_the_whole_segment() {
    // validate_fleet.py judges any area as a polygon: a move that starts
    // outside the rectangle and ends inside crosses its boundary.
    let w = world();
    let d = w.depots()[0].position;
    let outside = Point::new(-3.2000001, 55.95);
    let inside = Point::new(outside.x + 0.0003, outside.y);
    let text = format!(
        "1,{},{},90,{},{},null\n2,{},{},0,{},{},null\n",
        d.x,
        d.y,
        d.x,
        d.y + 0.0003,
        outside.x,
        outside.y,
        inside.x,
        inside.y
    );
    let mut files = plan_files(&w, &[("one", &out_and_back(&w, 0, false))], &[]);
    files.insert("sortie-1.txt", text);
    let r = check_plan(&files, &w);
    let line2: Vec<&str> = r.issues.iter().filter(|i| i.line == Some(2)).map(|i| i.rule).collect();
    assert_eq!(line2, ["continuity", "confinement", "return"], "{:#?}", r.issues);
}

#[test]
fn sortie_file_names() {
    for (name, like, number) in [
        ("sortie-1.txt", true, Some(Some(1))),
        ("sortie-100000.txt", true, Some(Some(100_000))),
        ("sortie-100001.txt", true, Some(None)),
        ("sortie-99999999999999999999999.txt", true, Some(None)),
        ("sortie-0.txt", true, None),
        ("sortie-01.txt", true, None),
        ("sortie-.txt", true, None),
        ("sortie-1.txt.bak", false, None),
        ("sortie-a\nb.txt", false, None),
        ("sortie-a\rb.txt", true, None),
        ("Sortie-1.txt", false, None),
        ("plan.json", false, None),
    ] {
        assert_eq!((sortie_like(name), sortie_number(name)), (like, number), "{name:?}");
    }
    assert!(PlanFiles::is_relevant("readings.geojson") && PlanFiles::is_relevant("sortie-x.txt"));
    assert!(!PlanFiles::is_relevant("map.png"));
}

#[test]
fn missing_unreadable_and_stray_files() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let mut files = plan_files(&w, &[("one", &f)], &["far.far.far"]);
    files.insert_unreadable("sortie-1.txt", "not a regular file");
    files.insert("sortie-2.txt", "");
    files.insert("sortie-1000000.txt", "");
    let r = check_plan(&files, &w);
    rules(
        &r,
        &["incomplete", "marker-color", "marker-symbol", "missing-file", "plan-json", "stray-file"],
    );
    let strays: Vec<String> =
        r.issues.iter().filter(|i| i.rule == "stray-file").map(|i| i.file.to_string()).collect();
    assert_eq!(strays, ["sortie-2.txt", "sortie-1000000.txt"]);
    assert!(r.issues.iter().any(|i| i.message == "cannot read sortie-1.txt: not a regular file"));
    assert!(!r.sorties[0].present);

    // Without plan.json the sorties are the files up to the largest K.
    assert!(files.remove(PLAN_FILE));
    let r = check_plan(&files, &w);
    assert_eq!(r.sorties.len(), 2);
    assert!(r.issues.iter().any(|i| i.rule == "format" && i.file == FileKind::Sortie(2)));
}

#[test]
fn reads_count_once_across_sorties_and_only_after_a_move() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let r = check_plan(&plan_files(&w, &[("one", &f), ("two", &f)], &["far.far.far"]), &w);
    rules(&r, &["read-twice"]);
    let twice = r.issues.iter().find(|i| i.rule == "read-twice").unwrap();
    assert_eq!((twice.file.clone(), twice.line), (FileKind::Sortie(2), Some(1)));
    assert_eq!((r.sorties[0].reads, r.sorties[1].reads), (1, 0));

    // A sortie whose first line stays put reads before moving.
    let d = w.depots()[0].position;
    let mut files = plan_files(&w, &[("one", &f)], &["far.far.far"]);
    let moved = text(&files, "sortie-1.txt").replacen("1,", "2,", 1).replacen("\n2,", "\n3,", 1);
    files.insert("sortie-1.txt", format!("1,{},{},0,{},{},a.b.c\n{moved}", d.x, d.y, d.x, d.y));
    let r = check_plan(&files, &w);
    let first: Vec<&str> = r.issues.iter().filter(|i| i.line == Some(1)).map(|i| i.rule).collect();
    assert_eq!(first, ["endpoint", "read-before-move"]);
}

#[test]
fn unreachable_needs_the_referees_proof() {
    let w = world();
    let f = out_and_back(&w, 0, false);
    // a.b.c is 0.0004 from a depot: listing it is not enough.
    let r = check_plan(&plan_files(&w, &[("one", &f)], &["a.b.c", "far.far.far"]), &w);
    rules(&r, &["incomplete"]);
    assert!(r.legal() && !r.complete());
    let r = check_plan(&plan_files(&w, &[("one", &f)], &["far.far.far"]), &w);
    rules(&r, &["incomplete"]);
    assert!(r.issues[0].message.contains("neither read nor listed"));

    // The campus bound: (150·(0.0003 + 2·1e-9 + 2·1e-12) + 0.0003)/2 + 0.0002.
    let b = ReachBound::new(&w);
    let expected = (150.0 * (0.0003 + 2e-9 + 2e-12) + 0.0003) / 2.0 + 0.0002;
    assert!((b.float - expected).abs() < 1e-15, "{} vs {expected}", b.float);
    let far = &w.sensors()[1];
    assert!(provably_unreachable(&Context::new(&w), &b, far));
}

#[test]
fn a_lower_bound_above_a_legal_complete_plan_is_refused() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let mut files = plan_files(&w, &[("one", &f)], &["far.far.far"]);
    let summary = text(&files, PLAN_FILE).replace("\"lower_bound\":2", "\"lower_bound\":3");
    files.insert(PLAN_FILE, summary);
    let r = check_plan(&files, &w);
    rules(&r, &["plan-json"]);
    assert!(r.issues[0].message.contains("lower_bound 3 exceeds total_moves 2"));
    for bad in ["-1", "1.5", "\"2\"", "true"] {
        let summary =
            text(&files, PLAN_FILE).replace("\"lower_bound\":3", &format!("\"lower_bound\":{bad}"));
        let mut files = files.clone();
        files.insert(PLAN_FILE, summary);
        rules(&check_plan(&files, &w), &["plan-json"]);
    }
}

#[test]
fn arbitrary_edits_never_panic() {
    let w = world();
    let f = out_and_back(&w, 0, true);
    let base = plan_files(&w, &[("one", &f), ("three", &out_and_back(&w, 2, false))], &[]);
    let alphabet: Vec<char> = "0123456789-.,eE+ \n\r\"{}[]:nulsoritde#é".chars().collect();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    let names: Vec<String> = base.names().map(str::to_string).collect();
    for _ in 0..300 {
        let mut files = base.clone();
        let name = &names[next(names.len())];
        let mut chars: Vec<char> = text(&files, name).chars().collect();
        for _ in 0..1 + next(4) {
            let at = next(chars.len());
            match next(3) {
                0 => chars[at] = alphabet[next(alphabet.len())],
                1 => chars.insert(at, alphabet[next(alphabet.len())]),
                _ => drop(chars.remove(at)),
            }
        }
        files.insert(name.clone(), chars.into_iter().collect::<String>());
        let r = check_plan(&files, &w);
        assert!(r.to_json().is_object());
    }
}

#[test]
fn a_line_across_the_world_meets_every_zone_on_its_way() {
    // 20 small zones in a row (so the world indexes them) and a written
    // line through all of them: the long-segment path finds every one.
    let w = parse_world(&world_text_with_zones(20)).unwrap();
    let d = w.depots()[0].position;
    let text = format!("1,{},{},0,{},{},null\n", d.x, d.y, -3.11, d.y);
    let mut files =
        plan_files(&w, &[("one", &out_and_back(&w, 0, false))], &["a.b.c", "far.far.far"]);
    files.insert("sortie-1.txt", text);
    let r = check_plan(&files, &w);
    let zones = r.issues.iter().filter(|i| i.rule == "no-fly-zone").count();
    assert_eq!(zones, 20, "{:#?}", r.issues);
}

/// [`world`] with `n` small zones east of the depots, on their latitude.
fn world_text_with_zones(n: usize) -> String {
    let base = world();
    let mut v: Value = serde_json::from_str(&crate::source::world_to_geojson(&base)).unwrap();
    let features = v["features"].as_array_mut().unwrap();
    for k in 0..n {
        let x = -3.149 + 0.001 * k as f64;
        let ring = json!([
            [x, 55.9499],
            [x + 0.0002, 55.9499],
            [x + 0.0002, 55.9501],
            [x, 55.9501],
            [x, 55.9499]
        ]);
        features.push(
            json!({"type": "Feature", "properties": {"kind": "no-fly", "name": format!("z{k}")},
                             "geometry": {"type": "Polygon", "coordinates": [ring]}}),
        );
    }
    v.to_string()
}

#[test]
fn rationals_become_doubles_at_any_scale() {
    let r = |n: i64, d: i64| BigRational::new(n.into(), d.into());
    assert_eq!(ratio_to_f64(&r(1, 4)), 0.25);
    assert_eq!(ratio_to_f64(&r(3, 1)), 3.0);
    for (x, y) in [(1.0, 3.0), (2.0, 1e-300), (1e-300, 7.0), (12345.678, 0.001)] {
        let q = Dyadic::from_f64(x).to_ratio() / Dyadic::from_f64(y).to_ratio();
        let got = ratio_to_f64(&q);
        assert!((got - x / y).abs() <= 1e-15 * (x / y), "{x} / {y}: {got}");
    }
}
