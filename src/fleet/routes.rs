//! Sortie assignment: which sensors each sortie reads, from which depot,
//! in which order — a distance-constrained multi-depot vehicle-routing
//! problem on estimated moves ([`Costs`]).
//!
//! The solver is our own: a savings construction per depot, then local
//! search over granular neighbourhoods (each sensor with its candidate
//! neighbours only): relocate, swap, 2-opt* (both orientations) and Or-opt
//! between routes, 2-opt and Or-opt within a route; then iterated local
//! search with seeded ruin-and-recreate, accepting no worse. A route's
//! estimated cost must stay within a cap. Every move is priced in O(1) from
//! cached prefix sums (a route is concatenated from pieces of old routes).
//! Deterministic: the same costs and seed give the same routes. This module
//! knows nothing about geometry beyond the costs, and does no I/O.

use std::collections::VecDeque;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::costs::Costs;

/// Improvements smaller than this are noise.
const EPS: f64 = 1e-9;

/// The annealing temperature at the first and the last round, in
/// estimated moves: early on a round that costs a few moves more is often
/// kept, at the end hardly ever. (city-400, relaxed costs, 80,000 rounds:
/// 5 → 0.05 gave 758, 2 → 0.05 gave 760, 1 → 0.05 gave 772.)
const T_START: f64 = 5.0;
const T_END: f64 = 0.05;

/// One route: a depot and the sensors in reading order.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// The depot index.
    pub depot: usize,
    /// Sensor indices, in order.
    pub seq: Vec<u32>,
}

/// A route with its cached prefix sums.
#[derive(Clone, Debug)]
struct Live {
    depot: usize,
    seq: Vec<u32>,
    /// `legs[i]`: estimated moves from reading `seq[0]` to reading `seq[i]`.
    legs: Vec<f64>,
    cost: f64,
}

/// A saved search state (see [`Solver::snapshot`]).
#[derive(Clone, Debug)]
pub struct Snapshot {
    routes: Vec<Live>,
    caps: Vec<Option<f64>>,
}

impl Snapshot {
    /// The route that was in slot `k`, if there was a slot `k`.
    pub fn route(&self, k: usize) -> Option<Route> {
        self.routes.get(k).map(|r| Route { depot: r.depot, seq: r.seq.clone() })
    }
}

/// A stretch of a route, possibly reversed.
#[derive(Clone, Copy, Debug)]
struct Piece {
    route: usize,
    /// Inclusive index range; empty when `from > to`.
    from: usize,
    to: usize,
    rev: bool,
}

impl Piece {
    fn new(route: usize, from: usize, to: usize, rev: bool) -> Piece {
        Piece { route, from, to, rev }
    }
    /// Positions `from..end` (exclusive end; empty when `end <= from`).
    fn span(route: usize, from: usize, end: usize, rev: bool) -> Piece {
        if end <= from {
            Piece { route, from: 1, to: 0, rev }
        } else {
            Piece { route, from, to: end - 1, rev }
        }
    }
    fn empty(&self) -> bool {
        self.from > self.to
    }
}

/// The search state.
pub struct Solver<'a, 'w> {
    costs: &'a Costs<'w>,
    cap: f64,
    /// Per route slot: its own cap when it has been calibrated by a flight
    /// (see [`Solver::set_cap`]), else the global one.
    caps: Vec<Option<f64>>,
    routes: Vec<Live>,
    /// Per sensor: (route, index), or `None` when not routed.
    pos: Vec<Option<(u32, u32)>>,
    /// Candidate neighbours per sensor (indices only).
    near: Vec<Vec<u32>>,
    rng: ChaCha8Rng,
}

impl<'a, 'w> Solver<'a, 'w> {
    /// A solver for `sensors` (the ones to route) with route cap `cap`
    /// estimated moves, seeded by `seed`.
    pub fn new(costs: &'a Costs<'w>, sensors: &[usize], cap: f64, seed: u64) -> Solver<'a, 'w> {
        let n = costs.len();
        let mut wanted = vec![false; n];
        for &s in sensors {
            wanted[s] = true;
        }
        let near = (0..n)
            .map(|i| {
                costs.near(i).iter().map(|&(j, _)| j).filter(|&j| wanted[j as usize]).collect()
            })
            .collect();
        Solver {
            costs,
            cap,
            caps: Vec::new(),
            routes: Vec::new(),
            pos: vec![None; n],
            near,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The routes found (non-empty ones, in a canonical order: by depot,
    /// then by first sensor).
    pub fn routes(&self) -> Vec<Route> {
        let mut out: Vec<Route> = self
            .routes
            .iter()
            .filter(|r| !r.seq.is_empty())
            .map(|r| Route { depot: r.depot, seq: r.seq.clone() })
            .collect();
        out.sort_by(|a, b| a.depot.cmp(&b.depot).then(a.seq[0].cmp(&b.seq[0])));
        out
    }

    /// The costs the routes are priced with.
    pub fn costs(&self) -> &'a Costs<'w> {
        self.costs
    }

    /// Total estimated cost.
    pub fn total(&self) -> f64 {
        self.routes.iter().map(|r| r.cost).sum()
    }

    /// A copy of the search state (routes and caps), to come back to.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot { routes: self.routes.clone(), caps: self.caps.clone() }
    }

    /// Returns to a state taken by [`Solver::snapshot`].
    pub fn restore(&mut self, s: &Snapshot) {
        self.routes = s.routes.clone();
        self.caps = s.caps.clone();
        self.reindex();
    }

    /// Restarts the random stream (for another pass of the search).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// Route slots (some may be empty); slot indices are stable.
    pub fn slots(&self) -> usize {
        self.routes.len()
    }

    /// The route in slot `k` (empty `seq` for an empty slot).
    pub fn route_at(&self, k: usize) -> Route {
        Route { depot: self.routes[k].depot, seq: self.routes[k].seq.clone() }
    }

    /// The estimated cost of slot `k`.
    pub fn cost_at(&self, k: usize) -> f64 {
        self.routes[k].cost
    }

    /// The route slot and position of sensor `u`, if routed.
    pub fn position(&self, u: usize) -> Option<(usize, usize)> {
        self.pos[u].map(|(r, i)| (r as usize, i as usize))
    }

    /// Sets the cap of slot `k` (estimated moves), e.g. from how its
    /// flight compared with its estimate.
    pub fn set_cap(&mut self, k: usize, cap: f64) {
        if self.caps.len() <= k {
            self.caps.resize(k + 1, None);
        }
        self.caps[k] = Some(cap);
    }

    fn cap_of(&self, k: usize) -> f64 {
        self.caps.get(k).copied().flatten().unwrap_or(self.cap)
    }

    /// Moves every sensor of slot `b` to the end of slot `a` (same depot);
    /// `b` becomes empty. The merged route's cap is unchanged: calibrate it
    /// with [`Solver::set_cap`] once it has flown.
    pub fn merge(&mut self, a: usize, b: usize) {
        let mut seq = std::mem::take(&mut self.routes[a].seq);
        seq.extend(std::mem::take(&mut self.routes[b].seq));
        self.routes[a] = self.live(self.routes[a].depot, seq);
        self.routes[b] = self.live(self.routes[b].depot, Vec::new());
        self.index_route(a);
    }

    /// The estimated moves saved by removing sensor `u` from its route.
    pub fn removal_gain(&self, u: usize) -> f64 {
        let Some((r, i)) = self.position(u) else { return 0.0 };
        let route = &self.routes[r];
        let mut seq = route.seq.clone();
        seq.remove(i);
        route.cost - self.live(route.depot, seq).cost
    }

    /// Prices every route again (after [`Costs::settle`] changed costs);
    /// a route now over its cap gives up the sensors whose removal saves
    /// most until it fits, and they go where they cost least. Returns the
    /// sensors no route could take.
    pub fn reprice(&mut self) -> Vec<usize> {
        for k in 0..self.routes.len() {
            let seq = std::mem::take(&mut self.routes[k].seq);
            self.routes[k] = self.live(self.routes[k].depot, seq);
        }
        let mut out = Vec::new();
        for k in 0..self.routes.len() {
            out.extend(self.shrink(k, self.cap_of(k) + EPS));
        }
        out.sort_unstable();
        out.retain(|&u| self.insert_cheapest(u).is_none());
        out
    }

    /// Takes the sensors whose removal saves most out of slot `k` until
    /// its cost is within `cap` or one sensor is left; returns them.
    pub fn shrink(&mut self, k: usize, cap: f64) -> Vec<usize> {
        let mut out = Vec::new();
        while self.routes[k].seq.len() > 1 && self.routes[k].cost > cap {
            let worst = self.routes[k]
                .seq
                .iter()
                .map(|&s| (s as usize, self.removal_gain(s as usize)))
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                .map(|(s, _)| s)
                .expect("a route with sensors");
            self.remove(worst);
            out.push(worst);
        }
        out
    }

    /// Replaces the state with `routes` (each must fit the cap and every
    /// depot must serve its sensors).
    pub fn set_routes(&mut self, routes: &[Route]) {
        self.routes.clear();
        self.pos.iter_mut().for_each(|p| *p = None);
        for r in routes {
            let live = self.live(r.depot, r.seq.clone());
            self.routes.push(live);
            let k = self.routes.len() - 1;
            self.index_route(k);
        }
    }

    fn live(&self, depot: usize, seq: Vec<u32>) -> Live {
        let c = self.costs;
        let mut legs = Vec::with_capacity(seq.len());
        let mut acc = 0.0;
        for (i, &s) in seq.iter().enumerate() {
            if i > 0 {
                acc += c.leg(seq[i - 1] as usize, s as usize);
            }
            legs.push(acc);
        }
        let cost = match (seq.first(), seq.last()) {
            (Some(&f), Some(&l)) => c.out(depot, f as usize) + acc + c.ret(l as usize, depot),
            _ => 0.0,
        };
        Live { depot, seq, legs, cost }
    }

    fn index_route(&mut self, k: usize) {
        for (i, &s) in self.routes[k].seq.iter().enumerate() {
            self.pos[s as usize] = Some((k as u32, i as u32));
        }
    }

    /// The cost of a route from `depot` made of `pieces` (O(pieces)).
    fn concat_cost(&self, depot: usize, pieces: &[Piece], extra: &[u32]) -> f64 {
        // `extra` are single sensors spliced in as their own pieces, given
        // as route u32::MAX pieces by index into `extra` (see `node_of`).
        let c = self.costs;
        let mut total = 0.0;
        let mut last: Option<u32> = None;
        for p in pieces {
            if p.empty() {
                continue;
            }
            let (first, lastp, inner) = if p.route == usize::MAX {
                let s = extra[p.from];
                (s, s, 0.0)
            } else {
                let r = &self.routes[p.route];
                let inner = r.legs[p.to] - r.legs[p.from];
                let (a, b) = (r.seq[p.from], r.seq[p.to]);
                if p.rev {
                    (b, a, inner)
                } else {
                    (a, b, inner)
                }
            };
            total += inner;
            total += match last {
                None => c.out(depot, first as usize),
                Some(l) => c.leg(l as usize, first as usize),
            };
            last = Some(lastp);
        }
        match last {
            None => 0.0,
            Some(l) => total + c.ret(l as usize, depot),
        }
    }

    /// The sensors of `pieces`, in order.
    fn concat_seq(&self, pieces: &[Piece], extra: &[u32]) -> Vec<u32> {
        let mut out = Vec::new();
        for p in pieces {
            if p.empty() {
                continue;
            }
            if p.route == usize::MAX {
                out.push(extra[p.from]);
                continue;
            }
            let s = &self.routes[p.route].seq[p.from..=p.to];
            if p.rev {
                out.extend(s.iter().rev());
            } else {
                out.extend_from_slice(s);
            }
        }
        out
    }

    /// Can `depot` serve every sensor of the pieces that come from other
    /// routes' depots?
    fn servable(&self, depot: usize, pieces: &[Piece], extra: &[u32]) -> bool {
        pieces.iter().filter(|p| !p.empty()).all(|p| {
            if p.route == usize::MAX {
                return self.costs.depot_dist(depot, extra[p.from] as usize).is_some();
            }
            let r = &self.routes[p.route];
            r.depot == depot
                || r.seq[p.from..=p.to]
                    .iter()
                    .all(|&s| self.costs.depot_dist(depot, s as usize).is_some())
        })
    }

    /// Applies a move that rebuilds routes `a` (and `b`) from pieces, if it
    /// lowers the total by more than [`EPS`] and every new route fits.
    fn try_move(
        &mut self,
        a: usize,
        pa: &[Piece],
        b: Option<(usize, &[Piece])>,
        extra: &[u32],
    ) -> bool {
        let old = self.routes[a].cost + b.map_or(0.0, |(k, _)| self.routes[k].cost);
        let ca = self.concat_cost(self.routes[a].depot, pa, extra);
        if ca > self.cap_of(a) + EPS {
            return false;
        }
        let cb = match b {
            Some((k, pb)) => {
                let cb = self.concat_cost(self.routes[k].depot, pb, extra);
                if cb > self.cap_of(k) + EPS {
                    return false;
                }
                cb
            }
            None => 0.0,
        };
        if ca + cb >= old - EPS || !ca.is_finite() || !cb.is_finite() {
            return false;
        }
        if !self.servable(self.routes[a].depot, pa, extra)
            || b.is_some_and(|(k, pb)| !self.servable(self.routes[k].depot, pb, extra))
        {
            return false;
        }
        let sa = self.concat_seq(pa, extra);
        let sb = b.map(|(_, pb)| self.concat_seq(pb, extra));
        self.routes[a] = self.live(self.routes[a].depot, sa);
        self.index_route(a);
        if let (Some((k, _)), Some(sb)) = (b, sb) {
            self.routes[k] = self.live(self.routes[k].depot, sb);
            self.index_route(k);
        }
        true
    }

    /// Clarke–Wright savings per depot: every sensor starts alone from its
    /// nearest depot; pairs of candidate neighbours at route ends are
    /// joined, largest saving first, while the joined route fits.
    pub fn construct(&mut self, sensors: &[usize]) {
        let c = self.costs;
        self.routes.clear();
        self.pos.iter_mut().for_each(|p| *p = None);
        for &s in sensors {
            let Some(&(d, _)) = c.depots_of(s).first() else { continue };
            let live = self.live(d as usize, vec![s as u32]);
            self.routes.push(live);
            let k = self.routes.len() - 1;
            self.index_route(k);
        }
        let mut savings: Vec<(f64, u32, u32)> = Vec::new();
        for &i in sensors {
            let Some((ri, _)) = self.pos[i] else { continue };
            let d = self.routes[ri as usize].depot;
            for &j in &self.near[i] {
                let j = j as usize;
                if j <= i {
                    continue;
                }
                let Some((rj, _)) = self.pos[j] else { continue };
                if self.routes[rj as usize].depot != d {
                    continue;
                }
                let s = c.ret(i, d) + c.out(d, j) - c.leg(i, j);
                if s > 0.0 && s.is_finite() {
                    savings.push((s, i as u32, j as u32));
                }
            }
        }
        savings.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        for (_, i, j) in savings {
            let (Some((ri, pi)), Some((rj, pj))) = (self.pos[i as usize], self.pos[j as usize])
            else {
                continue;
            };
            let (ri, rj) = (ri as usize, rj as usize);
            if ri == rj {
                continue;
            }
            let (li, lj) = (self.routes[ri].seq.len() - 1, self.routes[rj].seq.len() - 1);
            let (pi, pj) = (pi as usize, pj as usize);
            if (pi != 0 && pi != li) || (pj != 0 && pj != lj) {
                continue;
            }
            // Orient route i to end at i and route j to start at j.
            let a = Piece::new(ri, 0, li, pi == 0 && li > 0);
            let b = Piece::new(rj, 0, lj, pj == lj && lj > 0);
            let pieces = [a, b];
            let cost = self.concat_cost(self.routes[ri].depot, &pieces, &[]);
            if cost <= self.cap + EPS {
                let seq = self.concat_seq(&pieces, &[]);
                let d = self.routes[ri].depot;
                self.routes[ri] = self.live(d, seq);
                self.routes[rj] = self.live(d, Vec::new());
                self.index_route(ri);
            }
        }
    }

    /// One improving move for sensor `u`, applied; returns the routes it
    /// changed.
    fn improve(&mut self, u: usize) -> Option<(usize, Option<usize>)> {
        let (ra, i) = self.pos[u]?;
        let (ra, i) = (ra as usize, i as usize);
        let na = self.routes[ra].seq.len();
        let span = Piece::span;
        for vi in 0..self.near[u].len() {
            let v = self.near[u][vi] as usize;
            let Some((rb, j)) = self.pos[v] else { continue };
            let (rb, j) = (rb as usize, j as usize);
            if rb == ra {
                if self.intra(ra, i, j) {
                    return Some((ra, None));
                }
                continue;
            }
            let nb = self.routes[rb].seq.len();
            let a_wo_u = [span(ra, 0, i, false), span(ra, i + 1, na, false)];
            let u_alone = span(ra, i, i + 1, false);
            let v_alone = span(rb, j, j + 1, false);
            let moves: [([Piece; 3], [Piece; 3]); 7] = [
                // Relocate u after v.
                (
                    [a_wo_u[0], a_wo_u[1], span(ra, 0, 0, false)],
                    [span(rb, 0, j + 1, false), u_alone, span(rb, j + 1, nb, false)],
                ),
                // Relocate u before v.
                (
                    [a_wo_u[0], a_wo_u[1], span(ra, 0, 0, false)],
                    [span(rb, 0, j, false), u_alone, span(rb, j, nb, false)],
                ),
                // Swap u and v.
                (
                    [span(ra, 0, i, false), v_alone, span(ra, i + 1, na, false)],
                    [span(rb, 0, j, false), u_alone, span(rb, j + 1, nb, false)],
                ),
                // 2-opt*: u then v and v's tail; v's head then u's tail.
                (
                    [span(ra, 0, i + 1, false), span(rb, j, nb, false), span(ra, 0, 0, false)],
                    [span(rb, 0, j, false), span(ra, i + 1, na, false), span(rb, 0, 0, false)],
                ),
                // 2-opt*: u then the tail after v; v then u's tail.
                (
                    [span(ra, 0, i + 1, false), span(rb, j + 1, nb, false), span(ra, 0, 0, false)],
                    [span(rb, 0, j + 1, false), span(ra, i + 1, na, false), span(rb, 0, 0, false)],
                ),
                // 2-opt*, reversed: u then v and v's head backwards; u's
                // tail backwards, then v's tail.
                (
                    [span(ra, 0, i + 1, false), span(rb, 0, j + 1, true), span(ra, 0, 0, false)],
                    [span(ra, i + 1, na, true), span(rb, j + 1, nb, false), span(rb, 0, 0, false)],
                ),
                // 2-opt*, the other reversal: v's tail backwards then u and
                // u's tail; v's head then u's head backwards.
                (
                    [span(rb, j, nb, true), span(ra, i, na, false), span(ra, 0, 0, false)],
                    [span(rb, 0, j, false), span(ra, 0, i, true), span(rb, 0, 0, false)],
                ),
            ];
            for (pa, pb) in &moves {
                if self.try_move(ra, pa, Some((rb, pb)), &[]) {
                    return Some((ra, Some(rb)));
                }
            }
            // Or-opt: u with its next one or two, after v (either way round).
            for len in 2..=3usize {
                if i + len > na {
                    break;
                }
                let a_rest = [span(ra, 0, i, false), span(ra, i + len, na, false)];
                for rev in [false, true] {
                    let b_ins = [
                        span(rb, 0, j + 1, false),
                        span(ra, i, i + len, rev),
                        span(rb, j + 1, nb, false),
                    ];
                    if self.try_move(ra, &a_rest, Some((rb, &b_ins)), &[]) {
                        return Some((ra, Some(rb)));
                    }
                }
            }
        }
        None
    }

    /// Intra-route moves bringing positions `i` and `j` of route `r`
    /// together: 2-opt and relocating `i` next to `j`.
    fn intra(&mut self, r: usize, i: usize, j: usize) -> bool {
        let n = self.routes[r].seq.len();
        let l = n - 1;
        let span = Piece::span;
        let (lo, hi) = (i.min(j), i.max(j));
        if hi > lo + 1 {
            // 2-opt: reverse lo+1..=hi (lo becomes adjacent to hi).
            let pieces = [
                span(r, 0, lo + 1, false),
                span(r, lo + 1, hi + 1, true),
                span(r, hi + 1, n, false),
            ];
            if self.try_move(r, &pieces, None, &[]) {
                return true;
            }
            // Reverse lo..=hi-1 (hi's predecessor becomes lo's old one).
            let pieces = [span(r, 0, lo, false), span(r, lo, hi, true), span(r, hi, n, false)];
            if self.try_move(r, &pieces, None, &[]) {
                return true;
            }
        }
        // Move i just after j, and just before j.
        if i != j {
            let rest: Vec<usize> = (0..=l).filter(|&k| k != i).collect();
            let jpos = rest.iter().position(|&k| k == j).expect("j stays");
            for at in [jpos + 1, jpos] {
                let mut order: Vec<usize> = rest.clone();
                order.insert(at, i);
                if order.iter().copied().eq(0..=l) {
                    continue;
                }
                let pieces = runs(r, &order);
                if self.try_move(r, &pieces, None, &[]) {
                    return true;
                }
            }
        }
        false
    }

    /// Local search from the sensors in `start` until no improving move is
    /// left; every sensor of a changed route is looked at again.
    pub fn local_search(&mut self, start: &[usize]) {
        let n = self.pos.len();
        let mut queued = vec![false; n];
        let mut queue: VecDeque<usize> = VecDeque::new();
        for &u in start {
            if !queued[u] {
                queued[u] = true;
                queue.push_back(u);
            }
        }
        while let Some(u) = queue.pop_front() {
            queued[u] = false;
            if let Some((a, b)) = self.improve(u) {
                for k in std::iter::once(a).chain(b) {
                    for &s in &self.routes[k].seq {
                        if !queued[s as usize] {
                            queued[s as usize] = true;
                            queue.push_back(s as usize);
                        }
                    }
                }
                if !queued[u] {
                    queued[u] = true;
                    queue.push_back(u);
                }
            }
        }
    }

    /// Removes `u` from its route; returns the route slot it left.
    pub fn remove(&mut self, u: usize) -> Option<usize> {
        let (r, i) = self.pos[u]?;
        let (r, i) = (r as usize, i as usize);
        let mut seq = std::mem::take(&mut self.routes[r].seq);
        seq.remove(i);
        self.routes[r] = self.live(self.routes[r].depot, seq);
        self.index_route(r);
        self.pos[u] = None;
        Some(r)
    }

    /// Inserts `u` where it costs least among the positions next to its
    /// routed neighbours, or into a new route from its nearest depot.
    /// Returns the route it went into.
    pub fn insert_cheapest(&mut self, u: usize) -> Option<usize> {
        let c = self.costs;
        let mut best: Option<(f64, usize, usize)> = None;
        let mut seen: Vec<(usize, usize)> = Vec::new();
        for &v in &self.near[u] {
            let Some((r, j)) = self.pos[v as usize] else { continue };
            let (r, j) = (r as usize, j as usize);
            let route = &self.routes[r];
            if c.depot_dist(route.depot, u).is_none() {
                continue;
            }
            for at in [j, j + 1] {
                if seen.contains(&(r, at)) {
                    continue;
                }
                seen.push((r, at));
                let prev = at.checked_sub(1).map(|k| route.seq[k] as usize);
                let next = route.seq.get(at).map(|&s| s as usize);
                let d = route.depot;
                let added = match (prev, next) {
                    (Some(a), Some(b)) => c.leg(a, u) + c.leg(u, b) - c.leg(a, b),
                    (None, Some(b)) => c.out(d, u) + c.leg(u, b) - c.out(d, b),
                    (Some(a), None) => c.leg(a, u) + c.ret(u, d) - c.ret(a, d),
                    (None, None) => c.out(d, u) + c.ret(u, d),
                };
                if route.cost + added <= self.cap_of(r) + EPS
                    && best.is_none_or(|(b, ..)| added < b - EPS)
                {
                    best = Some((added, r, at));
                }
            }
        }
        let alone = c
            .depots_of(u)
            .first()
            .map(|&(d, _)| (c.out(d as usize, u) + c.ret(u, d as usize), d as usize));
        match (best, alone) {
            (Some((added, r, at)), Some((solo, _))) if added <= solo + EPS => {
                let mut seq = self.routes[r].seq.clone();
                seq.insert(at, u as u32);
                self.routes[r] = self.live(self.routes[r].depot, seq);
                self.index_route(r);
                Some(r)
            }
            (Some((_, r, at)), None) => {
                let mut seq = self.routes[r].seq.clone();
                seq.insert(at, u as u32);
                self.routes[r] = self.live(self.routes[r].depot, seq);
                self.index_route(r);
                Some(r)
            }
            (_, Some((_, d))) => {
                let live = self.live(d, vec![u as u32]);
                let slot = self.routes.iter().position(|r| r.seq.is_empty());
                let k = match slot {
                    Some(k) => {
                        self.routes[k] = live;
                        k
                    }
                    None => {
                        self.routes.push(live);
                        self.routes.len() - 1
                    }
                };
                // A new route starts with the global cap.
                if let Some(c) = self.caps.get_mut(k) {
                    *c = None;
                }
                self.index_route(k);
                Some(k)
            }
            (None, None) => None,
        }
    }

    /// Ruin and recreate with string removals and simulated annealing
    /// (after Christiaens and Vanden Berghe's SISR): each round removes a
    /// few strings of consecutive sensors from routes near a random seed
    /// sensor and reinserts the removed sensors one by one at their
    /// cheapest feasible position (positions are skipped at random, a
    /// "blink"), in a random, far-first or close-first order. A round is
    /// accepted when it is better than the current total plus a
    /// temperature falling geometrically from `t0` to `t1` times a random
    /// log, and the best solution seen is kept. `avg_removed` sets the
    /// mean number of sensors removed per round.
    pub fn iterate(&mut self, rounds: usize, avg_removed: usize) {
        let n = self.pos.len();
        let routed: Vec<usize> = (0..n).filter(|&s| self.pos[s].is_some()).collect();
        if routed.len() < 2 || rounds == 0 {
            return;
        }
        let (t0, t1) = (T_START, T_END);
        let mut current = self.total();
        let mut best = current;
        let mut best_routes = self.routes.clone();
        let max_string = 10usize;
        for round in 0..rounds {
            let temp = t0 * (t1 / t0).powf(round as f64 / rounds as f64);
            let seed = routed[self.rng.gen_range(0..routed.len())];
            // How many strings, and how long at most.
            let routed_now = self.routes.iter().filter(|r| !r.seq.is_empty()).count().max(1);
            let avg_len = routed.len() as f64 / routed_now as f64;
            let l_max = (max_string as f64).min(avg_len).max(1.0);
            let k_max = (4.0 * avg_removed as f64 / (1.0 + l_max) - 1.0).max(1.0);
            let strings = self.rng.gen_range(1.0..=k_max).floor() as usize;
            let mut saved: Vec<(usize, Live)> = Vec::new();
            let mut gone: Vec<usize> = Vec::new();
            let mut ruined: Vec<usize> = Vec::new();
            let candidates: Vec<usize> =
                std::iter::once(seed).chain(self.near[seed].iter().map(|&v| v as usize)).collect();
            for c in candidates {
                if ruined.len() >= strings {
                    break;
                }
                let Some((r, i)) = self.pos[c] else { continue };
                let (r, i) = (r as usize, i as usize);
                if ruined.contains(&r) {
                    continue;
                }
                let len_r = self.routes[r].seq.len();
                let l = self.rng.gen_range(1..=(l_max as usize).min(len_r));
                // A string of length l containing position i.
                let lo_min = i.saturating_sub(l - 1);
                let lo_max = i.min(len_r - l);
                let lo = self.rng.gen_range(lo_min..=lo_max);
                saved.push((r, self.routes[r].clone()));
                let mut seq = std::mem::take(&mut self.routes[r].seq);
                for s in seq.drain(lo..lo + l) {
                    self.pos[s as usize] = None;
                    gone.push(s as usize);
                }
                self.routes[r] = self.live(self.routes[r].depot, seq);
                self.index_route(r);
                ruined.push(r);
            }
            // Recreate.
            match self.rng.gen_range(0..10) {
                0..=4 => {
                    for i in (1..gone.len()).rev() {
                        let j = self.rng.gen_range(0..=i);
                        gone.swap(i, j);
                    }
                }
                5..=7 => gone.sort_by(|&a, &b| self.far(b).total_cmp(&self.far(a)).then(a.cmp(&b))),
                _ => gone.sort_by(|&a, &b| self.far(a).total_cmp(&self.far(b)).then(a.cmp(&b))),
            }
            let mut ok = true;
            for &u in &gone {
                match self.insert_blinking(u, &mut saved) {
                    Some(_) => {}
                    None => {
                        ok = false;
                        break;
                    }
                }
            }
            let total = self.total();
            let threshold = current - temp * self.rng.gen::<f64>().max(1e-12).ln();
            if ok && total < threshold {
                current = total;
                if total < best - EPS {
                    best = total;
                    best_routes = self.routes.clone();
                }
            } else {
                // Undo: restore the routes in reverse order of saving.
                for (r, live) in saved.into_iter().rev() {
                    if r < self.routes.len() {
                        self.routes[r] = live;
                    }
                }
                // Routes added by this round are dropped.
                self.routes.truncate(self.routes.len());
                self.reindex();
            }
        }
        self.routes = best_routes;
        self.reindex();
    }

    /// How far sensor `u` is from its nearest depot (estimated moves).
    fn far(&self, u: usize) -> f64 {
        self.costs.depots_of(u).first().map_or(0.0, |&(_, d)| d)
    }

    fn reindex(&mut self) {
        self.pos.iter_mut().for_each(|p| *p = None);
        for r in 0..self.routes.len() {
            self.index_route(r);
        }
    }

    /// Inserts `u` at its cheapest feasible position next to one of its
    /// candidate neighbours (each position skipped with probability 1 %,
    /// a "blink"), or in a new route from its nearest depot if that is
    /// cheaper or nothing fits; routes it changes are saved first into
    /// `saved`. Only positions next to a neighbour are priced, so every
    /// price involves a nearby pair.
    fn insert_blinking(&mut self, u: usize, saved: &mut Vec<(usize, Live)>) -> Option<usize> {
        let c = self.costs;
        let mut best: Option<(f64, usize, usize)> = None;
        let mut seen: Vec<(usize, usize)> = Vec::new();
        for &v in &self.near[u] {
            let Some((r, j)) = self.pos[v as usize] else { continue };
            let (r, j) = (r as usize, j as usize);
            let route = &self.routes[r];
            let d = route.depot;
            if c.depot_dist(d, u).is_none() {
                continue;
            }
            let cap = self.cap_of(r);
            for at in [j, j + 1] {
                if seen.contains(&(r, at)) || self.rng.gen_bool(0.01) {
                    continue;
                }
                seen.push((r, at));
                let prev = at.checked_sub(1).map(|k| route.seq[k] as usize);
                let next = route.seq.get(at).map(|&s| s as usize);
                let added = match (prev, next) {
                    (Some(a), Some(b)) => {
                        c.leg(a, u) + c.leg(u, b) - (route.legs[at] - route.legs[at - 1])
                    }
                    (None, Some(b)) => c.out(d, u) + c.leg(u, b) - c.out(d, b),
                    (Some(a), None) => c.leg(a, u) + c.ret(u, d) - c.ret(a, d),
                    (None, None) => c.out(d, u) + c.ret(u, d),
                };
                if route.cost + added <= cap + EPS && best.is_none_or(|(b, ..)| added < b - EPS) {
                    best = Some((added, r, at));
                }
            }
        }
        let alone = c
            .depots_of(u)
            .first()
            .map(|&(d, _)| (c.out(d as usize, u) + c.ret(u, d as usize), d as usize));
        let into_route = match (best, alone) {
            (Some((added, r, at)), Some((solo, _))) if added <= solo + EPS => Some((r, at)),
            (Some((_, r, at)), None) => Some((r, at)),
            _ => None,
        };
        if let Some((r, at)) = into_route {
            saved.push((r, self.routes[r].clone()));
            let mut seq = std::mem::take(&mut self.routes[r].seq);
            seq.insert(at, u as u32);
            self.routes[r] = self.live(self.routes[r].depot, seq);
            self.index_route(r);
            return Some(r);
        }
        let (_, d) = alone?;
        let live = self.live(d, vec![u as u32]);
        let k = match self.routes.iter().position(|r| r.seq.is_empty()) {
            Some(k) => {
                saved.push((k, self.routes[k].clone()));
                self.routes[k] = live;
                k
            }
            None => {
                self.routes.push(live);
                let k = self.routes.len() - 1;
                // Undoing restores an empty route here.
                saved.push((k, self.live(d, Vec::new())));
                k
            }
        };
        if let Some(cap) = self.caps.get_mut(k) {
            *cap = None;
        }
        self.index_route(k);
        Some(k)
    }
}

/// The pieces of route `r` that spell `order` (indices into the route),
/// merging consecutive runs.
fn runs(r: usize, order: &[usize]) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::new();
    for &k in order {
        match out.last_mut() {
            Some(p) if !p.rev && p.to + 1 == k => p.to = k,
            _ => out.push(Piece::new(r, k, k, false)),
        }
    }
    out
}

#[cfg(test)]
mod tests;
