//! The order in which to read the sensors: a symmetric travelling-salesman
//! tour through the start and every sensor, improved by 2-opt and Or-opt
//! local search with seeded double-bridge perturbation (iterated local
//! search).
//!
//! Costs are an `n × n` symmetric matrix with node 0 the start. This module
//! knows nothing about geometry or moves.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A symmetric cost matrix.
#[derive(Clone, Debug)]
pub struct Costs {
    n: usize,
    c: Vec<f64>,
}

impl Costs {
    /// A matrix from a cost function; `f(i, j)` is called for `i < j`.
    pub fn new(n: usize, mut f: impl FnMut(usize, usize) -> f64) -> Costs {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in (i + 1)..n {
                let v = f(i, j);
                c[i * n + j] = v;
                c[j * n + i] = v;
            }
        }
        Costs { n, c }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Cost between `i` and `j`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.n + j]
    }

    /// Cost of the closed tour.
    pub fn tour_cost(&self, tour: &[usize]) -> f64 {
        (0..tour.len()).map(|i| self.get(tour[i], tour[(i + 1) % tour.len()])).sum()
    }
}

/// Puts the tour in canonical form: starts at node 0, and of the two
/// directions the one whose second node is smaller.
pub fn canonical(tour: &mut [usize]) {
    if let Some(pos) = tour.iter().position(|&x| x == 0) {
        tour.rotate_left(pos);
    }
    if tour.len() > 2 && tour[1] > tour[tour.len() - 1] {
        tour[1..].reverse();
    }
}

/// 2-opt and Or-opt until no improving move is left.
pub fn local_search(costs: &Costs, tour: &mut [usize]) {
    let n = tour.len();
    if n < 4 {
        return;
    }
    const EPS: f64 = 1e-9;
    loop {
        let mut improved = false;
        // 2-opt: reverse tour[i+1..=j].
        for i in 0..n - 1 {
            for j in (i + 2)..n {
                let (a, b) = (tour[i], tour[i + 1]);
                let (c, d) = (tour[j], tour[(j + 1) % n]);
                if d == a {
                    continue;
                }
                let delta = costs.get(a, c) + costs.get(b, d) - costs.get(a, b) - costs.get(c, d);
                if delta < -EPS {
                    tour[i + 1..=j].reverse();
                    improved = true;
                }
            }
        }
        // Or-opt: move a segment of 1..=3 nodes elsewhere, possibly reversed.
        for len in 1..=3usize.min(n - 2) {
            let mut i = 0;
            while i < n {
                // Segment tour[i..i+len] (cyclic indices).
                let idx = |k: usize| (i + k) % n;
                let prev = tour[(i + n - 1) % n];
                let first = tour[idx(0)];
                let last = tour[idx(len - 1)];
                let next = tour[idx(len)];
                let remove_gain =
                    costs.get(prev, first) + costs.get(last, next) - costs.get(prev, next);
                let mut best: Option<(f64, usize, bool)> = None;
                for k in 0..n {
                    // Insert between tour[k] and tour[k+1], both outside the segment.
                    let inside = |x: usize| (x + n - i) % n < len;
                    let k1 = (k + 1) % n;
                    if inside(k) || inside(k1) || k1 == idx(0) {
                        continue;
                    }
                    let (p, q) = (tour[k], tour[k1]);
                    if p == prev && q == next {
                        continue;
                    }
                    let fwd = costs.get(p, first) + costs.get(last, q) - costs.get(p, q);
                    let rev = costs.get(p, last) + costs.get(first, q) - costs.get(p, q);
                    for (add, reversed) in [(fwd, false), (rev, true)] {
                        let delta = add - remove_gain;
                        if delta < -EPS && best.is_none_or(|(b, _, _)| delta < b) {
                            best = Some((delta, k, reversed));
                        }
                    }
                }
                if let Some((_, k, reversed)) = best {
                    move_segment(tour, i, len, k, reversed);
                    improved = true;
                }
                i += 1;
            }
        }
        if !improved {
            break;
        }
    }
}

/// Moves the cyclic segment of `len` nodes starting at `i` to sit after the
/// node at index `k`.
fn move_segment(tour: &mut [usize], i: usize, len: usize, k: usize, reversed: bool) {
    let n = tour.len();
    let after = tour[k];
    let mut seg: Vec<usize> = (0..len).map(|j| tour[(i + j) % n]).collect();
    if reversed {
        seg.reverse();
    }
    let rest: Vec<usize> = (0..n).map(|j| tour[(i + len + j) % n]).take(n - len).collect();
    let pos = rest.iter().position(|&x| x == after).expect("insertion point is outside");
    let mut out = Vec::with_capacity(n);
    out.extend_from_slice(&rest[..=pos]);
    out.extend_from_slice(&seg);
    out.extend_from_slice(&rest[pos + 1..]);
    tour.copy_from_slice(&out);
}

/// Double-bridge perturbation: cut into four parts A B C D, reconnect A C B D.
fn double_bridge(tour: &mut [usize], rng: &mut ChaCha8Rng) {
    let n = tour.len();
    if n < 8 {
        let i = rng.gen_range(1..n);
        let j = rng.gen_range(1..n);
        tour.swap(i, j);
        return;
    }
    let mut cuts = [rng.gen_range(1..n), rng.gen_range(1..n), rng.gen_range(1..n)];
    cuts.sort_unstable();
    let [a, b, c] = cuts;
    if a == b || b == c {
        tour[1..].rotate_left(1);
        return;
    }
    let mut out = Vec::with_capacity(n);
    out.extend_from_slice(&tour[..a]);
    out.extend_from_slice(&tour[b..c]);
    out.extend_from_slice(&tour[a..b]);
    out.extend_from_slice(&tour[c..]);
    tour.copy_from_slice(&out);
}

/// Nearest-neighbour tour from node 0.
fn nearest_neighbour(costs: &Costs) -> Vec<usize> {
    let n = costs.len();
    let mut used = vec![false; n];
    let mut tour = vec![0];
    used[0] = true;
    while tour.len() < n {
        let last = *tour.last().unwrap();
        let next = (0..n)
            .filter(|&j| !used[j])
            .min_by(|&a, &b| costs.get(last, a).total_cmp(&costs.get(last, b)))
            .unwrap();
        used[next] = true;
        tour.push(next);
    }
    tour
}

/// How many edges of tour `a` are not in tour `b` (both closed tours over
/// the same nodes).
pub fn edge_difference(a: &[usize], b: &[usize]) -> usize {
    let n = b.len();
    let mut next = vec![usize::MAX; n.max(a.iter().copied().max().map_or(0, |m| m + 1))];
    let mut prev = next.clone();
    for i in 0..n {
        next[b[i]] = b[(i + 1) % n];
        prev[b[i]] = b[(i + n - 1) % n];
    }
    (0..a.len())
        .filter(|&i| {
            let (x, y) = (a[i], a[(i + 1) % a.len()]);
            next[x] != y && prev[x] != y
        })
        .count()
}

/// Runs iterated local search for `iterations` rounds and returns up to
/// `keep` tours (canonical form), cheapest first, each differing from the
/// others in at least `min_diff` edges.
pub fn best_tours(
    costs: &Costs,
    iterations: usize,
    keep: usize,
    min_diff: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<(f64, Vec<usize>)> {
    let n = costs.len();
    let mut pool: Vec<(f64, Vec<usize>)> = Vec::new();
    let offer = |tour: &[usize], pool: &mut Vec<(f64, Vec<usize>)>| {
        let mut t = tour.to_vec();
        canonical(&mut t);
        let cost = costs.tour_cost(&t);
        // Keep the pool diverse: a tour that shares almost all its edges
        // with a pooled one replaces it only if cheaper.
        if let Some(k) = pool.iter().position(|(_, p)| edge_difference(p, &t) < min_diff) {
            if cost < pool[k].0 - 1e-9 {
                pool[k] = (cost, t);
                pool.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
            }
            return;
        }
        pool.push((cost, t));
        pool.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        pool.truncate(keep.max(1));
    };
    let mut current = nearest_neighbour(costs);
    local_search(costs, &mut current);
    offer(&current, &mut pool);
    if n < 4 {
        return pool;
    }
    let mut current_cost = costs.tour_cost(&current);
    for _ in 0..iterations {
        let mut candidate = current.clone();
        double_bridge(&mut candidate, rng);
        local_search(costs, &mut candidate);
        let c = costs.tour_cost(&candidate);
        offer(&candidate, &mut pool);
        // Accept equal or better, and occasionally a slightly worse one to
        // keep exploring.
        if c <= current_cost + 1e-9 || rng.gen_bool(0.05) {
            current = candidate;
            current_cost = c;
        }
    }
    pool
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn points_costs(pts: &[(f64, f64)]) -> Costs {
        Costs::new(pts.len(), |i, j| {
            let (a, b) = (pts[i], pts[j]);
            (a.0 - b.0).hypot(a.1 - b.1)
        })
    }

    #[test]
    fn finds_the_convex_order_on_a_circle() {
        // Points on a circle, given shuffled: the optimum visits them in angle order.
        let order = [0usize, 5, 2, 7, 1, 9, 3, 6, 4, 8, 11, 10];
        let pts: Vec<(f64, f64)> = order
            .iter()
            .map(|&k| {
                let a = k as f64 * std::f64::consts::TAU / 12.0;
                (a.cos(), a.sin())
            })
            .collect();
        let costs = points_costs(&pts);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let best = best_tours(&costs, 50, 3, 1, &mut rng);
        let optimum = 12.0 * 2.0 * (std::f64::consts::PI / 12.0).sin();
        assert!((best[0].0 - optimum).abs() < 1e-9, "{} vs {optimum}", best[0].0);
        assert!(best.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn move_segment_keeps_a_permutation() {
        let mut t: Vec<usize> = (0..8).collect();
        move_segment(&mut t, 6, 3, 2, true);
        let mut s = t.clone();
        s.sort_unstable();
        assert_eq!(s, (0..8).collect::<Vec<_>>());
        assert_eq!(t, vec![1, 2, 0, 7, 6, 3, 4, 5]);
    }

    #[test]
    fn search_is_deterministic_under_the_seed() {
        let pts: Vec<(f64, f64)> =
            (0..30).map(|i| (((i * 37) % 101) as f64, ((i * 53) % 97) as f64)).collect();
        let costs = points_costs(&pts);
        let a = best_tours(&costs, 100, 4, 3, &mut ChaCha8Rng::seed_from_u64(7));
        let b = best_tours(&costs, 100, 4, 3, &mut ChaCha8Rng::seed_from_u64(7));
        assert_eq!(a, b);
    }
}
