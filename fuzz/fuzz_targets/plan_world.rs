//! The plan-and-check property on a small world decoded from bytes,
//! shared by the `plan_and_check` fuzz target and by the main crate's
//! tests, which replay every committed input in `fuzz/regressions/`
//! (`tests/it/fuzz_regressions.rs`). Depends on `aqmaps` and std only.
//!
//! Input layout (missing bytes read as 0):
//! - 1 byte: the planner's seed;
//! - 1 byte: number of zones (mod 4); per zone a star-shaped polygon:
//!   2 × u16 centre, 1 byte corners (3 + n mod 8), then per corner
//!   1 byte radius (1e-5 .. 6.4e-4) and 1 byte angle jitter;
//! - 1 byte: number of sensors (1 + n mod 8); per sensor 2 × u16 position
//!   over the confinement area widened by 5 % on every side;
//! - 2 × u16: the start (over the area widened by 1 %).
//!
//! u16 values are little-endian; a position is `min + v / 65535 · size`.

use std::collections::HashSet;

use aqmaps::geometry::{Point, Polygon};
use aqmaps::plan::{plan, Effort, PlanConfig, PlanError, Warning};
use aqmaps::world::{NoFlyZone, Reading, Sensor, World, CONFINEMENT};

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().map_or((0, &[][..]), |(b, r)| (*b, r));
        self.0 = rest;
        b
    }

    fn u16(&mut self) -> u16 {
        u16::from(self.u8()) | u16::from(self.u8()) << 8
    }

    /// A position over the area widened by `margin` (a fraction) per side.
    fn point(&mut self, margin: f64) -> Point {
        let a = CONFINEMENT;
        let f = |v: u16| f64::from(v) / 65535.0 * (1.0 + 2.0 * margin) - margin;
        let (u, v) = (f(self.u16()), f(self.u16()));
        Point::new(a.min_x + u * a.width(), a.min_y + v * a.height())
    }
}

/// Decodes a world, a start and a seed from `data` (see the module docs).
pub fn decode(data: &[u8]) -> (World, Point, u64) {
    let mut b = Bytes(data);
    let seed = u64::from(b.u8());
    let mut zones = Vec::new();
    for z in 0..b.u8() % 4 {
        let c = b.point(0.0);
        let k = 3 + usize::from(b.u8() % 8);
        let ring: Vec<Point> = (0..k)
            .map(|i| {
                let r = 1e-5 + f64::from(b.u8()) * 2.5e-6;
                let a = (i as f64 + f64::from(b.u8()) / 320.0) / k as f64 * std::f64::consts::TAU;
                Point::new(c.x + r * a.cos(), c.y + r * a.sin())
            })
            .collect();
        if let Ok(polygon) = Polygon::new(&ring) {
            zones.push(NoFlyZone { name: format!("z{z}"), polygon });
        }
    }
    let sensors: Vec<Sensor> = (0..1 + b.u8() % 8)
        .map(|i| Sensor {
            location: format!("s{i}.x.y"),
            position: b.point(0.05),
            battery: 50.0,
            reading: Reading::Value(f64::from(i) * 30.0),
        })
        .collect();
    let start = b.point(0.01);
    let world = World::new(sensors, zones, CONFINEMENT).expect("names are distinct");
    (world, start, seed)
}

/// Plans the world of `data` with `Effort::Fast` and panics unless: a
/// free start is not refused, the flight passes the independent checker
/// and returns, and every sensor is read or warned about exactly once.
pub fn check(data: &[u8]) {
    let (world, start, seed) = decode(data);
    let cfg = PlanConfig { seed, effort: Effort::Fast };
    let plan = match plan(&world, start, &cfg) {
        Ok(plan) => plan,
        Err(PlanError::Start(_)) => {
            assert!(!world.position_is_free(start), "a free start was refused");
            return;
        }
        Err(PlanError::Stuck) => return,
        Err(e) => panic!("{e}"),
    };
    let report = aqmaps::run::job::check_flight(&plan.flight, &world);
    assert!(
        report.legal(),
        "illegal flight: {:?}",
        report.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>()
    );
    assert!(report.returned, "the flight does not return");
    assert_eq!(report.sensors_read, plan.flight.reads());
    let warned: HashSet<usize> = plan
        .warnings
        .iter()
        .map(|w| {
            let Warning::Unreachable { sensor, .. } = w;
            *sensor
        })
        .collect();
    assert_eq!(warned.len(), plan.warnings.len(), "a sensor is warned twice");
    for i in 0..world.sensors().len() {
        assert!(plan.flight.was_read(i) != warned.contains(&i), "sensor {i}: read xor warned");
    }
    let moves = plan.flight.moves().len();
    let bound = plan.lower_bound.unwrap_or(0);
    assert!((1..=moves).contains(&bound), "lower bound {bound} for a flight of {moves} moves");
}
