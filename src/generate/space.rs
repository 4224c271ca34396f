//! The generator's spatial helpers: a bucket grid over boxes (so that
//! placing thousands of zones never compares all pairs), floating-point
//! distances between rings, and the clearance raster with its flood fill.
//!
//! Nothing here decides a rule of the spec: the exact predicates of
//! `geometry` do that. These are estimates used to keep generated features
//! apart with a margin, so rounding never matters.

use crate::geometry::{point_segment_dist, segments_intersect, Point, Polygon, Rect};

/// A uniform grid of buckets over a box; an item is listed in every cell its
/// box overlaps. Cell indices are clamped, so boxes outside the grid still
/// find every item that can matter.
pub(super) struct Buckets {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl Buckets {
    /// An empty grid over `bbox` with cells of about `cell` degrees (at most
    /// 1024 a side).
    pub(super) fn new(bbox: Rect, cell: f64) -> Buckets {
        let cell = cell.max(bbox.width() / 1024.0).max(bbox.height() / 1024.0);
        let nx = ((bbox.width() / cell).ceil() as usize).max(1);
        let ny = ((bbox.height() / cell).ceil() as usize).max(1);
        Buckets { x0: bbox.min_x, y0: bbox.min_y, cell, nx, ny, cells: vec![Vec::new(); nx * ny] }
    }

    fn col(&self, x: f64) -> usize {
        let c = ((x - self.x0) / self.cell).floor();
        if c.is_nan() || c < 0.0 {
            0
        } else {
            (c as usize).min(self.nx - 1)
        }
    }

    fn row(&self, y: f64) -> usize {
        let r = ((y - self.y0) / self.cell).floor();
        if r.is_nan() || r < 0.0 {
            0
        } else {
            (r as usize).min(self.ny - 1)
        }
    }

    /// Lists item `id` in every cell that `b` overlaps.
    pub(super) fn insert(&mut self, id: u32, b: Rect) {
        for j in self.row(b.min_y)..=self.row(b.max_y) {
            for i in self.col(b.min_x)..=self.col(b.max_x) {
                self.cells[j * self.nx + i].push(id);
            }
        }
    }

    /// The items whose cells overlap `b`, sorted and without repeats.
    pub(super) fn query(&self, b: Rect, out: &mut Vec<u32>) {
        out.clear();
        for j in self.row(b.min_y)..=self.row(b.max_y) {
            for i in self.col(b.min_x)..=self.col(b.max_x) {
                out.extend_from_slice(&self.cells[j * self.nx + i]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The bounding box of some points.
pub(super) fn bbox_of(points: &[Point]) -> Rect {
    Rect::around(points.iter().copied()).expect("a ring has vertices")
}

/// The gap between two boxes (0 when they overlap).
pub(super) fn box_gap(a: &Rect, b: &Rect) -> f64 {
    let dx = (a.min_x - b.max_x).max(b.min_x - a.max_x).max(0.0);
    let dy = (a.min_y - b.max_y).max(b.min_y - a.max_y).max(0.0);
    dx.hypot(dy)
}

/// Is `p` inside the ring (even-odd, floating point; the boundary may go
/// either way)?
pub(super) fn in_ring(p: Point, ring: &[Point]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// The distance between two closed segments (0 when they meet).
pub(super) fn segment_gap(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment_dist(a, c, d)
        .min(point_segment_dist(b, c, d))
        .min(point_segment_dist(c, a, b))
        .min(point_segment_dist(d, a, b))
}

/// The edges of a ring, closing edge included.
pub(super) fn ring_edges(ring: &[Point]) -> impl Iterator<Item = (Point, Point)> + '_ {
    let n = ring.len();
    (0..n).map(move |k| (ring[k], ring[(k + 1) % n]))
}

/// Are the closed regions bounded by rings `a` and `b` closer than `d`
/// (overlap and containment count as distance 0)?
pub(super) fn rings_closer_than(a: &[Point], b: &[Point], d: f64) -> bool {
    if box_gap(&bbox_of(a), &bbox_of(b)) >= d {
        return false;
    }
    if in_ring(a[0], b) || in_ring(b[0], a) {
        return true;
    }
    ring_edges(a).any(|(p, q)| ring_edges(b).any(|(r, s)| segment_gap(p, q, r, s) < d))
}

/// Unit steps to the 8 neighbours of a cell with their costs in tenths of
/// a cell: 10 along an axis, 15 on a diagonal (more than 10·√2, so a path's
/// cost is never less than its length).
const STEPS: [(i64, i64, u32); 8] = [
    (1, 0, 10),
    (-1, 0, 10),
    (0, 1, 10),
    (0, -1, 10),
    (1, 1, 15),
    (1, -1, 15),
    (-1, 1, 15),
    (-1, -1, 15),
];

/// A grid of square cells over the area's box holding, for each cell centre,
/// its clearance: the distance to the nearest zone or to the area's
/// boundary (0 inside a zone or outside the area), capped at `cap`.
pub(super) struct Raster {
    pub(super) x0: f64,
    pub(super) y0: f64,
    pub(super) cell: f64,
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) clear: Vec<f32>,
}

impl Raster {
    /// Rasterises the area `ring` and the zones with cells of `cell` degrees.
    pub(super) fn new(ring: &[Point], zones: &[&Polygon], cell: f64, cap: f64) -> Raster {
        let b = bbox_of(ring).expanded(cell);
        let nx = (b.width() / cell).ceil() as usize;
        let ny = (b.height() / cell).ceil() as usize;
        let mut r = Raster { x0: b.min_x, y0: b.min_y, cell, nx, ny, clear: vec![0.0; nx * ny] };
        // Inside the area: a scan line through every row of cell centres.
        let mut xs = Vec::new();
        for j in 0..ny {
            let y = r.y0 + (j as f64 + 0.5) * cell;
            xs.clear();
            for (a, b) in ring_edges(ring) {
                if (a.y > y) != (b.y > y) {
                    xs.push(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let i0 = ((pair[0] - r.x0) / cell - 0.5).ceil().max(0.0) as usize;
                let i1 = ((pair[1] - r.x0) / cell - 0.5).floor();
                if i1 < 0.0 {
                    continue;
                }
                for i in i0..=(i1 as usize).min(nx - 1) {
                    r.clear[j * nx + i] = cap as f32;
                }
            }
        }
        // Near the boundary: the distance to its edges.
        for (a, b) in ring_edges(ring) {
            r.lower_near(bbox_of(&[a, b]).expanded(cap), |p| point_segment_dist(p, a, b));
        }
        for zone in zones {
            r.lower_near(zone.bbox().expanded(cap), |p| {
                if zone.contains_interior(p) {
                    return 0.0;
                }
                zone.edges().map(|(a, b)| point_segment_dist(p, a, b)).fold(f64::INFINITY, f64::min)
            });
        }
        r
    }

    /// Lowers the clearance of every cell whose centre lies in `b` to
    /// `dist(centre)` where that is smaller.
    fn lower_near(&mut self, b: Rect, dist: impl Fn(Point) -> f64) {
        let i0 = (((b.min_x - self.x0) / self.cell - 0.5).floor().max(0.0)) as usize;
        let j0 = (((b.min_y - self.y0) / self.cell - 0.5).floor().max(0.0)) as usize;
        let i1 = (((b.max_x - self.x0) / self.cell).ceil().max(0.0) as usize).min(self.nx - 1);
        let j1 = (((b.max_y - self.y0) / self.cell).ceil().max(0.0) as usize).min(self.ny - 1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                let c = j * self.nx + i;
                if self.clear[c] > 0.0 {
                    let d = dist(self.centre(c)) as f32;
                    if d < self.clear[c] {
                        self.clear[c] = d;
                    }
                }
            }
        }
    }

    /// The centre of cell `c`.
    pub(super) fn centre(&self, c: usize) -> Point {
        let (i, j) = (c % self.nx, c / self.nx);
        Point::new(self.x0 + (i as f64 + 0.5) * self.cell, self.y0 + (j as f64 + 0.5) * self.cell)
    }

    /// The cells whose centres lie within `d` of `p`.
    pub(super) fn cells_near(&self, p: Point, d: f64) -> Vec<usize> {
        let reach = (d / self.cell).ceil() as i64 + 1;
        let ci = ((p.x - self.x0) / self.cell).floor() as i64;
        let cj = ((p.y - self.y0) / self.cell).floor() as i64;
        let mut out = Vec::new();
        for j in (cj - reach)..=(cj + reach) {
            for i in (ci - reach)..=(ci + reach) {
                if i < 0 || j < 0 || i >= self.nx as i64 || j >= self.ny as i64 {
                    continue;
                }
                let c = j as usize * self.nx + i as usize;
                if self.centre(c).dist(p) <= d {
                    out.push(c);
                }
            }
        }
        out
    }

    /// The neighbour of `c` one `step` away, if on the grid; a diagonal step
    /// also needs both cells beside it to pass `ok` (no cutting corners).
    fn neighbour(&self, c: usize, (di, dj, _): (i64, i64, u32), ok: &[bool]) -> Option<usize> {
        let (i, j) = ((c % self.nx) as i64 + di, (c / self.nx) as i64 + dj);
        if i < 0 || j < 0 || i >= self.nx as i64 || j >= self.ny as i64 {
            return None;
        }
        let n = j as usize * self.nx + i as usize;
        if di != 0 && dj != 0 {
            let side_a = (c / self.nx) * self.nx + i as usize;
            let side_b = j as usize * self.nx + c % self.nx;
            if !ok[side_a] || !ok[side_b] {
                return None;
            }
        }
        ok[n].then_some(n)
    }

    /// The largest 8-connected set of cells with `ok` (the first found on a
    /// tie), as a mask.
    pub(super) fn largest_component(&self, ok: &[bool]) -> Vec<bool> {
        let mut label = vec![u32::MAX; ok.len()];
        let (mut best, mut best_size) = (u32::MAX, 0usize);
        let mut stack = Vec::new();
        let mut next = 0u32;
        for s in 0..ok.len() {
            if !ok[s] || label[s] != u32::MAX {
                continue;
            }
            let mut size = 0usize;
            label[s] = next;
            stack.push(s);
            while let Some(c) = stack.pop() {
                size += 1;
                for step in STEPS {
                    if let Some(n) = self.neighbour(c, step, ok) {
                        if label[n] == u32::MAX {
                            label[n] = next;
                            stack.push(n);
                        }
                    }
                }
            }
            if size > best_size {
                (best, best_size) = (next, size);
            }
            next += 1;
        }
        label.iter().map(|&l| l == best && best != u32::MAX).collect()
    }

    /// Path costs (tenths of a cell, see `STEPS`) from the nearest of
    /// `sources` over cells with `ok`, up to `limit`; `u32::MAX` where not
    /// reached. Dial's bucket queue: the costs are small integers.
    pub(super) fn geodesic(&self, ok: &[bool], sources: &[usize], limit: u32) -> Vec<u32> {
        const SLOTS: usize = 16;
        let mut dist = vec![u32::MAX; ok.len()];
        let mut queue: Vec<Vec<usize>> = vec![Vec::new(); SLOTS];
        let mut pending = 0usize;
        for &s in sources {
            if dist[s] != 0 {
                dist[s] = 0;
                queue[0].push(s);
                pending += 1;
            }
        }
        let mut d = 0u32;
        while pending > 0 && d <= limit {
            let items = std::mem::take(&mut queue[d as usize % SLOTS]);
            pending -= items.len();
            for c in items {
                if dist[c] != d {
                    continue;
                }
                for step in STEPS {
                    let Some(n) = self.neighbour(c, step, ok) else { continue };
                    let nd = d + step.2;
                    if nd <= limit && nd < dist[n] {
                        dist[n] = nd;
                        queue[nd as usize % SLOTS].push(n);
                        pending += 1;
                    }
                }
            }
            d += 1;
        }
        dist
    }
}
