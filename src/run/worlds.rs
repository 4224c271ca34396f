//! Many fleet days at once (`aqmaps batch --worlds LIST --out OUT`): every
//! world of a list planned as a fleet day ([`day::run`], then
//! [`write_plan_dir`], as `aqmaps fleet` does) into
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
//! the same row. The statistics are [`WorldSummary::from_rows`]
//! (`run::summary`, pure, also used by `merge`). This module does not
//! parse command lines or print.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::day;
use super::files::{remove_stale_temporaries, write_plan_dir};
use super::progress;
use super::shard::{self, Shard};
use super::summary::{WorldRow, WorldSummary};
use crate::check::{self, PlanFiles, PlanReport};
use crate::error::Error;
use crate::fleet::FleetConfig;
use crate::plan::Effort;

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
    WorldRow::failed(&w.name, &w.path.display().to_string(), reason, seconds)
}

/// Plans world `w` into `dir` (written whole, or not at all).
fn plan_world(w: &WorldEntry, cfg: &WorldsConfig, dir: &Path) -> WorldRow {
    let t = Instant::now();
    let world = match crate::source::load_world_file(&w.path) {
        Ok(world) => world,
        Err(e) => return failed(w, e.to_string(), t.elapsed().as_secs_f64()),
    };
    let fc = FleetConfig { seed: cfg.seed, effort: cfg.effort };
    let outcome = match day::run(&world, &fc, &|_, _| {}) {
        Ok(o) => o,
        Err(e) => return failed(w, e.to_string(), t.elapsed().as_secs_f64()),
    };
    if let Err(e) = write_plan_dir(dir, &outcome.files) {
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
    let bar = progress::bar(worlds.len() as u64, "worlds ({eta} left)", cfg.progress);
    let pool = progress::pool(cfg.jobs)?;
    if cfg.resume {
        // What a killed run of this shard left half-written.
        let names: std::collections::HashSet<String> =
            worlds.iter().map(|w| w.name.clone()).collect();
        remove_stale_temporaries(&cfg.out, &names);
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
