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

use super::costs::Costs;
use crate::geometry::Point;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;
    use crate::world::{Depot, Rules, Sensor, WorldParts};

    fn world(sensors: &[(f64, f64)], depots: &[(f64, f64)]) -> World {
        World::build(WorldParts {
            sensors: Sensor::at(sensors),
            zones: vec![],
            area: crate::geometry::Area::rect(Rect {
                min_x: 0.0,
                min_y: 0.0,
                max_x: 0.02,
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
}
