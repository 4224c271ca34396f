//! Obstacle-avoiding distances: shortest paths on a visibility graph of the
//! no-fly zones' corners.
//!
//! Two graphs are built from the same code. The *planning* graph uses corners
//! pushed slightly outwards, and a segment is usable only if it touches no
//! zone, so its distances are achievable by a real path. The *bound* graph
//! uses the exact corners and calls a segment blocked only when it provably
//! passes through a point deep inside a zone's interior, so its distances
//! never exceed the true obstacle-avoiding distance (see `bound`), even
//! where zones overlap or share corners up to rounding.

use std::cell::Cell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::fields::{dense_fields, sparse_fields, DENSE_CORNERS};
pub use super::fields::{CornerGraph, SPARSE_RADIUS_MOVES};
use super::passage::narrow_passage;
use crate::geometry::{point_segment_dist, ring_area2, segments_intersect, Area, Point, Rect};
use crate::world::{NoFlyZone, World};

/// How far planning corners are pushed out from the zone's corners (at the
/// campus scale; scaled with the move length).
pub(crate) const INFLATE: f64 = 2e-5;

/// Which visibility rule and which corners a [`Geodesic`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Achievable paths: inflated corners, no contact with any zone.
    Planning,
    /// Never-too-long distances: exact corners, blocked only by interiors.
    Bound,
}

/// Shortest obstacle-avoiding distances between a fixed set of targets and
/// from any point to a target.
#[derive(Clone, Debug)]
pub struct Geodesic {
    kind: Kind,
    /// Where each target is measured to: the target, or its anchor just
    /// outside the zone it lies in (planning graph only).
    targets: Vec<Point>,
    /// Distance from each anchor to its real target (0 for most).
    extra: Vec<f64>,
    /// Per target, the corners it connects to with their distance to it,
    /// nearest first (so [`Geodesic::to_target`] can stop early).
    via: Vec<Vec<(f64, Point)>>,
    /// `tt[a * nt + b]`: distance between targets.
    tt: Vec<f64>,
    /// Speed-ups for the beam search (planning graph only).
    grid: Grid,
    /// The area's polygon, when it has one (planning visibility must not
    /// cross its boundary).
    area: Option<std::sync::Arc<crate::geometry::Polygon>>,
    /// Planning graph only, when some of its distances are infinite: the
    /// bound graph of the same targets, whose distances stand in for them.
    /// The planning graph's inflated corners and no-touching rule can shut
    /// a gap that exact moves still pass (a corridor narrower than twice
    /// the inflation); without a finite estimate the beam has no direction.
    relaxed: Option<Box<Geodesic>>,
}

/// Cached answers on grids over the area, to keep the beam search fast.
/// They change no result: a cached "free" cell is proven free, and the
/// visibility cache only feeds the ranking estimate.
#[derive(Clone, Debug)]
struct Grid {
    area: Rect,
    /// Side of the coarse and fine cells.
    free_cell: f64,
    vis_cell: f64,
    /// Coarse cells: bit `z` set when a move starting in the cell could
    /// touch zone `z` (all bits set when there are more than 64 zones).
    near: Vec<u64>,
    /// Coarse cells, where there are more than 64 zones: the zones a move
    /// starting in the cell could touch, found when a move first asks.
    near_zones: Vec<std::cell::OnceCell<Box<[u32]>>>,
    /// How far from a coarse cell's centre a move starting in it can reach.
    reach: f64,
    /// Coarse cells: true when a move starting in the cell could touch the
    /// area polygon's boundary (always true when the area has no polygon
    /// part, which is then not consulted).
    edge: Vec<bool>,
    free_nx: usize,
    /// Fine cells: per target, 0 unknown, 1 the cell centre sees the
    /// target, 2 it does not (empty when too big to allocate: then
    /// `sparse` holds the same answers for the cells asked about).
    vis: Vec<Cell<u8>>,
    vis_nx: usize,
    vis_ny: usize,
    /// Side and numbers of the cells `via_seen` and `relaxed_seen` are
    /// kept per ([`VIA_CELL`]).
    via_cell: f64,
    via_nx: usize,
    via_ny: usize,
    sparse: std::cell::RefCell<rustc_hash::FxHashMap<(u32, u32, u32), bool>>,
    /// Per ([`VIA_CELL`] cell, target), for positions that do not see the
    /// target: the entry of the target's `via` list that the cell's centre
    /// sees and that is shortest through (`u32::MAX`: none is seen).
    via_seen: std::cell::RefCell<rustc_hash::FxHashMap<(u32, u32, u32), u32>>,
    /// The same for the relaxed graph's `via` lists, seen by the bound
    /// rule (targets the planning graph has no way to).
    relaxed_seen: std::cell::RefCell<rustc_hash::FxHashMap<(u32, u32, u32), u32>>,
}

const FREE_CELL: f64 = 1e-4;
/// Largest grid (cells × targets) worth allocating.
const MAX_GRID_CELLS: f64 = 3.2e7;
const VIS_CELL: f64 = 2e-5;
/// Side of the cells whose centres choose the corner a way goes through
/// (`Geodesic::via_seen_from`): four fine cells ([`VIS_CELL`]) a side. The
/// choice is a search over corners with a visibility test each, the
/// costliest part of a city sortie's flight. Against the fine cell, one
/// after the other on four fleet worlds: flights 0.5–0.6 times as long
/// (kd 42.2 → 23.7 s, Kotka 300 41.4 → 25.7 s, Kotka 100 23.7 → 12.6 s,
/// hd 34.3 → 18.6 s); over 17 fleet worlds, 31 moves fewer in all
/// (Helsinki 300 916 → 887, Helsinki 200 755 → 743, random Kotka seed 2
/// −8; the built Kotka +6, hs180 +5; the rest within 4). Twice the fine
/// cell gave 19 fewer, with flights 0.8 times as long. A centre is then up
/// to 6·10⁻⁵ from the position (under a fifth of a move), so a wall that
/// thin can stand between them.
const VIA_CELL: f64 = 8e-5;

impl Grid {
    fn new(world: &World, targets: usize) -> Grid {
        let zones = world.zones();
        let area = world.area().bbox();
        let scale = world.rules().scale();
        let move_length = world.rules().move_length();
        let (free_cell, vis_cell) = (FREE_CELL * scale, VIS_CELL * scale);
        // Grids are only for areas of a few hundred moves across; a huge
        // area (tests) just goes without the speed-ups.
        let fits = |cell: f64, per: usize| {
            let cells = (area.width() / cell).ceil() * (area.height() / cell).ceil();
            cells.is_finite() && cells * (per.max(1) as f64) <= MAX_GRID_CELLS
        };
        let (free_nx, free_ny) = if fits(free_cell, 1) {
            (
                (area.width() / free_cell).ceil().max(1.0) as usize,
                (area.height() / free_cell).ceil().max(1.0) as usize,
            )
        } else {
            (0, 0)
        };
        let half_diag = free_cell * std::f64::consts::FRAC_1_SQRT_2;
        // Every point of a cell is within half_diag of its centre; a move
        // from it stays within a move length of that point. A margin of
        // 1 % covers rounding.
        let reach = (half_diag + move_length) * 1.01;
        let mut near = vec![u64::MAX; free_nx * free_ny];
        let mut edge = vec![true; free_nx * free_ny];
        let polygon = world.area().polygon_part();
        for j in 0..free_ny {
            for i in 0..free_nx {
                let c = Point::new(
                    area.min_x + (i as f64 + 0.5) * free_cell,
                    area.min_y + (j as f64 + 0.5) * free_cell,
                );
                if let Some(poly) = polygon {
                    edge[j * free_nx + i] =
                        poly.edges().any(|(a, b)| point_segment_dist(c, a, b) <= reach);
                }
                if zones.len() > 64 {
                    continue;
                }
                let mut bits = 0u64;
                for (k, z) in zones.iter().enumerate() {
                    if zone_within(&z.polygon, c, reach) {
                        bits |= 1u64 << k;
                    }
                }
                near[j * free_nx + i] = bits;
            }
        }
        let near_zones = if zones.len() > 64 {
            (0..free_nx * free_ny).map(|_| std::cell::OnceCell::new()).collect()
        } else {
            Vec::new()
        };
        let dims =
            ((area.width() / vis_cell).ceil().max(1.0), (area.height() / vis_cell).ceil().max(1.0));
        let (vis_nx, vis_ny) =
            if dims.0 * dims.1 < 4e9 { (dims.0 as usize, dims.1 as usize) } else { (0, 0) };
        let via_cell = VIA_CELL * scale;
        let (via_nx, via_ny) = if vis_nx > 0 {
            (
                (area.width() / via_cell).ceil().max(1.0) as usize,
                (area.height() / via_cell).ceil().max(1.0) as usize,
            )
        } else {
            (0, 0)
        };
        let vis = if fits(vis_cell, targets) {
            (0..vis_nx * vis_ny * targets).map(|_| Cell::new(0)).collect()
        } else {
            Vec::new()
        };
        Grid {
            area,
            free_cell,
            vis_cell,
            near,
            near_zones,
            reach,
            edge,
            free_nx,
            vis,
            vis_nx,
            vis_ny,
            via_cell,
            via_nx,
            via_ny,
            sparse: Default::default(),
            via_seen: Default::default(),
            relaxed_seen: Default::default(),
        }
    }

    /// A grid that caches nothing (for the bound graph).
    fn empty(area: Rect) -> Grid {
        Grid {
            area,
            free_cell: FREE_CELL,
            vis_cell: VIS_CELL,
            near: Vec::new(),
            near_zones: Vec::new(),
            reach: 0.0,
            edge: Vec::new(),
            free_nx: 0,
            vis: Vec::new(),
            vis_nx: 0,
            vis_ny: 0,
            via_cell: VIA_CELL,
            via_nx: 0,
            via_ny: 0,
            sparse: Default::default(),
            via_seen: Default::default(),
            relaxed_seen: Default::default(),
        }
    }

    fn cell(&self, p: Point, size: f64, nx: usize, ny: usize) -> Option<(usize, usize)> {
        let (fx, fy) = ((p.x - self.area.min_x) / size, (p.y - self.area.min_y) / size);
        // Truncation is floor here: negative offsets are rejected first.
        (fx >= 0.0 && fy >= 0.0 && (fx as usize) < nx && (fy as usize) < ny)
            .then_some((fx as usize, fy as usize))
    }

    /// The zones a move from `p` might touch, as a bit mask.
    fn near(&self, p: Point) -> u64 {
        let ny = self.near.len() / self.free_nx.max(1);
        self.cell(p, self.free_cell, self.free_nx, ny)
            .map_or(u64::MAX, |(i, j)| self.near[j * self.free_nx + i])
    }

    /// The zones a move from `p` might touch, where there are too many for
    /// [`Grid::near`]'s mask: `None` outside the grid or with few zones.
    fn near_zones(&self, world: &World, p: Point) -> Option<&[u32]> {
        let ny = self.near_zones.len() / self.free_nx.max(1);
        let (i, j) = self.cell(p, self.free_cell, self.free_nx, ny)?;
        let list = self.near_zones[j * self.free_nx + i].get_or_init(|| {
            let c = self.centre(i, j, self.free_cell);
            // The index lists every zone with a point within `reach`.
            let zones = world.zones();
            world
                .zones_along(c, c, self.reach)
                .into_iter()
                .filter(|&k| zone_within(&zones[k].polygon, c, self.reach))
                .map(|k| k as u32)
                .collect()
        });
        Some(list)
    }

    /// The centre of cell (`i`, `j`) of the grid of cells of side `size`.
    fn centre(&self, i: usize, j: usize, size: f64) -> Point {
        Point::new(
            self.area.min_x + (i as f64 + 0.5) * size,
            self.area.min_y + (j as f64 + 0.5) * size,
        )
    }

    /// Might a move from `p` touch the area polygon's boundary?
    fn edge_near(&self, p: Point) -> bool {
        let ny = self.edge.len() / self.free_nx.max(1);
        self.cell(p, self.free_cell, self.free_nx, ny)
            .is_none_or(|(i, j)| self.edge[j * self.free_nx + i])
    }
}

/// Does the closed polygon hold `c` or come within `reach` of it?
fn zone_within(poly: &crate::geometry::Polygon, c: Point, reach: f64) -> bool {
    poly.contains_closed(c) || poly.boundary_within(c, reach)
}

/// Is the segment usable under `kind`'s rule? The planning rule also keeps
/// clear of the area polygon's boundary, if `area` has one (a rectangular
/// area is convex: its corners and targets inside it see each other).
pub fn clear(
    kind: Kind,
    zones: &[NoFlyZone],
    area: Option<&crate::geometry::Polygon>,
    a: Point,
    b: Point,
) -> bool {
    match kind {
        Kind::Planning => {
            !zones.iter().any(|z| z.polygon.touches_segment(a, b))
                && area.is_none_or(|p| !p.boundary_meets_segment(a, b))
        }
        Kind::Bound => !zones.iter().any(|z| enters_deeply(&z.polygon, a, b)),
    }
}

/// [`clear`] with the world's zone index: only zones near the segment are
/// tested (same answer).
pub fn clear_in(
    kind: Kind,
    world: &World,
    area: Option<&crate::geometry::Polygon>,
    a: Point,
    b: Point,
) -> bool {
    match kind {
        Kind::Planning => !world.segment_touches_zone(a, b) && clear_of_zones_in(world, area, a, b),
        Kind::Bound => bound_blocker(world, a, b).is_none(),
    }
}

/// A zone the segment `a → b` provably passes through (the bound rule's
/// test, [`enters_deeply`]), among those the zone index holds near it.
fn bound_blocker(world: &World, a: Point, b: Point) -> Option<usize> {
    let zones = world.zones();
    world.zones_near(a, b).into_iter().find(|&k| enters_deeply(&zones[k].polygon, a, b))
}

/// The rest of the planning rule for a segment known to touch no zone: it
/// does not meet the area's boundary and is no passage too narrow to fly.
fn clear_of_zones_in(
    world: &World,
    area: Option<&crate::geometry::Polygon>,
    a: Point,
    b: Point,
) -> bool {
    area.is_none_or(|p| !p.boundary_meets_segment(a, b)) && !narrow_passage(world, a, b)
}

/// How deep inside a zone a point must be for the bound graph to call a
/// segment through it blocked, relative to the size of the coordinates
/// (for longitudes and latitudes: 1e-12° at most 1.8e-10°, under 0.02 mm):
/// far above the rounding of the test points (about 1e-16 relative), far
/// below anything that changes a move count.
const DEEP: f64 = 1e-12;

/// Does the segment `a → b` provably pass through the polygon's interior?
///
/// The segment is cut where it meets the polygon's edges (crossings,
/// touched corners, ends of collinear overlaps), and the midpoint of each
/// piece is tested: blocked when one lies strictly inside and more than
/// [`DEEP`] (scaled by the coordinates' size) from every edge. A "blocked" answer is therefore certain
/// (the midpoint is within rounding of the segment), while a segment that
/// only grazes a corner or runs along an edge is free, even where zones
/// overlap or share corners up to rounding. Missing a cut can only make an
/// answer "free", which keeps bound distances from ever being too long.
fn enters_deeply(poly: &crate::geometry::Polygon, a: Point, b: Point) -> bool {
    let (lo, hi) = (poly.bbox_min(), poly.bbox_max());
    if a.x.max(b.x) < lo.x || a.x.min(b.x) > hi.x || a.y.max(b.y) < lo.y || a.y.min(b.y) > hi.y {
        return false;
    }
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let mut cuts = vec![0.0, 1.0];
    if len2 > 0.0 {
        // The parameter along a→b of a point (projected onto the line).
        let along = |p: Point| ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2;
        for (p, q) in poly.edges_near_segment(a, b) {
            if !segments_intersect(a, b, p, q) {
                continue;
            }
            let (ex, ey) = (q.x - p.x, q.y - p.y);
            let denom = dx * ey - dy * ex;
            if denom != 0.0 {
                cuts.push((((p.x - a.x) * ey - (p.y - a.y) * ex) / denom).clamp(0.0, 1.0));
            }
            // Touched or overlapped corners (covers collinear edges).
            cuts.push(along(p).clamp(0.0, 1.0));
            cuts.push(along(q).clamp(0.0, 1.0));
        }
    }
    cuts.sort_by(f64::total_cmp);
    let scale =
        [a.x, a.y, b.x, b.y, lo.x, lo.y, hi.x, hi.y].iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let margin = DEEP * scale;
    let deep = |m: Point| poly.contains_interior(m) && !poly.boundary_within(m, margin);
    cuts.windows(2).any(|w| {
        let t = 0.5 * (w[0] + w[1]);
        w[1] > w[0] && deep(Point::new(a.x + t * dx, a.y + t * dy))
    }) || (len2 == 0.0 && deep(a))
}

/// The corners where a shortest path may bend, pushed `inflate` into free
/// space: the convex corners of every zone's outer ring (pushed out), the
/// reflex corners of its holes (pushed into the hole), and the reflex
/// corners of the area polygon (pushed inwards).
pub(crate) fn planning_corners(zones: &[NoFlyZone], area: &Area, inflate: f64) -> Vec<Point> {
    let mut out = Vec::new();
    for z in zones {
        for (k, ring) in z.polygon.rings().iter().enumerate() {
            bend_corners(ring, k > 0, inflate, &mut out);
        }
    }
    if let Some(poly) = area.polygon_part() {
        bend_corners(poly.vertices(), true, inflate, &mut out);
    }
    out
}

/// The corners of `ring` that are convex as seen from its free side (the
/// outside, or the inside when `free_inside`), pushed `inflate` into it.
fn bend_corners(v: &[Point], free_inside: bool, inflate: f64, out: &mut Vec<Point>) {
    let (ccw, bends) = ring_bends(v, free_inside);
    for [prev, cur, next] in bends {
        let norm = |dx: f64, dy: f64| {
            let l = dx.hypot(dy);
            (dx / l, dy / l)
        };
        let (ax, ay) = norm(cur.x - prev.x, cur.y - prev.y);
        let (bx, by) = norm(next.x - cur.x, next.y - cur.y);
        // Outward normals of the two edges (right-hand side for a CCW ring).
        let s = if ccw { 1.0 } else { -1.0 };
        let (n1x, n1y) = (s * ay, -s * ax);
        let (n2x, n2y) = (s * by, -s * bx);
        let (mx, my) = norm(n1x + n2x, n1y + n2y);
        // Push along the bisector far enough that both edges are `inflate` away.
        let cos_half = (mx * n1x + my * n1y).max(0.2);
        let d = inflate / cos_half;
        out.push(Point::new(cur.x + mx * d, cur.y + my * d));
    }
}

/// The corners of `ring` where a shortest path may bend (convex as seen
/// from its free side), each as `[previous, corner, next]`, and whether the
/// ring, seen from that side, turns anticlockwise.
fn ring_bends(v: &[Point], free_inside: bool) -> (bool, impl Iterator<Item = [Point; 3]> + '_) {
    let n = v.len();
    // Free space inside a ring is free space outside the reversed ring.
    let ccw = (ring_area2(v) > 0.0) != free_inside;
    let bends = (0..n)
        .map(move |i| [v[(i + n - 1) % n], v[i], v[(i + 1) % n]])
        .filter(move |&[prev, cur, next]| convex(prev, cur, next, ccw));
    (ccw, bends)
}

/// For the planning graph: where to measure to a target that lies inside
/// or on a zone (a sensor read from outside its building), which no
/// segment may reach: just outside the nearest edge, `INFLATE` off it.
/// `None` when the target is free, or when that point is not free either.
pub(crate) fn anchor_outside(world: &World, t: Point, inflate: f64) -> Option<Point> {
    let zones = world.zones();
    let k = world.zones_near(t, t).into_iter().find(|&k| zones[k].polygon.contains_closed(t))?;
    let zone = &zones[k];
    let poly = &zone.polygon;
    // The nearest edge, and whether its ring is the outer one (for the
    // direction of "out of the zone").
    let mut best: Option<(f64, Point, Point, bool)> = None;
    for (k, ring) in poly.rings().iter().enumerate() {
        let ccw = (ring_area2(ring) > 0.0) != (k > 0);
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let d = point_segment_dist(t, a, b);
            if best.is_none_or(|(bd, ..)| d < bd) {
                best = Some((d, a, b, ccw));
            }
        }
    }
    let (_, a, b, ccw) = best?;
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return None;
    }
    let u = (((t.x - a.x) * dx + (t.y - a.y) * dy) / len2).clamp(0.0, 1.0);
    let len = len2.sqrt();
    // The outward normal: right of the edge for a counter-clockwise ring.
    let s = if ccw { 1.0 } else { -1.0 };
    let (nx, ny) = (s * dy / len, -s * dx / len);
    let q = Point::new(a.x + u * dx + nx * inflate, a.y + u * dy + ny * inflate);
    let free = !world.zones_near(q, q).into_iter().any(|k| zones[k].polygon.contains_closed(q));
    free.then_some(q)
}

/// Worlds with more zones than this (city blocks, not the campus's four
/// buildings, whose flights were tuned with the unchecked estimate) check
/// that a position sees the corner its estimate goes through
/// ([`Geodesic::to_target`]).
const CHECKED_VIA_ZONES: usize = 16;

/// The zones' own corners where a shortest way round them may bend (as
/// [`planning_corners`], not pushed off): the convex corners of the outer
/// rings and the reflex corners of the holes. A way never bends at a
/// corner pointing into its zone, and real blocks have many. Each comes
/// as `[previous, corner, next]` along its ring: the wedge of the zone
/// (or the hole's free side) at it.
pub fn zone_wedges(zones: &[NoFlyZone]) -> Vec<[Point; 3]> {
    let mut out = Vec::new();
    for z in zones {
        for (k, v) in z.polygon.rings().iter().enumerate() {
            out.extend(ring_bends(v, k > 0).1);
        }
    }
    out
}

/// Is `cur` a convex corner of a ring turning `ccw` (anticlockwise) or not?
fn convex(prev: Point, cur: Point, next: Point, ccw: bool) -> bool {
    let cross = (cur.x - prev.x) * (next.y - cur.y) - (cur.y - prev.y) * (next.x - cur.x);
    if ccw {
        cross > 0.0
    } else {
        cross < 0.0
    }
}

/// Can a shortest way round the zones pass corner `w[1]` (its wedge `w`)
/// along the line to `to`? Only if the line keeps the corner's two
/// neighbours on one side (it touches the corner, it does not cut it): a
/// way that bends at a corner leaves along such a tangent. A corner-to-
/// corner edge that is not tangent at both ends is on no shortest way.
pub fn tangent_at(w: &[Point; 3], to: Point) -> bool {
    let [a, v, b] = *w;
    let side = |p: Point| (to.x - v.x) * (p.y - v.y) - (to.y - v.y) * (p.x - v.x);
    side(a) * side(b) >= 0.0
}

/// The corner graphs of a whole city, measured once for the planning
/// graphs of all the flights planned in its clipped parts (the fleet's).
pub struct CityGraphs<'a> {
    /// Corners that see each other by the planning rule.
    pub planning: &'a CornerGraph<'a>,
    /// Zone corners that see each other by the bound rule: a planning
    /// graph needs it only where a target has no planning way (its relaxed
    /// estimates), so it is measured on first use.
    pub bound: &'a (dyn Fn() -> &'a CornerGraph<'a> + Sync),
}

impl Geodesic {
    /// Builds the graph for `targets` under `kind`.
    ///
    /// In the planning graph a target inside or on a zone is measured to
    /// its anchor just outside the nearest edge (see `anchor_outside`),
    /// plus the anchor's distance to it; otherwise such a target would be
    /// at an infinite distance and give the beam no direction.
    pub fn new(kind: Kind, world: &World, targets: &[Point]) -> Geodesic {
        Geodesic::build(kind, world, targets, kind == Kind::Bound, None)
    }

    /// The planning graph of `world`, a box clipped from the city whose
    /// corner graph is `shared`: [`Geodesic::new`], with the pairs of
    /// corners the shared graph holds looked up instead of tested.
    pub fn planning_in(world: &World, targets: &[Point], city: &CityGraphs) -> Geodesic {
        Geodesic::build(Kind::Planning, world, targets, false, Some(city))
    }

    /// [`Geodesic::new`]; `exact` joins every pair of corners however many
    /// there are (the bound's distances must be shortest ways), otherwise a
    /// graph of more than [`DENSE_CORNERS`] corners joins only near ones.
    fn build(
        kind: Kind,
        world: &World,
        targets: &[Point],
        exact: bool,
        city: Option<&CityGraphs>,
    ) -> Geodesic {
        let zones = world.zones();
        let area = world.area();
        let area_poly = match kind {
            Kind::Planning => area.polygon_part(),
            Kind::Bound => None,
        };
        let clear = |a: Point, b: Point| clear_in(kind, world, area_poly, a, b);
        let inflate = INFLATE * world.rules().scale();
        let raw_targets = targets;
        let (anchors, extra): (Vec<Point>, Vec<f64>) = targets
            .iter()
            .map(|&t| match kind {
                Kind::Planning => {
                    anchor_outside(world, t, inflate).map_or((t, 0.0), |a| (a, a.dist(t)))
                }
                Kind::Bound => (t, 0.0),
            })
            .unzip();
        let targets = &anchors[..];
        let verts: Vec<Point> = match kind {
            Kind::Planning => planning_corners(zones, area, inflate)
                .into_iter()
                // Free positions (the zone index finds the zones that may
                // hold one: a box has thousands of corners and hundreds of
                // zones).
                .filter(|&p| world.position_is_free(p))
                .collect(),
            Kind::Bound if exact => {
                zones.iter().flat_map(|z| z.polygon.rings().iter().flatten().copied()).collect()
            }
            Kind::Bound => zone_wedges(zones).into_iter().map(|[_, v, _]| v).collect(),
        };
        let nv = verts.len();
        let nt = targets.len();
        // Which corners each target sees directly.
        let sees: Vec<Vec<bool>> =
            targets.iter().map(|&t| verts.iter().map(|&v| clear(t, v)).collect()).collect();
        let tv = if !exact && nv > DENSE_CORNERS {
            let radius = SPARSE_RADIUS_MOVES * world.rules().move_length();
            let shared = city.map(|c| match kind {
                Kind::Planning => c.planning,
                Kind::Bound => (c.bound)(),
            });
            sparse_fields(&verts, targets, &extra, &sees, radius, shared, &clear)
        } else {
            dense_fields(&verts, targets, &extra, &sees, &clear)
        };
        let mut tt = vec![f64::INFINITY; nt * nt];
        for a in 0..nt {
            tt[a * nt + a] = 0.0;
            for b in (a + 1)..nt {
                let d = if clear(targets[a], targets[b]) {
                    extra[a] + extra[b] + targets[a].dist(targets[b])
                } else {
                    (0..nv)
                        .filter(|&v| sees[b][v])
                        .map(|v| tv[a * nv + v] + verts[v].dist(targets[b]) + extra[b])
                        .fold(f64::INFINITY, f64::min)
                };
                tt[a * nt + b] = d;
                tt[b * nt + a] = d;
            }
        }
        let grid = match kind {
            Kind::Planning => Grid::new(world, nt),
            Kind::Bound => Grid::empty(area.bbox()),
        };
        let via = (0..nt)
            .map(|t| {
                let mut row: Vec<(f64, Point)> = (0..nv)
                    .filter(|&v| tv[t * nv + v].is_finite())
                    .map(|v| (tv[t * nv + v], verts[v]))
                    .collect();
                row.sort_by(|a, b| a.0.total_cmp(&b.0));
                row
            })
            .collect();
        let relaxed = (kind == Kind::Planning && tt.iter().any(|d| d.is_infinite())).then(|| {
            // Only an estimate here: on a city's corners (tens of
            // thousands) all pairs would take hours.
            let relaxed = Geodesic::build(Kind::Bound, world, raw_targets, false, city);
            for (d, r) in tt.iter_mut().zip(&relaxed.tt) {
                if d.is_infinite() {
                    *d = *r;
                }
            }
            Box::new(relaxed)
        });
        let area = match kind {
            Kind::Planning => world.area().shared_polygon(),
            Kind::Bound => None,
        };
        Geodesic { kind, targets: anchors, extra, via, tt, grid, area, relaxed }
    }

    /// [`crate::world::World::move_is_legal`] with a shortcut: only the
    /// zones a move from `from`'s grid cell could reach are tested. Same
    /// answer, faster (the grid must have been built for `world`'s zones).
    pub fn move_is_legal(&self, world: &World, from: Point, to: Point) -> bool {
        let area = world.area();
        if area.rect_part().is_some_and(|r| !r.contains_strictly(to)) {
            return false;
        }
        if let Some(poly) = area.polygon_part() {
            if self.grid.edge_near(from) && !poly.contains_segment_strictly(from, to) {
                return false;
            }
        }
        let near = self.grid.near(from);
        let zones = world.zones();
        if near == u64::MAX {
            return match self.grid.near_zones(world, from) {
                Some(list) => {
                    !list.iter().any(|&k| zones[k as usize].polygon.touches_segment(from, to))
                }
                None => world.move_is_legal(from, to),
            };
        }
        let mut bits = near;
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            if zones[k].polygon.touches_segment(from, to) {
                return false;
            }
            bits &= bits - 1;
        }
        true
    }

    /// Does `p` see target `t` (by the planning rule)? Cached per fine cell
    /// (decided at the cell's centre), so only an estimate near walls.
    fn sees(&self, world: &World, p: Point, t: usize) -> bool {
        let g = &self.grid;
        let Some((i, j)) = g.cell(p, g.vis_cell, g.vis_nx, g.vis_ny) else {
            return clear_in(self.kind, world, self.area.as_deref(), p, self.targets[t]);
        };
        let centre = || g.centre(i, j, g.vis_cell);
        if g.vis.is_empty() {
            let key = (i as u32, j as u32, t as u32);
            if let Some(&seen) = g.sparse.borrow().get(&key) {
                return seen;
            }
            let seen = clear_in(self.kind, world, self.area.as_deref(), centre(), self.targets[t]);
            g.sparse.borrow_mut().insert(key, seen);
            return seen;
        }
        let slot = &g.vis[(t * g.vis_ny + j) * g.vis_nx + i];
        match slot.get() {
            1 => true,
            2 => false,
            _ => {
                let seen =
                    clear_in(self.kind, world, self.area.as_deref(), centre(), self.targets[t]);
                slot.set(if seen { 1 } else { 2 });
                seen
            }
        }
    }

    /// The way to target `t` from `p` over the corner that the centre of
    /// `p`'s [`VIA_CELL`] cell sees and that gives the shortest way (cached
    /// per cell): `None` outside the grid or when the centre sees no corner
    /// with a way to `t`. Without the visibility test, a position beside a
    /// wall looks as close as a corner just behind the wall, and a beam
    /// gathers there (real city blocks: a drone in a square hovering at a
    /// slit it cannot pass, because the corner beyond the slit is near).
    fn via_seen_from(&self, world: &World, p: Point, t: usize) -> Option<f64> {
        self.seen_via(world, p, &self.via[t], t, Kind::Planning)
    }

    /// [`Geodesic::via_seen_from`] over `via` (target `t`'s list, in this
    /// graph or in its relaxed one), the corners seen by the rule of `kind`
    /// and cached in that kind's map.
    fn seen_via(
        &self,
        world: &World,
        p: Point,
        via: &[(f64, Point)],
        t: usize,
        kind: Kind,
    ) -> Option<f64> {
        let g = &self.grid;
        let (i, j) = g.cell(p, g.via_cell, g.via_nx, g.via_ny)?;
        let key = (i as u32, j as u32, t as u32);
        let cache = match kind {
            Kind::Planning => &g.via_seen,
            Kind::Bound => &g.relaxed_seen,
        };
        let cached = cache.borrow().get(&key).copied();
        let k = match cached {
            Some(k) => k,
            None => {
                let centre = g.centre(i, j, g.via_cell);
                // The corner the centre sees with the shortest way through
                // it, the earlier entry on a tie. Candidates are taken in
                // order of that way, lazily: the entries are sorted by `d`,
                // and a way through a later entry is at least its `d`, so
                // the nearest queued way is the shortest once the next `d`
                // is no shorter. The first one the centre sees is the
                // answer; only corners with a shorter way are tested (on
                // the Kotka extract 2.3 times fewer than in `d` order,
                // which tests every corner nearer the target than the
                // first one seen).
                let n = via.iter().take_while(|&&(d, _)| d < f64::INFINITY).count();
                // A way is keyed by its length's bits (lengths are never
                // negative, and + 0.0 makes a zero +0.0: the bits order
                // them as numbers, equal lengths alike) and its entry.
                let mut queue: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
                let mut next = 0;
                let mut best = u32::MAX;
                // Zones that blocked earlier candidates: mostly they block
                // the next one too, which one polygon tells.
                let mut blockers: Vec<usize> = Vec::new();
                let zones = world.zones();
                loop {
                    while next < n
                        && queue.peek().is_none_or(|Reverse(w)| via[next].0 < f64::from_bits(w.0))
                    {
                        let (d, v) = via[next];
                        let way = centre.dist(v) + d + 0.0;
                        queue.push(Reverse((way.to_bits(), next as u32)));
                        next += 1;
                    }
                    let Some(Reverse((_, k))) = queue.pop() else { break };
                    let v = via[k as usize].1;
                    let seen = match kind {
                        Kind::Planning => {
                            if blockers.iter().any(|&z| zones[z].polygon.touches_segment(centre, v))
                            {
                                continue;
                            }
                            if let Some(z) = world.zone_touching(centre, v) {
                                blockers.push(z);
                                continue;
                            }
                            // No zone is touched: the rest of the rule decides.
                            clear_of_zones_in(world, self.area.as_deref(), centre, v)
                        }
                        Kind::Bound => {
                            if blockers.iter().any(|&z| enters_deeply(&zones[z].polygon, centre, v))
                            {
                                continue;
                            }
                            if let Some(z) = bound_blocker(world, centre, v) {
                                blockers.push(z);
                                continue;
                            }
                            true
                        }
                    };
                    if seen {
                        best = k;
                        break;
                    }
                }
                cache.borrow_mut().insert(key, best);
                best
            }
        };
        let &(d, v) = via.get(k as usize)?;
        Some(p.dist(v) + d)
    }

    /// Distance between targets `a` and `b` (infinite if disconnected).
    pub fn between(&self, a: usize, b: usize) -> f64 {
        self.tt[a * self.targets.len() + b]
    }

    /// Distance from any point `p` to target `t`, an estimate for ranking:
    /// straight when `p` sees `t` (for the planning graph decided at the
    /// centre of `p`'s fine grid cell), otherwise via the best corner, whose
    /// distance to `t` is exact (whether `p` sees that corner is not
    /// checked, to keep it fast).
    pub fn to_target(&self, world: &World, p: Point, t: usize) -> f64 {
        let target = self.targets[t];
        let visible = match self.kind {
            Kind::Planning => self.sees(world, p, t),
            Kind::Bound => clear_in(self.kind, world, None, p, target),
        };
        if visible {
            return p.dist(target) + self.extra[t];
        }
        if self.kind == Kind::Planning && world.zones().len() > CHECKED_VIA_ZONES {
            if let Some(d) = self.via_seen_from(world, p, t) {
                return d;
            }
        }
        // The minimum over all corners; corners farther from the target
        // than the best so far cannot win (p.dist(v) ≥ 0).
        let mut best = f64::INFINITY;
        for &(d, v) in &self.via[t] {
            if d >= best {
                break;
            }
            best = best.min(p.dist(v) + d);
        }
        match &self.relaxed {
            Some(relaxed) if best.is_infinite() => {
                // As above, by the bound rule: without the test a position
                // beside a wall sees a notch behind it as near, and the
                // beam hovers there (a sensor in a dead-end notch of a real
                // block, which the planning rule's inflated corners do not
                // enter, and a street on the wall's far side). Only a
                // planning graph has a relaxed one.
                let target = relaxed.targets[t];
                if world.zones().len() > CHECKED_VIA_ZONES
                    && !clear_in(Kind::Bound, world, None, p, target)
                {
                    if let Some(d) = self.seen_via(world, p, &relaxed.via[t], t, Kind::Bound) {
                        return d;
                    }
                }
                relaxed.to_target(world, p, t)
            }
            _ => best,
        }
    }
}

#[cfg(test)]
mod tests;
