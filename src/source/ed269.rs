//! EUROCAE ED-269 UAS zone files (the JSON layout EU states publish their
//! UAS geographical zones in) read into [`UasZone`] records:
//! `features[]` with `identifier`, `restriction`, `applicability[]`
//! (`permanent`, `startDateTime`, `endDateTime`, `schedule[]` with `day`)
//! and `geometry[]` (`horizontalProjection` Polygon or Circle, `lowerLimit`
//! / `upperLimit` with their vertical references, `uomDimensions` M or
//! FT). Coordinates are longitude, latitude.
//!
//! A file of another shape is refused with one line naming the feature and
//! the field. Which zones apply is decided in `city::uas`, not here.

use chrono::{NaiveDateTime, Weekday};
use serde_json::Value;

use crate::city::uas::{Applicability, Horizontal, Limit, Restriction, UasGeometry, UasZone};
use crate::geometry::Point;

/// Parses the text of an ED-269 file.
pub fn parse_ed269(text: &str) -> Result<Vec<UasZone>, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let features = v
        .get("features")
        .and_then(Value::as_array)
        .ok_or("not an ED-269 file: no 'features' list")?;
    features.iter().enumerate().map(|(k, f)| feature(f, k)).collect()
}

fn feature(f: &Value, k: usize) -> Result<UasZone, String> {
    let id = f.get("identifier").and_then(Value::as_str);
    let wh = match id {
        Some(i) => format!("features[{k}] ({i:?})"),
        None => format!("features[{k}]"),
    };
    let Some(identifier) = id.filter(|i| !i.trim().is_empty()) else {
        return Err(format!("{wh}: not an ED-269 zone: no 'identifier'"));
    };
    let restriction = match f.get("restriction").and_then(Value::as_str) {
        Some("PROHIBITED") => Restriction::Prohibited,
        Some("REQ_AUTHORISATION" | "REQ_AUTHORIZATION") => Restriction::ReqAuthorisation,
        Some("CONDITIONAL") => Restriction::Conditional,
        Some("NO_RESTRICTION") => Restriction::NoRestriction,
        Some(other) => return Err(format!("{wh}: unknown restriction {other:?}")),
        None => return Err(format!("{wh}: not an ED-269 zone: no 'restriction'")),
    };
    let applicability = match f.get("applicability") {
        None | Some(Value::Null) => Vec::new(),
        Some(Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(j, a)| applicability(a, &format!("{wh} applicability[{j}]")))
            .collect::<Result<_, _>>()?,
        Some(_) => return Err(format!("{wh}: 'applicability' is not a list")),
    };
    let Some(geoms) = f.get("geometry").and_then(Value::as_array).filter(|g| !g.is_empty()) else {
        return Err(format!("{wh}: not an ED-269 zone: 'geometry' is not a non-empty list"));
    };
    let geometry = geoms
        .iter()
        .enumerate()
        .map(|(j, g)| geometry(g, &format!("{wh} geometry[{j}]")))
        .collect::<Result<_, _>>()?;
    Ok(UasZone { identifier: identifier.to_string(), restriction, applicability, geometry })
}

fn datetime(v: Option<&Value>, wh: &str, key: &str) -> Result<Option<NaiveDateTime>, String> {
    let Some(v) = v.filter(|v| !v.is_null()) else { return Ok(None) };
    let t = v.as_str().ok_or_else(|| format!("{wh}: {key} is not a string"))?;
    if let Ok(d) = chrono::DateTime::parse_from_rfc3339(t) {
        return Ok(Some(d.naive_utc()));
    }
    for fmt in
        ["%Y-%m-%dT%H:%M:%S%.f", "%Y-%m-%dT%H:%M:%S%.fZ", "%Y-%m-%dT%H:%MZ", "%Y-%m-%dT%H:%M"]
    {
        if let Ok(d) = NaiveDateTime::parse_from_str(t, fmt) {
            return Ok(Some(d));
        }
    }
    Err(format!("{wh}: {key} {t:?} is not a date and time (YYYY-MM-DDTHH:MM:SSZ)"))
}

fn applicability(a: &Value, wh: &str) -> Result<Applicability, String> {
    if !a.is_object() {
        return Err(format!("{wh}: not an object"));
    }
    let permanent = match a.get("permanent") {
        Some(Value::String(s)) => s.eq_ignore_ascii_case("YES"),
        Some(Value::Bool(b)) => *b,
        None | Some(Value::Null) => false,
        Some(other) => return Err(format!("{wh}: permanent {other} is not \"YES\" or \"NO\"")),
    };
    let start = datetime(a.get("startDateTime"), wh, "startDateTime")?;
    let end = datetime(a.get("endDateTime"), wh, "endDateTime")?;
    let mut schedule = Vec::new();
    match a.get("schedule") {
        None | Some(Value::Null) => {}
        Some(Value::Array(list)) => {
            for (j, s) in list.iter().enumerate() {
                let days = match s.get("day") {
                    None | Some(Value::Null) => Vec::new(),
                    Some(Value::String(d)) => day(d, wh, j)?,
                    Some(Value::Array(ds)) => {
                        let mut v = Vec::new();
                        for d in ds {
                            let d = d.as_str().ok_or_else(|| {
                                format!("{wh}: schedule[{j}].day is not a day name")
                            })?;
                            v.extend(day(d, wh, j)?);
                        }
                        v
                    }
                    Some(_) => {
                        return Err(format!("{wh}: schedule[{j}].day is not a day name or a list"))
                    }
                };
                schedule.push(days);
            }
        }
        Some(_) => return Err(format!("{wh}: 'schedule' is not a list")),
    }
    Ok(Applicability { permanent, start, end, schedule })
}

/// A day name: `MON`..`SUN` (or spelled out), or `ANY` (empty: any day).
fn day(d: &str, wh: &str, j: usize) -> Result<Vec<Weekday>, String> {
    let u = d.trim().to_ascii_uppercase();
    if u == "ANY" || u == "ALL" {
        return Ok(Vec::new());
    }
    let w = match u.get(..3) {
        Some("MON") => Weekday::Mon,
        Some("TUE") => Weekday::Tue,
        Some("WED") => Weekday::Wed,
        Some("THU") => Weekday::Thu,
        Some("FRI") => Weekday::Fri,
        Some("SAT") => Weekday::Sat,
        Some("SUN") => Weekday::Sun,
        _ => return Err(format!("{wh}: schedule[{j}].day {d:?} is not a day (MON..SUN or ANY)")),
    };
    Ok(vec![w])
}

fn number(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

fn position(v: &Value, wh: &str) -> Result<Point, String> {
    let xy =
        v.as_array().filter(|a| a.len() >= 2).and_then(|a| Some((number(&a[0])?, number(&a[1])?)));
    match xy {
        Some((x, y)) if x.abs() <= 180.0 && y.abs() <= 90.0 => Ok(Point::new(x, y)),
        _ => Err(format!("{wh}: position {v} is not [lon, lat]")),
    }
}

fn geometry(g: &Value, wh: &str) -> Result<UasGeometry, String> {
    let factor = match g.get("uomDimensions").and_then(Value::as_str) {
        None => 1.0,
        Some(u) if u.eq_ignore_ascii_case("M") => 1.0,
        Some(u) if u.eq_ignore_ascii_case("FT") => 0.3048,
        Some(u) => return Err(format!("{wh}: uomDimensions {u:?} is not M or FT")),
    };
    let limit = |key: &str, refkey: &str| -> Result<Option<Limit>, String> {
        let Some(v) = g.get(key).filter(|v| !v.is_null()) else { return Ok(None) };
        let m = number(v).ok_or_else(|| format!("{wh}: {key} {v} is not a number"))?;
        let agl = match g.get(refkey).and_then(Value::as_str) {
            None => true,
            Some(r) => matches!(r.to_ascii_uppercase().as_str(), "AGL" | "SFC"),
        };
        Ok(Some(Limit { metres: m * factor, agl }))
    };
    let lower = limit("lowerLimit", "lowerVerticalReference")?;
    let upper = limit("upperLimit", "upperVerticalReference")?;
    let hp = g
        .get("horizontalProjection")
        .filter(|h| h.is_object())
        .ok_or_else(|| format!("{wh}: no horizontalProjection"))?;
    let horizontal = match hp.get("type").and_then(Value::as_str) {
        Some("Polygon") => {
            let rings =
                hp.get("coordinates")
                    .and_then(Value::as_array)
                    .filter(|r| !r.is_empty())
                    .ok_or_else(|| format!("{wh}: Polygon coordinates are not a list of rings"))?;
            let mut out = Vec::new();
            for (r, ring) in rings.iter().enumerate() {
                let pts = ring
                    .as_array()
                    .filter(|p| p.len() >= 4)
                    .ok_or_else(|| format!("{wh}: ring {r} needs at least 4 positions"))?;
                let mut v: Vec<Point> =
                    pts.iter().map(|p| position(p, wh)).collect::<Result<_, _>>()?;
                if v.first() == v.last() {
                    v.pop();
                }
                out.push(v);
            }
            Horizontal::Polygon(out)
        }
        Some("Circle") => {
            let centre = position(
                hp.get("center").or_else(|| hp.get("centre")).unwrap_or(&Value::Null),
                wh,
            )?;
            let radius = hp
                .get("radius")
                .and_then(number)
                .filter(|r| *r > 0.0)
                .ok_or_else(|| format!("{wh}: Circle radius is not a number > 0"))?;
            Horizontal::Circle { centre, radius_m: radius * factor }
        }
        Some(other) => {
            return Err(format!(
                "{wh}: horizontalProjection type {other:?} is not Polygon or Circle"
            ))
        }
        None => return Err(format!("{wh}: horizontalProjection has no type")),
    };
    Ok(UasGeometry { lower, upper, horizontal })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shared_layout_and_bad_shapes() {
        let text = r#"{"features":[{"identifier":"A","restriction":"PROHIBITED","applicability":[{"permanent":"NO","startDateTime":"2021-06-15T00:00:00.00Z","endDateTime":"2021-06-15T23:59:59.00Z","schedule":[{"day":["MON","TUE"]}]}],
          "geometry":[{"uomDimensions":"FT","lowerLimit":0,"lowerVerticalReference":"AGL","upperLimit":400,"upperVerticalReference":"AMSL","horizontalProjection":{"type":"Circle","center":[24.9,60.1],"radius":100}}]}]}"#;
        let z = parse_ed269(text).unwrap();
        assert_eq!(z.len(), 1);
        assert_eq!(z[0].applicability[0].schedule, vec![vec![Weekday::Mon, Weekday::Tue]]);
        let g = &z[0].geometry[0];
        assert!(
            matches!(g.horizontal, Horizontal::Circle { radius_m, .. } if (radius_m - 30.48).abs() < 1e-9)
        );
        assert!(!g.upper.unwrap().agl);
        for bad in [
            r#"{"type":"FeatureCollection"}"#,
            r#"{"features":[{"restriction":"PROHIBITED","geometry":[]}]}"#,
            r#"{"features":[{"identifier":"A","restriction":"MAYBE","geometry":[{}]}]}"#,
            r#"{"features":[{"identifier":"A","restriction":"PROHIBITED","geometry":[{"horizontalProjection":{"type":"Line"}}]}]}"#,
            r#"{"features":[{"identifier":"A","restriction":"PROHIBITED","geometry":[{"uomDimensions":"KM","horizontalProjection":{"type":"Circle","center":[0,0],"radius":1}}]}]}"#,
        ] {
            let e = parse_ed269(bad).unwrap_err();
            assert!(!e.contains('\n') && !e.ends_with('.'), "{e}");
        }
    }
}
