//! `aqmaps world`: write a world file (FLEET.md) for fleet planning, from
//! a campus day (its sensors and buildings, one depot at the start),
//! generated (a synthetic city), or, with `aqmaps world build`, from city
//! data (OSM buildings, ED-269 zones, sensor lists: issue 23). This file
//! owns the arguments, the summaries and the exit codes; reading the city
//! files is `source::citybuild`, building the zones is `city`.

use std::path::PathBuf;
use std::time::Instant;

use chrono::NaiveDate;
use clap::{Args, Subcommand};
use serde_json::json;

use super::args::{source, SourceArgs};
use crate::city::Options;
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::run::files::write_file;
use crate::run::job;
use crate::source::citybuild::{self, Spec};
use crate::world::Rules;

#[derive(Debug, Subcommand)]
pub(super) enum WorldCommand {
    /// Build a world file from city data: OpenStreetMap buildings, ED-269 UAS zones, sensor lists.
    Build(Box<BuildArgs>),
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(super) struct WorldArgs {
    #[command(subcommand)]
    command: Option<WorldCommand>,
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
    #[arg(short, long, value_name = "FILE", required = true)]
    output: Option<PathBuf>,
}

pub(super) fn run(a: WorldArgs) -> Result<ExitCode, Error> {
    if let Some(WorldCommand::Build(b)) = &a.command {
        return build(b);
    }
    let output = a.output.clone().ok_or_else(|| Error::Usage("give -o FILE".into()))?;
    if a.generate {
        return generate_world(&a, &output);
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
    write_file(&output, text.as_bytes())?;
    eprintln!(
        "wrote {} ({} sensors, {} no-fly zones, 1 depot)",
        output.display(),
        world.sensors().len(),
        world.zones().len()
    );
    Ok(ExitCode::Success)
}

/// `aqmaps world --generate`: a synthetic city, written atomically, with
/// one summary line on stderr.
fn generate_world(a: &WorldArgs, output: &std::path::Path) -> Result<ExitCode, Error> {
    use crate::generate::{generate_city, CityParams};
    let sensors = a.sensors.ok_or_else(|| Error::Usage("--generate needs --sensors".into()))?;
    let mut params = CityParams::new(sensors as usize, a.seed.unwrap_or(1));
    params.depots = a.depots.map(|k| k as usize);
    let started = std::time::Instant::now();
    let world = generate_city(&params);
    let text = crate::source::world_to_geojson(&world);
    write_file(output, text.as_bytes())?;
    let b = world.area().bbox();
    let step = world.rules().move_length();
    let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "wrote {} ({}: {}, {}, {}, area {:.0} x {:.0} moves) in {:.2} s",
        output.display(),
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

/// `aqmaps world build`.
#[derive(Debug, Args)]
pub(super) struct BuildArgs {
    /// The world file to write (FLEET.md format).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Building footprints: OSM PBF (.osm.pbf), OSM XML (.osm) or GeoJSON (Polygon/MultiPolygon features); repeatable.
    #[arg(long, value_name = "FILE", required = true)]
    buildings: Vec<PathBuf>,
    /// Only buildings at least this tall (metres) are obstacles: `height`, else `building:levels` x 3 m; unknown heights always are.
    #[arg(long, value_name = "METRES")]
    min_height: Option<f64>,
    /// UAS zones in EUROCAE ED-269 JSON; repeatable.
    #[arg(long, value_name = "FILE")]
    zones: Vec<PathBuf>,
    /// The flight altitude above ground (metres), against the UAS zones' vertical ranges.
    #[arg(long, value_name = "METRES", default_value_t = 30.0)]
    altitude: f64,
    /// Sensors: a CSV with location, lat, lon, battery, reading (any order, `,` or `;`), or a Sensor.Community archive CSV; repeatable.
    #[arg(long, value_name = "FILE")]
    sensors: Vec<PathBuf>,
    /// A depot NAME=LAT,LON; repeatable.
    #[arg(long, value_name = "NAME=LAT,LON", allow_hyphen_values = true)]
    depot: Vec<String>,
    /// Depots from a CSV file (name,lat,lon).
    #[arg(long, value_name = "FILE")]
    depots: Option<PathBuf>,
    /// The area: W,S,E,N in degrees, or a GeoJSON polygon file [default: the extent of the buildings data].
    #[arg(long, value_name = "W,S,E,N|FILE", allow_hyphen_values = true)]
    area: Option<String>,
    /// The day of the readings (YYYY-MM-DD): which UAS zones apply, which Sensor.Community rows count.
    #[arg(long, value_parser = crate::source::parse_date)]
    date: Option<NaiveDate>,
    /// The city's or study's name.
    #[arg(long)]
    name: Option<String>,
    /// Footprints grow by this many metres; closer than twice this, they merge.
    #[arg(long, value_name = "METRES", default_value_t = 5.0)]
    margin: f64,
    /// Close gaps between zones until at most N remain (never uncovering anything).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    max_zones: Option<u32>,
    /// Move each sensor inside a zone or outside the area to the nearest free position at most this many metres away.
    #[arg(long, value_name = "METRES")]
    snap: Option<f64>,
    /// How far (metres) simplified outlines may stand outside the exact ones (0: no simplification).
    #[arg(long, value_name = "METRES", default_value_t = 1.0)]
    simplify: f64,
    /// Move length in degrees [default: 0.0003, the campus rules].
    #[arg(long, value_name = "DEGREES")]
    move_length: Option<String>,
    /// Read range in degrees [default: 0.0002].
    #[arg(long, value_name = "DEGREES")]
    read_range: Option<String>,
    /// Return range in degrees [default: 0.0003].
    #[arg(long, value_name = "DEGREES")]
    return_range: Option<String>,
    /// Most moves per sortie [default: 150].
    #[arg(long, value_name = "N")]
    max_moves: Option<usize>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
}

fn rules(a: &BuildArgs) -> Result<Rules, Error> {
    let campus = Rules::campus();
    let mut values = [campus.move_length(), campus.read_range(), campus.return_range()];
    let mut exact = campus.exact().clone();
    for (k, (flag, v)) in [
        ("--move-length", &a.move_length),
        ("--read-range", &a.read_range),
        ("--return-range", &a.return_range),
    ]
    .iter()
    .enumerate()
    {
        if let Some(text) = v {
            let x: f64 = text
                .trim()
                .parse()
                .map_err(|_| Error::Usage(format!("{flag} {text:?} is not a number")))?;
            values[k] = x;
            exact[k] = text.trim().to_string();
        }
    }
    Rules::with_exact(
        values[0],
        values[1],
        values[2],
        a.max_moves.unwrap_or(campus.max_moves()),
        exact,
    )
    .map_err(|e| Error::Usage(e.to_string()))
}

fn check_metres(flag: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::Usage(format!("{flag} {v} is not a number of metres >= 0")))
    }
}

fn names(list: &[String]) -> String {
    const SHOWN: usize = 12;
    let mut s = list.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(", ");
    if list.len() > SHOWN {
        s.push_str(&format!(" and {} more", list.len() - SHOWN));
    }
    s
}

/// `aqmaps world build`: the world written atomically, the summary on
/// stderr (and `--json` on stdout).
fn build(a: &BuildArgs) -> Result<ExitCode, Error> {
    let started = Instant::now();
    check_metres("--margin", a.margin)?;
    check_metres("--altitude", a.altitude)?;
    check_metres("--simplify", a.simplify)?;
    if let Some(h) = a.min_height {
        check_metres("--min-height", h)?;
    }
    if let Some(s) = a.snap {
        check_metres("--snap", s)?;
    }
    let options = Options {
        margin_m: a.margin,
        min_height_m: a.min_height,
        altitude_m: a.altitude,
        max_zones: a.max_zones.map(|n| n as usize),
        snap_m: a.snap,
        simplify_m: a.simplify,
    };
    let spec = Spec {
        buildings: a.buildings.clone(),
        zones: a.zones.clone(),
        sensors: a.sensors.clone(),
        depots: a.depot.clone(),
        depots_file: a.depots.clone(),
        area: a.area.clone(),
        date: a.date,
        name: a.name.clone(),
    };
    let loaded = citybuild::load(&spec, rules(a)?, options)?;
    let cw = citybuild::build(&loaded)?;
    let text = citybuild::render(&cw, loaded.osm);
    write_file(&a.out, text.as_bytes())?;
    let seconds = started.elapsed().as_secs_f64();
    let r = &cw.report;
    let w = &cw.world;
    if a.json {
        let files: Vec<serde_json::Value> = loaded
            .buildings
            .iter()
            .map(|(p, b)| {
                let dropped: serde_json::Map<String, serde_json::Value> =
                    b.dropped_counts().iter().map(|(k, n)| (k.key().to_string(), json!(n))).collect();
                let parts_used = b.footprints.iter().filter(|f| f.part).count();
                json!({"file": p.display().to_string(), "read": b.read(), "used": b.footprints.len() - parts_used,
                       "ways": b.ways, "relations": b.relations, "features": b.features,
                       "parts": b.parts, "parts_used": parts_used, "dropped": dropped})
            })
            .collect();
        let ignored: serde_json::Map<String, serde_json::Value> =
            r.uas_ignored.iter().map(|(id, why)| (id.clone(), json!(why.key()))).collect();
        let j = json!({
            "world": a.out.display().to_string(),
            "buildings": files,
            "footprints": r.footprints,
            "footprints_used": r.used,
            "below_min_height": r.below_height.len(),
            "outside_area": r.outside_area.len(),
            "uas_zones": {"read": r.uas, "applied": r.uas_applied, "ignored": ignored},
            "zones": r.zones,
            "vertices": r.vertices,
            "zones_exact": r.zones_exact,
            "vertices_exact": r.vertices_exact,
            "closing_m": r.closing_m,
            "sensors": w.sensors().len(),
            "sensors_inside_zone": r.inside_zone,
            "sensors_outside_area": r.outside_area_sensors,
            "sensors_snapped": r.snapped.iter().map(|(l, m)| json!({"location": l, "metres": m})).collect::<Vec<_>>(),
            "depots": w.depots().len(),
            "seconds": (seconds * 1000.0).round() / 1000.0,
        });
        println!("{j}");
    }
    for (p, b) in &loaded.buildings {
        let used = |prefix: &str| {
            b.footprints.iter().filter(|f| !f.part && f.id.starts_with(prefix)).count()
        };
        let parts_used = b.footprints.iter().filter(|f| f.part).count();
        let total = b.footprints.len() - parts_used;
        let mut line = format!("read {}: {total} of {} buildings", p.display(), b.read());
        if b.osm {
            line.push_str(&format!(
                " ({} of {} ways, {} of {} multipolygons)",
                used("way/"),
                b.ways,
                used("relation/"),
                b.relations
            ));
        }
        if b.parts > 0 {
            line.push_str(&format!(", {parts_used} of {} building parts", b.parts));
        }
        let d = b.dropped_counts();
        if !d.is_empty() {
            let parts: Vec<String> = d.iter().map(|(k, n)| format!("{n} {}", k.label())).collect();
            line.push_str(&format!("; dropped {}", parts.join(", ")));
        }
        eprintln!("{line}");
    }
    if !r.below_height.is_empty() || !r.outside_area.is_empty() {
        eprintln!(
            "footprints used: {} of {} ({} lower than --min-height, {} outside the area)",
            r.used,
            r.footprints,
            r.below_height.len(),
            r.outside_area.len()
        );
    }
    if r.uas > 0 {
        let ign: Vec<String> =
            r.uas_ignored.iter().map(|(id, why)| format!("{id} ({})", why.label())).collect();
        eprintln!(
            "UAS zones: {} read, {} no-fly{}{}",
            r.uas,
            r.uas_applied.len(),
            if r.uas_applied.is_empty() {
                String::new()
            } else {
                format!(" ({})", names(&r.uas_applied))
            },
            if ign.is_empty() { String::new() } else { format!("; ignored {}", ign.join(", ")) }
        );
    }
    for (p, format, n) in &loaded.sensor_files {
        let kind = match format {
            crate::source::citylists::SensorFormat::Plain => "sensors",
            crate::source::citylists::SensorFormat::SensorCommunity => {
                "Sensor.Community sensors (mean P2 on the date)"
            }
        };
        eprintln!("read {}: {n} {kind}", p.display());
    }
    eprintln!(
        "zones: {} ({} vertices; {} zones and {} vertices before simplification), margin {} m{}",
        r.zones,
        r.vertices,
        r.zones_exact,
        r.vertices_exact,
        a.margin,
        r.closing_m
            .map_or(String::new(), |c| format!(", closed with a {c} m radius for --max-zones"))
    );
    if !r.snapped.is_empty() {
        let s: Vec<String> = r.snapped.iter().map(|(l, m)| format!("{l} {m} m")).collect();
        eprintln!("sensors snapped to the nearest free position: {}", names(&s));
    }
    let hint = if a.snap.is_none() {
        " (--snap METRES moves them out)"
    } else {
        " (farther than --snap from free space)"
    };
    if !r.inside_zone.is_empty() {
        eprintln!("sensors inside a no-fly zone{hint}: {}", names(&r.inside_zone));
    }
    if !r.outside_area_sensors.is_empty() {
        eprintln!("sensors outside the area{hint}: {}", names(&r.outside_area_sensors));
    }
    let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "wrote {} ({}, {}, {}) in {:.2} s",
        a.out.display(),
        count(w.sensors().len(), "sensor"),
        count(w.zones().len(), "no-fly zone"),
        count(w.depots().len(), "depot"),
        seconds
    );
    Ok(ExitCode::Success)
}
