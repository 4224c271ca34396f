//! The shared-read-point lower bound: consecutive legs share the read point
//! between them, which the pairwise bound (`plan::bound`) forgets.
//!
//! # The argument
//!
//! Take any legal flight from `s` with `K` moves that reads the sensors
//! `v₁ … vₙ` in this order at points `p₁ … pₙ`; write `v₀ = vₙ₊₁ = s`, let
//! `k₀` be the moves before the first read, `kⱼ` those between the reads of
//! `vⱼ` and `vⱼ₊₁`, and `kₙ ≥ 0` those after the last read, so that
//! `K = k₀ + … + kₙ`. With `r` the read range, `ρ` the return range and `L`
//! the move length:
//!
//! 1. `pⱼ` is within `r` of `vⱼ`; a leg of `k` moves spans at most `k·L`,
//!    so `pⱼ` is within `r + kⱼ₋₁·L` of `vⱼ₋₁` (within `k₀·L` of `s` for
//!    `j = 1`: the start is exact) and within `r + kⱼ·L` of `vⱼ₊₁` (within
//!    `ρ + kₙ·L` of `s` for `j = n`: the flight ends within `ρ` of `s`).
//!    Each `kⱼ` is also at least the obstacle-aware pairwise minimum of its
//!    leg, `P(vⱼ, vⱼ₊₁)` ([`legs::leg_mins`]).
//! 2. So for the triple `(a, b, c) = (vⱼ₋₁, vⱼ, vⱼ₊₁)` the pair
//!    `(k₁, k₂) = (kⱼ₋₁, kⱼ)` is one for which `k₁ ≥ P(a, b)`, `k₂ ≥ P(b, c)`
//!    and the closed disks `B(b, r)`, `B(a, r + k₁L)`, `B(c, r + k₂L)` (the
//!    start and end variants as in step 1) have a common point, namely `pⱼ`.
//!    The least `k₁ + k₂` over such pairs is `W(a, b, c)`, so
//!    `kⱼ₋₁ + kⱼ ≥ W(vⱼ₋₁, vⱼ, vⱼ₊₁)`. The disk test ([`disks::may_meet`])
//!    may only err towards "they meet", which only lowers `W`.
//! 3. Summing over `j = 1 … n` counts every leg twice except the first and
//!    the last: `2K ≥ P(s, v₁) + P(vₙ, s) + Σⱼ W(vⱼ₋₁, vⱼ, vⱼ₊₁)`. Writing
//!    `W = P(a, b) + P(b, c) + δ(a, b, c)` with `δ ≥ 0`, this is
//!    `K ≥ Σ_legs P + ½ Σⱼ δ(vⱼ₋₁, vⱼ, vⱼ₊₁)`: the pairwise tour cost plus
//!    half the coupling terms, a quadratic travelling-salesman objective.
//! 4. `K` is therefore at least the minimum of that objective over all read
//!    orders, and at least any lower bound of that minimum. Tiny instances
//!    are solved by enumeration; otherwise the linear relaxation below is
//!    solved: arc variables `x_ij` (in- and out-degree one at every node),
//!    triple variables `y_abc ≥ 0` tied to the arcs by
//!    `Σ_c y_abc = x_ab` and `Σ_a y_abc = x_bc`, and subtour cuts
//!    `Σ_{i∈S, j∉S} x_ij ≥ 1` added while the current solution breaks one.
//!    The read order of any flight is a feasible 0/1 point of it with the
//!    objective of step 3, so the LP optimum (with any subset of the cuts) is
//!    at most that minimum. When the model reads the same either way round
//!    but for a constant (the campus rules: [`Model::symmetric_shift`]) the
//!    same LP is written on edges instead of arcs, with the same optimum in
//!    half the rows and columns ([`lp_undirected`]). The LP solver meets
//!    each row within `1e-7`; the bound subtracts [`LP_MARGIN`] from its
//!    optimum before rounding up (moves are whole).
//!
//! The pairwise bound is a special case (drop every `δ`), so the stronger of
//! the two is reported (`plan::bound::strongest`). Pure computation, no I/O;
//! more than [`MAX_SENSORS`] sensors are left to the pairwise bound (the
//! triple count grows as `n³`).

use super::disks::{may_meet, Disk};
use super::legs::{self, LegMins};
use crate::geometry::Point;
use crate::world::World;
use microlp::{ComparisonOp, OptimizationDirection, Problem, Variable};

/// Above this many sensors the shared-point bound is not computed.
pub const MAX_SENSORS: usize = 60;
/// Up to this many sensors the orders are enumerated (the exact minimum).
pub const ENUMERATE_SENSORS: usize = 7;
/// Subtracted from the LP optimum before the ceiling (solver tolerance).
pub const LP_MARGIN: f64 = 1e-3;
/// The coupling the bound's LP uses.
pub const COUPLING: Coupling = Coupling::Split;
/// The neighbours on each side of a sensor whose triples keep their
/// coupling in the LP (the rest are pooled at no cost).
pub const NEIGHBOURS: usize = 10;
/// At most this many rounds of subtour cuts (each round adds every violated
/// cut found; stopping early only weakens the bound).
const CUT_ROUNDS: usize = 60;

/// The quadratic-TSP instance of step 3: node 0 is the start, node `k + 1`
/// the `k`-th sensor.
#[derive(Clone, Debug)]
pub struct Model {
    /// Sensors.
    pub n: usize,
    /// `p[i][j]`: the pairwise minimum of the leg from node `i` to node `j`.
    pub p: Vec<Vec<u32>>,
    /// `delta[(a·(n+1) + b)·(n+1) + c]`: the coupling term of the triple.
    pub delta: Vec<u32>,
}

impl Model {
    fn nodes(&self) -> usize {
        self.n + 1
    }

    /// The coupling term of `(a, b, c)`.
    pub fn delta(&self, a: usize, b: usize, c: usize) -> u32 {
        let m = self.nodes();
        self.delta[(a * m + b) * m + c]
    }

    /// The triples a tour can use: centre `b` a sensor, `a ≠ b ≠ c`, and
    /// `a ≠ c` unless the start is the only other node.
    fn triples(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let m = self.nodes();
        (1..m).flat_map(move |b| {
            (0..m)
                .flat_map(move |a| (0..m).map(move |c| (a, b, c)))
                .filter(move |&(a, _, c)| a != b && c != b && (a != c || m == 2))
        })
    }

    /// `Some(c)` when the model is the same read either way round but for
    /// a constant: every leg between sensors costs the same both ways,
    /// every first leg `c` more than the way back from that sensor, and
    /// every triple's coupling is that of its reverse (the campus rules,
    /// `ρ = L`, give `c = 1`: a disk `kL` round the start seen `k` moves
    /// after it is the disk `ρ + (k − 1)L` seen `k − 1` moves before it).
    /// Then a tour and its reverse cost the same up to `c`, and the LP can
    /// be written on edges ([`lp_undirected`]).
    fn symmetric_shift(&self) -> Option<u32> {
        let m = self.nodes();
        let c = self.p[0].get(1)?.checked_sub(self.p[1][0])?;
        let legs = (1..m).all(|i| {
            self.p[0][i].checked_sub(self.p[i][0]) == Some(c)
                && (1..m).all(|j| self.p[i][j] == self.p[j][i])
        });
        let triples = self.triples().all(|(a, b, c)| self.delta(a, b, c) == self.delta(c, b, a));
        (legs && triples).then_some(c)
    }

    /// Twice the objective of step 3 for a read order (node numbers).
    pub fn twice_cost(&self, order: &[usize]) -> u64 {
        let mut prev = 0;
        let mut total = 0u64;
        for (j, &b) in order.iter().enumerate() {
            let next = order.get(j + 1).copied().unwrap_or(0);
            total += 2 * u64::from(self.p[prev][b]) + u64::from(self.delta(prev, b, next));
            prev = b;
        }
        total + 2 * u64::from(self.p[prev][0])
    }

    /// The least moves of a flight along a read order (node numbers) by
    /// step 2 alone: the pairwise minima plus the fewest extra moves
    /// `e_j ≥ 0` on the legs with `e_{j−1} + e_j ≥ δ_j` at every read (a
    /// dynamic programme over the extra moves of the leg in).
    pub fn chain_cost(&self, order: &[usize]) -> u64 {
        let top = self.delta.iter().copied().max().unwrap_or(0) as usize;
        // best[e]: the least extras so far with `e` on the leg into `b`.
        let mut best: Vec<u64> = (0..=top as u64).collect();
        let mut prev = 0;
        let mut pairwise = 0u64;
        for (j, &b) in order.iter().enumerate() {
            let next = order.get(j + 1).copied().unwrap_or(0);
            pairwise += u64::from(self.p[prev][b]);
            let d = self.delta(prev, b, next) as usize;
            // suffix[e]: the least of best[e..].
            let mut suffix = best.clone();
            for e in (0..top).rev() {
                suffix[e] = suffix[e].min(suffix[e + 1]);
            }
            let out: Vec<u64> =
                (0..=top).map(|e_out| suffix[d.saturating_sub(e_out)] + e_out as u64).collect();
            best = out;
            prev = b;
        }
        pairwise + u64::from(self.p[prev][0]) + best.iter().copied().min().unwrap_or(0)
    }
}

/// The triple costs of step 2 for `sensors` of `world` flown from `start`.
#[allow(clippy::needless_range_loop)] // matrices by index
pub fn model(world: &World, start: Point, sensors: &[usize], mins: &LegMins) -> Model {
    let n = sensors.len();
    let m = n + 1;
    let rules = world.rules();
    let (r, rho, l) = (rules.read_range(), rules.return_range(), rules.move_length());
    let pos =
        |node: usize| if node == 0 { start } else { world.sensors()[sensors[node - 1]].position };
    let mut p = vec![vec![0u32; m]; m];
    for i in 1..m {
        p[0][i] = mins.first[i - 1];
        p[i][0] = mins.back[i - 1];
        for j in 1..m {
            p[i][j] = mins.leg[i - 1][j - 1];
        }
    }
    // The disk a read point must lie in, seen from the node before (`k`
    // moves earlier) or after it (`k` moves later).
    let before = |a: usize, k: u32| {
        if a == 0 {
            Disk::new(start, l * f64::from(k))
        } else {
            Disk::new(pos(a), r + l * f64::from(k))
        }
    };
    let after = |c: usize, k: u32| {
        let base = if c == 0 { rho } else { r };
        Disk::new(pos(c), base + l * f64::from(k))
    };
    // Beyond this many moves a disk around the neighbour covers the whole
    // read disk of `b`, so more moves cannot help.
    let cover = |from: usize, b: usize| legs::move_count(rules, pos(from).dist(pos(b)) + r) + 1;
    let mut delta = vec![0u32; m * m * m];
    let model = Model { n, p, delta: Vec::new() };
    for (a, b, c) in model.triples() {
        let (p1, p2) = (model.p[a][b], model.p[b][c]);
        let (m1, m2) = (cover(a, b).max(p1), cover(c, b).max(p2));
        let centre = Disk::new(pos(b), r);
        let mut w = m1 + m2; // always feasible: the read disk inside both
        'total: for total in p1 + p2..m1 + m2 {
            for k1 in p1..=(total - p2).min(m1) {
                let k2 = total - k1;
                if k2 <= m2 && may_meet(&[centre, before(a, k1), after(c, k2)]) {
                    w = total;
                    break 'total;
                }
            }
        }
        delta[(a * m + b) * m + c] = w - p1 - p2;
    }
    Model { delta, ..model }
}

/// The least objective over all read orders (small `n` only): twice the
/// halved objective of step 3, or the moves of [`Model::chain_cost`].
pub fn enumerate(model: &Model, coupling: Coupling) -> u64 {
    let mut rest: Vec<usize> = (1..=model.n).collect();
    let mut best = u64::MAX;
    legs::permute(&mut rest, 0, &mut |o| {
        let c = match coupling {
            Coupling::Halved => model.twice_cost(o),
            Coupling::Split => model.chain_cost(o),
        };
        best = best.min(c);
    });
    best
}

/// How the coupling terms enter the linear relaxation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    /// Half of each `δ` (step 3 as written).
    Halved,
    /// Each arc carries its extra moves `e_ab ≥ 0` beyond `P(a, b)`, and a
    /// triple in use needs `e_ab + e_bc ≥ δ(a, b, c)` (step 2 itself): see
    /// [`lp_relaxation`].
    Split,
}

/// The optimum of the linear relaxation of step 4 (the objective of step 3,
/// not doubled), or `None` if the solver fails.
///
/// With [`Coupling::Split`] the objective is `Σ P·x + Σ e` and each triple
/// splits its `δ·y_abc` into a share `u_abc ∈ [0, δ·y_abc]` taken from the arc
/// in and the rest from the arc out, each arc's shares summing to at most its
/// `e` (`Σ_c u_abc ≤ e_ab`, `Σ_a (δ·y_abc − u_abc) ≤ e_bc`). A flight's order
/// with `e` its legs' extra moves is feasible (`u = min(e_ab, δ)`; one triple
/// uses each arc at each end), so this is a relaxation too, and it is at
/// least the halved one (every `e_ab` is at least both of its sums).
///
/// The LP is written without `u`: a costly triple has two variables,
/// `y′_abc` whose `δ` is charged to the arc in and `y″_abc` charged to the
/// arc out (`Σ_c δ·y′_abc ≤ e_ab`, `Σ_a δ·y″_abc ≤ e_bc`), both counting
/// in the triple's transport rows. That is the same polytope under
/// `y = y′ + y″`, `u = δ·y′` (so `0 ≤ u ≤ δ·y` is `y′, y″ ≥ 0`), with one
/// row fewer per costly triple: the same optimum, found faster.
///
/// The subtour cuts start from the single-linkage clusters of the leg
/// costs (one cut per cluster, no solve needed), then those the LP of the
/// pairwise tour still breaks, then those this LP breaks, until none is
/// left: the separation is exact (a minimum cut from the start to every
/// sensor), so the optimum does not depend on where the cuts start.
pub fn lp_relaxation(model: &Model, coupling: Coupling, neighbours: usize) -> Option<f64> {
    lp_from(model, coupling, neighbours, cluster_cuts(model))
}

/// [`lp_relaxation`] with the subtour cuts starting from `first`.
fn lp_from(
    model: &Model,
    coupling: Coupling,
    neighbours: usize,
    first: Vec<Vec<bool>>,
) -> Option<f64> {
    if coupling == Coupling::Split {
        if let Some(shift) = model.symmetric_shift() {
            let seen = tour_cuts(model, first, true);
            return lp_undirected(model, neighbours, seen).map(|v| v + f64::from(shift));
        }
    }
    lp_directed(model, coupling, neighbours, first)
}

/// [`lp_from`] on the directed model (arcs both ways).
fn lp_directed(
    model: &Model,
    coupling: Coupling,
    neighbours: usize,
    first: Vec<Vec<bool>>,
) -> Option<f64> {
    let m = model.nodes();
    let split = coupling == Coupling::Split;
    let mut pb = Problem::new(OptimizationDirection::Minimize);
    let mut x: Vec<Vec<Option<Variable>>> = vec![vec![None; m]; m];
    let mut e: Vec<Vec<Option<Variable>>> = vec![vec![None; m]; m];
    for i in 0..m {
        for j in 0..m {
            if i != j {
                x[i][j] = Some(pb.add_var(f64::from(model.p[i][j]), (0.0, 1.0)));
                if split {
                    e[i][j] = Some(pb.add_var(1.0, (0.0, f64::INFINITY)));
                }
            }
        }
    }
    let arc = |i: usize, j: usize| x[i][j].expect("an arc");
    for i in 0..m {
        let out: Vec<(Variable, f64)> =
            (0..m).filter(|&j| j != i).map(|j| (arc(i, j), 1.0)).collect();
        pb.add_constraint(out, ComparisonOp::Eq, 1.0);
        let inc: Vec<(Variable, f64)> =
            (0..m).filter(|&j| j != i).map(|j| (arc(j, i), 1.0)).collect();
        pb.add_constraint(inc, ComparisonOp::Eq, 1.0);
    }
    // Triple variables, centre by centre. Only the neighbours `a` (before)
    // and `c` (after) that some costly triple (`δ > 0`) at `b` involves get
    // triple variables of their own; the others are pooled into one "free"
    // neighbour on each side whose triples all cost nothing. A flight's
    // order still has a 0/1 point of the same cost (its triple at `b`, or
    // the pooled one when its `δ` is 0), so this stays a relaxation, with a
    // tenth of the variables (about 10 % of the triples have `δ > 0`).
    // The nearest `neighbours` on each side (pooling more can only lower
    // the optimum), in node order.
    let valid = |a: usize, c: usize| a != c || m == 2;
    let lists = neighbour_lists(model, neighbours);
    for (b, (ins, outs)) in lists.into_iter().enumerate().skip(1) {
        let others: Vec<usize> = (0..m).filter(|&o| o != b).collect();
        let (mut ins, mut outs) = (ins, outs);
        ins.sort_unstable();
        outs.sort_unstable();
        if ins.is_empty() {
            continue; // no coupling at this sensor
        }
        let mut in_rows: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); m];
        let mut out_rows: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); m];
        let (mut free_in, mut free_out) = (Vec::new(), Vec::new());
        // Split: the shares charged to the arc in, and those to the arc out.
        let mut share_in: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); m];
        let mut share_out: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); m];
        for &a in &ins {
            for &c in outs.iter().filter(|&&c| valid(a, c)) {
                let d = f64::from(model.delta(a, b, c));
                if split && d > 0.0 {
                    // y′ (its δ on the arc in) and y″ (on the arc out).
                    let y_in = pb.add_var(0.0, (0.0, 1.0));
                    let y_out = pb.add_var(0.0, (0.0, 1.0));
                    in_rows[a].extend([(y_in, 1.0), (y_out, 1.0)]);
                    out_rows[c].extend([(y_in, 1.0), (y_out, 1.0)]);
                    share_in[a].push((y_in, d));
                    share_out[c].push((y_out, d));
                } else {
                    let y = pb.add_var(if split { 0.0 } else { 0.5 * d }, (0.0, 1.0));
                    in_rows[a].push((y, 1.0));
                    out_rows[c].push((y, 1.0));
                }
            }
            let y = pb.add_var(0.0, (0.0, 1.0));
            in_rows[a].push((y, 1.0));
            free_out.push((y, 1.0));
        }
        for &c in &outs {
            let y = pb.add_var(0.0, (0.0, 1.0));
            free_in.push((y, 1.0));
            out_rows[c].push((y, 1.0));
        }
        let y = pb.add_var(0.0, (0.0, 1.0));
        free_in.push((y, 1.0));
        free_out.push((y, 1.0));
        for &a in &ins {
            let mut row = std::mem::take(&mut in_rows[a]);
            row.push((arc(a, b), -1.0));
            pb.add_constraint(row, ComparisonOp::Eq, 0.0);
        }
        free_in.extend(others.iter().filter(|a| !ins.contains(a)).map(|&a| (arc(a, b), -1.0)));
        pb.add_constraint(free_in, ComparisonOp::Eq, 0.0);
        for &c in &outs {
            let mut row = std::mem::take(&mut out_rows[c]);
            row.push((arc(b, c), -1.0));
            pb.add_constraint(row, ComparisonOp::Eq, 0.0);
        }
        free_out.extend(others.iter().filter(|c| !outs.contains(c)).map(|&c| (arc(b, c), -1.0)));
        pb.add_constraint(free_out, ComparisonOp::Eq, 0.0);
        if split {
            for (o, (i, j)) in
                ins.iter().map(|&a| (a, (a, b))).chain(outs.iter().map(|&c| (c, (b, c))))
            {
                let row = if i == o && j == b {
                    std::mem::take(&mut share_in[o])
                } else {
                    std::mem::take(&mut share_out[o])
                };
                if !row.is_empty() {
                    let mut row = row;
                    row.push((e[i][j].expect("an arc"), -1.0));
                    pb.add_constraint(row, ComparisonOp::Le, 0.0);
                }
            }
        }
    }
    // Start from the cuts the tour LP of the pairwise costs needs (cheap,
    // and mostly the ones needed here), then add what this LP still breaks.
    let mut seen = tour_cuts(model, first, false);
    for s in &seen {
        pb.add_constraint(cut_row(&x, s), ComparisonOp::Ge, 1.0);
    }
    let sol = pb.solve().ok()?.into_solution().ok()?;
    Some(cut_loop(sol, &x, &mut seen, 1.0)?.objective())
}

/// The split LP of [`lp_relaxation`] written on edges, for a model that is
/// the same either way round ([`Model::symmetric_shift`]; its constant is
/// left out): an edge variable `x_ij` for each pair of nodes with the way
/// back's cost, the start's first leg priced as its way back (two edges
/// at every node), and at each sensor a transport between the pairs of
/// its edges instead of from its arcs in to its arcs out: a pair `{a, c}`
/// holds both the triple `(a, b, c)` and its reverse. Listed neighbours,
/// pooling, the split shares and the cuts (`x(δ(S)) ≥ 2`) are those of the
/// arcs. Its optimum is the arcs' LP's: an arc solution gives an edge one
/// of the same cost (add each arc to its reverse, each triple to its
/// reverse), and an edge solution gives an arc one (half of every value
/// each way, the pool's pair with itself whole on both sides). Half the
/// variables and rows: the same optimum, found faster.
#[allow(clippy::needless_range_loop)] // matrices by index
fn lp_undirected(model: &Model, neighbours: usize, mut seen: Vec<Vec<bool>>) -> Option<f64> {
    let m = model.nodes();
    let mut pb = Problem::new(OptimizationDirection::Minimize);
    let x = tour_vars(&mut pb, model, true);
    let mut e: Vec<Vec<Option<Variable>>> = vec![vec![None; m]; m];
    let edge = |i: usize, j: usize| x[i][j].expect("an edge");
    let lists = neighbour_lists(model, neighbours);
    for b in 1..m {
        // The two lists differ at most in the start (its first leg costs
        // `c` more than its way back): both are listed.
        let mut near = lists[b].0.clone();
        near.extend(lists[b].1.iter().filter(|o| !lists[b].0.contains(o)));
        near.sort_unstable();
        if near.is_empty() {
            continue; // no coupling at this sensor
        }
        let mut rows: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); near.len()];
        let mut shares: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); near.len()];
        let mut pool: Vec<(Variable, f64)> = Vec::new();
        for (ia, &a) in near.iter().enumerate() {
            for (ic, &c) in near.iter().enumerate().skip(ia + 1) {
                let d = f64::from(model.delta(a, b, c));
                if d > 0.0 {
                    // Charged to the edge to `a`, or to the edge to `c`.
                    let to_a = pb.add_var(0.0, (0.0, 1.0));
                    let to_c = pb.add_var(0.0, (0.0, 1.0));
                    rows[ia].extend([(to_a, 1.0), (to_c, 1.0)]);
                    rows[ic].extend([(to_a, 1.0), (to_c, 1.0)]);
                    shares[ia].push((to_a, d));
                    shares[ic].push((to_c, d));
                } else {
                    let y = pb.add_var(0.0, (0.0, 1.0));
                    rows[ia].push((y, 1.0));
                    rows[ic].push((y, 1.0));
                }
            }
            let y = pb.add_var(0.0, (0.0, 1.0));
            rows[ia].push((y, 1.0));
            pool.push((y, 1.0));
        }
        let y = pb.add_var(0.0, (0.0, 1.0));
        pool.push((y, 2.0));
        for (ia, &a) in near.iter().enumerate() {
            let mut row = std::mem::take(&mut rows[ia]);
            row.push((edge(a, b), -1.0));
            pb.add_constraint(row, ComparisonOp::Eq, 0.0);
            let mut share = std::mem::take(&mut shares[ia]);
            if !share.is_empty() {
                let (lo, hi) = (a.min(b), a.max(b));
                let extra = *e[lo][hi].get_or_insert_with(|| pb.add_var(1.0, (0.0, f64::INFINITY)));
                share.push((extra, -1.0));
                pb.add_constraint(share, ComparisonOp::Le, 0.0);
            }
        }
        pool.extend((0..m).filter(|&o| o != b && !near.contains(&o)).map(|o| (edge(o, b), -1.0)));
        pb.add_constraint(pool, ComparisonOp::Eq, 0.0);
    }
    for s in &seen {
        pb.add_constraint(cut_row(&x, s), ComparisonOp::Ge, 2.0);
    }
    let sol = pb.solve().ok()?.into_solution().ok()?;
    Some(cut_loop(sol, &x, &mut seen, 2.0)?.objective())
}

/// Per centre `b` (index 0, the start, stays empty): the neighbours before
/// (`ins`) and after (`outs`) it that some costly triple (`δ > 0`) at `b`
/// involves, nearest first by leg cost (ties by node), at most `keep` on
/// each side.
fn neighbour_lists(model: &Model, keep: usize) -> Vec<(Vec<usize>, Vec<usize>)> {
    let m = model.nodes();
    let valid = |a: usize, c: usize| a != c || m == 2;
    let mut lists = vec![(Vec::new(), Vec::new())];
    for b in 1..m {
        let others: Vec<usize> = (0..m).filter(|&o| o != b).collect();
        let costly = |a: usize, c: usize| valid(a, c) && model.delta(a, b, c) > 0;
        let mut ins: Vec<usize> =
            others.iter().copied().filter(|&a| others.iter().any(|&c| costly(a, c))).collect();
        let mut outs: Vec<usize> =
            others.iter().copied().filter(|&c| others.iter().any(|&a| costly(a, c))).collect();
        ins.sort_by_key(|&a| (model.p[a][b], a));
        ins.truncate(keep);
        outs.sort_by_key(|&c| (model.p[b][c], c));
        outs.truncate(keep);
        lists.push((ins, outs));
    }
    lists
}

/// The arcs out of `s` (a subtour cut's left-hand side).
fn cut_row(x: &[Vec<Option<Variable>>], s: &[bool]) -> Vec<(Variable, f64)> {
    let m = x.len();
    (0..m)
        .filter(|&i| s[i])
        .flat_map(|i| (0..m).filter(|&j| !s[j]).map(move |j| (i, j)))
        .filter_map(|(i, j)| x[i][j].map(|v| (v, 1.0)))
        .collect()
}

/// Adds violated subtour cuts (not in `seen`) to a solved LP until none is
/// left or [`CUT_ROUNDS`] rounds are done: at least `need` across each, 1
/// out of a node set on arcs, 2 across it on edges (`x[i][j]` and
/// `x[j][i]` one variable).
fn cut_loop(
    mut sol: microlp::Solution,
    x: &[Vec<Option<Variable>>],
    seen: &mut Vec<Vec<bool>>,
    need: f64,
) -> Option<microlp::Solution> {
    let m = x.len();
    for _ in 0..CUT_ROUNDS {
        let val: Vec<Vec<f64>> = (0..m)
            .map(|i| (0..m).map(|j| x[i][j].map_or(0.0, |v| sol.var_value(v).max(0.0))).collect())
            .collect();
        let cuts: Vec<Vec<bool>> =
            subtour_cuts(&val, need).into_iter().filter(|s| !seen.contains(s)).collect();
        if cuts.is_empty() {
            break;
        }
        for s in cuts {
            sol = sol
                .add_constraint(cut_row(x, &s), ComparisonOp::Ge, need)
                .ok()?
                .into_solution()
                .ok()?;
            seen.push(s);
        }
    }
    Some(sol)
}

/// One subtour cut per cluster of single-linkage clustering on the leg
/// costs (`min(P_ij, P_ji)`, ties by node), as the node set `S ∋ 0` on the
/// far side of the cluster: tours cross the borders of tight clusters
/// exactly twice, so these are mostly the cuts the LPs need, found
/// without a solve. Any set is a valid cut; the loops add the rest.
fn cluster_cuts(model: &Model) -> Vec<Vec<bool>> {
    let m = model.nodes();
    let mut edges: Vec<(u32, usize, usize)> = Vec::new();
    for i in 0..m {
        for j in i + 1..m {
            edges.push((model.p[i][j].min(model.p[j][i]), i, j));
        }
    }
    edges.sort_unstable();
    let mut cluster: Vec<usize> = (0..m).collect();
    let mut cuts = Vec::new();
    for (_, i, j) in edges {
        let (ci, cj) = (cluster[i], cluster[j]);
        if ci == cj {
            continue;
        }
        cluster.iter_mut().filter(|c| **c == cj).for_each(|c| *c = ci);
        let inside: Vec<bool> = cluster.iter().map(|&c| c == ci).collect();
        let size = inside.iter().filter(|&&v| v).count();
        if size >= m - 1 {
            break; // the next merge closes the tree: no proper cut is left
        }
        // The side holding the start.
        cuts.push(if inside[0] { inside } else { inside.iter().map(|v| !v).collect() });
    }
    cuts
}

/// The subtour cuts that the LP of the pairwise tour (arcs, or edges for
/// [`lp_undirected`], and no triples) needs, starting from `cuts` (kept,
/// first).
fn tour_cuts(model: &Model, cuts: Vec<Vec<bool>>, on_edges: bool) -> Vec<Vec<bool>> {
    let mut pb = Problem::new(OptimizationDirection::Minimize);
    let x = tour_vars(&mut pb, model, on_edges);
    let need = if on_edges { 2.0 } else { 1.0 };
    for s in &cuts {
        pb.add_constraint(cut_row(&x, s), ComparisonOp::Ge, need);
    }
    let mut seen = cuts;
    if let Some(sol) = pb.solve().ok().and_then(|o| o.into_solution().ok()) {
        // Whatever this finds is valid; a failure just starts from nothing.
        let _ = cut_loop(sol, &x, &mut seen, need);
    }
    seen
}

/// The tour's variables in `pb` and their degree rows: an arc `x_ij` for
/// every ordered pair with its leg's cost, one out of and one into every
/// node; or `on_edges`, one variable for `x_ij` and `x_ji` with the way
/// back's cost ([`lp_undirected`]), two at every node.
#[allow(clippy::needless_range_loop)] // matrices by index
fn tour_vars(pb: &mut Problem, model: &Model, on_edges: bool) -> Vec<Vec<Option<Variable>>> {
    let m = model.nodes();
    let mut x: Vec<Vec<Option<Variable>>> = vec![vec![None; m]; m];
    for i in 0..m {
        for j in 0..m {
            if on_edges && i < j {
                let v = pb.add_var(f64::from(model.p[j][i]), (0.0, 1.0));
                x[i][j] = Some(v);
                x[j][i] = Some(v);
            } else if !on_edges && i != j {
                x[i][j] = Some(pb.add_var(f64::from(model.p[i][j]), (0.0, 1.0)));
            }
        }
    }
    for i in 0..m {
        let out: Vec<(Variable, f64)> = (0..m).filter_map(|j| x[i][j].map(|v| (v, 1.0))).collect();
        if on_edges {
            pb.add_constraint(out, ComparisonOp::Eq, 2.0);
        } else {
            pb.add_constraint(out, ComparisonOp::Eq, 1.0);
            let inc: Vec<(Variable, f64)> =
                (0..m).filter_map(|j| x[j][i].map(|v| (v, 1.0))).collect();
            pb.add_constraint(inc, ComparisonOp::Eq, 1.0);
        }
    }
    x
}

/// Node sets `S ∋ 0` across which `x` carries less than `need` (one per
/// sensor `t` cut off from the start by a minimum cut; on edges `x` is
/// symmetric and the flow counts both ways).
fn subtour_cuts(x: &[Vec<f64>], need: f64) -> Vec<Vec<bool>> {
    let m = x.len();
    let mut cuts: Vec<Vec<bool>> = Vec::new();
    for t in 1..m {
        let (flow, side) = max_flow(x, 0, t);
        if flow < need - 1e-6 && !cuts.contains(&side) {
            cuts.push(side);
        }
    }
    cuts
}

/// Edmonds–Karp on a dense capacity matrix: the flow value from `s` to `t`
/// and the source side of a minimum cut.
#[allow(clippy::needless_range_loop)] // a dense matrix by index
fn max_flow(cap: &[Vec<f64>], s: usize, t: usize) -> (f64, Vec<bool>) {
    let m = cap.len();
    let mut res: Vec<Vec<f64>> = cap.to_vec();
    let mut flow = 0.0;
    loop {
        let mut parent = vec![usize::MAX; m];
        parent[s] = s;
        let mut queue = std::collections::VecDeque::from([s]);
        while let Some(u) = queue.pop_front() {
            for v in 0..m {
                if parent[v] == usize::MAX && res[u][v] > 1e-9 {
                    parent[v] = u;
                    queue.push_back(v);
                }
            }
        }
        if parent[t] == usize::MAX {
            return (flow, parent.iter().map(|&p| p != usize::MAX).collect());
        }
        let mut push = f64::INFINITY;
        let mut v = t;
        while v != s {
            push = push.min(res[parent[v]][v]);
            v = parent[v];
        }
        let mut v = t;
        while v != s {
            let u = parent[v];
            res[u][v] -= push;
            res[v][u] += push;
            v = u;
        }
        flow += push;
    }
}

/// The shared-read-point bound on the moves of a flight from `start` that
/// reads (at least) `sensors` of `world`, or `None` for more than
/// [`MAX_SENSORS`] sensors or if the LP solver fails.
pub fn lower_bound(
    world: &World,
    start: Point,
    sensors: &[usize],
    mins: &LegMins,
) -> Option<usize> {
    if sensors.is_empty() || sensors.len() > MAX_SENSORS {
        return None;
    }
    let model = model(world, start, sensors, mins);
    if sensors.len() <= ENUMERATE_SENSORS {
        // Whole moves: the halved objective rounds up.
        return Some(match COUPLING {
            Coupling::Halved => enumerate(&model, COUPLING).div_ceil(2),
            Coupling::Split => enumerate(&model, COUPLING),
        } as usize);
    }
    let value = lp_relaxation(&model, COUPLING, NEIGHBOURS)?;
    Some((value - LP_MARGIN).ceil().max(1.0) as usize)
}

#[cfg(test)]
mod tests;
