//! What the campus bounds share: the fewest whole moves each leg of a
//! flight can have on its own ([`LegMins`], steps 1–4 of the argument in
//! `plan::bound`), the move count of a length, and the permutations that
//! solve their small cases exactly.
//!
//! `plan::bound` (the pairwise relaxation) and `plan::coupled` (the
//! shared-read-point bound) both build on these; neither imports the
//! other's internals. Pure computation, no I/O.

use super::graph::{Geodesic, Kind};
use crate::geometry::{point_segment_dist, Point};
use crate::world::{Rules, World};

/// The fewest moves each leg of a flight can have, one leg at a time (steps
/// 1–4 of the module docs), for the start and `sensors` (indices into
/// `world`): `first[k]` from the start to a read of `sensors[k]`, `back[k]`
/// from a read of it to the end (within the return range of the start) and
/// `leg[k][l]` between reads of `sensors[k]` and `sensors[l]`.
#[derive(Clone, Debug)]
pub struct LegMins {
    /// First leg: at least one move (a read needs a move).
    pub first: Vec<u32>,
    /// Way back: possibly zero moves.
    pub back: Vec<u32>,
    /// Between two reads: at least one move.
    pub leg: Vec<Vec<u32>>,
}

/// The per-leg minima of the relaxation (see [`LegMins`]).
#[allow(clippy::needless_range_loop)] // a matrix filled by index
pub fn leg_mins(world: &World, start: Point, sensors: &[usize]) -> LegMins {
    let n = sensors.len();
    let mut targets: Vec<Point> = sensors.iter().map(|&i| world.sensors()[i].position).collect();
    targets.push(start);
    let geo = Geodesic::new(Kind::Bound, world, &targets);
    let rules = world.rules();
    let (read_range, return_range) = (rules.read_range(), rules.return_range());
    let disk_clear = |p: Point, radius: f64| {
        world.zones().iter().all(|z| {
            !z.polygon.contains_closed(p)
                // A small margin for the rounding of the float distance.
                && z.polygon.edges().all(|(a, b)| point_segment_dist(p, a, b) > radius * (1.0 + 1e-9) + 1e-12)
        })
    };
    let clear: Vec<bool> = targets
        .iter()
        .enumerate()
        .map(|(i, &p)| disk_clear(p, if i == n { return_range } else { read_range }))
        .collect();
    let dist = |a: usize, b: usize| {
        let straight = targets[a].dist(targets[b]);
        // An infinite graph distance (targets the relaxed graph cannot
        // connect, e.g. a start sealed in a courtyard) falls back to the
        // straight one, which is always a valid lower bound.
        let round = geo.between(a, b);
        if clear[a] && clear[b] && round.is_finite() {
            round.max(straight)
        } else {
            straight
        }
    };
    let moves = |len: f64| move_count(rules, len);
    let mut leg = vec![vec![0u32; n]; n];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                leg[i][j] = moves(dist(i, j) - 2.0 * read_range).max(1);
            }
        }
    }
    // The start is exact: a first leg of D needs ⌈(D − r)/L⌉ moves (step 3).
    let first = (0..n).map(|i| moves(dist(n, i) - read_range).max(1)).collect();
    let back = (0..n).map(|i| moves(dist(i, n) - read_range - return_range)).collect();
    LegMins { first, back, leg }
}

/// The fewest whole moves of length `L` that span `len`: `⌈len / L⌉`, with
/// the quotient rounded down a hair first so that float error can only
/// lower it; 0 for `len ≤ 0`.
pub fn move_count(rules: &Rules, len: f64) -> u32 {
    if len <= 0.0 {
        0
    } else {
        (len / rules.move_length() * (1.0 - 1e-12) - 1e-9).ceil().max(0.0) as u32
    }
}

/// Calls `f` on every permutation of `v[k..]` (after `v[..k]`), in place
/// by swaps (`v` is restored afterwards). The small exact cases of
/// the bounds: `plan::bound`, `plan::coupled` and the fleet bound's tests.
pub(crate) fn permute(v: &mut Vec<usize>, k: usize, f: &mut impl FnMut(&[usize])) {
    if k == v.len() {
        f(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permute(v, k + 1, f);
        v.swap(k, i);
    }
}
