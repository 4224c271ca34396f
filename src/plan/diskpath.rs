//! The continuous relaxation of a flight along an order: the shortest path
//! from the start through the read disks in that order and back into the
//! return disk, found by Gauss–Seidel passes (each read point moved to the
//! best spot of its disk between its two neighbours). Its length ranks
//! orders far better than centre-to-centre distances, because it knows
//! that a read point serves the leg before and the leg after it.

use crate::geometry::Point;

fn unit(dx: f64, dy: f64) -> (f64, f64) {
    let l = (dx * dx + dy * dy).sqrt();
    if l == 0.0 {
        (0.0, 0.0)
    } else {
        (dx / l, dy / l)
    }
}

/// The point of the disk (`c`, `r`) minimising `|a − p| + |p − b|`
/// (approximately, by a few fixed-point steps when the segment `ab` misses
/// the disk).
pub fn best_point(c: Point, r: f64, a: Point, b: Point) -> Point {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((c.x - a.x) * dx + (c.y - a.y) * dy) / len2).clamp(0.0, 1.0)
    };
    let q = Point::new(a.x + t * dx, a.y + t * dy);
    if q.dist2(c) <= r * r {
        return q;
    }
    let (ux, uy) = unit(q.x - c.x, q.y - c.y);
    let mut p = Point::new(c.x + r * ux, c.y + r * uy);
    for _ in 0..6 {
        let (ax, ay) = unit(a.x - p.x, a.y - p.y);
        let (bx, by) = unit(b.x - p.x, b.y - p.y);
        let (ux, uy) = unit(ax + bx, ay + by);
        if ux == 0.0 && uy == 0.0 {
            break;
        }
        p = Point::new(c.x + r * ux, c.y + r * uy);
    }
    p
}

/// Length of the relaxed path from `start` through disks of radius `r`
/// around `centres` (in order) and back to within `ret` of `start`, after
/// `passes` Gauss–Seidel passes. Legs are counted as at least `min_leg`
/// each (a read needs a move).
pub fn length(
    start: Point,
    centres: &[Point],
    r: f64,
    ret: f64,
    min_leg: f64,
    passes: usize,
) -> f64 {
    let m = centres.len();
    if m == 0 {
        return 0.0;
    }
    let mut p: Vec<Point> = centres.to_vec();
    for _ in 0..passes {
        for i in 0..m {
            let prev = if i == 0 { start } else { p[i - 1] };
            let next = if i + 1 == m { start } else { p[i + 1] };
            p[i] = best_point(centres[i], r, prev, next);
        }
    }
    let mut total = 0.0;
    let mut prev = start;
    for &q in &p {
        total += prev.dist(q).max(min_leg);
        prev = q;
    }
    total + (prev.dist(start) - ret).max(0.0)
}
