//! `aqmaps fleet` (plan a fleet day into a plan directory, with the crew
//! sheet, and the map and mission files when asked for) and `aqmaps crew`
//! (the crew sheet of a written plan directory).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::args::{effort, export_format, load_day_dir, CrewArgs, EffortArg, ExportFormatArg};
use crate::error::{Error, ExitCode};
use crate::run::files::write_file;
use crate::run::progress;

#[derive(Debug, Args)]
pub(super) struct FleetArgs {
    /// The world file (FLEET.md): area, no-fly zones, sensors, depots, rules.
    #[arg(long, value_name = "FILE")]
    world: PathBuf,
    /// The plan directory to write (sortie-K.txt, readings.geojson, plan.json); created, or replaced if it holds an earlier plan.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Also add the day to this readings archive (a GeoPackage) once the plan directory is written; the world needs a date.
    #[arg(long, value_name = "FILE")]
    archive: Option<PathBuf>,
    /// Planning effort: more effort, fewer moves.
    #[arg(long, value_enum, default_value = "default")]
    effort: EffortArg,
    /// Random seed; the same world and seed give the same plan directory.
    #[arg(long, default_value_t = 5678)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Print the summary (plan.json's fields plus timings) as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Also draw the day's map as DIR/day.png.
    #[arg(long)]
    render: bool,
    /// Also write mission files per sortie (DIR/sortie-K.plan, .waypoints or .kml; comma-separated for several) and DIR/day.kml.
    #[arg(long, value_enum, value_name = "FORMAT", value_delimiter = ',')]
    export: Vec<ExportFormatArg>,
    #[command(flatten)]
    crew: CrewArgs,
}

#[derive(Debug, Args)]
pub(super) struct CrewCmdArgs {
    /// The world file of the plan.
    #[arg(long, value_name = "FILE")]
    world: PathBuf,
    /// The plan directory (as written by aqmaps fleet); it is checked against --world first.
    #[arg(long, value_name = "DIR")]
    dir: PathBuf,
    #[command(flatten)]
    crew: CrewArgs,
    /// Output file [default: DIR/crew.md]; - for stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

pub(super) fn run(a: FleetArgs) -> Result<ExitCode, Error> {
    let world = crate::source::load_world_file(&a.world)?;
    let archive_date = a
        .archive
        .as_ref()
        .map(|_| super::archive::fleet_archive_date(&world, &a.world))
        .transpose()?;
    let cfg = crate::fleet::FleetConfig { seed: a.seed, effort: effort(a.effort) };
    let bar = progress::bar(0, "sorties planned", std::io::stderr().is_terminal());
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let pool = progress::pool(a.jobs)?;
    let t = std::time::Instant::now();
    let outputs = crate::run::day::DayOutputs {
        crew: a.crew.options(),
        render: a.render,
        export: a.export.iter().map(|&f| export_format(f)).collect(),
        export_options: crate::export::ExportOptions {
            speed_m_s: a.crew.speed,
            ..crate::export::ExportOptions::default()
        },
    };
    let outcome = pool.install(|| crate::run::day::run_with(&world, &cfg, &outputs, &progress))?;
    bar.finish_and_clear();
    crate::run::files::write_plan_dir(&a.out, &outcome.files)?;
    if let (Some(file), Some(date)) = (&a.archive, archive_date) {
        super::archive::add_fleet_day(file, date, &world, &a.world, &outcome.plan, &outcome.files)?;
    }
    let wall = t.elapsed().as_secs_f64();
    let plan = &outcome.plan;
    let sensors = world.sensors();
    let read = (0..sensors.len()).filter(|&i| plan.was_read(i)).count();
    let depots_used: std::collections::BTreeSet<usize> =
        plan.sorties.iter().map(|s| s.depot).collect();
    let stem = a.world.file_stem().map(|s| s.to_string_lossy().to_string());
    let title = world.name().map(str::to_string).or(stem).unwrap_or_else(|| "world".into());
    let title = title.as_str();
    eprintln!(
        "{title}: {} sorties from {} of {} depots, {} moves{}, {read}/{} sensors read{}; planned in {:.1} s",
        plan.sorties.len(),
        depots_used.len(),
        world.depots().len(),
        plan.total_moves(),
        plan.lower_bound.map_or(String::new(), |b| format!(
            " (lower bound {b}, gap {})",
            plan.total_moves() as i64 - b as i64
        )),
        sensors.len(),
        if plan.unreachable.is_empty() {
            String::new()
        } else {
            format!(", {} unreachable", plan.unreachable.len())
        },
        wall
    );
    eprintln!("wrote {} ({} files)", a.out.display(), outcome.files.len());
    // One line per sensor: why no sortie reads it and, where the referee's
    // reach rule does not excuse it, what that means for the plan.
    const UNPROVEN: &str = "it is not beyond the referee's reach rule (half a sortie from a \
                            depot), so validate_fleet.py will call this plan incomplete";
    let unproven = &outcome.report.unproven;
    for (i, reason) in &plan.unreachable {
        let also = if unproven.contains(i) { format!("; {UNPROVEN}") } else { String::new() };
        eprintln!(
            "aqmaps: warning: sensor {} cannot be read by any sortie ({reason}); it is shown \
             grey{also}",
            sensors[*i].location
        );
    }
    for &i in unproven.iter().filter(|i| !plan.unreachable.iter().any(|(u, _)| u == *i)) {
        eprintln!("aqmaps: warning: sensor {} is not read; {UNPROVEN}", sensors[i].location);
    }
    let no_reading = outcome.no_reading(&world);
    for &i in &no_reading {
        let s = &sensors[i];
        eprintln!(
            "aqmaps: warning: sensor {} was read but gave no usable reading ({:?}, battery {:.1} %); \
             it is drawn as a black cross (bad data)",
            s.location,
            match &s.reading {
                crate::world::Reading::Missing(t) => t.clone(),
                crate::world::Reading::Value(v) => v.to_string(),
            },
            s.battery
        );
    }
    let low = outcome.low_battery(&world);
    if !low.is_empty() {
        eprintln!("sensors needing a new battery: {}", low.len());
    }
    if a.json {
        let st = &plan.stats;
        let j = serde_json::json!({
            "world": title,
            "sorties": plan.sorties.iter().enumerate().map(|(k, s)| serde_json::json!({
                "file": crate::report::sortie_name(k + 1),
                "depot": world.depots()[s.depot].name,
                "moves": s.flight.moves().len(),
                "sensors": s.flight.moves().iter().filter_map(|m| m.read.map(|i| sensors[i].location.clone())).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "sortie_estimates": plan.sorties.iter().enumerate().map(|(k, s)| serde_json::json!({
                "file": crate::report::sortie_name(k + 1),
                "estimate": s.estimate,
                "moves": s.flight.moves().len(),
                "alone": s.alone,
            })).collect::<Vec<_>>(),
            "total_moves": plan.total_moves(),
            "sensors": sensors.len(),
            "sensors_read": read,
            "unreachable": plan.unreachable.iter().map(|(i, _)| sensors[*i].location.clone()).collect::<Vec<_>>(),
            "lower_bound": plan.lower_bound,
            "low_battery": low.iter().map(|&i| sensors[i].location.clone()).collect::<Vec<_>>(),
            "no_reading": no_reading.iter().map(|&i| sensors[i].location.clone()).collect::<Vec<_>>(),
            "timings": {
                "wall_seconds": wall,
                "plan_seconds": outcome.plan_seconds,
                "costs_seconds": st.costs_seconds,
                "routing_seconds": st.routing_seconds,
                "flying_seconds": st.flying_seconds,
                "bound_seconds": st.bound_seconds,
                "check_seconds": outcome.check_seconds,
                "output_seconds": outcome.output_seconds,
            },
            "search": {
                "estimated_total": st.estimated_total,
                "flights_planned": st.flights_planned,
                "repair_rounds": st.repair_rounds,
                "passes_flown": st.passes_flown,
                "passes_kept": st.passes_kept,
                "sensors_moved": st.sensors_moved,
                "sensors_stuck": st.sensors_stuck,
                "singles_absorbed": st.singles_absorbed,
                "sensors_spliced": st.sensors_spliced,
                "unrouted": st.unrouted,
                "pairs_measured": st.pairs_measured,
                "single_sensor_sorties": plan.sorties.iter().filter(|s| s.flight.reads() == 1).count(),
                "alone_sorties": plan.sorties.iter().filter(|s| s.alone).count(),
            },
        });
        println!("{j}");
    }
    Ok(if plan.unreachable.is_empty() { ExitCode::Success } else { ExitCode::Partial })
}

/// `aqmaps crew`: the crew sheet of a plan directory.
pub(super) fn crew(a: CrewCmdArgs) -> Result<ExitCode, Error> {
    let (world, day, _) = load_day_dir(&a.world, &a.dir)?;
    let options = a.crew.options();
    options.validate().map_err(Error::Usage)?;
    let sheet = crate::crew::CrewSheet::build(&day, &world, options);
    let text = sheet.to_markdown(&day, &world);
    match a.output.as_deref() {
        Some(p) if p == Path::new("-") => print!("{text}"),
        Some(p) => {
            write_file(p, text.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
        None => {
            crate::run::files::write_atomically(
                &a.dir,
                crate::run::day::CREW_FILE,
                text.as_bytes(),
            )?;
            eprintln!("wrote {}", a.dir.join(crate::run::day::CREW_FILE).display());
        }
    }
    Ok(ExitCode::Success)
}
