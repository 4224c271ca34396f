//! A process-wide memo of the strong lower bound (`plan::bound::strongest`),
//! keyed by exactly what that bound reads: the world's rules, area and
//! zones, the start, and the positions of the sensors it is asked about,
//! in their order.
//!
//! The bound is a pure function of those inputs, so a remembered value is
//! the value the computation would give again: outputs are the same with
//! or without the memo, whatever threads or order the days come in (two
//! threads asking at once both compute, and store the same value). It
//! pays where inputs repeat: the campus's 731 real days have 92 distinct
//! sets of sensor positions (the buildings never change), so a batch over
//! them computes the LP of `plan::coupled` 92 times per start, not 731.
//!
//! What it deliberately does not do: no I/O, no eviction policy beyond
//! forgetting everything when [`CAPACITY`] entries are held (memory stays
//! bounded, at most a few megabytes), and no hashing of the geometry into a
//! fingerprint that could collide: the rules, area and zones are compared
//! whole, positions by their bits.

use crate::geometry::{Area, Point, Polygon};
use crate::world::{Rules, World};
use std::collections::HashMap;
use std::sync::Mutex;

/// At most this many bounds are remembered; one more clears the memo.
pub const CAPACITY: usize = 16_384;
/// At most this many distinct geometries (rules, area, zones) are kept;
/// one more clears the memo too.
const CONTEXTS: usize = 16;

/// The part of a key that changes rarely (the campus has one): compared
/// whole, stored once.
struct Context {
    rules: Rules,
    area: Area,
    zones: Vec<Polygon>,
}

impl Context {
    fn matches(&self, world: &World) -> bool {
        self.rules == *world.rules()
            && self.area == *world.area()
            && self.zones.len() == world.zones().len()
            && self.zones.iter().zip(world.zones()).all(|(a, b)| *a == b.polygon)
    }
}

#[derive(Default)]
struct Table {
    contexts: Vec<Context>,
    /// (context index, start and sensor positions as bits) → value.
    values: HashMap<(usize, Vec<u64>), usize>,
}

static TABLE: Mutex<Option<Table>> = Mutex::new(None);

/// The key of `sensors` (indices into `world`) flown from `start`, within
/// the context of the world's geometry.
fn positions(world: &World, start: Point, sensors: &[usize]) -> Vec<u64> {
    let mut key = Vec::with_capacity(2 * sensors.len() + 2);
    key.extend([start.x.to_bits(), start.y.to_bits()]);
    for &i in sensors {
        let p = world.sensors()[i].position;
        key.extend([p.x.to_bits(), p.y.to_bits()]);
    }
    key
}

/// The remembered value for these inputs, or `compute()`'s, remembered.
/// `compute` must be a pure function of the key (the world's rules, area
/// and zones, `start` and the positions of `sensors`).
pub fn remembered(
    world: &World,
    start: Point,
    sensors: &[usize],
    compute: impl FnOnce() -> usize,
) -> usize {
    let key = positions(world, start, sensors);
    {
        let guard = TABLE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(table) = guard.as_ref() {
            if let Some(c) = table.contexts.iter().position(|c| c.matches(world)) {
                if let Some(&v) = table.values.get(&(c, key.clone())) {
                    return v;
                }
            }
        }
    }
    // Computed without the lock: the other thread goes on meanwhile.
    let value = compute();
    let mut guard = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    let table = guard.get_or_insert_with(Table::default);
    if table.values.len() >= CAPACITY || table.contexts.len() >= CONTEXTS {
        *table = Table::default();
    }
    let c = match table.contexts.iter().position(|c| c.matches(world)) {
        Some(c) => c,
        None => {
            table.contexts.push(Context {
                rules: world.rules().clone(),
                area: world.area().clone(),
                zones: world.zones().iter().map(|z| z.polygon.clone()).collect(),
            });
            table.contexts.len() - 1
        }
    };
    table.values.insert((c, key), value);
    value
}

/// How many values are remembered (for tests and figures).
pub fn len() -> usize {
    TABLE.lock().unwrap_or_else(|e| e.into_inner()).as_ref().map_or(0, |t| t.values.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Polygon;
    use crate::plan::bound;
    use crate::world::{NoFlyZone, Sensor, CONFINEMENT};

    /// Ten sensors (enough for the LP path of `plan::coupled`), shifted by
    /// `k` steps, with or without a wall.
    fn world(k: u32, wall: bool) -> World {
        let d = 0.0001 * f64::from(k);
        let pts: Vec<(f64, f64)> = (0..10)
            .map(|i| {
                let t = f64::from(i);
                (-3.1905 + 0.0011 * t + d, 55.9432 + 0.0007 * (t * 1.7).sin() + 0.0003 * (t % 3.0))
            })
            .collect();
        let zones = if wall {
            let w = Polygon::new(&[
                Point::new(-3.1870, 55.9436),
                Point::new(-3.1866, 55.9436),
                Point::new(-3.1866, 55.9446),
                Point::new(-3.1870, 55.9446),
            ])
            .unwrap();
            vec![NoFlyZone { name: "wall".into(), polygon: w }]
        } else {
            vec![]
        };
        World::new(Sensor::at(&pts), zones, CONFINEMENT).unwrap()
    }

    /// The memoised bound is the computed one, first time and again, for
    /// worlds that differ in sensor positions, in a zone, in the start or
    /// in the sensors asked about (each its own entry).
    #[test]
    fn remembered_bounds_are_the_computed_ones() {
        let starts = [Point::new(-3.1910, 55.9444), Point::new(-3.1880, 55.9449)];
        let mut values = Vec::new();
        for k in 0..3 {
            for wall in [false, true] {
                let w = world(k, wall);
                for &s in &starts {
                    for sensors in [(0..10).collect::<Vec<usize>>(), (0..9).collect()] {
                        let fresh = bound::strongest_uncached(&w, s, &sensors);
                        for _ in 0..2 {
                            assert_eq!(bound::strongest(&w, s, &sensors), fresh, "k={k} {wall}");
                        }
                        values.push(fresh);
                    }
                }
            }
        }
        // The cases are not all alike (the keys must tell them apart).
        values.sort_unstable();
        values.dedup();
        assert!(values.len() >= 3, "bounds {values:?}");
        assert!(len() > 0);
    }
}
