//! `aqmaps batch` (many days and starts, or many worlds, optionally one
//! shard of them) and `aqmaps merge` (the shards' summaries as one): the
//! inputs record, the run, and the summary as a table or JSON.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use clap::Args;

use super::args::{
    bound_strength, effort, effort_name, export_format, export_name, source, source_label,
    stop_after, BoundArg, EffortArg, ExportFormatArg, SourceArgs,
};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::run::batch::{self, BatchConfig};
use crate::run::files::write_file;
use crate::run::summary::{Summary, WorldSummary};
use crate::source::read_text_file;

#[derive(Debug, Args)]
pub(super) struct BatchArgs {
    /// First day, YYYY-MM-DD.
    #[arg(long, value_parser = crate::source::parse_date, requires = "to", required_unless_present_any = ["dates", "worlds"])]
    from: Option<NaiveDate>,
    /// Last day (inclusive), YYYY-MM-DD.
    #[arg(long, value_parser = crate::source::parse_date, requires = "from")]
    to: Option<NaiveDate>,
    /// Instead of a range: a comma-separated list of days, YYYY-MM-DD,...
    #[arg(long, value_delimiter = ',', value_parser = crate::source::parse_date, conflicts_with_all = ["from", "to"])]
    dates: Vec<NaiveDate>,
    /// One start position LAT,LON for every day.
    #[arg(long, value_parser = crate::source::parse_start, allow_hyphen_values = true, conflicts_with = "starts", required_unless_present_any = ["starts", "worlds"])]
    start: Option<Point>,
    /// A file with one start LAT,LON per line (# starts a comment).
    #[arg(long, value_name = "FILE")]
    starts: Option<PathBuf>,
    /// Add every flight to this readings archive (a GeoPackage) as it is written; with --shard K/N, to FILE-K-of-N.gpkg.
    #[arg(long, value_name = "FILE", requires = "out", conflicts_with = "worlds")]
    archive: Option<PathBuf>,
    /// Instead of days: a file listing world files (FLEET.md), one per line (# comments; relative paths are relative to the list), each planned as a fleet day into OUT/<world-name>/ (needs --out).
    #[arg(long, value_name = "LIST", requires = "out", conflicts_with_all = ["from", "to", "dates", "start", "starts", "server", "data", "sample", "export", "render"])]
    worlds: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Write every flight's reports into this directory (one sub-directory per start when there are several).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Random seed for the planner.
    #[arg(long, default_value_t = 5678)]
    seed: u64,
    /// Planning effort.
    #[arg(long, value_enum, default_value = "default")]
    effort: EffortArg,
    /// Which proven lower bound each flight reports (rows, mean bound and gap).
    #[arg(long, value_enum, default_value = "strong")]
    bound: BoundArg,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Also write each flight as a mission/map file beside its reports (needs --out).
    #[arg(long, value_enum, value_name = "FORMAT", requires = "out")]
    export: Option<ExportFormatArg>,
    /// Also draw every flight's map as map-DD-MM-YYYY.png beside its reports (needs --out).
    #[arg(long, requires = "out")]
    render: bool,
    /// Plan only shard K of N (1 <= K <= N): every N-th of the sorted (day, start) pairs or worlds, and write OUT/summary-K-of-N.json for `aqmaps merge` (needs --out).
    #[arg(long, value_name = "K/N", requires = "out")]
    shard: Option<String>,
    /// Skip every pair or world whose outputs are already in OUT and pass the checker (after a killed or preempted run); needs --out.
    #[arg(long, requires = "out")]
    resume: bool,
}

#[derive(Debug, Args)]
pub(super) struct MergeArgs {
    /// The output directory of the shards (holding summary-1-of-N.json ... summary-N-of-N.json).
    dir: PathBuf,
    /// Also write the merged summary as JSON to this file.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print the merged summary as one JSON object on stdout (as batch --json does).
    #[arg(long)]
    json: bool,
}

pub(super) fn run(a: BatchArgs) -> Result<ExitCode, Error> {
    let shard = a
        .shard
        .as_deref()
        .map(crate::run::shard::Shard::parse)
        .transpose()
        .map_err(Error::Usage)?;
    if let Some(list) = &a.worlds {
        return run_world_batch(&a, list, shard);
    }
    let src = source(&a.source)?;
    let starts = match (&a.start, &a.starts) {
        (Some(p), _) => vec![*p],
        (None, Some(path)) => crate::source::parse_starts_file(&read_text_file(path)?, path)?,
        (None, None) => return Err(Error::Usage("give --start or --starts".into())),
    };
    let dates = match (a.from, a.to) {
        (Some(from), Some(to)) if to < from => {
            return Err(Error::Usage(format!("--to {to} is before --from {from}")));
        }
        (Some(from), Some(to)) => batch::dates(from, to),
        _ => a.dates.clone(),
    };
    let speed = crate::stats::DEFAULT_SPEED_M_S;
    let inputs = crate::run::shard::Inputs::flights(
        &dates,
        &starts,
        source_label(&a.source),
        a.seed,
        effort_name(a.effort),
        match a.bound {
            BoundArg::Pairwise => "pairwise",
            BoundArg::Strong => "strong",
        },
        speed,
        a.export.map(|f| export_name(f).to_string()),
        a.render,
    );
    if let (Some(out), true) = (&a.out, shard.is_some() || a.resume) {
        std::fs::create_dir_all(out)
            .map_err(|source| Error::Write { path: out.display().to_string(), source })?;
        crate::run::shard::claim(out, &inputs)?;
    }
    let cfg = BatchConfig {
        dates,
        starts,
        seed: a.seed,
        effort: effort(a.effort),
        bound: bound_strength(a.bound),
        jobs: a.jobs,
        out: a.out.clone(),
        progress: std::io::stderr().is_terminal(),
        export: a.export.map(export_format),
        speed,
        render: a.render,
        shard,
        resume: a.resume,
        stop_after: stop_after(),
    };
    let archive_file = a
        .archive
        .as_deref()
        .map(|f| super::archive::batch_archive(f, shard.map(|s| (s.index, s.count))));
    let (summary, resumed) = batch::run_with_archive(src.as_ref(), &cfg, archive_file.as_deref())?;
    if a.resume {
        eprintln!("resumed {resumed} of {} flights from {}", summary.flights, out_name(&a.out));
    }
    if let (Some(shard), Some(out)) = (shard, &a.out) {
        let path =
            crate::run::shard::write_summary(out, shard, &inputs, summary.to_json(), resumed)?;
        eprintln!("wrote {} (shard {shard}: {} flights)", path.display(), summary.flights);
        if summary.flights == 0 {
            print_flight_summary(&summary, a.json);
            return Ok(ExitCode::Success);
        }
    }
    print_flight_summary(&summary, a.json);
    Ok(if summary.all_good() { ExitCode::Success } else { ExitCode::CheckFailed })
}

fn out_name(out: &Option<PathBuf>) -> String {
    out.as_ref().map_or_else(|| "-".into(), |o| o.display().to_string())
}

/// Prints a flight batch's summary as `batch` does: JSON, or the table and
/// the battery list.
fn print_flight_summary(summary: &Summary, json: bool) {
    if json {
        println!("{}", summary.to_json());
        return;
    }
    print!("{}", summary.to_text());
    let low: Vec<String> = summary
        .rows
        .iter()
        .flat_map(|r| {
            r.low_battery.iter().map(move |(l, b)| {
                format!("  {} from ({}, {}): {l}  (battery {b:.1} %)", r.date, r.start.y, r.start.x)
            })
        })
        .collect();
    if !low.is_empty() {
        println!("sensors needing a new battery ({} visits):", low.len());
        for line in &low {
            println!("{line}");
        }
    }
}

/// Prints a world batch's summary (JSON or the table) and returns its exit
/// code: 0 all legal and complete with nothing unreachable, 4 when some
/// sensors are unreachable, 1 when a world failed.
fn print_world_summary(summary: &WorldSummary, json: bool) -> ExitCode {
    if json {
        println!("{}", summary.to_json());
    } else {
        print!("{}", summary.to_text());
    }
    if !summary.all_good() {
        ExitCode::CheckFailed
    } else if summary.unreachable > 0 {
        ExitCode::Partial
    } else {
        ExitCode::Success
    }
}

/// `batch --worlds LIST --out OUT`: every world of the list as a fleet day.
fn run_world_batch(
    a: &BatchArgs,
    list: &Path,
    shard: Option<crate::run::shard::Shard>,
) -> Result<ExitCode, Error> {
    use crate::run::worlds::{parse_world_list, WorldsConfig};
    let Some(out) = &a.out else {
        return Err(Error::Usage("--worlds needs --out".into()));
    };
    let worlds = parse_world_list(&read_text_file(list)?, list)?;
    let paths: Vec<PathBuf> = worlds.iter().map(|w| w.path.clone()).collect();
    let inputs = crate::run::shard::Inputs::worlds(&paths, a.seed, effort_name(a.effort));
    std::fs::create_dir_all(out)
        .map_err(|source| Error::Write { path: out.display().to_string(), source })?;
    if shard.is_some() || a.resume {
        crate::run::shard::claim(out, &inputs)?;
    }
    let cfg = WorldsConfig {
        worlds,
        seed: a.seed,
        effort: effort(a.effort),
        jobs: a.jobs,
        out: out.clone(),
        progress: std::io::stderr().is_terminal(),
        shard,
        resume: a.resume,
        stop_after: stop_after(),
    };
    let (summary, resumed) = crate::run::worlds::run(&cfg)?;
    if a.resume {
        eprintln!("resumed {resumed} of {} worlds from {}", summary.worlds, out.display());
    }
    if let Some(shard) = shard {
        let path =
            crate::run::shard::write_summary(out, shard, &inputs, summary.to_json(), resumed)?;
        eprintln!("wrote {} (shard {shard}: {} worlds)", path.display(), summary.worlds);
        if summary.worlds == 0 {
            print_world_summary(&summary, a.json);
            return Ok(ExitCode::Success);
        }
    }
    Ok(print_world_summary(&summary, a.json))
}

/// `merge DIR`: the shards' summaries as one unsharded run's.
pub(super) fn merge(a: MergeArgs) -> Result<ExitCode, Error> {
    use crate::run::shard::MergedSummary;
    let merged = crate::run::shard::merge(&a.dir)?;
    let json = match &merged.summary {
        MergedSummary::Flights(s) => s.to_json(),
        MergedSummary::Worlds(s) => s.to_json(),
    };
    if let Some(path) = &a.output {
        let mut text = serde_json::to_string_pretty(&json).expect("serialises");
        text.push('\n');
        write_file(path, text.as_bytes())?;
    }
    let (items, what) = match &merged.summary {
        MergedSummary::Flights(s) => (s.flights, "flights"),
        MergedSummary::Worlds(s) => (s.worlds, "worlds"),
    };
    eprintln!(
        "merged {} shards of {}: {items} {what} ({} resumed){}",
        merged.shards,
        a.dir.display(),
        merged.resumed,
        a.output.as_ref().map_or(String::new(), |p| format!("; wrote {}", p.display()))
    );
    Ok(match &merged.summary {
        MergedSummary::Flights(s) => {
            print_flight_summary(s, a.json);
            if s.all_good() {
                ExitCode::Success
            } else {
                ExitCode::CheckFailed
            }
        }
        MergedSummary::Worlds(s) => print_world_summary(s, a.json),
    })
}
