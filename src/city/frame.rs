//! The integer frame every zone is computed in: units of 1e-8 degree
//! (about 0.56 mm of longitude and 1.1 mm of latitude at 60° N) from an
//! origin near the area, so that the output's rounded decimals *are* the
//! computed coordinates, and the metric scale of the local equirectangular
//! projection about the area's centre ([`Projection`]) to measure metres.
//!
//! The projection is linear in degrees, so a margin in metres is a fixed
//! (elliptic, in degrees) shape everywhere in the frame, and Minkowski
//! sums computed in the frame are Minkowski sums in metres.

use i_overlay::i_float::int::point::IntPoint;

use crate::geometry::{Point, Projection, Rect};

/// A point of the frame.
pub(crate) type P = IntPoint<i32>;

/// Units per degree.
pub(crate) const UNITS_PER_DEG: f64 = 1e8;

/// The widest area the frame takes (degrees either way from its origin):
/// i_overlay's i32 engine needs |coordinate| ≤ 2^30 units.
pub(crate) const MAX_SPAN_DEG: f64 = 5.0;

/// The frame: origin and metric scale.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    x0: i64,
    y0: i64,
    /// Metres per unit of x (longitude) and of y (latitude).
    pub(crate) mx: f64,
    pub(crate) my: f64,
}

impl Frame {
    /// The frame for an area with bounding box `b` (centre as origin,
    /// projection at the middle latitude).
    pub(crate) fn new(b: Rect) -> Frame {
        let proj = Projection::for_area(b);
        Frame {
            x0: (0.5 * (b.min_x + b.max_x) * UNITS_PER_DEG).round() as i64,
            y0: (0.5 * (b.min_y + b.max_y) * UNITS_PER_DEG).round() as i64,
            mx: proj.metres_per_deg_lon / UNITS_PER_DEG,
            my: proj.metres_per_deg_lat / UNITS_PER_DEG,
        }
    }

    /// The nearest frame point to `p` (degrees); `None` beyond the frame's
    /// span.
    pub(crate) fn units(&self, p: Point) -> Option<P> {
        let x = (p.x * UNITS_PER_DEG).round() as i64 - self.x0;
        let y = (p.y * UNITS_PER_DEG).round() as i64 - self.y0;
        let lim = (MAX_SPAN_DEG * UNITS_PER_DEG) as i64;
        (x.abs() <= lim && y.abs() <= lim).then(|| P::new(x as i32, y as i32))
    }

    /// `p` in frame units without rounding (for points that stay as given,
    /// such as sensors and depots).
    pub(crate) fn units_f(&self, p: Point) -> (f64, f64) {
        (p.x * UNITS_PER_DEG - self.x0 as f64, p.y * UNITS_PER_DEG - self.y0 as f64)
    }

    /// The double nearest to the decimal `(origin + q) · 1e-8` degrees:
    /// exactly what the written decimal reads back as.
    pub(crate) fn degrees(&self, q: P) -> Point {
        Point::new(decimal(self.x0 + i64::from(q.x)), decimal(self.y0 + i64::from(q.y)))
    }

    /// A frame point from unrounded units, back to degrees (rounded to the
    /// 1e-8 grid).
    pub(crate) fn f_to_degrees(&self, x: f64, y: f64) -> Point {
        Point::new(decimal(self.x0 + x.round() as i64), decimal(self.y0 + y.round() as i64))
    }

    /// Metres from frame units (x, y).
    pub(crate) fn metres(&self, dx: f64, dy: f64) -> (f64, f64) {
        (dx * self.mx, dy * self.my)
    }

    /// Distance in metres between two points in units.
    pub(crate) fn dist_m(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        ((b.0 - a.0) * self.mx).hypot((b.1 - a.1) * self.my)
    }
}

/// The double nearest to `k · 1e-8`.
fn decimal(k: i64) -> f64 {
    format!("{k}e-8").parse().expect("a decimal in exponent form parses")
}

/// Twice the signed area of an integer ring (exact).
pub(crate) fn area2(ring: &[P]) -> i128 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            i128::from(a.x) * i128::from(b.y) - i128::from(b.x) * i128::from(a.y)
        })
        .sum()
}

/// The exact orientation of `a → b → c`: positive for a left turn.
pub(crate) fn orient(a: P, b: P, c: P) -> i128 {
    let (abx, aby) = (i128::from(b.x) - i128::from(a.x), i128::from(b.y) - i128::from(a.y));
    let (acx, acy) = (i128::from(c.x) - i128::from(a.x), i128::from(c.y) - i128::from(a.y));
    abx * acy - aby * acx
}

/// Do the closed segments `p1p2` and `q1q2` share a point? Exact.
pub(crate) fn segments_meet(p1: P, p2: P, q1: P, q2: P) -> bool {
    if p1.x.max(p2.x) < q1.x.min(q2.x)
        || q1.x.max(q2.x) < p1.x.min(p2.x)
        || p1.y.max(p2.y) < q1.y.min(q2.y)
        || q1.y.max(q2.y) < p1.y.min(p2.y)
    {
        return false;
    }
    let d1 = orient(q1, q2, p1).signum();
    let d2 = orient(q1, q2, p2).signum();
    let d3 = orient(p1, p2, q1).signum();
    let d4 = orient(p1, p2, q2).signum();
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    let within = |a: P, b: P, c: P| {
        a.x.min(b.x) <= c.x && c.x <= a.x.max(b.x) && a.y.min(b.y) <= c.y && c.y <= a.y.max(b.y)
    };
    (d1 == 0 && within(q1, q2, p1))
        || (d2 == 0 && within(q1, q2, p2))
        || (d3 == 0 && within(p1, p2, q1))
        || (d4 == 0 && within(p1, p2, q2))
}

/// Is the frame point `p` in the closed polygon of `rings` (even-odd)?
pub(crate) fn in_closed(rings: &[Vec<P>], p: P) -> bool {
    let mut inside = false;
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            if segments_meet(a, b, p, p) {
                return true;
            }
            if (a.y > p.y) != (b.y > p.y) {
                let o = orient(a, b, p);
                if (o > 0) == (b.y > a.y) {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

/// Is the unrounded point (x, y) inside the polygon of `rings` (even-odd,
/// floating point: for points that are not near the boundary)?
pub(crate) fn in_rings_f(rings: &[Vec<P>], x: f64, y: f64) -> bool {
    let mut inside = false;
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let (ax, ay, bx, by) = (f64::from(a.x), f64::from(a.y), f64::from(b.x), f64::from(b.y));
            if (ay > y) != (by > y) {
                let t = (y - ay) / (by - ay);
                if x < ax + t * (bx - ax) {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

/// Distance in metres from (x, y) (units) to the segment `ab`.
pub(crate) fn seg_dist_m(f: &Frame, x: f64, y: f64, a: P, b: P) -> f64 {
    let (px, py) = f.metres(x, y);
    let (ax, ay) = f.metres(f64::from(a.x), f64::from(a.y));
    let (bx, by) = f.metres(f64::from(b.x), f64::from(b.y));
    let (dx, dy) = (bx - ax, by - ay);
    let len2 = dx * dx + dy * dy;
    let t =
        if len2 == 0.0 { 0.0 } else { (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0) };
    (px - ax - t * dx).hypot(py - ay - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_round_trip_through_the_written_decimal() {
        let b = Rect { min_x: 24.935, min_y: 60.164, max_x: 24.9534, max_y: 60.1791 };
        let f = Frame::new(b);
        let p = Point::new(24.9445123, 60.1712456);
        let q = f.units(p).unwrap();
        let back = f.degrees(q);
        assert_eq!(back, Point::new(24.9445123, 60.1712456));
        // About 0.55 mm of longitude and 1.1 mm of latitude per unit here.
        assert!(
            (f.mx - 0.000554).abs() < 1e-5 && (f.my - 0.00111).abs() < 1e-5,
            "{} {}",
            f.mx,
            f.my
        );
        assert!(f.units(Point::new(40.0, 60.0)).is_none());
    }

    #[test]
    fn exact_predicates_on_frame_points() {
        let sq = vec![vec![P::new(0, 0), P::new(10, 0), P::new(10, 10), P::new(0, 10)]];
        assert!(in_closed(&sq, P::new(5, 5)));
        assert!(in_closed(&sq, P::new(10, 5)));
        assert!(!in_closed(&sq, P::new(11, 5)));
        assert!(segments_meet(P::new(0, 0), P::new(10, 10), P::new(10, 0), P::new(0, 10)));
        assert!(!segments_meet(P::new(0, 0), P::new(1, 1), P::new(2, 2), P::new(3, 3)));
        assert_eq!(area2(&sq[0]), 200);
    }
}
