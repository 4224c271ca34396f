//! Plan directories (`FLEET.md`): the sortie files, the map
//! `readings.geojson` and the summary `plan.json`, checked together against
//! a fleet [`World`] with the rule ids and decisions of
//! `../shared/tools/validate_fleet.py`.
//!
//! Every sortie file is checked line by line as a flight is (see
//! `flightpath`), with the world's rules; then reads across sorties (each
//! sensor at most once, the first read by lowest sortie then line counts),
//! the map (one marker per world sensor, one LineString per sortie), the
//! summary, and completeness: every sensor read, or listed in
//! `unreachable` with the referee's proof (inside or on a zone, not strictly
//! inside the area, or at least the reach bound from every depot, see
//! [`PlanReport`]). Like the rest of `check`, this does no I/O: the caller
//! reads the directory into [`PlanFiles`].

use std::collections::BTreeMap;

use num_bigint::BigInt;
use num_rational::BigRational;
use serde_json::{Map, Value};

use super::context::{
    Context, FileKind, Issue, ENDPOINT_TOL, PLAN_FILE, POSITION_TOL, READINGS_FILE,
};
use super::exact::{self, Dyadic};
use super::flightpath::{check_lines, Outcome, Regime};
use super::json::{is_str, parse_strict_json};
use super::readings::{check_collection, MapIssues, Track, Tracks};
use crate::world::{Sensor, World, MOVE_LENGTH};

/// The most sorties a plan may have (a 10,000-sensor city needs a few
/// hundred). `validate_fleet.py` has no limit; here a `sortie-K.txt` with a
/// larger K is a stray file, and a longer `sorties` list in `plan.json` is
/// refused, rather than checking millions of missing files.
pub const MAX_SORTIES: usize = 100_000;

/// The files of a plan directory, in memory: name → contents, or why the
/// file could not be read. Only the names that matter to the checker are
/// needed (see [`PlanFiles::is_relevant`]); others are ignored.
#[derive(Clone, Debug, Default)]
pub struct PlanFiles {
    files: BTreeMap<String, Result<Vec<u8>, String>>,
}

impl PlanFiles {
    /// No files.
    pub fn new() -> PlanFiles {
        PlanFiles::default()
    }

    /// Does the checker look at a file of this name: `readings.geojson`,
    /// `plan.json`, or anything named `sortie-*.txt` (stray ones included)?
    pub fn is_relevant(name: &str) -> bool {
        name == READINGS_FILE || name == PLAN_FILE || sortie_like(name)
    }

    /// Adds (or replaces) a file and its contents.
    pub fn insert(&mut self, name: impl Into<String>, contents: impl Into<Vec<u8>>) {
        self.files.insert(name.into(), Ok(contents.into()));
    }

    /// Adds a file that exists but could not be read (not a regular file,
    /// too large, permission denied, ...), with the reason.
    pub fn insert_unreadable(&mut self, name: impl Into<String>, reason: impl Into<String>) {
        self.files.insert(name.into(), Err(reason.into()));
    }

    /// Removes a file; returns whether it was there.
    pub fn remove(&mut self, name: &str) -> bool {
        self.files.remove(name).is_some()
    }

    /// The contents of a file, `Err` with the reason if it could not be
    /// read, `None` if there is no such file.
    pub fn get(&self, name: &str) -> Option<Result<&[u8], &str>> {
        self.files.get(name).map(|f| f.as_ref().map(Vec::as_slice).map_err(String::as_str))
    }

    /// The file names, sorted (by code point, as Python sorts them).
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.files.keys().map(String::as_str)
    }
}

/// One sortie of a checked plan.
#[derive(Clone, Debug, PartialEq)]
pub struct SortieSummary {
    /// Its number K (file `sortie-K.txt`).
    pub number: usize,
    /// Was the file there and readable?
    pub present: bool,
    /// The depot it flies from (see the `start` rule), if known.
    pub depot: Option<String>,
    /// Its move lines (non-blank lines, well-formed or not).
    pub moves: usize,
    /// Sensors whose read in this sortie counts.
    pub reads: usize,
}

/// The verdict on a plan directory.
///
/// **Legal** means no issue other than `incomplete`; **complete** means
/// every sensor is read, or listed in `plan.json`'s `unreachable` and
/// provably unreadable: inside or on a no-fly zone, not strictly inside the
/// area, or at distance at least `(max_moves·(move_length + 2·tol +
/// 2·1e-12) + return_range)/2 + read_range` from every depot (`tol` the
/// end-point tolerance `1e-9·move_length/0.0003`), compared exactly: no
/// position of a sortie that returns is farther than half of that path
/// from its depot. Warnings (`borderline`, `bad-data`) affect neither.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanReport {
    /// The sorties, from 1 (those `plan.json` lists, or up to the largest
    /// `sortie-K.txt` when `plan.json` is unusable).
    pub sorties: Vec<SortieSummary>,
    /// Sensors in the world.
    pub sensors: usize,
    /// Sensors read (once) in some sortie.
    pub sensors_read: usize,
    /// Distinct world sensors `plan.json` lists as unreachable.
    pub unreachable: usize,
    /// Broken rules, in the referee's order (incompleteness included, rule
    /// `incomplete`).
    pub issues: Vec<Issue>,
    /// Sensors (world indices) `plan.json` lists as unreachable that the
    /// referee's simple rule does not prove unreachable: each is also an
    /// `incomplete` issue.
    pub unproven: Vec<usize>,
    /// `borderline` and `bad-data`.
    pub warnings: Vec<Issue>,
}

impl PlanReport {
    /// No issue except `incomplete`.
    pub fn legal(&self) -> bool {
        self.issues.iter().all(|i| i.rule == "incomplete")
    }

    /// Every sensor read or justly unreachable.
    pub fn complete(&self) -> bool {
        self.issues.iter().all(|i| i.rule != "incomplete")
    }

    /// Moves in all sorties.
    pub fn total_moves(&self) -> usize {
        self.sorties.iter().map(|s| s.moves).sum()
    }

    /// The longest sortie's moves (0 without sorties).
    pub fn max_sortie_moves(&self) -> usize {
        self.sorties.iter().map(|s| s.moves).max().unwrap_or(0)
    }

    /// The report with the keys of `validate_fleet.py --json`.
    pub fn to_json(&self) -> Value {
        let issues = |list: &[Issue]| list.iter().map(Issue::to_json).collect::<Vec<_>>();
        serde_json::json!({
            "legal": self.legal(),
            "complete": self.complete(),
            "sorties": self.sorties.len(),
            "total_moves": self.total_moves(),
            "max_sortie_moves": self.max_sortie_moves(),
            "sensors": self.sensors,
            "sensors_read": self.sensors_read,
            "unreachable": self.unreachable,
            "issues": issues(&self.issues),
            "warnings": issues(&self.warnings),
        })
    }

    /// The referee's summary line: `SUMMARY sorties=N total_moves=N
    /// sensors=N read=N unreachable=N legal=yes|no complete=yes|no
    /// max_sortie_moves=N`.
    pub fn summary_line(&self) -> String {
        let yes = |b: bool| if b { "yes" } else { "no" };
        format!(
            "SUMMARY sorties={} total_moves={} sensors={} read={} unreachable={} legal={} \
             complete={} max_sortie_moves={}",
            self.sorties.len(),
            self.total_moves(),
            self.sensors,
            self.sensors_read,
            self.unreachable,
            yes(self.legal()),
            yes(self.complete()),
            self.max_sortie_moves()
        )
    }
}

/// One sortie while checking.
struct Sortie {
    number: usize,
    present: bool,
    outcome: Option<Outcome>,
}

impl Sortie {
    fn moves(&self) -> usize {
        self.outcome.as_ref().map_or(0, |o| o.moves)
    }

    fn depot(&self) -> Option<usize> {
        self.outcome.as_ref().and_then(|o| o.depot)
    }
}

/// Checks a plan directory's files against `world` by every rule of
/// `validate_fleet.py` (the module doc and [`PlanReport`] say what legal and
/// complete mean).
pub fn check_plan(files: &PlanFiles, world: &World) -> PlanReport {
    let ctx = Context::new(world);
    let mut issues = Vec::new();
    let mut warnings = Vec::new();
    let plan = read_plan(files, &mut issues);

    // Which sortie files there are, and which are stray.
    let mut numbered: BTreeMap<usize, &str> = BTreeMap::new();
    let mut too_large: Vec<&str> = Vec::new();
    let mut stray: Vec<String> = Vec::new();
    for name in files.names() {
        match sortie_number(name) {
            Some(Some(k)) => {
                numbered.insert(k, name);
            }
            Some(None) => too_large.push(name),
            None if sortie_like(name) => stray.push(name.to_string()),
            None => {}
        }
    }
    let mut entries = plan.as_ref().and_then(|p| p.get("sorties")).and_then(Value::as_array);
    if let Some(list) = entries.filter(|l| l.len() > MAX_SORTIES) {
        issues.push(plan_issue(format!(
            "'sorties' has {} entries; at most {MAX_SORTIES} sorties are checked",
            list.len()
        )));
        entries = None;
    }
    let count = match entries {
        Some(list) => list.len(),
        None => numbered.keys().next_back().copied().unwrap_or(0),
    };
    stray.extend(numbered.iter().filter(|(&k, _)| k > count).map(|(_, n)| n.to_string()));
    // No leading zeros: longer numbers are larger.
    too_large.sort_by_key(|n| (n.len(), *n));
    stray.extend(too_large.iter().map(|n| n.to_string()));
    for name in stray {
        issues.push(Issue::new(
            FileKind::Other(name.clone()),
            None,
            "stray-file",
            format!("{name} is not one of sortie-1.txt .. sortie-{count}.txt"),
        ));
    }

    // Every sortie file, line by line.
    let mut sorties = Vec::with_capacity(count);
    for number in 1..=count {
        let file = FileKind::Sortie(number);
        let plan_depot = entries
            .and_then(|list| list[number - 1].as_object())
            .and_then(|entry| entry.get("depot"))
            .and_then(Value::as_str)
            .and_then(|name| ctx.depot_index.get(name).copied());
        let mut sortie = Sortie { number, present: false, outcome: None };
        let Some(&name) = numbered.get(&number) else {
            let message = format!("{} not found", sortie_name(number));
            issues.push(Issue::new(file, None, "missing-file", message));
            sorties.push(sortie);
            continue;
        };
        match files.get(name) {
            None => unreachable!("listed above"),
            Some(Err(reason)) => {
                issues.push(Issue::new(
                    file,
                    None,
                    "missing-file",
                    format!("cannot read {name}: {reason}"),
                ));
            }
            Some(Ok(bytes)) => {
                sortie.present = true;
                let text = match std::str::from_utf8(bytes) {
                    Ok(text) => std::borrow::Cow::Borrowed(text),
                    Err(e) => {
                        issues.push(Issue::new(
                            file.clone(),
                            None,
                            "format",
                            format!("not UTF-8: {e}"),
                        ));
                        String::from_utf8_lossy(bytes)
                    }
                };
                let regime = Regime::Sortie { plan_depot };
                let outcome = check_lines(&text, regime, &ctx, &file, &mut issues, &mut warnings);
                sortie.outcome = Some(outcome);
            }
        }
        sorties.push(sortie);
    }

    // Reads across sorties: the first (lowest sortie, then line) counts.
    let mut visited: Vec<Option<(usize, usize)>> = vec![None; world.sensors().len()];
    let mut reads_per_sortie = vec![0; sorties.len()];
    for (k, sortie) in sorties.iter().enumerate() {
        let Some(outcome) = &sortie.outcome else { continue };
        for &(i, line) in &outcome.reads {
            match visited[i] {
                Some((first, first_line)) => issues.push(Issue::new(
                    FileKind::Sortie(sortie.number),
                    Some(line),
                    "read-twice",
                    format!(
                        "{} was already read at {}:{first_line}",
                        world.sensors()[i].location,
                        sortie_name(first)
                    ),
                )),
                None => {
                    visited[i] = Some((sortie.number, line));
                    reads_per_sortie[k] += 1;
                }
            }
        }
    }
    let sensors_read = visited.iter().flatten().count();

    check_map(files, &ctx, &sorties, &visited, &mut issues, &mut warnings);
    let listed = match &plan {
        Some(plan) => check_summary(plan, &ctx, &sorties, &visited, sensors_read, &mut issues),
        None => vec![false; world.sensors().len()],
    };

    // Completeness.
    let bound = ReachBound::new(world);
    let mut unproven = Vec::new();
    for (i, sensor) in world.sensors().iter().enumerate() {
        if visited[i].is_some() {
            continue;
        }
        let message = if !listed[i] {
            format!("{} is neither read nor listed unreachable", sensor.location)
        } else if !provably_unreachable(&ctx, &bound, sensor) {
            unproven.push(i);
            format!(
                "{} is listed unreachable, but it is inside the area, outside every no-fly \
                 zone and within {:.9} of a depot",
                sensor.location, bound.float
            )
        } else {
            continue;
        };
        issues.push(Issue::new(FileKind::PlanJson, None, "incomplete", message));
    }

    let mut report = PlanReport {
        sorties: sorties
            .iter()
            .zip(&reads_per_sortie)
            .map(|(s, &reads)| SortieSummary {
                number: s.number,
                present: s.present,
                depot: s.depot().map(|d| world.depots()[d].name.clone()),
                moves: s.moves(),
                reads,
            })
            .collect(),
        sensors: world.sensors().len(),
        sensors_read,
        unreachable: listed.iter().filter(|&&l| l).count(),
        issues,
        unproven,
        warnings,
    };
    // A proven lower bound cannot exceed the moves of a legal, complete plan.
    let lower_bound = int_value(plan.as_ref().and_then(|p| p.get("lower_bound")));
    let total = report.total_moves();
    if let Some(bound) = lower_bound {
        if report.legal() && report.complete() && bound > total as i128 {
            report.issues.push(plan_issue(format!(
                "lower_bound {bound} exceeds total_moves {total} of this legal, complete plan"
            )));
        }
    }
    report
}

/// `sortie-K.txt`.
fn sortie_name(k: usize) -> String {
    format!("sortie-{k}.txt")
}

/// `sortie-.*\.txt` (Python's `.`: anything but a newline).
fn sortie_like(name: &str) -> bool {
    name.len() >= "sortie-.txt".len()
        && name.starts_with("sortie-")
        && name.ends_with(".txt")
        && !name[7..name.len() - 4].contains('\n')
}

/// For `sortie-K.txt` with K in `[1-9][0-9]*`: `Some(Some(K))`, or
/// `Some(None)` when K is above [`MAX_SORTIES`]; `None` for other names.
fn sortie_number(name: &str) -> Option<Option<usize>> {
    let digits = name.strip_prefix("sortie-")?.strip_suffix(".txt")?;
    let b = digits.as_bytes();
    if !matches!(b.first(), Some(b'1'..=b'9')) || !b.iter().all(u8::is_ascii_digit) {
        return None;
    }
    Some(digits.parse::<usize>().ok().filter(|&k| k <= MAX_SORTIES))
}

fn plan_issue(message: String) -> Issue {
    Issue::new(FileKind::PlanJson, None, "plan-json", message)
}

/// Strict JSON from a plan file's bytes; problems are reported under
/// `rule`, duplicate keys only when the whole text parses (as
/// `validate_fleet.py` does).
fn read_json(
    bytes: &[u8],
    file: &FileKind,
    rule: &'static str,
    issues: &mut Vec<Issue>,
) -> Option<Value> {
    let fail = |message: String| Issue::new(file.clone(), None, rule, message);
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => {
            issues.push(fail(format!("not valid JSON: not UTF-8 ({e})")));
            return None;
        }
    };
    let (parsed, duplicates) = parse_strict_json(text);
    match parsed {
        Ok(value) => {
            issues.extend(duplicates.iter().map(|key| fail(format!("duplicate key {key:?}"))));
            Some(value)
        }
        Err(e) => {
            issues.push(fail(format!("not valid JSON: {e}")));
            None
        }
    }
}

/// `plan.json` as an object, or `None` (reported) when it is missing or not
/// a JSON object.
fn read_plan(files: &PlanFiles, issues: &mut Vec<Issue>) -> Option<Map<String, Value>> {
    let bytes = match files.get(PLAN_FILE) {
        None => {
            issues.push(Issue::new(
                FileKind::PlanJson,
                None,
                "missing-file",
                format!("{PLAN_FILE} not found"),
            ));
            return None;
        }
        Some(Err(reason)) => {
            issues.push(Issue::new(
                FileKind::PlanJson,
                None,
                "missing-file",
                format!("cannot read {PLAN_FILE}: {reason}"),
            ));
            return None;
        }
        Some(Ok(bytes)) => bytes,
    };
    match read_json(bytes, &FileKind::PlanJson, "plan-json", issues)? {
        Value::Object(plan) => Some(plan),
        _ => {
            issues.push(plan_issue("top level is not a JSON object".into()));
            None
        }
    }
}

/// `readings.geojson`: one marker per world sensor (visited = read in some
/// sortie), one LineString per sortie.
fn check_map(
    files: &PlanFiles,
    ctx: &Context,
    sorties: &[Sortie],
    visited: &[Option<(usize, usize)>],
    issues: &mut Vec<Issue>,
    warnings: &mut Vec<Issue>,
) {
    let file = FileKind::PlanReadings;
    let bytes = match files.get(READINGS_FILE) {
        None => {
            let message = format!("{READINGS_FILE} not found");
            return issues.push(Issue::new(file, None, "missing-file", message));
        }
        Some(Err(reason)) => {
            let message = format!("cannot read {READINGS_FILE}: {reason}");
            return issues.push(Issue::new(file, None, "missing-file", message));
        }
        Some(Ok(bytes)) => bytes,
    };
    let Some(collection) = read_json(bytes, &file, "readings-json", issues) else {
        return;
    };
    let world = ctx.world;
    let tracks: Vec<Track> = sorties
        .iter()
        .map(|s| Track {
            depot: s.depot().map(|d| world.depots()[d].name.as_str()),
            positions: s.outcome.as_ref().map(|o| o.positions.as_slice()),
        })
        .collect();
    let visited: Vec<Option<String>> =
        visited.iter().map(|v| v.map(|(k, line)| format!("{}:{line}", sortie_name(k)))).collect();
    let mut bad_data = Vec::new();
    let mut out = MapIssues { file, issues, bad_data: &mut bad_data };
    check_collection(&collection, ctx, &visited, &Tracks::Sorties(&tracks), &mut out);
    // For a plan, bad data is a warning (the marker is not judged).
    warnings.append(&mut bad_data);
}

/// A JSON integer, as Python's `int` (not a float, not a boolean).
fn int_value(v: Option<&Value>) -> Option<i128> {
    let v = v?;
    v.as_u64().map(i128::from).or_else(|| v.as_i64().map(i128::from))
}

/// Is `v` the integer `n`?
fn is_int(v: Option<&Value>, n: usize) -> bool {
    int_value(v).is_some_and(|i| i == n as i128)
}

/// A value for a message: JSON, cut at 60 characters.
fn short(v: Option<&Value>) -> String {
    let Some(v) = v else { return "None".into() };
    let t = v.to_string();
    if t.chars().count() <= 60 {
        t
    } else {
        format!("{}...", t.chars().take(57).collect::<String>())
    }
}

/// `plan.json` against the files; returns, per sensor, whether it is
/// listed as unreachable.
fn check_summary(
    plan: &Map<String, Value>,
    ctx: &Context,
    sorties: &[Sortie],
    visited: &[Option<(usize, usize)>],
    sensors_read: usize,
    issues: &mut Vec<Issue>,
) -> Vec<bool> {
    let world = ctx.world;
    let mut fail = |message: String| issues.push(plan_issue(message));
    let entries = match plan.get("sorties") {
        Some(Value::Array(list)) => {
            if list.len() != sorties.len() && list.len() <= MAX_SORTIES {
                fail(format!(
                    "'sorties' has {} entries, the plan directory {} sorties",
                    list.len(),
                    sorties.len()
                ));
            }
            list.as_slice()
        }
        _ => {
            fail("'sorties' is not a list".into());
            &[]
        }
    };
    for (k, entry) in entries.iter().enumerate().take(MAX_SORTIES) {
        let place = format!("sorties[{k}]");
        let Some(entry) = entry.as_object() else {
            fail(format!("{place} is not an object"));
            continue;
        };
        let expected = sortie_name(k + 1);
        if !is_str(entry.get("file"), &expected) {
            fail(format!("{place}.file is {}, expected {expected:?}", short(entry.get("file"))));
        }
        let Some(sortie) = sorties.get(k) else { continue };
        let depot = entry.get("depot");
        match depot.and_then(Value::as_str).filter(|d| ctx.depot_index.contains_key(d)) {
            None => fail(format!("{place}.depot {} is not a depot of the world", short(depot))),
            Some(name) => {
                if let Some(d) = sortie.depot() {
                    let flies_from = &world.depots()[d].name;
                    if name != flies_from {
                        fail(format!(
                            "{place}.depot is {name:?}, but {} flies from {flies_from:?}",
                            sortie_name(sortie.number)
                        ));
                    }
                }
            }
        }
        let Some(outcome) = &sortie.outcome else { continue };
        if !is_int(entry.get("moves"), outcome.moves) {
            fail(format!(
                "{place}.moves is {}, {} has {}",
                short(entry.get("moves")),
                sortie_name(sortie.number),
                outcome.moves
            ));
        }
        let names: Option<Vec<&str>> = entry
            .get("sensors")
            .and_then(Value::as_array)
            .and_then(|list| list.iter().map(Value::as_str).collect());
        match names {
            None => fail(format!("{place}.sensors is not a list of locations")),
            Some(mut names) => {
                let mut named: Vec<&str> = outcome.named.iter().map(String::as_str).collect();
                names.sort_unstable();
                named.sort_unstable();
                if names != named {
                    fail(format!(
                        "{place}.sensors {} differs from the locations read in {} ({} named)",
                        short(entry.get("sensors")),
                        sortie_name(sortie.number),
                        named.len()
                    ));
                }
            }
        }
    }
    let total: usize = sorties.iter().map(Sortie::moves).sum();
    if !is_int(plan.get("total_moves"), total) {
        fail(format!(
            "total_moves is {}, the sortie files have {total} moves",
            short(plan.get("total_moves"))
        ));
    }
    if !is_int(plan.get("sensors"), world.sensors().len()) {
        fail(format!(
            "sensors is {}, the world has {}",
            short(plan.get("sensors")),
            world.sensors().len()
        ));
    }
    if !is_int(plan.get("sensors_read"), sensors_read) {
        fail(format!(
            "sensors_read is {}, the sortie files read {sensors_read} sensors",
            short(plan.get("sensors_read"))
        ));
    }
    let mut listed = vec![false; world.sensors().len()];
    match plan.get("unreachable") {
        Some(Value::Array(list)) => {
            for location in list {
                match location.as_str().and_then(|l| ctx.index.get(l)) {
                    None => fail(format!(
                        "unreachable lists {}, which is not a sensor of the world",
                        short(Some(location))
                    )),
                    Some(&i) if listed[i] => {
                        fail(format!("unreachable lists {} twice", world.sensors()[i].location))
                    }
                    Some(&i) => {
                        if let Some((k, line)) = visited[i] {
                            fail(format!(
                                "unreachable lists {}, which is read in {}:{line}",
                                world.sensors()[i].location,
                                sortie_name(k)
                            ));
                        }
                        listed[i] = true;
                    }
                }
            }
        }
        _ => fail("'unreachable' is not a list".into()),
    }
    match plan.get("lower_bound") {
        None => fail("no 'lower_bound' member (an integer or null)".into()),
        Some(Value::Null) => {}
        Some(v) if int_value(Some(v)).is_some_and(|b| b >= 0) => {}
        Some(v) => fail(format!("lower_bound is {}, not null or an integer >= 0", short(Some(v)))),
    }
    listed
}

/// `validate_fleet.py`'s reach bound `(max_moves·(move_length + 2·tol +
/// 2·1e-12) + return_range)/2 + read_range`, exactly (the lengths as the
/// decimals written, the tolerances as the doubles they are), squared.
struct ReachBound {
    squared: BigRational,
    float: f64,
}

impl ReachBound {
    fn new(world: &World) -> ReachBound {
        let rules = world.rules();
        let exact_of = |k: usize, value: f64| {
            exact::decimal(&rules.exact()[k]).unwrap_or_else(|| Dyadic::from_f64(value).to_ratio())
        };
        let tolerance = ENDPOINT_TOL * rules.move_length() / MOVE_LENGTH;
        let two = BigRational::from_integer(BigInt::from(2));
        let step = exact_of(0, rules.move_length())
            + &two * Dyadic::from_f64(tolerance).to_ratio()
            + &two * Dyadic::from_f64(POSITION_TOL).to_ratio();
        let moves = BigRational::from_integer(BigInt::from(rules.max_moves()));
        let bound = (moves * step + exact_of(2, rules.return_range())) / &two
            + exact_of(1, rules.read_range());
        let float = ratio_to_f64(&bound);
        ReachBound { squared: &bound * &bound, float }
    }
}

/// A positive rational as a double, to about 2^-60 relative (for a float
/// filter and messages), at any scale.
fn ratio_to_f64(r: &BigRational) -> f64 {
    let (n, d) = (r.numer(), r.denom());
    // Scale so that the integer quotient has about 64 bits.
    let shift = 64 - (n.bits() as i64 - d.bits() as i64);
    let q = if shift >= 0 { (n << shift as u64) / d } else { n / (d << shift.unsigned_abs()) };
    let q = u128::try_from(&q).map_or(f64::INFINITY, |q| q as f64);
    // 2^-shift in two steps, so that neither overflows early.
    let half = (-shift / 2) as i32;
    q * 2f64.powi(half) * 2f64.powi(-shift as i32 - half)
}

/// The referee's proof that no legal sortie reads `sensor`: inside or on a
/// no-fly zone, not strictly inside the area, or at least the reach bound
/// from every depot (exactly; a float filter decides the clear cases).
fn provably_unreachable(ctx: &Context, bound: &ReachBound, sensor: &Sensor) -> bool {
    let world = ctx.world;
    let p = sensor.position;
    if world.zones_near(p, p).into_iter().any(|z| world.zones()[z].polygon.touches_segment(p, p)) {
        return true;
    }
    if !world.area().contains_strictly(p) {
        return true;
    }
    !world.depots().iter().any(|d| {
        let distance = p.dist(d.position);
        if distance > bound.float * (1.0 + 1e-9) {
            false
        } else if distance < bound.float * (1.0 - 1e-9) {
            true
        } else {
            Dyadic::dist2(p, d.position).lt(&bound.squared)
        }
    })
}

#[cfg(test)]
mod tests;
