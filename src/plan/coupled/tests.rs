//! Tests of the shared-read-point bound (`plan::coupled`).
use super::*;
use crate::geometry::Heading;
use crate::plan::bound;
use crate::world::{Sensor, CONFINEMENT};

fn world(points: &[(f64, f64)]) -> World {
    let sensors = Sensor::at(points);
    World::new(sensors, vec![], CONFINEMENT).unwrap()
}

/// The fewest moves of any legal flight from `start` reading every
/// sensor and returning, by iterative deepening over all 36 headings
/// (exact spec ranges, no planner margins), pruned by an admissible
/// estimate of the moves still needed. Tiny worlds only.
fn brute_force_optimum(w: &World, start: Point, limit: usize) -> usize {
    let rules = w.rules();
    let (r, rho, l) = (rules.read_range(), rules.return_range(), rules.move_length());
    let pos: Vec<Point> = w.sensors().iter().map(|s| s.position).collect();
    let n = pos.len();
    let need = |p: Point, read: u32| -> usize {
        // Straight-line lengths still to fly, in whole moves.
        // (An estimate a hair low: moves can only be whole.)
        let whole = |len: f64| (len / l - 1e-9).ceil().max(0.0) as usize;
        let mut worst = whole(p.dist(start) - rho);
        for u in (0..n).filter(|&u| read & (1 << u) == 0) {
            let via = p.dist(pos[u]) - r + (pos[u].dist(start) - r - rho).max(0.0);
            worst = worst.max(whole(via).max(1));
        }
        worst
    };
    fn dfs(
        w: &World,
        start: Point,
        p: Point,
        read: u32,
        depth: usize,
        limit: usize,
        need: &dyn Fn(Point, u32) -> usize,
    ) -> bool {
        let rules = w.rules();
        let n = w.sensors().len();
        let full = (1u32 << n) - 1;
        if depth > 0 && read == full && p.dist2(start) < rules.return_range().powi(2) {
            return true;
        }
        if depth == limit || depth + need(p, read) > limit {
            return false;
        }
        for h in Heading::ALL {
            let q = rules.apply(h, p);
            if !w.move_is_legal(p, q) {
                continue;
            }
            let r2 = rules.read_range().powi(2);
            for u in (0..n).filter(|&u| read & (1 << u) == 0) {
                if q.dist2(w.sensors()[u].position) < r2
                    && dfs(w, start, q, read | (1 << u), depth + 1, limit, need)
                {
                    return true;
                }
            }
            if dfs(w, start, q, read, depth + 1, limit, need) {
                return true;
            }
        }
        false
    }
    (1..=limit).find(|&k| dfs(w, start, start, 0, 0, k, &need)).expect("a flight within the limit")
}

#[test]
fn on_tiny_worlds_pairwise_le_shared_le_the_true_optimum() {
    let start = Point::new(-3.1890, 55.9444);
    let layouts: [&[(f64, f64)]; 5] = [
        &[(-3.1880, 55.9444)],
        &[(-3.1884, 55.9447)],
        &[(-3.1885, 55.9444), (-3.1880, 55.9444)],
        &[(-3.1885, 55.9446), (-3.1885, 55.9442)],
        &[(-3.1886, 55.9447), (-3.1882, 55.9443), (-3.1887, 55.9441)],
    ];
    let mut stronger = 0;
    for pts in layouts {
        let w = world(pts);
        let all: Vec<usize> = (0..pts.len()).collect();
        let mins = legs::leg_mins(&w, start, &all);
        let pairwise = bound::pairwise_bound(w.rules(), &mins);
        let shared = lower_bound(&w, start, &all, &mins).expect("tiny worlds are enumerated");
        let opt = brute_force_optimum(&w, start, 12);
        assert!(pairwise <= shared, "{pts:?}: pairwise {pairwise} > shared {shared}");
        assert!(shared <= opt, "{pts:?}: shared bound {shared} > optimum {opt}");
        stronger += usize::from(shared > pairwise);
    }
    assert!(stronger >= 2, "the shared point raised the bound on only {stronger} worlds");
}

#[test]
fn a_straight_pass_couples_its_legs_and_a_turn_back_does_not() {
    // On one line: the start, sensor A 6 moves east, B 6 moves further,
    // C between them.
    let s = Point::new(-3.1900, 55.9444);
    let w = world(&[(-3.1882, 55.9444), (-3.1864, 55.9444), (-3.1873, 55.9444)]);
    let mins = legs::leg_mins(&w, s, &[0, 1, 2]);
    let m = model(&w, s, &[0, 1, 2], &mins);
    // Start → A → B: reaching A's disk from the start in 6 moves leaves
    // the read point on its west half, 6 more moves from B's disk; 7
    // moves reach its east edge, 5 from B's: W = 12, pairwise 6 + 5.
    assert_eq!((m.p[0][1], m.p[1][2]), (6, 5));
    assert_eq!(m.delta(0, 1, 2), 1);
    // B → A → C turns back: the east edge of A's disk serves both legs.
    assert_eq!(m.delta(2, 1, 3), 0);
}

/// A seeded linear congruential stream: each call gives a number below `k`.
fn lcg(mut seed: u64) -> impl FnMut(u64) -> u32 {
    move |k: u64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) % k) as u32
    }
}

/// A random abstract instance of `n` sensors: leg costs 1..=6 and, when
/// `coupled`, coupling terms 0..=3.
#[allow(clippy::needless_range_loop)] // matrices by index
fn random_model(n: usize, coupled: bool, next: &mut impl FnMut(u64) -> u32) -> Model {
    let m = n + 1;
    let mut p = vec![vec![0u32; m]; m];
    for i in 0..m {
        for j in 0..m {
            if i != j {
                p[i][j] = 1 + next(6);
            }
        }
    }
    let delta = (0..m * m * m).map(|_| if coupled { next(4) } else { 0 }).collect();
    Model { n, p, delta }
}

/// The clusters' cuts are proper node sets holding the start (so each
/// is a valid subtour cut), and starting from them gives the optimum
/// of starting from none (the separation is exact), on random
/// instances the size of the LP's (more than 7 sensors).
#[test]
fn where_the_cuts_start_does_not_change_the_optimum() {
    let mut next = lcg(4242);
    for n in [8, 10, 13, 16] {
        for round in 0..3 {
            let model = random_model(n, round != 1, &mut next);
            let cuts = cluster_cuts(&model);
            assert!(!cuts.is_empty(), "n={n}: no clusters");
            for s in &cuts {
                let size = s.iter().filter(|&&v| v).count();
                assert!(s[0] && size < n + 1, "n={n}: cut {s:?}");
            }
            for coupling in [Coupling::Halved, Coupling::Split] {
                let from_clusters = lp_relaxation(&model, coupling, NEIGHBOURS).unwrap();
                let from_none = lp_from(&model, coupling, NEIGHBOURS, Vec::new()).unwrap();
                assert!(
                    (from_clusters - from_none).abs() < 1e-6,
                    "n={n} {coupling:?}: {from_clusters} from the clusters, {from_none} from none"
                );
            }
        }
    }
}

/// On random abstract instances the LP relaxation never exceeds the
/// enumerated minimum, and its cuts make it at least the relaxation of
/// the pairwise costs alone where the couplings vanish.
#[test]
#[allow(clippy::needless_range_loop)] // matrices by index
fn the_lp_never_exceeds_the_enumerated_minimum() {
    let mut next = lcg(99);
    for n in 2..=7usize {
        for round in 0..6 {
            let model = random_model(n, round % 2 == 0, &mut next);
            let lp = lp_relaxation(&model, Coupling::Halved, usize::MAX).expect("the LP solves");
            let opt = enumerate(&model, Coupling::Halved) as f64 / 2.0;
            assert!(lp <= opt + 1e-6, "n={n}: LP {lp} > optimum {opt}");
            let split = lp_relaxation(&model, Coupling::Split, usize::MAX).expect("the LP solves");
            let chain = enumerate(&model, Coupling::Split) as f64;
            assert!(split <= chain + 1e-6, "n={n}: split LP {split} > optimum {chain}");
            assert!(split >= lp - 1e-6, "n={n}: split LP {split} below the halved {lp}");
            assert!(chain >= opt, "n={n}: chain {chain} below the halved optimum {opt}");
            if round % 2 == 1 {
                // Without couplings, the subtour LP of a 3-node tour is exact.
                if n == 2 {
                    assert!((lp - opt).abs() < 1e-6, "n=2: LP {lp} vs {opt}");
                }
            }
        }
    }
}

/// A random instance that reads the same either way round: legs between
/// sensors cost the same both ways, every first leg `shift` more than the
/// way back, and every triple couples as its reverse.
#[allow(clippy::needless_range_loop)] // matrices by index
fn symmetric_model(n: usize, shift: u32, next: &mut impl FnMut(u64) -> u32) -> Model {
    let m = n + 1;
    let mut p = vec![vec![0u32; m]; m];
    for i in 0..m {
        for j in i + 1..m {
            p[j][i] = 1 + next(6);
            p[i][j] = if i == 0 { p[j][i] + shift } else { p[j][i] };
        }
    }
    let mut delta = vec![0u32; m * m * m];
    for b in 1..m {
        for a in 0..m {
            for c in a + 1..m {
                let d = next(4);
                delta[(a * m + b) * m + c] = d;
                delta[(c * m + b) * m + a] = d;
            }
        }
    }
    Model { n, p, delta }
}

/// On instances the same either way round the LP is solved on edges, and
/// its optimum is the one on arcs: equal with every neighbour listed, and
/// never below it with the nearest ones listed (the edges list a sensor's
/// nearest in either direction).
#[test]
fn on_a_model_the_same_either_way_the_edge_lp_is_the_arc_lp() {
    let mut next = lcg(777);
    for n in [8, 10, 13] {
        for shift in [0, 1] {
            let model = symmetric_model(n, shift, &mut next);
            assert_eq!(model.symmetric_shift(), Some(shift), "n={n}");
            for keep in [usize::MAX, NEIGHBOURS, 3] {
                let arcs =
                    lp_directed(&model, Coupling::Split, keep, cluster_cuts(&model)).unwrap();
                let edges = lp_from(&model, Coupling::Split, keep, cluster_cuts(&model)).unwrap();
                if keep == usize::MAX {
                    assert!(
                        (arcs - edges).abs() < 1e-6,
                        "n={n} +{shift}: {arcs} on arcs, {edges} on edges"
                    );
                } else {
                    assert!(edges > arcs - 1e-6, "n={n} +{shift} keep {keep}: {edges} < {arcs}");
                }
            }
        }
    }
    // And it never exceeds the enumerated minimum.
    for n in 3..=7 {
        let model = symmetric_model(n, 1, &mut next);
        let lp = lp_relaxation(&model, Coupling::Split, usize::MAX).unwrap();
        let chain = enumerate(&model, Coupling::Split) as f64;
        assert!(lp <= chain + 1e-6, "n={n}: edge LP {lp} > optimum {chain}");
    }
    // One leg that costs more one way is not the same either way round.
    let mut model = symmetric_model(8, 1, &mut next);
    model.p[3][5] += 1;
    assert_eq!(model.symmetric_shift(), None);
}

/// The campus rules (`ρ = L`) make every model the same either way round
/// but for one move, so the strong bound of a campus day is solved on edges.
#[test]
fn a_campus_day_reads_the_same_either_way_round_but_for_one_move() {
    let pts: Vec<(f64, f64)> = (0..12)
        .map(|k| {
            let t = k as f64;
            (-3.1920 + 0.0006 * t, 55.9430 + 0.00025 * ((t * 1.7).sin() + 1.0) * 5.0)
        })
        .collect();
    let w = world(&pts);
    let start = Point::new(-3.1880, 55.9444);
    let all: Vec<usize> = (0..pts.len()).collect();
    let mins = legs::leg_mins(&w, start, &all);
    let m = model(&w, start, &all, &mins);
    assert_eq!(m.symmetric_shift(), Some(1));
}
