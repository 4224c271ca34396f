//! Beam search over whole flights: from the start, read the sensors along a
//! given order and come back, one legal 0.0003 move at a time.
//!
//! Each layer holds the best `width` partial flights after `k` moves,
//! ranked by an estimate of the moves still needed (obstacle-avoiding
//! distances from `graph`). Every candidate move is checked exactly against
//! the confinement area and the zones before it is kept, so a result can
//! only contain legal moves, and a flight never oscillates: each layer is a
//! fresh ranking of whole partial flights, not a local controller.
//!
//! Reading rules: the next sensor of the order is read as soon as the drone
//! is in range of it (reading early never hurts), and a later unread sensor
//! in range can be read "on the way" instead and dropped from the rest of
//! the order; when both are possible both are tried. The flight ends as soon as every
//! sensor is read and the drone is within return range. Positions within a
//! small cell (and with the same progress) are merged so the beam stays
//! diverse. Where in each read disk to read is thereby chosen jointly with
//! the legs that follow.

use rustc_hash::FxHashSet;

use super::graph::Geodesic;
use crate::geometry::Heading;
use crate::geometry::Point;
use crate::world::{Rules, World};

/// One move of a found flight: heading and the sensor read after it.
pub type Step = (Heading, Option<usize>);

#[derive(Clone, Copy, Debug)]
struct Node {
    pos: Point,
    /// Index into the order of the first sensor not yet read.
    next: u16,
    /// Sensors after `next` already read on the way: bit `b` stands for
    /// order index `next + 1 + b` (a window of 64 past `next`).
    mask: u64,
    parent: u32,
    /// Index into the table of move vectors (for the rules' headings,
    /// `Heading::index`).
    heading: u16,
    /// Sensor read after this move, plus one (0: none).
    read: u16,
}

/// Settings for one beam search.
#[derive(Clone, Copy, Debug)]
pub struct BeamConfig {
    /// Partial flights kept per layer.
    pub width: usize,
    /// Side of the de-duplication cell, in degrees.
    pub cell: f64,
    /// Give up after this many moves.
    pub max_moves: usize,
}

/// The return is weighted a little above its estimate, so that the beam
/// heads home rather than wandering once every sensor is read.
const RETURN_WEIGHT: f64 = 1.05;

/// The extra weight `h` gives the leg being flown, over its estimate.
const LEG_EXTRA: f64 = 0.05;

/// Orders with a leg of more estimated moves than this weigh every later
/// leg by `1 + LEG_EXTRA` too (see `Estimates::new`). Unweighted, a leg of
/// `x` moves makes reading cost `LEG_EXTRA · x` plus up to a move of the
/// headings' lattice more than hovering beside the sensor gains, so `x`
/// must stay well under `1 / LEG_EXTRA` = 20: two sensors in open space
/// were not both read with legs of 20 and 21 moves at 20, nor of 21 to 30
/// at 30 (the test below); at 14 every length reads.
const LONG_LEG: f64 = 14.0;

/// How much of the two read ranges a leg between reads saves, in read
/// ranges, where sensors are dense (fleet sorties, `fleet::costs`, and the
/// long orders of `plan::search_orders`). Calibrated on flown sorties: where sensors are dense a flight
/// cannot read every sensor from the best side of its disk, so a leg of
/// `d` takes about `(d − 0.65 r)/L` moves, not the `(d − 2r)/L` of the
/// single-flight relaxation (city-400, 390 legs between consecutive reads
/// of flown sorties: mean error under 0.04 moves, and within 0.15 moves of
/// the mean for every distance from 1.5 to 5.5 moves). Routing city-400
/// with other discounts flies longer days: 0.3 gave 868–875 moves over
/// three seeds, 1.0 gave 887–991, 0.65 gives 860–869.
pub const LEG_DISCOUNT: f64 = 0.65;

/// Estimated moves between reading one sensor and reading the next, `d`
/// apart.
pub fn leg_estimate(rules: &Rules, d: f64) -> f64 {
    ((d - 2.0 * rules.read_range()) / rules.move_length()).max(1.0)
}

/// Estimated moves from reading the last sensor to being back, `d` from
/// the start.
pub fn ret_estimate(rules: &Rules, d: f64) -> f64 {
    ((d - rules.read_range() - rules.return_range()) / rules.move_length()).max(0.0)
}

/// Estimates used to rank partial flights along one order.
pub struct Estimates<'a> {
    world: &'a World,
    graph: &'a Geodesic,
    order: &'a [usize],
    /// `suffix[k]`: estimated moves from reading `order[k]` to the end.
    suffix: Vec<f64>,
    /// Target index in `graph` of the start.
    start_target: usize,
    /// Sensor positions sorted by longitude, with their order index.
    by_x: Vec<(f64, usize)>,
    /// `gain[k]`: estimated moves saved by not having to visit `order[k]`
    /// between its neighbours in the order; it picks which of several
    /// sensors in range to read on the way (`h` counts what reads on the
    /// way save with [`Estimates::saved`]).
    gain: Vec<f64>,
    /// The weight of every leg between sensors in `suffix` (1, or
    /// `1 + LEG_EXTRA` for orders with a long leg).
    weight: f64,
}

impl<'a> Estimates<'a> {
    /// Prepares estimates for reading `order` (sensor indices, which are
    /// also target indices of `graph`; the start is target `start_target`).
    pub fn new(
        world: &'a World,
        graph: &'a Geodesic,
        order: &'a [usize],
        start_target: usize,
    ) -> Estimates<'a> {
        let m = order.len();
        let rules = world.rules();
        // Unweighted leg estimates; `b == m` is the way back.
        let leg = |a: usize, b: usize| {
            if b < m {
                leg_estimate(rules, graph.between(order[a], order[b]))
            } else {
                ret_estimate(rules, graph.between(order[a], start_target))
            }
        };
        // `h` weighs the leg being flown by 1.05 (see there); where a later
        // leg is long, reading would raise `h` by 5 % of that leg and a
        // drone hovering beside the sensor would look closer to done than
        // one that read it (seen with legs of 50 moves in a city). Such
        // orders weigh the later legs alike (see `LONG_LEG`). The campus
        // flights of the 731 real days are unchanged by it (byte for byte
        // at 14 as at 30 moves).
        let weight = if (1..m).any(|k| leg(k - 1, k) > LONG_LEG) { 1.0 + LEG_EXTRA } else { 1.0 };
        let mut by_x: Vec<(f64, usize)> =
            order.iter().enumerate().map(|(k, &s)| (world.sensors()[s].position.x, k)).collect();
        by_x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let gain = (0..m)
            .map(|k| if k == 0 { 0.0 } else { leg(k - 1, k) + leg(k, k + 1) - leg(k - 1, k + 1) })
            .collect();
        let mut est = Estimates {
            world,
            graph,
            order,
            suffix: vec![0.0; m + 1],
            start_target,
            by_x,
            gain,
            weight,
        };
        // The way back is weighted as in `h` once everything is read:
        // otherwise, with a long way home, a drone hovering just short of
        // the last sensor looks closer to done than one that has read it,
        // and the beam never reads it.
        for k in (0..m).rev() {
            est.suffix[k] = est.leg_weighted(k, k + 1) + est.suffix[k + 1];
        }
        est
    }

    /// The leg from reading `order[a]` to reading `order[b]` (or, for
    /// `b == m`, to being back) as `suffix` weighs it.
    fn leg_weighted(&self, a: usize, b: usize) -> f64 {
        let rules = self.world.rules();
        if b < self.order.len() {
            self.weight * leg_estimate(rules, self.graph.between(self.order[a], self.order[b]))
        } else {
            RETURN_WEIGHT
                * ret_estimate(rules, self.graph.between(self.order[a], self.start_target))
        }
    }

    /// The estimated moves saved by the on-the-way reads in `mask` (a
    /// window past `next`): `suffix[next]` less the legs of the order with
    /// those sensors left out. Each run of consecutive reads `i..=j` is
    /// cut out whole, its neighbours `i − 1` and `j + 1` (unread, or the
    /// way back) joined by one leg, so a run of several reads is not
    /// counted as several independent shortcuts.
    fn saved(&self, next: usize, mask: u64) -> f64 {
        let mut s = 0.0;
        let mut bits = mask;
        while bits != 0 {
            let i = next + 1 + bits.trailing_zeros() as usize;
            let run = (bits >> bits.trailing_zeros()).trailing_ones() as usize;
            let j = i + run - 1;
            // `suffix[m]` is 0, so this holds for a run ending the order too.
            let path = self.suffix[i - 1] - self.suffix[j + 1];
            s += path - self.leg_weighted(i - 1, j + 1);
            // Clear the run's bits.
            let lo = bits.trailing_zeros();
            let run_mask = if run >= 64 { u64::MAX } else { ((1u64 << run) - 1) << lo };
            bits &= !run_mask;
        }
        s
    }

    /// Estimated moves to finish from `pos` with `next` the first unread.
    fn h(&self, pos: Point, next: usize, mask: u64) -> f64 {
        let rules = self.world.rules();
        if next < self.order.len() {
            let d = self.graph.to_target(self.world, pos, self.order[next]);
            let x = (d - rules.read_range()) / rules.move_length();
            x.max(1.0) + LEG_EXTRA * x.max(0.0) + self.suffix[next] - self.saved(next, mask)
        } else {
            let d = self.graph.to_target(self.world, pos, self.start_target);
            ((d - rules.return_range()) / rules.move_length()).max(0.0) * RETURN_WEIGHT
        }
    }

    /// The sensors after `next` (order indices, not yet read) that a move
    /// from `pos` could bring in read range, in `by_x` order: a superset,
    /// so that [`Estimates::on_the_way`] over them equals a search of all.
    fn within_a_move(&self, pos: Point, next: usize, mask: u64, out: &mut Vec<usize>) {
        out.clear();
        let rules = self.world.rules();
        // A move is one move length long; the margin covers rounding many
        // times over.
        let reach = (rules.read_range() + rules.move_length()) * 1.001;
        let lo = self.by_x.partition_point(|&(x, _)| x < pos.x - reach);
        for &(x, k) in &self.by_x[lo..] {
            if x > pos.x + reach {
                break;
            }
            // Only the window of 64 order positions past `next`.
            if k <= next || k - next > 64 || mask & (1u64 << (k - next - 1)) != 0 {
                continue;
            }
            let s = self.world.sensors()[self.order[k]].position;
            if pos.dist2(s) < reach * reach {
                out.push(k);
            }
        }
    }

    /// The best of `near` (from [`Estimates::within_a_move`]) that `pos`
    /// can read: the largest gain, the first on ties.
    fn on_the_way(&self, pos: Point, near: &[usize]) -> Option<usize> {
        let mut best: Option<usize> = None;
        let rules = self.world.rules();
        for &k in near {
            let s = self.world.sensors()[self.order[k]].position;
            if rules.in_read_range(pos, s) && best.is_none_or(|b| self.gain[k] > self.gain[b]) {
                best = Some(k);
            }
        }
        best
    }
}

/// Searches for the shortest flight reading every sensor of `est`'s order
/// and returning to `start`. Returns the steps, or `None` if the beam died
/// or ran out of moves.
pub fn search(est: &Estimates, start: Point, cfg: &BeamConfig) -> Option<Vec<Step>> {
    search_or_stuck(est, start, cfg).ok()
}

/// Where a beam that did not finish got stuck.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stuck {
    /// The sensor (world index) the best partial flight of the last layer
    /// still had to read first; `None` when it had read them all (it could
    /// not get home) or the beam died at the start.
    pub at: Option<usize>,
}

/// [`search`], saying on failure which sensor the beam could not get to:
/// a beam that runs out of moves hovers at the one sensor it cannot reach
/// (fleet sorties on real blocks), so the fleet's repair can move that
/// sensor instead of guessing.
pub fn search_or_stuck(
    est: &Estimates,
    start: Point,
    cfg: &BeamConfig,
) -> Result<Vec<Step>, Stuck> {
    let rules = est.world.rules();
    let steps: Vec<(f64, f64)> = Heading::ALL.iter().map(|&h| rules.step(h)).collect();
    let layers = layers(est, start, cfg, &steps)?;
    Ok(backtrack(&layers))
}

/// The moves the same beam needs along `est`'s order when a move may go
/// `directions` evenly spaced ways (all of the rules' move length) instead
/// of the rules' 36 headings: a research measure of what the 10° headings
/// cost (`examples/wide_trial.rs`, `DIRS`). Only the count is returned:
/// such a flight is not a legal one.
pub fn moves_with_directions(
    est: &Estimates,
    start: Point,
    cfg: &BeamConfig,
    directions: u16,
) -> Option<usize> {
    let l = est.world.rules().move_length();
    let steps: Vec<(f64, f64)> = (0..directions)
        .map(|i| {
            // As the rules build their table, so 36 gives the same moves.
            let rad = (f64::from(i) * 360.0 / f64::from(directions)).to_radians();
            (l * rad.cos(), l * rad.sin())
        })
        .collect();
    layers(est, start, cfg, &steps).ok().map(|layers| layers.len() - 1)
}

/// The beam itself, over the move vectors `steps` (at most `u16::MAX`):
/// every layer of partial flights up to the one holding the finished
/// flight (alone), or where it got stuck if the beam died or ran out of
/// moves.
fn layers(
    est: &Estimates,
    start: Point,
    cfg: &BeamConfig,
    steps: &[(f64, f64)],
) -> Result<Vec<Vec<Node>>, Stuck> {
    let order = est.order;
    let m = order.len();
    let sensors = est.world.sensors();
    let rules = est.world.rules();
    let max_moves = cfg.max_moves.min(rules.max_moves());
    let root = Node { pos: start, next: 0, mask: 0, parent: u32::MAX, heading: 0, read: 0 };
    let mut layers: Vec<Vec<Node>> = vec![vec![root]];
    let mut cands: Vec<(f64, Node)> = Vec::with_capacity(cfg.width * steps.len());
    let mut seen: FxHashSet<(u16, u64, i64, i64)> = FxHashSet::default();
    let inv_cell = 1.0 / cfg.cell;
    let mut near: Vec<usize> = Vec::new();
    // The layers are sorted best first: the first node of the last one is
    // the best partial flight.
    let stuck = |layers: &[Vec<Node>]| Stuck {
        at: layers
            .last()
            .and_then(|l| l.first())
            .and_then(|n| order.get(usize::from(n.next)).copied()),
    };
    for _depth in 0..max_moves {
        let layer = layers.last().ok_or(Stuck { at: None })?;
        cands.clear();
        for (pi, node) in layer.iter().enumerate() {
            let next = usize::from(node.next);
            if next < m {
                est.within_a_move(node.pos, next, node.mask, &mut near);
            }
            for (hi, &(dx, dy)) in steps.iter().enumerate() {
                let to = Point::new(node.pos.x + dx, node.pos.y + dy);
                if !est.graph.move_is_legal(est.world, node.pos, to) {
                    continue;
                }
                let reads_next = next < m && rules.in_read_range(to, sensors[order[next]].position);
                let early = if next < m { est.on_the_way(to, &near) } else { None };
                // Reading the next sensor, or one further along the order
                // that is in range now; when both are possible, both are
                // tried (the other may still be in range after the next move).
                let mut options: [Option<(usize, u64, u16)>; 2] = [None, None];
                if reads_next {
                    // The new first unread skips the on-the-way reads right
                    // after `next`; the window shifts with it.
                    let skip = node.mask.trailing_ones() as usize;
                    let k = (next + 1 + skip).min(m);
                    let shift = k - next;
                    let mask = if shift >= 64 { 0 } else { node.mask >> shift };
                    options[0] = Some((k, mask, order[next] as u16 + 1));
                }
                if let Some(k) = early {
                    let bit = 1u64 << (k - next - 1);
                    options[1] = Some((next, node.mask | bit, order[k] as u16 + 1));
                }
                if options == [None, None] {
                    options[0] = Some((next, node.mask, 0));
                }
                for (next, mask, read) in options.into_iter().flatten() {
                    let child = Node {
                        pos: to,
                        next: next as u16,
                        mask,
                        parent: pi as u32,
                        heading: hi as u16,
                        read,
                    };
                    if next == m && rules.in_return_range(to, start) {
                        layers.push(vec![child]);
                        return Ok(layers);
                    }
                    cands.push((est.h(to, next, mask), child));
                }
            }
        }
        if cands.is_empty() {
            return Err(stuck(&layers));
        }
        let keep = (cfg.width * 4).min(cands.len());
        if keep < cands.len() {
            cands.select_nth_unstable_by(keep - 1, |a, b| a.0.total_cmp(&b.0));
            cands.truncate(keep);
        }
        cands.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.parent.cmp(&b.1.parent))
                .then(a.1.heading.cmp(&b.1.heading))
                .then(a.1.read.cmp(&b.1.read))
        });
        seen.clear();
        let mut new_layer = Vec::with_capacity(cfg.width);
        for (_, c) in &cands {
            // Truncating casts, not floor: a consistent cell either way, and
            // much cheaper.
            let key = (c.next, c.mask, (c.pos.x * inv_cell) as i64, (c.pos.y * inv_cell) as i64);
            if seen.insert(key) {
                new_layer.push(*c);
                if new_layer.len() == cfg.width {
                    break;
                }
            }
        }
        layers.push(new_layer);
    }
    Err(stuck(&layers))
}

fn backtrack(layers: &[Vec<Node>]) -> Vec<Step> {
    let mut steps = Vec::with_capacity(layers.len());
    let mut depth = layers.len() - 1;
    let mut idx = 0usize;
    while depth > 0 {
        let node = layers[depth][idx];
        let read = (node.read > 0).then(|| usize::from(node.read) - 1);
        steps.push((Heading::ALL[usize::from(node.heading)], read));
        idx = node.parent as usize;
        depth -= 1;
    }
    steps.reverse();
    steps
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;
    use crate::plan::graph::Kind;
    use crate::world::{Reading, Sensor, CONFINEMENT, MAX_MOVES};

    /// With on-the-way reads in `mask`, `h` counts the rest of the order
    /// as the legs between the sensors still unread: `suffix[next] −
    /// saved` is exactly that sum, for every `next` and every mask,
    /// including runs of several reads (counted once per leg, where the
    /// old per-sensor gains counted each read as a separate shortcut and
    /// made states that had pulled a run forward look too good: a wide
    /// beam then filled with them and died).
    #[test]
    fn saved_moves_are_the_legs_left_out_of_the_order() {
        let area = crate::geometry::Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let spots = [
            (0.002, 0.002),
            (0.0025, 0.0031),
            (0.0041, 0.0029),
            (0.0049, 0.0052),
            (0.0061, 0.0048),
            (0.0072, 0.0071),
            (0.0058, 0.0083),
            (0.0033, 0.0079),
        ];
        let world = World::new(Sensor::at(&spots), vec![], area).unwrap();
        let start = Point::new(0.005, 0.001);
        let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
        targets.push(start);
        let graph = Geodesic::new(Kind::Planning, &world, &targets);
        let order = [3, 0, 5, 1, 7, 2, 6, 4];
        let est = Estimates::new(&world, &graph, &order, order.len());
        let m = order.len();
        for next in 0..m {
            let width = m - next - 1;
            for mask in 0..(1u64 << width) {
                let mut unread = vec![next];
                unread.extend((next + 1..m).filter(|&k| mask & (1 << (k - next - 1)) == 0));
                unread.push(m);
                let legs: f64 = unread.windows(2).map(|w| est.leg_weighted(w[0], w[1])).sum();
                let h_rest = est.suffix[next] - est.saved(next, mask);
                assert!(
                    (h_rest - legs).abs() < 1e-9,
                    "next {next} mask {mask:b}: {h_rest} against {legs}"
                );
            }
        }
    }

    /// The research variant over evenly spaced headings is the same beam:
    /// with 36 it flies exactly the legal search's moves, and with finer
    /// headings it finishes too, within two moves of it.
    #[test]
    fn the_beam_over_36_even_headings_is_the_legal_beam() {
        let area = crate::geometry::Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let spots = [(0.002, 0.002), (0.0041, 0.0029), (0.0061, 0.0048), (0.0033, 0.0079)];
        let world = World::new(Sensor::at(&spots), vec![], area).unwrap();
        let start = Point::new(0.005, 0.001);
        let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
        targets.push(start);
        let graph = Geodesic::new(Kind::Planning, &world, &targets);
        let order = [0, 1, 3, 2];
        let est = Estimates::new(&world, &graph, &order, order.len());
        for width in [1, 6, 40] {
            let cfg = BeamConfig { width, cell: 2e-5, max_moves: MAX_MOVES };
            let legal = search(&est, start, &cfg).expect("a flight").len();
            assert_eq!(moves_with_directions(&est, start, &cfg, 36), Some(legal));
            let fine = moves_with_directions(&est, start, &cfg, 360).expect("a flight");
            assert!(fine <= legal + 2, "width {width}: {fine} against {legal}");
        }
    }

    /// One sensor 0.0066 west of the start, nothing in the way: a long way
    /// home after the only read. The beam used to hover just short of the
    /// sensor (that looked closer to done than having read it) until it ran
    /// out of moves.
    #[test]
    fn a_long_way_home_after_the_last_read_does_not_stop_the_beam_reading() {
        let s = Point::new(-3.191458532500938, 55.943571967960125);
        let start = Point::new(-3.184894085339886, 55.94295183927689);
        let sensor = Sensor {
            location: "a.b.c".into(),
            position: s,
            battery: 50.0,
            reading: Reading::Value(1.0),
        };
        let world = World::new(vec![sensor], vec![], CONFINEMENT).unwrap();
        let graph = Geodesic::new(Kind::Planning, &world, &[s, start]);
        let order = [0];
        let est = Estimates::new(&world, &graph, &order, 1);
        for width in [1, 6, 48] {
            let cfg = BeamConfig { width, cell: 2e-5, max_moves: MAX_MOVES };
            let steps = search(&est, start, &cfg).expect("a flight");
            assert_eq!(steps.iter().filter(|(_, r)| r.is_some()).count(), 1);
            // Straight there and back: about 2 × 0.0066 / 0.0003 moves.
            assert!(steps.len() <= 46, "width {width}: {} moves", steps.len());
        }
    }

    /// The same for every length of the leg after the first read, 8 to 45
    /// moves (see `LONG_LEG`). With the threshold at 30 moves, legs of 21
    /// to 30 left the beam hovering (a built Kotka world: 17 of 40 sortie
    /// flights failed, 1,108 moves in 121 s; at 14, 927 moves in 29 s with
    /// none failing); at 20, legs of 20 and 21.
    #[test]
    fn no_leg_length_after_a_read_stops_the_beam_reading() {
        let area = crate::geometry::Rect { min_x: 0.0, min_y: 0.0, max_x: 0.03, max_y: 0.03 };
        let start = Point::new(0.004, 0.008);
        for moves in 8..=45 {
            let b = 0.004 + moves as f64 * 0.0003;
            let world =
                World::new(Sensor::at(&[(0.004, 0.005), (b, 0.005)]), vec![], area).unwrap();
            let targets = [world.sensors()[0].position, world.sensors()[1].position, start];
            let graph = Geodesic::new(Kind::Planning, &world, &targets);
            let order = [0, 1];
            let est = Estimates::new(&world, &graph, &order, 2);
            let cfg = BeamConfig { width: 6, cell: 2e-5, max_moves: MAX_MOVES };
            let steps = search(&est, start, &cfg);
            let reads = steps.map(|s| s.iter().filter(|(_, r)| r.is_some()).count());
            assert_eq!(reads, Some(2), "a leg of {moves} moves after the first read");
        }
    }

    /// Two sensors 50 moves apart, the depot between them off to one side:
    /// reading the first raised `h` by 5 % of the long leg after it, so the
    /// beam hovered beside the first sensor until it ran out of moves (a
    /// fleet sortie then failed, and a single flight fell back to the
    /// greedy flier: 111 moves instead of 110).
    #[test]
    fn a_long_leg_after_a_read_does_not_stop_the_beam_reading() {
        let area = crate::geometry::Rect { min_x: 0.0, min_y: 0.0, max_x: 0.02, max_y: 0.02 };
        let world =
            World::new(Sensor::at(&[(0.018, 0.002), (0.017, 0.017)]), vec![], area).unwrap();
        let start = Point::new(0.012, 0.011);
        let targets = [world.sensors()[0].position, world.sensors()[1].position, start];
        let graph = Geodesic::new(Kind::Planning, &world, &targets);
        for order in [[0, 1], [1, 0]] {
            let est = Estimates::new(&world, &graph, &order, 2);
            let cfg = BeamConfig { width: 6, cell: 2e-5, max_moves: MAX_MOVES };
            let steps = search(&est, start, &cfg).expect("a flight");
            assert_eq!(steps.iter().filter(|(_, r)| r.is_some()).count(), 2);
            assert!(steps.len() <= 112, "{order:?}: {} moves", steps.len());
        }
    }
}
