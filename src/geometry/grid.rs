//! A uniform grid of cells over a box, for the indexes of zones (`world`)
//! and of a polygon's edges (`geometry::polygon`): which cell a point falls
//! in, and which cells a segment passes through.
//!
//! Cell numbers are clamped to the grid, so a point outside the box falls
//! in an edge cell; an index that files each item under the cells of its
//! bounding box (by the same rounding) therefore finds every item whose box
//! holds a point of a query. The grid holds no items itself.

use super::plane::Point;

/// `nx × ny` cells of `cw × ch` from `(x0, y0)`.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The west edge of the first column.
    pub x0: f64,
    /// The south edge of the first row.
    pub y0: f64,
    /// A cell's width.
    pub cw: f64,
    /// A cell's height.
    pub ch: f64,
    /// Columns (at least one).
    pub nx: usize,
    /// Rows (at least one).
    pub ny: usize,
}

/// A share of a cell's side added around a query, for rounding at cell
/// borders (far above the doubles' rounding of a cell's position, far below
/// a cell).
const HAIR: f64 = 1e-7;
/// Added around a query too, relative to the size of its coordinates: far
/// above their rounding (about 1e-16 of it), whatever the size of a cell.
const ROUNDING: f64 = 1e-13;

impl Grid {
    /// The column of `x` (clamped; 0 for NaN). Monotone in `x`.
    pub fn col(&self, x: f64) -> usize {
        clamp((x - self.x0) / self.cw, self.nx)
    }

    /// The row of `y` (clamped; 0 for NaN). Monotone in `y`.
    pub fn row(&self, y: f64) -> usize {
        clamp((y - self.y0) / self.ch, self.ny)
    }

    /// Should a row's columns of [`Grid::segment_cells`] be taken from the
    /// first (west) to the last, to start at `a`'s end?
    pub fn from_a(a: Point, b: Point) -> bool {
        a.x <= b.x
    }

    /// The cells of the box from `lo` to `hi`, as `(row, first column,
    /// last column)`.
    pub fn box_cells(&self, lo: Point, hi: Point) -> impl Iterator<Item = (usize, usize, usize)> {
        let (i0, i1) = (self.col(lo.x), self.col(hi.x));
        (self.row(lo.y)..=self.row(hi.y)).map(move |j| (j, i0, i1))
    }

    /// The cells within `pad` (in each axis) of the segment `a`–`b`, row by
    /// row as `(row, first column, last column)`: every cell holding a
    /// point within `pad` of the segment is among them (a hair more, for
    /// rounding), and for a long slanted segment far fewer than the cells
    /// of its bounding box. The rows come from `a`'s end to `b`'s, so a
    /// search that stops at the first hit finds what is nearest `a` early
    /// ([`Grid::from_a`] tells in which order to take a row's columns).
    pub fn segment_cells(
        &self,
        a: Point,
        b: Point,
        pad: f64,
    ) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let size = 1.0 + a.x.abs().max(b.x.abs()).max(a.y.abs()).max(b.y.abs());
        let (px, py) =
            (pad + HAIR * self.cw + ROUNDING * size, pad + HAIR * self.ch + ROUNDING * size);
        let (ylo, yhi) = (a.y.min(b.y) - py, a.y.max(b.y) + py);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let (first, last) = (self.row(ylo), self.row(yhi));
        let up = a.y <= b.y;
        (0..=last - first).map(move |k| {
            let j = if up { first + k } else { last - k };
            // The row's band of latitudes (unbounded at the clamped ends),
            // widened by the pad.
            let lo = if j == 0 { f64::NEG_INFINITY } else { self.y0 + j as f64 * self.ch - py };
            let hi = if j + 1 == self.ny {
                f64::INFINITY
            } else {
                self.y0 + (j + 1) as f64 * self.ch + py
            };
            // The part of the segment in the band, by its parameter.
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            if dy != 0.0 {
                let (u, v) = ((lo - a.y) / dy, (hi - a.y) / dy);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
            if t0 > t1 {
                // Only rounding puts a row of the range off the segment:
                // take the whole span then.
                (t0, t1) = (0.0, 1.0);
            }
            let (x0, x1) = (a.x + t0 * dx, a.x + t1 * dx);
            (j, self.col(x0.min(x1) - px), self.col(x0.max(x1) + px))
        })
    }
}

/// The cell `⌊c⌋` of `n`, clamped to the grid (NaN: the first). For
/// `c ≥ 0` the cast's truncation is the floor, and anything below 0 is the
/// first cell either way: no call to `floor` (a library call on baseline
/// x86-64: about 2 % of a Kotka day's CPU went to it here).
fn clamp(c: f64, n: usize) -> usize {
    if c.is_nan() || c < 0.0 {
        0
    } else {
        (c as usize).min(n - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::stream::unit_stream;

    /// A cell is the floor clamped to the grid, for values below, in and
    /// beyond it, at and beside whole numbers, infinite and NaN.
    #[test]
    fn a_cell_is_the_floor_clamped_to_the_grid() {
        let by_floor = |c: f64, n: usize| {
            let f = c.floor();
            if f.is_nan() || f < 0.0 {
                0
            } else {
                (f as usize).min(n - 1)
            }
        };
        let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 1e300, -1e300];
        for k in -40..=40 {
            let w = k as f64 / 4.0;
            values.extend([w, w - 1e-12, w + 1e-12, f64::from_bits(w.to_bits() + 1)]);
        }
        for c in values {
            for n in [1, 3, 7] {
                assert_eq!(clamp(c, n), by_floor(c, n), "{c} of {n}");
            }
        }
    }

    /// The walk starts at `a`'s row and goes row by row to `b`'s, in
    /// either direction (a search that stops at the first zone touched
    /// relies on meeting the zones beside `a` first).
    #[test]
    fn the_walk_goes_from_a_to_b() {
        let g = Grid { x0: 0.0, y0: 0.0, cw: 1.0, ch: 1.0, nx: 10, ny: 10 };
        let mut next = unit_stream(11);
        for _ in 0..500 {
            let a = Point::new(10.0 * next(), 10.0 * next());
            let b = Point::new(10.0 * next(), 10.0 * next());
            let rows: Vec<usize> = g.segment_cells(a, b, 0.0).map(|(j, _, _)| j).collect();
            assert_eq!(rows.first(), Some(&g.row(a.y)), "{a:?}–{b:?}");
            assert_eq!(rows.last(), Some(&g.row(b.y)), "{a:?}–{b:?}");
            assert!(rows.windows(2).all(|w| w[0].abs_diff(w[1]) == 1), "{a:?}–{b:?}: {rows:?}");
        }
    }

    /// Every point near a segment lies in a cell the walk gives, on random
    /// segments (long, short, steep, flat, outside the grid).
    #[test]
    fn the_walk_holds_every_cell_a_segment_comes_near() {
        let mut g = Grid { x0: -3.2, y0: 55.9, cw: 0.001, ch: 0.0007, nx: 40, ny: 50 };
        let mut next = unit_stream(7);
        let mut fewer = 0;
        for round in 0..2000 {
            if round == 1500 {
                // Cells of 1e-14°, about the rounding of the coordinates:
                // only the pad relative to their size covers it.
                g = Grid { x0: -3.2, y0: 55.9, cw: 1e-14, ch: 1e-14, nx: 400, ny: 500 };
            }
            let scale = if round < 1500 { 1.0 } else { 1e-11 };
            let p = |u: f64, v: f64| {
                Point::new(-3.2 + scale * (0.06 * u - 0.01), 55.9 + scale * (0.055 * v - 0.01))
            };
            let a = p(next(), next());
            let b = match round % 4 {
                0 => Point::new(a.x + scale * 0.01 * (next() - 0.5), a.y), // flat
                1 => Point::new(a.x, a.y + scale * 0.01 * (next() - 0.5)), // steep
                2 => Point::new(a.x + scale * 1e-9 * next(), a.y + scale * 0.02 * (next() - 0.5)),
                _ => p(next(), next()),
            };
            let pad = if round % 3 == 0 { 0.0 } else { scale * 0.002 * next() };
            let cells: Vec<(usize, usize, usize)> = g.segment_cells(a, b, pad).collect();
            let has = |i: usize, j: usize| {
                cells.iter().any(|&(r, c0, c1)| r == j && (c0..=c1).contains(&i))
            };
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let on = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
                for (ox, oy) in [(0.0, 0.0), (pad, 0.0), (-pad, 0.0), (0.0, pad), (0.0, -pad)] {
                    let q = Point::new(on.x + ox, on.y + oy);
                    assert!(has(g.col(q.x), g.row(q.y)), "{a:?}–{b:?} pad {pad}: {q:?} missed");
                }
            }
            let boxed: usize = g
                .box_cells(
                    Point::new(a.x.min(b.x) - pad, a.y.min(b.y) - pad),
                    Point::new(a.x.max(b.x) + pad, a.y.max(b.y) + pad),
                )
                .map(|(_, c0, c1)| c1 - c0 + 1)
                .sum();
            let walked: usize = cells.iter().map(|&(_, c0, c1)| c1 - c0 + 1).sum();
            fewer += usize::from(walked < boxed);
        }
        assert!(fewer > 300, "the walk beat the box on only {fewer} segments");
    }
}
