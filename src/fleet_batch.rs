//! Many fleet days at once (`aqmaps batch --worlds LIST --out OUT`): every
//! world of a list planned as a fleet day ([`crate::day::run`], then
//! [`crate::day::write_plan_dir`], as `aqmaps fleet` does) into
//! `OUT/<world-name>/`, summarised per world (total moves, sorties, lower
//! bound, legal and complete by the referee, unreachable sensors, seconds)
//! and over all worlds.
//!
//! Worlds are planned one after the other, each with every worker thread
//! (a fleet day is parallel inside; planning several big worlds at once
//! would only multiply peak memory). With a [`Shard`] only that share of
//! the list is planned; with `resume` a world whose plan directory is
//! already written and passes [`check::check_plan`] is taken from disk.
//! Every row is derived from the plan directory's files (the referee's
//! report and `plan.json`), whether just planned or resumed, so both give
//! the same row. The statistics are [`WorldSummary::from_rows`], pure, also
//! used by `merge`. This module does not parse command lines or print.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::check::{self, PlanFiles, PlanReport};
use crate::error::Error;
use crate::fleet::FleetConfig;
use crate::plan::Effort;
use crate::shard::{self, Shard};

/// One world of the list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorldEntry {
    /// Its name: the file name without extension; its plan goes into
    /// `OUT/<name>/`.
    pub name: String,
    /// The world file (absolute).
    pub path: PathBuf,
}

/// Reads a world list: one world file per line, `#` starts a comment,
/// blank lines are ignored, a relative path is relative to the list's own
/// directory. Two worlds with the same name (file name without extension)
/// are refused, naming both lines, since their plans would share
/// `OUT/<name>/`.
pub fn parse_world_list(text: &str, list: &Path) -> Result<Vec<WorldEntry>, Error> {
    let base = match list.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut out: Vec<(usize, WorldEntry)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = || format!("{}:{}", list.display(), i + 1);
        let given = Path::new(line);
        let joined = if given.is_absolute() { given.to_path_buf() } else { base.join(given) };
        let path = std::fs::canonicalize(&joined)
            .or_else(|_| std::path::absolute(&joined))
            .map_err(|e| Error::BadData { location: at(), reason: format!("{line}: {e}") })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if name.is_empty() || name.starts_with('.') || name.ends_with(".json") {
            return Err(Error::BadData {
                location: at(),
                reason: format!(
                    "{line}: a world file needs a plain name (its plan goes into OUT/NAME/)"
                ),
            });
        }
        if let Some((j, _)) = out.iter().find(|(_, w)| w.name == name) {
            return Err(Error::BadData {
                location: at(),
                reason: format!(
                    "the world name {name:?} is also on line {j}; worlds need distinct file names \
                     (each plan goes into OUT/NAME/)"
                ),
            });
        }
        out.push((i + 1, WorldEntry { name, path }));
    }
    if out.is_empty() {
        return Err(Error::BadData {
            location: list.display().to_string(),
            reason: "no world files in the list".into(),
        });
    }
    Ok(out.into_iter().map(|(_, w)| w).collect())
}

/// What to run.
#[derive(Clone, Debug)]
pub struct WorldsConfig {
    /// The worlds, in the list's order.
    pub worlds: Vec<WorldEntry>,
    /// Planner seed.
    pub seed: u64,
    /// Planner effort.
    pub effort: Effort,
    /// Worker threads (0 = one per core).
    pub jobs: usize,
    /// The output directory; world `NAME` is planned into `out/NAME/`.
    pub out: PathBuf,
    /// Show a progress bar (only sensible on a terminal).
    pub progress: bool,
    /// Plan only this share of the worlds ([`shard::members`] over the
    /// list's order).
    pub shard: Option<Shard>,
    /// Take worlds whose plan directory passes the referee from disk.
    pub resume: bool,
    /// A test hook: stop (with an error and no summary) once this many
    /// worlds have been planned and written in this run.
    pub stop_after: Option<usize>,
}

/// The result of one world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldRow {
    /// The world's name (its plan is in `OUT/<name>/`).
    pub name: String,
    /// The world file.
    pub world: String,
    /// Sensors in the world (0 if it could not be loaded).
    pub sensors: usize,
    /// Sensors read.
    pub sensors_read: usize,
    /// Sensors reported unreachable (with a proof the referee accepts).
    pub unreachable: usize,
    /// Sorties flown.
    pub sorties: usize,
    /// Moves of all sorties.
    pub total_moves: usize,
    /// The proven lower bound on the total (`plan.json`), if any.
    pub lower_bound: Option<usize>,
    /// The plan directory passed every rule of the referee.
    pub legal: bool,
    /// Every sensor read or provably unreachable.
    pub complete: bool,
    /// Seconds spent on the world (load, plan, check, write); 0 when resumed.
    pub seconds: f64,
    /// Why the world failed, if it did.
    pub failure: Option<String>,
}

/// Figures over all worlds.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldSummary {
    /// Every row, in the list's order.
    pub rows: Vec<WorldRow>,
    /// Number of worlds.
    pub worlds: usize,
    /// Worlds whose plan is legal.
    pub legal: usize,
    /// Worlds whose plan is complete.
    pub complete: usize,
    /// Unreachable sensors over all worlds.
    pub unreachable: usize,
    /// Sorties over all worlds.
    pub sorties: usize,
    /// Moves over all worlds.
    pub total_moves: usize,
    /// Sum of the lower bounds of the planned worlds that have one.
    pub lower_bound: usize,
    /// Sum of the totals of those same worlds (to compare with the bound).
    pub bounded_moves: usize,
    /// Mean total moves per planned world.
    pub mean_total_moves: f64,
    /// Median total moves per planned world.
    pub median_total_moves: f64,
    /// 95th percentile (nearest rank) of total moves per planned world.
    pub p95_total_moves: usize,
    /// Largest total of a world.
    pub max_total_moves: usize,
    /// Mean seconds per planned world.
    pub mean_seconds: f64,
    /// Longest world.
    pub max_seconds: f64,
    /// Wall-clock time of the whole batch.
    pub wall_seconds: f64,
}

impl WorldSummary {
    /// Computes the figures over `rows`; per-world statistics cover the
    /// worlds that were planned (a plan was written or found).
    pub fn from_rows(rows: Vec<WorldRow>, wall_seconds: f64) -> WorldSummary {
        let planned: Vec<&WorldRow> = rows.iter().filter(|r| r.failure.is_none()).collect();
        let mut totals: Vec<usize> = planned.iter().map(|r| r.total_moves).collect();
        totals.sort_unstable();
        let totalsf: Vec<f64> = totals.iter().map(|&m| m as f64).collect();
        let n = planned.len().max(1) as f64;
        let bounded: Vec<(usize, usize)> =
            planned.iter().filter_map(|r| r.lower_bound.map(|b| (r.total_moves, b))).collect();
        let mut secs: Vec<f64> = planned.iter().map(|r| r.seconds).collect();
        secs.sort_by(f64::total_cmp);
        WorldSummary {
            worlds: rows.len(),
            legal: rows.iter().filter(|r| r.legal).count(),
            complete: rows.iter().filter(|r| r.complete).count(),
            unreachable: rows.iter().map(|r| r.unreachable).sum(),
            sorties: rows.iter().map(|r| r.sorties).sum(),
            total_moves: rows.iter().map(|r| r.total_moves).sum(),
            lower_bound: bounded.iter().map(|&(_, b)| b).sum(),
            bounded_moves: bounded.iter().map(|&(m, _)| m).sum(),
            mean_total_moves: totalsf.iter().sum::<f64>() / n,
            median_total_moves: crate::batch::median(&totalsf),
            p95_total_moves: crate::batch::p95(&totals),
            max_total_moves: totals.last().copied().unwrap_or(0),
            mean_seconds: secs.iter().sum::<f64>() / n,
            max_seconds: secs.last().copied().unwrap_or(0.0),
            wall_seconds,
            rows,
        }
    }

    /// True when every world's plan is legal and complete.
    pub fn all_good(&self) -> bool {
        self.worlds > 0 && self.legal == self.worlds && self.complete == self.worlds
    }

    /// The rows that failed.
    pub fn failures(&self) -> impl Iterator<Item = &WorldRow> {
        self.rows.iter().filter(|r| !(r.legal && r.complete))
    }

    /// The summary as one JSON object.
    pub fn to_json(&self) -> serde_json::Value {
        let failures: Vec<serde_json::Value> = self
            .failures()
            .map(|r| {
                serde_json::json!({
                    "world": r.name,
                    "reason": r.failure.clone().unwrap_or_default(),
                })
            })
            .collect();
        serde_json::json!({
            "worlds": self.worlds,
            "legal": self.legal,
            "complete": self.complete,
            "unreachable": self.unreachable,
            "sorties": self.sorties,
            "total_moves": self.total_moves,
            "lower_bound": self.lower_bound,
            "bounded_moves": self.bounded_moves,
            "mean_total_moves": self.mean_total_moves,
            "median_total_moves": self.median_total_moves,
            "p95_total_moves": self.p95_total_moves,
            "max_total_moves": self.max_total_moves,
            "mean_seconds": self.mean_seconds,
            "max_seconds": self.max_seconds,
            "wall_seconds": self.wall_seconds,
            "failures": failures,
            "per_world": self.rows,
        })
    }

    /// The summary as a small human-readable table, one line per world.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "worlds             {}", self.worlds);
        let _ = writeln!(s, "legal              {}", self.legal);
        let _ = writeln!(s, "complete           {}", self.complete);
        let _ = writeln!(
            s,
            "moves              {} in {} sorties (lower bound {} for {} of them)",
            self.total_moves, self.sorties, self.lower_bound, self.bounded_moves
        );
        let _ = writeln!(
            s,
            "per world          mean {:.2}  median {}  p95 {}  max {}",
            self.mean_total_moves,
            self.median_total_moves,
            self.p95_total_moves,
            self.max_total_moves
        );
        let _ = writeln!(s, "unreachable        {} sensors", self.unreachable);
        let _ = writeln!(
            s,
            "planning time      mean {:.3} s  max {:.3} s",
            self.mean_seconds, self.max_seconds
        );
        let _ = writeln!(s, "wall time          {:.1} s", self.wall_seconds);
        for r in &self.rows {
            let _ = writeln!(
                s,
                "  {}: {} moves, {} sorties, lower bound {}, {}/{} sensors read, {} unreachable, {}, {:.1} s",
                r.name,
                r.total_moves,
                r.sorties,
                r.lower_bound.map_or("none".to_string(), |b| b.to_string()),
                r.sensors_read,
                r.sensors,
                r.unreachable,
                match (r.legal, r.complete) {
                    (true, true) => "legal and complete",
                    (true, false) => "legal, NOT complete",
                    _ => "FAILED",
                },
                r.seconds
            );
        }
        let failures: Vec<&WorldRow> = self.failures().collect();
        if !failures.is_empty() {
            let _ = writeln!(s, "failures           {}", failures.len());
            for r in failures {
                let _ = writeln!(s, "  {}: {}", r.name, r.failure.as_deref().unwrap_or("failed"));
            }
        }
        s
    }
}

/// The row of a world whose plan directory's files gave `report` (and
/// whose `plan.json` is `plan_json`).
fn row_from_plan(w: &WorldEntry, report: &PlanReport, plan_json: &[u8], seconds: f64) -> WorldRow {
    let lower_bound = serde_json::from_slice::<serde_json::Value>(plan_json)
        .ok()
        .and_then(|v| v.get("lower_bound").and_then(serde_json::Value::as_u64))
        .map(|b| b as usize);
    WorldRow {
        name: w.name.clone(),
        world: w.path.display().to_string(),
        sensors: report.sensors,
        sensors_read: report.sensors_read,
        unreachable: report.unreachable,
        sorties: report.sorties.len(),
        total_moves: report.total_moves(),
        lower_bound,
        legal: report.legal(),
        complete: report.complete(),
        seconds,
        failure: None,
    }
}

fn failed(w: &WorldEntry, reason: String, seconds: f64) -> WorldRow {
    WorldRow {
        name: w.name.clone(),
        world: w.path.display().to_string(),
        sensors: 0,
        sensors_read: 0,
        unreachable: 0,
        sorties: 0,
        total_moves: 0,
        lower_bound: None,
        legal: false,
        complete: false,
        seconds,
        failure: Some(reason),
    }
}

/// Plans world `w` into `dir` (written whole, or not at all).
fn plan_world(w: &WorldEntry, cfg: &WorldsConfig, dir: &Path) -> WorldRow {
    let t = Instant::now();
    let world = match crate::source::load_world_file(&w.path) {
        Ok(world) => world,
        Err(e) => return failed(w, e.to_string(), t.elapsed().as_secs_f64()),
    };
    let fc = FleetConfig { seed: cfg.seed, effort: cfg.effort };
    let outcome = match crate::day::run(&world, &fc, &|_, _| {}) {
        Ok(o) => o,
        Err(e) => return failed(w, e.to_string(), t.elapsed().as_secs_f64()),
    };
    if let Err(e) = crate::day::write_plan_dir(dir, &outcome.files) {
        return failed(w, e.to_string(), t.elapsed().as_secs_f64());
    }
    let plan_json =
        outcome.files.iter().find(|(n, _)| n == "plan.json").map_or(&[][..], |(_, b)| b);
    row_from_plan(w, &outcome.report, plan_json, t.elapsed().as_secs_f64())
}

/// The row of world `w` if its plan directory `dir` is written and passes
/// the referee as legal and complete (for `--resume`).
fn finished(w: &WorldEntry, dir: &Path) -> Option<WorldRow> {
    if !dir.join("plan.json").is_file() {
        return None;
    }
    let world = crate::source::load_world_file(&w.path).ok()?;
    let mut files = PlanFiles::new();
    for (name, contents) in crate::source::read_dir_files(dir, PlanFiles::is_relevant).ok()? {
        match contents {
            Ok(bytes) => files.insert(name, bytes),
            Err(reason) => files.insert_unreadable(name, reason),
        }
    }
    let report = check::check_plan(&files, &world);
    if !(report.legal() && report.complete()) {
        return None;
    }
    let plan_json = files.get("plan.json")?.ok()?.to_vec();
    Some(row_from_plan(w, &report, &plan_json, 0.0))
}

/// Runs the batch of worlds (or of `cfg.shard`'s share of them). Returns
/// the summary and how many worlds were taken from disk (`cfg.resume`).
pub fn run(cfg: &WorldsConfig) -> Result<(WorldSummary, usize), Error> {
    if cfg.worlds.is_empty() {
        return Err(Error::Usage("no worlds to plan".into()));
    }
    let mut worlds: Vec<&WorldEntry> = cfg.worlds.iter().collect();
    if let Some(shard) = cfg.shard {
        let keys: Vec<usize> = (0..worlds.len()).collect();
        worlds = shard::members(&keys, shard).into_iter().map(|i| worlds[i]).collect();
    }
    std::fs::create_dir_all(&cfg.out)
        .map_err(|source| Error::Write { path: cfg.out.display().to_string(), source })?;
    let bar = if cfg.progress {
        let bar = indicatif::ProgressBar::new(worlds.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} worlds ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.jobs)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start {} worker threads: {e}", cfg.jobs)))?;
    if cfg.resume {
        // What a killed run of this shard left half-written.
        let names: std::collections::HashSet<String> =
            worlds.iter().map(|w| w.name.clone()).collect();
        crate::job::remove_stale_temporaries(&cfg.out, &names);
    }
    let t0 = Instant::now();
    let (mut rows, mut planned, mut resumed) = (Vec::with_capacity(worlds.len()), 0, 0);
    for w in worlds {
        if cfg.stop_after.is_some_and(|n| planned >= n) {
            bar.finish_and_clear();
            return Err(Error::Usage(format!(
                "stopped after {planned} planned worlds, as AQMAPS_STOP_AFTER (a test hook) \
                 asks; no summary written (rerun with --resume)"
            )));
        }
        let dir = cfg.out.join(&w.name);
        let row = match cfg.resume.then(|| finished(w, &dir)).flatten() {
            Some(row) => {
                resumed += 1;
                row
            }
            None => {
                planned += 1;
                pool.install(|| plan_world(w, cfg, &dir))
            }
        };
        rows.push(row);
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok((WorldSummary::from_rows(rows, t0.elapsed().as_secs_f64()), resumed))
}
