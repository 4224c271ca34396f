//! A uniform grid over a set of points, for the two questions the fleet
//! planner asks of them: which points lie within a radius, and which are a
//! point's `k` nearest. Used by the corner graph (`fleet::corners`) and the
//! cost estimates (`fleet::costs`); measured against rstar in
//! `tools/compare` (README, "Choices measured").
//!
//! Pure computation, no I/O; it knows nothing of zones or moves.

use crate::geometry::{Point, Rect};

/// A uniform grid of points for nearest-neighbour queries.
pub struct PointGrid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl PointGrid {
    /// A grid over `points` with about two points per cell.
    pub fn new(points: &[Point]) -> PointGrid {
        let bbox = Rect::around(points.iter().copied()).unwrap_or(Rect {
            min_x: 0.0,
            min_y: 0.0,
            max_x: 1.0,
            max_y: 1.0,
        });
        let area = (bbox.width() * bbox.height()).max(1e-300);
        let cell = (2.0 * area / points.len().max(1) as f64).sqrt().max(1e-12);
        let nx = ((bbox.width() / cell) as usize + 1).min(4096);
        let ny = ((bbox.height() / cell) as usize + 1).min(4096);
        let cell = (bbox.width() / nx as f64).max(bbox.height() / ny as f64).max(1e-12);
        let mut g = PointGrid {
            x0: bbox.min_x,
            y0: bbox.min_y,
            cell,
            nx,
            ny,
            start: Vec::new(),
            items: Vec::new(),
        };
        let mut lists = vec![Vec::new(); nx * ny];
        for (k, &p) in points.iter().enumerate() {
            let (i, j) = g.cell_of(p);
            lists[j * nx + i].push(k as u32);
        }
        g.start.push(0);
        for l in lists {
            g.items.extend(l);
            g.start.push(g.items.len() as u32);
        }
        g
    }

    fn cell_of(&self, p: Point) -> (usize, usize) {
        let i = ((p.x - self.x0) / self.cell).floor().clamp(0.0, (self.nx - 1) as f64) as usize;
        let j = ((p.y - self.y0) / self.cell).floor().clamp(0.0, (self.ny - 1) as f64) as usize;
        (i, j)
    }

    /// Indices of `points` (the points the grid was built on) within `r`
    /// of `p`, ascending.
    pub fn within(&self, points: &[Point], p: Point, r: f64) -> Vec<u32> {
        let k = ((r / self.cell).ceil() as i64).max(1);
        // The cell of p, unclamped: p may lie outside the grid's box.
        let ci = ((p.x - self.x0) / self.cell).floor() as i64;
        let cj = ((p.y - self.y0) / self.cell).floor() as i64;
        let mut out = Vec::new();
        for j in (cj - k).max(0)..=(cj + k).min(self.ny as i64 - 1) {
            for i in (ci - k).max(0)..=(ci + k).min(self.nx as i64 - 1) {
                let c = j as usize * self.nx + i as usize;
                for &q in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    if points[q as usize].dist(p) <= r {
                        out.push(q);
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The `k` points nearest to `p` (by Euclidean distance, ties by index),
    /// excluding `skip`.
    pub fn nearest(&self, points: &[Point], p: Point, k: usize, skip: Option<usize>) -> Vec<u32> {
        let (ci, cj) = self.cell_of(p);
        let mut found: Vec<(f64, u32)> = Vec::new();
        let mut ring = 0usize;
        loop {
            let (i0, i1) = (ci.saturating_sub(ring), (ci + ring).min(self.nx - 1));
            let (j0, j1) = (cj.saturating_sub(ring), (cj + ring).min(self.ny - 1));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    // Only the ring's own cells are new (clamped at the
                    // grid's edges, inner cells were seen by earlier rings).
                    if i.abs_diff(ci).max(j.abs_diff(cj)) != ring {
                        continue;
                    }
                    let c = j * self.nx + i;
                    for &q in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                        if Some(q as usize) != skip {
                            found.push((points[q as usize].dist(p), q));
                        }
                    }
                }
            }
            // Every point within `ring * cell` of p has been seen: once k
            // of them are that close, they are the k nearest.
            let covered = ring as f64 * self.cell;
            let all = i0 == 0 && j0 == 0 && i1 == self.nx - 1 && j1 == self.ny - 1;
            if all || found.iter().filter(|e| e.0 <= covered).count() >= k {
                found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                found.truncate(k);
                return found.into_iter().map(|(_, q)| q).collect();
            }
            ring += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::unit_stream;

    #[test]
    fn nearest_neighbours_match_a_brute_force_search() {
        let mut next = unit_stream(7);
        let points: Vec<Point> =
            (0..500).map(|_| Point::new(next() * 0.03, next() * 0.01)).collect();
        let grid = PointGrid::new(&points);
        for i in (0..500).step_by(37) {
            let got = grid.nearest(&points, points[i], 12, Some(i));
            let mut all: Vec<(f64, u32)> = (0..500u32)
                .filter(|&j| j as usize != i)
                .map(|j| (points[j as usize].dist(points[i]), j))
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let want: Vec<u32> = all.iter().take(12).map(|e| e.1).collect();
            assert_eq!(got, want, "point {i}");
            let r = 0.004;
            let w = grid.within(&points, points[i], r);
            let bf: Vec<u32> =
                (0..500u32).filter(|&j| points[j as usize].dist(points[i]) <= r).collect();
            assert_eq!(w, bf);
        }
    }
}
