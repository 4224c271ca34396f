//! The small text forms that the command line, the batch records and input
//! files share: a day `YYYY-MM-DD`, a position `LAT,LON` (latitude first,
//! as people write it; a [`Point`] is longitude first) and a starts file of
//! one position per line.
//!
//! Parsing only: no files are read here (the caller passes the text), and
//! nothing is checked against a world (see `run::job::check_start`).

use std::path::Path;

use chrono::NaiveDate;

use crate::error::Error;
use crate::geometry::Point;

/// Parses a day `YYYY-MM-DD`.
pub fn parse_date(s: &str) -> Result<NaiveDate, String> {
    NaiveDate::parse_from_str(s, "%Y-%m-%d")
        .map_err(|_| format!("{s:?} is not a date of the form YYYY-MM-DD"))
}

/// Parses `LAT,LON` (finite numbers, spaces around them allowed).
pub fn parse_start(s: &str) -> Result<Point, String> {
    let (lat, lon) = s.split_once(',').ok_or_else(|| format!("{s:?} is not LAT,LON"))?;
    let lat: f64 = lat.trim().parse().map_err(|_| format!("{lat:?} is not a latitude"))?;
    let lon: f64 = lon.trim().parse().map_err(|_| format!("{lon:?} is not a longitude"))?;
    if !lat.is_finite() || !lon.is_finite() {
        return Err(format!("{s:?} is not a finite position"));
    }
    Ok(Point::new(lon, lat))
}

/// Reads the text of a starts file (`path` names it in messages): one
/// `LAT,LON` per line, `#` comments, blank lines ignored; at least one.
pub fn parse_starts_file(text: &str, path: &Path) -> Result<Vec<Point>, Error> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let p = parse_start(line).map_err(|e| Error::BadData {
            location: format!("{}:{}", path.display(), i + 1),
            reason: e,
        })?;
        out.push(p);
    }
    if out.is_empty() {
        return Err(Error::BadData {
            location: path.display().to_string(),
            reason: "no start positions in the file".into(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_latitude_first() {
        assert_eq!(parse_start("55.9444, -3.1878"), Ok(Point::new(-3.1878, 55.9444)));
        assert!(parse_start("55.9444").is_err());
        assert!(parse_start("55.9444,west").is_err());
        assert!(parse_start("inf,1").is_err());
    }

    #[test]
    fn dates_are_iso_days() {
        assert_eq!(parse_date("2020-02-29"), Ok(NaiveDate::from_ymd_opt(2020, 2, 29).unwrap()));
        assert!(parse_date("2021-02-29").is_err());
        assert!(parse_date("29/02/2020").is_err());
    }

    #[test]
    fn starts_files_skip_comments_and_name_the_bad_line() {
        let p = Path::new("starts.txt");
        let got = parse_starts_file("# corners\n55.9427,-3.1924\n\n55.9461,-3.1844 # ne\n", p);
        assert_eq!(got.unwrap().len(), 2);
        let err = parse_starts_file("55.9427,-3.1924\nnorth\n", p).unwrap_err().to_string();
        assert!(err.contains("starts.txt:2"), "{err}");
        assert!(parse_starts_file("# nothing\n", p).is_err());
    }
}
