//! Polygons (an outer ring and optional holes) and the exact "does this move
//! touch it" test.
//!
//! Rings are combined by the even-odd rule, as GeoJSON and the referees
//! read them: a hole is not part of the polygon. Polygons with many edges
//! (a city's outline) carry an [`EdgeIndex`] so that a segment or point
//! test only looks at the edges near it; the decisions are the same as a
//! scan of every edge, only faster.

use super::grid::Grid;
use super::plane::{orient, point_segment_dist, segments_intersect, Orientation, Point, Rect};

/// A polygon: one outer ring and any number of holes, each stored without
/// the repeated closing vertex.
///
/// Invariant (checked by [`Polygon::new`] and [`Polygon::with_holes`]):
/// every ring has at least three distinct vertices, all finite, a
/// non-zero area, and is simple.
#[derive(Clone, Debug)]
pub struct Polygon {
    /// `rings[0]` is the outer ring, the rest are holes.
    rings: Vec<Vec<Point>>,
    min: Point,
    max: Point,
    /// Present when the polygon has many edges.
    index: Option<Box<EdgeIndex>>,
}

impl PartialEq for Polygon {
    fn eq(&self, other: &Polygon) -> bool {
        self.rings == other.rings
    }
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
    /// Two edges meet other than at their shared vertex.
    #[error("the polygon's boundary intersects itself")]
    SelfIntersecting,
}

/// Polygons with more edges than this get an [`EdgeIndex`].
const INDEX_EDGES: usize = 32;

/// Cleans one ring (drops consecutive duplicates and the closing vertex)
/// and checks it.
fn ring_from(points: &[Point]) -> Result<Vec<Point>, PolygonError> {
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
    // A simple ring has a non-zero area, so simplicity is the first test
    // (a bow tie is self-intersecting, not merely of zero area).
    let folded = !ring_is_simple(&ring);
    let area2: f64 = (0..ring.len())
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    let all_collinear =
        (2..ring.len()).all(|i| orient(ring[0], ring[1], ring[i]) == Orientation::Collinear);
    if all_collinear {
        return Err(PolygonError::ZeroArea);
    }
    if folded {
        return Err(PolygonError::SelfIntersecting);
    }
    if area2 == 0.0 {
        return Err(PolygonError::ZeroArea);
    }
    Ok(ring)
}

/// Is the closed ring (no repeated vertex) simple: adjacent edges share
/// only their common vertex (no fold-back) and non-adjacent edges share no
/// point? A sweep over the edges sorted by their smallest x, so a ring of
/// thousands of vertices is checked in well under a second.
fn ring_is_simple(ring: &[Point]) -> bool {
    let n = ring.len();
    let edge = |k: usize| (ring[k], ring[(k + 1) % n]);
    // Fold-back at a vertex: the two edges at it are collinear and overlap.
    for k in 0..n {
        let (a, b, c) = (ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]);
        if orient(a, b, c) == Orientation::Collinear {
            let within = |p: Point, q: Point, r: Point| {
                p.x.min(q.x) <= r.x
                    && r.x <= p.x.max(q.x)
                    && p.y.min(q.y) <= r.y
                    && r.y <= p.y.max(q.y)
            };
            if within(a, b, c) || within(b, c, a) {
                return false;
            }
        }
    }
    let boxes: Vec<(f64, f64, f64, f64)> = (0..n)
        .map(|k| {
            let (a, b) = edge(k);
            (a.x.min(b.x), a.x.max(b.x), a.y.min(b.y), a.y.max(b.y))
        })
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| boxes[i].0.total_cmp(&boxes[j].0).then(i.cmp(&j)));
    for (pos, &i) in order.iter().enumerate() {
        let (_, x1, y0, y1) = boxes[i];
        for &j in &order[pos + 1..] {
            if boxes[j].0 > x1 {
                break;
            }
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if adjacent || boxes[j].2 > y1 || boxes[j].3 < y0 {
                continue;
            }
            let (a, b) = edge(i);
            let (c, d) = edge(j);
            if segments_intersect(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

impl Polygon {
    /// Builds a polygon from one ring. A closing vertex equal to the first
    /// one is dropped, as are consecutive duplicates.
    pub fn new(points: &[Point]) -> Result<Polygon, PolygonError> {
        Polygon::with_holes(points, &[])
    }

    /// Builds a polygon from an outer ring and holes (each cleaned as in
    /// [`Polygon::new`]). Rings are combined by the even-odd rule; how the
    /// holes lie relative to the outer ring is not checked.
    pub fn with_holes(outer: &[Point], holes: &[Vec<Point>]) -> Result<Polygon, PolygonError> {
        let mut rings = vec![ring_from(outer)?];
        for h in holes {
            rings.push(ring_from(h)?);
        }
        let all = || rings.iter().flatten();
        let min = Point::new(
            all().map(|p| p.x).fold(f64::INFINITY, f64::min),
            all().map(|p| p.y).fold(f64::INFINITY, f64::min),
        );
        let max = Point::new(
            all().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
            all().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
        );
        let edges: usize = rings.iter().map(Vec::len).sum();
        let mut poly = Polygon { rings, min, max, index: None };
        if edges > INDEX_EDGES {
            let index = EdgeIndex::new(&poly);
            poly.index = Some(Box::new(index));
        }
        Ok(poly)
    }

    /// The vertices of the outer ring, without the closing repeat.
    pub fn vertices(&self) -> &[Point] {
        &self.rings[0]
    }

    /// The holes' rings (empty for most polygons).
    pub fn holes(&self) -> &[Vec<Point>] {
        &self.rings[1..]
    }

    /// Every ring, the outer one first.
    pub fn rings(&self) -> &[Vec<Point>] {
        &self.rings
    }

    /// The edges of every ring as (start, end) pairs, closing edges
    /// included, outer ring first.
    pub fn edges(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        self.rings.iter().flat_map(|ring| {
            let n = ring.len();
            (0..n).map(move |i| (ring[i], ring[(i + 1) % n]))
        })
    }

    fn edge(&self, id: u32) -> (Point, Point) {
        let mut k = id as usize;
        for ring in &self.rings {
            if k < ring.len() {
                return (ring[k], ring[(k + 1) % ring.len()]);
            }
            k -= ring.len();
        }
        unreachable!("edge ids come from this polygon's index")
    }

    /// Lower-left corner of the bounding box.
    pub fn bbox_min(&self) -> Point {
        self.min
    }

    /// Upper-right corner of the bounding box.
    pub fn bbox_max(&self) -> Point {
        self.max
    }

    /// The bounding box.
    pub fn bbox(&self) -> Rect {
        Rect { min_x: self.min.x, min_y: self.min.y, max_x: self.max.x, max_y: self.max.y }
    }

    /// Twice the signed area of the outer ring (positive when counter-clockwise).
    pub fn signed_area2(&self) -> f64 {
        ring_area2(&self.rings[0])
    }

    /// The vertex centroid (mean of the outer ring's vertices).
    pub fn vertex_centroid(&self) -> Point {
        let ring = &self.rings[0];
        let n = ring.len() as f64;
        Point::new(
            ring.iter().map(|p| p.x).sum::<f64>() / n,
            ring.iter().map(|p| p.y).sum::<f64>() / n,
        )
    }

    /// Is `p` strictly inside the polygon (even-odd rule over all rings)?
    /// The result for a point exactly on the boundary is unspecified; test
    /// the boundary with [`Polygon::touches_segment`] or
    /// [`Polygon::on_boundary`] first.
    pub fn contains_interior(&self, p: Point) -> bool {
        let crosses = |(a, b): (Point, Point)| {
            if (a.y > p.y) == (b.y > p.y) {
                return false;
            }
            let side = orient(a, b, p);
            // The edge crosses the horizontal line through p; count it
            // when the crossing lies to the right of p.
            (side == Orientation::CounterClockwise) == (b.y > a.y) && side != Orientation::Collinear
        };
        let mut inside = false;
        match &self.index {
            Some(index) => {
                for &id in index.strip(p.y) {
                    if crosses(self.edge(id)) {
                        inside = !inside;
                    }
                }
            }
            None => {
                for e in self.edges() {
                    if crosses(e) {
                        inside = !inside;
                    }
                }
            }
        }
        inside
    }

    /// Is `p` on the polygon's boundary (exactly)?
    pub fn on_boundary(&self, p: Point) -> bool {
        self.boundary_meets_segment(p, p)
    }

    /// Is `p` in the closed polygon (interior or boundary)?
    pub fn contains_closed(&self, p: Point) -> bool {
        self.on_boundary(p) || self.contains_interior(p)
    }

    /// Does the closed segment `from → to` share a point with the polygon's
    /// boundary (any ring)? Exact.
    pub fn boundary_meets_segment(&self, from: Point, to: Point) -> bool {
        match &self.index {
            Some(index) => index.near_segment(from, to).any(|id| {
                let (a, b) = self.edge(id);
                segments_intersect(from, to, a, b)
            }),
            None => self.edges().any(|(a, b)| segments_intersect(from, to, a, b)),
        }
    }

    /// The edges the closed segment `from → to` may meet: with the edge
    /// index, those listed in the cells it passes (some more than once);
    /// without, every edge. Every edge the segment meets is among them.
    pub fn edges_near_segment(
        &self,
        from: Point,
        to: Point,
    ) -> impl Iterator<Item = (Point, Point)> + '_ {
        let (indexed, all) = match &self.index {
            Some(index) => (Some(index.near_segment(from, to).map(|id| self.edge(id))), None),
            None => (None, Some(self.edges())),
        };
        indexed.into_iter().flatten().chain(all.into_iter().flatten())
    }

    /// Is some edge within `margin` of `p` (by [`point_segment_dist`])?
    /// With the edge index only the edges of the cells around `p` are
    /// measured; the answer is the same as over every edge.
    pub fn boundary_within(&self, p: Point, margin: f64) -> bool {
        let near = |(a, b): (Point, Point)| point_segment_dist(p, a, b) <= margin;
        match &self.index {
            Some(index) => {
                // Twice the margin: the box's own rounding cannot lose an
                // edge that the distance, rounded too, calls near.
                let pad = 2.0 * margin;
                let (lo, hi) = (Point::new(p.x - pad, p.y - pad), Point::new(p.x + pad, p.y + pad));
                index.near_box(lo, hi).any(|id| near(self.edge(id)))
            }
            None => self.edges().any(near),
        }
    }

    /// The first edge (in ring order, counting every ring) that the closed
    /// segment meets, for messages.
    pub fn first_edge_met(&self, from: Point, to: Point) -> Option<(usize, Point, Point)> {
        self.edges()
            .enumerate()
            .find(|(_, (a, b))| segments_intersect(from, to, *a, *b))
            .map(|(k, (a, b))| (k, a, b))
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
        if self.boundary_meets_segment(from, to) {
            return true;
        }
        // No boundary contact: the segment is wholly inside or wholly outside.
        self.contains_interior(to)
    }

    /// Is `p` strictly inside: in the interior and not on the boundary?
    pub fn contains_strictly(&self, p: Point) -> bool {
        !self.on_boundary(p) && self.contains_interior(p)
    }

    /// Does the closed segment `from → to` lie strictly inside the polygon
    /// (no boundary contact, end inside)?
    pub fn contains_segment_strictly(&self, from: Point, to: Point) -> bool {
        !self.boundary_meets_segment(from, to) && self.contains_interior(to)
    }

    /// Is this a rectangle with axis-parallel edges (four vertices, no
    /// holes)? Then it is returned as a [`Rect`].
    pub fn as_axis_rect(&self) -> Option<Rect> {
        let r = &self.rings[0];
        if self.rings.len() != 1 || r.len() != 4 {
            return None;
        }
        let axis = (0..4).all(|i| {
            let (a, b) = (r[i], r[(i + 1) % 4]);
            (a.x == b.x) != (a.y == b.y)
        });
        axis.then(|| self.bbox())
    }
}

/// Twice the signed area of a ring (positive when counter-clockwise).
pub fn ring_area2(ring: &[Point]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum()
}

/// A uniform grid over a polygon's bounding box listing the edges whose
/// bounding boxes overlap each cell, plus horizontal strips for the
/// even-odd ray test. Cell indices are clamped, so a query outside the box
/// still finds every edge that can matter.
#[derive(Clone, Debug)]
struct EdgeIndex {
    grid: Grid,
    /// CSR: `cells[start[c]..start[c + 1]]` are the edges of cell `c`.
    start: Vec<u32>,
    cells: Vec<u32>,
    /// CSR per row of cells: the edges whose y-extent overlaps the row.
    strip_start: Vec<u32>,
    strips: Vec<u32>,
}

impl EdgeIndex {
    fn new(poly: &Polygon) -> EdgeIndex {
        let edges: Vec<(Point, Point)> = poly.edges().collect();
        let side = (edges.len() as f64).sqrt().ceil().clamp(1.0, 256.0) as usize;
        let (x0, y0) = (poly.min.x, poly.min.y);
        let (w, h) = (poly.max.x - x0, poly.max.y - y0);
        let (nx, ny) = (side, side);
        let cw = if w > 0.0 { w / nx as f64 } else { 1.0 };
        let ch = if h > 0.0 { h / ny as f64 } else { 1.0 };
        let mut index = EdgeIndex {
            grid: Grid { x0, y0, cw, ch, nx, ny },
            start: Vec::new(),
            cells: Vec::new(),
            strip_start: Vec::new(),
            strips: Vec::new(),
        };
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        let mut per_row: Vec<Vec<u32>> = vec![Vec::new(); ny];
        for (id, &(a, b)) in edges.iter().enumerate() {
            let (lo, hi) =
                (Point::new(a.x.min(b.x), a.y.min(b.y)), Point::new(a.x.max(b.x), a.y.max(b.y)));
            for (j, i0, i1) in index.grid.box_cells(lo, hi) {
                per_row[j].push(id as u32);
                for i in i0..=i1 {
                    per_cell[j * nx + i].push(id as u32);
                }
            }
        }
        let flatten = |lists: Vec<Vec<u32>>| {
            let mut start = Vec::with_capacity(lists.len() + 1);
            let mut flat = Vec::new();
            start.push(0);
            for l in lists {
                flat.extend(l);
                start.push(flat.len() as u32);
            }
            (start, flat)
        };
        (index.start, index.cells) = flatten(per_cell);
        (index.strip_start, index.strips) = flatten(per_row);
        index
    }

    /// Edge ids whose cells the segment passes through (possibly with
    /// repeats; [`Grid::segment_cells`]). The cell of a coordinate is
    /// computed by a monotone rounding, so an edge that meets the segment
    /// has the meeting point in its box and in a cell of the walk.
    fn near_segment(&self, a: Point, b: Point) -> impl Iterator<Item = u32> + '_ {
        self.listed(self.grid.segment_cells(a, b, 0.0))
    }

    /// The edge ids listed in these cells, given row by row as `(row, first
    /// column, last column)`.
    fn listed<'a>(
        &'a self,
        rows: impl Iterator<Item = (usize, usize, usize)> + 'a,
    ) -> impl Iterator<Item = u32> + 'a {
        let nx = self.grid.nx;
        rows.flat_map(move |(j, i0, i1)| {
            let (s, e) = (self.start[j * nx + i0] as usize, self.start[j * nx + i1 + 1] as usize);
            self.cells[s..e].iter().copied()
        })
    }

    /// Edge ids listed in the cells of the box `lo`–`hi` (possibly with
    /// repeats): every edge with a point in the box is among them.
    fn near_box(&self, lo: Point, hi: Point) -> impl Iterator<Item = u32> + '_ {
        self.listed(self.grid.box_cells(lo, hi))
    }

    /// Edge ids whose y-extent overlaps the row of `y` (every edge that can
    /// straddle the horizontal line through `y` is among them).
    fn strip(&self, y: f64) -> &[u32] {
        let j = self.grid.row(y);
        &self.strips[self.strip_start[j] as usize..self.strip_start[j + 1] as usize]
    }
}
