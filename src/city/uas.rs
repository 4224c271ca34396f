//! UAS geographical zones (EUROCAE ED-269) as plain records, and which of
//! them are no-fly for one world: the restriction, the vertical range
//! against the flight altitude, and the applicability on the world's date.
//! A circle becomes a polygon that contains the whole circle.
//!
//! Reading the JSON is `source::ed269`; this module only decides.

use chrono::{Datelike, NaiveDate, NaiveDateTime, Weekday};

use crate::geometry::Point;

/// What a zone restricts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Restriction {
    /// No flight at all.
    Prohibited,
    /// Flight needs an authorisation (none is assumed: no-fly).
    ReqAuthorisation,
    /// Flight under conditions (not assumed met: no-fly).
    Conditional,
    /// Information only.
    NoRestriction,
}

/// When a zone applies: permanently, or within a time window (UTC), and
/// on the days of a schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Applicability {
    /// `permanent: "YES"`.
    pub permanent: bool,
    /// `startDateTime` (UTC), if given.
    pub start: Option<NaiveDateTime>,
    /// `endDateTime` (UTC), if given.
    pub end: Option<NaiveDateTime>,
    /// `schedule[]`: for each entry, its days (empty means any day).
    pub schedule: Vec<Vec<Weekday>>,
}

/// A vertical limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// Metres (feet already converted).
    pub metres: f64,
    /// Referenced to the ground (`AGL`/`SFC`); otherwise to mean sea level
    /// or the ellipsoid, which without terrain data is taken to reach any
    /// flight altitude (the safe side).
    pub agl: bool,
}

/// The horizontal shape of one zone geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Horizontal {
    /// Rings (outer first), longitude and latitude in degrees.
    Polygon(Vec<Vec<Point>>),
    /// A circle about a centre (degrees) with a radius in metres.
    Circle {
        /// The centre.
        centre: Point,
        /// The radius in metres.
        radius_m: f64,
    },
}

/// One geometry of a zone: a shape and its vertical range.
#[derive(Clone, Debug, PartialEq)]
pub struct UasGeometry {
    /// The lower limit (`None`: the ground).
    pub lower: Option<Limit>,
    /// The upper limit (`None`: unlimited).
    pub upper: Option<Limit>,
    /// The shape.
    pub horizontal: Horizontal,
}

/// One ED-269 zone.
#[derive(Clone, Debug, PartialEq)]
pub struct UasZone {
    /// `identifier`.
    pub identifier: String,
    /// `restriction`.
    pub restriction: Restriction,
    /// `applicability[]` (empty: always).
    pub applicability: Vec<Applicability>,
    /// `geometry[]`.
    pub geometry: Vec<UasGeometry>,
}

/// Why a zone is not no-fly for this world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Ignored {
    /// `NO_RESTRICTION`: information only.
    NoRestriction,
    /// No geometry's vertical range reaches the flight altitude.
    Vertical,
    /// It does not apply on the world's date.
    Date,
}

impl Ignored {
    /// The reason as the summary prints it.
    pub fn label(self) -> &'static str {
        match self {
            Ignored::NoRestriction => "no restriction",
            Ignored::Vertical => "above or below the flight altitude",
            Ignored::Date => "not in force on the date",
        }
    }

    /// A short key for JSON.
    pub fn key(self) -> &'static str {
        match self {
            Ignored::NoRestriction => "no_restriction",
            Ignored::Vertical => "vertical",
            Ignored::Date => "date",
        }
    }
}

/// Does the vertical range of `g` reach `altitude_m` above ground?
fn reaches(g: &UasGeometry, altitude_m: f64) -> bool {
    let low = g.lower.is_none_or(|l| !l.agl || l.metres <= altitude_m);
    let high = g.upper.is_none_or(|u| !u.agl || u.metres >= altitude_m);
    low && high
}

/// Does one applicability entry cover part of `date` (UTC)?
fn applies_on(a: &Applicability, date: NaiveDate) -> bool {
    if a.permanent {
        return true;
    }
    let day_start = date.and_hms_opt(0, 0, 0).expect("midnight exists");
    let next = date.succ_opt().map(|d| d.and_hms_opt(0, 0, 0).expect("midnight exists"));
    let starts_in_time = match (a.start, next) {
        (Some(s), Some(n)) => s < n,
        _ => true,
    };
    let ends_in_time = a.end.is_none_or(|e| e >= day_start);
    if !(starts_in_time && ends_in_time) {
        return false;
    }
    a.schedule.is_empty()
        || a.schedule.iter().any(|days| days.is_empty() || days.contains(&date.weekday()))
}

/// The geometries of `zone` that are no-fly for a flight at `altitude_m`
/// on `date` (every date, the safe side, when there is none), or why the
/// zone is ignored.
pub fn applicable(
    zone: &UasZone,
    date: Option<NaiveDate>,
    altitude_m: f64,
) -> Result<Vec<usize>, Ignored> {
    if zone.restriction == Restriction::NoRestriction {
        return Err(Ignored::NoRestriction);
    }
    if let Some(d) = date {
        if !zone.applicability.is_empty() && !zone.applicability.iter().any(|a| applies_on(a, d)) {
            return Err(Ignored::Date);
        }
    }
    let used: Vec<usize> =
        (0..zone.geometry.len()).filter(|&k| reaches(&zone.geometry[k], altitude_m)).collect();
    if used.is_empty() {
        return Err(Ignored::Vertical);
    }
    Ok(used)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zone(
        restriction: Restriction,
        applicability: Vec<Applicability>,
        lower: f64,
        agl: bool,
    ) -> UasZone {
        UasZone {
            identifier: "Z".into(),
            restriction,
            applicability,
            geometry: vec![UasGeometry {
                lower: Some(Limit { metres: lower, agl }),
                upper: Some(Limit { metres: 120.0, agl: true }),
                horizontal: Horizontal::Circle { centre: Point::new(0.0, 0.0), radius_m: 10.0 },
            }],
        }
    }

    fn window(start: &str, end: &str) -> Applicability {
        let p = |t: &str| NaiveDateTime::parse_from_str(t, "%Y-%m-%dT%H:%M:%S").unwrap();
        Applicability {
            permanent: false,
            start: Some(p(start)),
            end: Some(p(end)),
            schedule: vec![],
        }
    }

    #[test]
    fn restrictions_vertical_ranges_and_dates() {
        let d = NaiveDate::from_ymd_opt(2021, 6, 15);
        let perm =
            vec![Applicability { permanent: true, start: None, end: None, schedule: vec![] }];
        for r in [Restriction::Prohibited, Restriction::ReqAuthorisation, Restriction::Conditional]
        {
            assert_eq!(applicable(&zone(r, perm.clone(), 0.0, true), d, 30.0), Ok(vec![0]));
        }
        assert_eq!(
            applicable(&zone(Restriction::NoRestriction, perm.clone(), 0.0, true), d, 30.0),
            Err(Ignored::NoRestriction)
        );
        // A lower limit of 150 m above ground is above a 30 m flight, but
        // one above sea level might not be.
        assert_eq!(
            applicable(&zone(Restriction::Prohibited, perm.clone(), 150.0, true), d, 30.0),
            Err(Ignored::Vertical)
        );
        assert_eq!(
            applicable(&zone(Restriction::Prohibited, perm.clone(), 150.0, false), d, 30.0),
            Ok(vec![0])
        );
        assert_eq!(
            applicable(&zone(Restriction::Prohibited, perm, 30.0, true), d, 30.0),
            Ok(vec![0])
        );
        // Windows: the day itself, one that ends in its first second, one the day before.
        let z = |a| zone(Restriction::Prohibited, vec![a], 0.0, true);
        assert!(
            applicable(&z(window("2021-06-15T00:00:00", "2021-06-15T23:59:59")), d, 30.0).is_ok()
        );
        assert!(
            applicable(&z(window("2021-06-14T20:00:00", "2021-06-15T00:00:00")), d, 30.0).is_ok()
        );
        assert_eq!(
            applicable(&z(window("2021-06-14T00:00:00", "2021-06-14T23:59:59")), d, 30.0),
            Err(Ignored::Date)
        );
        assert_eq!(
            applicable(&z(window("2021-06-16T00:00:00", "2021-06-17T00:00:00")), d, 30.0),
            Err(Ignored::Date)
        );
        // A schedule on Tuesdays (2021-06-15 is a Tuesday) and on Mondays.
        let mut a = window("2021-01-01T00:00:00", "2021-12-31T00:00:00");
        a.schedule = vec![vec![Weekday::Tue]];
        assert!(applicable(&z(a.clone()), d, 30.0).is_ok());
        a.schedule = vec![vec![Weekday::Mon]];
        assert_eq!(applicable(&z(a), d, 30.0), Err(Ignored::Date));
        // Without a date, every zone that may apply does.
        assert!(applicable(&z(window("2021-06-14T00:00:00", "2021-06-14T23:59:59")), None, 30.0)
            .is_ok());
    }
}
