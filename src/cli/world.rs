//! `aqmaps world`: write a world file (FLEET.md) for fleet planning, from
//! a campus day (its sensors and buildings, one depot at the start) or
//! generated (a synthetic city).

use std::path::PathBuf;

use chrono::NaiveDate;
use clap::Args;

use super::args::{source, SourceArgs};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::run::files::write_file;
use crate::run::job;

#[derive(Debug, Args)]
pub(super) struct WorldArgs {
    /// The campus day, YYYY-MM-DD.
    #[arg(long, value_parser = crate::source::parse_date, required_unless_present = "generate")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON: the world's one depot, called "start".
    #[arg(long, value_parser = crate::source::parse_start, allow_hyphen_values = true, required_unless_present = "generate")]
    start: Option<Point>,
    #[command(flatten)]
    source: SourceArgs,
    /// Instead of a campus day, generate a synthetic city (deterministic: same numbers, same file).
    #[arg(long, requires = "sensors", conflicts_with_all = ["date", "start", "server", "data", "sample"])]
    generate: bool,
    /// With --generate: how many sensors (1 to 100000).
    #[arg(long, requires = "generate", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    sensors: Option<u32>,
    /// With --generate: the random seed [default: 1].
    #[arg(long, requires = "generate")]
    seed: Option<u64>,
    /// With --generate: how many depots [default: one per 100 sensors, at least 1].
    #[arg(long, requires = "generate", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    depots: Option<u32>,
    /// The world file to write.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
}

pub(super) fn run(a: WorldArgs) -> Result<ExitCode, Error> {
    if a.generate {
        return generate_world(&a);
    }
    let (Some(date), Some(start)) = (a.date, a.start) else {
        return Err(Error::Usage("give --date and --start, or --generate".into()));
    };
    let src = source(&a.source)?;
    let day = crate::source::load_day(src.as_ref(), date)?;
    for note in &day.notes {
        eprintln!("aqmaps: note: {note}");
    }
    job::check_start(&day.world, start)?;
    let world = crate::source::campus_world(&day.world, start, &date.to_string())
        .map_err(|reason| Error::Usage(format!("the campus day is not a valid world: {reason}")))?;
    let text = crate::source::world_to_geojson(&world);
    write_file(&a.output, text.as_bytes())?;
    eprintln!(
        "wrote {} ({} sensors, {} no-fly zones, 1 depot)",
        a.output.display(),
        world.sensors().len(),
        world.zones().len()
    );
    Ok(ExitCode::Success)
}

/// `aqmaps world --generate`: a synthetic city, written atomically, with
/// one summary line on stderr.
fn generate_world(a: &WorldArgs) -> Result<ExitCode, Error> {
    use crate::generate::{generate_city, CityParams};
    let sensors = a.sensors.ok_or_else(|| Error::Usage("--generate needs --sensors".into()))?;
    let mut params = CityParams::new(sensors as usize, a.seed.unwrap_or(1));
    params.depots = a.depots.map(|k| k as usize);
    let started = std::time::Instant::now();
    let world = generate_city(&params);
    let text = crate::source::world_to_geojson(&world);
    write_file(&a.output, text.as_bytes())?;
    let b = world.area().bbox();
    let step = world.rules().move_length();
    let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "wrote {} ({}: {}, {}, {}, area {:.0} x {:.0} moves) in {:.2} s",
        a.output.display(),
        world.name().unwrap_or("city"),
        count(world.sensors().len(), "sensor"),
        count(world.zones().len(), "no-fly zone"),
        count(world.depots().len(), "depot"),
        b.width() / step,
        b.height() / step,
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::Success)
}
