//! The distance fields of the planning graph (`plan::graph`): from every
//! target, the shortest way to each zone corner over corners that see each
//! other, on all pairs for a small world and on a local graph for a city.
//! Pure computation; what "see" means is the caller's (`clear`). A city's
//! corner graph can be measured once ([`CornerGraph`], by the fleet) and
//! shared by the flights planned in its clipped parts.

use std::borrow::Cow;

use rustc_hash::FxHashMap;

use crate::geometry::Point;

/// Which corners of a world see each other by the planning rule, within
/// [`SPARSE_RADIUS_MOVES`]: measured once for a whole city (the fleet's
/// corner graph is this graph) and given to the planning graphs of the
/// worlds clipped from it, which then look pairs up instead of testing
/// them. A clipped world's corners are the city's corners in its box (its
/// zones are the city's, whole), so a pair seen here is seen there; the
/// answers are the whole city's, which near a box's edge also know the
/// zones outside it. Corners it does not hold are tested as usual.
pub struct CornerGraph<'a> {
    at: FxHashMap<(u64, u64), u32>,
    adj: Cow<'a, [Vec<(u32, f64)>]>,
    radius_moves: f64,
}

impl<'a> CornerGraph<'a> {
    /// The graph of corners `pts` whose neighbours within `radius_moves`
    /// moves are `adj` (each with its length; the lists are read as they
    /// are, so they need not be symmetric); the planning graphs use it only
    /// when that is [`SPARSE_RADIUS_MOVES`]. The corners must be distinct.
    pub fn new(pts: &[Point], adj: &'a [Vec<(u32, f64)>], radius_moves: f64) -> CornerGraph<'a> {
        let at = pts.iter().enumerate().map(|(i, p)| (key(*p), i as u32)).collect();
        CornerGraph { at, adj: Cow::Borrowed(adj), radius_moves }
    }

    /// [`CornerGraph::new`], owning its lists.
    pub fn owned(
        pts: &[Point],
        adj: Vec<Vec<(u32, f64)>>,
        radius_moves: f64,
    ) -> CornerGraph<'static> {
        let at = pts.iter().enumerate().map(|(i, p)| (key(*p), i as u32)).collect();
        CornerGraph { at, adj: Cow::Owned(adj), radius_moves }
    }
}

fn key(p: Point) -> (u64, u64) {
    (p.x.to_bits(), p.y.to_bits())
}

/// Planning graphs with more corners than this (real city blocks, not a
/// campus) join each corner only to those within [`SPARSE_RADIUS_MOVES`]
/// and search from each target ([`sparse_fields`]); smaller ones join all
/// pairs and close them with Floyd–Warshall, as they always have.
pub(super) const DENSE_CORNERS: usize = 200;

/// See [`DENSE_CORNERS`]: in a city a shortest way bends every few
/// buildings, so hops of at most this many moves lose nothing an estimate
/// needs (the fleet's corner graph uses the same radius), and the graph is
/// built in time near-linear in the corners instead of cubic.
pub const SPARSE_RADIUS_MOVES: f64 = 12.0;

/// `tv[t * nv + v]`: the shortest way from target `t` to corner `v` over
/// corners that see each other (all pairs, Floyd–Warshall).
pub(super) fn dense_fields(
    verts: &[Point],
    targets: &[Point],
    extra: &[f64],
    sees: &[Vec<bool>],
    clear: &impl Fn(Point, Point) -> bool,
) -> Vec<f64> {
    let nv = verts.len();
    let mut vv = vec![f64::INFINITY; nv * nv];
    for i in 0..nv {
        vv[i * nv + i] = 0.0;
        for j in (i + 1)..nv {
            if clear(verts[i], verts[j]) {
                let d = verts[i].dist(verts[j]);
                vv[i * nv + j] = d;
                vv[j * nv + i] = d;
            }
        }
    }
    for k in 0..nv {
        for i in 0..nv {
            let ik = vv[i * nv + k];
            if ik.is_infinite() {
                continue;
            }
            for j in 0..nv {
                let c = ik + vv[k * nv + j];
                if c < vv[i * nv + j] {
                    vv[i * nv + j] = c;
                }
            }
        }
    }
    let nt = targets.len();
    let mut tv = vec![f64::INFINITY; nt * nv];
    for t in 0..nt {
        for u in 0..nv {
            if !sees[t][u] {
                continue;
            }
            let du = extra[t] + targets[t].dist(verts[u]);
            for v in 0..nv {
                let c = du + vv[u * nv + v];
                if c < tv[t * nv + v] {
                    tv[t * nv + v] = c;
                }
            }
        }
    }
    tv
}

/// The sparse graph's edges: corners within `radius` of each other that
/// see each other, looked up in `shared` where it holds both (and was
/// measured with the same radius), tested with `clear` otherwise.
fn sparse_adjacency(
    verts: &[Point],
    radius: f64,
    shared: Option<&CornerGraph>,
    clear: &impl Fn(Point, Point) -> bool,
) -> Vec<Vec<(u32, f64)>> {
    let nv = verts.len();
    let shared = shared.filter(|g| g.radius_moves == SPARSE_RADIUS_MOVES);
    // Each corner's index in `shared`, and back.
    let global: Vec<Option<u32>> =
        verts.iter().map(|&v| shared.and_then(|g| g.at.get(&key(v)).copied())).collect();
    let local: FxHashMap<u32, u32> =
        global.iter().enumerate().filter_map(|(i, g)| g.map(|g| (g, i as u32))).collect();
    let mut adj: Vec<Vec<(u32, f64)>> = vec![Vec::new(); nv];
    if let Some(g) = shared {
        for (i, gi) in global.iter().enumerate() {
            if let Some(gi) = gi {
                adj[i] = g.adj[*gi as usize]
                    .iter()
                    .filter_map(|&(gj, d)| local.get(&gj).map(|&j| (j, d)))
                    .collect();
            }
        }
    }
    // Buckets of side `radius`: a corner's neighbours are in the 3 × 3
    // buckets around its own.
    let cell = |p: Point| ((p.x / radius).floor() as i64, (p.y / radius).floor() as i64);
    let mut buckets: FxHashMap<(i64, i64), Vec<u32>> = Default::default();
    for (i, &v) in verts.iter().enumerate() {
        buckets.entry(cell(v)).or_default().push(i as u32);
    }
    for i in 0..nv {
        let (bx, by) = cell(verts[i]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(list) = buckets.get(&(bx + dx, by + dy)) else { continue };
                for &j in list {
                    let j = j as usize;
                    // Pairs the shared graph holds are done; each other
                    // pair is tested once.
                    let both = global[i].is_some() && global[j].is_some();
                    if j <= i || both {
                        continue;
                    }
                    let d = verts[i].dist(verts[j]);
                    if d <= radius && clear(verts[i], verts[j]) {
                        adj[i].push((j as u32, d));
                        adj[j].push((i as u32, d));
                    }
                }
            }
        }
    }
    adj
}

/// [`dense_fields`] over the corners within `radius` of each other only,
/// by one Dijkstra search per target (`radius` is [`SPARSE_RADIUS_MOVES`]
/// in the world's moves).
pub(super) fn sparse_fields(
    verts: &[Point],
    targets: &[Point],
    extra: &[f64],
    sees: &[Vec<bool>],
    radius: f64,
    shared: Option<&CornerGraph>,
    clear: &impl Fn(Point, Point) -> bool,
) -> Vec<f64> {
    use std::cmp::Reverse;
    let nv = verts.len();
    let adj = sparse_adjacency(verts, radius, shared, clear);
    let nt = targets.len();
    let mut tv = vec![f64::INFINITY; nt * nv];
    let mut heap = std::collections::BinaryHeap::new();
    for t in 0..nt {
        let row = &mut tv[t * nv..(t + 1) * nv];
        for u in 0..nv {
            if sees[t][u] {
                let d = extra[t] + targets[t].dist(verts[u]);
                if d < row[u] {
                    row[u] = d;
                    heap.push((Reverse(OrdF64(d)), u as u32));
                }
            }
        }
        while let Some((Reverse(OrdF64(d)), u)) = heap.pop() {
            let u = u as usize;
            if d > row[u] {
                continue;
            }
            for &(v, len) in &adj[u] {
                let nd = d + len;
                if nd < row[v as usize] {
                    row[v as usize] = nd;
                    heap.push((Reverse(OrdF64(nd)), v));
                }
            }
        }
    }
    tv
}

/// A total order on distances for the search heap.
#[derive(Clone, Copy, PartialEq)]
struct OrdF64(f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}
