//! `archive coverage`: per sensor, the days it was expected (listed), the
//! days observed (a valid reading), percent complete and the longest gap;
//! for the network, the span of the archive and the calendar days with no
//! archived day at all (gaps, told apart from a sensor's missing data).

use chrono::NaiveDate;
use serde_json::json;

use super::store::{self, Archive, SensorSummary};
use crate::error::Error;

/// The archive's coverage.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// The first and last archived day.
    pub span: Option<(NaiveDate, NaiveDate)>,
    /// Archived days.
    pub days: usize,
    /// Runs of calendar days inside the span with no archived day
    /// (inclusive ranges).
    pub absent: Vec<(NaiveDate, NaiveDate)>,
    /// Per sensor, by location.
    pub sensors: Vec<SensorSummary>,
}

/// The coverage of `archive`, for every sensor or only `locations`.
pub fn coverage(archive: &Archive, locations: &[String]) -> Result<Coverage, Error> {
    let path = archive.path();
    let bad = |e: rusqlite::Error| {
        Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
    };
    let mut st = archive.conn().prepare("SELECT day FROM days ORDER BY day").map_err(bad)?;
    let days: Vec<NaiveDate> = st
        .query_map([], |r| r.get::<_, String>(0))
        .map_err(bad)?
        .map(|d| {
            let d = d.map_err(bad)?;
            store::parse_day(&d).map_err(|e| Error::Usage(format!("{}: {e}", path.display())))
        })
        .collect::<Result<_, _>>()?;
    let mut absent = Vec::new();
    for w in days.windows(2) {
        if (w[1] - w[0]).num_days() > 1 {
            absent.push((w[0].succ_opt().expect("a day"), w[1].pred_opt().expect("a day")));
        }
    }
    let mut sensors = store::summarise_sensors(store::sensor_rows(archive.conn()).map_err(bad)?);
    if !locations.is_empty() {
        for l in locations {
            if !sensors.iter().any(|s| &s.location == l) {
                return Err(Error::Usage(format!(
                    "{}: no sensor {l:?} in the archive",
                    path.display()
                )));
            }
        }
        sensors.retain(|s| locations.contains(&s.location));
    }
    Ok(Coverage {
        span: days.first().zip(days.last()).map(|(a, b)| (*a, *b)),
        days: days.len(),
        absent,
        sensors,
    })
}

impl Coverage {
    /// Calendar days with no archived day.
    pub fn absent_days(&self) -> i64 {
        self.absent.iter().map(|(a, b)| (*b - *a).num_days() + 1).sum()
    }

    /// A table for a person.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        match self.span {
            Some((a, b)) => out.push_str(&format!(
                "archive: {} days from {a} to {b}; {} calendar days in between with no archived day{}\n",
                self.days,
                self.absent_days(),
                if self.absent.is_empty() {
                    String::new()
                } else {
                    format!(
                        " ({})",
                        self.absent
                            .iter()
                            .take(5)
                            .map(|(a, b)| if a == b { a.to_string() } else { format!("{a}..{b}") })
                            .collect::<Vec<_>>()
                            .join(", ")
                            + if self.absent.len() > 5 { ", ..." } else { "" }
                    )
                }
            )),
            None => out.push_str("archive: no days\n"),
        }
        let w = self.sensors.iter().map(|s| s.location.len()).max().unwrap_or(8).max(8);
        out.push_str(&format!(
            "{:<w$}  {:>8}  {:>8}  {:>8}  {:>7}  {:>8}  {:>8}  {}\n",
            "sensor",
            "expected",
            "observed",
            "complete",
            "low bat",
            "no value",
            "not read",
            "longest gap"
        ));
        for s in &self.sensors {
            let gap = match s.longest_gap_span {
                Some((a, b)) => format!("{} days ({a} to {b})", s.longest_gap),
                None => "0 days".into(),
            };
            out.push_str(&format!(
                "{:<w$}  {:>8}  {:>8}  {:>7.1}%  {:>7}  {:>8}  {:>8}  {gap}\n",
                s.location,
                s.expected,
                s.valid,
                s.percent_complete,
                s.low_battery,
                s.no_reading,
                s.not_visited
            ));
        }
        let (e, o): (usize, usize) =
            self.sensors.iter().fold((0, 0), |(e, o), s| (e + s.expected, o + s.valid));
        if e > 0 {
            out.push_str(&format!(
                "network: {} sensors, {o} of {e} expected readings observed ({:.1}%)\n",
                self.sensors.len(),
                100.0 * o as f64 / e as f64
            ));
        }
        out
    }

    /// The same as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "first_day": self.span.map(|s| s.0.to_string()),
            "last_day": self.span.map(|s| s.1.to_string()),
            "days": self.days,
            "absent_days": self.absent_days(),
            "absent": self.absent.iter().map(|(a, b)| json!({"from": a.to_string(), "to": b.to_string()})).collect::<Vec<_>>(),
            "sensors": self.sensors.iter().map(|s| json!({
                "location": s.location,
                "latitude": s.position.y,
                "longitude": s.position.x,
                "first_day": s.first_day.to_string(),
                "last_day": s.last_day.to_string(),
                "expected": s.expected,
                "observed": s.valid,
                "percent_complete": s.percent_complete,
                "visited": s.visited,
                "low_battery": s.low_battery,
                "no_reading": s.no_reading,
                "not_visited": s.not_visited,
                "mean_reading": s.mean,
                "max_reading": s.max,
                "longest_gap_days": s.longest_gap,
                "longest_gap_from": s.longest_gap_span.map(|g| g.0.to_string()),
                "longest_gap_to": s.longest_gap_span.map(|g| g.1.to_string()),
            })).collect::<Vec<_>>(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::archive::record::Status;
    use crate::geometry::Point;

    fn d(day: u32) -> NaiveDate {
        NaiveDate::from_ymd_opt(2020, 1, day).unwrap()
    }

    #[test]
    fn gaps_count_calendar_days_without_a_valid_reading() {
        let p = Point::new(0.0, 0.0);
        let rows = vec![
            ("a".to_string(), d(1), Status::Valid, Some(10.0), p),
            ("a".to_string(), d(2), Status::LowBattery, None, p),
            ("a".to_string(), d(6), Status::Valid, Some(30.0), p),
            ("a".to_string(), d(7), Status::NaN, None, p),
            ("b".to_string(), d(3), Status::NotVisited, None, p),
            ("b".to_string(), d(4), Status::NotVisited, None, p),
        ];
        let s = store::summarise_sensors(rows);
        assert_eq!(s.len(), 2);
        let a = &s[0];
        assert_eq!((a.expected, a.valid, a.visited, a.low_battery, a.no_reading), (4, 2, 4, 1, 1));
        assert_eq!(a.percent_complete, 50.0);
        assert_eq!((a.mean, a.max), (Some(20.0), Some(30.0)));
        // Days 2..=5 have no valid reading (2 low battery, 3-5 not listed).
        assert_eq!((a.longest_gap, a.longest_gap_span), (4, Some((d(2), d(5)))));
        assert_eq!(a.marker_color(), "#00ff00");
        let b = &s[1];
        assert_eq!((b.expected, b.valid, b.not_visited, b.percent_complete), (2, 0, 2, 0.0));
        assert_eq!((b.longest_gap, b.longest_gap_span), (2, Some((d(3), d(4)))));
        assert_eq!(b.marker_color(), "#aaaaaa");
    }
}
