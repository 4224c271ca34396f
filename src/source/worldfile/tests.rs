//! Unit tests for world files: every bad world of `FLEET.md` is refused
//! with one line naming the feature; good worlds keep their numbers.

use super::*;

/// A small valid world: a square area, one zone, two sensors, one depot;
/// `extra` features are appended and `aqmaps` replaces the rules member.
fn world_text(extra: &[&str], aqmaps: &str) -> String {
    let mut features = vec![
        r#"{"type":"Feature","properties":{"kind":"area"},"geometry":{"type":"Polygon","coordinates":[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]}}"#.to_string(),
        r#"{"type":"Feature","properties":{"kind":"no-fly","name":"block"},"geometry":{"type":"Polygon","coordinates":[[[0.004,0.004],[0.006,0.004],[0.006,0.006],[0.004,0.006],[0.004,0.004]]]}}"#.to_string(),
        r#"{"type":"Feature","properties":{"kind":"sensor","location":"a.b.c","battery":50,"reading":"12.5"},"geometry":{"type":"Point","coordinates":[0.002,0.002]}}"#.to_string(),
        r#"{"type":"Feature","properties":{"kind":"sensor","location":"d.e.f","battery":5.5,"reading":"null"},"geometry":{"type":"Point","coordinates":[0.008,0.008]}}"#.to_string(),
        r#"{"type":"Feature","properties":{"kind":"depot","name":"home"},"geometry":{"type":"Point","coordinates":[0.001,0.009]}}"#.to_string(),
        r#"{"type":"Feature","properties":{"kind":"note","text":"ignored"},"geometry":null}"#.to_string(),
    ];
    features.extend(extra.iter().map(|s| s.to_string()));
    format!(r#"{{"type":"FeatureCollection",{aqmaps}"features":[{}]}}"#, features.join(","))
}

#[track_caller]
fn refused(text: &str, expected: &[&str]) {
    let err = parse_world(text).expect_err("a bad world");
    assert!(!err.contains('\n'), "one line: {err}");
    for part in expected {
        assert!(err.contains(part), "{err:?} should mention {part:?}");
    }
}

#[test]
fn a_good_world_is_read_with_its_rules_and_kinds() {
    let w = parse_world(&world_text(&[], "")).unwrap();
    assert_eq!(w.sensors().len(), 2);
    assert_eq!(w.zones().len(), 1);
    assert_eq!(w.depots().len(), 1);
    assert_eq!(w.depots()[0].name, "home");
    assert_eq!(w.rules(), &Rules::campus());
    assert!(w.area().as_rect().is_none(), "a pentagon stays a polygon");
    assert_eq!(w.sensors()[1].reading, Reading::Missing("null".into()));

    let aq = r#""aqmaps":{"move_length":0.0005,"read_range":2.5e-4,"max_moves":90,"name":"Testville","date":"2024-05-01"},"#;
    let w = parse_world(&world_text(&[], aq)).unwrap();
    assert_eq!(w.rules().move_length(), 0.0005);
    assert_eq!(w.rules().read_range(), 0.00025);
    assert_eq!(w.rules().return_range(), 0.0003, "absent fields take the campus values");
    assert_eq!(w.rules().max_moves(), 90);
    assert_eq!(w.rules().exact()[1], "2.5e-4", "the decimal as written");
    assert_eq!((w.name(), w.date()), (Some("Testville"), Some("2024-05-01")));
}

#[test]
fn multipolygons_and_holes_are_zones() {
    let multi = r#"{"type":"Feature","properties":{"kind":"no-fly"},"geometry":{"type":"MultiPolygon","coordinates":[[[[0.001,0.004],[0.002,0.004],[0.002,0.005],[0.001,0.004]]],[[[0.007,0.001],[0.009,0.001],[0.009,0.003],[0.007,0.003],[0.007,0.001]],[[0.0075,0.0015],[0.0085,0.0015],[0.0085,0.0025],[0.0075,0.0025],[0.0075,0.0015]]]]}}"#;
    let w = parse_world(&world_text(&[multi], "")).unwrap();
    assert_eq!(w.zones().len(), 3);
    assert_eq!(w.zones()[1].name, "no-fly #6 [0]");
    assert_eq!(w.zones()[2].polygon.holes().len(), 1);
    // The hole is not part of the zone.
    assert!(!w.zones()[2].polygon.contains_closed(Point::new(0.008, 0.002)));
    assert!(w.zones()[2].polygon.contains_closed(Point::new(0.0072, 0.002)));
}

#[test]
fn multipolygons_are_written_back_as_multipolygons() {
    let multi = r#"{"type":"Feature","properties":{"kind":"no-fly","name":"twins"},"geometry":{"type":"MultiPolygon","coordinates":[[[[0.001,0.004],[0.002,0.004],[0.002,0.005],[0.001,0.004]]],[[[0.007,0.001],[0.009,0.001],[0.009,0.003],[0.007,0.003],[0.007,0.001]]]]}}"#;
    let w = parse_world(&world_text(&[multi], "")).unwrap();
    let names: Vec<&str> = w.zones().iter().map(|z| z.name.as_str()).collect();
    assert_eq!(names, ["block", "twins [0]", "twins [1]"]);
    let text = world_to_geojson(&w);
    assert_eq!(text.matches("\"MultiPolygon\"").count(), 1, "{text}");
    assert!(text.contains(r#""name":"twins""#));
    assert_eq!(parse_world(&text).unwrap().zones(), w.zones());
    // A lone "[0]" part is a MultiPolygon of one; a name that only looks
    // like a part further on stays a Polygon.
    let mut zones = w.zones().to_vec();
    zones[0].name = "solo [1]".into();
    zones.truncate(2);
    let w = World::build(WorldParts {
        sensors: w.sensors().to_vec(),
        zones,
        area: w.area().clone(),
        rules: w.rules().clone(),
        depots: w.depots().to_vec(),
        name: None,
        date: None,
    })
    .unwrap();
    let text = world_to_geojson(&w);
    assert_eq!(text.matches("\"MultiPolygon\"").count(), 1, "{text}");
    assert_eq!(parse_world(&text).unwrap().zones(), w.zones());
}

#[test]
fn the_world_round_trips_through_its_writer() {
    let w = parse_world(&world_text(&[], r#""aqmaps":{"read_range":0.00020},"#)).unwrap();
    let text = world_to_geojson(&w);
    let again = parse_world(&text).unwrap();
    assert_eq!(again.sensors(), w.sensors());
    assert_eq!(again.zones(), w.zones());
    assert_eq!(again.depots(), w.depots());
    let (a, b) = (again.rules(), w.rules());
    assert_eq!(
        (a.move_length(), a.read_range(), a.return_range(), a.max_moves()),
        (b.move_length(), b.read_range(), b.return_range(), b.max_moves())
    );
    assert_eq!(again.area().outline(), w.area().outline());
}

#[test]
fn bad_structure_and_json_are_refused() {
    refused("{", &["not valid JSON"]);
    refused(r#"{"type":"Feature","features":[]}"#, &["FeatureCollection"]);
    refused(r#"{"type":"FeatureCollection","features":{}}"#, &["'features' is not a list"]);
    refused(
        r#"{"type":"FeatureCollection","type":"FeatureCollection","features":[]}"#,
        &["duplicate key"],
    );
    refused(r#"{"type":"FeatureCollection","features":[]}"#, &["no area"]);
    refused(&world_text(&[], r#""aqmaps":[],"#), &["'aqmaps' member is not an object"]);
}

#[test]
fn bad_rules_are_refused() {
    refused(&world_text(&[], r#""aqmaps":{"move_length":0},"#), &["aqmaps.move_length", "> 0"]);
    refused(&world_text(&[], r#""aqmaps":{"read_range":"0.0002"},"#), &["aqmaps.read_range"]);
    refused(&world_text(&[], r#""aqmaps":{"max_moves":150.5},"#), &["aqmaps.max_moves"]);
    refused(&world_text(&[], r#""aqmaps":{"max_moves":0},"#), &["aqmaps.max_moves"]);
}

#[test]
fn bad_areas_are_refused_naming_the_feature() {
    let second = r#"{"type":"Feature","properties":{"kind":"area"},"geometry":{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}}"#;
    refused(&world_text(&[second], ""), &["features[6] (area)", "several areas", "features[0]"]);
    let text = world_text(&[], "").replace(
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]"#,
        r#"[[[0,0],[0.01,0.01],[0.01,0],[0,0.01],[0,0]]]"#,
    );
    refused(&text, &["features[0] (area)", "self-intersecting"]);
    let text = world_text(&[], "").replace(
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]"#,
        r#"[[[0,0],[0.01,0],[0.01,0],[0.01,0.01],[0,0]]]"#,
    );
    refused(&text, &["features[0] (area)", "degenerate", "vertex 1 is repeated"]);
    let text = world_text(&[], "").replace(
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]"#,
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0,0.01]]]"#,
    );
    refused(&text, &["features[0] (area)", "not closed"]);
    let text = world_text(&[], "").replace(
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]"#,
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0,0.01],[0,0]],[[0.001,0.001],[0.002,0.001],[0.002,0.002],[0.001,0.001]]]"#,
    );
    refused(&text, &["features[0] (area)", "outer ring only"]);
    let text = world_text(&[], "").replace(
        r#"[[[0,0],[0.01,0],[0.01,0.01],[0.005,0.012],[0,0.01],[0,0]]]"#,
        r#"[[[0,0],[0.01,0],[0,0]]]"#,
    );
    refused(&text, &["features[0] (area)", "degenerate"]);
    let text = world_text(&[], "").replace(
        r#""type":"Polygon","coordinates":[[[0,0]"#,
        r#""type":"LineString","coordinates":[[[0,0]"#,
    );
    refused(&text, &["features[0] (area)", "not a Polygon"]);
}

#[test]
fn bad_zones_are_refused_naming_the_feature() {
    let bow = r#"{"type":"Feature","properties":{"kind":"no-fly","name":"bow tie"},"geometry":{"type":"Polygon","coordinates":[[[0.001,0.001],[0.002,0.002],[0.002,0.001],[0.001,0.002],[0.001,0.001]]]}}"#;
    refused(&world_text(&[bow], ""), &["features[6]", "bow tie", "self-intersecting"]);
    let point = r#"{"type":"Feature","properties":{"kind":"no-fly"},"geometry":{"type":"Point","coordinates":[0.001,0.001]}}"#;
    refused(&world_text(&[point], ""), &["features[6]", "not a Polygon or MultiPolygon"]);
    let off = r#"{"type":"Feature","properties":{"kind":"no-fly"},"geometry":{"type":"Polygon","coordinates":[[[0.001,0.001],[200,0.001],[0.002,0.002],[0.001,0.001]]]}}"#;
    refused(&world_text(&[off], ""), &["features[6]", "bad numbers"]);
}

#[test]
fn bad_sensors_and_depots_are_refused_naming_them() {
    let sensor = |loc: &str, battery: &str, reading: &str| {
        format!(
            r#"{{"type":"Feature","properties":{{"kind":"sensor","location":{loc},"battery":{battery},"reading":{reading}}},"geometry":{{"type":"Point","coordinates":[0.003,0.003]}}}}"#
        )
    };
    refused(
        &world_text(&[&sensor(r#""a.b.c""#, "1", r#""1""#)], ""),
        &["features[6]", "a.b.c", "duplicate location", "features[2]"],
    );
    refused(
        &world_text(&[&sensor(r#""has space""#, "1", r#""1""#)], ""),
        &["features[6]", "location"],
    );
    refused(&world_text(&[&sensor(r#""null""#, "1", r#""1""#)], ""), &["features[6]", "'null'"]);
    refused(
        &world_text(&[&sensor(r#""x.y.z""#, "101", r#""1""#)], ""),
        &["features[6]", "x.y.z", "battery"],
    );
    refused(
        &world_text(&[&sensor(r#""x.y.z""#, "true", r#""1""#)], ""),
        &["features[6]", "battery"],
    );
    for bad in [r#""256""#, r#""-1""#, r#""abc""#, r#""""#, "12", r#""0x10""#, r#""inf""#] {
        refused(
            &world_text(&[&sensor(r#""x.y.z""#, "50", bad)], ""),
            &["features[6]", "x.y.z", "reading"],
        );
    }
    for good in [r#""NaN""#, r#""0""#, r#""255.99""#, r#"".5""#, r#""+3""#, r#""1e2""#] {
        assert!(
            parse_world(&world_text(&[&sensor(r#""x.y.z""#, "50", good)], "")).is_ok(),
            "{good}"
        );
    }
    let depot = |name: &str, x: f64, y: f64| {
        format!(
            r#"{{"type":"Feature","properties":{{"kind":"depot","name":{name}}},"geometry":{{"type":"Point","coordinates":[{x},{y}]}}}}"#
        )
    };
    refused(
        &world_text(&[&depot(r#""home""#, 0.002, 0.002)], ""),
        &["features[6]", "home", "duplicate name"],
    );
    refused(
        &world_text(&[&depot(r#""far""#, 0.02, 0.002)], ""),
        &["features[6]", "far", "not strictly inside the area"],
    );
    refused(
        &world_text(&[&depot(r#""edge""#, 0.0, 0.002)], ""),
        &["features[6]", "edge", "not strictly inside"],
    );
    refused(
        &world_text(&[&depot(r#""roof""#, 0.005, 0.005)], ""),
        &["features[6]", "roof", "no-fly zone features[1]", "block"],
    );
    refused(
        &world_text(&[&depot(r#""wall""#, 0.004, 0.005)], ""),
        &["features[6]", "wall", "no-fly zone"],
    );
    refused(&world_text(&[&depot("7", 0.002, 0.002)], ""), &["features[6]", "name must be"]);
}

#[test]
fn a_campus_day_becomes_a_world_with_one_depot() {
    let day = crate::source::load_day(
        &crate::source::SampleSource::new(),
        chrono::NaiveDate::from_ymd_opt(2020, 1, 1).unwrap(),
    )
    .unwrap()
    .world;
    let start = Point::new(-3.188396, 55.944425);
    let w = campus_world(&day, start, "2020-01-01").unwrap();
    let again = parse_world(&world_to_geojson(&w)).unwrap();
    assert_eq!(again.sensors(), day.sensors());
    assert_eq!(again.zones(), day.zones());
    assert_eq!(again.area(), day.area(), "the rectangle comes back as a rectangle");
    assert_eq!(again.depots(), &[Depot { name: "start".into(), position: start }]);
    assert_eq!(again.date(), Some("2020-01-01"));
}
