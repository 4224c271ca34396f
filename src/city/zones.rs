//! Zones from footprints in the integer frame: every footprint grown by
//! the margin (a Minkowski sum with a polygon that *circumscribes* the
//! margin's disk, so the growth is never less than the margin), all of it
//! unioned, clipped to the area, free-space pockets filled, and, for
//! `--max-zones`, closed (dilation then erosion by the same centrally
//! symmetric polygon, which contains what it closes).
//!
//! Boolean operations are i_overlay's integer engine (exact on the frame's
//! grid; intersection points are snapped to it, so a result may lie up to
//! one unit — about a millimetre — inside the exact one, which the extra
//! growth [`EXTRA_M`] more than covers). Nothing here simplifies outlines
//! (`simplify`) or decides which zones apply (`uas`).

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::{Overlay, ShapeType};
use i_overlay::core::overlay_rule::OverlayRule;
use rayon::prelude::*;

use super::frame::{area2, in_closed, in_rings_f, orient, Frame, P};

/// One ring of the frame (no repeated closing point).
pub(crate) type Contour = Vec<P>;
/// An outer contour (counter-clockwise) and its holes (clockwise).
pub(crate) type Shape = Vec<Contour>;

/// Growth beyond the margin that absorbs the engine's snapping (metres):
/// every zone contains every footprint grown by `margin + EXTRA_M − 2 mm`.
pub(crate) const EXTRA_M: f64 = 0.02;

/// Corners of the polygon that stands for a disk.
pub(crate) const PEN_SIDES: usize = 16;

/// A centrally symmetric convex polygon, counter-clockwise, that contains
/// the disk of `radius_m` metres about the origin (in frame units): a
/// regular polygon whose *inscribed* circle has that radius, each vertex
/// rounded away from the centre.
pub(crate) fn pen(frame: &Frame, radius_m: f64, sides: usize) -> Vec<P> {
    let r = radius_m / (std::f64::consts::PI / sides as f64).cos();
    let away = |v: f64| if v >= 0.0 { v.ceil() } else { v.floor() };
    let mut pts: Vec<P> = (0..sides)
        .map(|k| {
            let a = (k as f64 + 0.5) * std::f64::consts::TAU / sides as f64;
            P::new(away(r * a.cos() / frame.mx) as i32, away(r * a.sin() / frame.my) as i32)
        })
        .collect();
    pts.dedup();
    pts
}

/// The convex hull (counter-clockwise, no collinear points) of `pts`.
fn hull(mut pts: Vec<P>) -> Vec<P> {
    pts.sort_by_key(|p| (p.x, p.y));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut lower: Vec<P> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && orient(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<P> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && orient(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The segment `ab` grown by the pen: the hull of the pen at both ends.
fn stroke(a: P, b: P, pen: &[P]) -> Contour {
    let pts = pen
        .iter()
        .flat_map(|q| [P::new(a.x + q.x, a.y + q.y), P::new(b.x + q.x, b.y + q.y)])
        .collect();
    hull(pts)
}

/// Every edge of `rings` grown by the pen.
fn strokes<'a>(rings: impl Iterator<Item = &'a Contour>, pen: &[P]) -> Vec<Contour> {
    let mut out = Vec::new();
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            if a != b {
                out.push(stroke(a, b, pen));
            }
        }
    }
    out
}

/// A ring oriented counter-clockwise.
fn ccw(mut ring: Contour) -> Contour {
    if area2(&ring) < 0 {
        ring.reverse();
    }
    ring
}

/// The union (non-zero fill) of contours given with their orientation.
pub(crate) fn union(contours: &[Contour]) -> Vec<Shape> {
    let cap = contours.iter().map(Vec::len).sum();
    let mut ov = Overlay::<i32>::new(cap);
    for c in contours {
        ov.add_contour(c, ShapeType::Subject);
    }
    ov.overlay(OverlayRule::Subject, FillRule::NonZero)
}

/// `a` minus `b`, both unions of their contours (non-zero fill).
pub(crate) fn difference(a: &[Contour], b: &[Contour]) -> Vec<Shape> {
    let cap = a.iter().chain(b).map(Vec::len).sum();
    let mut ov = Overlay::<i32>::new(cap);
    for c in a {
        ov.add_contour(c, ShapeType::Subject);
    }
    for c in b {
        ov.add_contour(c, ShapeType::Clip);
    }
    ov.overlay(OverlayRule::Difference, FillRule::NonZero)
}

/// Every contour of the shapes, oriented as the engine gave them (outer
/// counter-clockwise, holes clockwise), so a non-zero union of them is
/// the shapes again.
pub(crate) fn contours(shapes: &[Shape]) -> Vec<Contour> {
    shapes.iter().flatten().cloned().collect()
}

/// One footprint's region (outer rings minus inner rings) grown by the
/// pen: the region itself plus the pen swept along every edge.
pub(crate) fn grow(outers: &[Contour], inners: &[Contour], pen: &[P]) -> Vec<Shape> {
    let outer: Vec<Contour> = outers.iter().cloned().map(ccw).collect();
    let inner: Vec<Contour> = inners.iter().cloned().map(ccw).collect();
    let region = difference(&outer, &inner);
    let mut all = contours(&region);
    all.extend(strokes(outers.iter().chain(inners), pen));
    union(&all)
}

/// Every footprint grown (in parallel, results in order).
pub(crate) fn grow_all(footprints: &[(Vec<Contour>, Vec<Contour>)], pen: &[P]) -> Vec<Vec<Shape>> {
    footprints.par_iter().map(|(o, i)| grow(o, i, pen)).collect()
}

/// Zones within the area with every free-space pocket filled: the area
/// minus those connected parts of its free space (area minus `zones`)
/// that hold a depot. A part without a depot is a courtyard or a pocket
/// sealed by several zones: no sortie can enter it, so it becomes zone.
pub(crate) fn fill_pockets(zones: &[Contour], area: &Contour, depots: &[(f64, f64)]) -> Vec<Shape> {
    let free = difference(std::slice::from_ref(area), zones);
    let kept: Vec<Contour> = free
        .into_iter()
        .filter(|s| depots.iter().any(|&(x, y)| in_rings_f(s, x, y)))
        .flatten()
        .collect();
    difference(std::slice::from_ref(area), &kept)
}

/// The morphological closing of the union of `zones` by the pen: grown by
/// it, then shrunk by it (the grown set minus the pen swept along its
/// boundary), united with the zones themselves so that snapping can never
/// uncover them.
pub(crate) fn close(zones: &[Contour], pen: &[P]) -> Vec<Shape> {
    let mut all: Vec<Contour> = zones.to_vec();
    all.extend(strokes(zones.iter(), pen));
    let grown = contours(&union(&all));
    let rim = strokes(grown.iter(), pen);
    let shrunk = difference(&grown, &rim);
    let mut both = contours(&shrunk);
    both.extend(zones.iter().cloned());
    union(&both)
}

/// A zone as the world file writes it: one simple outer ring
/// (counter-clockwise) and simple holes (clockwise).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Zone {
    pub(crate) outer: Contour,
    pub(crate) holes: Vec<Contour>,
}

impl Zone {
    pub(crate) fn rings(&self) -> Vec<Contour> {
        let mut v = vec![self.outer.clone()];
        v.extend(self.holes.iter().cloned());
        v
    }

    pub(crate) fn bbox(&self) -> (i32, i32, i32, i32) {
        let xs = self.outer.iter().map(|p| p.x);
        let ys = self.outer.iter().map(|p| p.y);
        (
            xs.clone().min().unwrap_or(0),
            ys.clone().min().unwrap_or(0),
            xs.max().unwrap_or(0),
            ys.max().unwrap_or(0),
        )
    }

    pub(crate) fn vertices(&self) -> usize {
        self.outer.len() + self.holes.iter().map(Vec::len).sum::<usize>()
    }

    /// Is the frame point in the closed zone?
    pub(crate) fn contains_closed(&self, p: P) -> bool {
        let (x0, y0, x1, y1) = self.bbox();
        x0 <= p.x && p.x <= x1 && y0 <= p.y && p.y <= y1 && in_closed(&self.rings(), p)
    }
}

/// Splits a ring that touches itself at a repeated vertex into simple
/// loops, and drops collinear vertices and loops without area.
fn split_loops(ring: &Contour) -> Vec<Contour> {
    let mut out = Vec::new();
    let mut stack: Vec<P> = Vec::new();
    for &p in ring {
        if let Some(k) = stack.iter().position(|&q| q == p) {
            let lp: Contour = stack.drain(k + 1..).collect();
            let mut lp2 = vec![p];
            lp2.extend(lp);
            out.push(lp2);
        } else {
            stack.push(p);
        }
    }
    out.push(stack);
    out.into_iter().map(drop_collinear).filter(|l| l.len() >= 3 && area2(l) != 0).collect()
}

/// A ring without vertices that lie on the line of their neighbours.
fn drop_collinear(mut ring: Contour) -> Contour {
    loop {
        let n = ring.len();
        if n < 3 {
            return ring;
        }
        let k = (0..n).find(|&i| orient(ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]) == 0);
        match k {
            Some(i) => {
                ring.remove(i);
            }
            None => return ring,
        }
    }
}

/// The engine's shapes as zones with simple rings: pinched rings split,
/// loops classified by orientation, each hole given to the outer that
/// contains it. Zones are sorted by their bounding boxes (south-west
/// first), so the order does not depend on the engine's.
pub(crate) fn to_zones(shapes: &[Shape]) -> Vec<Zone> {
    let mut zones = Vec::new();
    for shape in shapes {
        let mut outers: Vec<Contour> = Vec::new();
        let mut holes: Vec<Contour> = Vec::new();
        for ring in shape {
            for lp in split_loops(ring) {
                if area2(&lp) > 0 {
                    outers.push(lp);
                } else {
                    holes.push(lp);
                }
            }
        }
        let mut group: Vec<Zone> =
            outers.into_iter().map(|o| Zone { outer: o, holes: Vec::new() }).collect();
        for h in holes {
            let k = if group.len() == 1 {
                Some(0)
            } else {
                // The outer whose closed region holds a vertex of the hole
                // that is not on that outer's boundary.
                group.iter().position(|z| {
                    h.iter().any(|&p| {
                        in_closed(std::slice::from_ref(&z.outer), p)
                            && !z
                                .outer
                                .iter()
                                .zip(z.outer.iter().cycle().skip(1))
                                .any(|(&a, &b)| super::frame::segments_meet(a, b, p, p))
                    })
                })
            };
            if let Some(k) = k {
                group[k].holes.push(h);
            }
        }
        zones.extend(group);
    }
    zones.sort_by_key(|z| {
        let (x0, y0, x1, y1) = z.bbox();
        (y0, x0, y1, x1, z.outer.len())
    });
    zones
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;

    fn frame() -> Frame {
        Frame::new(Rect { min_x: 24.93, min_y: 60.16, max_x: 24.96, max_y: 60.18 })
    }

    fn square(x: i32, y: i32, s: i32) -> Contour {
        vec![P::new(x, y), P::new(x + s, y), P::new(x + s, y + s), P::new(x, y + s)]
    }

    #[test]
    fn the_pen_contains_the_disk() {
        let f = frame();
        let pen = pen(&f, 5.0, PEN_SIDES);
        assert_eq!(pen.len(), PEN_SIDES);
        // Every edge's line is at least 5 m from the centre.
        for i in 0..pen.len() {
            let (a, b) = (pen[i], pen[(i + 1) % pen.len()]);
            let d = super::super::frame::seg_dist_m(&f, 0.0, 0.0, a, b);
            assert!(d >= 5.0, "edge {i} at {d} m");
            assert!(d < 5.02, "edge {i} at {d} m");
        }
    }

    #[test]
    fn growing_two_near_squares_merges_them_and_fills_their_court() {
        let f = frame();
        let pen = pen(&f, 5.0, PEN_SIDES);
        // 20 m squares 6 m apart (in x, 1 m ≈ 1806 units of longitude here).
        let ux = (1.0 / f.mx) as i32;
        let uy = (1.0 / f.my) as i32;
        let a =
            vec![P::new(0, 0), P::new(20 * ux, 0), P::new(20 * ux, 20 * uy), P::new(0, 20 * uy)];
        let b: Contour = a.iter().map(|p| P::new(p.x + 26 * ux, p.y)).collect();
        let grown: Vec<Contour> = grow_all(&[(vec![a], vec![]), (vec![b], vec![])], &pen)
            .iter()
            .flat_map(|s| contours(s))
            .collect();
        let merged = union(&grown);
        assert_eq!(merged.len(), 1, "6 m apart with 5 m margins: one zone");
        // A ring of four blocks around a court: the court is filled.
        let blocks = [(0, 0), (30, 0), (0, 30), (30, 30), (15, 0), (0, 15), (30, 15), (15, 30)];
        let fps: Vec<(Vec<Contour>, Vec<Contour>)> = blocks
            .iter()
            .map(|&(x, y)| {
                (
                    vec![vec![
                        P::new(x * ux, y * uy),
                        P::new((x + 12) * ux, y * uy),
                        P::new((x + 12) * ux, (y + 12) * uy),
                        P::new(x * ux, (y + 12) * uy),
                    ]],
                    vec![],
                )
            })
            .collect();
        let grown: Vec<Contour> = grow_all(&fps, &pen).iter().flat_map(|s| contours(s)).collect();
        let area = square(-100 * ux, -100 * uy, 300 * ux.max(uy));
        let depot = (-50.0 * ux as f64, -50.0 * uy as f64);
        let zones = to_zones(&fill_pockets(&contours(&union(&grown)), &area, &[depot]));
        assert_eq!(zones.len(), 1);
        assert!(zones[0].holes.is_empty(), "the court is filled");
        // With a depot in the court, the court stays free.
        let court = (21.0 * ux as f64, 21.0 * uy as f64);
        let zones = to_zones(&fill_pockets(&contours(&union(&grown)), &area, &[depot, court]));
        assert_eq!(zones.len(), 1);
        assert_eq!(zones[0].holes.len(), 1);
    }

    #[test]
    fn closing_merges_and_contains() {
        let a = square(0, 0, 1000);
        let b = square(1100, 0, 1000);
        let f = frame();
        let small = pen(&f, 0.01, PEN_SIDES);
        assert_eq!(close(&[a.clone(), b.clone()], &small).len(), 2);
        let big = pen(&f, 0.2, PEN_SIDES); // 0.2 m ≈ 360 units of x: closes a 100-unit gap
        let closed = close(&[a.clone(), b.clone()], &big);
        assert_eq!(closed.len(), 1);
        let z = &to_zones(&closed)[0];
        for p in a.iter().chain(&b) {
            assert!(z.contains_closed(*p));
        }
    }

    #[test]
    fn pinched_rings_split_into_simple_loops() {
        // Two squares sharing the corner (10, 10), as one ring.
        let ring = vec![
            P::new(0, 0),
            P::new(10, 0),
            P::new(10, 10),
            P::new(20, 10),
            P::new(20, 20),
            P::new(10, 20),
            P::new(10, 10),
            P::new(0, 10),
        ];
        let loops = split_loops(&ring);
        assert_eq!(loops.len(), 2);
        assert!(loops.iter().all(|l| l.len() == 4 && area2(l) > 0));
    }
}
