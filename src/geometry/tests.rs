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
