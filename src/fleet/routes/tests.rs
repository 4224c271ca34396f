//! Tests of the router (`fleet::routes`).
use super::*;
use crate::generate::{generate_city, CityParams};

fn solve(world: &crate::world::World, seed: u64, cap: f64) -> (Vec<Route>, f64, f64) {
    let costs = Costs::new(world);
    let sensors: Vec<usize> =
        (0..world.sensors().len()).filter(|&i| !costs.depots_of(i).is_empty()).collect();
    let mut s = Solver::new(&costs, &sensors, cap, seed);
    s.construct(&sensors);
    let built = s.total();
    s.local_search(&sensors);
    let searched = s.total();
    assert!(searched <= built + 1e-9, "local search made it worse: {built} -> {searched}");
    s.iterate(20 * sensors.len(), 10);
    s.local_search(&sensors);
    assert!(s.total() <= searched + 1e-9, "the annealing kept a worse best");
    // Every routable sensor once, every route within the cap, costs true.
    let routes = s.routes();
    let mut seen = vec![0; world.sensors().len()];
    for (k, r) in routes.iter().enumerate() {
        for &u in &r.seq {
            seen[u as usize] += 1;
            assert!(
                costs.depot_dist(r.depot, u as usize).is_some(),
                "route {k}: depot cannot serve {u}"
            );
        }
    }
    for &u in &sensors {
        assert_eq!(seen[u], 1, "sensor {u} routed {} times", seen[u]);
    }
    for k in 0..s.slots() {
        if !s.route_at(k).seq.is_empty() {
            assert!(s.cost_at(k) <= cap + 1e-6, "slot {k}: {} over the cap {cap}", s.cost_at(k));
            let fresh = s.live(s.route_at(k).depot, s.route_at(k).seq.clone()).cost;
            assert!((fresh - s.cost_at(k)).abs() < 1e-6, "slot {k}: stale cost");
        }
    }
    (routes, built, s.total())
}

#[test]
fn routing_covers_every_sensor_once_within_the_cap_and_repeats_exactly() {
    let world = generate_city(&CityParams { depots: Some(3), ..CityParams::new(120, 4) });
    let (a, built, total) = solve(&world, 7, 60.0);
    assert!(a.len() >= 2, "a 60-move cap needs several routes");
    assert!(total < built, "the search improved nothing: {built} -> {total}");
    let (b, _, _) = solve(&world, 7, 60.0);
    assert_eq!(a, b, "same costs and seed, other routes");
}

#[test]
fn a_snapshot_restores_routes_and_caps() {
    let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(40, 2) });
    let costs = Costs::new(&world);
    let sensors: Vec<usize> = (0..world.sensors().len()).collect();
    let mut s = Solver::new(&costs, &sensors, 100.0, 1);
    s.construct(&sensors);
    let before = s.snapshot();
    let routes = s.routes();
    let u = routes[0].seq[0] as usize;
    let slot = s.position(u).unwrap().0;
    s.set_cap(slot, 1.0);
    s.remove(u);
    assert!(s.position(u).is_none());
    s.restore(&before);
    assert_eq!(s.routes(), routes);
    assert!(s.position(u).is_some());
}
