//! A lower bound on the moves of any flight that reads the sensors in one
//! given order, whatever its headings: the order-fixed relaxation.
//!
//! A flight reading `c_1 … c_m` in that order is a chain of read points
//! `p_j` (strictly within the read range `r` of `c_j`) with `k_j ≥ 1`
//! whole moves between `p_{j−1}` and `p_j` (`p_0` the start), so
//! `|p_j − p_{j−1}| ≤ k_j·L`, and `k_{m+1} ≥ 0` moves from `p_m` to within
//! the return range of the start. Dropping the headings (any direction),
//! the buildings and the area only enlarges the set of such chains, so the
//! least `Σ k` over it bounds every flight in this order from below.
//!
//! Forward over the order: `S_j(K)` holds every read point of sensor `j`
//! that a chain with `K` moves so far can have. `S_j(K) ⊆ S_j(K + 1)`
//! (a move bound `≤ k·L` allows everything `≤ (k − 1)·L` does), and
//! `S_{j+1}(K) = ⋃_k (S_j(K − k) ⊕ B(k·L)) ∩ B(c_{j+1}, r)`. Each set is
//! kept as a convex polygon that contains it: disks are replaced by
//! circumscribed regular polygons, unions by the convex hull. Every step
//! only enlarges the sets, so the least `K` whose set meets the return
//! disk is still a lower bound.
//!
//! The planner does not use it: it bounds one order, not the day. It
//! measures how far a flight is from the best any control could do along
//! its own read order (`CHAIN=1 cargo run --release --example wide_trial`:
//! on the 12 days DD=MM 2020 the default flights average 75.00 moves and
//! their orders' bound 73.42, about 16 ms a day).

use crate::geometry::{point_segment_dist, Point};

/// Sides of the polygons that stand in for disks.
const SIDES: usize = 32;

/// A convex polygon, counter-clockwise (one point or a segment allowed).
type Poly = Vec<Point>;

fn cross(o: Point, a: Point, b: Point) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// The convex hull of `pts` (Andrew's monotone chain), counter-clockwise.
fn hull(mut pts: Vec<Point>) -> Poly {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.x == b.x && a.y == b.y);
    if pts.len() < 3 {
        return pts;
    }
    // The lower chain left to right, then the upper one right to left,
    // each starting at the other's last point (popped, not repeated).
    fn extend(h: &mut Vec<Point>, base: usize, pts: impl Iterator<Item = Point>) {
        for p in pts {
            while h.len() >= base + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    let mut h: Vec<Point> = Vec::with_capacity(2 * pts.len());
    extend(&mut h, 0, pts.iter().copied());
    let base = h.len();
    extend(&mut h, base, pts.iter().rev().copied());
    h
}

/// A regular polygon around `c` that contains the disk of radius `rho`.
fn disk(c: Point, rho: f64) -> Poly {
    let out = rho / (std::f64::consts::PI / SIDES as f64).cos();
    (0..SIDES)
        .map(|i| {
            let a = (i as f64 + 0.5) * std::f64::consts::TAU / SIDES as f64;
            Point::new(c.x + out * a.cos(), c.y + out * a.sin())
        })
        .collect()
}

/// `p ⊕ B(rho)`, enlarged: the hull of `p`'s vertices each grown by the
/// polygon of `rho` (exact for the polygon, since both are convex).
fn grow(p: &Poly, rho: f64) -> Poly {
    let d = disk(Point::new(0.0, 0.0), rho);
    let mut pts = Vec::with_capacity(p.len() * d.len());
    for &v in p {
        for &e in &d {
            pts.push(Point::new(v.x + e.x, v.y + e.y));
        }
    }
    hull(pts)
}

/// `p ∩ q` for convex `q` (Sutherland–Hodgman); may come out empty.
fn clip(p: &Poly, q: &Poly) -> Poly {
    let mut out = p.clone();
    for i in 0..q.len() {
        if out.is_empty() {
            break;
        }
        let (a, b) = (q[i], q[(i + 1) % q.len()]);
        let input = std::mem::take(&mut out);
        let inside = |p: Point| cross(a, b, p) >= -1e-18;
        for j in 0..input.len() {
            let (s, e) = (input[j], input[(j + 1) % input.len()]);
            let (si, ei) = (inside(s), inside(e));
            if ei {
                if !si {
                    out.push(meet(s, e, a, b));
                }
                out.push(e);
            } else if si {
                out.push(meet(s, e, a, b));
            }
            if input.len() == 1 {
                break;
            }
        }
    }
    out
}

/// Where segment `s e` crosses the line through `a b`.
fn meet(s: Point, e: Point, a: Point, b: Point) -> Point {
    let (ds, de) = (cross(a, b, s), cross(a, b, e));
    let t = ds / (ds - de);
    Point::new(s.x + t * (e.x - s.x), s.y + t * (e.y - s.y))
}

/// Is `v` inside the convex polygon `p` (on the edges counts, give or
/// take `slack` in the cross products)?
fn contains(p: &Poly, v: Point, slack: f64) -> bool {
    p.len() >= 3 && (0..p.len()).all(|i| cross(p[i], p[(i + 1) % p.len()], v) >= -slack)
}

/// The least distance from `c` to the polygon `p` (0 inside).
fn dist_to(p: &Poly, c: Point) -> f64 {
    if contains(p, c, 0.0) {
        return 0.0;
    }
    (0..p.len())
        .map(|i| point_segment_dist(c, p[i], p[(i + 1) % p.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Is every vertex of `q` inside the convex polygon `p`?
fn covers(p: &Poly, q: &Poly) -> bool {
    q.iter().all(|&v| contains(p, v, 1e-20))
}

/// The least number of moves of any flight from `start` that reads
/// `centres` in this order (read range `r`, move length `l`) and ends
/// within `ret` of the start, ignoring headings and obstacles.
pub fn bound(start: Point, centres: &[Point], r: f64, ret: f64, l: f64) -> usize {
    // Relative to the start, so rounding is relative to the moves' scale.
    let centres: Vec<Point> =
        centres.iter().map(|c| Point::new(c.x - start.x, c.y - start.y)).collect();
    let start = Point::new(0.0, 0.0);
    // (K, polygon), K increasing; the polygons are nested.
    let mut sets: Vec<(usize, Poly)> = vec![(0, vec![start])];
    for &c in &centres {
        let target = disk(c, r);
        let mut next: Vec<(usize, Vec<Point>)> = Vec::new();
        for (k0, poly) in &sets {
            // From the least k that can reach the disk, until the whole disk
            // is reached (more moves reach nothing new).
            let d = dist_to(poly, c);
            let mut k = (((d - r) / l).ceil().max(1.0)) as usize;
            loop {
                let grown = grow(poly, k as f64 * l);
                let reach = clip(&grown, &target);
                if !reach.is_empty() {
                    let key = k0 + k;
                    match next.iter_mut().find(|(kk, _)| *kk == key) {
                        Some((_, pts)) => pts.extend(reach),
                        None => next.push((key, reach)),
                    }
                }
                if covers(&grown, &target) {
                    break;
                }
                k += 1;
            }
        }
        next.sort_by_key(|(k, _)| *k);
        // Sets are nested in K: a larger K holds every smaller one's
        // points; after the first that is the whole disk, none adds more.
        let mut acc: Vec<Point> = Vec::new();
        sets.clear();
        for (k, pts) in next {
            acc.extend(pts);
            acc = hull(std::mem::take(&mut acc));
            let whole = covers(&acc, &target);
            sets.push((k, acc.clone()));
            if whole {
                break;
            }
        }
    }
    sets.iter()
        .map(|(k, poly)| {
            let d = dist_to(poly, start);
            k + ((d - ret) / l).ceil().max(0.0) as usize
        })
        .min()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::beam::{search, BeamConfig, Estimates};
    use crate::plan::graph::{Geodesic, Kind};
    use crate::world::{Sensor, World, MAX_MOVES, MOVE_LENGTH, READ_RANGE, RETURN_RANGE};
    use rand::{Rng, SeedableRng};

    #[test]
    fn hull_keeps_the_corners_counter_clockwise() {
        let p = |x, y| Point::new(x, y);
        let pts =
            vec![p(0.5, 0.5), p(1.0, 1.0), p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0), p(0.5, 0.0)];
        let h = hull(pts);
        assert_eq!(h, vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
        let sq = h.clone();
        assert!(covers(&sq, &vec![p(0.2, 0.3), p(1.0, 1.0)]));
        assert!(!covers(&sq, &vec![p(1.1, 0.5)]));
        assert_eq!(dist_to(&sq, p(0.5, 0.5)), 0.0);
        assert!((dist_to(&sq, p(2.0, 0.5)) - 1.0).abs() < 1e-15);
        let cut = clip(&sq, &disk(p(1.0, 1.0), 0.5));
        assert!(!cut.is_empty() && cut.iter().all(|v| v.x >= 0.5 - 1e-12 && v.y >= 0.5 - 1e-12));
        assert!(clip(&sq, &disk(p(3.0, 3.0), 0.5)).is_empty());
    }

    /// Out to one sensor and back along a line: the read point nearest the
    /// start serves both legs, so the bound is the two legs' least moves.
    #[test]
    fn one_sensor_out_and_back() {
        let start = Point::new(0.0, 0.0);
        for d in [0.0004, 0.001, 0.00171, 0.0033] {
            let c = Point::new(d, 0.0);
            let out = ((d - READ_RANGE) / MOVE_LENGTH).ceil().max(1.0) as usize;
            let back = ((d - READ_RANGE - RETURN_RANGE) / MOVE_LENGTH).ceil().max(0.0) as usize;
            let b = bound(start, &[c], READ_RANGE, RETURN_RANGE, MOVE_LENGTH);
            // The polygons are a hair larger than the disks: at most the
            // exact value, and not below it by more than that hair allows.
            assert!(b <= out + back && b + 1 >= out + back, "d {d}: {b} against {}", out + back);
        }
    }

    /// Every flight the beam finds is a chain in the order it read the
    /// sensors, so the bound of that order never exceeds its moves; on
    /// random small worlds it is also never below the plain sum of the
    /// legs' own least moves from centre to centre less the read ranges.
    #[test]
    fn never_above_a_flight_in_its_own_read_order() {
        let area = crate::geometry::Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..40 {
            let n = rng.gen_range(1..=6);
            let spots: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.gen_range(0.003..0.007), rng.gen_range(0.003..0.007)))
                .collect();
            let world = World::new(Sensor::at(&spots), vec![], area).unwrap();
            let start = Point::new(0.005, 0.005);
            let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
            targets.push(start);
            let graph = Geodesic::new(Kind::Planning, &world, &targets);
            let order: Vec<usize> = (0..n).collect();
            let est = Estimates::new(&world, &graph, &order, n);
            let cfg = BeamConfig { width: 40, cell: 2e-5, max_moves: MAX_MOVES };
            let steps = search(&est, start, &cfg).expect("a flight");
            let read: Vec<Point> =
                steps.iter().filter_map(|(_, r)| *r).map(|i| world.sensors()[i].position).collect();
            let b = bound(start, &read, READ_RANGE, RETURN_RANGE, MOVE_LENGTH);
            assert!(b <= steps.len(), "case {case}: bound {b}, flight {}", steps.len());
            let mut legs = 0;
            let mut prev = start;
            for (j, &c) in read.iter().enumerate() {
                let reach = if j == 0 { READ_RANGE } else { 2.0 * READ_RANGE };
                legs += ((prev.dist(c) - reach) / MOVE_LENGTH).ceil().max(1.0) as usize;
                prev = c;
            }
            legs += ((prev.dist(start) - READ_RANGE - RETURN_RANGE) / MOVE_LENGTH).ceil().max(0.0)
                as usize;
            assert!(b + 1 >= legs, "case {case}: bound {b} below the legs' {legs}");
        }
    }
}
