//! Splicing sensors into other sorties' flights. A sensor is read by a
//! detour from a position another sortie already flies through: out by
//! the shortest way the breadth-first search finds, back by the same
//! moves reversed, and on with the rest of that flight unchanged; or, where
//! a move of that flight already ends within read range and reads nothing,
//! there, for no move at all. Used twice:
//! - `splice_loners`: a sensor no route kept (its flight got stuck before
//!   it, or no depot reaches it by the estimates), before it is flown
//!   alone, where the detour adds fewer moves than any sortie of its own
//!   could take;
//! - `dissolve_small`: once every sortie is flown, a sortie of a few reads
//!   (a single sensor's above all) whose sensors all go to detours adding
//!   fewer moves in all than it flies. This runs before the offers of
//!   `absorb_singles`, which fly a host's whole route again: a
//!   breadth-first search per host is far cheaper than a flight, and it
//!   also reaches sensors in notches that only the breadth-first fallback
//!   reaches, which are never offered.
//!
//! Taken only where it saves moves and the host stays within the limit;
//! the host's flight is rebuilt move by move in the full world, so a splice
//! is legal or not taken. No orders are planned here (the host's reads
//! stay as they were) and nothing is written.

use rayon::prelude::*;

use super::bound::sortie_floor;
use super::costs::Costs;
use super::sortie::{estimate_along, FleetStats, Sortie};
use crate::flight::{Flight, FlightBuilder};
use crate::geometry::Heading;
use crate::plan::fallback;
use crate::world::World;

/// Sorties of at most this many reads are tried for dissolving: every
/// sensor of theirs spliced into other sorties' flights. Longer ones
/// cannot give up their moves to detours there and back.
const DISSOLVE_READS: usize = 6;

/// Dissolves every sortie of at most [`DISSOLVE_READS`] reads whose
/// sensors other sorties' flights can all read by detours adding fewer
/// moves in all than it flies: each sensor, in its read order, goes to the
/// host whose detour adds fewest (the earlier sortie on a tie). Sorties
/// are taken by their number of reads, then their first read sensor, so a
/// host's new flight is the one the next sensor is spliced into.
/// Deterministic: every host is tried, whatever the number of threads.
pub(super) fn dissolve_small(
    world: &World,
    costs: &Costs,
    sorties: &mut Vec<Sortie>,
    stats: &mut FleetStats,
) {
    let mut small: Vec<(usize, usize)> = sorties
        .iter()
        .map(|s| s.flight.read_order())
        .filter(|r| !r.is_empty() && r.len() <= DISSOLVE_READS)
        .map(|r| (r.len(), *r.iter().min().expect("not empty")))
        .collect();
    small.sort_unstable();
    for (n, first) in small {
        // Still flying as it was (an earlier one may have been spliced in).
        let Some(own) =
            sorties.iter().position(|s| s.flight.reads() == n && s.flight.was_read(first))
        else {
            continue;
        };
        // Adding as many moves as the sortie flies saves nothing.
        let mut most = sorties[own].flight.moves().len().saturating_sub(1);
        let mut trial: Vec<Sortie> = sorties.clone();
        let mut all = true;
        for i in sorties[own].flight.read_order() {
            let Some((k, f)) = best_host(world, &trial, Some(own), i, most) else {
                all = false;
                break;
            };
            most -= f.moves().len() - trial[k].flight.moves().len();
            trial[k].estimate = estimate_along(costs, trial[k].depot, &f);
            trial[k].flight = f;
        }
        if all {
            trial.remove(own);
            *sorties = trial;
            stats.sensors_spliced += n;
        }
    }
}

/// Reads each of `loners` (sensors no route kept, before any is flown
/// alone) by a detour from one of `sorties` where that takes fewer moves
/// than any sortie of its own could (`sortie_floor`): no flight alone is
/// needed then, which costs far more than a breadth-first search (and the
/// full planner's fallback, where the order search fails, more still).
/// Returns the loners left, in order.
pub(super) fn splice_loners(
    world: &World,
    costs: &Costs,
    sorties: &mut [Sortie],
    loners: &[usize],
    stats: &mut FleetStats,
) -> Vec<usize> {
    let mut left = Vec::new();
    for &i in loners {
        let most = sortie_floor(world, world.sensors()[i].position).saturating_sub(1);
        match best_host(world, sorties, None, i, most) {
            Some((k, f)) => {
                sorties[k].estimate = estimate_along(costs, sorties[k].depot, &f);
                sorties[k].flight = f;
                stats.sensors_spliced += 1;
            }
            None => left.push(i),
        }
    }
    left
}

/// Of `sorties` but `own`, the one whose flight reads sensor `i` by the
/// detour adding fewest moves, at most `most` (the earlier on a tie), and
/// its new flight. Every host is tried, in parallel; the choice does not
/// depend on the number of threads.
fn best_host(
    world: &World,
    sorties: &[Sortie],
    own: Option<usize>,
    i: usize,
    most: usize,
) -> Option<(usize, Flight)> {
    let tried: Vec<(usize, Option<Flight>)> = (0..sorties.len())
        .into_par_iter()
        .filter(|&k| Some(k) != own)
        .map(|k| (k, spliced(world, &sorties[k].flight, i, most)))
        .collect();
    let mut best: Option<(usize, usize, Flight)> = None; // (added, host, flight)
    for (k, f) in tried {
        if let Some(f) = f {
            let added = f.moves().len() - sorties[k].flight.moves().len();
            if best.as_ref().is_none_or(|b| added < b.0) {
                best = Some((added, k, f));
            }
        }
    }
    best.map(|(_, k, f)| (k, f))
}

/// Flight `host` with sensor `sensor` read on the way, adding at most
/// `most` moves and keeping within the move limit: read at the end of a
/// move that reads nothing yet, if one ends in range; otherwise by the
/// shortest detour the breadth-first search finds from a position of the
/// flight, there and back. `None` when there is none, or when the rebuilt
/// flight is refused (a move that grazes a zone within rounding, say) or
/// no longer returns.
fn spliced(world: &World, host: &Flight, sensor: usize, most: usize) -> Option<Flight> {
    let rules = world.rules();
    let s = world.sensors()[sensor].position;
    let moves = host.moves();
    if host.was_read(sensor) {
        return None;
    }
    if let Some(j) = moves.iter().position(|m| m.read.is_none() && rules.in_read_range(m.to, s)) {
        return rebuilt(world, host, j + 1, &[], sensor);
    }
    let depth = (rules.max_moves().saturating_sub(moves.len()) / 2).min(most / 2);
    if depth == 0 {
        return None;
    }
    // Only positions the detour can get within read range from.
    let reach = depth as f64 * rules.move_length() + rules.read_range();
    let (at, starts): (Vec<usize>, Vec<_>) =
        host.positions().into_iter().enumerate().filter(|(_, p)| p.dist(s) < reach).unzip();
    let (k, out) = fallback::detour(world, &starts, sensor, depth)?;
    rebuilt(world, host, at[k], &out, sensor)
}

/// `host`'s first `j` moves, then `out` (reading `sensor` at its end) and
/// `out` reversed back, then the rest of `host`'s moves; an empty `out`
/// reads `sensor` at the end of move `j` (counted from 1) instead. `None`
/// if a step is refused or the flight no longer ends within return range.
fn rebuilt(
    world: &World,
    host: &Flight,
    j: usize,
    out: &[Heading],
    sensor: usize,
) -> Option<Flight> {
    let detour = |b: &mut FlightBuilder| -> Option<()> {
        for (n, &h) in out.iter().enumerate() {
            b.step(h, (n + 1 == out.len()).then_some(sensor)).ok()?;
        }
        for &h in out.iter().rev() {
            b.step(h.opposite(), None).ok()?;
        }
        Some(())
    };
    let moves = host.moves();
    let mut b = FlightBuilder::new(world, host.start()).ok()?;
    for (n, m) in moves.iter().enumerate() {
        if n == j {
            detour(&mut b)?;
        }
        let read = if out.is_empty() && n + 1 == j { Some(sensor) } else { m.read };
        b.step(m.heading, read).ok()?;
    }
    if j == moves.len() {
        detour(&mut b)?;
    }
    let f = b.finish();
    f.returned().then_some(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Area, Point, Rect};
    use crate::world::{Depot, Rules, Sensor, WorldParts};

    /// Open ground, a depot at (0.005, 0.005) and sensors at `sensors`;
    /// campus rules but `max_moves`.
    fn world(sensors: &[(f64, f64)], max_moves: usize) -> World {
        let c = Rules::campus();
        World::build(WorldParts {
            sensors: Sensor::at(sensors),
            zones: vec![],
            area: Area::rect(Rect { min_x: 0.0, min_y: 0.0, max_x: 0.02, max_y: 0.02 }),
            rules: Rules::new(c.move_length(), c.read_range(), c.return_range(), max_moves)
                .unwrap(),
            depots: vec![Depot { name: "d".into(), position: Point::new(0.005, 0.005) }],
            name: None,
            date: None,
        })
        .unwrap()
    }

    /// A sortie from the depot flying `legs` (heading, moves) in turn and
    /// reading `reads` (move number from 1, sensor).
    fn sortie(w: &World, legs: &[(u16, usize)], reads: &[(usize, usize)]) -> Sortie {
        let mut b = FlightBuilder::new(w, w.depots()[0].position).unwrap();
        let headings = legs.iter().flat_map(|&(h, n)| std::iter::repeat_n(h, n));
        for (n, h) in headings.enumerate() {
            let read = reads.iter().find(|r| r.0 == n + 1).map(|r| r.1);
            b.step(Heading::new(h).unwrap(), read).unwrap();
        }
        let flight = b.finish();
        assert!(flight.returned());
        Sortie { depot: 0, flight, estimate: None, alone: false }
    }

    /// [`dissolve_small`] on `sorties`, and its figures.
    fn dissolve(w: &World, sorties: &mut Vec<Sortie>) -> FleetStats {
        let mut stats = FleetStats::default();
        dissolve_small(w, &Costs::new(w), sorties, &mut stats);
        stats
    }

    /// Sensor 0 due north, 10 moves out; sensor 1 two moves east of the
    /// fifth position on the way; the host flies north and straight back.
    fn day(max_moves: usize) -> (World, Vec<Sortie>) {
        let w = world(&[(0.005, 0.008), (0.0057, 0.0065)], max_moves);
        let host = sortie(&w, &[(90, 10), (270, 10)], &[(10, 0)]);
        let alone = sortie(&w, &[(90, 5), (0, 2), (180, 2), (270, 5)], &[(7, 1)]);
        (w, vec![host, alone])
    }

    #[test]
    fn a_lone_sensor_is_read_by_a_detour_from_a_flight_passing_near() {
        let (w, mut sorties) = day(150);
        let stats = dissolve(&w, &mut sorties);
        assert_eq!(sorties.len(), 1, "the lone sortie is gone");
        let f = &sorties[0].flight;
        // Two moves out and two back beat the 14 moves flown alone.
        assert_eq!(f.moves().len(), 24);
        assert!(f.was_read(0) && f.was_read(1) && f.returned());
        assert_eq!(stats.sensors_spliced, 1);
        assert!(sorties[0].estimate.is_some());
    }

    /// A host like `day`'s reading sensors 3 and 2 on its way north, and a
    /// sortie of 22 moves reading sensor 0 (two moves east of the host's
    /// fifth position) and sensor 1 (two moves west of its seventh). The
    /// small sortie comes first: both read two, and its first sensor is 0.
    fn two_reads(max_moves: usize) -> (World, Vec<Sortie>) {
        let w = world(
            &[(0.0057, 0.0065), (0.0043, 0.0071), (0.005, 0.008), (0.005, 0.0074)],
            max_moves,
        );
        let host = sortie(&w, &[(90, 10), (270, 10)], &[(8, 3), (10, 2)]);
        let legs = [(90, 5), (0, 2), (180, 2), (90, 2), (180, 2), (0, 2), (270, 7)];
        let small = sortie(&w, &legs, &[(7, 0), (13, 1)]);
        (w, vec![host, small])
    }

    #[test]
    fn a_small_sortie_is_dissolved_into_detours_only_if_all_its_sensors_go() {
        let (w, mut sorties) = two_reads(150);
        let stats = dissolve(&w, &mut sorties);
        assert_eq!(sorties.len(), 1);
        let f = &sorties[0].flight;
        assert!((0..4).all(|i| f.was_read(i)) && f.returned());
        // Two detours of two moves there and two back.
        assert_eq!((f.moves().len(), stats.sensors_spliced), (28, 2));
        // Room for the first detour only: nothing moves.
        let (w, mut sorties) = two_reads(25);
        let stats = dissolve(&w, &mut sorties);
        let moves: Vec<usize> = sorties.iter().map(|s| s.flight.moves().len()).collect();
        assert_eq!((moves, stats.sensors_spliced), (vec![20, 22], 0));
    }

    #[test]
    fn no_splice_overruns_the_move_limit_or_saves_nothing() {
        // The host may grow by 3 moves: a detour there and back takes 4.
        let (w, mut sorties) = day(23);
        let before: Vec<usize> = sorties.iter().map(|s| s.flight.moves().len()).collect();
        let stats = dissolve(&w, &mut sorties);
        let after: Vec<usize> = sorties.iter().map(|s| s.flight.moves().len()).collect();
        assert_eq!((after, stats.sensors_spliced), (before, 0));
        // A detour of 4 would not beat a lone sortie of 4 moves.
        let (w, sorties) = day(150);
        assert_eq!(spliced(&w, &sorties[0].flight, 1, 3), None);
        assert_eq!(spliced(&w, &sorties[0].flight, 1, 4).map(|f| f.moves().len()), Some(24));
    }

    #[test]
    fn a_loner_is_spliced_before_its_flight_only_where_no_sortie_alone_is_as_short() {
        // Sensor 1 as above; sensor 2 west of the depot, where the host's
        // only near position is the depot itself: a detour there is a whole
        // sortie alone.
        let w = world(&[(0.005, 0.008), (0.0057, 0.0065), (0.003, 0.005)], 150);
        // Out 5 and back 4 moves at least to sensor 1, 6 and 5 to sensor 2.
        let floor = |i: usize| sortie_floor(&w, w.sensors()[i].position);
        assert_eq!((floor(1), floor(2)), (9, 11));
        let mut sorties = vec![sortie(&w, &[(90, 10), (270, 10)], &[(10, 0)])];
        let mut stats = FleetStats::default();
        let left = splice_loners(&w, &Costs::new(&w), &mut sorties, &[1, 2], &mut stats);
        assert_eq!(left, vec![2]);
        assert_eq!(stats.sensors_spliced, 1);
        let f = &sorties[0].flight;
        assert!(f.was_read(1) && !f.was_read(2) && f.returned());
        assert_eq!(f.moves().len(), 24);
    }

    #[test]
    fn a_move_already_in_range_reads_the_sensor_for_no_move() {
        // Sensor 1 is 0.0001 east of the host's fourth position.
        let w = world(&[(0.005, 0.008), (0.0051, 0.0062)], 150);
        let host = sortie(&w, &[(90, 10), (270, 10)], &[(10, 0)]);
        let alone = sortie(&w, &[(90, 4), (270, 4)], &[(4, 1)]);
        let mut sorties = vec![host, alone];
        dissolve(&w, &mut sorties);
        assert_eq!(sorties.len(), 1);
        let f = &sorties[0].flight;
        assert_eq!(f.moves().len(), 20);
        assert_eq!(f.moves()[3].read, Some(1));
    }
}
