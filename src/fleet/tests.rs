//! The planner's own steps, with knobs the command line does not offer.

use super::*;
use crate::generate::{generate_city, CityParams};
use crate::geometry::Heading;

/// Total moves, and how often each sensor is read, over a plan.
fn reads(plan: &FleetPlan, sensors: usize) -> (usize, Vec<usize>) {
    let mut read = vec![0; sensors];
    for s in &plan.sorties {
        for m in s.flight.moves() {
            if let Some(i) = m.read {
                read[i] += 1;
            }
        }
    }
    (plan.sorties.iter().map(|s| s.flight.moves().len()).sum(), read)
}

/// The default effort's second search (`PASS_FLIGHTS`) against the same
/// knobs without it, on small generated cities whose short move limit
/// makes days of several sorties (both plans of each, about 11 s): a pass
/// that is not flown, or flown and not kept, leaves the day exactly as it
/// was (the routes and flights are restored); one that is kept reads every
/// sensor the other plan reads, within the limit; and some passes are
/// flown and kept, so the first two claims are about something.
#[test]
fn the_default_pass_is_kept_only_whole_and_otherwise_changes_nothing() {
    let default = Knobs::of(Effort::Default);
    assert_eq!((default.passes, default.pass_flights), (1, Some(PASS_FLIGHTS)));
    let without = Knobs { passes: 0, ..default };
    let (mut flown, mut kept) = (0, 0);
    // 50 sensors, 2 depots, sorties of at most 40 moves: 4 or 5 sorties a
    // day; seeds 0, 1 and 3 keep a pass, seed 4 flies one and drops it.
    for seed in 0..5u64 {
        let params = CityParams { depots: Some(2), ..CityParams::new(50, seed) };
        let world = generate_city(&params).with_max_moves(40);
        let cfg = FleetConfig { seed, effort: Effort::Default };
        let a = plan_with_knobs(&world, &cfg, default, None, &|_, _| {}).unwrap();
        let b = plan_with_knobs(&world, &cfg, without, None, &|_, _| {}).unwrap();
        assert!(a.stats.passes_kept <= a.stats.passes_flown && a.stats.passes_flown <= 1);
        flown += a.stats.passes_flown;
        kept += a.stats.passes_kept;
        let (moves_a, read_a) = reads(&a, world.sensors().len());
        let (moves_b, read_b) = reads(&b, world.sensors().len());
        for s in &a.sorties {
            assert!(
                s.flight.moves().len() <= world.rules().max_moves() && s.flight.returned(),
                "seed {seed}"
            );
        }
        assert!(read_a.iter().all(|&r| r <= 1), "seed {seed}: a sensor read twice");
        let read = |r: &[usize]| r.iter().filter(|&&r| r == 1).count();
        if a.stats.passes_kept == 0 {
            let moves = |p: &FleetPlan| -> Vec<Vec<Heading>> {
                p.sorties
                    .iter()
                    .map(|s| s.flight.moves().iter().map(|m| m.heading).collect())
                    .collect()
            };
            assert_eq!(moves(&a), moves(&b), "seed {seed}: a pass not kept changed the day");
        } else {
            assert!(read(&read_a) >= read(&read_b), "seed {seed}: the pass lost a sensor");
        }
        eprintln!(
            "seed {seed}: {moves_b} → {moves_a} moves, {} → {} sorties, pass flown {} kept {}",
            b.sorties.len(),
            a.sorties.len(),
            a.stats.passes_flown,
            a.stats.passes_kept
        );
    }
    assert!(kept > 0 && flown >= kept, "no pass was kept on any of the worlds ({flown} flown)");
}

/// A sensor left to a sortie of its own is flown from its nearest depot,
/// unless a route of it alone from that depot did not fit: then the other
/// depots are tried first (on a Kotka world, README, the order search from
/// such a depot failed again, for a fifth of the day's time). Either way
/// the sortie reads it and comes back within the limit.
#[test]
fn a_loner_tries_the_depot_its_own_route_failed_from_last() {
    let params = CityParams { depots: Some(2), ..CityParams::new(12, 5) };
    let world = generate_city(&params);
    let costs = Costs::new(&world);
    let shared = costs.corner_graph();
    let bound_cell = std::sync::OnceLock::new();
    let bound = || bound_cell.get_or_init(|| corners::bound_graph(&world));
    let cfg = PlanConfig { seed: 1, effort: Effort::Default };
    let fly = Flying { cfg, city: CityGraphs { planning: &shared, bound: &bound } };
    let p = world.sensors()[0].position;
    let nearest = (0..2)
        .min_by(|&a, &b| {
            world.depots()[a].position.dist(p).total_cmp(&world.depots()[b].position.dist(p))
        })
        .unwrap();
    let check = |s: &Sortie| {
        assert!(s.alone && s.flight.was_read(0) && s.flight.returned());
        assert!(s.flight.moves().len() <= world.rules().max_moves());
    };
    let (first, _) = fly_alone(&world, 0, &fly, &[]).expect("the nearest depot flies it");
    check(&first);
    assert_eq!(first.depot, nearest);
    let (other, _) = fly_alone(&world, 0, &fly, &[(0, nearest)]).expect("the other depot flies it");
    check(&other);
    assert_eq!(other.depot, 1 - nearest);
    // Another sensor's failure does not reorder this one's depots.
    let (same, _) = fly_alone(&world, 0, &fly, &[(1, nearest)]).unwrap();
    assert_eq!(same.depot, nearest);
}
