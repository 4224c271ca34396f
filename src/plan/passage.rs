//! Passages too narrow for the rules' headings: the test the planning
//! visibility rules (`plan::graph`, `fleet::corners`) apply to a clear
//! segment, so that estimates take no way a flight cannot fly (issue 22:
//! real city blocks leave slits a line passes but 10° headings do not).
//! It only lengthens estimates; it decides nothing about legality, which
//! the flight model and the checker own.

use crate::geometry::{point_segment_dist, Point};
use crate::world::World;

/// Is the clear segment `a → b` a way through a passage that moves of the
/// rules' headings cannot fly? Real city blocks leave slits between them
/// (footprints grown and merged, a few metres apart) that a straight line
/// passes but a drone turning in 10° steps does not. Along a passage `δ`
/// off the nearest heading, zig-zagging between the two nearest headings
/// needs room for a whole move's sideways step, `L·sin(10° − δ)`, and
/// flying the nearest heading alone drifts `tan δ` sideways per unit of
/// length. So the segment is refused where the free width across it (to
/// the nearest zone on each side, sampled along it) is below
/// `L·sin(10° − δ)` with a fifth to spare, and either that room is below
/// [`NARROW_FLOOR`] or the drift along the whole narrow stretch of the
/// passage (followed beyond the segment's ends, up to [`NARROW_REACH`]
/// moves: a way through a slit is often several short edges) is at least
/// half the room. A passage at least
/// `1.2·L·sin 10°` wide, or with a wall on one side only, is never
/// refused (the campus has none narrower), so this only takes ways out of
/// the estimates that a flight cannot use; it decides no legality.
pub fn narrow_passage(world: &World, a: Point, b: Point) -> bool {
    narrow(world, a, b, false)
}

/// [`narrow_passage`]; with `every`, the way it is defined: every zone's
/// edges gathered and every gathered edge measured (the tests hold the
/// quick way to it).
fn narrow(world: &World, a: Point, b: Point, every: bool) -> bool {
    let rules = world.rules();
    let l = rules.move_length();
    let wide = l * 10f64.to_radians().sin() * NARROW_MARGIN;
    let len = a.dist(b);
    if len == 0.0 || world.zones().is_empty() {
        return false;
    }
    let (ux, uy) = ((b.x - a.x) / len, (b.y - a.y) / len);
    // Signed offset to the left of the line and position along it.
    let side = |p: Point| -uy * (p.x - a.x) + ux * (p.y - a.y);
    let along = |p: Point| ux * (p.x - a.x) + uy * (p.y - a.y);
    let ext = NARROW_REACH * l;
    let reach = ext + wide;
    let lo = Point::new(a.x.min(b.x) - reach, a.y.min(b.y) - reach);
    let hi = Point::new(a.x.max(b.x) + reach, a.y.max(b.y) + reach);
    // An edge counts below if an end of it lies within `wide` of the line
    // and the edge reaches within `reach` of the segment along it: that end
    // is then within `wide` of the line stretched by `reach` and by the
    // longest edge at each end, so its zone's box holds a point there.
    let stretch = reach + world.longest_zone_edge();
    let (from, to) = (
        Point::new(a.x - stretch * ux, a.y - stretch * uy),
        Point::new(b.x + stretch * ux, b.y + stretch * uy),
    );
    // The zone edges near the line, split by side; and whether
    // some lie within `wide` of the segment itself on each side.
    let mut left: Vec<(Point, Point)> = Vec::new();
    let mut right: Vec<(Point, Point)> = Vec::new();
    let (mut left_core, mut right_core) = (false, false);
    let zones = world.zones();
    let gathered =
        if every { (0..zones.len()).collect() } else { world.zones_along(from, to, wide) };
    for k in gathered {
        for (p, q) in zones[k].polygon.edges() {
            if p.x.max(q.x) < lo.x
                || p.x.min(q.x) > hi.x
                || p.y.max(q.y) < lo.y
                || p.y.min(q.y) > hi.y
            {
                continue;
            }
            // An edge across the line (beyond the segment's ends, as the
            // segment is clear) is a wall ahead, not beside: no passage.
            let (sp, sq) = (side(p), side(q));
            let parts = if sp >= 0.0 && sq >= 0.0 {
                [Some((p, q)), None]
            } else if sp <= 0.0 && sq <= 0.0 {
                [None, Some((p, q))]
            } else {
                continue;
            };
            for (k, part) in parts.into_iter().enumerate() {
                let Some((p, q)) = part else { continue };
                let (ap, aq) = (along(p), along(q));
                let lateral = side(p).abs().min(side(q).abs());
                let close = |from: f64, to: f64| ap.max(aq) >= from && ap.min(aq) <= to;
                if !(close(-reach, len + reach) && lateral < wide) {
                    continue;
                }
                let core = close(-wide, len + wide);
                if k == 0 {
                    left.push((p, q));
                    left_core |= core;
                } else {
                    right.push((p, q));
                    right_core |= core;
                }
            }
        }
    }
    if !left_core || !right_core {
        return false;
    }
    // The heading nearest the segment's direction, and the drift of flying it.
    let angle = uy.atan2(ux).to_degrees().rem_euclid(10.0);
    let delta = angle.min(10.0 - angle).to_radians();
    let need = l * (10f64.to_radians() - delta).sin();
    let step = need / 4.0;
    let cap = need * NARROW_MARGIN;
    // Each side's edges with the stretch of the line they span and their
    // least offset from it (both lower bounds on the distance from a point
    // of the line), by where the stretch starts.
    let spans = |edges: &[(Point, Point)]| {
        let mut v: Vec<(f64, f64, f64, Point, Point)> = edges
            .iter()
            .map(|&(p, q)| {
                let (ap, aq) = (along(p), along(q));
                (ap.min(aq), ap.max(aq), side(p).abs().min(side(q).abs()), p, q)
            })
            .collect();
        v.sort_by(|x, y| x.0.total_cmp(&y.0));
        v
    };
    let (left, right) = (spans(&left), spans(&right));
    // The distance from `x`, the line's point at `t`, to the nearest edge of
    // a side, where it is below `cap` (else `cap`: the width is then not
    // narrow whatever the other side). An edge is skipped only where its
    // bounds, with room for rounding, exceed the best so far, so the
    // nearest distance is the one every edge would give.
    // Room for the rounding of the sample points' coordinates (far above
    // it: 1e-12 of their size), besides a millionth of the distance.
    let hair = 1e-12 * (1.0 + a.x.abs().max(a.y.abs()));
    let nearest = |edges: &[(f64, f64, f64, Point, Point)], x: Point, t: f64| {
        if every {
            let all = edges.iter().map(|&(_, _, _, p, q)| point_segment_dist(x, p, q));
            return all.fold(f64::INFINITY, f64::min);
        }
        let mut best = cap;
        for &(lo, hi, lateral, p, q) in edges {
            let slack = best * (1.0 + 1e-6) + hair;
            if lo - t > slack {
                break;
            }
            if t - hi <= slack && lateral <= slack {
                best = best.min(point_segment_dist(x, p, q));
            }
        }
        best
    };
    let width_at = |t: f64| {
        let x = Point::new(a.x + t * ux, a.y + t * uy);
        (nearest(&left, x, t) + nearest(&right, x, t), x)
    };
    let narrow = |w: f64| w < cap;
    // Every narrow stretch of the segment, followed both ways along the line
    // while it stays narrow and free.
    let samples = (len / step).ceil().max(1.0) as usize;
    let mut i = 0;
    while i <= samples {
        let t = len * i as f64 / samples as f64;
        let (w, _) = width_at(t);
        if !narrow(w) {
            i += 1;
            continue;
        }
        let mut narrowest = w;
        let mut capped = false;
        // Backwards from this sample, then forwards to the stretch's end.
        let mut back = t;
        loop {
            let s = back - step;
            if s < -ext {
                capped = true;
                break;
            }
            let (w, x) = width_at(s);
            if !narrow(w) || !world.position_is_free(x) {
                break;
            }
            narrowest = narrowest.min(w);
            back = s;
        }
        let mut fwd = t;
        loop {
            let s = fwd + step;
            if s > len + ext {
                capped = true;
                break;
            }
            let (w, x) = width_at(s);
            if !narrow(w) || !world.position_is_free(x) {
                break;
            }
            narrowest = narrowest.min(w);
            fwd = s;
        }
        let room = narrowest / NARROW_MARGIN;
        let drift = (fwd - back) * delta.tan();
        if room < need && (capped || drift >= room / 2.0 || room < NARROW_FLOOR * l) {
            return true;
        }
        // Go on past this stretch.
        i = ((fwd / len * samples as f64).floor() as usize).max(i) + 1;
    }
    false
}

/// See [`narrow_passage`]: the share of room a passage must have beyond the
/// exact zig-zag, for a beam to fly it.
const NARROW_MARGIN: f64 = 1.2;

/// See [`narrow_passage`]: passages with less room than this, in moves,
/// are refused whatever their direction (a beam merges positions in cells
/// of a fifteenth of a move, so it cannot be trusted to thread them).
const NARROW_FLOOR: f64 = 0.1;

/// See [`narrow_passage`]: how far beyond a segment's ends, in moves, a
/// narrow stretch is followed.
const NARROW_REACH: f64 = 6.0;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::unit_stream;
    use crate::geometry::Polygon;
    use crate::world::{NoFlyZone, Sensor, CONFINEMENT};

    /// The quick way (zones along the corridor, edges skipped by their
    /// bounds) refuses exactly the passages the defining way does, on a
    /// city of 48 blocks with random slits between them (1e-5 to 1.2e-4
    /// wide, about the width that a 10° heading needs) and segments along
    /// and across the streets.
    #[test]
    fn the_quick_way_refuses_what_every_edge_refuses() {
        let mut next = unit_stream(5);
        let (x0, y0) = (-3.1915, 55.9430);
        let mut zones = Vec::new();
        let (mut xs, mut ys) = (vec![x0], vec![y0]);
        for _ in 0..8 {
            let x = *xs.last().unwrap() + 0.0004 + 1e-5 + 1.1e-4 * next();
            xs.push(x);
        }
        for _ in 0..6 {
            let y = *ys.last().unwrap() + 0.0003 + 1e-5 + 1.1e-4 * next();
            ys.push(y);
        }
        for (i, &x) in xs.iter().enumerate().take(8) {
            for (j, &y) in ys.iter().enumerate().take(6) {
                let (w, h) = (0.0004, 0.0003);
                let ring = [
                    Point::new(x, y),
                    Point::new(x + w, y + 0.00002 * next()),
                    Point::new(x + w, y + h),
                    Point::new(x + 0.5 * w, y + h - 0.00002 * next()),
                    Point::new(x, y + h),
                ];
                let polygon = Polygon::new(&ring).unwrap();
                zones.push(NoFlyZone { name: format!("b{i}{j}"), polygon });
            }
        }
        let world = World::new(Sensor::at(&[(-3.186, 55.945)]), zones, CONFINEMENT).unwrap();
        let (mut refused, mut tried) = (0, 0);
        for round in 0..1500 {
            // A street (the gap after a block column or row) and a way along
            // or across it, a few degrees off the axis.
            let (i, j) = ((next() * 7.0) as usize, (next() * 5.0) as usize);
            let gx = xs[i] + 0.0004 + 0.5 * (xs[i + 1] - xs[i] - 0.0004);
            let gy = ys[j] + 0.0003 + 0.5 * (ys[j + 1] - ys[j] - 0.0003);
            let off = (next() - 0.5) * 12f64.to_radians();
            let len = 0.0002 + 0.0015 * next();
            let (a, angle) = if round % 2 == 0 {
                (Point::new(gx, ys[j] + 0.0003 * next()), std::f64::consts::FRAC_PI_2 + off)
            } else {
                (Point::new(xs[i] + 0.0004 * next(), gy), off)
            };
            let b = Point::new(a.x + len * angle.cos(), a.y + len * angle.sin());
            let quick = narrow_passage(&world, a, b);
            assert_eq!(quick, narrow(&world, a, b, true), "{a:?}–{b:?}");
            refused += usize::from(quick);
            tried += usize::from(!world.segment_touches_zone(a, b));
        }
        assert!(refused > 100 && tried > 300, "{refused} refused, {tried} clear segments");
    }
}
