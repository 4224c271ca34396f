//! The sample world's 2020-01-01 and a planned flight for it, shared by the
//! checker targets.

use std::sync::LazyLock;

use aqmaps::geometry::Point;
use aqmaps::source::{load_day, SampleSource};
use aqmaps::world::World;

pub const START: Point = Point::new(-3.188396, 55.944425);

#[allow(dead_code)] // each target uses some of the fields
pub struct Fixture {
    pub world: World,
    pub flightpath: String,
    pub readings: String,
}

pub static FIXTURE: LazyLock<Fixture> = LazyLock::new(|| {
    let date = chrono::NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    let world = load_day(&SampleSource::new(), date).unwrap().world;
    let cfg = aqmaps::plan::PlanConfig { seed: 5678, effort: aqmaps::plan::Effort::Fast };
    let plan = aqmaps::plan::plan(&world, START, &cfg).unwrap();
    let mut fp = Vec::new();
    let mut rd = Vec::new();
    aqmaps::report::write_flightpath(&mut fp, &plan.flight, &world).unwrap();
    aqmaps::report::write_readings(&mut rd, &plan.flight, &world).unwrap();
    Fixture {
        world,
        flightpath: String::from_utf8(fp).unwrap(),
        readings: String::from_utf8(rd).unwrap(),
    }
});
