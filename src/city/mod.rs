//! A world from real city data: building footprints become no-fly zones,
//! UAS zones are applied, sensors are placed, and the result is a
//! [`World`] with where each zone came from.
//!
//! Pure computation, no I/O: the readers (`source::osm`, `source::ed269`,
//! `source::sensors`) hand over plain records ([`Footprint`],
//! [`uas::UasZone`], sensors, depots); the command writes the file.
//!
//! # The zones
//!
//! Everything is computed in an integer frame (`frame`: 1e-8 degree
//! units, metres by the local equirectangular projection about the
//! area's centre — the README's formulas), so the written decimals are
//! exactly the computed vertices:
//!
//! 1. every footprint (outer rings minus inner rings) is grown by the
//!    margin: a Minkowski sum with a 16-gon whose *inscribed* circle has
//!    the margin plus 2 cm as radius, so the growth is never less than the
//!    margin anywhere (`zones`);
//! 2. grown footprints and applicable UAS zones are unioned (footprints
//!    closer than twice the margin merge), clipped to the area, and every
//!    part of the free space that holds no depot — a courtyard, or a
//!    pocket sealed by several zones or by zones and the area's edge — is
//!    filled: no sortie could enter it;
//! 3. with `max_zones`, the zones are closed (dilated and eroded by the
//!    same polygon, which contains what it closes) by the smallest radius,
//!    found by doubling and bisection, that leaves at most that many zones;
//! 4. outlines are simplified by steps that only add area (`simplify`),
//!    within `simplify_m` of the outline, never into a sensor's or depot's
//!    clearance, never out of the area; then united and filled again.
//!
//! So every zone contains every footprint it stands for grown by the
//! margin (up to the engine's snapping of intersection points to the
//! 1e-8° grid, about a millimetre, which the 2 cm more than covers), and
//! no zone leaves the area.

mod frame;
mod place;
mod simplify;
pub mod uas;
mod zones;

use chrono::NaiveDate;
use rayon::prelude::*;

use crate::geometry::{Point, Polygon, Rect};
use crate::world::{Depot, NoFlyZone, Rules, Sensor, World, WorldParts};
use frame::{Frame, MAX_SPAN_DEG, P};
use zones::{Contour, Zone};

/// One building (or building part) footprint.
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// Where it came from: `way/123`, `relation/45`, or a GeoJSON
    /// feature's id (`feature/7` when it has none).
    pub id: String,
    /// Outer rings (closed, without the repeated closing position;
    /// longitude, latitude in degrees).
    pub outers: Vec<Vec<Point>>,
    /// Inner rings (holes), the same way.
    pub inners: Vec<Vec<Point>>,
    /// Height in metres from `height`, else `building:levels` × 3 m; `None`
    /// when untagged or unreadable.
    pub height: Option<f64>,
    /// True for a `building:part`.
    pub part: bool,
}

/// The numbers of a build.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Every footprint grows by this much (metres).
    pub margin_m: f64,
    /// Only footprints at least this tall are obstacles (unknown heights
    /// always are).
    pub min_height_m: Option<f64>,
    /// The flight altitude above ground (metres), for UAS zones' vertical
    /// ranges.
    pub altitude_m: f64,
    /// Close gaps until at most this many zones remain.
    pub max_zones: Option<usize>,
    /// Move sensors inside a zone or outside the area to the nearest free
    /// position at most this far (metres).
    pub snap_m: Option<f64>,
    /// How far (metres) a simplified outline may stand outside the exact
    /// one.
    pub simplify_m: f64,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            margin_m: 5.0,
            min_height_m: None,
            altitude_m: 30.0,
            max_zones: None,
            snap_m: None,
            simplify_m: 1.0,
        }
    }
}

/// Everything a build needs.
#[derive(Clone, Debug)]
pub struct Inputs {
    /// Footprints of every buildings file.
    pub footprints: Vec<Footprint>,
    /// The buildings data's extent (the default area).
    pub extent: Option<Rect>,
    /// The area's ring in degrees (no repeated closing position); `None`:
    /// the extent.
    pub area: Option<Vec<Point>>,
    /// UAS zones of every zones file.
    pub uas: Vec<uas::UasZone>,
    /// The sensors.
    pub sensors: Vec<Sensor>,
    /// The depots (at least one).
    pub depots: Vec<Depot>,
    /// The rules.
    pub rules: Rules,
    /// The world's name.
    pub name: Option<String>,
    /// The world's date.
    pub date: Option<NaiveDate>,
    /// The numbers.
    pub options: Options,
}

/// Where one zone came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZoneOrigin {
    /// Footprint ids (`way/1`, `relation/2`, ...), in input order.
    pub osm: Vec<String>,
    /// UAS zone identifiers.
    pub ed269: Vec<String>,
}

/// A sensor that was moved.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapped {
    /// Where it was.
    pub from: Point,
    /// How far it moved (metres, to the centimetre).
    pub metres: f64,
}

/// What a build did, for the summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Footprints given.
    pub footprints: usize,
    /// Footprints that stand for some zone.
    pub used: usize,
    /// Footprints lower than `min_height_m`.
    pub below_height: Vec<String>,
    /// Footprints whose margin does not reach into the area.
    pub outside_area: Vec<String>,
    /// UAS zones given.
    pub uas: usize,
    /// UAS zones made no-fly.
    pub uas_applied: Vec<String>,
    /// UAS zones ignored, with the reason.
    pub uas_ignored: Vec<(String, uas::Ignored)>,
    /// Zones and vertices before simplification.
    pub zones_exact: usize,
    /// Vertices before simplification.
    pub vertices_exact: usize,
    /// Zones written.
    pub zones: usize,
    /// Their vertices (every ring, no closing repeats).
    pub vertices: usize,
    /// The closing radius `max_zones` needed (metres), if any.
    pub closing_m: Option<f64>,
    /// Sensors inside a zone (after snapping: those left there).
    pub inside_zone: Vec<String>,
    /// Sensors outside the area (after snapping: those left there).
    pub outside_area_sensors: Vec<String>,
    /// Sensors moved, with the distance.
    pub snapped: Vec<(String, f64)>,
}

/// A built world with its provenance.
#[derive(Clone, Debug)]
pub struct CityWorld {
    /// The world.
    pub world: World,
    /// Per zone of the world, where it came from.
    pub origins: Vec<ZoneOrigin>,
    /// Per sensor of the world, whether and from where it was moved.
    pub snapped: Vec<Option<Snapped>>,
    /// The figures.
    pub report: Report,
}

/// Why a build is refused (one line).
pub type BuildError = String;

/// Corners of the polygon standing for a UAS circle.
const CIRCLE_SIDES: usize = 32;

/// The ring `ring` (degrees) in the frame, counter-clockwise, or `None`
/// when it leaves the frame or has no area.
fn ring_units(frame: &Frame, ring: &[Point]) -> Option<Contour> {
    let mut out: Contour = Vec::with_capacity(ring.len());
    for &p in ring {
        let q = frame.units(p)?;
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    if out.len() < 3 || frame::area2(&out) == 0 {
        return None;
    }
    if frame::area2(&out) < 0 {
        out.reverse();
    }
    Some(out)
}

/// Builds the world (see the module doc).
pub fn build(inputs: Inputs) -> Result<CityWorld, BuildError> {
    let Inputs {
        footprints,
        extent,
        area,
        uas: uas_zones,
        sensors,
        depots,
        rules,
        name,
        date,
        options,
    } = inputs;
    if depots.is_empty() {
        return Err("no depot: give at least one with --depot NAME=LAT,LON or --depots FILE".into());
    }
    for (what, v) in [
        ("--margin", options.margin_m),
        ("--altitude", options.altitude_m),
        ("--simplify", options.simplify_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("{what} {v} is not a number of metres >= 0"));
        }
    }
    // The area, on the frame's grid.
    let ring: Vec<Point> = match area {
        Some(r) => r,
        None => {
            let e = extent.ok_or("no area: the buildings data has no extent; give --area")?;
            vec![
                Point::new(e.min_x, e.min_y),
                Point::new(e.max_x, e.min_y),
                Point::new(e.max_x, e.max_y),
                Point::new(e.min_x, e.max_y),
            ]
        }
    };
    let bbox = Rect::around(ring.iter().copied()).ok_or("the area has no corners")?;
    if bbox.width() > MAX_SPAN_DEG || bbox.height() > MAX_SPAN_DEG {
        return Err(format!(
            "the area is {:.2} x {:.2} degrees; at most {MAX_SPAN_DEG} either way is supported",
            bbox.width(),
            bbox.height()
        ));
    }
    let frame = Frame::new(bbox);
    let area_c = ring_units(&frame, &ring).ok_or("the area is not a polygon with an area")?;
    let area_deg: Vec<Point> = area_c.iter().map(|&q| frame.degrees(q)).collect();
    let area_poly = Polygon::new(&area_deg).map_err(|e| format!("the area: {e}"))?;
    let area_box = (
        area_c.iter().map(|p| p.x).min().unwrap_or(0),
        area_c.iter().map(|p| p.y).min().unwrap_or(0),
        area_c.iter().map(|p| p.x).max().unwrap_or(0),
        area_c.iter().map(|p| p.y).max().unwrap_or(0),
    );
    let mut report =
        Report { footprints: footprints.len(), uas: uas_zones.len(), ..Report::default() };

    // Footprints: height, frame, near the area.
    let pen = zones::pen(&frame, options.margin_m + zones::EXTRA_M, zones::PEN_SIDES);
    let reach = pen.iter().map(|p| p.x.abs().max(p.y.abs())).max().unwrap_or(0);
    let mut kept: Vec<(usize, Vec<Contour>, Vec<Contour>)> = Vec::new();
    for (k, f) in footprints.iter().enumerate() {
        if let (Some(min), Some(h)) = (options.min_height_m, f.height) {
            if h < min {
                report.below_height.push(f.id.clone());
                continue;
            }
        }
        let outers: Option<Vec<Contour>> = f.outers.iter().map(|r| ring_units(&frame, r)).collect();
        let inners: Vec<Contour> = f.inners.iter().filter_map(|r| ring_units(&frame, r)).collect();
        let Some(outers) = outers.filter(|o| !o.is_empty()) else {
            report.outside_area.push(f.id.clone());
            continue;
        };
        let near = outers.iter().flatten().any(|p| {
            p.x >= area_box.0 - reach
                && p.x <= area_box.2 + reach
                && p.y >= area_box.1 - reach
                && p.y <= area_box.3 + reach
        });
        if !near {
            report.outside_area.push(f.id.clone());
            continue;
        }
        kept.push((k, outers, inners));
    }
    let rings: Vec<(Vec<Contour>, Vec<Contour>)> =
        kept.iter().map(|(_, o, i)| (o.clone(), i.clone())).collect();
    let grown = zones::grow_all(&rings, &pen);

    // UAS zones that apply.
    let mut uas_contours: Vec<(usize, Vec<Contour>)> = Vec::new();
    for (k, z) in uas_zones.iter().enumerate() {
        match uas::applicable(z, date, options.altitude_m) {
            Err(why) => report.uas_ignored.push((z.identifier.clone(), why)),
            Ok(geoms) => {
                report.uas_applied.push(z.identifier.clone());
                let mut cs = Vec::new();
                for g in geoms {
                    match &z.geometry[g].horizontal {
                        uas::Horizontal::Polygon(rs) => {
                            let outer: Vec<Contour> =
                                rs.iter().take(1).filter_map(|r| ring_units(&frame, r)).collect();
                            let holes: Vec<Contour> =
                                rs.iter().skip(1).filter_map(|r| ring_units(&frame, r)).collect();
                            cs.extend(zones::contours(&zones::difference(&outer, &holes)));
                        }
                        uas::Horizontal::Circle { centre, radius_m } => {
                            let Some(c) = frame.units(*centre) else { continue };
                            // The centre rounds by at most 0.6 mm: 1 cm more covers it.
                            let poly = zones::pen(&frame, radius_m + 0.01, CIRCLE_SIDES);
                            cs.push(poly.iter().map(|q| P::new(q.x + c.x, q.y + c.y)).collect());
                        }
                    }
                }
                uas_contours.push((k, cs));
            }
        }
    }

    // Union, pockets.
    let mut all: Vec<Contour> = grown.iter().flat_map(|s| zones::contours(s)).collect();
    all.extend(uas_contours.iter().flat_map(|(_, c)| c.iter().cloned()));
    let merged = zones::contours(&zones::union(&all));
    let depot_units: Vec<(f64, f64)> = depots.iter().map(|d| frame.units_f(d.position)).collect();
    for (d, &(x, y)) in depots.iter().zip(&depot_units) {
        if !frame::in_rings_f(std::slice::from_ref(&area_c), x, y) {
            return Err(format!(
                "depot {} at ({}, {}) is outside the area",
                d.name, d.position.y, d.position.x
            ));
        }
    }
    let mut filled = zones::fill_pockets(&merged, &area_c, &depot_units);
    let covered = |shapes: &[zones::Shape]| -> Option<usize> {
        depot_units.iter().position(|&(x, y)| shapes.iter().any(|s| frame::in_rings_f(s, x, y)))
    };
    if let Some(k) = covered(&filled) {
        return Err(format!(
            "depot {} at ({}, {}) is inside a no-fly zone",
            depots[k].name, depots[k].position.y, depots[k].position.x
        ));
    }

    // --max-zones: the smallest closing that leaves at most N zones.
    if let Some(n) = options.max_zones {
        let base = zones::contours(&filled);
        let count = |shapes: &[zones::Shape]| zones::to_zones(shapes).len();
        if count(&filled) > n {
            let diag = (f64::from(area_box.2 - area_box.0) * frame.mx)
                .hypot(f64::from(area_box.3 - area_box.1) * frame.my);
            let attempt = |r: f64| -> Result<Vec<zones::Shape>, usize> {
                let closed =
                    zones::contours(&zones::close(&base, &zones::pen(&frame, r, zones::PEN_SIDES)));
                let shapes = zones::fill_pockets(&closed, &area_c, &depot_units);
                match covered(&shapes) {
                    Some(k) => Err(k),
                    None => Ok(shapes),
                }
            };
            let (mut lo, mut hi) = (0.0f64, 0.5f64);
            let mut best: Option<(f64, Vec<zones::Shape>)>;
            loop {
                match attempt(hi) {
                    Ok(s) if count(&s) <= n => {
                        best = Some((hi, s));
                        break;
                    }
                    Ok(s) => {
                        let got = count(&s);
                        if hi > diag {
                            return Err(format!("--max-zones {n}: even closing gaps of {hi:.1} m leaves {got} zones"));
                        }
                        lo = hi;
                        hi *= 2.0;
                    }
                    Err(k) => {
                        return Err(format!(
                            "--max-zones {n}: closing gaps of {hi:.1} m would cover depot {}, and narrower ones leave more than {n} zones",
                            depots[k].name
                        ))
                    }
                }
            }
            for _ in 0..6 {
                let mid = 0.5 * (lo + hi);
                match attempt(mid) {
                    Ok(s) if count(&s) <= n => {
                        hi = mid;
                        best = Some((mid, s));
                    }
                    _ => lo = mid,
                }
            }
            let (r, s) = best.expect("found above");
            report.closing_m = Some((r * 100.0).round() / 100.0);
            filled = s;
        }
    }
    let exact = zones::to_zones(&filled);
    report.zones_exact = exact.len();
    report.vertices_exact = exact.iter().map(Zone::vertices).sum();

    // Simplify, unite, fill again.
    let mut protected: Vec<(f64, f64)> =
        sensors.iter().map(|s| frame.units_f(s.position)).collect();
    protected.extend(depot_units.iter().copied());
    let lim = simplify::Limits {
        frame: &frame,
        tolerance_m: options.simplify_m,
        area: &area_c,
        protected: &protected,
        clearance_m: 0.5,
    };
    let simple: Vec<Zone> = exact.par_iter().map(|z| simplify::simplify_zone(z, &lim)).collect();
    let simple_contours: Vec<Contour> = simple.iter().flat_map(Zone::rings).collect();
    let united = zones::fill_pockets(
        &zones::contours(&zones::union(&simple_contours)),
        &area_c,
        &depot_units,
    );
    let finals = zones::to_zones(&united);
    report.zones = finals.len();
    report.vertices = finals.iter().map(Zone::vertices).sum();

    // Provenance.
    let find = |p: P| finals.iter().position(|z| z.contains_closed(p));
    let mut origins = vec![ZoneOrigin::default(); finals.len()];
    for (g, (k, outers, _)) in kept.iter().enumerate() {
        let mut hit: Vec<usize> = Vec::new();
        for o in outers {
            if let Some(z) = o.iter().find_map(|&p| find(p)) {
                hit.push(z);
            }
        }
        if hit.is_empty() {
            if let Some(z) = grown[g].iter().flatten().flatten().find_map(|&p| find(p)) {
                hit.push(z);
            }
        }
        hit.sort_unstable();
        hit.dedup();
        if hit.is_empty() {
            report.outside_area.push(footprints[*k].id.clone());
        } else {
            report.used += 1;
        }
        for z in hit {
            origins[z].osm.push(footprints[*k].id.clone());
        }
    }
    for (k, cs) in &uas_contours {
        let mut hit: Vec<usize> = cs.iter().flatten().filter_map(|&p| find(p)).collect();
        hit.sort_unstable();
        hit.dedup();
        for z in hit {
            origins[z].ed269.push(uas_zones[*k].identifier.clone());
        }
    }

    // The world.
    let mut nofly = Vec::with_capacity(finals.len());
    for (k, z) in finals.iter().enumerate() {
        let outer: Vec<Point> = z.outer.iter().map(|&q| frame.degrees(q)).collect();
        let holes: Vec<Vec<Point>> =
            z.holes.iter().map(|h| h.iter().map(|&q| frame.degrees(q)).collect()).collect();
        let polygon = Polygon::with_holes(&outer, &holes)
            .map_err(|e| format!("internal error: zone {} is not a valid polygon: {e}", k + 1))?;
        let o = &origins[k];
        let name = if o.osm.is_empty() && o.ed269.len() == 1 {
            o.ed269[0].clone()
        } else {
            format!("zone-{}", k + 1)
        };
        nofly.push(NoFlyZone { name, polygon });
    }
    let date_text = date.map(|d| d.format("%Y-%m-%d").to_string());
    let parts = |sensors: Vec<Sensor>| WorldParts {
        sensors,
        zones: nofly.clone(),
        area: crate::geometry::Area::polygon(area_poly.clone()),
        rules: rules.clone(),
        depots: depots.clone(),
        name: name.clone(),
        date: date_text.clone(),
    };
    let mut world = World::build(parts(sensors.clone())).map_err(|e| e.to_string())?;

    // Sensors.
    let mut snapped = vec![None; sensors.len()];
    let mut moved = sensors.clone();
    for (k, s) in sensors.iter().enumerate() {
        let where_ = place::spot(&world, s.position);
        if where_ == place::Spot::Free {
            continue;
        }
        if let Some(max) = options.snap_m {
            if let Some((q, metres)) =
                place::snap(&world, &frame, &finals, &area_c, s.position, max)
            {
                moved[k].position = q;
                snapped[k] = Some(Snapped { from: s.position, metres });
                report.snapped.push((s.location.clone(), metres));
                continue;
            }
        }
        match where_ {
            place::Spot::InsideZone => report.inside_zone.push(s.location.clone()),
            _ => report.outside_area_sensors.push(s.location.clone()),
        }
    }
    if !report.snapped.is_empty() {
        world = World::build(parts(moved)).map_err(|e| e.to_string())?;
    }
    Ok(CityWorld { world, origins, snapped, report })
}
