//! The flightpath file: the strict line grammar and every rule of a line.

use num_bigint::BigInt;

use super::{
    Context, Dyadic, FileKind, Issue, Outcome, Report, BORDERLINE, ENDPOINT_TOL, POSITION_TOL,
    READ_RANGE2,
};
use crate::geometry::{segments_intersect, Point};
use crate::world::{MAX_MOVES, MOVE_LENGTH, READ_RANGE};

/// One well-formed line.
struct Line<'a> {
    number: BigInt,
    start: Point,
    /// The heading as written (an integer in the JSON grammar).
    angle: &'a str,
    end: Point,
    location: &'a str,
}

pub(super) fn check_flightpath(
    text: &str,
    start: Point,
    ctx: &Context,
    report: &mut Report,
) -> Outcome {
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
pub(super) fn is_json_int(s: &str) -> bool {
    let b = s.as_bytes();
    let digits = b.strip_prefix(b"-").unwrap_or(b);
    s == "0"
        || (matches!(digits.first(), Some(b'1'..=b'9')) && skip_digits(digits, 0) == digits.len())
}

/// `-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?`.
pub(super) fn is_json_double(s: &str) -> bool {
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
pub(super) fn is_word(s: &str) -> bool {
    !s.is_empty()
        && s.chars().all(|c| {
            !(c.is_whitespace()
                || ('\u{1c}'..='\u{1f}').contains(&c)
                || matches!(c, ',' | '"' | '\''))
        })
}

pub(super) fn max_abs_diff(p: Point, q: Point) -> f64 {
    (p.x - q.x).abs().max((p.y - q.y).abs())
}

pub(super) fn fmt_point(p: Point) -> String {
    format!("({},{})", p.x, p.y)
}
