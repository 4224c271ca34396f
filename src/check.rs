//! The independent referee: parses the two output files (the move log and
//! the GeoJSON map) from text and checks them against a [`World`] and the
//! start position, by every rule of the spec, with the rule ids and the
//! decisions of `../shared/tools/validate.py`.
//!
//! It owns the file grammars (a flightpath line is checked character by
//! character against `int,double,double,int,double,double,string` with the
//! JSON number grammar; the map is parsed as strict JSON with duplicate keys
//! reported) and exact arithmetic on the written doubles: distances are
//! compared against 2/10000 and 3/10000 as exact dyadic rationals, and
//! no-fly-zone contact uses the exact predicates of [`crate::geometry`].
//!
//! **Independence:** this module shares no code with the planner or with
//! [`crate::flight`]'s legality checks beyond the geometry primitives and the
//! spec's marker table ([`crate::world::Marker`]); it re-derives every
//! position from the text. It does no I/O: callers pass the file contents.
//! [`check_flight`] renders a flight with the [`crate::report`] writers into
//! memory and checks the result, so what is checked is what gets written.
//!
//! Decisions where the spec is open follow `validate.py`:
//! - a malformed flightpath line is reported once and skipped: the next
//!   line's numbering and continuity are not checked against it, and a read
//!   on it does not count;
//! - a read counts ("visited") when its line is well-formed, is one of the
//!   first 150 move lines, names a sensor of the day and is strictly in
//!   range, even if the move breaks another rule;
//! - "returned" uses the exact distance between the written doubles, and any
//!   distance within 1e-12 of 0.0002 or 0.0003 earns a `borderline` warning;
//! - a visited sensor with a good battery and no usable reading is reported
//!   as `bad-data` (the spec's table has no row for it) and its marker is not
//!   judged.
//!
//! The number of markers expected is the number of sensors in the world
//! (33 on a normal day; `validate.py` refuses other days outright).
//!
//! Known differences, both in JSON that no writer produces: serde_json
//! refuses numbers that overflow a double (`1e400`) and `\u` escapes of
//! lone UTF-16 surrogates, which Python's `json` reads (as infinity, and as a
//! lone surrogate); here either makes the readings file `readings-json`.

use std::cell::RefCell;
use std::collections::HashMap;
use std::fmt;

use num_bigint::{BigInt, Sign};
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use crate::flight::Flight;
use crate::geometry::{segments_intersect, Point};
use crate::world::{Marker, Sensor, World, MAX_MOVES, MOVE_LENGTH, READ_RANGE, RETURN_RANGE};

/// Tolerance, per coordinate, for the start of line 1, continuity between
/// lines, marker positions and LineString positions.
pub const POSITION_TOL: f64 = 1e-12;
/// Tolerance, per coordinate, between a written end point and
/// `start + 0.0003·(cos θ, sin θ)`.
pub const ENDPOINT_TOL: f64 = 1e-9;
/// Distances this close to 0.0002 or 0.0003 earn a `borderline` warning.
pub const BORDERLINE: f64 = 1e-12;

/// The read range 2/10000, squared, as the exact fraction (numerator,
/// denominator) 4/10^8.
const READ_RANGE2: (u64, u64) = (4, 100_000_000);
/// The return range 3/10000, squared: 9/10^8.
const RETURN_RANGE2: (u64, u64) = (9, 100_000_000);

/// Which output file an issue is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// `flightpath-DD-MM-YYYY.txt`, the move log.
    Flightpath,
    /// `readings-DD-MM-YYYY.geojson`, the map.
    Readings,
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileKind::Flightpath => "flightpath",
            FileKind::Readings => "readings",
        })
    }
}

/// One problem found in an output file.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// The file it is in.
    pub file: FileKind,
    /// The 1-based line of the flightpath file, when it belongs to a line.
    pub line: Option<usize>,
    /// The rule id, as `validate.py` names it (`no-fly-zone`, `format`, ...).
    pub rule: &'static str,
    /// What is wrong, in one line.
    pub message: String,
}

impl Issue {
    fn new(file: FileKind, line: Option<usize>, rule: &'static str, message: String) -> Issue {
        Issue { file, line, rule, message }
    }

    fn to_json(&self) -> Value {
        serde_json::json!({
            "file": self.file.to_string(),
            "line": self.line,
            "rule": self.rule,
            "message": self.message,
        })
    }
}

impl fmt::Display for Issue {
    /// `flightpath:12 [no-fly-zone] message`, or `readings [rule] message`
    /// when the issue has no line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line} [{}] {}", self.file, self.rule, self.message),
            None => write!(f, "{} [{}] {}", self.file, self.rule, self.message),
        }
    }
}

/// The verdict on one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Move lines in the flightpath file (non-blank lines, well-formed or not).
    pub moves: usize,
    /// Sensors legally read (see the module doc for what counts).
    pub sensors_read: usize,
    /// Sensors of the day.
    pub sensors_total: usize,
    /// Did the flight end strictly within 0.0003 of the start (exactly, on
    /// the written doubles)?
    pub returned: bool,
    /// Distance from the last end point to the start, when the last line
    /// could be read.
    pub final_distance: Option<f64>,
    /// Broken rules.
    pub violations: Vec<Issue>,
    /// Visited sensors whose data the spec's table cannot colour; they count
    /// against legality like violations.
    pub bad_data: Vec<Issue>,
    /// Things worth knowing that do not affect legality.
    pub warnings: Vec<Issue>,
    /// Was a readings file given and checked?
    pub readings_checked: bool,
}

impl Report {
    /// No violations and no bad data.
    pub fn legal(&self) -> bool {
        self.violations.is_empty() && self.bad_data.is_empty()
    }

    /// Every sensor was read and the drone returned.
    pub fn complete(&self) -> bool {
        self.sensors_read == self.sensors_total && self.returned
    }

    /// The report with the keys of `validate.py --json` for one flight.
    pub fn to_json(&self) -> Value {
        let issues = |list: &[Issue]| list.iter().map(Issue::to_json).collect::<Vec<_>>();
        serde_json::json!({
            "moves": self.moves,
            "sensors_read": self.sensors_read,
            "returned": self.returned,
            "final_distance": self.final_distance,
            "valid": self.legal(),
            "complete": self.complete(),
            "violations": issues(&self.violations),
            "bad_data": issues(&self.bad_data),
            "warnings": issues(&self.warnings),
            "readings_checked": self.readings_checked,
        })
    }
}

/// Checks the text of a flightpath file and, if given, of a readings file
/// against `world`, for a flight that started at `start` (x = longitude,
/// y = latitude).
pub fn check_files(
    flightpath: &str,
    readings: Option<&str>,
    world: &World,
    start: Point,
) -> Report {
    let ctx = Context::new(world);
    let mut report = Report {
        moves: 0,
        sensors_read: 0,
        sensors_total: world.sensors().len(),
        returned: false,
        final_distance: None,
        violations: Vec::new(),
        bad_data: Vec::new(),
        warnings: Vec::new(),
        readings_checked: readings.is_some(),
    };
    let start_blocked = world.zones().iter().any(|z| z.polygon.touches_segment(start, start));
    if !world.area().contains_strictly(start) || start_blocked {
        report.warnings.push(Issue::new(
            FileKind::Flightpath,
            None,
            "start-position",
            format!(
                "the given start {} is outside the confinement area or in a no-fly zone",
                fmt_point(start)
            ),
        ));
    }

    let outcome = check_flightpath(flightpath, start, &ctx, &mut report);
    report.moves = outcome.moves;
    report.sensors_read = outcome.visited.iter().flatten().count();
    if let Some(end) = outcome.final_position {
        let d2 = Dyadic::dist2(end, start);
        let distance = d2.to_f64().sqrt();
        report.final_distance = Some(distance);
        report.returned = d2.lt_fraction(RETURN_RANGE2);
        if (distance - RETURN_RANGE).abs() <= BORDERLINE {
            report.warnings.push(Issue::new(
                FileKind::Flightpath,
                None,
                "borderline",
                format!("final distance {distance} is within {BORDERLINE} of 0.0003"),
            ));
        }
    }
    if let Some(text) = readings {
        check_readings(text, &ctx, &outcome, &mut report);
    }
    report
}

/// Renders `flight` with the report writers and checks the two texts: the
/// whole-flight check run before anything is written.
pub fn check_flight(flight: &Flight, world: &World) -> Report {
    let mut flightpath = Vec::new();
    crate::report::write_flightpath(&mut flightpath, flight, world)
        .expect("writing into memory cannot fail");
    let mut readings = Vec::new();
    crate::report::write_readings(&mut readings, flight, world)
        .expect("writing into memory cannot fail");
    let flightpath = String::from_utf8(flightpath).expect("the writers emit UTF-8");
    let readings = String::from_utf8(readings).expect("the writers emit UTF-8");
    check_files(&flightpath, Some(&readings), world, flight.start())
}

/// The world and a name index.
struct Context<'w> {
    world: &'w World,
    index: HashMap<&'w str, usize>,
}

impl<'w> Context<'w> {
    fn new(world: &'w World) -> Context<'w> {
        let index =
            world.sensors().iter().enumerate().map(|(i, s)| (s.location.as_str(), i)).collect();
        Context { world, index }
    }
}

/// What the flightpath file says, for the readings check.
struct Outcome {
    /// Non-blank lines.
    moves: usize,
    /// Line 1's start, then every end point; `None` where a line is unreadable.
    positions: Vec<Option<Point>>,
    /// Per sensor, the line of its first legal read.
    visited: Vec<Option<usize>>,
    /// The last end point, if the last line could be read.
    final_position: Option<Point>,
}

// ---------------------------------------------------------------------------------------------
// The flightpath file
// ---------------------------------------------------------------------------------------------

/// One well-formed line.
struct Line<'a> {
    number: BigInt,
    start: Point,
    /// The heading as written (an integer in the JSON grammar).
    angle: &'a str,
    end: Point,
    location: &'a str,
}

fn check_flightpath(text: &str, start: Point, ctx: &Context, report: &mut Report) -> Outcome {
    let mut lines: Vec<&str> = text.split('\n').collect();
    if lines.last() == Some(&"") {
        lines.pop(); // one optional trailing newline
    }
    let mut out = Outcome {
        moves: 0,
        positions: Vec::new(),
        visited: vec![None; ctx.world.sensors().len()],
        final_position: None,
    };
    let issues = &mut report.violations;
    let warnings = &mut report.warnings;
    let fail = |issues: &mut Vec<Issue>, line: usize, rule: &'static str, message: String| {
        issues.push(Issue::new(FileKind::Flightpath, Some(line), rule, message));
    };
    let mut expected_number = Some(BigInt::from(1));
    let mut previous_end: Option<Point> = None;
    for (index, text) in lines.iter().enumerate() {
        let line = index + 1;
        if text.is_empty() {
            fail(issues, line, "blank-line", "blank line".into());
            continue;
        }
        out.moves += 1;
        if out.moves == MAX_MOVES + 1 {
            fail(
                issues,
                line,
                "too-many-moves",
                format!(
                    "more than {MAX_MOVES} moves (this is move line {}; reads from here on are \
                     not counted)",
                    out.moves
                ),
            );
        }
        let mv = match parse_line(text) {
            Ok(mv) => mv,
            Err(message) => {
                fail(issues, line, "format", message);
                if out.moves == 1 {
                    out.positions.push(None);
                }
                out.positions.push(None);
                previous_end = None;
                out.final_position = None;
                expected_number = None; // re-synchronise on the next readable line
                continue;
            }
        };
        if out.moves == 1 {
            out.positions.push(Some(mv.start));
        }

        // Numbering.
        if let Some(expected) = &expected_number {
            if mv.number != *expected {
                fail(
                    issues,
                    line,
                    "sequence",
                    format!("move number {}, expected {expected}", mv.number),
                );
            }
        }
        expected_number = Some(&mv.number + 1u32);

        // Where the move starts.
        if out.moves == 1 {
            if max_abs_diff(mv.start, start) > POSITION_TOL {
                fail(
                    issues,
                    line,
                    "start",
                    format!(
                        "first move starts at {}, not at the given start {} (lng,lat)",
                        fmt_point(mv.start),
                        fmt_point(start)
                    ),
                );
            }
        } else if let Some(previous) = previous_end {
            let off = max_abs_diff(mv.start, previous);
            if off > POSITION_TOL {
                fail(
                    issues,
                    line,
                    "continuity",
                    format!(
                        "starts at {} but the previous move ended at {} (difference {off:e})",
                        fmt_point(mv.start),
                        fmt_point(previous)
                    ),
                );
            }
        }

        // Direction and length.
        if !mv.angle.parse::<u16>().is_ok_and(|a| a <= 350 && a % 10 == 0) {
            fail(
                issues,
                line,
                "angle",
                format!("angle {} is not a multiple of 10 in 0..350", mv.angle),
            );
        }
        // The integer as the nearest double, like Python's math.radians(int).
        let theta = mv.angle.parse::<f64>().unwrap_or(f64::NAN).to_radians();
        let expected_end = Point::new(
            mv.start.x + MOVE_LENGTH * theta.cos(),
            mv.start.y + MOVE_LENGTH * theta.sin(),
        );
        let off = max_abs_diff(mv.end, expected_end);
        if off > ENDPOINT_TOL {
            fail(
                issues,
                line,
                "endpoint",
                format!(
                    "end {} is not start + 0.0003*(cos {a}, sin {a}) = {} (off by {off:e})",
                    fmt_point(mv.end),
                    fmt_point(expected_end),
                    a = mv.angle
                ),
            );
        }

        // Where the drone may be.
        if !ctx.world.area().contains_strictly(mv.end) {
            fail(
                issues,
                line,
                "confinement",
                format!("end {} is not strictly inside the confinement area", fmt_point(mv.end)),
            );
        }
        for zone in ctx.world.zones() {
            if zone.polygon.touches_segment(mv.start, mv.end) {
                let contact = zone
                    .polygon
                    .edges()
                    .position(|(a, b)| segments_intersect(mv.start, mv.end, a, b))
                    .map_or_else(|| "lies inside it".to_string(), |k| format!("meets edge {k}"));
                fail(
                    issues,
                    line,
                    "no-fly-zone",
                    format!(
                        "move {} -> {} enters no-fly zone '{}': {contact}",
                        fmt_point(mv.start),
                        fmt_point(mv.end),
                        zone.name
                    ),
                );
            }
        }

        // The sensor reading.
        if mv.location != "null" {
            match ctx.index.get(mv.location) {
                None => fail(
                    issues,
                    line,
                    "w3w",
                    format!("{:?} is neither null nor one of the day's sensors", mv.location),
                ),
                Some(&i) => {
                    let sensor = &ctx.world.sensors()[i];
                    let d2 = Dyadic::dist2(mv.end, sensor.position);
                    let distance = d2.to_f64().sqrt();
                    if (distance - READ_RANGE).abs() <= BORDERLINE {
                        warnings.push(Issue::new(
                            FileKind::Flightpath,
                            Some(line),
                            "borderline",
                            format!(
                                "{} is {distance} from the end point, within {BORDERLINE} of \
                                 the 0.0002 range",
                                mv.location
                            ),
                        ));
                    }
                    if !d2.lt_fraction(READ_RANGE2) {
                        fail(
                            issues,
                            line,
                            "read-range",
                            format!(
                                "read {} at distance {distance} (must be < 0.0002)",
                                mv.location
                            ),
                        );
                    } else if out.moves <= MAX_MOVES {
                        match out.visited[i] {
                            Some(first) => warnings.push(Issue::new(
                                FileKind::Flightpath,
                                Some(line),
                                "read-twice",
                                format!("{} was already read on line {first}", mv.location),
                            )),
                            None => out.visited[i] = Some(line),
                        }
                    }
                }
            }
        }

        out.positions.push(Some(mv.end));
        previous_end = Some(mv.end);
        out.final_position = Some(mv.end);
    }
    if out.moves == 0 {
        report.violations.push(Issue::new(
            FileKind::Flightpath,
            None,
            "format",
            "file contains no moves".into(),
        ));
        out.positions = vec![Some(start)];
        out.final_position = Some(start);
    }
    out
}

/// Parses one line strictly: exactly `int,double,double,int,double,double,string`.
fn parse_line(text: &str) -> Result<Line<'_>, String> {
    let malformed = || format!("not int,double,double,int,double,double,string: {}", excerpt(text));
    // No field may contain a comma (the string excludes them), so a line
    // matches the pattern exactly when it has seven fields that each match.
    let fields: Vec<&str> = text.split(',').collect();
    let &[number, x0, y0, angle, x1, y1, location] = fields.as_slice() else {
        return Err(malformed());
    };
    let doubles = [x0, y0, x1, y1];
    if !is_json_int(number)
        || !is_json_int(angle)
        || !doubles.iter().all(|d| is_json_double(d))
        || !is_word(location)
    {
        return Err(malformed());
    }
    let mut values = [0.0; 4];
    for (value, text) in values.iter_mut().zip(doubles) {
        *value = text.parse::<f64>().map_err(|_| malformed())?;
    }
    if !values.iter().all(|v| v.is_finite()) {
        return Err(format!("non-finite number: {}", excerpt(text)));
    }
    Ok(Line {
        number: number.parse().map_err(|_| malformed())?,
        start: Point::new(values[0], values[1]),
        angle,
        end: Point::new(values[2], values[3]),
        location,
    })
}

/// A line quoted for a message: whole when short, else its first 100
/// characters and its length (a 200 MB line used to be quoted whole, and
/// escaped, into every report: gigabytes of memory).
fn excerpt(text: &str) -> String {
    const SHOWN: usize = 100;
    match text.char_indices().nth(SHOWN) {
        None => format!("{text:?}"),
        Some((end, _)) => format!("{:?}... ({} bytes)", &text[..end], text.len()),
    }
}

/// Skips ASCII digits from `i`; returns the index after them.
fn skip_digits(b: &[u8], mut i: usize) -> usize {
    while b.get(i).is_some_and(u8::is_ascii_digit) {
        i += 1;
    }
    i
}

/// `0|-?[1-9][0-9]*`.
fn is_json_int(s: &str) -> bool {
    let b = s.as_bytes();
    let digits = b.strip_prefix(b"-").unwrap_or(b);
    s == "0"
        || (matches!(digits.first(), Some(b'1'..=b'9')) && skip_digits(digits, 0) == digits.len())
}

/// `-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?`.
fn is_json_double(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = usize::from(b.first() == Some(&b'-'));
    match b.get(i) {
        Some(b'0') => i += 1,
        Some(b'1'..=b'9') => i = skip_digits(b, i + 1),
        _ => return false,
    }
    if b.get(i) == Some(&b'.') {
        let after = skip_digits(b, i + 1);
        if after == i + 1 {
            return false;
        }
        i = after;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let after = skip_digits(b, i);
        if after == i {
            return false;
        }
        i = after;
    }
    i == b.len()
}

/// `[^\s,"']+` with Python's `\s`: `str.isspace()`, which also counts
/// U+001C..U+001F (Rust's `char::is_whitespace` does not).
fn is_word(s: &str) -> bool {
    !s.is_empty()
        && s.chars().all(|c| {
            !(c.is_whitespace()
                || ('\u{1c}'..='\u{1f}').contains(&c)
                || matches!(c, ',' | '"' | '\''))
        })
}

fn max_abs_diff(p: Point, q: Point) -> f64 {
    (p.x - q.x).abs().max((p.y - q.y).abs())
}

fn fmt_point(p: Point) -> String {
    format!("({},{})", p.x, p.y)
}

// ---------------------------------------------------------------------------------------------
// Exact arithmetic
// ---------------------------------------------------------------------------------------------

/// An exact dyadic rational `m·2^e`. Every finite double is one, and sums,
/// differences and products of them stay dyadic, so squared distances
/// between written doubles are computed here with no rounding at all.
#[derive(Clone, Debug, PartialEq)]
struct Dyadic {
    m: BigInt,
    e: i64,
}

impl Dyadic {
    /// The exact value of a finite double.
    fn from_f64(x: f64) -> Dyadic {
        debug_assert!(x.is_finite());
        let bits = x.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i64;
        let fraction = bits & ((1 << 52) - 1);
        let (m, e) =
            if exponent == 0 { (fraction, -1074) } else { (fraction | 1 << 52, exponent - 1075) };
        let m = BigInt::from(m);
        Dyadic { m: if bits >> 63 == 1 { -m } else { m }, e }
    }

    /// Both mantissas over the smaller exponent.
    fn aligned(&self, other: &Dyadic) -> (BigInt, BigInt, i64) {
        let e = self.e.min(other.e);
        (&self.m << (self.e - e) as u64, &other.m << (other.e - e) as u64, e)
    }

    fn add(&self, other: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(other);
        Dyadic { m: a + b, e }
    }

    fn sub(&self, other: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(other);
        Dyadic { m: a - b, e }
    }

    fn mul(&self, other: &Dyadic) -> Dyadic {
        Dyadic { m: &self.m * &other.m, e: self.e + other.e }
    }

    /// The exact squared Euclidean distance between two points.
    fn dist2(p: Point, q: Point) -> Dyadic {
        let dx = Dyadic::from_f64(p.x).sub(&Dyadic::from_f64(q.x));
        let dy = Dyadic::from_f64(p.y).sub(&Dyadic::from_f64(q.y));
        dx.mul(&dx).add(&dy.mul(&dy))
    }

    /// Is this strictly less than `num/den` (both positive)?
    fn lt_fraction(&self, (num, den): (u64, u64)) -> bool {
        // m·2^e < num/den  ⇔  m·den·2^e < num.
        let lhs = &self.m * BigInt::from(den);
        let rhs = BigInt::from(num);
        if self.e >= 0 {
            (lhs << self.e as u64) < rhs
        } else {
            lhs < (rhs << self.e.unsigned_abs())
        }
    }

    /// The nearest double (ties to even), like Python's `float(Fraction)`.
    fn to_f64(&self) -> f64 {
        let (sign, magnitude) = self.m.clone().into_parts();
        if magnitude.bits() == 0 {
            return 0.0;
        }
        let bits = magnitude.bits() as i64;
        // Exponent of the last mantissa bit of the result (subnormals stop at 2^-1074).
        let lsb = (bits - 53 + self.e).max(-1074);
        let drop = lsb - self.e;
        let mantissa = if drop <= 0 {
            u64::try_from(&(magnitude << drop.unsigned_abs())).expect("at most 53 bits")
        } else {
            let drop = drop as u64;
            let kept = u64::try_from(&(&magnitude >> drop)).expect("at most 53 bits");
            let half = magnitude.bit(drop - 1);
            let sticky = magnitude.trailing_zeros().is_some_and(|z| z < drop - 1);
            kept + u64::from(half && (sticky || kept & 1 == 1))
        };
        // mantissa ≤ 2^53 is exact as a double, and so is the scaling unless
        // it overflows.
        let value = if lsb > 1023 { f64::INFINITY } else { mantissa as f64 * pow2(lsb) };
        if sign == Sign::Minus {
            -value
        } else {
            value
        }
    }
}

/// 2^k as a double, for -1074 ≤ k ≤ 1023.
fn pow2(k: i64) -> f64 {
    if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else {
        f64::from_bits(1 << (k + 1074))
    }
}

// ---------------------------------------------------------------------------------------------
// The readings file
// ---------------------------------------------------------------------------------------------

/// Parses strict JSON (serde_json already refuses NaN, Infinity, trailing
/// commas, comments, control characters in strings and trailing data) and
/// collects duplicate object keys, which serde_json would silently accept;
/// as in Python, the last value of a duplicated key wins.
fn parse_strict_json(text: &str) -> (Result<Value, serde_json::Error>, Vec<String>) {
    let duplicates = RefCell::new(Vec::new());
    let mut de = serde_json::Deserializer::from_str(text);
    let value = StrictValue(&duplicates).deserialize(&mut de).and_then(|v| de.end().map(|()| v));
    (value, duplicates.into_inner())
}

/// A `serde_json::Value` deserializer that records duplicate keys.
#[derive(Clone, Copy)]
struct StrictValue<'a>(&'a RefCell<Vec<String>>);

impl<'de> DeserializeSeed<'de> for StrictValue<'_> {
    type Value = Value;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for StrictValue<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| E::custom("a number that is not finite"))
    }

    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element_seed(self)? {
            items.push(item);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut object = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let value = map.next_value_seed(self)?;
            if let Some(_previous) = object.insert(key.clone(), value) {
                self.0.borrow_mut().push(key);
            }
        }
        Ok(Value::Object(object))
    }
}

fn is_str(value: Option<&Value>, s: &str) -> bool {
    value.and_then(Value::as_str) == Some(s)
}

/// A `[lng, lat]` pair of numbers (booleans are not numbers).
fn position(value: &Value) -> Option<Point> {
    match value.as_array()?.as_slice() {
        [x, y] => Some(Point::new(x.as_f64()?, y.as_f64()?)),
        _ => None,
    }
}

/// A JSON number (or boolean, which Python treats as 0 or 1) for Python's
/// `==`: integers and floats compare by exact value.
#[derive(Clone, Copy)]
enum PyNumber {
    Int(i128),
    Float(f64),
}

impl PartialEq for PyNumber {
    fn eq(&self, other: &PyNumber) -> bool {
        use PyNumber::*;
        let int_float =
            |i: i128, f: f64| f.fract() == 0.0 && f.abs() < 2f64.powi(126) && f as i128 == i;
        match (*self, *other) {
            (Int(a), Int(b)) => a == b,
            (Float(a), Float(b)) => a == b,
            (Int(i), Float(f)) | (Float(f), Int(i)) => int_float(i, f),
        }
    }
}

fn py_number(value: &Value) -> Option<PyNumber> {
    match value {
        Value::Bool(b) => Some(PyNumber::Int(i128::from(*b))),
        Value::Number(n) => Some(if let Some(u) = n.as_u64() {
            PyNumber::Int(i128::from(u))
        } else if let Some(i) = n.as_i64() {
            PyNumber::Int(i128::from(i))
        } else {
            PyNumber::Float(n.as_f64()?)
        }),
        _ => None,
    }
}

/// Python's `==` on parsed JSON values (so `1 == 1.0 == true`).
fn py_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Null, Value::Null) => true,
        (Value::String(x), Value::String(y)) => x == y,
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| py_eq(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| py_eq(v, w)))
        }
        _ => match (py_number(a), py_number(b)) {
            (Some(x), Some(y)) => x == y,
            _ => false,
        },
    }
}

fn check_readings(text: &str, ctx: &Context, outcome: &Outcome, report: &mut Report) {
    let fail = |report: &mut Report, rule: &'static str, message: String| {
        report.violations.push(Issue::new(FileKind::Readings, None, rule, message));
    };
    let (parsed, duplicates) = parse_strict_json(text);
    for key in duplicates {
        fail(report, "readings-json", format!("duplicate key {key:?}"));
    }
    let collection = match parsed {
        Ok(value) => value,
        Err(e) => return fail(report, "readings-json", format!("not valid JSON: {e}")),
    };
    let Some(collection) =
        collection.as_object().filter(|c| is_str(c.get("type"), "FeatureCollection"))
    else {
        return fail(
            report,
            "readings-structure",
            "top level is not a GeoJSON FeatureCollection".into(),
        );
    };
    let Some(features) = collection.get("features").and_then(Value::as_array) else {
        return fail(report, "readings-structure", "'features' is not a list".into());
    };

    let sensors = ctx.world.sensors();
    let mut markers: Vec<Option<(usize, &Map<String, Value>)>> = vec![None; sensors.len()];
    let mut marker_order = Vec::new();
    let mut point_count = 0;
    let mut line_strings = Vec::new();
    for (index, feature) in features.iter().enumerate() {
        let feature = feature.as_object().filter(|f| {
            is_str(f.get("type"), "Feature")
                && f.get("geometry").is_some_and(Value::is_object)
                && f.contains_key("properties")
        });
        let Some(feature) = feature else {
            fail(
                report,
                "readings-structure",
                format!("features[{index}] is not a GeoJSON Feature with geometry and properties"),
            );
            continue;
        };
        let kind = feature["geometry"].get("type");
        if is_str(kind, "Point") {
            point_count += 1;
            let location = feature["properties"].as_object().and_then(|p| p.get("location"));
            match location.and_then(Value::as_str).and_then(|l| ctx.index.get(l)) {
                None => fail(
                    report,
                    "marker-location",
                    format!(
                        "features[{index}]: Point with location {}, which is not one of the \
                         day's sensors",
                        location.map_or_else(|| "(none)".to_string(), Value::to_string)
                    ),
                ),
                Some(&i) => match markers[i] {
                    Some((first, _)) => fail(
                        report,
                        "marker-location",
                        format!(
                            "features[{index}]: second marker for {} (first is \
                             features[{first}])",
                            sensors[i].location
                        ),
                    ),
                    None => {
                        markers[i] = Some((index, feature));
                        marker_order.push(i);
                    }
                },
            }
        } else if is_str(kind, "LineString") {
            line_strings.push((index, feature));
        } else {
            fail(
                report,
                "extra-feature",
                format!(
                    "features[{index}] is a {} feature; only {} Point markers and one \
                     LineString are specified",
                    kind.map_or_else(|| "(untyped)".to_string(), Value::to_string),
                    sensors.len()
                ),
            );
        }
    }

    if point_count != sensors.len() {
        fail(
            report,
            "marker-count",
            format!("{point_count} Point features, expected {}", sensors.len()),
        );
    }
    for (sensor, marker) in sensors.iter().zip(&markers) {
        if marker.is_none() {
            fail(report, "marker-location", format!("no marker for sensor {}", sensor.location));
        }
    }
    for i in marker_order {
        let (index, feature) = markers[i].expect("recorded above");
        let sensor = &sensors[i];
        let place = format!("features[{index}] ({})", sensor.location);
        check_marker(&place, sensor, outcome.visited[i], feature, report);
    }

    if line_strings.len() != 1 {
        fail(
            report,
            "linestring",
            format!("{} LineString features, expected exactly 1", line_strings.len()),
        );
    }
    if let Some(&(index, feature)) = line_strings.first() {
        check_line_string(index, feature, &outcome.positions, report);
    }
}

fn check_marker(
    place: &str,
    sensor: &Sensor,
    visited_line: Option<usize>,
    feature: &Map<String, Value>,
    report: &mut Report,
) {
    let fail = |report: &mut Report, rule: &'static str, message: String| {
        report.violations.push(Issue::new(
            FileKind::Readings,
            None,
            rule,
            format!("{place}: {message}"),
        ));
    };
    let coordinates = feature["geometry"].get("coordinates");
    let at = sensor.position;
    match coordinates.and_then(position) {
        None => fail(
            report,
            "marker-coordinates",
            format!(
                "coordinates {} are not a [lng, lat] pair",
                coordinates.map_or_else(|| "(none)".to_string(), Value::to_string)
            ),
        ),
        Some(p) if max_abs_diff(p, at) > POSITION_TOL => {
            let swapped = max_abs_diff(Point::new(p.y, p.x), at) <= POSITION_TOL;
            fail(
                report,
                "marker-coordinates",
                format!(
                    "at [{}, {}], sensor is at [{}, {}]{}",
                    p.x,
                    p.y,
                    at.x,
                    at.y,
                    if swapped { " (looks like [lat, lng])" } else { "" }
                ),
            );
        }
        Some(_) => {}
    }

    let Some(properties) = feature["properties"].as_object() else {
        return fail(report, "marker-color", "properties is not an object".into());
    };
    let rgb = properties.get("rgb-string");
    let colour = properties.get("marker-color");
    let symbol = properties.get("marker-symbol");
    let show = |v: Option<&Value>| v.map_or_else(|| "(none)".to_string(), Value::to_string);
    if rgb.is_none() {
        fail(report, "marker-color", "no rgb-string property".into());
    }
    match (colour, rgb) {
        (None, _) => fail(report, "marker-color", "no marker-color property".into()),
        (Some(c), Some(r)) if !py_eq(c, r) => {
            fail(report, "marker-color", format!("marker-color {c} differs from rgb-string {r}"))
        }
        _ => {}
    }

    let Some(line) = visited_line else {
        let grey = Marker::NotVisited.colour();
        if rgb.is_some() && !is_str(rgb, grey) {
            fail(
                report,
                "marker-color",
                format!("not visited, so rgb-string must be {grey:?}, got {}", show(rgb)),
            );
        }
        if let Some(s) = symbol {
            fail(
                report,
                "marker-symbol",
                format!("not visited, so there must be no marker-symbol, got {s}"),
            );
        }
        return;
    };
    let reading = match &sensor.reading {
        crate::world::Reading::Value(v) => v.to_string(),
        crate::world::Reading::Missing(text) => format!("{text:?}"),
    };
    let status = format!("visited (line {line}), battery {}, reading {reading}", sensor.battery);
    let marker = sensor.marker(true);
    if marker == Marker::NoReading {
        report.bad_data.push(Issue::new(
            FileKind::Readings,
            None,
            "bad-data",
            format!(
                "{place}: {status}: battery >= 10 so a numeric reading 0 <= x < 256 was \
                 expected, but it is not one; the spec's marker table defines no marker for \
                 this, so the written rgb-string {} / marker-symbol {} were not judged",
                show(rgb),
                show(symbol)
            ),
        ));
        return;
    }
    let expected_colour = marker.colour();
    let expected_symbol = marker.symbol().expect("a visited sensor's marker has a symbol");
    if rgb.is_some() && !is_str(rgb, expected_colour) {
        fail(
            report,
            "marker-color",
            format!("{status}: rgb-string must be {expected_colour:?}, got {}", show(rgb)),
        );
    }
    match symbol {
        None => fail(
            report,
            "marker-symbol",
            format!("{status}: marker-symbol {expected_symbol:?} missing"),
        ),
        Some(s) if !is_str(Some(s), expected_symbol) => fail(
            report,
            "marker-symbol",
            format!("{status}: marker-symbol must be {expected_symbol:?}, got {s}"),
        ),
        Some(_) => {}
    }
}

fn check_line_string(
    index: usize,
    feature: &Map<String, Value>,
    positions: &[Option<Point>],
    report: &mut Report,
) {
    let place = format!("features[{index}] (LineString)");
    let mut fail = |message: String| {
        report.violations.push(Issue::new(FileKind::Readings, None, "linestring", message));
    };
    let coordinates = feature["geometry"]
        .get("coordinates")
        .and_then(Value::as_array)
        .and_then(|list| list.iter().map(position).collect::<Option<Vec<Point>>>());
    let Some(coordinates) = coordinates else {
        return fail(format!("{place}: coordinates are not a list of [lng, lat] pairs"));
    };
    if coordinates.len() != positions.len() {
        fail(format!(
            "{place}: {} positions, expected {} (start + one per move)",
            coordinates.len(),
            positions.len()
        ));
    }
    let mismatches: Vec<(usize, f64)> = coordinates
        .iter()
        .zip(positions)
        .enumerate()
        .filter_map(|(k, (&written, expected))| {
            let off = max_abs_diff(written, (*expected)?);
            (off > POSITION_TOL).then_some((k, off))
        })
        .collect();
    if let Some(&(first, _)) = mismatches.first() {
        let worst = mismatches.iter().map(|&(_, off)| off).fold(0.0, f64::max);
        fail(format!(
            "{place}: {} of {} positions differ from the flightpath by more than \
             {POSITION_TOL} (first at index {first}: {} vs {}; largest difference {worst:e})",
            mismatches.len(),
            coordinates.len(),
            fmt_point(coordinates[first]),
            positions[first].map_or_else(String::new, fmt_point),
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::{FlightBuilder, Heading};
    use crate::geometry::Polygon;
    use crate::world::{NoFlyZone, Reading, CONFINEMENT};

    /// Sensor `a` (band 3), `d` (reading 128, band 4) and `g` (reading NaN:
    /// a black cross if `g_battery` < 10, else bad data), and one box zone.
    fn world_with(g_battery: f64) -> World {
        let sensor = |name: &str, x: f64, y: f64, battery: f64, reading: &str| Sensor {
            location: name.into(),
            position: Point::new(x, y),
            battery,
            reading: Reading::parse(reading),
        };
        let square =
            [(-3.1882, 55.9441), (-3.1878, 55.9441), (-3.1878, 55.9445), (-3.1882, 55.9445)];
        let ring: Vec<Point> = square.iter().map(|&(x, y)| Point::new(x, y)).collect();
        let zone = NoFlyZone { name: "Box".into(), polygon: Polygon::new(&ring).unwrap() };
        World::new(
            vec![
                sensor("a.b.c", -3.1890, 55.9446, 50.0, "127.5"),
                sensor("d.e.f", -3.1893, 55.9442, 50.0, "128"),
                sensor("g.h.i", -3.1887, 55.9443, g_battery, "NaN"),
            ],
            vec![zone],
            CONFINEMENT,
        )
        .unwrap()
    }

    fn world() -> World {
        world_with(5.0)
    }

    const START: Point = Point::new(-3.1890, 55.9443);

    /// Reads a, returns, reads d, returns, reads g, returns.
    fn flight(w: &World) -> Flight {
        let mut b = FlightBuilder::new(w, START).unwrap();
        for (heading, read) in
            [(90, Some(0)), (270, None), (180, Some(1)), (0, None), (0, Some(2)), (180, None)]
        {
            b.step(Heading::new(heading).unwrap(), read).unwrap();
        }
        b.finish()
    }

    /// The two files of [`flight`], as the report writers render them.
    fn files() -> (String, String) {
        let w = world();
        let f = flight(&w);
        let mut fp = Vec::new();
        crate::report::write_flightpath(&mut fp, &f, &w).unwrap();
        let mut rd = Vec::new();
        crate::report::write_readings(&mut rd, &f, &w).unwrap();
        (String::from_utf8(fp).unwrap(), String::from_utf8(rd).unwrap())
    }

    /// One line from `from` with `heading`, ending at the computed end unless
    /// `end` is given; returns the line and the end written.
    fn line(
        n: usize,
        from: Point,
        heading: i32,
        end: Option<Point>,
        read: &str,
    ) -> (String, Point) {
        let theta = f64::from(heading).to_radians();
        let end =
            end.unwrap_or(Point::new(from.x + 0.0003 * theta.cos(), from.y + 0.0003 * theta.sin()));
        (format!("{n},{},{},{heading},{},{},{read}\n", from.x, from.y, end.x, end.y), end)
    }

    /// Checks and compares the set of rule ids of violations and bad data.
    #[track_caller]
    fn check_with(
        w: &World,
        start: Point,
        fp: &str,
        readings: Option<&str>,
        rules: &[&str],
    ) -> Report {
        let report = check_files(fp, readings, w, start);
        let mut got: Vec<&str> =
            report.violations.iter().chain(&report.bad_data).map(|i| i.rule).collect();
        got.sort_unstable();
        got.dedup();
        let mut want = rules.to_vec();
        want.sort_unstable();
        assert_eq!(
            got, want,
            "violations: {:#?}\nbad data: {:#?}",
            report.violations, report.bad_data
        );
        report
    }

    #[track_caller]
    fn check(fp: &str, readings: Option<&str>, rules: &[&str]) -> Report {
        check_with(&world(), START, fp, readings, rules)
    }

    fn warnings(report: &Report) -> Vec<&'static str> {
        report.warnings.iter().map(|w| w.rule).collect()
    }

    /// The readings file with `edit` applied to the parsed JSON.
    fn edit_readings(readings: &str, edit: impl FnOnce(&mut Value)) -> String {
        let mut value: Value = serde_json::from_str(readings).unwrap();
        edit(&mut value);
        serde_json::to_string_pretty(&value).unwrap()
    }

    fn feature<'a>(value: &'a mut Value, location: &str) -> &'a mut Map<String, Value> {
        value["features"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|f| f["properties"]["location"] == location)
            .unwrap()
            .as_object_mut()
            .unwrap()
    }

    fn replace_line(fp: &str, n: usize, text: &str) -> String {
        fp.lines()
            .enumerate()
            .map(|(i, l)| if i + 1 == n { format!("{text}\n") } else { format!("{l}\n") })
            .collect()
    }

    #[test]
    fn the_writers_output_is_legal_and_complete() {
        let (fp, rd) = files();
        let report = check(&fp, Some(&rd), &[]);
        assert!(report.legal() && report.complete(), "{report:#?}");
        assert_eq!((report.moves, report.sensors_read, report.sensors_total), (6, 3, 3));
        assert!(report.warnings.is_empty(), "{:?}", report.warnings);
        assert!(report.final_distance.unwrap() < 1e-15);
        let w = world();
        assert_eq!(check_flight(&flight(&w), &w), report);
    }

    #[test]
    fn number_and_word_grammar() {
        for good in ["0", "7", "-12", "350"] {
            assert!(is_json_int(good), "{good}");
        }
        for bad in ["", "-", "-0", "01", "+1", "1.0", "1e3", " 1", "1 ", "٣"] {
            assert!(!is_json_int(bad), "{bad}");
        }
        for good in ["0", "-0", "0.5", "-3.1878", "55.9444", "1e-7", "1E+5", "2.5e-3", "-0.0"] {
            assert!(is_json_double(good), "{good}");
        }
        for bad in [
            "", "-", "+1", "01.5", ".5", "1.", "1e", "1e+", "NaN", "Infinity", "1_0", "0x10",
            "1.5 ",
        ] {
            assert!(!is_json_double(bad), "{bad}");
        }
        for good in ["null", "a.b.c", "ünï.cödé.wörd"] {
            assert!(is_word(good), "{good}");
        }
        for bad in ["", "a b", "a\tb", "\"a\"", "it's", "a\r", "a\u{1f}b", "a\u{3000}b", "a\u{a0}"]
        {
            assert!(!is_word(bad), "{bad:?}");
        }
    }

    #[test]
    fn malformed_lines_are_format_errors_reported_once() {
        let (fp, _) = files();
        let crlf = fp.replace('\n', "\r\n");
        let r = check(&crlf, None, &["format"]);
        assert_eq!(r.violations.len(), 6);
        assert_eq!((r.sensors_read, r.returned, r.final_distance), (0, false, None));
        let second = fp.lines().nth(1).unwrap();
        for bad in [
            second.replacen(',', ", ", 1),
            second.replace("null", "\"null\""),
            format!("+{second}"),
            second.replacen(",-3.", ",-03.", 1),
            format!("{second},extra"),
            second.replacen(",270,", ",270.0,", 1),
            second.replacen(",-3.", ",NaN,-3.", 1),
            "n,lng_before,lat_before,heading,lng_after,lat_after,location".to_string(),
        ] {
            let r = check(&replace_line(&fp, 2, &bad), None, &["format"]);
            assert_eq!(r.violations.len(), 1, "{bad}: {:?}", r.violations);
            assert_eq!(r.violations[0].line, Some(2));
        }
        // Non-finite after parsing.
        let huge = "2,1e999,55.9446,270,-3.189,55.9443,null";
        let r = check(&replace_line(&fp, 2, huge), None, &["format"]);
        assert!(r.violations[0].message.contains("non-finite"), "{:?}", r.violations);
    }

    #[test]
    fn a_malformed_line_does_not_cascade_and_its_read_does_not_count() {
        let (fp, rd) = files();
        let first = fp.lines().next().unwrap().replace("a.b.c", "a.b.c ");
        let r = check(
            &replace_line(&fp, 1, &first),
            Some(&rd),
            &["format", "marker-color", "marker-symbol"],
        );
        assert_eq!(r.sensors_read, 2);
        assert!(r.violations.iter().all(|i| i.rule != "start" && i.rule != "continuity"));
        assert!(r.returned);
    }

    #[test]
    fn empty_file_is_a_format_error_and_counts_as_returned() {
        let r = check("", None, &["format"]);
        assert_eq!(
            (r.moves, r.returned, r.final_distance, r.violations[0].line),
            (0, true, Some(0.0), None)
        );
        check("\n", None, &["blank-line", "format"]);
    }

    #[test]
    fn blank_lines() {
        let (fp, rd) = files();
        let lines: Vec<&str> = fp.lines().collect();
        let inner = format!("{}\n\n{}\n", lines[..3].join("\n"), lines[3..].join("\n"));
        let r = check(&inner, Some(&rd), &["blank-line"]);
        assert_eq!(r.violations[0].line, Some(4));
        assert_eq!(r.moves, 6);
        check(&format!("{fp}\n"), Some(&rd), &["blank-line"]);
        check(fp.trim_end(), Some(&rd), &[]);
    }

    #[test]
    fn sequence_start_and_continuity() {
        let (fp, rd) = files();
        let renumber = |n: usize, to: &str| {
            let l = fp.lines().nth(n - 1).unwrap();
            replace_line(&fp, n, &format!("{to}{}", &l[l.find(',').unwrap()..]))
        };
        let r = check(&renumber(3, "2"), Some(&rd), &["sequence"]);
        assert_eq!(r.violations.len(), 2, "{:?}", r.violations);
        check(&renumber(1, "0"), Some(&rd), &["sequence"]);
        let r = check(&renumber(4, "12345678901234567890123456789"), Some(&rd), &["sequence"]);
        assert_eq!(r.violations.len(), 2);

        let shifted = |dx: f64| {
            let l = line(
                1,
                Point::new(START.x + dx, START.y),
                90,
                Some(Point::new(-3.1890, 55.9446)),
                "a.b.c",
            )
            .0;
            replace_line(&fp, 1, l.trim_end())
        };
        check(&shifted(1e-13), Some(&rd), &[]);
        check(&shifted(1e-11), None, &["start"]);
        check(&shifted(1e-11), Some(&rd), &["start", "linestring"]);

        let (_, after_1) = line(1, START, 90, None, "a.b.c");
        let second = |dx: f64| {
            let (l, _) = line(2, Point::new(after_1.x + dx, after_1.y), 270, Some(START), "null");
            replace_line(&fp, 2, l.trim_end())
        };
        check(&second(1e-13), Some(&rd), &[]);
        let r = check(&second(-1e-11), Some(&rd), &["continuity"]);
        assert_eq!(r.violations[0].line, Some(2));
    }

    #[test]
    fn angles_and_end_points() {
        let w = world();
        let start = Point::new(-3.1900, 55.9440);
        let one = |heading: i32, end: Option<Point>| line(1, start, heading, end, "null").0;
        for heading in [0, 10, 170, 350] {
            check_with(&w, start, &one(heading, None), None, &[]);
        }
        for heading in [360, 15, -10, 720, 1000000000] {
            check_with(&w, start, &one(heading, None), None, &["angle"]);
        }
        // Same end as heading 0, written as 360.
        let east = line(1, start, 0, None, "null").1;
        check_with(&w, start, &one(360, Some(east)), None, &["angle"]);
        check_with(&w, start, &one(10, Some(east)), None, &["endpoint"]);
        check_with(&w, start, &one(0, Some(Point::new(east.x + 5e-10, east.y - 5e-10))), None, &[]);
        check_with(
            &w,
            start,
            &one(0, Some(Point::new(east.x + 2e-9, east.y))),
            None,
            &["endpoint"],
        );
    }

    #[test]
    fn confinement_is_strict_on_the_doubles() {
        let w = world();
        let start = Point::new(-3.1890, 55.945933);
        let edge = Point::new(-3.1890, 55.946233);
        check_with(&w, start, &line(1, start, 90, Some(edge), "null").0, None, &["confinement"]);
        let below = Point::new(edge.x, f64::from_bits(edge.y.to_bits() - 1));
        check_with(&w, start, &line(1, start, 90, Some(below), "null").0, None, &[]);
        let west = Point::new(-3.192173, 55.9440);
        let edge = Point::new(-3.192473, 55.9440);
        check_with(&w, west, &line(1, west, 180, Some(edge), "null").0, None, &["confinement"]);
    }

    #[test]
    fn touching_a_zone_is_a_violation() {
        let w = world();
        // Up the line x = -3.1882, ending exactly on the box's corner.
        let start = Point::new(-3.1882, 55.9438);
        let corner = Point::new(-3.1882, 55.9441);
        let r = check_with(
            &w,
            start,
            &line(1, start, 90, Some(corner), "null").0,
            None,
            &["no-fly-zone"],
        );
        assert!(r.violations[0].message.contains("'Box'"), "{}", r.violations[0]);
        let short = Point::new(corner.x, f64::from_bits(corner.y.to_bits() - 1));
        check_with(&w, start, &line(1, start, 90, Some(short), "null").0, None, &[]);
        // Along the bottom edge, from outside.
        let start = Point::new(-3.1884, 55.9441);
        check_with(
            &w,
            start,
            &line(1, start, 0, Some(Point::new(-3.1881, 55.9441)), "null").0,
            None,
            &["no-fly-zone"],
        );
        // Clipping the bottom-left corner with both ends outside.
        let start = Point::new(-3.1883, 55.9442);
        let r = check_with(&w, start, &line(1, start, 320, None, "null").0, None, &["no-fly-zone"]);
        assert!(r.violations[0].message.contains("meets edge"), "{}", r.violations[0]);
        // Ending inside.
        let start = Point::new(-3.1883, 55.9443);
        check_with(&w, start, &line(1, start, 0, None, "null").0, None, &["no-fly-zone"]);
        // A start in the zone is only a warning, the move out is the violation.
        let inside = Point::new(-3.1880, 55.9443);
        let r =
            check_with(&w, inside, &line(1, inside, 180, None, "null").0, None, &["no-fly-zone"]);
        assert_eq!(warnings(&r)[0], "start-position");
    }

    #[test]
    fn unknown_sensor_names() {
        let (fp, rd) = files();
        let r = check(
            &fp.replace("a.b.c", "x.y.z"),
            Some(&rd),
            &["w3w", "marker-color", "marker-symbol"],
        );
        assert_eq!(r.sensors_read, 2);
        check(&fp.replace("a.b.c", "x.y.z"), None, &["w3w"]);
    }

    /// The largest latitude below `s` whose distance to it is at least
    /// 0.0002, found with plain doubles: the subtraction of two doubles this
    /// close is exact (Sterbenz), and since the double 0.0002 lies above
    /// 2/10000 and its predecessor below, "d ≥ 2/10000" is "d ≥ 0.0002".
    fn just_outside(s: f64, range: f64) -> f64 {
        let mut y = s - range;
        while s - y < range {
            y = f64::from_bits(y.to_bits() - 1);
        }
        while s - f64::from_bits(y.to_bits() + 1) >= range {
            y = f64::from_bits(y.to_bits() + 1);
        }
        y
    }

    #[test]
    fn read_range_is_exact_and_strict() {
        let w = world();
        let a = w.sensors()[0].position;
        let y = just_outside(a.y, 0.0002);
        let read_at = |y: f64| {
            let end = Point::new(a.x, y);
            let start = Point::new(a.x, y - 0.0003);
            (start, line(1, start, 90, Some(end), "a.b.c").0)
        };
        let (start, fp) = read_at(y);
        let r = check_with(&w, start, &fp, None, &["read-range"]);
        assert_eq!((r.sensors_read, warnings(&r)), (0, vec!["borderline", "borderline"]));
        let (start, fp) = read_at(f64::from_bits(y.to_bits() + 1));
        let r = check_with(&w, start, &fp, None, &[]);
        assert_eq!((r.sensors_read, warnings(&r)), (1, vec!["borderline", "borderline"]));
        // A second read of the same sensor is a warning.
        let (first, end) = line(1, START, 90, None, "a.b.c");
        let (back, _) = line(2, end, 270, Some(START), "null");
        let (again, end) = line(3, START, 90, Some(end), "a.b.c");
        let (home, _) = line(4, end, 270, Some(START), "null");
        let r = check(&format!("{first}{back}{again}{home}"), None, &[]);
        assert_eq!(warnings(&r), ["read-twice"]);
        assert_eq!(r.warnings[0].line, Some(3));
    }

    #[test]
    fn returned_is_exact_against_three_ten_thousandths() {
        let w = world();
        // The double 0.0003 lies below 3/10000 and its successor above.
        let y = just_outside(START.y, -0.0003);
        let ends_at = |y: f64| line(1, START, 90, Some(Point::new(START.x, y)), "null").0;
        let r = check_with(&w, START, &ends_at(y), None, &[]);
        assert!(r.returned && warnings(&r) == ["borderline"], "{r:#?}");
        let r = check_with(&w, START, &ends_at(f64::from_bits(y.to_bits() + 1)), None, &[]);
        assert!(!r.returned && warnings(&r) == ["borderline"], "{r:#?}");
    }

    #[test]
    fn reads_after_move_150_do_not_count() {
        let w = world();
        let mut fp = String::new();
        let mut at = START;
        for n in 1..=150 {
            let (l, end) = line(n, at, if n % 2 == 1 { 180 } else { 0 }, None, "null");
            fp.push_str(&l);
            at = end;
        }
        check_with(&w, START, &fp, None, &[]);
        let (l, _) = line(151, at, 90, None, "a.b.c");
        fp.push_str(&l);
        let r = check_with(&w, START, &fp, None, &["too-many-moves"]);
        assert_eq!((r.moves, r.sensors_read, r.violations[0].line), (151, 0, Some(151)));
    }

    #[test]
    fn strict_json() {
        let (fp, rd) = files();
        let dup = rd.replacen(
            "\"location\": \"a.b.c\",",
            "\"location\": \"a.b.c\", \"location\": \"a.b.c\",",
            1,
        );
        assert_ne!(dup, rd);
        let r = check(&fp, Some(&dup), &["readings-json"]);
        assert!(r.violations[0].message.contains("duplicate key \"location\""));
        // The last value of a duplicated key wins, as in Python.
        let dup = rd.replacen(
            "\"location\": \"a.b.c\",",
            "\"location\": \"a.b.c\", \"location\": \"x.y.z\",",
            1,
        );
        check(&fp, Some(&dup), &["readings-json", "marker-location"]);
        for bad in [
            rd.replacen("-3.189", "NaN", 1),
            rd.trim_end().trim_end_matches('}').to_string(),
            format!("{rd} x"),
            format!("\u{feff}{rd}"),
            rd.replacen("]", ",]", 1),
            String::new(),
        ] {
            check(&fp, Some(&bad), &["readings-json"]);
        }
        assert!(parse_strict_json("[1e400]").0.is_err(), "serde_json refuses overflowing numbers");
    }

    #[test]
    fn readings_structure_and_features() {
        let (fp, rd) = files();
        check(&fp, Some("[]"), &["readings-structure"]);
        check(&fp, Some(r#"{"type": "FeatureCollection"}"#), &["readings-structure"]);
        let r = check(
            &fp,
            Some(r#"{"type": "FeatureCollection", "features": []}"#),
            &["marker-count", "marker-location", "linestring"],
        );
        assert_eq!(r.violations.len(), 5);
        let extra = edit_readings(&rd, |v| {
            v["features"].as_array_mut().unwrap().push(serde_json::json!({
                "type": "Feature", "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}
            }));
        });
        check(&fp, Some(&extra), &["extra-feature"]);
        let no_properties = edit_readings(&rd, |v| {
            feature(v, "a.b.c");
            let features = v["features"].as_array_mut().unwrap();
            features[0].as_object_mut().unwrap().remove("properties");
        });
        check(
            &fp,
            Some(&no_properties),
            &["readings-structure", "marker-count", "marker-location"],
        );
        let second_line = edit_readings(&rd, |v| {
            let features = v["features"].as_array_mut().unwrap();
            let last = features.last().unwrap().clone();
            features.push(last);
        });
        check(&fp, Some(&second_line), &["linestring"]);
    }

    #[test]
    fn marker_count_location_and_coordinates() {
        let (fp, rd) = files();
        let missing = edit_readings(&rd, |v| {
            v["features"]
                .as_array_mut()
                .unwrap()
                .retain(|f| f["properties"]["location"] != "d.e.f");
        });
        check(&fp, Some(&missing), &["marker-count", "marker-location"]);
        let twice = edit_readings(&rd, |v| {
            let copy = Value::Object(feature(v, "a.b.c").clone());
            v["features"].as_array_mut().unwrap().push(copy);
        });
        check(&fp, Some(&twice), &["marker-count", "marker-location"]);
        let swapped = edit_readings(&rd, |v| {
            let f = feature(v, "a.b.c");
            f["geometry"]["coordinates"] = serde_json::json!([55.9446, -3.1890]);
        });
        let r = check(&fp, Some(&swapped), &["marker-coordinates"]);
        assert!(r.violations[0].message.contains("looks like [lat, lng]"), "{}", r.violations[0]);
        for bad in [
            serde_json::json!([-3.1890, 55.9446, 0.0]),
            serde_json::json!([true, 55.9446]),
            serde_json::json!("x"),
        ] {
            let edited =
                edit_readings(&rd, |v| feature(v, "a.b.c")["geometry"]["coordinates"] = bad);
            check(&fp, Some(&edited), &["marker-coordinates"]);
        }
        let nudged = edit_readings(&rd, |v| {
            feature(v, "a.b.c")["geometry"]["coordinates"] =
                serde_json::json!([-3.1890 + 5e-13, 55.9446]);
        });
        check(&fp, Some(&nudged), &[]);
    }

    #[test]
    fn marker_colours_and_symbols() {
        let (fp, rd) = files();
        let set = |location: &'static str, key: &'static str, value: Value| {
            edit_readings(&rd, |v| {
                feature(v, location).get_mut("properties").unwrap()[key] = value;
            })
        };
        // d.e.f reads exactly 128: gold and danger, not lime.
        let lime = edit_readings(&rd, |v| {
            let p = feature(v, "d.e.f").get_mut("properties").unwrap();
            p["rgb-string"] = "#c0ff00".into();
            p["marker-color"] = "#c0ff00".into();
        });
        check(&fp, Some(&lime), &["marker-color"]);
        check(&fp, Some(&set("d.e.f", "marker-color", "#c0ff00".into())), &["marker-color"]);
        check(&fp, Some(&set("d.e.f", "marker-symbol", "lighthouse".into())), &["marker-symbol"]);
        check(&fp, Some(&set("a.b.c", "rgb-string", "#C0FF00".into())), &["marker-color"]);
        check(&fp, Some(&set("g.h.i", "marker-symbol", "danger".into())), &["marker-symbol"]);
        let no_symbol = edit_readings(&rd, |v| {
            feature(v, "a.b.c")
                .get_mut("properties")
                .unwrap()
                .as_object_mut()
                .unwrap()
                .remove("marker-symbol");
        });
        check(&fp, Some(&no_symbol), &["marker-symbol"]);
        check(&fp, Some(&set("a.b.c", "extra", "ok".into())), &[]);

        // Not visiting a: it must be grey with no symbol.
        let skip_a = fp.replacen("a.b.c", "null", 1);
        let r = check(&skip_a, Some(&rd), &["marker-color", "marker-symbol"]);
        assert!(!r.legal() && !r.complete());
        let grey = edit_readings(&rd, |v| {
            let p = feature(v, "a.b.c").get_mut("properties").unwrap();
            p["rgb-string"] = "#aaaaaa".into();
            p["marker-color"] = "#aaaaaa".into();
            p.as_object_mut().unwrap().remove("marker-symbol");
        });
        let r = check(&skip_a, Some(&grey), &[]);
        assert!(r.legal() && !r.complete());
        let grey_null_symbol = edit_readings(&grey, |v| {
            feature(v, "a.b.c").get_mut("properties").unwrap()["marker-symbol"] = Value::Null;
        });
        check(&skip_a, Some(&grey_null_symbol), &["marker-symbol"]);
    }

    #[test]
    fn visited_sensor_without_a_reading_is_bad_data() {
        let w = world_with(50.0);
        let (fp, rd) = files();
        let r = check_with(&w, START, &fp, Some(&rd), &["bad-data"]);
        assert!(r.violations.is_empty() && !r.legal() && r.complete());
        assert_eq!(r.bad_data.len(), 1);
        // Its colour is not judged, but rgb-string and marker-color must agree.
        let odd = edit_readings(&rd, |v| {
            feature(v, "g.h.i").get_mut("properties").unwrap()["marker-color"] = "#123456".into();
        });
        check_with(&w, START, &fp, Some(&odd), &["bad-data", "marker-color"]);
    }

    #[test]
    fn python_equality_of_json_values() {
        let v = |s: &str| serde_json::from_str::<Value>(s).unwrap();
        for (a, b) in [
            ("1", "1.0"),
            ("true", "1"),
            ("false", "0.0"),
            ("[1, \"x\"]", "[1.0, \"x\"]"),
            ("{\"a\": 1}", "{\"a\": true}"),
            ("null", "null"),
            ("-0.0", "0"),
        ] {
            assert!(py_eq(&v(a), &v(b)), "{a} == {b}");
        }
        for (a, b) in [
            ("1", "\"1\""),
            ("null", "false"),
            ("[1]", "[1, 1]"),
            ("1.5", "1"),
            ("{}", "[]"),
            ("18446744073709551615", "18446744073709551616"),
        ] {
            assert!(!py_eq(&v(a), &v(b)), "{a} != {b}");
        }
    }

    #[test]
    fn line_string_must_follow_the_flightpath() {
        let (fp, rd) = files();
        let edit = |k: usize, dx: f64| {
            edit_readings(&rd, |v| {
                let line = v["features"].as_array_mut().unwrap().last_mut().unwrap();
                let p = &mut line["geometry"]["coordinates"][k];
                p[0] = (p[0].as_f64().unwrap() + dx).into();
            })
        };
        check(&fp, Some(&edit(3, 5e-13)), &[]);
        check(&fp, Some(&edit(3, 1e-9)), &["linestring"]);
        check(&fp, Some(&edit(0, 1e-9)), &["linestring"]);
        let short = edit_readings(&rd, |v| {
            let line = v["features"].as_array_mut().unwrap().last_mut().unwrap();
            line["geometry"]["coordinates"].as_array_mut().unwrap().pop();
        });
        check(&fp, Some(&short), &["linestring"]);
        // Positions of unreadable lines are not compared.
        let bad_line = replace_line(&fp, 2, "garbage");
        check(&bad_line, Some(&edit(2, 1e-9)), &["format"]);
    }

    #[test]
    fn arbitrary_edits_never_panic() {
        let (fp, rd) = files();
        let w = world();
        let alphabet: Vec<char> = "0123456789-.,eE+ \n\r\"{}[]:null#aé\u{1f}".chars().collect();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        for _ in 0..300 {
            let mut texts = [fp.chars().collect::<Vec<char>>(), rd.chars().collect::<Vec<char>>()];
            for text in &mut texts {
                for _ in 0..1 + next(4) {
                    let at = next(text.len());
                    match next(3) {
                        0 => text[at] = alphabet[next(alphabet.len())],
                        1 => text.insert(at, alphabet[next(alphabet.len())]),
                        _ => drop(text.remove(at)),
                    }
                }
            }
            let [fp, rd] = texts.map(|t| t.into_iter().collect::<String>());
            let report = check_files(&fp, Some(&rd), &w, START);
            assert!(report.to_json().is_object());
        }
    }

    #[test]
    fn dyadic_arithmetic_rounds_like_ieee() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut checked = 0;
        while checked < 20_000 {
            let (a, b) = (f64::from_bits(next()), f64::from_bits(next()));
            // Also pairs of nearby magnitudes, where cancellation happens.
            let b = if checked % 2 == 0 { b } else { a * (1.0 + (next() % 1000) as f64 * 1e-6) };
            if !(a.is_finite() && b.is_finite()) {
                continue;
            }
            let (da, db) = (Dyadic::from_f64(a), Dyadic::from_f64(b));
            assert_eq!(da.to_f64().to_bits(), a.to_bits(), "{a:e}");
            assert_eq!(da.add(&db).to_f64(), a + b, "{a:e} + {b:e}");
            assert_eq!(da.sub(&db).to_f64(), a - b, "{a:e} - {b:e}");
            assert_eq!(da.mul(&db).to_f64(), a * b, "{a:e} * {b:e}");
            checked += 1;
        }
        for x in [0.0, -0.0, 5e-324, -5e-324, f64::MIN_POSITIVE, f64::MAX, 0.1] {
            assert_eq!(Dyadic::from_f64(x).to_f64(), x);
        }
        assert_eq!(Dyadic::from_f64(5e-324).mul(&Dyadic::from_f64(0.5)).to_f64(), 0.0);
        assert_eq!(
            Dyadic::from_f64(f64::MAX).add(&Dyadic::from_f64(f64::MAX)).to_f64(),
            f64::INFINITY
        );
    }

    #[test]
    fn exact_thresholds_match_the_spec_constants() {
        assert_eq!(READ_RANGE, 2.0 / 10000.0);
        assert_eq!(RETURN_RANGE, 3.0 / 10000.0);
        // 0.0002 as a double is above 2/10000, its predecessor below.
        let d = |x: f64| Dyadic::from_f64(x).mul(&Dyadic::from_f64(x));
        assert!(!d(0.0002).lt_fraction(READ_RANGE2));
        assert!(d(f64::from_bits(0.0002f64.to_bits() - 1)).lt_fraction(READ_RANGE2));
        assert!(d(0.0003).lt_fraction(RETURN_RANGE2));
        assert!(!d(f64::from_bits(0.0003f64.to_bits() + 1)).lt_fraction(RETURN_RANGE2));
    }

    #[test]
    fn issues_display_and_json() {
        let (fp, rd) = files();
        let r = check(&fp.replacen(",90,", ",95,", 1), Some(&rd), &["angle", "endpoint"]);
        assert!(
            r.violations[0].to_string().starts_with("flightpath:1 [angle] angle 95"),
            "{}",
            r.violations[0]
        );
        let r = check(&fp, Some("[]"), &["readings-structure"]);
        assert_eq!(
            r.violations[0].to_string(),
            "readings [readings-structure] top level is not a GeoJSON FeatureCollection"
        );
        let json = r.to_json();
        let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
        let mut want = [
            "bad_data",
            "complete",
            "final_distance",
            "moves",
            "readings_checked",
            "returned",
            "sensors_read",
            "valid",
            "violations",
            "warnings",
        ];
        want.sort_unstable();
        let mut keys = keys;
        keys.sort_unstable();
        assert_eq!(keys, want);
        assert_eq!(
            json["violations"][0],
            serde_json::json!({
                "file": "readings",
                "line": null,
                "rule": "readings-structure",
                "message": "top level is not a GeoJSON FeatureCollection",
            })
        );
        assert_eq!(json["valid"], false);
        assert_eq!(json["readings_checked"], true);
    }
}
