//! A proven lower bound on the total moves of any legal plan that reads a
//! given set `R` of sensors of a fleet world.
//!
//! # The argument
//!
//! Let `L` be the move length, `r` the read range and `ρ` the return range.
//! Take any legal plan reading every sensor of `R`; its sorties `k = 1..K`
//! fly from depots `d_k`, sortie `k` reading `a_{k,1} … a_{k,m}` (in that
//! order, each strictly within `r` of a move's end, at least one move
//! before the first read and between reads) and ending strictly within `ρ`
//! of `d_k`. As in the single-flight bound (`plan::bound`, steps 1–3, with
//! straight distances, which need no visibility):
//!
//! - the first leg has at least `out(a) = max(1, ⌈(|d − a| − r)/L⌉)` moves
//!   for its depot `d`, so at least `out*(a)`, the minimum over all depots;
//! - a leg between reads of `a` and `b` has at least
//!   `leg(a, b) = max(1, ⌈(|a − b| − 2r)/L⌉)` moves;
//! - the way back from the last read `z` has at least
//!   `ret*(z) = min_d max(0, ⌈(|z − d| − r − ρ)/L⌉)` moves.
//!
//! Merge all depots into one node `0`. Sortie `k` without its way back is
//! a path from `0` through its sensors; the union of these `K` paths is a
//! spanning tree `T` of `{0} ∪ R` (every sensor read once, in one path).
//! So the total is at least `w(T) + Σ_k ret*(z_k)` with `w` the costs
//! above (`out*` on edges at `0`). For any penalties `π` on sensors, every
//! sensor has degree 2 in `T` plus "being a last read" (degree 1 and last,
//! or degree 2 and not last), so adding `Σ_a π_a (deg_T(a) + [a last] − 2)
//! = 0` gives
//!
//! `total ≥ MST_π + Σ_k (ret*(z_k) + π_{z_k}) − 2 Σ π`,
//!
//! where `MST_π` is a minimum spanning tree of the complete graph under
//! `w(u, v) + π_u + π_v` (`π_0 = 0`): `T` is one spanning tree. The `z_k`
//! are `K` distinct sensors, so their sum is at least the sum of the `K`
//! smallest values `ret*(a) + π_a`, and `K` is at least `K_min`: one, the
//! reads over the move limit, and the bound itself over the move limit
//! (`K · max_moves ≥ total`). Taking the smallest `K_min` values and every
//! further negative one covers every `K ≥ K_min`. Costs are integers and
//! the bound holds for every `π`, so its ceiling, maximised over `π` by
//! subgradient steps, is a lower bound. The minimum spanning tree is
//! always computed on the complete graph (Prim, `O(|R|²)`), so nothing is
//! missed by a candidate list.
//!
//! Float rounding: each quotient is rounded down a hair before its ceiling
//! (as in `plan::bound`), so rounding can only lower the bound.
//!
//! The same straight-leg argument, in whole moves per leg, gives the floors
//! of one sortie: `sortie_floor` for one sensor (a sensor over the limit is
//! not tried; `splice` takes a loner's detour only below it) and
//! `pair_floor` for two from a given depot (a single is not offered to a
//! host with which it cannot fit).

use super::corners::ConvexCorners;
use super::costs::Costs;
use crate::geometry::{point_segment_dist, ring_area2, Point};
use crate::plan::graph::{clear_in, Kind};
use crate::world::World;

/// Subgradient iterations.
const ITERATIONS: usize = 60;

/// The lower bound on the total moves of a plan reading `read` (sensor
/// indices). `costs` only supplies the world; distances are straight.
pub fn lower_bound(world: &World, _costs: &Costs, read: &[usize]) -> usize {
    if read.is_empty() {
        return 0;
    }
    let r = world.rules();
    let (l, rr, rho) = (r.move_length(), r.read_range(), r.return_range());
    let moves = |len: f64| -> f64 {
        if len <= 0.0 {
            0.0
        } else {
            (len / l * (1.0 - 1e-12) - 1e-9).ceil().max(0.0)
        }
    };
    let pts: Vec<Point> = read.iter().map(|&i| world.sensors()[i].position).collect();
    let depots: Vec<Point> = world.depots().iter().map(|d| d.position).collect();
    let out: Vec<f64> = pts
        .iter()
        .map(|&p| {
            depots.iter().map(|&d| moves(d.dist(p) - rr).max(1.0)).fold(f64::INFINITY, f64::min)
        })
        .collect();
    let ret: Vec<f64> = pts
        .iter()
        .map(|&p| depots.iter().map(|&d| moves(d.dist(p) - rr - rho)).fold(f64::INFINITY, f64::min))
        .collect();
    let leg = |a: usize, b: usize| moves(pts[a].dist(pts[b]) - 2.0 * rr).max(1.0);
    let n = pts.len();
    let max_moves = r.max_moves() as f64;
    // Each evaluation is a Prim over the complete graph: fewer of them on
    // big worlds.
    let iterations = if n <= 2000 {
        ITERATIONS
    } else {
        ((ITERATIONS as f64) * (2000.0 / n as f64).powi(2)).max(4.0) as usize
    };
    let mut k_min = ((n as f64) / max_moves).ceil().max(1.0);
    let mut pi = vec![0.0f64; n];
    let mut best = f64::NEG_INFINITY;
    let mut step = 1.0;
    let mut stall = 0;
    for _ in 0..iterations {
        let (value, degree, lasts) = evaluate(n, &leg, &out, &ret, &pi, k_min as usize);
        if value > best + 1e-9 {
            best = value;
            stall = 0;
            // The total is at least the bound: at least that many sorties.
            k_min = k_min.max(((best - 1e-6).ceil() / max_moves).ceil());
        } else {
            stall += 1;
            if stall >= 5 {
                step *= 0.6;
                stall = 0;
            }
        }
        let g: Vec<f64> =
            (0..n).map(|a| f64::from(degree[a]) + f64::from(u8::from(lasts[a])) - 2.0).collect();
        let norm: f64 = g.iter().map(|x| x * x).sum();
        if norm == 0.0 || step < 1e-3 {
            break;
        }
        for a in 0..n {
            pi[a] += step * g[a];
        }
    }
    (best - 1e-6).ceil().max(0.0) as usize
}

/// The bound for penalties `pi`, the tree degrees of the sensors, and which
/// sensors were taken as last reads.
fn evaluate(
    n: usize,
    leg: &impl Fn(usize, usize) -> f64,
    out: &[f64],
    ret: &[f64],
    pi: &[f64],
    k_min: usize,
) -> (f64, Vec<u32>, Vec<bool>) {
    // Prim on nodes 0 (the depots) and 1..=n (sensor a is node a + 1).
    let mut in_tree = vec![false; n + 1];
    let mut key = vec![f64::INFINITY; n + 1];
    let mut parent = vec![usize::MAX; n + 1];
    let mut degree = vec![0u32; n];
    in_tree[0] = true;
    for a in 0..n {
        key[a + 1] = out[a] + pi[a];
        parent[a + 1] = 0;
    }
    let mut total = 0.0;
    for _ in 0..n {
        let mut u = usize::MAX;
        for v in 1..=n {
            if !in_tree[v] && (u == usize::MAX || key[v] < key[u]) {
                u = v;
            }
        }
        in_tree[u] = true;
        total += key[u];
        degree[u - 1] += 1;
        if parent[u] != 0 {
            degree[parent[u] - 1] += 1;
        }
        for v in 1..=n {
            if !in_tree[v] {
                let c = leg(u - 1, v - 1) + pi[u - 1] + pi[v - 1];
                if c < key[v] {
                    key[v] = c;
                    parent[v] = u;
                }
            }
        }
    }
    // The K smallest "last read" values, K >= k_min, with every further
    // negative one.
    let mut lasts_v: Vec<(f64, usize)> = (0..n).map(|a| (ret[a] + pi[a], a)).collect();
    lasts_v.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut lasts = vec![false; n];
    for (k, &(v, a)) in lasts_v.iter().enumerate() {
        if k < k_min || v < 0.0 {
            total += v;
            lasts[a] = true;
        }
    }
    total -= 2.0 * pi.iter().sum::<f64>();
    (total, degree, lasts)
}

/// The fewest whole moves of length `l` that go farther in all than `x`
/// (none for `x ≤ 0`), less a millionth of a move of slack so that float
/// rounding never makes it too high.
fn moves_beyond(x: f64, l: f64) -> usize {
    if x <= 0.0 {
        0
    } else {
        // `as` takes the floor of a hair below zero to 0.
        (x / l - 1e-6).floor() as usize + 1
    }
}

/// No flight from depot `d` reading sensors at `a` and at `b` (in either
/// order) and landing again has fewer moves: each leg goes at least the
/// straight distance less the read ranges at its ends (and the return
/// range on the way home), in whole moves, one at least before each read.
/// On a day whose depots stand to one side (random Kotka sensors flown
/// from three depots in its east), three singles at the edge of reach
/// were offered to hosts far on the other side: 68 s of flights, none of
/// which could fit.
pub(crate) fn pair_floor(world: &World, d: Point, a: Point, b: Point) -> usize {
    let rules = world.rules();
    let (l, r, rho) = (rules.move_length(), rules.read_range(), rules.return_range());
    let way = |x: Point, y: Point| {
        moves_beyond(d.dist(x) - r, l).max(1)
            + moves_beyond(x.dist(y) - 2.0 * r, l).max(1)
            + moves_beyond(y.dist(d) - r - rho, l)
    };
    way(a, b).min(way(b, a))
}

/// No sortie reading a sensor at `p` has fewer moves, from any depot:
/// moves of length `L` from a depot `D` away end within `n·L` of it, so
/// reading (strictly within the read range `r`) takes `n > (D − r)/L`
/// moves, one at least, and landing (strictly within the return range `ρ`)
/// `m > (D − r − ρ)/L` more (none where that is not positive). Finer than
/// the referee's reach rule, which allows half a sortie's length each way:
/// a sensor may need 151 moves and not be beyond it.
pub(crate) fn sortie_floor(world: &World, p: Point) -> usize {
    let rules = world.rules();
    let (l, r, rho) = (rules.move_length(), rules.read_range(), rules.return_range());
    world
        .depots()
        .iter()
        .map(|d| {
            let to = d.position.dist(p);
            moves_beyond(to - r, l).max(1) + moves_beyond(to - r - rho, l)
        })
        .min()
        .unwrap_or(usize::MAX)
}

/// How close to the move limit a sensor's straight floor from a depot
/// must come before [`sortie_floor_around`] measures the way round the
/// zones from it: farther from the limit a detour would have to be long to
/// matter, and the search's ellipse (below) holds many more corners.
const AROUND_SPARE: usize = 8;

/// [`sortie_floor`] with the ways round the no-fly zones, where that is
/// over the move limit from every depot (`None` where some depot's floor
/// is within it): a depot's straight floor within [`AROUND_SPARE`] moves
/// of the limit is searched, a lower one settles it. Still a proof: let
/// `G` be the length of the shortest way from the depot `d` to the sensor
/// `p` through no zone's interior. Where `p` sees every free point within
/// the read range `r` of it ([`sees_around`]), any way from `d` to a read
/// point `q` is at least `G − r` long; where also `d` sees every free point
/// within the return range `ρ`, the way back is at least `G − r − ρ` (else
/// only the straight one). The straight floor's argument then holds with
/// `G` for the distance. `G` is found by A* over the zones' convex corners
/// (a shortest way bends only at those, along tangents: [`tangent_at`]),
/// by the bound rule's visibility ([`Kind::Bound`], blocked only by
/// interiors, so never too long); only corners whose distances to `d` and
/// `p` add up to at most a cap are searched (a way through any other is
/// longer than the cap), the cap being a length whose floor is over the
/// limit. Ignoring the area only shortens ways. On Kotka's blocks from two
/// depots (README) a sensor 75.1 moves from the nearest depot (straight
/// floor 149) needs 151 this way: the order search and the fallback
/// spent 11 s of CPU on it before.
pub(crate) fn sortie_floor_around(
    world: &World,
    corners: &ConvexCorners,
    p: Point,
) -> Option<usize> {
    let limit = world.rules().max_moves();
    // Nearest depot first: the first within the limit settles it.
    let mut depots: Vec<Point> = world.depots().iter().map(|d| d.position).collect();
    depots.sort_by(|a, b| a.dist(p).total_cmp(&b.dist(p)));
    let mut least = usize::MAX;
    for d in depots {
        let floor = depot_floor_around(world, corners, d, p, AROUND_SPARE);
        if floor <= limit {
            return None;
        }
        least = least.min(floor);
    }
    (least != usize::MAX).then_some(least)
}

/// [`sortie_floor_around`] from the depot at `d`, searching where the
/// straight floor is within `spare` moves of the limit.
fn depot_floor_around(
    world: &World,
    corners: &ConvexCorners,
    d: Point,
    p: Point,
    spare: usize,
) -> usize {
    let rules = world.rules();
    let (l, r, rho, limit) =
        (rules.move_length(), rules.read_range(), rules.return_range(), rules.max_moves());
    let out = |len: f64| moves_beyond(len - r, l).max(1);
    let back = |len: f64| moves_beyond(len - r - rho, l);
    let dist = d.dist(p);
    let straight = out(dist) + back(dist);
    if straight > limit || straight.saturating_add(spare) < limit || !sees_around(world, p, r) {
        return straight;
    }
    // Where the landing sees the depot (see above), the way back is at
    // least the way out less `ρ`, else only the straight way. A way out
    // longer than `cap` then gives a floor over the limit.
    let homed = sees_around(world, d, rho);
    let cap = if homed {
        (limit as f64 + 2e-6) * l / 2.0 + r + rho / 2.0
    } else {
        (limit.saturating_sub(back(dist)) as f64 + 2e-6) * l + r
    };
    let around = shortest_around(world, corners, d, p, cap);
    let home = if homed { around } else { dist };
    out(around) + back(home)
}

/// Does `c` see every point within `rad` of it that is in no zone's
/// interior? Certain when `c` is in no closed zone and it lies strictly
/// on the free side of every zone edge within `rad`: a segment from `c`
/// through a zone to a free point leaves the zone through an edge (or a
/// corner of two) within `rad` with `c` on its zone side (at a corner, on
/// the zone side of one of the two).
fn sees_around(world: &World, c: Point, rad: f64) -> bool {
    let zones = world.zones();
    world.zones_along(c, c, rad).into_iter().all(|k| {
        let z = &zones[k].polygon;
        !z.contains_closed(c)
            && z.rings().iter().enumerate().all(|(h, ring)| {
                // The zone is inside the outer ring and outside the holes.
                let turn = ring_area2(ring).signum() * if h == 0 { 1.0 } else { -1.0 };
                let n = ring.len();
                (0..n).all(|i| {
                    let (a, b) = (ring[i], ring[(i + 1) % n]);
                    let zone_side = turn * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
                    point_segment_dist(c, a, b) > rad || zone_side < 0.0
                })
            })
    })
}

/// The length of the shortest way from `a` to `b` through no zone's
/// interior, or `cap` where every way is longer (see
/// [`sortie_floor_around`]).
fn shortest_around(world: &World, corners: &ConvexCorners, a: Point, b: Point, cap: f64) -> f64 {
    use std::cmp::Reverse;
    if clear_in(Kind::Bound, world, None, a, b) {
        return a.dist(b).min(cap);
    }
    // Nodes: the corners, then `a`, then `b` (any line at those).
    let mut of: Vec<Option<usize>> = corners.within(a, b, cap).map(Some).collect();
    let mut pts: Vec<Point> = of.iter().flatten().map(|&i| corners.point(i)).collect();
    let (na, nb) = (pts.len(), pts.len() + 1);
    pts.extend([a, b]);
    of.extend([None, None]);
    let tangent = |i: usize, to: Point| of[i].is_none_or(|c| corners.tangent(c, to));
    // Non-negative floats order as their bits.
    let key = |x: f64| Reverse(x.to_bits());
    let mut g = vec![f64::INFINITY; pts.len()];
    let mut done = vec![false; pts.len()];
    let mut heap = std::collections::BinaryHeap::new();
    g[na] = 0.0;
    heap.push((key(a.dist(b)), na));
    while let Some((_, u)) = heap.pop() {
        if done[u] {
            continue;
        }
        if u == nb {
            return g[nb].min(cap);
        }
        done[u] = true;
        let pu = pts[u];
        for v in 0..pts.len() {
            let pv = pts[v];
            let through = g[u] + pu.dist(pv);
            if done[v]
                || through >= g[v]
                || through + pv.dist(b) > cap
                || !tangent(u, pv)
                || !tangent(v, pu)
                || !clear_in(Kind::Bound, world, None, pu, pv)
            {
                continue;
            }
            g[v] = through;
            heap.push((key(through + pv.dist(b)), v));
        }
    }
    cap
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;
    use crate::world::{Depot, Rules, Sensor, WorldParts};

    fn world(sensors: &[(f64, f64)], depots: &[(f64, f64)]) -> World {
        built(&[], 0.02, sensors, depots)
    }

    /// A world of campus rules on `width` × 0.02 with these zones (outer
    /// rings).
    fn built(
        zones: &[Vec<Point>],
        width: f64,
        sensors: &[(f64, f64)],
        depots: &[(f64, f64)],
    ) -> World {
        World::build(WorldParts {
            sensors: Sensor::at(sensors),
            zones: zones
                .iter()
                .enumerate()
                .map(|(k, ring)| crate::world::NoFlyZone {
                    name: format!("z{k}"),
                    polygon: crate::geometry::Polygon::new(ring).unwrap(),
                })
                .collect(),
            area: crate::geometry::Area::rect(Rect {
                min_x: 0.0,
                min_y: 0.0,
                max_x: width,
                max_y: 0.02,
            }),
            rules: Rules::campus(),
            depots: depots
                .iter()
                .enumerate()
                .map(|(i, &(x, y))| Depot { name: format!("d{i}"), position: Point::new(x, y) })
                .collect(),
            name: None,
            date: None,
        })
        .unwrap()
    }

    /// The cheapest plan of the relaxation by brute force: every way to
    /// split the sensors into ordered sorties, each from its best depot.
    fn brute_force(world: &World) -> f64 {
        let r = world.rules();
        let (l, rr, rho) = (r.move_length(), r.read_range(), r.return_range());
        let moves = |len: f64| if len <= 0.0 { 0.0 } else { (len / l).ceil() };
        let pts: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
        let sortie = |seq: &[usize]| -> f64 {
            world
                .depots()
                .iter()
                .map(|d| {
                    let mut c = moves(d.position.dist(pts[seq[0]]) - rr).max(1.0);
                    for w in seq.windows(2) {
                        c += moves(pts[w[0]].dist(pts[w[1]]) - 2.0 * rr).max(1.0);
                    }
                    c + moves(pts[seq[seq.len() - 1]].dist(d.position) - rr - rho)
                })
                .fold(f64::INFINITY, f64::min)
        };
        // Every permutation, cut into consecutive sorties at every subset
        // of the gaps.
        let n = pts.len();
        let mut best = f64::INFINITY;
        let mut order: Vec<usize> = (0..n).collect();
        crate::plan::legs::permute(&mut order, 0, &mut |p| {
            for cuts in 0..(1u32 << (n - 1)) {
                let mut total = 0.0;
                let mut start = 0;
                for gap in 0..n {
                    if gap == n - 1 || cuts & (1 << gap) != 0 {
                        total += sortie(&p[start..=gap]);
                        start = gap + 1;
                    }
                }
                best = best.min(total);
            }
        });
        best
    }

    #[test]
    fn on_tiny_worlds_the_bound_is_at_most_the_relaxation_optimum() {
        type Layout<'a> = (&'a [(f64, f64)], &'a [(f64, f64)]);
        let layouts: [Layout; 4] = [
            (&[(0.005, 0.005)], &[(0.001, 0.001)]),
            (&[(0.005, 0.005), (0.006, 0.005), (0.015, 0.015)], &[(0.004, 0.004), (0.016, 0.016)]),
            (
                &[(0.002, 0.003), (0.003, 0.002), (0.010, 0.010), (0.011, 0.012), (0.018, 0.002)],
                &[(0.001, 0.001), (0.012, 0.011)],
            ),
            (
                &[
                    (0.0101, 0.01),
                    (0.0104, 0.0101),
                    (0.0107, 0.0099),
                    (0.011, 0.01),
                    (0.0113, 0.0102),
                ],
                &[(0.0095, 0.0095)],
            ),
        ];
        for (sensors, depots) in layouts {
            let w = world(sensors, depots);
            let read: Vec<usize> = (0..sensors.len()).collect();
            let costs = Costs::new(&w);
            let b = lower_bound(&w, &costs, &read) as f64;
            let opt = brute_force(&w);
            assert!(b <= opt + 1e-9, "bound {b} > optimum {opt} for {sensors:?}");
            assert!(b >= 0.5 * opt, "bound {b} is far below the optimum {opt}: {sensors:?}");
        }
    }

    #[test]
    fn the_bound_never_exceeds_a_planned_day() {
        let w = world(
            &[
                (0.002, 0.003),
                (0.004, 0.002),
                (0.010, 0.010),
                (0.011, 0.012),
                (0.018, 0.002),
                (0.017, 0.017),
            ],
            &[(0.001, 0.001), (0.012, 0.011)],
        );
        let plan = crate::fleet::plan_fleet(
            &w,
            &crate::fleet::FleetConfig { seed: 1, effort: crate::plan::Effort::Fast },
            &|_, _| {},
        )
        .unwrap();
        assert!(plan.unreachable.is_empty());
        assert!(plan.lower_bound.unwrap() <= plan.total_moves());
        // Every sortie is at least the floor of each of its reads and of
        // each pair of them.
        let pos = |i: usize| w.sensors()[i].position;
        for s in &plan.sorties {
            let d = w.depots()[s.depot].position;
            let n = s.flight.moves().len();
            let reads = s.flight.read_order();
            for &a in &reads {
                assert!(sortie_floor(&w, pos(a)) <= n);
                for &b in &reads {
                    assert!(pair_floor(&w, d, pos(a), pos(b)) <= n, "{a} {b}: {n} moves");
                }
            }
        }
    }

    #[test]
    fn the_move_floors_count_whole_moves_out_and_back() {
        let w = world(&[(0.0248, 0.002)], &[(0.002, 0.002)]);
        let d = w.depots()[0].position;
        // 0.0228 away: (0.0228 - 0.0002) / 0.0003 = 75.3, so 76 moves out,
        // and (0.0228 - 0.0005) / 0.0003 = 74.3, so 75 back: one too many.
        let far = Point::new(0.0248, 0.002);
        assert_eq!(sortie_floor(&w, far), 151);
        // With a sensor at the depot read on the way out or home: one more
        // move out, or 75 across and none home.
        assert_eq!((pair_floor(&w, d, d, far), pair_floor(&w, d, far, d)), (151, 151));
        // A sensor at the depot still takes a move. Two sensors 0.003 to
        // each side of it: 0.0028 out, 0.0056 across and 0.0025 back, so
        // 10 + 19 + 9 moves, in either order.
        assert_eq!(sortie_floor(&w, d), 1);
        let w = world(&[(0.013, 0.01), (0.007, 0.01)], &[(0.01, 0.01)]);
        let (d, a, b) = (Point::new(0.01, 0.01), w.sensors()[0].position, w.sensors()[1].position);
        assert_eq!((pair_floor(&w, d, a, b), pair_floor(&w, d, b, a)), (38, 38));
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point> {
        vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)]
    }

    /// A world of campus rules on 0.03 × 0.02 with these zones.
    fn walled(zones: &[Vec<Point>], sensors: &[(f64, f64)], depots: &[(f64, f64)]) -> World {
        built(zones, 0.03, sensors, depots)
    }

    /// A sensor 0.0222 from its depot (straight floor 74 + 73 = 147) behind
    /// a wall across the line: round the wall's ends the way is longer than
    /// 75.67 moves each way, so no sortie of 150 reads it, and the plan
    /// says so without flying. Nearer, behind a shorter wall, the floor
    /// counts the detour, and the sortie that reads the sensor flies at
    /// least that.
    #[test]
    fn a_wall_between_depot_and_sensor_counts_in_the_floor_and_proves_it_out_of_reach() {
        let depot = [(0.002, 0.01)];
        let sensor = [(0.0242, 0.01)];
        let long = walled(&[rect(0.0131, 0.006, 0.0133, 0.014)], &sensor, &depot);
        let p = long.sensors()[0].position;
        assert_eq!(sortie_floor(&long, p), 147);
        let around = sortie_floor_around(&long, &ConvexCorners::new(&long), p);
        assert!(around.is_some_and(|n| n > 150), "{around:?}");
        let cfg = crate::fleet::FleetConfig { seed: 1, effort: crate::plan::Effort::Default };
        let plan = crate::fleet::plan_fleet(&long, &cfg, &|_, _| {}).unwrap();
        assert!(plan.sorties.is_empty());
        assert_eq!(plan.unreachable.len(), 1);
        assert!(plan.unreachable[0].1.starts_with("every way round the no-fly zones"));

        // A sensor 0.0212 away (70 + 69 moves straight) behind a wall of
        // 0.002 each side of the line: round it 0.021578, so 72 + 71.
        let sensor = [(0.0232, 0.01)];
        let short = walled(&[rect(0.0125, 0.008, 0.0127, 0.012)], &sensor, &depot);
        let (d, p) = (short.depots()[0].position, short.sensors()[0].position);
        let corners = ConvexCorners::new(&short);
        assert_eq!(sortie_floor(&short, p), 139);
        assert_eq!(depot_floor_around(&short, &corners, d, p, 20), 143);
        // Not searched this far from the limit, and within it anyway.
        assert_eq!(depot_floor_around(&short, &corners, d, p, AROUND_SPARE), 139);
        assert_eq!(sortie_floor_around(&short, &corners, p), None);
        let plan = crate::fleet::plan_fleet(&short, &cfg, &|_, _| {}).unwrap();
        assert_eq!(plan.sorties.len(), 1);
        assert!(plan.sorties[0].flight.moves().len() >= 143);
    }

    /// The search's shortest ways agree with the single-flight planner's
    /// exact bound distances (all pairs of exact corners on a small world)
    /// between random free points, round blocks, a U and a wall.
    #[test]
    fn the_way_round_the_zones_is_the_bound_graphs_shortest_way() {
        use crate::plan::graph::Geodesic;
        let zones = vec![
            rect(0.004, 0.004, 0.008, 0.009),
            rect(0.012, 0.002, 0.0125, 0.016),
            // A U open to the west.
            vec![
                Point::new(0.017, 0.008),
                Point::new(0.024, 0.008),
                Point::new(0.024, 0.016),
                Point::new(0.017, 0.016),
                Point::new(0.017, 0.015),
                Point::new(0.023, 0.015),
                Point::new(0.023, 0.009),
                Point::new(0.017, 0.009),
            ],
        ];
        let w = walled(&zones, &[(0.001, 0.001)], &[(0.001, 0.002)]);
        let corners = ConvexCorners::new(&w);
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut checked = 0;
        let mut longer = 0;
        while checked < 60 {
            let a = Point::new(rng.gen_range(0.0..0.03), rng.gen_range(0.0..0.02));
            let b = Point::new(rng.gen_range(0.0..0.03), rng.gen_range(0.0..0.02));
            if !w.position_is_free(a) || !w.position_is_free(b) {
                continue;
            }
            let exact = Geodesic::new(Kind::Bound, &w, &[a, b]).between(0, 1);
            let ours = shortest_around(&w, &corners, a, b, 1.0);
            assert!((ours - exact).abs() < 1e-9, "{a:?} {b:?}: {ours} against {exact}");
            // Capped below the way: the cap.
            assert_eq!(shortest_around(&w, &corners, a, b, 0.999 * exact), 0.999 * exact);
            checked += 1;
            longer += usize::from(exact > a.dist(b) + 1e-9);
        }
        assert!(longer > 10, "only {longer} ways bent");
    }

    /// Inside a U's mouth a point sees its whole neighbourhood until the
    /// neighbourhood reaches past the U's far wall.
    #[test]
    fn a_point_sees_around_it_unless_a_zone_can_hide_a_free_spot() {
        let u = vec![
            Point::new(0.010, 0.008),
            Point::new(0.014, 0.008),
            Point::new(0.014, 0.012),
            Point::new(0.010, 0.012),
            Point::new(0.010, 0.0115),
            Point::new(0.0135, 0.0115),
            Point::new(0.0135, 0.0085),
            Point::new(0.010, 0.0085),
        ];
        let w = walled(&[u], &[(0.001, 0.001)], &[(0.001, 0.002)]);
        let c = Point::new(0.012, 0.010);
        // The inner walls are 0.0015 away, the outer ones 0.002.
        assert!(sees_around(&w, c, 0.0019));
        assert!(!sees_around(&w, c, 0.0021));
        // Inside the zone: nothing.
        assert!(!sees_around(&w, Point::new(0.0138, 0.010), 0.0001));
    }
}
