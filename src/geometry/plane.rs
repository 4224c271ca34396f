//! The plane itself: points, rectangles, and the exact predicates the rest
//! is built on (orientation of three points, segment intersection with
//! touching counted, distance from a point to a segment).

/// A position: `x` is longitude, `y` is latitude, both in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Longitude in degrees.
    pub x: f64,
    /// Latitude in degrees.
    pub y: f64,
}

impl Point {
    /// A point from longitude `x` and latitude `y`.
    pub const fn new(x: f64, y: f64) -> Point {
        Point { x, y }
    }

    /// Euclidean distance to `other`, in degrees.
    pub fn dist(self, other: Point) -> f64 {
        // Plain sqrt, not `hypot`: the values here are tiny but far from
        // underflow, and `hypot` is several times slower.
        self.dist2(other).sqrt()
    }

    /// Squared Euclidean distance to `other`.
    pub fn dist2(self, other: Point) -> f64 {
        let dx = self.x - other.x;
        let dy = self.y - other.y;
        dx * dx + dy * dy
    }

    /// This point moved by `(dx, dy)`.
    pub fn offset(self, dx: f64, dy: f64) -> Point {
        Point::new(self.x + dx, self.y + dy)
    }

    /// True when both coordinates are finite numbers.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

/// The turn direction of three points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// `a → b → c` turns left.
    CounterClockwise,
    /// `a → b → c` turns right.
    Clockwise,
    /// The three points lie on one line (or coincide).
    Collinear,
}

/// The exact orientation of `a → b → c`.
pub fn orient(a: Point, b: Point, c: Point) -> Orientation {
    let det = robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    );
    if det > 0.0 {
        Orientation::CounterClockwise
    } else if det < 0.0 {
        Orientation::Clockwise
    } else {
        Orientation::Collinear
    }
}

/// For collinear `p`, `q`, `r`: does `r` lie on the closed segment `pq`?
fn on_collinear_segment(p: Point, q: Point, r: Point) -> bool {
    p.x.min(q.x) <= r.x && r.x <= p.x.max(q.x) && p.y.min(q.y) <= r.y && r.y <= p.y.max(q.y)
}

/// Do the closed segments `p1p2` and `q1q2` share at least one point?
///
/// This counts proper crossings, an end point touching the other segment,
/// shared vertices and collinear overlap. Degenerate (zero-length) segments
/// are handled: a point segment hits a segment exactly when it lies on it.
pub fn segments_intersect(p1: Point, p2: Point, q1: Point, q2: Point) -> bool {
    // Bounding boxes that do not overlap cannot share a point; the float
    // comparisons here are exact.
    if p1.x.max(p2.x) < q1.x.min(q2.x)
        || q1.x.max(q2.x) < p1.x.min(p2.x)
        || p1.y.max(p2.y) < q1.y.min(q2.y)
        || q1.y.max(q2.y) < p1.y.min(p2.y)
    {
        return false;
    }
    use Orientation::*;
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    // Both ends strictly on one side of the other segment's line: no
    // point in common, whatever the other two orientations say.
    if d1 == d2 && d1 != Collinear {
        return false;
    }
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    if d3 == d4 && d3 != Collinear {
        return false;
    }
    let opposite = |a: Orientation, b: Orientation| {
        matches!((a, b), (Clockwise, CounterClockwise) | (CounterClockwise, Clockwise))
    };
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    // Otherwise they meet only if some end point lies on the other segment
    // (a collinear end point inside the other's extent).
    (d1 == Collinear && on_collinear_segment(q1, q2, p1))
        || (d2 == Collinear && on_collinear_segment(q1, q2, p2))
        || (d3 == Collinear && on_collinear_segment(p1, p2, q1))
        || (d4 == Collinear && on_collinear_segment(p1, p2, q2))
}

/// Do the segments cross at a single interior point of both (a proper
/// crossing)? Touching, collinear overlap and shared end points do not count.
pub fn segments_cross_properly(p1: Point, p2: Point, q1: Point, q2: Point) -> bool {
    use Orientation::*;
    let opposite = |a: Orientation, b: Orientation| {
        matches!((a, b), (Clockwise, CounterClockwise) | (CounterClockwise, Clockwise))
    };
    opposite(orient(q1, q2, p1), orient(q1, q2, p2))
        && opposite(orient(p1, p2, q1), orient(p1, p2, q2))
}

/// Distance from `p` to the closed segment `ab` (floating point, not exact).
pub fn point_segment_dist(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return p.dist(a);
    }
    let t = (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0);
    p.dist(Point::new(a.x + t * dx, a.y + t * dy))
}

/// An axis-aligned rectangle whose *open* interior is the allowed region.
///
/// The confinement area of the spec is such a rectangle: a position on the
/// edge is outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Smallest longitude (exclusive).
    pub min_x: f64,
    /// Smallest latitude (exclusive).
    pub min_y: f64,
    /// Largest longitude (exclusive).
    pub max_x: f64,
    /// Largest latitude (exclusive).
    pub max_y: f64,
}

impl Rect {
    /// Is `p` strictly inside (not on the edge)?
    pub fn contains_strictly(&self, p: Point) -> bool {
        self.min_x < p.x && p.x < self.max_x && self.min_y < p.y && p.y < self.max_y
    }

    /// Width (longitude extent) in degrees.
    pub fn width(&self) -> f64 {
        self.max_x - self.min_x
    }

    /// Height (latitude extent) in degrees.
    pub fn height(&self) -> f64 {
        self.max_y - self.min_y
    }

    /// Does this rectangle contain `other` (closed, as sets of points)?
    pub fn covers(&self, other: &Rect) -> bool {
        self.min_x <= other.min_x
            && self.min_y <= other.min_y
            && other.max_x <= self.max_x
            && other.max_y <= self.max_y
    }

    /// Do the closed rectangles share a point?
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.min_x <= other.max_x
            && other.min_x <= self.max_x
            && self.min_y <= other.max_y
            && other.min_y <= self.max_y
    }

    /// The rectangle grown by `d` on every side.
    pub fn expanded(&self, d: f64) -> Rect {
        Rect {
            min_x: self.min_x - d,
            min_y: self.min_y - d,
            max_x: self.max_x + d,
            max_y: self.max_y + d,
        }
    }

    /// The smallest rectangle containing every point (`None` for none).
    pub fn around(points: impl IntoIterator<Item = Point>) -> Option<Rect> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let mut r = Rect { min_x: first.x, min_y: first.y, max_x: first.x, max_y: first.y };
        for p in it {
            r.min_x = r.min_x.min(p.x);
            r.min_y = r.min_y.min(p.y);
            r.max_x = r.max_x.max(p.x);
            r.max_y = r.max_y.max(p.y);
        }
        Some(r)
    }
}
