//! Simple polygons (one ring) and the exact "does this move touch it" test.

use super::{orient, segments_intersect, Orientation, Point};

/// A polygon given by one ring of vertices, stored without the repeated
/// closing vertex.
///
/// Invariant (checked by [`Polygon::new`]): at least three distinct
/// vertices, all finite, and a non-zero area.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    ring: Vec<Point>,
    min: Point,
    max: Point,
}

/// Why a ring is not a usable polygon.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three distinct vertices.
    #[error("a polygon needs at least 3 distinct vertices")]
    TooFewVertices,
    /// A coordinate is NaN or infinite.
    #[error("a polygon vertex is not a finite number")]
    NotFinite,
    /// All vertices are collinear.
    #[error("the polygon has zero area")]
    ZeroArea,
    /// Two non-adjacent edges meet.
    #[error("the polygon's boundary intersects itself")]
    SelfIntersecting,
}

impl Polygon {
    /// Builds a polygon from a ring. A closing vertex equal to the first one
    /// is dropped, as are consecutive duplicates.
    pub fn new(points: &[Point]) -> Result<Polygon, PolygonError> {
        if points.iter().any(|p| !p.is_finite()) {
            return Err(PolygonError::NotFinite);
        }
        let mut ring: Vec<Point> = Vec::with_capacity(points.len());
        for &p in points {
            if ring.last() != Some(&p) {
                ring.push(p);
            }
        }
        while ring.len() > 1 && ring.first() == ring.last() {
            ring.pop();
        }
        if ring.len() < 3 {
            return Err(PolygonError::TooFewVertices);
        }
        let area2: f64 = (0..ring.len())
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                a.x * b.y - b.x * a.y
            })
            .sum();
        let all_collinear =
            (2..ring.len()).all(|i| orient(ring[0], ring[1], ring[i]) == Orientation::Collinear);
        if all_collinear || area2 == 0.0 {
            return Err(PolygonError::ZeroArea);
        }
        let n = ring.len();
        for i in 0..n {
            for j in (i + 1)..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    continue;
                }
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                let (c, d) = (ring[j], ring[(j + 1) % n]);
                if segments_intersect(a, b, c, d) {
                    return Err(PolygonError::SelfIntersecting);
                }
            }
        }
        let min = Point::new(
            ring.iter().map(|p| p.x).fold(f64::INFINITY, f64::min),
            ring.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
        );
        let max = Point::new(
            ring.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
            ring.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
        );
        Ok(Polygon { ring, min, max })
    }

    /// The vertices, without the closing repeat.
    pub fn vertices(&self) -> &[Point] {
        &self.ring
    }

    /// The edges as (start, end) pairs, including the closing edge.
    pub fn edges(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        let n = self.ring.len();
        (0..n).map(move |i| (self.ring[i], self.ring[(i + 1) % n]))
    }

    /// Lower-left corner of the bounding box.
    pub fn bbox_min(&self) -> Point {
        self.min
    }

    /// Upper-right corner of the bounding box.
    pub fn bbox_max(&self) -> Point {
        self.max
    }

    /// Twice the signed area (positive for counter-clockwise rings).
    pub fn signed_area2(&self) -> f64 {
        self.edges().map(|(a, b)| a.x * b.y - b.x * a.y).sum()
    }

    /// The vertex centroid (mean of the vertices).
    pub fn vertex_centroid(&self) -> Point {
        let n = self.ring.len() as f64;
        Point::new(
            self.ring.iter().map(|p| p.x).sum::<f64>() / n,
            self.ring.iter().map(|p| p.y).sum::<f64>() / n,
        )
    }

    /// Is `p` strictly inside the polygon (even-odd rule)? The result for a
    /// point exactly on the boundary is unspecified; test the boundary with
    /// [`Polygon::touches_segment`] or [`Polygon::on_boundary`] first.
    pub fn contains_interior(&self, p: Point) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let side = orient(a, b, p);
                // The edge crosses the horizontal line through p; count it
                // when the crossing lies to the right of p.
                if (side == Orientation::CounterClockwise) == (b.y > a.y)
                    && side != Orientation::Collinear
                {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Is `p` on the polygon's boundary (exactly)?
    pub fn on_boundary(&self, p: Point) -> bool {
        self.edges().any(|(a, b)| segments_intersect(a, b, p, p))
    }

    /// Is `p` in the closed polygon (interior or boundary)?
    pub fn contains_closed(&self, p: Point) -> bool {
        self.on_boundary(p) || self.contains_interior(p)
    }

    /// A fast conservative filter: false only if the segment certainly
    /// misses the (slightly enlarged) bounding box. Clips the segment
    /// against the box's slabs (Liang–Barsky).
    fn segment_may_meet_bbox(&self, from: Point, to: Point) -> bool {
        if from.x.max(to.x) < self.min.x
            || from.x.min(to.x) > self.max.x
            || from.y.max(to.y) < self.min.y
            || from.y.min(to.y) > self.max.y
        {
            return false;
        }
        // Enlarge the box by a relative hair so rounding in the clipping
        // can never reject a segment that touches the real box.
        let pad = 1e-9 * (1.0 + self.max.x.abs().max(self.max.y.abs()));
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (d, lo, hi, p) in [
            (dx, self.min.x - pad, self.max.x + pad, from.x),
            (dy, self.min.y - pad, self.max.y + pad, from.y),
        ] {
            if d == 0.0 {
                if p < lo || p > hi {
                    return false;
                }
                continue;
            }
            let (mut a, mut b) = ((lo - p) / d, (hi - p) / d);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return false;
            }
        }
        true
    }

    /// Does the closed segment `from → to` have any point in common with the
    /// closed polygon? Crossing, touching a vertex, running along an edge and
    /// lying wholly inside all count as a hit.
    pub fn touches_segment(&self, from: Point, to: Point) -> bool {
        if !self.segment_may_meet_bbox(from, to) {
            return false;
        }
        if self.edges().any(|(a, b)| segments_intersect(from, to, a, b)) {
            return true;
        }
        // No boundary contact: the segment is wholly inside or wholly outside.
        self.contains_interior(to)
    }
}
