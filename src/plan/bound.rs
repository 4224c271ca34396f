//! A proven lower bound on the number of moves of any legal flight that
//! reads every sensor of a world and returns.
//!
//! # The argument
//!
//! Let `L` be the move length, `r` the read range and `ρ` the return range
//! (0.0003, 0.0002 and 0.0003 on the campus). Take any legal flight. It reads the sensors
//! in some order `a₁ … aₘ` at positions `p₁ … pₘ`, strictly within `r` of
//! the sensor read, after moves `t₁ < … < tₘ` (one read per move, and at
//! least one move before the first read), and ends at `e`, strictly within
//! `ρ` of the start `s`.
//!
//! 1. The path between `pᵢ` and `pᵢ₊₁` is made of `tᵢ₊₁ − tᵢ ≥ 1` moves and
//!    is at least as long as the obstacle-avoiding distance `G(pᵢ, pᵢ₊₁)`,
//!    which is at least the straight distance.
//! 2. If the closed disk of radius `r` around `a` touches no zone, the
//!    segment `a → p` for any `p` in it is free, so `G(a, p) < r`, and by the
//!    triangle inequality for `G`, `G(pᵢ, pᵢ₊₁) > G(aᵢ, aᵢ₊₁) − 2r`. If the
//!    disk does touch a zone (near a building part of the disk can be out of
//!    straight sight of the sensor), only the straight distance is used:
//!    `|pᵢ − pᵢ₊₁| > |aᵢ − aᵢ₊₁| − 2r`, which needs no visibility.
//! 3. So that leg has at least `max(1, ⌈(D − 2r)/L⌉)` moves, with `D` the
//!    distance of step 2. Likewise the first leg (from `s` itself) has at
//!    least `max(1, ⌈(D − r)/L⌉)` moves and the way back at least
//!    `max(0, ⌈(D − r − ρ)/L⌉)`; when `ρ ≥ L` (the campus: `ρ = L`) the
//!    first is at least one more than the second for every `D`, so the cost
//!    is symmetric (the way-back cost at both ends) plus a constant 1; when
//!    `ρ < L` the constant is 0.
//! 4. `G` is computed on a visibility graph of the exact zone corners in
//!    which a segment counts as blocked only if it provably passes through a
//!    zone's interior; this can only make `G` smaller, so every `D` is a
//!    lower bound of the true distance.
//! 5. The flight's moves are at least the sum over its tour of these
//!    integer costs, hence at least the cheapest such tour, and at least any
//!    lower bound of that: the Held–Karp 1-tree bound (subgradient
//!    optimisation) is one. Costs are integers, so its ceiling is too.
//!
//! The bound is tested against every flight the planner produces and
//! against a brute-force optimum on tiny worlds. It forgets that the read
//! point ending one leg starts the next: `plan::coupled` proves a stronger
//! bound from exactly that ([`strongest`] takes the larger of the two).

use super::coupled;
use super::legs::{leg_mins, permute, LegMins};
use super::memo;
use crate::geometry::Point;
use crate::world::{Rules, World};

/// Integer leg costs of the relaxation: `cost[i][j]` for nodes where node 0
/// is the start and node `k + 1` is sensor `sensors[k]`. Costs at node 0
/// are the "way back" costs; add [`first_leg_extra`] to any tour cost (see
/// step 3).
pub fn leg_costs(world: &World, start: Point, sensors: &[usize]) -> Vec<Vec<u32>> {
    costs_of(&leg_mins(world, start, sensors))
}

/// [`leg_costs`] from the per-leg minima.
#[allow(clippy::needless_range_loop)] // a matrix filled by index
pub fn costs_of(m: &LegMins) -> Vec<Vec<u32>> {
    let n = m.back.len();
    let mut cost = vec![vec![0u32; n + 1]; n + 1];
    for i in 1..=n {
        cost[0][i] = m.back[i - 1];
        cost[i][0] = m.back[i - 1];
        for j in 1..=n {
            cost[i][j] = m.leg[i - 1][j - 1];
        }
    }
    cost
}

/// The Held–Karp 1-tree bound (node 0 special) on the cheapest tour of a
/// symmetric cost matrix, improved by subgradient optimisation.
pub fn held_karp(cost: &[Vec<u32>]) -> f64 {
    let n = cost.len();
    if n <= 1 {
        return 0.0;
    }
    if n == 2 {
        return 2.0 * f64::from(cost[0][1]);
    }
    let mut pi = vec![0.0f64; n];
    let mut best = f64::NEG_INFINITY;
    let mut step = 1.0;
    let mut stall = 0;
    let mut degree = vec![0i32; n];
    for _ in 0..3000 {
        let value = one_tree(cost, &pi, &mut degree);
        if value > best + 1e-9 {
            best = value;
            stall = 0;
        } else {
            stall += 1;
            if stall >= 20 {
                step *= 0.7;
                stall = 0;
            }
        }
        let norm: i32 = degree.iter().map(|d| (d - 2) * (d - 2)).sum();
        if norm == 0 || step < 1e-4 {
            break;
        }
        for i in 0..n {
            pi[i] += step * f64::from(degree[i] - 2);
        }
    }
    best
}

/// The weight of a minimum 1-tree under penalties `pi`, minus `2 Σ pi`;
/// fills `degree`.
fn one_tree(cost: &[Vec<u32>], pi: &[f64], degree: &mut [i32]) -> f64 {
    let n = cost.len();
    let w = |i: usize, j: usize| f64::from(cost[i][j]) + pi[i] + pi[j];
    degree.iter_mut().for_each(|d| *d = 0);
    // Prim's algorithm on nodes 1..n.
    let mut in_tree = vec![false; n];
    let mut key = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    key[1] = 0.0;
    let mut total = 0.0;
    for _ in 1..n {
        let mut u = usize::MAX;
        for v in 1..n {
            if !in_tree[v] && (u == usize::MAX || key[v] < key[u]) {
                u = v;
            }
        }
        in_tree[u] = true;
        if parent[u] != usize::MAX {
            total += key[u];
            degree[u] += 1;
            degree[parent[u]] += 1;
        }
        for v in 1..n {
            if !in_tree[v] {
                let c = w(u, v);
                if c < key[v] {
                    key[v] = c;
                    parent[v] = u;
                }
            }
        }
    }
    // The two cheapest edges at node 0.
    let mut e: Vec<(f64, usize)> = (1..n).map(|v| (w(0, v), v)).collect();
    e.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(c, v) in e.iter().take(2) {
        total += c;
        degree[0] += 1;
        degree[v] += 1;
    }
    total - 2.0 * pi.iter().sum::<f64>()
}

/// How many moves the first leg (from the start) has at least beyond the
/// way-back cost of the same distance: 1 when `ρ ≥ L` (step 3).
pub fn first_leg_extra(rules: &Rules) -> usize {
    usize::from(rules.return_range() >= rules.move_length())
}

/// The lower bound on the moves of a flight from `start` reading (at
/// least) the given sensors of `world` (see the module docs for the
/// argument). With no sensors the bound is 1: a flight has a move.
pub fn lower_bound(world: &World, start: Point, sensors: &[usize]) -> usize {
    if sensors.is_empty() {
        return 1;
    }
    pairwise_bound(world.rules(), &leg_mins(world, start, sensors))
}

/// [`lower_bound`] from the per-leg minima (non-empty).
pub fn pairwise_bound(rules: &Rules, mins: &LegMins) -> usize {
    let extra = first_leg_extra(rules);
    let cost = costs_of(mins);
    if cost.len() <= BRUTE_FORCE_NODES {
        // Small enough to find the cheapest tour itself.
        return (brute_force_tour(&cost) as usize + extra).max(1);
    }
    let hk = held_karp(&cost);
    // Costs are integers: the cheapest tour is at least the ceiling.
    ((hk - 1e-6).ceil().max(0.0) as usize + extra).max(1)
}

/// Which lower bound to compute.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Strength {
    /// The pairwise relaxation ([`lower_bound`]): milliseconds.
    #[default]
    Pairwise,
    /// The stronger of that and the shared-read-point bound
    /// ([`strongest`]): a few tenths of a second for a campus day.
    Strong,
}

/// The stronger of the pairwise bound ([`lower_bound`]) and the
/// shared-read-point bound (`plan::coupled`, up to its
/// [`coupled::MAX_SENSORS`] sensors). Both are
/// proofs, so their maximum is one too. Remembered per process
/// (`plan::memo`): the same inputs again cost a look-up, and give
/// [`strongest_uncached`]'s value.
pub fn strongest(world: &World, start: Point, sensors: &[usize]) -> usize {
    if sensors.is_empty() {
        return 1;
    }
    memo::remembered(world, start, sensors, || strongest_uncached(world, start, sensors))
}

/// [`strongest`] computed afresh, without the memo.
pub fn strongest_uncached(world: &World, start: Point, sensors: &[usize]) -> usize {
    if sensors.is_empty() {
        return 1;
    }
    let mins = leg_mins(world, start, sensors);
    let pairwise = pairwise_bound(world.rules(), &mins);
    coupled::lower_bound(world, start, sensors, &mins).map_or(pairwise, |s| s.max(pairwise))
}

/// Up to this many nodes (start included) the relaxation is solved exactly.
pub const BRUTE_FORCE_NODES: usize = 8;

/// The cheapest tour of the relaxation by brute force (tiny worlds only;
/// used by the tests to check `held_karp`).
pub fn brute_force_tour(cost: &[Vec<u32>]) -> u32 {
    let n = cost.len();
    let mut rest: Vec<usize> = (1..n).collect();
    let mut best = u32::MAX;
    permute(&mut rest, 0, &mut |p| {
        let mut c = 0u32;
        let mut prev = 0;
        for &x in p.iter() {
            c = c.saturating_add(cost[prev][x]);
            prev = x;
        }
        c = c.saturating_add(cost[prev][0]);
        best = best.min(c);
    });
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Polygon;
    use crate::plan::{plan, Effort, PlanConfig};
    use crate::world::{NoFlyZone, Sensor, CONFINEMENT};

    fn tiny_world(points: &[(f64, f64)], wall: bool) -> World {
        let sensors = Sensor::at(points);
        let zones = if wall {
            let w = Polygon::new(&[
                Point::new(-3.1890, 55.9436),
                Point::new(-3.1888, 55.9436),
                Point::new(-3.1888, 55.9452),
                Point::new(-3.1890, 55.9452),
            ])
            .unwrap();
            vec![NoFlyZone { name: "wall".into(), polygon: w }]
        } else {
            vec![]
        };
        World::new(sensors, zones, CONFINEMENT).unwrap()
    }

    #[test]
    fn on_tiny_worlds_the_bound_is_the_relaxations_optimum_and_below_the_flight() {
        let start = Point::new(-3.1900, 55.9444);
        let layouts: [&[(f64, f64)]; 3] = [
            &[(-3.1880, 55.9444)],
            &[(-3.1880, 55.9440), (-3.1870, 55.9450), (-3.1910, 55.9430)],
            &[
                (-3.1880, 55.9440),
                (-3.1870, 55.9450),
                (-3.1910, 55.9430),
                (-3.1895, 55.9445),
                (-3.1860, 55.9435),
            ],
        ];
        for wall in [false, true] {
            for pts in layouts {
                let w = tiny_world(pts, wall);
                let all: Vec<usize> = (0..pts.len()).collect();
                let cost = leg_costs(&w, start, &all);
                let bound = lower_bound(&w, start, &all);
                assert_eq!(bound, brute_force_tour(&cost) as usize + 1);
                assert!(held_karp(&cost) <= brute_force_tour(&cost) as f64 + 1e-6);
                let p = plan(&w, start, &PlanConfig { seed: 1, effort: Effort::Default }).unwrap();
                assert_eq!(p.flight.reads(), pts.len());
                assert!(
                    bound <= p.flight.moves().len(),
                    "bound {bound} > {} moves",
                    p.flight.moves().len()
                );
            }
        }
    }

    #[test]
    fn a_wall_raises_the_bound() {
        // Going round the wall is longer than flying through it.
        let start = Point::new(-3.1900, 55.9444);
        let pts = [(-3.1878, 55.9444)];
        let open = lower_bound(&tiny_world(&pts, false), start, &[0]);
        let walled = lower_bound(&tiny_world(&pts, true), start, &[0]);
        assert!(walled > open, "{walled} vs {open}");
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn held_karp_never_exceeds_the_optimum() {
        // Random small symmetric integer matrices.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % 20) as u32 + 1
        };
        for n in 3..=8 {
            for _ in 0..20 {
                let mut c = vec![vec![0u32; n]; n];
                for i in 0..n {
                    for j in (i + 1)..n {
                        let v = next();
                        c[i][j] = v;
                        c[j][i] = v;
                    }
                }
                let hk = held_karp(&c);
                let opt = brute_force_tour(&c);
                assert!(hk <= f64::from(opt) + 1e-6, "n={n}: hk {hk} > opt {opt}");
            }
        }
    }
}
