//! The command line: the team's positional form
//! `aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT` and the subcommands
//! `fly`, `check`, `batch`, `merge`, `serve`, `export`, `render`, `view`,
//! `world`, `fleet` and `crew`.
//!
//! This folder is the only place that knows clap, prints, and decides
//! exit codes. Each command family has its own file with its argument
//! struct and its body: `spec` (the team's form), `fly`, `check`, `batch`
//! (and `merge`), `fleet` (and `crew`), `world`, `outputs` (`render`,
//! `view`, `export`) and `serve`; the option groups several commands share
//! (the data source, effort, bound, export formats, crew settings, a plan
//! directory and its world) are defined once in `args` and flattened where
//! used. A body lowers its arguments into the library's plain config types,
//! runs the work (in `run` and below) and prints the outcome.

mod archive;
mod args;
mod batch;
mod check;
mod fleet;
mod fly;
mod outputs;
mod serve;
mod spec;
mod world;

use clap::{Parser, Subcommand};

use crate::error::{Error, ExitCode};
use args::EXIT_CODES;

/// Plan and simulate the daily flight of an air-quality drone.
///
/// The team's command line `aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT`
/// loads the day from http://localhost:PORT and writes
/// flightpath-DD-MM-YYYY.txt and readings-DD-MM-YYYY.geojson into the
/// current directory. The subcommands below do the same and more.
#[derive(Debug, Parser)]
#[command(name = "aqmaps", version, about, long_about, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan one day's flight and write its two reports.
    Fly(fly::FlyArgs),
    /// Re-check flight files against the day's data, by every rule of the spec; or, with --world and --dir, a fleet plan directory against its world.
    Check(check::CheckArgs),
    /// Plan and check every (day, start) pair of a date range in parallel, or every world of a list as a fleet day; optionally one shard of them.
    Batch(batch::BatchArgs),
    /// Merge the shard summaries (summary-K-of-N.json) of a sharded batch into the summary one unsharded run prints.
    Merge(batch::MergeArgs),
    /// Serve a data directory (or the sample world) over HTTP.
    Serve(serve::ServeArgs),
    /// Export a flightpath file to QGroundControl (.plan), Mission Planner (.waypoints) or Google Earth (.kml); or, with --world and --dir, every sortie of a fleet day.
    Export(outputs::ExportArgs),
    /// Draw a readings GeoJSON file as a map picture (PNG or SVG); or, with --world and --dir, a fleet day.
    Render(outputs::RenderArgs),
    /// Write an offline, interactive HTML viewer for a readings GeoJSON file; or, with --world and --dir, for a fleet day.
    View(outputs::ViewArgs),
    /// Write a world file (FLEET.md): a campus day with one depot at the start, or a generated city.
    World(world::WorldArgs),
    /// Plan a fleet day: sorties from depots over a world file, into a plan directory.
    Fleet(fleet::FleetArgs),
    /// Write the crew sheet (crew.md) of a fleet plan directory: sorties per depot in take-off order, drones' timelines, batteries to replace.
    Crew(fleet::CrewCmdArgs),
    /// The readings archive: every day's readings in one GeoPackage file; add, check, coverage, export, plot, view.
    Archive(archive::ArchiveArgs),
}

/// Entry point: parses `args` (including the program name) and runs.
pub fn main_with_args(args: Vec<String>) -> ExitCode {
    // The team's form starts with the day of the month; every subcommand
    // starts with a word.
    let spec_form = args.get(1).is_some_and(|a| a.parse::<u32>().is_ok());
    let result = if spec_form {
        match spec::SpecArgs::try_parse_from(&args) {
            Ok(spec) => spec::run(spec),
            Err(e) => return clap_exit(e),
        }
    } else {
        match Cli::try_parse_from(&args) {
            Ok(cli) => run(cli),
            Err(e) => return clap_exit(e),
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("aqmaps: error: {e}");
            e.exit_code()
        }
    }
}

fn clap_exit(e: clap::Error) -> ExitCode {
    let _ = e.print();
    if e.use_stderr() {
        ExitCode::Usage
    } else {
        ExitCode::Success
    }
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Fly(a) => fly::run(a),
        Command::Check(a) => check::run(a),
        Command::Batch(a) => batch::run(a),
        Command::Merge(a) => batch::merge(a),
        Command::Serve(a) => serve::run(a),
        Command::Export(a) => outputs::export(a),
        Command::Render(a) => outputs::render(a),
        Command::View(a) => outputs::view(a),
        Command::World(a) => world::run(a),
        Command::Fleet(a) => fleet::run(a),
        Command::Crew(a) => fleet::crew(a),
        Command::Archive(a) => archive::run(a),
    }
}
