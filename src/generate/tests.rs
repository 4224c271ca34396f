//! Unit tests of the city generator: determinism, validity through the
//! world-file writer and reader, the promised properties, and the
//! no-pocket guarantee checked by a breadth-first search over real moves.

use super::*;
use crate::geometry::Heading;
use crate::geometry::{point_segment_dist, segments_intersect};
use crate::source::{parse_world, world_to_geojson};

fn city(sensors: usize, seed: u64) -> World {
    generate_city(&CityParams::new(sensors, seed))
}

/// Asserts that two worlds hold the same things.
#[track_caller]
fn assert_same(a: &World, b: &World) {
    assert_eq!(a.sensors(), b.sensors());
    assert_eq!(a.zones(), b.zones());
    assert_eq!(a.depots(), b.depots());
    assert_eq!(a.area(), b.area());
    assert_eq!(a.rules(), b.rules());
    assert_eq!((a.name(), a.date()), (b.name(), b.date()));
}

#[test]
fn the_same_seed_gives_the_same_world_and_another_seed_another() {
    let a = world_to_geojson(&city(300, 5));
    assert_eq!(a, world_to_geojson(&city(300, 5)));
    assert_ne!(a, world_to_geojson(&city(300, 6)));
    assert_ne!(a, world_to_geojson(&city(301, 5)));
}

#[test]
fn worlds_of_any_size_round_trip_through_the_world_file() {
    for n in [0, 1, 2, 50, 300, 1000] {
        let w = city(n, 11);
        assert_eq!(w.sensors().len(), n);
        assert_eq!(w.name(), Some(format!("city-{n}-s11").as_str()));
        assert_eq!(w.date(), None);
        assert_eq!(w.rules(), &Rules::campus());
        let text = world_to_geojson(&w);
        let again = parse_world(&text).unwrap_or_else(|e| panic!("{n} sensors: {e}"));
        assert_same(&w, &again);
        // The MultiPolygons are written as such and read back as the same zones.
        assert!(text.contains("\"MultiPolygon\""), "{n} sensors: no MultiPolygon");
    }
}

/// Do two outer rings overlap or touch (exactly)?
fn rings_meet(a: &[Point], b: &[Point]) -> bool {
    ring_edges(a).any(|(p, q)| ring_edges(b).any(|(r, s)| segments_intersect(p, q, r, s)))
        || Polygon::new(b).unwrap().contains_closed(a[0])
        || Polygon::new(a).unwrap().contains_closed(b[0])
}

#[test]
fn zones_lie_inside_the_area_and_never_overlap() {
    for (n, seed) in [(1, 1), (300, 2), (1000, 3)] {
        let w = city(n, seed);
        let area = w.area().polygon_part().expect("a polygon area");
        let zones = w.zones();
        assert!(zones.len() >= 8, "{n} sensors: only {} zones", zones.len());
        for z in zones {
            let outer = z.polygon.vertices();
            assert!(outer.iter().all(|&v| area.contains_strictly(v)), "{} leaves the area", z.name);
            assert!(!ring_edges(outer).any(|(a, b)| area.boundary_meets_segment(a, b)));
        }
        // Sweep over boxes sorted by their left side.
        let mut order: Vec<usize> = (0..zones.len()).collect();
        order.sort_by(|&i, &j| {
            zones[i].polygon.bbox_min().x.total_cmp(&zones[j].polygon.bbox_min().x)
        });
        for (k, &i) in order.iter().enumerate() {
            let bi = zones[i].polygon.bbox();
            for &j in &order[k + 1..] {
                let bj = zones[j].polygon.bbox();
                if bj.min_x > bi.max_x {
                    break;
                }
                if bi.overlaps(&bj) {
                    let (a, b) = (zones[i].polygon.vertices(), zones[j].polygon.vertices());
                    assert!(!rings_meet(a, b), "{} and {} meet", zones[i].name, zones[j].name);
                }
            }
        }
    }
}

#[test]
fn the_zones_have_every_shape_of_the_catalogue() {
    let w = city(1000, 4);
    let zones = w.zones();
    let count = |word: &str| zones.iter().filter(|z| z.name.starts_with(word)).count();
    for word in ["Building", "L-block", "Courtyard", "Wedge", "Tower", "Wall", "Terrace", "Campus"]
    {
        assert!(count(word) >= 1, "no {word}");
    }
    assert!(count("Stadium") + count("Park") >= 2);
    assert!(zones.iter().any(|z| z.name.ends_with(" [1]")), "a MultiPolygon part");
    let holes = zones.iter().filter(|z| !z.polygon.holes().is_empty()).count();
    assert!((1..=10).contains(&holes), "{holes} zones with a hole");
    assert!(zones.iter().any(|z| z.polygon.vertices().len() >= 20), "a near-circle");
    assert!(zones.iter().any(|z| z.polygon.vertices().len() == 3), "a triangle");
    // Terrace gaps: some narrower than a move, some a little wider.
    let gaps: Vec<f64> = zones
        .windows(2)
        .filter(|p| p[0].name.starts_with("Terrace") && p[1].name.starts_with("Terrace"))
        .map(|p| {
            let (a, b) = (p[0].polygon.vertices(), p[1].polygon.vertices());
            ring_edges(a)
                .flat_map(|(x, y)| ring_edges(b).map(move |(u, v)| segment_gap(x, y, u, v)))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    assert!(gaps.iter().any(|&g| g < 0.0003), "a gap narrower than a move: {gaps:?}");
    assert!(gaps.iter().any(|&g| (0.0003..0.0005).contains(&g)), "a gap a little wider");
    // The area is concave: some vertex turns clockwise.
    let ring = w.area().outline();
    let m = ring.len();
    let reflex = (0..m).filter(|&i| {
        let (a, b, c) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
        (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x) < 0.0
    });
    assert!(reflex.count() >= 4, "a few deep bays");
}

/// The sensors that lie inside some zone.
fn inside_zones(w: &World) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (i, s) in w.sensors().iter().enumerate() {
        for k in w.zones_near(s.position, s.position) {
            if w.zones()[k].polygon.contains_closed(s.position) {
                out.push((i, k));
            }
        }
    }
    out
}

#[test]
fn sensors_are_unique_free_or_in_a_wall_and_near_a_depot() {
    for (n, seed) in [(1, 9), (50, 9), (1000, 9), (3000, 10)] {
        let w = city(n, seed);
        let mut names = HashSet::new();
        let mut places = HashSet::new();
        for s in w.sensors() {
            assert!(names.insert(s.location.clone()), "{} twice", s.location);
            assert!(places.insert(key(s.position)), "two sensors at {:?}", s.position);
            let words: Vec<&str> = s.location.split('.').collect();
            assert!(words.len() == 3 && words.iter().all(|w| WORDS.contains(w)), "{}", s.location);
            assert!(w.area().contains_strictly(s.position));
            let d = w
                .depots()
                .iter()
                .map(|d| d.position.dist(s.position))
                .fold(f64::INFINITY, f64::min);
            assert!(d < DEPOT_COVER, "{} is {d} from the nearest depot", s.location);
            for z in w.zones_near(s.position, s.position) {
                let holes = w.zones()[z].polygon.holes();
                assert!(
                    !holes.iter().any(|h| space::in_ring(s.position, h)),
                    "{} in a hole",
                    s.location
                );
            }
        }
        let inside = inside_zones(&w);
        for &(i, k) in &inside {
            let s = &w.sensors()[i];
            let z = &w.zones()[k];
            assert!(z.polygon.contains_strictly(s.position), "{} on a wall", s.location);
            let wall = ring_edges(z.polygon.vertices())
                .map(|(a, b)| point_segment_dist(s.position, a, b))
                .fold(f64::INFINITY, f64::min);
            assert!(wall <= WALL_DEPTH, "{} is {wall} deep in {}", s.location, z.name);
        }
        let expected = (n as f64 * IN_WALL).round() as usize;
        assert_eq!(inside.len(), expected, "{n} sensors: in-wall sensors");
    }
}

#[test]
fn batteries_and_readings_have_the_intended_shares() {
    for n in [300, 1000] {
        let w = city(n, 12);
        let s = w.sensors();
        let low = s.iter().filter(|s| s.low_battery()).count() as f64 / n as f64;
        assert!((0.06..0.08).contains(&low), "{low} low batteries");
        assert!(s.iter().all(|s| (0.0..=100.0).contains(&s.battery)));
        let missing: Vec<&Sensor> =
            s.iter().filter(|s| matches!(s.reading, Reading::Missing(_))).collect();
        let share = missing.len() as f64 / n as f64;
        assert!((0.04..0.06).contains(&share), "{share} missing readings");
        assert!(missing.iter().all(|s| s.reading == Reading::Missing("null".into())
            || s.reading == Reading::Missing("NaN".into())));
        assert!(missing.iter().any(|s| s.reading == Reading::Missing("NaN".into())));
        for s in s {
            if let Reading::Value(v) = s.reading {
                assert!((0.0..256.0).contains(&v), "{v}");
                assert_eq!((v * 100.0).round() / 100.0, v, "two decimals: {v}");
            }
        }
    }
}

#[test]
fn depots_are_counted_named_and_clear_of_zones() {
    let cases = [
        (1, None, 1),
        (50, None, 1),
        (300, None, 3),
        (1000, None, 10),
        (300, Some(7), 7),
        (300, Some(0), 1),
        (120, Some(12), 12),
    ];
    for (n, depots, expected) in cases {
        let mut p = CityParams::new(n, 3);
        p.depots = depots;
        let w = generate_city(&p);
        let names: Vec<&str> = w.depots().iter().map(|d| d.name.as_str()).collect();
        let wanted: Vec<String> = (1..=expected).map(|i| format!("depot-{i:02}")).collect();
        assert_eq!(names, wanted, "{n} sensors, {depots:?}");
        for d in w.depots() {
            assert!(w.position_is_free(d.position));
            let clear = w
                .zones()
                .iter()
                .flat_map(|z| z.polygon.edges())
                .chain(ring_edges(&w.area().outline()))
                .map(|(a, b)| point_segment_dist(d.position, a, b))
                .fold(f64::INFINITY, f64::min);
            assert!(clear > 0.0003, "{} has {clear} of clearance", d.name);
        }
    }
    let mut p = CityParams::new(150, 1);
    p.depots = Some(120);
    let w = generate_city(&p);
    assert_eq!(w.depots()[0].name, "depot-001");
    assert_eq!(w.depots().len(), 120);
}

/// The sensors that no sortie found by a breadth-first search over real
/// moves can read: from every depot, the 36 headings, positions merged on
/// a 4e-5 grid (so the search finds a subset of the reachable positions),
/// at most 75 moves out, so that flying the same moves back makes a legal
/// sortie of at most 150.
fn unreadable(w: &World) -> Vec<String> {
    let rules = w.rules();
    let b = w.area().bbox();
    let g = 4e-5;
    let nx = (b.width() / g).ceil() as usize + 1;
    let ny = (b.height() / g).ceil() as usize + 1;
    let cell = |p: Point| ((p.y - b.min_y) / g) as usize * nx + ((p.x - b.min_x) / g) as usize;
    let mut seen = vec![false; nx * ny];
    // Sensors by read cell (0.0002 a side).
    let r = rules.read_range();
    let (rx, ry) = ((b.width() / r).ceil() as usize + 1, (b.height() / r).ceil() as usize + 1);
    let mut by_cell: Vec<Vec<usize>> = vec![Vec::new(); rx * ry];
    for (i, s) in w.sensors().iter().enumerate() {
        let p = s.position;
        by_cell[((p.y - b.min_y) / r) as usize * rx + ((p.x - b.min_x) / r) as usize].push(i);
    }
    let mut read = vec![false; w.sensors().len()];
    let mut frontier: Vec<Point> = w.depots().iter().map(|d| d.position).collect();
    for &p in &frontier {
        seen[cell(p)] = true;
    }
    for _ in 0..(rules.max_moves() / 2) {
        let mut next = Vec::new();
        for &p in &frontier {
            for h in Heading::ALL {
                let q = rules.apply(h, p);
                if !w.move_is_legal(p, q) || seen[cell(q)] {
                    continue;
                }
                seen[cell(q)] = true;
                next.push(q);
                let (ci, cj) = (((q.x - b.min_x) / r) as usize, ((q.y - b.min_y) / r) as usize);
                for j in cj.saturating_sub(1)..=(cj + 1).min(ry - 1) {
                    for i in ci.saturating_sub(1)..=(ci + 1).min(rx - 1) {
                        for &s in &by_cell[j * rx + i] {
                            if rules.in_read_range(q, w.sensors()[s].position) {
                                read[s] = true;
                            }
                        }
                    }
                }
            }
        }
        frontier = next;
    }
    w.sensors().iter().zip(read).filter(|(_, r)| !r).map(|(s, _)| s.location.clone()).collect()
}

#[test]
fn every_sensor_is_read_by_some_real_sortie() {
    for seed in 1..=6 {
        let w = city(60, seed);
        let missed = unreadable(&w);
        assert!(missed.is_empty(), "seed {seed}: no sortie reads {missed:?}");
    }
    let mut p = CityParams::new(120, 8);
    p.depots = Some(3);
    let w = generate_city(&p);
    assert!(unreadable(&w).is_empty());
}

#[test]
fn the_word_list_is_clean() {
    let set: HashSet<&str> = WORDS.iter().copied().collect();
    assert_eq!(set.len(), WORDS.len());
    assert!(WORDS.iter().all(|w| !w.is_empty() && w.bytes().all(|b| b.is_ascii_lowercase())));
}
