//! Move logs (a flightpath file, or a sortie file of a plan): the strict
//! line grammar and every rule of a line, for one flight (`validate.py`)
//! or one sortie of a plan (`validate_fleet.py`). The two referees differ
//! in a few places, each marked by a [`Regime`] match below: how the start
//! is judged, the end-point tolerance, confinement of a move in a concave
//! area, reads before the first move, and where repeated reads go.

use num_bigint::BigInt;

use super::context::{Context, FileKind, Issue, BORDERLINE, POSITION_TOL};
use super::exact::Dyadic;
use crate::geometry::{segments_intersect, Area, Point};

/// Which referee's rules a move log is read by.
#[derive(Clone, Copy, Debug)]
pub(super) enum Regime {
    /// `validate.py`: one flight from a given start (line 1 must start
    /// within 1e-12 of it).
    Flight {
        /// The start, x = longitude.
        start: Point,
    },
    /// `validate_fleet.py`: one sortie of a plan, whose first move starts
    /// exactly at a depot.
    Sortie {
        /// The depot `plan.json` names for this sortie, if it names one.
        plan_depot: Option<usize>,
    },
}

/// What a move log says, for the checks that follow it (the map, the
/// return, reads across sorties).
#[derive(Debug)]
pub(super) struct Outcome {
    /// Non-blank lines.
    pub moves: usize,
    /// The start (a flight's first line's start, a sortie's depot), then
    /// every end point; `None` where a line is unreadable. Empty for a
    /// sortie file with no moves.
    pub positions: Vec<Option<Point>>,
    /// A flight: per sensor, the line of its first legal read (repeats are
    /// `read-twice` warnings). Empty for a sortie.
    pub visited: Vec<Option<usize>>,
    /// A sortie: every read that counts, as (sensor, line), repeats
    /// included (they are judged across the whole plan).
    pub reads: Vec<(usize, usize)>,
    /// A sortie: every location named on a well-formed line, known or not.
    pub named: Vec<String>,
    /// The last end point, if the last line could be read.
    pub final_position: Option<Point>,
    /// A sortie: the depot it flies from (see [`check_lines`]).
    pub depot: Option<usize>,
    /// The line of the last move (the last non-blank line).
    pub last_move_line: Option<usize>,
}

/// One well-formed line.
struct Line<'a> {
    number: BigInt,
    start: Point,
    /// The heading as written (an integer in the JSON grammar).
    angle: &'a str,
    end: Point,
    location: &'a str,
}

/// Checks every line of a move log by the rules of `regime`, reporting
/// into `issues` and `warnings` under `file`.
///
/// A sortie's depot is the one its first move starts at exactly (the one
/// `plan.json` names when several depots share that point); when the
/// first move starts at no depot, or line 1 is unreadable, it is the depot
/// `plan.json` names, so that the return and the LineString can still be
/// judged. A sortie's return is judged here; a flight's by the caller.
pub(super) fn check_lines(
    text: &str,
    regime: Regime,
    ctx: &Context,
    file: &FileKind,
    issues: &mut Vec<Issue>,
    warnings: &mut Vec<Issue>,
) -> Outcome {
    let world = ctx.world;
    let rules = world.rules();
    let max_moves = rules.max_moves();
    let flight = matches!(regime, Regime::Flight { .. });
    let mut lines: Vec<&str> = text.split('\n').collect();
    if lines.last() == Some(&"") {
        lines.pop(); // one optional trailing newline
    }
    let mut out = Outcome {
        moves: 0,
        positions: Vec::new(),
        visited: if flight { vec![None; world.sensors().len()] } else { Vec::new() },
        reads: Vec::new(),
        named: Vec::new(),
        final_position: None,
        depot: None,
        last_move_line: None,
    };
    let fail = |issues: &mut Vec<Issue>, line: usize, rule: &'static str, message: String| {
        issues.push(Issue::new(file.clone(), Some(line), rule, message));
    };
    let mut expected_number = Some(BigInt::from(1));
    let mut previous_end: Option<Point> = None;
    // No line so far has moved (every line, this one included, ends where
    // it starts): a read now is before the first move.
    let mut at_start = true;
    for (index, text) in lines.iter().enumerate() {
        let line = index + 1;
        if text.is_empty() {
            fail(issues, line, "blank-line", "blank line".into());
            continue;
        }
        out.moves += 1;
        out.last_move_line = Some(line);
        if out.moves == max_moves + 1 {
            fail(
                issues,
                line,
                "too-many-moves",
                format!(
                    "more than {max_moves} moves (this is move line {}; reads from here on are \
                     not counted)",
                    out.moves
                ),
            );
        }
        let parsed = parse_line(text, !flight);
        if let Err(message) = &parsed {
            fail(issues, line, "format", message.clone());
        }
        if out.moves == 1 {
            let first = parsed.as_ref().ok().map(|mv| mv.start);
            let start = match regime {
                Regime::Flight { .. } => first,
                Regime::Sortie { plan_depot } => {
                    let mut depot = None;
                    if let Some(p) = first {
                        let candidates = ctx.depots_at(p);
                        match candidates.first() {
                            Some(&d) => {
                                depot = Some(
                                    plan_depot.filter(|k| candidates.contains(k)).unwrap_or(d),
                                );
                            }
                            None => fail(
                                issues,
                                line,
                                "start",
                                format!(
                                    "first move starts at {}, which is not exactly the position \
                                     of any depot",
                                    fmt_point(p)
                                ),
                            ),
                        }
                    }
                    out.depot = depot.or(plan_depot);
                    out.depot.map(|d| world.depots()[d].position).or(first)
                }
            };
            out.positions.push(start);
        }
        let mv = match parsed {
            Ok(mv) => mv,
            Err(_) => {
                out.positions.push(None);
                previous_end = None;
                out.final_position = None;
                expected_number = None; // re-synchronise on the next readable line
                at_start = false;
                continue;
            }
        };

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
        match regime {
            Regime::Flight { start } if out.moves == 1 => {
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
            }
            _ => {
                if let Some(previous) = previous_end.filter(|_| out.moves > 1) {
                    let off = max_abs_diff(mv.start, previous);
                    if off > POSITION_TOL {
                        fail(
                            issues,
                            line,
                            "continuity",
                            format!(
                                "starts at {} but the previous move ended at {} (difference \
                                 {off:e})",
                                fmt_point(mv.start),
                                fmt_point(previous)
                            ),
                        );
                    }
                }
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
        let length = rules.move_length();
        let expected_end =
            Point::new(mv.start.x + length * theta.cos(), mv.start.y + length * theta.sin());
        let off = max_abs_diff(mv.end, expected_end);
        let tolerance = match regime {
            Regime::Flight { .. } => ctx.flight_tolerance,
            // validate_fleet.py: scaled, plus a few ulps of the coordinates.
            Regime::Sortie { .. } => {
                let scale = mv.start.x.abs().max(mv.start.y.abs()).max(1e-300);
                ctx.sortie_tolerance + 16.0 * ulp(scale)
            }
        };
        if off > tolerance {
            fail(
                issues,
                line,
                "endpoint",
                format!(
                    "end {} is not start + {}*(cos {a}, sin {a}) = {} (off by {off:e})",
                    fmt_point(mv.end),
                    ctx.move_length_text(),
                    fmt_point(expected_end),
                    a = mv.angle
                ),
            );
        }
        if mv.end != mv.start {
            at_start = false;
        }

        // Where the drone may be.
        match regime {
            Regime::Flight { .. } => {
                if !world.area().contains_strictly(mv.end) {
                    fail(
                        issues,
                        line,
                        "confinement",
                        format!(
                            "end {} is not strictly inside the confinement area",
                            fmt_point(mv.end)
                        ),
                    );
                }
            }
            Regime::Sortie { .. } => {
                let long = is_long(ctx, mv.start, mv.end);
                if let Some(problem) = leaves_area(world.area(), mv.start, mv.end, long) {
                    fail(issues, line, "confinement", problem);
                }
            }
        }
        for z in zones_near(ctx, mv.start, mv.end) {
            let zone = &world.zones()[z];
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
            if !flight {
                out.named.push(mv.location.to_string());
            }
            match ctx.index.get(mv.location) {
                None => fail(
                    issues,
                    line,
                    "w3w",
                    if flight {
                        format!("{:?} is neither null nor one of the day's sensors", mv.location)
                    } else {
                        format!("{:?} is neither null nor a sensor of the world", mv.location)
                    },
                ),
                Some(_) if !flight && at_start => fail(
                    issues,
                    line,
                    "read-before-move",
                    format!("reads {} before the drone has moved", mv.location),
                ),
                Some(&i) => {
                    let sensor = &world.sensors()[i];
                    let d2 = Dyadic::dist2(mv.end, sensor.position);
                    let distance = d2.to_f64().sqrt();
                    let range = ctx.read_range_text();
                    if (distance - rules.read_range()).abs() <= BORDERLINE {
                        warnings.push(Issue::new(
                            file.clone(),
                            Some(line),
                            "borderline",
                            format!(
                                "{} is {distance} from the end point, within {BORDERLINE} of \
                                 the {range} range",
                                mv.location
                            ),
                        ));
                    }
                    if !d2.lt(&ctx.read_range2) {
                        fail(
                            issues,
                            line,
                            "read-range",
                            format!(
                                "read {} at distance {distance} (must be < {range})",
                                mv.location
                            ),
                        );
                    } else if out.moves <= max_moves {
                        if !flight {
                            out.reads.push((i, line));
                        } else if let Some(first) = out.visited[i] {
                            warnings.push(Issue::new(
                                file.clone(),
                                Some(line),
                                "read-twice",
                                format!("{} was already read on line {first}", mv.location),
                            ));
                        } else {
                            out.visited[i] = Some(line);
                        }
                    }
                }
            }
        }

        out.positions.push(Some(mv.end));
        previous_end = Some(mv.end);
        out.final_position = Some(mv.end);
    }
    match regime {
        Regime::Flight { start } if out.moves == 0 => {
            issues.push(Issue::new(file.clone(), None, "format", "file contains no moves".into()));
            out.positions = vec![Some(start)];
            out.final_position = Some(start);
        }
        Regime::Flight { .. } => {}
        Regime::Sortie { .. } if out.moves == 0 => {
            issues.push(Issue::new(file.clone(), None, "format", "file contains no moves".into()));
        }
        Regime::Sortie { .. } => check_return(ctx, &out, file, issues, warnings),
    }
    out
}

/// `validate_fleet.py`'s return rule: the last end point strictly within
/// the return range of the sortie's depot (exactly, on the written doubles).
fn check_return(
    ctx: &Context,
    out: &Outcome,
    file: &FileKind,
    issues: &mut Vec<Issue>,
    warnings: &mut Vec<Issue>,
) {
    let (Some(depot), Some(end)) = (out.depot, out.final_position) else {
        return;
    };
    let depot = &ctx.world.depots()[depot];
    let d2 = Dyadic::dist2(end, depot.position);
    let distance = d2.to_f64().sqrt();
    let range = ctx.return_range_text();
    if (distance - ctx.world.rules().return_range()).abs() <= BORDERLINE {
        warnings.push(Issue::new(
            file.clone(),
            out.last_move_line,
            "borderline",
            format!(
                "final distance {distance} to depot {} is within {BORDERLINE} of the return \
                 range",
                depot.name
            ),
        ));
    }
    if !d2.lt(&ctx.return_range2) {
        issues.push(Issue::new(
            file.clone(),
            out.last_move_line,
            "return",
            format!(
                "ends at {}, {distance} from depot {} (must be < {range})",
                fmt_point(end),
                depot.name
            ),
        ));
    }
}

/// `validate_fleet.py`'s confinement of a move: the closed segment meets no
/// boundary of the area and its end is strictly inside (the area may be
/// concave, so two ends inside are not enough). A rectangle is convex and
/// open, so there the closed segment is inside exactly when both ends are.
///
/// A `long` segment is tested against every edge (see [`is_long`]).
fn leaves_area(area: &Area, from: Point, to: Point, long: bool) -> Option<String> {
    let rect_ok =
        area.rect_part().is_none_or(|r| r.contains_strictly(from) && r.contains_strictly(to));
    let polygon = area.polygon_part();
    let met = polygon
        .filter(|p| long || p.boundary_meets_segment(from, to))
        .and_then(|p| p.first_edge_met(from, to));
    if let Some((k, a, b)) = met {
        return Some(format!(
            "move {} -> {} touches or crosses the area boundary: meets area edge {k} {}-{}",
            fmt_point(from),
            fmt_point(to),
            fmt_point(a),
            fmt_point(b)
        ));
    }
    if !rect_ok || !polygon.is_none_or(|p| p.contains_interior(to)) {
        return Some(format!("end {} is outside the area", fmt_point(to)));
    }
    None
}

/// Is the segment far longer than a move? A written line can join any two
/// points; for such a line (already an `endpoint` violation) the cells of
/// the zone and edge indices it covers could number a million, so it is
/// tested against every zone and edge instead, which costs their number at
/// most. The decisions are the same either way.
fn is_long(ctx: &Context, a: Point, b: Point) -> bool {
    let reach = 4.0 * ctx.world.rules().move_length();
    !((a.x - b.x).abs() <= reach && (a.y - b.y).abs() <= reach)
}

/// The zones the closed segment may touch, in index order: through the
/// world's zone index for a move, all of them for a long segment.
fn zones_near(ctx: &Context, a: Point, b: Point) -> Vec<usize> {
    if is_long(ctx, a, b) {
        (0..ctx.world.zones().len()).collect()
    } else {
        ctx.world.zones_near(a, b)
    }
}

/// The gap from `x` (finite, positive) to the next larger double, as
/// Python's `math.ulp`.
fn ulp(x: f64) -> f64 {
    if x == f64::MAX {
        x - f64::from_bits(x.to_bits() - 1)
    } else {
        f64::from_bits(x.to_bits() + 1) - x
    }
}

/// Parses one line strictly: exactly `int,double,double,int,double,double,string`.
/// The string may hold quotes in a sortie file (`validate_fleet.py`), not
/// in a flight's (`validate.py`).
fn parse_line(text: &str, quotes: bool) -> Result<Line<'_>, String> {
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
        || !is_word(location, quotes)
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

/// `[^\s,"']+` (or `[^\s,]+` when `quotes` are allowed) with Python's
/// `\s`: `str.isspace()`, which also counts U+001C..U+001F (Rust's
/// `char::is_whitespace` does not).
pub(super) fn is_word(s: &str, quotes: bool) -> bool {
    !s.is_empty()
        && s.chars().all(|c| {
            !(c.is_whitespace()
                || ('\u{1c}'..='\u{1f}').contains(&c)
                || c == ','
                || (!quotes && matches!(c, '"' | '\'')))
        })
}

pub(super) fn max_abs_diff(p: Point, q: Point) -> f64 {
    (p.x - q.x).abs().max((p.y - q.y).abs())
}

pub(super) fn fmt_point(p: Point) -> String {
    format!("({},{})", p.x, p.y)
}
