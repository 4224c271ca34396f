//! The shapes of a generated city: the area (a noisy star-shaped blob with
//! deep bays) and the catalogue of no-fly zones, in degrees around the
//! origin; the caller rotates, moves and rounds them.

use std::f64::consts::PI;

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::geometry::Point;

/// The kinds of zone, which name them and decide their shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// An axis-aligned or rotated rectangle.
    Building,
    /// An L-shaped hexagon.
    LBlock,
    /// A U-shaped building around a courtyard open on one side.
    Courtyard,
    /// A triangle.
    Wedge,
    /// A small many-sided near-circle.
    Tower,
    /// A large many-sided ellipse.
    Stadium,
    /// A large irregular blob.
    Park,
    /// A long thin rectangle.
    Wall,
    /// A row (or two) of small blocks with narrow gaps: one zone per block.
    Terrace,
    /// A square building around a sealed courtyard (a hole).
    Cloister,
    /// A few separate blocks sharing one name: a MultiPolygon.
    Campus,
}

impl Kind {
    /// The name's first word.
    pub(super) fn label(self) -> &'static str {
        match self {
            Kind::Building => "Building",
            Kind::LBlock => "L-block",
            Kind::Courtyard => "Courtyard",
            Kind::Wedge => "Wedge",
            Kind::Tower => "Tower",
            Kind::Stadium => "Stadium",
            Kind::Park => "Park",
            Kind::Wall => "Wall",
            Kind::Terrace => "Terrace",
            Kind::Cloister => "Cloister",
            Kind::Campus => "Campus",
        }
    }
}

/// A polygon as rings, the outer one first, then holes.
pub(super) type Rings = Vec<Vec<Point>>;

/// One zone kind drawn: its polygons around the origin, and whether it may
/// be turned to any angle (else it stays axis-aligned).
pub(super) struct Shape {
    pub(super) kind: Kind,
    pub(super) polygons: Vec<Rings>,
    pub(super) rotate: bool,
}

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

/// A `w` × `h` rectangle centred on `(cx, cy)`, counter-clockwise.
fn rect(cx: f64, cy: f64, w: f64, h: f64) -> Vec<Point> {
    let (a, b) = (w / 2.0, h / 2.0);
    vec![p(cx - a, cy - b), p(cx + a, cy - b), p(cx + a, cy + b), p(cx - a, cy + b)]
}

/// A log-uniform draw from `lo..hi`: small sizes are as common as large.
fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.gen_range(lo.ln()..hi.ln())).exp()
}

/// A star-shaped ring of `n` vertices around the origin with radii
/// `rx`, `ry` and relative radial noise `noise`.
fn blob(rng: &mut ChaCha8Rng, n: usize, rx: f64, ry: f64, noise: f64) -> Vec<Point> {
    (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            let f = 1.0 + rng.gen_range(-noise..=noise);
            p(rx * f * t.cos(), ry * f * t.sin())
        })
        .collect()
}

/// Draws a zone of `kind`. Sizes follow the example city: buildings of
/// 0.00025 to 0.0011 degrees a side, a few large parks and stadiums.
pub(super) fn zone(rng: &mut ChaCha8Rng, kind: Kind) -> Shape {
    let rotate = rng.gen_bool(0.5);
    let one = |ring: Vec<Point>| vec![vec![ring]];
    let polygons = match kind {
        Kind::Building => {
            let w = log_uniform(rng, 0.00025, 0.0011);
            let h = (w * rng.gen_range(0.35..1.6)).clamp(0.00022, 0.0011);
            one(rect(0.0, 0.0, w, h))
        }
        Kind::LBlock => {
            let (w, h) = (rng.gen_range(0.0005..0.0013), rng.gen_range(0.0005..0.0012));
            let (a, b) = (h * rng.gen_range(0.3..0.55), w * rng.gen_range(0.3..0.55));
            one(vec![p(0.0, 0.0), p(w, 0.0), p(w, a), p(b, a), p(b, h), p(0.0, h)])
        }
        Kind::Courtyard => {
            // The courtyard (open at the top) is at least 0.0006 wide and
            // 0.0004 deep, so a drone can fly in and out of it.
            let t = rng.gen_range(0.00012..0.0002);
            let w = rng.gen_range(0.0006..0.0011) + 2.0 * t;
            let h = rng.gen_range(0.0004..0.0009) + t;
            one(vec![
                p(0.0, 0.0),
                p(w, 0.0),
                p(w, h),
                p(w - t, h),
                p(w - t, t),
                p(t, t),
                p(t, h),
                p(0.0, h),
            ])
        }
        Kind::Wedge => {
            let b = rng.gen_range(0.0004..0.001);
            let h = rng.gen_range(0.0003..0.0009);
            let apex = rng.gen_range(0.15..0.85) * b;
            one(vec![p(0.0, 0.0), p(b, 0.0), p(apex, h)])
        }
        Kind::Tower => {
            let r = rng.gen_range(0.00015..0.0005);
            let n = rng.gen_range(10..=24);
            let ry = r * rng.gen_range(0.8..1.0);
            one(blob(rng, n, r, ry, 0.03))
        }
        Kind::Stadium => {
            let a = rng.gen_range(0.0008..0.0013);
            let n = rng.gen_range(24..=32);
            let b = a * rng.gen_range(0.6..0.85);
            one(blob(rng, n, a, b, 0.01))
        }
        Kind::Park => {
            let r = rng.gen_range(0.001..0.0018);
            let n = rng.gen_range(14..=20);
            let ry = r * rng.gen_range(0.7..1.0);
            one(blob(rng, n, r, ry, 0.25))
        }
        Kind::Wall => {
            let len = rng.gen_range(0.0012..0.0025);
            let t = rng.gen_range(0.00012..0.0003);
            one(rect(0.0, 0.0, len, t))
        }
        Kind::Terrace => terrace(rng),
        Kind::Cloister => {
            // A wall 0.00015 to 0.00025 thick around a sealed court at least
            // 0.0002 a side.
            let t = rng.gen_range(0.00015..0.00025);
            let w = rng.gen_range(0.0002..0.0007) + 2.0 * t;
            let h = rng.gen_range(0.0002..0.0007) + 2.0 * t;
            let mut hole = rect(0.0, 0.0, w - 2.0 * t, h - 2.0 * t);
            hole.reverse();
            vec![vec![rect(0.0, 0.0, w, h), hole]]
        }
        Kind::Campus => {
            // Two or three blocks in a row, 0.0006 to 0.001 apart.
            let parts = rng.gen_range(2..=3);
            let mut x = 0.0;
            let mut polys = Vec::new();
            for _ in 0..parts {
                let w = rng.gen_range(0.0004..0.0008);
                let h = rng.gen_range(0.0004..0.0007);
                polys.push(vec![rect(x + w / 2.0, rng.gen_range(-0.0001..0.0001), w, h)]);
                x += w + rng.gen_range(0.0006..0.001);
            }
            polys
        }
    };
    let rotate = match kind {
        Kind::Building | Kind::Terrace | Kind::Campus | Kind::Cloister | Kind::Courtyard => rotate,
        _ => true,
    };
    Shape { kind, polygons, rotate }
}

/// One or two rows of 3 to 6 equal blocks. Each gap between blocks is
/// either narrower than a move (0.00008 to 0.00026: no drone fits) or a
/// little wider (0.00032 to 0.00048); two rows are a street of 0.0006 to
/// 0.0009 apart, open at both ends.
fn terrace(rng: &mut ChaCha8Rng) -> Vec<Rings> {
    let blocks = rng.gen_range(3..=6);
    let rows = if rng.gen_bool(0.35) { 2 } else { 1 };
    let w = rng.gen_range(0.00022..0.00045);
    let h = rng.gen_range(0.00022..0.00042);
    let street = rng.gen_range(0.0006..0.0009);
    let mut polys = Vec::new();
    for row in 0..rows {
        let y = row as f64 * (h + street);
        let mut x = 0.0;
        for _ in 0..blocks {
            polys.push(vec![rect(x + w / 2.0, y, w, h)]);
            let gap = if rng.gen_bool(0.5) {
                rng.gen_range(0.00008..0.00026)
            } else {
                rng.gen_range(0.00032..0.00048)
            };
            x += w + gap;
        }
    }
    polys
}

/// The area's outline around the origin, counter-clockwise, with about
/// `vertices` vertices and an unscaled radius near 1: a blob with smooth
/// low-frequency wobbles, vertex noise and two to four deep bays with
/// straight radial sides (notches 30 to 55 % deep). It is star-shaped from
/// the origin, so it is simple and its land is connected.
pub(super) fn area_outline(rng: &mut ChaCha8Rng, vertices: usize) -> Vec<Point> {
    let n = vertices.max(24);
    let spacing = 2.0 * PI / n as f64;
    let harmonics: Vec<(f64, f64, f64)> = (2..=5)
        .map(|h| (h as f64, rng.gen_range(0.0..0.14 / h as f64), rng.gen_range(0.0..2.0 * PI)))
        .collect();
    let radius =
        |t: f64| 1.0 + harmonics.iter().map(|&(h, a, ph)| a * (h * t + ph).cos()).sum::<f64>();
    // Bays: (centre angle, half width, depth), kept apart from each other.
    let mut bays: Vec<(f64, f64, f64)> = Vec::new();
    let want = rng.gen_range(2..=4);
    for _ in 0..100 {
        if bays.len() == want {
            break;
        }
        let c = rng.gen_range(0.0..2.0 * PI);
        let half = rng.gen_range(0.09..0.2_f64).max(1.6 * spacing);
        let depth = rng.gen_range(0.3..0.55);
        let clash = bays.iter().any(|&(c2, h2, _)| {
            let d = (c - c2).rem_euclid(2.0 * PI);
            d.min(2.0 * PI - d) < half + h2 + 0.35
        });
        if !clash && half < 0.5 {
            bays.push((c, half, depth));
        }
    }
    // Angles: the regular vertices (jittered), minus any too close to a bay
    // side, plus two vertices at each bay side.
    let mut points: Vec<(f64, f64)> = Vec::new();
    let in_bay = |t: f64| {
        bays.iter().find(|&&(c, half, _)| {
            let d = (t - c + PI).rem_euclid(2.0 * PI) - PI;
            d.abs() < half
        })
    };
    for k in 0..n {
        let t = (k as f64 + rng.gen_range(-0.3..0.3)) * spacing;
        let near_side = bays.iter().any(|&(c, half, _)| {
            let d = ((t - c + PI).rem_euclid(2.0 * PI) - PI).abs();
            (d - half).abs() < 0.3 * spacing
        });
        if near_side {
            continue;
        }
        let noise = 1.0 + rng.gen_range(-0.03..0.03);
        let r = radius(t) * noise * in_bay(t).map_or(1.0, |&(_, _, depth)| 1.0 - depth);
        points.push((t.rem_euclid(2.0 * PI), r));
    }
    for &(c, half, depth) in &bays {
        for (side, leaving) in [(c - half, false), (c + half, true)] {
            let t = side.rem_euclid(2.0 * PI);
            let r = radius(t);
            // Entering a bay (counter-clockwise): full radius first, then
            // the bay floor; leaving: the other way round. The tiny angle
            // offset keeps the order stable when sorting.
            let (first, second) =
                if leaving { (r * (1.0 - depth), r) } else { (r, r * (1.0 - depth)) };
            points.push((t - 1e-9, first));
            points.push((t + 1e-9, second));
        }
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points.into_iter().map(|(t, r)| p(r * t.cos(), r * t.sin())).collect()
}
