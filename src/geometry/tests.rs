//! Unit tests for the geometry predicates: touching, running along, slivers, ulps.

use super::*;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn square() -> Polygon {
    Polygon::new(&[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0), p(0.0, 0.0)]).unwrap()
}

#[track_caller]
fn check_touch(from: Point, to: Point, expected: bool) {
    assert_eq!(square().touches_segment(from, to), expected, "{from:?} -> {to:?}");
    assert_eq!(square().touches_segment(to, from), expected, "{to:?} -> {from:?}");
}

#[test]
fn segment_far_away_misses() {
    check_touch(p(2.0, 2.0), p(3.0, 2.5), false);
}

#[test]
fn segment_crossing_hits() {
    check_touch(p(-0.5, 0.5), p(1.5, 0.5), true);
}

#[test]
fn touching_a_vertex_is_a_hit() {
    // Passes exactly through the corner (1, 1).
    check_touch(p(0.5, 1.5), p(1.5, 0.5), true);
}

#[test]
fn ending_on_an_edge_is_a_hit() {
    check_touch(p(0.5, 2.0), p(0.5, 1.0), true);
}

#[test]
fn running_along_an_edge_is_a_hit() {
    check_touch(p(-1.0, 0.0), p(2.0, 0.0), true);
    check_touch(p(0.2, 1.0), p(0.8, 1.0), true);
}

#[test]
fn collinear_with_an_edge_but_beyond_it_misses() {
    check_touch(p(1.5, 0.0), p(2.0, 0.0), false);
}

#[test]
fn wholly_inside_is_a_hit() {
    check_touch(p(0.2, 0.2), p(0.3, 0.4), true);
}

#[test]
fn passing_through_a_thin_corner_hits() {
    // A sliver triangle; the segment clips its sharp tip.
    let sliver = Polygon::new(&[p(0.0, 0.0), p(10.0, 0.001), p(10.0, -0.001)]).unwrap();
    assert!(sliver.touches_segment(p(5.0, -1.0), p(5.0, 1.0)));
    assert!(sliver.touches_segment(p(0.5, -0.001), p(0.5, 0.001)));
    assert!(!sliver.touches_segment(p(-0.5, -1.0), p(-0.5, 1.0)));
}

#[test]
fn just_missing_a_corner_by_one_ulp_misses() {
    let y = 1.0f64;
    let above = f64::from_bits(y.to_bits() + 1);
    // Horizontal segment one ulp above the top edge's corner.
    check_touch(p(1.0 + 1e-9, above), p(2.0, above), false);
    check_touch(p(0.5, above), p(2.0, above), false);
}

#[test]
fn concave_polygon_notch_is_free() {
    // A "U" shape: the notch between the arms is outside.
    let u = Polygon::new(&[
        p(0.0, 0.0),
        p(3.0, 0.0),
        p(3.0, 3.0),
        p(2.0, 3.0),
        p(2.0, 1.0),
        p(1.0, 1.0),
        p(1.0, 3.0),
        p(0.0, 3.0),
    ])
    .unwrap();
    assert!(!u.touches_segment(p(1.2, 2.0), p(1.8, 2.5)));
    assert!(u.touches_segment(p(1.2, 2.0), p(2.5, 2.0)));
    assert!(!u.contains_interior(p(1.5, 2.0)));
    assert!(u.contains_interior(p(0.5, 2.0)));
}

#[test]
fn degenerate_polygons_are_refused() {
    assert_eq!(Polygon::new(&[p(0.0, 0.0), p(1.0, 1.0)]), Err(PolygonError::TooFewVertices));
    assert_eq!(
        Polygon::new(&[p(0.0, 0.0), p(1.0, 1.0), p(2.0, 2.0), p(0.0, 0.0)]),
        Err(PolygonError::ZeroArea)
    );
    assert_eq!(
        Polygon::new(&[p(0.0, 0.0), p(2.0, 2.0), p(2.0, 0.0), p(0.0, 1.0)]),
        Err(PolygonError::SelfIntersecting)
    );
    assert_eq!(
        Polygon::new(&[p(0.0, 0.0), p(f64::NAN, 1.0), p(1.0, 0.0)]),
        Err(PolygonError::NotFinite)
    );
}

#[test]
fn confinement_edge_is_outside() {
    let r = Rect { min_x: -3.192473, min_y: 55.942617, max_x: -3.184319, max_y: 55.946233 };
    assert!(r.contains_strictly(p(-3.1878, 55.9444)));
    assert!(!r.contains_strictly(p(-3.1878, 55.946233)));
    assert!(!r.contains_strictly(p(-3.192473, 55.9444)));
    assert!(!r.contains_strictly(p(-3.1878, 55.942617)));
    assert!(r.contains_strictly(p(-3.1878, 55.946232999)));
}

#[test]
fn segment_intersection_degenerate_cases() {
    // A point segment on a segment.
    assert!(segments_intersect(p(0.5, 0.5), p(0.5, 0.5), p(0.0, 0.0), p(1.0, 1.0)));
    assert!(!segments_intersect(p(0.5, 0.6), p(0.5, 0.6), p(0.0, 0.0), p(1.0, 1.0)));
    // Collinear overlap and collinear disjoint.
    assert!(segments_intersect(p(0.0, 0.0), p(2.0, 0.0), p(1.0, 0.0), p(3.0, 0.0)));
    assert!(!segments_intersect(p(0.0, 0.0), p(1.0, 0.0), p(2.0, 0.0), p(3.0, 0.0)));
    assert!(!segments_cross_properly(p(0.0, 0.0), p(2.0, 0.0), p(1.0, 0.0), p(3.0, 0.0)));
    assert!(segments_cross_properly(p(0.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(2.0, 0.0)));
}

/// Every pair of segments between the points of a 4 × 4 grid (crossings,
/// touches, shared ends, collinear overlaps and gaps, points) against the
/// rule worked out in integers: the closed segments share a point exactly
/// when the parameters of a common point exist in [0, 1].
#[test]
fn segment_intersection_agrees_with_integer_arithmetic_on_a_grid() {
    let cross = |a: (i64, i64), b: (i64, i64), c: (i64, i64)| {
        (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
    };
    let on = |a: (i64, i64), b: (i64, i64), c: (i64, i64)| {
        cross(a, b, c) == 0
            && a.0.min(b.0) <= c.0
            && c.0 <= a.0.max(b.0)
            && a.1.min(b.1) <= c.1
            && c.1 <= a.1.max(b.1)
    };
    let meets = |p1, p2, q1, q2| {
        let (d1, d2) = (cross(q1, q2, p1), cross(q1, q2, p2));
        let (d3, d4) = (cross(p1, p2, q1), cross(p1, p2, q2));
        (d1 * d2 < 0 && d3 * d4 < 0)
            || on(q1, q2, p1)
            || on(q1, q2, p2)
            || on(p1, p2, q1)
            || on(p1, p2, q2)
    };
    let grid: Vec<(i64, i64)> = (0..16).map(|k| (k % 4, k / 4)).collect();
    let at = |c: (i64, i64)| p(c.0 as f64, c.1 as f64);
    let (mut hits, mut misses) = (0, 0);
    for &p1 in &grid {
        for &p2 in &grid {
            for &q1 in &grid {
                for &q2 in &grid {
                    let want = meets(p1, p2, q1, q2);
                    assert_eq!(
                        segments_intersect(at(p1), at(p2), at(q1), at(q2)),
                        want,
                        "{p1:?}-{p2:?} against {q1:?}-{q2:?}"
                    );
                    if want {
                        hits += 1;
                    } else {
                        misses += 1;
                    }
                }
            }
        }
    }
    assert!(hits > 10_000 && misses > 10_000, "{hits} hits, {misses} misses");
}

/// A star of `n` spikes around (`cx`, `cy`) at a latitude's size (big
/// enough for the edge index), its radii drawn from `next`.
fn star(n: usize, cx: f64, cy: f64, next: &mut impl FnMut() -> f64) -> Polygon {
    let ring: Vec<Point> = (0..n)
        .map(|k| {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            let r = if k % 2 == 0 { 1e-3 } else { 2e-4 + 6e-4 * next() };
            p(cx + r * a.cos(), cy + r * a.sin())
        })
        .collect();
    Polygon::new(&ring).unwrap()
}

#[test]
fn the_indexed_edge_queries_find_what_every_edge_finds() {
    let mut next = super::stream::unit_stream(22);
    let (cx, cy) = (26.95, 60.52);
    let poly = star(80, cx, cy, &mut next);
    let mut at = || p(cx + 2.4e-3 * (next() - 0.5), cy + 2.4e-3 * (next() - 0.5));
    let mut met = 0;
    for _ in 0..2_000 {
        let (a, b) = (at(), at());
        let near: Vec<(Point, Point)> = poly.edges_near_segment(a, b).collect();
        for e in poly.edges().filter(|&(u, v)| segments_intersect(a, b, u, v)) {
            met += 1;
            assert!(near.contains(&e), "{a:?} -> {b:?} meets {e:?}, not listed");
        }
    }
    assert!(met > 1_000, "the segments met only {met} edges");
    // Points on, beside and away from the edges, at margins from a hair
    // to a hundredth of the star.
    let mut within = 0;
    for (k, (u, v)) in poly.edges().enumerate() {
        for t in [0.0, 0.3, 0.999] {
            let on = p(u.x + t * (v.x - u.x), u.y + t * (v.y - u.y));
            for (off, margin) in [(0.0, 1e-12), (3e-12, 1e-12), (1e-9, 1e-12), (2e-5, 1e-5)] {
                let q = p(on.x + off * (k as f64).cos(), on.y + off * (k as f64).sin());
                let every = poly.edges().any(|(u, v)| point_segment_dist(q, u, v) <= margin);
                within += usize::from(every);
                assert_eq!(poly.boundary_within(q, margin), every, "{q:?} at {margin}");
            }
        }
    }
    assert!(within > 0 && within < 80 * 3 * 4, "{within} of the points were near");
}
