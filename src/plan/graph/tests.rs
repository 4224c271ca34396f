//! Tests of the visibility-graph distances (`plan::graph`).

use super::*;
use crate::geometry::Polygon;

const BIG: Rect = Rect { min_x: -10.0, min_y: -10.0, max_x: 10.0, max_y: 10.0 };

/// A campus-rules world over `BIG` with these zones (and one sensor
/// far away, as a world needs one).
fn world(zones: &[NoFlyZone]) -> World {
    let s = crate::world::Sensor {
        location: "far.away.sensor".into(),
        position: Point::new(9.0, 9.0),
        battery: 50.0,
        reading: crate::world::Reading::Value(1.0),
    };
    World::new(vec![s], zones.to_vec(), BIG).unwrap()
}

fn wall() -> Vec<NoFlyZone> {
    // A thin wall from y = -1 to y = 1 at x = 0.
    let poly = Polygon::new(&[
        Point::new(-0.01, -1.0),
        Point::new(0.01, -1.0),
        Point::new(0.01, 1.0),
        Point::new(-0.01, 1.0),
    ])
    .unwrap();
    vec![NoFlyZone { name: "wall".into(), polygon: poly }]
}

#[test]
fn bound_distance_goes_round_the_wall_and_never_exceeds_planning() {
    let zones = wall();
    let t = [Point::new(-1.0, 0.0), Point::new(1.0, 0.0)];
    let b = Geodesic::new(Kind::Bound, &world(&zones), &t);
    let expected = 2.0 * (1.0f64 + 1.0).sqrt() - 0.0; // via (±0.01, ±1) approximately
    assert!((b.between(0, 1) - expected).abs() < 0.03, "{}", b.between(0, 1));
    let p = Geodesic::new(Kind::Planning, &world(&zones), &t);
    assert!(p.between(0, 1) >= b.between(0, 1));
    assert!(p.between(0, 1) < b.between(0, 1) + 1e-3);
}

#[test]
fn visible_targets_use_the_straight_line() {
    let zones = wall();
    let t = [Point::new(-1.0, 2.0), Point::new(1.0, 2.0)];
    let g = Geodesic::new(Kind::Bound, &world(&zones), &t);
    assert_eq!(g.between(0, 1), 2.0);
}

fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> NoFlyZone {
    let poly = Polygon::new(&[
        Point::new(x0, y0),
        Point::new(x1, y0),
        Point::new(x1, y1),
        Point::new(x0, y1),
    ])
    .unwrap();
    NoFlyZone { name: "box".into(), polygon: poly }
}

#[test]
fn the_bound_rule_blocks_deep_passages_and_frees_grazing_ones() {
    let z = [square(0.0, 0.0, 1.0, 1.0)];
    let bound = |a: (f64, f64), b: (f64, f64)| {
        clear(Kind::Bound, &z, None, Point::new(a.0, a.1), Point::new(b.0, b.1))
    };
    // Corner to corner through the middle, and straight across.
    assert!(!bound((0.0, 0.0), (1.0, 1.0)));
    assert!(!bound((-1.0, 0.5), (2.0, 0.5)));
    // From a corner into the interior, and a point segment inside.
    assert!(!bound((0.0, 0.0), (0.5, 0.5)));
    assert!(!bound((0.5, 0.5), (0.5, 0.5)));
    // Along an edge, through a corner only, and wholly outside.
    assert!(bound((-1.0, 0.0), (2.0, 0.0)));
    assert!(bound((-1.0, 1.0), (1.0, -1.0)));
    assert!(bound((2.0, 2.0), (3.0, 0.0)));
    // The planning rule forbids touching.
    assert!(!clear(Kind::Planning, &z, None, Point::new(-1.0, 0.0), Point::new(2.0, 0.0)));
}

#[test]
fn overlapping_zones_whose_corners_differ_by_rounding_still_connect() {
    // A long post and a bar on top of it, the bar's top-left corner a
    // rounding error off the post's (all four ways); the only short
    // way from one side of the post to the other is over that corner.
    let e = 1e-15;
    for (dx, dy) in [(e, e), (-e, e), (e, -e), (-e, -e)] {
        let zones = [square(0.0, -10.0, 0.1, 1.0), square(dx, 0.9, 1.0, 1.0 + dy)];
        let t = [Point::new(0.5, 0.5), Point::new(-0.5, 0.5)];
        let b = Geodesic::new(Kind::Bound, &world(&zones), &t);
        let p = Geodesic::new(Kind::Planning, &world(&zones), &t);
        let d = b.between(0, 1);
        assert!(d.is_finite() && d <= p.between(0, 1), "{dx} {dy}: {d}");
        // (0.5,0.5) → (1,0.9) → (1,1) → (0,1) → (-0.5,0.5).
        let expected = 0.5f64.hypot(0.4) + 0.1 + 1.0 + 0.5f64.hypot(0.5);
        assert!((d - expected).abs() < 1e-9, "{dx} {dy}: {d} vs {expected}");
    }
}

#[test]
fn a_target_inside_a_zone_is_measured_through_a_point_outside_its_wall() {
    // A 0.001 square; the target 0.00005 inside its top edge, the other
    // target below the square.
    let zones = [square(0.0, 0.0, 0.001, 0.001)];
    let t = [Point::new(0.0005, 0.00095), Point::new(0.0005, -0.0005)];
    let g = Geodesic::new(Kind::Planning, &world(&zones), &t);
    let d = g.between(0, 1);
    // Round a corner: at least the way to the top edge and back down.
    assert!(d.is_finite() && d > 0.0005 + 0.001 + 0.00005, "{d}");
    assert!(d < 0.0035, "{d}");
    // From straight above, the distance is to the wall plus the way in.
    let above = g.to_target(&world(&zones), Point::new(0.0005, 0.0015), 0);
    assert!((above - 0.00055).abs() < 1e-4, "{above}");
    // The bound graph never uses anchors: no way in (`bound` then uses
    // the straight distance, as the read disk is not clear).
    let b = Geodesic::new(Kind::Bound, &world(&zones), &t);
    assert!(b.between(0, 1).is_infinite());
}

/// Two blocks with a slit of `gap` between them along direction
/// `angle` (degrees), and the segment through the slit's middle.
fn slit(gap: f64, angle: f64) -> (World, Point, Point) {
    let (ux, uy) = (angle.to_radians().cos(), angle.to_radians().sin());
    let (nx, ny) = (-uy, ux);
    let block = |side: f64| {
        // A 0.002 × 0.001 block beside the slit's axis.
        let off = |along: f64, across: f64| {
            Point::new(along * ux + across * nx, along * uy + across * ny)
        };
        let (near, far) = (side * gap / 2.0, side * (gap / 2.0 + 0.001));
        let pts = [off(-0.001, near), off(0.001, near), off(0.001, far), off(-0.001, far)];
        NoFlyZone { name: "block".into(), polygon: Polygon::new(&pts).unwrap() }
    };
    let w = world(&[block(1.0), block(-1.0)]);
    let a = Point::new(-0.0012 * ux, -0.0012 * uy);
    let b = Point::new(0.0012 * ux, 0.0012 * uy);
    (w, a, b)
}

#[test]
fn slits_too_narrow_for_ten_degree_headings_are_refused() {
    // 5° off every heading: a zig-zag needs L·sin 5° = 2.6e-5 of room.
    let (w, a, b) = slit(2.5e-5, 45.0 + 5.0);
    assert!(!w.segment_touches_zone(a, b));
    assert!(narrow_passage(&w, a, b), "a 2.5e-5 slit 5° off the headings");
    // 2° off: flying one heading drifts 2.4 × 0.002 × tan 2° = 7e-5 over the slit.
    let (w, a, b) = slit(4e-5, 2.0);
    assert!(narrow_passage(&w, a, b), "a 4e-5 slit 2° off east");
    // Along a heading, drift is nothing: 4e-5 is flown straight.
    let (w, a, b) = slit(4e-5, 30.0);
    assert!(!narrow_passage(&w, a, b), "a 4e-5 slit along 30°");
    // Wide enough for any zig-zag.
    let (w, a, b) = slit(7e-5, 45.0 + 5.0);
    assert!(!narrow_passage(&w, a, b), "a 7e-5 slit");
    // A wall on one side only is no passage.
    let (w, _, _) = slit(2.5e-5, 50.0);
    let one = world(&w.zones()[..1]);
    let (ux, uy) = (50f64.to_radians().cos(), 50f64.to_radians().sin());
    let (c, d) = (Point::new(-0.0012 * ux, -0.0012 * uy), Point::new(0.0012 * ux, 0.0012 * uy));
    assert!(!narrow_passage(&one, c, d));
}

#[test]
fn a_gap_too_narrow_for_planning_corners_still_gets_a_finite_estimate() {
    // A wall across the area with a 1e-5 gap: the inflated corners at
    // the gap fall inside the other half, those at the ends outside the
    // area, so the planning graph alone connects nothing.
    let g = 5e-6;
    let zones = [square(-10.0, -0.01, -g, 0.01), square(g, -0.01, 10.0, 0.01)];
    let t = [Point::new(-1.0, -1.0), Point::new(2.0, 1.0)];
    let p = Geodesic::new(Kind::Planning, &world(&zones), &t);
    let b = Geodesic::new(Kind::Bound, &world(&zones), &t);
    let d = p.between(0, 1);
    assert!(d.is_finite(), "{d}");
    assert_eq!(d, b.between(0, 1));
    assert!(p.to_target(&world(&zones), Point::new(0.5, -2.0), 1).is_finite());
}

/// Shortest ways between free points over the zones' bend corners are
/// the same whether every pair of corners that see each other is an
/// edge or only the pairs tangent at both ends (what the fleet's city
/// bound graph keeps): blocks with reflex corners (an L and a U),
/// overlapping and touching rectangles, and a block with a hole.
#[test]
fn ways_over_tangent_edges_alone_are_the_shortest_ways() {
    let poly = |pts: &[(f64, f64)]| {
        let pts: Vec<Point> = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
        NoFlyZone { name: "z".into(), polygon: Polygon::new(&pts).unwrap() }
    };
    let ring = |z: NoFlyZone| z.polygon.rings()[0].clone();
    let holed =
        Polygon::with_holes(&ring(square(4.0, 4.0, 8.0, 8.0)), &[ring(square(5.0, 5.0, 7.0, 7.0))])
            .unwrap();
    let zones = vec![
        poly(&[(-6.0, -6.0), (-2.0, -6.0), (-2.0, -5.0), (-5.0, -5.0), (-5.0, -1.0), (-6.0, -1.0)]),
        poly(&[
            (1.0, -6.0),
            (5.0, -6.0),
            (5.0, -2.0),
            (4.0, -2.0),
            (4.0, -5.0),
            (2.0, -5.0),
            (2.0, -2.0),
            (1.0, -2.0),
        ]),
        square(-3.0, 1.0, 0.0, 3.0),
        square(-1.0, 2.0, 1.5, 4.0),
        square(1.5, 0.5, 2.5, 2.0),
        NoFlyZone { name: "holed".into(), polygon: holed },
    ];
    let wedges = zone_wedges(&zones);
    let v: Vec<Point> = wedges.iter().map(|w| w[1]).collect();
    let n = v.len();
    let free = |a: Point, b: Point| clear(Kind::Bound, &zones, None, a, b);
    let floyd = |tangent_only: bool| {
        let mut d = vec![f64::INFINITY; n * n];
        for i in 0..n {
            d[i * n + i] = 0.0;
            for j in 0..n {
                let keep =
                    !tangent_only || (tangent_at(&wedges[i], v[j]) && tangent_at(&wedges[j], v[i]));
                if i != j && keep && free(v[i], v[j]) {
                    d[i * n + j] = v[i].dist(v[j]);
                }
            }
        }
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    let c = d[i * n + k] + d[k * n + j];
                    if c < d[i * n + j] {
                        d[i * n + j] = c;
                    }
                }
            }
        }
        d
    };
    let (all, tangent) = (floyd(false), floyd(true));
    let way = |d: &[f64], a: Point, b: Point| {
        if free(a, b) {
            return a.dist(b);
        }
        let mut best = f64::INFINITY;
        for i in (0..n).filter(|&i| free(a, v[i])) {
            for j in (0..n).filter(|&j| free(v[j], b)) {
                best = best.min(a.dist(v[i]) + d[i * n + j] + v[j].dist(b));
            }
        }
        best
    };
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 18.0 - 9.0
    };
    let mut bent = 0;
    let mut pairs = 0;
    while pairs < 200 {
        let (a, b) = (Point::new(next(), next()), Point::new(next(), next()));
        if zones.iter().any(|z| z.polygon.contains_closed(a) || z.polygon.contains_closed(b)) {
            continue;
        }
        pairs += 1;
        let (x, y) = (way(&all, a, b), way(&tangent, a, b));
        assert!(x == y || (x - y).abs() < 1e-9, "{a:?} {b:?}: {x} against {y}");
        bent += usize::from(!free(a, b));
    }
    assert!(bent > 50, "most ways bend ({bent})");
}

/// A sensor at the end of a dead-end notch too narrow for the planning
/// rule (its inflated corners fall in the far wall: the planning graph
/// has no way to it, the relaxed bound graph stands in), in a block with
/// a street on its far side. From that street the notch's inner corners
/// are a few metres away through the wall; the estimate must be the way
/// round the block all the same, or a beam hovers in the street (a real
/// Helsinki block: every beam of its route ran out of moves there). There
/// are more than `CHECKED_VIA_ZONES` zones, as in a city.
#[test]
fn a_notch_behind_a_wall_is_estimated_the_way_round() {
    let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
    let pts = |v: &[(f64, f64)]| v.iter().map(|&(x, y)| Point::new(x, y)).collect::<Vec<_>>();
    let half = 1.5e-5;
    let block = Polygon::new(&pts(&[
        (0.004, 0.004),
        (0.005, 0.004),
        (0.005, 0.006),
        (0.004, 0.006),
        (0.004, 0.005 + half),
        (0.0046, 0.005 + half),
        (0.0046, 0.005 - half),
        (0.004, 0.005 - half),
    ]))
    .unwrap();
    let mut zones = vec![NoFlyZone { name: "block".into(), polygon: block }];
    for i in 0..CHECKED_VIA_ZONES {
        let x = 0.0005 + i as f64 * 0.0005;
        zones.push(square(x, 0.0005, x + 1e-4, 0.0006));
    }
    let sensor = Point::new(0.00459, 0.005);
    let w = World::new(crate::world::Sensor::at(&[(sensor.x, sensor.y)]), zones, area).unwrap();
    let g = Geodesic::new(Kind::Planning, &w, &[sensor, Point::new(0.002, 0.002)]);
    assert!(g.relaxed.is_some() && g.between(0, 1).is_finite());
    // Round the block: up the street, along the north face, down the west
    // face to the notch and into it.
    let round = 0.001 + 0.001 + 0.001 + 0.0006;
    for y in [0.0048, 0.005, 0.0052] {
        let street = Point::new(0.0052, y);
        let d = g.to_target(&w, street, 0);
        assert!(d > 0.9 * round, "from {street:?}: {d} (round the block: {round})");
    }
}

/// A block of streets: `n` × `n` square zones of side 4e-4 every 1e-3
/// degrees, in an area of `n` × 1e-3 a side (campus rules).
fn blocks(n: usize) -> World {
    let side = n as f64 * 1e-3;
    let mut zones = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (i as f64 * 1e-3 + 3e-4, j as f64 * 1e-3 + 3e-4);
            zones.push(square(x, y, x + 4e-4, y + 4e-4));
        }
    }
    let s = crate::world::Sensor {
        location: "corner.sensor".into(),
        position: Point::new(1e-4, 1e-4),
        battery: 50.0,
        reading: crate::world::Reading::Value(1.0),
    };
    let area = Rect { min_x: 0.0, min_y: 0.0, max_x: side, max_y: side };
    World::new(vec![s], zones, area).unwrap()
}

#[test]
fn the_grids_move_test_agrees_with_the_worlds_with_few_zones_and_with_many() {
    // 49 zones fit the grid's bit masks; 100 need its lists.
    for n in [7, 10] {
        let world = blocks(n);
        let g = Geodesic::new(Kind::Planning, &world, &[world.sensors()[0].position]);
        let mut next = crate::geometry::unit_stream(n as u64);
        let side = n as f64 * 1e-3;
        let (mut legal, mut refused) = (0, 0);
        for _ in 0..3_000 {
            let from = Point::new(side * next(), side * next());
            if !world.position_is_free(from) {
                continue;
            }
            for h in crate::geometry::Heading::ALL {
                let (dx, dy) = world.rules().step(h);
                let to = Point::new(from.x + dx, from.y + dy);
                let expected = world.move_is_legal(from, to);
                assert_eq!(g.move_is_legal(&world, from, to), expected, "{from:?} -> {to:?}");
                if expected {
                    legal += 1;
                } else {
                    refused += 1;
                }
            }
        }
        assert!(legal > 10_000 && refused > 10_000, "{n}: {legal} legal, {refused} refused");
    }
}
