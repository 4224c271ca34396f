//! Sharding a batch over many processes or machines, and merging the
//! shards back exactly.
//!
//! This module owns:
//!
//! - the deterministic split of a batch's work into `N` shares
//!   ([`Shard`], [`members`]): the items are sorted by their key — (day,
//!   position of the start in the list) for flights, the position in the
//!   list for worlds — and dealt round-robin, so shares differ by at most
//!   one item and neighbouring days (similar work) go to different shards.
//!   It depends only on the inputs, never on the machine, the thread count
//!   or the time;
//! - the record of a batch command's inputs ([`Inputs`]) that every shard
//!   summary carries and that `OUT/batch-inputs.json` holds, so that
//!   neither `merge` nor `--resume` mixes the work of different commands;
//! - the shard summary file `summary-K-of-N.json` ([`write_summary`]): the
//!   fields of `batch --json`, every row included, plus `shard` and
//!   `inputs`;
//! - [`merge`]: reads every shard summary of a directory, refuses (one line
//!   naming the file) a missing, duplicated or foreign shard or one of
//!   another `N`, and rebuilds the unsharded summary with the same code
//!   that summarises an unsharded run ([`Summary::from_rows`],
//!   [`WorldSummary::from_rows`] in `run::summary`).
//!
//! It deliberately does not plan, check, schedule, retry or distribute
//! anything (Slurm or another engine runs the shards; `deploy/slurm/`), and
//! does not print or choose exit codes. The split and the comparison of
//! inputs are pure; only [`claim`], [`write_summary`] and [`merge`] touch
//! files.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::files::write_atomically;
use super::summary::{start_text, Row, Summary, WorldRow, WorldSummary};
use crate::error::Error;
use crate::geometry::Point;
use crate::source::parse_date;

/// Share `index` (1-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which share, 1..=count.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N (the message names the value and what
    /// is wrong with it).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = |why: &str| format!("--shard {s:?}: {why}");
        let (k, n) = s.split_once('/').ok_or_else(|| bad("expected K/N, e.g. 1/4"))?;
        let num = |t: &str| -> Option<usize> {
            let t = t.trim();
            (!t.is_empty() && t.bytes().all(|b| b.is_ascii_digit())).then(|| t.parse().ok())?
        };
        let (Some(k), Some(n)) = (num(k), num(n)) else {
            return Err(bad("K and N must be whole numbers, e.g. 1/4"));
        };
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k == 0 || k > n {
            return Err(bad(&format!("K must be between 1 and N = {n}")));
        }
        Ok(Shard { index: k, count: n })
    }

    /// `summary-K-of-N.json`.
    pub fn file_name(self) -> String {
        format!("summary-{}-of-{}.json", self.index, self.count)
    }

    /// The shard a file name `summary-K-of-N.json` stands for (any K and N,
    /// even out of range or with leading zeros; see [`merge`]).
    pub fn parse_file_name(name: &str) -> Option<(usize, usize)> {
        let rest = name.strip_prefix("summary-")?.strip_suffix(".json")?;
        let (k, n) = rest.split_once("-of-")?;
        let digits =
            |t: &str| !t.is_empty() && t.len() < 10 && t.bytes().all(|b| b.is_ascii_digit());
        if !digits(k) || !digits(n) {
            return None;
        }
        Some((k.parse().ok()?, n.parse().ok()?))
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The positions in `keys` of the items that belong to `shard`, in
/// increasing position order: the items sorted by key (ties by position)
/// and dealt round-robin, rank `r` to shard `r mod N + 1`. Over
/// `K = 1..=N` every position is in exactly one shard, and shard sizes
/// differ by at most one.
pub fn members<K: Ord>(keys: &[K], shard: Shard) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| keys[a].cmp(&keys[b]).then(a.cmp(&b)));
    let mut mine: Vec<usize> = order
        .into_iter()
        .enumerate()
        .filter(|(rank, _)| rank % shard.count == shard.index - 1)
        .map(|(_, pos)| pos)
        .collect();
    mine.sort_unstable();
    mine
}

/// The sort keys of a flight batch's pairs, in the order the batch
/// enumerates them (every start of the first day, then of the next, ...):
/// (day, position of the start in the list).
pub fn pair_keys(dates: &[NaiveDate], starts: usize) -> Vec<(NaiveDate, usize)> {
    dates.iter().flat_map(|&d| (0..starts).map(move |s| (d, s))).collect()
}

/// What a batch command plans: everything that decides its rows, and
/// nothing that only changes its speed (`--jobs`) or where it writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    /// The aqmaps version that planned it.
    pub aqmaps: String,
    /// `"flights"` ((day, start) pairs) or `"worlds"` (fleet days).
    pub kind: String,
    /// The days, YYYY-MM-DD, in the batch's order (flights).
    pub dates: Vec<String>,
    /// The starts, `LAT,LON`, in the batch's order (flights).
    pub starts: Vec<String>,
    /// Where the days come from: `sample`, `data DIR` (absolute) or
    /// `server URL` (flights).
    pub source: Option<String>,
    /// The world files, absolute, in the list's order (worlds).
    pub worlds: Vec<String>,
    /// Planner seed.
    pub seed: u64,
    /// Planner effort: `fast`, `default` or `max`.
    pub effort: String,
    /// The lower bound the rows report: `strong` or `pairwise` (flights;
    /// empty for worlds).
    pub bound: String,
    /// Cruise speed for the durations, m/s (flights).
    pub speed: f64,
    /// `--export` format, if any.
    pub export: Option<String>,
    /// `--render`.
    pub render: bool,
}

impl Inputs {
    /// A flight batch's inputs.
    #[allow(clippy::too_many_arguments)]
    pub fn flights(
        dates: &[NaiveDate],
        starts: &[Point],
        source: String,
        seed: u64,
        effort: &str,
        bound: &str,
        speed: f64,
        export: Option<String>,
        render: bool,
    ) -> Inputs {
        Inputs {
            aqmaps: env!("CARGO_PKG_VERSION").to_string(),
            kind: "flights".into(),
            dates: dates.iter().map(|d| d.to_string()).collect(),
            starts: starts.iter().map(|&p| start_text(p)).collect(),
            source: Some(source),
            worlds: Vec::new(),
            seed,
            effort: effort.into(),
            bound: bound.into(),
            speed,
            export,
            render,
        }
    }

    /// A world batch's inputs.
    pub fn worlds(worlds: &[PathBuf], seed: u64, effort: &str) -> Inputs {
        Inputs {
            aqmaps: env!("CARGO_PKG_VERSION").to_string(),
            kind: "worlds".into(),
            dates: Vec::new(),
            starts: Vec::new(),
            source: None,
            worlds: worlds.iter().map(|p| p.display().to_string()).collect(),
            seed,
            effort: effort.into(),
            bound: String::new(),
            speed: 0.0,
            export: None,
            render: false,
        }
    }

    /// How `self` differs from `other`, naming the first field that
    /// differs (with both values when they are short), or `None`.
    pub fn difference(&self, other: &Inputs) -> Option<String> {
        let (a, b) = (serde_json::to_value(self).ok()?, serde_json::to_value(other).ok()?);
        let (Value::Object(a), Value::Object(b)) = (a, b) else { return None };
        for (key, va) in &a {
            let vb = b.get(key).unwrap_or(&Value::Null);
            if va != vb {
                let (ta, tb) = (va.to_string(), vb.to_string());
                return Some(if ta.len() + tb.len() <= 120 {
                    format!("{key} {ta} against {tb}")
                } else {
                    match (va, vb) {
                        (Value::Array(x), Value::Array(y)) if x.len() != y.len() => {
                            format!("{key} differ ({} against {} entries)", x.len(), y.len())
                        }
                        _ => format!("{key} differ"),
                    }
                });
            }
        }
        None
    }

    /// How many items (pairs or worlds) the command has.
    fn item_count(&self) -> usize {
        if self.kind == "worlds" {
            self.worlds.len()
        } else {
            self.dates.len() * self.starts.len()
        }
    }

    /// The positions of the items of `shard` (as [`members`] deals them).
    fn members(&self, shard: Shard) -> Result<Vec<usize>, String> {
        if self.kind == "worlds" {
            let keys: Vec<usize> = (0..self.worlds.len()).collect();
            return Ok(members(&keys, shard));
        }
        let dates = self.dates.iter().map(|d| parse_date(d)).collect::<Result<Vec<_>, _>>()?;
        Ok(members(&pair_keys(&dates, self.starts.len()), shard))
    }

    /// The (date, start) texts of flight item `pos`.
    fn pair(&self, pos: usize) -> (String, String) {
        let s = self.starts.len().max(1);
        (self.dates[pos / s].clone(), self.starts[pos % s].clone())
    }
}

/// The name of the inputs record in a batch's output directory.
pub const INPUTS_FILE: &str = "batch-inputs.json";

/// Makes sure `out` holds only the work of the command `inputs`: if
/// `out/batch-inputs.json` exists it must record the same inputs (else a
/// one-line usage error naming the first difference); if not, it is
/// written (atomically; every shard of a command writes the same bytes).
pub fn claim(out: &Path, inputs: &Inputs) -> Result<(), Error> {
    let path = out.join(INPUTS_FILE);
    if path.exists() {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| Error::Usage(format!("{}: cannot read it: {e}", path.display())))?;
        let theirs: Inputs = serde_json::from_str(&text).map_err(|e| {
            Error::Usage(format!("{}: not a batch inputs record: {e}", path.display()))
        })?;
        if let Some(diff) = inputs.difference(&theirs) {
            return Err(Error::Usage(format!(
                "{} holds the work of a different batch command ({diff} in {}); \
                 choose another --out or remove that directory",
                out.display(),
                path.display()
            )));
        }
        return Ok(());
    }
    let mut text = serde_json::to_string_pretty(inputs).expect("inputs serialise");
    text.push('\n');
    write_atomically(out, INPUTS_FILE, text.as_bytes())
}

/// What a shard summary adds to the summary: which shard, how many items
/// it had, and how many of them `--resume` found finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// K.
    pub index: usize,
    /// N.
    pub count: usize,
    /// Items (pairs or worlds) in this shard.
    pub items: usize,
    /// Items found finished and checked, not planned again.
    pub resumed: usize,
}

/// Writes `out/summary-K-of-N.json` atomically: the summary's JSON (the
/// fields of `batch --json`) with `shard` and `inputs` added.
pub fn write_summary(
    out: &Path,
    shard: Shard,
    inputs: &Inputs,
    summary: Value,
    resumed: usize,
) -> Result<PathBuf, Error> {
    let Value::Object(mut map) = summary else {
        return Err(Error::IllegalFlight("a summary is not a JSON object".into()));
    };
    let items = map
        .get("per_flight")
        .or_else(|| map.get("per_world"))
        .and_then(Value::as_array)
        .map_or(0, Vec::len);
    let info = ShardInfo { index: shard.index, count: shard.count, items, resumed };
    map.insert("shard".into(), serde_json::to_value(info).expect("serialises"));
    map.insert("inputs".into(), serde_json::to_value(inputs).expect("serialises"));
    let mut text = serde_json::to_string_pretty(&Value::Object(map)).expect("serialises");
    text.push('\n');
    let name = shard.file_name();
    write_atomically(out, &name, text.as_bytes())?;
    Ok(out.join(name))
}

/// A merged batch.
#[derive(Clone, Debug)]
pub enum MergedSummary {
    /// A flight batch.
    Flights(Summary),
    /// A world batch.
    Worlds(WorldSummary),
}

/// The result of [`merge`].
#[derive(Clone, Debug)]
pub struct Merged {
    /// The summary an unsharded run would have printed (its wall time is
    /// the longest shard's).
    pub summary: MergedSummary,
    /// N.
    pub shards: usize,
    /// Items the shards found finished (`--resume`), in all.
    pub resumed: usize,
    /// The command's inputs.
    pub inputs: Inputs,
}

/// One parsed shard file.
struct ShardFile {
    name: String,
    shard: ShardInfo,
    inputs: Inputs,
    wall_seconds: f64,
    rows: Value,
}

fn parse_shard_file(path: &Path, name: &str) -> Result<ShardFile, Error> {
    let bad = |reason: String| Error::BadData { location: path.display().to_string(), reason };
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read it: {e}")))?;
    let mut v: Value = serde_json::from_slice(&bytes)
        .map_err(|e| bad(format!("not a shard summary (not JSON: {e})")))?;
    let mut take = |key: &str| v.get_mut(key).map(Value::take);
    let shard: ShardInfo = take("shard")
        .and_then(|s| serde_json::from_value(s).ok())
        .ok_or_else(|| bad("not a shard summary (no valid \"shard\" record)".into()))?;
    let inputs: Inputs = match take("inputs") {
        Some(i) => serde_json::from_value(i)
            .map_err(|e| bad(format!("not a shard summary (bad \"inputs\": {e})")))?,
        None => return Err(bad("not a shard summary (no \"inputs\" record)".into())),
    };
    let rows = take(if inputs.kind == "worlds" { "per_world" } else { "per_flight" })
        .filter(Value::is_array)
        .ok_or_else(|| bad("not a shard summary (no rows)".into()))?;
    let wall_seconds = v.get("wall_seconds").and_then(Value::as_f64).unwrap_or(0.0);
    Ok(ShardFile { name: name.to_string(), shard, inputs, wall_seconds, rows })
}

/// Reads every `summary-K-of-N.json` in `dir` and rebuilds the summary
/// one unsharded run of the same command would give (the same rows in the
/// same order, hence the same counts, means, medians, p95, maxima and
/// failures; timings aside). Refuses, with one line naming the file: a
/// directory without shard summaries, a file name that is not canonical
/// (`summary-01-of-4.json`), shards of different `N`, a missing shard, a
/// file holding another shard than its name says (a duplicate), a shard of
/// a different command, and rows that are not exactly the shard's share.
pub fn merge(dir: &Path) -> Result<Merged, Error> {
    let at = |name: &str| dir.join(name).display().to_string();
    let bad = |name: &str, reason: String| Error::BadData { location: at(name), reason };
    let entries =
        std::fs::read_dir(dir).map_err(|e| Error::Usage(format!("{}: {e}", dir.display())))?;
    let mut found: Vec<(usize, usize, String)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::Usage(format!("{}: {e}", dir.display())))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some((k, n)) = Shard::parse_file_name(&name) {
            if format!("summary-{k}-of-{n}.json") != name || k == 0 || k > n {
                return Err(bad(
                    &name,
                    "not a shard summary name (summary-K-of-N.json with 1 <= K <= N, no leading \
                     zeros); a copy of another shard?"
                        .into(),
                ));
            }
            found.push((n, k, name));
        }
    }
    if found.is_empty() {
        return Err(Error::BadData {
            location: dir.display().to_string(),
            reason: "no shard summaries (summary-K-of-N.json) here".into(),
        });
    }
    found.sort();
    // The N most files agree on; the first file of another N is refused.
    let mut counts: Vec<(usize, usize)> = Vec::new();
    for &(n, _, _) in &found {
        match counts.iter_mut().find(|(m, _)| *m == n) {
            Some((_, c)) => *c += 1,
            None => counts.push((n, 1)),
        }
    }
    let n = counts.iter().max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0))).map_or(0, |c| c.0);
    if let Some((m, _, name)) = found.iter().find(|(m, _, _)| *m != n) {
        return Err(bad(name, format!("a shard of {m}, but the other shards here are of {n}")));
    }
    for k in 1..=n {
        if !found.iter().any(|&(_, j, _)| j == k) {
            let name = Shard { index: k, count: n }.file_name();
            return Err(bad(
                &name,
                format!("missing: shard {k} of {n} has not finished (or its summary is elsewhere)"),
            ));
        }
    }
    let files = found
        .iter()
        .map(|(_, _, name)| parse_shard_file(&dir.join(name), name))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &files[0];
    let inputs = first.inputs.clone();
    let total = inputs.item_count();
    let mut flights: Vec<Option<Row>> = vec![None; total];
    let mut worlds: Vec<Option<WorldRow>> = vec![None; total];
    let mut resumed = 0;
    let mut wall: f64 = 0.0;
    for f in &files {
        let (k, _) = Shard::parse_file_name(&f.name).expect("parsed before");
        if f.shard.index != k || f.shard.count != n {
            return Err(bad(
                &f.name,
                format!(
                    "holds shard {} of {}, not {k} of {n}: a duplicate of another shard?",
                    f.shard.index, f.shard.count
                ),
            ));
        }
        if let Some(diff) = f.inputs.difference(&inputs) {
            return Err(bad(
                &f.name,
                format!("from a different command than {} ({diff})", first.name),
            ));
        }
        let shard = Shard { index: k, count: n };
        let positions = inputs.members(shard).map_err(|e| bad(&f.name, e))?;
        let rows = f.rows.as_array().expect("checked when parsed");
        if rows.len() != positions.len() {
            return Err(bad(
                &f.name,
                format!(
                    "has {} rows, but shard {shard} of this command has {} items",
                    rows.len(),
                    positions.len()
                ),
            ));
        }
        let not_share = || {
            bad(&f.name, format!("its rows are not shard {shard}'s share of the command's items"))
        };
        for (row, &pos) in rows.iter().zip(&positions) {
            if inputs.kind == "worlds" {
                let r: WorldRow = serde_json::from_value(row.clone())
                    .map_err(|e| bad(&f.name, format!("a world row is not valid: {e}")))?;
                if r.world != inputs.worlds[pos] {
                    return Err(not_share());
                }
                worlds[pos] = Some(r);
            } else {
                let r = Row::from_json(row.clone())
                    .map_err(|e| bad(&f.name, format!("a flight row is not valid: {e}")))?;
                let (d, s) = inputs.pair(pos);
                if r.date.to_string() != d || start_text(r.start) != s {
                    return Err(not_share());
                }
                flights[pos] = Some(r);
            }
        }
        resumed += f.shard.resumed;
        wall = wall.max(f.wall_seconds);
    }
    // Every position is dealt to exactly one shard, so every slot is full.
    let summary = if inputs.kind == "worlds" {
        let rows = worlds.into_iter().map(|r| r.expect("every item dealt once")).collect();
        MergedSummary::Worlds(WorldSummary::from_rows(rows, wall))
    } else {
        let rows = flights.into_iter().map(|r| r.expect("every item dealt once")).collect();
        MergedSummary::Flights(Summary::from_rows(rows, wall))
    };
    Ok(Merged { summary, shards: n, resumed, inputs })
}
