//! Obstacle-avoiding distances at city scale, on a local visibility graph
//! of the no-fly zones' corners.
//!
//! The corners are the single-flight planner's (`plan::graph`): every zone
//! corner where a shortest path can bend, pushed slightly into free space,
//! and the reflex corners of the area. Two corners are joined when the
//! segment between them is clear by the planning rule (it touches no zone
//! and not the area's boundary) and they are at most [`RADIUS`] apart: in a
//! city a shortest path bends every few buildings, so a local graph loses
//! nothing that matters for estimates and is built in near-linear time. A
//! distance is the straight one when the segment is clear, else an A*
//! search over the corners. Everything is an estimate for routing: the
//! move-level search and the checker decide legality exactly. No I/O.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::grid::PointGrid;
use crate::geometry::Point;
use crate::plan::graph::{
    anchor_outside, clear_in, planning_corners, tangent_at, zone_wedges, CornerGraph, Kind,
    INFLATE, SPARSE_RADIUS_MOVES,
};
use crate::world::World;

/// The longest corner-to-corner hop, in moves: the single-flight
/// planner's sparse radius, so that its planning graphs can share this one.
pub const RADIUS_MOVES: f64 = SPARSE_RADIUS_MOVES;

/// Spots on each ring around a sensor that sees no way out (see
/// [`Corners::sensor_access`]).
const SPOTS: usize = 16;

/// The rings those spots stand on, as shares of the read range.
const RINGS: [f64; 2] = [0.5, 0.9];

/// The finer rings and spots tried last (see [`Corners::sensor_access`]).
const DENSE_RINGS: [f64; 5] = [0.3, 0.5, 0.7, 0.85, 0.97];
/// See [`DENSE_RINGS`].
const DENSE_SPOTS: usize = 64;

/// The corners of a world and who sees whom.
pub struct Corners<'w> {
    world: &'w World,
    pts: Vec<Point>,
    grid: PointGrid,
    radius: f64,
    /// Per corner: the corners it sees within the radius, with the length.
    adj: Vec<Vec<(u32, f64)>>,
    /// Per corner: is it joined to the open city (the largest component of
    /// the graph, or one a depot sees)? Corners in a walled yard are not.
    open: Vec<bool>,
}

/// A point's way onto the graph: where it is measured from (the point, or
/// a spot just outside the zone it is in) and the corners that spot sees.
#[derive(Clone, Debug)]
pub struct Access {
    /// The spot measured from.
    pub at: Point,
    /// Its distance to the real point (0 unless inside a zone).
    pub extra: f64,
    /// Corners it sees within the radius, with lengths.
    pub sees: Vec<(u32, f64)>,
    /// Seen along streets narrower than the planning rule flies (see
    /// [`Corners::sensor_access`]): the order search may find no way there.
    pub narrow: bool,
}

#[derive(Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    g: f64,
    node: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Open) -> Ordering {
        other.f.total_cmp(&self.f).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Open) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The zones' own corners that a way can bend at ([`zone_wedges`], once
/// each) and which of them see each other by the bound rule within
/// [`RADIUS_MOVES`], in parallel: the graph the single-flight planner's
/// relaxed estimates are built on ([`crate::plan::graph::CityGraphs`]),
/// measured once for a whole city instead of in every sortie's box. Only
/// pairs tangent at both ends ([`tangent_at`]) are tested: the others are
/// on no shortest way, and they are most pairs.
pub fn bound_graph(world: &World) -> CornerGraph<'static> {
    let corners = ConvexCorners::new(world);
    let pts = &corners.pts;
    let radius = RADIUS_MOVES * world.rules().move_length();
    let grid = PointGrid::new(pts);
    let adj = adjacency(pts, &grid, radius, |i, j| {
        let (p, q) = (pts[i], pts[j]);
        let tangent = corners.tangent(i, q) && corners.tangent(j, p);
        let clear = |a, b| tangent && clear_in(Kind::Bound, world, None, a, b);
        (clear(p, q), clear(q, p))
    });
    CornerGraph::owned(pts, adj, RADIUS_MOVES)
}

/// The zones' convex corners, each once, with its wedges ([`zone_wedges`];
/// a corner several zones share has one of each), by `x` then `y`: the
/// corners of [`bound_graph`] and of the fleet's round-the-zones floor
/// (`fleet::bound::sortie_floor_around`).
pub(crate) struct ConvexCorners {
    pts: Vec<Point>,
    wedges: Vec<Vec<[Point; 3]>>,
}

impl ConvexCorners {
    pub(crate) fn new(world: &World) -> ConvexCorners {
        let mut all = zone_wedges(world.zones());
        let bits = |p: Point| (p.x.to_bits(), p.y.to_bits());
        all.sort_by(|a, b| a[1].x.total_cmp(&b[1].x).then(a[1].y.total_cmp(&b[1].y)));
        let mut pts: Vec<Point> = Vec::new();
        let mut wedges: Vec<Vec<[Point; 3]>> = Vec::new();
        for w in all {
            if pts.last().is_none_or(|&q| bits(q) != bits(w[1])) {
                pts.push(w[1]);
                wedges.push(Vec::new());
            }
            wedges.last_mut().expect("pushed").push(w);
        }
        ConvexCorners { pts, wedges }
    }

    /// Corner `i`.
    pub(crate) fn point(&self, i: usize) -> Point {
        self.pts[i]
    }

    /// Can a shortest way bend at corner `i` along the line to `to`
    /// ([`tangent_at`] at one of its wedges)?
    pub(crate) fn tangent(&self, i: usize, to: Point) -> bool {
        self.wedges[i].iter().any(|w| tangent_at(w, to))
    }

    /// The corners (indices) `c` with `|a − c| + |c − b| ≤ cap`.
    pub(crate) fn within(&self, a: Point, b: Point, cap: f64) -> impl Iterator<Item = usize> + '_ {
        // Such a corner is at most (cap − |a.x − b.x|)/2 beyond the ends in x.
        let m = (cap - (a.x - b.x).abs()) / 2.0;
        let lo = self.pts.partition_point(|p| p.x < a.x.min(b.x) - m);
        let hi = self.pts.partition_point(|p| p.x <= a.x.max(b.x) + m);
        (lo..hi).filter(move |&i| a.dist(self.pts[i]) + self.pts[i].dist(b) <= cap)
    }
}

/// For each of `pts` (indexed by `grid`), the others within `radius` that
/// `joined` accepts, with their distances, by index, in parallel.
/// `joined(i, j)` for `i < j` says whether `j` joins `i`'s list and `i`
/// joins `j`'s: each pair is visited once, from its lower index, and the
/// caller shares between the two directions what is symmetric.
fn adjacency(
    pts: &[Point],
    grid: &PointGrid,
    radius: f64,
    joined: impl Fn(usize, usize) -> (bool, bool) + Sync,
) -> Vec<Vec<(u32, f64)>> {
    let higher: Vec<Vec<(u32, bool, bool)>> = (0..pts.len())
        .into_par_iter()
        .map(|i| {
            grid.within(pts, pts[i], radius)
                .into_iter()
                .filter(|&j| j as usize > i)
                .filter_map(|j| {
                    let (to, from) = joined(i, j as usize);
                    (to || from).then_some((j, to, from))
                })
                .collect()
        })
        .collect();
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); pts.len()];
    for (i, js) in higher.iter().enumerate() {
        for &(j, _, from) in js {
            if from {
                lists[j as usize].push(i as u32);
            }
        }
    }
    // The lower indices were entered in order and the higher ones follow:
    // each list is by index, as `within` gives them.
    lists
        .into_par_iter()
        .zip(higher)
        .enumerate()
        .map(|(i, (lower, higher))| {
            let higher = higher.into_iter().filter(|h| h.1).map(|h| h.0);
            lower.into_iter().chain(higher).map(|j| (j, pts[i].dist(pts[j as usize]))).collect()
        })
        .collect()
}

/// The goal of a search: a node index past the corners.
const GOAL: u32 = u32::MAX - 1;

impl<'w> Corners<'w> {
    /// The corners of `world` and their visibility within the radius
    /// (in parallel).
    pub fn new(world: &'w World) -> Corners<'w> {
        let scale = world.rules().scale();
        let pts: Vec<Point> = planning_corners(world.zones(), world.area(), INFLATE * scale)
            .into_iter()
            .filter(|&p| world.position_is_free(p))
            .collect();
        let radius = RADIUS_MOVES * world.rules().move_length();
        let grid = PointGrid::new(&pts);
        let mut c = Corners { world, pts, grid, radius, adj: Vec::new(), open: Vec::new() };
        c.adj = adjacency(&c.pts, &c.grid, radius, |i, j| {
            // The walls are the same both ways (exact predicates); the
            // passage test's sums along the line round differently from
            // each end, and on a passage at its threshold (44 corner pairs
            // of Kotka 300) it answers differently, so it is asked both ways.
            let (p, q) = (c.pts[i], c.pts[j]);
            if !c.clear_of_walls(p, q) {
                return (false, false);
            }
            let open = |a, b| !crate::plan::passage::narrow_passage(world, a, b);
            (open(p, q), open(q, p))
        });
        c.open = c.open_corners();
        c
    }

    /// Labels the graph's components and marks the corners of the largest
    /// one and of those a depot sees.
    fn open_corners(&self) -> Vec<bool> {
        let n = self.pts.len();
        let mut comp = vec![u32::MAX; n];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for s in 0..n {
            if comp[s] != u32::MAX {
                continue;
            }
            let label = sizes.len() as u32;
            let mut size = 0usize;
            comp[s] = label;
            stack.push(s as u32);
            while let Some(i) = stack.pop() {
                size += 1;
                for &(j, _) in &self.adj[i as usize] {
                    if comp[j as usize] == u32::MAX {
                        comp[j as usize] = label;
                        stack.push(j);
                    }
                }
            }
            sizes.push(size);
        }
        let mut keep = vec![false; sizes.len()];
        // The first largest, so that ties go the same way every run.
        if let Some(big) = (0..sizes.len()).max_by_key(|&k| (sizes[k], std::cmp::Reverse(k))) {
            keep[big] = true;
        }
        for d in self.world.depots() {
            for (j, _) in self.access(d.position).sees {
                keep[comp[j as usize] as usize] = true;
            }
        }
        comp.iter().map(|&k| keep[k as usize]).collect()
    }

    /// The graph as the single-flight planner's planning graphs take it
    /// (the same corners, radius and rule).
    pub fn graph(&self) -> CornerGraph<'_> {
        CornerGraph::new(&self.pts, &self.adj, RADIUS_MOVES)
    }

    /// Number of corners.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// True for a world without corners.
    pub fn is_empty(&self) -> bool {
        self.pts.is_empty()
    }

    fn within(&self, p: Point) -> Vec<u32> {
        if self.pts.is_empty() {
            return Vec::new();
        }
        self.grid.within(&self.pts, p, self.radius)
    }

    /// Is the segment clear by the planning rule?
    pub fn clear(&self, a: Point, b: Point) -> bool {
        self.clear_of_walls(a, b) && !crate::plan::passage::narrow_passage(self.world, a, b)
    }

    /// Does the segment touch no zone and not the area's boundary? (The
    /// planning rule without its narrow-passage test.)
    fn clear_of_walls(&self, a: Point, b: Point) -> bool {
        let w = self.world;
        !w.segment_touches_zone(a, b)
            && w.area().polygon_part().is_none_or(|p| !p.boundary_meets_segment(a, b))
    }

    /// How `p` joins the graph.
    pub fn access(&self, p: Point) -> Access {
        let inflate = INFLATE * self.world.rules().scale();
        let (at, extra) = match anchor_outside(self.world, p, inflate) {
            Some(q) => (q, q.dist(p)),
            None => (p, 0.0),
        };
        let sees = self.sees(at);
        Access { at, extra, sees, narrow: false }
    }

    /// How a sensor at `p` joins the graph: [`Corners::access`], unless
    /// that spot has no corner within the radius (open ground: then the
    /// corners it sees within a few times the radius), or has corners near
    /// it but sees none of the open city's (a
    /// sensor in a slit too narrow to fly into, or in a walled yard). Such
    /// a sensor is read from outside, so it is measured from the first
    /// free spot within the read range that does (nearest ring first, then
    /// by angle). With none (a sensor whose whole read disk lies in streets
    /// narrower than the planning rule lets a way through), it is measured
    /// along such streets: from where it stands, to the open corners it
    /// sees past walls alone; failing that, from the first spot of finer
    /// rings that sees out, by the planning rule or past walls. The
    /// flights, not this estimate, find whether
    /// and how such a sensor is read; without any of these it is measured
    /// from where it stands (and has no way to the open city).
    pub fn sensor_access(&self, p: Point) -> Access {
        let first = self.access(p);
        let stuck = |a: &Access| !a.sees.iter().any(|&(j, _)| self.open[j as usize]);
        if !stuck(&first) || self.pts.is_empty() {
            return first;
        }
        if self.within(first.at).is_empty() {
            // Open ground with no corner within the radius: joined to the
            // corners it sees within twice, four or eight times it.
            for times in [2.0, 4.0, 8.0] {
                let sees = self.sees_within(first.at, times * self.radius, false);
                let far = Access { sees, ..first.clone() };
                if !stuck(&far) {
                    return far;
                }
            }
            return first;
        }
        let r = self.world.rules().read_range();
        let ring_spots = |rings: &[f64], spots: usize| -> Vec<Point> {
            rings
                .iter()
                .flat_map(|&ring| {
                    (0..spots).map(move |k| {
                        let a = std::f64::consts::TAU * k as f64 / spots as f64;
                        Point::new(p.x + ring * r * a.cos(), p.y + ring * r * a.sin())
                    })
                })
                .filter(|&q| self.world.position_is_free(q))
                .collect()
        };
        for q in ring_spots(&RINGS, SPOTS) {
            let spot = Access { at: q, extra: 0.0, sees: self.sees(q), narrow: false };
            if !stuck(&spot) {
                return spot;
            }
        }
        let narrow = Access { sees: self.sees_past_walls(first.at), narrow: true, ..first.clone() };
        if !stuck(&narrow) {
            return narrow;
        }
        // The free part of the read disk can be a sliver between blocks
        // that the coarse rings miss.
        for q in ring_spots(&DENSE_RINGS, DENSE_SPOTS) {
            for narrow in [false, true] {
                let sees = if narrow { self.sees_past_walls(q) } else { self.sees(q) };
                let spot = Access { at: q, extra: 0.0, sees, narrow };
                if !stuck(&spot) {
                    return spot;
                }
            }
        }
        first
    }

    /// The corners `at` sees within the radius, with lengths.
    fn sees(&self, at: Point) -> Vec<(u32, f64)> {
        self.sees_within(at, self.radius, false)
    }

    /// [`Corners::sees`] by walls alone (narrow passages let through).
    fn sees_past_walls(&self, at: Point) -> Vec<(u32, f64)> {
        self.sees_within(at, self.radius, true)
    }

    /// The corners `at` sees within `radius`, with lengths: by the planning
    /// rule, or by walls alone.
    fn sees_within(&self, at: Point, radius: f64, past_walls: bool) -> Vec<(u32, f64)> {
        if self.pts.is_empty() {
            return Vec::new();
        }
        self.grid
            .within(&self.pts, at, radius)
            .into_iter()
            .filter(|&j| {
                let q = self.pts[j as usize];
                if past_walls {
                    self.clear_of_walls(at, q)
                } else {
                    self.clear(at, q)
                }
            })
            .map(|j| (j, at.dist(self.pts[j as usize])))
            .collect()
    }

    /// The obstacle-avoiding distance between two accesses: straight when
    /// clear, else the shortest way over the corners, searched up to
    /// `limit`; `None` beyond it.
    pub fn distance(&self, a: &Access, b: &Access, limit: f64) -> Option<f64> {
        let ends = a.extra + b.extra;
        if self.clear(a.at, b.at) {
            return Some(a.at.dist(b.at) + ends);
        }
        let goal: FxHashMap<u32, f64> = b.sees.iter().copied().collect();
        let h = |n: u32| self.pts[n as usize].dist(b.at);
        let mut g: FxHashMap<u32, f64> = FxHashMap::default();
        let mut heap = BinaryHeap::new();
        for &(c, d) in &a.sees {
            if g.get(&c).is_none_or(|&old| d < old) {
                g.insert(c, d);
                heap.push(Open { f: d + h(c), g: d, node: c });
            }
        }
        let mut best_goal = f64::INFINITY;
        while let Some(Open { f, g: gc, node }) = heap.pop() {
            if f + ends > limit || f >= best_goal {
                break;
            }
            if node == GOAL {
                return Some(gc + ends);
            }
            if g.get(&node).is_some_and(|&best| gc > best) {
                continue;
            }
            if let Some(&d) = goal.get(&node) {
                let total = gc + d;
                if total < best_goal {
                    best_goal = total;
                    heap.push(Open { f: total, g: total, node: GOAL });
                }
            }
            for &(n, len) in &self.adj[node as usize] {
                let ng = gc + len;
                if g.get(&n).is_none_or(|&old| ng < old) {
                    g.insert(n, ng);
                    heap.push(Open { f: ng + h(n), g: ng, node: n });
                }
            }
        }
        (best_goal + ends <= limit).then_some(best_goal + ends)
    }

    /// Shortest lengths from `a` to every corner within `limit` (Dijkstra).
    pub fn field(&self, a: &Access, limit: f64) -> FxHashMap<u32, f64> {
        let mut g: FxHashMap<u32, f64> = FxHashMap::default();
        let mut heap = BinaryHeap::new();
        for &(c, d) in &a.sees {
            let d = d + a.extra;
            if d <= limit && g.get(&c).is_none_or(|&old| d < old) {
                g.insert(c, d);
                heap.push(Open { f: d, g: d, node: c });
            }
        }
        while let Some(Open { g: gc, node, .. }) = heap.pop() {
            if g.get(&node).is_some_and(|&best| gc > best) {
                continue;
            }
            for &(n, len) in &self.adj[node as usize] {
                let ng = gc + len;
                if ng <= limit && g.get(&n).is_none_or(|&old| ng < old) {
                    g.insert(n, ng);
                    heap.push(Open { f: ng, g: ng, node: n });
                }
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Polygon, Rect};
    use crate::world::{NoFlyZone, Reading, Sensor};

    fn world(zones: Vec<NoFlyZone>) -> World {
        let s = Sensor {
            location: "a.b.c".into(),
            position: Point::new(0.001, 0.001),
            battery: 50.0,
            reading: Reading::Value(1.0),
        };
        World::new(vec![s], zones, Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 })
            .unwrap()
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> NoFlyZone {
        let p = Polygon::new(&[
            Point::new(x0, y0),
            Point::new(x1, y0),
            Point::new(x1, y1),
            Point::new(x0, y1),
        ])
        .unwrap();
        NoFlyZone { name: "z".into(), polygon: p }
    }

    /// Each pair is visited once, and its two answers land in the two
    /// lists: the lists are what asking every ordered pair gives, by index,
    /// with the distances, for a rule that differs by direction.
    #[test]
    fn adjacency_visits_each_pair_once_and_fills_both_lists() {
        let pts: Vec<Point> = (0..60)
            .map(|k| Point::new((k * 37 % 60) as f64 * 0.1, (k * 11 % 13) as f64 * 0.2))
            .collect();
        let grid = PointGrid::new(&pts);
        let radius = 0.9;
        // i → j for i < j: to when (i + j) % 3 != 0, from when i · j is even.
        let rule = |i: usize, j: usize| (!(i + j).is_multiple_of(3), (i * j).is_multiple_of(2));
        let visits = std::sync::atomic::AtomicUsize::new(0);
        let adj = adjacency(&pts, &grid, radius, |i, j| {
            assert!(i < j);
            visits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            rule(i, j)
        });
        let mut pairs = 0;
        for (i, list) in adj.iter().enumerate() {
            let want: Vec<(u32, f64)> = (0..pts.len())
                .filter(|&j| j != i && pts[i].dist(pts[j]) <= radius)
                .filter(|&j| if i < j { rule(i, j).0 } else { rule(j, i).1 })
                .map(|j| (j as u32, pts[i].dist(pts[j])))
                .collect();
            assert_eq!(list, &want, "corner {i}");
            pairs += (0..i).filter(|&j| pts[i].dist(pts[j]) <= radius).count();
        }
        assert_eq!(visits.into_inner(), pairs);
        assert!(pairs > 100, "{pairs} pairs within the radius");
    }

    #[test]
    fn distances_go_round_a_block_and_are_straight_in_the_open() {
        let w = world(vec![square(0.004, 0.004, 0.006, 0.006)]);
        let c = Corners::new(&w);
        assert_eq!(c.len(), 4);
        let (p, q) = (Point::new(0.003, 0.005), Point::new(0.007, 0.005));
        let (a, b) = (c.access(p), c.access(q));
        let d = c.distance(&a, &b, 1.0).unwrap();
        // Round a corner: (0.003,0.005) -> (0.004,0.006) -> (0.006,0.006) -> (0.007,0.005).
        let expected = 2.0 * 0.001f64.hypot(0.001) + 0.002;
        assert!(d >= expected && d < expected + 1e-4, "{d} vs {expected}");
        assert!(c.distance(&a, &b, 0.004).is_none(), "the limit stops the search");
        let open = c.access(Point::new(0.003, 0.008));
        assert_eq!(c.distance(&a, &open, 1.0), Some(0.003));
        let field = c.field(&a, 1.0);
        let via: f64 = b
            .sees
            .iter()
            .filter_map(|&(k, l)| field.get(&k).map(|g| g + l))
            .fold(f64::INFINITY, f64::min);
        assert!((via - d).abs() < 1e-12);
    }

    #[test]
    fn a_point_inside_a_zone_is_measured_from_outside_its_wall() {
        let w = world(vec![square(0.004, 0.004, 0.006, 0.006)]);
        let c = Corners::new(&w);
        let inside = c.access(Point::new(0.005, 0.00595));
        assert!(inside.extra > 0.0 && inside.extra < 1e-4);
        let above = c.access(Point::new(0.005, 0.007));
        let d = c.distance(&inside, &above, 1.0).unwrap();
        assert!((d - 0.00105).abs() < 1e-4, "{d}");
    }

    /// Two blocks 0.00002 apart (under a tenth of a move: no heading flies
    /// it), the slit between them 0.002 deep.
    fn slit() -> World {
        world(vec![square(0.002, 0.004, 0.00499, 0.006), square(0.00501, 0.004, 0.008, 0.006)])
    }

    #[test]
    fn a_sensor_in_a_slit_too_narrow_to_fly_is_measured_from_a_spot_in_read_range() {
        // The sensor stands in the slit 0.00012 from its mouth, readable
        // from outside.
        let w = slit();
        let c = Corners::new(&w);
        let p = Point::new(0.005, 0.00588);
        assert!(w.position_is_free(p));
        assert!(c.sees(p).is_empty(), "no corner is reachable inside the slit");
        assert!(c.access(p).sees.is_empty());
        let a = c.sensor_access(p);
        assert!(!a.sees.is_empty(), "measured from outside the slit");
        assert!(a.at.dist(p) < w.rules().read_range(), "{:?} is out of read range", a.at);
        assert!(w.position_is_free(a.at));
        let open = c.access(Point::new(0.005, 0.008));
        let d = c.distance(&a, &open, 1.0).unwrap();
        assert!(d < 0.003, "{d}: the way goes out of the slit's mouth");
    }

    #[test]
    fn a_sensor_whose_read_disk_lies_in_a_narrow_street_is_measured_along_it() {
        // The sensor in the slit's middle, 0.001 from either mouth: no
        // free spot within read range sees out by the planning rule.
        let w = slit();
        let c = Corners::new(&w);
        let p = Point::new(0.005, 0.005);
        let a = c.sensor_access(p);
        assert!(a.narrow, "measured along the slit");
        assert_eq!(a.at, p);
        assert!(a.sees.iter().any(|&(j, _)| c.open[j as usize]), "it sees a mouth's corners");
        let open = c.access(Point::new(0.005, 0.008));
        let d = c.distance(&a, &open, 1.0).unwrap();
        assert!(d > 0.003 - 1e-4 && d < 0.0032, "{d}: out of the mouth and up");
        // The earlier slit sensor, near a mouth, is read from outside.
        assert!(!c.sensor_access(Point::new(0.005, 0.00588)).narrow);
    }

    #[test]
    fn a_sensor_in_a_closed_yard_whose_wall_is_thick_is_read_from_past_the_finer_rings() {
        // A closed yard; its top wall is 0.00009 thick, so the free ground
        // above it begins 0.95 read ranges from the sensor: beyond the
        // coarse rings (0.9 of the range), within the finer ones.
        let outer = square(0.003, 0.003, 0.007, 0.00659).polygon;
        let inner = square(0.0035, 0.0035, 0.0065, 0.0065).polygon;
        let block = Polygon::with_holes(outer.vertices(), &[inner.vertices().to_vec()]).unwrap();
        // A second block outside makes the outside the largest component.
        let shed = square(0.0075, 0.0075, 0.008, 0.008);
        let w = world(vec![NoFlyZone { name: "yard".into(), polygon: block }, shed]);
        let c = Corners::new(&w);
        let p = Point::new(0.004, 0.0064);
        assert!(c.access(p).sees.iter().all(|&(j, _)| !c.open[j as usize]), "only the yard's");
        let a = c.sensor_access(p);
        assert!(a.at.y > 0.00659 && a.at.dist(p) < w.rules().read_range(), "{:?}", a.at);
        assert!(a.sees.iter().any(|&(j, _)| c.open[j as usize]));
    }

    #[test]
    fn a_sensor_on_open_ground_far_from_every_corner_joins_the_corners_it_sees() {
        // One block 0.0085 away: farther than the corner graph's radius.
        let w = world(vec![square(0.008, 0.008, 0.009, 0.009)]);
        let c = Corners::new(&w);
        let p = Point::new(0.002, 0.002);
        assert!(c.access(p).sees.is_empty(), "no corner within the radius");
        let a = c.sensor_access(p);
        assert!(!a.narrow && a.at == p);
        assert!(a.sees.iter().any(|&(j, _)| c.open[j as usize]), "{:?}", a.sees);
        let beyond = c.access(Point::new(0.0095, 0.0095));
        let d = c.distance(&a, &beyond, 1.0).unwrap();
        // Round the block's corner at (0.008, 0.009) or (0.009, 0.008).
        let expected = 0.006f64.hypot(0.007) + 0.0015f64.hypot(0.0005);
        assert!(d >= expected - 1e-4 && d < expected + 1e-4, "{d} vs {expected}");
    }

    #[test]
    fn flights_in_a_clipped_box_look_the_citys_corner_pairs_up_with_the_same_distances() {
        use crate::plan::graph::{CityGraphs, Geodesic};
        // 16 × 16 blocks a move apart; the box holds 400 of their corners,
        // so its planning graph is the sparse one.
        let mut zones = Vec::new();
        for i in 0..16 {
            for j in 0..16 {
                let (x, y) = (0.0003 + 0.0006 * i as f64, 0.0003 + 0.0006 * j as f64);
                zones.push(square(x, y, x + 0.0003, y + 0.0003));
            }
        }
        let w = world(zones);
        let c = Corners::new(&w);
        let clip = Rect { min_x: 0.002, min_y: 0.002, max_x: 0.008, max_y: 0.008 };
        let sub = w.restricted(&[0], Some(clip));
        let targets: Vec<Point> =
            [(0.00255, 0.00255), (0.00735, 0.00735), (0.00495, 0.00315), (0.00255, 0.00735)]
                .iter()
                .map(|&(x, y)| Point::new(x, y))
                .collect();
        let own = Geodesic::new(Kind::Planning, &sub, &targets);
        let bound = bound_graph(&w);
        let bound = || &bound;
        let city = c.graph();
        let shared =
            Geodesic::planning_in(&sub, &targets, &CityGraphs { planning: &city, bound: &bound });
        let nothing = vec![Vec::new(); c.len()];
        let empty = CornerGraph::new(&c.pts, &nothing, RADIUS_MOVES);
        let none =
            Geodesic::planning_in(&sub, &targets, &CityGraphs { planning: &empty, bound: &bound });
        let mut bent = 0;
        for a in 0..targets.len() {
            for b in 0..targets.len() {
                assert_eq!(own.between(a, b), shared.between(a, b), "{a} {b}");
                bent += usize::from(own.between(a, b) > targets[a].dist(targets[b]) + 1e-9);
            }
        }
        assert!(bent > 0, "some ways go round the blocks");
        let looked_up = (0..targets.len())
            .flat_map(|a| (0..targets.len()).map(move |b| (a, b)))
            .any(|(a, b)| none.between(a, b) != own.between(a, b));
        assert!(looked_up, "the pairs come from the shared graph");
    }

    #[test]
    fn a_sensor_in_a_walled_yard_is_measured_from_outside_its_thin_wall() {
        // A block round a yard whose only way out is a slit 0.00002 wide in
        // its top wall, 0.00005 thick. Inside, the slit's two corners see
        // each other and nothing else: a component of the corner graph of
        // its own, away from the block's outer corners.
        let ring = [
            (0.003, 0.003),
            (0.007, 0.003),
            (0.007, 0.00655),
            (0.00501, 0.00655),
            (0.00501, 0.0065),
            (0.0065, 0.0065),
            (0.0065, 0.0035),
            (0.0035, 0.0035),
            (0.0035, 0.0065),
            (0.00499, 0.0065),
            (0.00499, 0.00655),
            (0.003, 0.00655),
        ];
        let pts: Vec<Point> = ring.iter().map(|&(x, y)| Point::new(x, y)).collect();
        let block = NoFlyZone { name: "yard".into(), polygon: Polygon::new(&pts).unwrap() };
        let w = world(vec![block]);
        let c = Corners::new(&w);
        let p = Point::new(0.004, 0.0064);
        let inside = c.access(p);
        assert!(!inside.sees.is_empty(), "it sees the yard's corners");
        assert!(inside.sees.iter().all(|&(j, _)| !c.open[j as usize]), "and only those");
        let outside = c.access(Point::new(0.005, 0.008));
        assert!(c.distance(&inside, &outside, 1.0).is_none(), "no way out of the yard");
        let a = c.sensor_access(p);
        assert!(a.at.dist(p) < w.rules().read_range() && a.at.y > 0.00655, "{:?}", a.at);
        let d = c.distance(&a, &outside, 1.0).unwrap();
        assert!(d < 0.003, "{d}");
    }
}
