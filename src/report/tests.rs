//! Unit tests for the report writers: formats, and parsing back what is written.

use super::*;
use crate::flight::FlightBuilder;
use crate::geometry::Heading;
use crate::geometry::Point;
use crate::world::{Reading, Sensor, CONFINEMENT};

fn world() -> World {
    let sensor = |name: &str, x: f64, y: f64, battery: f64, reading: &str| Sensor {
        location: name.into(),
        position: Point::new(x, y),
        battery,
        reading: Reading::parse(reading),
    };
    World::new(
        vec![
            sensor("a.b.c", -3.1878, 55.9446, 50.0, "100.5"),
            sensor("d.e.f", -3.1890, 55.9440, 5.0, "null"),
            sensor("g.h.i", -3.1860, 55.9430, 50.0, "200"),
        ],
        vec![],
        CONFINEMENT,
    )
    .unwrap()
}

fn flight(w: &World) -> Flight {
    let mut b = FlightBuilder::new(w, Point::new(-3.1878, 55.9444)).unwrap();
    b.step(Heading::new(90).unwrap(), Some(0)).unwrap();
    b.step(Heading::new(200).unwrap(), None).unwrap();
    b.step(Heading::new(300).unwrap(), None).unwrap();
    b.finish()
}

#[test]
fn flightpath_lines_have_the_spec_format() {
    let w = world();
    let f = flight(&w);
    let mut out = Vec::new();
    write_flightpath(&mut out, &f, &w).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].starts_with("1,-3.1878,55.9444,90,"), "{}", lines[0]);
    assert!(lines[0].ends_with(",a.b.c"));
    assert!(lines[1].ends_with(",null"));
    // Parse back: every double round-trips to the flight's positions.
    for (line, m) in lines.iter().zip(f.moves()) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 7);
        assert_eq!(fields[1].parse::<f64>().unwrap(), m.from.x);
        assert_eq!(fields[2].parse::<f64>().unwrap(), m.from.y);
        assert_eq!(fields[3].parse::<u16>().unwrap(), m.heading.degrees());
        assert_eq!(fields[4].parse::<f64>().unwrap(), m.to.x);
        assert_eq!(fields[5].parse::<f64>().unwrap(), m.to.y);
    }
    assert!(!text.contains(' ') && !text.contains('"'));
}

#[test]
fn readings_have_one_point_per_sensor_and_the_flight_line() {
    let w = world();
    let f = flight(&w);
    let mut out = Vec::new();
    write_readings(&mut out, &f, &w).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["type"], "FeatureCollection");
    let features = v["features"].as_array().unwrap();
    assert_eq!(features.len(), 4);
    let props = |i: usize| &features[i]["properties"];
    assert_eq!(props(0)["location"], "a.b.c");
    assert_eq!(props(0)["rgb-string"], "#c0ff00");
    assert_eq!(props(0)["marker-color"], "#c0ff00");
    assert_eq!(props(0)["marker-symbol"], "lighthouse");
    assert_eq!(props(1)["rgb-string"], "#aaaaaa");
    assert!(props(1).get("marker-symbol").is_none());
    assert_eq!(features[0]["geometry"]["coordinates"][0].as_f64(), Some(-3.1878));
    let line = features[3]["geometry"]["coordinates"].as_array().unwrap();
    let positions = f.positions();
    assert_eq!(line.len(), positions.len());
    for (c, p) in line.iter().zip(&positions) {
        assert_eq!(c[0].as_f64(), Some(p.x));
        assert_eq!(c[1].as_f64(), Some(p.y));
    }
}

#[test]
fn file_names_use_hyphens_and_two_digit_fields() {
    let d = NaiveDate::from_ymd_opt(2021, 6, 5).unwrap();
    assert_eq!(flightpath_name(d), "flightpath-05-06-2021.txt");
    assert_eq!(readings_name(d), "readings-05-06-2021.geojson");
}
