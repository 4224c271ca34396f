//! Do three closed disks have a common point? The one geometric question
//! behind the shared-read-point bound (`plan::coupled`).
//!
//! [`may_meet`] answers in `f64` and is *conservative*: it says "no common
//! point" only when that is certain, and "they meet" whenever the disks come
//! within a tiny tolerance of meeting. The bound stays valid that way: a
//! wrong "meet" can only lower it. [`meet_exact`] answers the same question
//! in exact rational arithmetic; it is the reference the tests hold
//! [`may_meet`] to (random triples, tangent disks, collinear centres), and
//! too slow for the bound itself.
//!
//! # Why the candidates suffice
//!
//! Let `I` be the intersection of three closed disks of positive radius. If
//! `I` is not empty it contains a centre, or a point where two of the
//! circles meet. Indeed `I` is compact and convex. If it is one point, that
//! point lies on two circles (two tangent disks). Otherwise its boundary is
//! a closed curve made of arcs of the three circles; if no boundary point lies
//! on two circles, the arcs of different circles are disjoint closed sets
//! covering a connected curve, so the whole boundary is one circle `i` and
//! `I` is disk `i`, which holds its centre. The converse is trivial: a
//! candidate in all three disks is a common point. So: `I ≠ ∅` if and only if
//! one of the three centres, or one of the (at most six) pairwise circle
//! intersection points, lies in all three disks. Pairs of nested or
//! concentric disks have no (or infinitely many) such points; there the
//! smaller disk is what matters and its own pairs and centre are candidates
//! (the argument in [`may_meet`]).
//!
//! This module does no I/O and knows nothing about sensors or flights.

use crate::geometry::Point;
use num_bigint::BigInt;
use num_rational::BigRational;

/// A closed disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// Centre.
    pub c: Point,
    /// Radius (positive).
    pub r: f64,
}

impl Disk {
    /// The disk of radius `r` around `c`.
    pub const fn new(c: Point, r: f64) -> Disk {
        Disk { c, r }
    }
}

/// Relative tolerance of [`may_meet`] (times the size of the configuration).
///
/// Every quantity it computes is within about `1e-7` of the configuration's
/// size of its exact value: coordinates are taken relative to the first
/// centre (an error of a few units in the last place of a coordinate), and
/// the worst step, the half-chord `h = √(R² − a²)` of two almost tangent
/// circles, turns an error `e` in `h²` into at most `√e` in `h` (since
/// `|√(x + e) − √x| ≤ √e`); with relative errors of `1e-15` in `h²` that is
/// `3e-8` of the radius. A tolerance of `1e-6` therefore covers every
/// rounding with a wide margin, and moves the answer only where the disks
/// miss each other by less than a millionth of their size.
pub const TOLERANCE: f64 = 1e-6;

/// Whether three closed disks *may* have a common point: `false` only when
/// they certainly do not (see [`TOLERANCE`] and the module docs).
///
/// With `τ` the tolerance times the configuration's size, "`p` is in disk
/// `k`" is read as `|p − c_k| ≤ R_k + 2τ`, a pair "meets" unless its centres
/// are more than `R_i + R_j + 2τ` apart, and a pair whose centres are within
/// `|R_i − R_j| + τ` (nested, up to `τ`) contributes no circle points. When
/// the exact `I` is not empty, one of the exact candidates of the module docs
/// is in it; it is computed within `τ` of its value and so passes the widened
/// tests, unless it comes from a skipped nested pair `(s, b)`, `s` the
/// smaller disk. Then every point of `s` is within `R_b + τ` of `c_b`, and
/// the candidates of `s` and the third disk `k` (their circle points, or
/// `c_s` or `c_k` if one of those two disks is nested in the other, up to
/// `τ`) are within `τ` of a point of `s ∩ k ≠ ∅` or of the nested one's
/// centre, so within `R_b + 2τ` of `c_b` and pass too.
pub fn may_meet(d: &[Disk; 3]) -> bool {
    // Coordinates relative to the first centre keep the numbers small.
    let o = d[0].c;
    let c: [(f64, f64); 3] = [0, 1, 2].map(|i| (d[i].c.x - o.x, d[i].c.y - o.y));
    let r: [f64; 3] = [d[0].r, d[1].r, d[2].r];
    let size = r.iter().fold(0.0f64, |m, &v| m.max(v))
        + c.iter().fold(0.0f64, |m, &(x, y)| m.max(x.abs()).max(y.abs()));
    let tau = TOLERANCE * size;
    let dist = |p: (f64, f64), q: (f64, f64)| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
    let inside = |p: (f64, f64), k: usize| dist(p, c[k]) <= r[k] + 2.0 * tau;
    const PAIRS: [(usize, usize, usize); 3] = [(0, 1, 2), (0, 2, 1), (1, 2, 0)];
    // Two disks far apart: certainly no common point.
    if PAIRS.iter().any(|&(i, j, _)| dist(c[i], c[j]) > r[i] + r[j] + 2.0 * tau) {
        return false;
    }
    // A centre in the other two disks.
    if PAIRS.iter().any(|&(i, j, k)| inside(c[k], i) && inside(c[k], j)) {
        return true;
    }
    // The points where two circles cross, in the third disk.
    for (i, j, k) in PAIRS {
        let (dx, dy) = (c[j].0 - c[i].0, c[j].1 - c[i].1);
        let dd = (dx * dx + dy * dy).sqrt();
        if dd <= (r[i] - r[j]).abs() + tau {
            continue; // nested (or concentric): see the docs
        }
        // Along the line of centres `a` from c_i, then `h` either side.
        let a = (dd * dd + r[i] * r[i] - r[j] * r[j]) / (2.0 * dd);
        let h = (r[i] * r[i] - a * a).max(0.0).sqrt();
        let (ux, uy) = (dx / dd, dy / dd);
        let m = (c[i].0 + a * ux, c[i].1 + a * uy);
        for s in [-1.0, 1.0] {
            let q = (m.0 - s * h * uy, m.1 + s * h * ux);
            if inside(q, k) {
                return true;
            }
        }
    }
    false
}

/// A disk in exact arithmetic: centre and radius as rationals.
#[derive(Clone, Debug)]
pub struct ExactDisk {
    /// Centre, x.
    pub x: BigRational,
    /// Centre, y.
    pub y: BigRational,
    /// Radius (positive).
    pub r: BigRational,
}

impl ExactDisk {
    /// The exact disk of a float centre and a radius given as a sum of
    /// floats (e.g. `r + k·L`, each term taken exactly).
    pub fn from_floats(c: Point, radius_terms: &[f64]) -> ExactDisk {
        let q = |v: f64| BigRational::from_float(v).expect("finite");
        let r = radius_terms.iter().fold(q(0.0), |s, &t| s + q(t));
        ExactDisk { x: q(c.x), y: q(c.y), r }
    }
}

fn sq(v: &BigRational) -> BigRational {
    v * v
}

/// The sign test `A + B·√H ≤ 0` (`H ≥ 0`), exactly.
fn le_zero(a: &BigRational, b: &BigRational, h: &BigRational) -> bool {
    let zero = BigRational::from_integer(BigInt::from(0));
    let neg_a = a <= &zero;
    let neg_b = b <= &zero;
    match (neg_a, neg_b) {
        (true, true) => true,
        (false, false) => b == &zero && a <= &zero,
        // A ≤ 0 < B: B√H ≤ −A ⇔ B²H ≤ A².
        (true, false) => sq(b) * h <= sq(a),
        // B ≤ 0 < A: A ≤ −B√H ⇔ A² ≤ B²H.
        (false, true) => sq(a) <= sq(b) * h,
    }
}

/// Whether three closed disks have a common point, decided exactly (the
/// reference for [`may_meet`]; rational arithmetic, slow).
pub fn meet_exact(d: &[ExactDisk; 3]) -> bool {
    let d2 = |i: usize, j: usize| sq(&(&d[i].x - &d[j].x)) + sq(&(&d[i].y - &d[j].y));
    let pairs = [(0usize, 1usize, 2usize), (0, 2, 1), (1, 2, 0)];
    for &(i, j, _) in &pairs {
        if d2(i, j) > sq(&(&d[i].r + &d[j].r)) {
            return false;
        }
    }
    // Disk j inside disk i: the intersection is that of j and the third.
    for &(p, q, k) in &pairs {
        for (i, j) in [(p, q), (q, p)] {
            if d[i].r >= d[j].r && d2(i, j) <= sq(&(&d[i].r - &d[j].r)) {
                return d2(j, k) <= sq(&(&d[j].r + &d[k].r));
            }
        }
    }
    // No disk inside another: every pair crosses in one or two points.
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        if d2(k, i) <= sq(&d[i].r) && d2(k, j) <= sq(&d[j].r) {
            return true;
        }
    }
    let two = BigRational::from_integer(BigInt::from(2));
    for &(i, j, k) in &pairs {
        let (vx, vy) = (&d[j].x - &d[i].x, &d[j].y - &d[i].y);
        let dd = sq(&vx) + sq(&vy);
        // q = c_i + t·v ± √H·perp(v), with t = (d² + R_i² − R_j²) / 2d².
        let t = (&dd + sq(&d[i].r) - sq(&d[j].r)) / (&two * &dd);
        let h = sq(&d[i].r) / &dd - sq(&t);
        let (mx, my) = (&d[i].x + &t * &vx, &d[i].y + &t * &vy);
        let (ex, ey) = (&mx - &d[k].x, &my - &d[k].y);
        // |q − c_k|² − R_k² = A ± B√H.
        let a = sq(&ex) + sq(&ey) + &h * &dd - sq(&d[k].r);
        let b = &two * (-(&ex * &vy) + &ey * &vx);
        if le_zero(&a, &b, &h) || le_zero(&a, &(-b), &h) {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(d: &[Disk; 3]) -> [ExactDisk; 3] {
        d.map(|k| ExactDisk::from_floats(k.c, &[k.r]))
    }

    /// A small deterministic generator (no seeds to manage in tests).
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn obvious_cases() {
        let p = |x, y| Point::new(x, y);
        // Three disks around one point.
        assert!(may_meet(&[
            Disk::new(p(0.0, 0.0), 1.0),
            Disk::new(p(1.0, 0.0), 1.0),
            Disk::new(p(0.5, 1.0), 1.0)
        ]));
        // Pairwise meeting, no common point (three unit disks on a big triangle).
        let t = [
            Disk::new(p(0.0, 0.0), 1.0),
            Disk::new(p(1.9, 0.0), 1.0),
            Disk::new(p(0.95, 1.9 * 0.866), 1.0),
        ];
        assert!(!may_meet(&t));
        assert!(!meet_exact(&exact(&t)));
        // A disk nested in another.
        let n =
            [Disk::new(p(0.0, 0.0), 3.0), Disk::new(p(0.5, 0.0), 1.0), Disk::new(p(1.8, 0.0), 0.5)];
        assert!(may_meet(&n) && meet_exact(&exact(&n)));
        let n2 =
            [Disk::new(p(0.0, 0.0), 3.0), Disk::new(p(0.5, 0.0), 1.0), Disk::new(p(2.0, 0.0), 0.4)];
        assert!(!may_meet(&n2) && !meet_exact(&exact(&n2)));
    }

    #[test]
    fn tangent_disks_meet_exactly_and_in_floats() {
        // Dyadic coordinates on 3-4-5 triangles: tangencies are exact.
        let s = 1.0 / 1024.0;
        let p = |x: f64, y: f64| Point::new(-3.1875 + x * s, 55.9375 + y * s);
        // External tangency at (3, 4) (radii 2 and 3 over distance 5 → the
        // point at 2/5 is (1.2, 1.6)); use radii 5 and 5 over distance 10.
        let a = Disk::new(p(0.0, 0.0), 5.0 * s);
        let b = Disk::new(p(6.0, 8.0), 5.0 * s);
        // A third disk through the tangency point (3, 4) only.
        let c_touch = Disk::new(p(3.0 + 3.0, 4.0 - 4.0), 5.0 * s); // centre (6, 0): |(3,4)-(6,0)| = 5
        let case = [a, b, c_touch];
        assert!(meet_exact(&exact(&case)));
        assert!(may_meet(&case));
        // Internal tangency: a small disk inside a big one touching it, and
        // a third disk touching that point from outside.
        let big = Disk::new(p(0.0, 0.0), 10.0 * s);
        let small = Disk::new(p(3.0, 4.0), 5.0 * s); // touches big at (6, 8)
        let out = Disk::new(p(9.0, 12.0), 5.0 * s); // touches both at (6, 8)
        let case = [big, small, out];
        assert!(meet_exact(&exact(&case)));
        assert!(may_meet(&case));
        // Collinear centres: three disks along a line, tangent in a chain.
        let l = [
            Disk::new(p(0.0, 0.0), 2.0 * s),
            Disk::new(p(4.0, 0.0), 2.0 * s),
            Disk::new(p(2.0, 0.0), 0.5 * s),
        ];
        assert!(meet_exact(&exact(&l)) && may_meet(&l));
        let l2 = [
            Disk::new(p(0.0, 0.0), 2.0 * s),
            Disk::new(p(4.0, 0.0), 2.0 * s),
            Disk::new(p(2.0, 1.0), 0.5 * s),
        ];
        assert!(!meet_exact(&exact(&l2)) && !may_meet(&l2));
    }

    /// The float test never says "no common point" where there is one, and
    /// agrees with the exact one except within its tolerance, on random
    /// triples at the campus's scale (radii of read range + k moves), many
    /// of them near tangent or with collinear centres.
    #[test]
    fn float_test_is_conservative_against_the_exact_reference() {
        let mut g = Lcg(7);
        let (r, l) = (0.0002, 0.0003);
        let (mut meet, mut apart, mut near) = (0, 0, 0);
        for n in 0..4000 {
            let b = Point::new(-3.19 + 0.008 * g.unit(), 55.943 + 0.003 * g.unit());
            let mut rnd = |spread: f64| {
                Point::new(b.x + spread * (g.unit() - 0.5), b.y + spread * (g.unit() - 0.5))
            };
            let (a, mut c) = (rnd(0.004), rnd(0.004));
            if n % 4 == 1 {
                // Collinear centres (up to the rounding of the doubles).
                let t = 3.0 * (g.unit() - 0.5);
                c = Point::new(b.x + t * (a.x - b.x), b.y + t * (a.y - b.y));
            }
            let mut k1 = (g.unit() * 14.0) as u32;
            let mut k2 = (g.unit() * 14.0) as u32;
            let r1 = |k: u32| r + l * f64::from(k);
            if n % 4 == 2 {
                // Push the first disk to tangency with the centre disk.
                k1 = ((a.dist(b) - 2.0 * r) / l).ceil().max(0.0) as u32;
                k2 = ((c.dist(b) - 2.0 * r) / l).ceil().max(0.0) as u32;
            }
            let disks = [Disk::new(b, r), Disk::new(a, r1(k1)), Disk::new(c, r1(k2))];
            let ex = [
                ExactDisk::from_floats(b, &[r]),
                ExactDisk::from_floats(a, &[r, l * f64::from(k1)]),
                ExactDisk::from_floats(c, &[r, l * f64::from(k2)]),
            ];
            let e = meet_exact(&ex);
            let f = may_meet(&disks);
            assert!(f || !e, "case {n}: the float test says apart, exactly they meet: {disks:?}");
            if e != f {
                // Only allowed within the tolerance: these configurations
                // are under 0.01 across, so `τ < 1e-8`, and radii widened
                // by `2τ` must meet exactly.
                near += 1;
                let grown =
                    [0, 1, 2].map(|i| ExactDisk::from_floats(disks[i].c, &[disks[i].r, 2e-8]));
                assert!(meet_exact(&grown), "case {n}: float says meet far from meeting");
            }
            if e {
                meet += 1;
            } else {
                apart += 1;
            }
        }
        assert!(meet > 500 && apart > 500, "{meet} meeting, {apart} apart: not a useful sample");
        assert!(near < 40, "{near} disagreements within the tolerance");
    }
}
